// Chapter 8: the decentralised SMC (8.33)-(8.34) under uncertain input
// distribution on the three-car following system of section 8.5
// (ch8-platoon3, ch8-platoon3-eps0.01): beta_i of (8.18) against an
// independent sampling of the domain, the law's parts, runs end to end
// against what Theorem 8.2's proof promises, and verify's verdicts.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include <Eigen/Eigenvalues>

#include "alloc_counter.hpp"
#include "loop_checks.hpp"
#include "registry.hpp"
#include "smc/design/certify.hpp"
#include "verify_report.hpp"
#include "smc/control/input_distribution_smc.hpp"
#include "smc/core/autodiff.hpp"
#include "smc/model/vehicle_following.hpp"

using namespace smc;
using namespace smc::cases;

namespace {
const char* kCase = "ch8-platoon3";
const char* kWide = "ch8-platoon3-eps0.01";

/// M_phi = d phi_i/d x_i^a by central differences (independent of the autodiff in the toolkit).
Matd<2, 3> m_phi_fd(const VehicleFollowing3& s, int i, const Vecd<3>& x) {
  Matd<2, 3> M;
  for (int k = 0; k < 3; ++k) {
    const double h = 1e-6 * (1.0 + std::abs(x(k)));
    Vecd<3> p = x, m = x;
    p(k) += h;
    m(k) -= h;
    M.col(k) = (s.phi(i, p) - s.phi(i, m)) / (2.0 * h);
  }
  return M;
}
double lambda_max(const Matd<2, 3>& M) {
  return Eigen::SelfAdjointEigenSolver<Matd<2, 2>>(M * M.transpose()).eigenvalues().maxCoeff();
}
}  // namespace

TEST(VehicleFollowing3, MphiByAutodiffIsTheDifferenceQuotient) {
  const VehicleFollowing3 s;
  std::mt19937 gen(8);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 0; n < 200; ++n) {
    const Vecd<3> x(10 * u(gen), 20 * u(gen), kPi / 4 * u(gen));
    for (int i = 0; i < 3; ++i) {
      const auto J = jacobian<3>([&](const auto& v) { return s.phi(i, v); }, x);
      EXPECT_LT((J - m_phi_fd(s, i, x)).norm(), 1e-6 * (1.0 + J.norm())) << "car " << i + 1;
    }
  }
}

TEST(VehicleFollowing3, BetaIsTheSupremumOfLambdaMaxOverTheDomain) {
  const CaseRun run = run_scenario(load_case(kCase, {}));
  const VehicleFollowing3 s;
  std::mt19937 gen(818);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 3; ++i) {
    const double beta = run.metrics["beta_" + std::to_string(i + 1)].get<double>();
    // an upper bound of lambda_max(M_phi M_phi^T) at 20 000 independent points of D_i^a (8.53)
    double sampled = 0.0;
    for (int n = 0; n < 20000; ++n) {
      const Vecd<3> x(10 * u(gen), 20 * u(gen), kPi / 4 * u(gen));
      sampled = std::max(sampled, lambda_max(m_phi_fd(s, i, x)));
    }
    EXPECT_LE(sampled, beta * (1.0 + 1e-7)) << "car " << i + 1;
    // and attained where the report says: not an overestimate
    const auto at = run.metrics["beta_" + std::to_string(i + 1) + "_attained_at"].get<std::vector<double>>();
    ASSERT_EQ(at.size(), 3u);
    EXPECT_NEAR(lambda_max(m_phi_fd(s, i, Vecd<3>(at[0], at[1], at[2]))), beta, 1e-6 * beta) << "car " << i + 1;
    // the printed 22.8 is about sqrt(beta_i): far below the supremum
    EXPECT_GT(beta, 500.0);
    EXPECT_LT(beta, 530.0);
  }
}

