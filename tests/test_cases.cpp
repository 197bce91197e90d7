// The shipped case files, run end to end, checked against what the theory promises.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <utility>

#include "loop_checks.hpp"
#include "registry.hpp"
#include "run_folder.hpp"
#include "verify_report.hpp"
#include "wmr_ch4_loop.hpp"

using namespace smc;
using namespace smc::cases;

namespace {

CaseRun run_case(const std::string& name, const std::vector<std::string>& sets = {}) {
  return run_scenario(load_case(name, sets));
}

double value_at(const sim::SimResult& r, const std::string& col, double t) {
  const std::size_t c = r.column(col);
  for (std::size_t i = 0; i < r.rows; ++i)
    if (std::abs(r.at(i, 0) - t) < 1e-9) return r.at(i, c);
  ADD_FAILURE() << "no grid point at t = " << t;
  return NAN;
}

double pos_err_at(const sim::SimResult& r, double t) {
  return std::hypot(value_at(r, "qrx", t) - value_at(r, "qx", t), value_at(r, "qry", t) - value_at(r, "qy", t));
}

}  // namespace

TEST(DoubleIntegratorIdeal, ReachesAtSigma0OverRhoWithinTs) {
  // sigma' = -rho sign(sigma): the surface is reached at |sigma(0)|/rho = 1 s.
  // The case's output grid is Ts, so the reaching time is resolved to one sample.
  const auto run = run_case("double-integrator-ideal", {"sim.T=3"});
  ASSERT_TRUE(run.result.ok());
  ASSERT_TRUE(run.result.reaching_time.has_value());
  const double bound = run.metrics["reaching_bound"].get<double>();
  EXPECT_DOUBLE_EQ(bound, 1.0);
  EXPECT_NEAR(*run.result.reaching_time, bound, 1e-4 + 1e-12);
  // after reaching, |sigma| stays within the chattering band rho*Ts (one sample of drift)
  const auto& r = run.result;
  const std::size_t cs = r.column("sigma");
  for (std::size_t i = 0; i < r.rows; ++i)
    if (r.at(i, 0) > *r.reaching_time + 1e-9) {
      EXPECT_LE(std::abs(r.at(i, cs)), 1e-4 * (1 + 1e-6));
    }
}

TEST(DoubleIntegratorBoundaryLayer, ReachingTimeMatchesTheClosedForm) {
  // sigma' = -rho sigma/(|sigma|+eps): t(eps) = (sigma0 - eps + eps ln(sigma0/eps))/rho
  for (const char* eps : {"0.01", "0.05"}) {
    const auto run = run_case("double-integrator-bl", {std::string("controller.eps=") + eps, "sim.T=3"});
    ASSERT_TRUE(run.result.ok());
    const double e = std::stod(eps);
    const double theory = (1.0 - e + e * std::log(1.0 / e)) / 1.0;
    EXPECT_NEAR(run.metrics["reaching_time_theory"].get<double>(), theory, 1e-12);
    ASSERT_TRUE(run.result.reaching_time.has_value());
    // the reaching time is the first 1 ms grid point at or after the exact time
    EXPECT_GE(*run.result.reaching_time, theory - 1e-9);
    EXPECT_LT(*run.result.reaching_time, theory + 1e-3 + 1e-9);
  }
}

TEST(DoubleIntegratorBoundaryLayer, SlidesOnTheLineAfterReaching) {
  const auto run = run_case("double-integrator-bl");
  const auto& r = run.result;
  // inside the layer the motion is x1' ~ -c x1: x decays to 0
  EXPECT_LT(run.metrics["final_state_norm"].get<double>(), 1e-3);
  EXPECT_LE(run.metrics["max_abs_u"].get<double>(), 1.0 + 1e-12);  // |u| <= c|x2| + rho = 1 here
  EXPECT_EQ(r.rows, 10001u);
}

