// The double integrator's SMC (3.14) (cases/double_integrator.cpp):
//   sigma = c x1 + x2,   u = -c x2 - rho sw(sigma)   (sw: sign (3.44) or a boundary layer (3.45))
// inputs (t, x1, x2), outputs (u, sigma): the tape a sampled host run records.
// The same smc::DoubleIntegratorSmc the host simulated, with the case's values
// from smc_case.hpp.
#pragma once

#include "smc/control/double_integrator_smc.hpp"

namespace smc_fw {

template <class Real>
struct Law {
  static constexpr const char* kName = "double-integrator-smc";
  static constexpr int kIn = 3;   // t, x1, x2
  static constexpr int kOut = 2;  // u (3.14), sigma

  smc::DoubleIntegratorSmc ctl = [] {
    smc::DoubleIntegratorSmc c;
    c.c = smc_case::c;
    c.rho = smc_case::rho;
    c.law.kind = smc_case::kSwitching;
    c.law.eps(0) = smc_case::eps;
    return c;
  }();

  /// One sample; (3.14) has no failure of its own.
  bool step(const Real* in, Real* out) {
    const smc::Vec<Real, 2> x(in[1], in[2]);
    out[0] = static_cast<Real>(ctl.control(x));  // (3.14)
    out[1] = static_cast<Real>(ctl.sigma(x));
    return true;
  }
};

}  // namespace smc_fw
