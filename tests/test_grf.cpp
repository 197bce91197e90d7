// Chapter 5: the generalised-regular-form SMC, its design checks, the curve
// reference, the six wmr-ch5 cases, and a user system outside the thesis.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "loop_checks.hpp"
#include "registry.hpp"
#include "wmr_ch5_loop.hpp"
#include "smc/control/grf_smc.hpp"
#include "smc/core/interval_ad.hpp"
#include "smc/design/grf_checks.hpp"
#include "smc/design/involutivity.hpp"
#include "smc/model/curve_reference.hpp"
#include "smc/model/curves.hpp"
#include "smc/model/wmr_error.hpp"
#include "smc/model/wmr_grf.hpp"
#include "smc/sim/feedback_loop.hpp"
#include "smc/sim/grf_law.hpp"
#include "smc/sim/simulate.hpp"

using namespace smc;
using namespace smc::cases;

namespace {
std::mt19937 rng(2024);
double uni(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
struct Stopping {  // x = t - t^2/2: v_r = |1 - t| reaches 0 at t = 1
  template <class T>
  Vec<T, 2> operator()(const T& t) const {
    return Vec<T, 2>(t - 0.5 * t * t, T(0.0) * t);
  }
  std::array<double, 0> breakpoints() const { return {}; }
};
struct NarrowDip {  // x = (t - tc)^3 / 3 + 1e-9 t: v_r = (t - tc)^2 + 1e-9, a dip between grid points
  static inline long evaluations = 0;
  template <class T>
  Vec<T, 2> operator()(const T& t) const {
    ++evaluations;
    const T s = t - 1234.5678;
    return Vec<T, 2>(s * s * s / 3.0 + 1e-9 * t, T(0.0) * t);
  }
  std::array<double, 0> breakpoints() const { return {}; }
};
struct Linear {  // constant input matrix: always involutive
  static constexpr int nx = 3, nu = 2;
  template <class T> Vec<T, 3> F(double, const Vec<T, 3>& x) const { return x; }
  template <class T> Mat<T, 3, 2> G(double, const Vec<T, 3>&) const {
    Mat<T, 3, 2> g;
    g << T(0), T(0), T(1), T(0), T(0), T(1);
    return g;
  }
};
struct OtherSigma {
  template <class T> Vec<T, 1> operator()(const Vec<T, 2>& x) const { return Vec<T, 1>(x(1) + 2.0 * x(0)); }
};
const char* kCh5[] = {"wmr-ch5-lemniscate-nominal", "wmr-ch5-lemniscate-uncertain", "wmr-ch5-corner-nominal",
                      "wmr-ch5-corner-uncertain",   "wmr-ch5-experiment-nominal",   "wmr-ch5-experiment-uncertain"};
}  // namespace

TEST(GrfSmc, GammaByAutodiffEqualsFiniteDifferencesAndCorrectedPrintedForms) {
  // the law reads WmrGrfSigma's closed-form J (value_and_jacobian): it equals
  // autodiff's, and Gamma_G = J G, Gamma_F = J F the difference quotients
  const WmrGrfSigma sg{1.0, 1.0, 0.01};
  const WmrGrfErrorSystem sys{0.3, 0.7};
  GrfSmc<WmrGrfErrorSystem, WmrGrfSigma> ctl;
  ctl.sigma = sg;
  for (int k = 0; k < 200; ++k) {
    const Vecd<3> x(uni(-1, 1), uni(-1, 1), uni(-3, 3));
    const auto ad = value_and_jacobian<3>([&](const auto& xa) { return sg(xa); }, x);
    const auto closed = sg.value_and_jacobian(x);
    EXPECT_LT((closed.jacobian - ad.jacobian).cwiseAbs().maxCoeff(), 1e-14 * (1.0 + ad.jacobian.cwiseAbs().maxCoeff()));
    EXPECT_EQ(closed.value, sg(x));  // the same sigma, bit for bit
    const auto r = ctl.gammas(sys, 0.0, x);
    Matd<2, 3> Jfd;
    for (int j = 0; j < 3; ++j) {
      Vecd<3> xp = x, xm = x;
      xp(j) += 1e-6;
      xm(j) -= 1e-6;
      Jfd.col(j) = (sg(xp) - sg(xm)) / 2e-6;
    }
    EXPECT_LT((r.Gamma_G - Jfd * sys.G(0, x)).cwiseAbs().maxCoeff(), 1e-7);
    EXPECT_LT((r.Gamma_F - Jfd * sys.F(0, x)).cwiseAbs().maxCoeff(), 1e-7);
    // (5.48) as printed is right
    const double s2 = 0.01 + x(0) * x(0) + x(1) * x(1), s = std::sqrt(s2);
    Matd<2, 2> G48;
    G48 << -1.0, x(0), x(0) * x(1) / (s2 * s), -x(1) / s - 1.0;
    EXPECT_LT((r.Gamma_G - G48).cwiseAbs().maxCoeff(), 1e-12);
    // (5.47) row 2 needs (c + x1^2 + x21^2)^{3/2} in the denominator, not the printed square root
    const double f2 = ((0.01 + x(1) * x(1)) * 0.3 * std::sin(x(2)) - x(0) * x(1) * 0.3 * std::cos(x(2))) / (s2 * s) + 0.7;
    EXPECT_NEAR(r.Gamma_F(1), f2, 1e-12);
    EXPECT_NEAR(r.Gamma_F(0), 0.3 * std::cos(x(2)), 1e-12);
  }
}

TEST(GrfSmc, TheBoundsTakeAnyScalarAndTheirAutodiffGradientIsTheDifferenceQuotient) {
  // (5.43)-(5.44) on the scalar of x: double for the law, autodiff for checks
  const WmrGrfDelta delta{5e-5};
  const WmrGrfMu mu{};
  const WmrGrfErrorSystem sys{0.4, 0.7};
  for (int k = 0; k < 50; ++k) {
    const Vecd<3> x(uni(-1, 1), uni(-0.9, 0.9), uni(-3, 3));
    const auto d = value_and_jacobian<3>([&](const auto& xa) { return Vec<typename std::decay_t<decltype(xa)>::Scalar, 1>(delta(sys, 0.0, xa)); }, x);
    const auto m = value_and_jacobian<3>([&](const auto& xa) { return Vec<typename std::decay_t<decltype(xa)>::Scalar, 1>(mu(sys, 0.0, xa)); }, x);
    EXPECT_DOUBLE_EQ(d.value(0), delta(sys, 0.0, x));  // within 4 ulp: Eigen sums a double norm with SIMD
    EXPECT_DOUBLE_EQ(m.value(0), mu(sys, 0.0, x));
    for (int j = 0; j < 3; ++j) {
      const double h = 1e-6;
      Vecd<3> xp = x, xm = x;
      xp(j) += h;
      xm(j) -= h;
      EXPECT_NEAR(d.jacobian(0, j), (delta(sys, 0.0, xp) - delta(sys, 0.0, xm)) / (2 * h), 1e-6) << j;
      EXPECT_NEAR(m.jacobian(0, j), (mu(sys, 0.0, xp) - mu(sys, 0.0, xm)) / (2 * h), 1e-6) << j;
    }
  }
}

TEST(GrfSmc, ReachingConditionWithBoundsHoldsForEveryAdmissibleUncertainty) {
  // (5.28)-(5.32): sigma^T sigma' <= -eta ||sigma|| for any Psi, Phi within the bounds.
  WmrGrfController ctl;
  ctl.sigma = WmrGrfSigma{1.0, 1.0, 0.01};
  ctl.delta = WmrGrfDelta{5e-5};
  ctl.eta = Vecd<2>::Constant(5.0);
  ctl.law.kind = SwitchingKind::UnitVector;
  for (int k = 0; k < 300; ++k) {
    const WmrGrfErrorSystem sys{uni(0.05, 1.0), uni(-2, 2)};
    const Vecd<3> x(uni(-1, 1), uni(-0.9, 0.9), uni(-3, 3));
    const auto r = ctl.compute(sys, 0.0, x);
    ASSERT_EQ(r.status, ControlStatus::Ok);
    const double d = ctl.delta(sys, 0.0, x), m = ctl.mu(sys, 0.0, x);
    Vecd<3> psi(uni(-1, 1), uni(-1, 1), uni(-1, 1));
    psi *= uni(0, 1) * d / psi.norm();
    Vecd<2> phi(uni(-1, 1), uni(-1, 1));
    phi *= uni(0, 1) * m / phi.norm();
    const Vecd<2> sdot = r.J * (sys.F(0, x) + sys.G(0, x) * (r.u + phi) + psi);  // (5.28)
    EXPECT_LE(r.sigma.dot(sdot), -5.0 * r.sigma.norm() * (1 - 1e-9)) << x.transpose();  // (5.32)
  }
}

TEST(CurveReference, VelocitiesFromNestedAutodiffMatchTheCurve) {
  const CurveReference<LemniscateCurve> L{};
  for (double t = 0.1; t < 12; t += 0.37) {
    const auto p = L.at(t);
    const double w1 = kPi / 3, w2 = 2 * kPi / 3;
    EXPECT_NEAR(p.dp(0), w1 * std::cos(w1 * t), 1e-12);
    EXPECT_NEAR(p.dp(1), w2 * std::cos(w2 * t), 1e-12);
    EXPECT_NEAR(p.ddp(1), -w2 * w2 * std::sin(w2 * t), 1e-12);
    // omega_r is the derivative of the heading atan2(y', x')
    const double h = 1e-6;
    const double dth = std::remainder(L.start_pose(t + h)(2) - L.start_pose(t - h)(2), 2 * kPi) / (2 * h);
    EXPECT_NEAR(p.omega, dth, 1e-5);
  }
  EXPECT_NEAR(L.start_pose(0)(2), std::atan(2.0), 1e-15);
  // the corrected corner is continuous at both breakpoints, with its heading
  const CurveReference<CornerCurve> C{};
  for (double b : C.curve.breakpoints()) {
    EXPECT_LT((C.at(b - 1e-9).p - C.at(b).p).norm(), 1e-8);
    EXPECT_NEAR(C.at(b - 1e-9).v, C.at(b).v, 1e-6);
  }
  EXPECT_NEAR(C.start_pose(2.0)(2), kPi / 2, 1e-12);  // the heading atan2(y', x')
  EXPECT_NEAR(C.start_pose(6.0)(2), 0.0, 1e-12);
  // (5.65): q_ry(0) = 4.39e-5 (errata)
  EXPECT_NEAR(CurveReference<ExperimentCurve>{}.at(0.0).p(1), 4.39e-5, 1e-7);
}

// v_r(t) on intervals (the certified Assumption 5.3): the enclosure over a
// random interval of t holds the speed at points inside it, for the three
// curves, with intervals across the corner's two breakpoints; on a point it
// is the speed of the nested-autodiff reference.
template <class Curve>
void speed_encloses(const Curve& curve, double t0, double t1) {
  const CurveReference<Curve> ref{curve};
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(t0, t1), w(0.0, 0.5);
  for (int k = 0; k < 300; ++k) {
    const double a = u(gen), b = a + w(gen);
    const Interval e = ref.speed(Interval(a, b));
    for (int q = 0; q <= 20; ++q) {
      const double t = a + (b - a) * q / 20.0;
      const double v = ref.at(t).v;
      ASSERT_TRUE(e.lo <= v && v <= e.hi) << "t = " << t << " in [" << a << ", " << b << "]: v_r = " << v
                                          << " outside [" << e.lo << ", " << e.hi << "]";
    }
    EXPECT_NEAR(ref.speed(a), ref.at(a).v, 1e-15 * (1.0 + ref.at(a).v));
    // and the position over the interval holds the positions inside (a branch
    // of the corner alone would not, across a breakpoint)
    const Vec<Interval, 2> p = curve(Interval(a, b));
    for (int q = 0; q <= 20; ++q) {
      const Vecd<2> pt = curve(a + (b - a) * q / 20.0);
      for (int i = 0; i < 2; ++i) ASSERT_TRUE(p(i).lo <= pt(i) && pt(i) <= p(i).hi) << "t in [" << a << ", " << b << "]";
    }
  }
}
TEST(CurveReference, SpeedEnclosuresOnIntervalsHoldTheSpeed) {
  speed_encloses(LemniscateCurve{}, 0.0, 12.0);
  speed_encloses(CornerCurve{}, 2.5, 5.0);  // the breakpoints 4 - beta = 3.19 and 4
  speed_encloses(ExperimentCurve{}, 0.0, 40.0);
  // an interval holding a breakpoint takes the hull of both branches: still tight
  const CurveReference<CornerCurve> C{};
  const Interval across = C.speed(Interval(3.9, 4.1));
  EXPECT_LT(across.hi - across.lo, 0.2);
}

// The declared Assumption 5.3 of chapter 5 is the factored form
// |x1| sin(a(|x1|)) (v_r(t) - V_m) of (5.22): at random (t, x1) it equals
// -varsigma_3 - x1 F1^s computed from the model (5.36) on S, with v_r(t) of
// the reference.
TEST(GrfConditions, Assumption53DeclaredFormIsTheModelsMargin) {
  const auto sc = load_case("wmr-ch5-corner-nominal", {});
  const VerifyReport rep = verify_scenario(sc);
  const ConditionReport* c = rep.find("Assumption 5.3");
  ASSERT_NE(c, nullptr);
  ASSERT_TRUE(c->spec);
  const double Vm = sc.number("reference.V_m"), k2 = sc.number("controller.k2"), cc = sc.number("controller.c");
  const CurveReference<CornerCurve> ref{CornerCurve{sc.number("reference.beta")}};
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> ut(0.0, sc.number("sim.T")), ux(-1.0, 1.0);
  for (int k = 0; k < 500; ++k) {
    const double t = ut(gen), x1 = ux(gen);
    const CurvePoint cp = ref.at(t);
    const double a = x1 / (k2 * std::sqrt(cc + x1 * x1));
    const Vecd<3> x(x1, 0.0, -a);  // on S
    const double F1s = WmrGrfErrorSystem{cp.v, cp.omega}.F(t, x)(0);
    const double s3 = Vm * std::sin(std::abs(a)) * std::abs(x1);  // (5.51)
    EXPECT_NEAR(c->spec->margin(Eigen::Vector2d(t, x1)), -s3 - x1 * F1s, 1e-13) << "t = " << t << ", x1 = " << x1;
  }
}

TEST(CurveReference, ACurveThatStopsIsRejected) {
  const auto m = CurveReference<Stopping>{}.min_speed(0.0, 2.0, 1e-3);
  EXPECT_LT(m.v, 1e-9);
  EXPECT_NEAR(m.t, 1.0, 1e-9);
  // through a scenario: a corner so sharp that v_r drops below V_m
  try {
    run_scenario(load_case("wmr-ch5-corner-nominal", {"reference.beta=1e-6"}));
    ADD_FAILURE() << "not rejected";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("V_m"), std::string::npos) << e.what();
  }
}

