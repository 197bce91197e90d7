// The firmware's float build in the host's closed loop (issue 10): the same
// source (BasicWmrCh4Drive<float>, GrfSmc::compute<float>) run at every sample
// through controller.precision = float must still meet what the case's
// double run meets: it reaches the boundary layer within one sample of the
// double run (and, for (5.27), within ||sigma(0)||/eta plus a sample), stays
// in the domain, and tracks as well. And the float law really computes in
// float: its outputs differ from the double law's, by float-sized amounts.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "registry.hpp"

using namespace smc;
using namespace smc::cases;

namespace {

/// A run that records the controller tape (smc run --controller-tape).
CaseRun run(const std::string& c, std::vector<std::string> sets, bool tape = true) {
  Scenario sc = load_case(c, sets);
  sc.limits.controller_tape = tape;
  return run_scenario(sc);
}

struct Pair {
  CaseRun d, f;
};
Pair both(const std::string& c, std::vector<std::string> sets) {
  Pair p;
  p.d = run(c, sets);
  sets.push_back("controller.precision=float");
  p.f = run(c, sets);
  return p;
}

void expect_same_performance(const Pair& p, double Ts) {
  ASSERT_TRUE(p.d.result.ok()) << p.d.result.message;
  ASSERT_TRUE(p.f.result.ok()) << p.f.result.message;
  EXPECT_EQ(p.f.metrics["controller_precision"], "float");
  ASSERT_TRUE(p.d.result.reaching_time.has_value());
  ASSERT_TRUE(p.f.result.reaching_time.has_value());
  EXPECT_NEAR(*p.f.result.reaching_time, *p.d.result.reaching_time, Ts + 1e-12);
  const double rms_d = p.d.metrics["pos_err_rms_after_2s"], rms_f = p.f.metrics["pos_err_rms_after_2s"];
  const double max_d = p.d.metrics["pos_err_max_after_2s"], max_f = p.f.metrics["pos_err_max_after_2s"];
  EXPECT_NEAR(rms_f, rms_d, 0.01 * rms_d + 1e-5);
  EXPECT_NEAR(max_f, max_d, 0.01 * max_d + 1e-5);
  // Float really was used: the runs are not the same trajectory bit for bit.
  ASSERT_TRUE(p.d.tape && p.f.tape);
  ASSERT_EQ(p.d.tape->count(), p.f.tape->count());
  double diff = 0.0;
  for (std::size_t i = 0; i < p.d.tape->data.size(); ++i)
    diff = std::max(diff, std::abs(p.d.tape->data[i] - p.f.tape->data[i]));
  EXPECT_GT(diff, 0.0);
}

}  // namespace

TEST(FloatController, Ch4HardwareLoopMeetsTheDoubleRunsMetrics) {
  const Pair p = both("wmr-ch4-circle-hw", {});
  expect_same_performance(p, 0.01);
  EXPECT_TRUE(p.f.metrics["in_domain"].get<bool>());
  EXPECT_NEAR(p.f.metrics["final_state_norm"].get<double>(), p.d.metrics["final_state_norm"].get<double>(), 1e-3);
}

TEST(FloatController, Ch5GrfLawMeetsTheDoubleRunsMetricsAndTheReachingBound) {
  for (const char* c : {"wmr-ch5-lemniscate-uncertain", "wmr-ch5-corner-uncertain"}) {
    SCOPED_TRACE(c);
    const Pair p = both(c, {"sim.mode=sampled"});
    expect_same_performance(p, 0.01);
    // Theorem 5.1's reaching time ||sigma(0)||/eta, plus one sample of the hold.
    EXPECT_LE(*p.f.result.reaching_time, p.f.metrics["reaching_bound"].get<double>() + 0.01);
    EXPECT_NEAR(p.f.metrics["final_state_norm"].get<double>(), p.d.metrics["final_state_norm"].get<double>(), 1e-3);
  }
}

TEST(FloatController, TapeRecordsEverySampleWithTheLawsColumns) {
  const CaseRun r = run("wmr-ch4-circle-hw", {"sim.T=1"});
  ASSERT_TRUE(r.tape);
  EXPECT_EQ(r.tape->law, "wmr-ch4-drive");
  EXPECT_EQ(r.tape->inputs.size(), 11u);
  EXPECT_EQ(r.tape->outputs.size(), 8u);
  EXPECT_EQ(r.tape->count(), 100u);  // 1 s at 100 Hz
  // the first sample reads the initial state at t = 0
  EXPECT_EQ(r.tape->data[0], 0.0);
  EXPECT_EQ(r.tape->data[1], -0.2);
  EXPECT_EQ(r.tape->data[2], -0.3);
  const std::string dir = ::testing::TempDir() + "/smc_tape_roundtrip.bin";
  sim::write_controller_tape(dir, *r.tape);
  const auto back = sim::read_controller_tape(dir);
  EXPECT_EQ(back.law, r.tape->law);
  EXPECT_EQ(back.inputs, r.tape->inputs);
  EXPECT_EQ(back.outputs, r.tape->outputs);
  EXPECT_EQ(back.data, r.tape->data);
  std::remove(dir.c_str());
}

TEST(FloatController, FloatNeedsSampledModeForCh5) {
  try {
    run("wmr-ch5-lemniscate-uncertain", {"controller.precision=float"});
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("controller.precision = float needs sim.mode = sampled"), std::string::npos)
        << e.what();
  }
}

TEST(FloatController, TheTapeIsRecordedOnlyWhenAskedForAndChangesNothing) {
  for (const char* c : {"wmr-ch4-circle-hw", "wmr-ch5-lemniscate-uncertain"}) {
    const CaseRun with = run(c, {"sim.T=1", "sim.mode=sampled"}, true);
    const CaseRun without = run(c, {"sim.T=1", "sim.mode=sampled"}, false);
    ASSERT_TRUE(with.tape) << c;
    EXPECT_FALSE(without.tape) << c;
    EXPECT_EQ(with.result.data, without.result.data) << c;  // bit for bit
  }
}

TEST(FloatController, TheTapeCountsAgainstTheOutputLimit) {
  Scenario sc = load_case("wmr-ch4-circle-hw", {"sim.T=10"});
  const sim::SimConfig cfg = sim_config(sc);
  const double csv = sim::plan_run(cfg, 22).csv_bytes;  // its 22 columns: the limit below lets the CSV through
  sc.limits.max_output_bytes = csv * 1.0001;
  sc.limits.controller_tape = true;
  try {
    run_scenario(sc);
    FAIL() << "the tape should not fit";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--controller-tape: the tape would be 1001 samples x 19 values"),
              std::string::npos)
        << e.what();
  }
  sc.limits.controller_tape = false;
  EXPECT_TRUE(run_scenario(sc).result.ok());
}
