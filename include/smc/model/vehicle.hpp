// A vehicle of the highway platoon (3.95)-(3.97), section 6.5.2: gap to the
// vehicle ahead xi, speed v, engine force f, engine command u:
//   xi' = v - v_prev  (as printed; docs/cases.md, ahs-platoon6)        (3.95)
//   v'  = (-A_p v^2 - d + f) / m                                       (3.96)
//   f'  = (-f + u) / kappa                                             (3.97)
// its error coordinates (6.62)-(6.64) about the safe spacing (6.61) and the
// leader speed v0, the design form (6.65) (errata-corrected) and the domain
// (6.72), and the bounds of the uncertainty of section 6.5.2 (PlatoonBounds).
// Templated on the scalar; model/ builds for bare metal (no heap).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <utility>

#include "smc/core/portable_math.hpp"
#include "smc/core/types.hpp"
#include "smc/model/domain.hpp"
#include "smc/model/interconnected.hpp"

namespace smc {

struct Vehicle {
  double m = 1300.0, Ap = 0.3, d = 100.0, kappa = 0.2, v0 = 20.0;
  double xi_d0 = 1.0, beta = 0.5;  // safe spacing xi_d0 + beta v (6.61)
  double x2_max = 20.0;            // D_i of (6.72): |x_i2| < x2_max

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
  /// D_i of (6.72): |x_i2| < x2_max (20: the speed stays within 20 m/s of v0).
  BoxDomain<3, 1> domain() const {
    BoxDomain<3, 1> dm;
    dm.name = "(6.72)";
    dm.bounds = {Bound{1, -x2_max, x2_max, true,
                       x2_max == 20.0 ? "(6.72) |x_i2| < 20" : "(6.72) |x_i2| < domain.x2_max", "(6.72)"}};
    return dm;
  }
};

/// N vehicles behind a leader at v0 as an interconnected system (6.1) in the
/// error coordinates (6.62)-(6.64): each coupled to itself (Xi_ii) and to the
/// vehicle ahead (Xi_i(i-1)); the first follows the leader, whose error is 0.
struct Platoon {
  static constexpr int nx = 3, nu = 1;
  /// Xi_ii is quadratic in x (q x_i2^2) and Xi_i(i-1) linear: a fact of the
  /// code below that the certifier uses (Simpson's rule is then exact for (6.19)).
  static constexpr int xi_polynomial_degree = 2;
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

/// One term c * shape(z_source) of an interconnection bound of section 6.5.2,
/// contributing to the a- or b-part bound of vehicle `target` (0-based).
struct BoundTerm {
  enum class Shape { CosSqNorm, SinSqNorm, Abs, AbsSumPlusAbs };
  int target = 0, source = 0;
  bool b_part = false;
  Shape shape = Shape::Abs;
  double c = 0.0;
  int k1 = 0, k2 = 0;  // components of z_source
  double c2 = 0.0;
  int k3 = 0;
  template <class T>
  T eval(const Vec<T, 3>& z) const {
    switch (shape) {
      case Shape::CosSqNorm: return cos_sq_norm(c, k1, z);
      case Shape::SinSqNorm: return sin_sq_norm(c, k1, z);
      case Shape::Abs: return abs_of(c, k1, z);
      case Shape::AbsSumPlusAbs: return abs_sum_plus_abs(c, k1, k2, c2, k3, z);
    }
    return T(0.0);
  }
  // the shapes, shared by eval and the printed table's straight-line code
  // (detail::eval_term): math::sin, cos are bit-identical on host and firmware
  template <class T>
  static T norm_of(const Vec<T, 3>& z) {
    using std::sqrt;
    return T(sqrt(z(0) * z(0) + z(1) * z(1) + z(2) * z(2)));
  }
  template <class T>
  static T cos_sq_norm(double c, int k, const Vec<T, 3>& z) {
    using math::cos;
    const T cz = cos(z(k));
    return c * cz * cz * norm_of(z);
  }
  template <class T>
  static T sin_sq_norm(double c, int k, const Vec<T, 3>& z) {
    using math::sin;
    const T sz = sin(z(k));
    return c * sz * sz * norm_of(z);
  }
  template <class T>
  static T abs_of(double c, int k, const Vec<T, 3>& z) {
    using std::abs;
    return c * abs(z(k));
  }
  template <class T>
  static T abs_sum_plus_abs(double c, int k1, int k2, double c2, int k3, const Vec<T, 3>& z) {
    using std::abs;
    return c * abs(z(k1) + z(k2)) + c2 * abs(z(k3));
  }
};

namespace detail {
using Sh = BoundTerm::Shape;
// thesis indices (vehicles 1..6, components 1..3) -> 0-based
constexpr BoundTerm ta(int tgt, int src, Sh sh, double c, int k) { return {tgt - 1, src - 1, false, sh, c, k - 1, 0, 0.0, 0}; }
constexpr BoundTerm tb(int tgt, int src, Sh sh, double c, int k) { return {tgt - 1, src - 1, true, sh, c, k - 1, 0, 0.0, 0}; }
constexpr BoundTerm tbs(int tgt, int src, double c, int k1, int k2, double c2, int k3) {
  return {tgt - 1, src - 1, true, Sh::AbsSumPlusAbs, c, k1 - 1, k2 - 1, c2, k3 - 1};
}
}  // namespace detail

/// The printed bounds of section 6.5.2 (six cars): delta_i^a, and the
/// superposition parts mu_ij (6.27) of delta_i^b.
inline constexpr BoundTerm kPrinted6Terms[] = {
    // delta^a (mismatched, a-part)
    detail::ta(1, 1, detail::Sh::CosSqNorm, 0.01, 2), detail::ta(1, 2, detail::Sh::SinSqNorm, 0.008, 1),
    detail::ta(2, 2, detail::Sh::CosSqNorm, 0.009, 1), detail::ta(2, 1, detail::Sh::SinSqNorm, 0.016, 3),
    detail::ta(2, 3, detail::Sh::CosSqNorm, 0.0096, 3),
    detail::ta(3, 3, detail::Sh::SinSqNorm, 0.008, 2), detail::ta(3, 1, detail::Sh::CosSqNorm, 0.007, 1),
    detail::ta(3, 2, detail::Sh::CosSqNorm, 0.011, 2), detail::ta(3, 4, detail::Sh::CosSqNorm, 0.0095, 2),
    detail::ta(4, 4, detail::Sh::CosSqNorm, 0.011, 1), detail::ta(4, 2, detail::Sh::CosSqNorm, 0.012, 2),
    detail::ta(4, 3, detail::Sh::CosSqNorm, 0.01, 1), detail::ta(4, 5, detail::Sh::CosSqNorm, 0.0078, 1),
    detail::ta(5, 5, detail::Sh::SinSqNorm, 0.012, 1), detail::ta(5, 2, detail::Sh::CosSqNorm, 0.016, 3),
    detail::ta(5, 4, detail::Sh::SinSqNorm, 0.009, 2), detail::ta(5, 6, detail::Sh::CosSqNorm, 0.0074, 3),
    detail::ta(6, 6, detail::Sh::SinSqNorm, 0.02, 3), detail::ta(6, 1, detail::Sh::SinSqNorm, 0.0075, 3),
    detail::ta(6, 5, detail::Sh::SinSqNorm, 0.012, 1),
    // delta^b superposition parts mu_ij (6.27)
    detail::tb(1, 1, detail::Sh::CosSqNorm, 0.24, 2), detail::tb(1, 2, detail::Sh::Abs, 0.192, 2),
    detail::tb(2, 2, detail::Sh::CosSqNorm, 0.18, 1), detail::tb(2, 1, detail::Sh::SinSqNorm, 0.38, 3),
    detail::tbs(3, 2, 0.2, 1, 2, 0.1, 3),
    detail::tbs(4, 1, 0.3, 1, 3, 0.2, 2), detail::tbs(4, 5, 0.6, 1, 2, 0.4, 3),
    detail::tbs(6, 2, 0.6, 1, 2, 0.4, 3),
};

namespace detail {
// The printed table as straight-line code: each term's shape, components and
// coefficient are constants (the term is a constexpr copy of the table's), so
// a vehicle's bound compiles to the expressions of section 6.5.2 with no walk,
// no switch and no filtering; the terms are summed in table order, as the
// walk sums them (the same bits). docs/performance.md.
/// BoundTerm::eval of the table's term K, the shape chosen at compile time
/// (the term by index: clang 14 miscompiles class-type template arguments
/// with double members).
template <std::size_t K, class S>
S eval_term(const Vec<S, 3>& z) {
  constexpr BoundTerm t = kPrinted6Terms[K];
  if constexpr (t.shape == Sh::CosSqNorm) return BoundTerm::cos_sq_norm(t.c, t.k1, z);
  else if constexpr (t.shape == Sh::SinSqNorm) return BoundTerm::sin_sq_norm(t.c, t.k1, z);
  else if constexpr (t.shape == Sh::Abs) return BoundTerm::abs_of(t.c, t.k1, z);
  else return BoundTerm::abs_sum_plus_abs(t.c, t.k1, t.k2, t.c2, t.k3, z);
}
template <std::size_t K, class S>
S printed6_term(const Vec<S, 3>* z) {
  return eval_term<K>(z[static_cast<std::size_t>(kPrinted6Terms[K].source)]);
}
template <int I, bool B, class S, std::size_t... K>
S printed6_delta_of(const Vec<S, 3>* z, std::index_sequence<K...>) {
  S s = S(0.0);
  ((kPrinted6Terms[K].target == I && kPrinted6Terms[K].b_part == B ? void(s += printed6_term<K>(z)) : void()), ...);
  return s;
}
/// sum over the b-part terms whose source is J, at z_J (the table's other sources are not read).
template <int J, class S, std::size_t... K>
S printed6_mu_from_of(const Vec<S, 3>& zj, std::index_sequence<K...>) {
  S s = S(0.0);
  const auto term = [&](auto k) { return eval_term<decltype(k)::value>(zj); };
  ((kPrinted6Terms[K].source == J && kPrinted6Terms[K].b_part ? void(s += term(std::integral_constant<std::size_t, K>{}))
                                                               : void()),
   ...);
  return s;
}
inline constexpr std::size_t kPrinted6Size = sizeof(kPrinted6Terms) / sizeof(kPrinted6Terms[0]);
template <class S, int... V>
S printed6_delta(std::size_t i, bool b, const Vec<S, 3>* z, std::integer_sequence<int, V...>) {
  using Seq = std::make_index_sequence<kPrinted6Size>;
  S s = S(0.0);
  ((static_cast<int>(i) == V ? void(s = b ? printed6_delta_of<V, true>(z, Seq{}) : printed6_delta_of<V, false>(z, Seq{}))
                             : void()),
   ...);
  return s;
}
template <class S, int... V>
S printed6_mu_from(std::size_t j, const Vec<S, 3>& zj, std::integer_sequence<int, V...>) {
  using Seq = std::make_index_sequence<kPrinted6Size>;
  S s = S(0.0);
  ((static_cast<int>(j) == V ? void(s = printed6_mu_from_of<V>(zj, Seq{})) : void()), ...);
  return s;
}
}  // namespace detail

/// The bounds of the platoon's uncertainty in z_i = T x_i (section 6.5.2,
/// docs/cases.md, ahs-platoon6), on any scalar, all of the form (t, z) -> S:
///   rho_i(t, z_i)     the matched bound of (6.66)-(6.71): a_i |x_i1 + x_i2| + b_i |x_i3|
///   delta(i, part, z) the mismatched bound of vehicle i, a- or b-part: the
///                     superposition terms mu_ij(z_j) (6.27) plus, for the
///                     printed b-part, the coupling nu_i
///   mu_from(j, z_j)   sum_i mu_ij(z_j): what x_j contributes to the b-parts
///                     (the term (6.28) can take from z_j alone)
///   nu(i, z)          the coupling part nu_i of the printed delta_2^b
/// The terms are a table (the printed six-car set, or a caller's) or the
/// N-vehicle pattern: each vehicle bounded by itself and the one ahead,
/// generated per vehicle. No heap.
struct PlatoonBounds {
  const BoundTerm* table = nullptr;  // nullptr: the pattern
  std::size_t table_size = 0;
  std::size_t n = 6;                 // vehicles
  bool printed_nu = false;           // the coupling nu_2 of the printed six-car bounds
  Matd<3, 3> Tinv = Matd<3, 3>::Identity();
  /// A table's terms indexed by target and by source, each vehicle's in table
  /// order (so every sum is the one a walk over the table makes, bit for bit):
  /// a vehicle's bound visits its own terms instead of filtering the whole
  /// table (docs/performance.md). Tables of at most kIndexedTerms terms on at
  /// most kIndexedVehicles vehicles; a larger one is walked.
  static constexpr std::size_t kIndexedTerms = 64, kIndexedVehicles = 16;
  std::array<std::uint8_t, kIndexedTerms> by_target{}, by_source{};
  std::array<std::uint8_t, kIndexedVehicles + 1> target_start{}, source_start{};
  bool indexed = false;

