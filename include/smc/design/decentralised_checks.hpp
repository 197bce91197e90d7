// Conditions of chapter 6 for decentralised SMC.
//   mean_value_jacobian: the decomposition (6.19) Gamma^s(z) = Gamma~^s(z) z of a
//     known interconnection with Gamma^s(0) = 0, as Gamma~^s(z) = int_0^1 dGamma^s/dz(s z) ds
//     (exact; 5-point Gauss-Legendre on the autodiff Jacobian; cf. Remark 6.2);
//   theorem61_margin: lambda_min((M + M^T)/2) of Theorem 6.1's matrix M.
#pragma once

#include <cmath>

#include <Eigen/Dense>

#include "smc/core/autodiff.hpp"
#include "smc/core/types.hpp"

namespace smc::design {

/// Gamma~(z) with Gamma(z) - Gamma(0) = Gamma~(z) z; `f` templated on the scalar, R^N -> R^M.
template <int N, class F>
auto mean_value_jacobian(F&& f, const Vecd<N>& z) {
  static const double xg[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831, 0.9061798459386640};
  static const double wg[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                               0.2369268850561891};
  using J = decltype(jacobian<N>(f, z));
  J acc = J::Zero();
  for (int k = 0; k < 5; ++k) {
    const double s = 0.5 * (xg[k] + 1.0);
    acc += 0.5 * wg[k] * jacobian<N>(f, Vecd<N>(s * z));
  }
  return acc;
}

/// Theorem 6.1 holds at a point when M^T + M > 0: the margin is lambda_min((M + M^T)/2).
inline double theorem61_margin(const Eigen::MatrixXd& M) {
  const Eigen::MatrixXd S = 0.5 * (M + M.transpose());
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(S, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
}

}  // namespace smc::design
