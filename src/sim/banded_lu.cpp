// LAPACK's banded LU for Rosenbrock4 on a banded closed loop (sim/rosenbrock4.hpp).
// LAPACK comes with SLICOT (Debian's libslicot-dev depends on liblapack-dev).
#include <cstddef>
#include <limits>
#include <stdexcept>

#include "smc/sim/rosenbrock4.hpp"

extern "C" {
// gfortran's ABI: a character argument's length is passed last, by value
void dgbtrf_(const int* m, const int* n, const int* kl, const int* ku, double* ab, const int* ldab, int* ipiv, int* info);
void dgbtrs_(const char* trans, const int* n, const int* kl, const int* ku, const int* nrhs, const double* ab,
             const int* ldab, const int* ipiv, double* b, const int* ldb, int* info, std::size_t trans_len);
}

namespace smc::sim {

void BandedLinearAlgebra::Factor::compute(const BandedJacobian& Jx, double a_) {
  J = &Jx;
  a = a_;
  const std::size_t n = Jx.n, kl = Jx.ml, ku = Jx.mu, w = kl + ku + 1, ldab = 2 * kl + ku + 1;
  ab.assign(ldab * n, 0.0);
  ipiv.resize(n);
  for (std::size_t r = 0; r < n; ++r)
    for (std::size_t k = 0; k < w; ++k) {
      const long c = static_cast<long>(r) + static_cast<long>(k) - static_cast<long>(kl);
      if (c < 0 || c >= static_cast<long>(n)) continue;
      const auto cc = static_cast<std::size_t>(c);
      const double v = (r == cc ? a : 0.0) - Jx.band[r * w + k];  // a I - J_x
      ab[kl + ku + r - cc + cc * ldab] = v;                        // AB(kl + ku + i - j, j) = A(i, j)
    }
  const int N = static_cast<int>(n), KL = static_cast<int>(kl), KU = static_cast<int>(ku), LD = static_cast<int>(ldab);
  int info = 0;
  dgbtrf_(&N, &N, &KL, &KU, ab.data(), &LD, ipiv.data(), &info);
  // a singular factor (info > 0): the solve gives NaN, the error estimate
  // rejects the step and shrinks it, as the dense path's PartialPivLU does
  singular = info != 0;
}

Eigen::VectorXd BandedLinearAlgebra::Factor::solve(const Eigen::VectorXd& b) const {
  if (singular) return Eigen::VectorXd::Constant(b.size(), std::numeric_limits<double>::quiet_NaN());
  const std::size_t n = J->n;
  Eigen::VectorXd g(b.size());
  const double g_tau = b(static_cast<Eigen::Index>(n)) / a;  // the tau row: a g_tau = b_tau
  for (std::size_t r = 0; r < n; ++r) g(static_cast<Eigen::Index>(r)) = b(static_cast<Eigen::Index>(r)) + J->dfdt[r] * g_tau;
  g(static_cast<Eigen::Index>(n)) = g_tau;
  const int N = static_cast<int>(n), KL = static_cast<int>(J->ml), KU = static_cast<int>(J->mu), one = 1;
  const int LD = static_cast<int>(2 * J->ml + J->mu + 1), LDB = N;
  int info = 0;
  dgbtrs_("N", &N, &KL, &KU, &one, ab.data(), &LD, ipiv.data(), g.data(), &LDB, &info, 1);
  if (info != 0) throw std::logic_error("dgbtrs: an argument is wrong");
  return g;
}

}  // namespace smc::sim
