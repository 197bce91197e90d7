// A pendulum driven by a torque u, with uncertain friction b and a bounded
// disturbance d(t), under the GRF SMC (5.27): a system of your own, built as
// a plug-in against the installed smc (CMakeLists.txt: smc_add_system) and
// run by `smc run pendulum.yaml --plugin pendulum.smc.so`.
//
// Plant:  theta'' = -(g/l) sin theta - b theta' + u/(m l^2) + d(t),
//         b in [b0 - db, b0 + db], |d| <= D.
// In x = (theta, omega) the nominal model (5.1) is
//   F = (omega, -(g/l) sin theta - b0 omega),  G = (0, 1/(m l^2)),
// and the uncertainty is matched: G Phi with Phi = m l^2 ((b0 - b) omega + d),
// so ||Phi|| <= mu = m l^2 (db |omega| + D) (5.3), and Psi = 0 (delta = 0).
// G1 = 0 everywhere (Definition 5.1); sigma = omega - pole theta (5.9) gives
// the sliding motion theta' = pole theta.
#include <cmath>
#include <string>
#include <type_traits>

#include <fmt/format.h>

#include <smc/cases/registry.hpp>
#include <smc/cases/switching_from.hpp>
#include <smc/control/grf_smc.hpp>
#include <smc/design/certify.hpp>
#include <smc/design/grf_checks.hpp>
#include <smc/model/domain.hpp>
#include <smc/sim/domain_exit.hpp>
#include <smc/sim/feedback_loop.hpp>
#include <smc/sim/grf_law.hpp>
#include <smc_plugin_firmware.hpp>  // the FIRMWARE headers of CMakeLists.txt, for smc export

#include "pendulum_model.hpp"

