// Scenario files: every parameter of a case, as YAML, validated against the
// parameter schema of the case's system. Errors name the file, line, column
// and key, or the violated condition with its equation number.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace smc::sim {
struct ControllerLink;  // sim/controller_tape.hpp
}

namespace smc::cases {

/// Bad input: unknown case or key, malformed file, out-of-range value (exit 2).
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class ParamType { Number, Choice };

/// One parameter of a system: its key, doc, and its admissible values.
/// " (did you mean 'x'?)" for the candidate closest to a mistyped name (by
/// edit distance, at most a third of its length, or one name a prefix of the
/// other), or "" when none is close. Hand-written: a few lines of
/// Levenshtein distance, for which no Debian package is worth a dependency.
std::string did_you_mean(const std::string& name, const std::vector<std::string>& candidates);

/// Refuses an override that is not key=value ("--set sim.T 5" passes "sim.T"
/// and leaves "5" as the case): the message shows the one-word form, with the
/// value when `next` is what the shell split off.
void check_override_syntax(const std::vector<std::string>& overrides, const std::string& next = "");

struct ParamSpec {
  std::string key;
  ParamType type = ParamType::Number;
  std::string doc;
  std::vector<std::string> choices;  // for Choice
  /// Returns "" when v is admissible, else the violated condition, e.g.
  /// "c1 > 0.5 is required by the domain (4.8)".
  std::function<std::string(double)> check;
  /// The value used when the scenario does not set the key ("" = required).
  std::string default_value{};
  /// The unit of a number ("s", "kg", "1" for dimensionless; "" for a choice).
  std::string unit{};
};

/// Common checks.
/// A count that becomes an integer (vehicles, samples): integer, lo <= v <= hi.
std::function<std::string(double)> count_in(double lo, double hi, std::string why);
std::function<std::string(double)> positive(std::string why);
std::function<std::string(double)> nonnegative(std::string why);
std::function<std::string(double)> greater_than(double lo, std::string why);
std::function<std::string(double)> nonzero(std::string why);

struct ScenarioValue {
  std::string text;
  std::string where;  // "file:line:col" or "--set key=value"
};

/// Limits of a run, set by the command line (not by the file): how much a
/// run may write, and how it is told to stop.
struct RunLimits {
  double max_output_bytes = 1e9;          // --max-output: trajectory.csv estimate, state memory
  std::function<bool()> stop_requested;   // SIGINT/SIGTERM in `smc run`
  bool controller_tape = false;           // record the sampled law's tape (`smc run --controller-tape`)
  /// Processor-in-the-loop (`smc run --pil`): the sampled law runs on the
  /// other side of this link, the plant here; null: the host's law.
  std::shared_ptr<sim::ControllerLink> controller_link;
  long max_steps = 100'000'000;           // solver steps of one run
  double steps_per_interval = 1000.0;     // --steps-per-interval: the adaptive solvers' budget (sim::SimConfig)
  long max_verify_samples = 10'000'000;   // quasi-random samples of one condition
  double max_state_bytes = 1e9;           // a system's state and workspace (platoon: --vehicles)
  double verify_effort = 1.0;             // scales grid, samples and refinement of smc verify
};

/// A sweep's sample (cases/sweep.hpp): its index, the sweep's seed, and the
/// seed of the uncertainty realisation the case draws from.
struct SampleInfo {
  long index = 0;
  std::uint64_t seed = 0;
  std::uint64_t realisation_seed = 0;
  std::uint64_t initial_seed = 0;  // for a case that draws its initial state itself
  bool initial_set = true;         // false: --no-initial-set, the scenario's initial state
};

class Scenario {
 public:
  RunLimits limits;
  /// Set when the scenario is sample `index` of a sweep (`smc sweep`, `smc
  /// run --sample K --seed S`): the case draws its uncertainty realisation
  /// from realisation_stream(*this) (sweep.hpp) instead of the fixed one.
  std::optional<SampleInfo> sample;
  std::string source;  // file name as shown in messages
  std::string case_name, title, thesis, system;
  std::map<std::string, ScenarioValue> values;
  std::map<std::string, double> numbers;  // parsed numbers

  double number(const std::string& key) const;
  const std::string& text(const std::string& key) const;
  /// Every parameter actually used, typed, for metrics.json.
  nlohmann::json parameters_json() const;
};

/// Parse a number: a decimal literal, or a multiple/fraction of pi
/// ("pi/4", "-pi", "3*pi/4"). nullopt if it is neither, or not finite
/// ("1e308*pi" overflows).
std::optional<double> parse_number(const std::string& text);

/// Scenario files larger than this are refused (a scenario is a few hundred bytes).
inline constexpr std::size_t kMaxScenarioBytes = 1 << 20;

/// Load and validate a scenario. YAML anchors and aliases are refused (a
/// scenario needs none, and an alias can expand without bound or refer to
/// itself); nesting deeper than yaml-cpp's guard (2000) is malformed. `schema` is looked up by the file's
/// `system` key; `overrides` are "key=value" strings from --set.
Scenario load_scenario(const std::string& yaml_text, const std::string& source,
                       const std::vector<std::string>& overrides,
                       const std::function<const std::vector<ParamSpec>*(const std::string&)>& schema_of,
                       const std::vector<std::string>& known_systems);

}  // namespace smc::cases
