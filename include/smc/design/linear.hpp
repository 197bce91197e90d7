// Linear design tools with the short names control engineers use.
// Host-side (dynamic sizes, may allocate); each states the equation it solves.
//
//   ctrb(A, B)        [B, AB, ..., A^{n-1} B]
//   is_controllable   rank ctrb(A, B) = n (Assumption 6.1)
//   regular_form(B)   T~ with T~ B = [0; B2], B2 nonsingular   (3.33), (6.4)-(6.5)
//   place(A, B, p)    K with eig(A - B K) = p                 (as python-control / MATLAB)
//   sliding_transform T = [[I, 0], [K, I]] T~                 (6.6)
//   lyap(A, Q)        P with A^T P + P A = -Q                 (2.4), (6.15)
//                     (python-control's lyap and MATLAB's lyap(A,Q) solve A X + X A^T + Q = 0:
//                      call them with A^T to compare)
//
// Every function checks its input as a numerical library does (dimensions,
// finite entries, symmetry of Q) and throws DesignError naming the violated
// condition. Rank, singularity and controllability tests are relative to the
// data's scale: a problem and its scaled copy (A -> a A, B -> b B, Q -> q Q)
// get the same answer.
#pragma once

#include <complex>
#include <cstdint>
#include <limits>
#include <string>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>

#include "smc/design/error.hpp"

namespace smc::design {

using Eigen::MatrixXd;
using Eigen::VectorXd;

/// Controllability matrix [B, AB, ..., A^{n-1}B].
namespace detail {
/// A square and non-empty, B with as many rows and at least one column, both finite.
inline void require_pair(const char* fn, const MatrixXd& A, const MatrixXd& B) {
  if (A.rows() == 0 || A.rows() != A.cols()) design_fail(fn, "A must be square and non-empty, not " + dims(A.rows(), A.cols()));
  if (B.rows() != A.rows() || B.cols() == 0)
    design_fail(fn, "B must have n = " + std::to_string(A.rows()) + " rows and at least one column, not " + dims(B.rows(), B.cols()));
  require_finite(fn, "A", A);
  require_finite(fn, "B", B);
}
/// The power of two nearest ||M||_F (1 for M = 0): scaling by it is exact in
/// floating point (as LAPACK's balancing scales by powers of the radix), so a
/// well-scaled problem gives bit-identical results with or without it.
inline double scale_of(const MatrixXd& M) {
  const double s = M.norm();
  return s > 0.0 && std::isfinite(s) ? std::ldexp(1.0, std::ilogb(s)) : 1.0;
}
/// M / scale_of(M): the scale-free copy used by the rank tests.
inline MatrixXd normalised(const MatrixXd& M) { return M / scale_of(M); }
}  // namespace detail

inline MatrixXd ctrb(const MatrixXd& A, const MatrixXd& B) {
  detail::require_pair("ctrb", A, B);
  const Eigen::Index n = A.rows(), m = B.cols();
  MatrixXd C(n, n * m);
  MatrixXd blk = B;
  for (Eigen::Index k = 0; k < n; ++k) {
    C.middleCols(k * m, m) = blk;
    blk = A * blk;
  }
  return C;
}

/// Numerical rank by SVD with a relative tolerance.
inline Eigen::Index rank(const MatrixXd& M, double rtol = 1e-10) {
  if (M.size() == 0) return 0;
  detail::require_finite("rank", "M", M);
  Eigen::JacobiSVD<MatrixXd> svd(M);
  const auto s = svd.singularValues();
  Eigen::Index r = 0;
  for (Eigen::Index i = 0; i < s.size(); ++i)
    if (s(i) > rtol * s(0)) ++r;
  return r;
}

/// Assumption 6.1: (A, B) controllable and rank B = m. Tested on A/||A||
/// and B/||B|| (controllability does not change with the scale of A or B;
/// the rank test of the raw ctrb(A, B) would: its blocks scale as ||A||^k).
inline bool is_controllable(const MatrixXd& A, const MatrixXd& B) {
  detail::require_pair("is_controllable", A, B);
  const MatrixXd An = detail::normalised(A), Bn = detail::normalised(B);
  return rank(ctrb(An, Bn)) == A.rows() && rank(Bn) == B.cols();
}

/// An invertible T~ with T~ B = [0; B2] (3.33)/(6.5). When the first n - m
/// rows of B are already zero, T~ = I (keeps the modeller's coordinates, as
/// in the thesis's examples); otherwise T~ is orthogonal, from the QR
/// decomposition B = Q R: T~ = [Q2^T; Q1^T] (Edwards & Spurgeon).
inline MatrixXd regular_form(const MatrixXd& B) {
  const Eigen::Index n = B.rows(), m = B.cols();
  if (m == 0 || m > n) detail::design_fail("regular_form", "B must be n x m with 1 <= m <= n, not " + detail::dims(n, m));
  detail::require_finite("regular_form", "B", B);
  if (rank(B) < m)
    detail::design_fail("regular_form", "rank B = " + std::to_string(rank(B)) + " < m = " + std::to_string(m) +
                                            ": B must have full column rank (3.33)");
  if (B.topRows(n - m).norm() <= 1e-14 * B.norm()) return MatrixXd::Identity(n, n);
  Eigen::HouseholderQR<MatrixXd> qr(B);
  const MatrixXd Q = qr.householderQ();
  MatrixXd T(n, n);
  T.topRows(n - m) = Q.rightCols(n - m).transpose();
  T.bottomRows(m) = Q.leftCols(m).transpose();
  return T;
}

/// Coefficients of prod (s - p_i), highest power first; real for conjugate sets.
inline VectorXd poly_from_roots(const std::vector<std::complex<double>>& p) {
  std::vector<std::complex<double>> c{1.0};
  for (const auto& r : p) {
    std::vector<std::complex<double>> nc(c.size() + 1, 0.0);
    for (std::size_t k = 0; k < c.size(); ++k) {
      nc[k] += c[k];
      nc[k + 1] -= r * c[k];
    }
    c = nc;
  }
  VectorXd out(static_cast<Eigen::Index>(c.size()));
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (std::abs(c[k].imag()) > 1e-9 * (1.0 + std::abs(c[k])))
      detail::design_fail("place", "the poles must come in complex-conjugate pairs");
    out(static_cast<Eigen::Index>(k)) = c[k].real();
  }
  return out;
}

