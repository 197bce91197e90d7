// Angle helpers. Heading errors are wrapped to (-pi, pi] (docs/conventions.md).
#pragma once

#include <cmath>
#include <concepts>
#include <type_traits>

#include "smc/core/types.hpp"

namespace smc {

/// Wrap an angle to (-pi, pi], in the angle's own precision (double, or
/// float in the firmware's float build).
template <std::floating_point R>
R wrap_angle(R a) {
  const R pi = R(kPi);
  R w = std::fmod(a + pi, R(2) * pi);  // in (-2pi, 2pi)
  if (w <= R(0)) w += R(2) * pi;       // in (0, 2pi]
  return w - pi;                       // in (-pi, pi]
}
/// The same on an AD scalar: the wrap shifts by a multiple of 2 pi, a
/// constant, so the derivatives pass through unchanged.
template <class T>
  requires(!std::is_floating_point_v<T>)
T wrap_angle(const T& a) {
  const double v = value_of_scalar(a);
  return a + T(wrap_angle(v) - v);
}

}  // namespace smc