TEST(CurveReference, ALongHorizonIsScannedOnBoundedSamplesAndTheDipStillFound) {
  // 3000 s at dt = 1 ms would be 3e6 evaluations (the fuzzer's sim.T = 2070 took > 25 s
  // under ASan); the grid widens to 0.03 s and golden-section search finds the dip.
  NarrowDip::evaluations = 0;
  const auto m = CurveReference<NarrowDip>{}.min_speed(0.0, 3000.0, 1e-3);
  EXPECT_LE(NarrowDip::evaluations, CurveReference<NarrowDip>::kMaxSpeedSamples + 200);
  EXPECT_LT(m.v, 1e-8);  // the grid alone sees (0.0078)^2 = 6e-5
  EXPECT_NEAR(m.t, 1234.5678, 1e-3);
}

TEST(WmrCh5, IdealUnitVectorLawReachesBeforeSigma0OverEta) {
  for (const char* c : kCh5) {
    const double bound = run_scenario(load_case(c, {"sim.T=0.01"})).metrics["reaching_bound"].get<double>();
    const auto run = run_scenario(load_case(
        c, {"controller.switching=unit-vector", "sim.mode=sampled", "sim.Ts=1e-4", "sim.output_dt=1e-4",
            "sim.T=" + std::to_string(bound + 0.05)}));
    ASSERT_TRUE(run.result.ok()) << c << ": " << run.result.message;
    ASSERT_TRUE(run.result.reaching_time.has_value()) << c;
    EXPECT_LE(*run.result.reaching_time, bound) << c;
    EXPECT_GT(*run.result.reaching_time, 0.5 * bound) << c;  // and not trivially
  }
}