namespace detail {
inline void require_poles(const char* fn, Eigen::Index n, const std::vector<std::complex<double>>& poles) {
  if (static_cast<Eigen::Index>(poles.size()) != n)
    design_fail(fn, "need n = " + std::to_string(n) + " poles, got " + std::to_string(poles.size()));
  for (const auto& p : poles)
    if (!std::isfinite(p.real()) || !std::isfinite(p.imag())) design_fail(fn, "a pole is NaN or infinite");
}
/// Largest multiplicity among the poles (equal within 1e-12 relative).
inline std::size_t max_multiplicity(const std::vector<std::complex<double>>& poles) {
  std::size_t best = 0;
  for (const auto& p : poles) {
    std::size_t k = 0;
    for (const auto& q : poles) k += std::abs(p - q) <= 1e-12 * std::max(1.0, std::abs(p)) ? 1 : 0;
    best = std::max(best, k);
  }
  return best;
}
/// Ackermann on (A, b) already scaled to norm 1.
inline Eigen::RowVectorXd acker_unit(const MatrixXd& A, const VectorXd& b, const std::vector<std::complex<double>>& poles) {
  const Eigen::Index n = A.rows();
  const MatrixXd C = ctrb(A, b);
  Eigen::FullPivLU<MatrixXd> lu(C);
  lu.setThreshold(1e-10);
  if (lu.rank() < n) design_fail("place", "(A, B) is not controllable");
  const VectorXd c = poly_from_roots(poles);
  MatrixXd pA = MatrixXd::Zero(n, n), Ak = MatrixXd::Identity(n, n);
  for (Eigen::Index k = n; k >= 0; --k) {  // c(0) s^n + ... + c(n)
    pA += c(k) * Ak;
    Ak = A * Ak;
  }
  Eigen::RowVectorXd en = Eigen::RowVectorXd::Zero(n);
  en(n - 1) = 1.0;
  return en * lu.solve(MatrixXd::Identity(n, n)) * pA;
}
}  // namespace detail

