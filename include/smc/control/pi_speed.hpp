// Discrete PI speed controller for a wheel motor, (4.20) discretised as
// fixed in spec/cases.md section 2:
//   e_k = w*_k - w_k,  I_k = I_{k-1} + Ts e_k,  u_k = sat(Kp e_k + Ki I_k, +-u_max)
// Anti-windup by conditional integration: I is not updated when the output
// with the updated integral would saturate and e_k pushes further into
// saturation (e_k has the sign of the saturated output).
#pragma once

namespace smc {

struct DiscretePI {
  double Kp = 6.96;
  double Ki = 17.94;
  double Ts = 0.01;
  double u_max = 8.7;
  double I = 0.0;  // integrator state, I_0 = 0

  static double clamp(double v, double lim) { return v > lim ? lim : (v < -lim ? -lim : v); }

  /// One sample: setpoint and measured speed (same units), returns the voltage.
  double step(double setpoint, double measured) {
    const double e = setpoint - measured;
    const double I_new = I + Ts * e;
    const double v = Kp * e + Ki * I_new;
    const bool saturated = v > u_max || v < -u_max;
    const bool pushes_further = (v > 0.0 && e > 0.0) || (v < 0.0 && e < 0.0);
    if (saturated && pushes_further) return clamp(Kp * e + Ki * I, u_max);  // hold I
    I = I_new;
    return clamp(v, u_max);
  }
  void reset() { I = 0.0; }
};

}  // namespace smc
