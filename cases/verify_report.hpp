// Results of `smc verify`: each condition of a theorem with its equation
// number, verdict, worst margin and where, and whether it agrees with the thesis.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "smc/design/domain_check.hpp"

namespace smc::cases {

struct ConditionReport {
  std::string id;         // e.g. "Assumption 5.2"
  std::string equation;   // e.g. "(5.12)"
  std::string statement;  // what is checked
  design::Verdict verdict = design::Verdict::Unknown;
  double margin = 0.0;    // worst margin found (its meaning in `margin_meaning`)
  std::string margin_meaning;
  std::vector<std::pair<std::string, double>> worst_point;
  long evaluations = 0;
  std::string thesis_claim;  // what the thesis states
  bool agrees = true;        // our verdict agrees with the thesis's claim
  std::string note;
};

struct VerifyReport {
  std::string case_name;
  std::string domain;  // the domain searched, in words
  std::vector<ConditionReport> conditions;
  /// The condition with this id, or nullptr.
  const ConditionReport* find(const std::string& id) const {
    for (const auto& c : conditions)
      if (c.id == id) return &c;
    return nullptr;
  }
  bool all_hold() const {
    for (const auto& c : conditions)
      if (c.verdict != design::Verdict::Holds) return false;
    return true;
  }
};

nlohmann::json to_json(const VerifyReport& r);

/// Build a report entry from a check result over named coordinates.
template <int N>
ConditionReport make_report(std::string id, std::string eq, std::string statement,
                            const design::CheckResult<N>& res, const std::vector<std::string>& names,
                            std::string meaning, std::string claim, bool claim_holds, std::string note = {}) {
  ConditionReport c;
  c.id = std::move(id);
  c.equation = std::move(eq);
  c.statement = std::move(statement);
  c.verdict = res.verdict;
  c.margin = res.worst_margin;
  c.margin_meaning = std::move(meaning);
  for (int i = 0; i < N; ++i) c.worst_point.emplace_back(names[static_cast<std::size_t>(i)], res.worst_point(i));
  c.evaluations = res.evaluations;
  c.thesis_claim = std::move(claim);
  c.agrees = (res.verdict == design::Verdict::Holds) == claim_holds;
  c.note = std::move(note);
  return c;
}

}  // namespace smc::cases
