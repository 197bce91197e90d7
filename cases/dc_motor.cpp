// DC motor (5.62) with a discrete PI speed loop, constant and sine set-points
// (cf. Figs. 5.7-5.8). The thesis gives no PI gains for this motor: the
// scenario files choose them (docs/cases.md).
#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include "registry.hpp"
#include "smc/design/certify.hpp"
#include "smc/sim/feedback_loop.hpp"
#include "smc/control/pi_speed.hpp"
#include "smc/model/dc_motor_ch5.hpp"

namespace smc::cases {

namespace {

struct Setpoint {
  bool sine = false;
  double value = 5.0, amplitude = 0.0, frequency = 0.5;
  double operator()(double t) const {
    return sine ? value + amplitude * std::sin(2.0 * kPi * frequency * t) : value;
  }
};

/// The plant part: the motor (5.62) with its current.
struct MotorPlant {
  static constexpr int nx = 2, nu = 1;  // (w_m rad/s, i_m A); u_v V
  DcMotorWithCurrent motor{};
  template <class S>
  void derivative(double, const S* s, const S* u, S* ds) const {
    const Vec<S, 2> d = motor.derivative<S>(Vec<S, 2>(s[0], s[1]), u[0]);  // (5.62)
    ds[0] = d(0);
    ds[1] = d(1);
  }
};
/// The controller part: the discrete PI on the measured speed y = w_m (5.63).
struct MotorPI {
  DiscretePI pi{};
  Setpoint w_set{};
  double tol = 0.1;  // reaching test |e| <= tol
  sim::LoopStatus step(double t, const double* s, double* u) {
    u[0] = pi.step(w_set(t), s[0]);
    return {};
  }
  bool reached(double t, const double* s) const { return std::abs(w_set(t) - s[0]) <= tol; }
};
/// trajectory.csv's columns, declared once (sim/signals.hpp): recorded and documented from here.
using MotorRow = sim::SignalRow<MotorPlant, MotorPI>;
const sim::SignalList<MotorPlant, MotorPI>& motor_signals() {
  static const sim::SignalList<MotorPlant, MotorPI> s = {
      {"t", "s", "time", [](const MotorRow& r) { return r.t; }},
      {"w_m", "rad/s", "motor speed w_m of (5.62) (the printed K_e is in V s/rad)", [](const MotorRow& r) { return r.x[0]; }},
      {"i_m", "A", "armature current i_m of (5.62)", [](const MotorRow& r) { return r.x[1]; }},
      {"u_v", "V", "armature voltage u_v from the PI (5.63)", [](const MotorRow& r) { return r.u[0]; }},
      {"w_set", "rad/s", "speed set-point", [](const MotorRow& r) { return r.law.w_set(r.t); }},
      {"error", "rad/s", "set-point minus speed, w_set - w_m", [](const MotorRow& r) { return r.law.w_set(r.t) - r.x[0]; }},
  };
  return s;
}
using MotorLoop = sim::FeedbackLoop<MotorPlant, MotorPI, sim::DeclaredSignals<MotorPlant, MotorPI>>;

struct MotorParams {
  SimParams sim;
  DcMotorWithCurrent motor{};
  double Kp = 0, Ki = 0, u_max = 0;
  std::string setpoint = "constant";
  Setpoint w_set{};
  double tolerance = 0;
  template <class V>
  void visit(V& v) {
    sim.visit(v);
    v.number("motor.J", motor.J, "kg m^2", "inertia J_m of (5.62)", positive("(5.62)"));
    v.number("motor.L", motor.L, "H", "inductance L_m of (5.62)", positive("(5.62)"));
    v.number("motor.Kt", motor.Kt, "N m/A", "torque constant K_t", positive("(5.62)"));
    v.number("motor.Ke", motor.Ke, "V s/rad", "back-emf constant K_e", positive("(5.62)"));
    v.number("motor.R", motor.R, "ohm", "resistance R_m", positive("(5.62)"));
    v.number("motor.TL", motor.TL, "N m", "load torque T_L of (5.62)");
    v.number("pi.Kp", Kp, "V/(rad/s)", "PI proportional gain", nonnegative("PI gains are >= 0"));
    v.number("pi.Ki", Ki, "V/rad", "PI integral gain", nonnegative("PI gains are >= 0"));
    v.number("pi.u_max", u_max, "V", "supply voltage (PI output saturation)", positive("a supply voltage"));
    v.choice("setpoint.kind", setpoint, {"constant", "sine"}, "constant | sine");
    w_set.sine = setpoint == "sine";  // derived from the choice just read
    v.number("setpoint.value", w_set.value, "rad/s", "constant part");
    v.number("setpoint.amplitude", w_set.amplitude, "rad/s", "sine amplitude", nonnegative("an amplitude"));
    v.number("setpoint.frequency", w_set.frequency, "Hz", "sine frequency", nonnegative("a frequency"));
    v.number("setpoint.tolerance", tolerance, "rad/s", "reaching test |w* - w_m| <= tolerance",
             positive("a tolerance"));
  }
};

/// One run: the PI (5.63) on the motor (5.62), sampled at sim.Ts.
CaseRun run_motor(const Scenario& sc, const Progress& progress) {
  sim::SimConfig cfg = sim_config(sc);
  cfg.progress = progress;
  if (cfg.mode != sim::Mode::Sampled)
    throw InputError(fmt::format("{}: sim.mode = {}: the PI speed loop is discrete, use sim.mode = sampled",
                                 sc.values.at("sim.mode").where, sc.text("sim.mode")));
  const auto P = read_params<MotorParams>(sc);
  MotorLoop loop;
  loop.signals.list = &motor_signals();
  loop.plant.motor = P.motor;
  MotorPI& c = loop.controller;
  c.pi = DiscretePI{P.Kp, P.Ki, cfg.Ts, P.u_max, 0.0};
  c.w_set = P.w_set;
  c.tol = P.tolerance;
  CaseRun run;
  run.result = sim::simulate(loop, {0.0, 0.0}, cfg);
  const auto& r = run.result;
  auto& m = run.metrics;
  double s2 = 0.0, mx = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < r.rows; ++i) {
    if (r.at(i, 0) < 1.0) continue;
    const double e = r.at(i, 5);
    s2 += e * e;
    mx = std::max(mx, std::abs(e));
    ++n;
  }
  m["error_rms_after_1s"] = n ? std::sqrt(s2 / static_cast<double>(n)) : 0.0;
  m["error_max_after_1s"] = mx;
  add_max_abs_u(m, r, {"u_v"});
  m["final_state_norm"] = r.rows ? std::hypot(r.at(r.rows - 1, 1), r.at(r.rows - 1, 2)) : 0.0;
  m["motor_dc_gain_rad_per_s_per_V"] = 1.0 / P.motor.Ke;
  m["in_domain"] = true;
  return run;
}

/// The checks: the motor's open-loop poles and the sampled loop's spectral radius.
VerifyReport verify_motor(const Scenario& sc) {
  const auto P = read_params<MotorParams>(sc);
  const DcMotorWithCurrent& mo = P.motor;
  const double Ts = P.sim.Ts, Kp = P.Kp, Ki = P.Ki;
  VerifyReport rep;
  rep.domain = "linear loop (PI unsaturated)";
  // open-loop poles of (5.62)
  Eigen::EigenSolver<Matd<2, 2>> es(mo.A());
  const double re_max = es.eigenvalues().real().maxCoeff();
  ConditionReport c1;
  c1.id = "Motor model (5.62)";
  c1.equation = "(5.62)";
  c1.statement = "the motor is open-loop stable: Re(lambda(A)) < 0";
  c1.verdict = re_max < 0 ? design::Verdict::Holds : design::Verdict::Fails;
  c1.margin = -re_max;
  c1.margin_meaning = fmt::format("-max Re(lambda); poles {:.4g}, {:.4g} 1/s", es.eigenvalues()(0).real(),
                                  es.eigenvalues()(1).real());
  c1.thesis_claim = "model matches the measured motor (Fig. 5.7)";
  c1.agrees = c1.verdict == design::Verdict::Holds;
  c1.note = fmt::format("printed K_t = {} N m/A and K_e = {} V s/rad differ; in SI they are equal (errata)",
                        mo.Kt, mo.Ke);
  design::attach(c1, design::hurwitz({c1.id, c1.equation, c1.statement,
                                      "min(-trace, det) of A (Routh-Hurwitz; > 0: open-loop stable)"},
                                     mo.A()));
  rep.conditions.push_back(c1);
  // sampled closed loop: ZOH-discretised motor + the PI of control/pi_speed.hpp;
  // z_k = (w_k, i_k, I_{k-1}); I_k = I_{k-1} + Ts e_k; u_k = Kp e_k + Ki I_k; e_k = -w_k (r = 0),
  // so z_{k+1} = Phi z_k with Phi = [A_d + B_d K^T; (-Ts, 0, 1)], K = (-(Kp + Ki Ts), 0, Ki),
  // [A_d B_d] the top rows of E = exp([A B; 0 0] Ts)
  rep.conditions.push_back(design::evaluate(
      design::shared_spec(design::sampled_loop_stable(
          {"Sampled PI speed loop", "(5.62) + PI at Ts",
           fmt::format("the ZOH loop at Ts = {} s is Schur stable: max |lambda| < 1", Ts),
           "1 - spectral radius of the closed-loop map"},
          mo.A(), mo.B(), Ts,
          [Kp, Ki, Ts](const auto& E) {
            using S = typename std::remove_cvref_t<decltype(E)>::Scalar;
            using M = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
            const S k0 = S(-(S(Kp) + S(Ki) * S(Ts))), k2 = S(Ki);
            M Phi = M::Constant(3, 3, S(0.0));
            for (int i = 0; i < 2; ++i) {
              Phi(i, 0) = E(i, 0) + E(i, 2) * k0;
              Phi(i, 1) = E(i, 1);
              Phi(i, 2) = E(i, 2) * k2;
            }
            Phi(2, 0) = S(-Ts);
            Phi(2, 2) = S(1.0);
            return M(Phi);
          })),
      design::SamplingOptions{}, "tracking performance as expected (Fig. 5.8; gains not printed)", true));
  return rep;
}

}  // namespace

