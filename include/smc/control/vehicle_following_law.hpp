// The decentralised law (8.33)-(8.34) of car i of the three-car following
// system of section 8.5 (model/vehicle_following.hpp), knowing only the
// nominal g_i and reading x_i only. The host's closed loop
// (cases/vehicle_following.cpp) and the firmware image of each car
// (firmware/laws/vehicle_following.hpp) build it with vehicle_following_law.
// No heap, no exceptions, no I/O.
#pragma once

#include "smc/control/bounds.hpp"
#include "smc/control/input_distribution_smc.hpp"
#include "smc/control/switching_law.hpp"
#include "smc/model/vehicle_following.hpp"

namespace smc {

using VehicleFollowingSmc =
    InputDistributionSmc<3, 2, VehicleFollowingCar, VehicleFollowingCarried, ConstantBound, AffineNormBound>;

/// The law (8.33) of car i (0-based): beta_next the follower's beta_{i+1} of
/// (8.18) (0 for the last car), zeta_i = zeta0 + zeta1 ||x_i||, alpha_i of
/// Assumption 8.2, n_i of (8.33), the element-wise boundary layer eps.
inline VehicleFollowingSmc vehicle_following_law(const VehicleFollowing3& sys, int i, double beta_next, double zeta0,
                                                 double zeta1, double alpha, double n, double eps) {
  VehicleFollowingSmc w;
  w.sub = VehicleFollowingCar{sys, i};
  w.carried = VehicleFollowingCarried{sys, i, beta_next};
  w.rho = ConstantBound{sys.rho_bound[i]};
  w.zeta = AffineNormBound{zeta0, zeta1};
  w.alpha = alpha;
  w.n = n;
  w.law = SwitchingLaw<2>{SwitchingKind::ElementwiseBoundaryLayer, Vecd<2>::Constant(eps)};
  return w;
}

}  // namespace smc