TEST(VehicleFollowing3, TheActualInputMatrixDiffersFromTheNominalAsSpecified) {
  const VehicleFollowing3 s;
  Vecd<5> x = Vecd<5>::Zero();
  x(3) = 10.0;  // v = 40 m/s
  const Matd<2, 2> G = s.g_actual(x, 1.25 * s.m[0], 0.015);
  EXPECT_DOUBLE_EQ(G(0, 0), 1.0 / 1500.0);  // +1/m^ (errata)
  EXPECT_DOUBLE_EQ(G(0, 1), 0.015 * 40.0 / 1500.0);
  EXPECT_DOUBLE_EQ(G(1, 0), 0.0);
  EXPECT_DOUBLE_EQ(G(1, 1), 1.0);
  EXPECT_DOUBLE_EQ(s.g(0)(0, 0), 1.0 / 1200.0);
  // psi^a meets its bound (8.3) exactly: sqrt(x_4^2 + (1 + a^2) Q^2)
  Vecd<5> prev(0.1, 0.2, 0.05, 1.5, 0.1), xi(0.3, -0.2, 0.1, -1.0, 0.05);
  EXPECT_NEAR(s.psi_a(1, xi, prev).norm(), s.delta_a_on_follower(0, prev), 1e-12);
}

TEST(InputDistributionSmc, TheLawIsEquation833AndAllocatesNothing) {
  // car 2 of section 8.5 with a constant interconnection term 5
  InputDistributionSmc<3, 2, VehicleFollowingCar, ConstantBound, ConstantBound, ConstantBound> law;
  law.sub = VehicleFollowingCar{VehicleFollowing3{}, 1};
  law.carried = ConstantBound{5.0};
  law.rho = ConstantBound{0.00031};
  law.zeta = ConstantBound{2.0};
  law.alpha = 0.65;
  law.n = 5.0;
  law.law = SwitchingLaw<2>{SwitchingKind::Sign, Vecd<2>::Zero()};
  const Vecd<5> x(-0.4, -1.5, -0.04, 1.5, 0.01);
  const std::size_t before = test::allocation_count();
  const auto r = law.compute(0.0, x);
  EXPECT_EQ(test::allocation_count() - before, 0u);
  ASSERT_EQ(r.status, ControlStatus::Ok);
  // by hand: F = M_phi f^a (f^b = 0), W = 5 + ||g^-1 F|| rho, gain = 2/(2 - 0.65 sqrt 5) W + 2
  const VehicleFollowing3 s;
  const Matd<2, 3> M = m_phi_fd(s, 1, x.head<3>());
  const Vecd<2> F = M * s.fa(1, x);
  const Vecd<2> giF = s.g_inv(1) * F;
  const double W = 5.0 + giF.norm() * 0.00031;
  const double gain = 2.0 / (2.0 - 0.65 * std::sqrt(5.0)) * W + 2.0;
  const Vecd<2> sg = s.sigma(1, x).unaryExpr([](double v) { return smc::sign(v); });
  const Vecd<2> u = -giF - s.g_inv(1) * sg * gain;
  EXPECT_LT((r.u - u).norm(), 1e-6 * u.norm());
  EXPECT_NEAR(r.gain, gain, 1e-9 * gain);
}

TEST(Ch8Platoon3, ReachesTheSurfacesAndStaysInTheDomain) {
  for (const char* id : {kCase, kWide}) {
    const CaseRun run = run_scenario(load_case(id, {}));
    const auto& r = run.result;
    ASSERT_TRUE(r.ok()) << id << ": " << r.message;
    EXPECT_TRUE(run.metrics["in_domain"].get<bool>()) << id;
    ASSERT_TRUE(r.reaching_time.has_value()) << id;  // max |sigma_ik| <= eps
    const double eps = std::string(id) == kCase ? 0.001 : 0.01;
    // after reaching, the boundary layer holds every sigma_ik near it: sigma_k' = -K sigma_k/(|sigma_k| + eps) + d_k
    // settles at |sigma_k| = eps |d_k|/(K - |d_k|), inside 2 eps while the gain K is at least twice the
    // disturbance d_k (measured: 1.38 eps for eps = 0.001, 1.30 eps for 0.01)
    const double after = smc_test::max_abs_sigma_after(r, *r.reaching_time);
    RecordProperty(std::string("max_abs_sigma_after_reaching_") + id, std::to_string(after));
    EXPECT_LE(after, 2 * eps) << id;
    // the spacing and speed errors decay on the surface; the lateral error is held
    // at about d_i v0/l_i |sigma_i2| by the boundary layer (docs/cases.md)
    const std::size_t last = r.rows - 1;
    for (int i = 1; i <= 3; ++i) {
      EXPECT_LT(std::abs(r.at(last, r.column("x" + std::to_string(i) + "2"))), 10 * eps) << id;
      EXPECT_LT(std::abs(r.at(last, r.column("x" + std::to_string(i) + "4"))), 10 * eps) << id;
      EXPECT_LT(std::abs(r.at(last, r.column("x" + std::to_string(i) + "1"))), 200 * eps) << id;
    }
  }
}

