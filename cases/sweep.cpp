#include "sweep.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>
#include <chrono>

#include <fmt/format.h>

#include "smc/sim/output.hpp"

namespace smc::cases {

namespace fs = std::filesystem;

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

// exact round trip: the value a sample ran with is the one its row shows
std::string number_text(double v) { return fmt::format("{}", v); }

std::string csv_number(const nlohmann::json& v) {
  if (v.is_number()) {
    const double d = v.get<double>();
    return std::isfinite(d) ? number_text(d) : std::string();
  }
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  return {};
}

// quantile of sorted values, linear between order statistics (type 7, numpy's default)
double quantile(const std::vector<double>& s, double q) {
  if (s.empty()) return NAN;
  const double h = (static_cast<double>(s.size()) - 1.0) * q;
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, s.size() - 1);
  return s[lo] + (h - static_cast<double>(lo)) * (s[hi] - s[lo]);
}

nlohmann::json num_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(line);
  while (std::getline(in, cur, sep)) out.push_back(cur);
  if (!line.empty() && line.back() == sep) out.emplace_back();
  return out;
}

}  // namespace

SweepSets split_sweep_sets(const std::vector<std::string>& sets) {
  check_override_syntax(sets);
  SweepSets out;
  for (const auto& s : sets) {
    const auto eq = s.find('=');
    const std::string key = trim(s.substr(0, eq)), value = trim(s.substr(eq + 1));
    const std::string where = "--set " + s;
    if (value.find(',') != std::string::npos) {
      SweepRange r{key, where, true, 0.0, 0.0, {}};
      for (const auto& v : split(value, ',')) {
        const std::string t = trim(v);
        if (t.empty()) throw InputError(fmt::format("{}: an empty value in the list (write key=a,b,c)", where));
        r.values.push_back(t);
      }
      out.ranges.push_back(std::move(r));
    } else if (const auto colon = value.find(':'); colon != std::string::npos) {
      const auto lo = parse_number(trim(value.substr(0, colon))), hi = parse_number(trim(value.substr(colon + 1)));
      if (!lo || !hi)
        throw InputError(fmt::format("{}: a range is key=lo:hi with two finite numbers, e.g. {}=0.5:1.5", where, key));
      if (!(*lo <= *hi)) throw InputError(fmt::format("{}: the range needs lo <= hi", where));
      out.ranges.push_back({key, where, false, *lo, *hi, {}});
    } else {
      out.overrides.push_back(s);
    }
  }
  for (std::size_t i = 0; i < out.ranges.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (out.ranges[i].key == out.ranges[j].key)
        throw InputError(fmt::format("{}: {} is swept twice", out.ranges[i].where, out.ranges[i].key));
  return out;
}

SweepPlan::SweepPlan(SweepDefinition def, RunLimits limits) : def_(std::move(def)), limits_(std::move(limits)) {
  if (def_.samples < 1) throw InputError("--samples must be at least 1");
  SweepSets s = split_sweep_sets(def_.sets);
  overrides_ = s.overrides;
  base_ = load_case(def_.target, overrides_);
  base_.limits = limits_;
  const SystemDef* d = find_system(base_.system);
  if (!d) throw InputError("unknown system " + base_.system);
  std::vector<std::string> keys;
  for (const auto& p : d->params) keys.push_back(p.key);
  for (const auto& r : s.ranges) {
    const auto it = std::find_if(d->params.begin(), d->params.end(), [&](const ParamSpec& p) { return p.key == r.key; });
    if (it == d->params.end())
      throw InputError(fmt::format("{}: system '{}' has no key '{}'{}", r.where, base_.system, r.key,
                                   did_you_mean(r.key, keys)));
    if (!r.list && it->type != ParamType::Number)
      throw InputError(fmt::format("{}: {} is a choice ({}): sweep it as a list, {}=a,b", r.where, r.key,
                                   fmt::join(it->choices, " | "), r.key));
  }
  if (def_.initial_set)
    for (const auto& ir : d->initial_set) {
      const bool user = std::any_of(s.ranges.begin(), s.ranges.end(), [&](const SweepRange& r) { return r.key == ir.key; });
      const bool fixed = std::any_of(overrides_.begin(), overrides_.end(), [&](const std::string& o) {
        return trim(o.substr(0, o.find('='))) == ir.key;
      });
      if (user || fixed) continue;  // the user's range, or value, replaces the declared one
      const double v = base_.number(ir.key);
      ranges_.push_back({ir.key, "the initial set of system " + base_.system, false, v + ir.lo, v + ir.hi, {}});
    }
  for (auto& r : s.ranges) ranges_.push_back(std::move(r));
  for (const auto& r : ranges_)
    if (r.list) {
      combinations_ *= static_cast<long>(r.values.size());
      if (combinations_ > 1'000'000) throw InputError(fmt::format("{}: over 10^6 combinations of list values", r.where));
    }
  if (static_cast<double>(def_.samples) * static_cast<double>(combinations_) > 1e7)
    throw InputError(fmt::format("--samples {} x {} list combinations: over 10^7 samples in one sweep (split it into "
                                 "sweeps with other seeds)",
                                 def_.samples, combinations_));
  const auto en = base_.values.find("uncertainty.enabled");
  realisation_ = d->random_realisation && (en == base_.values.end() || en->second.text == "on");
  if (ranges_.empty() && !realisation_ && !(def_.initial_set && d->draws_initial_state))
    throw InputError(fmt::format(
        "{}: nothing to sweep: system '{}' declares no uncertainty realisation{} and no initial set, so every sample "
        "would be the same run; sweep a key with --set key=lo:hi or key=a,b,c",
        base_.source, base_.system, d->random_realisation ? " that is on (uncertainty.enabled = off)" : ""));
  // every drawn value must be admissible: the ends of each range are loaded once now (exit 2 before any run)
  for (const auto& r : ranges_) {
    std::vector<std::string> ends;
    if (r.list) ends = r.values;
    else ends = {number_text(r.lo), number_text(r.hi)};
    for (const auto& e : ends) {
      std::vector<std::string> o = overrides_;
      o.push_back(r.key + "=" + e);
      try {
        (void)load_case(def_.target, o);
      } catch (const InputError& err) {
        throw InputError(fmt::format("{} ({}): {}", r.where, r.key + "=" + e, err.what()));
      }
    }
  }
}

std::vector<std::string> SweepPlan::drawn_keys() const {
  std::vector<std::string> k;
  for (const auto& r : ranges_) k.push_back(r.key);
  return k;
}

SampleDraw SweepPlan::draw(long k) const {
  SampleDraw d;
  d.index = k;
  long g = k % combinations_;
  const auto n = static_cast<std::uint64_t>(k / combinations_);
  sim::SampleStream ps(sim::sample_stream_seed(def_.seed, n, sim::SampleStreamKind::Parameters));
  d.overrides = overrides_;
  for (const auto& r : ranges_) {
    std::string v;
    if (r.list) {
      const long m = static_cast<long>(r.values.size());
      v = r.values[static_cast<std::size_t>(g % m)];
      g /= m;
    } else {
      v = number_text(ps.uniform(r.lo, r.hi));
    }
    d.overrides.push_back(r.key + "=" + v);
    d.values.emplace_back(r.key, v);
  }
  d.realisation_seed = sim::sample_stream_seed(def_.seed, n, sim::SampleStreamKind::Realisation);
  d.initial_seed = sim::sample_stream_seed(def_.seed, n, sim::SampleStreamKind::InitialState);
  return d;
}

Scenario SweepPlan::scenario(const SampleDraw& d) const {
  Scenario sc = load_case(def_.target, d.overrides);
  sc.limits = limits_;
  sc.sample = SampleInfo{d.index, def_.seed, d.realisation_seed, d.initial_seed, def_.initial_set};
  return sc;
}

nlohmann::json SweepPlan::definition_json() const {
  nlohmann::json j;
  j["case"] = def_.target;
  j["system"] = base_.system;
  j["sets"] = def_.sets;
  j["samples"] = def_.samples;
  j["seed"] = def_.seed;
  j["initial_set"] = def_.initial_set;
  j["total"] = total();
  j["random_realisation"] = realisation_;
  j["scenario"] = base_.parameters_json();  // an edited scenario file is another sweep
  j["smc"] = SMC_VERSION_STRING;
  j["max_output_bytes"] = limits_.max_output_bytes;
  nlohmann::json rs = nlohmann::json::array();
  for (const auto& r : ranges_) {
    nlohmann::json e{{"key", r.key}, {"from", r.where}};
    if (r.list) e["values"] = r.values;
    else e["range"] = {r.lo, r.hi};
    rs.push_back(e);
  }
  j["ranges"] = rs;
  return j;
}

const std::vector<std::string>& sweep_metric_columns() {
  static const std::vector<std::string> c = {
      "stop_time",         "reaching_time",  "reaching_bound",       "within_bound", "initial_error",
      "final_error",       "converged",      "settling_time",        "max_abs_u",     "domain_margin", "min_spacing_margin",
      "string_stability_gain", "chattering_index", "realisation_excess", "violations"};
  return c;
}

std::optional<sim::SampleStream> realisation_stream(const Scenario& sc) {
  if (!sc.sample) return std::nullopt;
  return sim::SampleStream(sc.sample->realisation_seed);
}

std::optional<sim::SampleStream> initial_state_stream(const Scenario& sc) {
  if (!sc.sample || !sc.sample->initial_set) return std::nullopt;
  return sim::SampleStream(sc.sample->initial_seed);
}

namespace {

// the norm of the case's error columns in row k (NaN without them)
double error_norm(const sim::SimResult& r, const std::vector<std::size_t>& cols, std::size_t k) {
  if (cols.empty()) return NAN;
  double n2 = 0.0;
  for (const std::size_t c : cols) n2 += r.at(k, c) * r.at(k, c);
  return std::sqrt(n2);
}

}  // namespace

std::optional<SampleRow> run_sample(const SweepPlan& plan, long k, const std::function<bool()>& stop) {
  const SampleDraw d = plan.draw(k);
  SampleRow row;
  row.index = k;
  row.trace.assign(kTracePoints, NAN);
  nlohmann::json m;
  std::string status;
  try {
    Scenario sc = plan.scenario(d);
    if (stop) sc.limits.stop_requested = stop;
    CaseRun run = run_scenario(sc);
    if (run.result.reason == sim::StopReason::Interrupted) return std::nullopt;
    m = run.metrics;
    status = m.value("status", std::string("unknown"));
    const sim::SimResult& r = run.result;
    const SystemDef* def = find_system(sc.system);
    std::vector<std::size_t> cols;
    // the case's error columns, or ||x|| of the large-scale cases (x_norm)
    for (const auto& c : def->error_columns)
      if (const std::size_t i = r.column(c); i < r.columns.size()) cols.push_back(i);
    if (cols.empty() && r.column("x_norm") < r.columns.size()) cols.push_back(r.column("x_norm"));
    if (r.rows > 0 && !cols.empty()) {
      const double e0 = error_norm(r, cols, 0), e1 = error_norm(r, cols, r.rows - 1);
      m["initial_error"] = e0;
      m["final_error"] = m.value("final_state_norm", e1);
      m["converged"] = status == "completed" && e1 <= 0.02 * e0;
      // the error at kTracePoints times over [0, T]: the last row at or before each
      const std::size_t ct = r.column("t");
      const double T = sc.number("sim.T");
      std::size_t j = 0;
      const double t_end = r.at(r.rows - 1, ct);
      for (int p = 0; p < kTracePoints; ++p) {
        const double tp = T * p / (kTracePoints - 1), tol = 1e-12 * std::max(1.0, T);
        while (j + 1 < r.rows && r.at(j + 1, ct) <= tp + tol) ++j;
        if (t_end >= tp - tol) row.trace[static_cast<std::size_t>(p)] = error_norm(r, cols, j);  // NaN after a stop
      }
    } else if (m.contains("final_state_norm")) {
      m["final_error"] = m["final_state_norm"];
    }
    if (m.contains("reaching_bound") && m["reaching_bound"].is_number()) {
      const bool reached = m["reaching_time"].is_number();
      const double b = m["reaching_bound"].get<double>();
      m["within_bound"] = reached && m["reaching_time"].get<double>() <= b * (1 + 1e-9) + 1e-12;
    }
    if (m.contains("settling_time_2pct")) m["settling_time"] = m["settling_time_2pct"];  // null: not settled
    if (std::isfinite(r.min_domain_margin)) m["domain_margin"] = r.min_domain_margin;
    // the largest excess of the realisation over its bounds along the run, where the case checks it (<= 0: admissible)
    double excess = -INFINITY;
    for (const char* key : {"realisation_excess_over_bounds", "max_Psi1_minus_delta", "max_Phi_norm_minus_mu"})
      if (m.contains(key) && m[key].is_number()) excess = std::max(excess, m[key].get<double>());
    if (std::isfinite(excess)) m["realisation_excess"] = excess;
    m["violations"] = m.contains("violations") ? m["violations"].size() : 0;
  } catch (const InputError& e) {
    status = "refused";
    m["message"] = e.what();
  }
  m["status"] = status;
  std::string line = fmt::format("{},{},{}", k, plan.definition().seed, status);
  for (const auto& [key, v] : d.values) line += "," + v;
  for (const auto& c : sweep_metric_columns()) line += "," + (m.contains(c) ? csv_number(m[c]) : std::string());
  row.csv = std::move(line);
  row.metrics = std::move(m);
  return row;
}

namespace {

std::string csv_header(const SweepPlan& plan) {
  std::string h = "sample,seed,status";
  for (const auto& k : plan.drawn_keys()) h += "," + k;
  for (const auto& c : sweep_metric_columns()) h += "," + c;
  return h;
}
std::string traces_header() {
  std::string h = "sample";
  for (int p = 0; p < kTracePoints; ++p) h += fmt::format(",e{}", p);
  return h;
}
std::string trace_line(const SampleRow& r) {
  std::string l = std::to_string(r.index);
  for (double v : r.trace) l += "," + (std::isfinite(v) ? number_text(v) : std::string());
  return l;
}

// the complete lines of a journal file after its header, keyed by sample; a
// partial last line (a process killed while writing) is cut off the file
std::map<long, std::string> read_journal(const fs::path& file, const std::string& header, bool repair = true) {
  std::map<long, std::string> rows;
  std::ifstream in(file, std::ios::binary);
  if (!in) throw sim::OutputError("cannot read " + file.string());
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  const auto last_nl = text.rfind('\n');
  const std::size_t complete = last_nl == std::string::npos ? 0 : last_nl + 1;
  if (complete < text.size()) {
    // the header must be this sweep's before the file is touched
    if (repair && text.compare(0, header.size() + 1, header + "\n") == 0) fs::resize_file(file, complete);
    text.resize(complete);
  }
  std::istringstream lines(text);
  std::string line;
  bool first = true;
  while (std::getline(lines, line)) {
    if (first) {
      if (line != header)
        throw sim::OutputRefused(fmt::format("{}: its header is not this sweep's (expected '{}')", file.string(), header));
      first = false;
      continue;
    }
    const auto c = line.find(',');
    try {
      rows[std::stol(line.substr(0, c))] = line;
    } catch (const std::exception&) {
      throw sim::OutputRefused(fmt::format("{}: a row without a sample index: '{}'", file.string(), line));
    }
  }
  return rows;
}

void write_lines(const fs::path& file, const std::string& header, const std::map<long, std::string>& rows) {
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << header << '\n';
    for (const auto& [k, l] : rows) out << l << '\n';
    out.close();  // flushed: a full disk shows here, before the rename replaces the file
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw sim::OutputError("cannot write " + tmp.string());
    }
  }
  fs::rename(tmp, file);
}

