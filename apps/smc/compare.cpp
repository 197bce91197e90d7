// `smc compare RUN1 RUN2 [--out DIR] [--force] [--no-figures]`: two run
// folders side by side. The parameters that differ, every scalar metric of
// either run with the difference, written to DIR/compare.json, and RUN1's
// declared figures with RUN2's same columns overlaid (dashed) in
// DIR/figures, drawn by the embedded tools/plot_case.py (--compare).
#include <spawn.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "registry.hpp"
#include "run.hpp"
#include "smc/sim/output.hpp"

extern char** environ;

namespace smc::app {

namespace fs = std::filesystem;

namespace {

struct RunFolder {
  fs::path dir;
  nlohmann::json meta;
  bool failed = false;
};

RunFolder read_run(const std::string& dir) {
  RunFolder r{dir, {}, false};
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw cases::InputError(fmt::format("{}: not a folder (smc compare takes two folders smc run wrote)", dir));
  fs::path meta = r.dir / "metrics.json";
  if (!fs::exists(meta, ec)) {
    meta = r.dir / "failure.json";
    r.failed = true;
  }
  if (!fs::exists(meta, ec) || !fs::exists(r.dir / "trajectory.csv", ec))
    throw cases::InputError(fmt::format("{}: no metrics.json (or failure.json) and trajectory.csv: not a folder smc "
                                        "run wrote (with --format csv)",
                                        dir));
  std::ifstream f(meta);
  try {
    r.meta = nlohmann::json::parse(f);
  } catch (const nlohmann::json::exception& e) {
    throw cases::InputError(fmt::format("{}: not valid JSON: {}", meta.string(), e.what()));
  }
  if (!r.meta.is_object()) throw cases::InputError(fmt::format("{}: not a JSON object", meta.string()));
  return r;
}

std::string text_of(const nlohmann::json& v) {
  if (v.is_null()) return "null";
  if (v.is_number()) return fmt::format("{:.6g}", v.get<double>());
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

bool scalar(const nlohmann::json& v) { return v.is_number() || v.is_string() || v.is_boolean() || v.is_null(); }

/// The figure script on RUN1 with RUN2 overlaid; 0 when drawn.
int draw(const fs::path& staged, const RunFolder& a, const RunFolder& b, const std::vector<std::string>& formats) {
  const fs::path script = staged / ".plot_case.py";
  {
    std::ofstream f(script);
    f << cases::plot_script();
  }
  std::string fmts;
  for (const auto& x : formats) fmts += (fmts.empty() ? "" : ",") + x;
  const int rc = run_python({script.string(), a.dir.string(), "--compare=" + b.dir.string(), "--out=" + staged.string(),
                             "--formats=" + fmts});
  std::error_code ec;
  fs::remove(script, ec);
  return rc;
}

}  // namespace

int compare_command(const std::string& run1, const std::string& run2, const CompareOptions& opt) {
  RunFolder a, b;
  try {
    a = read_run(run1);
    b = read_run(run2);
  } catch (const cases::InputError& e) {
    std::fprintf(stderr, "smc: error: %s\n", e.what());
    return kBadInput;
  }
  const std::string ca = a.meta.value("case", std::string("?")), cb = b.meta.value("case", std::string("?"));
  std::printf("smc compare\n  1: %s  (case %s%s)\n  2: %s  (case %s%s)\n", run1.c_str(), ca.c_str(),
              a.failed ? ", failed" : "", run2.c_str(), cb.c_str(), b.failed ? ", failed" : "");
  nlohmann::json report = {{"run1", run1}, {"run2", run2}};

  // the parameters that differ (a scenario's values: the reason the runs differ)
  const nlohmann::json pa = a.meta.value("parameters", nlohmann::json::object());
  const nlohmann::json pb = b.meta.value("parameters", nlohmann::json::object());
  std::set<std::string> pkeys;
  for (const auto& [k, v] : pa.items()) pkeys.insert(k);
  for (const auto& [k, v] : pb.items()) pkeys.insert(k);
  nlohmann::json pdiff = nlohmann::json::object();
  std::size_t w = 6;
  for (const auto& k : pkeys)
    if (pa.value(k, nlohmann::json()) != pb.value(k, nlohmann::json())) w = std::max(w, k.size());
  std::printf("\n  parameters that differ:\n");
  for (const auto& k : pkeys) {
    const nlohmann::json va = pa.value(k, nlohmann::json()), vb = pb.value(k, nlohmann::json());
    if (va == vb) continue;
    pdiff[k] = {va, vb};
    std::printf("    %-*s  %-14s %s\n", static_cast<int>(w), k.c_str(), text_of(va).c_str(), text_of(vb).c_str());
  }
  if (pdiff.empty()) std::printf("    (none)\n");
  report["parameters_differ"] = pdiff;

  // every scalar metric of either run, side by side
  std::set<std::string> keys;
  for (const auto& [k, v] : a.meta.items())
    if (scalar(v)) keys.insert(k);
  for (const auto& [k, v] : b.meta.items())
    if (scalar(v)) keys.insert(k);
  for (const char* k : {"case", "system", "written_by"}) keys.erase(k);
  w = 6;
  for (const auto& k : keys) w = std::max(w, k.size());
  std::printf("\n  %-*s  %-16s %-16s %s\n", static_cast<int>(w), "metric", "1", "2", "2 - 1");
  nlohmann::json mt = nlohmann::json::object();
  for (const auto& k : keys) {
    const nlohmann::json va = a.meta.value(k, nlohmann::json()), vb = b.meta.value(k, nlohmann::json());
    std::string diff;
    if (va.is_number() && vb.is_number()) {
      const double x = va.get<double>(), y = vb.get<double>();
      diff = fmt::format("{:+.4g}", y - x);
      if (x != 0.0 && std::isfinite(x)) diff += fmt::format(" ({:+.3g} %)", 100.0 * (y - x) / std::abs(x));
    } else if (va != vb) {
      diff = "differs";
    }
    mt[k] = {va, vb};
    std::printf("  %-*s  %-16s %-16s %s\n", static_cast<int>(w), k.c_str(), text_of(va).c_str(), text_of(vb).c_str(),
                diff.c_str());
  }
  report["metrics"] = mt;
  const nlohmann::json va = a.meta.value("violations", nlohmann::json::array());
  const nlohmann::json vb = b.meta.value("violations", nlohmann::json::array());
  report["violations"] = {va, vb};
  for (const auto& [n, v] : {std::pair{"1", &va}, std::pair{"2", &vb}})
    for (const auto& x : *v)
      std::printf("  run %s breaks %s: %s\n", n, text_of(x.value("condition", nlohmann::json())).c_str(),
                  text_of(x.value("message", nlohmann::json())).c_str());

  // a folder's name, also when it was typed with a trailing slash
  auto name_of = [](const fs::path& d) {
    fs::path n = d.lexically_normal();
    if (n.filename().empty()) n = n.parent_path();
    std::error_code ec;
    if (n.filename().empty() || n.filename() == "." || n.filename() == "..") n = fs::absolute(d, ec).lexically_normal();
    if (n.filename().empty()) n = n.parent_path();
    return n.filename().string();
  };
  const fs::path out = opt.out_dir.empty()
                           ? fs::path("out") / fmt::format("compare-{}-{}", name_of(a.dir), name_of(b.dir))
                           : fs::path(opt.out_dir);
  {  // never into a run folder: its trajectory and metrics would be replaced
    std::error_code ec;
    const bool is_run = fs::exists(out / "metrics.json", ec) || fs::exists(out / "failure.json", ec) ||
                        fs::exists(out / "trajectory.csv", ec);
    const bool same = fs::exists(out, ec) && (fs::equivalent(out, a.dir, ec) || fs::equivalent(out, b.dir, ec));
    if (is_run || same) {
      std::fprintf(stderr, "smc: error: --out %s: a run folder (it holds a run's trajectory and metrics, which smc "
                           "compare would replace): choose another folder\n",
                   out.string().c_str());
      return kBadInput;
    }
  }
  bool drawn = false;
  try {
    sim::StagedDir staged(out, opt.force);
    sim::write_json(staged.path() / "compare.json", report);
    if (opt.figures && a.meta.contains("figures")) {
      if (draw(staged.path(), a, b, opt.figure_formats) != 0)
        std::fprintf(stderr, "smc: warning: the overlaid figures were not drawn (the reason is above)\n");
      else
        drawn = true;
    }
    staged.commit();
  } catch (const sim::OutputRefused& e) {
    std::fprintf(stderr, "smc: error: %s\n", e.what());
    return kBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "smc: error: writing %s: %s\n", out.string().c_str(), e.what());
    return kIoError;
  }
  std::printf("\n  wrote %s/{compare.json%s}\n", out.string().c_str(), drawn ? ", figures/" : "");
  return kOk;
}

}  // namespace smc::app
