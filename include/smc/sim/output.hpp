// Output files of a run (docs/conventions.md): trajectory.csv, metrics.json,
// figures/. Written into a temporary sibling folder that is renamed onto the
// final one only when everything is written: nothing half-written on failure.
#pragma once

#include <cmath>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "smc/sim/run_types.hpp"

namespace smc::sim {

/// The output path is one smc may not use (an existing file, a folder of
/// the user's own files): bad input, exit 2. Nothing was written.
struct OutputRefused : std::runtime_error {
  using std::runtime_error::runtime_error;
};
/// Writing failed (permissions, disk full, a path through a file): exit 3.
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The file smc writes into every folder it creates: a folder holding it is
/// smc's own, and smc may replace the files it wrote there.
inline constexpr const char* kMarkerFile = ".smc-output";
/// What a run writes into its folder (a later run replaces exactly these).
const std::vector<std::string>& run_file_names();
/// True if `dir` holds smc's marker.
bool is_smc_folder(const std::filesystem::path& dir);
/// Create `dir` (and its parents) if missing; give it smc's marker when smc
/// created it or it is empty. Throws OutputError.
void ensure_smc_folder(const std::filesystem::path& dir);

/// A run's output folder, written in a hidden staging folder beside it and
/// moved into place only on commit(); the staging folder is removed on every
/// other exit (the destructor), and stale ones of dead smc processes are
/// removed when the next run starts there.
///
/// Rules for the final path (checked in the constructor, before any work):
///   - an existing file: refused (OutputRefused);
///   - a folder with smc's marker: its run files are replaced, other files
///     (verify.json, the user's notes) are kept;
///   - an empty folder, or a new path: used;
///   - a non-empty folder without the marker: refused, unless `force`, when
///     smc writes its files into it, replacing only same-named ones.
/// Creating the staging folder proves the place writable (OutputError if not).
class StagedDir {
 public:
  /// `own`: the file names this command writes (a run's: run_file_names()):
  /// in a folder of smc's, those of them the new output does not hold are
  /// removed at commit (nothing stale stays beside the new files).
  StagedDir(std::filesystem::path final_dir, bool force = false, std::vector<std::string> own = run_file_names());
  ~StagedDir();
  StagedDir(const StagedDir&) = delete;
  StagedDir& operator=(const StagedDir&) = delete;

  const std::filesystem::path& path() const { return tmp_; }
  const std::filesystem::path& final_path() const { return final_; }
  /// Move the staged files into the final folder.
  void commit();

