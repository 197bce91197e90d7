// The platoon's conditions for smc verify: Assumption 6.1, (6.15), Theorems
// 6.1 and 6.2 over the domain (6.72), each declared once on any scalar, and
// the safety spacing (6.61) along the run.
#include <cmath>

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include "platoon_case.hpp"
#include "smc/design/decentralised_checks.hpp"
#include "smc/design/domain_check.hpp"
#include "smc/design/search_box.hpp"

namespace smc::cases::platoon {

VerifyReport verify_platoon(const Scenario& sc) {
  PlatoonLoop L;
  Design D;
  build(sc, L, D);
  const auto P = read_params<PlatoonParams>(sc);
  const PlatoonPlant& pl = L.plant;
  if (pl.N != 6)
    throw InputError(fmt::format("{}: smc verify searches a fixed 12-dimensional domain: it needs platoon.vehicles = 6, not {}",
                                 sc.source, pl.N));
  VerifyReport rep;
  rep.domain = fmt::format("(6.72) on the sliding surface: |z_i2| = |x_i2| < {:g} m/s (domain.x2_max), z_i1 over one period "
                           "[-pi, pi] (the bounds are periodic in it)",
                           pl.p.x2_max);
  const design::SamplingOptions opt = sampling_options(sc);
  rep.conditions.push_back(design::controllability_condition("Assumption 6.1", "(6.65)", D.A, D.B));
  design::attach(rep.conditions.back(),
                 design::controllable_single_input({"Assumption 6.1", "(6.65)", "(A_i, B_i) controllable",
                                                    "|det [B_i, A_i B_i, A_i^2 B_i]| (0: not controllable)"},
                                                   D.A, D.B));
  design::claim(rep.conditions.back(), "holds (Assumption 6.1)", true);
  const design::MatrixXd A1 = D.Az.topLeftCorner(2, 2);
  std::vector<design::SlidingLyapunov> lyap;
  const double printedP11[6] = {1577.27, 369.08, 36.28, 2.05, 0.079, 0.016};
  for (int i = 0; i < 6; ++i) {
    const design::MatrixXd Q = P.Q[i] * design::MatrixXd::Identity(2, 2);
    lyap.push_back(design::sliding_lyapunov(A1, Q));
    const design::MatrixXd& Pm = lyap.back().P;
    design::Condition c = design::sliding_lyapunov_condition(fmt::format("Lyapunov (6.15), car {}", i + 1), lyap.back());
    design::attach(c, design::hurwitz({c.id, c.equation, "A_i1 Hurwitz: (6.15) has a unique solution P_i > 0 for Q_i > 0",
                                       "min(-trace, det) of A_i1 (Routh-Hurwitz; > 0: Hurwitz)"},
                                      A1));
    c.thesis_claim = fmt::format("printed P_{}(1,1) = {}", i + 1, printedP11[i]);
    c.agrees = std::abs(Pm(0, 0) - printedP11[i]) <= 0.01 * printedP11[i] + 0.001;
    if (!c.agrees) {
      const design::MatrixXd Pt = design::lyap(A1.transpose(), Q);
      c.note = fmt::format("the printed P_i solve the transposed equation A_i1 P + P A_i1^T = -Q_i (MATLAB's lyap(A, Q)): "
                           "that gives P(1,1) = {:.6g}, P(1,2) = {:.6g}",
                           Pt(0, 0), Pt(0, 1));
    }
    rep.conditions.push_back(c);
  }
  // The region: z = T x for x in D_i of (6.72); z_i1 and z_i3 are unbounded
  // there, and every bound is periodic in them (sin^2, cos^2 of z_i1, z_i3,
  // linear in norms the Lyapunov terms outgrow): one period [-pi, pi] each.
  const design::Box<3> z_i = design::fill_unbounded(design::image(pl.T, design::box_of(pl.p.domain())),
                                                    Vecd<3>(Vecd<3>::Constant(-kPi)), Vecd<3>(Vecd<3>::Constant(kPi)));
  std::vector<std::string> names;
  for (int i = 1; i <= 6; ++i) {
    names.push_back(fmt::format("z{}1", i));
    names.push_back(fmt::format("z{}2", i));
  }
  // Theorem 6.1 over z^a = (z_i1, z_i2), i = 1..6 (z_i3 = 0 on S); Gamma~_ij by (6.19)
  // from the model's own Xi_ii and the car ahead's Xi_i(i-1) (model/vehicle.hpp)
  const PlatoonBounds bounds = pl.bounds;
  auto t61 = std::make_shared<design::ConditionSpec>(design::interconnection_condition<Platoon, 12>(
      {"Theorem 6.1", "(6.25)", "M^T + M > 0 on the sliding surface over the domain", "lambda_min((M + M^T)/2)"},
      design::domain_box(design::stacked<2, 6>([&](int) { return design::Box<2>{z_i.lo.head<2>(), z_i.hi.head<2>()}; }),
                         names, {"m", "m/s"}),
      Platoon{pl.p, 6}, std::vector<Matd<3, 3>>(6, pl.T), lyap, [bounds](const auto& za) {
        // gamma_ij: the coefficient of ||z_j|| in the printed delta^a terms (target i, source j):
        // c cos^2 or c sin^2 of a component of z_j (0 on S for z_j3)
        using S = typename std::remove_cvref_t<decltype(za)>::Scalar;
        Mat<S, 6, 6> g = Mat<S, 6, 6>::Zero();
        for (std::size_t i = 0; i < 6; ++i)
          bounds.for_each_term_to(i, [&](const BoundTerm& t) {
            if (t.b_part) return;
            using std::cos;
            using std::sin;
            const S zk = t.k1 < 2 ? S(za(2 * t.source + t.k1)) : S(0.0);
            const S f = t.shape == BoundTerm::Shape::CosSqNorm ? S(square(cos(zk))) : S(square(sin(zk)));
            g(t.target, t.source) += t.c * f;
          });
        return g;
      }));
  rep.conditions.push_back(design::evaluate(t61, opt, "holds in T(D_1 x ... x D_6) (section 6.5.2)", true,
                                            "Gamma~ by the mean-value form (6.19); gamma_ij from the printed delta^a bounds "
                                            "(Lemma 6.1)"));
  // Theorem 6.2 (6.29) over z = T x, x in D
  std::vector<std::string> names3;
  for (int i = 1; i <= 6; ++i)
    for (int k = 1; k <= 3; ++k) names3.push_back(fmt::format("z{}{}", i, k));
  auto t62 = std::make_shared<design::ConditionSpec>(design::reaching_dominance_condition<3, 18>(
      {"Theorem 6.2", "(6.29)", "sum_i zeta_i(z_i) > sum_i nu_i(z) (nu_2 of the printed delta_2^b)", "sum zeta - sum nu"},
      design::domain_box(design::stacked<3, 6>([&](int) { return z_i; }), names3, {"m", "m/s", "kN"}), L.controller.laws,
      [bounds](const auto& zz) {
        using S = typename std::remove_cvref_t<decltype(zz)>::Scalar;
        Vec<S, 3> z[6];
        for (int i = 0; i < 6; ++i) z[i] = zz.template segment<3>(3 * i);
        S nu = S(0.0);
        for (std::size_t i = 0; i < 6; ++i) nu += bounds.nu(i, z);  // model/vehicle.hpp
        return nu;
      }));
  rep.conditions.push_back(design::evaluate(t62, opt, "satisfied (\"(8.35)\" in the text means (6.29))", true,
                                            "z_i1, z_i3 over one period: nu_2 depends on them through sin^2 only; it is "
                                            "linear in ||z_1||, ||z_3||, which the zeta_i outgrow"));
  // The safety spacing (6.61) along the thesis's run: every gap at least the
  // safe distance xi_d0 + beta v_i (the platoon's purpose; not a condition of
  // Theorems 6.1-6.2, which only bound the error x_i1 = gap - safe distance)
  {
    const CaseRun run = run_scenario(sc);
    rep.conditions.push_back(design::along_run(
        {"Safety spacing (6.61) along the run", "(6.61)",
         "gap_i(t) >= xi_d0 + beta v_i(t) for every vehicle at every output row of the scenario's run",
         "min over vehicles and time of gap - safe distance, m"},
        run.metrics.value("min_spacing_margin", NAN), static_cast<long>(run.result.rows),
        "the platoon keeps a safe spacing (section 6.5.2, Fig. 6.6)", true,
        run.result.ok() ? "x_i1 = gap - safe distance starts negative for some cars (the initial errors of the "
                          "scenario) and the sliding mode drives it to 0 from below"
                        : run.result.message));
    P.sta.add_conditions(rep, opt, "sigma_i = z_i3 of each vehicle, one channel each", run);
  }
  return rep;
}

}  // namespace smc::cases::platoon
