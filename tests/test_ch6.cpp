// Chapter 6: the CSTR cascade and the platoon under the decentralised SMC (6.28).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <fmt/format.h>

// AddressSanitizer is on: GCC defines __SANITIZE_ADDRESS__, clang (preset
// sanitize) only answers __has_feature(address_sanitizer).
#if defined(__SANITIZE_ADDRESS__)
#define SMC_TEST_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SMC_TEST_UNDER_ASAN 1
#endif
#endif
#ifndef SMC_TEST_UNDER_ASAN
#define SMC_TEST_UNDER_ASAN 0
#endif

#include "alloc_counter.hpp"
#include "cstr_loop.hpp"
#include "platoon_loop.hpp"
#include "loop_checks.hpp"
#include "registry.hpp"
#include "smc/sim/simulate.hpp"

using namespace smc;
using namespace smc::cases;

TEST(Cstr, PlantWithoutHeatHasTheTable62Equilibrium) {
  // Newton's method on (3.89)-(3.94) with Q_i = 0, started at Table 6.2
  const CstrCascade p{};
  Vecd<6> s;
  for (int i = 0; i < 3; ++i) s.segment<2>(2 * i) = Vecd<2>(p.Cs[i], p.Ts[i]);
  const Vecd<6> table = s;
  auto f = [&](const auto& v) {
    using S = typename std::remove_cvref_t<decltype(v)>::Scalar;
    Vec<S, 6> out;
    for (int i = 0; i < 3; ++i) {
      const int u = p.up[i];
      out.template segment<2>(2 * i) = p.tank<S>(i, v(2 * i), v(2 * i + 1), v(2 * u), v(2 * u + 1), S(0.0));
    }
    return out;
  };
  for (int it = 0; it < 20; ++it) {
    const auto vj = value_and_jacobian<6>(f, s);
    s -= vj.jacobian.fullPivLu().solve(vj.value);
  }
  EXPECT_LT(Vecd<6>(f(s)).norm(), 1e-9);
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(s(k), table(k), 1e-4) << k;  // Table 6.2 to its 4 decimals
  // and the design form's numbers: A_1 = -99.996 I, B_1 = (0, 0.00433), Xi_13 = 94.998 I
  EXPECT_NEAR(p.a(0), -99.996, 1e-9);
  EXPECT_NEAR(p.a(1), -43.332, 1e-3);
  EXPECT_NEAR(p.a(2), -21.111, 1e-3);
  EXPECT_NEAR(1.0 / p.b(0), 231.0, 1e-9);  // rho c_p V_1; the printed 230.9469 is 1/0.00433 (B rounded)
}

TEST(Cstr, AutodiffJacobianOfTheClosedLoopEqualsFiniteDifferences) {
  const auto sc = load_case("cstr", {});
  // a loop exactly as the case builds it, through a run of zero length
  CstrLoop L;
  (void)sc;
  const double Tm[4] = {1, 0, -0.1, 1};
  L.plant.T << Tm[0], Tm[1], Tm[2], Tm[3];
  L.plant.Tinv = L.plant.T.inverse();
  L.plant.bounds = CstrBounds{L.plant.Tinv};
  L.controller.T = L.plant.T;
  const CstrCascade& p = L.controller.model;
  for (int i = 0; i < 3; ++i) {
    auto& w = L.controller.laws[static_cast<std::size_t>(i)];
    w.T = L.plant.T;
    w.A4 = Matd<1, 1>(p.a(i));
    w.B2 = Matd<1, 1>(p.b(i));
    w.known = CstrKnown{&p, i, L.plant.T, L.plant.Tinv, p.Fup((i + 1) % 3) / p.V[(i + 1) % 3]};
    w.rho = CstrRho{CstrBounds{L.plant.Tinv}, i};
    w.mu = CstrMu{CstrBounds{L.plant.Tinv}, i};
    w.zeta = CstrZeta{250, 0.5};
    w.law = SwitchingLaw<1>{SwitchingKind::ElementwiseBoundaryLayer, Vecd<1>(0.01)};
  }
  const CstrLoop::State s = {2.0, 436.0, 1.9, 419.0, 1.95, 430.0};
  smc_test::expect_jacobian_is_difference_quotient(L, 0.3, s, 1e-5);  // the engine's, in chunks of AD<8>
}

TEST(Cstr, ClosedLoopReachesAndConvergesWithTheStiffSolver) {
  const auto run = run_scenario(load_case("cstr", {}));
  ASSERT_TRUE(run.result.ok()) << run.result.message;
  ASSERT_TRUE(run.result.reaching_time.has_value());
  EXPECT_LT(run.metrics["final_state_norm"].get<double>(), 1e-3);
  EXPECT_GT(run.result.jacobian_evaluations, 0);
  // the same run with the explicit solver agrees
  const auto ex = run_scenario(load_case("cstr", {"sim.solver=dopri5"}));
  ASSERT_TRUE(ex.result.ok());
  const double worst = smc_test::max_difference(run.result, ex.result, {"CA1", "T1", "CA2", "T2", "CA3", "T3"});
  EXPECT_LT(worst, 1e-3);
  EXPECT_LT(run.result.steps * 10, ex.result.steps);  // and needs far fewer steps
}

