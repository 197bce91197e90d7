// The interval scalar (core/interval.hpp) against Arb's rigorous balls, and
// the certifier (design/certify.hpp) on conditions with known answers.
#include <arb.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "smc/core/interval.hpp"
#include "smc/design/certify.hpp"
#include "smc/model/cstr.hpp"

using smc::Interval;
namespace design = smc::design;

namespace {

/// Arb's enclosure of f(x) (x exact), rounded out to doubles.
struct ArbOracle {
  static constexpr slong prec = 128;
  static Interval eval(double x, const std::function<void(arb_t, const arb_t)>& f) {
    arb_t a, r;
    arb_init(a);
    arb_init(r);
    arb_set_d(a, x);
    f(r, a);
    arf_t l, u;
    arf_init(l);
    arf_init(u);
    arb_get_lbound_arf(l, r, prec);
    arb_get_ubound_arf(u, r, prec);
    const Interval out(arf_get_d(l, ARF_RND_FLOOR), arf_get_d(u, ARF_RND_CEIL));
    arf_clear(l);
    arf_clear(u);
    arb_clear(a);
    arb_clear(r);
    return out;
  }
};

struct Fn {
  const char* name;
  std::function<Interval(const Interval&)> ours;
  std::function<void(arb_t, const arb_t)> arb;
  double lo, hi;  // argument range of the test
};

std::vector<Fn> functions() {
  constexpr slong p = ArbOracle::prec;
  return {
      {"sin", [](const Interval& x) { return sin(x); }, [](arb_t r, const arb_t a) { arb_sin(r, a, p); }, -20, 20},
      {"cos", [](const Interval& x) { return cos(x); }, [](arb_t r, const arb_t a) { arb_cos(r, a, p); }, -20, 20},
      {"tan", [](const Interval& x) { return tan(x); }, [](arb_t r, const arb_t a) { arb_tan(r, a, p); }, -1.5, 1.5},
      {"atan", [](const Interval& x) { return atan(x); }, [](arb_t r, const arb_t a) { arb_atan(r, a, p); }, -50, 50},
      {"tanh", [](const Interval& x) { return tanh(x); }, [](arb_t r, const arb_t a) { arb_tanh(r, a, p); }, -20, 20},
      {"exp", [](const Interval& x) { return exp(x); }, [](arb_t r, const arb_t a) { arb_exp(r, a, p); }, -700, 700},
      {"sqrt", [](const Interval& x) { return sqrt(x); }, [](arb_t r, const arb_t a) { arb_sqrt(r, a, p); }, 0, 1e6},
      {"log", [](const Interval& x) { return log(x); }, [](arb_t r, const arb_t a) { arb_log(r, a, p); }, 1e-6, 1e6},
      {"pow 1.5", [](const Interval& x) { return pow(x, 1.5); },
       [](arb_t r, const arb_t a) {
         arb_t e;
         arb_init(e);
         arb_set_d(e, 1.5);
         arb_pow(r, a, e, p);
         arb_clear(e);
       },
       0, 1e3},
      {"abs", [](const Interval& x) { return abs(x); }, [](arb_t r, const arb_t a) { arb_abs(r, a); }, -5, 5},
  };
}

bool contains(const Interval& outer, const Interval& inner) { return outer.lo <= inner.lo && inner.hi <= outer.hi; }

}  // namespace

// Every elementary function at 10^4 random points (10^5 over the set):
// [x, x] is enclosed around Arb's rigorous value.
TEST(Interval, PointEnclosuresContainArbsValue) {
  std::mt19937_64 rng(20261218);
  for (const Fn& f : functions()) {
    std::uniform_real_distribution<double> U(f.lo, f.hi);
    for (int k = 0; k < 10000; ++k) {
      const double x = U(rng);
      const Interval ours = f.ours(Interval(x));
      const Interval exact = ArbOracle::eval(x, f.arb);
      ASSERT_TRUE(contains(ours, exact)) << f.name << "(" << x << "): ours [" << ours.lo << ", " << ours.hi << "], Arb ["
                                         << exact.lo << ", " << exact.hi << "]";
      EXPECT_LE(ours.width(), 1e-12 * std::max(1.0, std::fabs(ours.mid()))) << f.name << " at " << x;
    }
  }
}

