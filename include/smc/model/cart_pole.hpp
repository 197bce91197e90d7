// An inverted pendulum on a cart whose drive takes an acceleration command
// (not in the thesis; cases/cart_pole.cpp, docs/adding-a-system.md), in the
// generalised regular form (5.1): the model, the sliding function (5.9) and
// the bounds (5.2)-(5.3) of its GRF SMC (5.27), on any scalar. Bare metal:
// the exported firmware (firmware/laws/cart_pole.hpp) runs the same code.
//
//   p' = v,  theta' = (w - cos(theta) v)/l,  w' = g sin(theta) - sin(theta) theta' v,  v' = u
// in x = (p, theta, w, v) with w = l theta' + cos(theta) v: G = (0, 0, 0, 1).
#pragma once

#include <cmath>

#include "smc/core/portable_math.hpp"
#include "smc/core/types.hpp"

namespace smc {

struct CartPole {
  static constexpr int nx = 4, nu = 1;
  double l = 0.5, g = 9.81;
  template <class T>
  Vec<T, 4> F(double, const Vec<T, 4>& x) const {
    using math::cos;  // bit-identical on host and firmware (core/portable_math.hpp)
    using math::sin;
    const T th_dot = (x(2) - cos(x(1)) * x(3)) / l;
    return Vec<T, 4>(x(3), th_dot, g * sin(x(1)) - sin(x(1)) * th_dot * x(3), T(0.0));
  }
  template <class T>
  Mat<T, 4, 1> G(double, const Vec<T, 4>&) const {
    Mat<T, 4, 1> G;
    G << T(0.0), T(0.0), T(0.0), T(1.0);
    return G;
  }
};

struct CartPoleSigma {  // sigma = v + K x1 (5.9), x1 = (p, theta, w)
  Vecd<3> K = Vecd<3>::Zero();
  template <class T>
  Vec<T, 1> operator()(const Vec<T, 4>& x) const {
    return Vec<T, 1>(x(3) + K(0) * x(0) + K(1) * x(1) + K(2) * x(2));
  }
};
struct CartPoleDelta {  // ||Psi|| <= delta = d1 |sin theta| (5.2): Psi = (0, 0, l Psi_w, 0)
  double d1 = 0.0;
  template <class S>
  S operator()(const CartPole&, double, const Vec<S, 4>& x) const {
    using math::sin;
    using std::abs;
    return d1 * abs(sin(x(1)));
  }
};
struct CartPoleMu {  // ||Phi|| <= mu = m0 + m1 |v| (5.3)
  double m0 = 0.0, m1 = 0.0;
  template <class S>
  S operator()(const CartPole&, double, const Vec<S, 4>& x) const {
    using std::abs;
    return m0 + m1 * abs(x(3));
  }
};

}  // namespace smc