TEST(Cstr, LeavingTheDomainStopsTheRunNamingTheBound) {
  // D of 6.5.1 (model/cstr.hpp) is the simulation's exit event too
  const auto hot = run_scenario(load_case("cstr", {"initial.dT2=101"}));
  EXPECT_EQ(hot.result.reason, sim::StopReason::LeftDomain);
  EXPECT_NE(hot.result.message.find("|T_i - T_i^s| <= domain.dT_max (100 K by default)"), std::string::npos) << hot.result.message;
  const auto rich = run_scenario(load_case("cstr", {"initial.dCA1=2.2"}));  // C_A1 = 4.09 > 4
  EXPECT_EQ(rich.result.reason, sim::StopReason::LeftDomain);
  EXPECT_NE(rich.result.message.find("0 <= C_Ai <= domain.CA_max"), std::string::npos) << rich.result.message;
}

TEST(Rosenbrock4, SolvesAStiffEquationToItsTolerance) {
  // x' = -1e5 (x - cos t) - sin t, x(0) = 1: x = cos t
  struct Stiff {
    using State = std::array<double, 1>;
    std::vector<std::string> columns() const { return {"t", "x"}; }
    void derivative(double t, const State& x, State& dx) const { dx = {-1e5 * (x[0] - std::cos(t)) - std::sin(t)}; }
    void jacobian(double t, const State&, double* J, double* dfdt) const {
      J[0] = -1e5;
      dfdt[0] = -1e5 * std::sin(t) - std::cos(t);
    }
    sim::LoopStatus sample(double, const State&) { return {}; }
    sim::LoopStatus check(double, const State&) const { return {}; }
    bool reached(double, const State&) const { return false; }
    void record(double t, const State& x, double* row) const {
      row[0] = t;
      row[1] = x[0];
    }
  } loop;
  sim::SimConfig c;
  c.solver = sim::Solver::Rosenbrock4;
  c.T = 10.0;
  c.output_dt = 0.01;
  c.rtol = 1e-8;
  c.atol = 1e-10;
  const auto r = sim::simulate(loop, {1.0}, c);
  ASSERT_TRUE(r.ok());
  double e = 0.0;
  for (std::size_t i = 0; i < r.rows; ++i) e = std::max(e, std::abs(r.at(i, 1) - std::cos(r.at(i, 0))));
  EXPECT_LT(e, 1e-4);  // on the grid: the 3rd-order dense output of rosenbrock4 sets this, not rtol
  c.solver = sim::Solver::Dopri5;
  const auto d = sim::simulate(loop, {1.0}, c);
  EXPECT_LT(r.steps * 5, d.steps);  // the explicit method is limited by stability
}

TEST(Platoon6, DesignReachesTheSurfaceAndConverges) {
  const auto run = run_scenario(load_case("ahs-platoon6", {}));
  ASSERT_TRUE(run.result.ok()) << run.result.message;
  EXPECT_NEAR(run.metrics["K_i"][0].get<double>(), 13.0, 1e-6);
  EXPECT_NEAR(run.metrics["K_i"][1].get<double>(), 20.788, 1e-3);  // printed 20.79
  ASSERT_TRUE(run.result.reaching_time.has_value());
  EXPECT_TRUE(run.metrics["in_domain"].get<bool>());
  EXPECT_LT(run.metrics["final_state_norm"].get<double>(), 0.05);
  EXPECT_TRUE(run.metrics["settling_time_2pct"].is_number());
  EXPECT_TRUE(run.metrics["min_spacing_margin"].is_number());
  // after reaching, every sliding variable stays in its boundary layer
  const auto& r = run.result;
  for (int i = 1; i <= 6; ++i) {
    const std::size_t c = r.column("sigma" + std::to_string(i));
    for (std::size_t k = 0; k < r.rows; ++k)
      if (r.at(k, 0) > *r.reaching_time + 0.5) {
        EXPECT_LE(std::abs(r.at(k, c)), 0.05) << i;
      }
  }
}