TEST(WmrCh5, RealisedUncertaintiesRespectTheirBounds) {
  for (const char* c : kCh5) {
    const auto run = run_scenario(load_case(c, {}));
    ASSERT_TRUE(run.result.ok()) << c;
    const auto& r = run.result;
    const std::size_t cp = r.column("Psi1"), cd = r.column("delta"), c1 = r.column("Phi1"), c2 = r.column("Phi2"),
                      cm = r.column("mu");
    for (std::size_t i = 0; i < r.rows; ++i) {
      EXPECT_LE(std::abs(r.at(i, cp)), r.at(i, cd) + 1e-15);              // |Psi1| <= delta (5.43)
      EXPECT_LE(std::hypot(r.at(i, c1), r.at(i, c2)), r.at(i, cm) + 1e-15);  // ||Phi|| <= mu (5.44)
    }
    if (std::string(c).ends_with("uncertain")) {
      EXPECT_GT(max_abs(r, {"Psi1", "Psi21", "Phi1", "Phi2"}), 1e-3) << c;
    }
  }
  // a realisation above its bound is visible in the metrics
  const auto bad = run_scenario(load_case("wmr-ch5-lemniscate-uncertain", {"uncertainty.phi_gain=1.5", "sim.T=2"}));
  EXPECT_GT(bad.metrics["max_Phi_norm_minus_mu"].get<double>(), 0.0);
}

