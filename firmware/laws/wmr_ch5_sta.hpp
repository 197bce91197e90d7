// The chapter-5 robot under the super-twisting algorithm (docs/super-twisting.md):
// the coordinates (5.35), error system (5.36) and sigma (5.45) of section 5.5,
// the known part of sigma' cancelled, u = Gamma_G^{-1}(w - Gamma_F), and per
// channel w = -k1 |sigma|^(1/2) sign(sigma) + v, v' = -k2 sign(sigma) (ST),
// v advanced once per sample. smc::GrfSmc::compute_given and
// smc::SuperTwisting (the code the host's simulation runs) with the case's
// parameters from smc_case.hpp, in the precision Real (double or float).
#pragma once

#include "smc/control/grf_smc.hpp"
#include "smc/control/super_twisting.hpp"
#include "smc/model/wmr_grf.hpp"

namespace smc_fw {

template <class Real>
struct Law {
  static constexpr const char* kName = "wmr-ch5-sta";
  /// Inputs at a sample: t (s), q = (x, y, theta), q_r the same, v_r (m/s),
  /// omega_r (rad/s) of the reference (5.34).
  static constexpr int kIn = 9;
  /// Outputs: (v, omega), sigma of (5.45).
  static constexpr int kOut = 4;

  using Controller = smc::GrfSmc<smc::WmrGrfErrorSystem, smc::WmrGrfSigma, smc::WmrGrfDelta, smc::WmrGrfMu>;
  Controller ctl = make();
  smc::SuperTwisting<2> sta = make_sta();
  smc::Vec<Real, 2> v = smc::Vec<Real, 2>::Zero();  // the integrator of (ST): the law's memory

  static Controller make() {
    namespace P = smc_case;
    Controller c;
    c.sigma = smc::WmrGrfSigma{P::k1, P::k2, P::c};
    c.delta = smc::WmrGrfDelta{P::alpha};
    return c;
  }
  static smc::SuperTwisting<2> make_sta() {
    smc::SuperTwisting<2> s;
    s.k1 = smc::Vecd<2>::Constant(smc_case::sta_k1);
    s.k2 = smc::Vecd<2>::Constant(smc_case::sta_k2);
    return s;
  }

  /// One sample; false when Gamma_G (5.12) is singular or u is not finite
  /// (then u = 0).
  bool step(const Real* in, Real* out) {
    using V3 = smc::Vec<Real, 3>;
    const V3 x = smc::grf_coordinates(V3(in[1], in[2], in[3]), V3(in[4], in[5], in[6]));  // (5.35)
    const smc::WmrGrfErrorSystem model{in[7], in[8]};                                       // (5.36) at t
    const auto r = ctl.template compute_given<Real>(model, in[0], x, [this](const smc::Vec<Real, 2>& sigma) {
      return sta.template step<Real>(sigma, static_cast<Real>(smc_case::Ts), v);  // (ST)
    });
    const bool ok = r.status == smc::ControlStatus::Ok;
    out[0] = ok ? r.u(0) : Real(0);
    out[1] = ok ? r.u(1) : Real(0);
    out[2] = r.sigma(0);
    out[3] = r.sigma(1);
    return ok;
  }
};

}  // namespace smc_fw
