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
  std::vector<std::string> tapes;  // written, in order
  if (opt.controller_tape) {
    if (!run.tape && run.subsystem_tapes.empty())
      throw InputError("write_run_folder: a controller tape was asked for, but the run recorded none");
    if (run.tape) sim::write_controller_tape(dir / "controller_tape.bin", *run.tape), tapes.emplace_back("controller_tape.bin");
    for (std::size_t i = 0; i < run.subsystem_tapes.size(); ++i) {
      const std::string f = "controller_tape_" + std::to_string(i + 1) + ".bin";  // subsystem i + 1's
      sim::write_controller_tape(dir / f, *run.subsystem_tapes[i]);
      tapes.push_back(f);
    }
  }
  nlohmann::json meta = run.metrics;
  if (!r.ok()) meta["failure"] = opt.failure.empty() ? r.message : opt.failure;
  const char* meta_file = r.ok() ? "metrics.json" : "failure.json";
  sim::write_json(dir / meta_file, meta);
  if (wants("mat")) sim::write_trajectory_mat(dir / "trajectory.mat", r, meta), w.files.emplace_back("trajectory.mat");
  w.files.emplace_back(meta_file);
  for (const auto& f : tapes) w.files.push_back(f);
  if (opt.figures && r.rows > 1) {
    w.figures = opt.figures(dir, meta);
    if (w.figures == FiguresOutcome::Interrupted) std::filesystem::remove_all(dir / "figures");  // half-drawn
  }
  staged.commit();
  return w;
}

}  // namespace smc::cases
