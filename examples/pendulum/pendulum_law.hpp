// The pendulum's GRF SMC (5.27) for the firmware `smc export` writes: the
// model, sigma and bounds of pendulum_model.hpp with the scenario's values,
// which smc_case.hpp defines (generated, before this file); the generic step
// laws/grf_state.hpp runs it on (t, theta, omega). Bare metal: no heap, no
// exceptions, no I/O.
#pragma once

#include "smc/control/grf_smc.hpp"
#include "pendulum_model.hpp"

namespace smc_case {

inline constexpr const char* kLaw = "pendulum-grf";  // the tape's law name

inline pendulum::Pendulum make_model() { return pendulum::Pendulum{g, l, m, b0}; }

inline smc::GrfSmc<pendulum::Pendulum, pendulum::Sigma, pendulum::NoMismatch, pendulum::Mu> make_controller() {
  smc::GrfSmc<pendulum::Pendulum, pendulum::Sigma, pendulum::NoMismatch, pendulum::Mu> c;
  c.sigma.pole = pole;
  c.eta = smc::Vecd<1>(eta);
  c.law.kind = kSwitching;
  c.law.eps = smc::Vecd<1>(eps);
  c.mu = pendulum::Mu{db, D};
  return c;
}

}  // namespace smc_case
