// Sliding mode control of the double integrator, (3.13)-(3.14):
//   sigma = c x1 + x2,   u = -c x2 - rho sw(sigma)
// with sw = sign (3.44) for the ideal law (3.14) or a boundary layer (3.45).
// Then sigma' = -rho sw(sigma): the eta-reachability condition (3.23) with eta = rho.
#pragma once

#include "smc/control/switching_law.hpp"
#include "smc/core/types.hpp"

namespace smc {

struct DoubleIntegratorSmc {
  double c = 1.0;
  double rho = 1.0;
  SwitchingLaw<1> law{};

  template <class T>
  T sigma(const Vec<T, 2>& x) const {
    return c * x(0) + x(1);  // (3.14)'s switching function
  }
  /// (3.14)
  double control(const Vecd<2>& x) const {
    return -c * x(1) - rho * law(Vecd<1>(sigma(x)))(0);
  }
  /// (3.14) on any scalar (autodiff for the stiff solver's Jacobian).
  template <class T>
  T control(const Vec<T, 2>& x) const {
    return -c * x(1) - rho * law.apply(Vec<T, 1>(sigma(x)))(0);
  }
};

}  // namespace smc
