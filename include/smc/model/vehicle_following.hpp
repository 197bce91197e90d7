// The three-car following system of section 8.5 with lateral and
// longitudinal control, (8.43)-(8.54): docs/cases.md, ch8-platoon3.
//
// Vehicle i follows vehicle i - 1 (vehicle 0 drives straight at v0). Its
// state, (8.49)-(8.51), with q^e of (8.44)-(8.45):
//   x_i = (x_i1, x_i2, x_i3, x_i4, x_i5)
//       = (q^e_x, q^e_y - t_s v0, q^e_theta, v_i - v0, phi_i)   (lateral, spacing, heading, speed, steer)
//   x_i^a = (x_i1, x_i2, x_i3),  x_i^b = (x_i4, x_i5),  u_i = (F_i, omega_i)
//   Q_i = (x_i4 + v0) tan(x_i5) / l_i                                  (8.49)
//   x_i^a' = f_i^a(x_i) + psi_i^a(x_{i-1}, x_i)                         (8.50), (8.52)
//   x_i^b' = (g_i + g~_i(x_i)) u_i + psi_i^b(t, x),   f_i^b = 0          (8.51)
// (8.50) is used for row 1, not (8.46) (errata). The nominal input matrix
// g_i = diag(1/m_i, 1) is what a controller knows; the plant's actual one,
//   g^_i = [[1/m^_i, k^ (x_i4 + v0)/m^_i], [0, 1]]
// (errata: +1/m^_i), carries the unknown mass m^_i and steering-to-force
// factor k^ (the case's realisation gives them). The sliding function (8.17)
//   sigma_i = x_i^b + phi_i(x_i^a),  phi_i of (8.54),  d_i = t_s v0 + b_i,
// and the bounds of Assumption 8.1 as printed:
//   ||psi_i^a|| <= delta^a_{i,i-1}(x_{i-1}) = sqrt(x_{i-1,4}^2 + (1 + a_{i-1}^2) Q_{i-1}^2)   (8.3)
//   ||psi_i^b|| <= delta^b_i = sum_j eta_ij(x_j) + nu_i(x)                                    (8.4), (8.32)
//   ||g~_i||    <= rho_i = 0.00055, 0.00031, 0.00046                                          (8.5)
// with the eta_ij, nu_i of section 8.5. The domain D_i is (8.53).
// Everything is templated on the scalar (double, autodiff). No heap.
#pragma once

#include <array>
#include <cmath>

#include "smc/core/norms.hpp"
#include "smc/core/portable_math.hpp"
#include "smc/core/types.hpp"
#include "smc/model/domain.hpp"

namespace smc {

struct VehicleFollowing3 {
  static constexpr int N = 3, nx = 5, na = 3, nb = 2, nu = 2;
  // Table 8.1
  double a[N] = {0.565, 1.019, 1.016};  // m, centre of the rear shaft to the rear edge
  double b[N] = {3.149, 3.827, 3.614};  // m, to the front edge
  double l[N] = {2.467, 2.895, 2.699};  // m, wheelbase
  double m[N] = {1200.0, 2160.0, 1450.0};  // kg
  double v0 = 30.0;   // m/s, the leader's speed
  double ts = 0.35;   // s, headway (not in the thesis: errata)
  double k1 = 1.0, k2 = 1.0;  // k_i1, k_i2 of (8.54)
  double rho_bound[N] = {0.00055, 0.00031, 0.00046};  // (8.5) as printed

  double d(int i) const { return ts * v0 + b[i]; }  // d_i of (8.54)

