// sim: convergence order, tolerance-proportional accuracy, the output grid,
// exact zero-order hold, domain-exit location, failure diagnostics; the
// generic FeedbackLoop (hold, recording, autodiff Jacobian, domain).
#include <gtest/gtest.h>

#include <cmath>

#include <random>

#include "smc/model/domain.hpp"
#include "smc/sim/decentralised_control.hpp"
#include "smc/sim/domain_exit.hpp"
#include "smc/sim/sample.hpp"
#include "smc/sim/feedback_loop.hpp"
#include "smc/sim/simulate.hpp"
#include "smc/sim/output.hpp"

using namespace smc;
using sim::LoopStatus;

namespace {

/// x1' = x2, x2' = -x1 (exact solution cos, -sin).
struct Oscillator {
  using State = std::array<double, 2>;
  std::vector<std::string> columns() const { return {"t", "x1", "x2"}; }
  void derivative(double, const State& x, State& dx) const { dx = {x[1], -x[0]}; }
  LoopStatus sample(double, const State&) { return {}; }
  LoopStatus check(double, const State&) const { return {}; }
  bool reached(double, const State& x) const { return x[0] < 0.0; }
  void record(double t, const State& x, double* row) const {
    row[0] = t;
    row[1] = x[0];
    row[2] = x[1];
  }
};

double final_error(const sim::SimResult& r) {
  const std::size_t last = r.rows - 1;
  const double t = r.at(last, 0);
  return std::hypot(r.at(last, 1) - std::cos(t), r.at(last, 2) + std::sin(t));
}

double max_grid_error(const sim::SimResult& r) {
  double e = 0.0;
  for (std::size_t i = 0; i < r.rows; ++i) {
    const double t = r.at(i, 0);
    e = std::max(e, std::hypot(r.at(i, 1) - std::cos(t), r.at(i, 2) + std::sin(t)));
  }
  return e;
}

}  // namespace

TEST(Simulate, Rk4ConvergesWithOrderFour) {
  Oscillator osc;
  sim::SimConfig c;
  c.solver = sim::Solver::Rk4Fixed;
  c.T = 5.0;
  c.output_dt = 0.1;
  std::vector<double> err;
  for (double h : {0.1, 0.05, 0.025}) {
    c.h = h;
    err.push_back(final_error(sim::simulate(osc, {1.0, 0.0}, c)));
  }
  for (int i = 0; i + 1 < 3; ++i) {
    const double order = std::log2(err[i] / err[i + 1]);
    EXPECT_GT(order, 3.8);
    EXPECT_LT(order, 4.2);
  }
}

TEST(Simulate, Dopri5AccuracyFollowsTheTolerance) {
  Oscillator osc;
  sim::SimConfig c;
  c.T = 20.0;
  c.output_dt = 1e-3;
  double prev = 1.0;
  for (double tol : {1e-6, 1e-8, 1e-10}) {
    c.rtol = tol;
    c.atol = tol * 1e-3;
    const auto r = sim::simulate(osc, {1.0, 0.0}, c);
    const double e = max_grid_error(r);  // on every grid point: dense output included
    EXPECT_LT(e, 200 * tol) << "tol " << tol;
    EXPECT_LT(e, prev);
    prev = e;
  }
}

TEST(Simulate, UniformOutputGridAndReachingTime) {
  Oscillator osc;
  sim::SimConfig c;
  c.T = 2.0;
  c.output_dt = 0.001;
  const auto r = sim::simulate(osc, {1.0, 0.0}, c);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.rows, 2001u);
  for (std::size_t i = 0; i < r.rows; ++i) EXPECT_DOUBLE_EQ(r.at(i, 0), 0.001 * static_cast<double>(i));
  // reached = first grid time with cos t < 0: t = pi/2 rounded up to the grid
  ASSERT_TRUE(r.reaching_time.has_value());
  EXPECT_NEAR(*r.reaching_time, std::ceil(M_PI / 2 / 0.001) * 0.001, 1e-12);
  EXPECT_LT(r.steps, 2000);  // solver steps are not the grid
}

