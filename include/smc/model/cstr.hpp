// The three-tank CSTR cascade with recycle (3.89)-(3.94), parameters of
// Table 6.1 and the steady state of Table 6.2 (thesis 6.5.1). Tank i is fed
// fresh reactant (F0_i, C_A0i, T0_i) and the outflow of its upstream tank
// (tank 1: the recycle 0.5 F3 from tank 3); three parallel reactions
// A -> B, A -> C, A -> D heat it; the input is the heat rate Q_i (kJ/h).
// Time in hours. Templated on the scalar (double, autodiff, intervals).
#pragma once

#include <cmath>

#include "smc/core/interval.hpp"  // square
#include "smc/core/norms.hpp"  // safe_sqrt
#include "smc/core/portable_math.hpp"
#include "smc/core/types.hpp"
#include "smc/model/domain.hpp"
#include "smc/model/interconnected.hpp"

namespace smc {

struct CstrCascade {  // Table 6.1
  double F0[3] = {4.998, 30.0, 60.0}, V[3] = {1.0, 3.0, 9.0};
  double T0[3] = {300.0, 300.0, 300.0}, CA0[3] = {4.0, 3.0, 2.0};
  double dH[3] = {-5.0e4, -5.2e4, -5.4e4}, k0[3] = {3.0e6, 3.0e5, 3.0e5}, E[3] = {5.0e4, 7.53e4, 7.53e4};
  double rho = 1000.0, cp = 0.231, R = 8.314;
  double Fr = 94.998;  // = 0.5 F3
  double Cs[3] = {1.8864, 2.0510, 1.8302}, Ts[3] = {432.8113, 422.1458, 427.8888};  // Table 6.2
  int up[3] = {2, 0, 1};    // tank 1 is fed by the recycle from tank 3
  int down[3] = {1, 2, 0};  // the tank each one feeds
  double C_max = 4.0;       // the largest feed concentration: C_Ai <= C_max in D
  double dT_max = 100.0;    // |T_i - T_i^s| <= dT_max in D

  /// The flow from the upstream tank into tank i, m^3/h.
  double Fup(int i) const {
    const double F1 = F0[0] + Fr, F2 = F1 + F0[1];
    return i == 0 ? Fr : (i == 1 ? F1 : F2);
  }
  double a(int i) const { return -(F0[i] + Fup(i)) / V[i]; }  // A_i = a_i I, (6.37)-(6.39)
  double b(int i) const { return 1.0 / (rho * cp * V[i]); }   // B_i = (0, b_i)

  /// (3.89)-(3.94) for tank i: (C, T) own, (Cu, Tu) upstream, Q heat rate.
  template <class S>
  Vec<S, 2> tank(int i, const S& C, const S& T, const S& Cu, const S& Tu, const S& Q) const {
    using math::exp;  // bit-identical on host and firmware (core/portable_math.hpp)
    S rate = S(0.0), heat = S(0.0);
    for (int j = 0; j < 3; ++j) {
      const S Rj = k0[j] * exp(-E[j] / (R * T)) * C;
      rate += Rj;
      heat += (-dH[j] / (rho * cp)) * Rj;
    }
    const double f0 = F0[i] / V[i], fu = Fup(i) / V[i];
    return Vec<S, 2>(f0 * (CA0[i] - C) + fu * (Cu - C) - rate, f0 * (T0[i] - T) + fu * (Tu - T) + heat + Q / (rho * cp * V[i]));
  }
  /// Xi_ii(x_i) of (6.37)-(6.39) in deviation coordinates x_i = (C_Ai - C_Ai^s,
  /// T_i - T_i^s): the tank's own nonlinearity beyond A_i x_i, computed from
  /// the model (not the printed (6.40)-(6.45)).
  template <class S>
  Vec<S, 2> Xi_ii(int i, const Vec<S, 2>& x) const {
    const int u = up[i];
    const Vec<S, 2> f = tank<S>(i, S(Cs[i]) + x(0), S(Ts[i]) + x(1), S(Cs[u]), S(Ts[u]), S(0.0));
    return f - a(i) * x;
  }
  // ---- the cascade as an interconnected system (6.1), (6.37)-(6.39) ----
  static constexpr int nx = 2, nu = 1;
  int subsystems() const { return 3; }
  Matd<2, 2> A(int i) const { return a(i) * Matd<2, 2>::Identity(); }
  Matd<2, 1> B(int i) const { return Matd<2, 1>(0.0, b(i)); }
  /// Tank i is coupled to itself and to the tank that feeds it.
  bool coupled(int i, int j) const { return j == i || j == up[i]; }
  /// Xi_ii of (6.37)-(6.39); Xi_i,up(x_up) = (F_up / V_i) x_up, the inflow (linear).
  template <class S>
  Vec<S, 2> Xi(int i, int j, const Vec<S, 2>& xj) const {
    if (j == i) return Xi_ii<S>(i, xj);
    if (j == up[i]) return (Fup(i) / V[i]) * xj;
    return Vec<S, 2>::Zero();
  }
  /// D_i of 6.5.1 in deviation coordinates: 0 <= C_Ai <= C_max, |T_i - T_i^s| <= dT_max.
  BoxDomain<2, 2> domain(int i) const {
    BoxDomain<2, 2> d;
    d.name = "D of 6.5.1";
    d.bounds = {Bound{0, -Cs[i], C_max - Cs[i], false, "0 <= C_Ai <= domain.CA_max (4 kmol/m^3 by default: the largest feed)", "D of 6.5.1"},
                Bound{1, -dT_max, dT_max, false, "|T_i - T_i^s| <= domain.dT_max (100 K by default)", "D of 6.5.1"}};
    return d;
  }
};

/// The bounds of the cascade's uncertainty (docs/cases.md, cstr; rho_i of
/// (6.46)-(6.47)) in z_i = T x_i, on any scalar, all of the form (t, z) -> S:
///   rho(i, t, z_i)      the matched bound a_i |x_i1| + b_i |x_i2| (rho_3 = 0)
///   delta(i, t, z, k)   k times the mismatched bound (delta_i^a, delta_i^b) of tank i
///   mu_from(j, t, z_j)  sum_i mu_ij(z_j): the superposition parts (6.27) that
///                       x_j contributes (what the law (6.28) of tank j takes)
///   nu(t, z)            sum_i nu_i: the coupling part the zeta_i must cover (6.29)
///   gamma_a(z^a)        the gamma_ij of Lemma 6.1 from delta^a on S (Theorem 6.1)
struct CstrBounds {
  Matd<2, 2> Tinv = Matd<2, 2>::Identity();

