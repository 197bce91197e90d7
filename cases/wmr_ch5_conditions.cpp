// Chapter 5's conditions for smc verify, each declared once on any scalar
// (sampled, or certified by --certify) over the domain of the verify.* keys.
#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>

#include "smc/design/certify.hpp"
#include "smc/design/grf_checks.hpp"
#include "smc/design/involutivity.hpp"
#include "wmr_ch5_case.hpp"

namespace smc::cases::ch5 {
namespace {

template <class Curve>
VerifyReport verify_curve(const Scenario& sc, const Curve& curve) {
  const auto P = read_params<WmrCh5Params>(sc);
  check_alpha(sc, P);
  CurveReference<Curve> ref{curve};
  const double T = P.sim.T;
  check_reference_speed(sc, P, ref, T, 1e-3);
  const WmrGrfController ctl = make_controller(P);
  const WmrGrfSigma& sg = ctl.sigma;
  const double X1 = P.x1_max, X21 = P.x21_max, X22 = std::min(P.x22_max, kPi);
  const double Vm = P.V_m, alpha = P.alpha;
  design::SamplingOptions opt = sampling_options(sc);
  opt.quasi_random = std::max(1L, static_cast<long>(std::min(P.samples,
                                                             static_cast<double>(sc.limits.max_verify_samples)) *
                                                    std::clamp(sc.limits.verify_effort, 1e-4, 1.0)));
  auto model_at = [&](double t) {
    const CurvePoint cp = ref.at(t);
    return WmrGrfErrorSystem{cp.v, cp.omega};
  };
  VerifyReport rep;
  rep.domain = fmt::format("t in [0, {}], |x1| <= {}, |x21| <= {}, |x22| <= {:.4g}", T, X1, X21, X22);
  // G of (5.36) does not depend on t (nor on v_r, omega_r): conditions on G hold for every t once proved over x
  const WmrGrfErrorSystem m0 = model_at(0.0);
  const design::DomainBox dx = design::domain_box(design::Box<3>{Vecd<3>(-X1, -X21, -X22), Vecd<3>(X1, X21, X22)},
                                                  {"x1", "x21", "x22"}, {"m", "m", "rad"});
  const design::DomainBox dx1 = design::domain_box(design::Box<1>{Vecd<1>(-X1), Vecd<1>(X1)}, {"x1"}, {"m"});
  const design::DomainBox dtx1 =
      design::domain_box(design::Box<2>{Vecd<2>(0.0, -X1), Vecd<2>(T, X1)}, {"t", "x1"}, {"s", "m"});
  // S in closed form: sigma = 0 iff x21 = 0 and x22 = -a(x1), a(x1) = x1/(k2 sqrt(c + x1^2)) ((5.45), k1 != 0)
  const double k2 = sg.k2, cc = sg.c;
  const auto a_of = [k2, cc](const auto& x1) {
    using S = std::remove_cvref_t<decltype(x1)>;
    using std::sqrt;
    return S(x1 / (k2 * sqrt(S(cc + square(x1)))));
  };
  const auto on_S = [a_of](const auto& x1v) {
    using S = typename std::remove_cvref_t<decltype(x1v)>::Scalar;
    return Vec<S, 2>(S(0.0), S(-a_of(x1v(0))));
  };
  using design::shared_spec;
  design::SamplingOptions nonstrict = opt;  // the non-strict conditions: margin 0 where they hold with equality
  nonstrict.accept = -1e-12;
  nonstrict.reject = -1e-12;

  // Definition 5.1 (5.11) on S
  rep.conditions.push_back(design::evaluate(
      shared_spec(design::regular_form_spec<3, 2>(
          {"Definition 5.1", "(5.11)", "G1(x) = 0 on S, S in closed form: x21 = 0, x22 = -x1/(k2 sqrt(c + x1^2))",
           "-sum |G1 entries| on S (0 = holds)"},
          dx1, m0, on_S)),
      nonstrict, "holds: on S, x21 = 0 so G1 = [0, -x21] = 0", true));
  // Lemma 5.1 (5.18)
  rep.conditions.push_back(design::evaluate(
      shared_spec(design::gain_dominates_slope<3, 2>(
          {"Lemma 5.1", "(5.18)",
           "k_i >= eps + sum_j sup |d phi_i/d x2_j| (the Jacobian in x2 the proof (5.19)-(5.20) uses), eps -> 0+",
           "min_i (k_i - sum_j sup|d phi_i/d x2_j|)"},
          dx, sg.K(), [sg](const auto& x) { return sg.phi(x); })),
      opt, "the design k1 = k2 = 1 is used with Lemma 5.1 (section 5.5.2; (5.45) itself asks k2 > 1)", true,
      "sufficient condition only: sigma = 0 gives x21 = 0, x22 = -x1/(k2 sqrt(c + x1^2)) explicitly, so g exists "
      "(Definition 5.1's S) even where (5.18) fails"));
  // Assumption 5.2
  rep.conditions.push_back(design::evaluate(
      shared_spec(design::input_gain_nonsingular_spec<3, 2>(
          {"Assumption 5.2", "(5.12)", "Gamma_G(x) = (d sigma/dx) G(x) nonsingular (G of (5.36) is independent of t)",
           "smallest singular value of Gamma_G", 1e-8},
          dx, m0, sg)),
      opt, "holds: (5.48) is nonsingular when k2 >= 1", true));
  // the super-twisting law: its gains meet Levant's conditions for the declared L,
  // and |d'| <= L held along the scenario's run (relative degree one of sigma is
  // Assumption 5.2 above)
  if (P.sta.on())
    P.sta.add_conditions(rep, opt, "sigma1 and sigma2 of (5.45), decoupled by Gamma_G^{-1}", run_scenario(sc));
  // Theorem 5.1 (5.25) with w of (5.55), positive and nondecreasing:
  // w = s (V_m - sqrt(alpha) s) r, s = sin(a(r)): the factored form of (5.55), tight on intervals
  {
    const design::DomainBox dr =
        design::domain_box(design::Box<1>{Vecd<1>(1e-3), Vecd<1>(P.r_max)}, {"r"}, {"1"});
    const auto w = [a_of, Vm, alpha](const auto& rv) {
      using S = typename std::remove_cvref_t<decltype(rv)>::Scalar;
      using std::sin;
      const S s = sin(a_of(rv(0)));
      return S(s * (Vm - std::sqrt(alpha) * s) * rv(0));
    };
    rep.conditions.push_back(design::evaluate(
        shared_spec(design::reaching_weight_positive_spec({"Theorem 5.1", "(5.25)", "w(r) > 0 on [1e-3, r_max], w of (5.55)", "w(r)"},
                                           dr, w)),
        opt, "holds: w of (5.55) is positive definite", true));
    rep.conditions.push_back(design::evaluate(
        shared_spec(design::reaching_weight_nondecreasing_spec(
            {"Theorem 5.1, w nondecreasing", "(5.25)", "dw/dr >= 0 on [1e-3, r_max], w of (5.55)", "dw/dr"}, dr, w)),
        nonstrict, "w of (5.55) is used as nondecreasing (class K) in Theorem 5.1", true));
  }
  // Assumption 5.3 (5.22) with V = x1^2/2 and varsigma_3 of (5.51), v_r(t) of the curve: on S,
  // F1^s = v_r(t) sin(x22) = -v_r(t) sin(a(x1)), so -varsigma_3 - x1 F1^s = -V_m sin(a(|x1|)) |x1| + x1 v_r sin(a(x1))
  // = |x1| sin(a(|x1|)) (v_r(t) - V_m) (a is odd): the factored form, whose sign intervals can decide
  rep.conditions.push_back(design::evaluate(
      shared_spec(design::inequality<2>(
          {"Assumption 5.3", "(5.22), (5.51)",
           "dV/dx1 F1^s(t, x1) <= -varsigma_3(|x1|) on S, V = x1^2/2, v_r(t) of the curve",
           "-varsigma_3 - dV/dx1 F1^s = |x1| sin(a(|x1|)) (v_r(t) - V_m)", 0.0, false},
          dtx1,
          [a_of, ref, Vm](const auto& z) {
            using S = typename std::remove_cvref_t<decltype(z)>::Scalar;
            using std::abs;
            using std::sin;
            const S ax = abs(z(1));
            return S(ax * sin(a_of(ax)) * (ref.speed(z(0)) - Vm));
          })),
      nonstrict, "holds (5.51)", true));
  // (5.24): gamma of (5.50) bounds delta on S
  {
    const double sa = std::sqrt(alpha);
    const WmrGrfDelta delta = ctl.delta;
    design::Condition c = design::evaluate(
        shared_spec(design::inequality<1>(
            {"Bound (5.24)", "(5.24), (5.50)", "delta(x)|_S <= gamma(x1): the mismatched bound on the surface",
             "gamma - delta on S", 0.0, false},
            dx1,
            [a_of, on_S, sa, delta, m0](const auto& x1v) {
              using S = typename std::remove_cvref_t<decltype(x1v)>::Scalar;
              using std::sin;
              const Vec<S, 2> x2 = on_S(x1v);
              const Vec<S, 3> x(x1v(0), x2(0), x2(1));
              const S s = sin(a_of(x1v(0)));
              return S(sa * s * s - delta(m0, 0.0, x));  // (5.50) minus (5.43)
            })),
        nonstrict, "holds (5.50)", true);
    c.not_certifiable =
        "an identity of the design, not a property of the domain: on S, x21 = 0, so delta of (5.43) is sqrt(alpha) "
        "sin^2(a(x1)), which is gamma of (5.50); the margin is 0 up to rounding everywhere, and interval arithmetic "
        "cannot prove a difference of two enclosures of the same number >= 0";
    rep.conditions.push_back(std::move(c));
  }
  // Classical regular form, section 3.2.4
  rep.conditions.push_back(design::evaluate(
      shared_spec(design::involutivity_condition({"Classical regular form (5.36)", "(3.48)-(3.52)",
                                                  "span{g1, g2} of G involutive (G is independent of t)",
                                                  "-|det [g1 g2 [g1, g2]]| (0 = involutive)"},
                                                 dx, m0, 0.0)),
      opt, "not involutive: the classical regular form does not exist (chapter 5 introduction)", false,
      "[g1, g2] = (1, 0, 0) is never in span{g1, g2}: no classical regular form, hence the generalised one"));
  return rep;
}

}  // namespace

VerifyReport verify(const Scenario& sc) {
  return with_curve(sc, [&](const auto& curve) { return verify_curve(sc, curve); });
}

}  // namespace smc::cases::ch5
