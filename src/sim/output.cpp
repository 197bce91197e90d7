#include "smc/sim/output.hpp"

#include <signal.h>
#include <unistd.h>

#include <bit>
#include <optional>
#include <cmath>
#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdlib>

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

namespace smc::sim {

namespace fs = std::filesystem;

namespace {

std::string describe(const std::error_code& ec) { return ec.message(); }

/// "out/" -> "out", "." -> the current folder's absolute path.
fs::path normal_dir(const fs::path& p) {
  fs::path q = p.lexically_normal();
  if (q.filename().empty()) q = q.parent_path();
  if (q.empty() || q == "." || q == "..") q = fs::absolute(q).lexically_normal();
  if (q.filename().empty()) q = q.parent_path();
  return q;
}

bool pid_alive(long pid) { return pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH); }

/// Remove `.NAME.partial-PID` folders of smc processes that no longer run.
void remove_stale_staging(const fs::path& parent, const std::string& name) {
  const std::string prefix = "." + name + ".partial-";
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string f = e.path().filename().string();
    if (f.rfind(prefix, 0) != 0) continue;
    char* end = nullptr;
    const long pid = std::strtol(f.c_str() + prefix.size(), &end, 10);
    if (!end || *end != '\0' || pid == ::getpid() || pid_alive(pid)) continue;
    if (!is_smc_folder(e.path())) continue;  // not ours: leave it
    std::error_code ec2;
    fs::remove_all(e.path(), ec2);
  }
}

void write_marker(const fs::path& dir) {
  std::ofstream f(dir / kMarkerFile);
  f << "{\"written_by\": \"smc\", \"note\": \"a folder smc created: smc replaces the files it wrote here "
       "(trajectory.csv, metrics.json, failure.json, figures/, verify.json; a sweep's sweep.csv, summary.json; "
       "a tune's tuned.yaml, tune.json, history.csv) and keeps everything else\"}\n";
  if (!f) throw OutputError("cannot write " + (dir / kMarkerFile).string());
}

}  // namespace

const std::vector<std::string>& run_file_names() {
  static const std::vector<std::string> names = {"trajectory.csv", "trajectory.mat",      "metrics.json",
                                                 "failure.json",   "figures",             "controller_tape.bin",
                                                 "pil.json",       "host_trajectory.csv"};
  return names;
}

bool is_smc_folder(const fs::path& dir) {
  std::error_code ec;
  return fs::is_regular_file(dir / kMarkerFile, ec);
}

void ensure_smc_folder(const fs::path& dir_in) {
  const fs::path dir = normal_dir(dir_in);
  std::error_code ec;
  const bool existed = fs::exists(dir, ec);
  if (existed && !fs::is_directory(dir, ec))
    throw OutputError("cannot create folder " + dir.string() + ": an existing file is in the way");
  if (!existed) {
    fs::create_directories(dir, ec);
    if (ec) throw OutputError("cannot create folder " + dir.string() + ": " + describe(ec));
  }
  if (!is_smc_folder(dir) && fs::is_empty(dir, ec)) write_marker(dir);
}

StagedDir::StagedDir(fs::path final_dir, bool force, std::vector<std::string> own)
    : final_(normal_dir(final_dir)), own_(std::move(own)) {
  std::error_code ec;
  if (final_.filename().empty())
    throw OutputRefused(fmt::format("--out {}: not a folder smc can write into", final_dir.string()));
  const auto st = fs::status(final_, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st))
      throw OutputRefused(fmt::format("--out {}: an existing file, not a folder; smc writes a folder of files "
                                      "(e.g. trajectory.csv, metrics.json, figures/): choose another path",
                                      final_dir.string()));
    ours_ = is_smc_folder(final_);
    if (!ours_ && !fs::is_empty(final_, ec) && !force)
      throw OutputRefused(fmt::format(
          "--out {}: the folder holds files smc did not write (it has no {} marker); smc will not replace them. "
          "Choose a new or empty folder, or pass --force to write into it anyway (smc then replaces only files "
          "of its own names: {})",
          final_dir.string(), kMarkerFile, [&] {
            std::string l;
            for (const auto& n : own_) l += (l.empty() ? "" : ", ") + n + (n == "figures" ? "/*" : "");
            return l;
          }()));
  }
  const fs::path parent = final_.has_parent_path() ? final_.parent_path() : fs::path(".");
  fs::create_directories(parent, ec);
  if (ec) throw OutputError(fmt::format("cannot create folder {}: {}", parent.string(), describe(ec)));
  remove_stale_staging(parent, final_.filename().string());
  tmp_ = parent / fmt::format(".{}.partial-{}", final_.filename().string(), ::getpid());
  if (fs::exists(tmp_, ec)) {
    if (!is_smc_folder(tmp_)) throw OutputRefused(fmt::format("{} exists and is not smc's: remove it or choose another --out", tmp_.string()));
    fs::remove_all(tmp_, ec);
  }
  fs::create_directories(tmp_, ec);
  if (ec) throw OutputError(fmt::format("cannot write into {}: {}", parent.string(), describe(ec)));
  write_marker(tmp_);
}

