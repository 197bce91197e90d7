// Processor-in-the-loop on QEMU (docs/firmware.md, "Closed loop"): the plant
// runs on the host (`smc run CASE --pil cortex-m3`), the law here. At every
// sample the host writes the law's inputs to the named pipe pil_in and reads
// its outputs from pil_out, through semihosting, until it closes pil_in.
//
// pil_out: first the greeting "SMCPIL01", law[24], uint32 n_in, uint32 n_out,
//   uint32 real_bytes, uint32 0; then per sample n_out doubles (the
//   firmware's values, float widened exactly), the law's ok (1 or 0) and the
//   step's SysTick ticks, as doubles; then the trailer "SMCEND01", uint32
//   records, failures, calibration iterations, their ticks (small), their
//   ticks (large), an empty step's ticks, stack bytes used, 0 (as hooks_replay.cpp).
// pil_in: per sample n_in doubles (the host's values; float rounds them).
#include <cstdint>
#include <cstring>

#include "hooks.hpp"
#include "semihosting.hpp"
#include "systick.hpp"
#include "trailer.hpp"

namespace smc_fw {

namespace {
int g_in = -1, g_out = -1;
int g_n_in = 0, g_n_out = 0;
std::uint32_t g_records = 0, g_failures = 0;
double g_record[64];

bool fail(const char* what) { return sh_fail("pil", what); }
}  // namespace

bool hook_init(const char* law, int n_in, int n_out, std::size_t real_bytes) {
  g_n_in = n_in;
  g_n_out = n_out;
  if (n_in > 64 || n_out + 2 > 64) return fail("more than 64 inputs or outputs");
  // the host opens pil_out first, then pil_in: the same order here
  g_out = sh_open("pil_out", 5);
  if (g_out < 0) return fail("cannot open pil_out (run through smc run CASE --pil cortex-m3)");
  g_in = sh_open("pil_in", 1);
  if (g_in < 0) return fail("cannot open pil_in");
  char hello[48] = "SMCPIL01";
  std::strncpy(hello + 8, law, 24);
  const std::uint32_t v[4] = {std::uint32_t(n_in), std::uint32_t(n_out), std::uint32_t(real_bytes), 0};
  std::memcpy(hello + 32, v, sizeof v);
  return sh_write(g_out, hello, sizeof hello);
}

bool hook_inputs(SMC_REAL* in) {
  // a short read: the host closed pil_in (the run is over) or went away
  if (!sh_read(g_in, g_record, sizeof(double) * std::size_t(g_n_in))) return false;
  for (int k = 0; k < g_n_in; ++k) in[k] = static_cast<SMC_REAL>(g_record[k]);  // float: rounded to nearest
  return true;
}

void hook_outputs(const SMC_REAL* out, bool ok, std::uint32_t step_ticks) {
  double rec[66];
  for (int k = 0; k < g_n_out; ++k) rec[k] = static_cast<double>(out[k]);
  rec[g_n_out] = ok ? 1.0 : 0.0;
  rec[g_n_out + 1] = static_cast<double>(step_ticks);
  sh_write(g_out, rec, sizeof(double) * std::size_t(g_n_out + 2));
  ++g_records;
  if (!ok) ++g_failures;
}

int hook_finish() {
  const bool w = write_trailer(g_out, g_records, g_failures);
  sh_close(g_out);
  sh_close(g_in);
  return w ? 0 : 1;
}

}  // namespace smc_fw
