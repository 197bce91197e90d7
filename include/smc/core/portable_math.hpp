// sin, cos, tan, atan and exp in double from IEEE-754 basic operations only, so the
// host's controller and the Cortex-M3 firmware compute them bit for bit
// alike (docs/firmware.md). glibc's and newlib's libm agree to about an ulp
// but not bit for bit, and the controller's outputs (the PI integrators carry
// any difference forward) inherit that. Written by hand because no Debian
// package provides one libm for both the host and arm-none-eabi.
//
// The algorithms and constants are fdlibm 5.3's (s_atan.c, k_sin.c, the
// FreeBSD form of k_cos.c, k_tan.c with its 2004 revision, s_tan.c, e_exp.c,
// the medium-size branch of e_rem_pio2.c), under:
//   Copyright (C) 1993 by Sun Microsystems, Inc. All rights reserved.
//   Developed at SunPro, a Sun Microsystems, Inc. business.
//   Permission to use, copy, modify, and distribute this software is freely
//   granted, provided that this notice is preserved.
// Error below 1 ulp (tests/test_core.cpp compares with glibc over 10^6
// arguments). Arguments with |x| >= 2^20 pi/2 (about 1.6e6 rad) fall back to
// std::sin/std::cos: correct, but there host and target may differ in the
// last bit (fdlibm's large-argument reduction is not ported).
// Bit-identity also needs the same rounding of a*b + c on both sides: build
// without FMA contraction (the default for x86-64 and the Cortex-M3).
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

