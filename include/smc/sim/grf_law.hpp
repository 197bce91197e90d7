// The GRF SMC (5.27) as the controller part of sim::FeedbackLoop: the law's
// status mapped to the engine's stop reasons once, for every case that uses
// GrfSmc on its state directly.
#pragma once

#include <Eigen/Core>

#include "smc/control/grf_smc.hpp"
#include "smc/sim/simulate.hpp"

namespace smc::sim {

/// (5.27)'s status as the engine's: a singular Gamma_G (Assumption 5.2), or a
/// non-finite control.
template <int NX, int NU>
LoopStatus grf_status(const GrfControlResult<NX, NU>& r) {
  if (r.status == ControlStatus::SingularLambda)
    return {StopReason::SingularControl, "Gamma_G of (5.12) is singular (Assumption 5.2)", r.lambda_rcond};
  if (r.status == ControlStatus::NonFinite) return {StopReason::NonFinite, "control (5.27) is not finite", 0.0};
  return {};
}

/// `Smc` a GrfSmc<Model, ...>; the model is time-invariant (the law is
/// evaluated on `model` at every t). Where the law fails, the plant receives
/// u = 0 and the loop stops with the status.
template <class Smc, class Model>
struct GrfLaw {
  static constexpr int nx = Smc::nx, nu = Smc::nu;
  Smc ctl{};
  Model model{};
  double reach_eps = 0.01;  // the reaching test ||sigma|| <= reach_eps

  static Vecd<nx> vec(const double* x) { return Eigen::Map<const Vecd<nx>>(x); }
  LoopStatus control(double t, const double* x, double* u) const {
    const auto r = ctl.compute(model, t, vec(x));  // (5.27)
    const bool ok = r.status == ControlStatus::Ok;
    for (int k = 0; k < nu; ++k) u[k] = ok ? r.u(k) : 0.0;
    return grf_status(r);
  }
  bool reached(double, const double* x) const { return Vecd<nu>(ctl.sigma(vec(x))).norm() <= reach_eps; }
};

}  // namespace smc::sim
