// The decentralised law (8.33)-(8.34) of one car of the three-car following
// system of section 8.5 (system vehicle-following, cases/vehicle_following.cpp),
// built by control/vehicle_following_law.hpp from the case's values in
// smc_case.hpp, as the host simulated it (the model's tan, sin, cos, atan are
// smc::math's). One image per car: build with -DSMC_SUBSYSTEM=i (1..3). The
// image reads (t, x_i), the car's own state of (8.49) (lateral and spacing
// error in m, heading error in rad, speed error in m/s, steering angle in rad),
// and writes (F_i, omega_i, sigma_i1, sigma_i2): traction force in N, steering
// rate in rad/s, and sigma_i of (8.17); laws/decentralised_state.hpp runs the step.
#pragma once

#include "laws/subsystem.hpp"
#include "smc/control/vehicle_following_law.hpp"

namespace smc_case {

inline constexpr const char* kLaw = "ch8-s" SMC_LAW_STR(SMC_SUBSYSTEM);
inline constexpr int kNx = 5, kNu = 2;

inline smc::VehicleFollowingSmc make_law() {
  smc::VehicleFollowing3 sys;
  sys.v0 = v0;
  sys.ts = ts;
  sys.k1 = k1;
  sys.k2 = k2;
  return smc::vehicle_following_law(sys, kSubsystem, beta_next[kSubsystem], zeta0[kSubsystem], zeta1[kSubsystem],
                                    alpha[kSubsystem], n, eps);
}

}  // namespace smc_case
