// A model-based reference (5.34) derived from a parametric curve (x(t), y(t)):
//   v_r = sqrt(x'^2 + y'^2),  omega_r = (x' y'' - y' x'') / v_r^2,  theta_r(0) = atan2(y', x')
// The derivatives come from nested forward autodiff of the curve code.
//
// A `Curve` provides
//   template <class T> Vec<T, 2> operator()(const T& t) const;   // position
//   std::array<double, K> breakpoints() const;                      // kinks, may be empty
// and is smooth between its breakpoints.
#pragma once

#include <algorithm>
#include <cmath>

#include "smc/core/autodiff.hpp"
#include "smc/core/types.hpp"

namespace smc {

struct CurvePoint {
  Vecd<2> p;    // position
  Vecd<2> dp;   // velocity
  Vecd<2> ddp;  // acceleration
  double v = 0.0;       // v_r
  double omega = 0.0;   // omega_r
};

template <class Curve>
struct CurveReference {
  Curve curve{};

  /// Position, velocity and acceleration at t (second-order nested AD).
  CurvePoint at(double t) const {
    using Inner = AD<1>;
    using Outer = Eigen::AutoDiffScalar<Eigen::Matrix<Inner, 1, 1>>;
    Outer to;
    to.value() = Inner(t, 1, 0);
    to.derivatives()(0) = Inner(1.0, Eigen::Matrix<double, 1, 1>::Zero());
    const Vec<Outer, 2> pos = curve(to);
    CurvePoint cp;
    for (int i = 0; i < 2; ++i) {
      cp.p(i) = pos(i).value().value();
      cp.dp(i) = pos(i).value().derivatives()(0);
      cp.ddp(i) = pos(i).derivatives()(0).derivatives()(0);
    }
    cp.v = cp.dp.norm();
    cp.omega = (cp.dp(0) * cp.ddp(1) - cp.dp(1) * cp.ddp(0)) / (cp.v * cp.v);
    return cp;
  }
  /// v_r(t) = sqrt(x'^2 + y'^2) on any scalar: on an interval t, an
  /// enclosure of the speed over it (first-order autodiff of the curve code;
  /// a breakpoint inside t takes the hull of both branches).
  template <class S>
  S speed(const S& t) const {
    const auto J = jacobian<1>([&](const auto& ta) { return curve(ta(0)); }, Vec<S, 1>(t));
    using std::sqrt;
    return sqrt(square(J(0, 0)) + square(J(1, 0)));
  }
  double v(double t) const { return at(t).v; }
  double omega(double t) const { return at(t).omega; }
  /// Smallest v_r on [t0, t1]: the design of section 5.5.2 needs v_r >= V_m > 0.
  /// Sampled every dt, but on at most kMaxSpeedSamples points (a long horizon
  /// widens the step instead of taking minutes: sim.T = 2070 s was 2e6
  /// nested-AD evaluations), on both sides of every breakpoint, and the
  /// smallest sample is refined by golden-section search between its grid
  /// neighbours, so a dip narrower than the step is still located.
  struct MinSpeed {
    double v = 0.0;
    double t = 0.0;
  };
  static constexpr long kMaxSpeedSamples = 100000;
  MinSpeed min_speed(double t0, double t1, double dt) const {
    MinSpeed m{at(t0).v, t0};
    auto visit = [&](double t) {
      if (t < t0 || t > t1) return;
      const double v = at(t).v;
      if (!(v >= m.v)) m = MinSpeed{v, t};
    };
    const double span = t1 - t0;
    const double step = std::max(dt, span / static_cast<double>(kMaxSpeedSamples));
    const long n = static_cast<long>(span / step);
    for (long i = 0; i <= n; ++i) visit(t0 + static_cast<double>(i) * step);
    visit(t1);
    // golden-section refinement in [t_min - step, t_min + step] (between breakpoints
    // the curve is smooth; a kink is visited on both sides below)
    double a = std::max(t0, m.t - step), b = std::min(t1, m.t + step);
    constexpr double g = 0.6180339887498949;  // (sqrt 5 - 1)/2
    double c = b - g * (b - a), d = a + g * (b - a);
    double vc = at(c).v, vd = at(d).v;
    for (int it = 0; it < 40 && b - a > 1e-12 * (1.0 + std::abs(a)); ++it) {
      if (vc < vd) {
        b = d; d = c; vd = vc; c = b - g * (b - a); vc = at(c).v;
      } else {
        a = c; c = d; vc = vd; d = a + g * (b - a); vd = at(d).v;
      }
    }
    visit(c);
    visit(d);
    for (double bp : curve.breakpoints()) {
      visit(bp);
      visit(bp - 1e-9);
    }
    return m;
  }
  /// Initial reference pose (x(t0), y(t0), atan2(y', x')).
  Vecd<3> start_pose(double t0) const {
    const CurvePoint cp = at(t0);
    return Vecd<3>(cp.p(0), cp.p(1), std::atan2(cp.dp(1), cp.dp(0)));  // theta_r = atan2(y', x') in (-pi, pi]
  }
};

}  // namespace smc
