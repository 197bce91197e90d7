// The decentralised law (6.28) of vehicle i of the highway platoon, section
// 6.5.2 (model/vehicle.hpp: the vehicle (3.95)-(3.97), its error coordinates
// (6.62)-(6.64), the bounds PlatoonBounds), in the coordinates z_i = T x_i of
// (6.6): u_i = 220 + (6.28), reading x_i only. The host's closed loop
// (cases/platoon_loop.hpp) and the firmware image of each vehicle
// (firmware/laws/platoon.hpp) build it with platoon_law.
// No heap, no exceptions, no I/O.
#pragma once

#include <cstddef>

#include "smc/control/bounds.hpp"
#include "smc/control/decentralised_smc.hpp"
#include "smc/control/switching_law.hpp"
#include "smc/core/types.hpp"
#include "smc/model/vehicle.hpp"

namespace smc {

/// Known effects of x_i, b-rows in z: Gamma^b_ii(z_i) + Gamma^b_(i+1)i(z_i).
struct PlatoonKnown {
  Matd<3, 3> T = Matd<3, 3>::Identity(), Tinv = Matd<3, 3>::Identity();
  double q1 = 0.0, q2 = 0.0;  // Xi_ii = (q1 x2^2, q2 x2^2, 0)
  bool has_follower = false;
  template <class S>
  Vec<S, 1> operator()(double, const Vec<S, 3>& z) const {
    const Vec<S, 3> x = Tinv.template cast<S>() * z;
    const S x2s = x(1) * x(1);
    S g = T(2, 0) * q1 * x2s + T(2, 1) * q2 * x2s;  // [T Xi_ii]^b
    if (has_follower) g += T(2, 0) * (-x(1));      // [T Xi_(i+1)i]^b, Xi = (-x_i2, 0, 0)
    return Vec<S, 1>(g);
  }
};

/// The law's view of the model's bounds (model/vehicle.hpp), for vehicle i:
/// rho_i(t, z_i) and sum_j mu_ji(t, z_i) of (6.28); zeta_i = 200 + c_i ||z_i||.
using PlatoonRho = SubsystemRho<PlatoonBounds, std::size_t>;
using PlatoonMu = SubsystemMu<PlatoonBounds, std::size_t>;
using PlatoonZeta = AffineNormBound;
using PlatoonLaw = DecentralisedSmc<3, 1, PlatoonKnown, PlatoonRho, PlatoonMu, PlatoonZeta>;

/// c_i of zeta_i = 200 + c_i ||z_i||: with the printed bounds of six cars
/// the couplings nu_1, nu_3 of (6.29) need 0.32 and 0.192 (docs/cases.md,
/// ahs-platoon6); 0 otherwise.
inline double platoon_zeta_slope(std::size_t i, bool printed) {
  return printed ? (i == 0 ? 0.32 : (i == 2 ? 0.192 : 0.0)) : 0.0;
}

/// The law (6.28) of vehicle i (0-based) of n: T of (6.6) and its inverse,
/// the last row (A3, A4) of T A T^{-1} (6.7) and B2 = [T B]^b, q1, q2 of
/// Xi_ii (6.65), the bounds, the boundary layer eps of sgn(z_i^b).
inline PlatoonLaw platoon_law(const Vehicle& p, const Matd<3, 3>& T, const Matd<3, 3>& Tinv, const Matd<1, 2>& A3,
                              double A4, double B2, double q1, double q2, const PlatoonBounds& bounds, std::size_t i,
                              std::size_t n, bool printed, double eps) {
  PlatoonLaw w;
  w.T = T;
  w.A3 = A3;
  w.A4 = Matd<1, 1>::Constant(A4);
  w.B2 = Matd<1, 1>::Constant(B2);
  w.offset = Vecd<1>(p.cruise_force());  // u_i = 220 + (6.28)
  w.known = PlatoonKnown{T, Tinv, q1, q2, i + 1 < n};
  w.rho = PlatoonRho{bounds, i};
  w.mu = PlatoonMu{bounds, i};
  w.zeta = PlatoonZeta{200.0, platoon_zeta_slope(i, printed)};
  w.law = SwitchingLaw<1>{SwitchingKind::ElementwiseBoundaryLayer, Vecd<1>(eps)};
  return w;
}

}  // namespace smc
