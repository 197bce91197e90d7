// Linear design tools: residuals and eigenvalues on random matrices, and the
// thesis's platoon surface.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "smc/design/linear.hpp"

using namespace smc::design;

namespace {
std::mt19937 rng(31);
MatrixXd randn(Eigen::Index r, Eigen::Index c) {
  std::normal_distribution<double> g;
  MatrixXd M(r, c);
  for (Eigen::Index i = 0; i < r; ++i)
    for (Eigen::Index j = 0; j < c; ++j) M(i, j) = g(rng);
  return M;
}
std::vector<double> sorted_real(const Eigen::VectorXcd& e) {
  std::vector<double> v;
  for (Eigen::Index i = 0; i < e.size(); ++i) v.push_back(e(i).real());
  std::sort(v.begin(), v.end());
  return v;
}
}  // namespace

TEST(Lyap, ResidualVanishesOnRandomStableMatrices) {
  for (int n : {1, 2, 3, 5, 8, 12}) {
    for (int k = 0; k < 10; ++k) {
      MatrixXd A = randn(n, n);
      const double shift = A.eigenvalues().real().maxCoeff() + 0.5;
      A -= shift * MatrixXd::Identity(n, n);  // Hurwitz
      const MatrixXd R = randn(n, n);
      const MatrixXd Q = R * R.transpose() + MatrixXd::Identity(n, n);
      const MatrixXd P = lyap(A, Q);
      EXPECT_LT((A.transpose() * P + P * A + Q).norm(), 1e-10 * Q.norm()) << "n = " << n;
      EXPECT_GT(Eigen::SelfAdjointEigenSolver<MatrixXd>(P).eigenvalues().minCoeff(), 0.0);  // P > 0
    }
  }
}

TEST(Place, PutsTheEigenvaluesWhereAsked) {
  for (int n : {2, 3, 4, 6}) {
    for (int m : {1, 2}) {
      if (m > n) continue;
      const MatrixXd A = randn(n, n), B = randn(n, m);
      std::vector<std::complex<double>> p;
      for (int i = 0; i < n; ++i) p.emplace_back(-1.0 - i, 0.0);
      const MatrixXd K = place(A, B, p);
      const auto got = sorted_real((A - B * K).eigenvalues());
      for (int i = 0; i < n; ++i) EXPECT_NEAR(got[i], -static_cast<double>(n) + i, 1e-6) << n << "x" << m;
    }
  }
  // a complex pair
  const MatrixXd A = randn(2, 2), B = randn(2, 1);
  const MatrixXd K = place(A, B, {{-1, 2}, {-1, -2}});
  const Eigen::VectorXcd e = (A - B * K).eigenvalues();
  EXPECT_NEAR(std::abs(e(0).imag()), 2.0, 1e-8);
  EXPECT_NEAR(e(0).real(), -1.0, 1e-8);
  // uncontrollable pairs are refused
  EXPECT_THROW(place(MatrixXd::Identity(2, 2), (MatrixXd(2, 1) << 1, 0).finished(), {{-1, 0}, {-2, 0}}),
               std::invalid_argument);
}

TEST(RegularForm, ZeroesTheTopOfBAndKeepsControllability) {
  for (int k = 0; k < 20; ++k) {
    const MatrixXd A = randn(4, 4), B = randn(4, 2);
    const MatrixXd T = regular_form(B);
    const MatrixXd TB = T * B;
    EXPECT_LT(TB.topRows(2).norm(), 1e-12);
    EXPECT_EQ(rank(TB.bottomRows(2)), 2);
    EXPECT_LT((T * T.transpose() - MatrixXd::Identity(4, 4)).norm(), 1e-12);
    // Lemma 3.2: (A~11, A~12) controllable iff (A, B) is
    const MatrixXd At = T * A * T.transpose();
    EXPECT_EQ(is_controllable(At.topLeftCorner(2, 2), At.topRightCorner(2, 2)), is_controllable(A, B));
  }
  EXPECT_EQ(ctrb(MatrixXd::Identity(2, 2), (MatrixXd(2, 1) << 1, 0).finished()).cols(), 2);
  EXPECT_FALSE(is_controllable(MatrixXd::Identity(2, 2), (MatrixXd(2, 1) << 1, 0).finished()));
}

