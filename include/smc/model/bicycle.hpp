// Bicycle kinematics, section 3.3 (a model the thesis describes but never
// controls): q = (x, y, theta, phi), rear wheel at (x, y), heading theta,
// steering angle phi, wheelbase l; neither wheel slips laterally:
//   Pfaffian constraints (3.75)-(3.76): A(q) q' = 0,
//     A(q) = [[sin th, -cos th, 0, 0], [sin(th + phi), -cos(th + phi), -l cos phi, 0]]
//   kinematic model (3.77): q' = S(q) u, u = (v, steering rate),
//     S(q) = [[cos th, 0], [sin th, 0], [tan(phi)/l, 0], [0, 1]]
// The thesis writes 1/r in S and l in A; A S = 0 holds only with r = l (the
// wheelbase): (A S)_21 = sin(phi) (1 - l/r). Both are the wheelbase here
// (docs/cases.md).
#pragma once

#include <cmath>

#include "smc/core/types.hpp"

namespace smc {

struct Bicycle {
  static constexpr int nx = 4;  // q = (x, y, theta, phi)
  static constexpr int nu = 2;  // u = (v, steering rate)
  double l = 1.0;               // wheelbase, m

  template <class T>
  Vec<T, 4> F(double, const Vec<T, 4>&) const {
    return Vec<T, 4>::Zero();  // driftless
  }
  /// S(q) of (3.77); its columns span the null space of A(q) (3.76).
  template <class T>
  Mat<T, 4, 2> G(double, const Vec<T, 4>& q) const {
    using std::cos;
    using std::sin;
    using std::tan;
    Mat<T, 4, 2> S;
    S << cos(q(2)), T(0.0), sin(q(2)), T(0.0), tan(q(3)) / l, T(0.0), T(0.0), T(1.0);
    return S;
  }
  /// A(q) of the Pfaffian constraints (3.76).
  template <class T>
  Mat<T, 2, 4> constraint(const Vec<T, 4>& q) const {
    using std::cos;
    using std::sin;
    Mat<T, 2, 4> A;
    A << sin(q(2)), -cos(q(2)), T(0.0), T(0.0), sin(q(2) + q(3)), -cos(q(2) + q(3)), -l * cos(q(3)), T(0.0);
    return A;
  }
};

}  // namespace smc
