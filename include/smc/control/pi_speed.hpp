// Discrete PI speed controller for a wheel motor, (4.20) discretised as
// fixed in docs/cases.md, wmr-ch4-circle-hw:
//   e_k = w*_k - w_k,  I_k = I_{k-1} + Ts e_k,  u_k = sat(Kp e_k + Ki I_k, +-u_max)
// Anti-windup by conditional integration: I is not updated when the output
// with the updated integral would saturate and e_k pushes further into
// saturation (e_k has the sign of the saturated output).
#pragma once

namespace smc {

/// The PI in the precision Real (double; float in the firmware's float build).
template <class Real>
struct BasicDiscretePI {
  Real Kp = Real(6.96);
  Real Ki = Real(17.94);
  Real Ts = Real(0.01);
  Real u_max = Real(8.7);
  Real I = Real(0);  // integrator state, I_0 = 0

  static Real clamp(Real v, Real lim) { return v > lim ? lim : (v < -lim ? -lim : v); }

  /// One sample: setpoint and measured speed (same units), returns the voltage.
  Real step(Real setpoint, Real measured) {
    const Real e = setpoint - measured;
    const Real I_new = I + Ts * e;
    const Real v = Kp * e + Ki * I_new;
    const bool saturated = v > u_max || v < -u_max;
    const bool pushes_further = (v > Real(0) && e > Real(0)) || (v < Real(0) && e < Real(0));
    if (saturated && pushes_further) return clamp(Kp * e + Ki * I, u_max);  // hold I
    I = I_new;
    return clamp(v, u_max);
  }
  void reset() { I = Real(0); }
  /// The same PI (gains rounded, state included) in another precision.
  template <class To>
  BasicDiscretePI<To> cast() const {
    return {To(Kp), To(Ki), To(Ts), To(u_max), To(I)};
  }
};

using DiscretePI = BasicDiscretePI<double>;

}  // namespace smc