TEST(Simulate, SampledDataIsAnExactZeroOrderHold) {
  // Double integrator with sampled feedback u_k = -k1 x1(t_k) - k2 x2(t_k):
  // the exact discretisation is x_{k+1} = Ad x_k + Bd u_k.
  struct Loop {
    using State = std::array<double, 2>;
    double u = 0.0;
    std::vector<std::string> columns() const { return {"t", "x1", "x2", "u"}; }
    void derivative(double, const State& x, State& dx) const { dx = {x[1], u}; }
    LoopStatus sample(double, const State& x) {
      u = -2.0 * x[0] - 1.5 * x[1];
      return {};
    }
    LoopStatus check(double, const State&) const { return {}; }
    bool reached(double, const State&) const { return false; }
    void record(double t, const State& x, double* row) const {
      row[0] = t;
      row[1] = x[0];
      row[2] = x[1];
      row[3] = u;
    }
  } loop;
  sim::SimConfig c;
  c.mode = sim::Mode::Sampled;
  c.Ts = 0.1;
  c.T = 3.0;
  c.output_dt = 0.1;
  const auto r = sim::simulate(loop, {1.0, 0.0}, c);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.samples, 30);
  double x1 = 1.0, x2 = 0.0;
  const double Ts = 0.1;
  for (std::size_t k = 0; k < r.rows; ++k) {
    EXPECT_NEAR(r.at(k, 1), x1, 1e-10) << "k = " << k;
    EXPECT_NEAR(r.at(k, 2), x2, 1e-10);
    const double u = -2.0 * x1 - 1.5 * x2;
    if (k + 1 < r.rows) {
      EXPECT_NEAR(r.at(k, 3), u, 1e-10);  // the held value recorded at t_k
    }
    x1 += Ts * x2 + 0.5 * Ts * Ts * u;
    x2 += Ts * u;
  }
}

TEST(Simulate, LocatesTheDomainExitAndStops) {
  struct Loop {
    using State = std::array<double, 1>;
    std::vector<std::string> columns() const { return {"t", "x"}; }
    void derivative(double t, const State&, State& dx) const { dx = {1.0 + 0.5 * std::cos(t)}; }
    LoopStatus sample(double, const State&) { return {}; }
    LoopStatus check(double, const State& x) const {
      if (x[0] < 0.5) return {};
      return {sim::StopReason::LeftDomain, "(test) x < 0.5", 0.5 - x[0]};
    }
    bool reached(double, const State&) const { return false; }
    void record(double t, const State& x, double* row) const {
      row[0] = t;
      row[1] = x[0];
    }
  } loop;
  sim::SimConfig c;
  c.T = 10.0;
  c.output_dt = 0.01;
  const auto r = sim::simulate(loop, {0.0}, c);
  EXPECT_EQ(r.reason, sim::StopReason::LeftDomain);
  // x(t) = t + 0.5 sin t = 0.5  =>  t* from Newton
  double ts = 0.3;
  for (int i = 0; i < 50; ++i) ts -= (ts + 0.5 * std::sin(ts) - 0.5) / (1 + 0.5 * std::cos(ts));
  EXPECT_NEAR(r.stop_time, ts, 1e-8);
  EXPECT_NE(r.message.find("(test) x < 0.5"), std::string::npos);
  EXPECT_NE(r.message.find("left the domain"), std::string::npos);
  ASSERT_GT(r.rows, 0u);
  EXPECT_LT(r.at(r.rows - 1, 0), ts);  // no grid row after the exit
  EXPECT_GT(r.at(r.rows - 1, 0), ts - 0.01 - 1e-12);
}

TEST(Simulate, NonFiniteDerivativeStopsWithADiagnostic) {
  struct Loop {
    using State = std::array<double, 1>;
    std::vector<std::string> columns() const { return {"t", "x"}; }
    void derivative(double t, const State&, State& dx) const { dx = {t > 0.3 ? NAN : 1.0}; }
    LoopStatus sample(double, const State&) { return {}; }
    LoopStatus check(double, const State&) const { return {}; }
    bool reached(double, const State&) const { return false; }
    void record(double t, const State& x, double* row) const {
      row[0] = t;
      row[1] = x[0];
    }
  } loop;
  sim::SimConfig c;
  c.T = 1.0;
  const auto r = sim::simulate(loop, {0.0}, c);
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(r.reason == sim::StopReason::NonFinite || r.reason == sim::StopReason::SolverFailure);
  EXPECT_LT(r.stop_time, 0.31);  // the state was finite up to the last accepted step
  EXPECT_NE(r.message.find(r.reason == sim::StopReason::NonFinite ? "non-finite" : "step size"),
            std::string::npos);
  for (std::size_t i = 0; i < r.rows; ++i) EXPECT_TRUE(std::isfinite(r.at(i, 1)));
}

// ---- progress guards: a run ends with a named failure instead of hanging ----

