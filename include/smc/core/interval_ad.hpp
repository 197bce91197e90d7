// Forward-mode autodiff over the interval scalar: AD<N> with Interval
// derivatives (ADOver<Interval, N>), so that a Jacobian of model code is
// enclosed over a box (Gamma~ of (6.19), M_phi, Gamma_G). What Eigen's
// AutoDiffScalar needs beyond core/interval.hpp: mixed products with double
// constants, and abs (Eigen's branches on the sign of the value).
#pragma once

#include "smc/core/autodiff.hpp"
#include "smc/core/interval.hpp"

namespace Eigen {
template <int N, typename BinaryOp>
struct ScalarBinaryOpTraits<double, AutoDiffScalar<Matrix<smc::Interval, N, 1>>, BinaryOp> {
  using ReturnType = AutoDiffScalar<Matrix<smc::Interval, N, 1>>;
};
template <int N, typename BinaryOp>
struct ScalarBinaryOpTraits<AutoDiffScalar<Matrix<smc::Interval, N, 1>>, double, BinaryOp> {
  using ReturnType = AutoDiffScalar<Matrix<smc::Interval, N, 1>>;
};

/// |x| over intervals: the derivative is sign(x) times x', and [-1, 1] times
/// x' where x may be 0 (a Clarke enclosure: what the mean-value form needs).
template <int N>
inline AutoDiffScalar<Matrix<smc::Interval, N, 1>> abs(const AutoDiffScalar<Matrix<smc::Interval, N, 1>>& x) {
  const smc::Interval v = x.value();
  const smc::Interval s = v.lo > 0.0 ? smc::Interval(1.0) : (v.hi < 0.0 ? smc::Interval(-1.0) : smc::Interval(-1.0, 1.0));
  return AutoDiffScalar<Matrix<smc::Interval, N, 1>>(smc::abs(v), x.derivatives() * s);
}
/// The hull of two autodiff values over intervals: of the values and of each
/// derivative (a piecewise function's branches on an interval that holds the
/// break: model/curves.hpp).
template <int N>
inline AutoDiffScalar<Matrix<smc::Interval, N, 1>> hull(const AutoDiffScalar<Matrix<smc::Interval, N, 1>>& a,
                                                        const AutoDiffScalar<Matrix<smc::Interval, N, 1>>& b) {
  static_assert(N != Dynamic, "hull: fixed-size derivatives (a constant's dynamic derivatives may be empty)");
  Matrix<smc::Interval, N, 1> d = a.derivatives();
  for (Index i = 0; i < d.size(); ++i) d(i) = smc::hull(a.derivatives()(i), b.derivatives()(i));
  return AutoDiffScalar<Matrix<smc::Interval, N, 1>>(smc::hull(a.value(), b.value()), d);
}
}  // namespace Eigen