  template <class S>
  S rho_x(int i, const Vec<S, 2>& x) const {
    using std::abs;
    constexpr double a[3] = {1000, 2000, 0}, b[3] = {800, 600, 0};  // (6.46)-(6.47)
    return a[i] * abs(x(0)) + b[i] * abs(x(1));
  }
  template <class S>
  S rho(int i, double, const Vec<S, 2>& z) const {
    return rho_x<S>(i, Tinv.template cast<S>() * z);
  }
  /// ||z_i|| with a finite derivative at 0.
  template <class S>
  static S norm(const Vec<S, 2>& z) {
    return safe_sqrt(S(square(z(0)) + square(z(1))));
  }
  /// k delta_i (a realisation at the fraction k of its bound multiplies first,
  /// so that k is applied in one place and the products keep their order).
  template <class S>
  Vec<S, 2> delta(int i, double, const Vec<S, 2>* z, double k = 1.0) const {
    using std::abs;
    using math::cos;
    using math::sin;
    const S n[3] = {norm(z[0]), norm(z[1]), norm(z[2])};
    if (i == 0) {
      const S nz = safe_sqrt(S(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]));
      const S s11 = sin(z[0](0));
      return Vec<S, 2>(k * 5.0 * s11 * s11 * nz, k * 0.5 * s11 * s11 * (n[0] + n[1] + n[2]));
    }
    if (i == 1) return Vec<S, 2>(S(0.0), k * (6.0 * abs(z[1](0)) + 5.0 * abs(z[1](1))));
    const S c11 = cos(z[0](0)), c31 = cos(z[2](0));
    return Vec<S, 2>(k * 2.0 * c31 * c31 * n[2], k * (0.2 * c11 * c11 * c31 * c31 * n[2] + 0.7 * abs(z[1](1))));
  }
  template <class S>
  S mu_from(int j, double, const Vec<S, 2>& z) const {
    using std::abs;
    using math::cos;
    using math::sin;
    const S n = norm(z);
    if (j == 0) { const S s = sin(z(0)); return 0.5 * s * s * n; }    // mu_11
    if (j == 1) return 6.0 * abs(z(0)) + 5.0 * abs(z(1)) + 0.7 * abs(z(1));  // mu_22 + mu_32
    const S c = cos(z(0));
    return 0.2 * c * c * n;  // mu_33 (covers cos^2 z_11 cos^2 z_31 ||z_3||)
  }
  template <class S>
  S nu(double, const Vec<S, 2>* z) const {
    using math::sin;
    const S s11 = sin(z[0](0));
    return 0.5 * s11 * s11 * (norm(z[1]) + norm(z[2]));  // nu_1 = 0.5 sin^2(z11)(||z2|| + ||z3||)
  }
  /// Lemma 6.1 on S (z_i2 = 0): gamma_1j = 5 sin^2(z_11), gamma_33 = 2 cos^2(z_31).
  template <class S>
  Mat<S, 3, 3> gamma_a(const Vec<S, 3>& za) const {
    using math::cos;
    using math::sin;
    Mat<S, 3, 3> g = Mat<S, 3, 3>::Zero();
    const S s11 = sin(za(0)), c31 = cos(za(2));
    g.row(0).setConstant(S(5.0 * square(s11)));  // square: never below 0 on intervals
    g(2, 2) = 2.0 * square(c31);
    return g;
  }
};

}  // namespace smc
