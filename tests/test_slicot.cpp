// The SLICOT-backed design tools (place, place_varga, lyap, care, lqr):
// python-control's fixed-matrix tests ported (control/tests/statefbk_test.py
// and mateqn_test.py, python-control e60e5ebc), and seeded random batteries
// checking what each tool promises: closed-loop eigenvalues against SLICOT's
// own (SB01BD called directly, as python-control's place_varga calls it),
// Lyapunov residuals and forward errors against SB03MD's bound and a
// long-double reference, Riccati residuals and closed-loop stability.
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "slicot.hpp"
#include "smc/design/linear.hpp"

using namespace smc::design;
using C = std::complex<double>;
using Poles = std::vector<C>;

namespace {

std::string error_of(auto&& f) {
  try {
    f();
  } catch (const DesignError& e) {
    return e.what();
  }
  return "";
}

Poles eig(const MatrixXd& M) {
  const Eigen::VectorXcd e = Eigen::EigenSolver<MatrixXd>(M, false).eigenvalues();
  return Poles(e.data(), e.data() + e.size());
}

/// Largest distance from a wanted pole to its closed-loop eigenvalue, each
/// eigenvalue used once (greedy nearest, wanted poles taken in order),
/// relative to max(1, |pole|).
double pole_error(const Poles& got, Poles want) {
  std::vector<bool> used(got.size(), false);
  double worst = 0.0;
  for (const C& p : want) {
    std::size_t best = got.size();
    for (std::size_t i = 0; i < got.size(); ++i)
      if (!used[i] && (best == got.size() || std::abs(got[i] - p) < std::abs(got[best] - p))) best = i;
    used[best] = true;
    worst = std::max(worst, std::abs(got[best] - p) / std::max(1.0, std::abs(p)));
  }
  return worst;
}

MatrixXd mat(Eigen::Index r, Eigen::Index c, std::initializer_list<double> v) {
  MatrixXd M(r, c);
  auto it = v.begin();
  for (Eigen::Index i = 0; i < r; ++i)
    for (Eigen::Index j = 0; j < c; ++j) M(i, j) = *it++;
  return M;
}

Poles reals(std::initializer_list<double> v) {
  Poles p;
  for (double x : v) p.emplace_back(x, 0.0);
  return p;
}

/// python-control's place_varga, verbatim in its choices: SB01BD on the raw
/// data, alpha = -2 |min Re eig(A)|, tol = 0, F negated. NaN gain when
/// SB01BD does not place every pole.
MatrixXd slicot_reference_place(const MatrixXd& A, const MatrixXd& B, const Poles& poles) {
  const int n = static_cast<int>(A.rows()), m = static_cast<int>(B.cols()), np = n;
  Eigen::VectorXd wr(n), wi(n);
  for (int i = 0; i < n; ++i) wr(i) = poles[static_cast<std::size_t>(i)].real(), wi(i) = poles[static_cast<std::size_t>(i)].imag();
  double lo = 0.0;
  for (const C& e : eig(A)) lo = std::min(lo, e.real());
  const double alpha = -2.0 * std::abs(lo), tol = 0.0;
  MatrixXd a = A, b = B, f = MatrixXd::Zero(m, n), z(n, n);
  const int ldwork = std::max(5 * n, 2 * n + 5 * m) + 1;
  Eigen::VectorXd dwork(ldwork);
  int nfp = 0, nap = 0, nup = 0, iwarn = 0, info = 0;
  sb01bd_("C", &n, &m, &np, &alpha, a.data(), &n, b.data(), &n, wr.data(), wi.data(), &nfp, &nap, &nup, f.data(), &m,
          z.data(), &n, &tol, dwork.data(), &ldwork, &iwarn, &info, 1);
  if (info != 0 || nap != n) return MatrixXd::Constant(m, n, NAN);
  return -f;
}

}  // namespace

// ---- python-control statefbk_test.py ----

