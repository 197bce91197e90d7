// Output files of a run (spec/conventions.md): trajectory.csv, metrics.json,
// figures/. Written into a temporary sibling folder that is renamed onto the
// final one only when everything is written: nothing half-written on failure.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "smc/sim/simulate.hpp"

namespace smc::sim {

/// A folder that appears under its final name only on commit().
class StagedDir {
 public:
  explicit StagedDir(std::filesystem::path final_dir);
  ~StagedDir();
  StagedDir(const StagedDir&) = delete;
  StagedDir& operator=(const StagedDir&) = delete;

  const std::filesystem::path& path() const { return tmp_; }
  const std::filesystem::path& final_path() const { return final_; }
  /// Replace the final folder by the staged one.
  void commit();

 private:
  std::filesystem::path final_;
  std::filesystem::path tmp_;
  bool committed_ = false;
};

/// Header row, then one row per grid point, 15 significant digits.
void write_trajectory_csv(const std::filesystem::path& file, const SimResult& r);

/// Pretty-printed JSON.
void write_json(const std::filesystem::path& file, const nlohmann::json& j);

/// The metrics every case reports: case, wall_seconds, rhs_evaluations,
/// steps, samples, reaching_time, status.
nlohmann::json common_metrics(const std::string& case_name, const SimResult& r);

/// Column of a result as a vector (throws std::out_of_range if absent).
std::vector<double> column_values(const SimResult& r, const std::string& name);

}  // namespace smc::sim