// Over random boxes, the enclosure holds Arb's value at every sampled point of the box.
TEST(Interval, BoxEnclosuresContainArbsValuesInside) {
  std::mt19937_64 rng(7);
  for (const Fn& f : functions()) {
    std::uniform_real_distribution<double> U(f.lo, f.hi);
    for (int k = 0; k < 500; ++k) {
      double a = U(rng), b = U(rng);
      if (a > b) std::swap(a, b);
      if (std::string(f.name) == "tan") b = std::min(b, a + 1.0);
      const Interval X(a, b), Y = f.ours(X);
      std::uniform_real_distribution<double> In(a, b);
      for (int j = 0; j < 20; ++j) {
        const double x = j == 0 ? a : (j == 1 ? b : In(rng));
        ASSERT_TRUE(contains(Y, ArbOracle::eval(x, f.arb))) << f.name << " over [" << a << ", " << b << "] at " << x;
      }
    }
  }
}

TEST(Interval, ExtremaInsideAreFound) {
  const Interval s = sin(Interval(1.0, 2.0));  // pi/2 inside: the maximum 1
  EXPECT_EQ(s.hi, 1.0);
  EXPECT_NEAR(s.lo, std::sin(1.0), 1e-14);
  const Interval c = cos(Interval(3.0, 3.3));  // pi inside: the minimum -1
  EXPECT_EQ(c.lo, -1.0);
  EXPECT_FALSE(tan(Interval(1.5, 1.6)).is_finite());  // a pole
  const Interval q = square(Interval(-2.0, 1.0));
  EXPECT_EQ(q.lo, 0.0);
  EXPECT_GE(q.hi, 4.0);
}

TEST(Interval, Atan2CornersAndBranchCut) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-3, 3);
  for (int k = 0; k < 2000; ++k) {
    double y0 = U(rng), y1 = U(rng), x0 = U(rng), x1 = U(rng);
    if (y0 > y1) std::swap(y0, y1);
    if (x0 > x1) std::swap(x0, x1);
    const Interval r = atan2(Interval(y0, y1), Interval(x0, x1));
    std::uniform_real_distribution<double> Y(y0, y1), X(x0, x1);
    for (int j = 0; j < 20; ++j) {
      const double y = Y(rng), x = X(rng);
      const double v = std::atan2(y, x);
      ASSERT_TRUE(r.lo <= v && v <= r.hi) << "atan2(" << y << ", " << x << ") = " << v << " not in [" << r.lo << ", " << r.hi << "]";
    }
  }
}

