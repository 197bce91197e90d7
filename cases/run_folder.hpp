// One writer of a run's folder, for `smc run` (apps/smc/run.cpp) and for
// Python's Result.save (python/smc_module.cpp): the same files, the same
// names, the same rules (sim::StagedDir: nothing half-written, a user's own
// folder refused unless forced).
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "registry.hpp"
#include "smc/sim/output.hpp"

namespace smc::cases {

enum class FiguresOutcome { NotAsked, Drawn, Failed, Interrupted };

struct RunFolderOptions {
  std::vector<std::string> formats{"csv"};  // of "csv", "mat"
  bool controller_tape = false;  // controller_tape.bin, controller_tape_<i>.bin per subsystem (the run must hold them)
  /// failure.json's "failure" for a failed run; empty: the result's message.
  std::string failure;
  /// Draws the figures into `dir` (the staging folder, where metrics.json is
  /// written already); called when set and the run has more than one row.
  /// Interrupted: figures/ is removed again, the rest is committed.
  std::function<FiguresOutcome(const std::filesystem::path& dir, const nlohmann::json& meta)> figures;
};

struct RunFolderWritten {
  std::vector<std::string> files;  // in the order written, e.g. trajectory.csv, metrics.json
  FiguresOutcome figures = FiguresOutcome::NotAsked;
};

/// Throws InputError for a format that is not csv or mat (`what` names the
/// option, e.g. "--format" or "formats").
void check_run_formats(const std::vector<std::string>& formats, const std::string& what);

/// Writes the run's files into `staged` and commits it: trajectory.csv
/// and/or trajectory.mat, metrics.json (failure.json for a failed run, with
/// its reason), controller_tape.bin (or controller_tape_1.bin, ... for a
/// decentralised law, one per subsystem) when asked, figures/ through
/// `opt.figures`.
RunFolderWritten write_run_folder(sim::StagedDir& staged, const CaseRun& run, const RunFolderOptions& opt);

}  // namespace smc::cases
