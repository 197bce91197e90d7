// What the two units of the Python module share: the Result of smc.run and
// smc.simulate, and the JSON -> Python conversion.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <nlohmann/json.hpp>

#include "registry.hpp"

namespace py = pybind11;

namespace smc::python {

/// nlohmann::json -> Python objects (through Python's json module: exact
/// for every value nlohmann writes, numbers included).
inline py::object to_python(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

/// What smc.run and smc.simulate return.
struct Result {
  std::string case_name, status, message;
  bool ok = false;
  std::vector<std::string> columns;
  py::dict data;  // name -> 1-D float64 array
  py::object metrics;
  std::shared_ptr<const cases::CaseRun> run;  // for save()
  py::array_t<double> column(const std::string& name) const {
    if (!data.contains(name)) throw py::key_error("no column '" + name + "' (columns: see .columns)");
    return data[py::str(name)].cast<py::array_t<double>>();
  }
};


/// A run as the Result: every column as a numpy array, the metrics as a dict.
inline Result result_of(const std::string& name, cases::CaseRun&& cr) {
  const sim::SimResult& r = cr.result;
  Result out;
  out.case_name = name;
  out.status = sim::to_string(r.reason);
  out.message = r.message;
  out.ok = r.ok();
  out.columns = r.columns;
  const std::size_t nc = r.columns.size();
  for (std::size_t c = 0; c < nc; ++c) {
    py::array_t<double> a(static_cast<py::ssize_t>(r.rows));
    auto m = a.mutable_unchecked<1>();
    for (std::size_t k = 0; k < r.rows; ++k) m(static_cast<py::ssize_t>(k)) = r.at(k, c);
    out.data[py::str(r.columns[c])] = a;
  }
  out.metrics = to_python(cr.metrics);
  out.run = std::make_shared<const cases::CaseRun>(std::move(cr));
  return out;
}

/// smc.Plant, smc.GrfSmc and smc.simulate (python/py_plant.cpp).
void bind_python_plants(py::module_& m);

}  // namespace smc::python
