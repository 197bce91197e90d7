// The chapter-5 robot under the super-twisting algorithm (docs/super-twisting.md):
// the coordinates (5.35), error system (5.36) and sigma (5.45) of section 5.5,
// the known part of sigma' cancelled, u = Gamma_G^{-1}(w - Gamma_F), and per
// channel w = -k1 |sigma|^(1/2) sign(sigma) + v, v' = -k2 sign(sigma) (ST),
// v advanced once per sample. smc::GrfSmc::compute_given and
// smc::SuperTwisting (the code the host's simulation runs) with the case's
// parameters from smc_case.hpp, in the precision Real (double or float).
// Inputs and outputs: laws/wmr_ch5_common.hpp.
#pragma once

#include "laws/wmr_ch5_common.hpp"
#include "smc/control/super_twisting.hpp"

namespace smc_fw {

template <class Real>
struct Law {
  static constexpr const char* kName = "wmr-ch5-sta";
  static constexpr int kIn = wmr_ch5::kIn, kOut = wmr_ch5::kOut;

  wmr_ch5::Controller ctl = wmr_ch5::surface();
  smc::SuperTwisting<2> sta = make_sta();
  smc::Vec<Real, 2> v = smc::Vec<Real, 2>::Zero();  // the integrator of (ST): the law's memory

  static smc::SuperTwisting<2> make_sta() {
    smc::SuperTwisting<2> s;
    s.k1 = smc::Vecd<2>::Constant(smc_case::sta_k1);
    s.k2 = smc::Vecd<2>::Constant(smc_case::sta_k2);
    return s;
  }

  /// One sample; false when Gamma_G (5.12) is singular or u is not finite
  /// (then u = 0).
  bool step(const Real* in, Real* out) {
    const auto s = wmr_ch5::read(in);
    const auto r = ctl.template compute_given<Real>(s.model, s.t, s.x, [this](const smc::Vec<Real, 2>& sigma) {
      return sta.template step<Real>(sigma, static_cast<Real>(smc_case::Ts), v);  // (ST)
    });
    return wmr_ch5::write(r, out);
  }
};

}  // namespace smc_fw
