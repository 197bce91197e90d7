// Linear design tools: residuals and eigenvalues on random matrices, and the
// thesis's platoon surface.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "smc/design/decentralised_checks.hpp"
#include "smc/design/linear.hpp"
#include "smc/design/search_box.hpp"
#include "smc/model/cstr.hpp"
#include "smc/model/vehicle.hpp"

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

TEST(SearchBox, ImageOfTheDomainUnderTAndUnboundedCoordinates) {
  smc::BoxDomain<2, 2> D;
  D.bounds = {smc::Bound{0, 0.0, 4.0, false, "C", ""}, smc::Bound{1, -100.0, 100.0, false, "T", ""}};
  const smc::Matd<2, 2> T = (smc::Matd<2, 2>() << 1.0, 0.0, -0.1, 1.0).finished();
  const Box<2> z = image(T, box_of(D));
  EXPECT_DOUBLE_EQ(z.lo(0), 0.0);
  EXPECT_DOUBLE_EQ(z.hi(0), 4.0);
  EXPECT_DOUBLE_EQ(z.lo(1), -100.4);  // -0.1 * 4 - 100
  EXPECT_DOUBLE_EQ(z.hi(1), 100.0);
  // x1 unbounded: z1 = x1 and z3 = 13 x1 + x2 unbounded, z2 = x2 bounded (a zero T_21 does not spread it)
  smc::BoxDomain<2, 1> D2;
  D2.bounds = {smc::Bound{1, -20.0, 20.0, true, "(6.72)", ""}};
  const smc::Matd<3, 2> T3 = (smc::Matd<3, 2>() << 1.0, 0.0, 0.0, 1.0, 13.0, 1.0).finished();
  const Box<3> z3 = image(T3, box_of(D2));
  EXPECT_TRUE(std::isinf(z3.lo(0)) && std::isinf(z3.hi(2)));
  EXPECT_DOUBLE_EQ(z3.lo(1), -20.0);
  EXPECT_THROW(require_bounded(z3, "test"), DesignError);
  const Box<3> f = fill_unbounded(z3, smc::Vecd<3>::Constant(-1.0), smc::Vecd<3>::Constant(1.0));
  EXPECT_DOUBLE_EQ(f.lo(0), -1.0);
  EXPECT_DOUBLE_EQ(f.hi(2), 1.0);
  EXPECT_DOUBLE_EQ(f.hi(1), 20.0);  // bounded coordinates are kept
  EXPECT_NO_THROW(require_bounded(f, "test"));
  const Box<6> s = stacked<2, 3>([&](int i) { return Box<2>{smc::Vecd<2>::Constant(i), smc::Vecd<2>::Constant(i + 1.0)}; });
  EXPECT_DOUBLE_EQ(s.lo(4), 2.0);
  EXPECT_DOUBLE_EQ(s.hi(1), 1.0);
}