TEST(PythonControl, testPlace) {
  const MatrixXd A = mat(4, 4, {1.380, -0.2077, 6.715, -5.676, -0.5814, -4.290, 0, 0.6750, 1.067, 4.273, -6.654, 5.893,
                                0.0480, 4.273, 1.343, -2.104});
  const MatrixXd B = mat(4, 2, {0, 5.679, 1.136, 1.136, 0, 0, -3.146, 0});
  const Poles P = {{-0.5, 1}, {-0.5, -1}, {-5.0566, 0}, {-8.6659, 0}};
  const MatrixXd K = place(A, B, P);
  EXPECT_LT(pole_error(eig(A - B * K), P), 1e-12);  // python-control: 6 decimals
  EXPECT_NE(error_of([&] { place(A.bottomRows(3), B, P); }).find("A must be square"), std::string::npos);
  EXPECT_NE(error_of([&] { place(A, B.bottomRows(3), P); }).find("B must have n = 4 rows"), std::string::npos);
  // rank(B) = 2: three poles at one place is an error (ValueError there)
  EXPECT_NE(error_of([&] { place(A, B, reals({-0.5, -0.5, -0.5, -8.6659})); }).find("more than rank B = 2"),
            std::string::npos);
}

TEST(PythonControl, testPlace_varga_continuous) {
  const MatrixXd A = mat(2, 2, {1, -2, 3, -4}), B = mat(2, 1, {5, 7});
  const MatrixXd K = place_varga(A, B, reals({-2, -2}));
  EXPECT_LT(pole_error(eig(A - B * K), reals({-2, -2})), 1e-6);  // a double pole: error ~ sqrt(eps)
  // python-control's place refuses the double pole with one input
  EXPECT_NE(error_of([&] { place(A, B, reals({-2, -2})); }).find("more than rank B = 1"), std::string::npos);
  // regression test of python-control bug #177
  const MatrixXd A2 = mat(2, 2, {0, 1, 100, 0}), B2 = mat(2, 1, {0, 1});
  const Poles P2 = {{-20, 10}, {-20, -10}};
  EXPECT_LT(pole_error(eig(A2 - B2 * place_varga(A2, B2, P2)), P2), 1e-12);
  EXPECT_LT(pole_error(eig(A2 - B2 * place(A2, B2, P2)), P2), 1e-12);
}

TEST(PythonControl, testPlace_varga_continuous_partial_eigs) {
  // eig(A) = {-1, -2}; alpha = -1.5 keeps -2 and moves -1 to -3
  const MatrixXd A = mat(2, 2, {1, -2, 3, -4}), B = mat(2, 1, {5, 7});
  const MatrixXd K = place_varga(A, B, reals({-3}), -1.5);
  EXPECT_LT(pole_error(eig(A - B * K), reals({-2, -3})), 1e-12);
}

TEST(PythonControl, testAcker) {
  std::mt19937_64 rng(42);
  std::normal_distribution<double> g;
  for (int n = 1; n < 5; ++n)
    for (int t = 0; t < 10; ++t) {
      MatrixXd A(n, n), b(n, 1);
      for (double& x : A.reshaped()) x = g(rng);
      for (double& x : b.reshaped()) x = g(rng);
      if (!is_controllable(A, b)) continue;
      Poles p;
      for (int i = 0; i < n; ++i) p.emplace_back(-0.5 - 3.0 * std::abs(g(rng)), 0.0);
      EXPECT_LT(pole_error(eig(A - b * acker(A, b.col(0), p)), p), 1e-4) << n << " " << t;  // 4 decimals
    }
}

TEST(PythonControl, test_LQR_integrator) {
  const MatrixXd A = mat(1, 1, {0}), B = mat(1, 1, {1}), Q = mat(1, 1, {10}), R = mat(1, 1, {2});
  const LqrSolution s = lqr(A, B, Q, R);
  EXPECT_NEAR(s.S(0, 0), std::sqrt(20.0), 1e-12);
  EXPECT_NEAR(s.K(0, 0), std::sqrt(20.0) / 2.0, 1e-12);
  ASSERT_EQ(s.E.size(), 1u);
  EXPECT_NEAR(s.E[0].real(), -std::sqrt(20.0) / 2.0, 1e-12);
}

TEST(PythonControl, test_care_stabilizing_and_antistabilizing) {
  const MatrixXd A = mat(2, 2, {1, 0, 0, -1}), I = MatrixXd::Identity(2, 2);
  for (const C& l : care(A, I, I, I, MatrixXd::Zero(2, 2), true).L) EXPECT_LT(l.real(), 0.0);
  for (const C& l : care(A, I, I, I, MatrixXd::Zero(2, 2), false).L) EXPECT_GT(l.real(), 0.0);
}

