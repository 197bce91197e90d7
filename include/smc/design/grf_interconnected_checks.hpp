// The conditions of chapter 7 (decentralised SMC in the generalised regular
// form) as functions of the bounds: Lemma 7.1's bound on the sliding-mode
// interconnections and Theorem 7.1's matrix W.
#pragma once

#include <cmath>

#include <Eigen/Core>

namespace smc::design {

/// Lemma 7.1 (7.17) with the errata's beta_j: on the sliding surface S_j,
/// ||X_j|| <= sqrt(1 + beta_j) ||X_j^a|| (7.21), so a bound Xi^a_ij(r) of
/// (7.10), nondecreasing in r = ||X_j||, gives Xi^s_ij(xi) = Xi^a_ij(sqrt(1 + beta_j) xi).
template <class XiA>
double surface_bound(XiA&& xi_a_of_norm, double beta_j, double xi) {
  return xi_a_of_norm(std::sqrt(1.0 + beta_j) * xi);
}

/// W of Theorem 7.1 at xi = (||X_1^a||, ..., ||X_N^a||), every xi_i > 0:
///   w_ii = mu_i3^2 - mu_i4 gamma_ii,   w_ij = -mu_i4 gamma_ij,
/// mu_i3(xi_i) = varsigma_i3(xi_i)/xi_i (7.26), mu_i4 = varsigma_i4/xi_i (7.27),
/// gamma_ij(xi_j) = Xi^s_ij(xi_j)/xi_j (7.28). The thesis prints
/// w_ii = mu_i3 - mu_i4 gamma_ii, but its proof bounds V' by
/// -sum varsigma_i3^2 + sum varsigma_i4 Xi^s_ij = -sum mu_i3^2 xi_i^2 + ...:
/// the quadratic form of the proof has mu_i3^2 (`printed_form` gives the print).
/// `mu3(i, xi_i)`, `mu4(i, xi_i)`, `gamma(i, j, xi_j)`.
/// On any scalar S (double, Interval for the certifier).
template <class S, class Mu3, class Mu4, class Gamma>
Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> grf_interconnection_matrix(const Eigen::Matrix<S, Eigen::Dynamic, 1>& xi,
                                                                  Mu3&& mu3, Mu4&& mu4, Gamma&& gamma,
                                                                  bool printed_form = false) {
  const Eigen::Index n = xi.size();
  Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> W(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) {
      const int ii = static_cast<int>(i), jj = static_cast<int>(j);
      const S m3 = mu3(ii, xi(i));
      W(i, j) = -mu4(ii, xi(i)) * gamma(ii, jj, xi(j));
      if (i == j) W(i, j) += printed_form ? m3 : m3 * m3;
    }
  return W;
}

}  // namespace smc::design
