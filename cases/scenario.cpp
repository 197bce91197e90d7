#include "scenario.hpp"

#include <algorithm>

#include <cmath>
#include <set>

#include <fmt/format.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>
#include <yaml-cpp/yaml.h>
#include <sstream>

namespace smc::cases {

namespace {

const std::set<std::string> kMetaKeys = {"case", "title", "thesis", "system"};

std::string where_of(const std::string& source, const YAML::Mark& m) {
  return fmt::format("{}:{}:{}", source, m.line + 1, m.column + 1);
}

void flatten(const YAML::Node& node, const std::string& prefix, const std::string& source,
             std::map<std::string, ScenarioValue>& out) {
  for (auto it = node.begin(); it != node.end(); ++it) {
    const YAML::Node kn = it->first;
    const std::string k = kn.as<std::string>();
    const std::string key = prefix.empty() ? k : prefix + "." + k;
    const YAML::Node v = it->second;  // a copy: it->second is a temporary
    if (v.IsMap()) {
      flatten(v, key, source, out);
    } else if (v.IsScalar()) {
      if (out.count(key))
        throw InputError(fmt::format("{}: duplicate key '{}'", where_of(source, kn.Mark()), key));
      out[key] = ScenarioValue{v.Scalar(), where_of(source, v.Mark())};
    } else {
      throw InputError(fmt::format("{}: key '{}' must be a number or a word, not a {}",
                                   where_of(source, v.Mark()), key,
                                   v.IsSequence() ? "list" : "empty value"));
    }
  }
}

/// Refuses anchors and aliases while the text is parsed as events, before
/// any node graph is built (a self-referencing alias makes a cycle, a small
/// alias bomb expands to gigabytes).
class NoAliases : public YAML::EventHandler {
 public:
  explicit NoAliases(std::string source) : source_(std::move(source)) {}
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t a) override { anchor(a); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override {
    throw InputError(fmt::format("{}: YAML aliases (*name) are not accepted in a scenario file: write the value out",
                                 where_of(source_, m)));
  }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t a, const std::string&) override { anchor(a, m); }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t a, YAML::EmitterStyle::value) override {
    anchor(a, m);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t a, YAML::EmitterStyle::value) override {
    anchor(a, m);
  }
  void OnMapEnd() override {}

 private:
  void anchor(YAML::anchor_t a, const YAML::Mark& m = YAML::Mark::null_mark()) {
    if (a != YAML::NullAnchor)
      throw InputError(fmt::format("{}: YAML anchors (&name) are not accepted in a scenario file: write the value out",
                                   where_of(source_, m)));
  }
  std::string source_;
};

std::string join_keys(const std::vector<ParamSpec>& schema) {
  std::string s;
  for (const auto& p : schema) s += "\n    " + p.key + (p.unit.empty() ? "" : " [" + p.unit + "]") + "  (" + p.doc + ")";
  return s;
}

}  // namespace

std::function<std::string(double)> positive(std::string why) {
  return [why](double v) { return v > 0.0 ? std::string() : "must be > 0 (" + why + ")"; };
}
std::function<std::string(double)> nonnegative(std::string why) {
  return [why](double v) { return v >= 0.0 ? std::string() : "must be >= 0 (" + why + ")"; };
}
std::function<std::string(double)> greater_than(double lo, std::string why) {
  return [lo, why](double v) {
    return v > lo ? std::string() : fmt::format("must be > {} ({})", lo, why);
  };
}
std::function<std::string(double)> count_in(double lo, double hi, std::string why) {
  return [lo, hi, why](double v) {
    if (v == std::floor(v) && v >= lo && v <= hi) return std::string();
    return fmt::format("must be an integer from {:.15g} to {:.15g} ({})", lo, hi, why);
  };
}
std::function<std::string(double)> nonzero(std::string why) {
  return [why](double v) { return v != 0.0 ? std::string() : "must not be 0 (" + why + ")"; };
}

