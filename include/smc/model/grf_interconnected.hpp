// The interconnected system in the generalised regular form of section 7.4,
// (7.40)-(7.45): three subsystems X_i = (X_i^a, X_i^b) = (X_i1, (X_i2, X_i3)),
// n_i = 3, m_i = 2, each of the form (7.1)
//   X_i' = F_i(X_i) + G_i(X_i)(U_i + Phi_i) + sum_j H_ij(t, X_j)
//   F_i = (-a_i X_i1 cos X_i2 + X_i3,  p_i X_i1 X_i3,  -q_i X_i1 + r_i X_i3 cos X_i2)
//   G_i = [[0, sin X_i2], [1, X_i3], [0, 1]]            (G_i^a the first row)
// with the bounds of Assumption 7.2 as printed (errata: the printed sums
// "j = 1..2" run over j = 1..3):
//   ||Phi_i||  <= rho_i(X_i)   = r0_i sqrt(X_i3^2 + 1)                 (7.12)
//   ||H^a_ij|| <= Xi^a_ij(X_j) = c^a_ij ||X_j||, the diagonal times |cos X_12|,
//                 |cos X_22|, |cos X_33| as printed                   (7.10)
//   ||H^b_ij|| <= Xi^b_ij(X_j) = c^b_ij ||X_j||                         (7.11)
// and the sliding functions (7.6) sigma_i = X_i^b + phi_i(X_i^a),
//   phi_i(X_i1) = (0, sqrt(beta_i c_i) X_i1 / sqrt(c_i + X_i1^2)).
// Everything is templated on the scalar (double, autodiff). No heap.
#pragma once

#include <cmath>

#include "smc/core/norms.hpp"
#include "smc/core/portable_math.hpp"
#include "smc/core/types.hpp"
#include "smc/model/domain.hpp"

namespace smc {

/// Subsystem i of (7.40)-(7.45) as a control-affine model (5.1) on X_i.
struct GrfSubsystem7 {
  static constexpr int nx = 3, nu = 2;
  double a = 0.6, p = 0.2, q = 1.0, r = 0.8;
  template <class T>
  Vec<T, 3> F(double, const Vec<T, 3>& x) const {
    using math::cos;  // bit-identical on host and firmware (core/portable_math.hpp)
    return Vec<T, 3>(-a * x(0) * cos(x(1)) + x(2), p * x(0) * x(2), -q * x(0) + r * x(2) * cos(x(1)));
  }
  template <class T>
  Mat<T, 3, 2> G(double, const Vec<T, 3>& x) const {
    using math::sin;
    Mat<T, 3, 2> g;
    g << T(0.0), sin(x(1)), T(1.0), x(2), T(0.0), T(1.0);
    return g;
  }
};

/// sigma_i = X_i^b + phi_i(X_i^a) (7.6) with phi_i of section 7.4.
struct GrfSigma7 {
  double beta = 1.0, c = 0.25;
  template <class T>
  T phi2(const T& x1) const {
    using std::sqrt;
    return std::sqrt(beta * c) * x1 / sqrt(c + square(x1));
  }
  /// M_phi = d phi / d X_i^a: (0, m) with m = sqrt(beta c) c / (c + X_i1^2)^{3/2}.
  double m_phi(double x1) const { return std::sqrt(beta * c) * c / std::pow(c + x1 * x1, 1.5); }
  /// beta - ||M_phi||^2 = beta (1 - c^3/(c + X_i1^2)^3), the margin of (7.7),
  /// written as beta s (3 c^2 + 3 c s + s^2)/(c + s)^3 with s = X_i1^2, which
  /// is exactly 0 at X_i1 = 0 on intervals too (tests/test_ch7.cpp: equal to
  /// beta minus the square of phi_2's derivative by autodiff).
  template <class T>
  T m_phi_gap(const T& x1) const {
    const T s = square(x1);
    const T d = c + s;
    const T c2 = T(c) * c;  // (products of the coefficients on T: exact enclosures on intervals)
    return beta * s * (3.0 * c2 + 3.0 * c * s + square(s)) / (d * d * d);
  }
  /// ||X_i|| / |X_i1| on S_i (X_i2 = 0, X_i3 = -phi_2(X_i1)):
  /// sqrt(1 + phi_2^2/X_i1^2) = sqrt(1 + beta c/(c + X_i1^2)), defined at 0.
  template <class T>
  T surface_norm_ratio(const T& x1) const {
    using std::sqrt;
    return sqrt(1.0 + T(beta) * c / (c + square(x1)));
  }
  /// sqrt(1 + beta) - surface_norm_ratio (>= 0, the room Lemma 7.1's
  /// sqrt(1 + beta_j) leaves), as beta s/((c + s)(sqrt(1 + beta) + ratio)),
  /// s = X_i1^2: exactly 0 at X_i1 = 0 on intervals too.
  template <class T>
  T surface_norm_room(const T& x1) const {
    const T s = square(x1);
    using std::sqrt;
    return beta * s / ((c + s) * (sqrt(T(1.0) + beta) + surface_norm_ratio(x1)));
  }
  template <class T>
  Vec<T, 2> operator()(const Vec<T, 3>& x) const {
    return Vec<T, 2>(x(1), x(2) + phi2(x(0)));
  }
};

/// The system of section 7.4: the three subsystems and the bounds of
/// Assumption 7.2, with the printed coefficients.
struct GrfInterconnected3 {
  static constexpr int N = 3, nx = 3, nu = 2;
  double a[N] = {0.6, 0.5, 0.7}, p[N] = {0.2, 0.4, 0.2}, q[N] = {1.0, 0.8, 1.0}, r[N] = {0.8, 0.8, 0.9};
  double ca[N][N] = {{0.72, 0.5, 0.64}, {0.5, 0.78, 0.58}, {0.64, 0.78, 0.64}};  // (7.10)
  double cb[N][N] = {{0.83, 1.01, 0.68}, {0.63, 0.63, 0.42}, {0.64, 0.65, 0.73}};  // (7.11)
  double r0[N] = {0.24, 0.16, 0.18};                                              // (7.12)

