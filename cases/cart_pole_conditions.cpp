// The cart-pole's conditions for smc verify (Definition 5.1, Assumption 5.2,
// Lemma 5.1, the sliding motion's Lyapunov function), each declared once on
// any scalar (sampled, or certified by --certify).
#include <cmath>
#include <type_traits>

#include <fmt/format.h>

#include "cart_pole_case.hpp"
#include "smc/design/certify.hpp"
#include "smc/design/grf_checks.hpp"

namespace smc::cases::cart_pole {

VerifyReport verify(const Scenario& sc) {
  const auto par = read_params<CartPoleParams>(sc);
  const Design d = design_of(par);
  const double th = par.verify_theta_max, pm = par.verify_p_max, wm = par.verify_w_max;
  const double rmin = par.verify_r_min;
  const design::SamplingOptions opt = sampling_options(sc);
  VerifyReport rep;
  rep.domain = fmt::format("|p| < {}, |theta| < {}, |w| < {} (and |v| < {} off the surface)", pm, th, wm, wm);
  const Vecd<3> x1lo(-pm, -th, -wm), x1hi(pm, th, wm);
  {  // Definition 5.1 (5.11): G1 = 0 on S, S: x2 = v = -K x1 (x1 = (p, theta, w)); the cart-pole is time-invariant
    const Vecd<3> K = d.ctl.sigma.K;
    rep.conditions.push_back(design::evaluate(
        design::shared_spec(design::regular_form_spec<4, 1>(
            {"Definition 5.1", "(5.11)", "G1(x) = 0 on S: the generalised regular form", "-sum |G1 entries| on S (0 = holds)"},
            design::domain_box(design::Box<3>{x1lo, x1hi}, {"p", "theta", "w"}, {"m", "rad", "m/s"}), d.plant,
            [K](const auto& x1) {
              using S = typename std::remove_cvref_t<decltype(x1)>::Scalar;
              return Vec<S, 1>(S(-(K(0) * x1(0) + K(1) * x1(1) + K(2) * x1(2))));
            })),
        opt, "", true, "G1 = 0 by the choice of w (not a condition of the thesis: cart-pole is not in it)"));
  }
  // the cart-pole is time-invariant: Assumption 5.2 over x holds for every t
  rep.conditions.push_back(design::evaluate(
      design::shared_spec(design::input_gain_nonsingular_spec<4, 1>(
          {"Assumption 5.2", "(5.12)", "Gamma_G = (d sigma/dx) G nonsingular", "smallest singular value of Gamma_G",
           1e-8},
          design::domain_box(design::Box<4>{Vecd<4>(-pm, -th, -wm, -wm), Vecd<4>(pm, th, wm, wm)},
                             {"p", "theta", "w", "v"}, {"m", "rad", "m/s", "m/s"}),
          d.plant, d.ctl.sigma)),
      opt, "", true));
  {
    // (5.28)-(5.32): with the worst Phi, Psi inside the bounds, sigma sigma' <= -eta |sigma|
    // for the ideal law (a boundary layer keeps it only outside |sigma| <= eps)
    CartPoleSmc ideal = d.ctl;
    ideal.law.kind = SwitchingKind::UnitVector;
    design::SamplingOptions o = opt;
    o.accept = -1e-9;
    o.reject = -1e-9;
    const auto res = design::check_over_box<5>(
        [&](const Vecd<5>& z) {
          const Vecd<4> x = z.tail<4>();
          const auto r = ideal.compute(d.plant, z(0), x);
          if (r.status != ControlStatus::Ok) return std::nan("");
          if (r.sigma.norm() == 0.0) return 1.0;  // on S the condition says nothing
          const double worst = spectral_norm(r.Gamma_G) * d.ctl.mu(d.plant, z(0), x) +
                               spectral_norm(r.J) * d.ctl.delta(d.plant, z(0), x);
          const double sdot = (r.Gamma_F + r.Gamma_G * r.u)(0);
          const double s = r.sigma(0);
          return -(s * sdot + worst * std::abs(s)) / std::abs(s) - ideal.eta(0) * (1.0 - 1e-12);
        },
        design::Box<5>{Vecd<5>(0, -pm, -th, -wm, -wm), Vecd<5>(1, pm, th, wm, wm)}, o);
    rep.conditions.push_back(make_report(
        "Reaching (5.32)", "(5.28)-(5.32)", "sigma^T sigma' <= -eta ||sigma|| for every Phi, Psi inside the bounds", res,
        {"t", "p", "theta", "w", "v"}, "-(sigma sigma' + worst)/|sigma| - eta (ideal law)", "", true,
        "checked for the ideal (unit-vector) law; a boundary layer keeps it outside |sigma| <= eps"));
    rep.conditions.back().not_certifiable =
        "an identity of the law, not a property of the domain: with the ideal law, sigma sigma' = -(robust gain + eta) "
        "|sigma| + sigma (Gamma_G Phi + J Psi) and the robust gain is ||J|| delta + ||Gamma_G|| mu (5.28)-(5.31), so "
        "the margin is 0 up to rounding wherever Gamma_G is nonsingular, which Assumption 5.2 certifies";
  }
  {
    // the sliding motion on S: x1' = f1(x1, v = -K x1); V = x1^T P x1 with
    // A_cl^T P + P A_cl = -I must decrease on the domain (outside a small ball)
    const Matd<3, 3> Acl = d.A11 - d.A12 * d.ctl.sigma.K.transpose();
    const Matd<3, 3> P = design::lyap(Acl, Matd<3, 3>::Identity());
    design::ConditionSpec spec = design::inequality_centred<3>(
        {"Sliding motion", "(5.25)-style", "V = x1^T P x1 decreases on S outside ||x1|| < r_min", "-V'/||x1||^2", 1e-12},
        design::domain_box(design::Box<3>{x1lo, x1hi}, {"p", "theta", "w"}, {"m", "rad", "m/s"}),
        [plant = d.plant, K = Vecd<3>(d.ctl.sigma.K), P](const auto& x1) {
          using S = typename std::remove_cvref_t<decltype(x1)>::Scalar;
          const S v = -(K(0) * x1(0) + K(1) * x1(1) + K(2) * x1(2));
          const Vec<S, 4> x(x1(0), x1(1), x1(2), v);
          const Vec<S, 4> f = plant.F(0.0, x);
          const Vec<S, 3> dx1 = f.template head<3>();
          const Vec<S, 3> Pd = P.template cast<S>() * dx1;
          const S n2 = square(x1(0)) + square(x1(1)) + square(x1(2));
          return S(-2.0 * (x1(0) * Pd(0) + x1(1) * Pd(1) + x1(2) * Pd(2)) / n2);
        });
    design::restrict_to<3>(spec, [rmin](const auto& x1) {  // the ball ||x1|| < r_min is left out
      using S = typename std::remove_cvref_t<decltype(x1)>::Scalar;
      return S(square(x1(0)) + square(x1(1)) + square(x1(2)) - rmin * rmin);
    });
    design::SamplingOptions o = opt;
    o.reject = 0.0;
    rep.conditions.push_back(design::evaluate(
        design::shared_spec(std::move(spec)), o, "", true,
        fmt::format("outside ||x1|| < {}; the linear design does not promise the whole domain", rmin)));
  }
  return rep;
}

}  // namespace smc::cases::cart_pole