TEST(Platoon, AutodiffJacobianOfTheClosedLoopEqualsFiniteDifferences) {
  // 4 cars (12 states: two AD<8> chunks), the pattern bounds and the printed
  // nu_2 term, uncertainty on; design matrices made up but invertible
  PlatoonLoop L;
  PlatoonPlant& pl = L.plant;
  PlatoonControl& ctl = L.controller;
  pl.N = ctl.N = 4;
  L.signals.record_vehicles(4);
  Matd<3, 3> T;
  T << 1, 0, 0, 0, 1, 0, 13, 20.8, 1;
  pl.T = ctl.T = T;
  pl.Tinv = T.inverse();
  const BoundTerm terms[] = {{0, 0, false, BoundTerm::Shape::CosSqNorm, 0.01, 1},
                             {0, 0, true, BoundTerm::Shape::CosSqNorm, 0.24, 1},
                             {1, 0, true, BoundTerm::Shape::Abs, 0.192, 1},
                             {2, 1, false, BoundTerm::Shape::SinSqNorm, 0.008, 0},
                             {3, 2, true, BoundTerm::Shape::AbsSumPlusAbs, 0.2, 1, 2, 0.1, 2}};
  pl.bounds = PlatoonBounds{terms, 5, 4, true, pl.Tinv};  // a table of the caller's, and the printed nu_2
  ctl.laws.assign(4, PlatoonLaw{});
  for (std::size_t i = 0; i < 4; ++i) {
    PlatoonLaw& w = ctl.laws[i];
    w.T = T;
    w.A3 << -3.0, 1.5;
    w.A4 = Matd<1, 1>(-5.0);
    w.B2 = Matd<1, 1>(5.0);
    w.offset = Vecd<1>(220.0);
    w.known = PlatoonKnown{T, pl.Tinv, 0.01, -0.02, i + 1 < 4};
    w.rho = PlatoonRho{pl.bounds, i};
    w.mu = PlatoonMu{pl.bounds, i};
    w.zeta = PlatoonZeta{200.0, 0.32};
    w.law = SwitchingLaw<1>{SwitchingKind::ElementwiseBoundaryLayer, Vecd<1>(0.05)};
  }
  static_assert(sim::ScalarGenericLoop<PlatoonLoop>, "the platoon's parts take the autodiff scalar");
  PlatoonLoop::State s(12);
  for (std::size_t i = 0; i < 4; ++i) {
    const double di = static_cast<double>(i);
    s[3 * i] = 11.0 + 0.3 * di;
    s[3 * i + 1] = 20.0 + 0.7 - 0.4 * di;
    s[3 * i + 2] = 220.0 + 3.0 * di - 1.0;
  }
  smc_test::expect_jacobian_is_difference_quotient(L, 0.7, s, 1e-5);
}

TEST(Platoon, ALoopStepAllocatesNothingOnceSized) {
  // the generic loop with a run-time number of vehicles: the plant's and the
  // laws' double-path workspaces are sized on first use, then reused
  const Scenario sc = load_case("ahs-platoon", {"platoon.vehicles=200"});
  PlatoonLoop L;
  build_platoon(sc, L);
  const PlatoonLoop::State s = platoon_initial_state(L);
  PlatoonLoop::State ds(s.size());
  std::vector<double> row(L.columns().size());
  L.derivative(0.0, s, ds);  // sizes the workspaces
  L.record(0.0, s, row.data());
  (void)L.sample(0.0, s);
  const std::size_t before = test::allocation_count();
  for (int k = 0; k < 10; ++k) {
    L.derivative(0.01 * k, s, ds);
    (void)L.check(0.01 * k, s);
    (void)L.reached(0.01 * k, s);
    (void)L.sample(0.01 * k, s);
    L.record(0.01 * k, s, row.data());
  }
  EXPECT_EQ(test::allocation_count() - before, 0u);
  for (double v : ds) ASSERT_TRUE(std::isfinite(v));
}

TEST(Platoon6, TheStiffSolverRunsAndMatchesDopri5) {
  const auto rb = run_scenario(load_case("ahs-platoon6", {"sim.solver=rosenbrock4"}));
  ASSERT_TRUE(rb.result.ok()) << rb.result.message;
  EXPECT_GT(rb.result.jacobian_evaluations, 0);
  const auto dp = run_scenario(load_case("ahs-platoon6", {}));
  ASSERT_TRUE(dp.result.ok());
  std::vector<std::string> cols;
  for (int i = 1; i <= 6; ++i)
    for (const char* n : {"1", "2", "3"}) cols.push_back("x" + std::to_string(i) + n);
  const double worst = smc_test::max_difference(rb.result, dp.result, cols);
  RecordProperty("max_abs_difference", std::to_string(worst));
  EXPECT_LT(worst, 5e-5);  // measured 3e-6 at rtol 1e-7 / atol 1e-9 (x up to ~20)
  ASSERT_TRUE(rb.result.reaching_time.has_value());
  ASSERT_TRUE(dp.result.reaching_time.has_value());
  EXPECT_NEAR(*rb.result.reaching_time, *dp.result.reaching_time, 0.02);
}

