// A random function of time bounded by 1 at every instant: the building block
// of the admissible uncertainty realisations a sweep draws (`smc sweep`,
// docs/sweeps.md). A case multiplies it by its bound function, so the
// realisation respects the bound at every t and for every state:
//   W(t) = f * sum_k a_k sin(w_k t + p_k),  a_k >= 0, sum_k a_k = 1, 0 <= f <= 1
// hence |W(t)| <= f <= 1. The parameters are drawn on the host
// (sim/sample.hpp); evaluating W is bare metal (no heap, no I/O).
#pragma once

#include <array>
#include <cmath>

namespace smc {

struct RandomWave {
  static constexpr int kTerms = 3;
  double f = 0.0;                       // scale, a fraction of the bound in [0, 1]
  std::array<double, kTerms> a{};       // weights, >= 0, summing to 1
  std::array<double, kTerms> w{};       // angular frequencies (rad per unit of the case's time)
  std::array<double, kTerms> p{};       // phases (rad)

  double operator()(double t) const {
    double s = 0.0;
    for (int k = 0; k < kTerms; ++k) s += a[k] * std::sin(w[k] * t + p[k]);
    return f * s;
  }
};

/// m waves, for a vector realisation bounded in the Euclidean norm:
/// (W_1(t), ..., W_m(t)) / sqrt(m) has norm <= 1 at every t.
template <int M>
struct RandomWaves {
  std::array<RandomWave, M> w{};
  double operator()(int j, double t) const { return w[static_cast<unsigned>(j)](t) / std::sqrt(double(M)); }
};

}  // namespace smc
