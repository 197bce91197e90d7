// An interval scalar [lo, hi] with outward rounding: every operation returns
// an interval that contains the exact result of the operation applied to any
// reals in its arguments. Model, bound and sliding-function code templated on
// the scalar runs on it unchanged, and its result encloses the function's
// range over a box: what `smc verify --certify` builds its proofs on
// (design/certify.hpp, docs/verification.md).
//
// Why written here and not Boost.Interval or Arb (bench/bench_interval.cpp
// measures all three on the same expressions; docs/verification.md has the
// numbers):
//   - +, -, *, /, sqrt are correctly rounded in IEEE-754 (round to nearest):
//     the exact result is within half an ulp of the double result, so one
//     step outward (nextafter) of each end gives a rigorous enclosure, with no
//     change of the FPU's rounding mode (which Boost.Interval switches per
//     operation and which the compiler may reorder around without
//     -frounding-math). Exact results are kept exact: a sum whose TwoSum
//     error is 0, a product by 0, 0^2, 0 / y.
//   - sin, cos, tan, atan, atan2, tanh, exp, log, pow come from the C library
//     and are widened by kLibmUlps = 4 ulps: glibc documents errors of at most
//     1-2 ulps for these functions on x86-64 (the glibc manual, "Known Maximum
//     Errors in Math Functions"). That documented bound is what "proved" relies
//     on for them; tests/test_interval.cpp checks every function against Arb's
//     rigorous balls (libflint-arb) at 10^5 random points and over random boxes.
//     Boost.Interval's rounded_transc_std calls the same C library in a
//     directed rounding mode, which glibc does not honour for these functions:
//     no more rigorous, and 8.6x slower than this type on the benchmark's
//     expression (it saves and switches the FPU's rounding mode per
//     operation). Arb is rigorous by construction and 1.5x slower per scalar
//     expression (736 ns against 483 ns, double 10 ns; clang-14), but an arb_t is a
//     heap object: as the scalar of Eigen's fixed-size matrices and of
//     autodiff every temporary would allocate. Arb is therefore the tests'
//     oracle, not the certifier's arithmetic.
//   - Where the function has a maximum or minimum inside the interval (sin, cos
//     at pi/2 + k pi, k pi), it is found with an enclosure of pi, not by
//     sampling.
//
// Comparisons (<, >, ==) are deliberately not defined: a branch on an
// interval that straddles the threshold would silently drop one side. Code
// that branches on its scalar does not compile on Interval, and has to be
// given an interval form (abs, max, min, fmin, fmax are here).
//
// Header only, no heap, no exceptions: builds for the firmware too (core/).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "smc/core/types.hpp"  // square on other scalars