TEST(Platoon, ScalesToAThousandVehicles) {
#if SMC_TEST_UNDER_ASAN
  const std::string T = "sim.T=1";  // sanitizers are slow; the full run is in the default build
#else
  const std::string T = "sim.T=15";
#endif
  const auto run = run_scenario(load_case("ahs-platoon", {"platoon.vehicles=1000", T}));
  ASSERT_TRUE(run.result.ok()) << run.result.message;
  EXPECT_EQ(run.metrics["vehicles"].get<int>(), 1000);
  ASSERT_TRUE(run.result.reaching_time.has_value());
  EXPECT_TRUE(run.metrics["in_domain"].get<bool>());
  // the printed6 bounds are for six vehicles only
  EXPECT_THROW(run_scenario(load_case("ahs-platoon6", {"platoon.vehicles=7"})), InputError);
}

namespace {
/// The condition with this id; a test fails (not passes vacuously) if it is missing.
const ConditionReport& condition(const VerifyReport& rep, const std::string& id) {
  const ConditionReport* c = rep.find(id);
  if (!c) throw std::runtime_error("verify report has no condition '" + id + "'");
  return *c;
}
}  // namespace

TEST(VerifyCh6, CstrFindings) {
  const VerifyReport rep = verify_scenario(load_case("cstr", {}));
  for (int i = 1; i <= 3; ++i) {
    EXPECT_EQ(condition(rep, "Assumption 6.1, tank " + std::to_string(i)).verdict, design::Verdict::Fails);  // A_i = a_i I
    const auto& l = condition(rep, "Lyapunov (6.15), tank " + std::to_string(i));
    EXPECT_EQ(l.verdict, design::Verdict::Holds);
    EXPECT_GT(l.margin, 0.0);  // the printed P_i < 0 cannot solve (6.15)
  }
  EXPECT_EQ(condition(rep, "Theorem 6.1").verdict, design::Verdict::Holds);
  EXPECT_EQ(condition(rep, "Theorem 6.2").verdict, design::Verdict::Holds);
}

TEST(VerifyCh6, PlatoonFindingsAndTheTransposedLyapunovEquation) {
  const VerifyReport rep = verify_scenario(load_case("ahs-platoon6", {}));
  for (const char* id : {"Assumption 6.1", "Theorem 6.1", "Theorem 6.2"})
    EXPECT_EQ(condition(rep, id).verdict, design::Verdict::Holds) << id;
  const auto& l1 = condition(rep, "Lyapunov (6.15), car 1");
  EXPECT_FALSE(l1.agrees);
  EXPECT_NE(l1.note.find("1577.27"), std::string::npos) << l1.note;  // printed P_1(1,1), from A P + P A^T = -Q
  // a far smaller Q_1 breaks Theorem 6.1: car 2's coupling to car 1 then dominates
  const VerifyReport bad = verify_scenario(load_case("ahs-platoon6", {"design.Q1=1"}));
  EXPECT_EQ(condition(bad, "Theorem 6.1").verdict, design::Verdict::Fails);
}

// The certifier on the chapter-6 designs: Theorem 6.1 proved over the CSTR's
// D and over the platoon's 12-dimensional domain; the CSTR's Assumption 6.1
// refuted for certain (A_i = a_i I); the domain as data: a far larger C_A range
// refutes Theorem 6.1 with a checked counterexample; a smaller Q_1 refutes it
// for the platoon. The spacing (6.61) fails along the thesis's run by 0.411 m.
TEST(CertifyCh6, TheoremsProvedOrRefutedWithEvidence) {
  VerifyReport rep = verify_scenario(load_case("cstr", {}));
  certify_report(rep, 30.0, 2);
  EXPECT_EQ(condition(rep, "Theorem 6.1").certified.verdict, design::Certified::Proved);
  EXPECT_EQ(condition(rep, "Theorem 6.2").certified.verdict, design::Certified::Proved);
  EXPECT_EQ(condition(rep, "Assumption 6.1, tank 1").certified.verdict, design::Certified::Refuted);
  EXPECT_EQ(condition(rep, "Lyapunov (6.15), tank 2").certified.verdict, design::Certified::Proved);
  const auto& t61 = condition(rep, "Theorem 6.1");
  EXPECT_GT(t61.certified.certified_lower, 0.0);
  EXPECT_LE(t61.certified.certified_lower, t61.margin);  // a lower bound of the minimum the search found
  VerifyReport wide = verify_scenario(load_case("cstr", {"domain.CA_max=200"}));
  EXPECT_EQ(condition(wide, "Theorem 6.1").verdict, design::Verdict::Fails);
  certify_report(wide, 30.0, 2);
  const auto& w = condition(wide, "Theorem 6.1").certified;
  ASSERT_EQ(w.verdict, design::Certified::Refuted);
  EXPECT_LE(w.counterexample_margin.hi, 0.0);
  // the counterexample is in the domain and really fails
  const auto& spec = *condition(wide, "Theorem 6.1").spec;
  for (int k = 0; k < 3; ++k) {
    EXPECT_GE(w.counterexample(k), spec.domain.lo(k));
    EXPECT_LE(w.counterexample(k), spec.domain.hi(k));
  }
  EXPECT_LT(spec.margin(w.counterexample), 0.0);

  VerifyReport pl = verify_scenario(load_case("ahs-platoon6", {}));
  const auto& sp = condition(pl, "Safety spacing (6.61) along the run");
  EXPECT_EQ(sp.verdict, design::Verdict::Fails);
  EXPECT_NEAR(sp.margin, -0.411, 0.001);
  certify_report(pl, 30.0, 2);
  EXPECT_EQ(condition(pl, "Theorem 6.1").certified.verdict, design::Certified::Proved);
  EXPECT_EQ(condition(pl, "Assumption 6.1").certified.verdict, design::Certified::Proved);
  EXPECT_EQ(sp.certified.verdict, design::Certified::NotApplicable);
  VerifyReport bad = verify_scenario(load_case("ahs-platoon6", {"design.Q1=1"}));
  certify_report(bad, 30.0, 2);
  EXPECT_EQ(condition(bad, "Theorem 6.1").certified.verdict, design::Certified::Refuted);
}

