// core: autodiff Jacobians equal central differences; switching laws; angles.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <cmath>
#include <random>
#include <type_traits>

#include "smc/control/wmr_ch4.hpp"
#include "smc/core/angle.hpp"
#include "smc/core/autodiff.hpp"
#include "smc/core/norms.hpp"
#include "smc/core/portable_math.hpp"
#include "smc/core/switching.hpp"
#include "smc/model/unicycle.hpp"
#include "smc/model/wmr_error.hpp"

using namespace smc;

namespace {

template <int N, class F>
auto central_difference(F&& f, const Vecd<N>& x, double h = 1e-6) {
  const auto f0 = f(x);
  constexpr int M = std::remove_cvref_t<decltype(f0)>::RowsAtCompileTime;
  Matd<M, N> J;
  for (int j = 0; j < N; ++j) {
    Vecd<N> xp = x, xm = x;
    xp(j) += h;
    xm(j) -= h;
    J.col(j) = (f(xp) - f(xm)) / (2 * h);
  }
  return J;
}

std::mt19937 rng(12345);
Vecd<3> random_point(double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return Vecd<3>(u(rng), u(rng), u(rng));
}

}  // namespace

TEST(Autodiff, SlidingFunctionJacobianMatchesCentralDifferences) {
  for (double s : {1.0, -1.0}) {
    const WmrCh4Sigma sigma{0.6, s};
    for (int k = 0; k < 200; ++k) {
      const Vecd<3> x = random_point(3.0);
      const auto J = jacobian<3>([&](const auto& xa) { return sigma(xa); }, x);
      const auto Jfd = central_difference<3>([&](const Vecd<3>& xx) { return Vecd<2>(sigma(xx)); }, x);
      EXPECT_LT((J - Jfd).cwiseAbs().maxCoeff(), 1e-8) << "at " << x.transpose();
      // (4.14)'s printed J_n for v_r > 0 is [0, 1/(1+y^2), c1; 1, 0, 0]
      if (s > 0) {
        EXPECT_NEAR(J(0, 1), 1.0 / (1.0 + x(1) * x(1)), 1e-15);
      }
    }
  }
}

TEST(Autodiff, DriftAndInputMatrixJacobians) {
  const WmrErrorSystem sys{0.25, 0.5};
  for (int k = 0; k < 100; ++k) {
    const Vecd<3> x = random_point(2.0);
    const auto J = jacobian<3>([&](const auto& xa) { return sys.F(0.0, xa); }, x);
    const auto Jfd = central_difference<3>([&](const Vecd<3>& xx) { return Vecd<3>(sys.F(0.0, xx)); }, x);
    EXPECT_LT((J - Jfd).cwiseAbs().maxCoeff(), 1e-8);
    // a column of the unicycle input matrix as a function of q
    const auto Jg = jacobian<3>([](const auto& q) {
      using T = typename std::remove_cvref_t<decltype(q)>::Scalar;
      return Vec<T, 3>(Unicycle{}.G(0.0, q).col(0));
    }, x);
    const auto Jgfd = central_difference<3>([](const Vecd<3>& q) { return Vecd<3>(Unicycle{}.G(0.0, q).col(0)); }, x);
    EXPECT_LT((Jg - Jgfd).cwiseAbs().maxCoeff(), 1e-8);
  }
}

TEST(Autodiff, FixedSizeAtan2AndAtan) {
  for (int k = 0; k < 100; ++k) {
    const Vecd<3> x = random_point(2.0);
    auto f = [](const auto& v) {
      using T = typename std::remove_cvref_t<decltype(v)>::Scalar;
      using std::atan;
      using std::atan2;
      const T a = v(0) * v(1);
      const T b = v(2) + T(3.0);
      return Vec<T, 2>(atan2(a, b), atan(v(0) - v(2)));
    };
    const auto J = jacobian<3>(f, x);
    const auto Jfd = central_difference<3>([&](const Vecd<3>& xx) { return Vecd<2>(f(xx)); }, x);
    EXPECT_LT((J - Jfd).cwiseAbs().maxCoeff(), 1e-8);
  }
  // the atan2 overload keeps a fixed-size derivative (no heap)
  using A = AD<3>;
  static_assert(std::is_same_v<decltype(atan2(std::declval<const A&>(), std::declval<const A&>())), A>);
}

TEST(Switching, SignIsZeroAtZeroAndOtherwiseUnit) {
  EXPECT_EQ(sign(0.0), 0.0);
  EXPECT_EQ(sign(-2.0), -1.0);
  EXPECT_EQ(sign(1e-300), 1.0);
  SwitchingLaw<2> uv{SwitchingKind::UnitVector, Vecd<2>::Zero()};
  EXPECT_EQ(uv(Vecd<2>::Zero()).norm(), 0.0);
  EXPECT_NEAR(uv(Vecd<2>(3, -4)).norm(), 1.0, 1e-15);
}

