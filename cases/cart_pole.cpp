// A system that is not in the thesis, added as one file plus one scenario
// (docs/adding-a-system.md walks through it): an inverted pendulum on a cart
// whose drive takes an acceleration command, under the GRF SMC (5.27).
//
// Plant (point mass at the end of a massless rod of length l, theta = 0 up):
//   p'' = u + Phi,   l theta'' = g sin(theta) - cos(theta) p'' + l Psi_w,
// Phi the drive's acceleration error (matched), Psi_w a disturbance torque
// per unit inertia (mismatched). In x = (p, theta, w, v) with v = p' and
// w = l theta' + cos(theta) v, the input enters v' only:
//   p' = v,  theta' = (w - cos(theta) v)/l,  w' = g sin(theta) - sin(theta) theta' v (+ l Psi_w),  v' = u + Phi
// which is (5.1) with G = (0, 0, 0, 1): G1 = 0 everywhere (Definition 5.1).
// Sliding function sigma = v + K (p, theta, w), K placing the poles of the
// linearised reduced system x1' = A11 x1 + A12 v (as chapter 6 designs it).
#include <cmath>
#include <complex>
#include <memory>
#include <type_traits>

#include <fmt/format.h>

#include "sweep.hpp"
#include "cart_pole_case.hpp"
#include "smc/model/cart_pole.hpp"
#include "smc/model/domain.hpp"
#include "smc/sim/domain_exit.hpp"
#include "smc/sim/feedback_loop.hpp"
#include "smc/sim/grf_law.hpp"
#include "switching_from.hpp"
#include "smc/control/grf_smc.hpp"
#include "smc/design/linear.hpp"

