// Seeded Monte Carlo sweeps over admissible uncertainty (`smc sweep`,
// docs/sweeps.md): the plan (what sample K is), one sample's run and row, and
// the engine that runs the missing samples on all cores, appends each
// finished row to sweep.csv as it finishes, and summarises.
//
// Sample K of a sweep seeded S is a function of (S, K) alone:
//   - the keys of the system's declared initial set and the user's
//     `--set key=lo:hi` ranges, drawn uniformly from the stream
//     (S, n, Parameters);
//   - the uncertainty realisation, drawn by the case from the stream
//     (S, n, Realisation) (Scenario::sample, realisation_stream below);
//   - the values of `--set key=a,b,c` lists: sample K takes the list
//     combination g = K mod G (G combinations), and n = K div G;
// so every combination of list values meets the same draws (common random
// numbers), and `smc run CASE --sample K --seed S` with the same --set
// arguments runs sample K again, bit for bit.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "registry.hpp"
#include "smc/sim/sample.hpp"

namespace smc::cases {

/// A key a sweep varies: uniform in [lo, hi], or each value of a list.
struct SweepRange {
  std::string key;
  std::string where;                 // "--set key=lo:hi", or "the initial set of SYSTEM"
  bool list = false;
  double lo = 0.0, hi = 0.0;         // uniform (list = false)
  std::vector<std::string> values;   // list = true
};

/// `--set` arguments split into plain overrides (key=value) and ranges
/// (key=lo:hi, key=a,b,c). Throws InputError for a malformed range.
struct SweepSets {
  std::vector<std::string> overrides;
  std::vector<SweepRange> ranges;
};
SweepSets split_sweep_sets(const std::vector<std::string>& sets);

struct SweepDefinition {
  std::string target;                    // case name or scenario file
  std::vector<std::string> sets;         // the --set arguments, ranges included
  long samples = 100;                    // per combination of list values
  std::uint64_t seed = 1;
  bool initial_set = true;               // draw the system's declared initial set
};

struct SampleDraw {
  long index = 0;
  std::uint64_t realisation_seed = 0, initial_seed = 0;
  std::vector<std::string> overrides;                        // every --set of this sample
  std::vector<std::pair<std::string, std::string>> values;   // the drawn keys and their values
};

class SweepPlan {
 public:
  /// Loads the base scenario (plain overrides only) and checks every range's
  /// key against the system's schema; throws InputError.
  explicit SweepPlan(SweepDefinition def, RunLimits limits = {});
  const SweepDefinition& definition() const { return def_; }
  /// Samples in all: samples x the number of list combinations.
  long total() const { return def_.samples * combinations_; }
  /// The keys drawn or listed, in the columns' order.
  std::vector<std::string> drawn_keys() const;
  const std::vector<SweepRange>& ranges() const { return ranges_; }
  /// Whether the case draws a random uncertainty realisation (its system
  /// declares one and the scenario's uncertainty is on).
  bool random_realisation() const { return realisation_; }
  const Scenario& base() const { return base_; }
  SampleDraw draw(long k) const;
  /// The scenario of a drawn sample (Scenario::sample set).
  Scenario scenario(const SampleDraw& d) const;
  /// sweep.json's "definition": what --resume compares.
  nlohmann::json definition_json() const;