StagedDir::~StagedDir() {
  std::error_code ec;
  if (!tmp_.empty()) fs::remove_all(tmp_, ec);
}

namespace {
/// Move `from` onto `to`; a folder onto an existing folder is merged file by
/// file when `merge`, else replaces it.
void move_entry(const fs::path& from, const fs::path& to, bool merge) {
  std::error_code ec;
  if (fs::is_directory(from) && fs::is_directory(to)) {
    if (merge) {
      for (const auto& e : fs::directory_iterator(from)) move_entry(e.path(), to / e.path().filename(), true);
      return;
    }
    fs::remove_all(to, ec);
  } else if (fs::is_directory(to)) {
    if (!merge) fs::remove_all(to, ec);
    else throw OutputError(fmt::format("{} is a folder; smc would write a file there", to.string()));
  }
  fs::rename(from, to, ec);
  if (ec) throw OutputError(fmt::format("cannot move {} to {}: {}", from.string(), to.string(), describe(ec)));
}
}  // namespace

void StagedDir::commit() {
  std::error_code ec;
  if (!fs::exists(final_, ec)) {
    fs::rename(tmp_, final_, ec);
    if (ec) throw OutputError(fmt::format("cannot rename {} to {}: {}", tmp_.string(), final_.string(), describe(ec)));
  } else {
    // smc's folder: the previous run's files that this run does not write go
    // (a stale metrics.json next to a new failure.json would mislead).
    if (ours_)
      for (const auto& n : own_)
        if (!fs::exists(tmp_ / n, ec) && fs::exists(final_ / n, ec)) fs::remove_all(final_ / n, ec);
    for (const auto& e : fs::directory_iterator(tmp_)) move_entry(e.path(), final_ / e.path().filename(), !ours_);
    fs::remove_all(tmp_, ec);
  }
  committed_ = true;
  tmp_.clear();
}

void write_report_file(const fs::path& file, const nlohmann::json& j, bool force) {
  std::error_code ec;
  if (fs::exists(file, ec)) {
    if (fs::is_directory(file, ec)) throw OutputRefused(fmt::format("{} is a folder, not a file", file.string()));
    bool ours = false;
    {
      std::ifstream in(file);
      const nlohmann::json old = nlohmann::json::parse(in, nullptr, false);
      ours = old.is_object() && old.contains("written_by") && old["written_by"].is_string() &&
             old["written_by"].get<std::string>().rfind("smc", 0) == 0;
    }
    if (!ours && !force)
      throw OutputRefused(fmt::format("{} exists and was not written by smc; smc will not replace it. Choose "
                                      "another file, or pass --force",
                                      file.string()));
  }
  if (file.has_parent_path()) ensure_smc_folder(file.parent_path());
  const fs::path tmp = file.string() + fmt::format(".partial-{}", ::getpid());
  try {
    write_json(tmp, j);
  } catch (const std::exception& e) {
    fs::remove(tmp, ec);
    throw OutputError(e.what());
  }
  fs::rename(tmp, file, ec);
  if (ec) {
    std::error_code ec2;
    fs::remove(tmp, ec2);
    throw OutputError(fmt::format("cannot write {}: {}", file.string(), describe(ec)));
  }
}

void write_trajectory_csv(const fs::path& file, const SimResult& r) {
  std::FILE* f = std::fopen(file.c_str(), "w");
  if (!f) throw OutputError("cannot write " + file.string());
  std::string line;
  for (std::size_t c = 0; c < r.columns.size(); ++c) {
    if (c) line += ',';
    line += r.columns[c];
  }
  line += '\n';
  std::fputs(line.c_str(), f);
  fmt::memory_buffer buf;
  const std::size_t n = r.columns.size();
  for (std::size_t i = 0; i < r.rows; ++i) {
    buf.clear();
    for (std::size_t c = 0; c < n; ++c) {
      if (c) buf.push_back(',');
      fmt::format_to(std::back_inserter(buf), "{:.15g}", r.data[i * n + c]);
    }
    buf.push_back('\n');
    std::fwrite(buf.data(), 1, buf.size(), f);
  }
  if (std::fclose(f) != 0) throw OutputError("cannot write " + file.string());
}

