// The step of a decentralised law on one subsystem's own state (one image per
// subsystem): inputs (t, x_i), outputs (u_i, sigma_i), the tape a sampled
// host run records for subsystem i. The law header, included by smc_case.hpp
// before this file, defines in namespace smc_case
//   kLaw, kNx, kNu and make_law()  (control(t, LocalState<kNx, Real>) -> Vec<Real, kNu>,
//                                   sigma(Vecd<kNx>) -> Vecd<kNu>)
// from the case's constants: the code the host simulated, in Real.
#pragma once

#include <cmath>

#include "smc/core/types.hpp"
#include "smc/model/interconnected.hpp"

namespace smc_fw {

template <class Real>
struct Law {
  static constexpr int nx = smc_case::kNx, nu = smc_case::kNu;
  static constexpr const char* kName = smc_case::kLaw;
  static constexpr int kIn = 1 + nx;   // t, x_i
  static constexpr int kOut = 2 * nu;  // u_i, sigma_i

  decltype(smc_case::make_law()) law = smc_case::make_law();

  /// One sample; false when u_i is not finite.
  bool step(const Real* in, Real* out) {
    Real x[nx];
    smc::Vecd<nx> xd;
    for (int k = 0; k < nx; ++k) {
      x[k] = in[1 + k];
      xd(k) = static_cast<double>(in[1 + k]);
    }
    const smc::GlobalStateView<nx, Real> X(x, 1);  // this subsystem's own state only
    const smc::Vec<Real, nu> u = law.control(static_cast<double>(in[0]), X.local(0));
    const smc::Vecd<nu> s = law.sigma(xd);
    bool ok = true;
    for (int k = 0; k < nu; ++k) {
      out[k] = u(k);
      out[nu + k] = static_cast<Real>(s(k));
      ok = ok && std::isfinite(static_cast<double>(out[k]));
    }
    return ok;
  }
};

}  // namespace smc_fw
