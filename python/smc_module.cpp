// The Python module `smc` (pybind11, numpy arrays in and out): the cases
// (run, verify, cases) and the linear design tools, with the C++ library's
// own messages in its exceptions. Built by the normal build into
// build/default/python/ (README: PYTHONPATH=build/default/python).
#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/eval.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <regex>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "registry.hpp"
#include "smc/design/linear.hpp"
#include "smc/sim/output.hpp"
#include "verify_report.hpp"
#include "py_common.hpp"
#include "run_folder.hpp"
#include "sweep.hpp"

#include <thread>

using namespace smc;
using namespace smc::python;

namespace {


/// Python overrides -> "key=value" strings as `smc run --set` takes them.
/// A keyword's "__" stands for the key's "." (sim__T=5 is sim.T=5).
std::vector<std::string> override_strings(const py::object& overrides, const py::kwargs& kw) {
  std::vector<std::string> sets;
  auto value_text = [](const py::handle& v) -> std::string {
    if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
    if (py::isinstance<py::float_>(v)) return py::repr(v).cast<std::string>();  // round-trips
    return py::str(v).cast<std::string>();
  };
  if (!overrides.is_none()) {
    if (!py::isinstance<py::dict>(overrides)) throw py::type_error("overrides must be a dict {key: value}");
    for (auto [k, v] : overrides.cast<py::dict>()) sets.push_back(py::str(k).cast<std::string>() + "=" + value_text(v));
  }
  for (auto [k, v] : kw) {
    std::string key = py::str(k).cast<std::string>();
    for (std::size_t p; (p = key.find("__")) != std::string::npos;) key.replace(p, 2, ".");
    sets.push_back(key + "=" + value_text(v));
  }
  return sets;
}

/// A message of the smc command in Python's words: an override is named as
/// the argument it came from, overrides['sim.T'] = -1, not --set sim.T=-1.
std::string python_words(const std::string& msg) {
  static const std::regex set(R"(--set ([^=\s:]+)=([^\s:]*))");
  return std::regex_replace(msg, set, "overrides['$1'] = $2");
}
/// f(), with an InputError's message in Python's words.
template <class F>
auto in_python_words(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const cases::InputError& e) {
    throw cases::InputError(python_words(e.what()));
  }
}

cases::Scenario load(const std::string& case_or_yaml, const std::vector<std::string>& sets) {
  if (case_or_yaml.find('\n') != std::string::npos) return cases::load_text(case_or_yaml, "<yaml text>", sets);
  return cases::load_case(case_or_yaml, sets);
}

/// The figure script (tools/plot_case.py, embedded in the library), executed
/// once per Python process: its imports (matplotlib, about half a second)
/// are paid once, however many results are saved with figures.
py::dict& plotter() {
  static py::dict* ns = [] {
    auto* d = new py::dict();  // never destroyed: it lives as long as the interpreter
    (*d)["__name__"] = "smc_plot_case";
    (*d)["__builtins__"] = py::module_::import("builtins");
    py::exec(cases::plot_script(), *d);
    return d;
  }();
  return *ns;
}

/// Result.save: the run's folder as `smc run --out DIR` writes it, with the
/// same rules (a folder of the user's own files is refused unless force; a
/// folder smc wrote has its run files replaced; written in a staging folder
/// and moved into place only when complete), figures drawn in this process.
std::string save(const Result& r, const std::string& out_dir, const std::vector<std::string>& formats,
                 const std::vector<std::string>& figures, bool force) {
  cases::check_run_formats(formats, "save: formats =");
  for (const auto& f : figures)
    if (f != "png" && f != "pdf" && f != "svg")
      throw cases::InputError(fmt::format("save: figures = {} is not one of png, pdf, svg", f));
  sim::StagedDir staged{std::filesystem::path(out_dir), force};
  cases::RunFolderOptions opt;
  opt.formats = formats;
  if (!figures.empty())
    opt.figures = [&](const std::filesystem::path& dir, const nlohmann::json& meta) {
      if (!meta.contains("figures")) return cases::FiguresOutcome::NotAsked;
      py::dict& ns = plotter();
      py::list arrays;
      for (const auto& c : r.columns) arrays.append(r.data[py::str(c)]);
      const py::object d = ns["Columns"](r.columns, arrays);
      const int rc = ns["declared"](d, to_python(meta), dir.string(), py::cast(figures)).cast<int>();
      if (rc != 0) throw std::runtime_error("save: drawing the figures failed (the reason is on stderr); nothing written");
      return cases::FiguresOutcome::Drawn;
    };
  cases::write_run_folder(staged, *r.run, opt);
  return out_dir;
}

