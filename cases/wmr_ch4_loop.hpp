// Closed loops of the chapter 4 robot: kinematic (4.2) with the SMC (4.14),
// and the 100 Hz hardware loop of section 4.4.1 (DC motors (4.19), discrete
// PI (4.20), wheel mapping (4.3), set-point limit), both put together by
// sim::FeedbackLoop from a plant part, a controller part and the signals.
#pragma once

#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "smc/control/wmr_ch4.hpp"
#include "smc/control/wmr_ch4_drive.hpp"
#include "smc/model/control_affine.hpp"
#include "smc/model/dc_motor.hpp"
#include "smc/model/differential_drive.hpp"
#include "smc/model/reference.hpp"
#include "smc/model/unicycle.hpp"
#include "smc/model/wmr_error.hpp"
#include "smc/sim/controller_tape.hpp"
#include "smc/sim/grf_law.hpp"
#include "smc/sim/feedback_loop.hpp"
#include "smc/sim/signals.hpp"

namespace smc::cases {

/// What both chapter-4 loops share: reference, controller, domain, reaching test.
struct WmrCh4Common {
  ConstantTwistReference ref{};
  WmrCh4Controller ctl{};
  double c1 = 0.6;
  Vecd<2> delta = Vecd<2>(0.05, 0.01);  // reaching test |sigma_i| <= delta_i