// ---- python-control mateqn_test.py ----
// python-control's lyap(A, Q) solves A X + X A^T + Q = 0, ours A^T P + P A = -Q:
// the same equation with A transposed.

TEST(PythonControl, test_lyap) {
  for (const auto& [A, Q] : {std::pair{mat(2, 2, {-1, 1, -1, 0}), MatrixXd(MatrixXd::Identity(2, 2))},
                             std::pair{mat(2, 2, {1, 2, -3, -4}), mat(2, 2, {3, 1, 1, 1})}}) {
    const MatrixXd X = lyap(A.transpose(), Q);
    EXPECT_LT((A * X + X * A.transpose() + Q).norm(), 1e-13);  // python-control: 6 decimals
  }
}

TEST(PythonControl, test_care) {
  const MatrixXd A = mat(2, 2, {-2, -1, -1, -1}), Q = mat(2, 2, {0, 0, 0, 1}), B = mat(2, 2, {1, 0, 0, 4});
  const CareSolution s = care(A, B, Q);
  EXPECT_LT((A.transpose() * s.X + s.X * A - s.X * B * B.transpose() * s.X + Q).norm(), 1e-12);
  EXPECT_LT((B.transpose() * s.X - s.G).norm(), 1e-12);
  // L: the closed-loop eigenvalues
  EXPECT_LT(pole_error(eig(A - B * s.G), s.L), 1e-12);
}

TEST(PythonControl, test_care_g_with_R_and_S) {
  // test_care_g2's data with E = I (SB02OD solves the standard equation)
  const MatrixXd A = mat(2, 2, {-2, -1, -1, -1}), Q = mat(2, 2, {0, 0, 0, 1}), B = mat(2, 1, {1, 0});
  const MatrixXd R = mat(1, 1, {1}), S = mat(2, 1, {1, 0});
  const CareSolution s = care(A, B, Q, R, S);
  const MatrixXd G = R.inverse() * (B.transpose() * s.X + S.transpose());
  EXPECT_LT((A.transpose() * s.X + s.X * A - (s.X * B + S) * G + Q).norm(), 1e-12);
  EXPECT_LT((G - s.G).norm(), 1e-12);
  const MatrixXd R2 = mat(2, 2, {2, 0, 0, 1}), B2 = mat(2, 2, {1, 0, 0, 4});
  const CareSolution s2 = care(A, B2, Q, R2, MatrixXd::Zero(2, 2));
  EXPECT_LT((A.transpose() * s2.X + s2.X * A - s2.X * B2 * R2.inverse() * B2.transpose() * s2.X + Q).norm(), 1e-12);
}

// ---- input errors name the condition ----

TEST(SlicotInput, ErrorsNameTheCondition) {
  const MatrixXd A = mat(2, 2, {0, 1, 0, 0}), B = mat(2, 1, {0, 1}), I = MatrixXd::Identity(2, 2);
  EXPECT_NE(error_of([&] { place(I, mat(2, 1, {1, 0}), reals({-1, -2})); }).find("not controllable: SB01BD found 1 "
                                                                                  "uncontrollable eigenvalue"),
            std::string::npos);
  EXPECT_NE(error_of([&] { place(A, B, {{-1, 1}, {-2, 0}}); }).find("complex-conjugate pairs"), std::string::npos);
  EXPECT_NE(error_of([&] { lyap(A, I); }).find("A^T P + P A = -Q is singular"), std::string::npos);
  EXPECT_NE(error_of([&] { lqr(A, B, I, mat(1, 1, {-1})); }).find("lqr: R must be positive definite"),
            std::string::npos);
  EXPECT_NE(error_of([&] { care(A, B, mat(2, 2, {1, 1, 0, 1})); }).find("Q must be symmetric"), std::string::npos);
  // (A, B) with an uncontrollable mode on the imaginary axis: no stabilising solution
  EXPECT_NE(error_of([&] { care(mat(2, 2, {0, 0, 0, -1}), mat(2, 1, {0, 1}), MatrixXd::Zero(2, 2)); })
                .find("no stabilising solution"),
            std::string::npos);
  EXPECT_NE(error_of([&] { place_varga(A, B, reals({-1}), NAN); }).find("alpha must be finite"), std::string::npos);
}