std::optional<double> parse_number(const std::string& text_in) {
  std::string t;
  for (char c : text_in)
    if (c != ' ') t += c;
  if (t.empty()) return std::nullopt;
  auto plain = [](const std::string& s) -> std::optional<double> {
    if (s.empty()) return std::nullopt;
    std::size_t pos = 0;
    double v = 0.0;
    try {
      v = std::stod(s, &pos);
    } catch (...) {
      return std::nullopt;
    }
    if (pos != s.size() || !std::isfinite(v)) return std::nullopt;
    return v;
  };
  if (auto v = plain(t)) return v;
  // [sign][a*]pi[/b]
  const auto p = t.find("pi");
  if (p == std::string::npos) return std::nullopt;
  std::string pre = t.substr(0, p), post = t.substr(p + 2);
  double sgn = 1.0, a = 1.0, b = 1.0;
  if (!pre.empty() && (pre[0] == '-' || pre[0] == '+')) {
    sgn = pre[0] == '-' ? -1.0 : 1.0;
    pre = pre.substr(1);
  }
  if (!pre.empty()) {
    if (pre.back() != '*') return std::nullopt;
    auto v = plain(pre.substr(0, pre.size() - 1));
    if (!v) return std::nullopt;
    a = *v;
  }
  if (!post.empty()) {
    if (post[0] != '/') return std::nullopt;
    auto v = plain(post.substr(1));
    if (!v || *v == 0.0) return std::nullopt;
    b = *v;
  }
  const double v = sgn * a * 3.14159265358979323846 / b;
  if (!std::isfinite(v)) return std::nullopt;
  return v;
}

double Scenario::number(const std::string& key) const {
  auto it = numbers.find(key);
  if (it == numbers.end()) throw std::logic_error("scenario: no number '" + key + "'");
  return it->second;
}

const std::string& Scenario::text(const std::string& key) const {
  auto it = values.find(key);
  if (it == values.end()) throw std::logic_error("scenario: no key '" + key + "'");
  return it->second.text;
}

nlohmann::json Scenario::parameters_json() const {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [k, v] : values) {
    auto n = numbers.find(k);
    if (n != numbers.end()) j[k] = n->second;
    else j[k] = v.text;
  }
  return j;
}

namespace {

/// YAML allows no C0 control characters but tab, LF and CR; yaml-cpp 0.7
/// can loop forever on some of them (found by the fuzzer), so refuse them here.
void refuse_control_characters(const std::string& yaml_text, const std::string& source) {
  int line = 1, col = 1;
  for (const char ch : yaml_text) {
    const auto c = static_cast<unsigned char>(ch);
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f)
      throw InputError(fmt::format("{}:{}:{}: control character 0x{:02x}: a scenario file is text", source, line,
                                   col, c));
    if (c == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
}

/// The file's keys flattened to "a.b" with where each was written; aliases refused.
std::map<std::string, ScenarioValue> parse_flat(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    {
      std::istringstream in(yaml_text);
      YAML::Parser parser(in);
      NoAliases handler(source);
      parser.HandleNextDocument(handler);  // the first document, the one YAML::Load reads
    }
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{}:{}:{}: malformed YAML: {}", source, e.mark.line + 1,
                                 e.mark.column + 1, e.msg));
  }
  if (!root.IsMap())
    throw InputError(fmt::format("{}: a scenario file must be a YAML mapping of keys", source));
  std::map<std::string, ScenarioValue> flat;
  try {
    flatten(root, "", source, flat);
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{}:{}:{}: {}", source, e.mark.line + 1, e.mark.column + 1, e.msg));
  }
  return flat;
}

const ParamSpec* spec_in(const std::vector<ParamSpec>& schema, const std::string& key) {
  for (const auto& p : schema)
    if (p.key == key) return &p;
  return nullptr;
}

std::vector<std::string> keys_of(const std::vector<ParamSpec>& schema) {
  std::vector<std::string> k;
  for (const auto& p : schema) k.push_back(p.key);
  return k;
}

/// --set key=value over the file's values; the key must be a parameter of the system.
void apply_overrides(std::map<std::string, ScenarioValue>& flat, const std::vector<std::string>& overrides,
                     const std::vector<ParamSpec>& schema, const std::string& system) {
  for (const std::string& o : overrides) {
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError(fmt::format("--set {}: expected key=value", o));
    const std::string key = o.substr(0, eq);
    if (!spec_in(schema, key))
      throw InputError(fmt::format("--set {}: unknown key '{}' for system '{}'{}; valid keys:{}", o, key, system,
                                   did_you_mean(key, keys_of(schema)), join_keys(schema)));
    flat[key] = ScenarioValue{o.substr(eq + 1), "--set " + o};
  }
}

/// One parameter's value against its schema entry (a choice, or a number
/// passing the entry's check); numbers are stored in sc.numbers.
void validate(const ParamSpec& p, const ScenarioValue& v, Scenario& sc) {
  if (p.type == ParamType::Choice) {
    bool ok = false;
    for (const auto& c : p.choices) ok = ok || c == v.text;
    if (!ok) {
      std::string cs;
      for (const auto& c : p.choices) cs += (cs.empty() ? "" : ", ") + c;
      throw InputError(fmt::format("{}: {} = '{}' is not one of: {}", v.where, p.key, v.text, cs));
    }
    return;
  }
  const auto n = parse_number(v.text);
  if (!n)
    throw InputError(fmt::format("{}: {} = '{}' is not a number", v.where, p.key, v.text));
  if (p.check) {
    const std::string why = p.check(*n);
    if (!why.empty())
      throw InputError(fmt::format("{}: {} = {} {}", v.where, p.key, v.text, why));
  }
  sc.numbers[p.key] = *n;
}

}  // namespace

