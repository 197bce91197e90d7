#include "run.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <thread>

#include <fmt/format.h>

#include "pil.hpp"
#include "registry.hpp"
#include "run_folder.hpp"
#include "sweep.hpp"
#include "signals.hpp"
#include "smc/sim/output.hpp"

extern char** environ;

namespace smc::app {

namespace fs = std::filesystem;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// A progress line on stderr, only for runs longer than a second; on a
/// terminal it rewrites itself, in a log it prints a line every 10 s.
class ProgressLine {
 public:
  ProgressLine(std::string name, double T) : name_(std::move(name)), T_(T), tty_(::isatty(2) == 1) {}
  void operator()(double t) {
    const double el = seconds_since(start_);
    if (el < 1.0 || el - last_ < (tty_ ? 0.25 : 10.0)) return;
    last_ = el;
    shown_ = true;
    std::fprintf(stderr, "%ssmc: %s  t = %.3f / %.3f  (%3.0f%%, %.1f s)%s", tty_ ? "\r" : "", name_.c_str(), t, T_,
                 100.0 * t / T_, el, tty_ ? "" : "\n");
    std::fflush(stderr);
  }
  ~ProgressLine() {
    if (shown_ && tty_) std::fprintf(stderr, "\n");
  }

 private:
  std::string name_;
  double T_;
  bool tty_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double last_ = 0.0;
  bool shown_ = false;
};

std::string python() {
  const char* p = std::getenv("SMC_PYTHON");
  return p && *p ? p : "/usr/bin/python3";
}

using Figures = cases::FiguresOutcome;

/// The figure script (tools/plot_case.py, embedded), one Python process per
/// run, started before the simulation so that Python's and matplotlib's
/// imports (about half a second) run beside it on the other core. It waits
/// on its stdin for its arguments (one per line, then an empty line; EOF:
/// exit) and then draws every figure, in every format. Its script, log and
/// the trajectory it reads (.plot-data.npy: full doubles, no CSV parsing)
/// are temporary files of the staged folder, removed here.
class Plotter {
 public:
  explicit Plotter(const fs::path& dir)
      : script_(dir / ".plot_case.py"), log_(dir / ".plot.log"), data_(dir / ".plot-data.npy"), dir_(dir) {
    {
      std::ofstream f(script_);
      f << cases::plot_script();
    }
    int fds[2];
    if (::pipe(fds) != 0) return;
    ::fcntl(fds[1], F_SETFD, FD_CLOEXEC);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[0], 0);
    posix_spawn_file_actions_addclose(&fa, fds[0]);
    posix_spawn_file_actions_addopen(&fa, 1, log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    const std::string s = script_.string(), d = dir_.string();
    char wait_flag[] = "--wait";
    char* args[] = {const_cast<char*>(py_.c_str()), const_cast<char*>(s.c_str()), const_cast<char*>(d.c_str()),
                    wait_flag, nullptr};
    const int rc = posix_spawn(&pid_, py_.c_str(), &fa, nullptr, args, environ);
    posix_spawn_file_actions_destroy(&fa);
    ::close(fds[0]);
    if (rc == 0) {
      wfd_ = fds[1];
    } else {
      ::close(fds[1]);
      pid_ = 0;
    }
  }
  Plotter(const Plotter&) = delete;
  Plotter& operator=(const Plotter&) = delete;
  ~Plotter() {
    if (wfd_ >= 0) ::close(wfd_);  // EOF: the script exits without drawing
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      int st = 0;
      while (::waitpid(pid_, &st, 0) < 0 && errno == EINTR) {
      }
    }
    std::error_code ec;
    fs::remove(script_, ec);
    fs::remove(log_, ec);
    fs::remove(data_, ec);
  }

