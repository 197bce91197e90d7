// Angle helpers. Heading errors are wrapped to (-pi, pi] (spec/conventions.md).
#pragma once

#include <cmath>

#include "smc/core/types.hpp"

namespace smc {

/// Wrap an angle to (-pi, pi].
inline double wrap_angle(double a) {
  double w = std::fmod(a + kPi, 2.0 * kPi);  // in (-2pi, 2pi)
  if (w <= 0.0) w += 2.0 * kPi;              // in (0, 2pi]
  return w - kPi;                            // in (-pi, pi]
}
/// The same on an AD scalar: the wrap shifts by a multiple of 2 pi, a
/// constant, so the derivatives pass through unchanged.
template <class T>
T wrap_angle(const T& a) {
  const double v = value_of_scalar(a);
  return a + T(wrap_angle(v) - v);
}

}  // namespace smc