namespace {

using namespace smc;
using namespace smc::cases;

// the model, sigma and bounds: pendulum_model.hpp (the firmware runs them too)
using pendulum::Mu;
using pendulum::NoMismatch;
using pendulum::Pendulum;
using pendulum::Sigma;
using Smc = GrfSmc<Pendulum, Sigma, NoMismatch, Mu>;

// ---- the parameters: every key once, with unit and check ----
struct Params {
  SimParams sim;
  double g = 0, l = 0, m = 0, b0 = 0, theta0 = 0, omega0 = 0, pole = 0, eta = 0, eps = 0;
  std::string switching;
  bool uncertain = false;
  double db = 0, D = 0, b = 0, omega_max = 0, verify_theta_max = 0, verify_omega_max = 0;
  template <class V>
  void visit(V& v) {
    sim.visit(v);
    v.number("plant.g", g, "m/s^2", "gravity", positive("g > 0"));
    v.number("plant.l", l, "m", "rod length", positive("l > 0"));
    v.number("plant.m", m, "kg", "bob mass", positive("m > 0"));
    v.number("plant.b0", b0, "1/s", "nominal friction b0", nonnegative("b0 >= 0"));
    v.number("initial.theta", theta0, "rad", "theta(0)");
    v.number("initial.omega", omega0, "rad/s", "theta'(0)");
    v.number("design.pole", pole, "1/s", "the sliding motion theta' = pole theta",
             [](double x) { return x < 0 ? std::string() : std::string("must be < 0 (a stable sliding motion)"); });
    v.number("controller.eta", eta, "rad/s^2", "reaching gain eta of (5.27)", positive("(5.32) needs eta > 0"));
    v.choice("controller.switching", switching, switching_choices(), "switching law");
    v.number("controller.eps", eps, "rad/s", "boundary-layer width; the reaching test |sigma| <= eps",
             positive("eps > 0"));
    v.flag("uncertainty.enabled", uncertain, "realise b and d(t) = 0.9 D sin 3t");
    v.number("uncertainty.db", db, "1/s", "|b - b0| <= db", nonnegative("a bound is >= 0"));
    v.number("uncertainty.D", D, "rad/s^2", "|d(t)| <= D", nonnegative("a bound is >= 0"));
    v.number("uncertainty.b", b, "1/s", "the true friction of the run, in [b0 - db, b0 + db]",
             nonnegative("b >= 0"));
    v.number("domain.omega_max", omega_max, "rad/s", "the run stops when |omega| reaches it", positive("> 0"));
    v.number("verify.theta_max", verify_theta_max, "rad", "|theta| range of smc verify", positive("> 0"));
    v.number("verify.omega_max", verify_omega_max, "rad/s", "|omega| range of smc verify", positive("> 0"));
  }
};

Smc controller_of(const Params& P) {
  Smc c;
  c.sigma.pole = P.pole;
  c.eta = Vecd<1>(P.eta);
  c.law.kind = switching_kind(P.switching);
  c.law.eps = Vecd<1>(P.eps);
  c.mu = Mu{P.db, P.D};
  return c;
}

// ---- the plant part of the loop: the model plus the realised uncertainty ----
struct Plant {
  static constexpr int nx = 2, nu = 1;
  Pendulum model;
  double b = 0.3, D = 0.0;
  bool uncertain = false;
  BoxDomain<2, 1> domain;
  template <class S>
  S Phi(double t, const S& omega) const {  // G Phi = (0, (b0 - b) omega + d)
    if (!uncertain) return S(0.0);
    return model.m * model.l * model.l * ((model.b0 - b) * omega + 0.9 * D * std::sin(3.0 * t));
  }
  template <class S>
  void derivative(double t, const S* s, const S* u, S* ds) const {
    const Vec<S, 2> x(s[0], s[1]);
    const Vec<S, 2> dx = model.F(t, x) + model.G(t, x) * (u[0] + Phi(t, s[1]));  // (5.1)
    ds[0] = dx(0);
    ds[1] = dx(1);
  }
  sim::LoopStatus check(double, const double* s) const { return sim::domain_status(domain, Vecd<2>(s[0], s[1])); }
};
using Law = sim::GrfLaw<Smc, Pendulum>;  // (5.27), reaching test |sigma| <= eps

// every column of trajectory.csv, declared once: name, unit, meaning and value
using Row = sim::SignalRow<Plant, Law>;
const sim::SignalList<Plant, Law>& signals() {
  static const sim::SignalList<Plant, Law> s = {
      {"t", "s", "time", [](const Row& r) { return r.t; }},
      {"theta", "rad", "pendulum angle theta", [](const Row& r) { return r.x[0]; }},
      {"omega", "rad/s", "angular rate omega = theta'", [](const Row& r) { return r.x[1]; }},
      {"u", "N m", "torque u of the SMC (5.27)", [](const Row& r) { return r.u[0]; }},
      {"sigma", "rad/s", "sliding function sigma = omega - pole theta (5.9)",
       [](const Row& r) { return r.law.ctl.sigma(r.state<2>())(0); }},
      {"Phi", "N m", "matched uncertainty Phi = m l^2 ((b0 - b) omega + d)",
       [](const Row& r) { return r.plant.Phi(r.t, r.x[1]); }},
      {"mu", "N m", "bound mu on |Phi| (5.3)",
       [](const Row& r) { return r.law.ctl.mu(r.plant.model, r.t, r.state<2>()); }},
  };
  return s;
}
using Loop = sim::FeedbackLoop<Plant, Law, sim::DeclaredSignals<Plant, Law>>;

Pendulum model_of(const Params& P) { return Pendulum{P.g, P.l, P.m, P.b0}; }

CaseRun run(const Scenario& sc, const Progress& progress) {
  const auto P = read_params<Params>(sc);
  if (std::abs(P.b - P.b0) > P.db)
    throw InputError(fmt::format("{}: uncertainty.b = {} is outside b0 +- db = [{}, {}] (the bound (5.3) the law "
                                 "is designed for)",
                                 sc.values.at("uncertainty.b").where, P.b, P.b0 - P.db, P.b0 + P.db));
  sim::SimConfig cfg = sim_config(sc);
  cfg.progress = progress;
  Loop loop;
  loop.signals.list = &signals();
  loop.plant.model = model_of(P);
  loop.plant.b = P.b;
  loop.plant.D = P.D;
  loop.plant.uncertain = P.uncertain;
  loop.plant.domain.name = "pendulum domain";
  loop.plant.domain.bounds = {
      Bound{1, -P.omega_max, P.omega_max, true, "(pendulum domain) |omega| < domain.omega_max", "domain.omega_max"}};
  loop.controller = Law{controller_of(P), loop.plant.model, P.eps};
  loop.sampled = cfg.mode == sim::Mode::Sampled;
  // smc run --controller-tape (a sampled run): what the firmware's replay reads
  loop.controller.tape = state_tape_for(sc, cfg, loop.columns().size(), "pendulum-grf", {"theta", "omega"}, {"u"});
  CaseRun r;
  r.result = sim::simulate(loop, Loop::State{P.theta0, P.omega0}, cfg);
  r.tape = loop.controller.tape;
  const double sigma0 = std::abs(loop.controller.ctl.sigma(Vecd<2>(P.theta0, P.omega0))(0));
  r.metrics["sigma0_norm"] = sigma0;
  r.metrics["reaching_bound"] = sigma0 / P.eta;  // ||sigma(0)||/eta (5.32)
  add_max_abs_u(r.metrics, r.result, {"u"});
  return r;
}

// ---- smc verify: the conditions of Definition 5.1 and Assumption 5.2 ----
VerifyReport verify(const Scenario& sc) {
  const auto P = read_params<Params>(sc);
  const Pendulum model = model_of(P);
  const Smc ctl = controller_of(P);
  const double th = P.verify_theta_max, om = P.verify_omega_max;
  const design::SamplingOptions opt = sampling_options(sc);
  VerifyReport rep;
  rep.domain = fmt::format("|theta| < {} rad, |omega| < {} rad/s", th, om);
  const double pole = P.pole;
  rep.conditions.push_back(design::evaluate(  // G1 = 0 on S: omega = pole theta
      design::shared_spec(design::regular_form_spec<2, 1>(
          {"Definition 5.1", "(5.11)", "G1(x) = 0 on S: the generalised regular form", "-|G1| on S (0 = holds)"},
          design::domain_box(design::Box<1>{Vecd<1>(-th), Vecd<1>(th)}, {"theta"}, {"rad"}), model,
          [pole](const auto& x1) {
            using S = typename std::remove_cvref_t<decltype(x1)>::Scalar;
            return Vec<S, 1>(S(pole * x1(0)));
          })),
      opt, "", true));
  rep.conditions.push_back(design::evaluate(  // Gamma_G = 1/(m l^2) nonsingular
      design::shared_spec(design::input_gain_nonsingular_spec<2, 1>(
          {"Assumption 5.2", "(5.12)", "Gamma_G = (d sigma/dx) G nonsingular", "smallest singular value of Gamma_G",
           1e-8},
          design::domain_box(design::Box<2>{Vecd<2>(-th, -om), Vecd<2>(th, om)}, {"theta", "omega"},
                             {"rad", "rad/s"}),
          model, ctl.sigma)),
      opt, "", true));
  return rep;
}

SystemDef pendulum_system() {
  SystemDef d;
  d.name = "pendulum";
  d.params = schema_of<Params>();
  d.columns = columns_of(signals());

  d.error_columns = {"theta", "omega"};  // final_state_norm
  d.run = run;
  d.verify = verify;
  // smc export: pendulum_law.hpp reads these constants (17 digits: the double firmware computes the host's bits)
  d.firmware = FirmwareLaw{"pendulum_law.hpp", [](const Scenario& sc) {
    const auto P = read_params<Params>(sc);
    return fw_number("g", P.g, "plant.g") + fw_number("l", P.l, "plant.l") + fw_number("m", P.m, "plant.m") +
           fw_number("b0", P.b0, "plant.b0") + fw_number("pole", P.pole, "design.pole") +
           fw_number("eta", P.eta, "controller.eta") + fw_number("eps", P.eps, "controller.eps") +
           fw_switching(P.switching) + fw_number("db", P.db, "uncertainty.db") + fw_number("D", P.D, "uncertainty.D");
  }, smc_plugin_firmware_files()};
  d.figures_for = [](const Scenario& sc) {  // the phase plane's sliding line depends on design.pole
    const double pole = read_params<Params>(sc).pole;
    FigurePanel phase{{"omega"}, "rate $\\omega$ (rad/s)", "theta", "angle $\\theta$ (rad)"};
    phase.labels = {"trajectory"};
    phase.start_markers = true;
    phase.lines = {FigureLine{pole, 0.0, "sliding line $\\omega = p\\,\\theta$ (5.9)"}};
    return std::vector<FigureSpec>{
        {"pendulum_states.png", "pendulum under the GRF SMC (5.27)",
         {{{"theta"}, "angle $\\theta$ (rad)"}, {{"omega"}, "rate $\\omega$ (rad/s)"}, {{"u"}, "torque $u$ (N m)"}}},
        {"pendulum_sliding.png", "sliding variable and matched uncertainty",
         {{{"sigma"}, "$\\sigma$ (rad/s)"}, {{"Phi", "mu"}, "$\\Phi$ and its bound $\\mu$ (N m)", "t", "t (s)",
                                                  {"$\\Phi$", "$\\mu$"}, {"-", "--"}}}},
        {"pendulum_phase.png", "phase portrait", {phase}},
    };
  };
  return d;
}

}  // namespace

SMC_REGISTER_SYSTEM(pendulum_system);
