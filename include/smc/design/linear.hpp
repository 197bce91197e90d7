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
#pragma once

#include <complex>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>

namespace smc::design {

using Eigen::MatrixXd;
using Eigen::VectorXd;

/// Controllability matrix [B, AB, ..., A^{n-1}B].
inline MatrixXd ctrb(const MatrixXd& A, const MatrixXd& B) {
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
  Eigen::JacobiSVD<MatrixXd> svd(M);
  const auto s = svd.singularValues();
  Eigen::Index r = 0;
  for (Eigen::Index i = 0; i < s.size(); ++i)
    if (s(i) > rtol * s(0)) ++r;
  return r;
}

/// Assumption 6.1: (A, B) controllable and rank B = m.
inline bool is_controllable(const MatrixXd& A, const MatrixXd& B) {
  return rank(ctrb(A, B)) == A.rows() && rank(B) == B.cols();
}

/// An invertible T~ with T~ B = [0; B2] (3.33)/(6.5). When the first n - m
/// rows of B are already zero, T~ = I (keeps the modeller's coordinates, as
/// in the thesis's examples); otherwise T~ is orthogonal, from the QR
/// decomposition B = Q R: T~ = [Q2^T; Q1^T] (Edwards & Spurgeon).
inline MatrixXd regular_form(const MatrixXd& B) {
  const Eigen::Index n = B.rows(), m = B.cols();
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
      throw std::invalid_argument("place: poles must come in complex-conjugate pairs");
    out(static_cast<Eigen::Index>(k)) = c[k].real();
  }
  return out;
}

/// Single-input pole placement by Ackermann's formula: k = e_n^T C^{-1} p(A).
inline Eigen::RowVectorXd acker(const MatrixXd& A, const VectorXd& b, const std::vector<std::complex<double>>& poles) {
  const Eigen::Index n = A.rows();
  if (static_cast<Eigen::Index>(poles.size()) != n) throw std::invalid_argument("place: need n poles");
  const MatrixXd C = ctrb(A, b);
  Eigen::FullPivLU<MatrixXd> lu(C);
  if (lu.rank() < n) throw std::invalid_argument("place: (A, B) is not controllable");
  const VectorXd c = poly_from_roots(poles);
  MatrixXd pA = MatrixXd::Zero(n, n), Ak = MatrixXd::Identity(n, n);
  for (Eigen::Index k = n; k >= 0; --k) {  // c(0) s^n + ... + c(n)
    pA += c(k) * Ak;
    Ak = A * Ak;
  }
  Eigen::RowVectorXd en = Eigen::RowVectorXd::Zero(n);
  en(n - 1) = 1.0;
  return en * lu.inverse() * pA;
}

/// K with eig(A - B K) = poles. Multi-input: K = F0 + v k with a fixed
/// pseudo-random F0, v making (A - B F0, B v) controllable (Heymann), then Ackermann.
inline MatrixXd place(const MatrixXd& A, const MatrixXd& B, const std::vector<std::complex<double>>& poles) {
  const Eigen::Index n = A.rows(), m = B.cols();
  if (m == 1) return acker(A, B.col(0), poles);
  if (!is_controllable(A, B)) throw std::invalid_argument("place: (A, B) is not controllable");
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
    const MatrixXd Af = A - B * F0;
    const VectorXd b = B * v;
    if (rank(ctrb(Af, b), 1e-9) < n) continue;
    const Eigen::RowVectorXd k = acker(Af, b, poles);
    return F0 + v * k;
  }
  throw std::runtime_error("place: no cyclic feedback found");
}

/// T of (6.6): [[I, 0], [K, I]] T~.
inline MatrixXd sliding_transform(const MatrixXd& Ttilde, const MatrixXd& K) {
  const Eigen::Index m = K.rows(), nm = K.cols(), n = nm + m;
  MatrixXd L = MatrixXd::Identity(n, n);
  L.bottomLeftCorner(m, nm) = K;
  return L * Ttilde;
}

/// P with A^T P + P A = -Q (2.4)/(6.15): Bartels-Stewart on the complex
/// Schur form of A^T = U S U^H: S Y + Y S^H = -U^H Q U, P = U Y U^H.
inline MatrixXd lyap(const MatrixXd& A, const MatrixXd& Q) {
  using C = std::complex<double>;
  const Eigen::Index n = A.rows();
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
      if (std::abs(d) < 1e-14) throw std::invalid_argument("lyap: A has eigenvalues with lambda_i + conj(lambda_j) = 0");
      Y(i, j) = acc / d;
    }
  }
  const MatrixXd P = (U * Y * U.adjoint()).real();
  return 0.5 * (P + P.transpose());
}

}  // namespace smc::design
