// Norms of the conventions: vectors Euclidean, matrices spectral (induced 2-norm).
// Fixed-size eigen-solvers: no heap.
#pragma once

#include <cmath>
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

/// Largest singular value ||A||_2.
template <int R, int C>
double spectral_norm(const Matd<R, C>& A) {
  if constexpr (R == 1 || C == 1) {
    return A.norm();
  } else if constexpr (R <= C) {
    const Matd<R, R> G = A * A.transpose();
    Eigen::SelfAdjointEigenSolver<Matd<R, R>> es(G, Eigen::EigenvaluesOnly);
    return std::sqrt(std::max(0.0, es.eigenvalues()(R - 1)));
  } else {
    const Matd<C, C> G = A.transpose() * A;
    Eigen::SelfAdjointEigenSolver<Matd<C, C>> es(G, Eigen::EigenvaluesOnly);
    return std::sqrt(std::max(0.0, es.eigenvalues()(C - 1)));
  }
}

/// ||A||_2 on an AD scalar (the stiff solver differentiates the robust gain
/// of (5.27)): the value from the double path above, the derivatives by
/// first-order perturbation of the largest singular value sigma, with its
/// left and right singular vectors u, v: d sigma = u^T dA v, exact where
/// sigma is simple. At A = 0 the norm has no derivative: 0 is returned.
template <class S, int R, int C>
  requires(!std::is_same_v<S, double>)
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
