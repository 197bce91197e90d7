// ARM semihosting (ARM DUI 0471, "Semihosting operations"): the target asks
// the debugger, here QEMU (-semihosting-config enable=on,target=native), to
// open, read and write host files and to exit. Hand-written, about 40 lines,
// because newlib's semihosting library (librdimon) reaches the host through
// stdio, whose buffers come from malloc; this firmware has no heap.
#pragma once

#include <cstddef>
#include <cstdint>

namespace smc_fw {

inline int semihost(int op, const void* arg) {
  register int r0 asm("r0") = op;
  register const void* r1 asm("r1") = arg;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

enum : int { kSysOpen = 0x01, kSysClose = 0x02, kSysWrite0 = 0x04, kSysWrite = 0x05, kSysRead = 0x06, kSysExit = 0x18 };

/// fopen modes of SYS_OPEN: 1 = "rb", 5 = "wb".
inline int sh_open(const char* name, int mode) {
  std::size_t len = 0;
  while (name[len]) ++len;
  const std::uintptr_t a[3] = {reinterpret_cast<std::uintptr_t>(name), static_cast<std::uintptr_t>(mode), len};
  return semihost(kSysOpen, a);
}
inline void sh_close(int fd) {
  const std::uintptr_t a[1] = {static_cast<std::uintptr_t>(fd)};
  semihost(kSysClose, a);
}
/// True when all n bytes were read (SYS_READ returns the bytes *not* read).
inline bool sh_read(int fd, void* buf, std::size_t n) {
  const std::uintptr_t a[3] = {static_cast<std::uintptr_t>(fd), reinterpret_cast<std::uintptr_t>(buf), n};
  return semihost(kSysRead, a) == 0;
}
inline bool sh_write(int fd, const void* buf, std::size_t n) {
  const std::uintptr_t a[3] = {static_cast<std::uintptr_t>(fd), reinterpret_cast<std::uintptr_t>(buf), n};
  return semihost(kSysWrite, a) == 0;
}
/// A NUL-terminated string on the host's console.
inline void sh_puts(const char* s) { semihost(kSysWrite0, s); }
/// A failure on the host's console, "smc firmware (who): what[: detail]";
/// returns false (for the hooks' early returns).
inline bool sh_fail(const char* who, const char* what, const char* detail = nullptr) {
  sh_puts("smc firmware (");
  sh_puts(who);
  sh_puts("): ");
  sh_puts(what);
  if (detail) {
    sh_puts(": ");
    sh_puts(detail);
  }
  sh_puts("\n");
  return false;
}
/// Ends the emulation: exit status 0 for ok, 1 otherwise (QEMU maps
/// ADP_Stopped_ApplicationExit to 0 and every other reason to 1).
[[noreturn]] inline void sh_exit(bool ok) {
  semihost(kSysExit, reinterpret_cast<const void*>(ok ? 0x20026 : 0x20023));
  for (;;) {
  }
}

}  // namespace smc_fw
