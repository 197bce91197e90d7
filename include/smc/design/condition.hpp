// One checked condition of a theorem, as `smc verify` reports it: the
// equation number, the verdict, the worst margin found and where, and
// whether it agrees with what the thesis claims. design/ makes these (it
// owns the theorem conditions); cases add the thesis's claim and notes.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "smc/design/certify.hpp"
#include "smc/design/domain_check.hpp"

namespace smc::design {

struct Condition {
  std::string id;         // e.g. "Assumption 5.2"
  std::string equation;   // e.g. "(5.12)"
  std::string statement;  // what is checked
  Verdict verdict = Verdict::Unknown;
  double margin = 0.0;    // worst margin found (its meaning in `margin_meaning`)
  std::string margin_meaning;
  std::vector<std::pair<std::string, double>> worst_point;
  long evaluations = 0;
  std::string thesis_claim;  // what the thesis states (empty: the condition is not in the thesis)
  bool claim_holds = true;   // the thesis claims the condition holds
  bool agrees = true;        // our verdict agrees with the thesis's claim
  std::string note;
  /// The declared condition (design/certify.hpp), which `--certify` proves or
  /// refutes; null for a number of a simulated run or a fact of linear algebra.
  std::shared_ptr<const ConditionSpec> spec;
  std::string not_certifiable;  // why there is no spec (shown under --certify)
  CertifyResult certified;      // filled by --certify
  bool in_thesis() const { return !thesis_claim.empty(); }
};

/// Give a condition computed otherwise (a fact of linear algebra, say) the
/// declared form the certifier proves or refutes.
inline Condition& attach(Condition& c, ConditionSpec spec) {
  c.spec = std::make_shared<const ConditionSpec>(std::move(spec));
  return c;
}

/// A declared condition, shared by its report and the certifier.
inline std::shared_ptr<const ConditionSpec> shared_spec(ConditionSpec c) {
  return std::make_shared<const ConditionSpec>(std::move(c));
}

/// The sampled verdict of a declared condition, as a report: the claim of the
/// thesis (empty: not in the thesis) and whether it says the condition holds.
inline Condition evaluate(std::shared_ptr<const ConditionSpec> spec, SamplingOptions opt, std::string claim,
                          bool claim_holds, std::string note = {}) {
  const CheckResult<Eigen::Dynamic> res = sample(*spec, opt);
  Condition c;
  c.id = spec->id;
  c.equation = spec->equation;
  c.statement = spec->statement;
  c.verdict = res.verdict;
  c.margin = res.worst_margin;
  c.margin_meaning = spec->margin_meaning;
  if (spec->kind == ConditionKind::Supremum && std::isfinite(spec->bound))
    c.margin_meaning = fmt::format("(bound - {}) / bound, bound = {:.6g}", spec->margin_meaning, spec->bound);
  if (!res.detail.empty()) c.margin_meaning += "; " + res.detail;
  for (int i = 0; i < spec->domain.dims() && i < res.worst_point.size(); ++i)
    c.worst_point.emplace_back(spec->domain.names[static_cast<std::size_t>(i)], res.worst_point(i));
  c.evaluations = res.evaluations;
  c.thesis_claim = std::move(claim);
  c.claim_holds = claim_holds;
  c.agrees = (res.verdict == Verdict::Holds) == claim_holds;
  c.note = std::move(note);
  c.spec = std::move(spec);
  return c;
}

/// A condition along a simulated run (the reaching condition, (8.42), the
/// safety spacing (6.61)): its margin is a number of the run (`worst` over
/// its `rows` output rows, at the integrator's tolerances), not of a domain,
/// so the certifier does not apply. Holds where worst >= info.accept (a
/// tolerance <= 0), unknown where it is not finite.
inline Condition along_run(const ConditionInfo& info, double worst, long rows, std::string claim, bool claim_holds,
                           std::string note = {}) {
  Condition c;
  c.id = info.id;
  c.equation = info.equation;
  c.statement = info.statement;
  c.margin_meaning = info.margin_meaning;
  c.margin = worst;
  c.verdict = !std::isfinite(worst) ? Verdict::Unknown : (worst >= info.accept ? Verdict::Holds : Verdict::Fails);
  c.worst_point = {{"-", 0.0}};
  c.evaluations = rows;
  c.thesis_claim = std::move(claim);
  c.claim_holds = claim_holds;
  c.agrees = (c.verdict == Verdict::Holds) == claim_holds;
  c.note = std::move(note);
  c.not_certifiable = "a number of the simulated run (its accuracy is the integrator's, sim.rtol/atol), not of a domain";
  return c;
}

/// A condition from a check over a box with named coordinates.
template <int N>
Condition make_report(std::string id, std::string eq, std::string statement, const CheckResult<N>& res,
                      const std::vector<std::string>& names, std::string meaning, std::string claim, bool claim_holds,
                      std::string note = {}) {
  Condition c;
  c.id = std::move(id);
  c.equation = std::move(eq);
  c.statement = std::move(statement);
  c.verdict = res.verdict;
  c.margin = res.worst_margin;
  c.margin_meaning = std::move(meaning);
  for (int i = 0; i < N; ++i) c.worst_point.emplace_back(names[static_cast<std::size_t>(i)], res.worst_point(i));
  c.evaluations = res.evaluations;
  c.thesis_claim = std::move(claim);
  c.claim_holds = claim_holds;
  c.agrees = (res.verdict == Verdict::Holds) == claim_holds;
  c.note = std::move(note);
  return c;
}

/// The claim of the thesis for a condition and whether our verdict agrees with it.
inline Condition& claim(Condition& c, std::string thesis_claim, bool claim_holds, std::string note = {}) {
  c.thesis_claim = std::move(thesis_claim);
  c.claim_holds = claim_holds;
  c.agrees = (c.verdict == Verdict::Holds) == claim_holds;
  if (!note.empty()) c.note = std::move(note);
  return c;
}

}  // namespace smc::design
