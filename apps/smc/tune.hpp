// `smc tune` (tune.cpp, docs/synthesis.md).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace smc::app {

struct TuneCliOptions {
  std::vector<std::string> params;    // KEY=lo:hi
  std::vector<std::string> maximize;  // conditions (their smallest margin), or one key
  std::vector<std::string> minimize;  // one key
  std::vector<std::string> require;   // conditions that must hold
  std::vector<std::string> limits;    // METRIC<=V, METRIC>=V of the nominal run
  long limit_samples = 0;             // > 0: the limits over this many sweep samples (their worst)
  std::uint64_t seed = 1;             // the sweep's seed
  bool initial_set = true;            // the sweep draws the system's initial set (false: --no-initial-set)
  std::string method = "auto";        // auto (bobyqa unconstrained, cobyla constrained), cobyla, bobyqa, mma, slsqp, sdp
  long evaluations = 200;
  double seconds = 600.0;             // the search's wall-clock budget
  bool certify = false;
  double budget = 120.0;              // seconds of the certifier (and of the cutting planes)
  int threads = 2;
  long cuts = 30;                     // --method sdp: SDP solves at most
  std::string out_dir;                // empty: out/CASE-tune
  bool force = false;
  bool figures = true;
};

/// `command_line` is written into tuned.yaml's first line and tune.json.
int tune_command(const std::string& target, const std::vector<std::string>& sets, const TuneCliOptions& opt,
                 const std::string& command_line);

}  // namespace smc::app