TEST(DoubleIntegratorBoundaryLayer, TheStiffSolverGivesTheSameRunWithinTheTolerances) {
  // rosenbrock4 through sim::FeedbackLoop's autodiff Jacobian; after reaching,
  // sigma sits at exactly 0, where the unit-vector layer's Jacobian is I/eps
  smc_test::expect_stiff_solver_agrees("double-integrator-bl", {}, {"x1", "x2", "sigma"}, 1e-6, 0.0);  // rtol 1e-9, |x| <= 1
}

// The sampled PI loop certified through an enclosure of exp([A B; 0 0] Ts):
// proved with the case's gains, refuted (the inertia theorem) with Kp = 50,
// where the sampled spectral radius is above 1 too.
TEST(DcMotor, TheSampledLoopIsCertifiedStableAndAnUnstableGainIsRefuted) {
  for (const auto& [kp, want] : {std::pair{"2.0", design::Certified::Proved}, std::pair{"50", design::Certified::Refuted}}) {
    VerifyReport rep = verify_scenario(load_case("dc-motor-ch5-constant", {std::string("pi.Kp=") + kp}));
    certify_report(rep, 10.0, 2);
    const ConditionReport* c = rep.find("Sampled PI speed loop");
    ASSERT_NE(c, nullptr);
    EXPECT_EQ(c->certified.verdict, want) << kp << ": " << c->certified.how;
    EXPECT_EQ(c->verdict, want == design::Certified::Proved ? design::Verdict::Holds : design::Verdict::Fails) << kp;
    // the certified enclosure of 1 - rho holds the double value (eigenvalues of the double map)
    const Interval e = c->spec->enclose(design::IVec(0));
    EXPECT_LE(e.lo, c->margin) << kp;
    EXPECT_GE(e.hi, c->margin) << kp;
    EXPECT_TRUE(want == design::Certified::Proved ? e.lo > 0.0 : e.hi < 0.0) << kp << ": [" << e.lo << ", " << e.hi << "]";
  }
}

TEST(DcMotor, TheStiffSolverGivesTheSameSampledRunWithinTheTolerances) {
  // (5.62) has poles near -12 and -432 1/s: Rosenbrock4 with the plant's
  // autodiff Jacobian, the PI (5.63) held between samples
  const CaseRun a = run_case("dc-motor-ch5-sine");
  const CaseRun b = smc_test::expect_stiff_solver_agrees("dc-motor-ch5-sine", {}, {"w_m", "i_m", "u_v"}, 1e-6, 0.0);  // measured 1.5e-9
  EXPECT_NEAR(a.metrics["error_rms_after_1s"].get<double>(), b.metrics["error_rms_after_1s"].get<double>(), 1e-6);
}

TEST(WmrCh4Circle, SlidingVariablesFollowTheDecoupledReachingLaw) {
  // (4.16) with the element-wise boundary layer: sigma_i' = -eta_i sigma_i/(|sigma_i|+delta_i),
  // whose implicit solution is |sigma_i| + delta_i ln|sigma_i| + eta_i t = const.
  const auto run = run_case("wmr-ch4-circle");
  const auto& r = run.result;
  ASSERT_TRUE(r.ok()) << r.message;
  const double eta[2] = {1.2, 0.1}, delta[2] = {0.05, 0.01};
  for (int i = 0; i < 2; ++i) {
    const std::size_t c = r.column(i == 0 ? "sigma1" : "sigma2");
    const double s0 = std::abs(r.at(0, c));
    const double k0 = s0 + delta[i] * std::log(s0);
    int checked = 0;
    for (std::size_t j = 0; j < r.rows; ++j) {
      const double s = std::abs(r.at(j, c));
      if (s < 1e-4) break;
      EXPECT_GT(r.at(j, c) * r.at(0, c), 0.0);  // no sign change while approaching
      const double resid = s + delta[i] * std::log(s) + eta[i] * r.at(j, 0) - k0;
      // the residual in units of sigma: d(resid)/ds = 1 + delta/s
      EXPECT_LT(std::abs(resid) / (1.0 + delta[i] / s), 1e-7) << "sigma" << i + 1 << " t=" << r.at(j, 0);
      ++checked;
    }
    EXPECT_GT(checked, 500);
  }
}