std::mutex append_mutex;

}  // namespace

SweepState open_sweep_folder(const SweepPlan& plan, const SweepFiles& f, const SweepOptions& opt) {
  std::error_code ec;
  const bool exists = fs::exists(f.dir, ec);
  if (exists && !fs::is_directory(f.dir, ec))
    throw sim::OutputRefused(fmt::format("--out {}: is a file, not a folder", f.dir.string()));
  const nlohmann::json def = plan.definition_json();
  const std::string header = csv_header(plan);
  auto start = [&] {
    sim::ensure_smc_folder(f.dir);
    // the old definition goes first and the new one is written last: a start killed half-way leaves no
    // sweep.json that another sweep's rows could be resumed under
    fs::remove(f.json(), ec);
    fs::remove(f.summary(), ec);
    write_lines(f.csv(), header, {});
    write_lines(f.traces(), traces_header(), {});
    nlohmann::json j;
    j["written_by"] = std::string("smc ") + SMC_VERSION_STRING;
    j["definition"] = def;
    sim::write_report_file(f.json(), j, true);
    return SweepState{};
  };
  if (!exists || fs::is_empty(f.dir, ec)) {
    if (opt.resume) throw sim::OutputRefused(fmt::format("--resume: {} holds no sweep to resume", f.dir.string()));
    return start();
  }
  const bool ours = sim::is_smc_folder(f.dir);
  if (!fs::exists(f.json())) {
    if (opt.resume) throw sim::OutputRefused(fmt::format("--resume: {} holds no sweep (no sweep.json)", f.dir.string()));
    if (!ours && !opt.force)
      throw sim::OutputRefused(fmt::format(
          "--out {}: the folder holds files smc did not write (it has no {} marker); choose a new folder or --force",
          f.dir.string(), sim::kMarkerFile));
    return start();
  }
  nlohmann::json old;
  try {
    std::ifstream in(f.json());
    old = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw sim::OutputRefused(fmt::format("{}: not a sweep's sweep.json ({})", f.json().string(), e.what()));
  }
  const bool same = old.contains("definition") && old["definition"] == def;
  if (!opt.resume) {
    if (opt.force) return start();
    std::size_t n = 0;
    if (same) try {
        n = read_journal(f.csv(), header, false).size();  // read only: a refused command writes nothing
      } catch (const std::exception&) {
      }
    throw sim::OutputRefused(fmt::format(
        "--out {}: holds {} sweep{}: --resume to continue it, --force to start over, or another --out",
        f.dir.string(), same ? "this" : "another", same ? fmt::format(" ({} of {} samples on disk)", n, plan.total()) : "",
        ""));
  }
  if (!same) {
    std::string diff;
    if (old.contains("definition"))
      for (const auto& [k, v] : def.items())
        if (!old["definition"].contains(k) || old["definition"][k] != v) {
          diff = fmt::format(" ({}: {} there, {} now)", k, old["definition"].value(k, nlohmann::json()).dump(), v.dump());
          break;
        }
    throw sim::OutputRefused(
        fmt::format("--resume: {} holds another sweep{}; resume it with the same case, --set, --samples and --seed",
                    f.dir.string(), diff));
  }
  const auto rows = read_journal(f.csv(), header);
  auto traces = read_journal(f.traces(), traces_header());
  // a row is on disk when sweep.csv holds it (traces.csv is written first): drop traces of unfinished rows
  bool extra = false;
  for (auto it = traces.begin(); it != traces.end();)
    if (!rows.count(it->first)) {
      it = traces.erase(it);
      extra = true;
    } else {
      ++it;
    }
  if (extra) write_lines(f.traces(), traces_header(), traces);
  SweepState st;
  for (const auto& [k, l] : rows)
    if (k >= 0 && k < plan.total() && traces.count(k)) st.done.push_back(k);
  return st;
}