// The model's bounds (model/cstr.hpp, model/vehicle.hpp): the parts the laws
// take, sum_j mu_ij(z_j) by source plus the coupling nu_i, cover the
// mismatched b-part bounds of (6.27) that the realisation stays inside.
TEST(ModelBounds, TheSuperpositionAndCouplingPartsCoverEveryBPartBound) {
  std::mt19937 rng(61);
  std::uniform_real_distribution<double> U(-3.0, 3.0);
  const Matd<2, 2> T2 = (Matd<2, 2>() << 1, 0, -0.1, 1).finished();
  const CstrBounds cb{T2.inverse()};
  const PlatoonBounds printed = PlatoonBounds::printed6(Matd<3, 3>::Identity());
  const PlatoonBounds pattern = PlatoonBounds::pattern(9, Matd<3, 3>::Identity());
  for (int k = 0; k < 2000; ++k) {
    Vecd<2> z[3];
    for (auto& zi : z) zi = Vecd<2>(U(rng), U(rng));
    double need = 0.0, have = cb.nu(0.0, z);
    for (int i = 0; i < 3; ++i) {
      need += cb.delta(i, 0.0, z)(1);
      have += cb.mu_from(i, 0.0, z[i]);
      EXPECT_NEAR(cb.delta(i, 0.0, z, 0.9)(1), 0.9 * cb.delta(i, 0.0, z)(1), 1e-12 * (1 + cb.delta(i, 0.0, z)(1)));
    }
    EXPECT_GE(have, need - 1e-12 * need) << k;
    for (const PlatoonBounds* b : {&printed, &pattern}) {
      Vecd<3> zv[9];
      for (auto& zi : zv) zi = Vecd<3>(U(rng), U(rng), U(rng));
      double nb = 0.0, hb = 0.0;
      for (std::size_t i = 0; i < b->n; ++i) {
        nb += b->delta(i, true, 0.0, zv);
        hb += b->mu_from(i, 0.0, zv[i]) + b->nu(i, zv);
      }
      EXPECT_NEAR(hb, nb, 1e-12 * (1 + nb)) << k;  // (6.27): an exact split for the platoon
      EXPECT_GT(nb, 0.0);
    }
  }
}

TEST(PlatoonBounds, ThePrintedTablesStraightLineCodeIsTheWalkOverItsTermsBitForBit) {
  // delta_i^a, delta_i^b and mu_from(j) of the printed six-car bounds are
  // compiled from the table (model/vehicle.hpp, detail::eval_term); the walk
  // over the term records (for_each_term_to/from, BoundTerm::eval) is the
  // definition: the same sums in the same order, the same bits
  const PlatoonBounds b = PlatoonBounds::printed6(Matd<3, 3>::Identity());
  ASSERT_TRUE(b.is_printed6());
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int k = 0; k < 200; ++k) {
    Vecd<3> z[6];
    for (auto& zi : z) zi = Vecd<3>(u(gen), u(gen), u(gen));
    for (std::size_t i = 0; i < 6; ++i) {
      for (const bool part : {false, true}) {
        double walk = 0.0;
        b.for_each_term_to(i, [&](const BoundTerm& t) {
          if (t.b_part == part) walk += t.eval(z[static_cast<std::size_t>(t.source)]);
        });
        if (part) walk += b.nu(i, z);
        EXPECT_EQ(b.delta(i, part, 0.0, z), walk) << "vehicle " << i << (part ? " b" : " a");
      }
      double from = 0.0;
      b.for_each_term_from(i, [&](const BoundTerm& t) {
        if (t.b_part) from += t.eval(z[i]);
      });
      EXPECT_EQ(b.mu_from(i, 0.0, z[i]), from) << "source " << i;
    }
  }
  // the index of a caller's table keeps each vehicle's terms in table order
  const BoundTerm terms[] = {{1, 0, false, BoundTerm::Shape::Abs, 1.0, 0}, {0, 1, false, BoundTerm::Shape::Abs, 2.0, 1},
                             {1, 1, false, BoundTerm::Shape::Abs, 3.0, 2}};
  const PlatoonBounds c{terms, 3, 2, false, Matd<3, 3>::Identity()};
  ASSERT_TRUE(c.indexed);
  std::vector<double> order;
  c.for_each_term_to(1, [&](const BoundTerm& t) { order.push_back(t.c); });
  EXPECT_EQ(order, (std::vector<double>{1.0, 3.0}));
}

