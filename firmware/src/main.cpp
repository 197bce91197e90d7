// The firmware's main loop: at every sample, read what the controller needs
// (the hooks), run the case's law (smc_case.hpp: its parameters and the law
// of its system, from the same headers the host simulates with), hand the
// outputs to the hooks. SMC_REAL is the precision: double or float.
// The step is timed with SysTick (systick.hpp); on QEMU with -icount that
// counts instructions (docs/firmware.md).
#include <cstdint>

#include "hooks.hpp"
#include "smc_case.hpp"
#include "systick.hpp"

#ifndef SMC_REAL
#define SMC_REAL double
#endif

#ifndef SMC_SUBSYSTEM
#define SMC_SUBSYSTEM 0
#endif
static_assert(SMC_SUBSYSTEM == 0 || smc_case::kSubsystems > 0,
              "SMC_SUBSYSTEM is for a decentralised law (one image per subsystem); this law has one image: "
              "configure without -DSMC_SUBSYSTEM");

namespace {
smc_fw::Law<SMC_REAL> g_law;  // static storage: no heap, nothing on the stack but the step's own frame
}

int main() {
  using L = smc_fw::Law<SMC_REAL>;
  smc_fw::SysTick::start();
  if (!smc_fw::hook_init(L::kName, L::kIn, L::kOut, sizeof(SMC_REAL))) return 1;
  SMC_REAL in[L::kIn];
  SMC_REAL out[L::kOut];
  while (smc_fw::hook_inputs(in)) {
    const std::uint32_t t0 = smc_fw::SysTick::now();
    const bool ok = g_law.step(in, out);
    const std::uint32_t t1 = smc_fw::SysTick::now();
    smc_fw::hook_outputs(out, ok, smc_fw::SysTick::elapsed(t0, t1));
  }
  return smc_fw::hook_finish();
}