// Arithmetic is rounded outward: 0.1 + 0.2 encloses the exact sum of the two doubles.
TEST(Interval, ArithmeticRoundsOutward) {
  // 0.1 + 0.2 (the doubles) is inexact: the exact sum, which long double
  // holds, is inside and the interval is not a point
  const Interval s = Interval(0.1) + Interval(0.2);
  const long double exact = static_cast<long double>(0.1) + static_cast<long double>(0.2);
  EXPECT_LE(static_cast<long double>(s.lo), exact);
  EXPECT_GE(static_cast<long double>(s.hi), exact);
  EXPECT_LT(s.lo, s.hi);
  const Interval s2 = Interval(1e16) - Interval(1.0);  // 1e16 - 1 rounds (spacing 2 there)
  EXPECT_LE(static_cast<long double>(s2.lo), 1e16L - 1.0L);
  EXPECT_GE(static_cast<long double>(s2.hi), 1e16L - 1.0L);
  EXPECT_LT(s2.lo, s2.hi);
  // exact sums stay exact (TwoSum's error is 0): 1 - 1 = 0, 0.5 + 0.25
  const Interval z = Interval(1.0) - Interval(1.0);
  EXPECT_EQ(z.lo, 0.0);
  EXPECT_EQ(z.hi, 0.0);
  const Interval q = Interval(0.5) + Interval(0.25);
  EXPECT_EQ(q.lo, 0.75);
  EXPECT_EQ(q.hi, 0.75);
  const Interval z2 = square(Interval(0.0));  // 0^2 = 0 exactly
  EXPECT_EQ(z2.lo, 0.0);
  EXPECT_EQ(z2.hi, 0.0);
  const Interval zq = Interval(0.0, 2.0) / Interval(3.0, 4.0);  // 0 / y = 0 exactly
  EXPECT_EQ(zq.lo, 0.0);
  EXPECT_GE(zq.hi, 2.0 / 3.0);
  // odd functions keep the sign of their argument exactly: sin, atan, tanh of [0, b] start at 0
  for (const Interval& r : {sin(Interval(0.0, 1.0)), atan(Interval(0.0, 1.0)), tanh(Interval(0.0, 1.0))}) {
    EXPECT_EQ(r.lo, 0.0);
    EXPECT_GT(r.hi, 0.7);
  }
  EXPECT_EQ(sin(Interval(-3.0, 0.0)).hi, 0.0);
  EXPECT_EQ(sin(Interval(0.0)).lo, 0.0);
  EXPECT_LT(sin(Interval(3.0, 3.5)).lo, 0.0);  // beyond pi the sine is negative: no clipping there
  const Interval o = Interval(1e308) + Interval(1e308);  // overflow: the upper end is +inf
  EXPECT_TRUE(std::isinf(o.hi));
  EXPECT_LE(o.lo, std::numeric_limits<double>::max());
  const Interval d = Interval(1.0) / Interval(-1.0, 1.0);  // 0 in the divisor
  EXPECT_FALSE(d.is_finite());
  const Interval p = Interval(-2.0, 3.0) * Interval(-1.0, 4.0);
  EXPECT_LE(p.lo, -8.0);
  EXPECT_GE(p.hi, 12.0);
  const Interval nan_free = Interval(0.0) * Interval::entire();
  EXPECT_FALSE(std::isnan(nan_free.lo) || std::isnan(nan_free.hi));
}

// A model templated on the scalar runs on Interval: the CSTR's tank equations
// (exp of the Arrhenius terms) over random boxes enclose their values at
// points inside (inclusion isotonicity: f(X) holds f([x, x]), which holds f(x)).
TEST(Interval, CstrModelEnclosesItsValues) {
  const smc::CstrCascade p;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(0, 1);
  for (int k = 0; k < 300; ++k) {
    const int i = k % 3;
    const double c0 = 0.1 + 3.5 * U(rng), t0 = 380 + 80 * U(rng), wc = 0.3 * U(rng), wt = 10 * U(rng);
    const smc::Vec<Interval, 2> X(Interval(c0, c0 + wc), Interval(t0, t0 + wt));
    const smc::Vec<Interval, 2> FX = p.Xi_ii<Interval>(i, smc::Vec<Interval, 2>(X(0) - p.Cs[i], X(1) - p.Ts[i]));
    for (int j = 0; j < 10; ++j) {
      const double c = c0 + wc * U(rng), t = t0 + wt * U(rng);
      const smc::Vecd<2> fx = p.Xi_ii<double>(i, smc::Vecd<2>(c - p.Cs[i], t - p.Ts[i]));
      const smc::Vec<Interval, 2> fp = p.Xi_ii<Interval>(i, smc::Vec<Interval, 2>(Interval(c) - p.Cs[i], Interval(t) - p.Ts[i]));
      for (int r = 0; r < 2; ++r) {
        ASSERT_TRUE(contains(FX(r), fp(r))) << "tank " << i << " row " << r;
        EXPECT_TRUE(fp(r).lo - 1e-9 * std::fabs(fx(r)) <= fx(r) && fx(r) <= fp(r).hi + 1e-9 * std::fabs(fx(r)));
      }
    }
  }
}

