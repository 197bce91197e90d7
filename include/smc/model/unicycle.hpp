// Unicycle / two-wheeled mobile robot kinematics, sections 3.3 and 4.2.
//   Pfaffian constraint (3.71)-(3.73) = (4.1): A(q) q' = 0,  A(q) = [sin th, -cos th, 0]
//   kinematic model (3.74) = (4.2):           q' = S(q) u,  u = (v, omega)
#pragma once

#include <cmath>

#include "smc/core/types.hpp"

namespace smc {

struct Unicycle {
  static constexpr int nx = 3;  // q = (q_x, q_y, theta)
  static constexpr int nu = 2;  // u = (v, omega)

  template <class T>
  Vec<T, 3> F(double, const Vec<T, 3>&) const {
    return Vec<T, 3>::Zero();  // driftless
  }
  /// S(q) of (4.2); its columns span the null space of A(q) (4.1).
  template <class T>
  Mat<T, 3, 2> G(double, const Vec<T, 3>& q) const {
    using std::cos;
    using std::sin;
    Mat<T, 3, 2> S;
    S << cos(q(2)), T(0.0), sin(q(2)), T(0.0), T(0.0), T(1.0);
    return S;
  }
  /// A(q) of the Pfaffian constraint (4.1).
  template <class T>
  static Mat<T, 1, 3> constraint(const Vec<T, 3>& q) {
    using std::cos;
    using std::sin;
    Mat<T, 1, 3> A;
    A << sin(q(2)), -cos(q(2)), T(0.0);
    return A;
  }
};

}  // namespace smc
