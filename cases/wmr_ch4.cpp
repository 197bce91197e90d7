// Chapter 4 robot tracking, (4.1)-(4.20), Table 4.2: spec/cases.md section 2.
#include <cmath>

#include <fmt/format.h>

#include "registry.hpp"
#include "smc/core/norms.hpp"
#include "smc/design/involutivity.hpp"
#include "switching_from.hpp"
#include "wmr_ch4_loop.hpp"

namespace smc::cases {

namespace {

std::vector<ParamSpec> common_params() {
  std::vector<ParamSpec> p = sim_params();
  const std::vector<ParamSpec> own = {
      {"reference.x0", ParamType::Number, "q_xr(0), m", {}, {}},
      {"reference.y0", ParamType::Number, "q_yr(0), m", {}, {}},
      {"reference.theta0", ParamType::Number, "theta_r(0), rad", {}, {}},
      {"reference.v", ParamType::Number, "v_r, m/s", {},
       nonzero("(4.4) requires v_r != 0: no rest configuration")},
      {"reference.omega", ParamType::Number, "omega_r, rad/s", {}, {}},
      {"robot.x0", ParamType::Number, "q_x(0), m", {}, {}},
      {"robot.y0", ParamType::Number, "q_y(0), m", {}, {}},
      {"robot.theta0", ParamType::Number, "theta(0), rad", {}, {}},
      {"controller.c1", ParamType::Number, "sliding surface parameter of (4.9)", {},
       greater_than(0.5, "the domain (4.8) requires c1 > 0.5")},
      {"controller.eta1", ParamType::Number, "reaching gain eta1 of (4.14)", {},
       positive("(4.14) needs positive reaching gains")},
      {"controller.eta2", ParamType::Number, "reaching gain eta2 of (4.14)", {},
       positive("(4.14) needs positive reaching gains")},
      {"controller.switching", ParamType::Choice, "switching law", switching_choices(), {}},
      {"controller.delta1", ParamType::Number, "boundary layer of sigma1", {},
       positive("the boundary layer (3.45) needs delta > 0")},
      {"controller.delta2", ParamType::Number, "boundary layer of sigma2", {},
       positive("the boundary layer (3.45) needs delta > 0")},
  };
  p.insert(p.end(), own.begin(), own.end());
  return p;
}

void configure_common(const Scenario& sc, WmrCh4Common& c) {
  c.ref.v_r = sc.number("reference.v");
  c.ref.omega_r = sc.number("reference.omega");
  c.c1 = sc.number("controller.c1");
  c.delta = Vecd<2>(sc.number("controller.delta1"), sc.number("controller.delta2"));
  SwitchingLaw<2> law;
  law.kind = switching_kind(sc.text("controller.switching"));
  law.eps = c.delta;
  if (law.kind == SwitchingKind::UnitVectorBoundaryLayer) law.eps(0) = c.delta(0);
  c.ctl = WmrCh4Controller(c.c1, sc.number("controller.eta1"), sc.number("controller.eta2"), law);
}

template <class State>
void initial_pose(const Scenario& sc, State& x) {
  x[0] = sc.number("robot.x0");
  x[1] = sc.number("robot.y0");
  x[2] = sc.number("robot.theta0");
  x[3] = sc.number("reference.x0");
  x[4] = sc.number("reference.y0");
  x[5] = sc.number("reference.theta0");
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
  m["max_abs_u"] = r.rows ? max_abs(r, {"v", "omega"}) : 0.0;
  m["in_domain"] = r.reason != sim::StopReason::LeftDomain;
  m["reaching_test"] = fmt::format("|sigma1| <= {} and |sigma2| <= {}", c.delta(0), c.delta(1));
}

/// Design checks of chapter 4 over |x_e|, |y_e| <= 1, |theta_e| <= pi within Omega (4.8).
VerifyReport verify_ch4(const Scenario& sc) {
  const double c1 = sc.number("controller.c1"), vr = sc.number("reference.v"), wr = sc.number("reference.omega");
  const double s = vr >= 0 ? 1.0 : -1.0;
  const WmrCh4Sigma sigma{c1, s};
  const WmrErrorSystem sys{vr, wr};
  VerifyReport rep;
  rep.domain = "|x_e| <= 1, |y_e| <= 1, |theta_e| <= pi, inside Omega (4.8); |y_e| <= 5 for (4.13)";
  design::Box<3> box{Vecd<3>(-1, -1, -kPi), Vecd<3>(1, 1, kPi)};
  design::SamplingOptions opt = sampling_options(sc);
  const std::vector<std::string> names = {"x_e", "y_e", "theta_e"};
  {  // Lambda = J G nonsingular in Omega
    design::SamplingOptions o = opt;
    o.accept = 1e-8;
    o.reject = 1e-14;
    const auto res = design::check_over_box<3>(
        [&](const Vecd<3>& x) {
          // Omega is open and Lambda is singular on its boundary: check Omega shrunk by 0.01
          if (!(wmr_ch4_domain(x, c1, s).margin > 0.01)) return 1e300;
          const auto J = jacobian<3>([&](const auto& xa) { return sigma(xa); }, x);
          return smallest_singular_value<2>(Matd<2, 2>(J * sys.G(0.0, x)));
        },
        box, o);
    rep.conditions.push_back(make_report("Lambda of (4.14)", "(4.14), (4.8)", "Lambda = J_n G invertible in Omega (shrunk by 0.01: margin of (4.8) > 0.01)",
                                         res, names, "smallest singular value of Lambda",
                                         "holds: Lambda is invertible for q_e in Omega", true,
                                         "sigma_min -> 0 on the boundary x_e = -c1 (1 + y_e^2) of Omega"));
  }
  {  // (4.13): the sliding motion (4.11) decreases V = y_e^2/2
    design::SamplingOptions o = opt;
    o.accept = 0.0;
    o.reject = -1e-12;
    design::Box<1> b1{Vecd<1>(-5.0), Vecd<1>(5.0)};
    const auto res = design::check_over_box<1>(
        [&](const Vecd<1>& y) {
          if (std::abs(y(0)) < 1e-9) return 1e300;
          const double dV = y(0) * vr * std::sin(-s * std::atan(y(0)) / c1);  // (4.11)-(4.13) corrected
          return -dV / (y(0) * y(0));
        },
        b1, o);
    rep.conditions.push_back(make_report("Sliding motion (4.11)", "(4.13)", "V' = v_r sin(-atan(y_e)/c1) y_e < 0 for y_e != 0",
                                         res, {"y_e"}, "-V'/y_e^2", "holds: V' negative definite", true,
                                         "the printed (4.13) has a sign slip (errata)"));
  }
  {  // classical regular form of (4.7)
    design::SamplingOptions o = opt;
    o.accept = -1e-10;
    o.reject = -1e-8;
    const auto res = design::check_over_box<3>(
        [&](const Vecd<3>& x) { return -design::involutivity(sys, 0.0, x).rank_gap; }, box, o);
    rep.conditions.push_back(make_report(
        "Classical regular form (4.7)", "(3.48)-(3.52)", "span{g1, g2} of G in (4.7) involutive", res, names,
        "-sigma_3/sigma_1 of [g1 g2 [g1,g2]] (0 = involutive)",
        "not involutive: no global diffeomorphism to the regular form (chapter 5 introduction)", false,
        "[g1, g2] = (0, 1, 0) is never in span{g1, g2}"));
  }
  return rep;
}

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
  };
}

}  // namespace

