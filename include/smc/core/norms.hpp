// Norms of the conventions: vectors Euclidean, matrices spectral (induced 2-norm).
// Fixed-size eigen-solvers: no heap.
#pragma once

#include <cmath>
#include <concepts>
#include <type_traits>

#include <Eigen/Eigenvalues>

#include "smc/core/types.hpp"

namespace smc {

/// sqrt(v) with a finite derivative at v = 0 (for autodiff Jacobians of
/// norms: sqrt'(0) times a zero derivative would be NaN).
template <class S>
S safe_sqrt(const S& v) {
  using std::sqrt;
  return sqrt(v + 1e-300);
}

/// Largest eigenvalue of a symmetric 2x2 [[a, b], [b, d]] in closed form,
/// (a + d)/2 + sqrt(((a - d)/2)^2 + b^2): no iteration, and none of the
/// eigen-solver's dynamic-size temporaries, whose heap fallback the
/// firmware must not link.
template <std::floating_point F>
F lambda_max_sym2(F a, F b, F d) {
  const F m = (a + d) / F(2), h = (a - d) / F(2);
  return m + std::sqrt(h * h + b * b);
}

/// Largest singular value ||A||_2, in A's precision (double, or float in
/// the firmware's float build).
template <std::floating_point F, int R, int C>
F spectral_norm(const Mat<F, R, C>& A) {
  if constexpr (R == 1 || C == 1) {
    return A.norm();
  } else if constexpr (R == 2 || C == 2) {  // a 2x2 Gram matrix (the robot's and the cars' laws)
    Mat<F, 2, 2> G;
    if constexpr (R == 2)
      G = A * A.transpose();
    else
      G = A.transpose() * A;
    return std::sqrt(std::max(F(0), lambda_max_sym2(G(0, 0), G(0, 1), G(1, 1))));
  } else if constexpr (R <= C) {
    const Mat<F, R, R> G = A * A.transpose();
    Eigen::SelfAdjointEigenSolver<Mat<F, R, R>> es(G, Eigen::EigenvaluesOnly);
    return std::sqrt(std::max(F(0), es.eigenvalues()(R - 1)));
  } else {
    const Mat<F, C, C> G = A.transpose() * A;
    Eigen::SelfAdjointEigenSolver<Mat<F, C, C>> es(G, Eigen::EigenvaluesOnly);
    return std::sqrt(std::max(F(0), es.eigenvalues()(C - 1)));
  }
}

/// The double case, also callable as spectral_norm<R, C>(A).
template <int R, int C>
double spectral_norm(const Matd<R, C>& A) {
  return spectral_norm<double, R, C>(A);
}

/// ||A||_2 on an AD scalar (the stiff solver differentiates the robust gain
/// of (5.27)): the value from the double path above, the derivatives by
/// first-order perturbation of the largest singular value sigma, with its
/// left and right singular vectors u, v: d sigma = u^T dA v, exact where
/// sigma is simple. At A = 0 the norm has no derivative: 0 is returned.
template <class S, int R, int C>
  requires(!std::is_floating_point_v<S>)
S spectral_norm(const Mat<S, R, C>& A) {
  Matd<R, C> Av;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) Av(i, j) = value_of_scalar(A(i, j));
  const double s = spectral_norm(Av);
  if (!(s > 0.0)) return S(0.0);
  Vecd<R> u;
  Vecd<C> v;
  if constexpr (R <= C) {
    Eigen::SelfAdjointEigenSolver<Matd<R, R>> es(Av * Av.transpose());
    u = es.eigenvectors().col(R - 1);
    v = Av.transpose() * u / s;
  } else {
    Eigen::SelfAdjointEigenSolver<Matd<C, C>> es(Av.transpose() * Av);
    v = es.eigenvectors().col(C - 1);
    u = Av * v / s;
  }
  S r = S(0.0);
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) r += (u(i) * v(j)) * A(i, j);  // u^T A v = sigma, d = u^T dA v
  return r;
}

/// Smallest singular value of a square matrix.
template <int N>
double smallest_singular_value(const Matd<N, N>& A) {
  if constexpr (N == 1) {
    return std::abs(A(0, 0));
  } else {
    const Matd<N, N> G = A.transpose() * A;
    Eigen::SelfAdjointEigenSolver<Matd<N, N>> es(G, Eigen::EigenvaluesOnly);
    return std::sqrt(std::max(0.0, es.eigenvalues()(0)));
  }
}

}  // namespace smc
