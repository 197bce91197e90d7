// Chapter 4 robot tracking, (4.1)-(4.20), Table 4.2: docs/cases.md, wmr-ch4-circle.
#include <cmath>

#include <fmt/format.h>

#include "wmr_ch4_case.hpp"
#include "switching_from.hpp"
#include "wmr_ch4_loop.hpp"

namespace smc::cases {
namespace ch4 {
namespace {

void configure_common(const WmrCh4Params& P, WmrCh4Common& c) {
  c.ref.v_r = P.v_r;
  c.ref.omega_r = P.omega_r;
  c.c1 = P.c1;
  c.delta = Vecd<2>(P.delta1, P.delta2);
  SwitchingLaw<2> law;
  law.kind = switching_kind(P.switching);
  law.eps = c.delta;
  if (law.kind == SwitchingKind::UnitVectorBoundaryLayer) law.eps(0) = c.delta(0);
  c.ctl = WmrCh4Controller(c.c1, P.eta1, P.eta2, law);
}

template <class State>
void initial_pose(const WmrCh4Params& P, State& x) {
  x[0] = P.x0;
  x[1] = P.y0;
  x[2] = P.theta0;
  x[3] = P.ref_x0;
  x[4] = P.ref_y0;
  x[5] = P.ref_theta0;
}

template <class State>
void require_start_in_domain(const Scenario& sc, const WmrCh4Common& c, const State& x0) {
  const Vecd<3> qe = WmrCh4Common::qe_of(x0);
  const auto s = c.validity(0.0, qe);
  if (!s.ok())
    throw InputError(fmt::format(
        "{}: the initial error q_e(0) = ({:.4g}, {:.4g}, {:.4g}) is outside the domain: {} "
        "(margin {:.3g})",
        sc.source, qe(0), qe(1), qe(2), s.what, s.margin));
}

void robot_metrics(CaseRun& run, const WmrCh4Common& c) {
  const auto& r = run.result;
  auto& m = run.metrics;
  add_position_error_metrics(m, r);
  if (r.rows) {
    const std::size_t last = r.rows - 1;
    const double xe = r.at(last, r.column("xe")), ye = r.at(last, r.column("ye")),
                 te = r.at(last, r.column("thetae"));
    m["final_state_norm"] = std::sqrt(xe * xe + ye * ye + te * te);
  }
  add_max_abs_u(m, r, {"v", "omega"});
  m["in_domain"] = r.reason != sim::StopReason::LeftDomain;
  m["reaching_test"] = fmt::format("|sigma1| <= {} and |sigma2| <= {}", c.delta(0), c.delta(1));
}

/// Design checks of chapter 4 over |x_e|, |y_e| <= 1, |theta_e| <= pi within Omega (4.8).
/// Figures 4.11-4.13 (the hardware loop adds the wheel speeds and voltages to 4.13).
std::vector<FigureSpec> ch4_figures(bool hardware) {
  std::vector<FigurePanel> vel = {
      {{"v"}, "v (m/s)", "t", "t (s)", {"v commanded (4.14)"}},
      {{"omega"}, "$\\omega$ (rad/s)", "t", "t (s)", {"$\\omega$ commanded (4.14)"}},
  };
  if (hardware) {
    vel[0] = {{"v", "v_actual"}, "v (m/s)", "t", "t (s)", {"v commanded (4.14)", "v of the wheels (4.3)"}};
    vel[1] = {{"omega", "omega_actual"}, "$\\omega$ (rad/s)", "t", "t (s)",
              {"$\\omega$ commanded (4.14)", "$\\omega$ of the wheels (4.3)"}};
    vel.push_back({{"wR", "wL", "wR_set", "wL_set"}, "motor (rev/s)", "t", "t (s)",
                   {"$w_R$", "$w_L$", "$w_R^*$", "$w_L^*$"}, {"-", "-", "--", "--"}});
    vel.push_back({{"uR", "uL"}, "voltage (V)", "t", "t (s)", {"$u_R$", "$u_L$"}});
  }
  return {
      {"fig4_11_errors.png", "Fig. 4.11: tracking errors (4.5)",
       {{{"xe"}, "$x_e$ (m)"}, {{"ye"}, "$y_e$ (m)"}, {{"thetae"}, "$\\theta_e$ (rad)"}}},
      {"fig4_12_xy.png", "Fig. 4.12: x-y plane", {robot_xy_panel("reference $q_r$", "robot $q$")}},
      {"fig4_13_velocities.png", "Fig. 4.13: velocities", vel},
      phase_portrait("ch4_phase.png", "phase portrait: heading against lateral error (4.5)",
                     "ye", "$y_e$ (m)", "thetae", "$\\theta_e$ (rad)", "error path"),
  };
}

}  // namespace
}  // namespace ch4

using namespace ch4;

SystemDef wmr_ch4_system() {
  SystemDef d;
  d.name = "wmr-ch4";
  d.columns = columns_of(wmr_ch4_signals());
  d.error_columns = {"xe", "ye", "thetae"};  // final_state_norm
  d.params = schema_of<WmrCh4Params>();
  d.run = [](const Scenario& sc, const Progress& progress) {
    sim::SimConfig cfg = sim_config(sc);
    cfg.progress = progress;
    const auto P = read_params<WmrCh4Params>(sc);
    WmrCh4KinematicLoop loop;
    loop.signals.list = &wmr_ch4_signals();
    configure_common(P, loop.controller);
    loop.plant.ref = loop.controller.ref;
    loop.sampled = cfg.mode == sim::Mode::Sampled;
    WmrCh4KinematicLoop::State x0{};
    initial_pose(P, x0);
    require_start_in_domain(sc, loop.controller, x0);
    CaseRun run;
    run.result = sim::simulate(loop, x0, cfg);
    robot_metrics(run, loop.controller);
    return run;
  };
  d.verify = verify_ch4;
  d.figures = ch4_figures(false);
  return d;
}

SystemDef wmr_ch4_hw_system() {
  SystemDef d;
  d.name = "wmr-ch4-hw";
  d.columns = columns_of(wmr_ch4_hardware_signals());
  d.modes = {"sampled"};  // the PI (4.20) is discrete
  d.error_columns = {"xe", "ye", "thetae"};  // final_state_norm
  d.params = schema_of<WmrCh4HwParams>();
  d.run = [](const Scenario& sc, const Progress& progress) {
    sim::SimConfig cfg = sim_config(sc);
    cfg.progress = progress;
    if (cfg.mode != sim::Mode::Sampled)
      throw InputError(fmt::format(
          "{}: sim.mode = {}: the hardware loop needs sim.mode = sampled (the PI (4.20) is discrete)",
          sc.values.at("sim.mode").where, sc.text("sim.mode")));
    const auto P = read_params<WmrCh4HwParams>(sc);
    WmrCh4HardwareLoop loop;
    loop.signals.list = &wmr_ch4_hardware_signals();
    WmrCh4Firmware& c = loop.controller;
    configure_common(P, c);
    c.fw.smc = c.ctl;
    c.fw.drive = DifferentialDrive{P.r, P.R};
    loop.plant.ref = c.ref;
    loop.plant.drive = c.fw.drive;  // the robot's geometry as the firmware knows it
    loop.plant.motor = DcMotor{P.motor_a, P.motor_b};
    c.fw.pi_R = DiscretePI{P.Kp, P.Ki, cfg.Ts, P.u_max, 0.0};
    c.fw.pi_L = c.fw.pi_R;
    const std::string& lim = P.setpoint_limit;
    c.fw.limit.kind = lim == "scale"  ? SetpointLimitKind::Scale
                         : lim == "clip" ? SetpointLimitKind::Clip
                                         : SetpointLimitKind::None;
    c.fw.limit.limit = P.w_max;
    c.float_precision = P.precision == "float";
    c.link = controller_link_for(sc, true, *WmrCh4Firmware::make_tape());  // smc run --pil (the loop is sampled)
    if (sc.limits.controller_tape) {  // only when asked for: it holds every sample in memory
      c.tape = WmrCh4Firmware::make_tape();
      require_tape_fits(sc, cfg, loop.columns().size(), c.tape->width());
    }
    WmrCh4HardwareLoop::State x0{};
    initial_pose(P, x0);  // motors at rest: x0[6] = x0[7] = 0
    require_start_in_domain(sc, c, x0);
    CaseRun run;
    run.result = sim::simulate(loop, x0, cfg);
    robot_metrics(run, c);
    run.tape = loop.controller.tape;
    run.metrics["controller_precision"] = P.precision;
    run.metrics["max_abs_voltage"] = run.result.rows ? max_abs(run.result, {"uR", "uL"}) : 0.0;
    run.metrics["max_abs_wheel_speed_revs"] =
        run.result.rows ? max_abs(run.result, {"wR", "wL"}) : 0.0;
    return run;
  };
  d.verify = verify_ch4;
  d.figures = ch4_figures(true);
  return d;
}

SMC_REGISTER_SYSTEM(wmr_ch4_system);
SMC_REGISTER_SYSTEM(wmr_ch4_hw_system);

}  // namespace smc::cases
