// Scenario files: every parameter of a case, as YAML, validated against the
// parameter schema of the case's system. Errors name the file, line, column
// and key, or the violated condition with its equation number.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace smc::cases {

/// Bad input: unknown case or key, malformed file, out-of-range value (exit 2).
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class ParamType { Number, Choice };

/// One parameter of a system: its key, doc, and its admissible values.
struct ParamSpec {
  std::string key;
  ParamType type = ParamType::Number;
  std::string doc;
  std::vector<std::string> choices;  // for Choice
  /// Returns "" when v is admissible, else the violated condition, e.g.
  /// "c1 > 0.5 is required by the domain (4.8)".
  std::function<std::string(double)> check;
};

/// Common checks.
std::function<std::string(double)> positive(std::string why);
std::function<std::string(double)> nonnegative(std::string why);
std::function<std::string(double)> greater_than(double lo, std::string why);
std::function<std::string(double)> nonzero(std::string why);

struct ScenarioValue {
  std::string text;
  std::string where;  // "file:line:col" or "--set key=value"
};

class Scenario {
 public:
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
/// ("pi/4", "-pi", "3*pi/4"). nullopt if it is neither.
std::optional<double> parse_number(const std::string& text);

/// Load and validate a scenario. `schema` is looked up by the file's
/// `system` key; `overrides` are "key=value" strings from --set.
Scenario load_scenario(const std::string& yaml_text, const std::string& source,
                       const std::vector<std::string>& overrides,
                       const std::function<const std::vector<ParamSpec>*(const std::string&)>& schema_of,
                       const std::vector<std::string>& known_systems);

}  // namespace smc::cases