  /// Hand the script the trajectory and wait for it. A signal kills it and
  /// returns Interrupted.
  Figures draw(const sim::SimResult& r, const std::vector<std::string>& formats) {
    if (pid_ <= 0) return fail(": cannot start it");
    sim::write_trajectory_npy(data_, r);
    std::string fmts;
    for (const auto& x : formats) fmts += (fmts.empty() ? "" : ",") + x;
    const std::string msg = "--data=" + data_.string() + "\n--formats=" + fmts + "\n\n";
    struct sigaction ign {}, old {};
    ign.sa_handler = SIG_IGN;
    sigaction(SIGPIPE, &ign, &old);  // the script may have died: EPIPE, not death
    const bool sent = ::write(wfd_, msg.data(), msg.size()) == static_cast<ssize_t>(msg.size());
    sigaction(SIGPIPE, &old, nullptr);
    ::close(wfd_);
    wfd_ = -1;
    int status = 0;
    bool killed = false;
    while (true) {
      const pid_t w = ::waitpid(pid_, &status, WNOHANG);
      if (w == pid_) break;
      if (w < 0 && errno != EINTR) break;
      if (SignalGuard::raised() && !killed) {
        ::kill(pid_, SIGTERM);
        killed = true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    pid_ = 0;
    if (SignalGuard::raised()) return Figures::Interrupted;
    if (!sent || !WIFEXITED(status) || WEXITSTATUS(status) != 0) return fail("");
    return Figures::Drawn;
  }

 private:
  Figures fail(const char* why) {
    std::ifstream in(log_);
    std::stringstream ss;
    ss << in.rdbuf();
    std::fprintf(stderr, "smc: warning: figures not drawn (%s%s):\n%s", py_.c_str(), why, ss.str().c_str());
    return Figures::Failed;
  }
  std::string py_ = python();
  fs::path script_, log_, data_, dir_;
  pid_t pid_ = 0;
  int wfd_ = -1;
};

/// A number for people: 4 significant digits, never "-0", "n/a" if not finite.
std::string num(double v) {
  if (!std::isfinite(v)) return "n/a";
  if (v == 0.0) return "0";
  std::string s = fmt::format("{:.4g}", v);
  if (s == "-0") s = "0";
  return s;
}

std::string num_of(const nlohmann::json& m, const char* key) {
  if (!m.contains(key) || m[key].is_null()) return "n/a";
  if (m[key].is_number()) return num(m[key].get<double>());
  return m[key].dump();
}

/// The one-line summary of a run: status, reaching, final state norm,
/// settling, safety margins, tracking errors, times.
std::string summary(const cases::Scenario& sc, const sim::SimResult& r, const nlohmann::json& m, double total) {
  std::string s = fmt::format("{}: {}", sc.case_name, r.ok() ? "completed" : to_string(r.reason));
  const std::string tu = m.value("time_unit", std::string("s"));  // the case's time: h for the CSTR
  if (m.contains("reaching_time")) {
    s += m["reaching_time"].is_null()
             ? "; surface not reached"
             : fmt::format("; reached the surface at t = {} {}", num_of(m, "reaching_time"), tu);
    if (m.contains("reaching_bound"))
      s += fmt::format(" (bound ||sigma0||/eta = {} {})", num_of(m, "reaching_bound"), tu);
  }
  if (m.contains("final_state_norm")) s += fmt::format("; final ||x|| = {}", num_of(m, "final_state_norm"));
  if (m.contains("settling_time_2pct"))
    s += m["settling_time_2pct"].is_null()
             ? "; NOT settled (||x|| > 2% of ||x0|| at the end)"
             : fmt::format("; settled (2%) at {} {}", num_of(m, "settling_time_2pct"), tu);
  if (m.contains("min_spacing_margin")) {
    const double mm = m["min_spacing_margin"].is_number() ? m["min_spacing_margin"].get<double>() : NAN;
    s += fmt::format("; min spacing margin {} m{}", num(mm), mm < 0 ? fmt::format(" (UNSAFE: below the safe distance {})", m.value("safe_distance", std::string("(6.61)"))) : "");
  }
  if (m.contains("pos_err_rms_after_2s"))
    s += fmt::format("; position error after 2 s rms {} max {}", num_of(m, "pos_err_rms_after_2s"),
                     num_of(m, "pos_err_max_after_2s"));
  if (m.contains("max_abs_u")) {
    const std::string unit = m.value("max_abs_u_unit", std::string());
    if (unit == "mixed" && m.contains("max_abs_u_columns")) {  // inputs of different units: each with its own
      std::string each;
      for (const auto& [c, v] : m["max_abs_u_columns"].items()) {
        const auto doc = cases::find_column_doc(cases::find_system(sc.system)->columns, c);
        each += fmt::format("{}|{}| {} {}", each.empty() ? "" : ", ", c, num(v.get<double>()), doc ? doc->unit : "");
      }
      s += "; max " + each;
    } else {
      s += fmt::format("; max |u| {}{}", num_of(m, "max_abs_u"),
                       unit.empty() || unit == "1" ? "" : " " + unit);
    }
  }
  if (m.contains("chattering_index")) s += fmt::format("; chattering index {} 1/{}", num_of(m, "chattering_index"), tu);
  if (m.contains("v2v")) {  // the quasi-decentralised platoon's link (docs/v2v.md)
    const auto& v = m["v2v"];
    s += fmt::format("; V2V {:.0f} % of packets delivered, mean age {} {}", 100.0 * v.value("delivered_fraction", 0.0),
                     v["mean_age"].is_number() ? num(v["mean_age"].get<double>()) : std::string("n/a"), tu);
  }
  if (m.contains("perturbation_rate_max")) {  // a super-twisting law's assumption |d'| <= L along the run
    const bool within = m.value("perturbation_rate_within_L", false);
    const auto& from = m["perturbation_rate_within_L_from"];
    s += fmt::format("; |d'| max {} {} L = {}{}", num_of(m, "perturbation_rate_max"), within ? "<=" : ">",
                     num_of(m, "sta_L"),
                     within ? ""
                     : from.is_number()
                         ? fmt::format(" (the super-twisting gains' assumption holds only from t = {} {} on)",
                                       num(from.get<double>()), tu)
                         : std::string(" (the super-twisting gains' assumption does NOT hold)"));
  }
  s += fmt::format("; simulated in {} s, {} s in all", num(r.wall_seconds), num(total));
  return s;
}

}  // namespace

double parse_bytes(const std::string& text) {
  if (text.empty()) return -1;
  double mult = 1.0;
  std::string t = text;
  const char last = t.back();
  if (last == 'k' || last == 'K') mult = 1e3;
  if (last == 'M' || last == 'm') mult = 1e6;
  if (last == 'G' || last == 'g') mult = 1e9;
  if (last == 'T' || last == 't') mult = 1e12;
  if (mult != 1.0) t.pop_back();
  const auto v = cases::parse_number(t);
  if (!v || !(*v > 0)) return -1;
  const double b = *v * mult;
  return std::isfinite(b) ? b : -1;
}

int load_plugins(const std::vector<std::string>& files) {
  for (const auto& w : cases::load_plugins_on_search_path()) std::fprintf(stderr, "smc: warning: %s\n", w.c_str());
  try {
    for (const auto& f : files) cases::load_plugin(f);  // asked for by name: refused is an error
  } catch (const cases::InputError& e) {
    std::fprintf(stderr, "smc: error: %s\n", e.what());
    return kBadInput;
  }
  return kOk;
}

int list_command() {
  for (const auto& c : cases::builtin_cases()) {
    const cases::Scenario sc = cases::load_case(c.name, {});
    std::printf("%-26s %s  [thesis %s]\n", c.name.c_str(), sc.title.c_str(), sc.thesis.c_str());
  }
  for (const auto& p : cases::loaded_plugins()) {
    std::printf("\nplug-in %s (run a scenario file whose system: is one of these):\n", p.file.c_str());
    for (const auto& s : p.systems) {
      const cases::SystemDef* d = cases::find_system(s);
      std::printf("  system %-19s %zu keys%s\n", s.c_str(), d->params.size(), d->verify ? ", smc verify" : "");
    }
  }
  return kOk;
}

int params_command(const std::string& case_or_file, const std::vector<std::string>& sets) {
  try {
    const cases::Scenario sc = cases::load_case(case_or_file, sets);
    const cases::SystemDef* d = cases::find_system(sc.system);
    std::size_t wk = 3, wv = 5, wu = 4;
    for (const auto& p : d->params) {
      wk = std::max(wk, p.key.size());
      wv = std::max(wv, sc.text(p.key).size());
      wu = std::max(wu, p.unit.size());
    }
    std::printf("%s (system %s): every key, its value in this scenario, its unit and meaning\n", sc.case_name.c_str(),
                sc.system.c_str());
    std::printf("  %-*s  %-*s  %-*s  %s\n", static_cast<int>(wk), "key", static_cast<int>(wv), "value",
                static_cast<int>(wu), "unit", "meaning");
    for (const auto& p : d->params) {
      std::string doc = p.doc;
      if (p.type == cases::ParamType::Choice && doc.find(" | ") == std::string::npos) {
        std::string cs;
        for (const auto& c : p.choices) cs += (cs.empty() ? "" : " | ") + c;
        doc += "; one of: " + cs;
      }
      std::printf("  %-*s  %-*s  %-*s  %s\n", static_cast<int>(wk), p.key.c_str(), static_cast<int>(wv),
                  sc.text(p.key).c_str(), static_cast<int>(wu), p.unit.c_str(), doc.c_str());
    }
  } catch (const cases::InputError& e) {
    std::fprintf(stderr, "smc: error: %s\n", e.what());
    return kBadInput;
  }
  return kOk;
}

namespace {

/// The verify report for a reader: a table of verdicts (nothing cut: long
/// text goes to the notes under it), then one note per condition.
void print_verify_report(const cases::VerifyReport& rep) {
  std::printf("smc verify %s\n  domain: %s\n  %s\n\n", rep.case_name.c_str(), rep.domain.c_str(),
              rep.certified ? "certified: branch and bound on intervals over each condition's domain (docs/verification.md)"
                            : "sampled search: evidence, not proof (--certify proves or refutes)");
  std::size_t wid = 9, weq = 8;
  for (const auto& c : rep.conditions) {
    wid = std::max(wid, c.id.size());
    weq = std::max(weq, c.equation.size());
  }
  const bool cert = rep.certified;
  std::printf("%3s  %-*s  %-*s  %-8s  %s%-11s  %-7s  %s\n", "#", static_cast<int>(wid), "condition", static_cast<int>(weq),
              "equation", cert ? "sampled" : "verdict", cert ? "certified        " : "", "margin", "thesis", "agrees");
  int k = 0;
  for (const auto& c : rep.conditions) {
    ++k;
    const std::string claim = !c.in_thesis() ? "-" : (c.claim_holds ? "holds" : "fails");
    std::printf("%3d  %-*s  %-*s  %-8s  %s%-11s  %-7s  %s\n", k, static_cast<int>(wid), c.id.c_str(), static_cast<int>(weq),
                c.equation.c_str(), design::to_string(c.verdict),
                cert ? fmt::format("{:<17}", design::to_string(c.certified.verdict)).c_str() : "", num(c.margin).c_str(),
                claim.c_str(), !c.in_thesis() ? "(not in the thesis)" : (c.agrees ? "yes" : "NO"));
  }
  std::printf(
      "\n  verdict: holds / fails from the sampled search (no sample fails / a sample fails)%s.\n"
      "  margin: the smallest found; > 0 where the condition holds, < 0 where it fails (each one's meaning below).\n"
      "  thesis: what the thesis claims of the condition; agrees: whether our verdict matches that claim.\n",
      cert ? "; certified: proved (on every point of the domain), refuted (a point where it certainly fails), undecided "
             "(the budget ended), not certifiable (a number of a simulated run, or an identity that rounding hides: the "
             "note says which)"
           : "");
  std::printf("\nnotes:\n");
  k = 0;
  for (const auto& c : rep.conditions) {
    ++k;
    std::printf("%3d  %s %s: %s\n", k, c.id.c_str(), c.equation.c_str(), c.statement.c_str());
    std::printf("     margin = %s: %s\n", num(c.margin).c_str(), c.margin_meaning.c_str());
    if (!c.worst_point.empty() && !(c.worst_point.size() == 1 && c.worst_point[0].first == "-")) {
      std::string wp;
      for (std::size_t q = 0; q < c.worst_point.size(); ++q)
        wp += fmt::format("{}{} = {}", q ? ", " : "", c.worst_point[q].first, num(c.worst_point[q].second));
      std::printf("     smallest margin at: %s\n", wp.c_str());
    }
    if (c.spec) std::printf("     domain: %s\n", c.spec->domain.describe().c_str());
    if (c.in_thesis())
      std::printf("     thesis: %s -- we %s\n", c.thesis_claim.c_str(), c.agrees ? "agree" : "DISAGREE");
    else
      std::printf("     thesis: not in the thesis\n");
    if (!c.note.empty()) std::printf("     note: %s\n", c.note.c_str());
    if (!cert) continue;
    const design::CertifyResult& x = c.certified;
    if (!c.spec || !c.not_certifiable.empty()) {
      std::printf("     certified: not certifiable: %s\n", x.how.c_str());
    } else if (c.spec->kind == design::ConditionKind::Supremum) {
      if (std::isfinite(c.spec->bound))
        std::printf("     certified: %s: %s (%.2f s)\n",
                    x.verdict == design::Certified::Proved
                        ? "PROVED"
                        : (x.verdict == design::Certified::Refuted ? "REFUTED" : "UNDECIDED"),
                    x.how.c_str(), x.seconds);
      else
        std::printf("     certified: the supremum is in [%s, %s] (%.2f s)\n", num(x.supremum.lower).c_str(),
                    num(x.supremum.upper).c_str(), x.seconds);
    } else if (c.spec->custom && x.verdict != design::Certified::Undecided) {
      std::printf("     certified: %s: margin in [%s, %s]; %s (%.2f s)\n",
                  x.verdict == design::Certified::Proved ? "PROVED" : "REFUTED", num(x.counterexample_margin.lo).c_str(),
                  num(x.counterexample_margin.hi).c_str(), x.how.c_str(), x.seconds);
    } else if (x.verdict == design::Certified::Proved && c.spec->domain.dims() == 0) {
      std::printf("     certified: PROVED in intervals: %s > 0 (>= %s) in %.3f s\n", c.spec->margin_meaning.c_str(),
                  num(x.certified_lower).c_str(), x.seconds);
    } else if (x.verdict == design::Certified::Proved) {
      std::printf("     certified: PROVED over %ld boxes (depth %d) in %.2f s; certified margin >= %s (sampled minimum %s)\n",
                  x.boxes, x.max_depth, x.seconds, num(x.certified_lower).c_str(), num(x.margin_upper).c_str());
    } else if (x.verdict == design::Certified::Refuted) {
      std::string p, p2;
      for (Eigen::Index q = 0; q < x.counterexample.size(); ++q)
        p += fmt::format("{}{} = {:.10g}", q ? ", " : "", c.spec->domain.names[static_cast<std::size_t>(q)],
                         x.counterexample(q));
      for (Eigen::Index q = 0; q < x.counterexample2.size(); ++q)
        p2 += fmt::format("{}{} = {:.10g}", q ? ", " : "", c.spec->domain.names[static_cast<std::size_t>(q)],
                          x.counterexample2(q));
      if (c.spec->domain.dims() == 0)
        std::printf("     certified: REFUTED in intervals: %s is in [%.6g, %.6g]; %.3f s\n", c.spec->margin_meaning.c_str(),
                    x.counterexample_margin.lo, x.counterexample_margin.hi, x.seconds);
      else if (p2.empty())
        std::printf("     certified: REFUTED at %s: the margin there is in [%.6g, %.6g] (%s for certain); %.2f s\n",
                    p.c_str(), x.counterexample_margin.lo, x.counterexample_margin.hi, c.spec->strict ? "<= 0" : "< 0",
                    x.seconds);
      else
        std::printf("     certified: REFUTED: %s (at %s and at %s); %.2f s\n", x.how.c_str(), p.c_str(), p2.c_str(),
                    x.seconds);
    } else {
      std::printf("     certified: UNDECIDED after %ld boxes (depth %d), %.2f s: %.4f%% of the domain's volume proved "
                  "(certified margin there >= %s); %s\n",
                  x.boxes, x.max_depth, x.seconds, 100.0 * x.proved_share, num(x.certified_lower).c_str(), x.how.c_str());
      for (const auto& b : x.worst_boxes) {
        std::string bs;
        for (std::size_t q = 0; q < b.box.size(); ++q)
          bs += fmt::format("{}{} in [{:.6g}, {:.6g}]", q ? ", " : "", c.spec->domain.names[q], b.box[q].first,
                            b.box[q].second);
        std::printf("       open box: %s (margin >= %s)\n", bs.c_str(), num(b.lower).c_str());
      }
    }
  }
}

}  // namespace

int verify_command(const std::string& case_or_file, const std::vector<std::string>& sets, const VerifyOptions& opt) {
  cases::VerifyReport rep;
  std::string json_path = opt.json_file;
  try {
    const cases::Scenario sc = cases::load_case(case_or_file, sets);
    rep = cases::verify_scenario(sc);
    if (json_path.empty()) json_path = (fs::path("out") / sc.case_name / "verify.json").string();
  } catch (const cases::InputError& e) {
    std::fprintf(stderr, "smc: error: %s\n", e.what());
    return kBadInput;
  }
  if (opt.certify) cases::certify_report(rep, opt.budget, opt.threads);
  print_verify_report(rep);
  try {
    sim::write_report_file(json_path, cases::to_json(rep), opt.force);
  } catch (const sim::OutputRefused& e) {
    std::fprintf(stderr, "smc: error: --json: %s\n", e.what());
    return kBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "smc: error: writing %s: %s\n", json_path.c_str(), e.what());
    return kIoError;
  }
  long holds = 0;
  for (const auto& c : rep.conditions) holds += c.verdict == design::Verdict::Holds ? 1 : 0;
  if (rep.certified) {
    long n[5] = {0, 0, 0, 0, 0};
    for (const auto& c : rep.conditions) ++n[static_cast<int>(c.certified.verdict)];
    std::printf("\ncertified in %.1f s: %ld proved, %ld refuted, %ld undecided, %ld not certifiable (of which %ld hold)%s; "
                "wrote %s\n",
                rep.certify_seconds, n[1], n[2], n[3], n[4],
                [&] {
                  long h = 0;
                  for (const auto& c : rep.conditions)
                    h += c.certified.verdict == design::Certified::NotApplicable && c.verdict == design::Verdict::Holds;
                  return h;
                }(),
                rep.passed() ? "" : " (exit 1)", json_path.c_str());
  } else {
    std::printf("\n%ld of %zu conditions hold%s; wrote %s\n", holds, rep.conditions.size(), rep.passed() ? "" : " (exit 1)",
                json_path.c_str());
  }
  return rep.passed() ? kOk : kFailed;
}

