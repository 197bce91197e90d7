// The keys of the super-twisting law (control/super_twisting.hpp) that a case
// offers next to its first-order law (docs/super-twisting.md): which law,
// the gains k1, k2 of every channel, and the bound L on |d'| the gains are
// designed for (Levant 1998's conditions, checked by smc verify).
#pragma once

#include <string>

#include <fmt/format.h>

#include "params.hpp"
#include "registry.hpp"
#include "smc/control/super_twisting.hpp"
#include "smc/design/certify.hpp"

namespace smc::cases {

struct SuperTwistingParams {
  std::string law = "first-order";
  double k1 = 0.0, k2 = 0.0, L = 0.0;
  bool on() const { return law == "super-twisting"; }
  template <class V>
  void visit(V& v) {
    constexpr Default D = Default::FromField;
    v.choice("controller.law", law, {"first-order", "super-twisting"},
             "first-order: the thesis's law with controller.switching | super-twisting: the second-order "
             "algorithm u_k = -k1 |sigma|^(1/2) sign(sigma) + v, v' = -k2 sign(sigma) per channel "
             "(docs/super-twisting.md; sim.mode = sampled)",
             D);
    v.number("controller.sta_k1", k1, "sqrt(unit of sigma)/s", "super-twisting k1 (Levant 1998)",
             nonnegative("a gain is >= 0"), D);
    v.number("controller.sta_k2", k2, "unit of sigma/s^2", "super-twisting k2 (Levant 1998)",
             nonnegative("a gain is >= 0"), D);
    v.number("controller.sta_L", L, "unit of sigma/s^2",
             "the bound on |d'|, the rate of the perturbation of sigma' the gains are designed for",
             nonnegative("a bound is >= 0"), D);
  }
  SuperTwisting<1> gains1() const {
    SuperTwisting<1> s;
    s.k1.setConstant(k1);
    s.k2.setConstant(k2);
    return s;
  }
  template <int M>
  SuperTwisting<M> gains() const {
    SuperTwisting<M> s;
    s.k1.setConstant(k1);
    s.k2.setConstant(k2);
    return s;
  }
  /// metrics.json: the gains and the margin of Levant's conditions
  /// (violations_of warns when it is not positive).
  void add_metrics(nlohmann::json& m) const {
    if (!on()) return;
    m["sta_k1"] = k1;
    m["sta_k2"] = k2;
    m["sta_gain_margin"] = super_twisting_gain_margin(k1, k2, L);
  }
  /// The law runs at samples only, with positive gains.
  void check(const Scenario& sc, bool sampled) const {
    if (!on()) return;
    if (!sampled)
      throw InputError(fmt::format("{}: controller.law = super-twisting needs sim.mode = sampled (its integrator v "
                                   "advances at each sample, as on the controller's processor)",
                                   sc.values.at("controller.law").where));
    for (const char* k : {"controller.sta_k1", "controller.sta_k2"})
      if (!(sc.number(k) > 0.0))
        throw InputError(fmt::format("{}: {} = {} must be > 0 for the super-twisting law (docs/super-twisting.md)",
                                     sc.values.count(k) ? sc.values.at(k).where : sc.source, k, sc.number(k)));
  }
  /// smc verify: Levant's conditions k2 > L, k1^2 >= 4L(k2+L)/(k2-L), declared
  /// once on any scalar (sampled and certified like every condition).
  design::ConditionSpec gain_condition(std::string channels) const {
    const double a1 = k1, a2 = k2, l = L;
    return design::fact(
        {"Super-twisting gains", "(ST), Levant 1998",
         fmt::format("k2 > L and k1^2 >= 4 L (k2 + L)/(k2 - L) for |d'| <= L = {} ({})", l, channels),
         "min(k2 - L, k1^2 - 4L(k2+L)/(k2-L))"},
        [a1, a2, l](const auto& zero) {
          using S = std::remove_cvref_t<decltype(zero)>;
          return super_twisting_gain_margin<S>(zero + a1, zero + a2, zero + l, a2 > l);  // control/super_twisting.hpp
        });
  }
  /// smc verify's rows of the law: the gains (above), and |d'| <= L along the
  /// scenario's run (metrics.json's perturbation_rate_max: the gains' assumption
  /// on this realisation, to the output grid's resolution).
  void add_conditions(VerifyReport& rep, const design::SamplingOptions& opt, const std::string& channels,
                      const CaseRun& run) const {
    if (!on()) return;
    rep.conditions.push_back(design::evaluate(design::shared_spec(gain_condition(channels)), opt, "", true));
    const auto& m = run.metrics;
    const double worst = m.contains("perturbation_rate_max") ? L - m["perturbation_rate_max"].get<double>() : NAN;
    rep.conditions.push_back(design::along_run(
        {"Super-twisting rate bound along the run", "(ST)",
         fmt::format("|d'| <= L = {} at every output row of the scenario's run, d of sigma' = w + d", L),
         "L - max |d'| over channels and rows"},
        worst, static_cast<long>(run.result.rows), "", true,
        run.result.ok() ? "d' by differences on the output grid (sim.output_dt)" : run.result.message));
  }
};

}  // namespace smc::cases
