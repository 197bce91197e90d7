// Where the firmware meets its board. Two implementations:
//   hooks_replay.cpp  QEMU: the inputs come from a host run's controller tape
//                     (semihosting), the outputs go to a file the host compares
//                     (this is what CTest runs);
//   hooks_board.cpp   a real board (an Arduino Due): fill in the sensor reads
//                     and the actuator writes (README, "On an Arduino Due").
#pragma once

#include <cstddef>
#include <cstdint>

#include "smc_case.hpp"

#ifndef SMC_REAL
#define SMC_REAL double
#endif

namespace smc_fw {

/// Once, before the first sample; false stops the firmware (exit 1).
bool hook_init(const char* law, int n_in, int n_out, std::size_t real_bytes);
/// Block until the next sample and fill the law's inputs (Law<Real>::kIn
/// values, in the order the law documents); false ends the loop.
bool hook_inputs(SMC_REAL* in);
/// The law's outputs at this sample; ok is false when the law refused (a
/// singular Lambda/Gamma_G, a non-finite u: the outputs are then 0);
/// step_ticks: SysTick ticks the step took.
void hook_outputs(const SMC_REAL* out, bool ok, std::uint32_t step_ticks);
/// After the loop: the exit status (0 ok).
int hook_finish();

}  // namespace smc_fw