TEST(Switching, BoundaryLayersApproachSignOutsideTheLayer) {
  const Vecd<2> eps(0.01, 0.05);
  SwitchingLaw<2> ew{SwitchingKind::ElementwiseBoundaryLayer, eps};
  SwitchingLaw<2> uvbl{SwitchingKind::UnitVectorBoundaryLayer, eps};
  SwitchingLaw<2> sat{SwitchingKind::Saturation, eps};
  const Vecd<2> s(0.3, -2.0);
  const Vecd<2> e = ew(s);
  EXPECT_DOUBLE_EQ(e(0), 0.3 / 0.31);
  EXPECT_DOUBLE_EQ(e(1), -2.0 / 2.05);
  EXPECT_DOUBLE_EQ(uvbl(s).norm(), s.norm() / (s.norm() + 0.01));
  EXPECT_EQ(sat(s), Vecd<2>(1.0, -1.0));
  EXPECT_DOUBLE_EQ(sat(Vecd<2>(0.005, 0.01))(0), 0.5);
  // sigma^T sw(sigma) > 0 for sigma != 0: every law opposes sigma
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 100; ++k) {
    const Vecd<2> z(u(rng), u(rng));
    for (auto kind : {SwitchingKind::Sign, SwitchingKind::UnitVector, SwitchingKind::UnitVectorBoundaryLayer,
                      SwitchingKind::ElementwiseBoundaryLayer, SwitchingKind::Saturation})
      EXPECT_GT(z.dot(SwitchingLaw<2>{kind, eps}(z)), 0.0);
  }
}

TEST(Switching, SmoothLawsHaveFiniteAutodiffJacobiansOnTheSurfaceItself) {
  // d/ds [s/(||s|| + eps)] = I/eps at s = 0 (the stiff solver needs it there:
  // a boundary-layer SMC keeps sigma at exactly 0 once it is reached).
  using A = AD<2>;
  for (const SwitchingKind k : {SwitchingKind::UnitVectorBoundaryLayer, SwitchingKind::ElementwiseBoundaryLayer}) {
    SwitchingLaw<2> law{k, Vecd<2>(0.01, 0.01)};
    Vec<A, 2> s(A(0.0, Vecd<2>(1, 0)), A(0.0, Vecd<2>(0, 1)));
    const Vec<A, 2> w = law.apply(s);
    for (int r = 0; r < 2; ++r) {
      EXPECT_EQ(w(r).value(), 0.0);
      for (int c = 0; c < 2; ++c) EXPECT_DOUBLE_EQ(w(r).derivatives()(c), r == c ? 100.0 : 0.0) << r << c;
    }
    // and just off the surface, the derivative is continuous (central differences of the double law)
    const Vecd<2> x(1e-9, -2e-9);
    Vec<A, 2> sx(A(x(0), Vecd<2>(1, 0)), A(x(1), Vecd<2>(0, 1)));
    const Vec<A, 2> wx = law.apply(sx);
    for (int c = 0; c < 2; ++c) {
      Vecd<2> h = Vecd<2>::Zero();
      h(c) = 1e-12;
      const Vecd<2> fd = (law(x + h) - law(x - h)) / 2e-12;
      for (int r = 0; r < 2; ++r) EXPECT_NEAR(wx(r).derivatives()(c), fd(r), 1e-3 * 100.0) << r << c;
    }
  }
}

TEST(Angle, WrapToMinusPiPi) {
  EXPECT_DOUBLE_EQ(wrap_angle(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_angle(-kPi), kPi);
  EXPECT_NEAR(wrap_angle(3 * kPi / 2), -kPi / 2, 1e-15);
  EXPECT_NEAR(wrap_angle(-7.0), -7.0 + 2 * kPi, 1e-15);
  for (double a = -20; a < 20; a += 0.37) {
    const double w = wrap_angle(a);
    EXPECT_GT(w, -kPi);
    EXPECT_LE(w, kPi);
    EXPECT_NEAR(std::remainder(a - w, 2 * kPi), 0.0, 1e-12);
  }
}

namespace {
/// The AD derivative of ||A + s D||_2 at s = 0 against a central difference.
template <int R, int C>
void expect_spectral_norm_derivative(std::mt19937& g) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    Matd<R, C> A, D;
    for (int i = 0; i < R; ++i)
      for (int j = 0; j < C; ++j) {
        A(i, j) = u(g);
        D(i, j) = u(g);
      }
    Mat<AD<1>, R, C> M;
    for (int i = 0; i < R; ++i)
      for (int j = 0; j < C; ++j) M(i, j) = AD<1>(A(i, j), Vecd<1>(D(i, j)));
    const AD<1> n = spectral_norm(M);
    const double h = 1e-6;
    const double fd = (spectral_norm(Matd<R, C>(A + h * D)) - spectral_norm(Matd<R, C>(A - h * D))) / (2 * h);
    EXPECT_NEAR(n.value(), spectral_norm(A), 1e-12 * spectral_norm(A)) << R << "x" << C;
    EXPECT_NEAR(n.derivatives()(0), fd, 1e-6 * std::max(1.0, std::abs(fd))) << R << "x" << C << " trial " << trial;
  }
}
}  // namespace

