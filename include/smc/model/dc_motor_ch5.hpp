// DC motor with armature current, (5.62)-(5.63):
//   w_m' = (K_t/J_m) i_m - T_L/J_m,   i_m' = -(K_e/L_m) w_m - (R_m/L_m) i_m + u_v/L_m,   y = w_m
// Implemented as printed (errata: L_m is in henry, the load term is -T_L/J_m;
// the printed K_e = 1.04 V s/rad and K_t = 0.034 N m/A are not SI-consistent,
// where they would be equal).
#pragma once

#include "smc/core/types.hpp"

namespace smc {

struct DcMotorWithCurrent {
  double J = 0.0012;   // kg m^2
  double L = 0.0054;   // H
  double Kt = 0.034;   // N m/A
  double Ke = 1.04;    // V s/rad
  double R = 2.4;      // ohm
  double TL = 0.0;     // load torque, N m

  /// (5.62): state (w_m, i_m), input voltage u_v, on any scalar (autodiff:
  /// the Jacobian of the stiff solver).
  template <class S>
  Vec<S, 2> derivative(const Vec<S, 2>& s, const S& u_v) const {
    return Vec<S, 2>(Kt / J * s(1) - TL / J, -Ke / L * s(0) - R / L * s(1) + u_v / L);
  }
  Matd<2, 2> A() const {
    Matd<2, 2> a;
    a << 0.0, Kt / J, -Ke / L, -R / L;
    return a;
  }
  Vecd<2> B() const { return Vecd<2>(0.0, 1.0 / L); }
  /// Steady-state speed per volt with no load: Kt / (Kt Ke) = 1/Ke.
  double dc_gain() const { return 1.0 / Ke; }
};

}  // namespace smc
