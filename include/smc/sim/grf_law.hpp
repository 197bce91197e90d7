// The GRF SMC (5.27) as the controller part of sim::FeedbackLoop: the law's
// status mapped to the engine's stop reasons once, for every case that uses
// GrfSmc on its state directly.
#pragma once

#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "smc/control/grf_smc.hpp"
#include "smc/sim/controller_tape.hpp"
#include "smc/sim/simulate.hpp"

namespace smc::sim {

/// A law's status as the engine's stop reason, written once for every law
/// that reports a ControlStatus and its rcond (GrfSmc's result, the ch4
/// drive step): a singular input matrix, or a non-finite control. The texts
/// (string literals: LoopStatus keeps the pointer) name the matrix and the
/// law; the defaults are (5.27)'s.
template <class R>
LoopStatus control_status(const R& r, const char* singular = "Gamma_G of (5.12) is singular (Assumption 5.2)",
                          const char* non_finite = "control (5.27) is not finite") {
  if (r.status == ControlStatus::SingularLambda) return {StopReason::SingularControl, singular, r.lambda_rcond};
  if (r.status == ControlStatus::NonFinite) return {StopReason::NonFinite, non_finite, 0.0};
  return {};
}
/// (5.27)'s status as the engine's: a singular Gamma_G (Assumption 5.2), or a
/// non-finite control.
template <int NX, int NU, class S>
LoopStatus grf_status(const GrfControlResult<NX, NU, S>& r) {
  return control_status(r);
}

/// The loop's state is the law's x (the default coordinates), on any scalar.
template <int NX>
struct StateIsX {
  template <class S>
  Vec<S, NX> operator()(const S* s) const {
    return Eigen::Map<const Vec<S, NX>>(s);
  }
};

/// `Smc` a GrfSmc<Model, ...>. `ModelAt` is the model, or a callable t ->
/// model for a time-varying one (a reference's v_r(t), omega_r(t));
/// `Coordinates` maps the loop's state to the law's x (the tracking error of
/// a robot and its reference, say), templated on the scalar like the law, so
/// the loop's Jacobian (the stiff solver) differentiates through both. Where
/// the law fails, the plant receives u = 0 and the loop stops with the status.
template <class Smc, class ModelAt, class Coordinates = StateIsX<Smc::nx>>
struct GrfLaw {
  static constexpr int nx = Smc::nx, nu = Smc::nu;
  Smc ctl{};
  ModelAt model{};
  double reach_eps = 0.01;  // the reaching test ||sigma|| <= reach_eps
  Coordinates coordinates{};

  decltype(auto) model_at(double t) const {
    if constexpr (std::is_invocable_v<const ModelAt&, double>)
      return model(t);
    else
      return (model);
  }
  template <class S>
  Vec<S, nx> x_of(const S* s) const {
    return coordinates(s);
  }
  /// When set (a sampled run with --controller-tape): every sample's inputs
  /// (t, x) and outputs (u, sigma), as firmware/laws/grf_state.hpp reads and
  /// computes them, so the exported firmware can replay the run.
  std::shared_ptr<ControllerTape> tape{};

  template <class S>
  LoopStatus control(double t, const S* s, S* u) const {
    const auto r = ctl.template compute<S>(model_at(t), t, x_of(s));  // (5.27)
    const bool ok = r.status == ControlStatus::Ok;
    for (int k = 0; k < nu; ++k) u[k] = ok ? r.u(k) : S(0.0);
    if constexpr (std::is_same_v<S, double>) {
      if (tape) {
        double in[1 + nx], out[2 * nu];
        in[0] = t;
        const Vecd<nx> x = x_of(s);
        for (int k = 0; k < nx; ++k) in[1 + k] = x(k);
        for (int k = 0; k < nu; ++k) {
          out[k] = u[k];
          out[nu + k] = r.sigma(k);
        }
        tape->push(in, out);
      }
    }
    return grf_status(r);
  }
  bool reached(double, const double* s) const { return Vecd<nu>(ctl.sigma(x_of(s))).norm() <= reach_eps; }
};

}  // namespace smc::sim
