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

struct WmrCh4Drive {
  WmrCh4Controller smc{};
  DifferentialDrive drive{};
  SetpointLimit limit{SetpointLimitKind::Scale, 2.175};  // rev/s
  DiscretePI pi_R{}, pi_L{};

  struct Output {
    Vecd<2> u_cmd = Vecd<2>::Zero();  // (v, omega) of (4.14)
    Vecd<2> w_set = Vecd<2>::Zero();  // limited wheel set-points, rev/s
    Vecd<2> volts = Vecd<2>::Zero();  // (u_R, u_L)
    Vecd<2> sigma = Vecd<2>::Zero();
    ControlStatus status = ControlStatus::Ok;
    double lambda_rcond = 0.0;
  };

  /// One sample: robot pose q, reference pose q_r and velocities, measured
  /// motor speeds (rev/s). On a singular Lambda the voltages are zero.
  Output step(double t, const Vecd<3>& q, const Vecd<3>& qr, double v_r, double omega_r,
              double wR_meas, double wL_meas) {
    Output o;
    const auto r = smc.compute(t, error_coordinates(q, qr), v_r, omega_r);  // (4.5), (4.14)
    o.sigma = r.sigma;
    o.status = r.status;
    o.lambda_rcond = r.lambda_rcond;
    if (r.status != ControlStatus::Ok) return o;
    o.u_cmd = r.u;
    constexpr double two_pi = 2.0 * kPi;
    o.w_set = limit(drive.wheel_speeds(r.u(0), r.u(1)) / two_pi);  // inverse (4.3), rev/s
    o.volts(0) = pi_R.step(o.w_set(0), wR_meas);                  // (4.20)
    o.volts(1) = pi_L.step(o.w_set(1), wL_meas);
    return o;
  }
};

}  // namespace smc