namespace smc::pmath {

namespace detail {

inline std::uint32_t high_word(double x) { return static_cast<std::uint32_t>(std::bit_cast<std::uint64_t>(x) >> 32); }
inline std::uint32_t low_word(double x) { return static_cast<std::uint32_t>(std::bit_cast<std::uint64_t>(x)); }
inline double with_low_word_zero(double x) {
  return std::bit_cast<double>(std::bit_cast<std::uint64_t>(x) & 0xffffffff00000000ull);
}

/// tan (iy = 1) or -1/tan (iy = -1) on [-pi/4, pi/4] of x + y (k_tan.c).
inline double kernel_tan(double x, double y, int iy) {
  constexpr double T[] = {3.33333333333334091986e-01,  1.33333333333201242699e-01,  5.39682539762260521377e-02,
                          2.18694882948595424599e-02,  8.86323982359930005737e-03,  3.59207910759131235356e-03,
                          1.45620945432529025516e-03,  5.88041240820264096874e-04,  2.46463134818469906812e-04,
                          7.81794442939557092300e-05,  7.14072491382608190305e-05,  -1.85586374855275456654e-05,
                          2.59073051863633712884e-05};
  constexpr double pio4 = 7.85398163397448278999e-01, pio4lo = 3.06161699786838301793e-17;
  const std::int32_t hx = static_cast<std::int32_t>(high_word(x));
  const std::uint32_t ix = static_cast<std::uint32_t>(hx) & 0x7fffffffu;
  if (ix < 0x3e300000u) {  // |x| < 2^-28
    if (static_cast<int>(x) == 0) {
      if (((ix | low_word(x)) | static_cast<std::uint32_t>(iy + 1)) == 0) return 1.0 / std::fabs(x);
      if (iy == 1) return x;
      // -1/(x + y), carefully
      const double w = x + y;
      const double z = with_low_word_zero(w);
      const double v = y - (z - x);
      const double a = -1.0 / w;
      const double t = with_low_word_zero(a);
      const double s = 1.0 + t * z;
      return t + a * (s + t * v);
    }
  }
  if (ix >= 0x3fe59428u) {  // |x| >= 0.6744
    if (hx < 0) {
      x = -x;
      y = -y;
    }
    const double z = pio4 - x, w = pio4lo - y;
    x = z + w;
    y = 0.0;
  }
  const double z = x * x, w = z * z;
  double r = T[1] + w * (T[3] + w * (T[5] + w * (T[7] + w * (T[9] + w * T[11]))));
  double v = z * (T[2] + w * (T[4] + w * (T[6] + w * (T[8] + w * (T[10] + w * T[12])))));
  double s = z * x;
  r = y + z * (s * (r + v) + y);
  r += T[0] * s;
  const double ww = x + r;
  if (ix >= 0x3fe59428u) {
    v = static_cast<double>(iy);
    return static_cast<double>(1 - ((hx >> 30) & 2)) * (v - 2.0 * (x - (ww * ww / (ww + v) - r)));
  }
  if (iy == 1) return ww;
  // -1/(x + r), accurately
  const double zz = with_low_word_zero(ww);
  v = r - (zz - x);
  const double a = -1.0 / ww;
  const double t = with_low_word_zero(a);
  s = 1.0 + t * zz;
  return t + a * (s + t * v);
}

/// sin on [-pi/4, pi/4] of x + y (y the tail of a reduced argument; iy = 0: y = 0).
inline double kernel_sin(double x, double y, int iy) {
  constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                   S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                   S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  if ((high_word(x) & 0x7fffffffu) < 0x3e400000u) return x;  // |x| < 2^-27
  const double z = x * x, v = z * x;
  const double r = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
  if (iy == 0) return x + v * (S1 + z * r);
  return x - ((z * (0.5 * y - v * r) - y) - v * S1);
}

/// cos on [-pi/4, pi/4] of x + y.
inline double kernel_cos(double x, double y) {
  constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                   C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                   C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  if ((high_word(x) & 0x7fffffffu) < 0x3e400000u) return 1.0;  // |x| < 2^-27
  const double z = x * x, w = z * z;
  const double r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
  const double hz = 0.5 * z, w1 = 1.0 - hz;
  return w1 + (((1.0 - w1) - hz) + (z * r - x * y));
}

struct Reduced {
  int n;      // x = n pi/2 + y0 + y1
  double y0;  // |y0 + y1| <= pi/4 (about)
  double y1;
};

/// x - n pi/2 for |x| < 2^20 pi/2 (Cody-Waite with pi/2 in three parts of
/// 33 bits, so n * part is exact; a second and third part only when the
/// first cancels too much).
inline Reduced rem_pio2(double x) {
  constexpr double invpio2 = 6.36619772367581382433e-01, pio2_1 = 1.57079632673412561417e+00,
                   pio2_1t = 6.07710050650619224932e-11, pio2_2 = 6.07710050630396597660e-11,
                   pio2_2t = 2.02226624879595063154e-21, pio2_3 = 2.02226624871116645580e-21,
                   pio2_3t = 8.47842766036889956997e-32;
  const double t = std::fabs(x);
  const int n = static_cast<int>(t * invpio2 + 0.5);
  const double fn = static_cast<double>(n);
  double r = t - fn * pio2_1;
  double w = fn * pio2_1t;
  double y0 = r - w;
  const int j = static_cast<int>(high_word(t) >> 20);
  if (j - static_cast<int>((high_word(y0) >> 20) & 0x7ffu) > 16) {
    double tt = r;
    w = fn * pio2_2;
    r = tt - w;
    w = fn * pio2_2t - ((tt - r) - w);
    y0 = r - w;
    if (j - static_cast<int>((high_word(y0) >> 20) & 0x7ffu) > 49) {
      tt = r;
      w = fn * pio2_3;
      r = tt - w;
      w = fn * pio2_3t - ((tt - r) - w);
      y0 = r - w;
    }
  }
  const double y1 = (r - y0) - w;
  return x < 0.0 ? Reduced{-n, -y0, -y1} : Reduced{n, y0, y1};
}

constexpr std::uint32_t kPio4Hi = 0x3fe921fbu;    // |x| <= about pi/4
constexpr std::uint32_t kMediumHi = 0x413921fbu;  // |x| < about 2^20 pi/2

}  // namespace detail

inline double sin(double x) {
  using namespace detail;
  const std::uint32_t ix = high_word(x) & 0x7fffffffu;
  if (ix <= kPio4Hi) return kernel_sin(x, 0.0, 0);
  if (ix >= 0x7ff00000u) return x - x;  // NaN for inf and NaN
  if (ix >= kMediumHi) return std::sin(x);
  const Reduced r = rem_pio2(x);
  switch (r.n & 3) {
    case 0: return kernel_sin(r.y0, r.y1, 1);
    case 1: return kernel_cos(r.y0, r.y1);
    case 2: return -kernel_sin(r.y0, r.y1, 1);
    default: return -kernel_cos(r.y0, r.y1);
  }
}

inline double tan(double x) {
  using namespace detail;
  const std::uint32_t ix = high_word(x) & 0x7fffffffu;
  if (ix <= kPio4Hi) return kernel_tan(x, 0.0, 1);
  if (ix >= 0x7ff00000u) return x - x;
  if (ix >= kMediumHi) return std::tan(x);
  const Reduced r = rem_pio2(x);
  return kernel_tan(r.y0, r.y1, 1 - ((r.n & 1) << 1));  // tan, or -1/tan for odd n
}

/// e^x (e_exp.c): x = k ln2 + r, |r| <= ln2/2, e^r by a Remez polynomial,
/// then scaled by 2^k in the exponent bits.
inline double exp(double x) {
  using namespace detail;
  constexpr double o_threshold = 7.09782712893383973096e+02, u_threshold = -7.45133219101941108420e+02;
  constexpr double ln2hi = 6.93147180369123816490e-01, ln2lo = 1.90821492927058770002e-10,
                   invln2 = 1.44269504088896338700e+00;
  constexpr double P1 = 1.66666666666666019037e-01, P2 = -2.77777777770155933842e-03,
                   P3 = 6.61375632143793436117e-05, P4 = -1.65339022054652515390e-06,
                   P5 = 4.13813679705723846039e-08;
  constexpr double twom1000 = 9.33263618503218878990e-302;  // 2^-1000
  std::uint32_t hx = high_word(x);
  const int xsb = static_cast<int>(hx >> 31);
  hx &= 0x7fffffffu;
  if (hx >= 0x40862e42u) {  // |x| >= 709.78...
    if (hx >= 0x7ff00000u) {
      if (((hx & 0xfffffu) | low_word(x)) != 0) return x + x;  // NaN
      return xsb == 0 ? x : 0.0;                                // exp(+-inf) = inf, 0
    }
    if (x > o_threshold) return std::numeric_limits<double>::infinity();
    if (x < u_threshold) return 0.0;
  }
  double hi = 0.0, lo = 0.0;
  int k = 0;
  if (hx > 0x3fd62e42u) {    // |x| > ln2/2
    if (hx < 0x3ff0a2b2u) {  // and |x| < 1.5 ln2
      hi = xsb ? x + ln2hi : x - ln2hi;
      lo = xsb ? -ln2lo : ln2lo;
      k = 1 - xsb - xsb;
    } else {
      k = static_cast<int>(invln2 * x + (xsb ? -0.5 : 0.5));
      const double t = k;
      hi = x - t * ln2hi;  // t * ln2hi is exact here
      lo = t * ln2lo;
    }
    x = hi - lo;
  } else if (hx < 0x3e300000u) {  // |x| < 2^-28
    return 1.0 + x;
  }
  const double t = x * x;
  const double c = x - t * (P1 + t * (P2 + t * (P3 + t * (P4 + t * P5))));
  if (k == 0) return 1.0 - ((x * c) / (c - 2.0) - x);
  const double y = 1.0 - ((lo - (x * c) / (2.0 - c)) - hi);
  const auto scaled = [](double v, int e) {  // v 2^e, adding e to v's exponent field
    return std::bit_cast<double>(std::bit_cast<std::uint64_t>(v) + (static_cast<std::uint64_t>(static_cast<std::int64_t>(e)) << 52));
  };
  if (k >= -1021) return scaled(y, k);
  return scaled(y, k + 1000) * twom1000;
}

inline double cos(double x) {
  using namespace detail;
  const std::uint32_t ix = high_word(x) & 0x7fffffffu;
  if (ix <= kPio4Hi) return kernel_cos(x, 0.0);
  if (ix >= 0x7ff00000u) return x - x;
  if (ix >= kMediumHi) return std::cos(x);
  const Reduced r = rem_pio2(x);
  switch (r.n & 3) {
    case 0: return kernel_cos(r.y0, r.y1);
    case 1: return -kernel_sin(r.y0, r.y1, 1);
    case 2: return -kernel_cos(r.y0, r.y1);
    default: return kernel_sin(r.y0, r.y1, 1);
  }
}

inline double atan(double x) {
  constexpr double atanhi[] = {4.63647609000806093515e-01, 7.85398163397448278999e-01, 9.82793723247329054082e-01,
                               1.57079632679489655800e+00};
  constexpr double atanlo[] = {2.26987774529616870924e-17, 3.06161699786838301793e-17, 1.39033110312309984516e-17,
                               6.12323399573676603587e-17};
  constexpr double aT[] = {3.33333333333329318027e-01,  -1.99999999998764832476e-01, 1.42857142725034663711e-01,
                           -1.11111104054623557880e-01, 9.09088713343650656196e-02,  -7.69187620504482999495e-02,
                           6.66107313738753120669e-02,  -5.83357013379057348645e-02, 4.97687799461593236017e-02,
                           -3.65315727442169155270e-02, 1.62858201153657823623e-02};
  const std::uint32_t hx = detail::high_word(x), ix = hx & 0x7fffffffu;
  const bool negative = (hx >> 31) != 0;
  int id;
  if (ix >= 0x44100000u) {  // |x| >= 2^66, inf, NaN
    if (std::isnan(x)) return x + x;
    return negative ? -atanhi[3] - atanlo[3] : atanhi[3] + atanlo[3];
  }
  if (ix < 0x3fdc0000u) {            // |x| < 0.4375
    if (ix < 0x3e400000u) return x;  // |x| < 2^-27
    id = -1;
  } else {
    x = std::fabs(x);
    if (ix < 0x3ff30000u) {    // |x| < 1.1875
      if (ix < 0x3fe60000u) {  // 7/16 <= |x| < 11/16
        id = 0;
        x = (2.0 * x - 1.0) / (2.0 + x);
      } else {  // 11/16 <= |x| < 19/16
        id = 1;
        x = (x - 1.0) / (x + 1.0);
      }
    } else if (ix < 0x40038000u) {  // |x| < 2.4375
      id = 2;
      x = (x - 1.5) / (1.0 + 1.5 * x);
    } else {  // 2.4375 <= |x| < 2^66
      id = 3;
      x = -1.0 / x;
    }
  }
  const double z = x * x, w = z * z;
  const double s1 = z * (aT[0] + w * (aT[2] + w * (aT[4] + w * (aT[6] + w * (aT[8] + w * aT[10])))));
  const double s2 = w * (aT[1] + w * (aT[3] + w * (aT[5] + w * (aT[7] + w * aT[9]))));
  if (id < 0) return x - x * (s1 + s2);
  const double r = atanhi[id] - ((x * (s1 + s2) - atanlo[id]) - x);
  return negative ? -r : r;
}

}  // namespace smc::pmath