/// Single-input pole placement by Ackermann's formula: k = e_n^T C^{-1} p(A).
/// Repeated poles are allowed (as python-control's acker). Solved on the
/// scaled problem A/a, b/b0, poles/a (a, b0 the powers of two nearest ||A||,
/// ||b||), k = a k'/b0: a problem and its time-scaled copy get the same answer.
inline Eigen::RowVectorXd acker(const MatrixXd& A, const VectorXd& b, const std::vector<std::complex<double>>& poles) {
  detail::require_pair("acker", A, b);
  detail::require_poles("acker", A.rows(), poles);
  if (b.norm() == 0.0) detail::design_fail("acker", "(A, B) is not controllable (B = 0)");
  const double a = detail::scale_of(A), b0 = detail::scale_of(b);
  std::vector<std::complex<double>> ps;
  for (const auto& p : poles) ps.push_back(p / a);
  return (a / b0) * detail::acker_unit(A / a, b / b0, ps);
}

/// K with eig(A - B K) = poles. As python-control's place, a pole may be
/// repeated at most rank(B) times (use acker for more, single input).
/// Multi-input: K = F0 + v k with a fixed pseudo-random F0, v making
/// (A - B F0, B v) controllable (Heymann), then Ackermann; on the scaled
/// problem like acker.
inline MatrixXd place(const MatrixXd& A, const MatrixXd& B, const std::vector<std::complex<double>>& poles) {
  detail::require_pair("place", A, B);
  detail::require_poles("place", A.rows(), poles);
  const Eigen::Index n = A.rows(), m = B.cols();
  const MatrixXd Bn = detail::normalised(B);
  const auto rB = static_cast<std::size_t>(rank(Bn));
  if (rB == 0) detail::design_fail("place", "(A, B) is not controllable (B = 0)");
  if (detail::max_multiplicity(poles) > rB)
    detail::design_fail("place", "a pole is repeated " + std::to_string(detail::max_multiplicity(poles)) +
                                     " times, more than rank B = " + std::to_string(rB) +
                                     " allows (use acker for repeated single-input poles)");
  if (!is_controllable(A, B))
    detail::design_fail("place", "(A, B) is not controllable (numerically: the controllability matrix of A/||A||, "
                                 "B/||B|| has rank < n at relative tolerance 1e-10)");
  if (m == 1) return acker(A, B.col(0), poles);
  const double a = detail::scale_of(A), b0 = detail::scale_of(B);
  const MatrixXd An = A / a;
  std::vector<std::complex<double>> ps;
  for (const auto& p : poles) ps.push_back(p / a);
  std::uint64_t s = 0x9E3779B97F4A7C15ull;
  auto rnd = [&]() {
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    return static_cast<double>(s % 2000001) / 1e6 - 1.0;
  };
  for (int attempt = 0; attempt < 50; ++attempt) {
    MatrixXd F0(m, n);
    VectorXd v(m);
    for (Eigen::Index i = 0; i < m; ++i) {
      v(i) = rnd();
      for (Eigen::Index j = 0; j < n; ++j) F0(i, j) = attempt == 0 ? 0.0 : rnd();
    }
    const MatrixXd Af = An - Bn * F0;
    const VectorXd b = Bn * v;
    if (rank(ctrb(detail::normalised(Af), detail::normalised(b)), 1e-9) < n) continue;
    const double an = detail::scale_of(Af), bn = detail::scale_of(b);
    std::vector<std::complex<double>> pf;
    for (const auto& p : ps) pf.push_back(p / an);
    const Eigen::RowVectorXd k = (an / bn) * detail::acker_unit(Af / an, b / bn, pf);
    return (a / b0) * (F0 + v * k);
  }
  detail::design_fail("place", "no cyclic feedback found (Heymann's reduction failed 50 times)");
}

