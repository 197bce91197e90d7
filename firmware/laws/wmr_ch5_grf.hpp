// The chapter-5 GRF SMC (5.27) of the robot, section 5.5: coordinates (5.35),
// error system (5.36), sigma (5.45), bounds (5.43)-(5.44), as the exported
// project runs it: smc::GrfSmc (include/smc/control/grf_smc.hpp, the code the
// host's simulation runs) with the case's parameters from smc_case.hpp, in the
// precision Real (double or float).
#pragma once

#include "smc/control/grf_smc.hpp"
#include "smc/model/wmr_grf.hpp"

namespace smc_fw {

template <class Real>
struct Law {
  static constexpr const char* kName = "wmr-ch5-grf";
  /// Inputs at a sample: t (s), q = (x, y, theta), q_r the same, v_r (m/s),
  /// omega_r (rad/s) of the reference (5.34).
  static constexpr int kIn = 9;
  /// Outputs: (v, omega) of (5.27), sigma of (5.45).
  static constexpr int kOut = 4;

  using Controller = smc::GrfSmc<smc::WmrGrfErrorSystem, smc::WmrGrfSigma, smc::WmrGrfDelta, smc::WmrGrfMu>;
  Controller ctl = make();

  static Controller make() {
    namespace P = smc_case;
    Controller c;
    c.sigma = smc::WmrGrfSigma{P::k1, P::k2, P::c};
    c.delta = smc::WmrGrfDelta{P::alpha};
    c.eta = smc::Vecd<2>::Constant(P::eta);
    c.law.kind = P::kSwitching;
    c.law.eps = smc::Vecd<2>::Constant(P::eps);
    return c;
  }

  /// One sample; false when Gamma_G (5.12) is singular or u is not finite
  /// (then u = 0).
  bool step(const Real* in, Real* out) {
    using V3 = smc::Vec<Real, 3>;
    const V3 x = smc::grf_coordinates(V3(in[1], in[2], in[3]), V3(in[4], in[5], in[6]));  // (5.35)
    const smc::WmrGrfErrorSystem model{in[7], in[8]};                                       // (5.36) at t
    const auto r = ctl.template compute<Real>(model, in[0], x);                              // (5.27)
    const bool ok = r.status == smc::ControlStatus::Ok;
    out[0] = ok ? r.u(0) : Real(0);
    out[1] = ok ? r.u(1) : Real(0);
    out[2] = r.sigma(0);
    out[3] = r.sigma(1);
    return ok;
  }
};

}  // namespace smc_fw