TEST(WmrCh4Circle, PositionErrorDecaysOnTheSurface) {
  const auto run = run_case("wmr-ch4-circle");
  const auto& r = run.result;
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LT(pos_err_at(r, 10.0), 2e-3);
  EXPECT_LT(pos_err_at(r, 20.0), 1e-4);
  EXPECT_TRUE(run.metrics["in_domain"].get<bool>());
  ASSERT_TRUE(r.reaching_time.has_value());
}

TEST(WmrCh4CircleHw, StaysInOmegaAndTracks) {
  const auto run = run_case("wmr-ch4-circle-hw");
  const auto& r = run.result;
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(run.metrics["in_domain"].get<bool>());
  EXPECT_EQ(r.samples, 2000);
  EXPECT_LT(pos_err_at(r, 20.0), 5e-3);
  ASSERT_TRUE(r.reaching_time.has_value());
  // the PI never asks for more than the supply, and the motors stay within the limit
  EXPECT_LE(run.metrics["max_abs_voltage"].get<double>(), 8.7 + 1e-12);
  EXPECT_LE(run.metrics["max_abs_wheel_speed_revs"].get<double>(), 2.175 * (1 + 1e-6));
  // the limited set-points keep the commanded curvature omega/v
  const std::size_t cR = r.column("wR_set"), cL = r.column("wL_set"), cv = r.column("v"), cw = r.column("omega");
  for (std::size_t i = 0; i < r.rows; i += 97) {
    const double v = 0.5 * 0.0315 * 2 * M_PI * (r.at(i, cR) + r.at(i, cL));
    const double w = 0.0315 / 0.09 * 2 * M_PI * (r.at(i, cR) - r.at(i, cL));
    EXPECT_NEAR(w * r.at(i, cv), v * r.at(i, cw), 1e-9);
  }
}

TEST(WmrCh4CircleHw, PlainClipLeavesOmegaAndIsReported) {
  for (const char* lim : {"clip", "none"}) {
    const auto run = run_case("wmr-ch4-circle-hw", {std::string("hardware.setpoint_limit=") + lim});
    const auto& r = run.result;
    EXPECT_EQ(r.reason, sim::StopReason::LeftDomain) << lim;
    EXPECT_NE(r.message.find("(4.8)"), std::string::npos) << r.message;
    EXPECT_GT(r.stop_time, 0.5);
    EXPECT_LT(r.stop_time, 20.0);
    EXPECT_FALSE(run.metrics["in_domain"].get<bool>());
  }
}

TEST(WmrCh4Circle, SampledAtHundredHertzStillTracks) {
  // the kinematic loop with a zero-order hold at 100 Hz: same law, still in Omega
  const auto run = run_case("wmr-ch4-circle", {"sim.mode=sampled", "sim.Ts=0.01"});
  ASSERT_TRUE(run.result.ok()) << run.result.message;
  EXPECT_LT(pos_err_at(run.result, 20.0), 1e-3);
}

TEST(WmrCh4Circle, NegativeReferenceSpeedUsesTheMirroredSurface) {
  // v_r < 0: sliding function (4.18) and the mirrored domain; driving backwards round the circle
  const auto run = run_case("wmr-ch4-circle", {"reference.v=-0.25", "robot.x0=0.2", "robot.y0=0.1"});
  ASSERT_TRUE(run.result.ok()) << run.result.message;
  EXPECT_LT(pos_err_at(run.result, 20.0), 1e-3);
}

// Sampled-data mode holds the control (zero-order hold) for every case that
// accepts it: the recorded control is constant on each [k Ts, (k+1) Ts).
namespace {
void expect_piecewise_constant(const smc::sim::SimResult& r, const std::string& col, double Ts) {
  const auto t = smc::sim::column_values(r, "t");
  const auto u = smc::sim::column_values(r, col);
  long changes_inside = 0, changes_at_samples = 0;
  for (std::size_t i = 1; i < t.size(); ++i) {
    const long k0 = static_cast<long>(std::floor(t[i - 1] / Ts + 1e-9)), k1 = static_cast<long>(std::floor(t[i] / Ts + 1e-9));
    if (u[i] != u[i - 1]) (k0 == k1 ? changes_inside : changes_at_samples)++;
  }
  EXPECT_EQ(changes_inside, 0) << col;
  EXPECT_GT(changes_at_samples, 5) << col;
}
}  // namespace

