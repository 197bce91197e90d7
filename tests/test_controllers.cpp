// Typed tests shared by every controller of control/ (issue 8, item 6):
// at random states of its domain, and with random uncertainties inside the
// assumed bounds where the law has bounds, the closed-loop sliding variable
// satisfies the reaching condition sigma^T sigma' <= -eta ||sigma|| that the
// law's theorem promises, and a controller step allocates nothing. The
// decentralised law (6.28) is in the same suite, stepped through LocalState.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "alloc_counter.hpp"
#include "smc/control/decentralised_smc.hpp"
#include "smc/control/double_integrator_smc.hpp"
#include "smc/control/grf_smc.hpp"
#include "smc/control/wmr_ch4.hpp"
#include "smc/model/wmr_error.hpp"
#include "smc/model/wmr_grf.hpp"

using namespace smc;

namespace {

std::mt19937 rng(2026);
double uni(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
/// A random vector of norm at most r (for an uncertainty inside its bound).
template <int N>
Vecd<N> within(double r) {
  Vecd<N> v;
  for (int i = 0; i < N; ++i) v(i) = uni(-1, 1);
  return v.norm() > 0 ? Vecd<N>(v * (uni(0, 1) * r / v.norm())) : v;
}

/// What one case of the suite provides: a random closed-loop point
/// (sigma, sigma', eta) and one controller step for the allocation count.
struct Sample {
  Eigen::VectorXd sigma, sigma_dot;
  double eta = 0.0;
  bool valid = false;  // outside the law's domain: skipped
};

/// (3.14) on the double integrator x1' = x2, x2' = u: sigma' = -rho sign(sigma) (3.23).
struct DoubleIntegratorCase {
  static constexpr const char* name = "DoubleIntegratorSmc (3.14)";
  DoubleIntegratorSmc law{2.0, 1.5, SwitchingLaw<1>{SwitchingKind::Sign, Vecd<1>::Zero()}};
  Sample sample() const {
    const Vecd<2> x(uni(-3, 3), uni(-3, 3));
    const double u = law.control(x);
    Sample s;
    s.sigma = Eigen::VectorXd::Constant(1, law.sigma(x));
    s.sigma_dot = Eigen::VectorXd::Constant(1, law.c * x(1) + u);  // sigma' = c x2 + x2'
    s.eta = law.rho;
    s.valid = true;
    return s;
  }
  double step(int k) const { return law.control(Vecd<2>(0.01 * k, -0.3)); }
};

/// (4.14) on the error system (4.7): sigma' = -eta sw(sigma) (4.16), inside Omega (4.8).
struct WmrCh4Case {
  static constexpr const char* name = "WmrCh4Controller (4.14)";
  WmrCh4Controller law{0.6, 1.2, 0.1, SwitchingLaw<2>{SwitchingKind::Sign, Vecd<2>::Zero()}};
  Sample sample() const {
    const double vr = rng() % 2 ? 0.25 : -0.25, wr = uni(-1, 1);
    const Vecd<3> qe(uni(-1, 1), uni(-1, 1), uni(-3, 3));
    Sample s;
    if (!wmr_ch4_domain(qe, 0.6, vr > 0 ? 1 : -1).inside) return s;
    const auto r = law.compute(0.0, qe, vr, wr);
    if (r.status != ControlStatus::Ok) return s;
    const WmrErrorSystem sys{vr, wr};
    s.sigma = r.sigma;
    s.sigma_dot = r.J * (sys.F(0, qe) + sys.G(0, qe) * r.u);  // (4.15)
    s.eta = 0.1;                                              // min(eta1, eta2), (4.17) as corrected
    s.valid = true;
    return s;
  }
  double step(int k) const { return law.compute(0.01 * k, Vecd<3>(-0.2, 0.1, 0.3), 0.25, 0.5).u(0); }
};

/// (5.27) in the GRF on the robot's error system (5.36), with any Psi, Phi
/// inside the bounds (5.43)-(5.44): sigma^T sigma' <= -eta ||sigma|| (5.32).
struct GrfCase {
  static constexpr const char* name = "GrfSmc (5.27)";
  GrfSmc<WmrGrfErrorSystem, WmrGrfSigma, WmrGrfDelta, WmrGrfMu> law = [] {
    GrfSmc<WmrGrfErrorSystem, WmrGrfSigma, WmrGrfDelta, WmrGrfMu> l;
    l.sigma = WmrGrfSigma{1.0, 1.0, 0.01};
    l.delta = WmrGrfDelta{5e-5};
    l.eta = Vecd<2>::Constant(5.0);
    l.law.kind = SwitchingKind::UnitVector;
    return l;
  }();
  Sample sample() const {
    const WmrGrfErrorSystem sys{uni(0.05, 1.0), uni(-2, 2)};
    const Vecd<3> x(uni(-1, 1), uni(-0.9, 0.9), uni(-3, 3));
    const auto r = law.compute(sys, 0.0, x);
    Sample s;
    if (r.status != ControlStatus::Ok) return s;
    const Vecd<3> psi = within<3>(law.delta(sys, 0.0, x));
    const Vecd<2> phi = within<2>(law.mu(sys, 0.0, x));
    s.sigma = r.sigma;
    s.sigma_dot = r.J * (sys.F(0, x) + sys.G(0, x) * (r.u + phi) + psi);  // (5.28)
    s.eta = 5.0 * (1 - 1e-9);
    s.valid = true;
    return s;
  }
  double step(int k) const { return law.compute(WmrGrfErrorSystem{0.3, 0.5}, 0.01 * k, Vecd<3>(0.1, -0.2, 0.4)).u(0); }
};

// (6.28) for one subsystem in the coordinates (6.7): z_b' = A3 z_a + A4 z_b +
// B2 (u + phi) + sum_j Gamma^b_ji(z_i) + delta^b with |phi| <= rho(z_i) and
// |delta^b| <= mu(z_i) + nu (nu <= zeta - eta): sigma sigma' <= -eta |sigma|.
struct Known {
  template <class S>
  Vec<S, 1> operator()(double, const Vec<S, 2>& z) const { return Vec<S, 1>(0.3 * z(0) * z(0)); }
};
struct Rho {
  template <class S>
  S operator()(double, const Vec<S, 2>& z) const {
    using std::abs;
    return 2.0 * abs(z(0)) + 0.5 * abs(z(1));
  }
};
struct Mu {
  template <class S>
  S operator()(double, const Vec<S, 2>& z) const {
    using std::sin;
    return 0.4 * sin(z(0)) * sin(z(0));
  }
};
struct Zeta {
  template <class S>
  S operator()(double, const Vec<S, 2>&) const { return S(3.0); }
};
using LawD = DecentralisedSmc<2, 1, Known, Rho, Mu, Zeta>;

struct DecentralisedCase {
  static constexpr const char* name = "DecentralisedSmc (6.28)";
  static constexpr double kNu = 1.0, kEta = 3.0 - kNu;  // coupling part nu <= 1 covered by zeta = 3
  std::array<LawD, 3> laws = [] {
    std::array<LawD, 3> ls{};
    for (std::size_t i = 0; i < 3; ++i) {
      LawD& l = ls[i];
      l.T << 1.0, 0.0, 0.4 + 0.1 * static_cast<double>(i), 1.0;
      l.A3 = Matd<1, 1>(-1.5);
      l.A4 = Matd<1, 1>(0.7);
      l.B2 = Matd<1, 1>(2.0 + static_cast<double>(i));
      l.law = SwitchingLaw<1>{SwitchingKind::Sign, Vecd<1>::Zero()};
    }
    return ls;
  }();
  Sample sample() const {
    const std::size_t i = rng() % 3;
    double xs[6];
    for (double& v : xs) v = uni(-2, 2);
    double u[3];
    decentralised_control<2, 1>(laws.data(), GlobalStateView<2>(xs, 3), 0.0, u);  // each law: x_i only
    const LawD& l = laws[i];
    const Vecd<2> z = l.T * Vecd<2>(xs[2 * i], xs[2 * i + 1]);
    const double phi = uni(-1, 1) * l.rho(0.0, z);
    const double delta_b = uni(-1, 1) * (l.mu(0.0, z) + kNu);
    const double zdot_b = l.A3(0, 0) * z(0) + l.A4(0, 0) * z(1) + l.B2(0, 0) * (u[i] + phi) + l.known(0.0, z)(0) + delta_b;
    Sample s;
    s.sigma = Eigen::VectorXd::Constant(1, z(1));  // sigma_i = z_i^b (6.13)
    s.sigma_dot = Eigen::VectorXd::Constant(1, zdot_b);
    s.eta = kEta * (1 - 1e-12);
    s.valid = true;
    return s;
  }
  double step(int k) const {
    double xs[6] = {0.01 * k, -0.2, 0.3, 0.1, -0.4, 0.2}, u[3];
    decentralised_control<2, 1>(laws.data(), GlobalStateView<2>(xs, 3), 0.01 * k, u);
    return u[0] + u[1] + u[2];
  }
};

template <class C>
class Controller : public ::testing::Test {
 protected:
  C c{};
};
using Controllers = ::testing::Types<DoubleIntegratorCase, WmrCh4Case, GrfCase, DecentralisedCase>;
class ControllerName {
 public:
  template <class C>
  static std::string GetName(int) {
    std::string n = C::name;
    return n.substr(0, n.find(' '));
  }
};
TYPED_TEST_SUITE(Controller, Controllers, ControllerName);

}  // namespace

TYPED_TEST(Controller, SatisfiesTheReachingConditionItsTheoremPromises) {
  int tested = 0;
  for (int k = 0; k < 600; ++k) {
    const Sample s = this->c.sample();
    if (!s.valid) continue;
    ++tested;
    const double lhs = s.sigma.dot(s.sigma_dot), rhs = -s.eta * s.sigma.norm();
    EXPECT_LE(lhs, rhs + 1e-12 * (1.0 + std::abs(rhs))) << TypeParam::name << " sigma = " << s.sigma.transpose()
                                                         << " sigma' = " << s.sigma_dot.transpose();
  }
  EXPECT_GT(tested, 200) << TypeParam::name;
}

TYPED_TEST(Controller, AStepAllocatesNothing) {
  double acc = 0.0;
  const std::size_t before = test::allocation_count();
  Eigen::internal::set_is_malloc_allowed(false);
  for (int k = 0; k < 1000; ++k) acc += this->c.step(k);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(test::allocation_count() - before, 0u) << TypeParam::name;
  EXPECT_TRUE(std::isfinite(acc));
}