  PlatoonBounds() = default;
  PlatoonBounds(const BoundTerm* terms, std::size_t size, std::size_t vehicles, bool nu, const Matd<3, 3>& Ti)
      : table(terms), table_size(size), n(vehicles), printed_nu(nu), Tinv(Ti) {
    index();
  }

  static PlatoonBounds printed6(const Matd<3, 3>& Tinv) {
    return {kPrinted6Terms, sizeof(kPrinted6Terms) / sizeof(kPrinted6Terms[0]), 6, true, Tinv};
  }
  static PlatoonBounds pattern(std::size_t n, const Matd<3, 3>& Tinv) { return {nullptr, 0, n, false, Tinv}; }

  /// The printed six-car table itself: its bounds are straight-line code.
  bool is_printed6() const { return table == kPrinted6Terms && table_size == detail::kPrinted6Size && n == 6; }
  /// The index of a table (counting sort by target and by source, stable).
  void index() {
    indexed = false;
    if (!table || table_size > kIndexedTerms || n > kIndexedVehicles) return;
    for (std::size_t k = 0; k < table_size; ++k)
      if (table[k].target < 0 || static_cast<std::size_t>(table[k].target) >= n || table[k].source < 0 ||
          static_cast<std::size_t>(table[k].source) >= n)
        return;  // a term outside the platoon: walked (and filtered) as before
    const auto sort_by = [&](auto key, std::array<std::uint8_t, kIndexedTerms>& order,
                             std::array<std::uint8_t, kIndexedVehicles + 1>& start) {
      start.fill(0);
      for (std::size_t k = 0; k < table_size; ++k) ++start[static_cast<std::size_t>(key(table[k])) + 1];
      for (std::size_t v = 0; v < n; ++v) start[v + 1] = static_cast<std::uint8_t>(start[v + 1] + start[v]);
      std::array<std::uint8_t, kIndexedVehicles + 1> next = start;
      for (std::size_t k = 0; k < table_size; ++k) order[next[static_cast<std::size_t>(key(table[k]))]++] = static_cast<std::uint8_t>(k);
    };
    sort_by([](const BoundTerm& t) { return t.target; }, by_target, target_start);
    sort_by([](const BoundTerm& t) { return t.source; }, by_source, source_start);
    indexed = true;
  }

