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

#include "registry.hpp"
#include "smc/design/certify.hpp"
#include "smc/model/cart_pole.hpp"
#include "smc/model/domain.hpp"
#include "smc/sim/domain_exit.hpp"
#include "smc/sim/feedback_loop.hpp"
#include "smc/sim/grf_law.hpp"
#include "switching_from.hpp"
#include "smc/control/grf_smc.hpp"
#include "smc/design/grf_checks.hpp"
#include "smc/design/linear.hpp"

namespace smc::cases {
namespace {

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

Design design_of(const CartPoleParams& P) {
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
  template <class S = double>
  struct Realisation {
    S Phi = S(0.0), Psi_w = S(0.0), delta = S(0.0), mu = S(0.0);
  };
  template <class S>
  Realisation<S> realise(double t, const Vec<S, 4>& x) const {
    Realisation<S> e;
    e.delta = delta(model, t, x);
    e.mu = mu(model, t, x);
    if (uncertain) {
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
  }
  return r;
}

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

}  // namespace

SystemDef cart_pole_system() {
  SystemDef d;
  d.name = "cart-pole";
  d.columns = columns_of(cart_pole_signals());

  d.params = schema_of<CartPoleParams>();
  d.error_columns = {"p", "theta", "w", "v"};  // final_state_norm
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
