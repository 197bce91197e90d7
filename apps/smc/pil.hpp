// Processor-in-the-loop, closed loop (docs/firmware.md, "Closed loop"):
// `smc run CASE --pil cortex-m3` builds the case's firmware (the project of
// smc export, SMC_HOOKS=pil) and runs it in QEMU's Cortex-M3 while the plant
// runs on the host: at every sample the host writes the law's inputs to a
// named pipe and reads the firmware's outputs from another, through the
// firmware's semihosting (firmware/src/hooks_pil.cpp), as MATLAB's PIL does
// over its serial link.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "smc/sim/controller_tape.hpp"

namespace smc::cases {
class Scenario;
}

namespace smc::app {

/// The firmware image of a scenario's law for processor-in-the-loop.
struct PilImage {
  std::filesystem::path elf;
  std::string precision;  // double | float (controller.precision)
  nlohmann::json size;    // arm-none-eabi-size: text, data, bss
};

/// The tools processor-in-the-loop needs, on PATH; throws InputError naming
/// the first one missing.
void check_pil_tools();

/// The project of smc export built with arm-none-eabi-gcc (SMC_HOOKS=pil) in
/// `work`, in the scenario's controller.precision. Throws InputError when a
/// tool is missing, std::runtime_error when the build fails (with the end of
/// its log).
PilImage build_pil_image(const cases::Scenario& sc, const std::vector<std::string>& sets,
                         const std::filesystem::path& work);

/// The firmware in QEMU (lm3s6965evb, -icount) at the other end of the named
/// pipes work/pil_in and work/pil_out.
class QemuLink : public sim::ControllerLink {
 public:
  /// Starts QEMU and reads the firmware's greeting (its law and sizes);
  /// throws std::runtime_error when QEMU does not start or the firmware does
  /// not answer within `timeout_s` seconds.
  QemuLink(const PilImage& image, const std::filesystem::path& work, double timeout_s = 60.0);
  ~QemuLink() override;  // stops QEMU if it still runs
  QemuLink(const QemuLink&) = delete;
  QemuLink& operator=(const QemuLink&) = delete;

  bool exchange(const double* in, double* out) override;
  /// Ends the loop (closes pil_in), reads the firmware's trailer and waits for
  /// QEMU to exit: samples, refusals, instructions per step (SysTick under
  /// -icount, calibrated as tools/compare_tape.py does), stack high-water mark.
  nlohmann::json finish();

 private:
  void start(const PilImage& image);
  void shutdown();
  void read_exact(void* buf, std::size_t n, const char* what);
  [[noreturn]] void fail(const std::string& what);
  std::filesystem::path work_;
  double timeout_s_;
  pid_t pid_ = -1;
  int in_fd_ = -1, out_fd_ = -1;
  std::vector<double> ticks_;
};

}  // namespace smc::app