  /// (6.66)-(6.71), the coefficients cycled beyond six vehicles.
  template <class S>
  S rho(std::size_t i, double, const Vec<S, 3>& z) const {
    using std::abs;
    constexpr double a[6] = {20, 25, 30, 35, 40, 45}, b[6] = {80, 75, 70, 65, 60, 55};
    const Vec<S, 3> x = Tinv.template cast<S>() * z;
    return a[i % 6] * abs(x(0) + x(1)) + b[i % 6] * abs(x(2));
  }
  /// Every term whose target is vehicle i, in a fixed order.
  template <class F>
  void for_each_term_to(std::size_t i, F&& f) const {
    if (table && indexed) {
      if (i >= n) return;
      for (std::size_t k = target_start[i]; k < target_start[i + 1]; ++k) f(table[by_target[k]]);
      return;
    }
    if (table) {
      for (std::size_t k = 0; k < table_size; ++k)
        if (static_cast<std::size_t>(table[k].target) == i) f(table[k]);
      return;
    }
    const int v = static_cast<int>(i);
    f(BoundTerm{v, v, false, BoundTerm::Shape::CosSqNorm, 0.01, 1});
    f(BoundTerm{v, v, true, BoundTerm::Shape::CosSqNorm, 0.24, 1});
    if (i > 0) {
      f(BoundTerm{v, v - 1, false, BoundTerm::Shape::SinSqNorm, 0.008, 0});
      f(BoundTerm{v, v - 1, true, BoundTerm::Shape::Abs, 0.192, 1});
    }
  }
  /// Every term whose source is vehicle j, in a fixed order.
  template <class F>
  void for_each_term_from(std::size_t j, F&& f) const {
    if (table && indexed) {
      if (j >= n) return;
      for (std::size_t k = source_start[j]; k < source_start[j + 1]; ++k) f(table[by_source[k]]);
      return;
    }
    if (table) {
      for (std::size_t k = 0; k < table_size; ++k)
        if (static_cast<std::size_t>(table[k].source) == j) f(table[k]);
      return;
    }
    for_each_term_to(j, [&](const BoundTerm& t) {
      if (static_cast<std::size_t>(t.source) == j) f(t);
    });
    if (j + 1 < n)
      for_each_term_to(j + 1, [&](const BoundTerm& t) {
        if (static_cast<std::size_t>(t.source) == j) f(t);
      });
  }
  /// The a- or b-part bound of vehicle i; z holds z_1 .. z_n.
  template <class S>
  S delta(std::size_t i, bool b_part, double, const Vec<S, 3>* z) const {
    S s = S(0.0);
    if (is_printed6())
      s = detail::printed6_delta(i, b_part, z, std::make_integer_sequence<int, 6>{});
    else
      for_each_term_to(i, [&](const BoundTerm& t) {
        if (t.b_part == b_part) s += t.eval(z[static_cast<std::size_t>(t.source)]);
      });
    if (b_part && printed_nu) s += nu(i, z);
    return s;
  }
  /// sum_i mu_ij(t, z_j): the b-part superposition terms whose source is j.
  template <class S>
  S mu_from(std::size_t j, double, const Vec<S, 3>& zj) const {
    if (is_printed6()) return detail::printed6_mu_from(j, zj, std::make_integer_sequence<int, 6>{});
    S s = S(0.0);
    for_each_term_from(j, [&](const BoundTerm& t) {
      if (t.b_part) s += t.eval(zj);
    });
    return s;
  }
  /// nu_2 of the printed delta_2^b: 0.32 sin^2(z22) ||z1|| + 0.192 sin^2(z22 z33) ||z3||,
  /// the coupling part of the bound that (6.28) cannot take from z_2 alone.
  template <class S>
  S nu(std::size_t i, const Vec<S, 3>* z) const {
    using math::sin;
    if (!printed_nu || i != 1) return S(0.0);
    const S s1 = sin(z[1](1)), s2 = sin(z[1](1) * z[2](2));
    return 0.32 * (s1 * s1) * z[0].norm() + 0.192 * (s2 * s2) * z[2].norm();
  }
};

}  // namespace smc
