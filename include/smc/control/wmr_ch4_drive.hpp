// What runs on the robot at every sample (section 4.4.1, 100 Hz on the
// thesis's Cortex-M3): the SMC (4.14) gives (v, omega); the inverse of (4.3)
// gives wheel set-points; the set-point limit keeps them reachable; a
// discrete PI (4.20) per wheel gives the motor voltages. Motor speeds are in
// rev/s (errata for (4.19)). Allocation-free; no exceptions, no I/O.
#pragma once

#include "smc/control/pi_speed.hpp"
#include "smc/control/setpoint_limit.hpp"
#include "smc/control/wmr_ch4.hpp"
#include "smc/core/types.hpp"
#include "smc/model/differential_drive.hpp"
#include "smc/model/wmr_error.hpp"

namespace smc {

/// The step in the precision Real: double (the host's simulation, the
/// firmware's double build) or float (the firmware's float build: every
/// operation of (4.5), (4.14), (4.3), the limit and (4.20) in float; the
/// PI's gains and state are Real, the other parameters are stored as double
/// and rounded to float where the law uses them).
template <class Real>
struct BasicWmrCh4Drive {
  using V2 = Vec<Real, 2>;
  using V3 = Vec<Real, 3>;
  WmrCh4Controller smc{};
  DifferentialDrive drive{};
  SetpointLimit limit{SetpointLimitKind::Scale, 2.175};  // rev/s
  BasicDiscretePI<Real> pi_R{}, pi_L{};

  struct Output {
    V2 u_cmd = V2::Zero();  // (v, omega) of (4.14)
    V2 w_set = V2::Zero();  // limited wheel set-points, rev/s
    V2 volts = V2::Zero();  // (u_R, u_L)
    V2 sigma = V2::Zero();
    ControlStatus status = ControlStatus::Ok;
    double lambda_rcond = 0.0;
  };

  /// One sample: robot pose q, reference pose q_r and velocities, measured
  /// motor speeds (rev/s). On a singular Lambda the voltages are zero.
  Output step(Real t, const V3& q, const V3& qr, Real v_r, Real omega_r, Real wR_meas, Real wL_meas) {
    Output o;
    const auto r = smc.template compute<Real>(t, error_coordinates(q, qr), v_r, omega_r);  // (4.5), (4.14)
    o.sigma = r.sigma;
    o.status = r.status;
    o.lambda_rcond = r.lambda_rcond;
    if (r.status != ControlStatus::Ok) return o;
    o.u_cmd = r.u;
    const Real two_pi = Real(2.0 * kPi);
    o.w_set = limit.template apply<Real>(V2(drive.wheel_speeds(r.u(0), r.u(1)) / two_pi));  // inverse (4.3), rev/s
    o.volts(0) = pi_R.step(o.w_set(0), wR_meas);                                            // (4.20)
    o.volts(1) = pi_L.step(o.w_set(1), wL_meas);
    return o;
  }

  /// The same step (parameters and PI state) in another precision.
  template <class To>
  BasicWmrCh4Drive<To> cast() const {
    BasicWmrCh4Drive<To> d;
    d.smc = smc;
    d.drive = drive;
    d.limit = limit;
    d.pi_R = pi_R.template cast<To>();
    d.pi_L = pi_L.template cast<To>();
    return d;
  }
};

using WmrCh4Drive = BasicWmrCh4Drive<double>;

}  // namespace smc
