// Results of `smc verify`: each condition of a theorem with its equation
// number, verdict, worst margin and where, and whether it agrees with the thesis.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "smc/design/condition.hpp"

namespace smc::cases {

using ConditionReport = design::Condition;  // design/ makes them (design/condition.hpp)
using design::make_report;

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

}  // namespace smc::cases
