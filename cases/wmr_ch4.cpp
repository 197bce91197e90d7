// Chapter 4 robot tracking, (4.1)-(4.20), Table 4.2: docs/cases.md, wmr-ch4-circle.
#include <cmath>

#include <fmt/format.h>

#include "registry.hpp"
#include "smc/core/norms.hpp"
#include "smc/design/involutivity.hpp"
#include "switching_from.hpp"
#include "wmr_ch4_loop.hpp"

namespace smc::cases {

namespace {

/// The keys of both chapter-4 systems: reference (4.4), initial pose, SMC (4.9)-(4.14).
struct WmrCh4Params {
  SimParams sim;
  double ref_x0 = 0, ref_y0 = 0, ref_theta0 = 0, v_r = 0, omega_r = 0;
  double x0 = 0, y0 = 0, theta0 = 0;
  double c1 = 0, eta1 = 0, eta2 = 0, delta1 = 0, delta2 = 0;
  std::string switching;
  double xe_max = 1.0, ye_max = 1.0, thetae_max = kPi, ye_max_sliding = 5.0;  // smc verify's domain
  template <class V>
  void visit(V& v) {
    sim.visit(v);
    v.number("verify.xe_max", xe_max, "m", "domain of smc verify: |x_e| <= xe_max (inside Omega (4.8))",
             positive("a domain"), Default::FromField);
    v.number("verify.ye_max", ye_max, "m", "domain of smc verify: |y_e| <= ye_max", positive("a domain"),
             Default::FromField);
    v.number("verify.thetae_max", thetae_max, "rad", "domain of smc verify: |theta_e| <= thetae_max",
             positive("a domain"), Default::FromField);
    v.number("verify.ye_max_sliding", ye_max_sliding, "m", "the sliding motion (4.13) is checked on |y_e| <= it",
             positive("a domain"), Default::FromField);
    v.number("reference.x0", ref_x0, "m", "q_xr(0)");
    v.number("reference.y0", ref_y0, "m", "q_yr(0)");
    v.number("reference.theta0", ref_theta0, "rad", "theta_r(0)");
    v.number("reference.v", v_r, "m/s", "v_r", nonzero("(4.4) requires v_r != 0: no rest configuration"));
    v.number("reference.omega", omega_r, "rad/s", "omega_r");
    v.number("robot.x0", x0, "m", "q_x(0)");
    v.number("robot.y0", y0, "m", "q_y(0)");
    v.number("robot.theta0", theta0, "rad", "theta(0)");
    v.number("controller.c1", c1, "1", "sliding surface parameter of (4.9)",
             greater_than(0.5, "the domain (4.8) requires c1 > 0.5"));
    v.number("controller.eta1", eta1, "m/s^2", "reaching gain eta1 of (4.14)",
             positive("(4.14) needs positive reaching gains"));
    v.number("controller.eta2", eta2, "rad/s^2", "reaching gain eta2 of (4.14)",
             positive("(4.14) needs positive reaching gains"));
    v.choice("controller.switching", switching, switching_choices(), "switching law");
    v.number("controller.delta1", delta1, "m/s", "boundary layer of sigma1",
             positive("the boundary layer (3.45) needs delta > 0"));
    v.number("controller.delta2", delta2, "rad/s", "boundary layer of sigma2",
             positive("the boundary layer (3.45) needs delta > 0"));
  }
};

/// The hardware loop adds the wheels (4.3), the motors (4.19) and the PI (4.20).
struct WmrCh4HwParams : WmrCh4Params {
  double r = 0, R = 0, motor_a = 0, motor_b = 0, Kp = 0, Ki = 0, u_max = 0, w_max = 0;
  std::string setpoint_limit;
  std::string precision = "double";
  template <class V>
  void visit(V& v) {
    WmrCh4Params::visit(v);
    v.choice("controller.precision", precision, {"double", "float"},
             "the firmware step's arithmetic: double, or float as the firmware's float build (docs/firmware.md)",
             Default::FromField);
    v.number("hardware.r", r, "m", "wheel radius r of (4.3)", positive("(4.3)"));
    v.number("hardware.R", R, "m", "wheel separation R of (4.3)", positive("(4.3)"));
    v.number("hardware.motor_a", motor_a, "1/s", "pole a of (4.19) w' = -a w + b u", positive("a stable motor (4.19)"));
    v.number("hardware.motor_b", motor_b, "(rev/s)/(V s)", "gain b of (4.19)", positive("(4.19)"));
    v.number("hardware.Kp", Kp, "V/(rev/s)", "PI proportional gain of (4.20)", nonnegative("PI gains of (4.20) are >= 0"));
    v.number("hardware.Ki", Ki, "V/rev", "PI integral gain of (4.20)", nonnegative("PI gains of (4.20) are >= 0"));
    v.number("hardware.u_max", u_max, "V", "supply voltage, saturation of the PI output",
             positive("a supply voltage > 0"));
    v.number("hardware.w_max", w_max, "rev/s", "wheel set-point limit (0.25 * 8.7)", positive("a set-point limit > 0"));
    v.choice("hardware.setpoint_limit", setpoint_limit, {"scale", "clip", "none"},
             "scale (curvature-preserving) | clip (per wheel) | none");
  }
};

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

/// trajectory.csv's columns (ColumnDoc): the kinematic loop's, and the
/// hardware loop's wheels and motors besides.
std::vector<ColumnDoc> ch4_columns(bool hardware) {
  std::vector<ColumnDoc> c = {
      {"t", "s", "time"},
      {"qx", "m", "robot position x of (4.2)"},
      {"qy", "m", "robot position y of (4.2)"},
      {"theta", "rad", "robot heading of (4.2)"},
      {"qrx", "m", "reference position x (4.4)"},
      {"qry", "m", "reference position y (4.4)"},
      {"thetar", "rad", "reference heading (4.4)"},
      {"xe", "m", "tracking error x_e in the robot's frame (4.5)"},
      {"ye", "m", "tracking error y_e in the robot's frame (4.5)"},
      {"thetae", "rad", "heading error theta_e (4.5)"},
      {"v", "m/s", "linear velocity commanded by the SMC (4.14)"},
      {"omega", "rad/s", "angular velocity commanded by the SMC (4.14)"},
      {"sigma1", "rad", "sigma1 = c1 theta_e + atan(y_e) (4.9) (- atan(y_e) for v_r < 0, (4.18))"},
      {"sigma2", "m", "sigma2 = x_e (4.9)"},
  };
  if (hardware) {
    const std::vector<ColumnDoc> hw = {
        {"wR", "rev/s", "right motor speed w_m of (4.19) (errata: rev/s)"},
        {"wL", "rev/s", "left motor speed w_m of (4.19)"},
        {"uR", "V", "right motor voltage from the PI (4.20)"},
        {"uL", "V", "left motor voltage from the PI (4.20)"},
        {"v_actual", "m/s", "linear velocity of the robot from its wheels (4.3)"},
        {"omega_actual", "rad/s", "angular velocity of the robot from its wheels (4.3)"},
        {"wR_set", "rev/s", "right wheel set-point, inverse (4.3) of (v, omega) after the set-point limit"},
        {"wL_set", "rev/s", "left wheel set-point, inverse (4.3) of (v, omega) after the set-point limit"},
    };
    c.insert(c.end(), hw.begin(), hw.end());
  }
  return c;
}

}  // namespace

SystemDef wmr_ch4_system() {
  SystemDef d;
  d.name = "wmr-ch4";
  d.columns = ch4_columns(false);
  d.error_columns = {"xe", "ye", "thetae"};  // final_state_norm
  d.params = schema_of<WmrCh4Params>();
  d.run = [](const Scenario& sc, const Progress& progress) {
    sim::SimConfig cfg = sim_config(sc);
    cfg.progress = progress;
    const auto P = read_params<WmrCh4Params>(sc);
    WmrCh4KinematicLoop loop;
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
  d.columns = ch4_columns(true);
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