namespace smc {

struct Interval {
  double lo = 0.0, hi = 0.0;
  constexpr Interval() = default;
  constexpr Interval(double x) : lo(x), hi(x) {}  // NOLINT: a double is the interval [x, x]
  constexpr Interval(double l, double h) : lo(l), hi(h) {}
  static constexpr Interval entire() {
    return {-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  }
  double mid() const {
    if (!std::isfinite(lo) || !std::isfinite(hi)) return std::isfinite(lo) ? lo : (std::isfinite(hi) ? hi : 0.0);
    return 0.5 * lo + 0.5 * hi;
  }
  double width() const { return hi - lo; }
  double rad() const { return 0.5 * (hi - lo); }
  bool contains(double x) const { return lo <= x && x <= hi; }
  bool certainly_positive() const { return lo > 0.0; }
  bool certainly_negative() const { return hi < 0.0; }
  bool is_finite() const { return std::isfinite(lo) && std::isfinite(hi); }
  Interval& operator+=(const Interval& b);
  Interval& operator-=(const Interval& b);
  Interval& operator*=(const Interval& b);
  Interval& operator/=(const Interval& b);
};

namespace interval_detail {
/// Set when a function was applied to an interval reaching outside its
/// domain (sqrt or log of an interval below 0, a real power of a negative
/// base): the result encloses the function on the defined part only, so the
/// certifier neither proves nor refutes with it (design/certify.cpp clears
/// and reads it around every enclosure). One per thread: the branch and
/// bound's workers evaluate in parallel.
#if defined(__arm__) && !defined(__linux__)
inline bool g_outside_domain = false;  // bare metal: one thread
#else
inline thread_local bool g_outside_domain = false;
#endif
/// Errors of the C library's transcendental functions that every result is
/// widened by (glibc documents at most 1-2 ulps for those used here).
inline constexpr int kLibmUlps = 4;
inline double down(double x) { return std::nextafter(x, -std::numeric_limits<double>::infinity()); }
inline double up(double x) { return std::nextafter(x, std::numeric_limits<double>::infinity()); }
inline double down_n(double x, int n) {
  for (int k = 0; k < n; ++k) x = down(x);
  return x;
}
inline double up_n(double x, int n) {
  for (int k = 0; k < n; ++k) x = up(x);
  return x;
}
/// [f_lo, f_hi] from round-to-nearest results, widened by one ulp (exact ops)
/// and made the whole line where a NaN appeared (inf - inf, 0 * inf).
inline Interval outward(double l, double h) {
  if (std::isnan(l) || std::isnan(h)) return Interval::entire();
  return {down(l), up(h)};
}
/// A libm result widened by kLibmUlps.
inline Interval libm(double l, double h) {
  if (std::isnan(l) || std::isnan(h)) return Interval::entire();
  return {down_n(l, kLibmUlps), up_n(h, kLibmUlps)};
}
/// a + b rounded down and up. Knuth's TwoSum gives the rounding error e of
/// the floating-point sum s exactly (a + b = s + e, no overflow), so s is
/// kept where it is already a bound: an exact sum (1 - 1 = 0, a sum of
/// squares starting at 0) stays exact, and structural zeros survive. A NaN
/// error (an infinite operand or an overflow) widens as before.
inline double sum_error(double a, double b, double s) {
  const double bb = s - a;
  return (a - (s - bb)) + (b - bb);
}
inline double add_down(double a, double b) {
  const double s = a + b;
  return sum_error(a, b, s) >= 0.0 ? s : down(s);
}
inline double add_up(double a, double b) {
  const double s = a + b;
  return sum_error(a, b, s) <= 0.0 ? s : up(s);
}
inline Interval clamp(Interval x, double a, double b) { return {std::max(x.lo, a), std::min(x.hi, b)}; }
// pi between two doubles: kPiLo < pi < kPiHi
inline constexpr double kPiLo = 3.141592653589793116;  // the double nearest pi, below it
inline constexpr double kPiHi = 3.141592653589793560;  // the next double
}  // namespace interval_detail

namespace interval_detail {
inline bool is_zero(const Interval& a) { return a.lo == 0.0 && a.hi == 0.0; }
}  // namespace interval_detail
// (adding or multiplying by an exact 0 is exact: no widening, so that the
// structural zeros of a matrix stay 0)
inline Interval operator+(const Interval& a, const Interval& b) {
  if (interval_detail::is_zero(a)) return b;
  if (interval_detail::is_zero(b)) return a;
  if (std::isnan(a.lo + b.lo) || std::isnan(a.hi + b.hi)) return Interval::entire();  // inf - inf
  return {interval_detail::add_down(a.lo, b.lo), interval_detail::add_up(a.hi, b.hi)};
}
inline Interval operator-(const Interval& a, const Interval& b) {
  if (interval_detail::is_zero(b)) return a;
  if (interval_detail::is_zero(a)) return {-b.hi, -b.lo};
  if (std::isnan(a.lo - b.hi) || std::isnan(a.hi - b.lo)) return Interval::entire();  // inf - inf
  return {interval_detail::add_down(a.lo, -b.hi), interval_detail::add_up(a.hi, -b.lo)};
}
inline Interval operator-(const Interval& a) { return {-a.hi, -a.lo}; }
inline Interval operator+(const Interval& a) { return a; }
inline Interval operator*(const Interval& a, const Interval& b) {
  if ((interval_detail::is_zero(a) && b.is_finite()) || (interval_detail::is_zero(b) && a.is_finite())) return Interval(0.0);
  const double p[4] = {a.lo * b.lo, a.lo * b.hi, a.hi * b.lo, a.hi * b.hi};
  const double x[4] = {a.lo, a.lo, a.hi, a.hi}, y[4] = {b.lo, b.hi, b.lo, b.hi};
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int k = 0; k < 4; ++k) {
    if (std::isnan(p[k])) return Interval::entire();  // 0 * inf
    // a product by an exact 0 is exact; any other is rounded outward (an
    // underflow to 0 included)
    const bool exact = (x[k] == 0.0 || y[k] == 0.0) && std::isfinite(x[k]) && std::isfinite(y[k]);
    lo = std::min(lo, exact ? p[k] : interval_detail::down(p[k]));
    hi = std::max(hi, exact ? p[k] : interval_detail::up(p[k]));
  }
  return {lo, hi};
}
inline Interval operator/(const Interval& a, const Interval& b) {
  if (b.lo <= 0.0 && b.hi >= 0.0) return Interval::entire();  // the divisor may be 0
  const double q1 = a.lo / b.lo, q2 = a.lo / b.hi, q3 = a.hi / b.lo, q4 = a.hi / b.hi;
  if (std::isnan(q1) || std::isnan(q2) || std::isnan(q3) || std::isnan(q4)) return Interval::entire();
  // 0 / y is exact (a margin written as s (...) / (...) with s = x^2 stays
  // exactly 0 at x = 0); any other quotient is rounded outward
  const double q[4] = {q1, q2, q3, q4}, num[4] = {a.lo, a.lo, a.hi, a.hi};
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int k = 0; k < 4; ++k) {
    const bool exact = num[k] == 0.0;
    lo = std::min(lo, exact ? q[k] : interval_detail::down(q[k]));
    hi = std::max(hi, exact ? q[k] : interval_detail::up(q[k]));
  }
  return {lo, hi};
}
inline Interval& Interval::operator+=(const Interval& b) { return *this = *this + b; }
inline Interval& Interval::operator-=(const Interval& b) { return *this = *this - b; }
inline Interval& Interval::operator*=(const Interval& b) { return *this = *this * b; }
inline Interval& Interval::operator/=(const Interval& b) { return *this = *this / b; }

