// The cart-pole case, shared by its run (cases/cart_pole.cpp) and its
// conditions (cases/cart_pole_conditions.cpp): the parameters and the design.
#pragma once

#include <cmath>
#include <complex>

#include <fmt/format.h>

#include "registry.hpp"
#include "smc/control/grf_smc.hpp"
#include "smc/design/linear.hpp"
#include "smc/model/cart_pole.hpp"
#include "smc/model/domain.hpp"
#include "switching_from.hpp"

namespace smc::cases::cart_pole {

// the model, sigma (5.9) and the bounds (5.2)-(5.3): smc/model/cart_pole.hpp (the firmware runs them too)
using CartPoleSmc = GrfSmc<CartPole, CartPoleSigma, CartPoleDelta, CartPoleMu>;

/// Every key of a cart-pole scenario, with its unit and admissible values
/// (cases/params.hpp): the schema, the validation and the fields in one place.
struct CartPoleParams {
  SimParams sim;
  double l = 0, g = 0, p0 = 0, theta0 = 0, theta_dot0 = 0, v0 = 0;
  double pole[3] = {};
  double eta = 0, eps = 0;
  std::string switching;
  bool uncertain = false;
  double mu0 = 0, mu1 = 0, delta1 = 0, theta_max = 0, p_max = 0;
  double verify_p_max = 0, verify_theta_max = 0, verify_w_max = 0, verify_r_min = 0;
  template <class V>
  void visit(V& v) {
    const auto neg = [](const char* why) { return [why](double x) { return x < 0 ? std::string() : std::string(why); }; };
    sim.visit(v);
    v.number("plant.l", l, "m", "rod length", positive("the pendulum needs l > 0"));
    v.number("plant.g", g, "m/s^2", "gravity", positive("g > 0"));
    v.number("initial.p", p0, "m", "cart position p(0)");
    v.number("initial.theta", theta0, "rad", "angle theta(0) from upright");
    v.number("initial.theta_dot", theta_dot0, "rad/s", "theta'(0)");
    v.number("initial.v", v0, "m/s", "cart speed v(0)");
    for (int i = 0; i < 3; ++i)
      v.number(fmt::format("design.pole{}", i + 1), pole[i], "1/s", "pole of the sliding motion",
               neg("must be < 0 (a stable sliding motion)"));
    v.number("controller.eta", eta, "m/s^2", "reaching gain eta of (5.27)", positive("(5.32) needs eta > 0"));
    v.choice("controller.switching", switching, switching_choices(), "switching law");
    v.number("controller.eps", eps, "m/s", "boundary-layer width; the reaching test |sigma| <= eps", positive("eps > 0"));
    v.flag("uncertainty.enabled", uncertain, "realise Phi, Psi inside their bounds");
    v.number("uncertainty.mu0", mu0, "m/s^2", "mu = mu0 + mu1 |v| bounds the drive error |Phi|",
             nonnegative("a bound is >= 0"));
    v.number("uncertainty.mu1", mu1, "1/s", "see uncertainty.mu0", nonnegative("a bound is >= 0"));
    v.number("uncertainty.delta1", delta1, "m/s^2", "delta = delta1 |sin theta| bounds ||Psi||",
             nonnegative("a bound is >= 0"));
    v.number("domain.theta_max", theta_max, "rad", "the run stops when |theta| reaches it", positive("theta_max > 0"));
    v.number("domain.p_max", p_max, "m", "the run stops when |p| reaches it", positive("p_max > 0"));
    v.number("verify.p_max", verify_p_max, "m", "|p| range searched by smc verify", positive("p_max > 0"));
    v.number("verify.theta_max", verify_theta_max, "rad", "|theta| range searched by smc verify",
             positive("theta_max > 0"));
    v.number("verify.w_max", verify_w_max, "m/s", "|w| and |v| range searched by smc verify", positive("w_max > 0"));
    v.number("verify.r_min", verify_r_min, "1", "ball around 0 left out of the Lyapunov check", positive("r_min > 0"));
  }
};

/// The design of one scenario, callable without running anything.
struct Design {
  CartPole plant;
  CartPoleSmc ctl;
  Matd<3, 3> A11 = Matd<3, 3>::Zero();  // linearised x1' = A11 x1 + A12 v at 0
  Vecd<3> A12 = Vecd<3>::Zero();
  bool uncertain = false;
  BoxDomain<4, 2> domain;  // the domain of the run (model/domain.hpp): the exit event
};

inline Design design_of(const CartPoleParams& P) {
  Design d;
  d.plant.l = P.l;
  d.plant.g = P.g;
  const double l = d.plant.l, g = d.plant.g;
  d.A11 << 0, 0, 0, 0, 0, 1 / l, 0, g, 0;
  d.A12 << 1, -1 / l, 0;
  const auto K = design::place(d.A11, d.A12, {{P.pole[0], 0.0}, {P.pole[1], 0.0}, {P.pole[2], 0.0}});
  d.ctl.sigma.K = K.row(0).transpose();
  d.ctl.eta = Vecd<1>(P.eta);
  d.ctl.law.kind = switching_kind(P.switching);
  d.ctl.law.eps = Vecd<1>(P.eps);
  d.uncertain = P.uncertain;
  d.ctl.delta = CartPoleDelta{P.delta1};
  d.ctl.mu = CartPoleMu{P.mu0, P.mu1};
  const double theta_max = P.theta_max, p_max = P.p_max;
  d.domain.name = "cart-pole domain";
  d.domain.bounds = {Bound{1, -theta_max, theta_max, true, "(cart-pole domain) |theta| < domain.theta_max", "domain.theta_max"},
                     Bound{0, -p_max, p_max, true, "(cart-pole domain) |p| < domain.p_max", "domain.p_max"}};
  return d;
}

/// smc verify: the conditions of chapter 5 over the domain of the verify.* keys.
VerifyReport verify(const Scenario& sc);

}  // namespace smc::cases::cart_pole