// ---- seeded random batteries ----

TEST(SlicotBattery, PlaceIsWithinTenfoldOfSlicotsOwnEigenvalueError) {
  // n = 2..8, m = 1..3 (m < n); distinct real, complex pairs, and repeated
  // poles (multiplicity <= m, python-control's place's limit; place_varga
  // beyond it). A, B standard normal; poles in the left half plane.
  std::mt19937_64 rng(20261217);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(0.2, 5.0);
  struct Row {
    int cases = 0, slicot_failed = 0;
    std::vector<double> ratio, err;
  };
  std::map<std::string, Row> rows;
  int total = 0;
  for (int n = 2; n <= 8; ++n)
    for (int m = 1; m <= 3 && m < n; ++m)
      for (const char* kind : {"real", "complex", "repeated"})
        for (int t = 0; t < 4; ++t) {
          MatrixXd A(n, n), B(n, m);
          for (double& x : A.reshaped()) x = g(rng);
          for (double& x : B.reshaped()) x = g(rng);
          Poles p;
          const std::string k = kind;
          while (static_cast<int>(p.size()) < n) {
            if (k == "complex" && static_cast<int>(p.size()) + 2 <= n) {
              const double re = -u(rng), im = u(rng);
              p.emplace_back(re, im);
              p.emplace_back(re, -im);
            } else if (k == "repeated") {
              const double re = -u(rng);
              for (int j = 0; j < m + (m == 1 ? 1 : 0) && static_cast<int>(p.size()) < n; ++j) p.emplace_back(re, 0.0);
            } else {
              p.emplace_back(-u(rng), 0.0);
            }
          }
          ++total;
          Row& row = rows[std::to_string(m) + " input" + (m > 1 ? "s" : " ") + ", " + k];
          ++row.cases;
          const MatrixXd Kref = slicot_reference_place(A, B, p);
          if (!Kref.allFinite()) {
            ++row.slicot_failed;
            continue;
          }
          const double eref = pole_error(eig(A - B * Kref), p);
          const bool beyond_rank = k == "repeated" && m == 1;  // place refuses; place_varga places
          const MatrixXd K = beyond_rank ? place_varga(A, B, p) : place(A, B, p);
          const double e = pole_error(eig(A - B * K), p);
          const double ratio = e / std::max(eref, 1e-15);
          row.ratio.push_back(ratio);
          row.err.push_back(e);
          EXPECT_LE(e, 10.0 * std::max(eref, 1e-15)) << "n=" << n << " m=" << m << " " << k << " t=" << t;
        }
  EXPECT_EQ(total, 18 * 3 * 4);  // 18 (n, m) pairs, 3 kinds of poles, 4 draws
  std::printf("%-22s %5s %6s %12s %12s %12s\n", "poles", "cases", "refail", "median err", "max err", "max ratio");
  for (auto& [name, r] : rows) {
    std::sort(r.err.begin(), r.err.end());
    const double med = r.err.empty() ? NAN : r.err[r.err.size() / 2];
    const double mx = r.err.empty() ? NAN : r.err.back();
    const double mr = r.ratio.empty() ? NAN : *std::max_element(r.ratio.begin(), r.ratio.end());
    std::printf("%-22s %5d %6d %12.2e %12.2e %12.2f\n", name.c_str(), r.cases, r.slicot_failed, med, mx, mr);
  }
}

