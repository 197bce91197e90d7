// The conditions of chapter 8 (decentralised SMC under uncertainty in the
// input distribution) as functions of the model:
//   beta_i of (8.18)      the supremum over a box of lambda_max(M_phi M_phi^T),
//                         M_phi = d phi_i/d x_i^a by autodiff, and where it is attained
//   Assumption 8.2 (8.6)  lambda_min(g~ g^{-1} + (g~ g^{-1})^T + alpha I) >= 0
//   Theorem 8.2 (8.35)    sum_i (1 - alpha_i sqrt(n_i)/2) zeta_i - sum_i nu_i > 0
// Theorem 8.1's M has the form of Theorem 7.1's W (design/grf_interconnected_checks.hpp:
// grf_interconnection_matrix, (8.24)-(8.29) are (7.26)-(7.28)).
#pragma once

#include <cmath>

#include <Eigen/Eigenvalues>

#include "smc/core/autodiff.hpp"
#include "smc/core/types.hpp"
#include "smc/design/domain_check.hpp"

namespace smc::design {

template <int NA>
struct Supremum {
  double value = 0.0;             // sup over the box (of the samples and the refinement)
  Vecd<NA> at = Vecd<NA>::Zero();  // where it is attained
  long evaluations = 0;
};

/// lambda_max(M M^T) for M = d phi/d xa at xa (autodiff): the quantity (8.18) bounds by beta_i.
template <int NA, class Phi>
double lambda_max_MMt(Phi&& phi, const Vecd<NA>& xa) {
  const auto M = jacobian<NA>([&](const auto& v) { return phi(v); }, xa);
  using MMt = decltype((M * M.transpose()).eval());
  return Eigen::SelfAdjointEigenSolver<MMt>(M * M.transpose(), Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
}

/// beta_i of (8.18): sup over `box` of lambda_max(M_phi M_phi^T). The box
/// is searched as every domain condition is (grid with its corners, Halton
/// points, pattern search around the largest value): evidence of the
/// supremum, not a proof, so tests also sample the domain independently.
template <int NA, class Phi>
Supremum<NA> beta_of_phi(Phi&& phi, const Box<NA>& box, SamplingOptions opt = {}) {
  opt.accept = opt.reject = -INFINITY;  // only the extremum is wanted
  const auto r = check_over_box<NA>([&](const Vecd<NA>& xa) { return -lambda_max_MMt<NA>(phi, xa); }, box, opt);
  return {-r.worst_margin, r.worst_point, r.evaluations};
}

/// The left side of (8.6) at one point: its smallest eigenvalue, >= 0 where
/// Assumption 8.2 holds. `gt` = g~_i, `g_inv` = g_i^{-1}.
template <int NB>
double distribution_error_margin(const Matd<NB, NB>& gt, const Matd<NB, NB>& g_inv, double alpha) {
  const Matd<NB, NB> A = gt * g_inv;
  const Matd<NB, NB> S = A + A.transpose() + alpha * Matd<NB, NB>::Identity();
  return Eigen::SelfAdjointEigenSolver<Matd<NB, NB>>(S, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
}

/// 1 - alpha_i sqrt(n_i)/2 of (8.35): what of zeta_i is left after the
/// input-distribution error (Lemma 8.1 with h = alpha_i); > 0 iff alpha_i < 2/sqrt(n_i).
inline double distribution_error_weight(double alpha, double n) { return 1.0 - alpha * std::sqrt(n) / 2.0; }

}  // namespace smc::design
