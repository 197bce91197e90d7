// The pendulum's model (5.1), sliding function (5.9) and bounds (5.2)-(5.3),
// on any scalar (double, autodiff, intervals; float on the firmware). Bare
// metal (smc/core and smc/model headers only): the plug-in (pendulum.cpp)
// and the firmware smc export writes (pendulum_law.hpp) run this same code.
#pragma once

#include <cmath>

#include <smc/core/portable_math.hpp>
#include <smc/core/types.hpp>

namespace pendulum {

using smc::Mat;
using smc::Vec;

struct Pendulum {
  static constexpr int nx = 2, nu = 1;
  double g = 9.81, l = 0.5, m = 0.2, b0 = 0.3;
  template <class T>
  Vec<T, 2> F(double, const Vec<T, 2>& x) const {
    using smc::math::sin;  // bit-identical on host and firmware (smc/core/portable_math.hpp)
    return Vec<T, 2>(x(1), -(g / l) * sin(x(0)) - b0 * x(1));
  }
  template <class T>
  Mat<T, 2, 1> G(double, const Vec<T, 2>&) const {
    Mat<T, 2, 1> G;
    G << T(0.0), T(1.0 / (m * l * l));
    return G;
  }
};
struct Sigma {  // sigma = omega - pole theta (5.9)
  double pole = -2.0;
  template <class T>
  Vec<T, 1> operator()(const Vec<T, 2>& x) const {
    return Vec<T, 1>(x(1) - pole * x(0));
  }
};
struct NoMismatch {  // ||Psi|| <= delta = 0 (5.2)
  template <class S>
  S operator()(const Pendulum&, double, const Vec<S, 2>&) const {
    return S(0.0);
  }
};
struct Mu {  // ||Phi|| <= mu = m l^2 (db |omega| + D) (5.3)
  double db = 0.0, D = 0.0;
  template <class S>
  S operator()(const Pendulum& p, double, const Vec<S, 2>& x) const {
    using std::abs;
    return p.m * p.l * p.l * (db * abs(x(1)) + D);
  }
};
}  // namespace pendulum
