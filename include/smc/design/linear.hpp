// Linear design tools with the short names control engineers use.
// Host-side (dynamic sizes, may allocate); each states the equation it solves.
//
//   ctrb(A, B)        [B, AB, ..., A^{n-1} B]
//   is_controllable   rank ctrb(A, B) = n (Assumption 6.1)
//   regular_form(B)   T~ with T~ B = [0; B2], B2 nonsingular   (3.33), (6.4)-(6.5)
//   place(A, B, p)    K with eig(A - B K) = p, each pole at most rank B times
//                     (python-control's place; SLICOT SB01BD, Varga's Schur method)
//   place_varga(A, B, p[, alpha])  the same, any multiplicity (python-control's place_varga)
//   acker(A, b, p)    single input, Ackermann's formula (python-control's acker)
//   sliding_transform T = [[I, 0], [K, I]] T~                 (6.6)
//   lyap(A, Q)        P with A^T P + P A = -Q                 (2.4), (6.15)   (SLICOT SB03MD)
//                     (python-control's lyap and MATLAB's lyap(A,Q) solve A X + X A^T + Q = 0:
//                      call them with A^T to compare)
//   lyap_solve(A, Q)  the same, with SB03MD's separation estimate and forward error bound
//   care(A, B, Q[, R, S])  X with A^T X + X A - (X B + S) R^{-1} (B^T X + S^T) + Q = 0,
//                     stabilising; G = R^{-1}(B^T X + S^T), L = eig(A - B G)  (SLICOT SB02OD)
//   lqr(A, B, Q, R[, N])   K = R^{-1}(B^T S + N^T) minimising int x'Qx + u'Ru + 2x'Nu,
//                     S the care solution, E = eig(A - B K)  (python-control's lqr)
//
// The functions marked SLICOT are compiled in src/design/linear.cpp against
// Debian's libslicot (SLICOT 5.0, the library behind MATLAB's and
// python-control's place, lyap and care); the rest are header-only.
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
#include <optional>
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

/// K with eig(A - B K) = poles, by SLICOT's SB01BD (Varga's Schur method,
/// the method of python-control's place_varga and MATLAB's place for
/// repeated poles). As python-control's place, a pole may be repeated at
/// most rank(B) times (use place_varga or acker for more). Solved on the
/// exactly scaled problem A/a, B/b0, poles/a (a, b0 the powers of two
/// nearest ||A||, ||B||), K = a K'/b0. Complex poles must come in conjugate
/// pairs; an uncontrollable pair is an error naming the number of
/// uncontrollable eigenvalues SB01BD found.
MatrixXd place(const MatrixXd& A, const MatrixXd& B, const std::vector<std::complex<double>>& poles);

/// python-control's place_varga: as place, but any multiplicity (a repeated
/// pole gets a Jordan block). With alpha, only the eigenvalues of A with
/// real part >= alpha are moved, to the first poles (continuous time, as
/// SB01BD's ALPHA); the poles vector then may be shorter than n.
MatrixXd place_varga(const MatrixXd& A, const MatrixXd& B, const std::vector<std::complex<double>>& poles,
                     std::optional<double> alpha = std::nullopt);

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

/// What SB03MD reports with a Lyapunov solution.
struct LyapSolution {
  MatrixXd P;        ///< A^T P + P A = -Q
  double sep = 0.0;  ///< estimate of sep(A^T, -A) = min ||A^T X + X A||_F / ||X||_F: small means ill-posed
  double ferr = 0.0; ///< estimated bound on ||P - P_exact||_F / ||P||_F
};

/// P with A^T P + P A = -Q (2.4)/(6.15), by SLICOT's SB03MD (Bartels-Stewart
/// on the real Schur form of A), with its separation estimate and forward
/// error bound. Q must be symmetric (to 100 eps relative): a non-symmetric Q
/// is an error, not silently symmetrised. When A and -A^T have common or
/// numerically close eigenvalues (SB03MD's INFO = N+1) the equation is
/// singular: an error.
LyapSolution lyap_solve(const MatrixXd& A, const MatrixXd& Q);

/// lyap_solve(A, Q).P.
MatrixXd lyap(const MatrixXd& A, const MatrixXd& Q);

/// What care returns (python-control's X, L, G), and SB02OD's reciprocal
/// condition number of the linear system it solved for X.
struct CareSolution {
  MatrixXd X;                             ///< the stabilising (or anti-stabilising) solution
  std::vector<std::complex<double>> L;    ///< eig(A - B G)
  MatrixXd G;                             ///< R^{-1}(B^T X + S^T)
  double rcond = 0.0;
};

/// X with A^T X + X A - (X B + S) R^{-1} (B^T X + S^T) + Q = 0 (continuous
/// algebraic Riccati equation), by SLICOT's SB02OD (generalised Schur
/// method on the extended pencil; R need not be well conditioned). R empty:
/// identity; S empty: zero. Q symmetric, R symmetric positive definite.
/// stabilizing = false gives the anti-stabilising solution (python-control).
/// No stabilising solution ((A, B) not stabilisable, or (Q, A) with an
/// unobservable mode on the imaginary axis) is an error.
CareSolution care(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R = MatrixXd(),
                  const MatrixXd& S = MatrixXd(), bool stabilizing = true);

/// What lqr returns (python-control's K, S, E).
struct LqrSolution {
  MatrixXd K;                           ///< u = -K x
  MatrixXd S;                           ///< the Riccati solution
  std::vector<std::complex<double>> E;  ///< eig(A - B K)
};

/// The continuous-time linear quadratic regulator: u = -K x minimises
/// int_0^inf x'Q x + u'R u + 2 x'N u dt; K = R^{-1}(B^T S + N^T), S = care(A, B, Q, R, N).X.
/// The natural design of the linear part of a sliding surface (optimal
/// sliding surface: lqr on the reduced-order pair (A11, A12) of (6.6)).
LqrSolution lqr(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                const MatrixXd& N = MatrixXd());

}  // namespace smc::design