namespace smc::cases {
namespace cart_pole {
namespace {

/// The plant part of the loop: the cart-pole (5.1) with the realisations
/// Phi = 0.9 mu sin 3t, Psi_w = 0.9 delta cos 2t / l (strictly inside the
/// bounds), and the domain of the run.
struct CartPolePlant {
  static constexpr int nx = 4, nu = 1;
  CartPole model;
  CartPoleDelta delta;
  CartPoleMu mu;
  bool uncertain = false;
  BoxDomain<4, 2> domain;
  /// A sweep's sample (docs/sweeps.md): Phi = mu W_1(t), Psi_w = delta W_2(t)/l,
  /// W_k random waves bounded by 1 with frequencies around the thesis's 2-3 rad/s.
  bool drawn = false;
  std::array<RandomWave, 2> W{};
  template <class S = double>
  struct Realisation {
    S Phi = S(0.0), Psi_w = S(0.0), delta = S(0.0), mu = S(0.0);
  };
  template <class S>
  Realisation<S> realise(double t, const Vec<S, 4>& x) const {
    Realisation<S> e;
    e.delta = delta(model, t, x);
    e.mu = mu(model, t, x);
    if (uncertain && drawn) {
      e.Phi = e.mu * W[0](t);
      e.Psi_w = e.delta * W[1](t) / model.l;
    } else if (uncertain) {
      e.Phi = 0.9 * e.mu * std::sin(3.0 * t);
      e.Psi_w = 0.9 * e.delta * std::cos(2.0 * t) / model.l;
    }
    return e;
  }
  /// On any scalar: the stiff solver differentiates the loop through it.
  template <class S>
  void derivative(double t, const S* s, const S* u, S* ds) const {
    const Vec<S, 4> x(s[0], s[1], s[2], s[3]);
    const Realisation<S> e = realise(t, x);
    Vec<S, 4> dx = model.F(t, x) + model.G(t, x) * (u[0] + e.Phi);  // (5.1)
    dx(2) += model.l * e.Psi_w;                                     // Psi = (0, 0, l Psi_w, 0)
    for (int k = 0; k < 4; ++k) ds[k] = dx(k);
  }
  sim::LoopStatus check(double, const double* s) const {
    return sim::domain_status(domain, Vecd<4>(s[0], s[1], s[2], s[3]));
  }
};
using CartPoleLaw = sim::GrfLaw<CartPoleSmc, CartPole>;  // (5.27), reaching test |sigma| <= eps

/// Every column of trajectory.csv, declared once: name, unit, meaning and
/// value (the loop records them, metrics.json documents them).
using CartPoleRow = sim::SignalRow<CartPolePlant, CartPoleLaw>;
const sim::SignalList<CartPolePlant, CartPoleLaw>& cart_pole_signals() {
  static const sim::SignalList<CartPolePlant, CartPoleLaw> s = {
      {"t", "s", "time", [](const CartPoleRow& r) { return r.t; }},
      {"p", "m", "cart position p", [](const CartPoleRow& r) { return r.x[0]; }},
      {"theta", "rad", "pendulum angle theta, 0 upright", [](const CartPoleRow& r) { return r.x[1]; }},
      {"w", "m/s", "w = l theta' + cos(theta) v, the third state", [](const CartPoleRow& r) { return r.x[2]; }},
      {"v", "m/s", "cart velocity v = p'", [](const CartPoleRow& r) { return r.x[3]; }},
      {"theta_dot", "rad/s", "pendulum rate theta' = (w - cos(theta) v)/l",
       [](const CartPoleRow& r) { return (r.x[2] - std::cos(r.x[1]) * r.x[3]) / r.plant.model.l; }},
      {"u", "m/s^2", "acceleration command u of the SMC (5.27)", [](const CartPoleRow& r) { return r.u[0]; }},
      {"sigma", "m/s", "sliding function sigma = v + K (p, theta, w) (5.9); K's entries carry 1/s, m/(s rad), 1",
       [](const CartPoleRow& r) { return r.law.ctl.sigma(r.state<4>())(0); }},
      {"Phi", "m/s^2", "matched uncertainty Phi: the drive's acceleration error",
       [](const CartPoleRow& r) { return r.plant.realise(r.t, r.state<4>()).Phi; }},
      {"Psi_w", "rad/s^2", "mismatched uncertainty Psi_w: disturbance torque per unit inertia",
       [](const CartPoleRow& r) { return r.plant.realise(r.t, r.state<4>()).Psi_w; }},
      {"mu", "m/s^2", "bound mu on |Phi| (5.3)",
       [](const CartPoleRow& r) { return r.plant.realise(r.t, r.state<4>()).mu; }},
      {"delta", "m/s^2", "bound delta on ||Psi|| = l |Psi_w| (5.2)",
       [](const CartPoleRow& r) { return r.plant.realise(r.t, r.state<4>()).delta; }},
  };
  return s;
}
using CartPoleLoop = sim::FeedbackLoop<CartPolePlant, CartPoleLaw, sim::DeclaredSignals<CartPolePlant, CartPoleLaw>>;

CaseRun run(const Scenario& sc, const Progress& progress) {
  sim::SimConfig cfg = sim_config(sc);
  cfg.progress = progress;
  const auto P = read_params<CartPoleParams>(sc);
  CartPoleLoop loop;
  loop.signals.list = &cart_pole_signals();
  const Design d = design_of(P);
  loop.plant = CartPolePlant{d.plant, d.ctl.delta, d.ctl.mu, d.uncertain, d.domain};
  if (auto rs = realisation_stream(sc)) {
    loop.plant.drawn = true;
    for (auto& w : loop.plant.W) w = rs->wave(1.0, 6.0);
  }
  loop.controller = CartPoleLaw{d.ctl, d.plant, P.eps};
  loop.sampled = cfg.mode == sim::Mode::Sampled;
  // for the firmware's replay (smc export)
  loop.controller.tape = state_tape_for(sc, cfg, loop.columns().size(), "cart-pole-grf", {"p", "theta", "w", "v"}, {"u"});
  const double th0 = P.theta0, v0 = P.v0;
  const CartPoleLoop::State x0 = {P.p0, th0, d.plant.l * P.theta_dot0 + std::cos(th0) * v0, v0};
  CaseRun r;
  r.result = sim::simulate(loop, x0, cfg);
  r.tape = loop.controller.tape;
  const double sigma0 = std::abs(d.ctl.sigma(Vecd<4>(x0[0], x0[1], x0[2], x0[3]))(0));
  auto& m = r.metrics;
  m["K"] = {d.ctl.sigma.K(0), d.ctl.sigma.K(1), d.ctl.sigma.K(2)};
  m["sigma0_norm"] = sigma0;
  m["reaching_bound"] = sigma0 / d.ctl.eta(0);  // ||sigma(0)||/eta (5.32)
  m["in_domain"] = r.result.reason != sim::StopReason::LeftDomain;
  if (r.result.rows) {
    add_max_abs_u(m, r.result, {"u"});
    m["max_abs_theta"] = max_abs(r.result, {"theta"});
    // the realisation respects its bounds along the run: |Phi| <= mu, ||Psi|| = l |Psi_w| <= delta
    double worst = -INFINITY;
    const auto& res = r.result;
    for (std::size_t k = 0; k < res.rows; ++k) {
      worst = std::max(worst, std::abs(res.at(k, res.column("Phi"))) - res.at(k, res.column("mu")));
      worst = std::max(worst, d.plant.l * std::abs(res.at(k, res.column("Psi_w"))) - res.at(k, res.column("delta")));
    }
    m["realisation_excess_over_bounds"] = worst;
  }
  return r;
}

}  // namespace
}  // namespace cart_pole

using namespace cart_pole;

SystemDef cart_pole_system() {
  SystemDef d;
  d.name = "cart-pole";
  d.columns = columns_of(cart_pole_signals());

  d.params = schema_of<CartPoleParams>();
  d.error_columns = {"p", "theta", "w", "v"};  // final_state_norm
  d.initial_set = {{"initial.p", -0.2, 0.2}, {"initial.theta", -0.1, 0.1}, {"initial.theta_dot", -0.2, 0.2},
                   {"initial.v", -0.2, 0.2}};  // |theta| <= 0.3 < theta_max = 0.6
  d.random_realisation = true;
  d.run = run;
  d.verify = verify;
  d.firmware = FirmwareLaw{"cart_pole.hpp", [](const Scenario& sc) {  // firmware/laws/cart_pole.hpp reads these
    const auto P = read_params<CartPoleParams>(sc);
    const Design des = design_of(P);
    std::string h = fw_number("l", P.l, "plant.l, m") + fw_number("g", P.g, "plant.g, m/s^2");
    for (int i = 0; i < 3; ++i)
      h += fw_number(fmt::format("K{}", i + 1), des.ctl.sigma.K(i), "sigma = v + K (p, theta, w) (5.9), placed");
    h += fw_number("eta", P.eta, "controller.eta") + fw_number("eps", P.eps, "controller.eps") +
         fw_switching(P.switching) + fw_number("mu0", P.mu0, "uncertainty.mu0") +
         fw_number("mu1", P.mu1, "uncertainty.mu1") + fw_number("delta1", P.delta1, "uncertainty.delta1");
    return h;
  }};
  d.figures = {
      {"cart_pole_states.png", "pendulum on a cart under the GRF SMC (5.27)",
       {{{"p"}, "cart position p (m)"}, {{"theta"}, "angle theta (rad)"}, {{"u"}, "acceleration command u (m/s^2)"}}},
      {"cart_pole_sliding.png", "sliding variable and uncertainties",
       {{{"sigma"}, "$\\sigma$ (m/s)"},
        {{"Phi", "mu"}, "$\\Phi$ and its bound $\\mu$ (m/s$^2$)", "t", "t (s)", {"$\\Phi$", "$\\mu$"}, {"-", "--"}}}},
      {"cart_pole_phase.png", "the pendulum's phase portrait",
       {{{"theta_dot"}, "$\\dot\\theta$ (rad/s)", "theta", "$\\theta$ (rad)", {"trajectory"}, {}, {}, false, true}}},
  };
  return d;
}

SMC_REGISTER_SYSTEM(cart_pole_system);

}  // namespace smc::cases