 private:
  std::filesystem::path final_;
  std::filesystem::path tmp_;
  bool committed_ = false;
  bool ours_ = false;  // the final folder exists and holds the marker
  std::vector<std::string> own_;
};

/// Write a report file (e.g. verify.json) atomically (temporary file +
/// rename). An existing file is replaced only if smc wrote it (it holds
/// "written_by": "smc ...") or `force`; otherwise OutputRefused.
void write_report_file(const std::filesystem::path& file, const nlohmann::json& j, bool force = false);

/// Header row, then one row per grid point, 15 significant digits.
void write_trajectory_csv(const std::filesystem::path& file, const SimResult& r);

/// The trajectory as a NumPy .npy file (a structured array, one float64
/// field per column, full precision): what the figure script reads.
void write_trajectory_npy(const std::filesystem::path& file, const SimResult& r);

/// trajectory.mat (MAT 5, compressed; libmatio): one column vector per
/// column of r, named by mat_identifiers(r.columns); `columns`, a cell row
/// of the original names; `metrics`, the metrics as a struct (keys made
/// identifiers the same way). Written to a temporary file and renamed.
/// Throws OutputError.
void write_trajectory_mat(const std::filesystem::path& file, const SimResult& r, const nlohmann::json& metrics);

/// MATLAB identifiers for names, in order: characters other than letters,
/// digits and '_' become '_', a name not starting with a letter gets an
/// "x" in front, at most 63 characters, and a clash gets "_2", "_3", ...
std::vector<std::string> mat_identifiers(const std::vector<std::string>& names);

/// Pretty-printed JSON.
void write_json(const std::filesystem::path& file, const nlohmann::json& j);

/// The metrics every case reports: case, wall_seconds, rhs_evaluations,
/// steps, samples, reaching_time, status.
nlohmann::json common_metrics(const std::string& case_name, const SimResult& r);

/// Column of a result as a vector (throws std::out_of_range if absent).
std::vector<double> column_values(const SimResult& r, const std::string& name);

/// One column of trajectory.csv documented: `name` may hold "{i}", which
/// matches a run of digits (x{i}1: x11, x21, ..., x101) and is replaced by it
/// in `meaning`. `unit` is SI-style text ("m/s", "kJ/h"); "1" is
/// dimensionless; "mixed" marks a combination of quantities of different
/// units (a sliding function built from states in m and rad, say), which
/// `meaning` spells out.
struct ColumnDoc {
  std::string name;
  std::string unit;
  std::string meaning;
};

/// The "columns" of metrics.json: {name, unit, meaning} per column of the run,
/// in its order, from the system's ColumnDoc entries (the first that matches);
/// a column no entry matches gets unit and meaning null.
nlohmann::json column_table(const std::vector<ColumnDoc>& docs, const std::vector<std::string>& columns);
/// The ColumnDoc entry a column matches ("{i}" matching one or more digits),
/// with "{i}" in its meaning replaced; nullopt when none matches.
std::optional<ColumnDoc> find_column_doc(const std::vector<ColumnDoc>& docs, const std::string& column);

/// Position-error metrics of the robot cases (docs/conventions.md): RMS and
/// max of |q_r - q| after t = 2 s, from the columns qx, qy, qrx, qry.
void add_position_error_metrics(nlohmann::json& m, const SimResult& r);
/// settling_time_2pct (last grid time with ||x|| > 0.02 ||x(0)||, from the
/// column x_norm; null if that still holds at the end), final_state_norm,
/// max_abs_u over the given control columns (docs/conventions.md).
void add_large_scale_metrics(nlohmann::json& m, const SimResult& r, const std::vector<std::string>& u_cols);
/// max_abs_u over the input columns, and max_abs_u_columns: per column (the
/// summary line gives each its unit when they differ).
void add_max_abs_u(nlohmann::json& m, const SimResult& r, const std::vector<std::string>& u_cols);
/// Largest absolute value over the given columns.
double max_abs(const SimResult& r, const std::vector<std::string>& cols);

/// The chattering of the inputs (docs/conventions.md, "Chattering index"),
/// over the sliding phase [t_from, t_end] of the output grid (t_from: the
/// reaching time, or the start when the surface is not reached):
///   chattering_tv_rate: per input column, its total variation per unit time,
///     sum_k |u(t_k+1) - u(t_k)| / (t_end - t_from), in the column's unit per
///     time unit;
///   chattering_index: the largest over the columns of that rate divided by the
///     column's max |u| over the run: full-scale swings per unit time (0 for a
///     constant input; about 2/Ts for a sign law switching +-U at every sample);
///   chattering_from: t_from.
/// Nothing is added when fewer than two grid points lie in the phase.
void add_chattering_metrics(nlohmann::json& m, const SimResult& r, const std::vector<std::string>& u_cols, double t_from);
/// The rate of the perturbation d of sigma' = w + d along the output grid, for
/// a super-twisting law designed for |d_k'| <= L (docs/super-twisting.md):
/// d_at(row) gives d at a row (a vector with cwiseAbs().maxCoeff()). Between
/// consecutive rows with increasing t in the same sample interval (Ts > 0: the
/// law's samples at k Ts; Ts = 0: no samples) the finite differences give
///   perturbation_rate_max: max over rows and channels of |d_k'|,
///   perturbation_rate_at: its time, sta_L: L,
///   perturbation_rate_within_L: perturbation_rate_max <= L (the gains'
///     assumption held along this run, to the output grid's resolution);
///   perturbation_rate_within_L_from: the time from which |d_k'| <= L held to
///     the end (the start when it always held; null when it failed at the end):
///     Levant's convergence then holds from that time on;
/// and across a sample instant, where a held cancellation (a V2V packet, say)
/// makes d jump,
///   perturbation_jump_max, perturbation_jump_at: the largest |d_k| step.
/// A non-finite d counts as an infinite rate (null in JSON).
template <class D>
void add_perturbation_rate_metrics(nlohmann::json& m, const SimResult& r, double L, double Ts, D d_at) {
  if (r.rows < 2) return;
  const std::size_t tc = r.column("t");
  double worst = 0.0, t_worst = r.at(0, tc), tp = r.at(0, tc), from = r.at(0, tc), jump = 0.0, t_jump = r.at(0, tc);
  bool failed_last = false;
  const auto sample_of = [Ts](double t) { return Ts > 0.0 ? std::floor(t / Ts + 1e-9) : 0.0; };
  auto prev = d_at(std::size_t{0});
  for (std::size_t i = 1; i < r.rows; ++i) {
    const double t = r.at(i, tc);
    if (!(t > tp)) continue;  // a repeated time (a restart at a kink)
    const auto d = d_at(i);
    double step = (d - prev).cwiseAbs().maxCoeff();
    if (!std::isfinite(step)) step = INFINITY;
    if (sample_of(t) != sample_of(tp)) {  // a sample instant lies in (tp, t]: a jump, not a rate
      if (step > jump) jump = step, t_jump = t;
    } else {
      const double rate = step / (t - tp);
      if (rate > worst) worst = rate, t_worst = t;
      failed_last = !(rate <= L);
      if (failed_last) from = t;
    }
    prev = d;
    tp = t;
  }
  m["perturbation_rate_max"] = worst;
  m["perturbation_rate_at"] = t_worst;
  m["sta_L"] = L;
  m["perturbation_rate_within_L"] = worst <= L;
  m["perturbation_rate_within_L_from"] = failed_last ? nlohmann::json() : nlohmann::json(from);
  if (Ts > 0.0) {
    m["perturbation_jump_max"] = jump;
    m["perturbation_jump_at"] = t_jump;
  }
}
/// The string stability of a platoon (docs/conventions.md): the peak over time
/// of |e_i| for each vehicle's spacing error column (`pattern` with "{i}",
/// vehicles 1..count), and string_stability_gain = the largest ratio of a
/// follower's peak to its predecessor's (< 1: the errors shrink down the
/// string). Vehicles whose columns are absent end the list (the platoon records
/// the first platoon.record_vehicles).
void add_string_stability_metrics(nlohmann::json& m, const SimResult& r, const std::string& pattern, std::size_t count);

}  // namespace smc::sim
