// The robot in the generalised regular form, section 5.5.
//   coordinates (5.35): x = T~(q)(q_r - q), T~ = [[-s, c, 0], [c, s, 0], [0, 0, 1]]
//     (x1 lateral error, x21 longitudinal error, x22 heading error wrapped to (-pi, pi])
//   error system (5.36): x' = F(t,x) + G(t,x)(u + Phi) + Psi
//     F = (v_r sin x22, v_r cos x22, omega_r),  G = [[0, -x21], [-1, x1], [0, -1]]
//   sliding function (5.45): sigma = (k1 x21, k2 x22) + (0, x1/sqrt(c + x1^2 + x21^2))
//   bounds (5.43)-(5.44) on Psi1 and Phi.
#pragma once

#include <cmath>

#include "smc/core/angle.hpp"
#include "smc/core/portable_math.hpp"
#include "smc/core/types.hpp"
#include "smc/model/wmr_error.hpp"

namespace smc {

/// T~(q) of (5.35); an involution (T~ T~ = I), so T~^{-1} = T~.
template <class T>
Mat<T, 3, 3> grf_rotation(const T& theta) {
  using math::cos;  // bit-identical on host and firmware (core/portable_math.hpp)
  using math::sin;
  Mat<T, 3, 3> R;
  const T c = cos(theta), s = sin(theta);  // once each (a libm call costs hundreds of instructions on a Cortex-M3)
  R << -s, c, T(0.0), c, s, T(0.0), T(0.0), T(0.0), T(1.0);
  return R;
}

/// x = T(q) of (5.35), heading error wrapped to (-pi, pi].
template <class T>
Vec<T, 3> grf_coordinates(const Vec<T, 3>& q, const Vec<T, 3>& qr) {
  return rotated_pose_error(grf_rotation(q(2)), q, qr);
}

/// The error system (5.36), partitioned as (5.40)-(5.41): x1 = x(0), x2 = (x(1), x(2)).
struct WmrGrfErrorSystem {
  static constexpr int nx = 3;
  static constexpr int nu = 2;
  double v_r = 0.0;
  double omega_r = 0.0;

  template <class T>
  Vec<T, 3> F(double, const Vec<T, 3>& x) const {
    using math::cos;  // bit-identical on host and firmware (core/portable_math.hpp)
    using math::sin;
    using R = real_t<T>;  // float in the firmware's float build
    return Vec<T, 3>(R(v_r) * sin(x(2)), R(v_r) * cos(x(2)), T(R(omega_r)));
  }
  template <class T>
  Mat<T, 3, 2> G(double, const Vec<T, 3>& x) const {
    Mat<T, 3, 2> G;
    G << T(0.0), -x(1), T(-1.0), x(0), T(0.0), T(-1.0);
    return G;
  }
};

/// sigma(x) = K x2 + phi(x1, x2) of (5.45), K = diag(k1, k2).
struct WmrGrfSigma {
  double k1 = 1.0;
  double k2 = 1.0;
  double c = 0.01;

  Vecd<2> K() const { return Vecd<2>(k1, k2); }
  template <class T>
  Vec<T, 2> phi(const Vec<T, 3>& x) const {
    using std::sqrt;
    using R = real_t<T>;
    return Vec<T, 2>(T(0.0), x(0) / sqrt(R(c) + square(x(0)) + square(x(1))));
  }
  template <class T>
  Vec<T, 2> operator()(const Vec<T, 3>& x) const {
    const Vec<T, 2> p = phi(x);
    using R = real_t<T>;
    return Vec<T, 2>(R(k1) * x(1) + p(0), R(k2) * x(2) + p(1));
  }
  /// sigma and J = d sigma/dx in closed form (the law (5.27) reads both; the
  /// tests check J against autodiff): with r = c + x1^2 + x21^2,
  ///   J = [[0, k1, 0], [(c + x21^2)/r^(3/2), -x1 x21/r^(3/2), k2]].
  template <class T>
  auto value_and_jacobian(const Vec<T, 3>& x) const {
    using std::sqrt;
    using R = real_t<T>;
    struct Result {
      Vec<T, 2> value;
      Mat<T, 2, 3> jacobian;
    } out;
    const T r = R(c) + square(x(0)) + square(x(1));
    const T s = sqrt(r);
    const T inv3 = T(R(1)) / (r * s);
    out.value = Vec<T, 2>(R(k1) * x(1), R(k2) * x(2) + x(0) / s);
    out.jacobian << T(R(0)), T(R(k1)), T(R(0)), (R(c) + square(x(1))) * inv3, -x(0) * x(1) * inv3, T(R(k2));
    return out;
  }
};

/// delta(t,x) of (5.43): ||Psi1|| <= sin^2(x22) sqrt(x21^2 + alpha) + 0.1 |x1 x21| sqrt(x21^2 + alpha).
struct WmrGrfDelta {
  double alpha = 5e-5;
  template <class Model, class X>
  typename X::Scalar operator()(const Model&, double, const X& x) const {
    using S = typename X::Scalar;
    using std::abs;
    using math::sin;
    using std::sqrt;
    using R = real_t<S>;
    const S s = sin(x(2));
    const S r = sqrt(x(1) * x(1) + R(alpha));
    return s * s * r + R(0.1) * abs(x(0) * x(1)) * r;
  }
};

/// mu(t,x) of (5.44): ||Phi|| <= 0.5 ||x|| + 0.6 |v_r omega_r|.
struct WmrGrfMu {
  template <class Model, class X>
  typename X::Scalar operator()(const Model& m, double, const X& x) const {
    using R = real_t<typename X::Scalar>;
    return R(0.5) * x.norm() + R(0.6) * std::abs(R(m.v_r) * R(m.omega_r));
  }
};

}  // namespace smc
