// Tracking-error coordinates of the mobile robot, (4.5)-(4.7).
#pragma once

#include <cmath>

#include "smc/core/angle.hpp"
#include "smc/core/portable_math.hpp"
#include "smc/core/types.hpp"

namespace smc {

/// T~(q) of (4.5): rotation of the world frame into the robot frame.
template <class T>
Mat<T, 3, 3> error_rotation(const T& theta) {
  using math::cos;  // bit-identical on host and firmware (core/portable_math.hpp)
  using math::sin;
  Mat<T, 3, 3> R;
  const T c = cos(theta), s = sin(theta);  // once each (a libm call costs hundreds of instructions on a Cortex-M3)
  R << c, s, T(0.0), -s, c, T(0.0), T(0.0), T(0.0), T(1.0);
  return R;
}

/// R (q_r - q) with the heading component (left unchanged by R) wrapped to (-pi, pi]:
/// the error coordinates (4.5) and (5.35) differ only in R.
template <class T>
Vec<T, 3> rotated_pose_error(const Mat<T, 3, 3>& R, const Vec<T, 3>& q, const Vec<T, 3>& qr) {
  Vec<T, 3> e = R * (qr - q);
  e(2) = wrap_angle(e(2));
  return e;
}

/// q_e = T~(q)(q_r - q) (4.5), with theta_e wrapped to (-pi, pi].
template <class T>
Vec<T, 3> error_coordinates(const Vec<T, 3>& q, const Vec<T, 3>& qr) {
  return rotated_pose_error(error_rotation(q(2)), q, qr);
}

/// The error system (4.7) as a control-affine model in x = q_e:
///   q_e' = (v_r cos th_e, v_r sin th_e, omega_r) + [[-1, y_e], [0, -x_e], [0, -1]] u
/// v_r, omega_r are the reference velocities at the current time.
struct WmrErrorSystem {
  static constexpr int nx = 3;
  static constexpr int nu = 2;
  double v_r = 0.0;
  double omega_r = 0.0;

  template <class T>
  Vec<T, 3> F(double, const Vec<T, 3>& x) const {
    using math::cos;  // bit-identical on host and firmware (core/portable_math.hpp)
    using math::sin;
    using R = real_t<T>;  // float in the firmware's float build
    return Vec<T, 3>(R(v_r) * cos(x(2)), R(v_r) * sin(x(2)), T(R(omega_r)));
  }
  template <class T>
  Mat<T, 3, 2> G(double, const Vec<T, 3>& x) const {
    Mat<T, 3, 2> G;
    G << T(-1.0), x(1), T(0.0), -x(0), T(0.0), T(-1.0);
    return G;
  }
};

}  // namespace smc