namespace {

/// The systems whose law smc run --pil runs in QEMU: the exported laws of
/// chapters 4 and 5 (the chapter-5 robot's super-twisting variant included).
bool pil_supported(const std::string& system) { return system == "wmr-ch4-hw" || system == "wmr-ch5"; }

/// The PIL run against the host's: every column, bit for bit.
nlohmann::json compare_runs(const sim::SimResult& pil, const sim::SimResult& host) {
  nlohmann::json c;
  c["rows"] = pil.rows;
  c["host_rows"] = host.rows;
  bool same = pil.rows == host.rows && pil.columns == host.columns;
  nlohmann::json diff = nlohmann::json::object();
  long first_row = -1;
  std::string first_col;
  if (pil.columns == host.columns) {
    const std::size_t n = std::min(pil.rows, host.rows);
    for (std::size_t j = 0; j < pil.columns.size(); ++j) {
      double worst = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        const double a = pil.at(i, j), b = host.at(i, j);
        if (a == b || (std::isnan(a) && std::isnan(b))) continue;
        same = false;
        worst = std::max(worst, std::abs(a - b));
        if (first_row < 0 || static_cast<long>(i) < first_row) first_row = static_cast<long>(i), first_col = pil.columns[j];
      }
      if (worst > 0.0) diff[pil.columns[j]] = worst;
    }
  }
  c["bit_identical"] = same;
  c["max_abs_difference"] = diff;  // the columns that differ, with their largest |pil - host|
  if (first_row >= 0) c["first_difference"] = {{"row", first_row}, {"t", pil.at(static_cast<std::size_t>(first_row), 0)}, {"column", first_col}};
  return c;
}