 private:
  SweepDefinition def_;
  RunLimits limits_;
  Scenario base_;
  std::vector<std::string> overrides_;
  std::vector<SweepRange> ranges_;
  long combinations_ = 1;
  bool realisation_ = false;
};

/// The columns of sweep.csv after sample, seed, status and the drawn keys,
/// each a metric of the sample's run (docs/sweeps.md).
const std::vector<std::string>& sweep_metric_columns();

/// One finished sample: its row of sweep.csv and its error trace (the norm
/// of the case's error columns at `kTracePoints` times, for the envelopes).
struct SampleRow {
  long index = 0;
  std::string csv;                 // the whole line, without the newline
  std::vector<double> trace;       // kTracePoints values (NaN after a failure)
  nlohmann::json metrics;          // what the row was made from
};
inline constexpr int kTracePoints = 101;

/// Runs sample k. A sample that fails (leaves the domain, diverges) is a row
/// with its status; InputError (a drawn value the case refuses) is a row too,
/// status "refused". Returns nullopt only when `stop` was requested.
std::optional<SampleRow> run_sample(const SweepPlan& plan, long k, const std::function<bool()>& stop = {});

/// The files of a sweep folder.
struct SweepFiles {
  std::filesystem::path dir;
  std::filesystem::path csv() const { return dir / "sweep.csv"; }
  std::filesystem::path traces() const { return dir / "traces.csv"; }
  std::filesystem::path json() const { return dir / "sweep.json"; }
  std::filesystem::path summary() const { return dir / "summary.json"; }
};

struct SweepProgress {
  long done = 0, total = 0, failed = 0;
  double elapsed = 0.0;   // seconds
};

struct SweepOptions {
  int threads = 1;
  bool resume = false;
  bool force = false;     // start over in a folder holding another sweep (smc's own)
  std::function<bool()> stop;                           // SIGINT/SIGTERM
  std::function<void(const SweepProgress&)> progress;   // after each sample
  /// Which samples this process runs (MPI: rank r of R runs k with
  /// k mod R == r); all when unset.
  std::function<bool(long)> mine;
  /// Where a finished row goes instead of the folder (an MPI worker sends it
  /// to rank 0); unset: appended to sweep.csv and traces.csv here.
  std::function<void(const SampleRow&)> sink;
  /// Set: the calling thread does not run samples but calls poll() every
  /// 50 ms while `threads` workers do, and stops them when it returns true
  /// (Python: the interpreter's Ctrl-C, checked with the GIL held).
  std::function<bool()> poll;
};

/// The sweep folder's state: the rows on disk (a partial last line, from a
/// killed process, is cut off), by sample index.
struct SweepState {
  std::vector<long> done;  // sorted
};

/// Prepares the folder: a new or empty one gets smc's marker and sweep.json;
/// one holding this sweep's sweep.json is continued with `resume`; anything
/// else is refused (OutputRefused: a user's folder, another sweep without
/// --resume or --force). Returns the samples already on disk.
SweepState open_sweep_folder(const SweepPlan& plan, const SweepFiles& f, const SweepOptions& opt);

/// Appends a finished row to sweep.csv and traces.csv (flushed: on disk
/// when it returns). Thread-safe within the process.
void append_sample(const SweepFiles& f, const SampleRow& row);
/// The same from the two lines (an MPI rank's row, received by rank 0).
void append_sample_lines(const SweepFiles& f, const std::string& trace_line, const std::string& csv_line);
/// A row's line of traces.csv.
std::string sample_trace_line(const SampleRow& row);

/// Runs the samples of `plan` not in `state` (and `opt.mine`) on
/// `opt.threads` threads, each row appended (or sunk) as it finishes.
/// Returns false when stopped.
bool run_samples(const SweepPlan& plan, const SweepFiles& f, const SweepState& state, const SweepOptions& opt);

/// When every sample is on disk: sweep.csv and traces.csv rewritten in
/// sample order (so a resumed sweep's files equal an uninterrupted one's),
/// summary.json (counts, quantiles, worst samples, the robustness counts)
/// written; returns the summary. Throws InputError when samples are missing.
nlohmann::json finish_sweep(const SweepPlan& plan, const SweepFiles& f);

/// The seed of the case's uncertainty realisation when the scenario is a
/// sweep's sample, else nullopt (the case's fixed realisation of docs/cases.md).
std::optional<sim::SampleStream> realisation_stream(const Scenario& sc);
/// The stream of a case that draws its initial state itself (its initial
/// state is not a scenario key: the platoon's), when the scenario is a
/// sweep's sample that draws the initial set; else nullopt.
std::optional<sim::SampleStream> initial_state_stream(const Scenario& sc);

/// The sweep's figure script (tools/plot_sweep.py, embedded at build time).
const std::string& sweep_plot_script();

}  // namespace smc::cases
