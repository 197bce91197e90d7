// smc tune (docs/synthesis.md): synthesis on the cases, end to end.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_helpers.hpp"

namespace fs = std::filesystem;
using namespace smc_test;

namespace {

nlohmann::json read_json(const fs::path& f) {
  std::ifstream in(f);
  return nlohmann::json::parse(in);
}

/// `smc verify FILE --certify`: the certified verdict of condition `id` ("" if absent).
std::string certified_verdict(const fs::path& yaml, const std::string& id, int budget) {
  const fs::path vj = yaml.parent_path().parent_path() / (yaml.parent_path().filename().string() + "-verify.json");
  const auto v = smc("verify " + yaml.string() + " --certify --budget " + std::to_string(budget) + " --json " + vj.string());
  const auto rep = read_json(vj);
  for (const auto& c : rep["conditions"])
    if (c["id"] == id) return c["certified"]["verdict"].get<std::string>();
  ADD_FAILURE() << "no condition " << id << " in\n" << v.out;
  return "";
}

// Lemma 5.1's (5.18) for the robot's phi of (5.45): sup |d phi_2/d x21| = 1/(3 sqrt(3c)) (docs/cases.md)
const double kK2Analytic = 1.0 / (3.0 * std::sqrt(3.0 * 0.01));

}  // namespace

TEST(Tune, BadRequestsExitTwoAndWriteNothing) {
  const fs::path out = tmpdir("tune-bad");
  const std::string o = " --no-figures --out " + out.string();
  struct Case {
    std::string args, expect;
  } cases[] = {
      {"tune wmr-ch5-lemniscate-nominal --params controller.k2=5:1 --minimize controller.k2 --require '(5.18)'", "lo < hi"},
      {"tune wmr-ch5-lemniscate-nominal --params controller.k2=1:1 --minimize controller.k2 --require '(5.18)'", "lo < hi"},
      {"tune wmr-ch5-lemniscate-nominal --params controller.k2=1:inf --minimize controller.k2 --require '(5.18)'",
       "finite numbers"},
      {"tune wmr-ch5-lemniscate-nominal --params controller.k2=1 --minimize controller.k2 --require '(5.18)'",
       "KEY=lo:hi"},
      {"tune wmr-ch5-lemniscate-nominal --params controller.kk2=1:5 --minimize controller.kk2 --require '(5.18)'",
       "did you mean 'controller.k2'"},
      {"tune wmr-ch5-lemniscate-nominal --params controller.switching=1:5 --maximize '(5.18)'", "is a choice"},
      {"tune cstr --params design.Q1=-1:1 --maximize 'Theorem 6.1'", "(6.15) needs Q_i > 0"},
      {"tune wmr-ch5-lemniscate-nominal --params controller.k2=1:5 --maximize 'Theorem 9.9'", "has no such condition"},
      {"tune wmr-ch5-lemniscate-nominal --params controller.k2=1:5", "give the goal once"},
      {"tune wmr-ch5-lemniscate-nominal --params controller.k2=1:5 --minimize controller.k2", "--require CONDITION"},
      {"tune wmr-ch5-lemniscate-nominal --params controller.k2=1:5 --maximize '(5.18)' --method sdp", "not a matrix inequality"},
      {"tune wmr-ch5-lemniscate-nominal --params controller.k2=1:5 --maximize '(5.18)' --method newton", "--method newton"},
      {"tune wmr-ch5-lemniscate-nominal --params controller.k2=2:5 --maximize controller.k2 --require '(5.18)' "
       "--limit 'max_abs_v<=1'",
       "did you mean 'max_abs_u'"},
      {"tune wmr-ch5-lemniscate-nominal --params controller.k2=2:5 --set controller.k2=3 --maximize '(5.18)'",
       "also a --params range"},
  };
  for (const auto& c : cases) {
    const auto r = smc(c.args + o);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_FALSE(fs::exists(out)) << "bad input must write nothing: " << c.args;
  }
}

