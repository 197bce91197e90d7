// Closed loops of the chapter 4 robot: kinematic (4.2) with the SMC (4.14),
// and the 100 Hz hardware loop of section 4.4.1 (DC motors (4.19), discrete
// PI (4.20), wheel mapping (4.3), set-point limit).
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "smc/control/wmr_ch4.hpp"
#include "smc/control/wmr_ch4_drive.hpp"
#include "smc/model/control_affine.hpp"
#include "smc/model/dc_motor.hpp"
#include "smc/model/differential_drive.hpp"
#include "smc/model/reference.hpp"
#include "smc/model/unicycle.hpp"
#include "smc/model/wmr_error.hpp"
#include "smc/sim/simulate.hpp"

namespace smc::cases {

/// What both chapter-4 loops share: reference, controller, domain, reaching test.
struct WmrCh4Common {
  ConstantTwistReference ref{};
  WmrCh4Controller ctl{};
  double c1 = 0.6;
  Vecd<2> delta = Vecd<2>(0.05, 0.01);  // reaching test |sigma_i| <= delta_i

  template <class S>
  static Vecd<3> q_of(const S& x) {
    return Vecd<3>(x[0], x[1], x[2]);
  }
  template <class S>
  static Vecd<3> qr_of(const S& x) {
    return Vecd<3>(x[3], x[4], x[5]);
  }
  template <class S>
  static Vecd<3> qe_of(const S& x) {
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
  static sim::LoopStatus control_status(const WmrCh4Controller::Result& r) {
    if (r.status == ControlStatus::SingularLambda)
      return {sim::StopReason::SingularControl, "Lambda of (4.14) is singular", r.lambda_rcond};
    if (r.status == ControlStatus::NonFinite)
      return {sim::StopReason::NonFinite, "control (4.14) is not finite", 0.0};
    return {};
  }
  void fill_common(double t, const Vecd<3>& q, const Vecd<3>& qr, const Vecd<3>& qe,
                   const Vecd<2>& u, double* row) const {
    const Vecd<2> s = sigma(t, qe);
    const double vals[] = {t, q(0), q(1), q(2), qr(0), qr(1), qr(2), qe(0), qe(1), qe(2),
                           u(0), u(1), s(0), s(1)};
    for (int i = 0; i < 14; ++i) row[i] = vals[i];
  }
  static std::vector<std::string> common_columns() {
    return {"t",  "qx", "qy", "theta",  "qrx", "qry",    "thetar",
            "xe", "ye", "thetae", "v", "omega", "sigma1", "sigma2"};
  }
  bool reached_at(double t, const Vecd<3>& qe) const {
    const Vecd<2> s = sigma(t, qe);
    return std::abs(s(0)) <= delta(0) && std::abs(s(1)) <= delta(1);
  }
};

/// Pure kinematics, continuous control: state (q, q_r).
struct WmrCh4KinematicLoop : WmrCh4Common {
  using State = std::array<double, 6>;
  bool sampled = false;
  Vecd<2> u_held = Vecd<2>::Zero();

  Vecd<2> control(double t, const State& x) {
    const auto r = ctl.compute(t, qe_of(x), ref.v(t), ref.omega(t));
    return r.status == ControlStatus::Ok ? r.u : Vecd<2>::Zero();
  }
  std::vector<std::string> columns() const { return common_columns(); }
  void derivative(double t, const State& x, State& dx) {
    const Vecd<2> u = sampled ? u_held : control(t, x);
    const Vecd<3> dq = Unicycle{}.G(t, q_of(x)) * u;  // (4.2)
    const Vecd<3> dqr = ref.derivative(t, qr_of(x));  // (4.4)
    dx = {dq(0), dq(1), dq(2), dqr(0), dqr(1), dqr(2)};
  }
  sim::LoopStatus sample(double t, const State& x) {
    const auto r = ctl.compute(t, qe_of(x), ref.v(t), ref.omega(t));
    u_held = r.u;
    return control_status(r);
  }
  sim::LoopStatus check(double t, const State& x) {
    const Vecd<3> qe = qe_of(x);
    if (auto s = validity(t, qe); !s.ok()) return s;
    if (sampled) return {};
    return control_status(ctl.compute(t, qe, ref.v(t), ref.omega(t)));
  }
  bool reached(double t, const State& x) const { return reached_at(t, qe_of(x)); }
  void record(double t, const State& x, double* row) {
    fill_common(t, q_of(x), qr_of(x), qe_of(x), sampled ? u_held : control(t, x), row);
  }
};

/// The hardware loop of section 4.4.1 at Ts: state (q, q_r, w_mR, w_mL),
/// motor speeds in rev/s (errata). At each sample the firmware step
/// WmrCh4Drive runs ((4.14) -> inverse (4.3) -> limit -> PI (4.20)); its
/// voltages are held until the next sample and drive the motors (4.19).
struct WmrCh4HardwareLoop : WmrCh4Common {
  using State = std::array<double, 8>;
  WmrCh4Drive fw{};  // the code that runs on the robot
  DcMotor motor{};
  WmrCh4Drive::Output held{};

  Vecd<2> body_velocity(const State& x) const {
    return fw.drive.body_velocity(2.0 * kPi * x[6], 2.0 * kPi * x[7]);  // (4.3), wheel rad/s
  }
  std::vector<std::string> columns() const {
    auto c = common_columns();
    for (const char* n : {"wR", "wL", "uR", "uL", "v_actual", "omega_actual", "wR_set", "wL_set"})
      c.emplace_back(n);
    return c;
  }
  void derivative(double t, const State& x, State& dx) const {
    const Vecd<2> vw = body_velocity(x);
    const Vecd<3> dq = Unicycle{}.G(t, q_of(x)) * vw;  // (4.2) driven by the wheels
    const Vecd<3> dqr = ref.derivative(t, qr_of(x));  // (4.4)
    dx = {dq(0), dq(1), dq(2), dqr(0), dqr(1), dqr(2),
          motor.derivative(x[6], held.volts(0)),       // (4.19)
          motor.derivative(x[7], held.volts(1))};
  }
  sim::LoopStatus sample(double t, const State& x) {
    held = fw.step(t, q_of(x), qr_of(x), ref.v(t), ref.omega(t), x[6], x[7]);
    if (held.status == ControlStatus::SingularLambda)
      return {sim::StopReason::SingularControl, "Lambda of (4.14) is singular", held.lambda_rcond};
    if (held.status == ControlStatus::NonFinite)
      return {sim::StopReason::NonFinite, "control (4.14) is not finite", 0.0};
    return {};
  }
  sim::LoopStatus check(double t, const State& x) const { return validity(t, qe_of(x)); }
  bool reached(double t, const State& x) const { return reached_at(t, qe_of(x)); }
  void record(double t, const State& x, double* row) const {
    fill_common(t, q_of(x), qr_of(x), qe_of(x), held.u_cmd, row);
    const Vecd<2> vw = body_velocity(x);
    const double extra[] = {x[6], x[7], held.volts(0), held.volts(1), vw(0), vw(1),
                            held.w_set(0), held.w_set(1)};
    for (int i = 0; i < 8; ++i) row[14 + i] = extra[i];
  }
};

}  // namespace smc::cases
