// model: the Pfaffian constraint, the error system (4.7) as the exact time
// derivative of (4.5), the wheel mapping (4.3), the DC motor (4.19).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "smc/core/autodiff.hpp"
#include "smc/model/bicycle.hpp"
#include "smc/model/control_affine.hpp"
#include "smc/model/cstr.hpp"
#include "smc/model/domain.hpp"
#include "smc/model/vehicle.hpp"
#include "smc/model/dc_motor.hpp"
#include "smc/model/differential_drive.hpp"
#include "smc/model/double_integrator.hpp"
#include "smc/model/reference.hpp"
#include "smc/model/unicycle.hpp"
#include "smc/model/wmr_error.hpp"
#include "smc/sim/feedback_loop.hpp"

using namespace smc;

namespace {
std::mt19937 rng(7);
double uni(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
}  // namespace

static_assert(ControlAffineModel<Unicycle>);
static_assert(ControlAffineModel<Bicycle>);
static_assert(ControlAffineModel<WmrErrorSystem>);
static_assert(ControlAffineModel<DoubleIntegrator>);

TEST(Unicycle, VelocitiesSatisfyThePfaffianConstraint) {
  for (int k = 0; k < 100; ++k) {
    const Vecd<3> q(uni(-5, 5), uni(-5, 5), uni(-10, 10));
    const Vecd<2> u(uni(-1, 1), uni(-3, 3));
    const Vecd<3> dq = Unicycle{}.G(0.0, q) * u;                   // (4.2)
    EXPECT_NEAR((Unicycle::constraint(q) * dq)(0), 0.0, 1e-15);   // (4.1)
  }
}

TEST(WmrErrorSystem, IsTheTimeDerivativeOfTheErrorCoordinates) {
  // d/dt [T~(q)(q_r - q)] along q' = S(q) u, q_r' = S(q_r) u_r must equal (4.7).
  for (int k = 0; k < 200; ++k) {
    const Vecd<3> q(uni(-2, 2), uni(-2, 2), uni(-3, 3));
    const Vecd<3> qr(uni(-2, 2), uni(-2, 2), uni(-3, 3));
    const Vecd<2> u(uni(-1, 1), uni(-2, 2));
    const Vecd<2> ur(uni(0.1, 1), uni(-1, 1));
    const Vecd<3> dq = Unicycle{}.G(0, q) * u;
    const Vecd<3> dqr = Unicycle{}.G(0, qr) * ur;
    // q_e as a function of the 6-vector (q, q_r), differentiated by autodiff
    auto qe_of = [](const auto& z) {
      using T = typename std::remove_cvref_t<decltype(z)>::Scalar;
      const Vec<T, 3> qq(z(0), z(1), z(2)), rr(z(3), z(4), z(5));
      return Vec<T, 3>(error_rotation(qq(2)) * (rr - qq));
    };
    Vecd<6> z;
    z << q, qr;
    Vecd<6> dz;
    dz << dq, dqr;
    const Vecd<3> dqe = jacobian<6>(qe_of, z) * dz;
    const Vecd<3> qe = error_coordinates(q, qr);
    const WmrErrorSystem sys{ur(0), ur(1)};
    const Vecd<3> model = sys.F(0, qe) + sys.G(0, qe) * u;  // (4.7)
    EXPECT_LT((dqe - model).norm(), 1e-12);
  }
}

TEST(ErrorCoordinates, InverseRotationRecoversThePoseError) {
  const Vecd<3> q(0.3, -0.2, 2.5), qr(-1.0, 0.4, -2.9);
  const Vecd<3> qe = error_coordinates(q, qr);
  EXPECT_LE(std::abs(qe(2)), kPi);
  const Vecd<3> back = error_rotation(q(2)).transpose() * qe;  // (4.6): T~^-1 = T~^T
  EXPECT_NEAR(back(0), qr(0) - q(0), 1e-14);
  EXPECT_NEAR(back(1), qr(1) - q(1), 1e-14);
  EXPECT_NEAR(std::remainder(back(2) - (qr(2) - q(2)), 2 * kPi), 0.0, 1e-14);
}

TEST(DifferentialDrive, InverseOfTheWheelMapping) {
  const DifferentialDrive dd{0.0315, 0.09};
  for (int k = 0; k < 50; ++k) {
    const double v = uni(-1, 1), w = uni(-3, 3);
    const Vecd<2> wheels = dd.wheel_speeds(v, w);
    const Vecd<2> back = dd.body_velocity(wheels(0), wheels(1));  // (4.3)
    EXPECT_NEAR(back(0), v, 1e-12);
    EXPECT_NEAR(back(1), w, 1e-12);
  }
  // equal wheel speeds drive straight
  EXPECT_EQ(dd.body_velocity(10, 10)(1), 0.0);
}

TEST(DcMotor, DcGainMatchesTable41) {
  const DcMotor m{};
  // errata: rev/s per volt; at 8.7 V Table 4.1 reads 71 counts/32 = 2.22 rev/s
  EXPECT_NEAR(m.dc_gain() * 8.697, 2.22, 0.05);
  // the step response of (4.19) settles at dc_gain * u (integrated, not an identity of the formulas)
  double w = 0.0;
  const double h = 1e-3 / m.a;
  for (int k = 0; k < 20000; ++k) w += h * m.derivative(w, 5.0);  // 20 time constants, explicit Euler
  EXPECT_NEAR(w, 5.0 * m.dc_gain(), 1e-6 * m.dc_gain());
}

TEST(Reference, ClosedFormSatisfiesTheReferenceDynamics) {
  const ConstantTwistReference ref{0.25, 0.5};
  const Vecd<3> q0(0, 0, kPi / 4);
  for (double t = 0; t < 20; t += 1.3) {
    const double h = 1e-5;
    const Vecd<3> d = (ref.exact(t + h, q0) - ref.exact(t - h, q0)) / (2 * h);
    EXPECT_LT((d - ref.derivative(t, ref.exact(t, q0))).norm(), 1e-9);  // (4.4)
  }
}

TEST(ControlAffinePlant, AddsMatchedAndMismatchedRealisations) {
  struct Phi {
    Vecd<1> operator()(double t, const Vecd<2>&) const { return Vecd<1>(0.5 * t); }
  };
  struct Psi {
    Vecd<2> operator()(double, const Vecd<2>& x) const { return Vecd<2>(0.1 * x(1), 0.0); }
  };
  const ControlAffinePlant<DoubleIntegrator, Phi, Psi> plant{};
  const Vecd<2> dx = plant(2.0, Vecd<2>(1.0, 3.0), Vecd<1>(-1.0));  // (5.1)
  EXPECT_DOUBLE_EQ(dx(0), 3.0 + 0.3);
  EXPECT_DOUBLE_EQ(dx(1), -1.0 + 1.0);
}

TEST(Domain, NamesTheFirstBoundCrossedWithItsSignedMargin) {
  BoxDomain<3, 2> D;
  D.name = "test";
  D.bounds = {Bound{1, -20.0, 20.0, true, "|x2| < 20", "(6.72)"}, Bound{0, 0.0, kUnbounded, false, "x1 >= 0", "(t)"}};
  double m = 0.0;
  EXPECT_EQ(D.violated(Vecd<3>(1.0, 19.0, 1e9), &m), nullptr);
  EXPECT_DOUBLE_EQ(m, 1.0);  // the closest bound: 20 - 19
  const Bound* b = D.violated(Vecd<3>(1.0, -20.5, 0.0), &m);
  ASSERT_NE(b, nullptr);
  EXPECT_STREQ(b->what, "|x2| < 20");
  EXPECT_STREQ(b->equation, "(6.72)");
  EXPECT_DOUBLE_EQ(m, -0.5);
  EXPECT_FALSE(D.contains(Vecd<3>(1.0, 20.0, 0.0)));  // strict: the boundary is outside
  EXPECT_TRUE(D.contains(Vecd<3>(0.0, 0.0, 0.0)));    // closed: the boundary is inside
  b = D.violated(Vecd<3>(-1e-9, 0.0, 0.0));
  ASSERT_NE(b, nullptr);
  EXPECT_STREQ(b->what, "x1 >= 0");
  EXPECT_FALSE(D.contains(Vecd<3>(NAN, 0.0, 0.0)));  // NaN is never inside
  double lo, hi;
  D.interval(2, lo, hi);
  EXPECT_TRUE(std::isinf(lo) && std::isinf(hi));
  D.interval(0, lo, hi);
  EXPECT_EQ(lo, 0.0);
  EXPECT_TRUE(std::isinf(hi));
}

TEST(Cstr, DomainIsTheConcentrationsAndTemperatureBandOfSection651) {
  const CstrCascade p{};
  for (int i = 0; i < 3; ++i) {
    const auto D = p.domain(i);
    EXPECT_TRUE(D.contains(Vecd<2>::Zero()));                        // the steady state of Table 6.2
    EXPECT_TRUE(D.contains(Vecd<2>(-p.Cs[i], 100.0)));               // C_Ai = 0 at the band's edge
    EXPECT_FALSE(D.contains(Vecd<2>(-p.Cs[i] - 1e-9, 0.0)));         // C_Ai < 0
    EXPECT_FALSE(D.contains(Vecd<2>(4.0 - p.Cs[i] + 1e-9, 0.0)));    // beyond the largest feed
    EXPECT_STREQ(D.violated(Vecd<2>(0.0, -100.5))->what, "|T_i - T_i^s| <= domain.dT_max (100 K by default)");
  }
}

TEST(Vehicle, DesignForm665IsThePlantInErrorCoordinatesExactly) {
  // x_i' = A x_i + B (u_i - 220) + Xi_ii(x_i) + Xi_i(i-1)(x_(i-1)) of (6.65)
  // (errata: quadratic coefficient beta A_p / m) is (3.95)-(3.97) through
  // (6.62)-(6.64), with no linearisation error: checked at random states.
  const Vehicle veh{};
  EXPECT_NEAR(veh.cruise_force(), 220.0, 1e-12);
  EXPECT_NEAR(veh.q1(), 0.15 / 1300.0, 1e-18);
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> U(-5.0, 5.0);
  for (int k = 0; k < 50; ++k) {
    const Vecd<3> x(U(gen), U(gen), U(gen) / 10.0), xp(U(gen), U(gen), U(gen) / 10.0);
    const double u = 220.0 + 100.0 * U(gen);
    const Vecd<3> s = veh.physical(x), sp = veh.physical(xp);
    EXPECT_LT((veh.error(s(0), s(1), s(2)) - x).norm(), 1e-12);  // physical() inverts error()
    const Vecd<3> ds = veh.dynamics(s(1), sp(1), s(2), u);
    // d/dt of (6.62)-(6.64): x1' = xi' - beta v', x2' = v', x3' = f' / 1000
    const Vecd<3> dx(ds(0) - veh.beta * ds(1), ds(1), ds(2) / 1000.0);
    const Vecd<3> form = veh.A() * x + veh.B() * (u - veh.cruise_force()) + veh.Xi_ii(x) + veh.Xi_prev(xp);
    EXPECT_LT((dx - form).norm(), 1e-10 * (1.0 + dx.norm())) << k;
  }
  EXPECT_STREQ(veh.domain().violated(Vecd<3>(0.0, 20.0, 0.0))->what, "(6.72) |x_i2| < 20");
}

// ---- the nonholonomic models of section 3.3 along simulated paths ----

namespace {
/// A driftless model q' = S(q) u(t) driven open loop by smooth inputs, as a
/// sim::FeedbackLoop (the engine's Dopri5, rtol 1e-10), recording q.
template <class Model>
struct OpenLoopPlant {
  static constexpr int nx = Model::nx, nu = Model::nu;
  Model model{};
  template <class S>
  void derivative(double t, const S* x, const S* u, S* dx) const {
    const Vec<S, nx> dq = model.G(t, Vec<S, nx>(Eigen::Map<const Vec<S, nx>>(x))) * Vec<S, 2>(u[0], u[1]);
    for (int k = 0; k < nx; ++k) dx[k] = dq(k);
  }
};
struct SmoothInputs {  // u(t) = (1 + 0.5 sin t, 0.8 cos 0.7 t)
  static constexpr bool infallible = true;
  template <class S>
  sim::LoopStatus control(double t, const S*, S* u) const {
    u[0] = S(1.0 + 0.5 * std::sin(t));
    u[1] = S(0.8 * std::cos(0.7 * t));
    return {};
  }
  bool reached(double, const double*) const { return false; }
};
template <int NX>
struct RecordQ {
  std::vector<std::string> columns() const {
    std::vector<std::string> c{"t"};
    for (int k = 0; k < NX; ++k) c.push_back("q" + std::to_string(k + 1));
    return c;
  }
  template <class P>
  void record(const P&, const SmoothInputs&, double t, const double* x, const double*, double* row) const {
    row[0] = t;
    for (int k = 0; k < NX; ++k) row[1 + k] = x[k];
  }
};

/// The largest |A(q) q'| along a simulated path, q' by fourth-order central
/// differences of the recorded q: error O(dt^4) plus the dense output's error
/// (~1e-11 at rtol 1e-11) over dt = 1e-3, so ~1e-8 where the model holds.
template <class Model, class Constraint>
double path_constraint_residual(const Model& m, Constraint&& A, const Vecd<Model::nx>& q0) {
  constexpr int n = Model::nx;
  sim::FeedbackLoop<OpenLoopPlant<Model>, SmoothInputs, RecordQ<n>> L;
  L.plant.model = m;
  sim::SimConfig cfg;
  cfg.T = 10.0;
  cfg.output_dt = 1e-3;
  cfg.rtol = 1e-11;
  cfg.atol = 1e-13;
  typename decltype(L)::State x0{};
  for (int k = 0; k < n; ++k) x0[static_cast<std::size_t>(k)] = q0(k);
  const sim::SimResult r = sim::simulate(L, x0, cfg);
  EXPECT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.rows, 10001u);
  double worst = 0.0;
  for (std::size_t i = 2; i + 2 < r.rows; ++i) {
    Vecd<n> q, dq;
    for (int k = 0; k < n; ++k) {
      const std::size_t c = static_cast<std::size_t>(1 + k);
      q(k) = r.at(i, c);
      dq(k) = (-r.at(i + 2, c) + 8.0 * r.at(i + 1, c) - 8.0 * r.at(i - 1, c) + r.at(i - 2, c)) / (12.0 * cfg.output_dt);
    }
    worst = std::max(worst, (A(q) * dq).cwiseAbs().maxCoeff());
  }
  return worst;
}
}  // namespace

