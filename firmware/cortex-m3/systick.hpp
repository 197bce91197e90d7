// SysTick (ARMv7-M architecture reference, B3.3) as a down-counter on the
// core clock, read around one controller step. In QEMU with -icount shift=N
// every instruction advances virtual time by 2^N ns, and SysTick counts that
// time at the core clock, so ticks are proportional to instructions; the
// firmware calibrates the ratio with a loop of known length (docs/firmware.md).
#pragma once

#include <cstdint>

namespace smc_fw {

struct SysTick {
  static volatile std::uint32_t& csr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000E010u); }
  static volatile std::uint32_t& rvr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000E014u); }
  static volatile std::uint32_t& cvr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000E018u); }
  /// Free-running, 24 bits, core clock, no interrupt.
  static void start() {
    rvr() = 0x00FFFFFFu;
    cvr() = 0u;
    csr() = 0x5u;  // ENABLE | CLKSOURCE (core clock)
  }
  static std::uint32_t now() { return cvr(); }
  /// Ticks from `a` to `b` read later (the counter counts down and wraps at 2^24).
  static std::uint32_t elapsed(std::uint32_t a, std::uint32_t b) { return (a - b) & 0x00FFFFFFu; }
};

/// A loop of exactly 2 instructions per iteration (subs, bne) plus 3, to
/// calibrate ticks per instruction.
inline void known_instructions(std::uint32_t iterations) {
  asm volatile(
      "1: subs %0, %0, #1\n"
      "   bne 1b\n"
      : "+r"(iterations)
      :
      : "cc");
}

}  // namespace smc_fw