TEST(WmrCh5, NominalLemniscateTracksBelowOneMicrometre) {
  const auto run = run_scenario(load_case("wmr-ch5-lemniscate-nominal", {}));
  ASSERT_TRUE(run.result.ok());
  EXPECT_LT(run.metrics["pos_err_max_after_2s"].get<double>(), 1e-6);
  // the integrated reference (5.34) stays on the curve
  const CurveReference<LemniscateCurve> L{};
  const auto& r = run.result;
  for (std::size_t i = 0; i < r.rows; i += 250) {
    const auto p = L.at(r.at(i, 0));
    EXPECT_NEAR(r.at(i, r.column("qrx")), p.p(0), 1e-7);
    EXPECT_NEAR(r.at(i, r.column("qry")), p.p(1), 1e-7);
  }
}

TEST(WmrCh5, UncertainRunsStillTrack) {
  for (const char* c : {"wmr-ch5-lemniscate-uncertain", "wmr-ch5-corner-uncertain", "wmr-ch5-experiment-uncertain"}) {
    const auto run = run_scenario(load_case(c, {}));
    ASSERT_TRUE(run.result.ok()) << c;
    EXPECT_LT(run.metrics["final_state_norm"].get<double>(), 1e-3) << c;
  }
}

TEST(Verify, ThesisDesignFindings) {
  const VerifyReport rep = verify_scenario(load_case("wmr-ch5-lemniscate-uncertain", {}));
  auto find = [&](const std::string& id) -> const ConditionReport& {
    for (const auto& c : rep.conditions)
      if (c.id == id) return c;
    throw std::runtime_error("no condition " + id);
  };
  EXPECT_EQ(find("Definition 5.1").verdict, design::Verdict::Holds);
  EXPECT_EQ(find("Assumption 5.2").verdict, design::Verdict::Holds);
  EXPECT_EQ(find("Theorem 5.1").verdict, design::Verdict::Holds);
  EXPECT_EQ(find("Assumption 5.3").verdict, design::Verdict::Holds);
  EXPECT_EQ(find("Bound (5.24)").verdict, design::Verdict::Holds);
  // (5.18) fails for k2 = 1: sup |d phi_2/d x21| = 1/(3 sqrt(3 c)) = 1.9245 at |x1| = |x21| = sqrt(c)
  const auto& l = find("Lemma 5.1");
  EXPECT_EQ(l.verdict, design::Verdict::Fails);
  EXPECT_NEAR(l.margin, 1.0 - 1.0 / (3.0 * std::sqrt(3.0 * 0.01)), 1e-6);
  EXPECT_FALSE(l.agrees);
  // the error system has no classical regular form
  EXPECT_EQ(find("Classical regular form (5.36)").verdict, design::Verdict::Fails);
  EXPECT_TRUE(find("Classical regular form (5.36)").agrees);
  // and with k2 = 3 > 1.9245 the Lemma holds
  const VerifyReport ok = verify_scenario(load_case("wmr-ch5-lemniscate-uncertain", {"controller.k2=3"}));
  ASSERT_NE(ok.find("Lemma 5.1"), nullptr);
  EXPECT_EQ(ok.find("Lemma 5.1")->verdict, design::Verdict::Holds);
}

