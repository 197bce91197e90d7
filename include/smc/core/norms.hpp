// Norms of the conventions: vectors Euclidean, matrices spectral (induced 2-norm).
// Fixed-size eigen-solvers: no heap.
#pragma once

#include <cmath>

#include <Eigen/Eigenvalues>

#include "smc/core/types.hpp"

namespace smc {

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