namespace {
/// A one-state loop of the guards' tests: no checks, columns (t, x); the
/// derived loop gives derivative().
struct OneStateLoop {
  using State = std::array<double, 1>;
  std::vector<std::string> columns() const { return {"t", "x"}; }
  LoopStatus sample(double, const State&) { return {}; }
  LoopStatus check(double, const State&) const { return {}; }
  bool reached(double, const State&) const { return false; }
  void record(double t, const State& x, double* row) const {
    row[0] = t;
    row[1] = x[0];
  }
};
/// x' = -k x with a huge k: Dopri5's stable step is ~3/k.
struct VeryStiff : OneStateLoop {
  double k = 1e19;
  void derivative(double, const State& x, State& dx) const { dx = {-k * x[0] + 1.0}; }
};
}  // namespace

TEST(Guards, Rk4StepThatNoLongerAdvancesTimeFails) {
  Oscillator osc;
  sim::SimConfig c;
  c.solver = sim::Solver::Rk4Fixed;
  c.t0 = 1e10;  // ulp(1e10) = 1.9e-6 > h: t + h == t
  c.T = 1e10 + 1.0;
  c.h = 1e-7;
  c.output_dt = 0.5;
  const auto r = sim::simulate(osc, {1.0, 0.0}, c);
  EXPECT_EQ(r.reason, sim::StopReason::SolverFailure);
  EXPECT_NE(r.message.find("t + h == t"), std::string::npos) << r.message;
}

TEST(Guards, ACollapsedStepSizeFailsInsteadOfRunningForever) {
  VeryStiff s;
  sim::SimConfig c;
  c.T = 1.0;
  c.output_dt = 0.1;
  const auto r = sim::simulate(s, {1.0}, c);
  EXPECT_EQ(r.reason, sim::StopReason::SolverFailure);
  EXPECT_NE(r.message.find("step size collapsed"), std::string::npos) << r.message;
  EXPECT_LT(r.steps, 1000);
}

TEST(Guards, TheStepLimitEndsTheRun) {
  Oscillator osc;
  sim::SimConfig c;
  c.solver = sim::Solver::Rk4Fixed;
  c.T = 10.0;
  c.h = 1e-3;
  c.output_dt = 0.1;
  c.max_steps = 500;
  const auto r = sim::simulate(osc, {1.0, 0.0}, c);
  EXPECT_EQ(r.reason, sim::StopReason::SolverFailure);
  EXPECT_NE(r.message.find("step limit"), std::string::npos) << r.message;
  EXPECT_EQ(r.steps, 501);
}

namespace {
/// x' = cos(w t) with w = 1e8: Dopri5 needs steps of about 1e-9 s at rtol
/// 1e-9, some 1e9 steps for T = 1 s, on a case that asks for a 0.1 s grid.
struct FastForcing : OneStateLoop {
  double w = 1e8;
  void derivative(double t, const State&, State& dx) const { dx = {std::cos(w * t)}; }
};
}  // namespace

