// Wheel-speed set-point limit (docs/cases.md, wmr-ch4-circle-hw).
//  - Scale: if max(|wR*|, |wL*|) exceeds the limit, scale both by the same
//    factor, which keeps the commanded curvature omega/v.
//  - Clip: clip each wheel separately (changes the curvature: the robot
//    drives straighter and can leave Omega (4.8)).
//  - None: no limit.
#pragma once

#include <algorithm>
#include <cmath>

#include "smc/core/types.hpp"

namespace smc {

enum class SetpointLimitKind { Scale, Clip, None };

struct SetpointLimit {
  SetpointLimitKind kind = SetpointLimitKind::Scale;
  double limit = 0.0;  // same units as the set-points

  Vecd<2> operator()(const Vecd<2>& w) const { return apply<double>(w); }

  /// The limit in the precision F (double; float in the firmware's float build).
  template <class F>
  Vec<F, 2> apply(const Vec<F, 2>& w) const {
    const F m = std::max(std::abs(w(0)), std::abs(w(1)));
    const F lim = F(limit);
    switch (kind) {
      case SetpointLimitKind::Scale:
        return m > lim ? Vec<F, 2>(w * (lim / m)) : w;
      case SetpointLimitKind::Clip:
        return w.cwiseMax(-lim).cwiseMin(lim);
      case SetpointLimitKind::None:
        break;
    }
    return w;
  }
};

}  // namespace smc