TEST(SlidingSurface, PlatoonDesignReproducesThePrintedKi) {
  // (6.65): A_i and B; poles {-1, -10} for A~11 - A~12 K
  MatrixXd A(3, 3);
  A << 0, 1 + 0.5 * 2 * 0.3 * 20 / 1300.0, -0.5 * 1000 / 1300.0, 0, -2 * 0.3 * 20 / 1300.0, 1000 / 1300.0, 0, 0, -5;
  const MatrixXd B = (MatrixXd(3, 1) << 0, 0, 0.005).finished();
  const MatrixXd Tt = regular_form(B);
  EXPECT_LT((Tt - MatrixXd::Identity(3, 3)).norm(), 1e-15);
  const MatrixXd At = Tt * A * Tt.inverse();
  const MatrixXd K = place(At.topLeftCorner(2, 2), At.topRightCorner(2, 1), {{-1, 0}, {-10, 0}});
  EXPECT_NEAR(K(0, 0), 13.0, 0.01);
  EXPECT_NEAR(K(0, 1), 20.79, 0.01);
  const MatrixXd T = sliding_transform(Tt, K);
  const MatrixXd Az = T * A * T.inverse();
  // printed [[5, 9], [-10, -16]] for A_i1
  EXPECT_NEAR(Az(0, 0), 5.0, 0.01);
  EXPECT_NEAR(Az(0, 1), 9.0, 0.01);
  EXPECT_NEAR(Az(1, 0), -10.0, 0.01);
  EXPECT_NEAR(Az(1, 1), -16.0, 0.02);
  const auto ev = sorted_real(Az.topLeftCorner(2, 2).eigenvalues());
  EXPECT_NEAR(ev[0], -10.0, 1e-9);
  EXPECT_NEAR(ev[1], -1.0, 1e-9);
}

// ---- input checks (issue: every input gets a clear answer) ----

namespace {
std::vector<std::complex<double>> reals(std::initializer_list<double> v) {
  std::vector<std::complex<double>> p;
  for (double x : v) p.emplace_back(x, 0.0);
  return p;
}
/// Largest distance between sorted closed-loop eigenvalues and the requested real poles, relative.
double pole_error(const MatrixXd& A, const MatrixXd& B, const MatrixXd& K, std::vector<double> p) {
  auto e = sorted_real(Eigen::EigenSolver<MatrixXd>(A - B * K).eigenvalues());
  std::sort(p.begin(), p.end());
  double err = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) err = std::max(err, std::abs(e[i] - p[i]) / std::abs(p[i]));
  return err;
}
template <class F>
std::string design_error_of(F&& f) {
  try {
    f();
  } catch (const DesignError& e) {
    return e.what();
  }
  return "(no DesignError)";
}
}  // namespace

TEST(DesignInput, WrongDimensionsAreErrorsNotGains) {
  const MatrixXd A = randn(4, 4);
  EXPECT_NE(design_error_of([&] { place(A, randn(3, 2), reals({-1, -2, -3, -4})); }).find("B must have n = 4 rows"),
            std::string::npos);
  EXPECT_NE(design_error_of([&] { lyap(-MatrixXd::Identity(2, 2), MatrixXd::Identity(3, 3)); }).find("Q must be 2x2"),
            std::string::npos);
  EXPECT_NE(design_error_of([&] { regular_form(randn(2, 3)); }).find("1 <= m <= n"), std::string::npos);
  EXPECT_NE(design_error_of([&] { regular_form(MatrixXd::Zero(3, 1)); }).find("full column rank"), std::string::npos);
  EXPECT_NE(design_error_of([&] { place(A, randn(4, 1), reals({-1, -2})); }).find("need n = 4 poles"), std::string::npos);
  EXPECT_NE(design_error_of([&] { sliding_transform(MatrixXd::Identity(2, 2), randn(1, 2)); }).find("n x n"),
            std::string::npos);
  EXPECT_NE(design_error_of([&] { ctrb(randn(2, 3), randn(2, 1)); }).find("square"), std::string::npos);
}

