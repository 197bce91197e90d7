// trajectory.mat for MATLAB and Octave users (smc run --format mat), with
// Debian's libmatio (MAT 5, zlib-compressed): one double column vector per
// trajectory column, named as in trajectory.csv (made a MATLAB identifier
// where it is not one), a cell array `columns` with the original names in
// order, and the run's metrics.json as the struct `metrics`.
#include <matio.h>

#include <cctype>
#include <cmath>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "smc/sim/output.hpp"

namespace smc::sim {

namespace fs = std::filesystem;

namespace {

struct VarDeleter {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};
using Var = std::unique_ptr<matvar_t, VarDeleter>;

Var real_matrix(const char* name, std::size_t rows, std::size_t cols, const double* column_major) {
  std::size_t dims[2] = {rows, cols};
  matvar_t* v = Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, const_cast<double*>(column_major), 0);
  if (!v) throw OutputError(std::string("matio: cannot create the variable ") + (name ? name : "(field)"));
  return Var(v);
}

Var char_row(const char* name, const std::string& s) {
  std::size_t dims[2] = {1, s.size()};
  matvar_t* v = Mat_VarCreate(name, MAT_C_CHAR, MAT_T_UINT8, 2, dims, const_cast<char*>(s.data()), 0);
  if (!v) throw OutputError("matio: cannot create a string variable");
  return Var(v);
}

/// A JSON value as a MATLAB value: number -> double, bool -> double 0/1,
/// null -> [], string -> char row, array of numbers -> row vector, array of
/// equally long arrays of numbers -> matrix, other arrays -> cell row,
/// object -> 1x1 struct (keys made identifiers).
Var to_mat(const char* name, const nlohmann::json& j);

Var cell_row(const char* name, std::vector<Var> items) {
  std::size_t dims[2] = {1, items.size()};
  matvar_t* c = Mat_VarCreate(name, MAT_C_CELL, MAT_T_CELL, 2, dims, nullptr, 0);
  if (!c) throw OutputError("matio: cannot create a cell array");
  Var cell(c);
  for (std::size_t i = 0; i < items.size(); ++i) Mat_VarSetCell(c, static_cast<int>(i), items[i].release());
  return cell;
}

bool all_numbers(const nlohmann::json& a) {
  for (const auto& e : a)
    if (!e.is_number()) return false;
  return true;
}

Var to_mat(const char* name, const nlohmann::json& j) {
  if (j.is_number() || j.is_boolean()) {
    const double x = j.is_boolean() ? (j.get<bool>() ? 1.0 : 0.0) : j.get<double>();
    return real_matrix(name, 1, 1, &x);
  }
  if (j.is_null()) return real_matrix(name, 0, 0, nullptr);
  if (j.is_string()) return char_row(name, j.get<std::string>());
  if (j.is_array()) {
    if (j.empty()) return real_matrix(name, 0, 0, nullptr);
    if (all_numbers(j)) {
      std::vector<double> v;
      for (const auto& e : j) v.push_back(e.get<double>());
      return real_matrix(name, 1, v.size(), v.data());
    }
    const bool matrix = j[0].is_array() && !j[0].empty() && [&] {
      for (const auto& r : j)
        if (!r.is_array() || r.size() != j[0].size() || !all_numbers(r)) return false;
      return true;
    }();
    if (matrix) {
      const std::size_t rows = j.size(), cols = j[0].size();
      std::vector<double> v(rows * cols);
      for (std::size_t r = 0; r < rows; ++r)
        for (std::size_t c = 0; c < cols; ++c) v[c * rows + r] = j[r][c].get<double>();
      return real_matrix(name, rows, cols, v.data());
    }
    std::vector<Var> items;
    for (const auto& e : j) items.push_back(to_mat(nullptr, e));
    return cell_row(name, std::move(items));
  }
  // object -> struct
  std::vector<std::string> fields = mat_identifiers([&] {
    std::vector<std::string> keys;
    for (const auto& [k, v] : j.items()) keys.push_back(k);
    return keys;
  }());
  std::vector<const char*> fp;
  for (const auto& f : fields) fp.push_back(f.c_str());
  std::size_t dims[2] = {1, 1};
  matvar_t* s = Mat_VarCreateStruct(name, 2, dims, fp.data(), static_cast<unsigned>(fp.size()));
  if (!s) throw OutputError("matio: cannot create a struct");
  Var st(s);
  std::size_t i = 0;
  for (const auto& [k, v] : j.items()) {
    Var f = to_mat(nullptr, v);
    Mat_VarSetStructFieldByName(s, fields[i++].c_str(), 0, f.release());
  }
  return st;
}

}  // namespace

std::vector<std::string> mat_identifiers(const std::vector<std::string>& names) {
  std::vector<std::string> out;
  std::set<std::string> taken;
  for (const auto& n : names) {
    std::string s;
    for (char ch : n) s += (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_') ? ch : '_';
    if (s.empty() || !std::isalpha(static_cast<unsigned char>(s[0]))) s = "x" + s;
    if (s.size() > 63) s.resize(63);  // namelengthmax
    std::string u = s;
    for (int k = 2; taken.count(u); ++k) {
      const std::string suffix = "_" + std::to_string(k);
      u = s.substr(0, 63 - suffix.size()) + suffix;
    }
    taken.insert(u);
    out.push_back(u);
  }
  return out;
}

void write_trajectory_mat(const fs::path& file, const SimResult& r, const nlohmann::json& metrics) {
  const std::string tmp = (file.parent_path() / ("." + file.filename().string() + ".partial")).string();
  mat_t* m = Mat_CreateVer(tmp.c_str(), "smc trajectory (MATLAB 5.0 MAT-file)", MAT_FT_MAT5);
  if (!m) throw OutputError("cannot create " + file.string());
  bool ok = true;
  auto put = [&](Var v) { ok = ok && v && Mat_VarWrite(m, v.get(), MAT_COMPRESSION_ZLIB) == 0; };
  const std::size_t nc = r.columns.size();
  const std::vector<std::string> names = mat_identifiers(r.columns);
  std::vector<double> col(r.rows);
  for (std::size_t c = 0; c < nc && ok; ++c) {
    for (std::size_t k = 0; k < r.rows; ++k) col[k] = r.at(k, c);
    put(real_matrix(names[c].c_str(), r.rows, 1, col.data()));
  }
  std::vector<Var> cn;
  for (const auto& n : r.columns) cn.push_back(char_row(nullptr, n));
  if (ok) put(cell_row("columns", std::move(cn)));
  if (ok) put(to_mat("metrics", metrics));
  Mat_Close(m);
  std::error_code ec;
  if (!ok) {
    fs::remove(tmp, ec);
    throw OutputError("writing " + file.string() + " failed (matio)");
  }
  fs::rename(tmp, file, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw OutputError("cannot rename " + tmp + " to " + file.string());
  }
}

}  // namespace smc::sim
