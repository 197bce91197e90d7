// Benchmarks (Google Benchmark): the controller step of (4.14), the 100 Hz
// firmware step, and whole case runs.
#include <benchmark/benchmark.h>

#include "registry.hpp"
#include "wmr_ch5_loop.hpp"
#include "smc/control/wmr_ch4.hpp"
#include "smc/control/wmr_ch4_drive.hpp"

using namespace smc;

static void BM_ControllerStep_4_14(benchmark::State& st) {
  WmrCh4Controller ctl(0.6, 1.2, 0.1, {SwitchingKind::ElementwiseBoundaryLayer, Vecd<2>(0.05, 0.01)});
  Vecd<3> qe(0.2, 0.3, kPi / 4);
  for (auto _ : st) {
    benchmark::DoNotOptimize(qe);
    auto r = ctl.compute(0.0, qe, 0.25, 0.5);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_ControllerStep_4_14);

static void BM_FirmwareStep_100Hz(benchmark::State& st) {
  WmrCh4Drive d{};
  d.smc = WmrCh4Controller(0.6, 1.2, 0.1, {SwitchingKind::ElementwiseBoundaryLayer, Vecd<2>(0.05, 0.01)});
  Vecd<3> q(-0.2, -0.3, 0.0), qr(0, 0, kPi / 4);
  for (auto _ : st) {
    benchmark::DoNotOptimize(q);
    auto o = d.step(0.0, q, qr, 0.25, 0.5, 0.5, 0.4);
    benchmark::DoNotOptimize(o);
  }
}
BENCHMARK(BM_FirmwareStep_100Hz);

static void BM_GrfControllerStep_5_27(benchmark::State& st) {
  cases::WmrGrfController ctl;
  ctl.sigma = WmrGrfSigma{1.0, 1.0, 0.01};
  ctl.delta = WmrGrfDelta{5e-5};
  ctl.eta = Vecd<2>::Constant(5.0);
  ctl.law = {SwitchingKind::UnitVectorBoundaryLayer, Vecd<2>::Constant(0.01)};
  const WmrGrfErrorSystem sys{0.8, 0.3};
  Vecd<3> x(0.1, -0.2, 0.4);
  for (auto _ : st) {
    benchmark::DoNotOptimize(x);
    auto r = ctl.compute(sys, 0.0, x);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_GrfControllerStep_5_27);

static void BM_Verify(benchmark::State& st, const char* name) {
  const cases::Scenario sc = cases::load_case(name, {});
  for (auto _ : st) {
    auto rep = cases::verify_scenario(sc);
    benchmark::DoNotOptimize(rep.conditions.size());
  }
}
BENCHMARK_CAPTURE(BM_Verify, wmr_ch5_lemniscate_uncertain, "wmr-ch5-lemniscate-uncertain")->Unit(benchmark::kMillisecond);

// Time to certify each case's conditions (smc verify --certify): the
// sampled search plus the branch and bound on intervals, on two threads.
static void BM_Certify(benchmark::State& st, const char* name) {
  const auto sc = smc::cases::load_case(name, {});
  for (auto _ : st) {
    auto rep = smc::cases::verify_scenario(sc);
    smc::cases::certify_report(rep, 60.0, 2);
    benchmark::DoNotOptimize(rep.conditions.size());
  }
}
BENCHMARK_CAPTURE(BM_Certify, wmr_ch4_circle, "wmr-ch4-circle")->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_Certify, wmr_ch5_lemniscate_uncertain, "wmr-ch5-lemniscate-uncertain")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_Certify, dc_motor_ch5_constant, "dc-motor-ch5-constant")->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_Certify, cstr, "cstr")->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_Certify, ahs_platoon6, "ahs-platoon6")->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_Certify, grf_interconnected3, "grf-interconnected3")->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_Certify, ch8_platoon3, "ch8-platoon3")->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_Certify, cart_pole, "cart-pole")->Unit(benchmark::kMillisecond)->Iterations(1);

static void BM_CaseRun(benchmark::State& st, const char* name) {
  const cases::Scenario sc = cases::load_case(name, {});
  for (auto _ : st) {
    auto run = cases::run_scenario(sc);
    benchmark::DoNotOptimize(run.result.rows);
  }
}
BENCHMARK_CAPTURE(BM_CaseRun, wmr_ch4_circle, "wmr-ch4-circle")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CaseRun, wmr_ch4_circle_hw, "wmr-ch4-circle-hw")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CaseRun, wmr_ch5_lemniscate_uncertain, "wmr-ch5-lemniscate-uncertain")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CaseRun, wmr_ch5_corner_uncertain, "wmr-ch5-corner-uncertain")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CaseRun, double_integrator_ideal, "double-integrator-ideal")->Unit(benchmark::kMillisecond);

// Platoon cost against N: wall time per simulated second over the first
// 5 ms (the busiest part: every vehicle reaches its surface then).
static void BM_PlatoonPerSimulatedSecond(benchmark::State& st) {
  const long N = st.range(0);
  const double T = 0.005;
  const cases::Scenario sc = cases::load_case(
      "ahs-platoon", {"platoon.vehicles=" + std::to_string(N), "platoon.record_vehicles=0",
                      "sim.T=" + std::to_string(T), "sim.output_dt=" + std::to_string(T)});
  double wall = 0.0;
  long steps = 0;
  for (auto _ : st) {
    auto run = cases::run_scenario(sc);
    wall += run.result.wall_seconds;
    steps += run.result.steps;
    benchmark::DoNotOptimize(run.result.rows);
  }
  const double it = static_cast<double>(st.iterations());
  st.counters["s_per_sim_s"] = wall / it / T;
  st.counters["us_per_vehicle_step"] = 1e6 * wall / static_cast<double>(steps) / static_cast<double>(N);
}
BENCHMARK(BM_PlatoonPerSimulatedSecond)->RangeMultiplier(10)->Range(10, 100000)->Unit(benchmark::kMillisecond)->Iterations(1);
