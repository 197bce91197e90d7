#include "smc/sim/output.hpp"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

namespace smc::sim {

namespace fs = std::filesystem;

StagedDir::StagedDir(fs::path final_dir) : final_(std::move(final_dir)) {
  if (final_.filename().empty()) final_ = final_.parent_path();  // "out/" -> "out"
  const fs::path parent = final_.has_parent_path() ? final_.parent_path() : fs::path(".");
  fs::create_directories(parent);
  tmp_ = parent / fmt::format(".{}.partial-{}", final_.filename().string(), ::getpid());
  fs::remove_all(tmp_);
  fs::create_directories(tmp_);
}

StagedDir::~StagedDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(tmp_, ec);
  }
}

void StagedDir::commit() {
  const fs::path old = final_.parent_path() / fmt::format(".{}.old-{}", final_.filename().string(), ::getpid());
  const bool had_old = fs::exists(final_);
  if (had_old) fs::rename(final_, old);
  fs::rename(tmp_, final_);
  committed_ = true;
  if (had_old) fs::remove_all(old);
}

void write_trajectory_csv(const fs::path& file, const SimResult& r) {
  std::FILE* f = std::fopen(file.c_str(), "w");
  if (!f) throw std::runtime_error("cannot write " + file.string());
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
  if (std::fclose(f) != 0) throw std::runtime_error("cannot write " + file.string());
}

void write_json(const fs::path& file, const nlohmann::json& j) {
  std::ofstream out(file);
  out << j.dump(2) << '\n';
  if (!out) throw std::runtime_error("cannot write " + file.string());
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

}  // namespace smc::sim