/// A temporary folder of smc's own (mkdtemp), removed with everything in it
/// when it goes.
struct TempDir {
  fs::path path;
  TempDir() {
    std::string t = (fs::temp_directory_path() / "smc-pil-XXXXXX").string();
    if (!::mkdtemp(t.data())) throw std::runtime_error(fmt::format("cannot create a folder under {}: {}",
                                                                   fs::temp_directory_path().string(), std::strerror(errno)));
    path = t;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

}  // namespace

int run_command(const std::string& case_or_file, const std::vector<std::string>& sets, const RunOptions& opt) {
  const auto t_start = std::chrono::steady_clock::now();
  g_signal.store(0);
  cases::Scenario sc;
  try {
    if (opt.sample >= 0) {  // sample K of the sweep seeded S, drawn as smc sweep draws it (cases/sweep.hpp)
      cases::SweepDefinition def{case_or_file, sets, opt.sample + 1, opt.seed, opt.initial_set};
      const cases::SweepPlan plan(def);
      sc = plan.scenario(plan.draw(opt.sample));
    } else {
      if (const auto ranges = cases::split_sweep_sets(sets).ranges; !ranges.empty())
        throw cases::InputError(fmt::format("{}: a range or list is swept by `smc sweep`; `smc run` takes it with "
                                            "--sample K --seed S (one sample of that sweep)",
                                            ranges.front().where));
      sc = cases::load_case(case_or_file, sets);
    }
  } catch (const cases::InputError& e) {
    std::fprintf(stderr, "smc: error: %s\n", e.what());
    return kBadInput;
  }
  if (opt.controller_tape && sc.text("sim.mode") != "sampled") {  // known before the run (the system is checked after it)
    std::fprintf(stderr,
                 "smc: error: --controller-tape: %s (system %s, sim.mode = %s) records no controller tape: a tape "
                 "holds the samples of a sampled controller; add --set sim.mode=sampled\n",
                 sc.case_name.c_str(), sc.system.c_str(), sc.text("sim.mode").c_str());
    return kBadInput;
  }
  if (!opt.pil.empty()) {  // processor-in-the-loop: checked before any work
    if (opt.pil != "cortex-m3") {
      std::fprintf(stderr, "smc: error: --pil %s: the only target is cortex-m3 (QEMU's lm3s6965evb)\n", opt.pil.c_str());
      return kBadInput;
    }
    if (!pil_supported(sc.system)) {
      std::fprintf(stderr,
                   "smc: error: --pil: %s (system %s): processor-in-the-loop runs the laws of systems wmr-ch4-hw "
                   "(the 100 Hz step of section 4.4.1) and wmr-ch5 (the GRF SMC (5.27) and its super-twisting "
                   "variant); replay the others with smc export (docs/firmware.md)\n",
                   sc.case_name.c_str(), sc.system.c_str());
      return kBadInput;
    }
    if (sc.text("sim.mode") != "sampled") {  // the firmware's law is sampled: so is the loop
      std::fprintf(stderr, "smc: --pil: the loop runs sampled at sim.Ts = %s s, the firmware's rate (%s says sim.mode = %s)\n",
                   sc.text("sim.Ts").c_str(), sc.values.at("sim.mode").where.c_str(), sc.text("sim.mode").c_str());
      sc.values["sim.mode"] = cases::ScenarioValue{"sampled", "--pil"};
    }
  }
  const std::string out_dir = opt.out_dir.empty() ? (fs::path("out") / sc.case_name).string() : opt.out_dir;
  // The output place is checked (rules, writability) before any work.
  std::optional<sim::StagedDir> staged;
  try {
    staged.emplace(fs::path(out_dir), opt.force);
  } catch (const sim::OutputRefused& e) {
    std::fprintf(stderr, "smc: error: %s\n", e.what());
    return kBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "smc: error: cannot write the output: %s\n", e.what());
    return kIoError;
  }
  SignalGuard signals;
  std::optional<Plotter> plotter;  // imports matplotlib while the case runs
  if (opt.figures) plotter.emplace(staged->path());
  sc.limits.max_output_bytes = opt.max_output;
  sc.limits.max_state_bytes = opt.max_output;
  sc.limits.steps_per_interval = opt.steps_per_interval;
  sc.limits.stop_requested = [] { return SignalGuard::raised(); };
  sc.limits.controller_tape = opt.controller_tape;
  cases::CaseRun run;
  std::optional<cases::CaseRun> host;  // --pil: the host's own sampled run, to compare with
  nlohmann::json pil;
  try {
    if (!opt.pil.empty()) {
      check_pil_tools();  // before any work
      host = cases::run_scenario(sc);
      TempDir work;  // smc's own: the firmware project, its build and the pipes
      // the link goes before the folder: QEMU is stopped before its folder is removed
      struct LinkReset {
        cases::Scenario& s;
        ~LinkReset() { s.limits.controller_link.reset(); }
      } link_reset{sc};
      std::fprintf(stderr, "smc: --pil: building the firmware of %s (arm-none-eabi-g++, %s)\n", sc.case_name.c_str(),
                   sc.values.count("controller.precision") ? sc.text("controller.precision").c_str() : "double");
      const PilImage img = build_pil_image(sc, sets, work.path);
      const auto link = std::make_shared<QemuLink>(img, work.path);
      sc.limits.controller_link = link;
      {
        ProgressLine progress(sc.case_name + " (PIL)", sc.number("sim.T"));
        run = cases::run_scenario(sc, [&](double t) { progress(t); });
      }
      if (link->exchanges == 0) throw std::runtime_error("the case's law did not use the link: no sample went to the firmware");
      pil = {{"target", opt.pil}, {"emulator", "qemu-system-arm -M lm3s6965evb -icount shift=7 (semihosting)"},
             {"precision", img.precision}, {"image", img.size}, {"law", link->law}};
      pil["firmware"] = link->finish();
      pil["host"] = compare_runs(run.result, host->result);
      run.metrics["pil"] = pil;
    } else {
      ProgressLine progress(sc.case_name, sc.number("sim.T"));
      run = cases::run_scenario(sc, [&](double t) { progress(t); });
    }
  } catch (const cases::InputError& e) {
    std::fprintf(stderr, "smc: error: %s\n", e.what());
    return kBadInput;  // the staging folder goes with `staged`
  } catch (const std::runtime_error& e) {
    if (opt.pil.empty()) throw;
    if (SignalGuard::raised()) {  // Ctrl-C while the firmware was built: nothing computed to keep
      std::fprintf(stderr, "smc: interrupted (%s) before the closed loop ran: nothing written\n", SignalGuard::name());
      return kInterrupted;
    }
    std::fprintf(stderr, "smc: error: --pil: %s\n", e.what());
    return kFailed;  // nothing written: the staging folder goes with `staged`
  }
  if (host) {  // the host's run next to the PIL run, and the comparison on its own
    try {
      sim::write_trajectory_csv(staged->path() / "host_trajectory.csv", host->result);
      sim::write_json(staged->path() / "pil.json", pil);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "smc: error: writing %s: %s\n", out_dir.c_str(), e.what());
      return kIoError;
    }
  }
  if (opt.controller_tape && !run.tape && run.subsystem_tapes.empty()) {
    std::fprintf(stderr,
                 "smc: error: --controller-tape: %s (system %s, sim.mode = %s) records no controller tape: its law is "
                 "not one smc export writes (smc export names those it does)\n",
                 sc.case_name.c_str(), sc.system.c_str(), sc.text("sim.mode").c_str());
    return kBadInput;
  }
  const sim::SimResult& r = run.result;
  const bool interrupted = r.reason == sim::StopReason::Interrupted;
  std::string written;  // for the summary line
  bool figures_interrupted = false, figures_drawn = false;
  try {
    cases::RunFolderOptions fo;
    fo.formats = opt.formats;
    fo.controller_tape = opt.controller_tape;
    if (interrupted) fo.failure = fmt::format("interrupted at t = {:.6f} s ({})", r.stop_time, SignalGuard::name());
    if (r.rows <= 1) plotter.reset();  // no figures of one row; its files go before the commit
    if (plotter)
      fo.figures = [&](const fs::path&, const nlohmann::json&) {
        const Figures f = SignalGuard::raised() ? Figures::NotAsked : plotter->draw(r, opt.figure_formats);
        plotter.reset();  // its temporary files go before the commit
        return f;
      };
    const cases::RunFolderWritten w = cases::write_run_folder(*staged, run, fo);
    for (std::size_t i = 0; i < w.files.size(); ++i) written += (i ? ", " : "") + w.files[i];
    figures_interrupted = w.figures == Figures::Interrupted;
    figures_drawn = w.figures == Figures::Drawn;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "smc: error: writing %s: %s\n", out_dir.c_str(), e.what());
    return kIoError;
  }
  const double total = seconds_since(t_start);
  if (interrupted) {
    std::fprintf(stderr, "smc: interrupted (%s) at t = %.6f %s of %s: the trajectory so far and failure.json are in %s\n",
                 SignalGuard::name(), r.stop_time, run.metrics.value("time_unit", std::string("s")).c_str(),
                 sc.case_name.c_str(), out_dir.c_str());
    return kInterrupted;
  }
  if (!r.ok()) {
    std::fprintf(stderr, "smc: run failed: %s: %s\n  (trajectory up to the failure and failure.json in %s)\n",
                 sc.case_name.c_str(), r.message.c_str(), out_dir.c_str());
    std::printf("%s\n", summary(sc, r, run.metrics, total).c_str());
    return kFailed;
  }
  if (host) written += ", host_trajectory.csv, pil.json";
  std::printf("%s\n  wrote %s/{%s%s}\n", summary(sc, r, run.metrics, total).c_str(), out_dir.c_str(), written.c_str(),
              figures_drawn ? ", figures/" : "");
  if (host) {
    const auto& fw = pil["firmware"];
    const auto& h = pil["host"];
    std::string cmp;
    if (h["bit_identical"].get<bool>()) {
      cmp = "the closed loop equals the host's sampled run bit for bit";
    } else {
      double worst = 0.0;
      std::string col;
      for (const auto& [c, v] : h["max_abs_difference"].items())
        if (v.get<double>() > worst) worst = v.get<double>(), col = c;
      cmp = fmt::format("differs from the host's sampled run: largest |PIL - host| {:.3g} in {}{}", worst, col,
                        h.contains("first_difference")
                            ? fmt::format(" (first at t = {:.4g} s, {})", h["first_difference"]["t"].get<double>(),
                                          h["first_difference"]["column"].get<std::string>())
                            : std::string());
    }
    const double budget = 84e6 * sc.number("sim.Ts");  // cycles per sample at the Due's 84 MHz
    std::printf("  PIL %s (%s, QEMU): %ld samples, %ld refused; %s; instructions per step mean %.0f, max %.0f (%.2f %% of "
                "the %.0f Hz budget at 84 MHz); flash %ld B, RAM %ld B, stack %ld B\n",
                opt.pil.c_str(), pil["precision"].get<std::string>().c_str(), fw["samples"].get<long>(),
                fw["refused"].get<long>(), cmp.c_str(), fw["instructions_per_step_mean"].get<double>(),
                fw["instructions_per_step_max"].get<double>(),
                100.0 * fw["instructions_per_step_max"].get<double>() / budget, 1.0 / sc.number("sim.Ts"),
                pil["image"]["flash_bytes"].get<long>(), pil["image"]["ram_bytes"].get<long>(), fw["stack_bytes"].get<long>());
  }
  if (figures_interrupted || SignalGuard::raised()) {
    std::fprintf(stderr, "smc: interrupted (%s) while drawing figures: the run's files are in %s, figures/ is not\n",
                 SignalGuard::name(), out_dir.c_str());
    return kInterrupted;
  }
  if (run.metrics.contains("violations") && !run.metrics["violations"].empty()) {
    for (const auto& v : run.metrics["violations"])
      std::fprintf(stderr, "smc: %s: %s: %s\n", opt.strict ? "error" : "warning",
                   v["condition"].get<std::string>().c_str(), v["message"].get<std::string>().c_str());
    if (opt.strict) {
      std::fprintf(stderr, "smc: --strict: the run breaks %zu condition(s) (listed in metrics.json, \"violations\")\n",
                   run.metrics["violations"].size());
      return kFailed;
    }
  }
  return kOk;
}

int run_python(const std::vector<std::string>& args) {
  const std::string py = python();
  std::vector<std::string> all = {py};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  int status = 0;
  if (posix_spawn(&pid, py.c_str(), nullptr, nullptr, argv.data(), environ) != 0) return 1;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return 1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

}  // namespace smc::app
