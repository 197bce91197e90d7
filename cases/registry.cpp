#include "registry.hpp"

#include <algorithm>
#include <deque>
#include <mutex>
#include <cmath>
#include <optional>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "smc/design/linear.hpp"
#include "switching_from.hpp"

namespace smc::cases {

namespace {
/// The makers registered by the case files and the plug-ins (function-local
/// statics: the registrars run during static initialisation, in no
/// particular order, and a plug-in's when it is loaded).
struct Registry {
  std::mutex m;
  std::vector<SystemDef (*)()> makers;
  std::size_t made = 0;         // makers[0, made) are in defs
  std::deque<SystemDef> defs;   // a deque: a plug-in's systems append without moving the others
  std::vector<std::string> origin;  // per def: "built-in" or the plug-in's file
  std::string loading;          // the plug-in being loaded ("" otherwise): its makers wait for the version check
};
Registry& registry() {
  static Registry r;
  return r;
}
}  // namespace

SystemRegistrar::SystemRegistrar(SystemDef (*make)()) {
  Registry& r = registry();
  std::lock_guard lock(r.m);
  r.makers.push_back(make);
}

namespace detail {
std::size_t registered_makers() {
  Registry& r = registry();
  std::lock_guard lock(r.m);
  return r.makers.size();
}
void drop_makers_from(std::size_t n) {
  Registry& r = registry();
  std::lock_guard lock(r.m);
  if (r.made > n) throw std::logic_error("drop_makers_from: systems already made");
  r.makers.resize(std::min(n, r.makers.size()));
}
void set_loading(const std::string& file) {
  Registry& r = registry();
  std::lock_guard lock(r.m);
  r.loading = file;
}
std::vector<std::string> make_systems_from(std::size_t n, const std::string& origin) {
  Registry& r = registry();
  std::vector<SystemDef (*)()> pending;
  std::size_t first = 0;
  {
    std::lock_guard lock(r.m);
    first = std::max(n, r.made);
    for (std::size_t i = first; i < r.makers.size(); ++i) pending.push_back(r.makers[i]);
  }
  // the makers run outside the lock: one may look up another system
  std::vector<SystemDef> fresh;
  for (auto* make : pending) {
    try {
      fresh.push_back(make());
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {
      throw InputError(fmt::format("{}{}: making its systems failed: {}", origin == "built-in" ? "" : "plug-in ",
                                   origin, e.what()));
    }
  }
  std::lock_guard lock(r.m);
  std::sort(fresh.begin(), fresh.end(), [](const SystemDef& a, const SystemDef& b) { return a.name < b.name; });
  std::vector<std::string> names;
  for (std::size_t i = 0; i < fresh.size(); ++i) {
    for (std::size_t j = 0; j < r.defs.size(); ++j)
      if (r.defs[j].name == fresh[i].name)
        throw InputError(fmt::format("plug-in {}: system '{}' is registered already (by {}); rename the plug-in's "
                                     "system (SystemDef::name)",
                                     origin, fresh[i].name,
                                     r.origin[j] == "built-in" ? "smc itself" : "plug-in " + r.origin[j]));
    if (i && fresh[i].name == fresh[i - 1].name)
      throw InputError(fmt::format("{}: two systems registered as '{}'", origin, fresh[i].name));
    names.push_back(fresh[i].name);
  }
  for (auto& d : fresh) {
    r.defs.push_back(std::move(d));
    r.origin.push_back(origin);
  }
  r.made = first + pending.size();
  return names;
}
const std::string& origin_of(const std::string& system) {
  static const std::string none;
  Registry& r = registry();
  for (std::size_t j = 0; j < r.defs.size(); ++j)
    if (r.defs[j].name == system) return r.origin[j];
  return none;
}
}  // namespace detail

const std::deque<SystemDef>& systems() {
  Registry& r = registry();
  bool pending = false;
  {
    std::lock_guard lock(r.m);
    pending = r.made < r.makers.size();
  }
  if (pending) {
    bool loading = false;
    {
      std::lock_guard lock(r.m);
      loading = !r.loading.empty();
    }
    if (!loading) detail::make_systems_from(0, "built-in");  // the case files, at first use
  }
  return r.defs;
}

const std::vector<CaseInfo>& builtin_cases() {
  static const std::vector<CaseInfo> c = in_thesis_order(builtin_cases_as_found());
  return c;
}

std::vector<CaseInfo> in_thesis_order(std::vector<CaseInfo> cases) {
  // "5.5.2, (5.59)-(5.60); ..." -> {5, 5, 2}; no section -> sorts last
  auto section = [](const CaseInfo& c) {
    std::vector<int> sec;
    std::size_t p = c.yaml.find("\nthesis:");
    if (p == std::string::npos) return std::vector<int>{1 << 30};
    p += 9;
    while (p < c.yaml.size() && (c.yaml[p] == ' ' || c.yaml[p] == '"' || c.yaml[p] == '\'')) ++p;
    int n = -1;
    for (; p < c.yaml.size(); ++p) {
      const char ch = c.yaml[p];
      if (ch >= '0' && ch <= '9') n = (n < 0 ? 0 : 10 * n) + (ch - '0');
      else if (ch == '.' && n >= 0) { sec.push_back(n); n = -1; }
      else break;
    }
    if (n >= 0) sec.push_back(n);
    if (sec.empty()) sec.push_back(1 << 30);
    return sec;
  };
  std::stable_sort(cases.begin(), cases.end(), [&](const CaseInfo& a, const CaseInfo& b) {
    const auto sa = section(a), sb = section(b);
    return sa != sb ? sa < sb : a.name < b.name;
  });
  return cases;
}

const SystemDef* find_system(const std::string& name) {
  for (const auto& s : systems())
    if (s.name == name) return &s;
  return nullptr;
}

const CaseInfo* find_case(const std::string& name) {
  for (const auto& c : builtin_cases())
    if (c.name == name) return &c;
  return nullptr;
}

Scenario load_case(const std::string& name_or_file, const std::vector<std::string>& overrides) {
  // "--set sim.T 5": the 5 became the case; say how to write the override first
  if (!find_case(name_or_file)) check_override_syntax(overrides, name_or_file);
  std::string text, source;
  const bool is_file = name_or_file.size() > 5 &&
                       (name_or_file.ends_with(".yaml") || name_or_file.ends_with(".yml"));
  if (const CaseInfo* c = find_case(name_or_file)) {
    text = c->yaml;
    source = c->file;
  } else if (is_file) {
    std::ifstream in(name_or_file);
    if (!in) throw InputError(fmt::format("{}: cannot open scenario file", name_or_file));
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
    source = name_or_file;
  } else {
    std::string known;
    std::vector<std::string> names;
    for (const auto& bc : builtin_cases()) {
      known += "\n    " + bc.name;
      names.push_back(bc.name);
    }
    throw InputError(fmt::format("unknown case '{}'{}; known cases:{}\n(or give a scenario file ending in .yaml)",
                                 name_or_file, did_you_mean(name_or_file, names), known));
  }
  return load_text(text, source, overrides);
}

Scenario load_text(const std::string& text, const std::string& source, const std::vector<std::string>& overrides) {
  std::vector<std::string> names;
  for (const auto& s : systems()) names.push_back(s.name);
  Scenario sc = load_scenario(
      text, source, overrides,
      [](const std::string& sys) -> const std::vector<ParamSpec>* {
        const SystemDef* d = find_system(sys);
        return d ? &d->params : nullptr;
      },
      names);
  // Every mode and solver a system accepts is real: refuse the others here.
  const SystemDef* d = find_system(sc.system);
  auto supported = [&](const char* key, const std::vector<std::string>& ok) {
    auto it = sc.values.find(key);
    if (it == sc.values.end()) return;
    for (const auto& v : ok)
      if (v == it->second.text) return;
    std::string list;
    for (const auto& v : ok) list += (list.empty() ? "" : ", ") + v;
    throw InputError(fmt::format("{}: {} = {} is not supported by system '{}': use {} = {}", it->second.where, key,
                                 it->second.text, sc.system, key, list));
  };
  supported("sim.mode", d->modes);
  supported("sim.solver", d->solvers);
  return sc;
}

nlohmann::json violations_of(const nlohmann::json& m, const sim::SimResult& r) {
  nlohmann::json v = nlohmann::json::array();
  const std::string tu = m.value("time_unit", std::string("s"));
  // the safe spacing of a platoon ((6.61), (8.48)): the first time the margin is negative
  if (const std::size_t c = r.column("min_spacing_margin"); c < r.columns.size()) {
    const std::size_t ct = r.column("t");
    for (std::size_t k = 0; k < r.rows; ++k)
      if (r.at(k, c) < 0.0) {
        const std::string eq = m.value("safe_distance", std::string("(6.61)"));
        double worst = 0.0;
        for (std::size_t j = 0; j < r.rows; ++j) worst = std::min(worst, r.at(j, c));
        v.push_back({{"condition", "safe spacing " + eq},
                     {"t", r.at(k, ct)},
                     {"message", fmt::format("a gap is below the safe distance {} from t = {:.4g} {} on (min margin "
                                             "{:.4g} m)",
                                             eq, r.at(k, ct), tu, worst)}});
        break;
      }
  }
  // settling: ||x|| still above 2 % of ||x0|| at the end
  if (m.contains("settling_time_2pct") && m["settling_time_2pct"].is_null())
    v.push_back({{"condition", "settling (2 %)"},
                 {"message", "NOT settled: ||x|| > 2% of ||x0|| at the end of the run"}});
  // the super-twisting law (docs/super-twisting.md): Levant's gain conditions, and |d'| <= L along the run
  if (m.contains("sta_gain_margin") && m["sta_gain_margin"].is_number() && !(m["sta_gain_margin"].get<double>() > 0.0))
    v.push_back({{"condition", "super-twisting gains (Levant 1998)"},
                 {"message", fmt::format("k1 = {:.4g}, k2 = {:.4g} do not meet k2 > L and k1^2 >= 4 L (k2 + L)/(k2 - L) "
                                         "for L = {:.4g} (margin {:.4g})",
                                         m.value("sta_k1", NAN), m.value("sta_k2", NAN), m.value("sta_L", NAN),
                                         m["sta_gain_margin"].get<double>())}});
  if (m.contains("perturbation_rate_within_L") && !m["perturbation_rate_within_L"].get<bool>()) {
    const auto& from = m["perturbation_rate_within_L_from"];
    v.push_back({{"condition", "super-twisting rate |d'| <= L"},
                 {"message", fmt::format("|d'| reaches {:.4g} > L = {:.4g} at t = {:.4g} {}{}",
                                         m["perturbation_rate_max"].is_number() ? m["perturbation_rate_max"].get<double>() : INFINITY,
                                         m.value("sta_L", NAN), m.value("perturbation_rate_at", NAN), tu,
                                         from.is_number() ? fmt::format("; it holds from t = {:.4g} {} on", from.get<double>(), tu)
                                                          : std::string("; it does not hold at the end"))}});
  }
  // the reaching time promised by (5.32), ||sigma0||/eta
  if (m.contains("reaching_bound") && m["reaching_bound"].is_number() && m.contains("reaching_time")) {
    const double bound = m["reaching_bound"].get<double>();
    const bool reached = m["reaching_time"].is_number();
    const double tr = reached ? m["reaching_time"].get<double>() : NAN;
    const double end = m.value("stop_time", 0.0);
    if ((reached && tr > bound * (1.0 + 1e-9) + 1e-12) || (!reached && end > bound))
      v.push_back({{"condition", "reaching time (5.32)"},
                   {"message", reached ? fmt::format("reached the surface at t = {:.4g} {}, after ||sigma0||/eta = "
                                                     "{:.4g} {}",
                                                     tr, tu, bound, tu)
                                       : fmt::format("the surface is not reached by t = {:.4g} {}, past "
                                                     "||sigma0||/eta = {:.4g} {}",
                                                     end, tu, bound, tu)}});
  }
  return v;
}

CaseRun run_scenario(const Scenario& sc, const Progress& progress) {
  const SystemDef* d = find_system(sc.system);
  if (!d) throw InputError("unknown system " + sc.system);
  CaseRun run;
  try {
    run = d->run(sc, progress);
  } catch (const design::DesignError& e) {
    throw InputError(fmt::format("{}: the design of the case fails for these parameters: {}", sc.source, e.what()));
  }
  if (run.result.reason == sim::StopReason::TooLarge)
    throw InputError(fmt::format("{}: refused before simulating: {}.\n  Change sim.output_dt, sim.T or sim.Ts (or the "
                                 "platoon's --vehicles), or raise --max-output",
                                 sc.source, run.result.message));
  nlohmann::json m = sim::common_metrics(sc.case_name, run.result);
  m.update(run.metrics);
  if (!m.contains("final_state_norm") && !d->error_columns.empty() && run.result.rows) {
    double n2 = 0.0;
    for (const auto& c : d->error_columns) {
      const double v = run.result.at(run.result.rows - 1, run.result.column(c));
      n2 += v * v;
    }
    m["final_state_norm"] = std::sqrt(n2);
    m["final_state_columns"] = d->error_columns;
  }
  m["system"] = sc.system;
  m["parameters"] = sc.parameters_json();
  if (sc.sample)  // a sweep's sample (sweep.hpp): what `smc run --sample K --seed S` reproduces
    m["sample"] = {{"index", sc.sample->index},
                   {"seed", sc.sample->seed},
                   {"random_realisation", d->random_realisation}};
  for (const auto& p : d->params)
    if (p.key == "sim.T") m["time_unit"] = p.unit;  // "h" for the CSTR
  if (m.contains("max_abs_u_columns")) {  // the unit of max |u|: one, or "mixed" (v in m/s, omega in rad/s)
    std::string unit;
    for (const auto& [c, v] : m["max_abs_u_columns"].items()) {
      const auto doc = find_column_doc(d->columns, c);
      const std::string u = doc ? doc->unit : "";
      unit = unit.empty() || unit == u ? u : "mixed";
    }
    m["max_abs_u_unit"] = unit;
  }
  if (!m.contains("chattering_index") && m.contains("max_abs_u_columns")) {  // sim/output.hpp, over the sliding phase
    std::vector<std::string> u;
    for (const auto& [c, v] : m["max_abs_u_columns"].items()) u.push_back(c);
    const bool reached = m.contains("reaching_time") && m["reaching_time"].is_number();
    sim::add_chattering_metrics(m, run.result, u, reached ? m["reaching_time"].get<double>() : -INFINITY);
  }
  const std::vector<FigureSpec> declared = d->figures_for ? d->figures_for(sc) : d->figures;
  if (!declared.empty()) m["figures"] = figures_json(declared);  // for the generic plotter
  m["columns"] = column_table(d->columns, run.result.columns);
  m["violations"] = violations_of(m, run.result);
  run.metrics = std::move(m);
  return run;
}

std::string fw_number(const std::string& name, double v, const std::string& what) {
  return fmt::format("inline constexpr double {} = {:.17g};  // {}\n", name, v, what);
}

std::string fw_switching(const std::string& choice) {
  return fmt::format("inline constexpr smc::SwitchingKind kSwitching = {};  // controller.switching: {}\n",
                     switching_enum_name(switching_kind(choice)), choice);
}

nlohmann::json figures_json(const std::vector<FigureSpec>& figures) {
  nlohmann::json figs = nlohmann::json::array();
  for (const auto& f : figures) {
    nlohmann::json panels = nlohmann::json::array();
    for (const auto& p : f.panels) {
      nlohmann::json panel = {{"x", p.x}, {"y", p.y}, {"xlabel", p.xlabel}, {"ylabel", p.ylabel}};
      // the optional fields only when set: the plotter has defaults for them
      if (!p.labels.empty()) panel["labels"] = p.labels;
      if (!p.styles.empty()) panel["styles"] = p.styles;
      if (!p.xs.empty()) panel["xs"] = p.xs;
      if (p.equal_aspect) panel["equal_aspect"] = true;
      if (p.start_markers) panel["start_markers"] = true;
      for (const auto& l : p.lines)
        panel["lines"].push_back({{"slope", l.slope}, {"intercept", l.intercept}, {"label", l.label}, {"style", l.style}});
      panels.push_back(panel);
    }
    figs.push_back({{"file", f.file}, {"title", f.title}, {"panels", panels}});
  }
  return figs;
}

VerifyReport verify_scenario(const Scenario& sc) {
  const SystemDef* d = find_system(sc.system);
  if (!d) throw InputError("unknown system " + sc.system);
  if (!d->verify)
    throw InputError(fmt::format("{}: system '{}' has no design checks yet", sc.source, sc.system));
  VerifyReport r;
  try {
    r = d->verify(sc);
  } catch (const design::DesignError& e) {
    throw InputError(fmt::format("{}: the design of the case fails for these parameters: {}", sc.source, e.what()));
  }
  r.case_name = sc.case_name;
  return r;
}

sim::SimConfig sim_config(const Scenario& sc) {
  const SimParams p = read_params<SimParams>(sc);
  sim::SimConfig c;
  c.mode = p.mode == "sampled" ? sim::Mode::Sampled : sim::Mode::Continuous;
  c.solver = p.solver == "rk4" ? sim::Solver::Rk4Fixed
             : p.solver == "rosenbrock4" ? sim::Solver::Rosenbrock4 : sim::Solver::Dopri5;
  c.T = p.T;
  c.Ts = p.Ts;
  c.output_dt = p.output_dt;
  c.rtol = p.rtol;
  c.atol = p.atol;
  c.h = p.h;
  if (const SystemDef* d = find_system(sc.system))  // the unit of t, for the engine's messages (h for the CSTR)
    for (const auto& ps : d->params)
      if (ps.key == "sim.T" && !ps.unit.empty()) c.time_unit = ps.unit.c_str();
  if (c.output_dt > c.T)
    throw InputError(fmt::format("{}: sim.output_dt = {} exceeds sim.T = {}",
                                 sc.values.at("sim.output_dt").where, c.output_dt, c.T));
  // Counts derived from the keys: representable and bounded, before any work.
  const RunLimits& lim = sc.limits;
  auto too_many = [&](const char* key, double n, double limit, const std::string& what) {
    if (n <= limit) return;
    throw InputError(fmt::format("{}: sim.T = {:.6g} with {} = {:.6g} means {:.4g} {}, more than the limit of {:.4g}; "
                                 "raise {} or shorten sim.T",
                                 sc.values.at(key).where, c.T, key, sc.number(key), n, what, limit, key));
  };
  const double rows = c.T / c.output_dt + 1.0;
  too_many("sim.output_dt", rows, 1e12,
           fmt::format("output rows (at least {:.3g} bytes of trajectory.csv)", rows * 2 * sim::kCsvBytesPerValue));
  if (c.mode == sim::Mode::Sampled)
    too_many("sim.Ts", c.T / c.Ts, static_cast<double>(c.max_samples), "controller samples");
  c.max_steps = lim.max_steps;
  c.steps_per_interval = lim.steps_per_interval;
  if (c.solver == sim::Solver::Rk4Fixed)
    too_many("sim.h", c.T / c.h, static_cast<double>(sim::SimConfig{}.max_steps), "rk4 steps");
  c.max_output_bytes = lim.max_output_bytes;
  c.stop_requested = lim.stop_requested;
  return c;
}

void require_tape_fits(const Scenario& sc, const sim::SimConfig& cfg, std::size_t columns, std::size_t width) {
  const sim::RunPlan plan = sim::plan_run(cfg, columns);
  const double tape = plan.samples * static_cast<double>(width) * sizeof(double);
  if (cfg.max_output_bytes > 0.0 && !(plan.csv_bytes + tape <= cfg.max_output_bytes))
    throw InputError(fmt::format("{}: --controller-tape: the tape would be {:.4g} samples x {} values = {:.3g} bytes, "
                                 "with {:.3g} bytes of trajectory.csv; the output limit is {:.3g} bytes (--max-output)",
                                 sc.case_name, plan.samples, width, tape, plan.csv_bytes, cfg.max_output_bytes));
}

std::shared_ptr<sim::ControllerLink> controller_link_for(const Scenario& sc, bool sampled, const sim::ControllerTape& tape) {
  const auto& link = sc.limits.controller_link;
  if (!link) return nullptr;
  if (!sampled)
    throw InputError(fmt::format("{}: processor-in-the-loop runs the sampled loop: sim.mode = sampled", sc.source));
  if (link->law != tape.law || link->n_in != tape.inputs.size() || link->n_out != tape.outputs.size())
    throw InputError(fmt::format("{}: the firmware on the link runs law {} ({} inputs, {} outputs), this case's law is {} "
                                 "({} inputs, {} outputs)",
                                 sc.source, link->law, link->n_in, link->n_out, tape.law, tape.inputs.size(),
                                 tape.outputs.size()));
  return link;
}

std::shared_ptr<sim::ControllerTape> state_tape_for(const Scenario& sc, const sim::SimConfig& cfg, std::size_t columns,
                                                    std::string law, std::vector<std::string> x,
                                                    std::vector<std::string> u) {
  if (cfg.mode != sim::Mode::Sampled || !sc.limits.controller_tape) return nullptr;
  auto tape = sim::state_tape(std::move(law), std::move(x), std::move(u));
  require_tape_fits(sc, cfg, columns, tape->width());
  return tape;
}

std::vector<std::shared_ptr<sim::ControllerTape>> subsystem_tapes_for(const Scenario& sc, const sim::SimConfig& cfg,
                                                                      std::size_t columns, const std::string& law, int n,
                                                                      const std::vector<std::string>& x,
                                                                      const std::vector<std::string>& u) {
  std::vector<std::shared_ptr<sim::ControllerTape>> tapes;
  if (cfg.mode != sim::Mode::Sampled || !sc.limits.controller_tape) return tapes;
  if (n < 1) throw InputError(fmt::format("{}: subsystem_tapes_for: {} subsystems (at least 1)", sc.case_name, n));
  const auto named = [](const std::vector<std::string>& names, int i) {
    std::vector<std::string> r;
    for (const auto& s : names) {
      std::string t = s;
      for (auto p = t.find("{i}"); p != std::string::npos; p = t.find("{i}")) t.replace(p, 3, std::to_string(i));
      r.push_back(t);
    }
    return r;
  };
  for (int i = 1; i <= n; ++i) tapes.push_back(sim::state_tape(law + "-s" + std::to_string(i), named(x, i), named(u, i)));
  require_tape_fits(sc, cfg, columns, static_cast<std::size_t>(n) * tapes.front()->width());
  return tapes;
}

design::SamplingOptions sampling_options(const Scenario& sc) {
  design::SamplingOptions o;
  const double e = std::clamp(sc.limits.verify_effort, 1e-4, 1.0);
  o.quasi_random = std::max(1L, static_cast<long>(static_cast<double>(std::min(o.quasi_random, sc.limits.max_verify_samples)) * e));
  o.max_grid = std::max(2L, static_cast<long>(static_cast<double>(o.max_grid) * e));
  o.refine_iters = std::max(1, static_cast<int>(o.refine_iters * e));
  o.strict_grid_cap = e < 1.0;  // a reduced effort caps the corner grid too
  return o;
}

std::vector<std::string> switching_choices() {
  return {"sign", "unit-vector", "boundary-layer", "boundary-layer-elementwise", "saturation"};
}

FigureSpec phase_portrait(std::string file, std::string title, std::string x, std::string xlabel, std::string y,
                          std::string ylabel, std::string label, std::vector<FigureLine> lines) {
  FigurePanel p{{std::move(y)}, std::move(ylabel), std::move(x), std::move(xlabel)};
  if (!label.empty()) p.labels = {std::move(label)};
  p.start_markers = true;
  p.lines = std::move(lines);
  return FigureSpec{std::move(file), std::move(title), {std::move(p)}};
}

FigurePanel robot_xy_panel(const std::string& reference_label, const std::string& robot_label) {
  FigurePanel p{{"qry", "qy"}, "y (m)", "qrx", "x (m)", {reference_label, robot_label}, {"k--", "-"}};
  p.xs = {"qrx", "qx"};
  p.equal_aspect = true;
  p.start_markers = true;
  return p;
}

}  // namespace smc::cases
