// The reference curves of chapter 5.
#pragma once

#include <array>
#include <cmath>

#include "smc/core/autodiff.hpp"
#include "smc/core/types.hpp"

namespace smc {

/// Lemniscate (5.57)-(5.58): x = sin(2 pi t / 6), y = sin(2 pi t / 3).
struct LemniscateCurve {
  template <class T>
  Vec<T, 2> operator()(const T& t) const {
    using std::sin;
    return Vec<T, 2>(sin(2.0 * kPi * t / 6.0), sin(2.0 * kPi * t / 3.0));
  }
  std::array<double, 0> breakpoints() const { return {}; }
};

/// Smoothed sharp corner (5.59)-(5.60), beta > 0; (5.60) as corrected in the
/// errata: q_ry = 1 - sqrt(beta/(16+beta)) for t >= 4 (continuous).
struct CornerCurve {
  double beta = 0.81;
  template <class T>
  Vec<T, 2> operator()(const T& t) const {
    using std::sqrt;
    const double tv = value_of_deep(t);
    const double s16 = std::sqrt(16.0 + beta);
    T x = T(0.0) * t;  // keeps the derivative structure of t
    if (tv >= 4.0 - beta) {
      const T a = t + (beta - 4.0);
      x = (sqrt(a * a + beta) - std::sqrt(beta)) / s16;
    }
    T y = T(0.0) * t + (1.0 - std::sqrt(beta / (16.0 + beta)));
    if (tv < 4.0) {
      const T b = t - 4.0;
      y = 1.0 - sqrt(b * b + beta) / s16;
    }
    return Vec<T, 2>(x, y);
  }
  std::array<double, 2> breakpoints() const { return {4.0 - beta, 4.0}; }

 private:
  static double value_of_deep(double v) { return v; }
  template <class D>
  static double value_of_deep(const Eigen::AutoDiffScalar<D>& v) {
    return value_of_deep(v.value());
  }
};

/// The experiment curve (5.64)-(5.65): x = 0.05 t, y = 0.16/((0.05 t - 0.5)^2 + 0.16) - 0.3902.
struct ExperimentCurve {
  template <class T>
  Vec<T, 2> operator()(const T& t) const {
    const T a = 0.05 * t - 0.5;
    return Vec<T, 2>(0.05 * t, 0.16 / (a * a + 0.16) - 0.3902);
  }
  std::array<double, 0> breakpoints() const { return {}; }
};

}  // namespace smc
