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
