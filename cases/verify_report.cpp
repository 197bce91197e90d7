#include "verify_report.hpp"

namespace smc::cases {

nlohmann::json to_json(const VerifyReport& r) {
  nlohmann::json j;
  j["written_by"] = "smc verify";
  j["case"] = r.case_name;
  j["domain"] = r.domain;
  j["all_hold"] = r.all_hold();
  j["conditions"] = nlohmann::json::array();
  for (const auto& c : r.conditions) {
    nlohmann::json e;
    e["id"] = c.id;
    e["equation"] = c.equation;
    e["statement"] = c.statement;
    e["verdict"] = design::to_string(c.verdict);
    e["margin"] = std::isfinite(c.margin) ? nlohmann::json(c.margin) : nlohmann::json(nullptr);
    e["margin_meaning"] = c.margin_meaning;
    nlohmann::json wp = nlohmann::json::object();
    for (const auto& [k, v] : c.worst_point) wp[k] = v;
    e["worst_point"] = wp;
    e["evaluations"] = c.evaluations;
    e["thesis_claim"] = c.thesis_claim;
    e["agrees_with_thesis"] = c.agrees;
    if (!c.note.empty()) e["note"] = c.note;
    j["conditions"].push_back(e);
  }
  return j;
}

}  // namespace smc::cases