  /// Q_i of (8.49).
  template <class S>
  S Q(int i, const Vec<S, 5>& x) const {
    using math::tan;  // bit-identical on host and firmware (core/portable_math.hpp)
    return (x(3) + v0) * tan(x(4)) / l[i];
  }
  /// f_i^a of (8.50).
  template <class S>
  Vec<S, 3> fa(int i, const Vec<S, 5>& x) const {
    using math::cos;  // bit-identical on host and firmware (core/portable_math.hpp)
    using math::sin;
    const S q = Q(i, x);
    return Vec<S, 3>((-b[i] - ts * v0 - x(1)) * q + v0 * sin(x(2)), q * x(0) + v0 * cos(x(2)) - x(3) - v0, -q);
  }
  /// psi_i^a of (8.52): the effect of the vehicle ahead, x_{i-1} (0 for i = 0).
  template <class S>
  Vec<S, 3> psi_a(int i, const Vec<S, 5>& xi, const Vec<S, 5>& xprev) const {
    using math::cos;  // bit-identical on host and firmware (core/portable_math.hpp)
    using math::sin;
    if (i == 0) return Vec<S, 3>::Zero();
    const S q = Q(i - 1, xprev);
    return Vec<S, 3>(xprev(3) * sin(xi(2)) - a[i - 1] * q * cos(xi(2)), xprev(3) * cos(xi(2)) + a[i - 1] * q * sin(xi(2)), q);
  }
  /// The nominal input matrix g_i = diag(1/m_i, 1) of (8.51), and its inverse.
  Matd<2, 2> g(int i) const { return (Matd<2, 2>() << 1.0 / m[i], 0.0, 0.0, 1.0).finished(); }
  Matd<2, 2> g_inv(int i) const { return (Matd<2, 2>() << m[i], 0.0, 0.0, 1.0).finished(); }
  /// The actual input matrix g^_i with mass m_hat and factor k_hat.
  template <class S>
  Mat<S, 2, 2> g_actual(const Vec<S, 5>& x, double m_hat, double k_hat) const {
    Mat<S, 2, 2> G;
    G << S(1.0 / m_hat), k_hat * (x(3) + v0) / m_hat, S(0.0), S(1.0);
    return G;
  }
  /// phi_i of (8.54).
  template <class S>
  Vec<S, 2> phi(int i, const Vec<S, 3>& xa) const {
    using math::atan;
    using math::cos;  // bit-identical on host and firmware (core/portable_math.hpp)
    using math::sin;
    return Vec<S, 2>(-k1 * xa(1) + v0 * (1.0 - cos(xa(2))),
                     -atan(l[i] * (k2 * xa(0) + v0 * sin(xa(2))) / (d(i) * (k1 * xa(1) + v0 * cos(xa(2))))));
  }
  /// sigma_i = x_i^b + phi_i(x_i^a) (8.17).
  template <class S>
  Vec<S, 2> sigma(int i, const Vec<S, 5>& x) const {
    return x.template tail<2>() + phi(i, Vec<S, 3>(x.template head<3>()));
  }
  /// x_i on its sliding surface: x_i^b = -phi_i(x_i^a).
  template <class S>
  Vec<S, 5> on_surface(int i, const Vec<S, 3>& xa) const {
    Vec<S, 5> x;
    x << xa, -phi(i, xa);
    return x;
  }

