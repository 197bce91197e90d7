// Checks every closed loop of the toolkit must pass, shared by the test
// files: the stiff solver's Jacobian against difference quotients, and the
// agreement of two runs of a case (two solvers) on the same output grid.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

#include "registry.hpp"
#include "smc/sim/ad_jacobian.hpp"
#include "smc/sim/simulate.hpp"

namespace smc_test {

/// sim::ad_jacobian of the loop at (t, s) (forward AD through its parts, the
/// Jacobian Rosenbrock4 uses) against central differences of the loop's
/// double right-hand side, column by column: |J - FD| <= rel max(1, |FD|);
/// d f/dt against a difference quotient with another step than the engine's.
template <class Loop>
void expect_jacobian_is_difference_quotient(const Loop& L, double t, const typename Loop::State& s, double rel) {
  const std::size_t n = s.size();
  std::vector<double> J(n * n), dfdt(n);
  smc::sim::ad_jacobian(L, t, s, J.data(), dfdt.data());
  typename Loop::State fp = s, fm = s;
  for (std::size_t c = 0; c < n; ++c) {
    typename Loop::State sp = s, sm = s;
    const double h = 1e-6 * std::max(1.0, std::abs(s[c]));
    sp[c] += h;
    sm[c] -= h;
    L.derivative(t, sp, fp);
    L.derivative(t, sm, fm);
    for (std::size_t r = 0; r < n; ++r) {
      const double fd = (fp[r] - fm[r]) / (2 * h);
      EXPECT_NEAR(J[r * n + c], fd, rel * std::max(1.0, std::abs(fd))) << "t = " << t << ": d f" << r << "/d x" << c;
    }
  }
  L.derivative(t + 1e-5, s, fp);
  L.derivative(t - 1e-5, s, fm);
  for (std::size_t r = 0; r < n; ++r)
    EXPECT_NEAR(dfdt[r], (fp[r] - fm[r]) / 2e-5, 1e-4 * std::max(1.0, std::abs(dfdt[r]))) << "t = " << t << ": d f" << r << "/dt";
}

/// The largest |a - b| over the named columns of two runs on the same grid
/// (a failure if the grids differ).
inline double max_difference(const smc::sim::SimResult& a, const smc::sim::SimResult& b,
                             const std::vector<std::string>& columns) {
  EXPECT_EQ(a.rows, b.rows);
  double e = 0.0;
  for (const std::string& name : columns) {
    const std::size_t ca = a.column(name), cb = b.column(name);
    EXPECT_LT(ca, a.columns.size()) << "no column " << name;
    if (ca >= a.columns.size() || cb >= b.columns.size()) continue;
    for (std::size_t i = 0; i < std::min(a.rows, b.rows); ++i) e = std::max(e, std::abs(a.at(i, ca) - b.at(i, cb)));
  }
  return e;
}

/// The largest |sigma_ik| (columns sigma11 .. sigma<n>2, m components each) at grid times >= t0.
inline double max_abs_sigma_after(const smc::sim::SimResult& r, double t0, int n = 3, int m = 2) {
  double e = 0.0;
  for (std::size_t k = 0; k < r.rows; ++k) {
    if (r.at(k, 0) < t0) continue;
    for (int i = 1; i <= n; ++i)
      for (int j = 1; j <= m; ++j)
        e = std::max(e, std::abs(r.at(k, r.column("sigma" + std::to_string(i) + std::to_string(j)))));
  }
  return e;
}

/// A shipped case run with its solver and with rosenbrock4 (the Jacobian by
/// autodiff of the loop): the same sampled trajectory within `tol` on the
/// named columns, the same reaching time within `reach_tol`. Returns the
/// stiff run (for further checks).
inline smc::cases::CaseRun expect_stiff_solver_agrees(const std::string& id, std::vector<std::string> sets,
                                                      const std::vector<std::string>& columns, double tol,
                                                      double reach_tol) {
  const smc::cases::CaseRun a = smc::cases::run_scenario(smc::cases::load_case(id, sets));
  std::string key = "stiff_solver_" + id;
  for (const std::string& s : sets) key += " " + s;
  sets.push_back("sim.solver=rosenbrock4");
  smc::cases::CaseRun b = smc::cases::run_scenario(smc::cases::load_case(id, sets));
  EXPECT_TRUE(a.result.ok()) << id << ": " << a.result.message;
  EXPECT_TRUE(b.result.ok()) << id << " with rosenbrock4: " << b.result.message;
  EXPECT_GT(b.result.jacobian_evaluations, 0) << id;
  const double e = max_difference(a.result, b.result, columns);
  char note[160];
  std::snprintf(note, sizeof note, "max |difference| %.3g; steps %ld (its solver), %ld (rosenbrock4)", e,
                static_cast<long>(a.result.steps), static_cast<long>(b.result.steps));
  ::testing::Test::RecordProperty(key, note);
  EXPECT_LT(e, tol) << id;
  EXPECT_EQ(a.result.reaching_time.has_value(), b.result.reaching_time.has_value()) << id;
  if (a.result.reaching_time && b.result.reaching_time) {
    EXPECT_NEAR(*a.result.reaching_time, *b.result.reaching_time, reach_tol) << id;
  }
  return b;
}

}  // namespace smc_test
