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

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace smc