std::string did_you_mean(const std::string& name, const std::vector<std::string>& candidates) {
  auto distance = [](const std::string& a, const std::string& b) {  // Levenshtein, one row
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
      std::size_t diag = row[0];
      row[0] = i;
      for (std::size_t j = 1; j <= b.size(); ++j) {
        const std::size_t up = row[j];
        row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
        diag = up;
      }
    }
    return row[b.size()];
  };
  std::string best;
  std::size_t best_d = std::string::npos;
  for (const auto& c : candidates) {
    const bool prefix = !c.empty() && !name.empty() && (c.starts_with(name) || name.starts_with(c)) &&
                        std::min(c.size(), name.size()) >= 3;
    const std::size_t d = distance(name, c);
    if ((d <= std::max<std::size_t>(1, name.size() / 3) || prefix) && d < best_d) {
      best = c;
      best_d = d;
    }
  }
  return best.empty() ? "" : fmt::format(" (did you mean '{}'?)", best);
}

void check_override_syntax(const std::vector<std::string>& overrides, const std::string& next) {
  for (const std::string& o : overrides) {
    const auto eq = o.find('=');
    if (eq != std::string::npos && eq != 0) continue;
    const std::string value = !next.empty() && parse_number(next) ? next : "VALUE";
    throw InputError(fmt::format("--set {}: expected key=value as one word, e.g. --set {}={} (not --set {} {})", o,
                                 eq == 0 ? "KEY" : o, value, eq == 0 ? "KEY" : o, value));
  }
}

Scenario load_scenario(const std::string& yaml_text, const std::string& source,
                       const std::vector<std::string>& overrides,
                       const std::function<const std::vector<ParamSpec>*(const std::string&)>& schema_of,
                       const std::vector<std::string>& known_systems) {
  Scenario sc;
  sc.source = source;
  if (yaml_text.size() > kMaxScenarioBytes)
    throw InputError(fmt::format("{}: the file has {} bytes; a scenario file may have at most {}", source,
                                 yaml_text.size(), kMaxScenarioBytes));
  refuse_control_characters(yaml_text, source);
  std::map<std::string, ScenarioValue> flat = parse_flat(yaml_text, source);

  for (const char* k : {"case", "system"}) {
    if (!flat.count(k)) throw InputError(fmt::format("{}: missing key '{}'", source, k));
  }
  sc.case_name = flat["case"].text;
  sc.system = flat["system"].text;
  sc.title = flat.count("title") ? flat["title"].text : "";
  sc.thesis = flat.count("thesis") ? flat["thesis"].text : "";
  const std::vector<ParamSpec>* schema = schema_of(sc.system);
  if (!schema) {
    std::string known;
    for (const auto& s : known_systems) known += " " + s;
    throw InputError(fmt::format("{}: unknown system '{}'{}; known systems:{}\n  (a system of your own comes from a "
                                 "plug-in: smc --plugin NAME.smc.so, or its folder in SMC_PLUGIN_PATH)",
                                 flat["system"].where, sc.system, did_you_mean(sc.system, known_systems), known));
  }
  apply_overrides(flat, overrides, *schema, sc.system);
  for (const auto& [key, v] : flat) {
    if (kMetaKeys.count(key)) continue;
    if (!spec_in(*schema, key))
      throw InputError(fmt::format("{}: unknown key '{}' for system '{}'{}; valid keys:{}", v.where, key,
                                   sc.system, did_you_mean(key, keys_of(*schema)), join_keys(*schema)));
  }
  for (const auto& p : *schema) {
    auto it = flat.find(p.key);
    if (it == flat.end()) {
      if (p.default_value.empty())
        throw InputError(fmt::format("{}: missing key '{}' ({})", source, p.key, p.doc));
      it = flat.emplace(p.key, ScenarioValue{p.default_value, fmt::format("{}: default of {}", source, p.key)}).first;
    }
    validate(p, it->second, sc);
  }
  for (auto& [k, v] : flat)
    if (!kMetaKeys.count(k)) sc.values[k] = v;
  return sc;
}

}  // namespace smc::cases