TEST(DesignInput, NonFiniteEntriesAreNamed) {
  MatrixXd A = randn(3, 3);
  A(1, 1) = NAN;
  EXPECT_NE(design_error_of([&] { place(A, randn(3, 1), reals({-1, -2, -3})); }).find("A has a NaN"), std::string::npos);
  MatrixXd Q = MatrixXd::Identity(2, 2);
  Q(0, 0) = INFINITY;
  EXPECT_NE(design_error_of([&] { lyap(-MatrixXd::Identity(2, 2), Q); }).find("Q has a NaN or infinite"), std::string::npos);
  EXPECT_NE(design_error_of([&] { place(-MatrixXd::Identity(1, 1), MatrixXd::Ones(1, 1), {{NAN, 0}}); }).find("pole"),
            std::string::npos);
}

TEST(DesignInput, ANonSymmetricQIsAnErrorNotSilentlySymmetrised) {
  const MatrixXd A = -MatrixXd::Identity(2, 2) + 0.1 * randn(2, 2);
  MatrixXd Q = MatrixXd::Identity(2, 2);
  Q(0, 1) = 0.5;
  EXPECT_NE(design_error_of([&] { lyap(A, Q); }).find("symmetric"), std::string::npos);
}

TEST(DesignInput, TestsAreRelativeToTheScaleOfTheData) {
  // a stable A scaled by 1e-15 is still a well-posed Lyapunov equation
  MatrixXd A = -MatrixXd::Identity(3, 3) + 0.2 * randn(3, 3);
  for (double s : {1e-15, 1.0, 1e12}) {
    const MatrixXd As = s * A, Q = MatrixXd::Identity(3, 3);
    const MatrixXd P = lyap(As, Q);
    EXPECT_LT((As.transpose() * P + P * As + Q).norm() / (P.norm() * As.norm() + 1.0), 1e-12) << s;
  }
  // place on time-scaled copies: the same relative pole error, the gain scales
  const MatrixXd Ap = randn(4, 4), Bp = randn(4, 1), B2 = randn(4, 2);
  const std::vector<double> p = {-1, -2, -3, -4};
  for (double s : {1e-3, 1.0, 1e2}) {
    std::vector<std::complex<double>> ps;
    std::vector<double> pr;
    for (double x : p) {
      ps.emplace_back(s * x, 0.0);
      pr.push_back(s * x);
    }
    const MatrixXd K1 = place(s * Ap, Bp, ps);
    EXPECT_LT(pole_error(s * Ap, Bp, K1, pr), 1e-8) << s;
    const MatrixXd K2 = place(s * Ap, B2, ps);
    EXPECT_LT(pole_error(s * Ap, B2, K2, pr), 1e-6) << s;
    EXPECT_TRUE(is_controllable(s * Ap, 1e-6 * Bp)) << s;
  }
}

TEST(DesignInput, RepeatedPolesBeyondRankBAreAnError) {
  const MatrixXd A = randn(3, 3), b = randn(3, 1), B2 = randn(3, 2);
  // python-control's place: multiplicity <= rank B
  EXPECT_NE(design_error_of([&] { place(A, b, reals({-1, -1, -2})); }).find("more than rank B = 1"), std::string::npos);
  EXPECT_NE(design_error_of([&] { place(A, B2, reals({-1, -1, -1})); }).find("more than rank B = 2"), std::string::npos);
  EXPECT_LT(pole_error(A, B2, place(A, B2, reals({-1, -1, -2})), {-1, -1, -2}), 1e-5);
  // acker places repeated single-input poles (a Jordan block)
  const MatrixXd K = acker(A, b, reals({-1, -1, -2}));
  const Eigen::VectorXd c = poly_from_roots(reals({-1, -1, -2}));
  const MatrixXd Acl = A - b * K;
  const MatrixXd pA = Acl * Acl * Acl + c(1) * Acl * Acl + c(2) * Acl + c(3) * MatrixXd::Identity(3, 3);
  EXPECT_LT(pA.norm(), 1e-8 * (1 + K.norm()));  // Cayley-Hamilton with the requested polynomial
}

TEST(DesignInput, UncontrollablePairsAreNamed) {
  EXPECT_NE(design_error_of([&] { place(MatrixXd::Identity(2, 2), (MatrixXd(2, 1) << 1, 0).finished(), reals({-1, -2})); })
                .find("not controllable"),
            std::string::npos);
}
