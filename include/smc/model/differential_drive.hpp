// Differential-drive wheel mapping (4.3), with R the wheel separation
// (errata: (4.3) is the one to use, (5.61)'s r/(2b) only if b = R/2):
//   v = (r/2)(w_R + w_L),  omega = (r/R)(w_R - w_L)      wheel speeds in rad/s
// and its inverse w_R = v/r + R omega/(2r), w_L = v/r - R omega/(2r).
#pragma once

#include "smc/core/types.hpp"

namespace smc {

struct DifferentialDrive {
  double r = 0.0315;  // wheel radius, m
  double R = 0.09;    // wheel separation, m

  /// (4.3): wheel speeds (rad/s) -> (v, omega).
  Vecd<2> body_velocity(double wR, double wL) const { return body_velocity<double>(wR, wL); }
  /// The same on any scalar (AD for the stiff solver's Jacobian).
  template <class T>
  Vec<T, 2> body_velocity(const T& wR, const T& wL) const {
    return Vec<T, 2>(0.5 * r * (wR + wL), r / R * (wR - wL));
  }
  /// inverse of (4.3): (v, omega) -> (w_R, w_L) in rad/s.
  /// In the precision F of its arguments (float in the firmware's float build).
  template <class F>
  Vec<F, 2> wheel_speeds(F v, F omega) const {
    const F r_ = F(r), R_ = F(R);
    return Vec<F, 2>(v / r_ + R_ * omega / (F(2) * r_), v / r_ - R_ * omega / (F(2) * r_));
  }
};

}  // namespace smc