void append_sample_lines(const SweepFiles& f, const std::string& trace, const std::string& csv_line) {
  std::lock_guard<std::mutex> lock(append_mutex);
  {  // traces first: a row is on disk when sweep.csv holds it (open_sweep_folder)
    std::ofstream t(f.traces(), std::ios::binary | std::ios::app);
    t << trace << '\n';
    t.flush();
    if (!t) throw sim::OutputError("cannot append to " + f.traces().string());
  }
  std::ofstream c(f.csv(), std::ios::binary | std::ios::app);
  c << csv_line << '\n';
  c.flush();
  if (!c) throw sim::OutputError("cannot append to " + f.csv().string());
}

std::string sample_trace_line(const SampleRow& r) { return trace_line(r); }

void append_sample(const SweepFiles& f, const SampleRow& row) { append_sample_lines(f, trace_line(row), row.csv); }

bool run_samples(const SweepPlan& plan, const SweepFiles& f, const SweepState& state, const SweepOptions& opt) {
  std::vector<long> pending;
  {
    std::size_t j = 0;
    for (long k = 0; k < plan.total(); ++k) {
      while (j < state.done.size() && state.done[j] < k) ++j;
      if (j < state.done.size() && state.done[j] == k) continue;
      if (opt.mine && !opt.mine(k)) continue;
      pending.push_back(k);
    }
  }
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stopped{false};
  std::mutex m;
  std::exception_ptr error;
  SweepProgress prog;
  prog.total = static_cast<long>(pending.size());
  const auto t0 = std::chrono::steady_clock::now();
  auto should_stop = [&] { return stopped.load() || (opt.stop && opt.stop()); };
  auto work = [&] {
    try {
      for (;;) {
        if (should_stop()) {
          stopped = true;
          return;
        }
        const std::size_t i = next++;
        if (i >= pending.size()) return;
        std::optional<SampleRow> row = run_sample(plan, pending[i], should_stop);
        if (!row) {
          stopped = true;
          return;
        }
        if (opt.sink) opt.sink(*row);
        else append_sample(f, *row);
        std::lock_guard<std::mutex> lock(m);
        ++prog.done;
        if (row->metrics.value("status", std::string()) != "completed") ++prog.failed;
        prog.elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (opt.progress) opt.progress(prog);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(m);
      if (!error) error = std::current_exception();
      stopped = true;
    }
  };
  const int n = std::max(1, std::min<int>(opt.threads, static_cast<int>(std::max<std::size_t>(pending.size(), 1))));
  std::vector<std::thread> pool;
  std::atomic<int> running{0};
  auto spawn = [&](auto&& body) {  // a thread that cannot be created stops the others (no terminate on a joinable one)
    try {
      ++running;
      pool.emplace_back(body);
    } catch (...) {
      --running;
      stopped = true;
      std::lock_guard<std::mutex> lock(m);
      if (!error) error = std::current_exception();
    }
  };
  if (opt.poll) {
    for (int i = 0; i < n && !stopped; ++i)
      spawn([&] {
        work();
        --running;
      });
    while (running.load() > 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      if (!stopped.load() && opt.poll()) stopped = true;
    }
  } else {
    for (int i = 1; i < n && !stopped; ++i) spawn(work);
    work();
  }
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return prog.done == prog.total;
}

nlohmann::json finish_sweep(const SweepPlan& plan, const SweepFiles& f) {
  const std::string header = csv_header(plan);
  const auto rows = read_journal(f.csv(), header);
  const auto traces = read_journal(f.traces(), traces_header());
  const long total = plan.total();
  long missing = 0;
  for (long k = 0; k < total; ++k)
    if (!rows.count(k) || !traces.count(k)) ++missing;
  if (missing > 0)
    throw InputError(fmt::format("{}: {} of {} samples are missing: run the sweep again with --resume", f.dir.string(),
                                 missing, total));
  write_lines(f.csv(), header, rows);
  write_lines(f.traces(), traces_header(), traces);

  // columns of the rows, parsed back from the file (what the user reads is what is summarised)
  const std::vector<std::string> cols = split(header, ',');
  std::map<std::string, std::vector<double>> values;
  std::map<std::string, long> status_count;
  std::vector<std::vector<std::string>> table;
  for (const auto& [k, l] : rows) {
    auto cells = split(l, ',');
    cells.resize(cols.size());
    status_count[cells[2]]++;
    table.push_back(cells);
  }
  auto cell = [&](const std::vector<std::string>& r, const std::string& c) {
    const auto it = std::find(cols.begin(), cols.end(), c);
    if (it == cols.end()) return std::numeric_limits<double>::quiet_NaN();
    const std::string& s = r[static_cast<std::size_t>(it - cols.begin())];
    char* end = nullptr;
    const double v = s.empty() ? 0.0 : std::strtod(s.c_str(), &end);
    // a choice's value ("sign") or an empty cell is not a number
    return s.empty() || end != s.c_str() + s.size() ? std::numeric_limits<double>::quiet_NaN() : v;
  };
  nlohmann::json sum;
  sum["written_by"] = std::string("smc ") + SMC_VERSION_STRING;
  sum["definition"] = plan.definition_json();
  sum["samples"] = total;
  sum["status"] = status_count;
  nlohmann::json q;
  for (std::size_t c = 3; c < cols.size(); ++c) {
    std::vector<double> v;
    for (const auto& r : table) {
      const double x = cell(r, cols[c]);
      if (std::isfinite(x)) v.push_back(x);
    }
    if (v.empty()) continue;
    std::sort(v.begin(), v.end());
    double mean = 0.0;
    for (double x : v) mean += x;
    mean /= static_cast<double>(v.size());
    q[cols[c]] = {{"n", v.size()},          {"min", v.front()},        {"p05", quantile(v, 0.05)},
                  {"median", quantile(v, 0.5)}, {"p95", quantile(v, 0.95)}, {"max", v.back()},
                  {"mean", mean}};
  }
  sum["quantiles"] = q;
  // worst samples: the five with the smallest margins and the largest errors and reaching times
  auto worst = [&](const std::string& c, bool largest) {
    std::vector<std::pair<double, long>> v;
    for (const auto& r : table) {
      const double x = cell(r, c);
      if (std::isfinite(x)) v.emplace_back(x, std::stol(r[0]));
    }
    std::stable_sort(v.begin(), v.end(), [&](const auto& a, const auto& b) { return largest ? a.first > b.first : a.first < b.first; });
    nlohmann::json out = nlohmann::json::array();
    for (std::size_t i = 0; i < std::min<std::size_t>(5, v.size()); ++i)
      out.push_back({{"sample", v[i].second}, {c, v[i].first}});
    return out;
  };
  nlohmann::json w;
  for (const auto& [c, largest] : std::vector<std::pair<std::string, bool>>{{"reaching_time", true},
                                                                             {"final_error", true},
                                                                             {"max_abs_u", true},
                                                                             {"domain_margin", false},
                                                                             {"min_spacing_margin", false},
                                                                             {"string_stability_gain", true}})
    if (q.contains(c)) w[c] = worst(c, largest);
  nlohmann::json failed = nlohmann::json::array();
  for (const auto& r : table)
    if (r[2] != "completed" && failed.size() < 20) failed.push_back({{"sample", std::stol(r[0])}, {"status", r[2]}});
  w["failed"] = failed;
  sum["worst"] = w;
  // the robustness counts (docs/robustness.md) of a set of rows: each over the rows it applies to
  using Rows = std::vector<const std::vector<std::string>*>;
  auto robustness = [&](const Rows& rs) {
    auto count = [&](const std::string& c, auto pred) {
      long n = 0, of = 0;
      for (const auto* r : rs) {
        const double x = cell(*r, c);
        if (!std::isfinite(x)) continue;
        ++of;
        n += pred(x) ? 1 : 0;
      }
      return of == 0 ? nlohmann::json(nullptr) : nlohmann::json({{"count", n}, {"of", of}});
    };
    const long n = static_cast<long>(rs.size());
    long completed = 0, in_domain = 0, clean = 0;
    for (const auto* r : rs) {
      completed += (*r)[2] == "completed" ? 1 : 0;
      in_domain += (*r)[2] != "left the domain" && (*r)[2] != "refused" ? 1 : 0;
      clean += (*r)[2] == "completed" && cell(*r, "violations") == 0.0 ? 1 : 0;  // what --strict asks of every sample
    }
    nlohmann::json rob;
    rob["completed"] = {{"count", completed}, {"of", n}};
    rob["stayed_in_domain"] = {{"count", in_domain}, {"of", n}};
    rob["reached_within_bound"] = count("within_bound", [](double x) { return x > 0.5; });
    rob["safe_spacing"] = count("min_spacing_margin", [](double x) { return x >= 0.0; });
    rob["converged"] = count("converged", [](double x) { return x > 0.5; });
    rob["no_violation"] = count("violations", [](double x) { return x == 0.0; });
    rob["clean"] = {{"count", clean}, {"of", n}};
    return rob;
  };
  Rows all;
  for (const auto& r : table) all.push_back(&r);
  sum["robustness"] = robustness(all);
  // a list's values side by side (the same draws for each): their counts and medians
  nlohmann::json by_value = nlohmann::json::object();
  for (const auto& rg : plan.ranges()) {
    if (!rg.list) continue;
    const auto key_col = static_cast<std::size_t>(std::find(cols.begin(), cols.end(), rg.key) - cols.begin());
    for (const auto& v : rg.values) {
      Rows rs;
      for (const auto& r : table)
        if (r[key_col] == v) rs.push_back(&r);
      nlohmann::json e;
      e["robustness"] = robustness(rs);
      for (const char* c : {"reaching_time", "final_error", "settling_time", "max_abs_u", "min_spacing_margin",
                            "chattering_index", "string_stability_gain"}) {
        std::vector<double> x;
        for (const auto* r : rs)
          if (const double y = cell(*r, c); std::isfinite(y)) x.push_back(y);
        if (x.empty()) continue;
        std::sort(x.begin(), x.end());
        e[c] = {{"median", quantile(x, 0.5)}, {"max", x.back()}, {"min", x.front()}};
      }
      by_value[rg.key][v] = e;
    }
  }
  if (!by_value.empty()) sum["by_value"] = by_value;
  // the error envelope over the samples at each trace time
  nlohmann::json env;
  const double T = plan.base().number("sim.T");
  std::vector<double> ts, lo, p05, med, p95, hi;
  std::vector<std::vector<double>> at(kTracePoints);  // the traces' values by time, each line parsed once
  for (const auto& [k, l] : traces) {
    const auto cells = split(l, ',');
    for (std::size_t p = 0; p < static_cast<std::size_t>(kTracePoints) && p + 1 < cells.size(); ++p)
      if (!cells[p + 1].empty()) at[p].push_back(std::strtod(cells[p + 1].c_str(), nullptr));
  }
  for (int p = 0; p < kTracePoints; ++p) {
    std::vector<double>& v = at[static_cast<std::size_t>(p)];
    std::sort(v.begin(), v.end());
    ts.push_back(T * p / (kTracePoints - 1));
    lo.push_back(v.empty() ? NAN : v.front());
    p05.push_back(quantile(v, 0.05));
    med.push_back(quantile(v, 0.5));
    p95.push_back(quantile(v, 0.95));
    hi.push_back(v.empty() ? NAN : v.back());
  }
  auto arr = [](const std::vector<double>& v) {
    nlohmann::json a = nlohmann::json::array();
    for (double x : v) a.push_back(num_or_null(x));
    return a;
  };
  env["t"] = arr(ts);
  env["min"] = arr(lo);
  env["p05"] = arr(p05);
  env["median"] = arr(med);
  env["p95"] = arr(p95);
  env["max"] = arr(hi);
  const SystemDef* d = find_system(plan.base().system);
  env["columns"] = d && !d->error_columns.empty() ? d->error_columns : std::vector<std::string>{"x_norm"};
  sum["error_envelope"] = env;
  sum["time_unit"] = "s";
  if (d)
    for (const auto& p : d->params)
      if (p.key == "sim.T") sum["time_unit"] = p.unit;
  sim::write_report_file(f.summary(), sum, true);
  return sum;
}

}  // namespace smc::cases
