#include "verify_report.hpp"

#include <chrono>

namespace smc::cases {

void certify_report(VerifyReport& r, double budget_seconds, int threads, const std::vector<std::size_t>* only) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::size_t> which;
  if (only) which = *only;
  else
    for (std::size_t i = 0; i < r.conditions.size(); ++i) which.push_back(i);
  std::size_t left = 0;
  for (std::size_t i : which) left += r.conditions[i].spec && r.conditions[i].not_certifiable.empty() ? 1 : 0;
  for (std::size_t i : which) {
    auto& c = r.conditions[i];
    if (!c.spec || !c.not_certifiable.empty()) {  // declared for the sampled search only: the reason says why
      c.certified.verdict = design::Certified::NotApplicable;
      c.certified.how = c.not_certifiable.empty() ? "not declared as a condition over a domain" : c.not_certifiable;
      continue;
    }
    const double used = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    design::CertifyOptions o;
    o.seconds = std::max(0.5, (budget_seconds - used) / static_cast<double>(left));
    o.threads = threads;
    --left;
    c.certified = design::certify(*c.spec, o);
  }
  r.certified = true;
  r.certify_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

namespace {
nlohmann::json point_json(const design::DomainBox& d, const Eigen::VectorXd& x) {
  nlohmann::json p = nlohmann::json::object();
  for (int k = 0; k < d.dims() && k < x.size(); ++k) p[d.names[static_cast<std::size_t>(k)]] = x(k);
  return p;
}
nlohmann::json num_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
}  // namespace

nlohmann::json to_json(const VerifyReport& r) {
  nlohmann::json j;
  j["written_by"] = "smc verify";
  j["case"] = r.case_name;
  j["domain"] = r.domain;
  j["all_hold"] = r.all_hold();
  j["certified"] = r.certified;
  if (r.certified) {
    j["all_proved"] = r.all_proved();
    j["certify_seconds"] = r.certify_seconds;
  }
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
    e["in_thesis"] = c.in_thesis();
    e["thesis_claim"] = c.in_thesis() ? nlohmann::json(c.thesis_claim) : nlohmann::json(nullptr);
    e["agrees_with_thesis"] = c.in_thesis() ? nlohmann::json(c.agrees) : nlohmann::json(nullptr);
    if (!c.note.empty()) e["note"] = c.note;
    if (c.spec) {
      const design::DomainBox& d = c.spec->domain;
      e["kind"] = design::to_string(c.spec->kind);
      nlohmann::json dom = nlohmann::json::array();
      for (int k = 0; k < d.dims(); ++k)
        dom.push_back({{"name", d.names[static_cast<std::size_t>(k)]},
                       {"unit", k < static_cast<int>(d.units.size()) ? d.units[static_cast<std::size_t>(k)] : ""},
                       {"lo", d.lo(k)},
                       {"hi", d.hi(k)}});
      e["domain"] = dom;
    }
    if (r.certified) {
      const design::CertifyResult& x = c.certified;
      nlohmann::json k;
      k["verdict"] = design::to_string(x.verdict);
      k["how"] = x.how;
      k["seconds"] = x.seconds;
      if (c.spec && c.spec->kind == design::ConditionKind::Supremum) {
        k["supremum"] = {{"lower", num_or_null(c.certified.supremum.lower)}, {"upper", num_or_null(c.certified.supremum.upper)}};
      } else if (c.spec) {
        k["boxes"] = x.boxes;
        k["max_depth"] = x.max_depth;
        k["proved_share"] = x.proved_share;
        k["certified_margin_lower"] = num_or_null(x.certified_lower);
        k["sampled_margin_min"] = num_or_null(x.margin_upper);
        if (x.verdict == design::Certified::Refuted) {
          k["counterexample"] = point_json(c.spec->domain, x.counterexample);
          if (x.counterexample2.size() > 0) k["counterexample_2"] = point_json(c.spec->domain, x.counterexample2);
          k["counterexample_margin"] = {num_or_null(x.counterexample_margin.lo), num_or_null(x.counterexample_margin.hi)};
        }
        nlohmann::json wb = nlohmann::json::array();
        for (const auto& b : x.worst_boxes) {
          nlohmann::json bj;
          nlohmann::json box = nlohmann::json::object();
          for (std::size_t q = 0; q < b.box.size(); ++q)
            box[c.spec->domain.names[q]] = {b.box[q].first, b.box[q].second};
          bj["box"] = box;
          bj["margin_lower"] = num_or_null(b.lower);
          wb.push_back(bj);
        }
        if (!wb.empty()) k["worst_boxes"] = wb;
      }
      e["certified"] = k;
    }
    j["conditions"].push_back(e);
  }
  return j;
}

}  // namespace smc::cases