TEST(SampledMode, CstrHoldsTheHeatInputs) {
  const auto run = run_case("cstr", {"sim.mode=sampled", "sim.Ts=0.002", "sim.output_dt=0.0005", "sim.T=0.05"});
  ASSERT_TRUE(run.result.ok()) << run.result.message;
  for (const char* c : {"Q1", "Q2", "Q3"}) expect_piecewise_constant(run.result, c, 0.002);
}

TEST(SampledMode, PlatoonHoldsTheEngineInputs) {
  const auto run = run_case("ahs-platoon6", {"sim.mode=sampled", "sim.Ts=0.01", "sim.output_dt=0.001", "sim.T=1"});
  ASSERT_TRUE(run.result.ok()) << run.result.message;
  for (const char* c : {"u1", "u6"}) expect_piecewise_constant(run.result, c, 0.01);
}

// ---- the example system of docs/adding-a-system.md (not in the thesis) ----

TEST(CartPole, IdealLawReachesWithinSigma0OverEtaUnderTheBoundedUncertainty) {
  // the ideal law chatters: sampled at 1 kHz (a continuous Dopri5 run would crawl through the chattering)
  const CaseRun run =
      run_case("cart-pole", {"controller.switching=unit-vector", "sim.mode=sampled", "sim.Ts=1e-3", "sim.T=1"});
  ASSERT_TRUE(run.result.ok()) << run.result.message;
  ASSERT_TRUE(run.result.reaching_time.has_value());
  const double bound = run.metrics["reaching_bound"].get<double>();
  EXPECT_GT(bound, 0.0);
  EXPECT_LE(*run.result.reaching_time, bound + 1e-3);  // (5.32): ||sigma(0)||/eta, one sample of slack
  // the realisations stay inside their bounds
  const auto& r = run.result;
  for (std::size_t i = 0; i < r.rows; ++i) EXPECT_LE(std::abs(r.at(i, r.column("Phi"))), r.at(i, r.column("mu")));
}

TEST(CartPole, BoundaryLayerRunBalancesThePendulumAndReturnsTheCart) {
  const CaseRun run = run_case("cart-pole");
  ASSERT_TRUE(run.result.ok()) << run.result.message;
  EXPECT_TRUE(run.metrics["in_domain"].get<bool>());
  const auto& r = run.result;
  const std::size_t last = r.rows - 1;
  EXPECT_LT(std::abs(r.at(last, r.column("theta"))), 0.01);
  EXPECT_LT(std::abs(r.at(last, r.column("p"))), 0.1);
  EXPECT_LT(run.metrics["max_abs_theta"].get<double>(), 0.6);
  // the figures are declared by the case, for the generic plotter
  ASSERT_TRUE(run.metrics.contains("figures"));
  EXPECT_EQ(run.metrics["figures"].size(), 3u);  // states, sliding, phase portrait
  // leaving the domain is a named event
  const CaseRun out = run_case("cart-pole", {"initial.theta=0.4", "initial.theta_dot=3"});  // falling too fast
  EXPECT_EQ(out.result.reason, sim::StopReason::LeftDomain) << out.result.message;
  EXPECT_NE(out.result.message.find("domain.theta_max"), std::string::npos) << out.result.message;
}

