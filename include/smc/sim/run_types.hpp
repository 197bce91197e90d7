// What a run of the simulation engine is asked to do and what it returns:
// the modes, solvers, stop reasons, SimConfig, the run's size estimate and
// SimResult. Apart from the engine itself (simulate.hpp, which brings in
// Boost.Odeint and Eigen's LU), so that the case registry, the output files
// and the command line need not parse it.
#pragma once

#include <limits>

#include <cmath>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace smc::sim {

enum class Mode { Continuous, Sampled };
enum class Solver { Dopri5, Rk4Fixed, Rosenbrock4 };

enum class StopReason {
  Completed,
  LeftDomain,
  SingularControl,
  NonFinite,
  SolverFailure,  // step size collapsed, step limit, rejected steps
  Interrupted,    // cfg.stop_requested() said so (SIGINT/SIGTERM in `smc run`)
  TooLarge,       // refused before any work: the output would exceed cfg.max_output_bytes
};

const char* to_string(StopReason r);

/// What a closed loop reports about its state.
struct LoopStatus {
  StopReason reason = StopReason::Completed;  // Completed means: valid
  const char* what = "";                       // e.g. "(4.8) x_e > -c1 (1 + y_e^2)"
  double margin = 0.0;                         // signed margin of the condition
  /// A valid state's relative distance to its domain's boundary (1 at the
  /// centre of every two-sided bound, 0 on the boundary; BoxDomain::
  /// relative_margin), NaN when the loop reports none.
  double domain_margin = std::numeric_limits<double>::quiet_NaN();
  bool ok() const { return reason == StopReason::Completed; }
};
/// The status of a state checked against several domains (one per
/// subsystem): the first failure, or valid with the smallest domain margin.
inline LoopStatus worst_of(const LoopStatus& a, const LoopStatus& b) {
  if (!a.ok()) return a;
  if (!b.ok()) return b;
  LoopStatus s = a;
  s.domain_margin = std::fmin(a.domain_margin, b.domain_margin);  // fmin ignores a NaN
  return s;
}

struct SimConfig {
  Mode mode = Mode::Continuous;
  Solver solver = Solver::Dopri5;
  double t0 = 0.0;
  double T = 1.0;          // final time
  double Ts = 0.01;        // sampling period (sampled mode)
  double output_dt = 1e-3; // output grid spacing
  double rtol = 1e-9;
  double atol = 1e-12;
  double h = 1e-3;         // step of the fixed-step solver; first trial step of Dopri5
  const char* time_unit = "s";  // the unit of t in messages (h for the CSTR); a string that outlives the run
  std::vector<double> breakpoints;       // restart the solver here
  std::function<void(double)> progress;  // called with t after accepted steps
  /// Polled after every accepted step and sample; true stops the run with
  /// StopReason::Interrupted, keeping what was recorded.
  std::function<bool()> stop_requested;
  /// Progress guards: a run stops with a named SolverFailure after this many
  /// solver steps, or when a step is shorter than min_step_fraction (T - t0)
  /// (a collapsed step size would otherwise never finish).
  long max_steps = 100'000'000;
  long max_samples = 10'000'000;  // sampled mode: controller samples (each restarts the solver)
  double min_step_fraction = 1e-13;
  /// The adaptive solvers' step budget: steps_per_interval steps per unit of
  /// the case's own time scale (the finest of output_dt, Ts in sampled mode
  /// and h) over the run, and at least min_step_budget. A run that
  /// would need more stops with a named "no progress" SolverFailure as soon
  /// as its steps say so (the projection to T, at the mean step after 20 000
  /// steps or at the rate of 20 windows of 1000 steps in a row, is over 10
  /// times the budget), or when it has spent the budget. The thesis cases use
  /// at most 13 steps per output interval.
  double steps_per_interval = 1000.0;
  double min_step_budget = 100'000.0;
  /// rosenbrock4 with a banded closed-loop Jacobian (lower and upper
  /// bandwidths, J(r, c) = 0 unless r - lower <= c <= r + upper; -1: dense):
  /// the Jacobian by grouped autodiff in O(bandwidth) evaluations and
  /// LAPACK's banded LU of (I/(gamma h) - J), so a step costs O(n), not
  /// O(n^3). The platoon of N cars with its pattern bounds is (5, 2).
  long jacobian_lower = -1, jacobian_upper = -1;
  /// Refuse (StopReason::TooLarge, before any work) when the estimated output
  /// (rows x columns, CSV text) exceeds this many bytes; 0: no limit.
  double max_output_bytes = 0.0;
};

/// What a run will produce, estimated before it starts.
struct RunPlan {
  double rows = 0;         // output grid points
  double columns = 0;
  double samples = 0;      // controller samples (sampled mode)
  double csv_bytes = 0;    // trajectory.csv: ~22 characters per value
  double memory_bytes = 0; // the recorded table in memory
};
/// Bytes of one value in trajectory.csv (15 significant digits, sign,
/// exponent, separator), used for the estimate.
inline constexpr double kCsvBytesPerValue = 22.0;

inline RunPlan plan_run(const SimConfig& cfg, std::size_t columns) {
  RunPlan p;
  p.rows = std::floor((cfg.T - cfg.t0) / cfg.output_dt + 1e-9) + 1.0;
  p.columns = static_cast<double>(columns);
  p.samples = cfg.mode == Mode::Sampled ? std::ceil((cfg.T - cfg.t0) / cfg.Ts - 1e-9) + 1.0 : 0.0;
  p.csv_bytes = p.rows * p.columns * kCsvBytesPerValue;
  p.memory_bytes = p.rows * p.columns * 8.0;
  return p;
}

struct SimResult {
  StopReason reason = StopReason::Completed;
  std::string message;             // empty when completed
  double stop_time = 0.0;          // time reached (failure time if failed)
  std::optional<double> reaching_time;
  std::vector<std::string> columns;
  std::vector<double> data;        // row-major, rows x columns.size()
  std::size_t rows = 0;
  long rhs_evaluations = 0;
  long jacobian_evaluations = 0;
  long steps = 0;
  long samples = 0;
  /// rosenbrock4 on a banded Jacobian: its bandwidths (-1: a dense one, or another solver).
  long jacobian_lower = -1, jacobian_upper = -1;
  double wall_seconds = 0.0;
  /// The smallest LoopStatus::domain_margin over the checked states (NaN
  /// when the loop reports none): how close the run came to leaving its domain.
  double min_domain_margin = std::numeric_limits<double>::quiet_NaN();

  bool ok() const { return reason == StopReason::Completed; }
  double at(std::size_t row, std::size_t col) const { return data[row * columns.size() + col]; }
  /// Index of a named column; columns.size() if absent.
  std::size_t column(const std::string& name) const;
};

}  // namespace smc::sim