TEST(Ch8Platoon3, TheBoundsAndTheProofsReachingInequalityHoldAlongTheRun) {
  const CaseRun run = run_scenario(load_case(kCase, {}));
  ASSERT_TRUE(run.result.ok());
  const auto& m = run.metrics;
  // (8.3)-(8.5): ||psi^a|| <= delta^a (met with equality), ||psi^b|| <= delta^b, ||g~|| <= rho at every row
  EXPECT_LE(m["realisation_excess_over_bounds"].get<double>(), 1e-12);
  // (8.6) along the run
  EXPECT_GE(m["assumption82_margin_along_run"].get<double>(), 0.0);
  // (8.42): sum sigma_i^T sigma_i'/||sigma_i|| <= -sum (1 - alpha_i sqrt(n_i)/2) zeta_i + sum nu_i,
  // for the ideal law with the plant's realisation, at every recorded state
  const double reach = m["reaching_condition_margin"].get<double>();
  RecordProperty("reaching_condition_margin", std::to_string(reach));
  EXPECT_LE(reach, 1e-9);
  // the reaching condition (8.31) itself holds along this run, though (8.35) does not
  EXPECT_LT(m["composite_reaching_max"].get<double>(), 0.0);
}

TEST(Ch8Platoon3, WithoutUncertaintyTheInputMatrixIsTheNominal) {
  const CaseRun run = run_scenario(load_case(kCase, {"uncertainty.enabled=off"}));
  ASSERT_TRUE(run.result.ok());
  // g~ = 0: the left side of (8.6) is alpha_i I, the smallest alpha_i is 0.61
  EXPECT_NEAR(run.metrics["assumption82_margin_along_run"].get<double>(), 0.61, 1e-12);
  EXPECT_LE(run.metrics["realisation_excess_over_bounds"].get<double>(), 1e-12);
  EXPECT_TRUE(run.result.reaching_time.has_value());
}

// --certify: the input-distribution assumptions and Theorem 8.1 with the
// printed functions proved, every failure of the print refuted at a point
// re-checked with intervals, and the law's beta_i (a sampled maximum) inside
// the certified enclosure of the supremum (8.18).
constexpr long kSupremumBoxes = 300000;
TEST(Ch8Platoon3, CertifiedVerdicts) {
  // each condition certified with a budget of boxes, not of seconds, so that
  // the verdicts do not depend on the machine's speed (the sanitizer build)
  VerifyReport rep = verify_scenario(load_case(kCase, {}));
  design::CertifyOptions budget;
  budget.seconds = 600.0;
  budget.max_boxes = 400000;
  const auto cert = [&](const std::string& id) {
    const ConditionReport* c = rep.find(id);
    EXPECT_NE(c, nullptr) << id;
    if (c == nullptr) return design::Certified::NotRun;
    if (!c->spec) return design::Certified::NotApplicable;
    return design::certify(*c->spec, budget).verdict;
  };
  for (int i = 1; i <= 3; ++i) {
    const std::string n = " (i = " + std::to_string(i) + ")";
    EXPECT_EQ(cert("Assumption 8.1 (iii)" + n), design::Certified::Proved);
    EXPECT_EQ(cert("Assumption 8.2" + n), design::Certified::Proved);
    if (i > 1) continue;
    const ConditionReport* b = rep.find("(8.18)" + n);
    // the statement prints beta_i with 6 digits: "..., beta_i = 524.05 computed ..."
    const double beta = std::stod(b->statement.substr(b->statement.find(" = ") + 3));
    // with a budget of boxes (not seconds: the width must not depend on the
    // machine's speed) the enclosure is within 2 % of beta_i (car 1; the
    // others are alike)
    design::CertifyOptions o;
    o.seconds = 600.0;
    o.max_boxes = kSupremumBoxes;
    const design::SupremumEnclosure e = design::certify_supremum(*b->spec, o);
    EXPECT_LE(e.lower, beta * (1 + 1e-5)) << n;
    EXPECT_GE(e.upper, beta * (1 - 1e-5)) << n;
    EXPECT_LT(e.upper - e.lower, 0.02 * beta) << n;
  }
  EXPECT_EQ(cert("(8.18) printed beta_i"), design::Certified::Refuted);
  EXPECT_EQ(cert("Theorem 8.1 (printed functions)"), design::Certified::Proved);
  EXPECT_EQ(cert("(8.56)-(8.57)"), design::Certified::Refuted);
  EXPECT_EQ(cert("Assumption 8.3 (ii) printed (i = 1)"), design::Certified::Refuted);
  EXPECT_EQ(cert("Assumption 8.3 (ii) printed (i = 2)"), design::Certified::Refuted);
  EXPECT_EQ(cert("Assumption 8.3 (ii) printed (i = 3)"), design::Certified::Proved);
  EXPECT_EQ(cert("Theorem 8.2"), design::Certified::Refuted);
  EXPECT_EQ(cert("(8.42) along the run"), design::Certified::NotApplicable);
  certify_report(rep, 5.0, 2);  // the report path: the suprema enclosed, a reason for each run condition
  EXPECT_TRUE(std::isfinite(rep.find("(8.18) (i = 2)")->certified.supremum.upper));
  EXPECT_EQ(rep.find("(8.42) along the run")->certified.verdict, design::Certified::NotApplicable);
  EXPECT_NE(rep.find("(8.42) along the run")->certified.how.find("simulated run"), std::string::npos);
}

