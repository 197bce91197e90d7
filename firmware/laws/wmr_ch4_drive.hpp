// The chapter-4 firmware step of section 4.4.1 as the exported project runs
// it: SMC (4.14) -> wheel set-points, inverse (4.3) -> set-point limit -> PI
// (4.20), smc::BasicWmrCh4Drive (include/smc/control/wmr_ch4_drive.hpp, the
// code the host's simulation runs), built from the case's parameters in
// smc_case.hpp, in the precision Real (double or float).
#pragma once

#include "smc/control/wmr_ch4_drive.hpp"

namespace smc_fw {

template <class Real>
struct Law {
  static constexpr const char* kName = "wmr-ch4-drive";
  /// Inputs at a sample: t (s), q = (x, y, theta) (m, m, rad), q_r the same,
  /// v_r (m/s), omega_r (rad/s), measured motor speeds w_R, w_L (rev/s).
  static constexpr int kIn = 11;
  /// Outputs: voltages u_R, u_L (V), (v, omega) of (4.14), limited wheel
  /// set-points (rev/s), sigma of (4.9)/(4.18).
  static constexpr int kOut = 8;

  smc::BasicWmrCh4Drive<Real> fw = make();

  static smc::BasicWmrCh4Drive<Real> make() {
    namespace P = smc_case;
    smc::SwitchingLaw<2> law;
    law.kind = P::kSwitching;
    law.eps = smc::Vecd<2>(P::delta1, P::delta2);
    smc::WmrCh4Drive d;  // configured in double as the host does, then rounded to Real
    d.smc = smc::WmrCh4Controller(P::c1, P::eta1, P::eta2, law);
    d.drive = smc::DifferentialDrive{P::r, P::R};
    d.limit = smc::SetpointLimit{P::kSetpointLimit, P::w_max};
    d.pi_R = smc::DiscretePI{P::Kp, P::Ki, P::Ts, P::u_max, 0.0};
    d.pi_L = d.pi_R;
    return d.template cast<Real>();
  }

  /// One sample; false when Lambda of (4.14) is singular or u is not finite
  /// (then the voltages are 0).
  bool step(const Real* in, Real* out) {
    using V3 = smc::Vec<Real, 3>;
    const auto o = fw.step(in[0], V3(in[1], in[2], in[3]), V3(in[4], in[5], in[6]), in[7], in[8], in[9], in[10]);
    const Real vals[kOut] = {o.volts(0), o.volts(1), o.u_cmd(0), o.u_cmd(1),
                             o.w_set(0), o.w_set(1), o.sigma(0), o.sigma(1)};
    for (int k = 0; k < kOut; ++k) out[k] = vals[k];
    return o.status == smc::ControlStatus::Ok;
  }
};

}  // namespace smc_fw
