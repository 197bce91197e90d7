// The smc command: exit codes, messages, and the files of a run.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_helpers.hpp"

namespace fs = std::filesystem;

using namespace smc_test;

TEST(Cli, ListShowsEveryCaseWithItsSection) {
  const auto r = smc("list");
  EXPECT_EQ(r.code, 0);
  for (const char* c : {"double-integrator-ideal", "double-integrator-bl", "wmr-ch4-circle ", "wmr-ch4-circle-hw"})
    EXPECT_NE(r.out.find(c), std::string::npos) << c;
  EXPECT_NE(r.out.find("thesis 4.4.1"), std::string::npos);
}

TEST(Cli, ParamsListsEveryKeyWithItsValueAndUnit) {
  const auto r = smc("params ahs-platoon6 --set vehicle.m=1400");
  ASSERT_EQ(r.code, 0) << r.out;
  // a line per key: key, the scenario's value, the unit, the meaning
  for (const char* line : {"vehicle.m", "1400", "kg", "mass m_i"}) EXPECT_NE(r.out.find(line), std::string::npos) << line;
  EXPECT_NE(r.out.find("sim.rtol"), std::string::npos);   // a default, shown too
  EXPECT_NE(r.out.find("one of: on | off"), std::string::npos);  // a choice lists its values
  const auto bad = smc("params ahs-platoon6 --set vehicle.m=-1");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("(3.96)"), std::string::npos) << bad.out;
}

TEST(Cli, BadInputExitsWithTwoAndSaysWhatIsWrong) {
  const fs::path out = tmpdir("bad");
  const std::string o = " --no-figures --out " + out.string();
  struct Case {
    std::string args, expect;
  } cases[] = {
      {"run no-such-case", "known cases"},
      {"run wmr-ch4-circle --set controller.c1=0.5", "(4.8)"},
      {"run wmr-ch4-circle --set controller.eta2=-0.1", "(4.14)"},
      {"run double-integrator-ideal --set sim.Ts=0", "sim.Ts = 0 must be > 0"},
      {"run wmr-ch4-circle --set controller.bogus=1", "valid keys"},
      {"run wmr-ch4-circle --set sim.T=ten", "is not a number"},
      {"run missing-file.yaml", "cannot open"},
      {"run wmr-ch4-circle-hw --set sim.mode=continuous", "sim.mode = sampled"},
      {"frobnicate", "A subcommand is required"},
  };
  for (const auto& c : cases) {
    const auto r = smc(c.args + o);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_FALSE(fs::exists(out)) << "bad input must write nothing: " << c.args;
  }
  // a malformed scenario file: file:line:column
  const fs::path yaml = out.parent_path() / "broken.yaml";
  std::ofstream(yaml) << "case: x\nsystem: wmr-ch4\nsim:\n  T: [1, 2\n";
  const auto r = smc("run " + yaml.string() + o);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find(yaml.string() + ":"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("malformed YAML"), std::string::npos) << r.out;
}

TEST(Cli, ARunWritesTheConventionFiles) {
  const fs::path out = tmpdir("ok");
  const auto r = smc("run wmr-ch4-circle --set sim.T=3 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream csv(out / "trajectory.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "t,qx,qy,theta,qrx,qry,thetar,xe,ye,thetae,v,omega,sigma1,sigma2");
  std::size_t rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 3001u);
  nlohmann::json m;
  std::ifstream(out / "metrics.json") >> m;
  for (const char* k : {"case", "wall_seconds", "rhs_evaluations", "steps", "reaching_time",
                        "pos_err_rms_after_2s", "pos_err_max_after_2s", "final_state_norm",
                        "max_abs_u", "in_domain", "parameters"})
    EXPECT_TRUE(m.contains(k)) << k;
  EXPECT_EQ(m["parameters"]["sim.T"].get<double>(), 3.0);
  EXPECT_EQ(m["parameters"]["controller.c1"].get<double>(), 0.6);
  for (const char* f : {"fig4_11_errors.png", "fig4_12_xy.png", "fig4_13_velocities.png"})
    EXPECT_GT(fs::file_size(out / "figures" / f), 10000u) << f;
  // no staging folder left behind
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".ok.partial"), std::string::npos);
}