TEST(Norms, TheSpectralNormOnAutodiffHasTheDifferenceQuotientAsDerivative) {
  // d||A||_2 = u^T dA v with the singular vectors of the largest (simple) singular value
  std::mt19937 g(11);
  expect_spectral_norm_derivative<2, 3>(g);
  expect_spectral_norm_derivative<3, 2>(g);
  expect_spectral_norm_derivative<2, 2>(g);
  expect_spectral_norm_derivative<1, 3>(g);
  expect_spectral_norm_derivative<3, 1>(g);
  // at A = 0 there is no derivative: 0, not NaN
  const Mat<AD<1>, 2, 2> Z = Mat<AD<1>, 2, 2>::Constant(AD<1>(0.0, Vecd<1>(1.0)));
  EXPECT_EQ(spectral_norm(Z).value(), 0.0);
  EXPECT_EQ(spectral_norm(Z).derivatives()(0), 0.0);
}

TEST(Angle, WrappingAnAutodiffAngleKeepsItsDerivative) {
  for (double a : {-7.0, -3.5, 0.3, 3.2, 9.9}) {
    const AD<2> w = wrap_angle(AD<2>(a, Vecd<2>(1.0, -2.0)));
    EXPECT_EQ(w.value(), wrap_angle(a));  // the same value as the double path
    EXPECT_EQ(w.derivatives()(0), 1.0);
    EXPECT_EQ(w.derivatives()(1), -2.0);
  }
}

TEST(AutoDiff, NestedForwardModeGivesTheJacobianOfAJacobian) {
  // f(x) = (x0^2 x1, sin x1): J = [[2 x0 x1, x0^2], [0, cos x1]]; d J00/dx = (2 x1, 2 x0)
  const auto f = [](const auto& x) {
    using std::sin;
    using T = std::remove_cvref_t<decltype(x(0))>;
    return Vec<T, 2>(x(0) * x(0) * x(1), sin(x(1)));
  };
  const Vecd<2> x(0.7, -1.3);
  const auto vj = value_and_jacobian<2>(f, seed<2>(x));  // Jacobian on AD<2>: nested
  EXPECT_DOUBLE_EQ(vj.jacobian(0, 0).value(), 2 * x(0) * x(1));
  EXPECT_DOUBLE_EQ(vj.jacobian(0, 0).derivatives()(0), 2 * x(1));
  EXPECT_DOUBLE_EQ(vj.jacobian(0, 0).derivatives()(1), 2 * x(0));
  EXPECT_DOUBLE_EQ(vj.jacobian(0, 1).derivatives()(0), 2 * x(0));
  EXPECT_DOUBLE_EQ(vj.jacobian(1, 1).derivatives()(1), -std::sin(x(1)));
  EXPECT_DOUBLE_EQ(vj.value(1).derivatives()(1), std::cos(x(1)));
}

// core/portable_math.hpp: the controller's sin, cos, atan in double, the same
// bits on host and firmware; against the C library (glibc, near correctly
// rounded) they must be within 1 ulp everywhere, and exact at special values.
namespace {
long ulp_distance(double a, double b) {
  auto key = [](double v) {
    const auto i = std::bit_cast<std::int64_t>(v);
    return i < 0 ? std::numeric_limits<std::int64_t>::min() - i : i;
  };
  return static_cast<long>(std::llabs(key(a) - key(b)));
}
}  // namespace

TEST(PortableMath, WithinOneUlpOfTheCLibraryOverSixteenDecades) {
  std::mt19937_64 g(7);
  std::uniform_real_distribution<double> sgn(-1.0, 1.0), dec(-10.0, 6.0);
  long worst_sin = 0, worst_cos = 0, worst_atan = 0;
  for (int i = 0; i < 1000000; ++i) {
    const double x = sgn(g) * std::pow(10.0, dec(g));
    worst_sin = std::max(worst_sin, ulp_distance(smc::pmath::sin(x), std::sin(x)));
    worst_cos = std::max(worst_cos, ulp_distance(smc::pmath::cos(x), std::cos(x)));
    worst_atan = std::max(worst_atan, ulp_distance(smc::pmath::atan(1e4 * x), std::atan(1e4 * x)));
  }
  EXPECT_LE(worst_sin, 1);
  EXPECT_LE(worst_cos, 1);
  EXPECT_LE(worst_atan, 1);
}