Result run_impl(const std::string& case_or_yaml, const py::object& overrides, double max_output_bytes,
                const py::kwargs& kw) {
  cases::Scenario sc = load(case_or_yaml, override_strings(overrides, kw));
  sc.limits.max_output_bytes = max_output_bytes;
  sc.limits.max_state_bytes = max_output_bytes;
  // Ctrl-C in Python stops the run (kept so far), then raises KeyboardInterrupt
  sc.limits.stop_requested = [] { return PyErr_CheckSignals() != 0; };
  cases::CaseRun cr = cases::run_scenario(sc);
  if (PyErr_Occurred()) throw py::error_already_set();
  return result_of(sc.case_name, std::move(cr));
}

Result run(const std::string& case_or_yaml, const py::object& overrides, double max_output_bytes,
           const py::kwargs& kw) {
  return in_python_words([&] { return run_impl(case_or_yaml, overrides, max_output_bytes, kw); });
}

py::object verify(const std::string& case_or_yaml, const py::object& overrides, const py::kwargs& kw) {
  return in_python_words([&] {
    const cases::Scenario sc = load(case_or_yaml, override_strings(overrides, kw));
    return to_python(cases::to_json(cases::verify_scenario(sc))["conditions"]);
  });
}

/// smc.sweep: the `smc sweep` of cases/sweep.hpp, its files in `out`; the
/// samples run on `threads` threads with the GIL released (the registered
/// systems are C++), Ctrl-C checked every 50 ms.
py::object sweep(const std::string& case_or_yaml, long samples, unsigned long long seed, const py::object& overrides,
                 const py::object& out, int threads, bool resume, bool force, bool initial_set, const py::kwargs& kw) {
  return in_python_words([&]() -> py::object {
    // a (lo, hi) tuple is a range, a list is each of its values
    py::dict plain;
    std::vector<std::string> sets;
    auto text = [](const py::handle& v) {  // a float (numpy's too) with every digit
      return py::isinstance<py::float_>(v) ? fmt::format("{}", v.cast<double>()) : py::str(v).cast<std::string>();
    };
    auto add = [&](std::string key, const py::handle& v) {
      if (py::isinstance<py::tuple>(v)) {
        const auto t = v.cast<py::tuple>();
        if (t.size() != 2) throw cases::InputError(fmt::format("--set {}=...: a range is a tuple (lo, hi)", key));
        sets.push_back(key + "=" + text(t[0]) + ":" + text(t[1]));
      } else if (py::isinstance<py::list>(v)) {
        std::string s;
        for (auto e : v.cast<py::list>()) s += (s.empty() ? "" : ",") + text(e);
        sets.push_back(key + "=" + s);
      } else {
        plain[py::str(key)] = v;
      }
    };
    if (!overrides.is_none()) {
      if (!py::isinstance<py::dict>(overrides)) throw py::type_error("overrides must be a dict {key: value}");
      for (auto [k, v] : overrides.cast<py::dict>()) add(py::str(k).cast<std::string>(), v);
    }
    for (auto [k, v] : kw) {
      std::string key = py::str(k).cast<std::string>();
      for (std::size_t p; (p = key.find("__")) != std::string::npos;) key.replace(p, 2, ".");
      add(key, v);
    }
    for (const auto& s : override_strings(plain, py::kwargs())) sets.push_back(s);
    cases::SweepDefinition def{case_or_yaml, sets, samples, seed, initial_set};
    const cases::SweepPlan plan(def);
    const std::filesystem::path dir = out.is_none() ? std::filesystem::path("out") / (plan.base().case_name + "-sweep")
                                                    : std::filesystem::path(py::str(out).cast<std::string>());
    const cases::SweepFiles files{dir};
    cases::SweepOptions so;
    so.resume = resume;
    so.force = force;
    so.threads = threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    const cases::SweepState state = cases::open_sweep_folder(plan, files, so);
    bool interrupted = false;
    so.poll = [&] {
      py::gil_scoped_acquire gil;
      if (PyErr_CheckSignals() != 0) interrupted = true;
      return interrupted;
    };
    bool complete = false;
    {
      py::gil_scoped_release nogil;
      complete = cases::run_samples(plan, files, state, so);
    }
    if (interrupted || !complete) {
      if (PyErr_Occurred()) throw py::error_already_set();
      throw py::value_error(fmt::format("the sweep stopped: the finished samples are in {}; resume=True continues it",
                                        dir.string()));
    }
    nlohmann::json s = cases::finish_sweep(plan, files);
    s["dir"] = dir.string();
    return to_python(s);
  });
}

