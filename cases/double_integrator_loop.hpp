// Closed loop of the double integrator (3.13) with the SMC (3.14), put
// together by sim::FeedbackLoop from the plant (model/), the law (control/)
// and the recorded signals.
#pragma once

#include <cmath>
#include <memory>
#include <type_traits>
#include <string>
#include <vector>

#include "smc/control/double_integrator_smc.hpp"
#include "smc/model/control_affine.hpp"
#include "smc/model/double_integrator.hpp"
#include "smc/sim/controller_tape.hpp"
#include "smc/sim/feedback_loop.hpp"
#include "smc/sim/signals.hpp"

namespace smc::cases {

/// The law (3.14) as the loop's controller part; the domain is all of R^2.
struct DoubleIntegratorControl {
  static constexpr bool infallible = true;  // (3.14) has no status of its own
  DoubleIntegratorSmc ctl{};
  double reach_eps = 0.0;  // reaching test |sigma| <= reach_eps
  /// When set (a sampled run with --controller-tape): every sample's (t, x1, x2)
  /// and (u, sigma), as firmware/laws/double_integrator.hpp reads and computes them.
  std::shared_ptr<sim::ControllerTape> tape{};

  template <class S>
  sim::LoopStatus control(double t, const S* x, S* u) const {
    u[0] = ctl.control(Vec<S, 2>(x[0], x[1]));  // (3.14)
    if constexpr (std::is_same_v<S, double>) {
      if (tape) {
        const double in[3] = {t, x[0], x[1]}, out[2] = {u[0], ctl.sigma(Vecd<2>(x[0], x[1]))};
        tape->push(in, out);
      }
    }
    return {};
  }
  bool reached(double, const double* x) const { return std::abs(ctl.sigma(Vecd<2>(x[0], x[1]))) <= reach_eps; }
};

using DoubleIntegratorPlant = ControlAffinePlant<DoubleIntegrator>;

/// trajectory.csv's columns, declared once (sim/signals.hpp): recorded from
/// here and documented from here (double_integrator.cpp: columns_of).
inline const sim::SignalList<DoubleIntegratorPlant, DoubleIntegratorControl>& double_integrator_signals() {
  using Row = sim::SignalRow<DoubleIntegratorPlant, DoubleIntegratorControl>;
  static const sim::SignalList<DoubleIntegratorPlant, DoubleIntegratorControl> s = {
      {"t", "s", "time", [](const Row& r) { return r.t; }},
      {"x1", "1", "position x1 of (3.13)", [](const Row& r) { return r.x[0]; }},
      {"x2", "1", "velocity x2 = x1' of (3.13)", [](const Row& r) { return r.x[1]; }},
      {"u", "1", "control (3.14): -c x2 - rho sign(sigma), or its boundary-layer form", [](const Row& r) { return r.u[0]; }},
      {"sigma", "1", "switching function sigma = c x1 + x2 (3.14)",
       [](const Row& r) { return r.law.ctl.sigma(Vecd<2>(r.x[0], r.x[1])); }},
  };
  return s;
}
/// The loop's Signals part: the declared list, bound when the loop is made.
struct DoubleIntegratorSignals : sim::DeclaredSignals<DoubleIntegratorPlant, DoubleIntegratorControl> {
  DoubleIntegratorSignals() { list = &double_integrator_signals(); }
};

using DoubleIntegratorLoop = sim::FeedbackLoop<DoubleIntegratorPlant, DoubleIntegratorControl, DoubleIntegratorSignals>;

}  // namespace smc::cases
