// The case studies: systems (a closed loop + its parameter schema) and the
// built-in scenario files (cases/*.yaml, embedded in the binary at build time).
#pragma once

#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "params.hpp"
#include "scenario.hpp"
#include "verify_report.hpp"
#include "smc/sim/controller_tape.hpp"
#include "smc/sim/output.hpp"
#include "smc/sim/run_types.hpp"
#include "smc/sim/signals.hpp"
#include "smc/design/domain_check.hpp"
#include "smc/version.hpp"

namespace smc::cases {

using Progress = std::function<void(double)>;

struct CaseRun {
  sim::SimResult result;
  nlohmann::json metrics;  // case-specific metrics and parameters (status ok or not)
  /// What the sampled controller read and computed at every sample (systems
  /// whose law the firmware runs, in sampled mode; else null).
  std::shared_ptr<sim::ControllerTape> tape;
  /// A decentralised law's tapes, one per subsystem (controller_tape_1.bin, ...):
  /// what each subsystem's firmware image reads and computes; else empty.
  std::vector<std::shared_ptr<sim::ControllerTape>> subsystem_tapes;
};

/// A figure the case declares and the generic plotter (tools/plot_case.py)
/// draws: stacked panels, each some columns of trajectory.csv against one.
/// A column or label holding "{i}" is a family over subsystems: it is drawn
/// for i = 1, 2, ... while the column exists (so a platoon with any number of
/// recorded vehicles needs one declaration), and all series of one i share
/// a colour (a gap and its safe distance, say).
/// A straight line y = slope x + intercept drawn across a panel (a sliding
/// line in a phase plane, say).
struct FigureLine {
  double slope = 0.0, intercept = 0.0;
  std::string label;
  std::string style = "k--";
};
struct FigurePanel {
  std::vector<std::string> y;  // columns, e.g. "CA{i}"
  std::string ylabel;          // with units, e.g. "theta (rad)"
  std::string x = "t";
  std::string xlabel = "t (s)";
  std::vector<std::string> labels = {};  // legend per column, TeX allowed (default: the column names)
  std::vector<std::string> styles = {};  // matplotlib line style per column, e.g. "--" (default: solid)
  /// The x column per y column (default: all against `x`): an x-y plane with
  /// a path and its reference, qy against qx and qry against qrx.
  std::vector<std::string> xs = {};
  bool equal_aspect = false;           // the same scale on both axes (x-y planes)
  bool start_markers = false;          // mark each path's first point
  std::vector<FigureLine> lines = {};  // straight lines across the panel
};
struct FigureSpec {
  std::string file;   // e.g. "cart_pole_states.png"
  std::string title;  // e.g. "states under (5.27)"
  std::vector<FigurePanel> panels;
};

/// A column of trajectory.csv: its unit and meaning, listed in metrics.json
/// ("columns") for the user who reads the file in MATLAB, Python or a
/// spreadsheet (sim/output.hpp).
using sim::ColumnDoc;  // sim/output.hpp

/// The firmware `smc export` writes for a system whose law is the GRF SMC
/// (5.27) on its state (sim::GrfLaw): `header` (in the project's laws/
/// folder, bare metal: core, model and control headers only) defines in
/// namespace smc_case
///   inline constexpr const char* kLaw;   // the tape's law name, <= 23 characters
///   Model make_model();  Controller make_controller();   // from the constants below
/// and the generic step firmware/laws/grf_state.hpp runs it: inputs (t, x),
/// outputs (u, sigma), the tape sim::GrfLaw records in a sampled run.
struct FirmwareLaw {
  std::string header;
  /// The constants of smc_case.hpp the header reads (fw_number, fw_switching):
  /// the scenario's values with 17 significant digits, so the double build
  /// computes what the host computed, bit for bit.
  std::function<std::string(const Scenario&)> constants;
  /// Files the project needs beyond smc's (a plug-in's law and model
  /// headers, by smc_add_system(... FIRMWARE ...)): path in the project, text.
  std::vector<std::pair<std::string, std::string>> files = {};
  /// The step that runs the law, a file of the project's laws/ included after
  /// `header`: grf_state.hpp for a GrfSmc on the state; empty when `header`
  /// defines smc_fw::Law itself (a decentralised law's own step, say).
  std::string step = "grf_state.hpp";
  /// A decentralised law: its number of subsystems in the scenario, one image
  /// each (-DSMC_SUBSYSTEM=i); `constants` then defines kSubsystems. Unset: a
  /// centralised law, one image.
  std::function<int(const Scenario&)> subsystems = {};
};
/// A constant of smc_case.hpp: `inline constexpr double name = v;  // what`.
std::string fw_number(const std::string& name, double v, const std::string& what);
/// `inline constexpr smc::SwitchingKind kSwitching = ...;` for a switching choice.
std::string fw_switching(const std::string& choice);

/// The column docs of a declared signal list (sim/signals.hpp): the
/// SystemDef's `columns` from the same declarations the loop records.
template <class Plant, class Controller, class Context>
std::vector<ColumnDoc> columns_of(const sim::SignalList<Plant, Controller, Context>& signals) {
  std::vector<ColumnDoc> d;
  for (const auto& s : signals) d.push_back({s.name, s.unit, s.meaning});
  return d;
}
/// The same from a layout with per-subsystem groups (their "{i}" patterns).
template <class Plant, class Controller, class Context>
std::vector<ColumnDoc> columns_of(const sim::SignalLayout<Plant, Controller, Context>& layout) {
  return layout.template docs<ColumnDoc>();
}

/// One key of a system's declared initial set: a sweep draws it uniformly
/// in [v + lo, v + hi] around the scenario's value v (docs/sweeps.md).
struct InitialRange {
  std::string key;
  double lo = 0.0, hi = 0.0;
};

struct SystemDef {
  std::string name;
  std::vector<ParamSpec> params;
  /// The sim.mode and sim.solver values this system really supports; others
  /// are refused when the scenario is loaded (exit 2). Every loop on
  /// sim::FeedbackLoop whose parts are written on the scalar takes all three
  /// solvers (rosenbrock4: the Jacobian by autodiff, sim/ad_jacobian.hpp); a
  /// discrete law (a PI) only runs sampled.
  std::vector<std::string> modes{"continuous", "sampled"};
  std::vector<std::string> solvers{"dopri5", "rk4", "rosenbrock4"};
  /// Columns whose final values make final_state_norm (the case's error
  /// state); empty when the case reports final_state_norm itself.
  std::vector<std::string> error_columns;
  /// Every column the system writes, documented (a test checks that every
  /// column of every built-in case matches one entry).
  std::vector<ColumnDoc> columns;
  std::function<CaseRun(const Scenario&, const Progress&)> run;
  /// Figures drawn by the generic plotter (tools/plot_case.py, which has no
  /// per-case code): fixed, or, when `figures_for` is set, chosen by the
  /// scenario (the thesis numbers the chapter-5 figures by the reference
  /// curve; a sliding line's slope is a parameter).
  std::vector<FigureSpec> figures;
  std::function<std::vector<FigureSpec>(const Scenario&)> figures_for;
  /// The design checks of `smc verify` (empty: the system has none yet).
  std::function<VerifyReport(const Scenario&)> verify;
  /// The firmware of `smc export` (none: the law is not exported).
  std::optional<FirmwareLaw> firmware;
  /// The initial set a sweep draws from (`smc sweep`): keys of the initial
  /// state with offsets around the scenario's values, inside the domain.
  std::vector<InitialRange> initial_set = {};
  /// The run draws a random admissible uncertainty realisation when the
  /// scenario is a sweep's sample (Scenario::sample; sweep.hpp).
  bool random_realisation = false;
  /// The run draws its initial state itself from initial_state_stream
  /// (sweep.hpp), its initial state not being a key (the platoon's).
  bool draws_initial_state = false;
};

struct CaseInfo {
  std::string name;  // e.g. "wmr-ch4-circle"
  std::string file;  // e.g. "cases/wmr-ch4-circle.yaml"
  std::string yaml;  // the file's text
};

/// Built-in cases, in the order of the thesis: every cases/*.yaml, found by
/// the build (a glob) and embedded at build time.
const std::vector<CaseInfo>& builtin_cases();
/// The same, in the order the build found them (generated, tools/embed.cmake).
const std::vector<CaseInfo>& builtin_cases_as_found();
/// The plotting script (tools/plot_case.py, embedded at build time).
const std::string& plot_script();

/// Every registered system: the built-in ones, sorted by name, then those of
/// each plug-in in the order they were loaded (a deque: loading a plug-in
/// does not move the systems found before).
const std::deque<SystemDef>& systems();
const SystemDef* find_system(const std::string& name);
const CaseInfo* find_case(const std::string& name);

/// Load a built-in case by name, or a scenario file by path (*.yaml).
/// Throws InputError for an unknown case (listing the known ones).
Scenario load_case(const std::string& name_or_file, const std::vector<std::string>& overrides);

/// Load a scenario from its text (`source` names it in messages).
Scenario load_text(const std::string& yaml, const std::string& source, const std::vector<std::string>& overrides);

/// Run a loaded scenario. Throws InputError for inconsistent parameters.
CaseRun run_scenario(const Scenario& sc, const Progress& progress = {});

/// The "violations" of metrics.json: the conditions a run's result must meet
/// that it breaks, each {condition, message[, t]}: a platoon's safe spacing
/// (a column min_spacing_margin below 0), settling within 2 % (metric
/// settling_time_2pct null), the reaching time ||sigma0||/eta of (5.32).
/// `smc run --strict` exits 1 when there is one.
nlohmann::json violations_of(const nlohmann::json& metrics, const sim::SimResult& r);

/// Run the design checks of a loaded scenario. Throws InputError if the
/// system has no checks.
VerifyReport verify_scenario(const Scenario& sc);

// ---- shared pieces of the systems ----
/// SimConfig from the sim.* keys and the scenario's run limits. Throws
/// InputError when a count derived from them (output rows, samples, rk4
/// steps) is not representable or above the limits.
sim::SimConfig sim_config(const Scenario& sc);
/// A controller tape of `width` values a sample, recorded in memory and
/// written beside trajectory.csv: both together must fit the output limit
/// (--max-output); InputError naming the sizes otherwise.
void require_tape_fits(const Scenario& sc, const sim::SimConfig& cfg, std::size_t columns, std::size_t width);
/// The controller tape of a law on the state, (t, x) -> (u, sigma) (sim::state_tape),
/// when the run is sampled and `smc run --controller-tape` asked for it (checked
/// against the output limits with require_tape_fits); null otherwise. `columns`:
/// the number of trajectory columns.
/// The scenario's processor-in-the-loop link (RunLimits::controller_link) for
/// a law whose tape is `tape` (the same name and sizes: the firmware runs this
/// law), or null without one; throws InputError when the firmware on the other
/// side runs another law, or when the run is not sampled.
std::shared_ptr<sim::ControllerLink> controller_link_for(const Scenario& sc, bool sampled, const sim::ControllerTape& tape);

std::shared_ptr<sim::ControllerTape> state_tape_for(const Scenario& sc, const sim::SimConfig& cfg, std::size_t columns,
                                                    std::string law, std::vector<std::string> x,
                                                    std::vector<std::string> u);
/// The same for a decentralised law of n subsystems, one tape per subsystem:
/// law name `law` + "-s" + i, inputs (t, x_i), outputs (u_i, sigma_i), the
/// names with "{i}" replaced by i (1-based); empty when not asked for.
std::vector<std::shared_ptr<sim::ControllerTape>> subsystem_tapes_for(const Scenario& sc, const sim::SimConfig& cfg,
                                                                      std::size_t columns, const std::string& law, int n,
                                                                      const std::vector<std::string>& x,
                                                                      const std::vector<std::string>& u);
/// Sampling options of `smc verify` with the scenario's limits applied.
design::SamplingOptions sampling_options(const Scenario& sc);
/// Switching-law choice names.
std::vector<std::string> switching_choices();
/// The robot cases' x-y plane: the path q and the reference q_r (dashed),
/// each against its own x, equal axes, both starts marked.
FigurePanel robot_xy_panel(const std::string& reference_label, const std::string& robot_label);
/// A phase portrait: column `y` against column `x` ("{i}" families allowed:
/// one path per subsystem, labelled `label` with {i} replaced), the start of
/// each path marked, straight lines (a sliding line, say) drawn across.
FigureSpec phase_portrait(std::string file, std::string title, std::string x, std::string xlabel, std::string y,
                          std::string ylabel, std::string label = "", std::vector<FigureLine> lines = {});
// the metrics helpers and column docs are sim/output.hpp's
using sim::add_chattering_metrics;
using sim::add_large_scale_metrics;
using sim::add_max_abs_u;
using sim::add_position_error_metrics;
using sim::add_string_stability_metrics;
using sim::column_table;
using sim::find_column_doc;
using sim::max_abs;

/// The "figures" of metrics.json: the declarations tools/plot_case.py draws.
nlohmann::json figures_json(const std::vector<FigureSpec>& figures);


/// Self-registration: a system's .cpp file says
///   SMC_REGISTER_SYSTEM(my_system);   // SystemDef my_system();
/// at namespace scope and nothing else needs editing (smc_cases is a shared
/// library linked whole, so every case file's registrar runs; a plug-in's run
/// when smc loads it).
struct SystemRegistrar {
  explicit SystemRegistrar(SystemDef (*make)());
};
#define SMC_REGISTER_SYSTEM(make) \
  static const ::smc::cases::SystemRegistrar smc_system_registrar_##make { &make }

// ---- plug-ins: a user's systems, built against the installed smc ----
/// What a plug-in was built against, returned by its entry point
/// smc_plugin_info() (written by smc_add_system, cmake/smcPlugin.cmake): the
/// smc version of its headers and the sizes of the types it shares with the
/// smc that loads it (the registry's, the scenario's, the engine's). A plug-in whose info differs is refused before any of
/// its systems is made. The first member stays a version string in every
/// release, so an older or newer plug-in is still named correctly.
struct PluginInfo {
  const char* smc_version;
  std::size_t system_def_size, scenario_size, case_run_size, verify_report_size, sim_config_size, sim_result_size;
};
/// This build's PluginInfo (inline: in a plug-in it is compiled from the
/// plug-in's headers, in smc from smc's).
inline PluginInfo this_build_info() {
  return {SMC_VERSION_STRING, sizeof(SystemDef),        sizeof(Scenario),      sizeof(CaseRun),
          sizeof(VerifyReport), sizeof(sim::SimConfig), sizeof(sim::SimResult)};
}
// The values are written out here, not taken from this_build_info(): an
// inline function may be bound to smc's own exported copy at run time (no
// inlining at -O0), which would report smc's sizes instead of the plug-in's.
#define SMC_PLUGIN_ENTRY()                                                                              \
  extern "C" __attribute__((visibility("default"))) ::smc::cases::PluginInfo smc_plugin_info() {        \
    return {SMC_VERSION_STRING,          sizeof(::smc::cases::SystemDef),    sizeof(::smc::cases::Scenario),   \
            sizeof(::smc::cases::CaseRun), sizeof(::smc::cases::VerifyReport), sizeof(::smc::sim::SimConfig), \
            sizeof(::smc::sim::SimResult)};                                                                   \
  }

/// Loads a plug-in (a shared object built by smc_add_system) and registers
/// its systems; returns their names. Loading a file again does nothing.
/// Throws InputError naming the file when it cannot be loaded, was built
/// against another smc, has no systems, or registers a name that is taken.
std::vector<std::string> load_plugin(const std::string& file);
/// The directories searched for plug-ins, in order: those of the
/// environment variable SMC_PLUGIN_PATH (separated by ':'), then
/// LIBDIR/smc/plugins of this installation (beside libsmc_cases.so).
std::vector<std::string> plugin_search_path();
/// Loads every *.smc.so in plugin_search_path() (sorted by name in each
/// directory). A file that is refused does not stop the others: the returned
/// messages say which and why (the caller warns; a scenario that needs its
/// system then says it is unknown).
std::vector<std::string> load_plugins_on_search_path();
struct LoadedPlugin {
  std::string file;
  std::vector<std::string> systems;
};
const std::vector<LoadedPlugin>& loaded_plugins();
/// "built-in", or the plug-in file a system came from.
const std::string& system_origin(const std::string& system);

namespace detail {  // the registry's bookkeeping for the plug-in loader
std::size_t registered_makers();
void drop_makers_from(std::size_t n);
std::vector<std::string> make_systems_from(std::size_t n, const std::string& origin);
/// While a plug-in is being loaded, systems() makes no pending maker (the
/// plug-in's are made only after its version was checked).
void set_loading(const std::string& file);
const std::string& origin_of(const std::string& system);
}  // namespace detail

/// The case files in the order of the thesis: by the section number that
/// starts their `thesis:` value ("5.5.2, (5.59)..."), then by name; files
/// without one (a user's own system) come last.
std::vector<CaseInfo> in_thesis_order(std::vector<CaseInfo> cases);

}  // namespace smc::cases