// (5.18) at k2 = 1 fails (docs/cases.md); the smallest k2 for which the
// certifier proves it lies just above the analytic 1/(3 sqrt(3c)) = 1.92450.
TEST(Tune, TheSmallestGainOfLemma51IsProvedJustAboveItsAnalyticValue) {
  const fs::path out = tmpdir("tune-k2");
  const auto r = smc("tune wmr-ch5-lemniscate-nominal --params controller.k2=1:5 --minimize controller.k2 "
                     "--require '(5.18)' --certify --budget 2 --no-figures --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto t = read_json(out / "tune.json");
  const double k2 = t["result"]["controller.k2"];
  EXPECT_GT(k2, kK2Analytic) << r.out;        // below it (5.18) fails: no proof can exist
  EXPECT_LT(k2, kK2Analytic * 1.02) << r.out;  // the back-off from the sampled optimum stays close
  EXPECT_EQ(t["certified"], true);
  ASSERT_EQ(t["conditions"].size(), 1u);
  EXPECT_EQ(t["conditions"][0]["certified"], "proved");
  // the tuned scenario gives that design, and its own verify proves (5.18)
  const std::string yaml = slurp(out / "tuned.yaml");
  EXPECT_NE(yaml.find("# smc tune: was 1"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("case: wmr-ch5-lemniscate-nominal-tuned"), std::string::npos);
  EXPECT_EQ(certified_verdict(out / "tuned.yaml", "Lemma 5.1", 30), "proved");
  // the search's history: one row per evaluation, its figure's data
  std::ifstream h(out / "history.csv");
  std::string header;
  std::getline(h, header);
  EXPECT_EQ(header.rfind("evaluation,phase,controller.k2,objective,\"holds: (5.18)\",feasible,note", 0), 0u) << header;
  long rows = 0;
  for (std::string l; std::getline(h, l);) ++rows;
  EXPECT_EQ(rows, t["evaluations"].get<long>());
}

TEST(Tune, AnInfeasibleRequestSaysSoAndExitsOne) {
  const fs::path out = tmpdir("tune-ch7");
  const auto r = smc("tune grf-interconnected3 --params design.beta=0.1:10 --params design.c=0.01:10 "
                     "--maximize 'Theorem 7.1' --no-figures --out " + out.string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("no parameters in the box satisfy Theorem 7.1"), std::string::npos) << r.out;
  // which terms of W stand in the way: the off-diagonal gamma_ij (Lemma 7.1)
  EXPECT_NE(r.out.find("pull it below 0: S(2,3)"), std::string::npos) << r.out;
  const auto t = read_json(out / "tune.json");
  EXPECT_EQ(t["feasible"], false);
  EXPECT_LT(t["objective"].get<double>(), -1.0);
  EXPECT_GT(t["objective"].get<double>(), -1.887);  // better than the printed design, still negative
  EXPECT_FALSE(fs::exists(out / "tuned.yaml"));     // no design to give
}

// Theorem 6.1 of the CSTR fails on C_A <= 200 with the thesis's Q_i = 1
// (docs/verification.md); the SDP on Q_1..Q_3 proves it there.
TEST(Tune, TheSdpCuttingPlanesProveTheorem61WhereTheThesissWeightsFail) {
  const auto before = smc("verify cstr --set domain.CA_max=200 --json " + (tmpdir("cstr-before").parent_path() / "v.json").string());
  EXPECT_EQ(before.code, 1);
  const fs::path out = tmpdir("tune-cstr");
  const auto r = smc("tune cstr --set domain.CA_max=200 --params design.Q1=0.1:10 --params design.Q2=0.1:10 "
                     "--params design.Q3=0.1:10 --maximize 'Theorem 6.1' --method sdp --certify --budget 20 "
                     "--no-figures --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto t = read_json(out / "tune.json");
  EXPECT_EQ(t["conditions"][0]["certified"], "proved");
  EXPECT_GT(t["conditions"][0]["certified_lower"].get<double>(), 0.0);
  EXPECT_GE(t["cuts"].size(), 1u);
  // the tuned file keeps the --set it was tuned with, and its verify proves Theorem 6.1 again
  EXPECT_EQ(certified_verdict(out / "tuned.yaml", "Theorem 6.1", 10), "proved");
}

// A limit on the nominal run binds: the largest k2 whose reaching time is at most 0.33 s.
TEST(Tune, ALimitOnTheRunBinds) {
  const fs::path out = tmpdir("tune-limit");
  const auto r = smc("tune wmr-ch5-lemniscate-nominal --params controller.k2=2:5 --maximize controller.k2 "
                     "--require '(5.18)' --limit 'reaching_time<=0.33' --no-figures --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto t = read_json(out / "tune.json");
  const double k2 = t["result"]["controller.k2"];
  EXPECT_LE(t["limits"]["reaching_time<=0.33"].get<double>(), 0.33);
  EXPECT_GT(k2, 2.0);
  EXPECT_LT(k2, 5.0);  // the limit, not the box, ends it
  // a slightly larger k2 breaks the limit
  const fs::path run = tmpdir("tune-limit-run");
  smc("run wmr-ch5-lemniscate-nominal --no-figures --set controller.k2=" + std::to_string(k2 * 1.01) + " --out " + run.string());
  EXPECT_GT(read_json(run / "metrics.json")["reaching_time"].get<double>(), 0.33);
}

TEST(Tune, AnInterruptedSearchKeepsWhatItFound) {
  const fs::path out = tmpdir("tune-int");
  const fs::path log = out.parent_path() / "tune-int.log";
  const pid_t pid = smc_background("tune ahs-platoon6 --params design.pole1=-5:-0.2 --params design.pole2=-30:-2 "
                                   "--maximize 'Theorem 6.1' --no-figures --out " + out.string(), log);
  std::this_thread::sleep_for(std::chrono::seconds(3));
  ::kill(pid, SIGINT);
  EXPECT_EQ(wait_exit(pid), 130) << slurp(log);
  const auto t = read_json(out / "tune.json");
  EXPECT_EQ(t["interrupted"], true);
  EXPECT_GE(t["evaluations"].get<long>(), 1);
  EXPECT_TRUE(fs::exists(out / "history.csv"));
}