SystemDef dc_motor_system() {
  SystemDef d;
  d.name = "dc-motor-ch5";
  d.columns = columns_of(motor_signals());
  d.modes = {"sampled"};  // the PI speed loop is discrete
  d.error_columns = {"error"};  // final_state_norm
  d.params = schema_of<MotorParams>();
  d.run = run_motor;
  d.verify = verify_motor;
  d.figures_for = [](const Scenario& sc) {
    const std::string kind = read_params<MotorParams>(sc).setpoint;
    return std::vector<FigureSpec>{
        {fmt::format("fig5_8_motor_{}.png", kind), fmt::format("Fig. 5.8: motor speed loop, {} set-point", kind),
         {{{"w_set", "w_m"}, "speed (rad/s)", "t", "t (s)", {"set-point", "$\\omega_m$ (5.62)"}, {"k--", "-"}},
          {{"u_v"}, "voltage (V)", "t", "t (s)", {"$u_v$"}},
          {{"i_m"}, "current (A)", "t", "t (s)", {"$i_m$"}}}},
        phase_portrait(fmt::format("motor_phase_{}.png", kind), "phase portrait of the motor (5.62)", "w_m",
                       "$\\omega_m$ (rad/s)", "i_m", "$i_m$ (A)", "motor state"),
    };
  };
  return d;
}

SMC_REGISTER_SYSTEM(dc_motor_system);

}  // namespace smc::cases