  GrfSubsystem7 subsystem(int i) const { return GrfSubsystem7{a[i], p[i], q[i], r[i]}; }
  /// The component of X_i in the |cos| factor of the printed Xi^a_ii:
  /// X_12, X_22 and (as printed) X_33.
  static int cos_index(int i) { return i == 2 ? 2 : 1; }

  /// Xi^a_ij(X_j) of (7.10): the bound on ||H^a_ij||.
  template <class S>
  S xi_a(int i, int j, const Vec<S, 3>& xj) const {
    using std::abs;
    using math::cos;  // bit-identical on host and firmware (core/portable_math.hpp)
    const S n = safe_sqrt(S(xj.squaredNorm()));
    if (i == j) return ca[i][j] * abs(cos(xj(cos_index(j)))) * n;
    return ca[i][j] * n;
  }
  /// Lemma 7.1 for the pair (i, j) on S_j, divided by |X_j1|:
  /// (Xi^a_ij(sqrt(1 + beta_j) |X_j1|) - Xi^a_ij(X_j on S_j))/|X_j1|
  ///   = c^a_ij (sqrt(1 + beta_j) - k ratio) = c^a_ij (room + (1 - k) ratio),
  /// k the |cos| factor of the diagonal on S_j (cos 0 = 1, and |cos phi_2| for
  /// X_33), 1 off it; ratio and room of GrfSigma7. >= 0, exactly 0 at X_j1 = 0
  /// off the diagonal (tests/test_ch7.cpp: equal to the ratio of xi_a).
  template <class S>
  S surface_bound_gap(int i, int j, const S& x1, const GrfSigma7& sig) const {
    using std::abs;
    using math::cos;  // bit-identical on host and firmware (core/portable_math.hpp)
    const S ratio = sig.surface_norm_ratio(x1), room = sig.surface_norm_room(x1);
    if (i != j) return ca[i][j] * room;
    const S k = cos_index(j) == 1 ? S(1.0) : S(abs(cos(sig.phi2(x1))));  // X_j2 = 0, X_j3 = -phi_2 on S_j
    return ca[i][j] * (room + (1.0 - k) * ratio);
  }
  /// Xi^a_ij(X_j on S_j) / |X_j1| = c^a_ij k ratio (k as in surface_bound_gap).
  template <class S>
  S xi_a_on_surface_ratio(int i, int j, const S& x1, const GrfSigma7& sig) const {
    using std::abs;
    using math::cos;  // bit-identical on host and firmware (core/portable_math.hpp)
    const S k = i != j || cos_index(j) == 1 ? S(1.0) : S(abs(cos(sig.phi2(x1))));
    return ca[i][j] * k * sig.surface_norm_ratio(x1);
  }
  /// Xi^b_ij(X_j) of (7.11): the bound on ||H^b_ij||.
  template <class S>
  S xi_b(int i, int j, const Vec<S, 3>& xj) const {
    return cb[i][j] * safe_sqrt(S(xj.squaredNorm()));
  }
  /// The run's domain of each subsystem: |X_i2| < x2_max (< pi/2, where
  /// Gamma_i (7.9) is nonsingular; the thesis says X_i in R^3, but Gamma_i is
  /// singular at X_i1 = 0, X_i2 = -pi/2: docs/cases.md).
  static BoxDomain<3, 1> domain(double x2_max) {
    BoxDomain<3, 1> d;
    d.name = "section 7.4 domain";
    d.bounds = {Bound{1, -x2_max, x2_max, true, "(section 7.4 domain) |X_i2| < domain.x2_max", "domain.x2_max"}};
    return d;
  }
  /// rho_i(X_i) of (7.12): the bound on ||Phi_i||.
  template <class S>
  S rho(int i, const Vec<S, 3>& xi) const {
    using std::sqrt;
    return r0[i] * sqrt(xi(2) * xi(2) + 1.0);
  }
};

}  // namespace smc
