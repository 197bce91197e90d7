// `smc tune CASE --params KEY=lo:hi ... --maximize CONDITION|KEY | --minimize KEY
//            [--require CONDITION ...] [--limit METRIC<=V ...] [--method M] [--certify]`
// Synthesis (docs/synthesis.md): the design parameters, scenario keys in a
// box, for which the named conditions of the case's `smc verify` hold with
// the largest margin (or the smallest/largest key value for which they
// hold), subject to limits on the nominal run's metrics. Every evaluation is
// the case's own verify report (the sampled search of its declared
// conditions) at the candidate's keys; the result is certified by the same
// branch and bound as `smc verify --certify`.
//   search     NLopt (design/synthesis.hpp): cobyla (default), bobyqa, mma, slsqp
//   sdp        one positive-definite condition affine in the keys (Theorem 6.1's
//              M with the Q_i of (6.15) as variables): SDPA on the LMIs at a set
//              of domain points, certified; a refuting point or the worst
//              undecided boxes are added and the SDP solved again (cutting planes)
// Output folder (out/CASE-tune): tuned.yaml, verify.json, history.csv,
// tune.json, figures/history.png.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <atomic>
#include <thread>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "registry.hpp"
#include "sweep.hpp"
#include "run.hpp"
#include "signals.hpp"
#include "smc/design/synthesis.hpp"
#include "smc/sim/output.hpp"
#include "tune.hpp"


namespace smc::app {
namespace fs = std::filesystem;
using design::Verdict;

namespace {

struct ParamRange {
  std::string key;
  double lo = 0, hi = 0;
  double current = NAN;  // the scenario's value
  std::string unit;
};

std::string num(double v) { return fmt::format("{:.17g}", v); }
std::string short_num(double v) { return fmt::format("{:.6g}", v); }

/// "KEY=lo:hi" of --params.
ParamRange parse_range(const std::string& arg, const cases::SystemDef& sys, const cases::Scenario& sc) {
  const auto eq = arg.find('=');
  const auto colon = eq == std::string::npos ? std::string::npos : arg.find(':', eq);
  if (eq == std::string::npos || colon == std::string::npos)
    throw cases::InputError(fmt::format("--params {}: expected KEY=lo:hi, e.g. controller.k2=0.5:5", arg));
  ParamRange r;
  r.key = arg.substr(0, eq);
  const std::string lo = arg.substr(eq + 1, colon - eq - 1), hi = arg.substr(colon + 1);
  const cases::ParamSpec* spec = nullptr;
  std::vector<std::string> keys;
  for (const auto& p : sys.params) {
    keys.push_back(p.key);
    if (p.key == r.key) spec = &p;
  }
  if (!spec)
    throw cases::InputError(fmt::format("--params {}: system {} has no key '{}'{} (smc params {} lists them)", arg, sys.name,
                                        r.key, cases::did_you_mean(r.key, keys), sc.case_name));
  if (spec->type != cases::ParamType::Number)
    throw cases::InputError(fmt::format("--params {}: '{}' is a choice, not a number", arg, r.key));
  const auto l = cases::parse_number(lo), h = cases::parse_number(hi);
  if (!l || !h) throw cases::InputError(fmt::format("--params {}: the bounds '{}' and '{}' must be finite numbers", arg, lo, hi));
  r.lo = *l;
  r.hi = *h;
  if (!(r.lo < r.hi)) throw cases::InputError(fmt::format("--params {}: the box needs lo < hi (got {} and {})", arg, lo, hi));
  if (spec->check) {
    for (double v : {r.lo, r.hi})
      if (const std::string why = spec->check(v); !why.empty())
        throw cases::InputError(fmt::format("--params {}: the bound {} is not admissible for {}: {}", arg, short_num(v), r.key, why));
  }
  r.unit = spec->unit;
  if (sc.numbers.count(r.key)) r.current = sc.numbers.at(r.key);
  return r;
}

/// The conditions of the report that `name` designates: an id ("Theorem
/// 6.1"), an equation ("(5.18)"), or the start of ids ("Lyapunov (6.15)" for
/// every tank's).
std::vector<std::size_t> match(const cases::VerifyReport& rep, const std::string& name) {
  // an id first (the thesis's "Theorem 7.1" is also the equation of its
  // variant with the printed numbers), then an equation, then the start of ids
  std::vector<std::size_t> m;
  for (int pass = 0; pass < 3 && m.empty(); ++pass)
    for (std::size_t i = 0; i < rep.conditions.size(); ++i) {
      const auto& c = rep.conditions[i];
      const bool prefix = c.id.size() > name.size() && c.id.compare(0, name.size(), name) == 0 &&
                          (c.id[name.size()] == ',' || c.id[name.size()] == ' ');
      if (pass == 0 ? c.id == name : pass == 1 ? c.equation == name : prefix) m.push_back(i);
    }
  return m;
}

std::string condition_list(const cases::VerifyReport& rep) {
  std::string s;
  for (const auto& c : rep.conditions) s += fmt::format("\n  '{}' {}", c.id, c.equation);
  return s;
}

/// A condition's margin as the search sees it: >= 0 exactly where it holds
/// (a tolerance of the case's `accept` makes a margin of -1e-18 hold), NaN
/// where it is unknown.
double signed_margin(const design::Condition& c) {
  if (c.verdict == Verdict::Unknown || !std::isfinite(c.margin)) return NAN;
  return c.verdict == Verdict::Holds ? std::max(c.margin, 0.0) : std::min(c.margin, -1e-300);
}

struct Limit {
  std::string metric;
  bool upper = true;  // metric <= bound
  double bound = 0;
  std::string text;
};

Limit parse_limit(const std::string& s) {
  Limit l;
  l.text = s;
  auto at = s.find("<=");
  if (at == std::string::npos) {
    at = s.find(">=");
    l.upper = false;
  }
  if (at == std::string::npos || at == 0)
    throw cases::InputError(fmt::format("--limit {}: expected METRIC<=VALUE or METRIC>=VALUE, e.g. max_abs_u<=12", s));
  l.metric = s.substr(0, at);
  const auto v = cases::parse_number(s.substr(at + 2));
  if (!v) throw cases::InputError(fmt::format("--limit {}: '{}' is not a finite number", s, s.substr(at + 2)));
  l.bound = *v;
  return l;
}

/// A number of metrics.json by name ("max_abs_u", or a path "a.b").
std::optional<double> metric_of(const nlohmann::json& m, const std::string& name) {
  const nlohmann::json* j = &m;
  std::stringstream ss(name);
  std::string part;
  while (std::getline(ss, part, '.')) {
    if (!j->is_object() || !j->contains(part)) return std::nullopt;
    j = &(*j)[part];
  }
  if (j->is_number()) return j->get<double>();
  if (j->is_null()) return NAN;  // a metric the run could not give (never settled, say)
  return std::nullopt;
}

std::vector<std::string> numeric_metrics(const nlohmann::json& m) {
  std::vector<std::string> v;
  for (auto it = m.begin(); it != m.end(); ++it)
    if (it.value().is_number()) v.push_back(it.key());
  return v;
}

/// One evaluated design: its report, and the run's metrics when limits ask for them.
struct Design {
  std::optional<cases::VerifyReport> report;
  nlohmann::json metrics;
  std::string error;  // why it could not be evaluated
};

/// The limits' metrics over samples 0..n-1 of the sweep seeded `seed` (smc
/// sweep's draws of the admissible uncertainty and initial set): for each
/// metric its worst value (the largest for METRIC<=V, the smallest for
/// METRIC>=V); NaN where a sample failed or lacks it. Runs on all cores.
nlohmann::json sweep_limits(const std::string& target, const std::vector<std::string>& overrides,
                            const std::vector<Limit>& limits, long n, std::uint64_t seed, bool initial_set) {
  cases::SweepDefinition def;
  def.initial_set = initial_set;
  def.target = target;
  def.sets = overrides;
  def.samples = n;
  def.seed = seed;
  const cases::SweepPlan plan(def);
  std::vector<nlohmann::json> rows(static_cast<std::size_t>(n));
  std::atomic<long> next{0};
  auto worker = [&] {
    for (long k; (k = next++) < n;) {
      const auto row = cases::run_sample(plan, k, [] { return SignalGuard::raised(); });
      rows[static_cast<std::size_t>(k)] = row ? row->metrics : nlohmann::json(nullptr);
    }
  };
  const unsigned threads = std::max(1u, std::min<unsigned>(std::thread::hardware_concurrency(), static_cast<unsigned>(n)));
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  nlohmann::json out = nlohmann::json::object();
  long failed = 0;
  for (const auto& r : rows) failed += r.is_null() || r.value("status", std::string()) != "completed";
  out["samples"] = n;
  out["samples_failed"] = failed;
  for (const auto& l : limits) {
    double worst = l.upper ? -INFINITY : INFINITY;
    for (const auto& r : rows) {
      const auto v = r.is_null() ? std::optional<double>() : metric_of(r, l.metric);
      if (!v || std::isnan(*v) || r.value("status", std::string()) != "completed") {
        worst = NAN;
        break;
      }
      worst = l.upper ? std::max(worst, *v) : std::min(worst, *v);
    }
    out[l.metric] = std::isnan(worst) ? nlohmann::json(nullptr) : nlohmann::json(worst);
  }
  return out;
}

class Evaluator {
 public:
  Evaluator(std::string target, std::vector<std::string> sets, std::vector<ParamRange> params, bool need_run)
      : target_(std::move(target)), sets_(std::move(sets)), params_(std::move(params)), need_run_(need_run) {}
  /// Measure the limits over `n` sweep samples (seeded `seed`) instead of the nominal run.
  void over_samples(long n, std::uint64_t seed, bool initial_set, std::vector<Limit> limits) {
    initial_set_ = initial_set;
    samples_ = n;
    seed_ = seed;
    limits_ = std::move(limits);
  }

