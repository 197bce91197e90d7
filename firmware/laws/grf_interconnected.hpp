// The decentralised law (7.31) of one subsystem of section 7.4 (the system
// grf-interconnected, cases/grf_interconnected.cpp): the GRF SMC (5.27) on
// X_i alone, built by control/grf_interconnected_law.hpp from the case's
// values in smc_case.hpp, as the host simulated it. One image per subsystem:
// build with -DSMC_SUBSYSTEM=i (1..kSubsystems); it reads (t, X_i) and writes
// (U_i, sigma_i); firmware/laws/grf_state.hpp runs the step.
#pragma once

#include "laws/subsystem.hpp"
#include "smc/control/grf_interconnected_law.hpp"

namespace smc_case {

inline constexpr const char* kLaw = "ch7-grf-s" SMC_LAW_STR(SMC_SUBSYSTEM);

inline smc::GrfSubsystem7 make_model() { return smc::GrfInterconnected3{}.subsystem(kSubsystem); }

inline smc::GrfInterconnectedSmc make_controller() {
  return smc::grf_interconnected_law(smc::GrfInterconnected3{}, kSubsystem, beta, c, zeta, epsilon, eps);
}

}  // namespace smc_case
