// A vehicle of the highway platoon (3.95)-(3.97), section 6.5.2: gap to the
// vehicle ahead xi, speed v, engine force f, engine command u:
//   xi' = v - v_prev  (as printed; spec/cases.md section 5)            (3.95)
//   v'  = (-A_p v^2 - d + f) / m                                       (3.96)
//   f'  = (-f + u) / kappa                                             (3.97)
// its error coordinates (6.62)-(6.64) about the safe spacing (6.61) and the
// leader speed v0, the design form (6.65) (errata-corrected) and the domain
// (6.72). Templated on the scalar; model/ builds for bare metal.
#pragma once

#include "smc/core/types.hpp"
#include "smc/model/domain.hpp"
#include "smc/model/interconnected.hpp"

namespace smc {

struct Vehicle {
  double m = 1300.0, Ap = 0.3, d = 100.0, kappa = 0.2, v0 = 20.0;
  double xi_d0 = 1.0, beta = 0.5;  // safe spacing xi_d0 + beta v (6.61)

  /// (3.95)-(3.97): d/dt (xi, v, f) given the speed of the vehicle ahead, the
  /// command u and a matched disturbance phi entering with it (B_i (u_i + phi_i) of (6.1)).
  template <class S>
  Vec<S, 3> dynamics(const S& v, const S& v_prev, const S& f, const S& u, const S& phi = S(0.0)) const {
    return Vec<S, 3>(v - v_prev, (-Ap * v * v - d + f) / m, (-f + u + phi) / kappa);
  }
  /// x of (6.62)-(6.64): spacing error, speed error, force error / 1000.
  template <class S>
  Vec<S, 3> error(const S& xi, const S& v, const S& f) const {
    return Vec<S, 3>(xi - (xi_d0 + beta * v), v - v0, (f - Ap * v0 * v0 - d) / 1000.0);
  }
  /// The physical state (xi, v, f) at error x: the inverse of error().
  Vecd<3> physical(const Vecd<3>& x) const {
    const double v = x(1) + v0;
    return Vecd<3>(x(0) + xi_d0 + beta * v, v, 1000.0 * x(2) + Ap * v0 * v0 + d);
  }
  /// The force that holds v0: the feed-forward of u_i = 220 + (6.28).
  double cruise_force() const { return Ap * v0 * v0 + d; }
  /// A_i of the design form (6.65): the linear part about (v0, cruise_force).
  Matd<3, 3> A() const {
    const double a12 = 2.0 * Ap * v0 / m, a13 = 1000.0 / m;
    Matd<3, 3> A;
    A << 0, 1 + beta * a12, -beta * a13, 0, -a12, a13, 0, 0, -1.0 / kappa;
    return A;
  }
  /// B_i of (6.65).
  Vecd<3> B() const { return Vecd<3>(0, 0, 1.0 / (1000.0 * kappa)); }
  /// Xi_ii(x_i) = (q1 x_i2^2, q2 x_i2^2, 0) of (6.65) (q1 = beta A_p / m: errata).
  double q1() const { return beta * Ap / m; }
  double q2() const { return -Ap / m; }
  template <class S>
  Vec<S, 3> Xi_ii(const Vec<S, 3>& x) const {
    const S x2s = x(1) * x(1);
    return Vec<S, 3>(q1() * x2s, q2() * x2s, S(0.0));
  }
  /// Xi_i(i-1)(x_(i-1)) = (-x_(i-1)2, 0, 0): the vehicle ahead's speed error in (3.95).
  template <class S>
  Vec<S, 3> Xi_prev(const Vec<S, 3>& x_prev) const {
    return Vec<S, 3>(-x_prev(1), S(0.0), S(0.0));
  }
  /// D_i of (6.72): |x_i2| < 20 (the speed stays within 20 m/s of v0).
  BoxDomain<3, 1> domain() const {
    BoxDomain<3, 1> dm;
    dm.name = "(6.72)";
    dm.bounds = {Bound{1, -20.0, 20.0, true, "(6.72) |x_i2| < 20", "(6.72)"}};
    return dm;
  }
};

/// N vehicles behind a leader at v0 as an interconnected system (6.1) in the
/// error coordinates (6.62)-(6.64): each coupled to itself (Xi_ii) and to the
/// vehicle ahead (Xi_i(i-1)); the first follows the leader, whose error is 0.
struct Platoon {
  static constexpr int nx = 3, nu = 1;
  Vehicle vehicle{};
  int n = 6;
  int subsystems() const { return n; }
  Matd<3, 3> A(int) const { return vehicle.A(); }
  Matd<3, 1> B(int) const { return vehicle.B(); }
  bool coupled(int i, int j) const { return j == i || (j == i - 1 && i > 0); }
  template <class S>
  Vec<S, 3> Xi(int i, int j, const Vec<S, 3>& xj) const {
    if (j == i) return vehicle.Xi_ii(xj);
    if (j == i - 1 && i > 0) return vehicle.Xi_prev(xj);
    return Vec<S, 3>::Zero();
  }
  BoxDomain<3, 1> domain(int) const { return vehicle.domain(); }
};

}  // namespace smc