  std::vector<std::string> overrides(const Eigen::VectorXd& p) const {
    std::vector<std::string> s = sets_;
    for (std::size_t i = 0; i < params_.size(); ++i) s.push_back(params_[i].key + "=" + num(p(static_cast<Eigen::Index>(i))));
    return s;
  }
  cases::Scenario scenario(const Eigen::VectorXd& p) const { return cases::load_case(target_, overrides(p)); }
  Design operator()(const Eigen::VectorXd& p) const {
    Design d;
    try {
      const cases::Scenario sc = scenario(p);
      d.report = cases::verify_scenario(sc);
      if (need_run_ && samples_ > 0) {
        d.metrics = sweep_limits(target_, overrides(p), limits_, samples_, seed_, initial_set_);
        if (SignalGuard::raised()) d.error = "interrupted";
      } else if (need_run_) {
        const cases::CaseRun run = cases::run_scenario(sc);
        d.metrics = run.metrics;
        if (run.result.reason != sim::StopReason::Completed) d.error = "the nominal run failed: " + run.result.message;
      }
    } catch (const std::exception& e) {
      d.error = e.what();
      d.report.reset();
    }
    return d;
  }

 private:
  std::string target_;
  std::vector<std::string> sets_;
  std::vector<ParamRange> params_;
  bool need_run_;
  long samples_ = 0;
  std::uint64_t seed_ = 1;
  bool initial_set_ = true;
  std::vector<Limit> limits_;
};

struct Goal {
  enum Kind { Conditions, MaximizeKey, MinimizeKey } kind = Conditions;
  std::vector<std::string> conditions;  // --maximize CONDITION ...
  std::string key;                       // --maximize/--minimize KEY
  int key_index = -1;
  std::string describe() const {
    if (kind == Conditions) {
      std::string s;
      for (const auto& c : conditions) s += (s.empty() ? "" : ", ") + c;
      return "maximise the smallest margin of " + s;
    }
    return (kind == MaximizeKey ? "the largest " : "the smallest ") + key + " for which the --require conditions hold";
  }
};

/// The named conditions of a report, by name.
struct Named {
  std::vector<std::pair<std::string, std::vector<std::size_t>>> groups;
};

// ---- tuned.yaml: the scenario's own text, the changed keys edited in place ----
std::string scenario_text(const std::string& target) {
  if (target.size() > 5 && target.substr(target.size() - 5) == ".yaml") {
    std::ifstream f(target);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  }
  const cases::CaseInfo* ci = cases::find_case(target);
  return ci ? ci->yaml : std::string();
}

std::string indent_of(const std::string& line) { return line.substr(0, line.find_first_not_of(' ')); }

/// `text` with `key` (section.name) set to `value` and `comment` after it
/// (the line's own comment kept after ours); a key the file does not set is
/// added after the last key of its section (the section added if needed).
/// `found`: whether the file set the key.
std::string set_key(const std::string& text, const std::string& key, const std::string& value, const std::string& comment,
                    bool* found = nullptr) {
  const auto dot = key.find('.');
  const std::string section = key.substr(0, dot), name = key.substr(dot + 1);
  std::vector<std::string> lines;
  {
    std::stringstream ss(text);
    std::string l;
    while (std::getline(ss, l)) lines.push_back(l);
  }
  long sec = -1, end = static_cast<long>(lines.size());
  for (long i = 0; i < static_cast<long>(lines.size()); ++i) {
    const std::string& l = lines[static_cast<std::size_t>(i)];
    const bool top = !l.empty() && l[0] != ' ' && l[0] != '#';
    if (sec >= 0 && top) {
      end = i;
      break;
    }
    if (top && l.compare(0, section.size() + 1, section + ":") == 0) sec = i;
  }
  bool done = false;
  if (sec < 0) {
    lines.push_back(section + ":");
    lines.push_back(fmt::format("  {}: {}  # {}", name, value, comment));
  } else {
    std::string ind = "  ";
    long last = sec;  // the section's last key line
    for (long i = sec + 1; i < end && !done; ++i) {
      std::string& l = lines[static_cast<std::size_t>(i)];
      const auto first = l.find_first_not_of(' ');
      if (first == std::string::npos || l[first] == '#') continue;
      ind = indent_of(l);
      last = i;
      if (l.compare(first, name.size() + 1, name + ":") == 0) {
        const auto hash = l.find(" #");
        const std::string own = hash == std::string::npos ? "" : "; " + l.substr(l.find_first_not_of(" #", hash));
        l = fmt::format("{}{}: {}  # {}{}", ind, name, value, comment, own);
        done = true;
      }
    }
    if (!done) lines.insert(lines.begin() + last + 1, fmt::format("{}{}: {}  # {}", ind, name, value, comment));
  }
  if (found) *found = done;
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

std::string tuned_yaml(const std::string& target, const cases::Scenario& base, const std::vector<std::string>& sets,
                       const std::vector<ParamRange>& params, const Eigen::VectorXd& p, const std::string& command) {
  std::string text = scenario_text(target);
  if (text.empty()) throw cases::InputError("the scenario's text is not available");
  // the case's name: NAME-tuned, so that smc run writes out/NAME-tuned
  {
    std::stringstream ss(text);
    std::string l, out;
    while (std::getline(ss, l)) {
      if (l.compare(0, 5, "case:") == 0) l = fmt::format("case: {}-tuned  # smc tune: was {}", base.case_name, base.case_name);
      out += l + "\n";
    }
    text = out;
  }
  const cases::Scenario orig = cases::load_case(target, {});
  for (const auto& s : sets) {  // the --set overrides the design was tuned with
    const auto eq = s.find('=');
    if (eq == std::string::npos || s.find('.') == std::string::npos) continue;
    const std::string key = s.substr(0, eq);
    const auto it = orig.values.find(key);
    const std::string was = orig.numbers.count(key) ? fmt::format("{}", orig.numbers.at(key))
                            : it != orig.values.end() ? it->second.text
                                                      : std::string("the default");
    text = set_key(text, key, s.substr(eq + 1), fmt::format("--set when tuned: was {}", was));
  }
  for (std::size_t i = 0; i < params.size(); ++i) {
    const auto& r = params[i];
    const std::string was = std::isnan(r.current) ? "unset" : fmt::format("{}", r.current);
    const std::string v = num(p(static_cast<Eigen::Index>(i)));
    bool in_file = false;
    const std::string t = set_key(text, r.key, v, fmt::format("smc tune: was {}", was), &in_file);
    text = in_file ? t : set_key(text, r.key, v, fmt::format("smc tune: was {} (the default)", was));
  }
  return "# Tuned by: " + command + "\n" + text;
}

// ---- the history figure ----
constexpr const char* kHistoryPlot = R"PY(
import csv, math, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
folder, formats, ylabel = sys.argv[1], sys.argv[2].split(","), sys.argv[3]
sense = 1.0 if len(sys.argv) < 5 or sys.argv[4] == "max" else -1.0  # --minimize KEY: smaller is better
rows = list(csv.DictReader(open(folder + "/history.csv")))
it = [int(r["evaluation"]) for r in rows]
obj = [float(r["objective"]) if r["objective"] not in ("", "nan") else float("nan") for r in rows]
ok = [r["feasible"] == "1" for r in rows]
best, b = [], float("nan")
for o, f in zip(obj, ok):
    if f and (b != b or sense * o > sense * b):
        b = o
    best.append(b)
fig, (ax, bx) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
# every evaluation, on a scale linear near 0 and logarithmic beyond (margins span decades)
finite = [abs(o) for o in obj if o == o and o != 0.0]
fin_best = [v for v in best if v == v]
lin = abs(fin_best[-1]) if fin_best and fin_best[-1] != 0.0 else (min(finite) if finite else 1.0)
ax.set_yscale("symlog", linthresh=max(lin, 1e-300))
ax.plot([i for i, f in zip(it, ok) if f], [o for o, f in zip(obj, ok) if f], "o", ms=3, color="tab:blue",
        label="meets every named condition and limit")
ax.plot([i for i, f in zip(it, ok) if not f], [o for o, f in zip(obj, ok) if not f], "x", ms=3, color="tab:red",
        label="does not")
ax.axhline(0.0, color="0.6", lw=0.8)
ax.set_ylabel(ylabel)
ax.set_title("smc tune: every design evaluated (symmetric log scale)" if sense > 0 else "smc tune: every design evaluated")
if sense < 0:
    ax.set_yscale("linear")
ax.legend(loc="best", fontsize=8)
ax.grid(alpha=0.3)
# the best feasible design so far, on a linear scale
# from where the best is within reach of its final value (the early jumps would flatten the rest)
start = 0
if fin_best:
    last = fin_best[-1]
    reach = 0.5 * abs(last) if last != 0.0 else 1e-300
    for k, v in enumerate(best):
        if v == v and (sense < 0 or (v >= 0.0 if last >= 0.0 else abs(v - last) <= reach)):
            start = k
            break
bx.plot(it[start:], best[start:], "-", color="k", drawstyle="steps-post")
if fin_best:
    bx.annotate("%.6g" % fin_best[-1], (it[-1], fin_best[-1]), textcoords="offset points", xytext=(-60, 8), fontsize=8)
bx.set_xlabel("evaluation")
bx.set_ylabel(ylabel)
bx.set_title("the best feasible design so far (from evaluation %d)" % it[start] if it else "")
bx.grid(alpha=0.3)
fig.tight_layout()
for f in formats:
    fig.savefig(folder + "/figures/history." + f, dpi=120)
)PY";

bool draw_history(const fs::path& dir, const std::string& ylabel, bool minimize) {
  fs::create_directories(dir / "figures");
  const fs::path script = dir / ".plot_history.py";
  {
    std::ofstream f(script);
    f << kHistoryPlot;
    if (!f) return false;
  }
  const bool ok = run_python({script.string(), dir.string(), "png", ylabel, minimize ? "min" : "max"}) == 0;
  std::error_code ec;
  fs::remove(script, ec);
  if (!ok) fs::remove_all(dir / "figures", ec);
  return ok;
}

void say(const char* what, const std::string& msg) { std::fprintf(stderr, "smc: %s: %s\n", what, msg.c_str()); }

nlohmann::json point_json(const std::vector<ParamRange>& params, const Eigen::VectorXd& p) {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t i = 0; i < params.size(); ++i) j[params[i].key] = p(static_cast<Eigen::Index>(i));
  return j;
}

std::string point_text(const std::vector<ParamRange>& params, const Eigen::VectorXd& p) {
  std::string s;
  for (std::size_t i = 0; i < params.size(); ++i)
    s += fmt::format("{}{} = {}", i ? ", " : "", params[i].key, short_num(p(static_cast<Eigen::Index>(i))));
  return s;
}

/// Certify the named conditions of `rep` (the others keep NotRun), the budget
/// shared out over them; true when every one is proved (a condition without a
/// declared domain, a number of the run, counts when it holds).
bool certify_named(cases::VerifyReport& rep, const std::set<std::size_t>& named, double budget, int threads) {
  const std::vector<std::size_t> which(named.begin(), named.end());
  cases::certify_report(rep, budget, threads, &which);
  bool all = true;
  for (std::size_t i : named) {
    const auto& c = rep.conditions[i];
    const bool supremum = c.spec && c.spec->kind == design::ConditionKind::Supremum;
    all = all && (c.certified.verdict == design::Certified::NotApplicable || supremum
                      ? c.verdict == Verdict::Holds
                      : c.certified.verdict == design::Certified::Proved);
  }
  return all;
}


/// Which terms of a matrix condition stand in the way at its worst point: with
/// S = (M + M^T)/2 and v the eigenvector of its smallest eigenvalue,
/// lambda_min = sum_ij v_i S_ij v_j; the entries whose terms are the most
/// negative are named, with S's diagonal.
nlohmann::json obstacle(const design::Condition& c) {
  if (!c.spec || !c.spec->matrix || c.worst_point.size() != static_cast<std::size_t>(c.spec->domain.dims()))
    return nullptr;
  Eigen::VectorXd z(c.spec->domain.dims());
  for (int k = 0; k < z.size(); ++k) z(k) = c.worst_point[static_cast<std::size_t>(k)].second;
  const Eigen::MatrixXd M = c.spec->matrix(z);
  const Eigen::MatrixXd S = 0.5 * (M + M.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S);
  const Eigen::VectorXd v = es.eigenvectors().col(0);
  std::vector<std::pair<double, std::string>> terms;
  for (Eigen::Index i = 0; i < S.rows(); ++i)
    for (Eigen::Index j = i; j < S.cols(); ++j)
      terms.emplace_back((i == j ? 1.0 : 2.0) * v(i) * S(i, j) * v(j), fmt::format("({},{})", i + 1, j + 1));
  std::sort(terms.begin(), terms.end());
  nlohmann::json j;
  j["lambda_min"] = es.eigenvalues()(0);
  std::vector<std::vector<double>> rows;
  for (Eigen::Index i = 0; i < S.rows(); ++i) {
    rows.emplace_back();
    for (Eigen::Index k = 0; k < S.cols(); ++k) rows.back().push_back(S(i, k));
  }
  j["symmetric_part"] = rows;
  j["eigenvector"] = std::vector<double>(v.data(), v.data() + v.size());
  nlohmann::json t = nlohmann::json::array();
  for (std::size_t k = 0; k < terms.size() && k < 4; ++k)
    if (terms[k].first < 0) t.push_back({{"entry", terms[k].second}, {"term", terms[k].first}});
  j["most_negative_terms"] = t;  // v_i S_ij v_j (doubled off the diagonal)
  std::string diag;
  for (Eigen::Index i = 0; i < S.rows(); ++i) diag += fmt::format("{}{:.4g}", i ? ", " : "", S(i, i));
  std::string worst;
  for (const auto& e : t) worst += fmt::format("{}S{} {:.4g}", worst.empty() ? "" : ", ", e["entry"].get<std::string>(), e["term"].get<double>());
  j["text"] = fmt::format("at the worst point, (M + M^T)/2 has diagonal [{}] and lambda_min {:.4g}; the terms v_i S_ij v_j "
                          "of its eigenvector that pull it below 0: {}",
                          diag, es.eigenvalues()(0), worst);
  return j;
}

}  // namespace