TEST(Platoon, ThePatternBoundsGiveABandedClosedLoopJacobianAndTheBandedSolverAgreesWithTheDenseOne) {
  // ten vehicles, the pattern bounds: every entry of the dense autodiff
  // Jacobian outside the band (5, 2) is zero, the grouped autodiff of the band
  // (ad_jacobian_banded: 8 colours, one AD<8> evaluation) equals it inside
  const Scenario sc = load_case("ahs-platoon", {"platoon.vehicles=10", "sim.T=0.3", "sim.output_dt=0.01",
                                                "sim.solver=rosenbrock4"});
  PlatoonLoop L;
  build_platoon(sc, L);
  const PlatoonLoop::State s = platoon_initial_state(L);
  const std::size_t n = s.size(), ml = 5, mu = 2, w = ml + mu + 1;
  std::vector<double> J(n * n), band(n * w), df(n), dfb(n);
  sim::ad_jacobian(L, 0.4, s, J.data(), df.data());
  sim::ad_jacobian_banded(L, 0.4, s, ml, mu, band.data(), dfb.data());
  for (std::size_t r = 0; r < n; ++r)
    for (std::size_t c = 0; c < n; ++c) {
      const bool in_band = c + ml >= r && c <= r + mu;
      if (!in_band) EXPECT_EQ(J[r * n + c], 0.0) << "J(" << r << ", " << c << ") outside the band";
      else EXPECT_NEAR(band[r * w + (c + ml - r)], J[r * n + c], 1e-12 * (1.0 + std::abs(J[r * n + c])));
    }
  // the case's run takes the banded solver; the dense one (the same method) agrees to the tolerances
  const CaseRun banded = run_scenario(sc);
  ASSERT_TRUE(banded.result.ok()) << banded.result.message;
  EXPECT_EQ(banded.result.jacobian_lower, 5);  // the run took the banded solve
  EXPECT_EQ(banded.result.jacobian_upper, 2);
  sim::SimConfig cfg = sim_config(sc);  // bandwidths unset: dense
  PlatoonLoop D;
  build_platoon(sc, D);
  const sim::SimResult dense = sim::simulate(D, platoon_initial_state(D), cfg);
  ASSERT_EQ(dense.jacobian_lower, -1);
  ASSERT_EQ(dense.rows, banded.result.rows);
  ASSERT_EQ(dense.columns, banded.result.columns);
  for (std::size_t k = 0; k < dense.rows; ++k)  // every recorded value, to the solver's tolerance (rtol 1e-7)
    for (std::size_t c = 0; c < dense.columns.size(); ++c)
      EXPECT_NEAR(banded.result.at(k, c), dense.at(k, c), 1e-5 * (1.0 + std::abs(dense.at(k, c))))
          << dense.columns[c] << " at row " << k;
  EXPECT_GT(banded.result.jacobian_evaluations, 0);
}

// ---- the quasi-decentralised platoon over V2V (cases/v2v_network.hpp, docs/v2v.md) ----