std::vector<std::complex<double>> poles_of(const py::object& p) {
  std::vector<std::complex<double>> out;
  for (auto v : p) out.push_back(v.cast<std::complex<double>>());
  return out;
}

}  // namespace

PYBIND11_MODULE(smc, m) {
  m.doc() = R"(smc: design, simulate and verify sliding mode controllers.

    r = smc.run('wmr-ch5-lemniscate-uncertain', {'sim.T': 5})   # or sim__T=5
    r.metrics['reaching_time'], r.t, r['sigma1']
    smc.verify('cstr')            # the design's conditions, as smc verify reports them
    K = smc.place(A, B, [-1, -2]) # SLICOT SB01BD; lyap, lqr, care, acker, ctrb, regular_form

Errors: smc.InputError (a case or scenario file: names file, line and key)
and smc.DesignError (a design function: names the violated condition),
both ValueError, with the messages of the smc command.)";

  static py::exception<cases::InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<design::DesignError> design_error(m, "DesignError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const cases::InputError& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    } catch (const design::DesignError& e) {
      PyErr_SetString(design_error.ptr(), e.what());
    } catch (const sim::OutputRefused& e) {  // exit 2 for the command: bad input
      PyErr_SetString(input_error.ptr(), e.what());
    } catch (const sim::OutputError& e) {  // exit 3 for the command
      PyErr_SetString(PyExc_OSError, e.what());
    }
  });

  py::class_<Result>(m, "Result", "What smc.run returns: the trajectory's columns as numpy arrays and the metrics.")
      .def_readonly("case", &Result::case_name, "the case's name")
      .def_readonly("status", &Result::status, "completed, left the domain, ... (as in metrics.json)")
      .def_readonly("message", &Result::message, "why the run stopped early (empty when completed)")
      .def_readonly("ok", &Result::ok, "True when the run completed")
      .def_readonly("columns", &Result::columns, "the column names, in trajectory.csv's order")
      .def_readonly("metrics", &Result::metrics, "metrics.json as a dict")
      .def_property_readonly("t", [](const Result& r) { return r.column("t"); },
                             "time (its unit: metrics['columns'][0]['unit'], h for the CSTR, else s)")
      .def("save", &save, py::arg("out_dir"), py::kw_only(), py::arg("formats") = std::vector<std::string>{"csv"},
           py::arg("figures") = std::vector<std::string>{"png"}, py::arg("force") = false,
           R"(Write the run's folder as `smc run --out DIR` does: trajectory.csv and/or trajectory.mat
(formats: 'csv', 'mat'), metrics.json (failure.json for a failed run) and figures/ in the
formats given ('png', 'pdf', 'svg'; [] for none), drawn in this process: matplotlib is
imported once per Python process, so a sweep pays only the drawing.
A folder of your own files is refused (smc.InputError) unless force=True; a folder smc
wrote has its run files replaced. Nothing is half-written: the folder appears when complete.
Returns out_dir.)")
      .def("__getitem__", &Result::column, "a column by name, e.g. r['sigma1']")
      .def("__contains__", [](const Result& r, const std::string& n) { return r.data.contains(n); })
      .def("as_dict", [](const Result& r) { return r.data; }, "{column name: array}")
      .def("__repr__", [](const Result& r) {
        return "<smc.Result " + r.case_name + ": " + r.status + ", " + std::to_string(r.columns.size()) + " columns>";
      });

  m.attr("__version__") = SMC_VERSION_STRING;
  bind_python_plants(m);
  m.def("load_plugin", [](const std::string& file) { return cases::load_plugin(file); }, py::arg("file"),
        R"(Load a plug-in (NAME.smc.so, built by smc_add_system against this smc) and return the names
of the systems it registers; a scenario file whose system: is one of them then runs with
smc.run, smc.verify and smc.params. Loading a file again does nothing. The plug-ins in the
folders of SMC_PLUGIN_PATH are loaded when smc is imported.
Raises smc.InputError when the file is not a plug-in of this smc version.)");
  m.def("plugins", [] {
    std::vector<py::dict> out;
    for (const auto& p : cases::loaded_plugins()) {
      py::dict d;
      d["file"] = p.file;
      d["systems"] = p.systems;
      out.push_back(d);
    }
    return out;
  }, "The plug-ins loaded: [{'file', 'systems'}].");
  // SMC_PLUGIN_PATH and LIBDIR/smc/plugins, as the smc command does; a refused file is a warning
  for (const auto& w : cases::load_plugins_on_search_path())
    if (PyErr_WarnEx(PyExc_RuntimeWarning, ("smc: " + w).c_str(), 1) < 0) throw py::error_already_set();

  m.def("params", [](const std::string& case_or_yaml, const py::object& overrides, const py::kwargs& kw) {
    const cases::Scenario sc = in_python_words([&] { return load(case_or_yaml, override_strings(overrides, kw)); });
    std::vector<py::dict> out;
    for (const auto& p : cases::find_system(sc.system)->params) {
      py::dict d;
      d["key"] = p.key;
      d["value"] = p.type == cases::ParamType::Number ? py::object(py::float_(sc.number(p.key)))
                                                       : py::object(py::str(sc.text(p.key)));
      d["unit"] = p.unit;
      d["meaning"] = p.doc;
      if (p.type == cases::ParamType::Choice) d["choices"] = p.choices;
      out.push_back(d);
    }
    return out;
  }, py::arg("case_or_yaml"), py::arg("overrides") = py::none(),
        R"(Every key of a case (a name, a scenario FILE.yaml or YAML text) with its value in that
scenario, unit and meaning, as `smc params` prints them: [{'key', 'value', 'unit', 'meaning'}]
(and 'choices' for a key with a fixed set of values). Overrides as in smc.run.)");

  m.def("cases", [] {
    std::vector<py::dict> out;
    for (const auto& c : cases::builtin_cases()) {
      const cases::Scenario sc = cases::load_case(c.name, {});
      py::dict d;
      d["name"] = c.name;
      d["title"] = sc.title;
      d["thesis"] = sc.thesis;
      d["system"] = sc.system;
      out.push_back(d);
    }
    return out;
  }, "The built-in cases, in the thesis's order: [{'name', 'title', 'thesis', 'system'}].");

  m.def("run", &run, py::arg("case_or_yaml"), py::arg("overrides") = py::none(), py::kw_only(),
        py::arg("max_output_bytes") = 1e9,
        R"(Run a case (a name from smc.cases(), a scenario FILE.yaml, or YAML text) with
overrides as a dict {'sim.T': 5} or keywords (sim__T=5: '__' for '.').
Returns a Result: .t, r['column'] (numpy arrays), .columns, .metrics (dict), .status, .ok.
A run that fails (leaves the domain, ...) returns ok = False with the trajectory up to the failure.
Raises smc.InputError for bad input, with the message of `smc run`.)");
  m.def("sweep", &sweep, py::arg("case_or_yaml"), py::arg("samples") = 100, py::arg("seed") = 1,
        py::arg("overrides") = py::none(), py::kw_only(), py::arg("out") = py::none(), py::arg("threads") = 0,
        py::arg("resume") = false, py::arg("force") = false, py::arg("initial_set") = true,
        R"(Seeded Monte Carlo over admissible uncertainty, as `smc sweep` (docs/sweeps.md):
samples x the list combinations, each a function of (seed, index) alone, on all cores.
overrides: {key: value} fixed, {key: (lo, hi)} uniform per sample, {key: [a, b, c]} each value
(also as keywords, '__' for '.'). Writes sweep.csv, traces.csv, sweep.json and summary.json into
out (default out/CASE-sweep; resume=True runs only the missing samples). Returns the summary
(dict: 'robustness', 'quantiles', 'worst', 'error_envelope', 'dir'); Ctrl-C raises KeyboardInterrupt
with the finished samples kept.)");
  m.def("verify", &verify, py::arg("case_or_yaml"), py::arg("overrides") = py::none(),
        R"(Check a case's design conditions over its domain, as `smc verify` does.
Returns the condition records: [{'id', 'equation', 'statement', 'verdict', 'margin', 'worst_point', ...}].)");

  m.def("ctrb", &design::ctrb, py::arg("A"), py::arg("B"), "[B, AB, ..., A^(n-1) B].");
  m.def("regular_form", &design::regular_form, py::arg("B"), "T~ with T~ B = [0; B2], B2 nonsingular (3.33), (6.5).");
  m.def("place", [](const design::MatrixXd& A, const design::MatrixXd& B, const py::object& p) {
    return design::place(A, B, poles_of(p));
  }, py::arg("A"), py::arg("B"), py::arg("poles"),
        "K with eig(A - B K) = poles, each at most rank(B) times (python-control's place; SLICOT SB01BD).");
  m.def("place_varga", [](const design::MatrixXd& A, const design::MatrixXd& B, const py::object& p,
                          std::optional<double> alpha) { return design::place_varga(A, B, poles_of(p), alpha); },
        py::arg("A"), py::arg("B"), py::arg("poles"), py::arg("alpha") = py::none(),
        "As place, any multiplicity; with alpha only eigenvalues with Re >= alpha move (SB01BD).");
  m.def("acker", [](const design::MatrixXd& A, const py::object& b, const py::object& p) {
    const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(b);
    if (!a || !(a.ndim() == 1 || (a.ndim() == 2 && a.shape(1) == 1)))
      throw design::DesignError("acker: b must be one column, shape (n,) or (n, 1)");
    const design::VectorXd bv = Eigen::Map<const design::VectorXd>(a.data(), a.shape(0));
    return design::MatrixXd(design::acker(A, bv, poles_of(p)));  // 1 x n, as python-control's acker and place
  }, py::arg("A"), py::arg("b"), py::arg("poles"),
        "Single-input pole placement by Ackermann's formula: K of shape (1, n) with eig(A - b K) = poles, as "
        "python-control's acker (b of shape (n,) or (n, 1)).");
  m.def("lyap", &design::lyap, py::arg("A"), py::arg("Q"),
        "P with A^T P + P A = -Q (the thesis's (2.4); python-control's lyap(A, Q) solves A X + X A^T + Q = 0: "
        "pass A.T to compare). SLICOT SB03MD.");
  m.def("lyap_solve", [](const design::MatrixXd& A, const design::MatrixXd& Q) {
    const auto s = design::lyap_solve(A, Q);
    return py::make_tuple(s.P, s.sep, s.ferr);
  }, py::arg("A"), py::arg("Q"), "(P, sep, ferr): lyap with SB03MD's separation estimate and forward error bound.");
  m.def("care", [](const design::MatrixXd& A, const design::MatrixXd& B, const design::MatrixXd& Q,
                   const std::optional<design::MatrixXd>& R, const std::optional<design::MatrixXd>& S, bool stabilizing) {
    const auto c = design::care(A, B, Q, R.value_or(design::MatrixXd()), S.value_or(design::MatrixXd()), stabilizing);
    return py::make_tuple(c.X, c.L, c.G);
  }, py::arg("A"), py::arg("B"), py::arg("Q"), py::arg("R") = py::none(), py::arg("S") = py::none(),
        py::arg("stabilizing") = true,
        "(X, L, G) of A^T X + X A - (X B + S) R^-1 (B^T X + S^T) + Q = 0 (python-control's care; SLICOT SB02OD).");
  m.def("lqr", [](const design::MatrixXd& A, const design::MatrixXd& B, const py::object& Qo, const py::object& Ro,
                  const std::optional<design::MatrixXd>& N) {
    // a scalar Q or R is that multiple of the identity (python-control takes a scalar R too)
    auto weight = [](const py::object& o, Eigen::Index n) -> design::MatrixXd {
      if (py::isinstance<py::float_>(o) || py::isinstance<py::int_>(o))
        return o.cast<double>() * design::MatrixXd::Identity(n, n);
      const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(o);
      if (a && a.ndim() == 0) return a.data()[0] * design::MatrixXd::Identity(n, n);
      return o.cast<design::MatrixXd>();
    };
    const auto s = design::lqr(A, B, weight(Qo, A.rows()), weight(Ro, B.cols()), N.value_or(design::MatrixXd()));
    return py::make_tuple(s.K, s.S, s.E);
  }, py::arg("A"), py::arg("B"), py::arg("Q"), py::arg("R"), py::arg("N") = py::none(),
        "(K, S, E): u = -K x minimising the integral of x'Qx + u'Ru + 2x'Nu (python-control's lqr); Q and R "
        "may be scalars (that multiple of the identity).");
}
