// Reset and vector table of a Cortex-M3 (ARMv7-M): the initial stack
// pointer and the handlers; the reset handler copies .data from flash,
// clears .bss, paints the free stack (for the high-water mark), runs the
// static constructors and calls main. A fault ends the emulation with exit 1.
#include <cstdint>

#include "semihosting.hpp"

extern "C" {
extern std::uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
int main();

constexpr std::uint32_t kStackPaint = 0xA5A5A5A5u;

/// Lowest stack address written since reset (the stack grows down from
/// _estack): the measured stack high-water mark is _estack - this.
std::uint32_t smc_fw_stack_low_water() {
  const std::uint32_t* p = &_ebss;
  while (p < &_estack && *p == kStackPaint) ++p;
  return reinterpret_cast<std::uint32_t>(p);
}

[[noreturn]] void Reset_Handler() {
  for (std::uint32_t *src = &_sidata, *dst = &_sdata; dst < &_edata;) *dst++ = *src++;
  for (std::uint32_t* dst = &_sbss; dst < &_ebss;) *dst++ = 0u;
  {
    std::uint32_t* sp;
    asm volatile("mov %0, sp" : "=r"(sp));
    for (std::uint32_t* p = &_ebss; p < sp - 16; ++p) *p = kStackPaint;  // 64 bytes below sp left alone
  }
  for (auto f = __init_array_start; f < __init_array_end; ++f) (*f)();
  smc_fw::sh_exit(main() == 0);
}

[[noreturn]] void Fault_Handler() {
  smc_fw::sh_puts("smc firmware: fault (hard fault, bus fault or usage fault)\n");
  smc_fw::sh_exit(false);
}

__attribute__((section(".isr_vector"), used)) void (*const g_vectors[16])() = {
    reinterpret_cast<void (*)()>(&_estack),  // initial SP
    Reset_Handler,
    Fault_Handler,  // NMI
    Fault_Handler,  // HardFault
    Fault_Handler,  // MemManage
    Fault_Handler,  // BusFault
    Fault_Handler,  // UsageFault
    nullptr, nullptr, nullptr, nullptr,
    Fault_Handler,  // SVCall
    Fault_Handler,  // DebugMonitor
    nullptr,
    Fault_Handler,  // PendSV
    Fault_Handler,  // SysTick (its interrupt is not enabled)
};
}
