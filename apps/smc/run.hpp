// The subcommands of `smc`.
//
// Exit codes (README "Exit codes"):
//   smc run     0 completed; 1 the run failed (left the domain, diverged, a
//               solver limit); 2 bad input (nothing written); 3 I/O error;
//               130 interrupted (SIGINT/SIGTERM/SIGHUP: the trajectory so far
//               and failure.json are kept)
//   smc verify  0 every condition holds; 1 at least one fails or is
//               undecided; 2 bad input; 3 I/O error
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace smc::cases {
class Scenario;
}

namespace smc::app {

inline constexpr const char* kDefaultCase = "wmr-ch5-lemniscate-uncertain";

enum Exit : int { kOk = 0, kFailed = 1, kBadInput = 2, kIoError = 3, kInterrupted = 130 };

struct RunOptions {
  std::string out_dir;        // empty: out/CASE
  bool figures = true;
  bool force = false;         // write into a folder smc did not create
  bool strict = false;        // exit 1 when the result breaks a condition (metrics.json "violations")
  double max_output = 1e9;    // bytes (--max-output)
  double steps_per_interval = 1000.0;  // the adaptive solvers' step budget (--steps-per-interval)
  bool controller_tape = false;  // write controller_tape.bin (--controller-tape)
  std::vector<std::string> formats = {"csv"};         // --format: csv, mat
  std::vector<std::string> figure_formats = {"png"};  // --figures: png, pdf, svg
  long sample = -1;           // --sample K: run sample K of the sweep seeded `seed` (cases/sweep.hpp)
  std::uint64_t seed = 1;     // --seed S
  bool initial_set = true;    // --no-initial-set: keep the scenario's initial state
  std::string pil;            // --pil cortex-m3: the law in QEMU, the plant here (pil.cpp)
};

int run_command(const std::string& case_or_file, const std::vector<std::string>& sets, const RunOptions& opt);

/// The files of `smc export`'s project for the scenario, written into `dir`
/// (throws InputError for a law that is not exported, std::runtime_error on
/// an I/O error).
void write_firmware_project(const cases::Scenario& sc, const std::vector<std::string>& sets,
                            const std::filesystem::path& dir);

struct ExportOptions {
  std::string target = "cortex-m3";
  std::string out_dir;  // empty: out/CASE-firmware; must be new or empty
};
/// `smc export CASE --target cortex-m3 --out DIR`: the firmware project of the case's law (docs/firmware.md).
int export_command(const std::string& case_or_file, const std::vector<std::string>& sets, const ExportOptions& opt);

/// `smc sweep CASE --samples N --seed S` (sweep.cpp, cases/sweep.hpp).
struct SweepCliOptions {
  long samples = 100;
  std::uint64_t seed = 1;
  int threads = 0;            // 0: the cores of this machine (one under mpirun: a rank per core)
  std::string out_dir;        // empty: out/CASE-sweep
  bool resume = false;
  bool force = false;
  bool figures = true;
  bool strict = false;        // exit 1 when a sample failed or broke a condition
  bool initial_set = true;    // draw the system's declared initial set
  double max_output = 1e9;
  std::vector<std::string> figure_formats = {"png"};
};
int sweep_command(const std::string& case_or_file, const std::vector<std::string>& sets, const SweepCliOptions& opt);

int list_command();
struct CompareOptions {
  std::string out_dir;  // empty: out/compare-RUN1-RUN2
  bool force = false;
  bool figures = true;
  std::vector<std::string> figure_formats{"png"};
};
/// Two run folders side by side: parameters that differ, metrics, the
/// overlaid figures (compare.cpp).
int compare_command(const std::string& run1, const std::string& run2, const CompareOptions& opt);
/// Loads the plug-ins of the search path (SMC_PLUGIN_PATH, LIBDIR/smc/plugins)
/// and the given files; kBadInput with a message when one is refused.
int load_plugins(const std::vector<std::string>& files);
/// `smc params CASE`: every key of the case with its value, unit and meaning (from the case's typed parameters).
int params_command(const std::string& case_or_file, const std::vector<std::string>& sets);

struct VerifyOptions {
  std::string json_file;      // empty: out/CASE/verify.json
  bool force = false;
  bool certify = false;       // branch and bound on intervals (design/certify.hpp)
  double budget = 60.0;       // seconds for the whole report under --certify
  int threads = 2;            // workers of the branch and bound
};

int verify_command(const std::string& case_or_file, const std::vector<std::string>& sets, const VerifyOptions& opt);

/// Runs SMC_PYTHON (default Debian's /usr/bin/python3) on `args` (the
/// script first) and waits for it: its exit status, 1 when it could not be
/// started or did not exit normally.
int run_python(const std::vector<std::string>& args);

/// "1e9", "500M", "2G", "64k" -> bytes; nullopt-like -1 when malformed.
double parse_bytes(const std::string& text);

}  // namespace smc::app