TEST(CartPole, VerifyHoldsOnItsDomainAndFindsWhereTheLinearDesignStops) {
  const VerifyReport rep = verify_scenario(load_case("cart-pole", {}));
  for (const char* id : {"Definition 5.1", "Assumption 5.2", "Reaching (5.32)", "Sliding motion"}) {
    const ConditionReport* c = rep.find(id);
    ASSERT_NE(c, nullptr) << id;
    EXPECT_EQ(c->verdict, design::Verdict::Holds) << id << " margin " << c->margin;
  }
  // the quadratic V of the linear design certifies only a small region: |theta| < 0.1 already fails
  const VerifyReport big = verify_scenario(load_case("cart-pole", {"verify.theta_max=0.1", "verify.p_max=0.5", "verify.w_max=0.2"}));
  ASSERT_NE(big.find("Sliding motion"), nullptr);
  EXPECT_EQ(big.find("Sliding motion")->verdict, design::Verdict::Fails) << big.find("Sliding motion")->margin;
  EXPECT_EQ(big.find("Definition 5.1")->verdict, design::Verdict::Holds);
  // certified: the sliding motion on the case's domain is proved with the centred form (about 225 000
  // boxes; a budget of boxes, not seconds), and refuted on the larger box
  design::CertifyOptions o;
  o.seconds = 600.0;
  o.max_boxes = 1000000;
  const auto proof = design::certify(*rep.find("Sliding motion")->spec, o);
  EXPECT_EQ(proof.verdict, design::Certified::Proved) << proof.how;
  EXPECT_EQ(design::certify(*big.find("Sliding motion")->spec, o).verdict, design::Certified::Refuted);
}

