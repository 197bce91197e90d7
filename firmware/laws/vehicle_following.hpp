// The decentralised law (8.33)-(8.34) of one car of the three-car following
// system of section 8.5 (system vehicle-following, cases/vehicle_following.cpp),
// built by control/vehicle_following_law.hpp from the case's values in
// smc_case.hpp, as the host simulated it (the model's tan, sin, cos, atan are
// smc::math's). One image per car: build with -DSMC_SUBSYSTEM=i (1..3). The
// image reads (t, x_i), the car's own state of (8.49) (lateral and spacing
// error in m, heading error in rad, speed error in m/s, steering angle in rad),
// and writes (F_i, omega_i, sigma_i1, sigma_i2): traction force in N, steering
// rate in rad/s, and sigma_i of (8.17).
#pragma once

#include <cmath>

#include "smc/control/vehicle_following_law.hpp"
#include "smc/model/interconnected.hpp"

#ifndef SMC_SUBSYSTEM
#define SMC_SUBSYSTEM 0
#endif
#define SMC_LAW_STR2(x) #x
#define SMC_LAW_STR(x) SMC_LAW_STR2(x)

namespace smc_case {
static_assert(SMC_SUBSYSTEM >= 1 && SMC_SUBSYSTEM <= kSubsystems,
              "a decentralised law: configure with -DSMC_SUBSYSTEM=i, i = 1..kSubsystems (one image per subsystem)");
inline constexpr int kSubsystem = SMC_SUBSYSTEM - 1;  // 0-based
}  // namespace smc_case

namespace smc_fw {

template <class Real>
struct Law {
  static constexpr const char* kName = "ch8-s" SMC_LAW_STR(SMC_SUBSYSTEM);
  static constexpr int kIn = 6;   // t, x_i1..x_i5
  static constexpr int kOut = 4;  // F_i, omega_i, sigma_i1, sigma_i2

  smc::VehicleFollowingSmc law = [] {
    using namespace smc_case;
    smc::VehicleFollowing3 sys;
    sys.v0 = v0;
    sys.ts = ts;
    sys.k1 = k1;
    sys.k2 = k2;
    return smc::vehicle_following_law(sys, kSubsystem, beta_next[kSubsystem], zeta0[kSubsystem], zeta1[kSubsystem],
                                      alpha[kSubsystem], n, eps);
  }();

  /// One sample of (8.33); false when an input is not finite.
  bool step(const Real* in, Real* out) {
    const Real x[5] = {in[1], in[2], in[3], in[4], in[5]};
    const smc::GlobalStateView<5, Real> X(x, 1);  // this car's own state only
    const smc::Vec<Real, 2> u = law.control(static_cast<double>(in[0]), X.local(0));  // (8.33)
    const smc::Vecd<2> s = law.sigma(smc::Vecd<5>(in[1], in[2], in[3], in[4], in[5]));  // (8.17)
    out[0] = u(0);
    out[1] = u(1);
    out[2] = static_cast<Real>(s(0));
    out[3] = static_cast<Real>(s(1));
    return std::isfinite(static_cast<double>(out[0])) && std::isfinite(static_cast<double>(out[1]));
  }
};

}  // namespace smc_fw