TEST(SlicotBattery, LyapunovResidualAndForwardErrorWithinSb03mdsBound) {
  // stable A = -(s I + M) with s shifting the spectrum from well-posed (s = 3)
  // to nearly singular (eigenvalues within 1e-6 of the axis); the reference
  // solves the Kronecker system (I (x) A^T + A^T (x) I) vec P = -vec Q in long double.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g;
  const double eps = std::numeric_limits<double>::epsilon();
  std::map<double, std::pair<std::vector<double>, std::vector<double>>> rows;  // gap -> forward errors, FERR
  int checked = 0;
  for (int n = 2; n <= 6; ++n)
    for (double gap : {3.0, 1e-2, 1e-4, 1e-6})
      for (int t = 0; t < 3; ++t) {
        MatrixXd M(n, n), L(n, n);
        for (double& x : M.reshaped()) x = g(rng);
        for (double& x : L.reshaped()) x = g(rng);
        const double shift = Eigen::EigenSolver<MatrixXd>(M, false).eigenvalues().real().maxCoeff();
        const MatrixXd A = M - (shift + gap) * MatrixXd::Identity(n, n);  // max Re eig(A) = -gap
        const MatrixXd Q = L * L.transpose() + MatrixXd::Identity(n, n);
        const LyapSolution s = lyap_solve(A, Q);
        using LD = long double;
        using MatL = Eigen::Matrix<LD, Eigen::Dynamic, Eigen::Dynamic>;
        const MatL Al = A.cast<LD>(), I = MatL::Identity(n, n);
        MatL Kr(n * n, n * n);
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < n; ++j) Kr.block(i * n, j * n, n, n) = I(i, j) * Al.transpose() + Al(j, i) * I;
        const Eigen::Matrix<LD, Eigen::Dynamic, 1> vq = -Q.cast<LD>().reshaped();
        const MatL Pex = Kr.fullPivLu().solve(vq).reshaped(n, n);
        const double fwd = static_cast<double>((s.P.cast<LD>() - Pex).norm() / Pex.norm());
        const double res = (A.transpose() * s.P + s.P * A + Q).norm() / (2 * A.norm() * s.P.norm() + Q.norm());
        EXPECT_LT(res, 1e-14) << n << " " << gap;
        // FERR is an estimate (LAPACK's norm estimator on the error
        // equation), not a rigorous bound: a factor 2, plus the rounding of
        // the symmetrised solution
        EXPECT_LE(fwd, 2.0 * s.ferr + 16 * eps) << "forward error above SB03MD's bound: n=" << n << " gap=" << gap;
        auto& row = rows[gap];
        row.first.push_back(fwd);
        row.second.push_back(s.ferr);
        EXPECT_GT(s.sep, 0.0);
        ++checked;
      }
  EXPECT_EQ(checked, 5 * 4 * 3);
  std::printf("%-10s %14s %14s %14s\n", "gap", "median fwd", "max fwd", "max FERR");
  for (auto& [gap, r] : rows) {
    std::sort(r.first.begin(), r.first.end());
    std::printf("%-10.0e %14.2e %14.2e %14.2e\n", gap, r.first[r.first.size() / 2], r.first.back(),
                *std::max_element(r.second.begin(), r.second.end()));
  }
}

TEST(SlicotBattery, CareResidualAndStableClosedLoop) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g;
  for (int n = 2; n <= 8; ++n)
    for (int m = 1; m <= 3; ++m)
      for (int t = 0; t < 3; ++t) {
        MatrixXd A(n, n), B(n, m), Cq(n, n), Rr(m, m);
        for (double& x : A.reshaped()) x = g(rng);
        for (double& x : B.reshaped()) x = g(rng);
        for (double& x : Cq.reshaped()) x = g(rng);
        for (double& x : Rr.reshaped()) x = g(rng);
        const MatrixXd Q = Cq.transpose() * Cq, R = Rr * Rr.transpose() + 0.1 * MatrixXd::Identity(m, m);
        const LqrSolution s = lqr(A, B, Q, R);
        const MatrixXd res = A.transpose() * s.S + s.S * A - s.S * B * R.inverse() * B.transpose() * s.S + Q;
        EXPECT_LT(res.norm() / (Q.norm() + 2 * A.norm() * s.S.norm() + s.S.norm() * s.S.norm() * B.squaredNorm() / R.norm()), 1e-12)
            << n << " " << m;
        for (const C& e : eig(A - B * s.K)) EXPECT_LT(e.real(), 0.0);
        EXPECT_LT(pole_error(eig(A - B * s.K), s.E), 1e-8);
        EXPECT_GT(Eigen::SelfAdjointEigenSolver<MatrixXd>(s.S).eigenvalues().minCoeff(), -1e-10 * s.S.norm());
      }
}
