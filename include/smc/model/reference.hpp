// Model-based reference trajectory (4.4): q_r' = S(q_r) (v_r(t), omega_r(t)),
// with v_r(t) != 0 (no rest configuration).
#pragma once

#include <cmath>

#include "smc/core/types.hpp"
#include "smc/model/unicycle.hpp"

namespace smc {

/// Reference with constant velocities (the circle of section 4.5).
struct ConstantTwistReference {
  double v_r = 0.25;
  double omega_r = 0.5;

  double v(double) const { return v_r; }
  double omega(double) const { return omega_r; }

  /// q_r'(t) of (4.4).
  template <class T>
  Vec<T, 3> derivative(double t, const Vec<T, 3>& qr) const {
    return Unicycle{}.G(t, qr) * Vec<T, 2>(T(v(t)), T(omega(t)));
  }

  /// Closed-form solution of (4.4) for constant velocities (used by tests).
  Vecd<3> exact(double t, const Vecd<3>& qr0) const {
    const double th = qr0(2) + omega_r * t;
    if (omega_r == 0.0)
      return Vecd<3>(qr0(0) + v_r * t * std::cos(qr0(2)), qr0(1) + v_r * t * std::sin(qr0(2)), th);
    const double k = v_r / omega_r;
    return Vecd<3>(qr0(0) + k * (std::sin(th) - std::sin(qr0(2))),
                   qr0(1) - k * (std::cos(th) - std::cos(qr0(2))), th);
  }
};

}  // namespace smc
