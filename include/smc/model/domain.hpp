// The domain of a case: named bounds on the coordinates of a state, each with
// the equation it comes from, written once and used by both sides:
//   - the simulation stops when the state leaves it (the bound that was
//     crossed names the stop reason, `sim::domain_status`);
//   - `smc verify` searches the region it spans (`design::search_box`).
// A bound may be one-sided (an infinite end): the simulation checks only the
// finite ends; a verify over an unbounded coordinate must say what it uses
// instead (a period of a periodic bound, for instance) — see search_box.
// model/ builds for bare metal: fixed sizes, const char* names, no heap.
#pragma once

#include <array>
#include <cmath>
#include <limits>

#include "smc/core/types.hpp"

namespace smc {

inline constexpr double kUnbounded = std::numeric_limits<double>::infinity();

/// lo <= x(coordinate) <= hi (or < when `strict`), one end may be infinite.
struct Bound {
  int coordinate = 0;
  double lo = -kUnbounded, hi = kUnbounded;
  bool strict = false;         // an open bound: the boundary itself is outside
  const char* what = "";       // e.g. "|x_i2| < 20"
  const char* equation = "";   // e.g. "(6.72)"
  /// Signed distance inside: >= 0 inside (> 0 for a strict bound); NaN is outside.
  double margin(double v) const {
    const double m = std::fmin(v - lo, hi - v);
    return std::isnan(v) ? -kUnbounded : m;
  }
  bool inside(double v) const {
    const double m = margin(v);
    return strict ? m > 0.0 : m >= 0.0;
  }
  bool bounded() const { return std::isfinite(lo) && std::isfinite(hi); }
  /// margin(v) relative to the bound's size: (hi - lo)/2 for a two-sided
  /// bound (1 at its centre, 0 on the boundary), |end| for a one-sided one
  /// (1 when the end is 0); +inf for no bound.
  double relative_margin(double v) const {
    if (!std::isfinite(lo) && !std::isfinite(hi)) return kUnbounded;
    const double end = std::isfinite(lo) ? lo : hi;
    const double scale = bounded() ? 0.5 * (hi - lo) : (end != 0.0 ? std::fabs(end) : 1.0);
    return margin(v) / scale;
  }
};

/// A box-shaped domain D in R^NX made of NB named bounds.
template <int NX, int NB>
struct BoxDomain {
  static constexpr int dim = NX;
  const char* name = "";  // e.g. "D of 6.5.1"
  std::array<Bound, NB> bounds{};

  /// The first bound x violates, or nullptr when x is in D; `margin` gets the
  /// smallest signed margin over the bounds (the violated one's when outside).
  template <class V>
  const Bound* violated(const V& x, double* margin = nullptr) const {
    double worst = kUnbounded;
    for (const Bound& b : bounds) {
      const double v = static_cast<double>(x(b.coordinate));
      const double m = b.margin(v);
      if (!b.inside(v)) {
        if (margin) *margin = m;
        return &b;
      }
      worst = std::fmin(worst, m);
    }
    if (margin) *margin = worst;
    return nullptr;
  }
  /// The smallest Bound::relative_margin over the bounds at x.
  template <class V>
  double relative_margin(const V& x) const {
    double worst = kUnbounded;
    for (const Bound& b : bounds) worst = std::fmin(worst, b.relative_margin(static_cast<double>(x(b.coordinate))));
    return worst;
  }
  template <class V>
  bool contains(const V& x) const {
    return violated(x) == nullptr;
  }
  /// The interval [lo, hi] of coordinate k (the intersection of its bounds).
  void interval(int k, double& lo, double& hi) const {
    lo = -kUnbounded;
    hi = kUnbounded;
    for (const Bound& b : bounds)
      if (b.coordinate == k) {
        lo = std::fmax(lo, b.lo);
        hi = std::fmin(hi, b.hi);
      }
  }
};

}  // namespace smc