/// The smallest interval holding both.
inline Interval hull(const Interval& a, const Interval& b) { return {std::min(a.lo, b.lo), std::max(a.hi, b.hi)}; }
/// The intersection (callers know it is not empty).
inline Interval intersect(const Interval& a, const Interval& b) { return {std::max(a.lo, b.lo), std::min(a.hi, b.hi)}; }

inline Interval abs(const Interval& a) {
  if (a.lo >= 0.0) return a;
  if (a.hi <= 0.0) return -a;
  return {0.0, std::max(-a.lo, a.hi)};
}
inline Interval max(const Interval& a, const Interval& b) { return {std::max(a.lo, b.lo), std::max(a.hi, b.hi)}; }
inline Interval min(const Interval& a, const Interval& b) { return {std::min(a.lo, b.lo), std::min(a.hi, b.hi)}; }
inline Interval fmax(const Interval& a, const Interval& b) { return max(a, b); }
inline Interval fmin(const Interval& a, const Interval& b) { return min(a, b); }

/// x^2 (tighter than x * x when x straddles 0: never negative).
inline Interval square(const Interval& a) {
  const Interval m = abs(a);
  if (std::isnan(m.lo) || std::isnan(m.hi)) return Interval::entire();
  // 0^2 = 0 exactly at either end (an exact zero of a model stays 0)
  const double lo = m.lo == 0.0 ? 0.0 : interval_detail::down(m.lo * m.lo);
  const double hi = m.hi == 0.0 ? 0.0 : interval_detail::up(m.hi * m.hi);
  return {std::max(0.0, lo), hi};
}
inline Interval sqrt(const Interval& a) {
  // the real square root on the part of a that is >= 0 (a reaching below 0
  // comes from widening, e.g. x^2 + y^2 near 0); correctly rounded, so one ulp
  if (a.lo < 0.0) interval_detail::g_outside_domain = true;
  if (a.hi < 0.0) return Interval::entire();
  const double l = a.lo <= 0.0 ? 0.0 : interval_detail::down(std::sqrt(a.lo));
  return {std::max(0.0, l), interval_detail::up(std::sqrt(a.hi))};
}
inline Interval exp(const Interval& a) {
  Interval r = interval_detail::libm(std::exp(a.lo), std::exp(a.hi));
  r.lo = std::max(r.lo, 0.0);
  return r;
}
inline Interval log(const Interval& a) {
  if (a.lo <= 0.0) interval_detail::g_outside_domain = true;
  if (a.hi <= 0.0) return Interval::entire();
  const double l = a.lo <= 0.0 ? -std::numeric_limits<double>::infinity() : std::log(a.lo);
  return interval_detail::libm(l, std::log(a.hi));
}
namespace interval_detail {
/// An f with the sign of its argument (atan and tanh everywhere, sin on
/// [-pi, pi]) keeps it exactly: widening by the error bound must not make
/// f([0, b]) reach below 0.
inline Interval keep_sign(Interval r, const Interval& a) {
  if (a.lo >= 0.0) r.lo = std::max(r.lo, 0.0);
  if (a.hi <= 0.0) r.hi = std::min(r.hi, 0.0);
  return r;
}
}  // namespace interval_detail
inline Interval tanh(const Interval& a) {
  return interval_detail::keep_sign(
      interval_detail::clamp(interval_detail::libm(std::tanh(a.lo), std::tanh(a.hi)), -1.0, 1.0), a);
}
inline Interval atan(const Interval& a) {
  return interval_detail::keep_sign(interval_detail::clamp(interval_detail::libm(std::atan(a.lo), std::atan(a.hi)),
                                                           -interval_detail::kPiHi / 2, interval_detail::kPiHi / 2),
                                    a);
}

