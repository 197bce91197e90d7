// The chapter-5 GRF SMC (5.27) of the robot, section 5.5: coordinates (5.35),
// error system (5.36), sigma (5.45), bounds (5.43)-(5.44), as the exported
// project runs it: smc::GrfSmc (include/smc/control/grf_smc.hpp, the code the
// host's simulation runs) with the case's parameters from smc_case.hpp, in the
// precision Real (double or float). Inputs and outputs: laws/wmr_ch5_common.hpp.
#pragma once

#include "laws/wmr_ch5_common.hpp"

namespace smc_fw {

template <class Real>
struct Law {
  static constexpr const char* kName = "wmr-ch5-grf";
  static constexpr int kIn = wmr_ch5::kIn, kOut = wmr_ch5::kOut;

  wmr_ch5::Controller ctl = make();

  static wmr_ch5::Controller make() {
    namespace P = smc_case;
    wmr_ch5::Controller c = wmr_ch5::surface();
    c.eta = smc::Vecd<2>::Constant(P::eta);
    c.law.kind = P::kSwitching;
    c.law.eps = smc::Vecd<2>::Constant(P::eps);
    return c;
  }

  /// One sample; false when Gamma_G (5.12) is singular or u is not finite
  /// (then u = 0).
  bool step(const Real* in, Real* out) {
    const auto s = wmr_ch5::read(in);
    return wmr_ch5::write(ctl.template compute<Real>(s.model, s.t, s.x), out);  // (5.27)
  }
};

}  // namespace smc_fw