// ---- rigorous matrix tests ----
TEST(IntervalMatrix, LambdaMinEnclosureIsValidAndTight) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> N(0, 1);
  for (int k = 0; k < 200; ++k) {
    const int n = 1 + k % 6;
    Eigen::MatrixXd A(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) A(i, j) = N(rng);
    const double lam = design::lambda_min_sym(A);
    const Interval e = design::lambda_min_enclosure(design::detail::to_imat(A));
    // lam is Eigen's floating-point eigenvalue, itself off by a few ulps of ||A||
    const double ulps = 1e-13 * std::max(1.0, A.cwiseAbs().maxCoeff());
    EXPECT_LE(e.lo, lam + ulps);
    EXPECT_GE(e.hi, lam - ulps);
    EXPECT_LT(e.hi - e.lo, 1e-6 * std::max(1.0, std::fabs(lam))) << "n = " << n;
    // widening every entry by r lowers the lower bound by at most n r
    design::IMat W(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) W(i, j) = Interval(A(i, j) - 0.01, A(i, j) + 0.01);
    const Interval ew = design::lambda_min_enclosure(W);
    EXPECT_LE(ew.lo, lam);
    EXPECT_GE(ew.lo, lam - 0.01 * n - 1e-6);
  }
}

TEST(IntervalMatrix, DeterminantEncloses) {
  Eigen::Matrix3d A;
  A << 2, 1, 0, 1, 3, 1, 0, 1, 4;
  const Interval d = design::det_enclosure(design::detail::to_imat(A));
  EXPECT_TRUE(d.contains(A.determinant()));
  EXPECT_LT(d.width(), 1e-12);
}

// ---- the certifier on conditions with analytic answers ----
namespace {
design::DomainBox box2(double a, double b) {
  design::DomainBox d;
  d.names = {"x", "y"};
  d.units = {"1", "1"};
  d.lo = Eigen::Vector2d(a, a);
  d.hi = Eigen::Vector2d(b, b);
  return d;
}
design::DomainBox box1(double a, double b, const char* unit = "1") {
  design::DomainBox d;
  d.names = {"x"};
  d.units = {unit};
  d.lo = Eigen::VectorXd::Constant(1, a);
  d.hi = Eigen::VectorXd::Constant(1, b);
  return d;
}
design::CertifyOptions quick(double seconds = 10) {
  design::CertifyOptions o;
  o.seconds = seconds;
  o.sample_points = 500;
  return o;
}
}  // namespace

// 1 - x^2 - y^2 > 0 holds on [-0.7, 0.7]^2 (corner 0.98 < 1) and fails on [-0.8, 0.8]^2 (1.28 > 1).
// exp of an interval matrix: the rotation exp([[0, t], [-t, 0]]) (exact:
// cos t, sin t) and random 3x3 matrices of every size class (Eigen's
// MatrixFunctions as the reference) lie inside, and the point enclosures are narrow.
TEST(IntervalMatrix, MatrixExponentialEncloses) {
  const double t = 1.3;
  design::IMat R(2, 2);
  R << Interval(0.0), Interval(t), Interval(-t), Interval(0.0);
  const design::IMat E = design::expm_enclosure(R);
  EXPECT_TRUE(E(0, 0).contains(std::cos(t)) && E(1, 1).contains(std::cos(t)));
  EXPECT_TRUE(E(0, 1).contains(std::sin(t)) && E(1, 0).contains(-std::sin(t)));
  EXPECT_LT(E(0, 1).width(), 1e-13);
  // a norm the scaling cannot bring below 1/2 gives the whole line, not a wrong enclosure
  const design::IMat H = design::expm_enclosure(design::IMat::Constant(1, 1, Interval(1e20)));
  EXPECT_FALSE(H(0, 0).is_finite());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double scale : {0.01, 1.0, 20.0}) {
    for (int k = 0; k < 20; ++k) {
      Eigen::Matrix3d M;
      for (int i = 0; i < 9; ++i) M(i) = scale * u(rng);
      const Eigen::Matrix3d ref = M.exp();
      const design::IMat Ei = design::expm_enclosure(design::detail::to_imat(M));
      for (int i = 0; i < 9; ++i) {
        // the reference itself is rounded: allow its own error, relative to the norm
        const double tol = 1e-12 * (1.0 + ref.cwiseAbs().maxCoeff());
        EXPECT_LE(Ei(i).lo, ref(i) + tol) << scale;
        EXPECT_GE(Ei(i).hi, ref(i) - tol) << scale;
        EXPECT_LT(Ei(i).width(), 1e-6 * (1.0 + ref.cwiseAbs().maxCoeff())) << scale;
      }
    }
  }
}