TEST(DecentralisedChecks, Assumption61AndTheLyapunovEquation615) {
  const MatrixXd A = (MatrixXd(2, 2) << 0, 1, -2, -3).finished(), B = (MatrixXd(2, 1) << 0, 1).finished();
  const Condition ok = controllability_condition("A", "(t)", A, B);
  EXPECT_EQ(ok.verdict, Verdict::Holds);
  EXPECT_GT(ok.margin, 0.0);
  const Condition bad = controllability_condition("A", "(t)", -2.0 * MatrixXd::Identity(2, 2), B);  // A = a I, one input
  EXPECT_EQ(bad.verdict, Verdict::Fails);
  EXPECT_LT(bad.margin, 1e-12);
  const SlidingLyapunov l = sliding_lyapunov(A, 3.0 * MatrixXd::Identity(2, 2));
  EXPECT_TRUE(l.holds());
  EXPECT_LT((A.transpose() * l.P + l.P * A + 3.0 * MatrixXd::Identity(2, 2)).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(l.lambda_min_Q, 3.0);
  EXPECT_NEAR(l.norm_P, Eigen::SelfAdjointEigenSolver<MatrixXd>(l.P).eigenvalues().maxCoeff(), 1e-12);
  EXPECT_EQ(sliding_lyapunov_condition("L", l).verdict, Verdict::Holds);
  // an unstable A_i1: the solution of (6.15) is not positive definite
  EXPECT_FALSE(sliding_lyapunov(-A, MatrixXd::Identity(2, 2)).holds());
}

TEST(DecentralisedChecks, Theorem61MatrixIsThePrintedM) {
  // two scalar subsystems: P_i = 1/(2 a_i) for A_i1 = -a_i, Q_i = 1
  std::vector<SlidingLyapunov> ls = {sliding_lyapunov(MatrixXd::Constant(1, 1, -1.0), MatrixXd::Identity(1, 1)),
                                 sliding_lyapunov(MatrixXd::Constant(1, 1, -2.0), MatrixXd::Identity(1, 1))};
  const double p1 = 0.5, p2 = 0.25, g = 0.8, c = 0.3;
  EXPECT_NEAR(ls[0].P(0, 0), p1, 1e-14);
  const auto gt = [&](int i, int j, const auto&) {  // Gamma~_12 = g, Gamma~_22 = -c
    return smc::Matd<1, 1>::Constant(i == 0 && j == 1 ? g : (i == 1 && j == 1 ? -c : 0.0));
  };
  const auto gam = [](const auto& za) {  // gamma_21 = |z_1| (a bound growing with the state)
    Eigen::MatrixXd G = Eigen::MatrixXd::Zero(2, 2);
    G(1, 0) = std::abs(za(0));
    return G;
  };
  const smc::Vecd<2> za(0.5, 0.0);
  const Eigen::MatrixXd M = interconnection_matrix<1, 2>(ls, za, gt, gam);
  EXPECT_NEAR(M(0, 0), 1.0, 1e-14);                       // lambda_min(Q_1)
  EXPECT_NEAR(M(0, 1), -2.0 * p1 * g, 1e-14);             // -varsigma_12
  EXPECT_NEAR(M(1, 0), -2.0 * p2 * 0.5, 1e-14);           // -2 ||P_2|| gamma_21
  EXPECT_NEAR(M(1, 1), 1.0 - 2.0 * p2 * c, 1e-14);        // lambda_min(Q_2) - varsigma_22
  // over a box the margin shrinks where gamma_21 grows: |z_1| = 3 gives M^T + M indefinite
  const Box<2> small{smc::Vecd<2>(-0.5, -1.0), smc::Vecd<2>(0.5, 1.0)}, big{smc::Vecd<2>(-3.0, -1.0), smc::Vecd<2>(3.0, 1.0)};
  EXPECT_EQ((interconnection_check<1, 2>(ls, small, gt, gam, SamplingOptions{}).verdict), Verdict::Holds);
  const auto r = interconnection_check<1, 2>(ls, big, gt, gam, SamplingOptions{});
  EXPECT_EQ(r.verdict, Verdict::Fails);
  EXPECT_NEAR(std::abs(r.worst_point(0)), 3.0, 1e-9);  // the witness is where the bound is largest
  const Box<3> b3{smc::Vecd<3>::Zero(), smc::Vecd<3>::Ones()};
  EXPECT_THROW((interconnection_check<1, 3>(ls, b3, gt, gam, SamplingOptions{})), DesignError);  // 2 subsystems, 3 coordinates
}

TEST(DecentralisedChecks, Theorem62ComparesTheReachabilityFunctionsWithTheCoupling) {
  struct Law {
    double base;
    double zeta(double, const smc::Vecd<1>& z) const { return base + std::abs(z(0)); }
  };
  const std::vector<Law> laws = {{1.0}, {1.0}};
  const auto nu = [](const smc::Vecd<2>& z) { return 1.5 * (std::abs(z(0)) + std::abs(z(1))); };  // outgrows zeta
  const Box<2> near{smc::Vecd<2>::Constant(-1.0), smc::Vecd<2>::Constant(1.0)};
  const Box<2> far{smc::Vecd<2>::Constant(-10.0), smc::Vecd<2>::Constant(10.0)};
  EXPECT_EQ((reaching_dominance_check<1, 2>(laws, nu, near, SamplingOptions{}).verdict), Verdict::Holds);  // 2 + |z| - 1.5 |z| >= 1
  const auto r = reaching_dominance_check<1, 2>(laws, nu, far, SamplingOptions{});
  EXPECT_EQ(r.verdict, Verdict::Fails);
  EXPECT_NEAR(r.worst_margin, 2.0 - 0.5 * 20.0, 1e-9);  // at a corner
}

namespace {
/// Two scalar-input subsystems x_i in R^2 (6.1): A_i = [[-1, 0], [0, 0]], B_i = (0, 1),
/// Xi_00(x) = (x_1^2, 0), Xi_01(x_1) = (c x_11, 0): Gamma~_00(z) = z_01, Gamma~_01 = c.
struct ToyInterconnected {
  static constexpr int nx = 2, nu = 1;
  double c = 0.3;
  int subsystems() const { return 2; }
  smc::Matd<2, 2> A(int) const { return (smc::Matd<2, 2>() << -1, 0, 0, 0).finished(); }
  smc::Matd<2, 1> B(int) const { return smc::Matd<2, 1>(0, 1); }
  bool coupled(int i, int) const { return i == 0; }
  template <class S>
  smc::Vec<S, 2> Xi(int, int j, const smc::Vec<S, 2>& x) const {
    return j == 0 ? smc::Vec<S, 2>(x(0) * x(0), S(0.0)) : smc::Vec<S, 2>(c * x(0), S(0.0));
  }
  smc::BoxDomain<2, 1> domain(int) const { return {}; }
};
static_assert(smc::InterconnectedSystem<ToyInterconnected>);
}  // namespace

TEST(DecentralisedChecks, Theorem61OfAnInterconnectedSystemDecomposesItsKnownTerms) {
  static_assert(smc::InterconnectedSystem<smc::CstrCascade>);
  static_assert(smc::InterconnectedSystem<smc::Platoon>);
  const ToyInterconnected sys{};
  const std::vector<SlidingLyapunov> ls(2, sliding_lyapunov(MatrixXd::Constant(1, 1, -1.0), MatrixXd::Identity(1, 1)));  // P = 1/2
  const auto no_bound = [](const smc::Vecd<2>&) { return Eigen::MatrixXd::Zero(2, 2).eval(); };
  const std::vector<smc::Matd<2, 2>> T(2, smc::Matd<2, 2>::Identity());
  for (double z0 : {0.2, 0.7, -0.4}) {
    const Box<2> point{smc::Vecd<2>(z0, 0.1), smc::Vecd<2>(z0, 0.1)};
    const auto r = interconnection_check(sys, T, ls, point, no_bound, SamplingOptions{});
    // M = [[1 - |2 P z0|, -|2 P c|], [0, 1]]: Gamma~_00 = z0 by (6.19), Gamma~_01 = c
    Eigen::MatrixXd M(2, 2);
    M << 1.0 - std::abs(z0), -sys.c, 0.0, 1.0;
    EXPECT_NEAR(r.worst_margin, symmetric_margin(M), 1e-12) << z0;
  }
  // a sliding transform mixes the coordinates: with T = [[1, 0], [k, 1]], x = T^{-1}(z^a, 0) = (z, -k z)
  // and [T Xi]^a = Xi^(1): the a-parts are unchanged for this Xi, so the margin is too
  const std::vector<smc::Matd<2, 2>> Tk(2, (smc::Matd<2, 2>() << 1, 0, 0.5, 1).finished());
  const Box<2> point{smc::Vecd<2>(0.7, 0.1), smc::Vecd<2>(0.7, 0.1)};
  Eigen::MatrixXd M(2, 2);
  M << 1.0 - 0.7, -sys.c, 0.0, 1.0;
  EXPECT_NEAR(interconnection_check(sys, Tk, ls, point, no_bound, SamplingOptions{}).worst_margin, symmetric_margin(M), 1e-12);
  EXPECT_THROW(interconnection_check(sys, std::vector<smc::Matd<2, 2>>(3, smc::Matd<2, 2>::Identity()), ls, point, no_bound,
                               SamplingOptions{}),
               DesignError);
}