TEST(Unicycle, ASimulatedPathSatisfiesTheNonholonomicConstraint) {
  // (3.71): x' sin th - y' cos th = 0 along the path, to the differencing error
  const double res = path_constraint_residual(Unicycle{}, [](const Vecd<3>& q) { return Unicycle::constraint(q); },
                                              Vecd<3>(0.3, -0.2, 0.5));
  RecordProperty("max_residual", std::to_string(res * 1e9) + "e-9");
  EXPECT_LT(res, 1e-7);  // measured 4.9e-8
}

TEST(Bicycle, ASimulatedPathSatisfiesBothNonholonomicConstraints) {
  const Bicycle b{1.2};
  // S spans the null space of A (3.76)-(3.77) at random q
  for (int k = 0; k < 100; ++k) {
    const Vecd<4> q(uni(-5, 5), uni(-5, 5), uni(-3, 3), uni(-1.2, 1.2));
    EXPECT_LT((b.constraint(q) * b.G(0.0, q)).cwiseAbs().maxCoeff(), 1e-14);
  }
  const double res = path_constraint_residual(b, [&](const Vecd<4>& q) { return b.constraint(q); },
                                              Vecd<4>(0.0, 0.0, 0.2, 0.1));
  RecordProperty("max_residual", std::to_string(res * 1e9) + "e-9");
  EXPECT_LT(res, 1e-7);  // measured 9.7e-9
  // with the thesis's S written with 1/r, r != l, the front wheel slips: A S != 0,
  // and the same path check sees it
  Bicycle wrong = b;
  wrong.l = 2.0;  // S with 1/2 while A has l = 1.2
  const Vecd<4> q(0.0, 0.0, 0.2, 0.4);
  EXPECT_GT(std::abs((b.constraint(q) * wrong.G(0.0, q))(1, 0)), 0.1);
  EXPECT_GT(path_constraint_residual(wrong, [&](const Vecd<4>& x) { return b.constraint(x); }, Vecd<4>(0.0, 0.0, 0.2, 0.1)),
            1e-2);
}