TEST(Certify, DiscInequalityProvedAndRefuted) {
  const auto g = [](const auto& z) { return 1.0 - z(0) * z(0) - z(1) * z(1); };
  const auto in = design::inequality<2>({"disc", "(t)", "1 - x^2 - y^2 > 0", "1 - x^2 - y^2"}, box2(-0.7, 0.7), g);
  const auto r = design::certify(in, quick());
  EXPECT_EQ(r.verdict, design::Certified::Proved) << r.how;
  EXPECT_GT(r.certified_lower, 0.0);
  EXPECT_LE(r.certified_lower, 1.0 - 2 * 0.49 + 1e-12);  // the true minimum 0.02 is a bound from above
  const auto out = design::inequality<2>({"disc", "(t)", "1 - x^2 - y^2 > 0", "1 - x^2 - y^2"}, box2(-0.8, 0.8), g);
  const auto f = design::certify(out, quick());
  ASSERT_EQ(f.verdict, design::Certified::Refuted);
  EXPECT_LT(f.counterexample_margin.hi, 0.0);
  EXPECT_LT(1.0 - f.counterexample.squaredNorm(), 0.0);  // really a counterexample
}

// [[2, sin x], [sin x, 2]] > 0 everywhere; [[1, 2 sin x], [2 sin x, 1]] fails where |sin x| > 1/2.
TEST(Certify, PositiveDefiniteMatrixProvedAndRefuted) {
  design::DomainBox d = box1(-3.0, 3.0, "rad");
  const auto pd = design::positive_definite<1>({"pd", "(t)", "M > 0", "lambda_min"}, d, [](const auto& z) {
    using S = typename std::decay_t<decltype(z)>::Scalar;
    smc::Mat<S, 2, 2> M;
    using std::sin;
    M << S(2.0), sin(z(0)), sin(z(0)), S(2.0);
    return M;
  });
  const auto r = design::certify(pd, quick());
  EXPECT_EQ(r.verdict, design::Certified::Proved) << r.how;
  EXPECT_GE(r.certified_lower, 0.99 - 1e-9);  // lambda_min = 2 - |sin x| >= 1
  const auto bad = design::positive_definite<1>({"pd", "(t)", "M > 0", "lambda_min"}, d, [](const auto& z) {
    using S = typename std::decay_t<decltype(z)>::Scalar;
    smc::Mat<S, 2, 2> M;
    using std::sin;
    M << S(1.0), 2.0 * sin(z(0)), 2.0 * sin(z(0)), S(1.0);
    return M;
  });
  const auto f = design::certify(bad, quick());
  ASSERT_EQ(f.verdict, design::Certified::Refuted);
  EXPECT_GT(std::fabs(std::sin(f.counterexample(0))), 0.5);
}

// diag(cos x, 1) is nonsingular on [0, 1.5] and singular at pi/2 in [0, 2]:
// the det changes sign, which proves a singular point.
TEST(Certify, NonsingularProvedAndRefutedBySignChange) {
  const auto G = [](const auto& z) {
    using S = typename std::decay_t<decltype(z)>::Scalar;
    using std::cos;
    smc::Mat<S, 2, 2> M;
    M << cos(z(0)), S(0.0), S(0.0), S(1.0);
    return M;
  };
  design::DomainBox d = box1(0.0, 1.5, "rad");
  EXPECT_EQ(design::certify(design::nonsingular<1>({"ns", "(t)", "G nonsingular", "sigma_min"}, d, G), quick()).verdict,
            design::Certified::Proved);
  d.hi(0) = 2.0;
  const auto r = design::certify(design::nonsingular<1>({"ns", "(t)", "G nonsingular", "sigma_min"}, d, G), quick());
  ASSERT_EQ(r.verdict, design::Certified::Refuted) << r.how;
  EXPECT_LT(std::min(r.counterexample(0), r.counterexample2(0)), smc::kPi / 2);
  EXPECT_GT(std::max(r.counterexample(0), r.counterexample2(0)), smc::kPi / 2);
}