// (5.18) certified: the enclosure of sup |d phi_2/d x21| holds the analytic
// 1/(3 sqrt(3 c)) = 1.9245, so k2 = 1 is refuted and k2 = 3 proved; w of
// (5.55) positive on [1e-3, r_max]; no classical regular form.
TEST(Verify, CertifiedChapter5Findings) {
  const VerifyReport rep = verify_scenario(load_case("wmr-ch5-lemniscate-uncertain", {}));
  // with a budget of boxes, not seconds: a verdict must not depend on the machine's speed
  design::CertifyOptions boxes;
  boxes.seconds = 600.0;
  boxes.max_boxes = 400000;
  const auto cert = [&](const VerifyReport& r, const char* id) { return design::certify(*r.find(id)->spec, boxes); };
  design::CertifyOptions few = boxes;  // the sups of (5.18): 20 000 boxes each enclose them well enough to decide
  few.max_boxes = 20000;
  const auto l = design::certify(*rep.find("Lemma 5.1")->spec, few);
  EXPECT_EQ(l.verdict, design::Certified::Refuted);
  const double exact = 1.0 - 1.0 / (3.0 * std::sqrt(3.0 * 0.01));
  EXPECT_LE(l.counterexample_margin.lo, exact);
  EXPECT_GE(l.counterexample_margin.hi, exact);
  EXPECT_EQ(cert(rep, "Theorem 5.1").verdict, design::Certified::Proved);
  EXPECT_EQ(cert(rep, "Classical regular form (5.36)").verdict, design::Certified::Refuted);
  EXPECT_FALSE(rep.find("Bound (5.24)")->not_certifiable.empty());  // an identity: the report says why
  // Assumption 5.2 (det Gamma_G down to 0.005 near x1 = 0, x21 = -1) and
  // Assumption 5.3 (v_r(t) >= V_m on the curve, enclosed) are proved when the
  // most sensitive coordinate is bisected (about 265 000 and 300 boxes)
  for (const char* id : {"Assumption 5.2", "Assumption 5.3", "Theorem 5.1, w nondecreasing"}) {
    const auto r = cert(rep, id);
    EXPECT_EQ(r.verdict, design::Certified::Proved) << id << ": " << r.how;
  }
  // bisecting the widest coordinate instead leaves Assumption 5.2 undecided within a budget
  design::CertifyOptions widest = boxes;
  widest.sensitive_split = false;
  widest.max_boxes = 50000;
  EXPECT_EQ(design::certify(*rep.find("Assumption 5.2")->spec, widest).verdict, design::Certified::Undecided);
  const VerifyReport ok = verify_scenario(load_case("wmr-ch5-lemniscate-uncertain", {"controller.k2=3"}));
  EXPECT_EQ(design::certify(*ok.find("Lemma 5.1")->spec, few).verdict, design::Certified::Proved);
}

TEST(Verify, FlagsABrokenDesignWithTheWorstPoint) {
  // k2 = 0.9 < 1: det Gamma_G = k1 (k2 + x21 (c + x21^2)/(c + x1^2 + x21^2)^{3/2}) vanishes inside |x21| <= 1
  const VerifyReport rep = verify_scenario(load_case("wmr-ch5-lemniscate-uncertain", {"controller.k2=0.9"}));
  const ConditionReport* a52 = rep.find("Assumption 5.2");
  ASSERT_NE(a52, nullptr);
  EXPECT_EQ(a52->verdict, design::Verdict::Fails);
  EXPECT_FALSE(rep.all_hold());
  // the reported worst point really makes Gamma_G singular
  ASSERT_EQ(a52->worst_point.size(), 3u);  // (x1, x21, x22): G of (5.36) does not depend on t
  const Vecd<3> x(a52->worst_point[0].second, a52->worst_point[1].second, a52->worst_point[2].second);
  const WmrGrfSigma sg{1.0, 0.9, 0.01};
  const auto J = jacobian<3>([&](const auto& xa) { return sg(xa); }, x);
  EXPECT_LT(std::abs(Matd<2, 2>(J * WmrGrfErrorSystem{}.G(0.0, x)).determinant()), 1e-6);
  // and the certifier refutes it: det Gamma_G changes sign between two points
  VerifyReport cert = rep;
  certify_report(cert, 10.0, 2);
  EXPECT_EQ(cert.find("Assumption 5.2")->certified.verdict, design::Certified::Refuted);
}

TEST(Involutivity, RobotErrorSystemsAreNotInvolutiveButALinearSystemIs) {
  for (int k = 0; k < 50; ++k) {
    const Vecd<3> x(uni(-2, 2), uni(-2, 2), uni(-3, 3));
    EXPECT_GT(design::involutivity(WmrErrorSystem{0.25, 0.5}, 0.0, x).rank_gap, 0.1);  // (4.7)
    EXPECT_GT(design::involutivity(WmrGrfErrorSystem{0.25, 0.5}, 0.0, x).rank_gap, 0.1);  // (5.36)
    // (4.7): [g1, g2] = (0, 1, 0)
    EXPECT_LT((design::involutivity(WmrErrorSystem{}, 0.0, x).brackets.col(0) - Vecd<3>(0, 1, 0)).norm(), 1e-14);
  }
  EXPECT_LT(design::involutivity(Linear{}, 0.0, Vecd<3>(0.3, -1, 2)).rank_gap, 1e-15);
}

