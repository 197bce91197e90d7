#include "run_folder.hpp"

#include <algorithm>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace smc::cases {

void check_run_formats(const std::vector<std::string>& formats, const std::string& what) {
  for (const auto& f : formats)
    if (f != "csv" && f != "mat") throw InputError(fmt::format("{} {} is not one of csv, mat", what, f));
}

RunFolderWritten write_run_folder(sim::StagedDir& staged, const CaseRun& run, const RunFolderOptions& opt) {
  check_run_formats(opt.formats, "format");
  const sim::SimResult& r = run.result;
  const auto wants = [&](const char* f) { return std::find(opt.formats.begin(), opt.formats.end(), f) != opt.formats.end(); };
  const std::filesystem::path& dir = staged.path();
  RunFolderWritten w;
  if (wants("csv")) sim::write_trajectory_csv(dir / "trajectory.csv", r), w.files.emplace_back("trajectory.csv");
  if (opt.controller_tape) {
    if (!run.tape) throw InputError("write_run_folder: a controller tape was asked for, but the run recorded none");
    sim::write_controller_tape(dir / "controller_tape.bin", *run.tape);
  }
  nlohmann::json meta = run.metrics;
  if (!r.ok()) meta["failure"] = opt.failure.empty() ? r.message : opt.failure;
  const char* meta_file = r.ok() ? "metrics.json" : "failure.json";
  sim::write_json(dir / meta_file, meta);
  if (wants("mat")) sim::write_trajectory_mat(dir / "trajectory.mat", r, meta), w.files.emplace_back("trajectory.mat");
  w.files.emplace_back(meta_file);
  if (opt.controller_tape) w.files.emplace_back("controller_tape.bin");
  if (opt.figures && r.rows > 1) {
    w.figures = opt.figures(dir, meta);
    if (w.figures == FiguresOutcome::Interrupted) std::filesystem::remove_all(dir / "figures");  // half-drawn
  }
  staged.commit();
  return w;
}

}  // namespace smc::cases
