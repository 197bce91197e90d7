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
  /// After `certify_report`: every declared condition proved (a supremum
  /// enclosed) and every other one holding.
  bool certified = false;
  double certify_seconds = 0.0;
  bool all_proved() const {
    for (const auto& c : conditions) {
      if (!c.spec || c.spec->kind == design::ConditionKind::Supremum) {
        if (c.verdict != design::Verdict::Holds) return false;
      } else if (c.certified.verdict != design::Certified::Proved) {
        return false;
      }
    }
    return true;
  }
  /// The exit status's verdict: all_proved() under --certify, else all_hold().
  bool passed() const { return certified ? all_proved() : all_hold(); }
};

/// Certify every declared condition of the report (`budget_seconds` for the
/// whole report, shared out over the conditions in turn; the time one leaves
/// unused goes to the next).
/// `only`: certify just these conditions (by index; the others keep their
/// certified verdict as it was), as `smc tune` does with the ones it names.
void certify_report(VerifyReport& r, double budget_seconds, int threads, const std::vector<std::size_t>* only = nullptr);

nlohmann::json to_json(const VerifyReport& r);

}  // namespace smc::cases
