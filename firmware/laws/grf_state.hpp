// The GRF SMC (5.27) of a system whose law reads its state x itself (the
// host's sim::GrfLaw on the state): inputs (t, x), outputs (u, sigma), the
// tape a sampled host run records. The system's law header, included by
// smc_case.hpp before this file, defines in namespace smc_case
//   kLaw, make_model() and make_controller()   (a smc::GrfSmc<...>)
// from the case's constants: the code the host simulated, in Real.
#pragma once

#include "smc/control/grf_smc.hpp"

namespace smc_fw {

template <class Real>
struct Law {
  using Controller = decltype(smc_case::make_controller());
  using Model = decltype(smc_case::make_model());
  static constexpr int nx = Controller::nx, nu = Controller::nu;
  static constexpr const char* kName = smc_case::kLaw;
  static constexpr int kIn = 1 + nx;   // t, x
  static constexpr int kOut = 2 * nu;  // u of (5.27), sigma (5.9)

  Controller ctl = smc_case::make_controller();
  Model model = smc_case::make_model();

  /// One sample; false when Gamma_G (5.12) is singular or u is not finite (then u = 0).
  bool step(const Real* in, Real* out) {
    smc::Vec<Real, nx> x;
    for (int k = 0; k < nx; ++k) x(k) = in[1 + k];
    const auto r = ctl.template compute<Real>(model, static_cast<double>(in[0]), x);  // (5.27)
    const bool ok = r.status == smc::ControlStatus::Ok;
    for (int k = 0; k < nu; ++k) {
      out[k] = ok ? r.u(k) : Real(0);
      out[nu + k] = r.sigma(k);
    }
    return ok;
  }
};

}  // namespace smc_fw
