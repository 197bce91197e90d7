// The decentralised law (6.28) of tank i of the CSTR cascade, section 6.5.1
// (model/cstr.hpp: the cascade (3.89)-(3.94), its bounds CstrBounds), in the
// coordinates z_i = T x_i of (6.6), x_i the deviation from Table 6.2, reading
// x_i only. The host's closed loop (cases/cstr_loop.hpp) and the firmware
// image of each tank (firmware/laws/cstr.hpp) build it with cstr_law.
// No heap, no exceptions, no I/O.
#pragma once

#include "smc/control/bounds.hpp"
#include "smc/control/decentralised_smc.hpp"
#include "smc/control/switching_law.hpp"
#include "smc/core/types.hpp"
#include "smc/model/cstr.hpp"

namespace smc {

/// sum_j Gamma^b_ji(t, z_i): [T Xi_ii(T^{-1} z)]^b plus the effect c z_i2 on the downstream tank.
struct CstrKnown {
  const CstrCascade* p = nullptr;
  int i = 0;
  Matd<2, 2> T = Matd<2, 2>::Identity(), Tinv = Matd<2, 2>::Identity();
  double c_down = 0.0;  // F/V of the downstream tank's inflow from this one
  template <class S>
  Vec<S, 1> operator()(double, const Vec<S, 2>& z) const {
    const Vec<S, 2> x = Tinv.template cast<S>() * z;
    const Vec<S, 2> g = T.template cast<S>() * p->Xi_ii<S>(i, x);
    return Vec<S, 1>(g(1) + c_down * z(1));
  }
};

/// The law's view of the model's bounds (model/cstr.hpp), for tank i:
/// rho_i(t, z_i) and sum_j mu_ji(t, z_i) of (6.28); zeta_i = base_i + c_i ||z_i||.
using CstrRho = SubsystemRho<CstrBounds>;
using CstrMu = SubsystemMu<CstrBounds>;
using CstrZeta = AffineNormBound;
using CstrLaw = DecentralisedSmc<2, 1, CstrKnown, CstrRho, CstrMu, CstrZeta>;

/// The law (6.28) of tank i (0-based) of the cascade `p` (which must outlive
/// the law: Xi_ii is the model's): T of (6.6) and its inverse, A3, A4 of
/// T A_i T^{-1} (6.7), B2 = [T B_i]^b, zeta_i = zeta_base + zeta_c ||z_i||,
/// the boundary layer eps of sgn(z_i2).
inline CstrLaw cstr_law(const CstrCascade& p, const Matd<2, 2>& T, const Matd<2, 2>& Tinv, double A3, double A4,
                        double B2, int i, double zeta_base, double zeta_c, double eps) {
  CstrLaw w;
  w.T = T;
  w.A3 = Matd<1, 1>::Constant(A3);
  w.A4 = Matd<1, 1>::Constant(A4);
  w.B2 = Matd<1, 1>::Constant(B2);
  const int down = (i + 1) % 3;  // the tank fed by tank i
  w.known = CstrKnown{&p, i, T, Tinv, p.Fup(down) / p.V[down]};
  w.rho = CstrRho{CstrBounds{Tinv}, i};
  w.mu = CstrMu{CstrBounds{Tinv}, i};
  w.zeta = CstrZeta{zeta_base, zeta_c};
  w.law = SwitchingLaw<1>{SwitchingKind::ElementwiseBoundaryLayer, Vecd<1>(eps)};
  return w;
}

}  // namespace smc
