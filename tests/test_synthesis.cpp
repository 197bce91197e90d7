// The solvers of smc tune (design/synthesis.hpp) on problems with known optima.
#include <gtest/gtest.h>

#include <cmath>

#include "smc/design/synthesis.hpp"

using namespace smc::design;

namespace {

const TuneMethod kAll[] = {TuneMethod::Cobyla, TuneMethod::Bobyqa, TuneMethod::Mma, TuneMethod::Slsqp};

TuneProblem box1(double lo, double hi) {
  TuneProblem p;
  p.lo = Eigen::VectorXd::Constant(1, lo);
  p.hi = Eigen::VectorXd::Constant(1, hi);
  return p;
}

}  // namespace

// The margin of a scalar condition over a domain: min over z in [0, 1] of
// (k - 1 - z) and (4 - k - z), i.e. min(k - 2, 3 - k): the best gain is
// k = 2.5 with margin 0.5, at a kink (the minimum of two smooth margins).
TEST(Tune, EveryMethodFindsTheBestGainOfAMaxMinMargin) {
  for (TuneMethod m : kAll) {
    TuneProblem p = box1(0.0, 10.0);
    p.evaluate = [](const Eigen::VectorXd& k) {
      TunePoint r;
      r.objective = std::min(k(0) - 1.0 - 1.0, 4.0 - k(0) - 1.0);
      return r;
    };
    TuneOptions o;
    o.method = m;
    o.max_evaluations = 300;
    const TuneResult r = maximise(p, o);
    EXPECT_TRUE(r.feasible) << to_string(m);
    EXPECT_NEAR(r.x(0), 2.5, 2e-3) << to_string(m);
    EXPECT_NEAR(r.value.objective, 0.5, 2e-3) << to_string(m);
    EXPECT_EQ(static_cast<long>(r.history.size()), r.evaluations);
    EXPECT_LE(r.evaluations, 300);
  }
}

// The smallest gain with k^2 >= 2 (a condition that holds from sqrt(2) on).
TEST(Tune, TheSmallestGainForWhichAConstraintHolds) {
  for (TuneMethod m : kAll) {
    TuneProblem p = box1(0.0, 3.0);
    p.constraints = 1;
    p.evaluate = [](const Eigen::VectorXd& k) { return TunePoint{-k(0), {k(0) * k(0) - 2.0}}; };
    TuneOptions o;
    o.method = m;
    o.max_evaluations = 400;
    const TuneResult r = maximise(p, o);
    ASSERT_TRUE(r.feasible) << to_string(m);
    EXPECT_NEAR(r.x(0), std::sqrt(2.0), 1e-3) << to_string(m);
    EXPECT_GE(r.x(0) * r.x(0) - 2.0, 0.0) << to_string(m);  // the result itself is feasible
  }
}

TEST(Tune, NoFeasiblePointIsReportedAsSuch) {
  TuneProblem p = box1(0.0, 1.0);
  p.constraints = 1;
  p.evaluate = [](const Eigen::VectorXd& k) { return TunePoint{k(0), {k(0) - 2.0}}; };  // needs k >= 2
  const TuneResult r = maximise(p, {});
  EXPECT_FALSE(r.feasible);
  EXPECT_NEAR(r.x(0), 1.0, 1e-3);  // the least violation
}

TEST(Tune, APointThatCannotBeEvaluatedIsInfeasible) {
  TuneProblem p = box1(-1.0, 1.0);
  p.evaluate = [](const Eigen::VectorXd& k) { return TunePoint{k(0) > 0.5 ? NAN : k(0), {}}; };
  const TuneResult r = maximise(p, {});
  EXPECT_TRUE(r.feasible);
  EXPECT_LE(r.x(0), 0.5);
  EXPECT_NEAR(r.x(0), 0.5, 1e-2);
}

TEST(Tune, TheBudgetIsKept) {
  TuneProblem p;
  p.lo = Eigen::VectorXd::Zero(3);
  p.hi = Eigen::VectorXd::Ones(3);
  long calls = 0;
  p.evaluate = [&](const Eigen::VectorXd& x) {
    ++calls;
    return TunePoint{-std::sin(20 * x.sum()) - x.squaredNorm(), {}};
  };
  TuneOptions o;
  o.max_evaluations = 25;
  const TuneResult r = maximise(p, o);
  EXPECT_EQ(calls, 25);
  EXPECT_EQ(r.evaluations, 25);
  EXPECT_NE(r.stop.find("budget"), std::string::npos) << r.stop;
}