TEST(Ch8Platoon3, VerifyFindsWhatTheThesisGotWrong) {
  const VerifyReport rep = verify_scenario(load_case(kCase, {}));
  const auto verdict = [&](const std::string& id) {
    const ConditionReport* c = rep.find(id);
    EXPECT_NE(c, nullptr) << id;
    return c ? c->verdict : design::Verdict::Unknown;
  };
  for (int i = 1; i <= 3; ++i) {
    const std::string n = " (i = " + std::to_string(i) + ")";
    EXPECT_EQ(verdict("(8.18)" + n), design::Verdict::Holds);
    EXPECT_EQ(verdict("Assumption 8.1 (iii)" + n), design::Verdict::Holds);
    EXPECT_EQ(verdict("Assumption 8.2" + n), design::Verdict::Holds);
  }
  EXPECT_EQ(verdict("(8.18) printed beta_i"), design::Verdict::Fails);
  EXPECT_EQ(verdict("Assumption 8.2 along the run"), design::Verdict::Holds);
  EXPECT_EQ(verdict("Assumption 8.1 along the run"), design::Verdict::Holds);
  EXPECT_EQ(verdict("(8.42) along the run"), design::Verdict::Holds);
  EXPECT_EQ(verdict("Theorem 8.1"), design::Verdict::Holds);
  EXPECT_EQ(verdict("Theorem 8.1 (printed functions)"), design::Verdict::Holds);
  EXPECT_EQ(verdict("(8.56)-(8.57)"), design::Verdict::Fails);
  EXPECT_EQ(verdict("Assumption 8.3 (ii) printed (i = 1)"), design::Verdict::Fails);
  EXPECT_EQ(verdict("Assumption 8.3 (ii) printed (i = 2)"), design::Verdict::Fails);
  EXPECT_EQ(verdict("Assumption 8.3 (ii) printed (i = 3)"), design::Verdict::Holds);
  // (8.35) fails already at the origin: 0.887 on the left, nu_1 + nu_2 = 0.3 v0 = 9 on the right
  ASSERT_EQ(verdict("Theorem 8.2"), design::Verdict::Fails);
  EXPECT_LT(rep.find("Theorem 8.2")->margin, 0.887 - 9.0);
}

TEST(Ch8Platoon3, TheStiffSolverGivesTheSameRun) {
  smc_test::expect_stiff_solver_agrees(kWide, {"sim.T=3"},
                                       {"x11", "x12", "x13", "x14", "x15", "x21", "x22", "x23", "x24", "x25", "x31",
                                        "x32", "x33", "x34", "x35"},
                                       1e-5, 1e-3);
}

TEST(Ch8Platoon3, AnInitialStateOutsideTheDomainIsRefusedWithItsKeyAndBound) {
  try {
    (void)run_scenario(load_case(kCase, {"initial.x22=25"}));
    FAIL() << "x_22(0) = 25 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("initial.x22"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("(8.53) |x_i2| < 20"), std::string::npos) << e.what();
  }
}
