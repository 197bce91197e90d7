// model: the Pfaffian constraint, the error system (4.7) as the exact time
// derivative of (4.5), the wheel mapping (4.3), the DC motor (4.19).
#include <gtest/gtest.h>

#include <random>

#include "smc/core/autodiff.hpp"
#include "smc/model/control_affine.hpp"
#include "smc/model/dc_motor.hpp"
#include "smc/model/differential_drive.hpp"
#include "smc/model/double_integrator.hpp"
#include "smc/model/reference.hpp"
#include "smc/model/unicycle.hpp"
#include "smc/model/wmr_error.hpp"

using namespace smc;

namespace {
std::mt19937 rng(7);
double uni(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
}  // namespace

static_assert(ControlAffineModel<Unicycle>);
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
