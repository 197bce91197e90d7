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

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace smc
