// Chapter 4 tracking controller of the two-wheeled mobile robot.
//   domain Omega (4.8), sliding function (4.9) for v_r > 0 / (4.18) for v_r < 0,
//   control (4.14) on the error system (4.7).
#pragma once

#include <cmath>

#include "smc/control/sliding_surface_controller.hpp"
#include "smc/core/portable_math.hpp"
#include "smc/core/types.hpp"
#include "smc/model/wmr_error.hpp"

namespace smc {

/// sigma = (c1 th_e + s atan(y_e), x_e), s = +1 (4.9) or -1 (4.18).
struct WmrCh4Sigma {
  double c1 = 0.6;
  double s = 1.0;  // sign of v_r

  template <class T>
  Vec<T, 2> operator()(const Vec<T, 3>& qe) const {
    using math::atan;  // bit-identical on host and firmware (core/portable_math.hpp)
    using R = real_t<T>;  // float in the firmware's float build
    return Vec<T, 2>(R(c1) * qe(2) + R(s) * atan(qe(1)), qe(0));
  }
};

/// Membership of the domain Omega of (4.8).
struct DomainCheck {
  bool inside = true;
  double margin = 0.0;            // > 0 inside
  const char* inequality = "";    // the violated inequality, for diagnostics
};

/// Omega (4.8) for v_r > 0: x_e > -c1 (1 + y_e^2), |th_e| <= pi.
/// For v_r < 0 with (4.18), Lambda = [[0, x_e/(1+y_e^2) - c1], [-1, y_e]] is
/// invertible iff x_e != c1 (1 + y_e^2); the mirrored domain is
/// x_e < c1 (1 + y_e^2) (derived here; the thesis states only the v_r > 0 case).
inline DomainCheck wmr_ch4_domain(const Vecd<3>& qe, double c1, double vr_sign) {
  DomainCheck d;
  const double b = c1 * (1.0 + qe(1) * qe(1));
  if (vr_sign > 0.0) {
    d.margin = qe(0) + b;
    d.inequality = "(4.8) x_e > -c1 (1 + y_e^2)";
  } else {
    d.margin = b - qe(0);
    d.inequality = "(4.8) mirrored for v_r < 0: x_e < c1 (1 + y_e^2)";
  }
  d.inside = d.margin > 0.0;
  if (d.inside && !(std::abs(qe(2)) <= kPi)) {
    d.inside = false;
    d.margin = kPi - std::abs(qe(2));
    d.inequality = "(4.8) |theta_e| <= pi";
  }
  return d;
}

/// The controller (4.14): a SlidingSurfaceController on (4.7) with sigma (4.9)
/// for v_r >= 0 and (4.18) for v_r < 0. Both are configured at construction;
/// a step only chooses between them (it changes nothing: compute is const).
struct WmrCh4Controller {
  using Inner = SlidingSurfaceController<WmrErrorSystem, WmrCh4Sigma>;
  using Result = Inner::Result;

  WmrCh4Controller() { reverse_.sigma.s = -1.0; }
  WmrCh4Controller(double c1, double eta1, double eta2, const SwitchingLaw<2>& law) {
    for (Inner* c : {&forward_, &reverse_}) {
      c->sigma.c1 = c1;
      c->eta = Vecd<2>(eta1, eta2);
      c->law = law;
    }
    forward_.sigma.s = 1.0;
    reverse_.sigma.s = -1.0;
  }

  /// The law for the direction of v_r: sigma (4.9) forward, (4.18) in reverse.
  const Inner& for_direction(double v_r) const { return v_r >= 0.0 ? forward_ : reverse_; }
  /// u = (v, omega) for the error q_e and reference velocities (v_r, omega_r).
  /// On any scalar of q_e (AD for the stiff solver's Jacobian of the loop).
  template <class S>
  GrfControlResult<3, 2, S> compute(double t, const Vec<S, 3>& qe, double v_r, double omega_r) const {
    const WmrErrorSystem sys{v_r, omega_r};
    return for_direction(v_r).template compute<S>(sys, t, qe);
  }
  Result compute(double t, const Vecd<3>& qe, double v_r, double omega_r) const {
    return compute<double>(t, qe, v_r, omega_r);
  }

 private:
  Inner forward_{}, reverse_{};
};

}  // namespace smc
