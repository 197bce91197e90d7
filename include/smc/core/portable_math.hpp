// sin, cos and atan in double from IEEE-754 basic operations only, so the
// host's controller and the Cortex-M3 firmware compute them bit for bit
// alike (docs/firmware.md). glibc's and newlib's libm agree to about an ulp
// but not bit for bit, and the controller's outputs (the PI integrators carry
// any difference forward) inherit that. Written by hand because no Debian
// package provides one libm for both the host and arm-none-eabi.
//
// The algorithms and constants are fdlibm 5.3's (s_atan.c, k_sin.c, the
// FreeBSD form of k_cos.c, the medium-size branch of e_rem_pio2.c), under:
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
#include <type_traits>

namespace smc::pmath {

namespace detail {

inline std::uint32_t high_word(double x) { return static_cast<std::uint32_t>(std::bit_cast<std::uint64_t>(x) >> 32); }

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
inline double atan(double x) { return pmath::atan(x); }
inline float sin(float x) { return std::sin(x); }
inline float cos(float x) { return std::cos(x); }
inline float atan(float x) { return std::atan(x); }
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

}  // namespace smc::math
