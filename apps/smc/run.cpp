#include "run.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "registry.hpp"
#include "smc/sim/output.hpp"

namespace smc::app {

namespace fs = std::filesystem;

namespace {

/// A progress line on stderr, only for runs longer than a second.
class ProgressLine {
 public:
  ProgressLine(std::string name, double T) : name_(std::move(name)), T_(T) {}
  void operator()(double t) {
    const double el = elapsed();
    if (el < 1.0 || el - last_ < 0.25) return;
    last_ = el;
    shown_ = true;
    std::fprintf(stderr, "\rsmc: %s  t = %.3f / %.3f  (%3.0f%%, %.1f s)", name_.c_str(), t, T_,
                 100.0 * t / T_, el);
    std::fflush(stderr);
  }
  ~ProgressLine() {
    if (shown_) std::fprintf(stderr, "\n");
  }

 private:
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  std::string name_;
  double T_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double last_ = 0.0;
  bool shown_ = false;
};

std::string python() {
  const char* p = std::getenv("SMC_PYTHON");
  return p && *p ? p : "/usr/bin/python3";
}

/// Draw the figures of a run folder with matplotlib; false (and a warning) if that fails.
bool draw_figures(const fs::path& dir) {
  const fs::path script = fs::temp_directory_path() / fmt::format("smc_plot_{}.py", ::getpid());
  {
    std::ofstream f(script);
    f << cases::plot_script();
  }
  const std::string cmd = fmt::format("'{}' '{}' '{}' 2>&1", python(), script.string(), dir.string());
  std::FILE* p = ::popen(cmd.c_str(), "r");
  std::string out;
  if (p) {
    char buf[512];
    while (std::fgets(buf, sizeof buf, p)) out += buf;
  }
  const int rc = p ? ::pclose(p) : -1;
  std::error_code ec;
  fs::remove(script, ec);
  if (rc != 0) {
    std::fprintf(stderr, "smc: warning: figures not drawn (%s):\n%s", python().c_str(), out.c_str());
    return false;
  }
  return true;
}

std::string fmt_opt(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || j[key].is_null()) return "null";
  if (j[key].is_number()) return fmt::format("{:.6g}", j[key].get<double>());
  return j[key].dump();
}

}  // namespace

int list_command() {
  for (const auto& c : cases::builtin_cases()) {
    const cases::Scenario sc = cases::load_case(c.name, {});
    std::printf("%-26s %s  [thesis %s]\n", c.name.c_str(), sc.title.c_str(), sc.thesis.c_str());
  }
  return 0;
}

int verify_command(const std::string& case_or_file, const std::vector<std::string>& sets,
                   const std::string& json_file) {
  cases::VerifyReport rep;
  std::string json_path = json_file;
  try {
    const cases::Scenario sc = cases::load_case(case_or_file, sets);
    rep = cases::verify_scenario(sc);
    if (json_path.empty()) json_path = fmt::format("out/verify-{}.json", sc.case_name);
  } catch (const cases::InputError& e) {
    std::fprintf(stderr, "smc: error: %s\n", e.what());
    return 2;
  }
  std::printf("smc verify %s\n  domain: %s\n\n", rep.case_name.c_str(), rep.domain.c_str());
  for (const auto& c : rep.conditions) {
    std::printf("%-30s %-16s %-8s margin %-12s %s\n", c.id.c_str(), c.equation.c_str(),
                design::to_string(c.verdict), fmt::format("{:.4g}", c.margin).c_str(),
                c.agrees ? "" : "<- DISAGREES WITH THE THESIS");
    std::printf("    %s\n    margin: %s\n", c.statement.c_str(), c.margin_meaning.c_str());
    if (!c.worst_point.empty()) {
      std::string wp;
      for (const auto& [k, v] : c.worst_point) wp += fmt::format("{}{} = {:.6g}", wp.empty() ? "" : ", ", k, v);
      std::printf("    worst point: %s  (%ld evaluations)\n", wp.c_str(), c.evaluations);
    }
    std::printf("    thesis: %s\n", c.thesis_claim.c_str());
    if (!c.note.empty()) std::printf("    note: %s\n", c.note.c_str());
  }
  try {
    const fs::path p(json_path);
    if (p.has_parent_path()) fs::create_directories(p.parent_path());
    const fs::path tmp = p.string() + fmt::format(".partial-{}", ::getpid());
    sim::write_json(tmp, cases::to_json(rep));
    fs::rename(tmp, p);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "smc: error: writing %s: %s\n", json_path.c_str(), e.what());
    return 1;
  }
  std::printf("\n%s; wrote %s\n", rep.all_hold() ? "every condition holds" : "some conditions do not hold",
              json_path.c_str());
  return rep.all_hold() ? 0 : 1;
}

int run_command(const std::string& case_or_file, const std::vector<std::string>& sets,
                const std::string& out_dir, bool figures) {
  cases::CaseRun run;
  cases::Scenario sc;
  try {
    sc = cases::load_case(case_or_file, sets);
    ProgressLine progress(sc.case_name, sc.number("sim.T"));
    run = cases::run_scenario(sc, [&](double t) { progress(t); });
  } catch (const cases::InputError& e) {
    std::fprintf(stderr, "smc: error: %s\n", e.what());
    return 2;
  }
  const sim::SimResult& r = run.result;
  try {
    sim::StagedDir staged{fs::path(out_dir)};
    sim::write_trajectory_csv(staged.path() / "trajectory.csv", r);
    if (r.ok()) {
      sim::write_json(staged.path() / "metrics.json", run.metrics);
    } else {
      nlohmann::json f = run.metrics;
      f["failure"] = r.message;
      sim::write_json(staged.path() / "failure.json", f);
    }
    bool drew = false;
    if (figures && r.rows > 1) drew = draw_figures(staged.path());
    (void)drew;
    staged.commit();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "smc: error: writing %s: %s\n", out_dir.c_str(), e.what());
    return 1;
  }
  const auto& m = run.metrics;
  if (!r.ok()) {
    std::fprintf(stderr, "smc: run failed: %s: %s\n  (trajectory up to the failure and failure.json in %s)\n",
                 sc.case_name.c_str(), r.message.c_str(), out_dir.c_str());
    return 1;
  }
  std::printf("%s: completed in %.3f s wall; reaching_time %s", sc.case_name.c_str(),
              m["wall_seconds"].get<double>(), fmt_opt(m, "reaching_time").c_str());
  if (m.contains("reaching_bound")) std::printf(" (bound %s)", fmt_opt(m, "reaching_bound").c_str());
  if (m.contains("pos_err_rms_after_2s"))
    std::printf("; pos_err_rms_after_2s %s, pos_err_max_after_2s %s",
                fmt_opt(m, "pos_err_rms_after_2s").c_str(), fmt_opt(m, "pos_err_max_after_2s").c_str());
  std::printf("\n  wrote %s/{trajectory.csv, metrics.json%s}\n", out_dir.c_str(),
              figures ? ", figures/" : "");
  return 0;
}

}  // namespace smc::app
