// control: the chapter-4 law gives sigma' = -eta sw(sigma) (4.16); the
// reaching condition; the domain (4.8); PI anti-windup; the set-point limit;
// no heap allocation in a controller step; the super-twisting algorithm:
// finite-time second-order sliding, its O(Ts^2) accuracy, Levant's gains.
#include <gtest/gtest.h>

#include <random>

#include "alloc_counter.hpp"
#include "smc/control/double_integrator_smc.hpp"
#include "smc/control/pi_speed.hpp"
#include "smc/control/setpoint_limit.hpp"
#include "smc/control/super_twisting.hpp"
#include "smc/control/wmr_ch4.hpp"
#include "smc/control/wmr_ch4_drive.hpp"

using namespace smc;

namespace {
std::mt19937 rng(99);
double uni(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
}  // namespace

TEST(WmrCh4Controller, ClosedLoopSlidingDynamicsAreTheReachingLaw) {
  for (double vr : {0.25, -0.25}) {
    const SwitchingLaw<2> sign_law{SwitchingKind::Sign, Vecd<2>::Zero()};
    WmrCh4Controller ctl(0.6, 1.2, 0.1, sign_law);
    int tested = 0;
    for (int k = 0; k < 500; ++k) {
      const Vecd<3> qe(uni(-1, 1), uni(-1, 1), uni(-3, 3));
      if (!wmr_ch4_domain(qe, 0.6, vr > 0 ? 1 : -1).inside) continue;
      const auto r = ctl.compute(0.0, qe, vr, 0.5);
      ASSERT_EQ(r.status, ControlStatus::Ok);
      const WmrErrorSystem sys{vr, 0.5};
      const Vecd<2> sdot = r.J * (sys.F(0, qe) + sys.G(0, qe) * r.u);  // (4.15)
      const Vecd<2> expect(-1.2 * sign(r.sigma(0)), -0.1 * sign(r.sigma(1)));  // (4.16)
      EXPECT_LT((sdot - expect).norm(), 1e-10);
      // reaching condition (4.17) as corrected: sigma^T sigma' <= -min(eta) ||sigma||
      EXPECT_LE(r.sigma.dot(sdot), -0.1 * r.sigma.norm() + 1e-12);
      ++tested;
    }
    EXPECT_GT(tested, 100);
  }
}

TEST(WmrCh4Controller, AStepChangesNothingAndTheSurfaceFollowsTheSignOfVr) {
  // sigma (4.9) for v_r >= 0 and (4.18) for v_r < 0: sigma_1 = c1 theta_e +- atan(y_e)
  const WmrCh4Controller ctl(0.6, 1.2, 0.1, {});
  const Vecd<3> qe(0.1, 0.4, -0.3);
  const auto fwd = ctl.compute(0.0, qe, 0.25, 0.1);
  const auto rev = ctl.compute(0.0, qe, -0.25, 0.1);
  EXPECT_NEAR(fwd.sigma(0), 0.6 * qe(2) + std::atan(qe(1)), 1e-15);
  EXPECT_NEAR(rev.sigma(0), 0.6 * qe(2) - std::atan(qe(1)), 1e-15);
  EXPECT_DOUBLE_EQ(fwd.sigma(1), qe(0));
  // the reverse step left the forward law as it was: the same input gives the same output
  const auto again = ctl.compute(0.0, qe, 0.25, 0.1);
  EXPECT_EQ(again.u, fwd.u);
  EXPECT_EQ(again.sigma, fwd.sigma);
}

TEST(WmrCh4Controller, LambdaIsSingularExactlyOnTheBoundaryOfOmega) {
  WmrCh4Controller ctl(0.6, 1.2, 0.1, {});
  const double ye = 0.7;
  const double xe_boundary = -0.6 * (1 + ye * ye);  // (4.8) with equality
  const auto on = ctl.compute(0.0, Vecd<3>(xe_boundary, ye, 0.1), 0.25, 0.5);
  EXPECT_EQ(on.status, ControlStatus::SingularLambda);
  EXPECT_FALSE(wmr_ch4_domain(Vecd<3>(xe_boundary, ye, 0.1), 0.6, 1).inside);
  const auto in = ctl.compute(0.0, Vecd<3>(xe_boundary + 0.05, ye, 0.1), 0.25, 0.5);
  EXPECT_EQ(in.status, ControlStatus::Ok);
  EXPECT_TRUE(wmr_ch4_domain(Vecd<3>(xe_boundary + 0.05, ye, 0.1), 0.6, 1).inside);
  // mirrored domain for v_r < 0 with (4.18)
  const auto neg = ctl.compute(0.0, Vecd<3>(-xe_boundary, ye, 0.1), -0.25, 0.5);
  EXPECT_EQ(neg.status, ControlStatus::SingularLambda);
}

TEST(DoubleIntegratorSmc, IdealLawSatisfiesTheEtaReachabilityCondition) {
  DoubleIntegratorSmc ctl{2.0, 0.7, {}};
  for (int k = 0; k < 100; ++k) {
    const Vecd<2> x(uni(-3, 3), uni(-3, 3));
    const double s = ctl.sigma(x);
    const double sdot = ctl.c * x(1) + ctl.control(x);  // sigma' = c x2 + u
    EXPECT_NEAR(sdot, -0.7 * sign(s), 1e-12);          // (3.23) with eta = rho
  }
}

TEST(DiscretePI, IntegratesAndHoldsTheIntegralInSaturation) {
  DiscretePI pi{6.96, 17.94, 0.01, 8.7, 0.0};
  // small error: plain PI with I_k = I_{k-1} + Ts e_k (4.20)
  const double u1 = pi.step(0.5, 0.0);
  EXPECT_NEAR(u1, 6.96 * 0.5 + 17.94 * 0.005, 1e-12);
  EXPECT_NEAR(pi.I, 0.005, 1e-15);
  // a large error saturates: output clipped, integral not wound up
  const double I_before = pi.I;
  for (int k = 0; k < 100; ++k) EXPECT_DOUBLE_EQ(pi.step(5.0, 0.0), 8.7);
  EXPECT_DOUBLE_EQ(pi.I, I_before);
  // an error pulling out of saturation integrates again
  pi.step(-0.1, 0.0);
  EXPECT_LT(pi.I, I_before);
}

TEST(SetpointLimit, ScalingKeepsTheCurvatureAndClippingDoesNot) {
  const DifferentialDrive dd{0.0315, 0.09};
  const Vecd<2> w = dd.wheel_speeds(0.9, 2.0) / (2 * kPi);  // rev/s, above the limit
  const SetpointLimit scale{SetpointLimitKind::Scale, 2.175};
  const SetpointLimit clip{SetpointLimitKind::Clip, 2.175};
  const Vecd<2> ws = scale(w), wc = clip(w);
  EXPECT_NEAR(std::max(std::abs(ws(0)), std::abs(ws(1))), 2.175, 1e-12);
  auto curvature = [&](const Vecd<2>& x) {
    const Vecd<2> vw = dd.body_velocity(x(0), x(1));
    return vw(1) / vw(0);
  };
  EXPECT_NEAR(curvature(ws), curvature(w), 1e-12);
  EXPECT_GT(std::abs(curvature(wc) - curvature(w)), 0.1);
  EXPECT_EQ(scale(Vecd<2>(1.0, -0.5)), Vecd<2>(1.0, -0.5));  // inside: untouched
}

TEST(NoAllocation, ControllerStepAllocatesNothing) {
  WmrCh4Drive drive{};
  drive.smc = WmrCh4Controller(0.6, 1.2, 0.1, {SwitchingKind::ElementwiseBoundaryLayer, Vecd<2>(0.05, 0.01)});
  WmrCh4Controller ctl = drive.smc;
  DoubleIntegratorSmc di{};
  Vecd<3> q(-0.2, -0.3, 0.0), qr(0, 0, kPi / 4);
  double acc = 0.0;
  const std::size_t before = test::allocation_count();
  Eigen::internal::set_is_malloc_allowed(false);
  for (int k = 0; k < 1000; ++k) {
    const auto r = ctl.compute(0.01 * k, error_coordinates(q, qr), 0.25, 0.5);  // (4.14)
    const auto o = drive.step(0.01 * k, q, qr, 0.25, 0.5, 0.3, 0.2);            // 100 Hz firmware step
    acc += r.u(0) + o.volts(1) + di.control(Vecd<2>(q(0), q(1)));
    q(0) += 1e-4;
  }
  Eigen::internal::set_is_malloc_allowed(true);
  const std::size_t after = test::allocation_count();
  EXPECT_EQ(after - before, 0u);
  EXPECT_TRUE(std::isfinite(acc));
  // the counter does count: a std::vector allocates
  // (the pointer escapes, so that clang may not elide the allocation)
  const std::size_t b2 = test::allocation_count();
  std::vector<double> v(10);
  static double* volatile escape = nullptr;
  escape = v.data();
  EXPECT_NE(escape, nullptr);
  EXPECT_GT(test::allocation_count() - b2, 0u);
}

// ---- the super-twisting algorithm (control/super_twisting.hpp) ----
namespace {
/// sigma' = w + d(t) sampled at Ts, d = 0.5 + sin(2t) (|d'| <= L = 2),
/// integrated exactly between samples; sigma(0) = 1, v(0) = 0. Over the tail
/// t >= 5: max |sigma| and max |sigma'| (at the samples); reach: the last time
/// |sigma| was above `band`.
struct StaTail {
  double sigma = 0.0, dsigma = 0.0, reach = 0.0;
};
StaTail sampled_sigma(double Ts, double k1, double k2, bool super_twisting, double band) {
  SuperTwisting<1> st;
  st.k1(0) = k1;
  st.k2(0) = k2;
  Vecd<1> v = Vecd<1>::Zero();
  double s = 1.0;
  StaTail r;
  const long n = std::lround(10.0 / Ts);
  for (long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * Ts;
    const double w = super_twisting ? st.step<double>(Vecd<1>(s), Ts, v)(0) : -k2 * sign(s);  // (ST) or -K sign
    if (t >= 5.0) {
      r.sigma = std::max(r.sigma, std::abs(s));
      r.dsigma = std::max(r.dsigma, std::abs(w + 0.5 + std::sin(2.0 * t)));
    }
    if (std::abs(s) > band) r.reach = t + Ts;
    s += Ts * w + 0.5 * Ts + 0.5 * (std::cos(2.0 * t) - std::cos(2.0 * (t + Ts)));  // exact: int d
  }
  return r;
}
}  // namespace

TEST(SuperTwisting, GainMarginIsLevantsConditions) {
  // k2 > L and k1^2 >= 4 L (k2 + L)/(k2 - L): L = 2, k2 = 4: k1^2 >= 24
  EXPECT_NEAR(super_twisting_min_k1(4.0, 2.0), std::sqrt(24.0), 1e-15);
  EXPECT_NEAR(super_twisting_gain_margin(5.0, 4.0, 2.0), 1.0, 1e-15);   // min(4 - 2, 25 - 24)
  EXPECT_NEAR(super_twisting_gain_margin(9.0, 4.0, 2.0), 2.0, 1e-15);   // min(2, 81 - 24)
  EXPECT_LT(super_twisting_gain_margin(4.8, 4.0, 2.0), 0.0);             // 23.04 < 24
  EXPECT_EQ(super_twisting_gain_margin(50.0, 1.5, 2.0), -0.5);           // k2 <= L: no k1 helps
  EXPECT_EQ(super_twisting_min_k1(1.5, 2.0), HUGE_VAL);
}

TEST(SuperTwisting, ReachesSigmaAndItsRateZeroInAFiniteTimeIndependentOfTs) {
  // gains k1 = 5, k2 = 4 meet Levant's conditions for L = 2; the sampled law
  // holds |sigma| <= a Ts^2 and |sigma'| <= b Ts (second-order sliding), reached
  // at a time that does not grow as Ts -> 0 (an asymptotic law's time to enter
  // a band of width ~Ts^2 grows like log(1/Ts))
  ASSERT_GT(super_twisting_gain_margin(5.0, 4.0, 2.0), 0.0);
  StaTail r[3];
  const double Ts[3] = {2e-3, 1e-3, 5e-4};
  for (int i = 0; i < 3; ++i) {
    r[i] = sampled_sigma(Ts[i], 5.0, 4.0, true, 50.0 * Ts[i] * Ts[i]);
    EXPECT_LT(r[i].sigma, 20.0 * Ts[i] * Ts[i]) << "Ts = " << Ts[i];
    EXPECT_LT(r[i].dsigma, 20.0 * Ts[i]) << "Ts = " << Ts[i];
    EXPECT_GT(r[i].reach, 0.1);
    EXPECT_LT(r[i].reach, 1.0);
  }
  EXPECT_NEAR(r[2].reach, r[0].reach, 0.05 * r[0].reach);  // the band shrank 16-fold, the time did not move
  // the orders: halving Ts divides |sigma| by about 4 and |sigma'| by about 2
  for (int i = 0; i < 2; ++i) {
    EXPECT_GT(r[i].sigma / r[i + 1].sigma, 3.0);
    EXPECT_LT(r[i].sigma / r[i + 1].sigma, 5.5);
    EXPECT_GT(r[i].dsigma / r[i + 1].dsigma, 1.7);
    EXPECT_LT(r[i].dsigma / r[i + 1].dsigma, 2.4);
  }
}

TEST(SuperTwisting, TheFirstOrderSignLawKeepsOnlyOrderTsAndChattersAtFullGain) {
  // -K sign(sigma), K = 3 > |d| = 1.5: |sigma| = O(Ts) (halving Ts halves it), and
  // sigma' switches by about 2K at every sample however small Ts is
  const StaTail a = sampled_sigma(1e-3, 0.0, 3.0, false, 1.0), b = sampled_sigma(5e-4, 0.0, 3.0, false, 1.0);
  EXPECT_GT(a.sigma / b.sigma, 1.6);
  EXPECT_LT(a.sigma / b.sigma, 2.5);
  EXPECT_GT(a.sigma, 1.0e-3);  // ~ Ts, not Ts^2
  EXPECT_GT(b.dsigma, 1.5);    // |w + d| up to K + |d|
}

TEST(SuperTwisting, WithK2BelowTheRateBoundTheSecondOrderSlidingIsLost) {
  // k2 = 1 < L = 2: v cannot follow -d, so |sigma| stays ~1e-2 whatever Ts
  const StaTail a = sampled_sigma(1e-3, 5.0, 1.0, true, 1.0), b = sampled_sigma(5e-4, 5.0, 1.0, true, 1.0);
  EXPECT_LT(super_twisting_gain_margin(5.0, 1.0, 2.0), 0.0);
  EXPECT_GT(b.sigma, 1e-3);
  EXPECT_GT(b.sigma / a.sigma, 0.8);  // does not shrink with Ts
}

TEST(SuperTwisting, AStepAllocatesNothingAndFloatFollowsDouble) {
  SuperTwisting<2> st;
  st.k1 = Vecd<2>(5.0, 3.0);
  st.k2 = Vecd<2>(4.0, 2.0);
  Vecd<2> v = Vecd<2>::Zero();
  Vec<float, 2> vf = Vec<float, 2>::Zero();
  double acc = 0.0, worst = 0.0;
  const std::size_t before = test::allocation_count();
  Eigen::internal::set_is_malloc_allowed(false);
  for (int k = 0; k < 1000; ++k) {
    const Vecd<2> s(std::sin(0.01 * k), 0.3 * std::cos(0.02 * k));
    const Vecd<2> w = st.step<double>(s, 0.01, v);
    const Vec<float, 2> wf = st.step<float>(s.cast<float>(), 0.01f, vf);
    acc += w.sum();
    worst = std::max(worst, (w - wf.cast<double>()).cwiseAbs().maxCoeff());
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(test::allocation_count() - before, 0u);
  EXPECT_TRUE(std::isfinite(acc));
  EXPECT_LT(worst, 1e-4);
  // sign(0) = 0: at sigma = 0 the step leaves v and returns it
  Vecd<2> v0(0.25, -0.5);
  EXPECT_EQ(st.step<double>(Vecd<2>::Zero(), 0.01, v0), Vecd<2>(0.25, -0.5));
  EXPECT_EQ(v0, Vecd<2>(0.25, -0.5));
}
