// Chapter 4's conditions for smc verify over |x_e|, |y_e|, |theta_e| within
// Omega (4.8), each declared once on any scalar (sampled, or certified).
#include <cmath>

#include <fmt/format.h>

#include "smc/core/norms.hpp"
#include "smc/design/involutivity.hpp"
#include "wmr_ch4_case.hpp"

namespace smc::cases::ch4 {

VerifyReport verify_ch4(const Scenario& sc) {
  const auto P = read_params<WmrCh4Params>(sc);
  const double c1 = P.c1, vr = P.v_r, wr = P.omega_r;
  const double s = vr >= 0 ? 1.0 : -1.0;
  const WmrCh4Sigma sigma{c1, s};
  const WmrErrorSystem sys{vr, wr};
  VerifyReport rep;
  rep.domain = fmt::format("|x_e| <= {:g}, |y_e| <= {:g}, |theta_e| <= {:.6g}, inside Omega (4.8); |y_e| <= {:g} for (4.13)",
                           P.xe_max, P.ye_max, P.thetae_max, P.ye_max_sliding);
  design::SamplingOptions opt = sampling_options(sc);
  const Vecd<3> hi(P.xe_max, P.ye_max, P.thetae_max);
  const design::DomainBox dom =
      design::domain_box(design::Box<3>{Vecd<3>(-hi), hi}, {"x_e", "y_e", "theta_e"}, {"m", "m", "rad"});
  {  // Lambda = J G nonsingular in Omega (4.8), shrunk by 0.01: Omega is open and Lambda singular on its boundary
    design::ConditionSpec spec = design::nonsingular<3>(
        {"Lambda of (4.14)", "(4.14), (4.8)", "Lambda = J_n G invertible in Omega (shrunk by 0.01: margin of (4.8) > 0.01)",
         "smallest singular value of Lambda", 1e-8},
        dom, [sigma, sys](const auto& x) {
          using S = typename std::remove_cvref_t<decltype(x)>::Scalar;
          const Mat<S, 2, 3> J = jacobian<3>([&](const auto& xa) { return sigma(xa); }, x);
          return Mat<S, 2, 2>(J * sys.G(0.0, x));
        });
    design::restrict_to<3>(spec, [c1, s](const auto& x) {  // (4.8) margin - 0.01
      using S = typename std::remove_cvref_t<decltype(x)>::Scalar;
      const S b = c1 * (1.0 + square(x(1)));
      return S((s > 0.0 ? S(x(0) + b) : S(b - x(0))) - 0.01);
    });
    rep.conditions.push_back(design::evaluate(design::shared_spec(std::move(spec)), opt,
                                              "holds: Lambda is invertible for q_e in Omega", true,
                                              "sigma_min -> 0 on the boundary x_e = -c1 (1 + y_e^2) of Omega"));
  }
  {  // (4.13): the sliding motion (4.11) decreases V = y_e^2/2: -V'/y_e^2 = (|v_r|/c1) sinc(u) atan(y_e)/y_e,
     // u = s atan(y_e)/c1 (> 0 where sinc(u) > 0: |u| < pi), with its limit |v_r|/c1 at y_e = 0
    const design::DomainBox d1 = design::domain_box(design::Box<1>{Vecd<1>(-P.ye_max_sliding), Vecd<1>(P.ye_max_sliding)},
                                                    {"y_e"}, {"m"});
    auto spec = design::shared_spec(design::inequality<1>(
        {"Sliding motion (4.11)", "(4.13)", "V' = v_r sin(-atan(y_e)/c1) y_e < 0 for y_e != 0", "-V'/y_e^2"}, d1,
        [vr, s, c1](const auto& y) {
          using S = typename std::remove_cvref_t<decltype(y)>::Scalar;
          using std::atan;
          const S u = S(s * atan(y(0))) / c1;
          return S(sinc(u) * atanc(y(0)) * (s * vr / c1));
        }));
    design::SamplingOptions o = opt;
    o.reject = -1e-12;
    rep.conditions.push_back(design::evaluate(spec, o, "holds: V' negative definite", true,
                                              "the printed (4.13) has a sign slip (errata)"));
  }
  // classical regular form of (4.7)
  rep.conditions.push_back(design::evaluate(
      design::shared_spec(design::involutivity_condition({"Classical regular form (4.7)", "(3.48)-(3.52)",
                                                          "span{g1, g2} of G in (4.7) involutive",
                                                          "-|det [g1 g2 [g1, g2]]| (0 = involutive)"},
                                                         dom, sys, 0.0)),
      opt, "not involutive: no global diffeomorphism to the regular form (chapter 5 introduction)", false,
      "[g1, g2] = (0, 1, 0) is never in span{g1, g2}"));
  return rep;
}

}  // namespace smc::cases::ch4