int tune_command(const std::string& target, const std::vector<std::string>& sets, const TuneCliOptions& opt,
                 const std::string& command_line) {
  const auto t_start = std::chrono::steady_clock::now();
  auto seconds_since = [](auto t) { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count(); };
  // ---- the request ----
  cases::Scenario base;
  std::vector<ParamRange> params;
  Goal goal;
  std::vector<std::string> required = opt.require;
  std::vector<Limit> limits;
  design::TuneMethod method = design::TuneMethod::Cobyla;
  bool sdp = false;
  cases::VerifyReport base_report;
  std::vector<std::pair<std::string, std::vector<std::size_t>>> groups;  // the objective's conditions, then each --require
  fs::path out;
  try {
    base = cases::load_case(target, sets);
    const cases::SystemDef* sys = cases::find_system(base.system);
    if (!sys) throw cases::InputError(fmt::format("unknown system '{}'", base.system));
    if (!sys->verify) throw cases::InputError(fmt::format("system {} declares no conditions (smc verify): nothing to tune", sys->name));
    if (opt.params.empty()) throw cases::InputError("--params KEY=lo:hi is required (the design parameters and their box)");
    if (opt.params.size() > 16) throw cases::InputError(fmt::format("--params: at most 16 keys (got {})", opt.params.size()));
    std::set<std::string> seen;
    for (const auto& a : opt.params) {
      params.push_back(parse_range(a, *sys, base));
      if (!seen.insert(params.back().key).second) throw cases::InputError(fmt::format("--params: '{}' is given twice", params.back().key));
    }
    for (const auto& s : sets) {
      const auto eq = s.find('=');
      if (eq != std::string::npos && seen.count(s.substr(0, eq)))
        throw cases::InputError(fmt::format("--set {}: the key is also a --params range", s));
    }
    const int n_goals = (opt.maximize.empty() ? 0 : 1) + (opt.minimize.empty() ? 0 : 1);
    if (n_goals != 1) throw cases::InputError("give the goal once: --maximize CONDITION ... (their smallest margin), --maximize KEY or --minimize KEY");
    auto key_index = [&](const std::string& k) {
      for (std::size_t i = 0; i < params.size(); ++i)
        if (params[i].key == k) return static_cast<int>(i);
      return -1;
    };
    if (!opt.minimize.empty()) {
      if (opt.minimize.size() != 1 || key_index(opt.minimize[0]) < 0)
        throw cases::InputError(fmt::format("--minimize {}: expected one of the --params keys", opt.minimize[0]));
      goal.kind = Goal::MinimizeKey;
      goal.key = opt.minimize[0];
      goal.key_index = key_index(goal.key);
    } else if (opt.maximize.size() == 1 && key_index(opt.maximize[0]) >= 0) {
      goal.kind = Goal::MaximizeKey;
      goal.key = opt.maximize[0];
      goal.key_index = key_index(goal.key);
    } else {
      goal.conditions = opt.maximize;
    }
    if (goal.kind != Goal::Conditions && required.empty())
      throw cases::InputError(fmt::format("--{} {}: give the conditions that must hold with --require CONDITION",
                                          goal.kind == Goal::MinimizeKey ? "minimize" : "maximize", goal.key));
    for (const auto& l : opt.limits) limits.push_back(parse_limit(l));
    if (opt.limit_samples > 0 && limits.empty())
      throw cases::InputError("--limit-samples: give the metrics to bound with --limit METRIC<=V (or >=)");
    base_report = cases::verify_scenario(base);
    auto add_group = [&](const std::string& name, const char* opt_name) {
      const auto m = match(base_report, name);
      if (m.empty()) {
        std::vector<std::string> names;
        for (const auto& c : base_report.conditions) names.push_back(c.id), names.push_back(c.equation);
        throw cases::InputError(fmt::format("{} '{}': case {} has no such condition{}; its conditions (id, equation):{}",
                                            opt_name, name, base.case_name, cases::did_you_mean(name, names),
                                            condition_list(base_report)));
      }
      groups.emplace_back(name, m);
    };
    for (const auto& c : goal.conditions) add_group(c, "--maximize");
    for (const auto& c : required) add_group(c, "--require");
    if (opt.method == "sdp") {
      sdp = true;
      if (goal.kind != Goal::Conditions || goal.conditions.size() != 1 || !required.empty() || !limits.empty())
        throw cases::InputError("--method sdp: one --maximize CONDITION (a matrix inequality), no --require or --limit");
      for (std::size_t i : groups[0].second) {
        const auto& c = base_report.conditions[i];
        if (!c.spec || c.spec->kind != design::ConditionKind::PositiveDefinite || !c.spec->matrix)
          throw cases::InputError(fmt::format("--method sdp: '{}' is not a matrix inequality M(z) + M(z)^T > 0 over a domain; "
                                              "use --method cobyla", c.id));
      }
      if (groups[0].second.size() != 1)
        throw cases::InputError(fmt::format("--method sdp: '{}' names {} conditions; name one", goal.conditions[0], groups[0].second.size()));
    } else if (opt.method == "auto") {
      // measured (docs/synthesis.md, tools/tune_methods.py): BOBYQA needs the
      // fewest evaluations without constraints, COBYLA with them (BOBYQA
      // carries them only through an augmented Lagrangian); a key goal's
      // inner search has none (it maximises the required margins)
      const bool constrained = goal.kind == Goal::Conditions && (!required.empty() || !limits.empty());
      const bool inner_constrained = goal.kind != Goal::Conditions && !limits.empty();
      method = constrained || inner_constrained ? design::TuneMethod::Cobyla : design::TuneMethod::Bobyqa;
    } else if (opt.method == "cobyla") {
      method = design::TuneMethod::Cobyla;
    } else if (opt.method == "bobyqa") {
      method = design::TuneMethod::Bobyqa;
    } else if (opt.method == "mma") {
      method = design::TuneMethod::Mma;
    } else if (opt.method == "slsqp") {
      method = design::TuneMethod::Slsqp;
    } else {
      throw cases::InputError(fmt::format("--method {}: one of auto, cobyla, bobyqa, mma, slsqp, sdp", opt.method));
    }
    if (!limits.empty()) {
      const cases::CaseRun run = cases::run_scenario(base);
      for (const auto& l : limits)
        if (!metric_of(run.metrics, l.metric)) {
          std::string names;
          for (const auto& m : numeric_metrics(run.metrics)) names += " " + m;
          throw cases::InputError(fmt::format("--limit {}: the run has no metric '{}'{}; its metrics:{}", l.text, l.metric,
                                              cases::did_you_mean(l.metric, numeric_metrics(run.metrics)), names));
        }
    }
    out = opt.out_dir.empty() ? fs::path("out") / (base.case_name + "-tune") : fs::path(opt.out_dir);
  } catch (const cases::InputError& e) {
    say("error", e.what());
    return kBadInput;
  }

  std::set<std::size_t> named;  // the conditions of the goal and of --require
  for (const auto& g : groups) named.insert(g.second.begin(), g.second.end());
  SignalGuard signals;
  Evaluator eval(target, sets, params, !limits.empty());
  if (opt.limit_samples > 0) eval.over_samples(opt.limit_samples, opt.seed, opt.initial_set, limits);
  const int n = static_cast<int>(params.size());
  Eigen::VectorXd lo(n), hi(n), x0(n);
  for (int i = 0; i < n; ++i) {
    lo(i) = params[static_cast<std::size_t>(i)].lo;
    hi(i) = params[static_cast<std::size_t>(i)].hi;
    x0(i) = params[static_cast<std::size_t>(i)].current;
  }
  std::vector<std::string> notes;  // per evaluation: why it could not be evaluated
  std::vector<std::string> constraint_names;
  for (std::size_t g = goal.kind == Goal::Conditions ? goal.conditions.size() : 0; g < groups.size(); ++g)
    constraint_names.push_back("holds: " + groups[g].first);
  for (const auto& l : limits) constraint_names.push_back("limit: " + l.text);

  // the value of a design: the objective and the constraints of design::maximise
  auto value_of = [&](const Design& d, const Eigen::VectorXd& p) {
    design::TunePoint tp;
    tp.constraints.assign(constraint_names.size(), NAN);
    if (!d.report) {
      tp.objective = NAN;
      return tp;
    }
    std::size_t g = 0;
    if (goal.kind == Goal::Conditions) {
      double m = INFINITY;
      for (; g < goal.conditions.size(); ++g)
        for (std::size_t i : groups[g].second) {
          const auto& c = d.report->conditions[i];
          const double v = std::isfinite(c.margin) ? c.margin : NAN;
          m = std::isnan(v) || std::isnan(m) ? NAN : std::min(m, v);
        }
      tp.objective = m;
    } else {
      const double v = p(goal.key_index);
      tp.objective = goal.kind == Goal::MaximizeKey ? v : -v;
    }
    std::size_t k = 0;
    for (; g < groups.size(); ++g, ++k) {
      double m = INFINITY;
      for (std::size_t i : groups[g].second) {
        const double v = signed_margin(d.report->conditions[i]);
        m = std::isnan(v) || std::isnan(m) ? NAN : std::min(m, v);
      }
      tp.constraints[k] = m;
    }
    for (const auto& l : limits) {
      const auto v = metric_of(d.metrics, l.metric);
      tp.constraints[k++] = !v || std::isnan(*v) ? NAN : (l.upper ? l.bound - *v : *v - l.bound);
    }
    if (!d.error.empty()) tp.objective = NAN;
    return tp;
  };

  design::TuneResult res;
  nlohmann::json sdp_log = nlohmann::json::array();
  bool interrupted = false;
  std::string stop;
  std::optional<cases::VerifyReport> final_report;
  Eigen::VectorXd best;
  if (!sdp && goal.kind != Goal::Conditions) {
    // ---- a key goal: bisection on the key, the other keys searched at each trial value ----
    // The feasible values of the key are taken to be an interval that
    // reaches towards the key's safe end (lo for --maximize: a smaller domain
    // is easier; hi for --minimize: a larger gain is easier): the bisection
    // runs from the safe end, or from the first feasible value of a scan from
    // it, to the other end of the box (the boundary found is the one nearest
    // the other end if there are several); each trial value is feasible
    // when some design of the other keys meets every --require and --limit
    // (their worst margin maximised by the method, stopping at the first >= 0).
    const int kk = goal.key_index;
    std::vector<int> others;
    for (int i = 0; i < n; ++i)
      if (i != kk) others.push_back(i);
    const int m = static_cast<int>(others.size());
    Eigen::VectorXd inner(m);
    for (int j = 0; j < m; ++j) {
      const int i = others[static_cast<std::size_t>(j)];
      inner(j) = std::isfinite(x0(i)) && x0(i) >= lo(i) && x0(i) <= hi(i) ? x0(i) : 0.5 * (lo(i) + hi(i));
    }
    auto assemble = [&](double v, const Eigen::VectorXd& q) {
      Eigen::VectorXd p(n);
      p(kk) = v;
      for (int j = 0; j < m; ++j) p(others[static_cast<std::size_t>(j)]) = q(j);
      return p;
    };
    std::optional<cases::VerifyReport> last_proved, best_proved;  // --certify: the proved report of the last hit, of `best`
    auto evaluate_full = [&](const Eigen::VectorXd& p, const std::string& phase) {
      const Design d = eval(p);
      notes.push_back(d.error);
      const design::TunePoint tp = value_of(d, p);
      design::TuneHistoryRow h;
      h.evaluation = static_cast<long>(notes.size());
      h.phase = phase;
      h.x = p;
      h.value = tp;
      h.feasible = std::isfinite(tp.objective) && design::worst_constraint(tp) >= 0.0;
      for (double c : tp.constraints) h.feasible = h.feasible && !std::isnan(c);
      if (h.feasible && opt.certify && d.report) {
        // --certify: a trial value counts only with a proof (the sampled
        // search of a large domain can miss where a condition fails, so its
        // verdicts need not shrink with the domain; proofs do)
        cases::VerifyReport rep = *d.report;
        if (certify_named(rep, named, opt.budget, opt.threads)) {
          last_proved = rep;
        } else {
          h.feasible = false;
          std::string why;
          for (std::size_t i : named)
            if (rep.conditions[i].certified.verdict != design::Certified::Proved &&
                rep.conditions[i].certified.verdict != design::Certified::NotApplicable)
              why += fmt::format("{}{} {}", why.empty() ? "" : ", ", rep.conditions[i].id,
                                 design::to_string(rep.conditions[i].certified.verdict));
          notes.back() = "holds by the samples, certified: " + why;
        }
      }
      res.history.push_back(h);
      if (isatty(STDERR_FILENO)) std::fprintf(stderr, "\rsmc tune: %s: evaluation %zu ", base.case_name.c_str(), notes.size());
      return h;
    };
    long bisections = 0;
    bool out_of_budget = false;  // a trial could not run: the bracket is what it is
    std::optional<cases::VerifyReport> found_proved;  // --certify: the proved report of `found`
    // feasible at v? (and the design found there)
    auto trial = [&](double v, Eigen::VectorXd& found) {
      const std::string phase = fmt::format("bisection {}", bisections);
      if (m == 0) {
        if (static_cast<long>(notes.size()) >= opt.evaluations || seconds_since(t_start) >= opt.seconds) {
          out_of_budget = true;
          return false;
        }
        const auto h = evaluate_full(assemble(v, inner), phase);
        found = h.x;
        if (h.feasible) found_proved = last_proved;
        return h.feasible;
      }
      bool hit = false;
      Eigen::VectorXd hit_x;
      std::optional<cases::VerifyReport> hit_rep;
      design::TuneProblem ipb;
      ipb.lo.resize(m);
      ipb.hi.resize(m);
      for (int j = 0; j < m; ++j) {
        ipb.lo(j) = lo(others[static_cast<std::size_t>(j)]);
        ipb.hi(j) = hi(others[static_cast<std::size_t>(j)]);
      }
      ipb.x0 = inner;
      ipb.evaluate = [&](const Eigen::VectorXd& q) {
        const auto h = evaluate_full(assemble(v, q), phase);
        design::TunePoint r;
        r.objective = INFINITY;
        for (double c : h.value.constraints) r.objective = std::isnan(c) ? NAN : std::min(r.objective, c);
        if (!std::isfinite(h.value.objective)) r.objective = NAN;
        if (h.feasible && !hit) hit = true, hit_x = q, hit_rep = last_proved;
        return r;
      };
      design::TuneOptions io;
      io.method = method;
      const long used = static_cast<long>(notes.size());
      // --evaluations and --seconds in all: a trial gets an eighth of what is
      // left (at least what its start needs), never more than is left
      io.start_points = 2L * m + 2L;
      io.max_evaluations = std::min(opt.evaluations - used, std::max<long>(io.start_points + m + 2L, (opt.evaluations - used) / 8));
      io.seconds = opt.seconds - seconds_since(t_start);
      if (io.max_evaluations < 2 || io.seconds <= 0.0) {
        out_of_budget = true;
        return false;
      }
      io.stop_requested = [&] { return hit || SignalGuard::raised(); };
      design::maximise(ipb, io);
      if (hit) {
        inner = hit_x;
        found = assemble(v, hit_x);
        found_proved = hit_rep;
      }
      return hit;
    };
    const bool up = goal.kind == Goal::MaximizeKey;
    double good = up ? lo(kk) : hi(kk), bad = up ? hi(kk) : lo(kk);
    Eigen::VectorXd found;
    try {
      bool start = trial(good, found);
      if (!start) {
        // infeasible at the safe end (a lower bound on a gain, say, with a
        // domain's --maximize): the first feasible value of a scan from it
        for (int k = 1; k <= 8 && !start && !SignalGuard::raised(); ++k) {
          const double v = good + (bad - good) * k / 9.0;
          ++bisections;
          if (trial(v, found)) start = true, good = v;
        }
      }
      if (!start) {
        stop = SignalGuard::raised() ? std::string("interrupted")
               : out_of_budget      ? std::string("the budget ended before a feasible value was found")
                                    : fmt::format("infeasible at {} = {} (the key's safe end) and at 8 values from there to {}",
                                                  goal.key, short_num(up ? lo(kk) : hi(kk)), short_num(bad));
        res.feasible = false;
        // the least infeasible design: the largest worst constraint
        res.x = assemble(good, inner);
        double least = -INFINITY;
        for (const auto& h : res.history) {
          double w = INFINITY;
          for (double c : h.value.constraints) w = std::isnan(c) ? -INFINITY : std::min(w, c);
          if (w > least) least = w, res.x = h.x;
        }
      } else {
        best = found, best_proved = found_proved;
        res.feasible = true;
        ++bisections;
        if (trial(bad, found)) {
          best = found, best_proved = found_proved;
          stop = fmt::format("feasible at the box's end {} = {}", goal.key, short_num(bad));
        } else if (out_of_budget || SignalGuard::raised()) {
          stop = fmt::format("feasible at {} = {}; the budget ended before the box's other end was tried", goal.key, short_num(good));
        } else {
          // geometric midpoints where both ends have one sign and differ 10-fold or more
          while (!SignalGuard::raised() && std::abs(bad - good) > 1e-4 * std::max(std::abs(good), std::abs(bad)) &&
                 static_cast<long>(notes.size()) < opt.evaluations && seconds_since(t_start) < opt.seconds) {
            ++bisections;
            const bool geometric = good * bad > 0 && std::max(std::abs(good), std::abs(bad)) >= 10.0 * std::min(std::abs(good), std::abs(bad));
            const double mid = geometric ? std::copysign(std::sqrt(good * bad), good) : 0.5 * (good + bad);
            if (trial(mid, found)) {
              good = mid;
              best = found, best_proved = found_proved;
            } else if (out_of_budget || SignalGuard::raised()) {
              break;
            } else {
              bad = mid;
            }
          }
          stop = fmt::format("bisection: {} in [{}, {}) after {} trial values{}", goal.key, short_num(std::min(good, bad)),
                             short_num(std::max(good, bad)), bisections + 1,
                             std::abs(bad - good) > 1e-4 * std::max(std::abs(good), std::abs(bad)) ? " (budget used)" : "");
          if (!up)
            stop = fmt::format("bisection: {} in ({}, {}] after {} trial values{}", goal.key, short_num(std::min(good, bad)),
                               short_num(std::max(good, bad)), bisections + 1,
                               std::abs(bad - good) > 1e-4 * std::max(std::abs(good), std::abs(bad)) ? " (budget used)" : "");
        }
        res.x = best;
      }
    } catch (const std::exception& e) {
      say("error", fmt::format("the search failed: {}", e.what()));
      return kFailed;
    }
    if (isatty(STDERR_FILENO)) std::fprintf(stderr, "\n");
    interrupted = SignalGuard::raised();
    if (interrupted && res.feasible) stop = fmt::format("interrupted; feasible at {} = {}", goal.key, short_num(best(kk)));
    if (best.size() != n && !res.history.empty()) best = res.x;
    if (res.feasible && best_proved) final_report = best_proved;  // --certify: the bisection ran on proofs
  } else if (!sdp) {
    design::TuneProblem pb;
    pb.lo = lo;
    pb.hi = hi;
    if (x0.allFinite()) pb.x0 = x0;
    pb.constraints = static_cast<int>(constraint_names.size());
    pb.evaluate = [&](const Eigen::VectorXd& p) {
      const Design d = eval(p);
      notes.push_back(d.error);
      const design::TunePoint tp = value_of(d, p);
      if (isatty(STDERR_FILENO)) std::fprintf(stderr, "\rsmc tune: %s: evaluation %zu ", base.case_name.c_str(), notes.size());
      return tp;
    };
    design::TuneOptions to;
    to.method = method;
    to.max_evaluations = opt.evaluations;
    to.seconds = opt.seconds;
    to.stop_requested = [] { return SignalGuard::raised(); };
    try {
      res = design::maximise(pb, to);
    } catch (const std::exception& e) {
      say("error", fmt::format("the search failed: {}", e.what()));
      return kFailed;
    }
    if (isatty(STDERR_FILENO)) std::fprintf(stderr, "\n");
    interrupted = SignalGuard::raised();
    stop = res.stop;
    best = res.x;
  } else {
    // ---- cutting planes: the SDP on a finite set of domain points, then the certifier ----
    const std::size_t ci = groups[0].second[0];
    // the probes: M(z; p) at the box's middle and one step along each key; the
    // condition must be affine in the keys (checked at a further point)
    const Eigen::VectorXd mid = 0.5 * (lo + hi);
    auto spec_at = [&](const Eigen::VectorXd& p) -> std::shared_ptr<const design::ConditionSpec> {
      const Design d = eval(p);
      notes.push_back(d.error);
      design::TuneHistoryRow h;  // a probe of how M depends on the keys
      h.evaluation = static_cast<long>(notes.size());
      h.phase = "sdp probe";
      h.x = p;
      h.value = value_of(d, p);
      h.feasible = d.report && d.report->conditions[ci].verdict == Verdict::Holds;
      res.history.push_back(h);
      if (!d.report) throw cases::InputError(fmt::format("--method sdp: the design at {} cannot be evaluated: {}", point_text(params, p), d.error));
      return d.report->conditions[ci].spec;
    };
    std::vector<std::shared_ptr<const design::ConditionSpec>> probe;
    std::vector<double> step(static_cast<std::size_t>(n));
    try {
      probe.push_back(spec_at(mid));
      for (int i = 0; i < n; ++i) {
        Eigen::VectorXd p = mid;
        step[static_cast<std::size_t>(i)] = 0.25 * (hi(i) - lo(i));
        p(i) += step[static_cast<std::size_t>(i)];
        probe.push_back(spec_at(p));
        if (probe.back()->domain.lo != probe[0]->domain.lo || probe.back()->domain.hi != probe[0]->domain.hi)
          throw cases::InputError(fmt::format("--method sdp: {} changes the condition's domain; the SDP needs a fixed one",
                                              params[static_cast<std::size_t>(i)].key));
      }
    } catch (const cases::InputError& e) {
      say("error", e.what());
      return kBadInput;
    }
    const design::DomainBox dom = probe[0]->domain;
    auto sym = [](const Eigen::MatrixXd& M) { return Eigen::MatrixXd(0.5 * (M + M.transpose())); };
    auto block_at = [&](const Eigen::VectorXd& z) {
      design::LmiBlock b;
      const Eigen::MatrixXd M0 = sym(probe[0]->matrix(z));
      b.F.push_back(M0);
      for (int i = 0; i < n; ++i)
        b.F.push_back((sym(probe[static_cast<std::size_t>(i + 1)]->matrix(z)) - M0) / step[static_cast<std::size_t>(i)]);
      return b;
    };
    std::vector<Eigen::VectorXd> Z;
    Z.push_back(0.5 * (dom.lo + dom.hi));
    for (std::size_t k = 0; k < probe.size(); ++k) {  // each probe's worst sampled point
      const auto r = design::sample(*probe[k], cases::sampling_options(base));
      if (r.worst_point.size() == dom.dims()) Z.push_back(r.worst_point);
    }
    {  // affine in the keys: M at a third point against the prediction
      Eigen::VectorXd pr = lo + 0.7 * (hi - lo);
      std::shared_ptr<const design::ConditionSpec> chk;
      try {
        chk = spec_at(pr);
      } catch (const cases::InputError& e) {
        say("error", e.what());
        return kBadInput;
      }
      double dev = 0.0, scale = 1e-300;
      for (const auto& z : Z) {
        const design::LmiBlock b = block_at(z);
        Eigen::MatrixXd pred = b.F[0];
        for (int i = 0; i < n; ++i) pred += (pr(i) - mid(i)) * b.F[static_cast<std::size_t>(i + 1)];
        dev = std::max(dev, (sym(chk->matrix(z)) - pred).cwiseAbs().maxCoeff());
        scale = std::max(scale, pred.cwiseAbs().maxCoeff());
      }
      if (dev > 1e-8 * scale) {
        say("error", fmt::format("--method sdp: '{}' is not affine in the keys (M at {} deviates from the affine "
                                 "prediction by {:.3g} of its size); use --method cobyla",
                                 base_report.conditions[ci].id, point_text(params, pr), dev / scale));
        return kBadInput;
      }
    }
    bool proved = false;
    const auto t_cut = std::chrono::steady_clock::now();
    for (long it = 1; it <= opt.cuts && !proved; ++it) {
      if (SignalGuard::raised()) {
        interrupted = true;
        break;
      }
      std::vector<design::LmiBlock> blocks;
      for (const auto& z : Z) blocks.push_back(block_at(z));
      const design::LmiResult s = design::lmi_max_min_eigenvalue(blocks, lo - mid, hi - mid);
      nlohmann::json row = {{"iteration", it}, {"points", Z.size()}, {"sdpa_phase", s.phase}, {"sdp_t", s.t}};
      if (!s.solved) {
        stop = fmt::format("SDPA found no solution ({}) on {} points", s.phase, Z.size());
        sdp_log.push_back(row);
        break;
      }
      const Eigen::VectorXd p = mid + s.x;
      best = p;
      const Design d = eval(p);
      notes.push_back(d.error);
      design::TuneHistoryRow h;
      h.evaluation = static_cast<long>(notes.size());
      h.phase = "sdp";
      h.x = p;
      h.value = value_of(d, p);
      h.feasible = d.report && d.report->conditions[ci].verdict == Verdict::Holds;
      res.history.push_back(h);
      row["x"] = point_json(params, p);
      if (!d.report) {
        stop = "the SDP's design cannot be evaluated: " + d.error;
        sdp_log.push_back(row);
        break;
      }
      cases::VerifyReport rep = *d.report;
      const auto& c = rep.conditions[ci];
      row["sampled_margin"] = c.margin;
      std::fprintf(stderr, "smc tune: cut %ld: %zu points, SDP t = %.4g, sampled margin %.4g\n", it, Z.size(), s.t, c.margin);
      if (c.verdict != Verdict::Holds) {  // the sampled search found a worse point: add it
        Eigen::VectorXd zw(dom.dims());
        for (int k = 0; k < dom.dims(); ++k) zw(k) = c.worst_point[static_cast<std::size_t>(k)].second;
        Z.push_back(zw);
        row["added"] = "the sampled worst point";
        sdp_log.push_back(row);
        continue;
      }
      if (!opt.certify) {  // holds by the sampled search: the SDP's design is the result
        final_report = rep;
        proved = true;
        stop = "the sampled search finds no point below the SDP's margin (not certified: --certify proves it)";
        sdp_log.push_back(row);
        break;
      }
      const double left = std::max(1.0, opt.budget - seconds_since(t_cut));
      certify_named(rep, {ci}, left / 2.0, opt.threads);
      const auto& cr = rep.conditions[ci].certified;
      row["certified"] = design::to_string(cr.verdict);
      if (cr.verdict == design::Certified::Proved) {
        final_report = rep;
        proved = true;
        stop = fmt::format("proved after {} cut{}", it, it == 1 ? "" : "s");
      } else if (cr.verdict == design::Certified::Refuted && cr.counterexample.size() == dom.dims()) {
        Z.push_back(cr.counterexample);
        row["added"] = "the certifier's counterexample";
      } else {
        int added = 0;
        for (const auto& b : cr.worst_boxes) {
          if (added == 4) break;
          Eigen::VectorXd zc(dom.dims());
          for (int k = 0; k < dom.dims() && k < static_cast<int>(b.box.size()); ++k)
            zc(k) = 0.5 * (b.box[static_cast<std::size_t>(k)].first + b.box[static_cast<std::size_t>(k)].second);
          Z.push_back(zc);
          ++added;
        }
        row["added"] = fmt::format("the midpoints of {} undecided boxes", added);
        if (added == 0) stop = "undecided, and the certifier left no boxes to add";
      }
      sdp_log.push_back(row);
      if (seconds_since(t_cut) > opt.budget) {
        stop = fmt::format("the budget of {:g} s ended after {} cuts", opt.budget, it);
        break;
      }
    }
    if (!proved && stop.empty()) stop = fmt::format("{} cuts without a proof", opt.cuts);
    res.x = best;
    res.feasible = proved;
    res.evaluations = static_cast<long>(notes.size());
  }
  if (best.size() != n) {
    say("error", "the search evaluated no design: " + (notes.empty() ? std::string("nothing ran") : notes.back()));
    return interrupted ? kInterrupted : kFailed;
  }

  // ---- the result: its report, certified ----
  Design fin = eval(best);
  std::string verdict_line;
  bool ok = fin.report.has_value() && res.feasible;
  if (final_report) fin.report = final_report;
  bool certified_all = false;
  if (ok && opt.certify && !final_report) {  // the goal's conditions: prove the design found
    cases::VerifyReport rep = *fin.report;
    certified_all = certify_named(rep, named, opt.budget, opt.threads);
    fin.report = rep;
  } else if (final_report) {
    certified_all = opt.certify;
  } else if (opt.certify && fin.report && !interrupted) {
    // no feasible design: the best one's certified verdicts (a refutation
    // shows its failure is not a sampling artefact)
    cases::VerifyReport rep = *fin.report;
    certify_named(rep, named, opt.budget, opt.threads);
    fin.report = rep;
  }
  // every named condition must hold at the result (the goal's own: the search maximised their margin)
  if (fin.report)
    for (std::size_t i : named) res.feasible = res.feasible && fin.report->conditions[i].verdict == Verdict::Holds;
  ok = ok && res.feasible && fin.report.has_value() && (!opt.certify || certified_all);
  const design::TunePoint fv = value_of(fin, best);

  const std::string method_text =
      sdp ? std::string("sdp (SDPA, cutting planes)")
          : goal.kind == Goal::Conditions ? std::string(design::to_string(method))
          : n == 1 ? fmt::format("bisection on {}", goal.key)
                   : fmt::format("bisection on {}, {} on the other keys", goal.key, design::to_string(method));
  const double elapsed = seconds_since(t_start);  // the search and the certifier (tune.json and the report say the same)
  // ---- the folder: tuned.yaml, verify.json, history.csv, tune.json, figures ----
  nlohmann::json summary;
  std::vector<std::string> written;
  try {
    sim::StagedDir staged(out, opt.force, {"tuned.yaml", "verify.json", "history.csv", "tune.json", "figures"});
    const fs::path dir = staged.path();
    std::string objective_label = goal.kind == Goal::Conditions ? "smallest margin" : goal.key;
    {
      std::ofstream h(dir / "history.csv");
      h << "evaluation,phase";
      for (const auto& p : params) h << "," << p.key;
      h << ",objective";
      for (const auto& c : constraint_names) h << ",\"" << c << "\"";
      h << ",feasible,note\n";
      for (const auto& r : res.history) {
        h << r.evaluation << "," << r.phase;
        for (int i = 0; i < n; ++i) h << "," << num(r.x(i));
        const double obj = goal.kind == Goal::MinimizeKey ? -r.value.objective : r.value.objective;
        h << "," << (std::isfinite(obj) ? num(obj) : std::string("nan"));
        for (double c : r.value.constraints) h << "," << (std::isfinite(c) ? num(c) : std::string("nan"));
        std::string note = r.evaluation >= 1 && r.evaluation <= static_cast<long>(notes.size())
                               ? notes[static_cast<std::size_t>(r.evaluation - 1)] : "";
        std::replace(note.begin(), note.end(), '"', '\'');
        std::replace(note.begin(), note.end(), '\n', ' ');
        // feasible: every named condition and limit met (a condition goal's own conditions too)
        const bool meets = r.feasible && (goal.kind != Goal::Conditions || (std::isfinite(obj) && obj >= 0.0));
        h << "," << (meets ? 1 : 0) << ",\"" << note << "\"\n";
      }
      if (!h) throw std::runtime_error("writing history.csv");
      written.push_back("history.csv");
    }
    if (fin.report) {
      fin.report->case_name = base.case_name + "-tuned";
      sim::write_report_file(dir / "verify.json", cases::to_json(*fin.report), true);
      written.push_back("verify.json");
    }
    if (ok || res.feasible) {
      std::ofstream y(dir / "tuned.yaml");
      y << tuned_yaml(target, base, sets, params, best, command_line);
      if (!y) throw std::runtime_error("writing tuned.yaml");
      y.close();
      // the file must give the design that was evaluated
      const cases::Scenario back = cases::load_case((dir / "tuned.yaml").string(), {});
      for (int i = 0; i < n; ++i)
        if (back.number(params[static_cast<std::size_t>(i)].key) != best(i))
          throw std::runtime_error("tuned.yaml does not give back " + params[static_cast<std::size_t>(i)].key);
      written.push_back("tuned.yaml");
    }
    summary["written_by"] = std::string("smc tune ") + SMC_VERSION_STRING;
    summary["case"] = base.case_name;
    summary["command"] = command_line;
    summary["goal"] = goal.describe();
    summary["method"] = method_text;
    summary["evaluations"] = static_cast<long>(notes.size());
    summary["seconds"] = elapsed;
    summary["stop"] = stop;
    summary["interrupted"] = interrupted;
    nlohmann::json box = nlohmann::json::object();
    for (const auto& p : params)
      box[p.key] = {{"lo", p.lo}, {"hi", p.hi}, {"was", std::isnan(p.current) ? nlohmann::json(nullptr) : nlohmann::json(p.current)},
                    {"unit", p.unit}};
    summary["box"] = box;
    summary["result"] = point_json(params, best);
    summary["objective"] = std::isfinite(fv.objective)
                               ? nlohmann::json(goal.kind == Goal::MinimizeKey ? -fv.objective : fv.objective)
                               : nlohmann::json(nullptr);
    summary["feasible"] = res.feasible;
    summary["certified"] = opt.certify ? nlohmann::json(certified_all) : nlohmann::json(nullptr);
    nlohmann::json conds = nlohmann::json::array();
    if (fin.report)
      for (std::size_t i : named) {
        const auto& c = fin.report->conditions[i];
        nlohmann::json cj = {{"id", c.id}, {"equation", c.equation}, {"verdict", design::to_string(c.verdict)},
                             {"margin", std::isfinite(c.margin) ? nlohmann::json(c.margin) : nlohmann::json(nullptr)}};
        if (opt.certify) {
          cj["certified"] = design::to_string(c.certified.verdict);
          if (std::isfinite(c.certified.certified_lower)) cj["certified_lower"] = c.certified.certified_lower;
          cj["how"] = c.certified.how;
        }
        if (c.verdict != Verdict::Holds)
          if (const nlohmann::json o = obstacle(c); !o.is_null()) cj["obstacle"] = o;
        conds.push_back(cj);
      }
    summary["conditions"] = conds;
    if (!fin.metrics.is_null())
      for (const auto& l : limits)
        if (auto v = metric_of(fin.metrics, l.metric)) summary["limits"][l.text] = *v;
    if (opt.limit_samples > 0 && !limits.empty())
      summary["limits_measured_on"] =
          fmt::format("the worst of samples 0..{} of the sweep seeded {} (smc sweep {} --samples {} --seed {}{})",
                      opt.limit_samples - 1, opt.seed, target, opt.limit_samples, opt.seed,
                      opt.initial_set ? "" : " --no-initial-set");
    else if (!limits.empty())
      summary["limits_measured_on"] = "the nominal run";
    if (sdp) summary["cuts"] = sdp_log;
    sim::write_report_file(dir / "tune.json", summary, true);
    written.push_back("tune.json");
    if (opt.figures && res.history.size() > 1) {
      if (draw_history(dir, objective_label, goal.kind == Goal::MinimizeKey)) written.push_back("figures/history.png");
      else say("warning", "the figure was not drawn (/usr/bin/python3 with matplotlib)");
    }
    staged.commit();
  } catch (const sim::OutputRefused& e) {
    say("error", e.what());
    return kBadInput;
  } catch (const std::exception& e) {
    say("error", fmt::format("writing {}: {}", out.string(), e.what()));
    return kIoError;
  }

  // ---- the report ----
  std::printf("smc tune %s: %s, over %s\n", base.case_name.c_str(), goal.describe().c_str(), [&] {
    std::string s;
    for (const auto& p : params) s += fmt::format("{}{} in [{}, {}]", s.empty() ? "" : ", ", p.key, short_num(p.lo), short_num(p.hi));
    return s;
  }().c_str());
  std::printf("  method %s, %zu evaluations, %.1f s: %s\n", method_text.c_str(), notes.size(), elapsed, stop.c_str());
  std::printf("  result: %s\n", point_text(params, best).c_str());
  for (const auto& p : params)
    if (!std::isnan(p.current)) std::printf("    %s was %s\n", p.key.c_str(), short_num(p.current).c_str());
  if (fin.report)
    for (std::size_t i : named) {
      const auto& c = fin.report->conditions[i];
      std::printf("  %-30s %-12s %-6s margin %-11.4g%s\n", c.id.c_str(), c.equation.c_str(), design::to_string(c.verdict),
                  c.margin,
                  opt.certify ? fmt::format(" certified: {}", design::to_string(c.certified.verdict)).c_str() : "");
    }
  if (fin.report)
    for (std::size_t i : named)
      if (fin.report->conditions[i].verdict != Verdict::Holds)
        if (const nlohmann::json o = obstacle(fin.report->conditions[i]); !o.is_null())
          std::printf("    %s: %s\n", fin.report->conditions[i].id.c_str(), o["text"].get<std::string>().c_str());
  for (const auto& l : limits)
    if (auto v = metric_of(fin.metrics, l.metric))
      std::printf("  limit %-24s %.4g%s\n", l.text.c_str(), *v,
                  opt.limit_samples > 0 ? fmt::format(" (the worst of {} sweep samples)", opt.limit_samples).c_str() : "");
  std::printf("  wrote %s: ", out.string().c_str());
  for (std::size_t i = 0; i < written.size(); ++i) std::printf("%s%s", i ? ", " : "", written[i].c_str());
  std::printf("\n");
  if (interrupted) {
    say("note", fmt::format("interrupted by {}: the best design so far is written", SignalGuard::name()));
    return kInterrupted;
  }
  if (!res.feasible) {
    std::string what;
    for (std::size_t g = 0; g < groups.size(); ++g) what += (what.empty() ? "" : ", ") + groups[g].first;
    for (const auto& l : limits) what += (what.empty() ? "" : ", ") + l.text;
    std::printf("no parameters in the box satisfy %s (%s); the least infeasible design is %s\n", what.c_str(),
                goal.kind == Goal::Conditions ? fmt::format("best margin {:.4g}", fv.objective).c_str() : "the search found none",
                point_text(params, best).c_str());
    return kFailed;
  }
  if (opt.certify && !certified_all) {
    std::printf("the tuned design holds by the sampled search, but the certifier did not prove every named condition "
                "(tune.json; a longer --budget, or a box further inside)\n");
    return kFailed;
  }
  return ok ? kOk : kFailed;
}

}  // namespace smc::app