  /// delta^a_{i+1,i}(x_i): the bound (8.3) on ||psi_{i+1}^a|| that x_i causes
  /// (section 8.5: sqrt(x_i4^2 + (1 + a_i^2) Q_i^2)); 0 for the last vehicle.
  template <class S>
  S delta_a_on_follower(int i, const Vec<S, 5>& x) const {
    if (i + 1 >= N) return S(0.0);
    const S q = Q(i, x);
    return safe_sqrt(S(x(3) * x(3) + (1.0 + a[i] * a[i]) * q * q));
  }
  /// eta_ij(x_j) of (8.32), section 8.5: the part of delta^b_i that depends on x_j alone.
  template <class S>
  S eta(int i, int j, const Vec<S, 5>& xj) const {
    using std::abs;
    const S vb = safe_sqrt(S(xj(3) * xj(3) + xj(4) * xj(4)));  // ||x_j^b||
    if (i == j) {
      static constexpr double c0[N] = {30.07, 30.08, 30.05}, c1[N] = {0.292, 0.33, 0.35}, c2[N] = {0.6, 0.56, 0.4};
      return c1[i] * abs(xj(3) + c0[i]) + c2[i] * xj(4) * xj(4);
    }
    if (j == i - 1) return 0.12 * vb;  // eta_21, eta_32
    return S(0.0);
  }
  /// nu_i(x) of (8.32), section 8.5: the coupling no decentralised law rejects.
  template <class S>
  S nu_bound(int i, const std::array<Vec<S, 5>, N>& x) const {
    using std::abs;
    using math::cos;  // bit-identical on host and firmware (core/portable_math.hpp)
    if (i == 0) return 0.2 * cos(x[0](2)) * abs(x[1](3) + v0);
    if (i == 1) {
      const S vb = safe_sqrt(S(x[0](3) * x[0](3) + x[0](4) * x[0](4)));
      return 0.8 * cos(x[1](2)) * vb + 0.1 * cos(x[2](2)) * abs(x[1](3) + v0);
    }
    return S(0.0);
  }
  /// delta^b_i(t, x) = sum_j eta_ij(x_j) + nu_i(x) (8.32).
  template <class S>
  S delta_b(int i, const std::array<Vec<S, 5>, N>& x) const {
    S s = nu_bound(i, x);
    for (int j = 0; j < N; ++j) s += eta(i, j, x[j]);
    return s;
  }

  /// D_i of (8.53).
  BoxDomain<5, 6> domain() const {
    BoxDomain<5, 6> dm;
    dm.name = "D_i of (8.53)";
    dm.bounds = {Bound{0, -10.0, 10.0, true, "(8.53) |x_i1| < 10", "(8.53)"},
                 Bound{1, -20.0, 20.0, true, "(8.53) |x_i2| < 20", "(8.53)"},
                 Bound{2, -kPi / 4, kPi / 4, false, "(8.53) |x_i3| <= pi/4", "(8.53)"},
                 Bound{3, -30.0, kUnbounded, true, "(8.53) x_i4 > -30", "(8.53)"},
                 Bound{3, -kUnbounded, 10.0, false, "(8.53) x_i4 <= 10", "(8.53)"},
                 Bound{4, -0.691, 0.691, false, "(8.53) |x_i5| <= 0.691", "(8.53)"}};
    return dm;
  }
};

/// Car i's nominal parts in the form control/input_distribution_smc.hpp
/// reads: f_i^a (8.50), f_i^b = 0, g_i^{-1}, phi_i (8.54).
struct VehicleFollowingCar {
  VehicleFollowing3 sys{};
  int i = 0;
  template <class T>
  Vec<T, 3> fa(double, const Vec<T, 5>& x) const {
    return sys.fa(i, x);
  }
  template <class T>
  Vec<T, 2> fb(double, const Vec<T, 5>&) const {
    return Vec<T, 2>::Zero();
  }
  template <class T>
  Mat<T, 2, 2> g_inv(double, const Vec<T, 5>&) const {
    return sys.g_inv(i).cast<T>();
  }
  template <class T>
  Vec<T, 2> phi(const Vec<T, 3>& xa) const {
    return sys.phi(i, xa);
  }
};

/// The interconnection terms of W_i (8.34) that car i's state carries
/// (docs/cases.md, ch8-platoon3): sqrt(beta_{i+1}) delta^a_{i+1,i}(x_i) + sum_j eta_ji(x_i),
/// the effect of x_i on its follower and on every delta^b_j.
struct VehicleFollowingCarried {
  VehicleFollowing3 sys{};
  int i = 0;
  double beta_next = 0.0;  // beta of the follower (0 for the last car)
  template <class T>
  T operator()(double, const Vec<T, 5>& x) const {
    using std::sqrt;
    T s = sqrt(beta_next) * sys.delta_a_on_follower(i, x);
    for (int j = 0; j < VehicleFollowing3::N; ++j) s += sys.eta(j, i, x);
    return s;
  }
};

}  // namespace smc
