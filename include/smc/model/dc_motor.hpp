// First-order DC motor model (4.19): w_m' = -a w_m + b u_m.
// Thesis values a = 15.385 1/s, b = 3.846 (rev/s)/(V s); w_m in rev/s
// (errata: Table 4.1's speed column is rev/s; DC gain b/a = 0.25 rev/s per V).
#pragma once

namespace smc {

struct DcMotor {
  double a = 15.385;
  double b = 3.846;

  /// (4.19)
  double derivative(double w_m, double u_m) const { return derivative<double>(w_m, u_m); }
  /// The same on any scalar (AD for the stiff solver's Jacobian).
  template <class T>
  T derivative(const T& w_m, const T& u_m) const {
    return -a * w_m + b * u_m;
  }
  /// Steady-state speed for a constant voltage.
  double dc_gain() const { return b / a; }
};

}  // namespace smc
