// The toolkit's loop against hand-written code of the same equations, in the
// same process (docs/performance.md): Boost.Odeint Dopri5 at the case's
// tolerances onto its output grid, the same columns recorded. Each pair
// reports the wall time per run; the ratio is the cost of the generic loop
// (plant, law and signals as parts, checks after every step, the tapes).
// Before timing, each pair is compared: the final states must agree to the
// solver's tolerance, or the benchmark reports an error instead of a time.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "baseline_platoon.hpp"
#include "baseline_wmr_ch5.hpp"
#include "platoon_case.hpp"
#include "registry.hpp"
#include "wmr_ch5_case.hpp"

using namespace smc;

namespace {

struct Ch5Toolkit {
  cases::Scenario sc = cases::load_case("wmr-ch5-lemniscate-uncertain", {});
  cases::ch5::WmrCh5Params P = cases::read_params<cases::ch5::WmrCh5Params>(sc);
  sim::SimResult run() const {
    sim::SimConfig cfg = cases::sim_config(sc);
    cases::WmrCh5Loop<LemniscateCurve> loop;
    const auto x0 = cases::ch5::configure_loop(P, LemniscateCurve{}, cfg, loop);
    return sim::simulate(loop, x0, cfg);
  }
};

/// max |difference| over the state columns of the last row, the toolkit's
/// table against the baseline's (22 columns, the same order).
double final_state_difference(const sim::SimResult& r, const std::vector<double>& base) {
  const std::size_t last = r.rows - 1, w = smc_bench::WmrCh5Baseline::kColumns;
  if (base.size() != r.rows * w || r.columns.size() != w) return INFINITY;
  double d = 0.0;
  for (std::size_t c = 1; c <= 6; ++c) d = std::max(d, std::abs(r.at(last, c) - base[last * w + c]));
  return d;
}

void BM_Ch5Lemniscate_HandWritten(benchmark::State& st) {
  const smc_bench::WmrCh5Baseline b;
  long n = 0;
  for (auto _ : st) {
    auto table = b.run(&n);
    benchmark::DoNotOptimize(table.data());
  }
  st.counters["rhs_evaluations"] = static_cast<double>(n);
}

void BM_Ch5Lemniscate_Toolkit(benchmark::State& st) {
  const Ch5Toolkit tk;
  const smc_bench::WmrCh5Baseline b;
  const sim::SimResult r0 = tk.run();
  const double diff = final_state_difference(r0, b.run());
  if (!(diff < 1e-6)) {
    st.SkipWithError("the toolkit's run and the hand-written one differ");
    return;
  }
  for (auto _ : st) {
    auto r = tk.run();
    benchmark::DoNotOptimize(r.data.data());
  }
  st.counters["rhs_evaluations"] = static_cast<double>(r0.rhs_evaluations);
  st.counters["final_state_diff"] = diff;
}

struct PlatoonToolkit {
  explicit PlatoonToolkit(std::vector<std::string> overrides = {}) : sc(cases::load_case("ahs-platoon6", overrides)) {}
  cases::Scenario sc;
  sim::SimResult run() const {
    sim::SimConfig cfg = cases::sim_config(sc);
    cases::PlatoonLoop L;
    cases::platoon::Design D;
    cases::platoon::build(sc, L, D);
    return sim::simulate(L, cases::platoon::initial_state(L), cfg);
  }
  /// The baseline with the toolkit's design (T by pole placement) and x0.
  smc_bench::PlatoonBaseline baseline(smc_bench::PlatoonBaseline::State& x0) const {
    cases::PlatoonLoop L;
    cases::platoon::Design D;
    cases::platoon::build(sc, L, D);
    smc_bench::PlatoonBaseline b;
    const Matd<3, 3> Ti = D.T.inverse();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        b.T[r][c] = D.T(r, c);
        b.Ti[r][c] = Ti(r, c);
      }
    b.A3[0] = D.Az(2, 0);
    b.A3[1] = D.Az(2, 1);
    b.A4 = D.Az(2, 2);
    b.B2 = (D.T * D.B)(2, 0);
    b.q1 = D.q1;
    b.q2 = D.q2;
    const auto s = cases::platoon::initial_state(L);
    for (std::size_t k = 0; k < x0.size(); ++k) x0[k] = s[k];
    return b;
  }
};

void BM_Platoon6_HandWritten(benchmark::State& st) {
  const PlatoonToolkit tk;
  smc_bench::PlatoonBaseline::State x0{};
  const auto b = tk.baseline(x0);
  long n = 0;
  for (auto _ : st) {
    auto table = b.run(x0, &n);
    benchmark::DoNotOptimize(table.data());
  }
  st.counters["rhs_evaluations"] = static_cast<double>(n);
}

void BM_Platoon6_Toolkit(benchmark::State& st, const char* solver) {
  const PlatoonToolkit tk({std::string("sim.solver=") + solver});
  smc_bench::PlatoonBaseline::State x0{};
  const auto b = tk.baseline(x0);
  const sim::SimResult r0 = tk.run();
  const auto base = b.run(x0);
  const std::size_t w = smc_bench::PlatoonBaseline::kColumns, last = r0.rows - 1;
  // the states of the last row (x_i and gap, speed, force of every vehicle), relative to their scale
  double diff = r0.columns.size() == w && base.size() == r0.rows * w ? 0.0 : INFINITY;
  for (std::size_t c = 1; std::isfinite(diff) && c < w - 4; ++c) {
    const bool input_or_sigma = c > 18 && (c - 19) % 6 >= 3;  // u_i, sigma_i, safe_i: not states
    if (!input_or_sigma)
      diff = std::max(diff, std::abs(r0.at(last, c) - base[last * w + c]) / (1.0 + std::abs(base[last * w + c])));
  }
  if (!(diff < 1e-6)) {
    st.SkipWithError("the toolkit's run and the hand-written one differ");
    return;
  }
  for (auto _ : st) {
    auto r = tk.run();
    benchmark::DoNotOptimize(r.data.data());
  }
  st.counters["rhs_evaluations"] = static_cast<double>(r0.rhs_evaluations);
  st.counters["final_state_rel_diff"] = diff;
}

}  // namespace

BENCHMARK(BM_Platoon6_HandWritten)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Platoon6_Toolkit, dopri5, "dopri5")->Unit(benchmark::kMillisecond);
// the stiff solver on the same scenario (the 18-state loop: dense LU), compared
// with the hand-written explicit loop at the same tolerances
BENCHMARK_CAPTURE(BM_Platoon6_Toolkit, rosenbrock4, "rosenbrock4")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Ch5Lemniscate_HandWritten)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Ch5Lemniscate_Toolkit)->Unit(benchmark::kMillisecond);