// ---- a user system outside the thesis: only F, G, phi and the bounds ----
namespace {
/// x1' = x2 + (x1 + x2)(u + Phi) + Psi1,  x2' = x1^2 + (1 + (x1 + x2)^2)(u + Phi)
/// sigma = x2 + x1 (K = 1, phi = x1): G1 = sigma vanishes on S only, so the
/// system is in the generalised (not the classical) regular form; on S, x1' = -x1.
struct UserSystem {
  static constexpr int nx = 2, nu = 1;
  template <class T> Vec<T, 2> F(double, const Vec<T, 2>& x) const { return Vec<T, 2>(x(1), x(0) * x(0)); }
  template <class T> Mat<T, 2, 1> G(double, const Vec<T, 2>& x) const {
    const T s = x(0) + x(1);
    return Mat<T, 2, 1>(s, 1.0 + s * s);
  }
};
struct UserSigma {
  Vecd<1> K() const { return Vecd<1>(1.0); }
  template <class T> Vec<T, 1> phi(const Vec<T, 2>& x) const { return Vec<T, 1>(x(0)); }
  template <class T> Vec<T, 1> operator()(const Vec<T, 2>& x) const { return Vec<T, 1>(x(1) + x(0)); }
};
struct UserDelta {  // |Psi| <= 0.2 |x1|
  template <class M, class X> typename X::Scalar operator()(const M&, double, const X& x) const { using std::abs; return 0.2 * abs(x(0)); }
};
struct UserMu {  // |Phi| <= 0.5 + |x2|
  template <class M, class X> typename X::Scalar operator()(const M&, double, const X& x) const { using std::abs; return 0.5 + abs(x(1)); }
};
using UserSmc = GrfSmc<UserSystem, UserSigma, UserDelta, UserMu>;

/// The plant part: the model with realisations strictly inside the bounds.
struct UserPlant {
  static constexpr int nx = 2, nu = 1;
  void derivative(double t, const double* s, const double* u, double* ds) const {
    const Vecd<2> x(s[0], s[1]);
    const double Phi = 0.9 * (0.5 + std::abs(x(1))) * std::sin(7 * t);  // within mu
    const double Psi = 0.9 * 0.2 * std::abs(x(0)) * std::cos(3 * t);    // within delta
    const Vecd<2> d = UserSystem{}.F(t, x) + UserSystem{}.G(t, x) * (u[0] + Phi) + Vecd<2>(Psi, 0.0);
    ds[0] = d(0);
    ds[1] = d(1);
  }
};
struct UserSignals {
  std::vector<std::string> columns() const { return {"t", "x1", "x2", "sigma"}; }
  template <class P, class C>
  void record(const P&, const C&, double t, const double* s, const double*, double* row) const {
    row[0] = t;
    row[1] = s[0];
    row[2] = s[1];
    row[3] = s[0] + s[1];
  }
};
/// The library's parts only: the law (5.27) as sim::GrfLaw, the loop as sim::FeedbackLoop.
using UserLaw = sim::GrfLaw<UserSmc, UserSystem>;
using UserLoop = sim::FeedbackLoop<UserPlant, UserLaw, UserSignals>;
}  // namespace

TEST(UserSystem, GeneralisedRegularFormOutsideTheThesis) {
  static_assert(ControlAffineModel<UserSystem>);
  UserLoop loop;
  loop.controller.ctl.eta = Vecd<1>(2.0);
  loop.controller.ctl.law = {SwitchingKind::UnitVectorBoundaryLayer, Vecd<1>(0.001)};
  loop.controller.reach_eps = 0.011;
  sim::SimConfig cfg;
  cfg.T = 10.0;
  cfg.output_dt = 0.01;
  const auto r = sim::simulate(loop, {1.0, 0.5}, cfg);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_TRUE(r.reaching_time.has_value());
  EXPECT_LE(*r.reaching_time, 1.5 / 2.0);  // ||sigma(0)||/eta
  EXPECT_LT(std::hypot(r.at(r.rows - 1, 1), r.at(r.rows - 1, 2)), 1e-3);  // x -> 0 on S
  // its design checks
  auto model_at = [](double) { return UserSystem{}; };
  design::SamplingOptions opt;
  const auto d51 = design::check_regular_form<2, 1>(model_at, UserSigma{}, design::Box<2>{Vecd<2>(0, -3), Vecd<2>(1, 3)}, opt);
  EXPECT_EQ(d51.verdict, design::Verdict::Holds);
  const auto a52 = design::check_input_gain_nonsingular<2, 1>(model_at, UserSigma{},
                                                      design::Box<3>{Vecd<3>(0, -3, -3), Vecd<3>(1, 3, 3)}, opt);
  EXPECT_EQ(a52.verdict, design::Verdict::Holds);
  EXPECT_NEAR(a52.worst_margin, 0.75, 1e-6);  // Gamma_G = 1 + sigma + sigma^2 >= 3/4
  // but a sliding function for which G1 does not vanish on S is flagged
  const auto bad = design::check_regular_form<2, 1>(model_at, OtherSigma{}, design::Box<2>{Vecd<2>(0, -3), Vecd<2>(1, 3)}, opt);
  EXPECT_EQ(bad.verdict, design::Verdict::Fails);
  EXPECT_NEAR(std::abs(bad.worst_point(1)), 3.0, 1e-9);  // |G1| = |x1 + x2| = |x1| largest at the box edge
  // the README's declared form: Assumption 5.2 certified over the whole box
  const auto spec = design::input_gain_nonsingular_spec<2, 1>(
      {"Assumption 5.2", "(5.12)", "Gamma_G nonsingular", "sigma_min", 1e-8},
      design::domain_box(design::Box<2>{Vecd<2>(-3, -3), Vecd<2>(3, 3)}, {"x1", "x2"}, {"1"}), UserSystem{},
      UserSigma{});
  design::CertifyOptions co;
  co.seconds = 600.0;
  co.max_boxes = 200000;
  const auto proof = design::certify(spec, co);
  EXPECT_EQ(proof.verdict, design::Certified::Proved) << proof.how;
  EXPECT_LE(proof.certified_lower, 0.75);  // a lower bound of min Gamma_G = 3/4
}

