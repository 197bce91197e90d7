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

struct DoubleIntegratorSignals {
  std::vector<std::string> columns() const { return {"t", "x1", "x2", "u", "sigma"}; }
  template <class Plant>
  void record(const Plant&, const DoubleIntegratorControl& c, double t, const double* x, const double* u,
              double* row) const {
    row[0] = t;
    row[1] = x[0];
    row[2] = x[1];
    row[3] = u[0];
    row[4] = c.ctl.sigma(Vecd<2>(x[0], x[1]));
  }
};

using DoubleIntegratorLoop =
    sim::FeedbackLoop<ControlAffinePlant<DoubleIntegrator>, DoubleIntegratorControl, DoubleIntegratorSignals>;

}  // namespace smc::cases
