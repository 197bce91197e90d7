// Chapter 5 robot tracking in the generalised regular form, (5.33)-(5.56):
// docs/cases.md, wmr-ch5-*.
#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>

#include "sweep.hpp"
#include "wmr_ch5_case.hpp"

namespace smc::cases {
namespace ch5 {
namespace {

template <class Curve>
CaseRun run_curve(const Scenario& sc, const Progress& progress, const Curve& curve) {
  sim::SimConfig cfg = sim_config(sc);
  cfg.progress = progress;
  const auto P = read_params<WmrCh5Params>(sc);
  check_alpha(sc, P);
  WmrCh5Loop<Curve> loop;
  const auto x0 = configure_loop(P, curve, cfg, loop);
  if (auto rs = realisation_stream(sc)) loop.plant.unc.draw(*rs);  // a sweep's sample (docs/sweeps.md)
  WmrCh5Law<Curve>& law = loop.controller;
  const CurveReference<Curve>& ref = loop.plant.model.ref;
  check_reference_speed(sc, P, ref, cfg.T, 1e-3);
  if (P.precision == "float" && !loop.sampled)
    throw InputError(fmt::format("{}: controller.precision = float needs sim.mode = sampled (the firmware's law "
                                 "runs at samples; in continuous mode the solver evaluates it on AD scalars too)",
                                 sc.values.at("controller.precision").where));
  P.sta.check(sc, loop.sampled);
  law.link = controller_link_for(sc, loop.sampled, *WmrCh5Law<Curve>::make_tape(P.sta.on()));  // smc run --pil
  if (loop.sampled && sc.limits.controller_tape) {  // only when asked for: it holds every sample in memory
    law.tape = WmrCh5Law<Curve>::make_tape(P.sta.on());
    require_tape_fits(sc, cfg, loop.columns().size(), law.tape->width());
  }
  const Vecd<3> qr0(x0[3], x0[4], x0[5]);
  CaseRun run;
  const Vecd<2> sigma0 = law.ctl.sigma(law.x_of(x0.data()));
  run.result = sim::simulate(loop, x0, cfg);
  run.tape = loop.controller.tape;
  auto& m = run.metrics;
  m["controller_precision"] = P.precision;
  const auto& r = run.result;
  if (!P.sta.on()) m["reaching_bound"] = sigma0.norm() / P.eta;  // ||sigma(0)||/eta of (5.32), the first-order law's
  m["sigma0_norm"] = sigma0.norm();
  m["reference_start"] = {qr0(0), qr0(1), qr0(2)};
  add_position_error_metrics(m, r);
  if (r.rows) {
    const std::size_t last = r.rows - 1;
    m["final_state_norm"] = std::sqrt(std::pow(r.at(last, r.column("x1")), 2) +
                                      std::pow(r.at(last, r.column("x21")), 2) +
                                      std::pow(r.at(last, r.column("x22")), 2));
    add_max_abs_u(m, r, {"v", "omega"});
    // the realisation respects its bounds: |Psi1| <= delta, ||Phi|| <= mu
    double worst_psi = -INFINITY, worst_phi = -INFINITY;
    for (std::size_t i = 0; i < r.rows; ++i) {
      worst_psi = std::max(worst_psi, std::abs(r.at(i, r.column("Psi1"))) - r.at(i, r.column("delta")));
      worst_phi = std::max(worst_phi, std::hypot(r.at(i, r.column("Phi1")), r.at(i, r.column("Phi2"))) -
                                          r.at(i, r.column("mu")));
    }
    m["max_Psi1_minus_delta"] = worst_psi;
    m["max_Phi_norm_minus_mu"] = worst_phi;
  }
  if (P.sta.on() && r.rows > 1) {
    // the rate of d = J Psi + Gamma_G Phi in sigma' = w + d along the run,
    // against the L the super-twisting gains are designed for (Levant's |d'| <= L)
    const auto d_at = [&](std::size_t i) {
      const Vecd<3> x(r.at(i, r.column("x1")), r.at(i, r.column("x21")), r.at(i, r.column("x22")));
      const WmrGrfErrorSystem mi{r.at(i, r.column("vr")), r.at(i, r.column("omegar"))};
      const auto g = law.ctl.gammas(mi, r.at(i, r.column("t")), x);
      const Vecd<3> Psi(r.at(i, r.column("Psi1")), r.at(i, r.column("Psi21")), 0.0);
      const Vecd<2> Phi(r.at(i, r.column("Phi1")), r.at(i, r.column("Phi2")));
      return Vecd<2>(g.J * Psi + g.Gamma_G * Phi);
    };
    sim::add_perturbation_rate_metrics(m, r, P.sta.L, cfg.Ts, d_at);
    P.sta.add_metrics(m);
  }
  m["in_domain"] = r.reason != sim::StopReason::LeftDomain;
  m["reaching_test"] = fmt::format("||sigma|| <= {}", law.reach_eps);
  return run;
}

/// The thesis numbers the chapter-5 figures by the reference curve: an x-y
/// plane, the errors (5.35) and the controls, per figure set of the curve.
std::vector<FigureSpec> ch5_figures(const Scenario& sc) {
  const std::string c = read_params<WmrCh5Params>(sc).curve;
  std::vector<std::array<const char*, 3>> sets;  // (x-y, errors, controls) figure numbers
  if (c == "lemniscate") sets = {{"5.1", "5.2", "5.3"}};
  else if (c == "corner") sets = {{"5.4", "5.5", "5.6"}, {"5.12", "5.13", "5.14"}};
  else sets = {{"5.9", "5.10", "5.11"}};
  const auto file = [](const char* no, const char* what) {
    std::string n = no;
    std::replace(n.begin(), n.end(), '.', '_');
    return fmt::format("fig{}_{}.png", n, what);
  };
  std::vector<FigureSpec> f;
  for (const auto& [xy, err, u] : sets) {
    f.push_back({file(xy, "xy"), fmt::format("Fig. {}: x-y plane", xy),
                 {robot_xy_panel("reference $q_r$ (5.34)", "robot $q$ (5.33)")}});
    f.push_back({file(err, "errors"), fmt::format("Fig. {}: tracking errors (5.35)", err),
                 {{{"x1"}, "$x_1$ (m)"}, {{"x21"}, "$x_{21}$ (m)"}, {{"x22"}, "$x_{22}$ (rad)"}}});
    f.push_back({file(u, "controls"), fmt::format("Fig. {}: control (v, omega)", u),
                 {{{"v", "vr"}, "v (m/s)", "t", "t (s)", {"v (5.56)", "$v_r$"}, {"-", "k--"}},
                  {{"omega", "omegar"}, "$\\omega$ (rad/s)", "t", "t (s)", {"$\\omega$ (5.56)", "$\\omega_r$"}, {"-", "k--"}}}});
  }
  // on the surface (5.45) x21 = 0 and x22 = -x1 / (k2 sqrt(c + x1^2))
  f.push_back(phase_portrait("ch5_phase.png", "phase portrait: heading against along-track error (5.35)",
                             "x1", "$x_1$ (m)", "x22", "$x_{22}$ (rad)", "error path"));
  return f;
}

}  // namespace
}  // namespace ch5

using namespace ch5;

SystemDef wmr_ch5_system() {
  SystemDef d;
  d.name = "wmr-ch5";
  d.columns = columns_of(wmr_ch5_signals<LemniscateCurve>());  // the same for every curve
  d.error_columns = {"x1", "x21", "x22"};  // final_state_norm
  d.params = schema_of<WmrCh5Params>();
  d.initial_set = {{"robot.x0", -0.2, 0.2}, {"robot.y0", -0.2, 0.2}, {"robot.theta0", -0.3, 0.3}};
  d.random_realisation = true;
  d.run = [](const Scenario& sc, const Progress& progress) {
    return with_curve(sc, [&](const auto& curve) { return run_curve(sc, progress, curve); });
  };
  d.verify = ch5::verify;
  d.figures_for = ch5_figures;
  return d;
}

SMC_REGISTER_SYSTEM(wmr_ch5_system);

}  // namespace smc::cases