TEST(DcMotorCh5, SpeedLoopTracksAndItsDesignChecksHold) {
  const auto c = run_scenario(load_case("dc-motor-ch5-constant", {}));
  ASSERT_TRUE(c.result.ok());
  EXPECT_LT(c.metrics["error_max_after_1s"].get<double>(), 1e-4);  // integral action: no steady error
  EXPECT_LE(c.metrics["max_abs_u"].get<double>(), 12.0);
  // steady state of (5.62): w = u/K_e, i = T_L/K_t
  const auto& r = c.result;
  EXPECT_NEAR(r.at(r.rows - 1, r.column("u_v")) / 1.04, r.at(r.rows - 1, r.column("w_m")), 1e-4);
  const auto s = run_scenario(load_case("dc-motor-ch5-sine", {}));
  ASSERT_TRUE(s.result.ok());
  EXPECT_LT(s.metrics["error_max_after_1s"].get<double>(), 0.5);  // 3 rad/s amplitude at 0.5 Hz
  EXPECT_TRUE(verify_scenario(load_case("dc-motor-ch5-sine", {})).all_hold());
  // a PI far too aggressive for 100 Hz is flagged unstable
  EXPECT_FALSE(verify_scenario(load_case("dc-motor-ch5-sine", {"pi.Kp=200"})).all_hold());
}

TEST(GrfConditions, Theorem51NeedsWPositiveAndNondecreasing) {
  design::SamplingOptions opt;
  const auto range = [](double hi) {
    return design::domain_box(design::Box<1>{Vecd<1>(1e-3), Vecd<1>(hi)}, {"r"}, {"1"});
  };
  const auto pos = [&](double hi, auto w) {
    return design::reaching_weight_positive_spec({"Theorem 5.1", "(5.25)", "w > 0", "w(r)"}, range(hi), w);
  };
  const auto inc = [&](double hi, auto w) {
    return design::reaching_weight_nondecreasing_spec({"Theorem 5.1, w nondecreasing", "(5.25)", "w' >= 0", "dw/dr"},
                                                range(hi), w);
  };
  const auto id = [](const auto& r) { return r(0); };
  const auto hump = [](const auto& r) {
    using std::sin;
    return sin(r(0));
  };
  const auto shifted = [](const auto& r) { return r(0) - 1.0; };
  design::CertifyOptions co;
  co.seconds = 5.0;
  co.threads = 1;
  // w = r: positive and increasing, sampled and proved
  EXPECT_EQ(design::sample(pos(2.0, id), opt).verdict, design::Verdict::Holds);
  EXPECT_EQ(design::certify(pos(2.0, id), co).verdict, design::Certified::Proved);
  EXPECT_EQ(design::certify(inc(2.0, id), co).verdict, design::Certified::Proved);
  // sin r > 0 on [1e-3, 3] but decreases after pi/2: (5.25) asks a class-K-like w
  EXPECT_EQ(design::certify(pos(3.0, hump), co).verdict, design::Certified::Proved);
  const auto d = design::sample(inc(3.0, hump), opt);
  EXPECT_EQ(d.verdict, design::Verdict::Fails);
  EXPECT_NEAR(d.worst_margin, std::cos(3.0), 1e-9);  // w' = cos r, smallest at r = 3
  const auto dc = design::certify(inc(3.0, hump), co);
  EXPECT_EQ(dc.verdict, design::Certified::Refuted);
  EXPECT_GT(dc.counterexample(0), kPi / 2);
  // w = r - 1 < 0 below r = 1
  const auto n = design::sample(pos(2.0, shifted), opt);
  EXPECT_EQ(n.verdict, design::Verdict::Fails);
  EXPECT_NEAR(n.worst_margin, 1e-3 - 1.0, 1e-9);
  EXPECT_EQ(design::certify(pos(2.0, shifted), co).verdict, design::Certified::Refuted);
}

TEST(GrfConditions, InvolutivityConditionSeparatesLinearFromUnicycleInputs) {
  design::SamplingOptions opt;
  const auto dom = design::domain_box(design::Box<3>{Vecd<3>(-1, -1, -3), Vecd<3>(1, 1, 3)}, {"x1", "x21", "x22"},
                                      {"m", "m", "rad"});
  const auto spec = design::involutivity_condition({"involutive", "(3.48)", "span{g1, g2} involutive", "-|det|"}, dom,
                                                   WmrGrfErrorSystem{0.25, 0.5}, 0.0);
  const auto uni = design::sample(spec, opt);
  EXPECT_EQ(uni.verdict, design::Verdict::Fails);  // (5.36): [g1, g2] = (1, 0, 0) not in span{g1, g2}
  EXPECT_NEAR(uni.worst_margin, -1.0, 1e-12);      // det [g1 g2 [g1, g2]] = -1 everywhere
  EXPECT_EQ(uni.worst_point.size(), 3);
  design::CertifyOptions co;
  co.seconds = 5.0;
  co.threads = 1;
  EXPECT_EQ(design::certify(spec, co).verdict, design::Certified::Refuted);
}

