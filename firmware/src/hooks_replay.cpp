// Host-in-the-loop replay on QEMU (docs/firmware.md): the inputs are a host
// run's controller tape, controller_tape.bin (`smc run CASE --controller-tape`),
// read record by record through semihosting; every output and the step's
// SysTick ticks go to firmware_out.bin, which tools/compare_tape.py compares
// with the host's outputs. The trailer also holds the SysTick calibration
// (ticks per instruction) and the measured stack high-water mark.
//
// firmware_out.bin: "SMCOUT01", law[24], uint32 n_out, uint32 real_bytes,
//   then per record n_out doubles (the firmware's values, float widened
//   exactly) and one double, the step's ticks; then the trailer
//   "SMCEND01", uint32 records, failures, calibration iterations, their
//   ticks (small), their ticks (large), an empty step's ticks, stack bytes used.
#include <cstdint>
#include <cstring>

#include "hooks.hpp"
#include "semihosting.hpp"
#include "systick.hpp"
#include "trailer.hpp"

#ifndef SMC_SUBSYSTEM
#define SMC_SUBSYSTEM 0
#endif
#define SMC_FW_STR2(x) #x
#define SMC_FW_STR(x) SMC_FW_STR2(x)

namespace smc_fw {

namespace {
// A decentralised law's image for subsystem i reads controller_tape_<i>.bin
// and writes firmware_out_<i>.bin (smc run --controller-tape writes one tape
// per subsystem); a centralised law's, controller_tape.bin and firmware_out.bin.
#if SMC_SUBSYSTEM > 0
constexpr const char* kTape = "controller_tape_" SMC_FW_STR(SMC_SUBSYSTEM) ".bin";
constexpr const char* kOut = "firmware_out_" SMC_FW_STR(SMC_SUBSYSTEM) ".bin";
#else
constexpr const char* kTape = "controller_tape.bin";
constexpr const char* kOut = "firmware_out.bin";
#endif

int g_in = -1, g_out = -1;
int g_n_in = 0, g_n_out = 0;
std::uint64_t g_left = 0;
std::uint32_t g_records = 0, g_failures = 0;
double g_record[64];
char g_names[4096];

bool fail(const char* what) { return sh_fail("replay", what); }
/// A failure about the tape, named with its file.
bool fail_in(const char* what) { return sh_fail("replay", kTape, what); }
}  // namespace

bool hook_init(const char* law, int n_in, int n_out, std::size_t real_bytes) {
  g_n_in = n_in;
  g_n_out = n_out;
  g_in = sh_open(kTape, 1);
  if (g_in < 0) return fail_in("cannot open it (run smc run CASE --set sim.mode=sampled --controller-tape)");
  char head[56];
  if (!sh_read(g_in, head, sizeof head)) return fail_in("truncated header");
  if (std::memcmp(head, "SMCTAPE1", 8) != 0) return fail_in("not a controller tape");
  if (std::strncmp(head + 8, law, 24) != 0) return fail_in("recorded for another law than this firmware's");
  std::uint32_t tin, tout, names;
  std::memcpy(&tin, head + 32, 4);
  std::memcpy(&tout, head + 36, 4);
  std::memcpy(&g_left, head + 40, 8);
  std::memcpy(&names, head + 48, 4);
  if (tin != std::uint32_t(n_in) || tout != std::uint32_t(n_out) || tin + tout > 64)
    return fail_in("its columns are not this law's inputs and outputs");
  if (names > sizeof g_names || !sh_read(g_in, g_names, names)) return fail_in("bad column names");
  g_out = sh_open(kOut, 5);
  if (g_out < 0) {
    return sh_fail("replay", "cannot create", kOut);
  }
  char oh[40] = "SMCOUT01";
  std::strncpy(oh + 8, law, 24);
  const std::uint32_t no = std::uint32_t(n_out), rb = std::uint32_t(real_bytes);
  std::memcpy(oh + 32, &no, 4);
  std::memcpy(oh + 36, &rb, 4);
  return sh_write(g_out, oh, sizeof oh);
}

bool hook_inputs(SMC_REAL* in) {
  if (g_left == 0) return false;
  if (!sh_read(g_in, g_record, sizeof(double) * std::size_t(g_n_in + g_n_out))) return fail_in("truncated");
  --g_left;
  for (int k = 0; k < g_n_in; ++k) in[k] = static_cast<SMC_REAL>(g_record[k]);  // float: rounded to nearest
  return true;
}

void hook_outputs(const SMC_REAL* out, bool ok, std::uint32_t step_ticks) {
  double rec[65];
  for (int k = 0; k < g_n_out; ++k) rec[k] = static_cast<double>(out[k]);
  rec[g_n_out] = static_cast<double>(step_ticks);
  sh_write(g_out, rec, sizeof(double) * std::size_t(g_n_out + 1));
  ++g_records;
  if (!ok) ++g_failures;
}

int hook_finish() {
  const bool w = write_trailer(g_out, g_records, g_failures);
  sh_close(g_out);
  sh_close(g_in);
  if (!w || g_left != 0) return 1;
  return 0;
}

}  // namespace smc_fw