TEST(CartPole, BadParametersNameTheKeyAndTheCondition) {
  try {
    load_case("cart-pole", {"design.pole2=1"});
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("design.pole2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("stable sliding motion"), std::string::npos) << e.what();
  }
}

// ---- every case takes the stiff solver (sim/ad_jacobian.hpp through the generic loop) ----

TEST(WmrCh4Circle, TheClosedLoopJacobianOfTheStiffSolverIsTheDifferenceQuotient) {
  // the law (4.14) on the autodiff scalar: Lambda = J G with J by nested AD
  WmrCh4KinematicLoop L;
  L.controller.ctl = WmrCh4Controller(0.6, 1.2, 0.1, SwitchingLaw<2>{SwitchingKind::ElementwiseBoundaryLayer, Vecd<2>(0.05, 0.01)});
  for (const double t : {0.3, 2.0}) {
    const WmrCh4KinematicLoop::State s = {0.4, -0.3, 0.7, 0.1, 0.2, -0.4};
    smc_test::expect_jacobian_is_difference_quotient(L, t, s, 1e-6);
  }
}

TEST(WmrCh4Circle, TheStiffSolverGivesTheSameRunContinuousAndSampled) {
  const std::vector<std::string> cols = {"xe", "ye", "thetae", "v", "omega", "sigma1", "sigma2"};
  smc_test::expect_stiff_solver_agrees("wmr-ch4-circle", {}, cols, 1e-4, 1e-3);
  smc_test::expect_stiff_solver_agrees("wmr-ch4-circle", {"sim.mode=sampled", "sim.Ts=0.01"}, cols, 1e-4, 1e-3);
}

TEST(WmrCh4CircleHw, TheStiffSolverGivesTheSameSampledRun) {
  // the plant (4.2)-(4.3)-(4.19) on the autodiff scalar, the firmware step held
  smc_test::expect_stiff_solver_agrees("wmr-ch4-circle-hw", {}, {"xe", "ye", "thetae", "wR", "wL", "uR", "uL"}, 1e-4, 1e-3);
}

TEST(CartPole, TheStiffSolverGivesTheSameRun) {
  smc_test::expect_stiff_solver_agrees("cart-pole", {}, {"p", "theta", "w", "v", "u", "sigma"}, 1e-4, 1e-3);
}

TEST(ColumnDocs, AFamilyMatchesAnySubsystemNumberAndNamesIt) {
  const std::vector<ColumnDoc> docs = {{"x{i}1", "m", "spacing of vehicle {i}"},
                                       {"x{i}2", "m/s", "speed of vehicle {i}"},
                                       {"x_norm", "mixed", "||x||"}};
  const auto a = find_column_doc(docs, "x121");  // vehicle 12, entry 1 (not vehicle 1, entry 21)
  ASSERT_TRUE(a);
  EXPECT_EQ(a->unit, "m");
  EXPECT_EQ(a->meaning, "spacing of vehicle 12");
  const auto b = find_column_doc(docs, "x1002");
  ASSERT_TRUE(b);
  EXPECT_EQ(b->meaning, "speed of vehicle 100");
  EXPECT_FALSE(find_column_doc(docs, "x3"));    // the family needs a number and its entry
  EXPECT_FALSE(find_column_doc(docs, "x13a"));  // whole names only
  EXPECT_FALSE(find_column_doc(docs, "xa1"));   // {i} is digits
  ASSERT_TRUE(find_column_doc(docs, "x_norm"));
  const nlohmann::json t = column_table(docs, {"x11", "y"});
  EXPECT_EQ(t[0]["meaning"], "spacing of vehicle 1");
  EXPECT_TRUE(t[1]["unit"].is_null());  // undocumented: null, which the regression test refuses for every case
}

TEST(ColumnDocs, APlatoonOfTwelveDocumentsEveryVehiclesColumns) {
  const CaseRun r = run_case("ahs-platoon", {"platoon.vehicles=12", "platoon.record_vehicles=12", "sim.T=0.01"});
  const nlohmann::json& cols = r.metrics["columns"];
  ASSERT_EQ(cols.size(), r.result.columns.size());
  for (const auto& c : cols) EXPECT_TRUE(c["unit"].is_string()) << c["name"];
  bool seen = false;
  for (const auto& c : cols)
    if (c["name"] == "x123") {
      EXPECT_EQ(c["unit"], "kN");
      EXPECT_NE(c["meaning"].get<std::string>().find("vehicle 12"), std::string::npos) << c["meaning"];
      seen = true;
    }
  EXPECT_TRUE(seen);
}

TEST(ColumnDocs, TheCstrsTimeIsInHours) {
  const CaseRun r = run_case("cstr", {"sim.T=0.002"});
  EXPECT_EQ(r.metrics["columns"][0]["unit"], "h");
  for (const auto& p : find_system("cstr")->params) {
    if (p.key == "sim.T") {
      EXPECT_EQ(p.unit, "h");
    }
  }
}

// The one writer of a run folder (cases/run_folder.hpp), which `smc run` and
// Python's Result.save share.
TEST(RunFolder, WritesTheFilesItListsAndCommitsOnlyWhenComplete) {
  namespace fs = std::filesystem;
  const fs::path base = fs::temp_directory_path() / ("smc_run_folder_" + std::to_string(::getpid()));
  fs::remove_all(base);
  const CaseRun r = run_case("double-integrator-ideal", {"sim.T=0.5"});
  {
    sim::StagedDir staged(base / "a");
    RunFolderOptions opt;
    opt.formats = {"csv", "mat"};
    bool called = false;
    opt.figures = [&](const fs::path& dir, const nlohmann::json& meta) {
      called = true;
      EXPECT_TRUE(fs::exists(dir / "metrics.json"));  // the figures read it
      EXPECT_TRUE(meta.contains("figures"));
      EXPECT_FALSE(fs::exists(base / "a" / "metrics.json"));  // not committed yet
      fs::create_directories(dir / "figures");
      return FiguresOutcome::Interrupted;  // half-drawn: removed again
    };
    const RunFolderWritten w = write_run_folder(staged, r, opt);
    EXPECT_TRUE(called);
    EXPECT_EQ(w.files, (std::vector<std::string>{"trajectory.csv", "trajectory.mat", "metrics.json"}));
    EXPECT_EQ(w.figures, FiguresOutcome::Interrupted);
  }
  for (const char* f : {"trajectory.csv", "trajectory.mat", "metrics.json"}) EXPECT_TRUE(fs::exists(base / "a" / f)) << f;
  EXPECT_FALSE(fs::exists(base / "a" / "figures"));
  {  // a format it does not know: nothing written
    sim::StagedDir staged(base / "b");
    RunFolderOptions opt;
    opt.formats = {"xlsx"};
    EXPECT_THROW(write_run_folder(staged, r, opt), InputError);
  }
  EXPECT_FALSE(fs::exists(base / "b"));
  {  // a failed run: failure.json with the reason given
    CaseRun failed = r;
    failed.result.reason = sim::StopReason::SolverFailure;
    failed.result.message = "the solver gave up";
    sim::StagedDir staged(base / "c");
    RunFolderOptions opt;
    opt.failure = "interrupted at t = 0.1 s (SIGINT)";
    EXPECT_EQ(write_run_folder(staged, failed, opt).files, (std::vector<std::string>{"trajectory.csv", "failure.json"}));
    std::ifstream in(base / "c" / "failure.json");
    EXPECT_EQ(nlohmann::json::parse(in)["failure"], "interrupted at t = 0.1 s (SIGINT)");
    EXPECT_FALSE(fs::exists(base / "c" / "metrics.json"));
  }
  fs::remove_all(base);
}

// Every built-in case declares a phase portrait or an x-y plane (a panel of a
// state against another, not against t), besides its time responses.
TEST(Figures, EveryCaseDeclaresAPhasePortrait) {
  for (const CaseInfo& ci : builtin_cases()) {
    const Scenario sc = load_case(ci.name, {});
    const SystemDef* d = find_system(sc.system);
    ASSERT_NE(d, nullptr) << ci.name;
    const std::vector<FigureSpec> figs = d->figures_for ? d->figures_for(sc) : d->figures;
    bool phase = false;
    for (const auto& f : figs)
      for (const auto& p : f.panels) phase = phase || (p.x != "t" && p.start_markers);
    EXPECT_TRUE(phase) << ci.name << ": no figure plots a state against another with its start marked";
  }
}

namespace {
/// max ||sigma|| of the chapter-5 robot over t >= t0.
double ch5_sigma_tail(const sim::SimResult& r, double t0) {
  const std::size_t c1 = r.column("sigma1"), c2 = r.column("sigma2");
  double m = 0.0;
  for (std::size_t i = 0; i < r.rows; ++i)
    if (r.at(i, 0) >= t0) m = std::max(m, std::hypot(r.at(i, c1), r.at(i, c2)));
  return m;
}
}  // namespace

TEST(WmrCh5SuperTwisting, SigmaShrinksWithTheSquareOfTsWhereTheFirstOrderLawsDoNot) {
  // second-order sliding: |sigma| = O(Ts^2) (docs/super-twisting.md), on the
  // robot with its matched and mismatched uncertainty, |d'| <= L along the run
  const auto a = run_case("wmr-ch5-lemniscate-sta");  // 100 Hz, the case
  const auto b = run_case("wmr-ch5-lemniscate-sta", {"sim.Ts=0.0025"});
  const auto c = run_case("wmr-ch5-lemniscate-sta", {"sim.Ts=0.00125"});
  for (const auto* r : {&a, &b, &c}) {
    ASSERT_TRUE(r->result.ok()) << r->result.message;
    EXPECT_TRUE(r->metrics.at("perturbation_rate_within_L").get<bool>()) << r->metrics.at("perturbation_rate_max");
  }
  EXPECT_FALSE(a.metrics.contains("reaching_bound"));  // ||sigma0||/eta is the first-order law's (5.32)
  const double sa = ch5_sigma_tail(a.result, 2.0), sb = ch5_sigma_tail(b.result, 2.0), sc = ch5_sigma_tail(c.result, 2.0);
  EXPECT_LT(sa, 0.02);
  EXPECT_GT(sb / sc, 3.0) << sb << " " << sc;  // halving Ts: about 4
  EXPECT_GT(sa / sb, 9.0) << sa << " " << sb;  // Ts / 4: about 16
  // the thesis's boundary-layer law sampled: |sigma| falls to what its layer
  // holds in continuous time (about 0.0026) and stays there as Ts shrinks
  const auto d = run_case("wmr-ch5-lemniscate-uncertain", {"sim.mode=sampled", "sim.Ts=0.0025"});
  const auto e = run_case("wmr-ch5-lemniscate-uncertain", {"sim.mode=sampled", "sim.Ts=0.00125"});
  const double sd = ch5_sigma_tail(d.result, 2.0), se = ch5_sigma_tail(e.result, 2.0);
  EXPECT_LT(sd / se, 1.5) << sd << " " << se;
  EXPECT_GT(se, 5.0 * sc);
  // at the case's 100 Hz, super-twisting chatters less than the boundary layer
  const auto f = run_case("wmr-ch5-lemniscate-uncertain", {"sim.mode=sampled"});
  EXPECT_GT(ch5_sigma_tail(f.result, 2.0), 3.0 * sa);
  EXPECT_LT(a.metrics.at("chattering_index").get<double>(), f.metrics.at("chattering_index").get<double>());
}

TEST(WmrCh5SuperTwisting, RunsSampledOnlyAndNeedsItsGains) {
  EXPECT_THROW(run_case("wmr-ch5-lemniscate-sta", {"sim.mode=continuous"}), InputError);
  EXPECT_THROW(run_case("wmr-ch5-lemniscate-sta", {"controller.sta_k2=0"}), InputError);
}

TEST(WmrCh5SuperTwisting, VerifyChecksLevantsGainsAndTheRateAlongTheRun) {
  const auto row = [](const VerifyReport& rep, const std::string& id) {
    for (const auto& c : rep.conditions)
      if (c.id == id) return c;
    ADD_FAILURE() << "no row " << id;
    return design::Condition{};
  };
  const VerifyReport ok = verify_scenario(load_case("wmr-ch5-lemniscate-sta", {"verify.samples=200"}));
  const auto g = row(ok, "Super-twisting gains");
  EXPECT_EQ(g.verdict, design::Verdict::Holds);
  EXPECT_NEAR(g.margin, 15.0, 1e-12);  // min(30 - 15, 196 - 180)
  EXPECT_EQ(row(ok, "Super-twisting rate bound along the run").verdict, design::Verdict::Holds);
  // k1 = 13: 169 < 4 L (k2 + L)/(k2 - L) = 180; L = 10: the run's |d'| (13.2) is above it
  const VerifyReport low = verify_scenario(load_case("wmr-ch5-lemniscate-sta", {"verify.samples=200", "controller.sta_k1=13"}));
  EXPECT_EQ(row(low, "Super-twisting gains").verdict, design::Verdict::Fails);
  EXPECT_NEAR(row(low, "Super-twisting gains").margin, -11.0, 1e-12);
  const VerifyReport fast = verify_scenario(load_case("wmr-ch5-lemniscate-sta", {"verify.samples=200", "controller.sta_L=10"}));
  EXPECT_EQ(row(fast, "Super-twisting rate bound along the run").verdict, design::Verdict::Fails);
}

TEST(SampledLoop, TheLawRunsAtKTsOnlyNotAtTheCurvesBreakpoints) {
  // the corner curve restarts the solver at its kinks (t = 4 - beta, 4); in
  // sampled mode the law must still run at t = k Ts only (a law with memory,
  // the super-twisting integrator, advances by Ts per sample): with beta =
  // 0.815 the kink t = 3.185 lies between the samples 3.18 and 3.19, and the
  // run has 1000 samples on [0, 10) at 100 Hz, the held input unchanged across it
  const auto run = run_case("wmr-ch5-corner-uncertain", {"sim.mode=sampled", "reference.beta=0.815"});
  ASSERT_TRUE(run.result.ok()) << run.result.message;
  EXPECT_EQ(run.result.samples, 1000);
  EXPECT_EQ(value_at(run.result, "v", 3.189), value_at(run.result, "v", 3.181));
  EXPECT_EQ(value_at(run.result, "omega", 3.189), value_at(run.result, "omega", 3.181));
  const auto sta = run_case("wmr-ch5-corner-uncertain", {"sim.mode=sampled", "reference.beta=0.815", "controller.law=super-twisting",
                                                         "controller.sta_k1=14", "controller.sta_k2=30", "controller.sta_L=15"});
  ASSERT_TRUE(sta.result.ok()) << sta.result.message;
  EXPECT_EQ(sta.result.samples, 1000);
  EXPECT_EQ(value_at(sta.result, "v", 3.189), value_at(sta.result, "v", 3.181));
}