// (x - y)^2 + 1e-6 > 0 everywhere, but its natural enclosure x^2 - 2xy + y^2
// loses about 2 w |x| on a box of width w across the diagonal: 5 000 boxes do
// not prove it. The certifier stays within its budget and says undecided, with
// the share proved and the open boxes (on the diagonal). And x^2 + y^2 > 0
// fails at the origin: refuted there, not left undecided.
TEST(Certify, BudgetIsRespectedAndUndecidedReportsTheShare) {
  const auto g = [](const auto& z) { return z(0) * z(0) - 2.0 * z(0) * z(1) + z(1) * z(1) + 1e-6; };
  design::CertifyOptions o = quick();
  o.max_boxes = 5000;
  const auto r = design::certify(design::inequality<2>({"q", "(t)", "(x - y)^2 + 1e-6 > 0", "g"}, box2(-1, 1), g), o);
  EXPECT_EQ(r.verdict, design::Certified::Undecided) << r.how;
  EXPECT_LE(r.boxes, o.max_boxes + o.threads);  // each worker may finish the box it holds
  EXPECT_GT(r.proved_share, 0.3);
  EXPECT_LT(r.proved_share, 1.0);
  EXPECT_LE(r.max_depth, o.max_depth);
  ASSERT_FALSE(r.worst_boxes.empty());
  // the open boxes with the lowest lower bounds include one on the diagonal x = y
  // (which no bisection proves); which one is first depends on the workers' timing
  const bool on_diagonal = std::any_of(r.worst_boxes.begin(), r.worst_boxes.end(), [](const design::BoxReport& b) {
    return b.box[0].first <= b.box[1].second && b.box[1].first <= b.box[0].second;
  });
  EXPECT_TRUE(on_diagonal);
  const auto q = [](const auto& z) { return z(0) * z(0) + z(1) * z(1); };
  const auto f = design::certify(design::inequality<2>({"q", "(t)", "x^2 + y^2 > 0", "x^2 + y^2"}, box2(-1, 1), q), o);
  ASSERT_EQ(f.verdict, design::Certified::Refuted);
  EXPECT_EQ(f.counterexample.norm(), 0.0);
}

namespace {
// f = sin(x) (1 - y^2) on [0, 3] x [-1, 1]: its supremum is 1, at (pi/2, 0).
design::DomainBox hump_domain() {
  design::DomainBox d;
  d.names = {"x", "y"};
  d.units = {"1", "1"};
  d.lo = Eigen::Vector2d(0, -1);
  d.hi = Eigen::Vector2d(3, 1);
  return d;
}
const auto hump = [](const auto& z) {
  using std::sin;
  return sin(z(0)) * (1.0 - z(1) * z(1));
};
}  // namespace

TEST(Certify, SupremumEnclosesTheMaximum) {
  const auto s = design::supremum<2>({"sup", "(t)", "sup sin(x) (1 - y^2)", "-"}, hump_domain(), hump);
  const auto e = design::certify_supremum(s, quick());
  EXPECT_TRUE(e.complete);
  EXPECT_LE(e.lower, 1.0);
  EXPECT_GE(e.upper, 1.0);
  EXPECT_LT(e.upper - e.lower, 1e-6);
}

// A constant the design uses for a supremum (beta_i of (8.18)): sup f <= bound
// is proved for a bound above the true supremum and refuted for one below it,
// sampled and certified alike.
TEST(Certify, ABoundOnASupremumIsProvedOrRefuted) {
  const design::DomainBox d = hump_domain();
  const auto f = hump;
  const auto above = design::supremum_bound<2>({"sup", "(t)", "sup f <= 1.001", "f"}, d, 1.001, f);
  const auto below = design::supremum_bound<2>({"sup", "(t)", "sup f <= 0.99", "f"}, d, 0.99, f);
  design::SamplingOptions so;
  so.accept = -1e-9;
  so.reject = -1e-9;
  const auto sa = design::sample(above, so);
  EXPECT_EQ(sa.verdict, design::Verdict::Holds);
  EXPECT_NEAR(sa.worst_margin, 0.001 / 1.001, 1e-9);  // (bound - sup) / bound
  const auto sb = design::sample(below, so);
  EXPECT_EQ(sb.verdict, design::Verdict::Fails);
  EXPECT_NEAR(sb.worst_margin, -0.01 / 0.99, 1e-9);
  const auto ca = design::certify(above, quick());
  EXPECT_EQ(ca.verdict, design::Certified::Proved) << ca.how;
  EXPECT_LE(ca.supremum.upper, 1.001);
  EXPECT_GE(ca.supremum.upper, 1.0);
  const auto cb = design::certify(below, quick());
  EXPECT_EQ(cb.verdict, design::Certified::Refuted) << cb.how;
  EXPECT_GT(cb.supremum.lower, 0.99);
  // the bound exactly at the supremum (attained at x = pi/2, y = 0) cannot be decided
  const auto at = design::supremum_bound<2>({"sup", "(t)", "sup f <= 1", "f"}, d, 1.0, f);
  EXPECT_NE(design::certify(at, quick()).verdict, design::Certified::Refuted);
}