  /// q, q_r and q_e of a state (a pointer or an array) of any scalar.
  template <class X>
  static auto q_of(const X& x) {
    return Vec<std::remove_cvref_t<decltype(x[0])>, 3>(x[0], x[1], x[2]);
  }
  template <class X>
  static auto qr_of(const X& x) {
    return Vec<std::remove_cvref_t<decltype(x[0])>, 3>(x[3], x[4], x[5]);
  }
  template <class X>
  static auto qe_of(const X& x) {
    return error_coordinates(q_of(x), qr_of(x));  // (4.5)
  }
  Vecd<2> sigma(double t, const Vecd<3>& qe) const {
    return ctl.for_direction(ref.v(t)).sigma(qe);
  }
  /// Domain (4.8) and a regular Lambda.
  sim::LoopStatus validity(double t, const Vecd<3>& qe) const {
    const DomainCheck d = wmr_ch4_domain(qe, c1, ref.v(t) >= 0.0 ? 1.0 : -1.0);
    if (!d.inside) return {sim::StopReason::LeftDomain, d.inequality, d.margin};
    return {};
  }
  template <class R>
  static sim::LoopStatus control_status(const R& r) {  // (4.14)'s texts for sim::control_status
    return sim::control_status(r, "Lambda of (4.14) is singular", "control (4.14) is not finite");
  }
  bool reached_at(double t, const Vecd<3>& qe) const {
    const Vecd<2> s = sigma(t, qe);
    return std::abs(s(0)) <= delta(0) && std::abs(s(1)) <= delta(1);
  }
};

/// The plant of the kinematic loop: the robot (4.2) driven by (v, omega) and
/// its reference (4.4); state (q, q_r).
struct WmrCh4Kinematics {
  static constexpr int nx = 6, nu = 2;
  ConstantTwistReference ref{};
  template <class S>
  void derivative(double t, const S* x, const S* u, S* dx) const {
    const Vec<S, 3> dq = Unicycle{}.G(t, WmrCh4Common::q_of(x)) * Vec<S, 2>(u[0], u[1]);  // (4.2)
    const Vec<S, 3> dqr = ref.derivative(t, WmrCh4Common::qr_of(x));                      // (4.4)
    for (int k = 0; k < 3; ++k) {
      dx[k] = dq(k);
      dx[3 + k] = dqr(k);
    }
  }
};

/// The SMC (4.14) as the loop's controller part: its domain (4.8) is checked
/// in every mode, its status (a singular Lambda) in continuous mode.
struct WmrCh4Law : WmrCh4Common {
  template <class S>
  sim::LoopStatus control(double t, const S* x, S* u) const {
    const auto r = ctl.compute<S>(t, qe_of(x), ref.v(t), ref.omega(t));
    const bool ok = r.status == ControlStatus::Ok;
    u[0] = ok ? r.u(0) : S(0.0);
    u[1] = ok ? r.u(1) : S(0.0);
    return control_status(r);
  }
  sim::LoopStatus check(double t, const double* x) const { return validity(t, qe_of(x)); }
  bool reached(double t, const double* x) const { return reached_at(t, qe_of(x)); }
};

/// What the columns of one output row read, computed once per row: q, q_r,
/// q_e (4.5), the commanded (v, omega) and sigma (4.9).
struct WmrCh4RowContext {
  Vecd<3> q, qr, qe;
  Vecd<2> u_cmd, sigma;
  WmrCh4RowContext(const WmrCh4Common& c, double t, const double* x, const Vecd<2>& cmd)
      : q(c.q_of(x)), qr(c.qr_of(x)), qe(c.qe_of(x)), u_cmd(cmd), sigma(c.sigma(t, qe)) {}
  template <class Plant>
  WmrCh4RowContext(const Plant&, const WmrCh4Law& c, double t, const double* x, const double* u)
      : WmrCh4RowContext(c, t, x, Vecd<2>(u[0], u[1])) {}
};

/// The columns both loops record (sim/signals.hpp), declared once.
template <class Plant, class Law>
sim::SignalList<Plant, Law, WmrCh4RowContext> wmr_ch4_common_signals() {
  using Row = sim::SignalRow<Plant, Law, WmrCh4RowContext>;
  return {
      {"t", "s", "time", [](const Row& r) { return r.t; }},
      {"qx", "m", "robot position x of (4.2)", [](const Row& r) { return r.ctx.q(0); }},
      {"qy", "m", "robot position y of (4.2)", [](const Row& r) { return r.ctx.q(1); }},
      {"theta", "rad", "robot heading of (4.2)", [](const Row& r) { return r.ctx.q(2); }},
      {"qrx", "m", "reference position x (4.4)", [](const Row& r) { return r.ctx.qr(0); }},
      {"qry", "m", "reference position y (4.4)", [](const Row& r) { return r.ctx.qr(1); }},
      {"thetar", "rad", "reference heading (4.4)", [](const Row& r) { return r.ctx.qr(2); }},
      {"xe", "m", "tracking error x_e in the robot's frame (4.5)", [](const Row& r) { return r.ctx.qe(0); }},
      {"ye", "m", "tracking error y_e in the robot's frame (4.5)", [](const Row& r) { return r.ctx.qe(1); }},
      {"thetae", "rad", "heading error theta_e (4.5)", [](const Row& r) { return r.ctx.qe(2); }},
      {"v", "m/s", "linear velocity commanded by the SMC (4.14)", [](const Row& r) { return r.ctx.u_cmd(0); }},
      {"omega", "rad/s", "angular velocity commanded by the SMC (4.14)", [](const Row& r) { return r.ctx.u_cmd(1); }},
      {"sigma1", "rad", "sigma1 = c1 theta_e + atan(y_e) (4.9) (- atan(y_e) for v_r < 0, (4.18))",
       [](const Row& r) { return r.ctx.sigma(0); }},
      {"sigma2", "m", "sigma2 = x_e (4.9)", [](const Row& r) { return r.ctx.sigma(1); }},
  };
}

using WmrCh4KinematicSignalList = sim::SignalList<WmrCh4Kinematics, WmrCh4Law, WmrCh4RowContext>;
inline const WmrCh4KinematicSignalList& wmr_ch4_signals() {
  static const WmrCh4KinematicSignalList l = wmr_ch4_common_signals<WmrCh4Kinematics, WmrCh4Law>();
  return l;
}
using WmrCh4Signals = sim::DeclaredSignals<WmrCh4Kinematics, WmrCh4Law, WmrCh4RowContext>;

/// Pure kinematics, continuous or sampled control.
using WmrCh4KinematicLoop = sim::FeedbackLoop<WmrCh4Kinematics, WmrCh4Law, WmrCh4Signals>;

/// The plant of the hardware loop of section 4.4.1: the robot driven by its
/// wheels (4.3), the reference (4.4) and the two DC motors (4.19) driven by
/// the voltages; state (q, q_r, w_mR, w_mL), motor speeds in rev/s (errata).
struct WmrCh4Robot {
  static constexpr int nx = 8, nu = 2;
  ConstantTwistReference ref{};
  DifferentialDrive drive{};
  DcMotor motor{};
  template <class S>
  Vec<S, 2> body_velocity(const S* x) const {
    return drive.body_velocity<S>(2.0 * kPi * x[6], 2.0 * kPi * x[7]);  // (4.3), wheel rad/s
  }
  template <class S>
  void derivative(double t, const S* x, const S* volts, S* dx) const {
    const Vec<S, 2> vw = body_velocity(x);
    const Vec<S, 3> dq = Unicycle{}.G(t, WmrCh4Common::q_of(x)) * vw;  // (4.2) driven by the wheels
    const Vec<S, 3> dqr = ref.derivative(t, WmrCh4Common::qr_of(x));  // (4.4)
    for (int k = 0; k < 3; ++k) {
      dx[k] = dq(k);
      dx[3 + k] = dqr(k);
    }
    dx[6] = motor.derivative<S>(x[6], volts[0]);  // (4.19)
    dx[7] = motor.derivative<S>(x[7], volts[1]);
  }
};

/// The controller part of the hardware loop: the firmware step WmrCh4Drive
/// ((4.14) -> inverse (4.3) -> limit -> PI (4.20)), the code that runs on
/// the robot, once per sample; its voltages are held until the next.
struct WmrCh4Firmware : WmrCh4Common {
  WmrCh4Drive fw{};
  WmrCh4Drive::Output held{};
  /// controller.precision = float: the same step in float (fw.cast<float>(),
  /// the firmware's float build), its inputs rounded to float, its outputs
  /// widened back; fw_float is made from fw at the first sample.
  bool float_precision = false;
  std::optional<BasicWmrCh4Drive<float>> fw_float;
  /// When set, every sample's inputs and outputs (firmware/laws/wmr_ch4_drive.hpp).
  std::shared_ptr<sim::ControllerTape> tape;