TEST(Cli, AFailedRunExitsWithOneAndLeavesNoMetrics) {
  const fs::path out = tmpdir("fail");
  const auto r = smc("run wmr-ch4-circle-hw --set hardware.setpoint_limit=clip --no-figures --out " + out.string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("left the domain at t = "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(4.8) x_e > -c1 (1 + y_e^2)"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out / "metrics.json"));
  EXPECT_TRUE(fs::exists(out / "failure.json"));
  nlohmann::json f;
  std::ifstream(out / "failure.json") >> f;
  EXPECT_EQ(f["status"], "left the domain");
  EXPECT_FALSE(f["in_domain"].get<bool>());
}

// An absurd but finite parameter: the reference turns at 1e300 rad/s. The
// run used to crawl (t = 0.000227 s after 60 s); the step budget ends it
// with a verdict, exit 1 and the failure file.
TEST(Cli, ARunThatCannotProgressEndsWithAVerdict) {
  const fs::path out = tmpdir("noprogress");
  const auto r = smc("run wmr-ch4-circle-hw --set reference.omega=-1e300 --set sim.T=0.25 --no-figures --out " +
                     out.string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("no progress"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("steps_per_interval"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(out / "failure.json"));
  nlohmann::json f;
  std::ifstream(out / "failure.json") >> f;
  EXPECT_EQ(f["status"], "solver failure");
}

// smc verify --certify: verdicts proved / refuted with their evidence in the
// report and the JSON; the platoon's spacing (6.61) fails along the run.
TEST(Cli, VerifyCertifyProvesAndRefutesAndThePlatoonSpacingFails) {
  const fs::path out = tmpdir("certify");
  fs::create_directories(out);
  auto r = smc("verify ahs-platoon6 --json " + (out / "p.json").string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("Safety spacing (6.61) along the run"), std::string::npos) << r.out;
  nlohmann::json j;
  std::ifstream(out / "p.json") >> j;
  bool spacing = false;
  for (const auto& c : j["conditions"])
    if (c["id"] == "Safety spacing (6.61) along the run") {
      spacing = true;
      EXPECT_EQ(c["verdict"], "fails");
      EXPECT_NEAR(c["margin"].get<double>(), -0.411, 0.001);
    }
  EXPECT_TRUE(spacing);
  r = smc("verify wmr-ch4-circle --certify --budget 60 --json " + (out / "c.json").string());
  EXPECT_EQ(r.code, 1) << r.out;  // the classical regular form does not exist
  EXPECT_NE(r.out.find("PROVED"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("REFUTED"), std::string::npos) << r.out;
  std::ifstream(out / "c.json") >> j;
  EXPECT_TRUE(j["certified"].get<bool>());
  std::map<std::string, std::string> v;
  for (const auto& c : j["conditions"]) v[c["id"]] = c["certified"]["verdict"];
  EXPECT_EQ(v["Lambda of (4.14)"], "proved");
  EXPECT_EQ(v["Sliding motion (4.11)"], "proved");
  EXPECT_EQ(v["Classical regular form (4.7)"], "refuted");
  for (const auto& c : j["conditions"]) {
    if (c["certified"]["verdict"] != "refuted") continue;
    EXPECT_LE(c["certified"]["counterexample_margin"][1].get<double>(), 0.0) << c.dump();  // certain
  }
  r = smc("verify cstr --certify --budget 0 --json " + (out / "b.json").string());
  EXPECT_EQ(r.code, 2) << r.out;  // --budget must be positive
}

TEST(Cli, VerifyPrintsEachConditionAndWritesJson) {
  const fs::path out = tmpdir("verify");
  fs::create_directories(out);
  const fs::path js = out / "v.json";
  auto r = smc("verify wmr-ch5-corner-uncertain --json " + js.string());
  EXPECT_EQ(r.code, 1) << r.out;  // Lemma 5.1's (5.18) fails for the thesis's k2 = 1
  for (const char* s : {"Definition 5.1", "(5.11)", "Lemma 5.1", "(5.18)", "Assumption 5.2", "Theorem 5.1", "(5.25)",
                        "smallest margin at", "DISAGREE", "Classical regular form"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
  nlohmann::json j;
  std::ifstream(js) >> j;
  EXPECT_EQ(j["case"], "wmr-ch5-corner-uncertain");
  EXPECT_GE(j["conditions"].size(), 6u);
  for (const auto& c : j["conditions"]) {
    EXPECT_TRUE(c.contains("verdict"));
    EXPECT_TRUE(c.contains("worst_point"));
    EXPECT_TRUE(c.contains("equation"));
  }
  r = smc("verify dc-motor-ch5-constant --json " + (out / "m.json").string());
  EXPECT_EQ(r.code, 0) << r.out;
  r = smc("verify double-integrator-bl --json " + (out / "d.json").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("no design checks"), std::string::npos);
  EXPECT_FALSE(fs::exists(out / "d.json"));
  r = smc("verify wmr-ch5-corner-uncertain --set controller.c=-1 --json " + (out / "e.json").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("(5.45)"), std::string::npos) << r.out;
}

TEST(Cli, Chapter6FiguresAreDeclaredAndDrawnPerRecordedVehicle) {
  // the platoon declares its figures once with "{i}" families; the plotter
  // draws one line a recorded vehicle (two here) and no per-case code
  const fs::path out = tmpdir("platoonfigs");
  auto r = smc("run ahs-platoon --set platoon.vehicles=3 --set platoon.record_vehicles=2 --set sim.T=2 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* f : {"fig6_3_states.png", "fig6_4_velocities.png", "fig6_5_forces.png", "fig6_6_gaps.png", "fig6_7_inputs.png"})
    EXPECT_GT(fs::file_size(out / "figures" / f), 10000u) << f;
  std::ifstream in(out / "metrics.json");
  const std::string m((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(m.find("\"gap{i}\""), std::string::npos);
  std::ifstream py(std::string(SMC_SOURCE_DIR) + "/tools/plot_case.py");
  const std::string script((std::istreambuf_iterator<char>(py)), std::istreambuf_iterator<char>());
  EXPECT_EQ(script.find("def platoon"), std::string::npos);  // the generic path draws it
  EXPECT_EQ(script.find("def cstr"), std::string::npos);
  const fs::path c = tmpdir("cstrfigs");
  r = smc("run cstr --set sim.T=0.05 --out " + c.string());
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* f : {"fig6_1_states.png", "fig6_2_inputs.png", "cstr_phase.png"}) EXPECT_GT(fs::file_size(c / "figures" / f), 10000u) << f;
}

TEST(Cli, EveryCaseDeclaresItsThesisFiguresAndTheGenericPlotterDrawsThem) {
  // chapters 3-5 too: the figure numbers follow the scenario (the reference
  // curve, the set-point kind); the plotter has no per-case function left
  const std::vector<std::pair<std::string, std::vector<std::string>>> want = {
      {"double-integrator-bl", {"fig3_5_time.png", "fig3_6_phase.png"}},
      {"wmr-ch4-circle-hw", {"fig4_11_errors.png", "fig4_12_xy.png", "fig4_13_velocities.png", "ch4_phase.png"}},
      {"wmr-ch5-lemniscate-nominal", {"fig5_1_xy.png", "fig5_2_errors.png", "fig5_3_controls.png", "ch5_phase.png"}},
      {"wmr-ch5-corner-uncertain",
       {"fig5_4_xy.png", "fig5_5_errors.png", "fig5_6_controls.png", "fig5_12_xy.png", "fig5_13_errors.png",
        "fig5_14_controls.png", "ch5_phase.png"}},
      {"wmr-ch5-experiment-nominal", {"fig5_9_xy.png", "fig5_10_errors.png", "fig5_11_controls.png", "ch5_phase.png"}},
      {"dc-motor-ch5-sine", {"fig5_8_motor_sine.png", "motor_phase_sine.png"}},
  };
  for (const auto& [name, files] : want) {
    const fs::path out = tmpdir("figs-" + name);
    const auto r = smc("run " + name + " --set sim.T=2 --out " + out.string());
    ASSERT_EQ(r.code, 0) << name << ": " << r.out;
    std::size_t n = 0;
    // sigma.png: the plotter's figure of the sliding functions, for a case whose figures draw none
    for (const auto& e : fs::directory_iterator(out / "figures"))
      n += e.path().extension() == ".png" && e.path().filename() != "sigma.png";
    EXPECT_EQ(n, files.size()) << name;
    if (name.starts_with("wmr-ch5")) EXPECT_TRUE(fs::exists(out / "figures" / "sigma.png")) << name;
    for (const auto& f : files) {
      ASSERT_TRUE(fs::exists(out / "figures" / f)) << name << ": " << f;
      EXPECT_GT(fs::file_size(out / "figures" / f), 10000u) << name << ": " << f;
    }
  }
  std::ifstream py(std::string(SMC_SOURCE_DIR) + "/tools/plot_case.py");
  const std::string script((std::istreambuf_iterator<char>(py)), std::istreambuf_iterator<char>());
  for (const char* f : {"def wmr", "def dc_motor", "def double_integrator", "PLOTS", "def xy_figure"})
    EXPECT_EQ(script.find(f), std::string::npos) << f;
}

TEST(Cli, TheExampleSystemRunsWithDeclaredFiguresAndVerifies) {
  const fs::path out = tmpdir("cartpole");
  auto r = smc("run cart-pole --set sim.T=3 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* f : {"cart_pole_states.png", "cart_pole_sliding.png"})
    EXPECT_GT(fs::file_size(out / "figures" / f), 10000u) << f;  // drawn by the generic plotter
  r = smc("verify cart-pole --json " + (out / "verify.json").string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("Sliding motion"), std::string::npos) << r.out;
  r = smc("list");
  EXPECT_NE(r.out.find("cart-pole"), std::string::npos) << r.out;
}

// smc export (docs/firmware.md): a project with the case's parameters exactly
// as the host holds them; bad input exits 2 and writes nothing; an existing
// folder is never replaced. (The exported project is built and run in QEMU
// by the firmware_* tests.)
TEST(Cli, ExportWritesAFirmwareProjectWithTheCasesParameters) {
  const fs::path out = tmpdir("export") / "fw";
  const auto r = smc("export wmr-ch4-circle-hw --target cortex-m3 --set controller.eta1=1.25 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* f : {"CMakeLists.txt", "cortex-m3/arm-none-eabi.cmake", "cortex-m3/lm3s6965.ld",
                        "cortex-m3/startup.cpp", "src/main.cpp", "src/hooks_board.cpp", "src/hooks_replay.cpp",
                        "laws/wmr_ch4_drive.hpp", "include/smc/control/wmr_ch4_drive.hpp",
                        "include/smc/core/portable_math.hpp", "smc_case.hpp", "README.md"})
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  std::ifstream h(out / "smc_case.hpp");
  std::stringstream ss;
  ss << h.rdbuf();
  const std::string text = ss.str();
  EXPECT_NE(text.find("inline constexpr double eta1 = 1.25;"), std::string::npos) << text;
  EXPECT_NE(text.find("inline constexpr double c1 = 0.59999999999999998;"), std::string::npos) << text;
  EXPECT_NE(text.find("smc::SwitchingKind::ElementwiseBoundaryLayer"), std::string::npos) << text;
  EXPECT_NE(text.find("#include \"laws/wmr_ch4_drive.hpp\""), std::string::npos) << text;
  // the folder now exists: a second export refuses and leaves it as it is
  std::ofstream(out / "src" / "hooks_board.cpp") << "// my board\n";
  const auto again = smc("export wmr-ch4-circle-hw --out " + out.string());
  EXPECT_EQ(again.code, 2) << again.out;
  EXPECT_NE(again.out.find("never replaces files"), std::string::npos) << again.out;
  std::ifstream mine(out / "src" / "hooks_board.cpp");
  std::string line;
  std::getline(mine, line);
  EXPECT_EQ(line, "// my board");
}

// A decentralised law records one tape per subsystem, and export writes one
// project whose images are built per subsystem.
TEST(Cli, ADecentralisedLawRecordsOneTapePerSubsystem) {
  const fs::path out = tmpdir("tapes-ch7");
  auto r = smc("run grf-interconnected3 --set sim.mode=sampled --set sim.T=0.1 --controller-tape --no-figures --out " +
               out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  for (int i = 1; i <= 3; ++i) {
    const fs::path f = out / ("controller_tape_" + std::to_string(i) + ".bin");
    ASSERT_TRUE(fs::exists(f)) << f;
    std::ifstream in(f, std::ios::binary);
    char head[32] = {};
    in.read(head, sizeof head);
    EXPECT_EQ(std::string(head, 8), "SMCTAPE1");
    EXPECT_EQ(std::string(head + 8), "ch7-grf-s" + std::to_string(i));  // each image checks it replays its own
  }
  EXPECT_FALSE(fs::exists(out / "controller_tape.bin"));
  EXPECT_NE(r.out.find("controller_tape_3.bin"), std::string::npos) << r.out;
  const fs::path fw = tmpdir("export-ch7") / "fw";
  r = smc("export ahs-platoon6 --set controller.eps=0.05 --out " + fw.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("one image per subsystem"), std::string::npos) << r.out;
  std::ifstream h(fw / "smc_case.hpp");
  const std::string text((std::istreambuf_iterator<char>(h)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("kSubsystems = 6"), std::string::npos) << text;
  EXPECT_NE(text.find("eps = 0.050000000000000003"), std::string::npos) << text;
  EXPECT_NE(text.find("#include \"laws/platoon.hpp\""), std::string::npos) << text;
  // the project's README: a build per image, and the host run with the values the firmware holds
  std::ifstream rd(fw / "README.md");
  const std::string readme((std::istreambuf_iterator<char>(rd)), std::istreambuf_iterator<char>());
  EXPECT_NE(readme.find("-DSMC_SUBSYSTEM=$i"), std::string::npos) << readme;
  EXPECT_NE(readme.find("smc run ahs-platoon6 --set controller.eps=0.05 --set sim.mode=sampled"), std::string::npos)
      << readme;
}

TEST(Cli, ExportAndControllerTapeRefuseWhatTheyCannotDo) {
  const fs::path base = tmpdir("export-bad");
  struct Case {
    std::string args, expect;
  } cases[] = {
      {"export dc-motor-ch5-constant --out " + (base / "a").string(), "this case's law is not exported yet"},
      {"export wmr-ch4-circle-hw --target cortex-m4 --out " + (base / "b").string(), "the only target is cortex-m3"},
      {"run wmr-ch5-lemniscate-uncertain --controller-tape --no-figures --out " + (base / "c").string(),
       "records no controller tape"},
  };
  for (const auto& c : cases) {
    const auto r = smc(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << c.args << "\n" << r.out;
  }
  EXPECT_FALSE(fs::exists(base / "a"));
  EXPECT_FALSE(fs::exists(base / "b"));
  EXPECT_FALSE(fs::exists(base / "c" / "trajectory.csv"));
}

// ---- the rough edges a new user meets (issue: a user's own system) ----

TEST(Cli, VersionAndSummaryInTheCasesUnits) {
  const auto v = smc("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_EQ(v.out.rfind("smc ", 0), 0u) << v.out;
  const fs::path out = tmpdir("units");
  // the CSTR's time is in hours; its inputs are heat rates
  const auto c = smc("run cstr --no-figures --out " + (out / "cstr").string());
  ASSERT_EQ(c.code, 0) << c.out;
  EXPECT_NE(c.out.find("reached the surface at t = 0.019 h;"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("settled (2%) at 0.021 h;"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("max |u| "), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("kJ/h"), std::string::npos) << c.out;
  // inputs of different units (the robot's v and omega): each with its own
  const auto w = smc("run wmr-ch5-lemniscate-nominal --set sim.T=2 --no-figures --out " + (out / "wmr").string());
  ASSERT_EQ(w.code, 0) << w.out;
  EXPECT_NE(w.out.find("|v| "), std::string::npos) << w.out;
  EXPECT_NE(w.out.find(" m/s"), std::string::npos) << w.out;
  EXPECT_NE(w.out.find(" rad/s"), std::string::npos) << w.out;
  const auto m = nlohmann::json::parse(slurp(out / "cstr" / "metrics.json"));
  EXPECT_EQ(m["time_unit"], "h");
}

TEST(Cli, AMistypedCaseOrKeyGetsASuggestion) {
  const fs::path out = tmpdir("typo");
  const std::string o = " --no-figures --out " + out.string();
  const auto c = smc("run cstrr" + o);
  EXPECT_EQ(c.code, 2);
  EXPECT_NE(c.out.find("unknown case 'cstrr' (did you mean 'cstr'?)"), std::string::npos) << c.out;
  const auto k = smc("run cart-pole --set controller.epsilon=0.1" + o);
  EXPECT_EQ(k.code, 2);
  EXPECT_NE(k.out.find("unknown key 'controller.epsilon' for system 'cart-pole' (did you mean 'controller.eps'?)"),
            std::string::npos)
      << k.out;
  // --set KEY VALUE: the shell split it; the message shows key=value
  const auto s = smc("run cart-pole --set sim.T 5" + o);
  EXPECT_EQ(s.code, 2);
  EXPECT_NE(s.out.find("--set sim.T: expected key=value as one word, e.g. --set sim.T=5"), std::string::npos) << s.out;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Cli, StrictExitsOneWhenTheRunBreaksADeclaredCondition) {
  const fs::path out = tmpdir("strict");
  // the six-car platoon's spacing (6.61) goes negative (min margin -0.411 m)
  const auto plain = smc("run ahs-platoon6 --no-figures --out " + (out / "plain").string());
  EXPECT_EQ(plain.code, 0) << plain.out;
  EXPECT_NE(plain.out.find("smc: warning: safe spacing"), std::string::npos) << plain.out;
  const auto m = nlohmann::json::parse(slurp(out / "plain" / "metrics.json"));
  ASSERT_EQ(m["violations"].size(), 1u) << m["violations"].dump();
  EXPECT_EQ(m["violations"][0]["condition"], "safe spacing (6.61)");
  EXPECT_GT(m["violations"][0]["t"].get<double>(), 0.0);
  const auto strict = smc("run ahs-platoon6 --strict --no-figures --out " + (out / "strict").string());
  EXPECT_EQ(strict.code, 1) << strict.out;
  EXPECT_NE(strict.out.find("--strict: the run breaks 1 condition"), std::string::npos) << strict.out;
  EXPECT_TRUE(fs::exists(out / "strict" / "metrics.json"));  // the run's files are kept
  // ch8-platoon3 does not settle within 2 % by the end
  const auto ch8 = smc("run ch8-platoon3 --strict --no-figures --out " + (out / "ch8").string());
  EXPECT_EQ(ch8.code, 1) << ch8.out;
  EXPECT_NE(ch8.out.find("NOT settled"), std::string::npos) << ch8.out;
  // a case that meets its conditions: an empty list, exit 0
  const auto ok = smc("run cart-pole --strict --no-figures --out " + (out / "ok").string());
  EXPECT_EQ(ok.code, 0) << ok.out;
  EXPECT_TRUE(nlohmann::json::parse(slurp(out / "ok" / "metrics.json"))["violations"].empty());
}

TEST(Cli, CompareShowsTheParametersThatDifferAndOverlaysTheFigures) {
  const fs::path out = tmpdir("compare");
  ASSERT_EQ(smc("run cart-pole --out " + (out / "a").string()).code, 0);
  ASSERT_EQ(smc("run cart-pole --set controller.eta=4 --no-figures --out " + (out / "b").string()).code, 0);
  const auto c = smc("compare " + (out / "a").string() + " " + (out / "b").string() + " --out " +
                     (out / "ab").string());
  ASSERT_EQ(c.code, 0) << c.out;
  EXPECT_NE(c.out.find("controller.eta"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("reaching_time"), std::string::npos) << c.out;
  const auto j = nlohmann::json::parse(slurp(out / "ab" / "compare.json"));
  EXPECT_EQ(j["parameters_differ"]["controller.eta"][0], 2.0);
  EXPECT_EQ(j["parameters_differ"]["controller.eta"][1], 4.0);
  EXPECT_GT(j["metrics"]["reaching_time"][0].get<double>(), j["metrics"]["reaching_time"][1].get<double>());
  EXPECT_TRUE(fs::exists(out / "ab" / "figures" / "cart_pole_states.png"));
  // not a run folder: exit 2, nothing written
  const auto bad = smc("compare " + out.string() + " " + (out / "b").string() + " --out " + (out / "x").string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("not a folder smc run wrote"), std::string::npos) << bad.out;
  EXPECT_FALSE(fs::exists(out / "x"));
  // never into a run folder: RUN1's own files stay
  const std::string before = slurp(out / "a" / "metrics.json");
  const auto into = smc("compare " + (out / "a").string() + " " + (out / "b").string() + " --out " + (out / "a").string());
  EXPECT_EQ(into.code, 2) << into.out;
  EXPECT_NE(into.out.find("a run folder"), std::string::npos) << into.out;
  EXPECT_EQ(slurp(out / "a" / "metrics.json"), before);
  // a trailing slash still names the default folder after both runs
  const auto slash = smc("compare " + (out / "a").string() + "/ " + (out / "b").string() + "/ --no-figures",
                         "cd " + out.string() + " && ");
  EXPECT_EQ(slash.code, 0) << slash.out;
  EXPECT_TRUE(fs::exists(out / "out" / "compare-a-b" / "compare.json")) << slash.out;
}