namespace interval_detail {
/// Whether some point c + k pi (k integer) may lie in [lo, hi], with pi
/// enclosed: returns the range of such k (kmin > kmax: none).
inline void critical_range(double lo, double hi, double c_over_pi, double& kmin, double& kmax) {
  // x = (c_over_pi + k) pi in [lo, hi]  <=>  k in [lo/pi - c, hi/pi - c]; bound lo/pi from below, hi/pi from above
  const double a = std::min(lo / kPiLo, lo / kPiHi), b = std::max(hi / kPiLo, hi / kPiHi);
  kmin = std::ceil(down_n(down_n(a, 2) - c_over_pi, 2));
  kmax = std::floor(up_n(up_n(b, 2) - c_over_pi, 2));
}
inline bool is_even(double k) { return std::fmod(std::fabs(k), 2.0) == 0.0; }
/// sin (phase 0) or cos (phase 1): hull of the ends and of the extremes inside.
inline Interval sin_cos(const Interval& a, bool cosine) {
  if (!a.is_finite() || a.hi - a.lo >= 2.0 * kPiHi) return {-1.0, 1.0};
  const double fl = cosine ? std::cos(a.lo) : std::sin(a.lo), fh = cosine ? std::cos(a.hi) : std::sin(a.hi);
  Interval r = libm(std::min(fl, fh), std::max(fl, fh));
  // extremes: sin at pi/2 + k pi (+1 for even k), cos at k pi (+1 for even k)
  double kmin, kmax;
  critical_range(a.lo, a.hi, cosine ? 0.0 : 0.5, kmin, kmax);
  if (!(kmax - kmin < 2.0)) return {-1.0, 1.0};  // both parities (or k beyond 2^53, where k + 1 == k)
  for (double k = kmin; k <= kmax; k += 1.0) {
    if (is_even(k)) r.hi = 1.0;
    else r.lo = -1.0;
  }
  // sin >= 0 on [0, pi] and <= 0 on [-pi, 0], exactly: the widening must not cross 0 there
  if (!cosine && a.lo >= -kPiLo && a.hi <= kPiLo) r = keep_sign(r, a);
  return clamp(r, -1.0, 1.0);
}
}  // namespace interval_detail

