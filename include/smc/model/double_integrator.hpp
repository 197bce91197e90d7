// Double integrator (3.12)-(3.13): x1' = x2, x2' = u.
#pragma once

#include "smc/core/types.hpp"

namespace smc {

struct DoubleIntegrator {
  static constexpr int nx = 2;
  static constexpr int nu = 1;

  // (3.13): A = [[0, 1], [0, 0]], B = [0; 1]
  template <class T>
  Vec<T, 2> F(double, const Vec<T, 2>& x) const {
    return Vec<T, 2>(x(1), T(0.0));
  }
  template <class T>
  Mat<T, 2, 1> G(double, const Vec<T, 2>&) const {
    return Mat<T, 2, 1>(T(0.0), T(1.0));
  }
};

}  // namespace smc
