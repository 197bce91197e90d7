// The loop of a hand-written baseline (bench/baseline_*.hpp): Boost.Odeint's
// dense-output Dopri5 from s at the case's tolerances onto the output grid
// 0, dt, ..., T, each grid point's row written by the baseline's row().
#pragma once

#include <cmath>
#include <vector>

#include <boost/numeric/odeint.hpp>

namespace smc_bench {

template <class Baseline, class State>
std::vector<double> run_on_grid(const Baseline& b, State s, double T, double dt, double atol, double rtol, double h,
                                long* rhs_evaluations) {
  namespace ode = boost::numeric::odeint;
  const long rows = static_cast<long>(std::floor(T / dt + 1e-9)) + 1;
  std::vector<double> times(static_cast<std::size_t>(rows));
  for (long k = 0; k < rows; ++k) times[static_cast<std::size_t>(k)] = static_cast<double>(k) * dt;
  std::vector<double> table(static_cast<std::size_t>(rows * Baseline::kColumns));
  long n = 0, k = 0;
  auto sys = [&](const State& x, State& dx, double t) {
    ++n;
    b.rhs(x, dx, t);
  };
  auto obs = [&](const State& x, double t) { b.row(t, x, table.data() + Baseline::kColumns * k++); };
  ode::integrate_times(ode::make_dense_output(atol, rtol, ode::runge_kutta_dopri5<State>()), sys, s, times.begin(),
                       times.end(), h, obs);
  if (rhs_evaluations) *rhs_evaluations = n;
  return table;
}

}  // namespace smc_bench
