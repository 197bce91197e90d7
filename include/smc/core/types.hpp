// Fixed-size linear-algebra aliases used by every layer.
// core/ builds for bare metal: no heap, no exceptions, no I/O.
#pragma once

#include <Eigen/Core>

namespace smc {

template <class T, int N>
using Vec = Eigen::Matrix<T, N, 1>;

template <class T, int R, int C>
using Mat = Eigen::Matrix<T, R, C>;

template <int N>
using Vecd = Vec<double, N>;

template <int R, int C>
using Matd = Mat<double, R, C>;

/// The value of a double or of a (nested) AD scalar (anything with .value()),
/// without naming Eigen's AD type: the innermost value.
inline double value_of_scalar(double x) { return x; }
template <class T>
double value_of_scalar(const T& x) {
  return value_of_scalar(x.value());
}

/// The plain floating-point type a scalar computes in: float for float;
/// double for double and for the AD scalars (their values are doubles).
/// Parameters are stored as double and rounded to real_t<T> where a law
/// uses them, so a controller instantiated on float computes in float (the
/// firmware's float build), and on double or AD exactly as before.
template <class T>
struct real_of {
  using type = double;
};
template <>
struct real_of<float> {
  using type = float;
};
template <class T>
using real_t = typename real_of<T>::type;

inline constexpr double kPi = 3.14159265358979323846;

/// x * x, on any scalar. Model code writes square(x) for a square so that on
/// the interval scalar (core/interval.hpp, its own overload) the result is
/// never below 0; on double, float and autodiff it is the same x * x.
template <class T>
constexpr T square(const T& x) {
  return x * x;
}

}  // namespace smc