SystemDef wmr_ch4_system() {
  SystemDef d;
  d.name = "wmr-ch4";
  d.error_columns = {"xe", "ye", "thetae"};  // final_state_norm
  d.params = common_params();
  d.run = [](const Scenario& sc, const Progress& progress) {
    sim::SimConfig cfg = sim_config(sc);
    cfg.progress = progress;
    WmrCh4KinematicLoop loop;
    configure_common(sc, loop.controller);
    loop.plant.ref = loop.controller.ref;
    loop.sampled = cfg.mode == sim::Mode::Sampled;
    WmrCh4KinematicLoop::State x0{};
    initial_pose(sc, x0);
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
  d.modes = {"sampled"};  // the PI (4.20) is discrete
  d.error_columns = {"xe", "ye", "thetae"};  // final_state_norm
  d.params = common_params();
  const std::vector<ParamSpec> own = {
      {"hardware.r", ParamType::Number, "wheel radius r of (4.3), m", {}, positive("(4.3)")},
      {"hardware.R", ParamType::Number, "wheel separation R of (4.3), m", {}, positive("(4.3)")},
      {"hardware.motor_a", ParamType::Number, "pole a of (4.19) w' = -a w + b u, 1/s", {},
       positive("a stable motor (4.19)")},
      {"hardware.motor_b", ParamType::Number, "gain b of (4.19), (rev/s)/(V s)", {},
       positive("(4.19)")},
      {"hardware.Kp", ParamType::Number, "PI proportional gain of (4.20), V/(rev/s)", {},
       nonnegative("PI gains of (4.20) are >= 0")},
      {"hardware.Ki", ParamType::Number, "PI integral gain of (4.20), V/rev", {},
       nonnegative("PI gains of (4.20) are >= 0")},
      {"hardware.u_max", ParamType::Number, "supply voltage, saturation of the PI output, V", {},
       positive("a supply voltage > 0")},
      {"hardware.w_max", ParamType::Number, "wheel set-point limit, rev/s (0.25 * 8.7)", {},
       positive("a set-point limit > 0")},
      {"hardware.setpoint_limit", ParamType::Choice,
       "scale (curvature-preserving) | clip (per wheel) | none", {"scale", "clip", "none"}, {}},
  };
  d.params.insert(d.params.end(), own.begin(), own.end());
  d.run = [](const Scenario& sc, const Progress& progress) {
    sim::SimConfig cfg = sim_config(sc);
    cfg.progress = progress;
    if (cfg.mode != sim::Mode::Sampled)
      throw InputError(fmt::format(
          "{}: sim.mode = {}: the hardware loop needs sim.mode = sampled (the PI (4.20) is discrete)",
          sc.values.at("sim.mode").where, sc.text("sim.mode")));
    WmrCh4HardwareLoop loop;
    WmrCh4Firmware& c = loop.controller;
    configure_common(sc, c);
    c.fw.smc = c.ctl;
    c.fw.drive = DifferentialDrive{sc.number("hardware.r"), sc.number("hardware.R")};
    loop.plant.ref = c.ref;
    loop.plant.drive = c.fw.drive;  // the robot's geometry as the firmware knows it
    loop.plant.motor = DcMotor{sc.number("hardware.motor_a"), sc.number("hardware.motor_b")};
    c.fw.pi_R = DiscretePI{sc.number("hardware.Kp"), sc.number("hardware.Ki"), cfg.Ts,
                              sc.number("hardware.u_max"), 0.0};
    c.fw.pi_L = c.fw.pi_R;
    const std::string lim = sc.text("hardware.setpoint_limit");
    c.fw.limit.kind = lim == "scale"  ? SetpointLimitKind::Scale
                         : lim == "clip" ? SetpointLimitKind::Clip
                                         : SetpointLimitKind::None;
    c.fw.limit.limit = sc.number("hardware.w_max");
    WmrCh4HardwareLoop::State x0{};
    initial_pose(sc, x0);  // motors at rest: x0[6] = x0[7] = 0
    require_start_in_domain(sc, c, x0);
    CaseRun run;
    run.result = sim::simulate(loop, x0, cfg);
    robot_metrics(run, c);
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