// The centred form: g(x) = x^2 - 2x + 1.0001 on [0, 2] (minimum 1e-4 at x = 1).
// The natural form overestimates by about 4w on a box of width w near the
// minimum, the centred one by about w^2: it proves g > 0 in about 30 boxes,
// where the natural form is still undecided after 1 000 (it needs 1 900). Its
// enclosures hold the values inside random boxes (also with abs, whose
// derivative is enclosed by [-1, 1] at 0).
TEST(Certify, CentredFormTightensNearTheMinimum) {
  const auto g = [](const auto& x) { return x(0) * x(0) - 2.0 * x(0) + 1.0001; };
  design::DomainBox d;
  d.names = {"x"};
  d.units = {"1"};
  d.lo = Eigen::VectorXd::Constant(1, 0.0);
  d.hi = Eigen::VectorXd::Constant(1, 2.0);
  design::CertifyOptions o;
  o.seconds = 600.0;
  o.max_boxes = 1000;
  o.threads = 1;
  const auto nat = design::certify(design::inequality<1>({"g", "(t)", "g > 0", "g"}, d, g), o);
  EXPECT_EQ(nat.verdict, design::Certified::Undecided);  // it needs about 1 900 boxes
  const auto cen = design::certify(design::inequality_centred<1>({"g", "(t)", "g > 0", "g"}, d, g), o);
  ASSERT_EQ(cen.verdict, design::Certified::Proved) << cen.how;
  EXPECT_LT(cen.boxes, 100);  // about 30
  // containment over random boxes, for a function with abs and sin
  const auto h = [](const auto& z) {
    using T = typename std::remove_cvref_t<decltype(z)>::Scalar;
    using std::abs;
    using std::sin;
    const T d = z(0) - 0.3;  // a plain scalar (abs of an autodiff expression is Eigen's, which compares)
    return T(abs(d) * sin(z(1)) + z(0) * z(1));
  };
  const auto spec = design::inequality_centred<2>({"h", "(t)", "h", "h"}, box2(-2, 2), h);
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> u(-2.0, 2.0), w(0.0, 0.5);
  for (int k = 0; k < 2000; ++k) {
    const double a = u(gen), b = u(gen), wa = w(gen), wb = w(gen);
    const Interval e = spec.enclose(design::to_intervals(Eigen::Vector2d(a, b), Eigen::Vector2d(a + wa, b + wb)));
    for (int q = 0; q < 5; ++q) {
      const Eigen::Vector2d z(a + wa * q / 4.0, b + wb * ((q * 3) % 5) / 4.0);
      const double v = h(z);
      ASSERT_TRUE(e.lo <= v && v <= e.hi) << z.transpose() << ": " << v << " outside [" << e.lo << ", " << e.hi << "]";
    }
  }
}

// The sampled and the certified verdicts agree where both decide.
TEST(Certify, SampledAndCertifiedAgree) {
  for (double b : {0.5, 0.69, 0.72, 0.9}) {
    const auto c = design::inequality<2>({"disc", "(t)", "", ""}, box2(-b, b),
                                         [](const auto& z) { return 1.0 - z(0) * z(0) - z(1) * z(1); });
    design::SamplingOptions so;
    const auto s = design::sample(c, so);
    const auto r = design::certify(c, quick());
    if (s.verdict == design::Verdict::Holds) {
      EXPECT_EQ(r.verdict, design::Certified::Proved) << b;
    }
    if (s.verdict == design::Verdict::Fails) {
      EXPECT_EQ(r.verdict, design::Certified::Refuted) << b;
    }
  }
}