  static std::shared_ptr<sim::ControllerTape> make_tape() {
    auto t = std::make_shared<sim::ControllerTape>();
    t->law = "wmr-ch4-drive";
    t->inputs = {"t", "qx", "qy", "theta", "qrx", "qry", "thetar", "v_r", "omega_r", "wR", "wL"};
    t->outputs = {"uR", "uL", "v", "omega", "wR_set", "wL_set", "sigma1", "sigma2"};
    return t;
  }

  /// Processor-in-the-loop (smc run --pil): the sample's inputs go to the
  /// firmware, its outputs come back; null: the host computes them.
  std::shared_ptr<sim::ControllerLink> link;

  sim::LoopStatus step(double t, const double* x, double* volts) {
    const double in[11] = {t, x[0], x[1], x[2], x[3], x[4], x[5], ref.v(t), ref.omega(t), x[6], x[7]};
    if (link) {
      double o[8];
      const bool ok = link->exchange(in, o);
      held.volts = Vecd<2>(o[0], o[1]);
      held.u_cmd = Vecd<2>(o[2], o[3]);
      held.w_set = Vecd<2>(o[4], o[5]);
      held.sigma = Vecd<2>(o[6], o[7]);
      held.status = ControlStatus::Ok;
      held.lambda_rcond = 0.0;
      if (tape) tape->push(in, o);
      volts[0] = held.volts(0);
      volts[1] = held.volts(1);
      if (ok) return {};
      return {sim::StopReason::SingularControl,
              "the firmware's law refused the sample (Lambda of (4.14) singular, or u not finite)", 0.0};
    }
    if (float_precision) {
      if (!fw_float) fw_float = fw.cast<float>();
      float f[11];
      for (int k = 0; k < 11; ++k) f[k] = static_cast<float>(in[k]);
      using V3 = Vec<float, 3>;
      const auto o = fw_float->step(f[0], V3(f[1], f[2], f[3]), V3(f[4], f[5], f[6]), f[7], f[8], f[9], f[10]);
      held.u_cmd = o.u_cmd.cast<double>();
      held.w_set = o.w_set.cast<double>();
      held.volts = o.volts.cast<double>();
      held.sigma = o.sigma.cast<double>();
      held.status = o.status;
      held.lambda_rcond = o.lambda_rcond;
    } else {
      held = fw.step(in[0], Vecd<3>(in[1], in[2], in[3]), Vecd<3>(in[4], in[5], in[6]), in[7], in[8], in[9], in[10]);
    }
    if (tape) {
      const double out[8] = {held.volts(0), held.volts(1), held.u_cmd(0), held.u_cmd(1),
                             held.w_set(0), held.w_set(1), held.sigma(0), held.sigma(1)};
      tape->push(in, out);
    }
    volts[0] = held.volts(0);
    volts[1] = held.volts(1);
    return control_status(held);
  }
  sim::LoopStatus check(double t, const double* x) const { return validity(t, qe_of(x)); }
  bool reached(double t, const double* x) const { return reached_at(t, qe_of(x)); }
};

/// The hardware loop's row: the common part with the held (v, omega) command.
struct WmrCh4HardwareRowContext : WmrCh4RowContext {
  WmrCh4HardwareRowContext(const WmrCh4Robot&, const WmrCh4Firmware& c, double t, const double* x, const double*)
      : WmrCh4RowContext(c, t, x, c.held.u_cmd) {}
};

/// The hardware loop's columns: the common ones, then wheels and motors.
using WmrCh4HardwareSignalList = sim::SignalList<WmrCh4Robot, WmrCh4Firmware, WmrCh4HardwareRowContext>;
inline const WmrCh4HardwareSignalList& wmr_ch4_hardware_signals() {
  using Row = sim::SignalRow<WmrCh4Robot, WmrCh4Firmware, WmrCh4HardwareRowContext>;
  static const WmrCh4HardwareSignalList l = [] {
    WmrCh4HardwareSignalList c;
    for (auto& s : wmr_ch4_common_signals<WmrCh4Robot, WmrCh4Firmware>())
      c.push_back({s.name, s.unit, s.meaning, [v = s.value](const Row& r) {
                     return v({r.plant, r.law, r.t, r.x, r.u, r.ctx});  // the common part of the context
                   }});
    const WmrCh4HardwareSignalList hw = {
        {"wR", "rev/s", "right motor speed w_m of (4.19) (errata: rev/s)", [](const Row& r) { return r.x[6]; }},
        {"wL", "rev/s", "left motor speed w_m of (4.19)", [](const Row& r) { return r.x[7]; }},
        {"uR", "V", "right motor voltage from the PI (4.20)", [](const Row& r) { return r.u[0]; }},
        {"uL", "V", "left motor voltage from the PI (4.20)", [](const Row& r) { return r.u[1]; }},
        {"v_actual", "m/s", "linear velocity of the robot from its wheels (4.3)",
         [](const Row& r) { return r.plant.body_velocity(r.x)(0); }},
        {"omega_actual", "rad/s", "angular velocity of the robot from its wheels (4.3)",
         [](const Row& r) { return r.plant.body_velocity(r.x)(1); }},
        {"wR_set", "rev/s", "right wheel set-point, inverse (4.3) of (v, omega) after the set-point limit",
         [](const Row& r) { return r.law.held.w_set(0); }},
        {"wL_set", "rev/s", "left wheel set-point, inverse (4.3) of (v, omega) after the set-point limit",
         [](const Row& r) { return r.law.held.w_set(1); }},
    };
    c.insert(c.end(), hw.begin(), hw.end());
    return c;
  }();
  return l;
}
using WmrCh4HardwareSignals = sim::DeclaredSignals<WmrCh4Robot, WmrCh4Firmware, WmrCh4HardwareRowContext>;

using WmrCh4HardwareLoop = sim::FeedbackLoop<WmrCh4Robot, WmrCh4Firmware, WmrCh4HardwareSignals>;

}  // namespace smc::cases