// NumPy's .npy format, version 2.0 (numpy.lib.format), written here by hand:
// it is a 12-byte preamble, a Python-literal header and the raw array, and
// no Debian package offers a C++ writer for structured dtypes (xtensor's
// writes plain arrays only). Little-endian doubles, one named field per
// column, so np.load gives an array indexed by column name.
void write_trajectory_npy(const fs::path& file, const SimResult& r) {
  std::string descr = "[";
  for (const auto& c : r.columns) {
    std::string q;
    for (char ch : c) q += (ch == '\\' || ch == '\'') ? std::string("\\") + ch : std::string(1, ch);
    descr += "('" + q + "', '<f8'), ";
  }
  descr += "]";
  std::string header = "{'descr': " + descr + ", 'fortran_order': False, 'shape': (" + std::to_string(r.rows) + ",), }";
  const std::size_t preamble = 12;  // magic (6), version (2), header length (4)
  header.append((64 - (preamble + header.size() + 1) % 64) % 64, ' ');
  header += '\n';
  std::FILE* f = std::fopen(file.c_str(), "wb");
  if (!f) throw OutputError("cannot write " + file.string());
  const unsigned char magic[8] = {0x93, 'N', 'U', 'M', 'P', 'Y', 2, 0};
  const auto len = static_cast<std::uint32_t>(header.size());
  const unsigned char len_le[4] = {static_cast<unsigned char>(len), static_cast<unsigned char>(len >> 8),
                                   static_cast<unsigned char>(len >> 16), static_cast<unsigned char>(len >> 24)};
  static_assert(std::endian::native == std::endian::little, "the .npy writer assumes a little-endian host");
  bool ok = std::fwrite(magic, 1, 8, f) == 8 && std::fwrite(len_le, 1, 4, f) == 4 &&
            std::fwrite(header.data(), 1, header.size(), f) == header.size() &&
            std::fwrite(r.data.data(), sizeof(double), r.data.size(), f) == r.data.size();
  ok = std::fclose(f) == 0 && ok;
  if (!ok) throw OutputError("cannot write " + file.string());
}

void write_json(const fs::path& file, const nlohmann::json& j) {
  std::ofstream out(file);
  out << j.dump(2) << '\n';
  if (!out) throw OutputError("cannot write " + file.string());
}

nlohmann::json common_metrics(const std::string& case_name, const SimResult& r) {
  nlohmann::json m;
  m["case"] = case_name;
  m["status"] = to_string(r.reason);
  m["wall_seconds"] = r.wall_seconds;
  m["rhs_evaluations"] = r.rhs_evaluations;
  m["steps"] = r.steps;
  m["samples"] = r.samples;
  m["rows"] = r.rows;
  m["stop_time"] = r.stop_time;
  m["reaching_time"] = r.reaching_time ? nlohmann::json(*r.reaching_time) : nlohmann::json(nullptr);
  return m;
}

std::vector<double> column_values(const SimResult& r, const std::string& name) {
  const std::size_t c = r.column(name);
  if (c == r.columns.size()) throw std::out_of_range("no column " + name);
  std::vector<double> v(r.rows);
  for (std::size_t i = 0; i < r.rows; ++i) v[i] = r.at(i, c);
  return v;
}

// ---- column docs and the metrics helpers of the cases ----

namespace {
// "{i}" matches a run of digits; the rest literally. Written by hand rather
// than with std::regex: the names are short, a platoon of 1000 vehicles has
// 9000 columns, and the one wildcard needs no escaping of the rest.
bool match_from(const std::string& pat, std::size_t p, const std::string& name, std::size_t n, std::string& first) {
  static const std::string wild = "{i}";
  if (p == pat.size()) return n == name.size();
  if (pat.compare(p, wild.size(), wild) != 0)
    return n < name.size() && pat[p] == name[n] && match_from(pat, p + 1, name, n + 1, first);
  std::size_t end = n;
  while (end < name.size() && name[end] >= '0' && name[end] <= '9') ++end;
  for (std::size_t e = end; e > n; --e) {  // the longest run first, then shorter ones
    std::string inner = first;
    if (match_from(pat, p + wild.size(), name, e, inner)) {
      if (first.empty()) first = name.substr(n, e - n);
      return true;
    }
  }
  return false;
}
}  // namespace

std::optional<ColumnDoc> find_column_doc(const std::vector<ColumnDoc>& docs, const std::string& column) {
  for (const auto& d : docs) {
    std::string i;
    if (!match_from(d.name, 0, column, 0, i)) continue;
    ColumnDoc out{column, d.unit, d.meaning};
    for (std::size_t at; (at = out.meaning.find("{i}")) != std::string::npos;) out.meaning.replace(at, 3, i);
    return out;
  }
  return std::nullopt;
}

nlohmann::json column_table(const std::vector<ColumnDoc>& docs, const std::vector<std::string>& columns) {
  nlohmann::json table = nlohmann::json::array();
  for (const auto& c : columns) {
    const auto d = find_column_doc(docs, c);
    table.push_back(d ? nlohmann::json{{"name", c}, {"unit", d->unit}, {"meaning", d->meaning}}
                      : nlohmann::json{{"name", c}, {"unit", nullptr}, {"meaning", nullptr}});
  }
  return table;
}