TEST(V2VNetwork, APacketArrivesDSamplesLaterUnlessLostAndIsHeldUntilTheNext) {
  V2VNetwork net;
  const std::size_t N = 3;
  net.configure(N, 0.025, 0.01, 0.0, 7);  // tau = 2.5 samples: rounded up to D = 3
  EXPECT_EQ(net.delay_samples(), 3u);
  std::vector<double> x(3 * N);
  for (int k = 0; k < 10; ++k) {
    for (std::size_t j = 0; j < x.size(); ++j) x[j] = 100.0 * k + static_cast<double>(j);
    net.step(0.01 * k, x.data());
    net.step(0.01 * k, x.data());  // the same sample again: nothing new
    for (std::size_t i = 1; i < N; ++i) {
      if (k < 3) {
        EXPECT_EQ(net.held(i), Vecd<3>::Zero()) << "before the first packet: the predecessor's equilibrium";
      } else {  // vehicle i holds x_(i-1) sent at sample k - 3
        const double base = 100.0 * (k - 3) + 3.0 * static_cast<double>(i - 1);
        EXPECT_EQ(net.held(i), Vecd<3>(base, base + 1, base + 2)) << "k = " << k << ", i = " << i;
      }
    }
  }
  EXPECT_EQ(net.sent(), 20);
  EXPECT_EQ(net.delivered(), 14);  // samples 0..6 of 10 have arrived, for 2 receivers
  V2VNetwork exact;
  exact.configure(N, 0.03, 0.01, 0.0, 7);  // 3 samples exactly (tau/Ts = 2.9999999999999996)
  EXPECT_EQ(exact.delay_samples(), 3u);
  // losses: independent, at the rate p, and a lost packet keeps the older one held
  V2VNetwork lossy;
  lossy.configure(2, 0.0, 0.01, 0.3, 11);
  long changed = 0;
  Vecd<3> last = Vecd<3>::Zero();
  for (int k = 0; k < 20000; ++k) {
    const double v[6] = {static_cast<double>(k + 1), 0, 0, 0, 0, 0};
    lossy.step(0.01 * k, v);
    const Vecd<3> h = lossy.held(1);
    EXPECT_TRUE(h == last || h(0) == k + 1) << "a receiver holds the newest packet that arrived";
    changed += h != last ? 1 : 0;
    last = h;
  }
  EXPECT_NEAR(static_cast<double>(lossy.delivered()) / 20000.0, 0.7, 0.01);
  EXPECT_EQ(changed, lossy.delivered());
  V2VNetwork dead;
  dead.configure(2, 0.0, 0.01, 1.0, 11);
  const double v[6] = {1, 2, 3, 4, 5, 6};
  for (int k = 0; k < 1000; ++k) dead.step(0.01 * k, v);
  EXPECT_EQ(dead.delivered(), 0);
  EXPECT_EQ(dead.held(1), Vecd<3>::Zero());
}

TEST(PlatoonV2V, WithNoDelayAndNoLossItIsTheFullInformationLaw) {
  // the first-order (6.28) sampled, with tau = 0, p = 0: at every sample u_i is
  // (6.28) on x_i plus the exact cancellation of the predecessor's coupling on
  // sigma_i, [T Xi_i(i-1)(x_(i-1)(t_k))]^b = -T(2,0) x_(i-1)2(t_k), through B2
  const std::vector<std::string> sets = {"sim.mode=sampled", "sim.T=2", "network.v2v=on", "network.tau=0",
                                         "network.p=0"};
  const Scenario sc = load_case("ahs-platoon6", sets);
  const CaseRun run = run_scenario(sc);
  ASSERT_TRUE(run.result.ok()) << run.result.message;
  PlatoonLoop L;
  build_platoon(sc, L);
  const auto& r = run.result;
  const Vehicle& p = L.plant.p;
  const Matd<3, 3>& T = L.controller.T;
  const double B2 = (T * p.B())(2);
  double worst = 0.0, cancelled = 0.0;
  long samples = 0;
  // the samples: every 10th row of the 1 ms grid (the last row, t = T, holds the sample before it)
  for (std::size_t row = 0; row + 1 < r.rows; row += 10) {
    const double t = r.at(row, 0);
    std::vector<Vecd<3>> x(6);
    std::vector<double> flat(18);
    for (std::size_t i = 0; i < 6; ++i) {
      x[i] = p.error(r.at(row, r.column(fmt::format("gap{}", i + 1))), r.at(row, r.column(fmt::format("v{}", i + 1))),
                     r.at(row, r.column(fmt::format("f{}", i + 1))));
      for (int k = 0; k < 3; ++k) flat[3 * i + static_cast<std::size_t>(k)] = x[i](k);
    }
    const GlobalStateView<3, double> view(flat.data(), 6);
    for (std::size_t i = 0; i < 6; ++i) {
      const double u_dec = L.controller.laws[i].control(t, view.local(i))(0);  // (6.28) on x_i
      const double coupling = i == 0 ? 0.0 : -T(2, 0) * x[i - 1](1);  // the leader's error is 0
      const double want = u_dec - coupling / B2;
      const double got = r.at(row, r.column(fmt::format("u{}", i + 1)));
      worst = std::max(worst, std::abs(got - want) / std::max(1.0, std::abs(want)));
      cancelled = std::max(cancelled, std::abs(coupling / B2));
    }
    ++samples;
  }
  EXPECT_EQ(samples, 200);
  EXPECT_LT(worst, 1e-12);
  EXPECT_GT(cancelled, 100.0);  // the term is there: not a law equal to (6.28) by accident (N)
}

