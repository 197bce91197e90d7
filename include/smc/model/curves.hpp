// The reference curves of chapter 5.
#pragma once

#include <array>
#include <cmath>
#include <concepts>

#include "smc/core/autodiff.hpp"
#include "smc/core/types.hpp"

namespace smc {

namespace curve_detail {
/// The range of a scalar's value: a point for double (and autodiff of it),
/// [lo, hi] for an interval (any scalar with members lo, hi).
inline std::array<double, 2> range(double v) { return {v, v}; }
template <class V>
  requires requires(const V& v) { v.lo; v.hi; }
std::array<double, 2> range(const V& v) {
  return {v.lo, v.hi};
}
template <class D>
std::array<double, 2> range(const Eigen::AutoDiffScalar<D>& v) {
  return range(v.value());
}
/// Whether a scalar is, or differentiates, an interval (its innermost scalar has lo, hi).
template <class V>
constexpr bool holds_interval() {
  if constexpr (requires(const V& v) { v.lo; v.hi; })
    return true;
  else if constexpr (requires { typename V::DerType; })
    return holds_interval<typename V::Scalar>();
  else
    return false;
}
/// One branch of a piecewise curve: `below()` for t < bp, `above()` for
/// t >= bp. An interval t holding bp gets the hull of both (each branch,
/// evaluated on all of t, encloses its values on its own part of t): only
/// interval scalars (with a `hull`) can hold bp, points never do.
template <class T, class Below, class Above>
T piecewise(const T& t, double bp, Below below, Above above) {
  const std::array<double, 2> r = range(t);
  if (r[0] >= bp) return above();
  if (r[1] < bp) return below();
  if constexpr (requires(const T& a) {
                  { hull(a, a) } -> std::same_as<T>;
                })
    return hull(below(), above());
  else {
    // a point is on one side; an interval scalar without a hull (nested autodiff over
    // Interval, or core/interval_ad.hpp not included) must not drop a branch
    static_assert(!holds_interval<T>(),
                  "piecewise on an interval scalar needs hull(): include smc/core/interval_ad.hpp "
                  "(autodiff over autodiff over Interval is not supported)");
    return above();
  }
}
}  // namespace curve_detail

/// Lemniscate (5.57)-(5.58): x = sin(2 pi t / 6), y = sin(2 pi t / 3).
struct LemniscateCurve {
  template <class T>
  Vec<T, 2> operator()(const T& t) const {
    using std::sin;
    return Vec<T, 2>(sin(2.0 * kPi * t / 6.0), sin(2.0 * kPi * t / 3.0));
  }
  std::array<double, 0> breakpoints() const { return {}; }
};

/// Smoothed sharp corner (5.59)-(5.60), beta > 0; (5.60) as corrected in the
/// errata: q_ry = 1 - sqrt(beta/(16+beta)) for t >= 4 (continuous).
struct CornerCurve {
  double beta = 0.81;
  template <class T>
  Vec<T, 2> operator()(const T& t) const {
    using std::sqrt;
    const double s16 = std::sqrt(16.0 + beta);
    const T x = curve_detail::piecewise(
        t, 4.0 - beta, [&] { return T(T(0.0) * t); },  // T(0) * t keeps the derivative structure of t
        [&] {
          const T a = t + (beta - 4.0);
          return T((sqrt(square(a) + beta) - std::sqrt(beta)) / s16);
        });
    const T y = curve_detail::piecewise(
        t, 4.0,
        [&] {
          const T b = t - 4.0;
          return T(1.0 - sqrt(square(b) + beta) / s16);
        },
        [&] { return T(T(0.0) * t + (1.0 - std::sqrt(beta / (16.0 + beta)))); });
    return Vec<T, 2>(x, y);
  }
  std::array<double, 2> breakpoints() const { return {4.0 - beta, 4.0}; }
};

/// The experiment curve (5.64)-(5.65): x = 0.05 t, y = 0.16/((0.05 t - 0.5)^2 + 0.16) - 0.3902.
struct ExperimentCurve {
  template <class T>
  Vec<T, 2> operator()(const T& t) const {
    const T a = 0.05 * t - 0.5;
    return Vec<T, 2>(0.05 * t, 0.16 / (square(a) + 0.16) - 0.3902);
  }
  std::array<double, 0> breakpoints() const { return {}; }
};

}  // namespace smc