inline Interval sin(const Interval& a) { return interval_detail::sin_cos(a, false); }
inline Interval cos(const Interval& a) { return interval_detail::sin_cos(a, true); }
inline Interval tan(const Interval& a) {
  if (!a.is_finite() || a.hi - a.lo >= interval_detail::kPiLo) return Interval::entire();
  double kmin, kmax;  // a pole pi/2 + k pi inside: unbounded
  interval_detail::critical_range(a.lo, a.hi, 0.5, kmin, kmax);
  if (kmin <= kmax) return Interval::entire();
  return interval_detail::libm(std::tan(a.lo), std::tan(a.hi));
}
/// atan2(y, x) over the box y x x: the angles of a box that holds neither the
/// origin nor a point of the branch cut (x <= 0, y = 0) are those of its
/// corners; otherwise the whole (-pi, pi].
inline Interval atan2(const Interval& y, const Interval& x) {
  using interval_detail::kPiHi;
  const bool holds_origin = x.lo <= 0.0 && x.hi >= 0.0 && y.lo <= 0.0 && y.hi >= 0.0;
  const bool meets_cut = x.lo <= 0.0 && y.lo <= 0.0 && y.hi >= 0.0;
  if (holds_origin || meets_cut || !x.is_finite() || !y.is_finite()) return {-kPiHi, kPiHi};
  const double c[4] = {std::atan2(y.lo, x.lo), std::atan2(y.lo, x.hi), std::atan2(y.hi, x.lo), std::atan2(y.hi, x.hi)};
  return interval_detail::clamp(interval_detail::libm(*std::min_element(c, c + 4), *std::max_element(c, c + 4)), -kPiHi,
                                kPiHi);
}
/// x^p for x >= 0 (any real p), or an integer p (any sign of x).
inline Interval pow(const Interval& x, double p) {
  if (p == std::floor(p) && std::isfinite(p)) {  // an integer power: any sign of x
    if (p == 0.0) return Interval(1.0);
    if (p == 2.0) return square(x);
    if (p < 0.0) return Interval(1.0) / pow(x, -p);
    if (std::fmod(p, 2.0) == 0.0) {
      const Interval m = abs(x);
      Interval r = interval_detail::libm(std::pow(m.lo, p), std::pow(m.hi, p));
      r.lo = std::max(r.lo, 0.0);
      return r;
    }
    return interval_detail::libm(std::pow(x.lo, p), std::pow(x.hi, p));  // odd: increasing
  }
  if (x.lo < 0.0) interval_detail::g_outside_domain = true;
  if (x.hi < 0.0) return Interval::entire();
  const double l = std::max(x.lo, 0.0);
  const double a = std::pow(l, p), b = std::pow(x.hi, p);
  Interval r = interval_detail::libm(std::min(a, b), std::max(a, b));
  r.lo = std::max(r.lo, 0.0);
  return r;
}
inline Interval pow(const Interval& x, const Interval& p) {
  if (p.lo == p.hi) return pow(x, p.lo);
  if (x.lo <= 0.0) {
    interval_detail::g_outside_domain = true;
    return Interval::entire();
  }
  return exp(p * log(x));  // x > 0
}