TEST(PlatoonV2V, WhenEveryPacketIsLostItIsTheDecentralisedLaw) {
  // p = 1: nothing arrives, every vehicle holds 0 and runs the decentralised
  // law: the same run, bit for bit, as network.v2v = off (super-twisting, and
  // the first-order (6.28))
  for (const char* base : {"ahs-platoon6-v2v", "ahs-platoon6"}) {
    std::vector<std::string> on = {"sim.mode=sampled", "sim.T=3", "network.v2v=on", "network.p=1", "network.tau=0.1"};
    std::vector<std::string> off = {"sim.mode=sampled", "sim.T=3", "network.v2v=off"};
    const CaseRun a = run_scenario(load_case(base, on)), b = run_scenario(load_case(base, off));
    ASSERT_EQ(a.result.rows, b.result.rows);
    EXPECT_EQ(a.result.data, b.result.data) << base;
    EXPECT_EQ(a.metrics.at("v2v").at("packets_delivered").get<long>(), 0);
    // and with packets arriving it is another run
    const CaseRun c = run_scenario(load_case(base, {"sim.mode=sampled", "sim.T=3", "network.v2v=on", "network.p=0"}));
    EXPECT_NE(c.result.data, b.result.data) << base;
  }
  EXPECT_THROW(run_scenario(load_case("ahs-platoon6", {"network.v2v=on"})), InputError);  // continuous
  EXPECT_THROW(load_case("ahs-platoon6-v2v", {"network.p=1.5"}), InputError);
}

TEST(PlatoonV2V, OnThePlantTheFreshCancellationRemovesThePredecessorsCouplingFromSigmaDot) {
  // without uncertainty, at every sample: sigma_i' from the plant's own
  // right-hand side (3.95)-(3.97) equals T_3 (A x_i + Xi_ii(x_i)) + B2 (u_i^(6.28) - 220):
  // the predecessor's Xi_i(i-1) is gone from sigma_i' (tau = 0, p = 0); with
  // the link off it is there, T_3 Xi_i(i-1)(x_(i-1)) = -T_31 x_(i-1)2
  for (const bool on : {true, false}) {
    const std::vector<std::string> sets = {"sim.mode=sampled", "sim.T=1", "uncertainty.enabled=off",
                                           std::string("network.v2v=") + (on ? "on" : "off"), "network.tau=0", "network.p=0"};
    const Scenario sc = load_case("ahs-platoon6", sets);
    const CaseRun run = run_scenario(sc);
    ASSERT_TRUE(run.result.ok()) << run.result.message;
    PlatoonLoop L;
    build_platoon(sc, L);
    const auto& r = run.result;
    const Vehicle& p = L.plant.p;
    const Matd<3, 3>& T = L.controller.T;
    const Matd<3, 3> A = p.A();
    const double B2 = (T * p.B())(2);
    double worst = 0.0, coupling = 0.0;
    for (std::size_t row = 10; row + 1 < r.rows; row += 10) {
      const double t = r.at(row, 0);
      std::vector<double> s(18), u(6), ds(18), flat(18);
      for (std::size_t i = 0; i < 6; ++i) {
        s[3 * i] = r.at(row, r.column(fmt::format("gap{}", i + 1)));
        s[3 * i + 1] = r.at(row, r.column(fmt::format("v{}", i + 1)));
        s[3 * i + 2] = r.at(row, r.column(fmt::format("f{}", i + 1)));
        u[i] = r.at(row, r.column(fmt::format("u{}", i + 1)));
        const Vecd<3> x = p.error(s[3 * i], s[3 * i + 1], s[3 * i + 2]);
        for (int k = 0; k < 3; ++k) flat[3 * i + static_cast<std::size_t>(k)] = x(k);
      }
      L.plant.derivative(t, s.data(), u.data(), ds.data());
      const GlobalStateView<3, double> view(flat.data(), 6);
      for (std::size_t i = 1; i < 6; ++i) {
        const Vecd<3> x(flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]);
        const Vecd<3> xdot(ds[3 * i] - p.beta * ds[3 * i + 1], ds[3 * i + 1], ds[3 * i + 2] / 1000.0);  // (6.62)-(6.64)
        const double sdot = T.row(2).dot(xdot);
        const double u_dec = L.controller.laws[i].control(t, view.local(i))(0);  // (6.28) on x_i
        const double without = T.row(2).dot(A * x + p.Xi_ii(x)) + B2 * (u_dec - p.cruise_force());
        const double gamma = -T(2, 0) * flat[3 * (i - 1) + 1];
        const double miss = on ? sdot - without : sdot - without - gamma;
        worst = std::max(worst, std::abs(miss) / (1.0 + std::abs(sdot)));
        coupling = std::max(coupling, std::abs(gamma));
      }
    }
    EXPECT_LT(worst, 1e-9) << (on ? "v2v on" : "v2v off");
    EXPECT_GT(coupling, 1.0);  // the coupling is there to be cancelled
  }
}