TEST(Tune, BadBoxesAreRefused) {
  TuneProblem p = box1(1.0, 1.0);
  p.evaluate = [](const Eigen::VectorXd&) { return TunePoint{0.0, {}}; };
  EXPECT_THROW(maximise(p, {}), std::invalid_argument);
  p = box1(0.0, INFINITY);
  p.evaluate = [](const Eigen::VectorXd&) { return TunePoint{0.0, {}}; };
  EXPECT_THROW(maximise(p, {}), std::invalid_argument);
}

// F(x) = [[x1, 1], [1, x2]]: F >= 0 exactly where x1, x2 >= 0 and x1 x2 >= 1;
// lambda_min = (x1 + x2)/2 - sqrt(((x1 - x2)/2)^2 + 1) increases in both.
namespace {
LmiBlock hyperbola() {
  LmiBlock b;
  b.F.push_back((Eigen::Matrix2d() << 0, 1, 1, 0).finished());
  b.F.push_back((Eigen::Matrix2d() << 1, 0, 0, 0).finished());
  b.F.push_back((Eigen::Matrix2d() << 0, 0, 0, 1).finished());
  return b;
}
double lambda_min(double a, double b) { return 0.5 * (a + b) - std::sqrt(0.25 * (a - b) * (a - b) + 1.0); }
}  // namespace

TEST(Lmi, TheLargestSmallestEigenvalueOfATwoByTwoLmi) {
  struct Box {
    double x1hi, x2hi;
  } boxes[] = {{2.0, 2.0}, {2.0, 0.5}, {0.5, 0.5}, {4.0, 1.0}};
  for (const auto& bx : boxes) {
    const LmiResult r = lmi_max_min_eigenvalue({hyperbola()}, Eigen::Vector2d(0, 0), Eigen::Vector2d(bx.x1hi, bx.x2hi));
    ASSERT_TRUE(r.solved) << r.phase;
    // the optimum is the box's upper corner: 1 at (2, 2), 0 at (2, 0.5) (the
    // boundary x1 x2 = 1 of the feasible set), -0.5 at (0.5, 0.5): infeasible
    EXPECT_NEAR(r.t, lambda_min(bx.x1hi, bx.x2hi), 1e-6) << bx.x1hi << " " << bx.x2hi;
    EXPECT_NEAR(r.x(0), bx.x1hi, 1e-4);
    EXPECT_NEAR(r.x(1), bx.x2hi, 1e-4);
  }
}

// Two points' LMIs: the SDP maximises the smaller of the two smallest eigenvalues.
TEST(Lmi, SeveralBlocksAreAllKept) {
  LmiBlock a = hyperbola(), b;
  // diag(3 - x1, x2): pulls x1 down
  b.F.push_back((Eigen::Matrix2d() << 3, 0, 0, 0).finished());
  b.F.push_back((Eigen::Matrix2d() << -1, 0, 0, 0).finished());
  b.F.push_back((Eigen::Matrix2d() << 0, 0, 0, 1).finished());
  const LmiResult r = lmi_max_min_eigenvalue({a, b}, Eigen::Vector2d(0, 0), Eigen::Vector2d(4, 2));
  ASSERT_TRUE(r.solved) << r.phase;
  // x2 = 2; max over x1 of min(lambda_min(x1, 2), 3 - x1, 2): lambda_min(x1, 2) = 3 - x1
  // at x1 + 2 - 2 sqrt(((x1 - 2)/2)^2 + 1) = 6 - 2 x1 (solved below by bisection)
  double lo = 0, hi = 3;
  for (int k = 0; k < 100; ++k) {
    const double m = 0.5 * (lo + hi);
    (lambda_min(m, 2.0) < 3.0 - m ? lo : hi) = m;
  }
  EXPECT_NEAR(r.t, 3.0 - lo, 1e-5);
  EXPECT_NEAR(r.x(0), lo, 1e-4);
  const double t_check = std::min(lambda_min(r.x(0), r.x(1)), std::min(3.0 - r.x(0), r.x(1)));
  EXPECT_NEAR(t_check, r.t, 1e-5);
}

TEST(Lmi, MalformedInputIsRefused) {
  LmiBlock b = hyperbola();
  b.F.pop_back();
  EXPECT_THROW(lmi_max_min_eigenvalue({b}, Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 1)), std::invalid_argument);
  EXPECT_THROW(lmi_max_min_eigenvalue({}, Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 1)), std::invalid_argument);
}