// Definition 5.1 declared on a surface in closed form: G1 of (5.36) is (0, -x21), zero on S (x21 = 0) and
// not off it, so the same declaration on a shifted "surface" x21 = 0.1 is refuted.
TEST(GrfConditions, Definition51OnAClosedFormSurfaceIsProvedAndAWrongSurfaceRefuted) {
  const auto dom = design::domain_box(design::Box<1>{Vecd<1>(-1.0), Vecd<1>(1.0)}, {"x1"}, {"m"});
  const WmrGrfErrorSystem m{0.25, 0.5};
  const auto on_S = [](const auto& x1) {
    using S = typename std::remove_cvref_t<decltype(x1)>::Scalar;
    using std::sqrt;
    return Vec<S, 2>(S(0.0), S(-x1(0) / sqrt(S(0.01 + square(x1(0))))));
  };
  const auto off_S = [](const auto& x1) {
    using S = typename std::remove_cvref_t<decltype(x1)>::Scalar;
    return Vec<S, 2>(S(0.1), S(x1(0)));
  };
  design::CertifyOptions co;
  co.seconds = 5.0;
  co.threads = 1;
  const auto good = design::regular_form_spec<3, 2>({"Definition 5.1", "(5.11)", "G1 = 0 on S", "-sum |G1|"}, dom, m, on_S);
  EXPECT_EQ(design::sample(good, {}).verdict, design::Verdict::Holds);
  EXPECT_EQ(design::certify(good, co).verdict, design::Certified::Proved);
  const auto bad = design::regular_form_spec<3, 2>({"Definition 5.1", "(5.11)", "G1 = 0 on S", "-sum |G1|"}, dom, m, off_S);
  EXPECT_NEAR(design::sample(bad, {}).worst_margin, -0.1, 1e-12);
  EXPECT_EQ(design::certify(bad, co).verdict, design::Certified::Refuted);
}

// ---- the stiff solver on the GRF loops: nested autodiff through (5.12)-(5.27) ----

namespace {
WmrGrfController boundary_layer_controller() {
  WmrGrfController c;
  c.sigma = WmrGrfSigma{1.2, 2.0, 0.01};
  c.eta = Vecd<2>::Constant(0.5);
  c.law.kind = SwitchingKind::UnitVectorBoundaryLayer;
  c.law.eps = Vecd<2>::Constant(0.05);
  return c;
}
}  // namespace

TEST(GrfSmc, TheLawOnAnAutodiffScalarHasTheDifferenceQuotientOfTheLawAsDerivative) {
  // J = d sigma/dx is taken by AD over the AD scalar of x (nested forward
  // mode), ||J|| and ||Gamma_G|| by u^T dA v: the derivative of u of (5.27)
  const WmrGrfController ctl = boundary_layer_controller();
  const WmrGrfErrorSystem m{0.3, 0.4};
  for (int trial = 0; trial < 50; ++trial) {
    const Vecd<3> x(uni(-0.5, 0.5), uni(-0.5, 0.5), uni(-1.0, 1.0));
    const auto rd = ctl.compute(m, 0.2, x);
    const auto ra = ctl.compute<AD<3>>(m, 0.2, seed<3>(x));
    ASSERT_EQ(ra.status, ControlStatus::Ok);
    ASSERT_EQ(rd.status, ControlStatus::Ok);
    EXPECT_GT(value_of(ra.robust_gain), 0.0);  // the bounds' part of the law is exercised
    for (int k = 0; k < 2; ++k) EXPECT_NEAR(ra.u(k).value(), rd.u(k), 1e-12 * std::max(1.0, std::abs(rd.u(k))));
    for (int c = 0; c < 3; ++c) {
      const double h = 1e-6;
      const Vecd<3> e = Vecd<3>::Unit(c) * h;
      const Vecd<2> fd = (ctl.compute(m, 0.2, Vecd<3>(x + e)).u - ctl.compute(m, 0.2, Vecd<3>(x - e)).u) / (2 * h);
      for (int k = 0; k < 2; ++k)
        EXPECT_NEAR(ra.u(k).derivatives()(c), fd(k), 1e-6 * std::max(1.0, std::abs(fd(k)))) << trial << " " << k << c;
    }
  }
}

TEST(WmrCh5, TheClosedLoopJacobianOfTheStiffSolverIsTheDifferenceQuotient) {
  // the loop (5.33)-(5.34) with the realisations and the law on (q, q_r):
  // sim/ad_jacobian.hpp differentiates coordinates (5.35), law and plant
  WmrCh5Loop<LemniscateCurve> L;
  L.controller.ctl = boundary_layer_controller();
  L.controller.model = L.plant.model;
  L.plant.delta = L.controller.ctl.delta;
  L.plant.mu = L.controller.ctl.mu;
  L.plant.unc.enabled = true;
  for (double t : {0.4, 3.1}) {
    const Vecd<3> qr = L.plant.model.ref.start_pose(t);
    const WmrCh5Loop<LemniscateCurve>::State s = {qr(0) + 0.1, qr(1) - 0.05, qr(2) + 0.3, qr(0), qr(1), qr(2)};
    smc_test::expect_jacobian_is_difference_quotient(L, t, s, 1e-6);
  }
}

TEST(WmrCh5, TheStiffSolverGivesTheSameRunWithinTheTolerances) {
  const std::vector<std::string> cols = {"x1", "x21", "x22", "v", "omega"};
  smc_test::expect_stiff_solver_agrees("wmr-ch5-lemniscate-uncertain", {}, cols, 1e-4, 1e-3);
  smc_test::expect_stiff_solver_agrees("wmr-ch5-corner-nominal", {}, cols, 1e-4, 1e-3);
  smc_test::expect_stiff_solver_agrees("wmr-ch5-lemniscate-nominal", {"sim.mode=sampled", "sim.Ts=0.01"}, cols, 1e-4, 1e-3);
}
