// The case studies: systems (a closed loop + its parameter schema) and the
// built-in scenario files (cases/*.yaml, embedded in the binary at build time).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scenario.hpp"
#include "verify_report.hpp"
#include "smc/sim/output.hpp"
#include "smc/sim/simulate.hpp"
#include "smc/design/domain_check.hpp"

namespace smc::cases {

using Progress = std::function<void(double)>;

struct CaseRun {
  sim::SimResult result;
  nlohmann::json metrics;  // case-specific metrics and parameters (status ok or not)
};

struct SystemDef {
  std::string name;
  std::vector<ParamSpec> params;
  /// The sim.mode and sim.solver values this system really supports; others
  /// are refused when the scenario is loaded (exit 2).
  std::vector<std::string> modes{"continuous", "sampled"};
  std::vector<std::string> solvers{"dopri5", "rk4"};
  /// Columns whose final values make final_state_norm (the case's error
  /// state); empty when the case reports final_state_norm itself.
  std::vector<std::string> error_columns;
  std::function<CaseRun(const Scenario&, const Progress&)> run;
  /// The design checks of `smc verify` (empty: the system has none yet).
  std::function<VerifyReport(const Scenario&)> verify;
};

struct CaseInfo {
  std::string name;  // e.g. "wmr-ch4-circle"
  std::string file;  // e.g. "cases/wmr-ch4-circle.yaml"
  std::string yaml;  // the file's text
};

/// Built-in cases, in the order of the thesis (generated at build time).
const std::vector<CaseInfo>& builtin_cases();
/// The plotting script (tools/plot_case.py, embedded at build time).
const std::string& plot_script();

const std::vector<SystemDef>& systems();
const SystemDef* find_system(const std::string& name);
const CaseInfo* find_case(const std::string& name);

/// Load a built-in case by name, or a scenario file by path (*.yaml).
/// Throws InputError for an unknown case (listing the known ones).
Scenario load_case(const std::string& name_or_file, const std::vector<std::string>& overrides);

/// Load a scenario from its text (`source` names it in messages).
Scenario load_text(const std::string& yaml, const std::string& source, const std::vector<std::string>& overrides);

/// Run a loaded scenario. Throws InputError for inconsistent parameters.
CaseRun run_scenario(const Scenario& sc, const Progress& progress = {});

/// Run the design checks of a loaded scenario. Throws InputError if the
/// system has no checks.
VerifyReport verify_scenario(const Scenario& sc);

// ---- shared pieces of the systems ----
/// The sim.* keys every system has.
std::vector<ParamSpec> sim_params();
/// SimConfig from the sim.* keys and the scenario's run limits. Throws
/// InputError when a count derived from them (output rows, samples, rk4
/// steps) is not representable or above the limits.
sim::SimConfig sim_config(const Scenario& sc);
/// Sampling options of `smc verify` with the scenario's limits applied.
design::SamplingOptions sampling_options(const Scenario& sc);
/// Switching-law choice names.
std::vector<std::string> switching_choices();
/// Position-error metrics of the robot cases (spec/conventions.md).
void add_position_error_metrics(nlohmann::json& m, const sim::SimResult& r);
/// settling_time_2pct (last grid time with ||x|| > 0.02 ||x(0)||, from the
/// column x_norm; null if that still holds at the end), final_state_norm,
/// max_abs_u over the given control columns (spec/conventions.md).
void add_large_scale_metrics(nlohmann::json& m, const sim::SimResult& r, const std::vector<std::string>& u_cols);
/// Largest absolute value over the given columns.
double max_abs(const sim::SimResult& r, const std::vector<std::string>& cols);

// systems, one per file
SystemDef double_integrator_system();
SystemDef wmr_ch4_system();
SystemDef wmr_ch4_hw_system();
SystemDef wmr_ch5_system();
SystemDef dc_motor_system();
SystemDef platoon_system();
SystemDef cstr_system();

}  // namespace smc::cases
