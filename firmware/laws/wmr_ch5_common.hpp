// What the chapter-5 robot's firmware laws share (laws/wmr_ch5_grf.hpp, the
// GRF SMC (5.27); laws/wmr_ch5_sta.hpp, super-twisting): the controller type
// with sigma (5.45) and the bound delta (5.43) from smc_case.hpp, and the
// sample's inputs and outputs.
//   inputs:  t (s), q = (x, y, theta), q_r the same, v_r (m/s), omega_r (rad/s)
//            of the reference (5.34);
//   outputs: (v, omega), sigma of (5.45).
#pragma once

#include "smc/control/grf_smc.hpp"
#include "smc/model/wmr_grf.hpp"

namespace smc_fw::wmr_ch5 {

inline constexpr int kIn = 9, kOut = 4;

using Controller = smc::GrfSmc<smc::WmrGrfErrorSystem, smc::WmrGrfSigma, smc::WmrGrfDelta, smc::WmrGrfMu>;

/// The surface (5.45) and the bound (5.43) of the case.
inline Controller surface() {
  namespace P = smc_case;
  Controller c;
  c.sigma = smc::WmrGrfSigma{P::k1, P::k2, P::c};
  c.delta = smc::WmrGrfDelta{P::alpha};
  return c;
}

template <class Real>
struct Sample {
  Real t;
  smc::Vec<Real, 3> x;             // (5.35)
  smc::WmrGrfErrorSystem model;    // (5.36) at t
};
template <class Real>
Sample<Real> read(const Real* in) {
  using V3 = smc::Vec<Real, 3>;
  return {in[0], smc::grf_coordinates(V3(in[1], in[2], in[3]), V3(in[4], in[5], in[6])), smc::WmrGrfErrorSystem{in[7], in[8]}};
}
/// u (0 when the law refused) and sigma; false when Gamma_G (5.12) is
/// singular or u is not finite.
template <class Real, class Result>
bool write(const Result& r, Real* out) {
  const bool ok = r.status == smc::ControlStatus::Ok;
  out[0] = ok ? r.u(0) : Real(0);
  out[1] = ok ? r.u(1) : Real(0);
  out[2] = r.sigma(0);
  out[3] = r.sigma(1);
  return ok;
}

}  // namespace smc_fw::wmr_ch5
