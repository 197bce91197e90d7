// The trailer the QEMU hooks (hooks_replay.cpp, hooks_pil.cpp) write after the
// last sample: "SMCEND01", then uint32 records, failures, calibration
// iterations, their ticks (small), their ticks (large), an empty step's
// ticks, stack bytes used, 0. The SysTick calibration runs two loops of known
// length; their difference removes the call and the two reads
// (tools/compare_tape.py and apps/smc/pil.cpp turn ticks into instructions).
#pragma once

#include <cstdint>
#include <cstring>

#include "semihosting.hpp"
#include "systick.hpp"

extern "C" std::uint32_t smc_fw_stack_low_water();
extern "C" std::uint32_t _estack;

namespace smc_fw {

/// Calibrates SysTick, measures the stack's high-water mark and writes the
/// trailer to fd; false when the write failed.
inline bool write_trailer(int fd, std::uint32_t records, std::uint32_t failures) {
  constexpr std::uint32_t n_small = 1000, n_large = 101000;
  std::uint32_t a = SysTick::now();
  known_instructions(n_small);
  const std::uint32_t small = SysTick::elapsed(a, SysTick::now());
  a = SysTick::now();
  known_instructions(n_large);
  const std::uint32_t large = SysTick::elapsed(a, SysTick::now());
  a = SysTick::now();
  const std::uint32_t empty = SysTick::elapsed(a, SysTick::now());
  const std::uint32_t stack = reinterpret_cast<std::uint32_t>(&_estack) - smc_fw_stack_low_water();
  char tr[8 + 4 * 8] = "SMCEND01";
  const std::uint32_t v[8] = {records, failures, n_large - n_small, small, large, empty, stack, 0};
  std::memcpy(tr + 8, v, sizeof v);
  return sh_write(fd, tr, sizeof tr);
}

}  // namespace smc_fw
