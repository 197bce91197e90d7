// Chapter 7: the decentralised GRF SMC (7.31) on the example of section 7.4
// (grf-interconnected3), run end to end and checked against what Theorems 7.1
// and 7.2 promise, and its design checks against the thesis's claims.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "loop_checks.hpp"
#include "registry.hpp"

using namespace smc;
using namespace smc::cases;

namespace {
const char* kCase = "grf-interconnected3";
}

TEST(GrfInterconnected3, ReachesTheSurfacesAndStaysInTheDomain) {
  const CaseRun run = run_scenario(load_case(kCase, {}));
  const auto& r = run.result;
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(run.metrics["in_domain"].get<bool>());
  ASSERT_TRUE(r.reaching_time.has_value());  // max |sigma_ik| <= eps
  // (7.39): sum_i ||sigma_i|| decreases at rate >= sum_i zeta_i = 3 while no sigma_i
  // is 0, so the first surface is reached by sum_i ||sigma_i(0)|| / 3 = 0.41 s; the
  // run's reaching test (all of them, within eps) holds before that (measured 0.092 s)
  EXPECT_LT(*r.reaching_time, run.metrics["sigma0_sum"].get<double>() / 3.0);
  // after reaching, every sigma stays in the boundary layer's neighbourhood
  const double after = smc_test::max_abs_sigma_after(r, *r.reaching_time);
  RecordProperty("max_abs_sigma_after_reaching", std::to_string(after));
  EXPECT_LT(after, 0.02);
  // the sliding modes are asymptotically stable: the state decays
  EXPECT_LT(run.metrics["final_state_norm"].get<double>(), 1e-2);
}

TEST(GrfInterconnected3, TheRealisationRespectsItsBoundsAndTheReachingConditionHoldsAlongTheRun) {
  const CaseRun run = run_scenario(load_case(kCase, {}));
  ASSERT_TRUE(run.result.ok());
  // (7.10)-(7.12): ||H^a_ij|| <= Xi^a_ij, ||H^b_ij|| <= Xi^b_ij, ||Phi_i|| <= rho_i at every row
  EXPECT_LE(run.metrics["realisation_excess_over_bounds"].get<double>(), 0.0);
  // (7.30) with (7.39): sum_i sigma_i^T sigma_i'/||sigma_i|| <= -sum_i zeta_i at every recorded state
  // (for the ideal law of the proof, with the realisation the plant has)
  const double m = run.metrics["reaching_condition_margin"].get<double>();
  RecordProperty("reaching_condition_margin", std::to_string(m));
  EXPECT_LE(m, 1e-9);
}

TEST(GrfInterconnected3, VerifyFindsWhatTheThesisGotWrong) {
  const VerifyReport rep = verify_scenario(load_case(kCase, {}));
  const auto verdict = [&](const std::string& id) {
    const ConditionReport* c = rep.find(id);
    EXPECT_NE(c, nullptr) << id;
    return c ? c->verdict : design::Verdict::Unknown;
  };
  EXPECT_EQ(verdict("(7.7)"), design::Verdict::Holds);
  EXPECT_EQ(verdict("Lemma 7.1"), design::Verdict::Holds);
  for (int i = 1; i <= 3; ++i) {
    EXPECT_EQ(verdict("Assumption 7.1 (i = " + std::to_string(i) + ")"), design::Verdict::Holds);
    // Gamma_i is singular at X_i1 = 0, X_i2 = -pi/2: not on all of R^3 as printed
    const std::string id = "Assumption 7.1 on R^3 (i = " + std::to_string(i) + ")";
    ASSERT_EQ(verdict(id), design::Verdict::Fails);
    const ConditionReport* c = rep.find(id);
    EXPECT_NEAR(c->worst_point[0].second, 0.0, 1e-6);
    EXPECT_NEAR(c->worst_point[1].second, -kPi / 2, 1e-6);
    EXPECT_FALSE(c->agrees);
  }
  // the printed gamma_ij are not bounds; W^T + W > 0 fails with the computed ones and the printed ones
  EXPECT_EQ(verdict("Section 7.4 gamma_ij"), design::Verdict::Fails);
  EXPECT_EQ(verdict("Theorem 7.1"), design::Verdict::Fails);
  EXPECT_EQ(verdict("Theorem 7.1 (printed numbers)"), design::Verdict::Fails);
  EXPECT_NEAR(rep.find("Theorem 7.1 (printed numbers)")->margin, -0.7631, 1e-4);
}

TEST(GrfInterconnected3, TheStiffSolverGivesTheSameRun) {
  smc_test::expect_stiff_solver_agrees(kCase, {}, {"X11", "X12", "X13", "X21", "X22", "X23", "X31", "X32", "X33"},
                                       1e-5, 1e-3);
}

TEST(GrfInterconnected3, ADomainOutsideWhereGammaIsRegularIsRefused) {
  try {
    (void)load_case(kCase, {"domain.x2_max=2"});
    FAIL() << "domain.x2_max = 2 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("domain.x2_max"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("(0, pi/2)"), std::string::npos) << e.what();
  }
}

TEST(GrfInterconnected3, AnInitialStateOutsideTheDomainIsRefusedWithItsKeyAndBound) {
  try {
    (void)run_scenario(load_case(kCase, {"initial.X22=1.6"}));
    FAIL() << "X_22(0) = 1.6 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("initial.X22"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("|X_i2| < domain.x2_max = 1.5"), std::string::npos) << e.what();
  }
}
