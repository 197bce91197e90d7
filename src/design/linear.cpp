// The SLICOT-backed linear design tools of smc/design/linear.hpp: place,
// place_varga (SB01BD), lyap, lyap_solve (SB03MD), care, lqr (SB02OD).
// SLICOT 5.0 as Debian ships it (libslicot-dev), through its Fortran 77
// interface (slicot.hpp).
#include "smc/design/linear.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "slicot.hpp"

namespace smc::design {

namespace {

using Poles = std::vector<std::complex<double>>;

int to_int(Eigen::Index i) { return static_cast<int>(i); }

/// The poles as SB01BD wants them: real parts and imaginary parts, each
/// complex pole followed by its conjugate (exactly conjugate: the pair is
/// matched within 1e-9 relative and the second set to the first's conj).
void conjugate_ordered(const char* fn, const Poles& poles, VectorXd& wr, VectorXd& wi) {
  const std::size_t np = poles.size();
  std::vector<bool> used(np, false);
  wr.resize(to_int(static_cast<Eigen::Index>(np)));
  wi.resize(wr.size());
  Eigen::Index k = 0;
  for (std::size_t i = 0; i < np; ++i) {
    if (used[i]) continue;
    const auto p = poles[i];
    used[i] = true;
    if (p.imag() == 0.0) {
      wr(k) = p.real();
      wi(k++) = 0.0;
      continue;
    }
    std::size_t best = np;
    double dbest = 0.0;
    for (std::size_t j = 0; j < np; ++j) {
      if (used[j]) continue;
      const double d = std::abs(poles[j] - std::conj(p));
      if (best == np || d < dbest) best = j, dbest = d;
    }
    if (best == np || dbest > 1e-9 * (1.0 + std::abs(p)))
      detail::design_fail(fn, fmt::format("the poles must come in complex-conjugate pairs ({}{:+}i has no conjugate)",
                                          p.real(), p.imag()));
    used[best] = true;
    const double im = std::abs(p.imag());
    wr(k) = p.real();
    wi(k++) = im;
    wr(k) = p.real();
    wi(k++) = -im;
  }
}

/// SB01BD on (A, B, poles), every eigenvalue of A with Re >= alpha moved.
/// Returns K = -F, so that eig(A - B K) = poles.
MatrixXd sb01bd(const char* fn, const MatrixXd& A, const MatrixXd& B, const Poles& poles, double alpha) {
  const int n = to_int(A.rows()), m = to_int(B.cols()), np = static_cast<int>(poles.size());
  VectorXd wr, wi;
  conjugate_ordered(fn, poles, wr, wi);
  MatrixXd a = A, b = B, f = MatrixXd::Zero(m, n), z(n, n);
  const int ldwork = std::max({1, 5 * m, 5 * n, 2 * n + 4 * m});
  VectorXd dwork(ldwork);
  const double tol = 0.0;  // SLICOT's default controllability tolerance
  int nfp = 0, nap = 0, nup = 0, iwarn = 0, info = 0;
  sb01bd_("C", &n, &m, &np, &alpha, a.data(), &n, b.data(), &n, wr.data(), wi.data(), &nfp, &nap, &nup, f.data(),
          &m, z.data(), &n, &tol, dwork.data(), &ldwork, &iwarn, &info, 1);
  switch (info) {
    case 0: break;
    case 1: detail::design_fail(fn, "SB01BD: the reduction of A to real Schur form failed");
    case 2: detail::design_fail(fn, "SB01BD: a failure was detected during the ordering of the real Schur form of A");
    case 3:
      detail::design_fail(fn, fmt::format("SB01BD: {} poles given, more than the {} eigenvalues of A to be moved", np,
                                           n - nfp));
    case 4:
      detail::design_fail(fn, "SB01BD: a complex-conjugate pair was to be placed where only one real eigenvalue "
                              "is controllable");
    default: detail::design_fail(fn, fmt::format("SB01BD: illegal argument {}", -info));
  }
  if (nup > 0)
    detail::design_fail(fn, fmt::format("(A, B) is not controllable: SB01BD found {} uncontrollable eigenvalue{}; "
                                        "{} of {} poles placed",
                                        nup, nup == 1 ? "" : "s", nap, np));
  if (nap != np)
    detail::design_fail(fn, fmt::format("SB01BD placed {} of {} poles", nap, np));
  return -f;
}

/// Every eigenvalue of A strictly right of the returned abscissa.
double below_spectrum(const MatrixXd& A) {
  const Eigen::VectorXcd ev = Eigen::EigenSolver<MatrixXd>(A, false).eigenvalues();
  const double lo = ev.real().minCoeff();
  return lo - 1.0 - std::abs(lo);
}

void require_symmetric(const char* fn, const char* name, const MatrixXd& M) {
  const double asym = (M - M.transpose()).norm(), scale = M.norm();
  if (asym > 100.0 * std::numeric_limits<double>::epsilon() * scale)
    detail::design_fail(fn, fmt::format("{} must be symmetric (||{} - {}^T|| / ||{}|| = {:.3g})", name, name, name,
                                        name, asym / scale));
}

void require_square(const char* fn, const char* name, const MatrixXd& M, Eigen::Index n) {
  if (M.rows() != n || M.cols() != n)
    detail::design_fail(fn, fmt::format("{} must be {}x{}, not {}", name, n, n, detail::dims(M.rows(), M.cols())));
  detail::require_finite(fn, name, M);
}

/// Exact power-of-two scaling: a problem and its time-scaled copy get the same answer.
MatrixXd place_scaled(const char* fn, const MatrixXd& A, const MatrixXd& B, const Poles& poles,
                      std::optional<double> alpha) {
  if (B.norm() == 0.0) detail::design_fail(fn, "(A, B) is not controllable (B = 0)");
  {  // the pairing checked on the user's poles, so a message names them, not the scaled ones
    VectorXd wr, wi;
    conjugate_ordered(fn, poles, wr, wi);
  }
  const double a = detail::scale_of(A), b0 = detail::scale_of(B);
  Poles ps;
  for (const auto& p : poles) ps.push_back(p / a);
  const MatrixXd As = A / a;
  return (a / b0) * sb01bd(fn, As, B / b0, ps, alpha ? *alpha / a : below_spectrum(As));
}

}  // namespace

MatrixXd place(const MatrixXd& A, const MatrixXd& B, const Poles& poles) {
  detail::require_pair("place", A, B);
  detail::require_poles("place", A.rows(), poles);
  const auto rB = static_cast<std::size_t>(rank(detail::normalised(B)));
  if (rB == 0) detail::design_fail("place", "(A, B) is not controllable (B = 0)");
  if (detail::max_multiplicity(poles) > rB)
    detail::design_fail("place", "a pole is repeated " + std::to_string(detail::max_multiplicity(poles)) +
                                     " times, more than rank B = " + std::to_string(rB) +
                                     " allows (use place_varga, or acker for a single input)");
  return place_scaled("place", A, B, poles, std::nullopt);
}

MatrixXd place_varga(const MatrixXd& A, const MatrixXd& B, const Poles& poles, std::optional<double> alpha) {
  detail::require_pair("place_varga", A, B);
  if (!alpha) {
    detail::require_poles("place_varga", A.rows(), poles);
  } else {
    if (!std::isfinite(*alpha)) detail::design_fail("place_varga", "alpha must be finite");
    if (poles.size() > static_cast<std::size_t>(A.rows()))
      detail::design_fail("place_varga", fmt::format("at most n = {} poles, got {}", A.rows(), poles.size()));
    for (const auto& p : poles)
      if (!std::isfinite(p.real()) || !std::isfinite(p.imag()))
        detail::design_fail("place_varga", "a pole is NaN or infinite");
  }
  return place_scaled("place_varga", A, B, poles, alpha);
}

LyapSolution lyap_solve(const MatrixXd& A, const MatrixXd& Q) {
  const Eigen::Index n = A.rows();
  if (n == 0 || A.cols() != n) detail::design_fail("lyap", "A must be square and non-empty, not " + detail::dims(A.rows(), A.cols()));
  if (Q.rows() != n || Q.cols() != n)
    detail::design_fail("lyap", "Q must be " + detail::dims(n, n) + " like A, not " + detail::dims(Q.rows(), Q.cols()));
  detail::require_finite("lyap", "A", A);
  detail::require_finite("lyap", "Q", Q);
  require_symmetric("lyap", "Q", Q);
  const int ni = to_int(n);
  MatrixXd a = A, u(n, n), c = -Q;
  VectorXd wr(n), wi(n);
  std::vector<int> iwork(static_cast<std::size_t>(n * n));
  const int ldwork = std::max(1, 2 * ni * ni + 3 * ni);
  VectorXd dwork(ldwork);
  double scale = 1.0, sep = 0.0, ferr = 0.0;
  int info = 0;
  // A^T X + X A = scale C (TRANA = 'N'), C = -Q; JOB = 'B': X, SEP and FERR
  sb03md_("C", "B", "N", "N", &ni, a.data(), &ni, u.data(), &ni, c.data(), &ni, &scale, &sep, &ferr, wr.data(),
          wi.data(), iwork.data(), dwork.data(), &ldwork, &info, 1, 1, 1, 1);
  if (info == ni + 1)
    detail::design_fail("lyap", fmt::format("A has eigenvalues with lambda_i + conj(lambda_j) = 0 (SB03MD: A and -A^T "
                                            "have common or very close eigenvalues; sep = {:.3g}): A^T P + P A = -Q is "
                                            "singular", sep));
  if (info > 0) detail::design_fail("lyap", "SB03MD: the QR algorithm failed to compute the eigenvalues of A");
  if (info < 0) detail::design_fail("lyap", fmt::format("SB03MD: illegal argument {}", -info));
  LyapSolution r;
  r.P = c / scale;
  r.P = 0.5 * (r.P + r.P.transpose()).eval();
  r.sep = sep;
  r.ferr = ferr;
  if (!r.P.allFinite()) detail::design_fail("lyap", "the solution overflowed (A^T P + P A = -Q is nearly singular)");
  return r;
}

MatrixXd lyap(const MatrixXd& A, const MatrixXd& Q) { return lyap_solve(A, Q).P; }

CareSolution care(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R_in, const MatrixXd& S_in,
                  bool stabilizing) {
  detail::require_pair("care", A, B);
  const Eigen::Index n = A.rows(), m = B.cols();
  require_square("care", "Q", Q, n);
  require_symmetric("care", "Q", Q);
  const MatrixXd R = R_in.size() == 0 ? MatrixXd::Identity(m, m) : R_in;
  require_square("care", "R", R, m);
  require_symmetric("care", "R", R);
  if (Eigen::LLT<MatrixXd>(R).info() != Eigen::Success) detail::design_fail("care", "R must be positive definite");
  const bool has_s = S_in.size() != 0;
  const MatrixXd S = has_s ? S_in : MatrixXd::Zero(n, m);
  if (S.rows() != n || S.cols() != m)
    detail::design_fail("care", fmt::format("S must be {}x{} like B, not {}", n, m, detail::dims(S.rows(), S.cols())));
  detail::require_finite("care", "S", S);
  const int ni = to_int(n), mi = to_int(m), n2 = 2 * ni, lds = n2 + mi;
  MatrixXd X(n, n), Ss(lds, lds), T(lds, n2), U(n2, n2);
  VectorXd alfar(n2), alfai(n2), beta(n2);
  std::vector<int> iwork(static_cast<std::size_t>(std::max({1, mi, n2}))), bwork(static_cast<std::size_t>(n2));
  const int ldwork = std::max({7 * (n2 + 1) + 16, 16 * ni, n2 + mi, 3 * mi});
  VectorXd dwork(ldwork);
  const double tol = 0.0;
  double rcond = 0.0;
  int info = 0;
  sb02od_("C", "B", "N", "U", has_s ? "N" : "Z", stabilizing ? "S" : "U", &ni, &mi, &mi, A.data(), &ni, B.data(), &ni,
          Q.data(), &ni, R.data(), &mi, S.data(), &ni, &rcond, X.data(), &ni, alfar.data(), alfai.data(), beta.data(),
          Ss.data(), &lds, T.data(), &lds, U.data(), &n2, &tol, iwork.data(), dwork.data(), &ldwork, bwork.data(),
          &info, 1, 1, 1, 1, 1, 1);
  switch (info) {
    case 0: break;
    case 1: detail::design_fail("care", "SB02OD: the extended matrix pencil is singular (R numerically singular?)");
    case 2: detail::design_fail("care", "SB02OD: the QZ algorithm failed");
    case 3: detail::design_fail("care", "SB02OD: reordering of the generalised Schur form failed");
    case 4:
      detail::design_fail("care", "SB02OD: after reordering, rounding moved eigenvalues across the imaginary axis "
                                  "(the problem is ill conditioned)");
    case 5:
    case 6:
      detail::design_fail("care", "no stabilising solution: the Hamiltonian pencil has eigenvalues on the imaginary "
                                  "axis ((A, B) not stabilisable, or (Q, A) has an unobservable mode on it; SB02OD "
                                  "INFO = " + std::to_string(info) + ")");
    default: detail::design_fail("care", fmt::format("SB02OD: illegal argument {}", -info));
  }
  CareSolution r;
  r.X = 0.5 * (X + X.transpose());
  r.rcond = rcond;
  r.G = R.llt().solve(B.transpose() * r.X + S.transpose());
  for (int i = 0; i < ni; ++i) r.L.emplace_back(alfar(i) / beta(i), alfai(i) / beta(i));
  if (!r.X.allFinite() || !r.G.allFinite()) detail::design_fail("care", "the solution is not finite (ill conditioned)");
  return r;
}

LqrSolution lqr(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R, const MatrixXd& N) {
  detail::require_pair("lqr", A, B);
  if (R.size() == 0) detail::design_fail("lqr", "R must be given (m x m, symmetric positive definite)");
  CareSolution c;
  try {
    c = care(A, B, Q, R, N, true);
  } catch (const DesignError& e) {  // the user called lqr: say so
    const std::string w = e.what();
    detail::design_fail("lqr", w.substr(w.find(':') + 2));
  }
  LqrSolution r;
  r.K = c.G;
  r.S = c.X;
  r.E = c.L;
  return r;
}

}  // namespace smc::design
