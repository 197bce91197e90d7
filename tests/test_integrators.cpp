// Typed tests shared by every integrator of sim/ (issue 8, item 6): each
// solver converges at its order and locates a domain exit (event) on its
// dense output. The test loops write their right-hand side once, templated
// on the scalar, so Rosenbrock4 runs on the engine's autodiff Jacobian
// (sim/ad_jacobian.hpp) like the case loops do.
#include <gtest/gtest.h>

#include <cmath>

#include "smc/sim/simulate.hpp"

using namespace smc;
using sim::LoopStatus;

namespace {

/// The forced oscillator x1' = x2, x2' = -4 x1 + 3 cos t, x(0) = (1, 0),
/// whose solution is x1 = cos t, x2 = -sin t.
struct Forced {
  using State = std::array<double, 2>;
  template <class S>
  void closed_loop(double t, const S* x, S* dx) const {
    dx[0] = x[1];
    dx[1] = -4.0 * x[0] + 3.0 * std::cos(t);
  }
  std::vector<std::string> columns() const { return {"t", "x1", "x2"}; }
  void derivative(double t, const State& x, State& dx) const { closed_loop(t, x.data(), dx.data()); }
  LoopStatus sample(double, const State&) { return {}; }
  LoopStatus check(double, const State&) const { return {}; }
  bool reached(double, const State&) const { return false; }
  void record(double t, const State& x, double* row) const {
    row[0] = t;
    row[1] = x[0];
    row[2] = x[1];
  }
};

/// x' = 1 + 0.5 cos t, x(0) = 0, leaves the domain x < 0.5 at t* with t* + 0.5 sin t* = 0.5.
struct Exits {
  using State = std::array<double, 1>;
  template <class S>
  void closed_loop(double t, const S*, S* dx) const {
    dx[0] = S(1.0 + 0.5 * std::cos(t));
  }
  std::vector<std::string> columns() const { return {"t", "x"}; }
  void derivative(double t, const State& x, State& dx) const { closed_loop(t, x.data(), dx.data()); }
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
};

struct Dopri5 {  // fifth order (local extrapolation); its dense output is fourth
  static constexpr sim::Solver solver = sim::Solver::Dopri5;
  static constexpr double order = 5.0;
};
struct Rk4 {
  static constexpr sim::Solver solver = sim::Solver::Rk4Fixed;
  static constexpr double order = 4.0;
};
struct Rosenbrock4 {  // fourth order at step ends; its dense output (odeint's calc_state),
  static constexpr sim::Solver solver = sim::Solver::Rosenbrock4;  // which gives the values
  static constexpr double order = 3.0;                              // off step ends, is third
};

template <class Tag>
class Integrator : public ::testing::Test {
 protected:
  /// Run `loop` at accuracy level k (0 coarse, 1 fine): RK4 halves h, the
  /// adaptive solvers lower rtol/atol by 1000.
  template <class Loop>
  static sim::SimResult run(const Loop& loop, typename Loop::State x0, int k, double horizon) {
    sim::SimConfig c;
    c.solver = Tag::solver;
    c.T = horizon;
    c.output_dt = 0.5;
    c.h = k == 0 ? 0.02 : 0.01;
    c.rtol = k == 0 ? 1e-6 : 1e-9;
    c.atol = c.rtol * 1e-3;
    Loop l = loop;
    return sim::simulate(l, x0, c);
  }
};

using Solvers = ::testing::Types<Dopri5, Rk4, Rosenbrock4>;
class SolverName {
 public:
  template <class T>
  static std::string GetName(int) {
    if (std::is_same_v<T, Dopri5>) return "Dopri5";
    if (std::is_same_v<T, Rk4>) return "Rk4";
    return "Rosenbrock4";
  }
};
TYPED_TEST_SUITE(Integrator, Solvers, SolverName);

double final_error(const sim::SimResult& r) {
  const std::size_t last = r.rows - 1;
  const double t = r.at(last, 0);
  return std::hypot(r.at(last, 1) - std::cos(t), r.at(last, 2) + std::sin(t));
}

}  // namespace

TYPED_TEST(Integrator, ConvergesAtItsOrder) {
  // error ~ C (1/steps)^p: the observed order from two accuracy levels
  const auto a = this->run(Forced{}, {1.0, 0.0}, 0, 10.0);
  const auto b = this->run(Forced{}, {1.0, 0.0}, 1, 10.0);
  ASSERT_TRUE(a.ok() && b.ok()) << a.message << b.message;
  const double ea = final_error(a), eb = final_error(b);
  ASSERT_GT(eb, 0.0);
  EXPECT_LT(eb, ea);
  const double p = std::log(ea / eb) / std::log(static_cast<double>(b.steps) / static_cast<double>(a.steps));
  this->RecordProperty("observed_order", std::to_string(p));
  this->RecordProperty("errors", std::to_string(ea) + " " + std::to_string(eb));
  EXPECT_GT(p, TypeParam::order - 0.5) << "errors " << ea << " " << eb << " steps " << a.steps << " " << b.steps;
  EXPECT_LT(p, TypeParam::order + 1.5) << "errors " << ea << " " << eb << " steps " << a.steps << " " << b.steps;
  if (TypeParam::solver == sim::Solver::Rosenbrock4) {
    EXPECT_GT(b.jacobian_evaluations, 0);
  }
}

TYPED_TEST(Integrator, LocatesADomainExitOnItsDenseOutput) {
  const auto r = this->run(Exits{}, {0.0}, 1, 10.0);
  EXPECT_EQ(r.reason, sim::StopReason::LeftDomain);
  double ts = 0.3;  // t* + 0.5 sin t* = 0.5 by Newton
  for (int i = 0; i < 50; ++i) ts -= (ts + 0.5 * std::sin(ts) - 0.5) / (1 + 0.5 * std::cos(ts));
  EXPECT_NEAR(r.stop_time, ts, 1e-8);
  EXPECT_NE(r.message.find("(test) x < 0.5"), std::string::npos) << r.message;
}
