// The decentralised law (7.31) of subsystem i of section 7.4 (the
// interconnected system (7.40)-(7.45), model/grf_interconnected.hpp): the
// library's GRF SMC (5.27) on X_i, Gamma_i = (d sigma_i/dX_i) G_i of (7.9) by
// autodiff, with the terms of (7.31) that X_i carries. The host's closed loop
// (cases/grf_interconnected.cpp) and the exported firmware of each subsystem
// (firmware/laws/grf_interconnected.hpp) build it with grf_interconnected_law.
// No heap, no exceptions, no I/O.
#pragma once

#include "smc/control/grf_smc.hpp"
#include "smc/control/switching_law.hpp"
#include "smc/core/types.hpp"
#include "smc/model/grf_interconnected.hpp"

namespace smc {

/// rho_i(t, X_i) of (7.12), in GrfSmc's bound form (model, t, x) -> S.
struct GrfInterconnectedRho {
  GrfInterconnected3 sys{};
  int i = 0;
  template <class M, class S>
  S operator()(const M&, double, const Vec<S, 3>& x) const {
    return sys.rho(i, x);
  }
};

/// The interconnection terms of (7.31) that X_i carries:
///   sum_j epsilon_j^{-1} (Xi^a_ji(X_i))^2 + sum_j Xi^b_ji(X_i) + N epsilon_i beta_i.
/// (7.31) prints Xi^a_ji(||X_j||); its proof, (7.33) and (7.36), has
/// Xi^a_ji(||X_i||): the effect of X_i on subsystem j, as a decentralised law needs.
struct GrfInterconnectionGain {
  GrfInterconnected3 sys{};
  int i = 0;
  double epsilon = 0.5, beta = 1.0;
  template <class M, class S>
  S operator()(const M&, double, const Vec<S, 3>& x) const {
    S k = S(GrfInterconnected3::N * epsilon * beta);
    for (int j = 0; j < GrfInterconnected3::N; ++j) {
      const S xa = sys.xi_a(j, i, x);
      k += xa * xa / epsilon + sys.xi_b(j, i, x);
    }
    return k;
  }
};

using GrfInterconnectedSmc = GrfSmc<GrfSubsystem7, GrfSigma7, ZeroBound, GrfInterconnectedRho, GrfInterconnectionGain>;

/// The law (7.31) of subsystem i (0-based): sigma_i of (7.6) with beta_i, c_i,
/// the reaching gain zeta_i, epsilon_j of (7.31), and the element-wise
/// boundary layer eps of sgn(sigma_i).
inline GrfInterconnectedSmc grf_interconnected_law(const GrfInterconnected3& sys, int i, double beta, double c,
                                                   double zeta, double epsilon, double eps) {
  GrfInterconnectedSmc w;
  w.sigma = GrfSigma7{beta, c};
  w.mu = GrfInterconnectedRho{sys, i};
  w.gain = GrfInterconnectionGain{sys, i, epsilon, beta};
  w.eta = Vecd<2>::Constant(zeta);
  w.law = SwitchingLaw<2>{SwitchingKind::ElementwiseBoundaryLayer, Vecd<2>::Constant(eps)};
  return w;
}

}  // namespace smc
