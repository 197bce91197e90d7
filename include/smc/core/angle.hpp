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

}  // namespace smc