// ---- rigor at the edges (from a review of the certifier) ----

// sqrt of an interval reaching below 0 encloses the defined part only: such an
// enclosure proves nothing. sqrt(x) + 1 > 0 is not defined on [-1, 0).
TEST(CertifyEdges, AFunctionOutsideItsDomainProvesNothing) {
  design::DomainBox d = box1(-1.0, 1.0, "1");
  design::CertifyOptions o = quick(2);
  o.max_boxes = 2000;
  using std::sqrt;
  const auto r = design::certify(design::inequality<1>({"s", "(t)", "sqrt(x) + 1 > 0", "g"}, d,
                                                       [](const auto& z) { return sqrt(z(0)) + 1.0; }),
                                 o);
  EXPECT_NE(r.verdict, design::Certified::Proved) << r.how;
  // on [0, 1] it is proved (x^2 sums start at 0 exactly: no spurious negative part either)
  d.lo(0) = 0.0;
  const auto p = design::certify(design::inequality<1>({"s", "(t)", "sqrt(x^2 + x) + 1 > 0", "g"}, d,
                                                       [](const auto& z) { return sqrt(smc::square(z(0)) + z(0)) + 1.0; }),
                                 o);
  EXPECT_EQ(p.verdict, design::Certified::Proved) << p.how;
}

TEST(CertifyEdges, HugeArgumentsReturnAndStayValid) {
  const Interval s = sin(Interval(1e17, 1e17 + 1e3));  // returns (it looped forever before), and spans many periods
  EXPECT_EQ(s.lo, -1.0);
  EXPECT_EQ(s.hi, 1.0);
  const Interval c = cos(Interval(3e16));
  EXPECT_TRUE(c.contains(std::cos(3e16)));
  const Interval p = pow(Interval(-2.0, 1.0), 2e9);  // an even power: [0, 2^2e9] = [0, inf]
  EXPECT_EQ(p.lo, 0.0);
  EXPECT_FALSE(p.is_finite());
}

// The grid's last point lo + (hi - lo) can round one ulp past hi: that point is
// outside the domain and must not refute. 0.2 - x >= 0 holds on [-0.1, 0.2].
TEST(CertifyEdges, NoCounterexampleOutsideTheDomain) {
  design::DomainBox d = box1(-0.1, 0.2, "1");
  const auto r = design::certify(
      design::inequality<1>({"g", "(t)", "0.2 - x >= 0", "g", 0.0, false}, d, [](const auto& z) { return 0.2 - z(0); }),
      quick(2));
  EXPECT_NE(r.verdict, design::Certified::Refuted) << r.how;
}

// det = 1/x changes sign across a pole, not a zero: no refutation from it.
TEST(CertifyEdges, ADetSignChangeAcrossAPoleIsNoSingularPoint) {
  design::DomainBox d = box1(-1.0, 1.0, "1");
  design::CertifyOptions o = quick(2);
  o.max_boxes = 2000;
  const auto r = design::certify(design::nonsingular<1>({"ns", "(t)", "1/x nonsingular", "sigma_min"}, d,
                                                        [](const auto& z) {
                                                          using S = typename std::decay_t<decltype(z)>::Scalar;
                                                          smc::Mat<S, 1, 1> M;
                                                          M(0, 0) = S(1.0) / z(0);
                                                          return M;
                                                        }),
                                 o);
  EXPECT_NE(r.verdict, design::Certified::Refuted) << r.how;
}

// An exception in a condition reaches the caller (not std::terminate in a worker).
TEST(CertifyEdges, AnExceptionInAConditionReachesTheCaller) {
  const auto c = design::inequality<2>({"e", "(t)", "", ""}, box2(-1, 1), [](const auto& z) {
    using S = typename std::decay_t<decltype(z)>::Scalar;
    if constexpr (std::is_same_v<S, Interval>)
      if (z(0).width() < 1.5) throw std::runtime_error("boom");  // in a worker of the branch and bound
    return S(z(0) * z(0) - z(0) * z(0) + 0.1);  // 0.1, but not proved on the root box (dependency)
  });
  EXPECT_THROW(design::certify(c, quick(2)), std::runtime_error);
}