/// T of (6.6): [[I, 0], [K, I]] T~.
inline MatrixXd sliding_transform(const MatrixXd& Ttilde, const MatrixXd& K) {
  const Eigen::Index m = K.rows(), nm = K.cols(), n = nm + m;
  if (m == 0 || Ttilde.rows() != n || Ttilde.cols() != n)
    detail::design_fail("sliding_transform", "T~ must be n x n with n = rows + cols of K = " + std::to_string(n) +
                                                 ", not " + detail::dims(Ttilde.rows(), Ttilde.cols()));
  detail::require_finite("sliding_transform", "T~", Ttilde);
  detail::require_finite("sliding_transform", "K", K);
  MatrixXd L = MatrixXd::Identity(n, n);
  L.bottomLeftCorner(m, nm) = K;
  return L * Ttilde;
}

/// P with A^T P + P A = -Q (2.4)/(6.15): Bartels-Stewart on the complex
/// Schur form of A^T = U S U^H: S Y + Y S^H = -U^H Q U, P = U Y U^H.
/// Q must be symmetric (to 100 eps relative): a non-symmetric Q is an error,
/// not silently symmetrised. Eigenvalue pairs with |lambda_i + conj lambda_j|
/// below 1e-13 ||A|| make the equation singular: an error.
inline MatrixXd lyap(const MatrixXd& A, const MatrixXd& Q) {
  using C = std::complex<double>;
  const Eigen::Index n = A.rows();
  if (n == 0 || A.cols() != n) detail::design_fail("lyap", "A must be square and non-empty, not " + detail::dims(A.rows(), A.cols()));
  if (Q.rows() != n || Q.cols() != n)
    detail::design_fail("lyap", "Q must be " + detail::dims(n, n) + " like A, not " + detail::dims(Q.rows(), Q.cols()));
  detail::require_finite("lyap", "A", A);
  detail::require_finite("lyap", "Q", Q);
  if ((Q - Q.transpose()).norm() > 100.0 * std::numeric_limits<double>::epsilon() * Q.norm())
    detail::design_fail("lyap", "Q must be symmetric (||Q - Q^T|| / ||Q|| = " +
                                    std::to_string((Q - Q.transpose()).norm() / Q.norm()) + ")");
  const double scaleA = A.norm();
  Eigen::ComplexSchur<MatrixXd> cs(A.transpose());
  const Eigen::MatrixXcd U = cs.matrixU(), S = cs.matrixT();
  const Eigen::MatrixXcd Cm = -(U.adjoint() * Q.cast<C>() * U);
  Eigen::MatrixXcd Y = Eigen::MatrixXcd::Zero(n, n);
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    for (Eigen::Index j = n - 1; j >= 0; --j) {
      C acc = Cm(i, j);
      for (Eigen::Index k = i + 1; k < n; ++k) acc -= S(i, k) * Y(k, j);
      for (Eigen::Index k = j + 1; k < n; ++k) acc -= Y(i, k) * std::conj(S(j, k));
      const C d = S(i, i) + std::conj(S(j, j));
      if (!(std::abs(d) > 1e-13 * scaleA))
        detail::design_fail("lyap", "A has eigenvalues with lambda_i + conj(lambda_j) = 0 (relative to ||A||): "
                                    "A^T P + P A = -Q is singular");
      Y(i, j) = acc / d;
    }
  }
  const MatrixXd P = (U * Y * U.adjoint()).real();
  return 0.5 * (P + P.transpose());
}

}  // namespace smc::design
