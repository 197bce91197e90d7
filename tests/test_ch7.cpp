// Chapter 7: the decentralised GRF SMC (7.31) on the example of section 7.4
// (grf-interconnected3), run end to end and checked against what Theorems 7.1
// and 7.2 promise, and its design checks against the thesis's claims.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <type_traits>

#include "loop_checks.hpp"
#include "registry.hpp"
#include "smc/core/autodiff.hpp"
#include "smc/design/certify.hpp"
#include "smc/model/grf_interconnected.hpp"
#include "verify_report.hpp"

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

// The closed forms the declared conditions use are the model's own
// quantities: (7.7)'s margin is beta minus the square of phi_2's derivative
// by autodiff, and Lemma 7.1's and the printed gamma_ij's ratios are those of
// the model's Xi^a_ij at X_j on S_j.
TEST(GrfInterconnected3, TheDeclaredClosedFormsAreTheModelsQuantities) {
  const GrfInterconnected3 sys{};
  const GrfSigma7 sig{1.0, 0.25};
  for (int k = -40; k <= 40; ++k) {
    const double x = 0.05 * k + 0.013;
    const auto J = jacobian<1>([&](const auto& v) { return Vec<std::remove_cvref_t<decltype(v(0))>, 1>(sig.phi2(v(0))); },
                               Vecd<1>(x));
    EXPECT_NEAR(sig.m_phi_gap(x), sig.beta - J(0, 0) * J(0, 0), 1e-14) << x;
    const Vecd<3> on_s(x, 0.0, -sig.phi2(x));  // X_j on S_j
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const double ratio = sys.xi_a(i, j, on_s) / std::abs(x);
        EXPECT_NEAR(sys.xi_a_on_surface_ratio(i, j, x, sig), ratio, 1e-12) << i << j << " " << x;
        EXPECT_NEAR(sys.surface_bound_gap(i, j, x, sig), sys.ca[i][j] * std::sqrt(1.0 + sig.beta) - ratio, 1e-12);
      }
  }
}

// --certify: the domain's Assumption 7.1 and Lemma 7.1 proved, the thesis's
// errors refuted for certain, and R^3's singular point (a touching zero at an
// irrational point) left undecided.
TEST(GrfInterconnected3, CertifiedVerdicts) {
  // a budget of boxes, not of seconds: the verdicts do not depend on the machine's speed
  const VerifyReport rep = verify_scenario(load_case(kCase, {}));
  design::CertifyOptions budget;
  budget.seconds = 600.0;
  budget.max_boxes = 200000;
  std::map<std::string, design::CertifyResult> done;
  const auto result = [&](const std::string& id) -> const design::CertifyResult& {
    if (!done.count(id)) done[id] = design::certify(*rep.find(id)->spec, budget);
    return done[id];
  };
  const auto cert = [&](const std::string& id) { return result(id).verdict; };
  EXPECT_EQ(cert("(7.7)"), design::Certified::Proved);
  EXPECT_EQ(cert("Lemma 7.1"), design::Certified::Proved);
  EXPECT_EQ(cert("Assumption 7.1 (i = 1)"), design::Certified::Proved);
  EXPECT_EQ(cert("Assumption 7.1 on R^3 (i = 1)"), design::Certified::Undecided);
  EXPECT_EQ(cert("Section 7.4 gamma_ij"), design::Certified::Refuted);
  EXPECT_EQ(cert("Theorem 7.1"), design::Certified::Refuted);
  EXPECT_EQ(cert("Theorem 7.1 (printed numbers)"), design::Certified::Refuted);
  const double sampled = rep.find("Theorem 7.1 (printed numbers)")->margin;  // inside the certified enclosure
  const Interval m = result("Theorem 7.1 (printed numbers)").counterexample_margin;
  EXPECT_LT(m.hi, 0.0);
  EXPECT_LE(m.lo, sampled);
  EXPECT_GE(m.hi, sampled);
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