TEST(PortableMath, TanAndExpWithinOneUlpOfTheCLibrary) {
  std::mt19937_64 g(11);
  std::uniform_real_distribution<double> sgn(-1.0, 1.0), dec(-10.0, 6.0), wide(-745.0, 709.7);
  long worst_tan = 0, worst_exp = 0, worst_exp_small = 0;
  for (int i = 0; i < 1000000; ++i) {
    const double x = sgn(g) * std::pow(10.0, dec(g));
    worst_tan = std::max(worst_tan, ulp_distance(smc::pmath::tan(x), std::tan(x)));
    const double e = wide(g);  // the whole range, subnormal results included
    worst_exp = std::max(worst_exp, ulp_distance(smc::pmath::exp(e), std::exp(e)));
    const double s = sgn(g) * std::pow(10.0, dec(g) / 2.0 - 2.0);  // near 0, where exp(x) - 1 matters
    worst_exp_small = std::max(worst_exp_small, ulp_distance(smc::pmath::exp(s), std::exp(s)));
  }
  EXPECT_LE(worst_tan, 1);
  EXPECT_LE(worst_exp, 1);
  EXPECT_LE(worst_exp_small, 1);
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(smc::pmath::exp(0.0), 1.0);
  EXPECT_EQ(smc::pmath::exp(-inf), 0.0);
  EXPECT_EQ(smc::pmath::exp(inf), inf);
  EXPECT_EQ(smc::pmath::exp(710.0), inf);
  EXPECT_EQ(smc::pmath::exp(-746.0), 0.0);
  EXPECT_TRUE(std::isnan(smc::pmath::exp(std::numeric_limits<double>::quiet_NaN())));
  EXPECT_LE(ulp_distance(smc::pmath::exp(1.0), std::exp(1.0)), 1);  // fdlibm: 1 ulp from the rounded e
  EXPECT_EQ(smc::pmath::tan(0.0), 0.0);
  EXPECT_TRUE(std::signbit(smc::pmath::tan(-0.0)));
  EXPECT_TRUE(std::isnan(smc::pmath::tan(inf)));
  for (double x : {0.3, 1.0, 1.5, 2.5, 10.0, 1234.5}) EXPECT_EQ(smc::pmath::tan(-x), -smc::pmath::tan(x));
  // smc::math dispatches: pmath in double, the C library in float
  EXPECT_EQ(smc::math::exp(0.7), smc::pmath::exp(0.7));
  EXPECT_EQ(smc::math::tan(0.7f), std::tan(0.7f));
}

TEST(PortableMath, SpecialValuesAndSymmetry) {
  EXPECT_TRUE(std::isnan(smc::pmath::sin(std::numeric_limits<double>::infinity())));
  EXPECT_TRUE(std::isnan(smc::pmath::cos(std::numeric_limits<double>::quiet_NaN())));
  EXPECT_TRUE(std::isnan(smc::pmath::atan(std::numeric_limits<double>::quiet_NaN())));
  EXPECT_EQ(smc::pmath::atan(std::numeric_limits<double>::infinity()), std::atan(std::numeric_limits<double>::infinity()));
  EXPECT_EQ(smc::pmath::sin(0.0), 0.0);
  EXPECT_TRUE(std::signbit(smc::pmath::sin(-0.0)));
  EXPECT_EQ(smc::pmath::cos(0.0), 1.0);
  for (double x : {0.3, 1.0, 2.5, 10.0, 1234.5}) {
    EXPECT_EQ(smc::pmath::sin(-x), -smc::pmath::sin(x));
    EXPECT_EQ(smc::pmath::cos(-x), smc::pmath::cos(x));
    EXPECT_EQ(smc::pmath::atan(-x), -smc::pmath::atan(x));
  }
  // Beyond 2^20 pi/2 the C library's reduction is used.
  EXPECT_EQ(smc::pmath::sin(1e7), std::sin(1e7));
}

// -ffp-contract=off on smc_core's interface (CMakeLists.txt): a * b + c rounds
// twice, as the firmware's soft-float does, even in code compiled for a
// target with an FMA (both compilers fuse it there by default).
#if defined(__x86_64__)
__attribute__((target("fma"), noinline)) double mul_add_on_an_fma_target(double a, double b, double c) {
  return a * b + c;
}
TEST(Core, NoFusedMultiplyAddEvenOnAnFmaTarget) {
  if (!__builtin_cpu_supports("fma")) GTEST_SKIP() << "this CPU has no FMA";
  volatile double a = 1.0 + 0x1p-30, b = 1.0 - 0x1p-30, c = -1.0;
  // a b = 1 - 2^-60 exactly: rounded to 1 first, a b + c = 0; fused, -2^-60
  EXPECT_EQ(mul_add_on_an_fma_target(a, b, c), 0.0);
}
#endif
