// Forward-mode automatic differentiation with fixed-size derivative vectors.
//
// The derivative vector of AD<N> is an Eigen::Matrix<double, N, 1>, so no
// operation allocates (Drake's AutoDiffXd would). Model code is written once,
// templated on the scalar, and `jacobian(f, x)` runs it on AD<N>.
#pragma once

#include <cmath>
#include <type_traits>

#include <Eigen/Core>  // before the unsupported module
#include <unsupported/Eigen/AutoDiff>

#include "smc/core/portable_math.hpp"
#include "smc/core/types.hpp"

namespace Eigen {

// Eigen 3.4 provides no atan for AutoDiffScalar; (4.9) needs one.
template <typename DerType>
inline AutoDiffScalar<typename internal::remove_all<DerType>::type::PlainObject> atan(
    const AutoDiffScalar<DerType>& x) {
  using std::atan;
  using Plain = typename internal::remove_all<DerType>::type::PlainObject;
  const auto v = x.value();
  using V = std::remove_cv_t<decltype(v)>;  // double, float, or an inner AD scalar
  // the value by smc::math::atan: bit-identical on host and firmware in double
  return AutoDiffScalar<Plain>(::smc::math::atan(v), x.derivatives() * (V(1) / (V(1) + v * v)));
}

// Eigen's atan2 returns a *dynamic* derivative vector (heap). This overload,
// more specialised, keeps fixed-size derivatives when both arguments are
// plain fixed-size AD scalars.
template <typename S, int N>
inline AutoDiffScalar<Matrix<S, N, 1>> atan2(const AutoDiffScalar<Matrix<S, N, 1>>& a,
                                             const AutoDiffScalar<Matrix<S, N, 1>>& b) {
  using std::atan2;
  const S h2 = a.value() * a.value() + b.value() * b.value();
  return AutoDiffScalar<Matrix<S, N, 1>>(
      atan2(a.value(), b.value()),
      (a.derivatives() * b.value() - b.derivatives() * a.value()) / h2);
}

}  // namespace Eigen

namespace smc {

/// Scalar carrying its value and N partial derivatives (fixed size).
template <int N>
using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, N, 1>>;

/// The AD scalar whose derivatives are of scalar S: AD<N> for S = double,
/// AD over AD when S is itself an AD scalar (nested forward mode: the
/// Jacobian of a law that differentiates its own sliding function, (5.12),
/// for the stiff solver's Jacobian of the closed loop). Fixed size: no heap.
template <class S, int N>
using ADOver = Eigen::AutoDiffScalar<Eigen::Matrix<S, N, 1>>;

/// The value of a scalar, whether it is a double or an AD scalar (nested
/// AD scalars included: the innermost value).
inline double value_of(double x) { return x; }
template <class D>
double value_of(const Eigen::AutoDiffScalar<D>& x) {
  return value_of_scalar(x);
}
/// The values of a fixed-size matrix of any scalar.
template <class S, int R, int C>
Matd<R, C> value_of(const Mat<S, R, C>& A) {
  Matd<R, C> V;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) V(i, j) = value_of(A(i, j));
  return V;
}

/// Seed x as the independent variables of an ADOver<S, N> evaluation (AD<N>
/// for a double x).
template <int N, class S>
Vec<ADOver<S, N>, N> seed(const Vec<S, N>& x) {
  using A = ADOver<S, N>;
  Vec<A, N> xa;
  for (int i = 0; i < N; ++i) xa(i) = A(x(i), A::DerType::Unit(i));
  return xa;
}

/// Jacobian df/dx of a scalar-templated f : R^N -> R^M at x, by forward AD.
/// `f` must be callable on Vec<ADOver<S, N>, N> and return a fixed-size vector.
template <int N, class S, class F>
auto jacobian(F&& f, const Vec<S, N>& x) {
  const auto ya = f(seed<N>(x));
  constexpr int M = std::remove_cvref_t<decltype(ya)>::RowsAtCompileTime;
  static_assert(M != Eigen::Dynamic, "jacobian: f must return a fixed-size vector");
  Mat<S, M, N> J;
  for (int i = 0; i < M; ++i) J.row(i) = ya(i).derivatives().transpose();
  return J;
}

/// Value f(x) and Jacobian df/dx from one AD evaluation, on any scalar S of
/// x (double, or an AD scalar: then value and Jacobian carry S's derivatives).
template <int N, class S, class F>
auto value_and_jacobian(F&& f, const Vec<S, N>& x) {
  const auto ya = f(seed<N>(x));
  constexpr int M = std::remove_cvref_t<decltype(ya)>::RowsAtCompileTime;
  static_assert(M != Eigen::Dynamic, "value_and_jacobian: f must return a fixed-size vector");
  struct Result {
    Vec<S, M> value;
    Mat<S, M, N> jacobian;
  } r;
  for (int i = 0; i < M; ++i) {
    r.value(i) = ya(i).value();
    r.jacobian.row(i) = ya(i).derivatives().transpose();
  }
  return r;
}

}  // namespace smc