double max_abs(const SimResult& r, const std::vector<std::string>& cols) {
  double m = 0.0;
  for (const auto& c : cols)
    for (double v : column_values(r, c)) m = std::max(m, std::abs(v));
  return m;
}

void add_large_scale_metrics(nlohmann::json& m, const SimResult& r, const std::vector<std::string>& u_cols) {
  if (!r.rows) return;
  const auto xn = column_values(r, "x_norm");
  const auto t = column_values(r, "t");
  std::optional<double> settle;
  for (std::size_t i = 0; i < r.rows; ++i)
    if (xn[i] > 0.02 * xn[0]) settle = t[i];
  m["settling_time_2pct"] = (settle && *settle >= t.back()) ? nlohmann::json(nullptr)
                            : settle ? nlohmann::json(*settle) : nlohmann::json(0.0);
  m["final_state_norm"] = xn.back();
  add_max_abs_u(m, r, u_cols);
}

void add_max_abs_u(nlohmann::json& m, const SimResult& r, const std::vector<std::string>& u_cols) {
  m["max_abs_u"] = r.rows ? max_abs(r, u_cols) : 0.0;
  nlohmann::json by = nlohmann::json::object();
  for (const auto& c : u_cols) by[c] = r.rows ? max_abs(r, {c}) : 0.0;
  m["max_abs_u_columns"] = by;
}

void add_position_error_metrics(nlohmann::json& m, const SimResult& r) {
  const auto t = column_values(r, "t");
  const auto qx = column_values(r, "qx"), qy = column_values(r, "qy");
  const auto rx = column_values(r, "qrx"), ry = column_values(r, "qry");
  double sum2 = 0.0, mx = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < 2.0 - 1e-12) continue;
    const double e = std::hypot(rx[i] - qx[i], ry[i] - qy[i]);
    sum2 += e * e;
    mx = std::max(mx, e);
    ++n;
  }
  if (n) {
    m["pos_err_rms_after_2s"] = std::sqrt(sum2 / static_cast<double>(n));
    m["pos_err_max_after_2s"] = mx;
  } else {
    m["pos_err_rms_after_2s"] = nullptr;
    m["pos_err_max_after_2s"] = nullptr;
  }
}

void add_chattering_metrics(nlohmann::json& m, const SimResult& r, const std::vector<std::string>& u_cols, double t_from) {
  if (r.rows < 2 || u_cols.empty()) return;
  const std::size_t ct = r.column("t");
  std::size_t k0 = 0;
  while (k0 < r.rows && r.at(k0, ct) < t_from - 1e-12) ++k0;
  if (k0 + 1 >= r.rows) return;
  const double span = r.at(r.rows - 1, ct) - r.at(k0, ct);
  if (!(span > 0.0)) return;
  nlohmann::json rate = nlohmann::json::object();
  double index = 0.0;
  for (const auto& c : u_cols) {
    const std::size_t j = r.column(c);
    if (j >= r.columns.size()) continue;
    double tv = 0.0, peak = 0.0;
    for (std::size_t k = 0; k < r.rows; ++k) peak = std::max(peak, std::abs(r.at(k, j)));
    for (std::size_t k = k0 + 1; k < r.rows; ++k) tv += std::abs(r.at(k, j) - r.at(k - 1, j));
    rate[c] = tv / span;
    if (peak > 0.0) index = std::max(index, tv / span / peak);
  }
  m["chattering_tv_rate"] = rate;
  m["chattering_index"] = index;
  m["chattering_from"] = r.at(k0, ct);
}

void add_string_stability_metrics(nlohmann::json& m, const SimResult& r, const std::string& pattern, std::size_t count) {
  std::vector<double> peaks;
  for (std::size_t i = 1; i <= count; ++i) {
    std::string name = pattern;
    const auto at = name.find("{i}");
    if (at == std::string::npos) break;
    name.replace(at, 3, std::to_string(i));
    const std::size_t j = r.column(name);
    if (j >= r.columns.size()) break;
    double p = 0.0;
    for (std::size_t k = 0; k < r.rows; ++k) p = std::max(p, std::abs(r.at(k, j)));
    peaks.push_back(p);
  }
  m["spacing_error_peaks"] = peaks;
  if (peaks.size() < 2) return;
  double gain = 0.0;
  for (std::size_t i = 1; i < peaks.size(); ++i)
    gain = std::max(gain, peaks[i - 1] > 0.0 ? peaks[i] / peaks[i - 1] : (peaks[i] > 0.0 ? INFINITY : 0.0));
  m["string_stability_gain"] = std::isfinite(gain) ? nlohmann::json(gain) : nlohmann::json(nullptr);
}

}  // namespace smc::sim