namespace smc::math {

/// The functions a law calls: pmath's in double (bit-identical on host and
/// target), the C library's in float, and the AD overloads (found by
/// argument-dependent lookup) on an AD scalar.
inline double sin(double x) { return pmath::sin(x); }
inline double cos(double x) { return pmath::cos(x); }
inline double tan(double x) { return pmath::tan(x); }
inline double atan(double x) { return pmath::atan(x); }
inline double exp(double x) { return pmath::exp(x); }
inline float sin(float x) { return std::sin(x); }
inline float cos(float x) { return std::cos(x); }
inline float tan(float x) { return std::tan(x); }
inline float atan(float x) { return std::atan(x); }
inline float exp(float x) { return std::exp(x); }
template <class T>
  requires(!std::is_floating_point_v<T>)
T sin(const T& x) {
  using std::sin;
  return sin(x);
}
template <class T>
  requires(!std::is_floating_point_v<T>)
T cos(const T& x) {
  using std::cos;
  return cos(x);
}
template <class T>
  requires(!std::is_floating_point_v<T>)
T atan(const T& x) {
  using std::atan;
  return atan(x);
}
template <class T>
  requires(!std::is_floating_point_v<T>)
T tan(const T& x) {
  using std::tan;
  return tan(x);
}
template <class T>
  requires(!std::is_floating_point_v<T>)
T exp(const T& x) {
  using std::exp;
  return exp(x);
}

}  // namespace smc::math
