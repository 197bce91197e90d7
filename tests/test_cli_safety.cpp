// Issue "Nothing a user has is ever lost, and every input gets a clear
// answer": output folder rules, interrupts, size limits, exit codes, the
// numbers that enter, and the report formats.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_helpers.hpp"

using namespace smc_test;

namespace {
const std::string kQuick = " --no-figures --set sim.T=1 ";
}

// ---- 1. output folders are safe ----

TEST(OutputRules, AnExistingFileIsRefusedAndKept) {
  const fs::path d = tmpdir("file");
  fs::create_directories(d);
  const fs::path f = d / "notes.txt";
  std::ofstream(f) << "my notes\n";
  const auto r = smc("run wmr-ch4-circle" + kQuick + "--out " + f.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("an existing file"), std::string::npos) << r.out;
  EXPECT_EQ(slurp(f), "my notes\n");
  EXPECT_EQ(staging_left(d), "");
}

TEST(OutputRules, AFolderOfTheUsersFilesIsRefusedUnlessForced) {
  const fs::path d = tmpdir("userfolder");
  fs::create_directories(d / "figures");
  std::ofstream(d / "thesis-draft.tex") << "precious\n";
  std::ofstream(d / "figures" / "mine.png") << "png\n";
  auto r = smc("run wmr-ch4-circle" + kQuick + "--out " + d.string() + "/");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--force"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("did not write"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d / "trajectory.csv"));
  // --force writes smc's files and keeps every other file
  r = smc("run wmr-ch4-circle --set sim.T=3 --force --out " + d.string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(slurp(d / "thesis-draft.tex"), "precious\n");
  EXPECT_EQ(slurp(d / "figures" / "mine.png"), "png\n");
  EXPECT_TRUE(fs::exists(d / "trajectory.csv"));
  EXPECT_TRUE(fs::exists(d / "figures" / "fig4_11_errors.png"));
  EXPECT_EQ(staging_left(d.parent_path()), "");
}

TEST(OutputRules, SmcsOwnFolderIsReplacedWithoutStaleFiles) {
  const fs::path d = tmpdir("own");
  auto r = smc("run wmr-ch4-circle" + kQuick + "--out " + d.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(d / ".smc-output"));
  std::ofstream(d / "my-notes.txt") << "keep\n";
  // a failing run into the same folder: failure.json replaces metrics.json
  r = smc("run wmr-ch4-circle-hw --set hardware.setpoint_limit=clip --no-figures --out " + d.string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(fs::exists(d / "failure.json"));
  EXPECT_FALSE(fs::exists(d / "metrics.json")) << "a stale metrics.json next to failure.json misleads";
  EXPECT_EQ(slurp(d / "my-notes.txt"), "keep\n");
}

TEST(OutputRules, DefaultFoldersPerCaseAndVerifyReportsSurviveRuns) {
  const fs::path cwd = tmpdir("cwd");
  fs::create_directories(cwd);
  const std::string in = "cd '" + cwd.string() + "' && ";
  auto r = smc("verify wmr-ch4-circle", in);
  EXPECT_EQ(r.code, 1) << r.out;  // (4.7) is not involutive, as the thesis says: a condition that fails
  ASSERT_TRUE(fs::exists(cwd / "out" / "wmr-ch4-circle" / "verify.json")) << r.out;
  r = smc("run wmr-ch4-circle" + kQuick, in);
  EXPECT_EQ(r.code, 0) << r.out;
  r = smc("run double-integrator-bl" + kQuick, in);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(cwd / "out" / "wmr-ch4-circle" / "verify.json")) << "smc run deleted the verify report";
  EXPECT_TRUE(fs::exists(cwd / "out" / "wmr-ch4-circle" / "trajectory.csv"));
  EXPECT_TRUE(fs::exists(cwd / "out" / "double-integrator-bl" / "trajectory.csv"));
  EXPECT_EQ(staging_left(cwd / "out"), "");
}

TEST(OutputRules, VerifyDoesNotReplaceAFileItDidNotWrite) {
  const fs::path d = tmpdir("vjson");
  fs::create_directories(d);
  std::ofstream(d / "report.json") << "{\"mine\": true}\n";
  auto r = smc("verify dc-motor-ch5-constant --json " + (d / "report.json").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(slurp(d / "report.json"), "{\"mine\": true}\n");
  r = smc("verify dc-motor-ch5-constant --force --json " + (d / "report.json").string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(slurp(d / "report.json").find("smc verify"), std::string::npos);
  r = smc("verify dc-motor-ch5-constant --json " + (d / "report.json").string());  // now smc's own: replaced
  EXPECT_EQ(r.code, 0) << r.out;
}

TEST(OutputRules, AnUnwritablePlaceIsFoundBeforeSimulatingAndIsExitThree) {
  // a run that would fail (exit 1) if it were simulated: the I/O error comes first
  auto r = smc("run wmr-ch4-circle-hw --set hardware.setpoint_limit=clip --no-figures --out /dev/null/run");
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_EQ(r.out.find("run failed"), std::string::npos) << r.out;
  r = smc("verify dc-motor-ch5-constant --json /dev/null/v.json");
  EXPECT_EQ(r.code, 3) << r.out;
}

// ---- 2. interrupts keep what was done ----

TEST(Interrupts, SigintStopsTheRunAndKeepsTheTrajectory) {
  for (int sig : {SIGINT, SIGTERM}) {
    const fs::path d = tmpdir(sig == SIGINT ? "int" : "term");
    const fs::path log = d.string() + ".log";
    // about 15 s of work: stopped after the first second
    const pid_t pid = smc_background("run ahs-platoon --vehicles 1000 --no-figures --out " + d.string(), log);
    ASSERT_TRUE(wait_for_text(log, "t = ", 60.0)) << slurp(log);  // the progress line: it is simulating
    ::kill(pid, sig);
    EXPECT_EQ(wait_exit(pid), 130) << slurp(log);
    EXPECT_NE(slurp(log).find("interrupted"), std::string::npos) << slurp(log);
    ASSERT_TRUE(fs::exists(d / "failure.json")) << slurp(log);
    EXPECT_FALSE(fs::exists(d / "metrics.json"));
    const auto f = nlohmann::json::parse(slurp(d / "failure.json"));
    EXPECT_EQ(f["status"], "interrupted");
    EXPECT_NE(f["failure"].get<std::string>().find("interrupted at t = "), std::string::npos);
    EXPECT_GT(f["rows"].get<long>(), 1);
    EXPECT_GT(fs::file_size(d / "trajectory.csv"), 1000u);
    EXPECT_EQ(staging_left(d.parent_path()), "");
  }
}

TEST(Interrupts, ASignalWhileDrawingFiguresLeavesNoStagingFolder) {
  const fs::path d = tmpdir("figint");
  const fs::path slow = d.string() + "-python.sh";
  const fs::path started = d.string() + "-plotter-started";
  fs::remove(started);
  // The fake plotter is started before the simulation (smc run overlaps
  // Python's imports with it) and, like tools/plot_case.py --wait, reads its
  // arguments on stdin up to an empty line: smc writes them only after the run
  // has finished and its data file is written. Only then does it say it is
  // drawing (a file of its own: its stdout goes to the staging folder's
  // .plot.log), and sleeps. So the signal provably arrives while the figures
  // are drawn, not while the case is still simulating (that race failed about
  // 1 run in 3 under ASan when the marker was written at start).
  std::ofstream(slow) << "#!/bin/sh\nwhile IFS= read -r line && [ -n \"$line\" ]; do :; done\n"
                      << "echo plotting > '" << started.string() << "'\nexec sleep 30\n";
  fs::permissions(slow, fs::perms::owner_all);
  const fs::path log = d.string() + ".log";
  const pid_t pid = smc_background("run wmr-ch4-circle --set sim.T=1 --out " + d.string(), log,
                                   "SMC_PYTHON='" + slow.string() + "' ");
  // the signal arrives while the figures are being drawn, not before
  ASSERT_TRUE(wait_for_text(started, "plotting", 120)) << slurp(log);
  ::kill(pid, SIGTERM);
  EXPECT_EQ(wait_exit(pid), 130) << slurp(log);
  EXPECT_EQ(staging_left(d.parent_path()), "");
  EXPECT_TRUE(fs::exists(d / "trajectory.csv")) << slurp(log);
  EXPECT_TRUE(fs::exists(d / "metrics.json"));
  EXPECT_FALSE(fs::exists(d / "figures"));
}

TEST(Interrupts, StaleStagingOfADeadProcessIsRemoved) {
  const fs::path d = tmpdir("stale");
  fs::create_directories(d.parent_path());
  const fs::path stale = d.parent_path() / ".stale.partial-999999999";  // no such process
  fs::create_directories(stale);
  std::ofstream(stale / ".smc-output") << "{}\n";
  const fs::path foreign = d.parent_path() / ".stale.partial-999999998";  // not smc's: kept
  fs::create_directories(foreign);
  const auto r = smc("run wmr-ch4-circle" + kQuick + "--out " + d.string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(foreign));
  fs::remove_all(foreign);
}

// ---- 3. sizes are checked before work ----

TEST(Limits, HugeOutputsAreRefusedWithTheEstimateAndTheKeys) {
  const fs::path d = tmpdir("huge");
  auto r = smc("run wmr-ch4-circle --no-figures --set sim.T=1e9 --out " + d.string());
  EXPECT_EQ(r.code, 2) << r.out;
  for (const char* s : {"rows", "bytes", "sim.output_dt", "sim.T"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
  EXPECT_FALSE(fs::exists(d));
  r = smc("run wmr-ch4-circle --no-figures --set sim.T=2000 --max-output 100M --out " + d.string());
  EXPECT_EQ(r.code, 2) << r.out;
  for (const char* s : {"rows", "columns", "bytes", "sim.output_dt", "sim.T", "--max-output"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
  r = smc("run ahs-platoon --vehicles 100000000 --no-figures --out " + d.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("platoon.vehicles"), std::string::npos) << r.out;
  r = smc("run ahs-platoon --vehicles 5000000 --no-figures --out " + d.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--vehicles"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d));
  EXPECT_EQ(staging_left(d.parent_path()), "");
  r = smc("run wmr-ch4-circle --max-output lots");
  EXPECT_EQ(r.code, 2) << r.out;
}

// ---- 4. every mode a case accepts is real (the hold itself: test_cases) ----

TEST(Modes, AnUnsupportedModeIsRefusedAtLoadTime) {
  // every case takes every solver; a discrete law (the PI (5.63)) runs only sampled
  const fs::path d = tmpdir("cont");
  const auto r = smc("run dc-motor-ch5-sine --no-figures --set sim.mode=continuous --out " + d.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("sim.mode = continuous is not supported by system 'dc-motor-ch5'"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d));
}

TEST(Modes, TheStiffSolverForALargePlatoonIsSizedBeforeAllocating) {
  // 3 million cars: the state and the four sparse banded Jacobian-sized
  // matrices are about 13 GB; refused before any allocation (5000 cars, which
  // the dense Jacobian refused at 7.2 GB, now run: the Jacobian is banded)
  const fs::path d = tmpdir("rbbig");
  const auto r = smc("run ahs-platoon --vehicles 3000000 --no-figures --set sim.solver=rosenbrock4 --out " + d.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("four Jacobian-sized matrices"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d));
}

// ---- 6. exit codes and reports ----

TEST(Reports, VerifyTableHasOneRowPerConditionAndNoNegativeZero) {
  const fs::path d = tmpdir("vt");
  fs::create_directories(d);
  const auto r = smc("verify wmr-ch5-lemniscate-uncertain --json " + (d / "v.json").string());
  EXPECT_EQ(r.code, 1) << r.out;  // (5.18) fails for the thesis's k2 = 1
  for (const char* h : {"condition", "equation", "verdict", "margin", "agrees", "thesis", "smallest margin at", "notes:"})
    EXPECT_NE(r.out.find(h), std::string::npos) << h;
  EXPECT_EQ(r.out.find("..."), std::string::npos) << r.out;  // nothing truncated: long text goes to the notes
  EXPECT_EQ(r.out.find(" -0 "), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("margin -0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("conditions hold"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(slurp(d / "v.json"));
  EXPECT_EQ(j["written_by"], "smc verify");
}

TEST(Reports, TheRunSummarySaysWhetherItSettledAndTheTotalTime) {
  const fs::path d = tmpdir("sum");
  auto r = smc("run ahs-platoon6 --no-figures --out " + d.string());
  EXPECT_EQ(r.code, 0) << r.out;
  for (const char* s : {"final ||x|| = ", "settled", "min spacing margin", "UNSAFE", "in all"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
  r = smc("run wmr-ch4-circle --no-figures --set sim.T=3 --out " + d.string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("final ||x|| = "), std::string::npos) << r.out;
}

// ---- 7. every number is checked where it enters ----

TEST(Numbers, AbsurdValuesAreBadInputNotCrashesOrSilentResults) {
  const fs::path d = tmpdir("nums");
  const std::string o = " --no-figures --out " + d.string();
  struct Case {
    std::string args, expect;
  } cases[] = {
      {"run wmr-ch4-circle --set controller.c1=1e308*pi", "is not a number"},
      {"run wmr-ch4-circle --set sim.T=1e19", "rows"},
      {"run wmr-ch4-circle --set sim.output_dt=1e-12", "sim.output_dt"},
      {"run wmr-ch4-circle --set sim.output_dt=1e-300", "sim.output_dt"},
      {"run double-integrator-ideal --set sim.Ts=1e-12", "sim.Ts"},
      {"run double-integrator-ideal --set sim.Ts=1e-300", "sim.Ts"},
      {"run wmr-ch4-circle --set sim.solver=rk4 --set sim.h=1e-300", "sim.h"},
      {"run ahs-platoon --set platoon.vehicles=1e300", "platoon.vehicles"},
      {"run ahs-platoon --set platoon.vehicles=2.5", "integer"},
      {"verify wmr-ch5-corner-uncertain --set verify.samples=1e300", "verify.samples"},
      {"verify wmr-ch5-corner-uncertain --set verify.samples=4294967296", "verify.samples"},
      {"run ahs-platoon6 --set vehicle.v0=1e18", "not controllable, numerically at the data's scale (Assumption 6.1)"},
  };
  for (const auto& c : cases) {
    const auto r = smc(c.args + (c.args.rfind("run", 0) == 0 ? o : " --json " + (d.string() + ".json")));
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_FALSE(fs::exists(d)) << c.args;
  }
}

TEST(Numbers, ACollapsingStepSizeEndsTheRunWithANamedFailure) {
  const fs::path d = tmpdir("stiff");
  // R = 1e19 makes the current's time constant L/R ~ 1e-22 s: Dopri5's step
  // collapses at once; the progress guard names it (before: 10^8 steps or a hang)
  const auto r = smc("run dc-motor-ch5-constant --no-figures --set motor.R=1e19 --out " + d.string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("solver failure"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("step size collapsed"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(d / "failure.json"));
  EXPECT_TRUE(fs::exists(d / "trajectory.csv"));
  EXPECT_FALSE(fs::exists(d / "metrics.json"));
  EXPECT_EQ(r.out.find("nan"), std::string::npos) << r.out;
}

TEST(Numbers, YamlAliasesAreRefused) {
  const fs::path d = tmpdir("alias");
  fs::create_directories(d);
  const std::string base = slurp(fs::path(SMC_SOURCE_DIR) / "cases" / "wmr-ch4-circle.yaml");
  const fs::path self = d / "self.yaml";
  std::ofstream(self) << base << "a: &a {b: *a}\n";
  auto r = smc("run " + self.string() + " --no-figures --out " + (d / "o").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("alias"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(self.string() + ":"), std::string::npos) << r.out;
  const fs::path bomb = d / "bomb.yaml";
  {
    std::ofstream f(bomb);
    f << "a0: &a0 [x, x, x, x, x, x, x, x, x]\n";
    for (int i = 1; i < 10; ++i)
      f << "a" << i << ": &a" << i << " [*a" << i - 1 << ", *a" << i - 1 << ", *a" << i - 1 << ", *a" << i - 1
        << ", *a" << i - 1 << ", *a" << i - 1 << ", *a" << i - 1 << ", *a" << i - 1 << ", *a" << i - 1 << "]\n";
  }
  r = smc("run " + bomb.string() + " --no-figures --out " + (d / "o").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_FALSE(fs::exists(d / "o"));
}