/// sin(u)/u (1 at 0) and atan(y)/y (1 at 0), on double and on intervals
/// (both even; sinc decreasing in |u| on [0, pi], atan(y)/y decreasing in |y|).
inline double sinc(double u) { return u == 0.0 ? 1.0 : std::sin(u) / u; }
inline double atanc(double y) { return y == 0.0 ? 1.0 : std::atan(y) / y; }
namespace interval_detail {
inline Interval abs_range(const Interval& a) { return abs(a); }
template <class F>
Interval even_decreasing(const Interval& a, F at_point) {
  const Interval m = abs_range(a);
  const Interval lo_end = m.hi == 0.0 ? Interval(1.0) : at_point(m.hi), hi_end = m.lo == 0.0 ? Interval(1.0) : at_point(m.lo);
  return {lo_end.lo, hi_end.hi};
}
}  // namespace interval_detail
inline Interval sinc(const Interval& u) {
  if (!u.is_finite() || abs(u).hi > interval_detail::kPiLo) return {-0.2173, 1.0};  // min of sinc: -0.21723 at 4.4934
  return interval_detail::clamp(
      interval_detail::even_decreasing(u, [](double x) { return sin(Interval(x)) / Interval(x); }), -0.2173, 1.0);
}
inline Interval atanc(const Interval& y) {
  if (!y.is_finite()) return {0.0, 1.0};
  return interval_detail::clamp(
      interval_detail::even_decreasing(y, [](double x) { return atan(Interval(x)) / Interval(x); }), 0.0, 1.0);
}

/// ||A||_2 enclosed: exact formulas for a vector and for 2 rows or columns
/// (the largest eigenvalue of the 2x2 Gram matrix), else [largest column
/// norm, Frobenius norm]. (No value_of_scalar for Interval on purpose: code
/// that would take a midpoint and lose the enclosure does not compile.)
template <int R, int C>
Interval spectral_norm(const Eigen::Matrix<Interval, R, C>& A) {
  if constexpr (R == 1 || C == 1) {
    Interval s = 0.0;
    for (int i = 0; i < A.size(); ++i) s += square(A(i));
    return sqrt(s);
  } else if constexpr (R == 2 || C == 2) {
    Interval g00 = 0.0, g01 = 0.0, g11 = 0.0;  // the 2x2 Gram matrix
    const Eigen::Index n = R == 2 ? A.cols() : A.rows();
    for (Eigen::Index k = 0; k < n; ++k) {
      const Interval a = R == 2 ? A(0, k) : A(k, 0), b = R == 2 ? A(1, k) : A(k, 1);
      g00 += square(a);
      g11 += square(b);
      g01 += a * b;
    }
    const Interval h = (g00 - g11) * 0.5;
    const Interval lmax = (g00 + g11) * 0.5 + sqrt(square(h) + square(g01));
    return sqrt(lmax);
  } else {
    Interval fro = 0.0, colmax = 0.0;
    for (int j = 0; j < A.cols(); ++j) {
      Interval c = 0.0;
      for (int i = 0; i < A.rows(); ++i) c += square(A(i, j));
      fro += c;
      colmax = max(colmax, c);
    }
    return {sqrt(colmax).lo, sqrt(fro).hi};
  }
}

}  // namespace smc

namespace Eigen {
template <>
struct NumTraits<smc::Interval> : GenericNumTraits<double> {
  using Real = smc::Interval;
  using NonInteger = smc::Interval;
  using Literal = double;
  using Nested = smc::Interval;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 0, ReadCost = 2, AddCost = 4, MulCost = 8 };
  static inline smc::Interval epsilon() { return NumTraits<double>::epsilon(); }
  static inline smc::Interval dummy_precision() { return NumTraits<double>::dummy_precision(); }
  static inline smc::Interval highest() { return NumTraits<double>::highest(); }
  static inline smc::Interval lowest() { return NumTraits<double>::lowest(); }
  static inline int digits10() { return NumTraits<double>::digits10(); }
};
namespace internal {
/// |x|^2 as square(x) (never below 0): what norm() and squaredNorm() use.
template <>
struct abs2_impl<smc::Interval> {
  static smc::Interval run(const smc::Interval& x) { return smc::square(x); }
};
}  // namespace internal
template <typename BinaryOp>
struct ScalarBinaryOpTraits<smc::Interval, double, BinaryOp> {
  using ReturnType = smc::Interval;
};
template <typename BinaryOp>
struct ScalarBinaryOpTraits<double, smc::Interval, BinaryOp> {
  using ReturnType = smc::Interval;
};
}  // namespace Eigen