TEST(Guards, ARunThatCannotProgressEndsWithAVerdictAfterBoundedWork) {
  FastForcing f;
  sim::SimConfig c;
  c.T = 1.0;
  c.output_dt = 0.1;  // budget: 1000 per h = 1e-3 s (the finest scale): 1e6 steps
  const auto r = sim::simulate(f, {0.0}, c);
  EXPECT_EQ(r.reason, sim::StopReason::SolverFailure);
  EXPECT_NE(r.message.find("no progress"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("budget"), std::string::npos) << r.message;
  EXPECT_LE(r.steps, 20'000);  // stopped at the first projection, far below the budget
  EXPECT_GT(r.rows, 0u);       // what was computed is kept
}

TEST(Guards, TheStepBudgetFollowsTheCasesTimeScale) {
  // the same forcing on a run whose own time scale is as fine as its
  // dynamics: 2e-9 s output intervals, 1000 steps each allowed: it completes
  FastForcing f;
  sim::SimConfig c;
  c.T = 2e-5;
  c.output_dt = 2e-9;
  const auto r = sim::simulate(f, {0.0}, c);
  EXPECT_EQ(r.reason, sim::StopReason::Completed) << r.message;
  // the budget can be raised where a case needs it
  FastForcing g;
  sim::SimConfig d;
  d.T = 1e-4;
  d.output_dt = 1e-4;  // one interval (h = 1e-3 is coarser): the budget is min_step_budget
  d.min_step_budget = 1e7;
  const auto r2 = sim::simulate(g, {0.0}, d);
  EXPECT_EQ(r2.reason, sim::StopReason::Completed) << r2.message;
  EXPECT_NEAR(r2.at(r2.rows - 1, 1), std::sin(1e8 * 1e-4) / 1e8, 1e-10);  // x(T) = sin(w T)/w
}

TEST(Guards, AStopRequestEndsTheRunKeepingTheRowsSoFar) {
  Oscillator osc;
  sim::SimConfig c;
  c.T = 10.0;
  c.output_dt = 0.01;
  c.rtol = 1e-10;
  long polls = 0;
  c.stop_requested = [&] { return ++polls > 20; };
  const auto r = sim::simulate(osc, {1.0, 0.0}, c);
  EXPECT_EQ(r.reason, sim::StopReason::Interrupted);
  EXPECT_GT(r.rows, 1u);
  EXPECT_LT(r.rows, 1001u);
  EXPECT_NEAR(r.at(r.rows - 1, 0), r.stop_time, 0.01 + 1e-12);
  EXPECT_LT(max_grid_error(r), 1e-8);
}

TEST(Guards, AnOutputAboveTheLimitIsRefusedBeforeAnyWork) {
  Oscillator osc;
  sim::SimConfig c;
  c.T = 1e6;
  c.output_dt = 1e-3;
  c.max_output_bytes = 1e9;
  const auto r = sim::simulate(osc, {1.0, 0.0}, c);
  EXPECT_EQ(r.reason, sim::StopReason::TooLarge);
  EXPECT_EQ(r.steps, 0);
  EXPECT_EQ(r.rows, 0u);
  EXPECT_NE(r.message.find("rows"), std::string::npos) << r.message;
  c.T = 1e300;  // not representable as a count
  c.max_output_bytes = 0.0;
  EXPECT_EQ(sim::simulate(osc, {1.0, 0.0}, c).reason, sim::StopReason::TooLarge);
}

// ---- sim::FeedbackLoop: the generic loop from a plant, a controller and signals

namespace {

/// x1' = x2, x2' = u + d (d a constant input disturbance as the realisation).
struct DiPlant {
  static constexpr int nx = 2, nu = 1;
  double d = 0.0;
  double bound = 1e9;  // the domain |x1| < bound
  template <class S>
  void derivative(double, const S* x, const S* u, S* dx) const {
    dx[0] = x[1];
    dx[1] = u[0] + d;
  }
  LoopStatus check(double, const double* x) const {
    if (std::abs(x[0]) < bound) return {};
    return {sim::StopReason::LeftDomain, "|x1| < bound", bound - std::abs(x[0])};
  }
};
/// u = -k1 x1 - k2 x2 - c x2^2 (the square term makes the Jacobian state-dependent).
struct DiLaw {
  double k1 = 2.0, k2 = 1.5, c = 0.0;
  template <class S>
  LoopStatus control(double, const S* x, S* u) const {
    u[0] = -k1 * x[0] - k2 * x[1] - c * x[1] * x[1];
    return {};
  }
  bool reached(double, const double* x) const { return std::abs(x[0]) < 1e-3; }
};
/// A law written for double only: the loop must not offer autodiff.
struct DoubleOnlyLaw {
  LoopStatus control(double, const double* x, double* u) const {
    u[0] = -x[0];
    return {};
  }
  bool reached(double, const double*) const { return false; }
};
struct DiSignals {
  std::vector<std::string> columns() const { return {"t", "x1", "x2", "u"}; }
  template <class P, class C>
  void record(const P&, const C&, double t, const double* x, const double* u, double* row) const {
    row[0] = t;
    row[1] = x[0];
    row[2] = x[1];
    row[3] = u[0];
  }
};
using DiLoop = sim::FeedbackLoop<DiPlant, DiLaw, DiSignals>;

}  // namespace

static_assert(sim::ClosedLoop<DiLoop>);
static_assert(sim::ScalarGenericLoop<DiLoop>, "generic parts give the stiff solver its autodiff Jacobian");
static_assert(sim::StiffLoop<DiLoop>);
static_assert(!sim::ScalarGenericLoop<sim::FeedbackLoop<DiPlant, DoubleOnlyLaw, DiSignals>>,
              "a double-only law: no autodiff Jacobian, and no hard error either");

TEST(FeedbackLoop, SampledModeIsTheExactZeroOrderHoldAndRecordsTheHeldInput) {
  DiLoop loop;
  loop.sampled = true;
  sim::SimConfig c;
  c.mode = sim::Mode::Sampled;
  c.Ts = 0.1;
  c.T = 3.0;
  c.output_dt = 0.05;  // two grid points per sample: the second must show the held u, not the law's
  const auto r = sim::simulate(loop, {1.0, 0.0}, c);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.samples, 30);
  double x1 = 1.0, x2 = 0.0;
  const double Ts = 0.1;
  for (std::size_t k = 0; 2 * k + 1 < r.rows; ++k) {
    const double u = -2.0 * x1 - 1.5 * x2;  // u_k from x(t_k)
    EXPECT_NEAR(r.at(2 * k, 1), x1, 1e-10) << "k = " << k;
    EXPECT_NEAR(r.at(2 * k, 2), x2, 1e-10);
    EXPECT_NEAR(r.at(2 * k, 3), u, 1e-10);
    EXPECT_NEAR(r.at(2 * k + 1, 3), u, 1e-10) << "held at t_k + Ts/2";
    EXPECT_GT(std::abs(r.at(2 * k + 1, 3) - (-2.0 * r.at(2 * k + 1, 1) - 1.5 * r.at(2 * k + 1, 2))), 1e-6)
        << "the law at t_k + Ts/2 differs from the held value";
    x1 += Ts * x2 + 0.5 * Ts * Ts * u;
    x2 += Ts * u;
  }
}

TEST(FeedbackLoop, ContinuousModeAppliesTheLawAtEveryInstant) {
  DiLoop loop;
  sim::SimConfig c;
  c.T = 2.0;
  c.output_dt = 0.01;
  const auto r = sim::simulate(loop, {1.0, 0.0}, c);
  ASSERT_TRUE(r.ok()) << r.message;
  for (std::size_t k = 0; k < r.rows; ++k)
    EXPECT_DOUBLE_EQ(r.at(k, 3), -2.0 * r.at(k, 1) - 1.5 * r.at(k, 2));
  // x'' + 1.5 x' + 2 x = 0, x(0) = 1, x'(0) = 0: the exact solution
  const double a = 0.75, w = std::sqrt(2.0 - a * a), t = r.at(r.rows - 1, 0);
  EXPECT_NEAR(r.at(r.rows - 1, 1), std::exp(-a * t) * (std::cos(w * t) + a / w * std::sin(w * t)), 1e-8);
}

TEST(FeedbackLoop, AutodiffJacobianOfTheClosedLoopIsTheAnalyticOne) {
  DiLoop loop;
  loop.controller.c = 0.7;
  const DiLoop::State x = {0.3, -1.2};
  double J[4], dfdt[2];
  sim::loop_jacobian(loop, 0.0, x, J, dfdt);
  // f = (x2, -k1 x1 - k2 x2 - c x2^2): J = [[0, 1], [-k1, -k2 - 2 c x2]]
  EXPECT_DOUBLE_EQ(J[0], 0.0);
  EXPECT_DOUBLE_EQ(J[1], 1.0);
  EXPECT_DOUBLE_EQ(J[2], -2.0);
  EXPECT_DOUBLE_EQ(J[3], -1.5 - 2.0 * 0.7 * -1.2);
  EXPECT_NEAR(dfdt[0], 0.0, 1e-12);
  EXPECT_NEAR(dfdt[1], 0.0, 1e-6);
}

TEST(FeedbackLoop, TheStiffSolverRunsTheSameLoopToTheTolerance) {
  DiLoop loop;
  loop.controller.c = 0.7;
  sim::SimConfig c;
  c.T = 3.0;
  c.output_dt = 0.01;
  c.rtol = 1e-10;
  c.atol = 1e-12;
  const auto a = sim::simulate(loop, {1.0, 0.0}, c);
  c.solver = sim::Solver::Rosenbrock4;
  const auto b = sim::simulate(loop, {1.0, 0.0}, c);
  ASSERT_TRUE(a.ok() && b.ok()) << a.message << b.message;
  ASSERT_EQ(a.rows, b.rows);
  EXPECT_GT(b.jacobian_evaluations, 0);
  double e = 0.0;
  for (std::size_t k = 0; k < a.rows; ++k) e = std::max(e, std::abs(a.at(k, 1) - b.at(k, 1)));
  EXPECT_LT(e, 1e-7);
}

TEST(FeedbackLoop, ThePlantsDomainEndsTheRunWithItsName) {
  DiLoop loop;
  loop.plant.d = 5.0;  // pushes x1 beyond the bound
  loop.plant.bound = 2.0;
  sim::SimConfig c;
  c.T = 5.0;
  const auto r = sim::simulate(loop, {1.0, 0.0}, c);
  EXPECT_EQ(r.reason, sim::StopReason::LeftDomain);
  EXPECT_NE(r.message.find("|x1| < bound"), std::string::npos) << r.message;
  EXPECT_NEAR(std::abs(r.at(r.rows - 1, 1)), 2.0, 0.05);
}

namespace {
/// A discrete law with memory: u_k = -x1(t_k) - 0.1 k (k counts the samples).
struct CountingLaw {
  int calls = 0;
  LoopStatus step(double, const double* x, double* u) {
    u[0] = -x[0] - 0.1 * calls++;
    return {};
  }
  bool reached(double, const double*) const { return false; }
};
using DiscreteLoop = sim::FeedbackLoop<DiPlant, CountingLaw, DiSignals>;
}  // namespace

static_assert(DiscreteLoop::discrete);
static_assert(sim::ScalarGenericLoop<DiscreteLoop>, "between samples only the plant is differentiated");

TEST(FeedbackLoop, ADiscreteLawWithMemoryStepsOncePerSampleAndIsHeld) {
  DiscreteLoop loop;
  EXPECT_TRUE(loop.sampled);  // a discrete law is sampled by construction
  sim::SimConfig c;
  c.mode = sim::Mode::Sampled;
  c.Ts = 0.1;
  c.T = 1.0;
  c.output_dt = 0.05;
  const auto r = sim::simulate(loop, {1.0, 0.0}, c);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(loop.controller.calls, r.samples);
  for (std::size_t k = 0; 2 * k + 1 < r.rows; ++k) {
    const double u = -r.at(2 * k, 1) - 0.1 * static_cast<double>(k);
    EXPECT_NEAR(r.at(2 * k, 3), u, 1e-12) << k;
    EXPECT_NEAR(r.at(2 * k + 1, 3), u, 1e-12) << k;
  }
}

// sim::DecentralisedControl (sim/decentralised_control.hpp): each law sees its
// own x_i, u_i stacked, the first failing subsystem names the stop, one tape
// per subsystem.
namespace {
/// u_i = -k_i x_i, sigma_i = x_i; a result with a status: singular where x_i > 10.
struct ToyResult {
  smc::Vecd<1> u, sigma;
  smc::ControlStatus status = smc::ControlStatus::Ok;
  double lambda_rcond = 1.0;
};
struct ToyLaw {
  double k = 1.0;
  ToyResult control(double, const smc::LocalState<1, double>& x) const {
    ToyResult r;
    r.u(0) = -k * x(0);
    r.sigma(0) = x(0);
    if (x(0) > 10.0) r.status = smc::ControlStatus::SingularLambda;
    return r;
  }
  smc::Vecd<1> sigma(const smc::Vecd<1>& x) const { return x; }
};
/// A law without a status: u_i = 1/x_i (not finite at 0).
struct ToyPlainLaw {
  template <class S>
  smc::Vec<S, 1> control(double, const smc::LocalState<1, S>& x) const {
    return smc::Vec<S, 1>(S(1.0) / x(0));
  }
  smc::Vecd<1> sigma(const smc::Vecd<1>& x) const { return x; }
};
}  // namespace

TEST(DecentralisedControl, EachLawSeesItsOwnStateAndTheFirstFailureNamesTheStop) {
  smc::sim::DecentralisedControl<3, 1, 1, ToyLaw> c;
  for (int i = 0; i < 3; ++i) c.laws[static_cast<std::size_t>(i)].k = 1.0 + i;
  c.reach_eps = 0.5;
  c.singular = "Gamma_i singular";
  const double x[3] = {1.0, 2.0, 3.0};
  double u[3];
  EXPECT_TRUE(c.control(0.0, x, u).ok());
  EXPECT_EQ(u[0], -1.0);
  EXPECT_EQ(u[1], -4.0);
  EXPECT_EQ(u[2], -9.0);
  EXPECT_FALSE(c.reached(0.0, x));
  const double near[3] = {0.1, -0.4, 0.5};
  EXPECT_TRUE(c.reached(0.0, near));
  const double bad[3] = {1.0, 11.0, 12.0};  // subsystems 2 and 3 fail: 2 names the stop, both get u = 0
  const smc::sim::LoopStatus st = c.control(0.0, bad, u);
  EXPECT_EQ(st.reason, smc::sim::StopReason::SingularControl);
  EXPECT_STREQ(st.what, "subsystem 2: Gamma_i singular");
  EXPECT_EQ(u[0], -1.0);
  EXPECT_EQ(u[1], 0.0);
  EXPECT_EQ(u[2], 0.0);
  // the tapes: (t, x_i) -> (u_i, sigma_i) of each subsystem, only its own
  for (auto& tp : c.tapes) tp = smc::sim::state_tape("toy", {"x"}, {"u"});
  ASSERT_TRUE(c.control(0.25, x, u).ok());
  for (std::size_t i = 0; i < 3; ++i) {
    ASSERT_EQ(c.tapes[i]->count(), 1u);
    const std::vector<double> want = {0.25, x[i], u[i], x[i]};
    EXPECT_EQ(c.tapes[i]->data, want) << i;
  }
}

TEST(DecentralisedControl, ALawWithoutStatusStopsOnANonFiniteInput) {
  smc::sim::DecentralisedControl<2, 1, 1, ToyPlainLaw> c;
  c.non_finite = "u_i not finite";
  const double x[2] = {2.0, 0.0};
  double u[2];
  const smc::sim::LoopStatus st = c.control(0.0, x, u);
  EXPECT_EQ(st.reason, smc::sim::StopReason::NonFinite);
  EXPECT_STREQ(st.what, "subsystem 2: u_i not finite");
  EXPECT_EQ(u[0], 0.5);
}

// ---- the metrics users compare designs by (sim/output.hpp, docs/conventions.md) ----

namespace {
sim::SimResult table(std::vector<std::string> cols, const std::vector<std::vector<double>>& rows) {
  sim::SimResult r;
  r.columns = std::move(cols);
  for (const auto& row : rows) r.data.insert(r.data.end(), row.begin(), row.end());
  r.rows = rows.size();
  return r;
}
}  // namespace

TEST(Metrics, TheChatteringIndexIsZeroForAConstantInputAndTwoOverTsForASignLaw) {
  const double Ts = 0.01, U = 3.0;
  std::vector<std::vector<double>> rows;
  for (int k = 0; k <= 100; ++k) rows.push_back({k * Ts, 1.5, k % 2 ? -U : U});  // u1 constant, u2 +-U every sample
  const sim::SimResult r = table({"t", "u1", "u2"}, rows);
  nlohmann::json m;
  sim::add_chattering_metrics(m, r, {"u1", "u2"}, -INFINITY);
  EXPECT_EQ(m["chattering_tv_rate"]["u1"].get<double>(), 0.0);
  EXPECT_NEAR(m["chattering_tv_rate"]["u2"].get<double>(), 2.0 * U / Ts, 1e-9);  // 2U per sample
  EXPECT_NEAR(m["chattering_index"].get<double>(), 2.0 / Ts, 1e-9);
  EXPECT_EQ(m["chattering_from"].get<double>(), 0.0);
  // from the reaching time on: a reaching transient before it does not count
  std::vector<std::vector<double>> r2;
  for (int k = 0; k <= 100; ++k) r2.push_back({k * Ts, k < 50 ? 10.0 - 0.2 * k : 0.0});
  nlohmann::json m2;
  sim::add_chattering_metrics(m2, table({"t", "u"}, r2), {"u"}, 0.5);
  EXPECT_EQ(m2["chattering_index"].get<double>(), 0.0);
  EXPECT_NEAR(m2["chattering_from"].get<double>(), 0.5, 1e-12);
}

TEST(Metrics, TheStringStabilityGainIsTheLargestRatioOfAFollowersPeakToItsPredecessors) {
  const sim::SimResult r = table({"t", "x11", "x21", "x31"}, {{0.0, 1.0, -0.5, 0.1}, {1.0, -0.2, 0.3, -0.4}});
  nlohmann::json m;
  sim::add_string_stability_metrics(m, r, "x{i}1", 6);  // vehicles 4-6 not recorded: the list ends at 3
  ASSERT_EQ(m["spacing_error_peaks"].size(), 3u);
  EXPECT_DOUBLE_EQ(m["spacing_error_peaks"][2].get<double>(), 0.4);
  EXPECT_DOUBLE_EQ(m["string_stability_gain"].get<double>(), 0.8);  // max(0.5/1, 0.4/0.5)
}

TEST(Guards, ACoarseOutputGridDoesNotShrinkTheStepBudget) {
  // one output row at T: the budget follows the finest of output_dt, Ts and h
  // (here h), so a long, steadily advancing run is not cut short
  Oscillator osc;
  sim::SimConfig c;
  c.T = 2000.0;
  c.output_dt = 2000.0;
  c.h = 0.01;  // 1000 steps per 0.01 s: 2e8, capped by max_steps
  c.min_step_budget = 1000.0;
  const auto r = sim::simulate(osc, {1.0, 0.0}, c);
  EXPECT_EQ(r.reason, sim::StopReason::Completed) << r.message;
}

// ---- sweeps: the random waves and the seeded streams (sim/sample.hpp) ----

TEST(Sample, EveryWaveIsBoundedByOneAtEveryInstant) {
  smc::sim::SampleStream s(42);
  for (int n = 0; n < 2000; ++n) {
    const smc::RandomWave w = s.wave(0.5, 5.0);
    double sum = 0.0;
    for (int k = 0; k < smc::RandomWave::kTerms; ++k) {
      EXPECT_GT(w.a[static_cast<std::size_t>(k)], 0.0);
      EXPECT_GE(w.w[static_cast<std::size_t>(k)], 0.5);
      EXPECT_LE(w.w[static_cast<std::size_t>(k)], 5.0);
      sum += w.a[static_cast<std::size_t>(k)];
    }
    EXPECT_NEAR(sum, 1.0, 1e-15);
    EXPECT_GE(w.f, 0.0);
    EXPECT_LE(w.f, 1.0);
    for (int i = 0; i <= 200; ++i) EXPECT_LE(std::abs(w(0.37 * i)), w.f * (1.0 + 1e-15)) << n;
  }
  // the vector form (W_1, W_2)/sqrt(2) lies in the unit ball
  smc::RandomWaves<2> v;
  v.w = {s.wave(1.0, 2.0), s.wave(1.0, 2.0)};
  for (int i = 0; i < 500; ++i) EXPECT_LE(std::hypot(v(0, 0.1 * i), v(1, 0.1 * i)), 1.0 + 1e-15);
}

TEST(Sample, AStreamIsAFunctionOfItsSeedAlone) {
  // std::mt19937_64's sequence is fixed by the C++ standard: its 10000th output
  std::mt19937_64 g;
  g.discard(9999);
  EXPECT_EQ(g(), 9981545732273789042ULL);
  using smc::sim::SampleStreamKind;
  const auto s0 = smc::sim::sample_stream_seed(7, 3, SampleStreamKind::Realisation);
  EXPECT_EQ(s0, smc::sim::sample_stream_seed(7, 3, SampleStreamKind::Realisation));
  EXPECT_NE(s0, smc::sim::sample_stream_seed(7, 4, SampleStreamKind::Realisation));
  EXPECT_NE(s0, smc::sim::sample_stream_seed(8, 3, SampleStreamKind::Realisation));
  EXPECT_NE(s0, smc::sim::sample_stream_seed(7, 3, SampleStreamKind::Parameters));
  smc::sim::SampleStream a(s0), b(s0);
  for (int i = 0; i < 100; ++i) {
    const double u = a.uniform();
    EXPECT_EQ(u, b.uniform());
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
  }
  EXPECT_EQ(a.uniform(2.0, 2.0), 2.0);
}

TEST(Sample, TheDomainMarginIsRelativeAndTheWorstOverSubsystems) {
  smc::BoxDomain<2, 2> d;
  d.bounds = {smc::Bound{0, -2.0, 2.0, false, "|x1| <= 2", ""}, smc::Bound{1, -smc::kUnbounded, 4.0, false, "x2 <= 4", ""}};
  EXPECT_DOUBLE_EQ(d.relative_margin(smc::Vecd<2>(0.0, 0.0)), 1.0);   // the centre of |x1| <= 2; x2: 4/4
  EXPECT_DOUBLE_EQ(d.relative_margin(smc::Vecd<2>(1.0, 0.0)), 0.5);
  EXPECT_DOUBLE_EQ(d.relative_margin(smc::Vecd<2>(0.0, 3.0)), 0.25);  // one-sided: (4 - 3)/4
  const smc::sim::LoopStatus a = smc::sim::domain_status(d, smc::Vecd<2>(1.0, 0.0));
  const smc::sim::LoopStatus b = smc::sim::domain_status(d, smc::Vecd<2>(0.0, 3.0));
  EXPECT_TRUE(a.ok());
  EXPECT_DOUBLE_EQ(smc::sim::worst_of(a, b).domain_margin, 0.25);
  EXPECT_DOUBLE_EQ(smc::sim::worst_of(smc::sim::LoopStatus{}, a).domain_margin, 0.5);  // NaN: none reported
  const smc::sim::LoopStatus out = smc::sim::domain_status(d, smc::Vecd<2>(3.0, 0.0));
  EXPECT_FALSE(smc::sim::worst_of(a, out).ok());
}
