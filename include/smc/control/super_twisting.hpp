// The super-twisting algorithm (second-order sliding mode), for a sliding
// variable of relative degree one: with the known part of sigma' cancelled
// (u = Gamma_G^{-1}(w - Gamma_F) for the GRF SMC, B2^{-1}(w - ...) for the
// decentralised (6.28)), the loop is sigma' = w + d(t) with an unknown d,
// and per channel k
//   w_k = -k1_k |sigma_k|^(1/2) sign(sigma_k) + v_k,   v_k' = -k2_k sign(sigma_k)      (ST)
// (Levant 1993; Levant 1998, Automatica 34(3):379-384, docs/super-twisting.md).
// Vector sigma: the channels are decoupled by the cancellation (the input
// matrix of sigma' is the identity), so each runs the scalar algorithm with
// its own gains: the multivariable form used here.
//
// Gain conditions (Levant 1998, Theorem 1, for |d_k'| <= L_k): k2_k > L_k and
//   k1_k^2 >= 4 L_k (k2_k + L_k) / (k2_k - L_k)
// give sigma = sigma' = 0 in finite time; the law is continuous in sigma, so
// a sampled implementation (period Ts) keeps |sigma| = O(Ts^2) and
// |sigma'| = O(Ts) (Levant 1993, the accuracy of second-order sliding), where
// the first-order sign law keeps |sigma| = O(Ts).
//
// At a sample the integrator v advances by explicit Euler, as the firmware
// runs it: w(t_k) from v(t_k), then v(t_k + Ts) = v(t_k) - Ts k2 sign(sigma(t_k)).
// No heap, no exceptions, no I/O.
#pragma once

#include <algorithm>
#include <cmath>
#include <concepts>

#include "smc/core/types.hpp"

namespace smc {

template <int M>
struct SuperTwisting {
  Vecd<M> k1 = Vecd<M>::Ones();  // proportional gain of |sigma|^(1/2)
  Vecd<M> k2 = Vecd<M>::Ones();  // integral gain of sign(sigma)

  /// One sample in plain floating point F (double; float in the firmware's
  /// float build, where the gains are rounded to float): w at sigma from the
  /// integrator v, then v advanced by Ts.
  template <std::floating_point F>
  Vec<F, M> step(const Vec<F, M>& sigma, F Ts, Vec<F, M>& v) const {
    using std::abs;
    using std::sqrt;
    Vec<F, M> w;
    for (int k = 0; k < M; ++k) {
      const F s = sigma(k);
      const F sg = s > F(0) ? F(1) : (s < F(0) ? F(-1) : F(0));
      w(k) = -F(k1(k)) * sqrt(abs(s)) * sg + v(k);  // (ST)
      v(k) -= Ts * F(k2(k)) * sg;                   // v' = -k2 sign(sigma), explicit Euler
    }
    return w;
  }
};

/// The margin of Levant's sufficient gain conditions for one channel with
/// |d'| <= L (L >= 0): min(k2 - L, k1^2 - 4 L (k2 + L)/(k2 - L)) when k2 > L,
/// else k2 - L (<= 0). Positive: the conditions hold; in the units of k2
/// (the first term) and of k1^2 (the second). On any scalar S with min (double;
/// an interval for smc verify --certify); k2_above_L says which branch (the
/// gains are constants: their values decide).
template <class S>
S super_twisting_gain_margin(const S& k1, const S& k2, const S& L, bool k2_above_L) {
  if (!k2_above_L) return S(k2 - L);
  using std::min;
  const S a = k2 - L, b = k1 * k1 - 4.0 * L * (k2 + L) / (k2 - L);
  return S(min(a, b));
}
inline double super_twisting_gain_margin(double k1, double k2, double L) {
  return super_twisting_gain_margin<double>(k1, k2, L, k2 > L);
}

/// The smallest k1 that meets Levant's condition for given k2; infinite when
/// k2 <= L (no k1 helps).
inline double super_twisting_min_k1(double k2, double L) {
  if (!(k2 > L)) return HUGE_VAL;
  return std::sqrt(4.0 * L * (k2 + L) / (k2 - L));
}

}  // namespace smc
