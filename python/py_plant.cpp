// A plant given as Python functions, for prototyping (smc.Plant), under the
// toolkit's GRF SMC (5.27) (smc.GrfSmc: the library's GrfSmc, not a
// re-typed law) and simulated by the toolkit's engine (sim::FeedbackLoop,
// sim::simulate) with smc.simulate. Like python-control's nlsys, the plant
// is f(t, x), g(t, x) (the nominal model (5.1), x' = f + g u) and, when the
// true plant differs (its uncertainty), dxdt(t, x, u).
//
// Python cannot be differentiated by the engine's autodiff, so
//   - sigma is linear, sigma = C x (5.9) (d sigma/dx = C exactly);
//   - the stiff solver rosenbrock4 (an autodiff Jacobian) is refused;
//   - the law's sizes are template arguments: nx up to 6 and nu up to
//     min(nx, 3) are compiled here (15 laws); the plant is sized at run time.
// Every step calls back into Python (dxdt, or f and g; the law calls f, g
// and the bounds), which is what makes it slower than a C++ plant: 25-55
// times on the cart-pole (bench/python_plant.py).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "py_common.hpp"
#include "smc/control/grf_smc.hpp"
#include "smc/sim/feedback_loop.hpp"
#include "smc/sim/grf_law.hpp"
#include "smc/sim/output.hpp"
#include "switching_from.hpp"

namespace smc::python {
namespace {

constexpr int kMaxStates = 6, kMaxInputs = 3;

template <class>
[[maybe_unused]] inline constexpr bool kDoubleOnly = false;

/// smc.Plant: the Python functions and the names.
struct PyPlantDef {
  py::object f, g, dxdt;  // dxdt: None for the nominal plant f + g u
  std::vector<std::string> states, inputs;
  std::string name = "plant";
  int nx() const { return static_cast<int>(states.size()); }
  int nu() const { return static_cast<int>(inputs.size()); }
};

/// smc.GrfSmc: the law's parameters (a bound is a number or a function (t, x)).
struct PyGrfDef {
  Eigen::MatrixXd C;  // sigma = C x, nu x nx
  Eigen::VectorXd eta;
  py::object mu, delta;  // float or callable(t, x)
  std::string switching = "boundary-layer";
  double eps = 0.01;
};

py::array_t<double> array_of(const double* x, int n) {
  py::array_t<double> a(n);
  auto m = a.mutable_unchecked<1>();
  for (int i = 0; i < n; ++i) m(i) = x[i];
  return a;
}

/// A Python function's value as n doubles (shape (n,), or (rows, cols) with
/// rows * cols = n read row by row), or InputError naming the function.
void read_values(const py::object& value, int rows, int cols, const char* what, double* out) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  } catch (const py::error_already_set&) {
  }
  if (!a) throw cases::InputError(fmt::format("{} returned {}, not an array of numbers", what, py::repr(value).cast<std::string>()));
  const bool ok = (a.ndim() == 2 && a.shape(0) == rows && a.shape(1) == cols) ||
                  (a.ndim() == 1 && cols == 1 && a.shape(0) == rows) || (a.ndim() == 0 && rows * cols == 1);
  if (!ok) {
    std::string shape = "(";
    for (py::ssize_t k = 0; k < a.ndim(); ++k) shape += (k ? ", " : "") + std::to_string(a.shape(k));
    shape += a.ndim() == 1 ? ",)" : ")";
    throw cases::InputError(fmt::format("{} returned shape {}, expected ({}{})", what, shape, rows,
                                        cols == 1 ? std::string(",") : fmt::format(", {}", cols)));
  }
  const double* d = a.data();
  for (int i = 0; i < rows * cols; ++i) out[i] = d[i];
}

double bound_at(const py::object& b, const char* what, double t, const double* x, int nx) {
  if (!PyCallable_Check(b.ptr())) return b.cast<double>();
  double v = 0.0;
  read_values(b(t, array_of(x, nx)), 1, 1, what, &v);
  return v;
}

/// The nominal model (5.1) for GrfSmc, calling f and g; on double only
/// (the concept ControlAffineModel only declares the autodiff overloads).
template <int NX, int NU>
struct PyModel {
  static constexpr int nx = NX, nu = NU;
  const PyPlantDef* def = nullptr;
  template <class T>
  Vec<T, NX> F(double t, const Vec<T, NX>& x) const {
    if constexpr (std::is_same_v<T, double>) {
      Vec<double, NX> out;
      read_values(def->f(t, array_of(x.data(), NX)), NX, 1, "Plant f(t, x)", out.data());
      return out;
    } else {
      static_assert(kDoubleOnly<T>, "a Python model is evaluated on double only");
    }
  }
  template <class T>
  Mat<T, NX, NU> G(double t, const Vec<T, NX>& x) const {
    if constexpr (std::is_same_v<T, double>) {
      Eigen::Matrix<double, NX, NU, NU == 1 ? Eigen::ColMajor : Eigen::RowMajor> out;  // filled row by row
      read_values(def->g(t, array_of(x.data(), NX)), NX, NU, "Plant g(t, x)", out.data());
      return out;
    } else {
      static_assert(kDoubleOnly<T>, "a Python model is evaluated on double only");
    }
  }
};

template <int NX, int NU>
struct LinearSigma {  // sigma = C x (5.9), on any scalar: its Jacobian is C
  Matd<NU, NX> C = Matd<NU, NX>::Zero();
  template <class T>
  Vec<T, NU> operator()(const Vec<T, NX>& x) const {
    Vec<T, NU> s;
    for (int i = 0; i < NU; ++i) {
      s(i) = T(0.0);
      for (int j = 0; j < NX; ++j) s(i) += C(i, j) * x(j);
    }
    return s;
  }
};

struct PyBound {  // ||Phi|| <= mu, ||Psi|| <= delta (5.2)-(5.3): a number or a Python function
  py::object b;
  const char* what = "";
  template <class Model, class S>
  S operator()(const Model&, double t, const Vec<S, Model::nx>& x) const {
    return bound_at(b, what, t, x.data(), Model::nx);
  }
};

/// The law, sized at compile time, behind a run-time-sized interface.
struct ErasedLaw {
  std::function<sim::LoopStatus(double, const double*, double*)> control_fn;
  std::function<void(const double*, double*)> sigma_fn;  // sigma(x), nu values
  std::function<bool(const double*)> reached_fn;         // unset: ||sigma|| <= reach_eps
  int nu = 1;
  double reach_eps = 0.01;
  template <class S>
    requires std::is_same_v<S, double>
  sim::LoopStatus control(double t, const S* x, S* u) const {
    return control_fn(t, x, u);
  }
  bool reached(double, const double* x) const {
    if (reached_fn) return reached_fn(x);
    double s[kMaxInputs], n2 = 0.0;
    sigma_fn(x, s);
    for (int i = 0; i < nu; ++i) n2 += s[i] * s[i];
    return std::sqrt(n2) <= reach_eps;  // the reaching test ||sigma|| <= eps
  }
};

template <int NX, int NU>
ErasedLaw make_law(const PyPlantDef& plant, const PyGrfDef& law) {
  using Model = PyModel<NX, NU>;
  using Smc = GrfSmc<Model, LinearSigma<NX, NU>, PyBound, PyBound>;
  auto smc = std::make_shared<Smc>();
  smc->sigma.C = law.C;
  smc->eta = law.eta;
  smc->law.kind = cases::switching_kind(law.switching);
  smc->law.eps = Vecd<NU>::Constant(law.eps);
  smc->mu = PyBound{law.mu, "GrfSmc mu(t, x)"};
  smc->delta = PyBound{law.delta, "GrfSmc delta(t, x)"};
  const Model model{&plant};
  ErasedLaw e;
  e.nu = NU;
  e.reach_eps = law.eps;
  e.control_fn = [smc, model](double t, const double* x, double* u) {
    const auto r = smc->compute(model, t, Eigen::Map<const Vecd<NX>>(x));  // (5.27)
    for (int i = 0; i < NU; ++i) u[i] = r.status == ControlStatus::Ok ? r.u(i) : 0.0;
    return sim::grf_status(r);
  };
  e.sigma_fn = [smc](const double* x, double* s) {
    const Vecd<NU> v = smc->sigma(Vecd<NX>(Eigen::Map<const Vecd<NX>>(x)));
    for (int i = 0; i < NU; ++i) s[i] = v(i);
  };
  return e;
}

/// make_law<nx, nu> for the run-time sizes: one instantiation per (nx, nu).
template <int NX = 1, int NU = 1>
ErasedLaw dispatch(const PyPlantDef& plant, const PyGrfDef& law) {
  if (plant.nx() == NX && plant.nu() == NU) return make_law<NX, NU>(plant, law);
  if constexpr (NU < kMaxInputs && NU < NX)
    return dispatch<NX, NU + 1>(plant, law);
  else if constexpr (NX < kMaxStates)
    return dispatch<NX + 1, 1>(plant, law);
  else
    throw cases::InputError(fmt::format("Plant: {} states and {} inputs: smc.simulate takes up to {} states and "
                                        "{} inputs (fewer inputs than states)",
                                        plant.nx(), plant.nu(), kMaxStates, kMaxInputs));
}

/// The plant part of the loop: dxdt(t, x, u), or f + g u; sized at run time.
struct PyLoopPlant {
  static constexpr int nx = sim::kRuntimeSize, nu = sim::kRuntimeSize;
  const PyPlantDef* def = nullptr;
  std::size_t states() const { return def->states.size(); }
  std::size_t inputs() const { return def->inputs.size(); }
  template <class S>
    requires std::is_same_v<S, double>
  void derivative(double t, const S* x, const S* u, S* dx) const {
    const int n = def->nx(), m = def->nu();
    if (!def->dxdt.is_none()) {
      read_values(def->dxdt(t, array_of(x, n), array_of(u, m)), n, 1, "Plant dxdt(t, x, u)", dx);
      return;
    }
    double f[kMaxStates], g[kMaxStates * kMaxInputs];
    read_values(def->f(t, array_of(x, n)), n, 1, "Plant f(t, x)", f);
    read_values(def->g(t, array_of(x, n)), n, m, "Plant g(t, x)", g);
    for (int i = 0; i < n; ++i) {
      dx[i] = f[i];
      for (int j = 0; j < m; ++j) dx[i] += g[i * m + j] * u[j];  // (5.1)
    }
  }
};

std::vector<std::string> sigma_names(int nu) {
  if (nu == 1) return {"sigma"};
  std::vector<std::string> v;
  for (int i = 1; i <= nu; ++i) v.push_back(fmt::format("sigma{}", i));
  return v;
}

struct PySignals {
  const PyPlantDef* def = nullptr;
  std::vector<std::string> sigma_columns;  // empty: sigma_names(nu)
  std::vector<std::string> columns() const {
    std::vector<std::string> c{"t"};
    c.insert(c.end(), def->states.begin(), def->states.end());
    c.insert(c.end(), def->inputs.begin(), def->inputs.end());
    for (auto& s : sigma_columns.empty() ? sigma_names(def->nu()) : sigma_columns) c.push_back(s);
    return c;
  }
  void record(const PyLoopPlant&, const ErasedLaw& law, double t, const double* x, const double* u,
              double* row) const {
    const int n = def->nx(), m = def->nu();
    row[0] = t;
    for (int i = 0; i < n; ++i) row[1 + i] = x[i];
    for (int j = 0; j < m; ++j) row[1 + n + j] = u[j];
    law.sigma_fn(x, row + 1 + n + m);
  }
};
using PyLoop = sim::FeedbackLoop<PyLoopPlant, ErasedLaw, PySignals>;

std::vector<std::string> names_of(const py::object& o, const char* prefix, const char* what) {
  std::vector<std::string> v;
  if (py::isinstance<py::int_>(o)) {
    const long n = o.cast<long>();
    if (n < 1) throw cases::InputError(fmt::format("Plant: {} = {} must be at least 1", what, n));
    for (long i = 1; i <= n; ++i) v.push_back(fmt::format("{}{}", prefix, i));
  } else {
    for (auto s : o) v.push_back(py::str(s).cast<std::string>());
    if (v.empty()) throw cases::InputError(fmt::format("Plant: {} is empty", what));
  }
  return v;
}

/// The name makes figure file names: a plain word, so save() writes inside its folder.
void check_plain_name(const std::string& name, const char* who) {
  const bool plain = !name.empty() && name.size() <= 64 && std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
  if (!plain)
    throw cases::InputError(
        fmt::format("{}: name = '{}': letters, digits, '_' and '-' only (it names the figure files)", who, name));
}

/// Every column once: t, the states, the inputs, the sliding functions.
void check_distinct(const std::vector<std::string>& cols, const char* who) {
  for (std::size_t i = 0; i < cols.size(); ++i)
    for (std::size_t j = i + 1; j < cols.size(); ++j)
      if (cols[i] == cols[j])
        throw cases::InputError(fmt::format("{}: the name '{}' is used twice among t, states, inputs and the "
                                            "sliding functions' columns ({}): each column needs its own",
                                            who, cols[i], fmt::join(cols, ", ")));
}

PyPlantDef make_plant(py::object f, py::object g, const py::object& states, const py::object& inputs,
                      py::object dxdt, std::string name) {
  for (auto [fn, what] : {std::pair{&f, "f"}, std::pair{&g, "g"}})
    if (!PyCallable_Check(fn->ptr())) throw cases::InputError(fmt::format("Plant: {} must be a function (t, x)", what));
  if (!dxdt.is_none() && !PyCallable_Check(dxdt.ptr()))
    throw cases::InputError("Plant: dxdt must be a function (t, x, u) or None");
  PyPlantDef d{std::move(f), std::move(g), std::move(dxdt), names_of(states, "x", "states"),
               names_of(inputs, "u", "inputs"), std::move(name)};
  check_plain_name(d.name, "Plant");
  // every column once: t, the states, the inputs, sigma...
  std::vector<std::string> cols{"t"};
  cols.insert(cols.end(), d.states.begin(), d.states.end());
  cols.insert(cols.end(), d.inputs.begin(), d.inputs.end());
  for (auto& sname : sigma_names(d.nu())) cols.push_back(sname);
  check_distinct(cols, "Plant");
  return d;
}

PyGrfDef make_grf(const Eigen::MatrixXd& C, const py::object& eta, py::object mu, py::object delta,
                  const std::string& switching, double eps) {
  PyGrfDef d;
  d.C = C;
  const int nu = static_cast<int>(C.rows());
  if (py::isinstance<py::float_>(eta) || py::isinstance<py::int_>(eta)) {
    d.eta = Eigen::VectorXd::Constant(nu, eta.cast<double>());
  } else {
    d.eta = eta.cast<Eigen::VectorXd>();
    if (d.eta.size() != nu)
      throw cases::InputError(fmt::format("GrfSmc: eta has {} entries; sigma has {} rows (one gain per row)",
                                          d.eta.size(), nu));
  }
  for (int i = 0; i < nu; ++i)
    if (!(d.eta(i) > 0.0))
      throw cases::InputError(fmt::format("GrfSmc: eta[{}] = {} must be > 0 (the reaching condition (5.32))", i, d.eta(i)));
  for (auto [b, what] : {std::pair{&mu, "mu"}, std::pair{&delta, "delta"}}) {
    const bool number = py::isinstance<py::float_>(*b) || py::isinstance<py::int_>(*b);
    if (!PyCallable_Check(b->ptr()) && !number)
      throw cases::InputError(fmt::format("GrfSmc: {} must be a number >= 0 or a function (t, x), not {}", what,
                                          py::repr(*b).cast<std::string>()));
    if (!PyCallable_Check(b->ptr()) && !(b->cast<double>() >= 0.0))
      throw cases::InputError(fmt::format("GrfSmc: {} = {} must be >= 0 or a function (t, x) (a bound (5.2)-(5.3))",
                                          what, b->cast<double>()));
  }
  d.mu = std::move(mu);
  d.delta = std::move(delta);
  const auto& ch = cases::switching_choices();
  if (std::find(ch.begin(), ch.end(), switching) == ch.end())
    throw cases::InputError(fmt::format("GrfSmc: switching = '{}' is not one of {}", switching, fmt::join(ch, ", ")));
  d.switching = switching;
  if (!(eps > 0.0)) throw cases::InputError(fmt::format("GrfSmc: eps = {} must be > 0", eps));
  d.eps = eps;
  return d;
}

/// The engine's settings from smc.simulate's arguments (each checked).
sim::SimConfig config_of(double T, const std::string& mode, const std::string& solver, double Ts, double output_dt,
                         double rtol, double atol, double h) {
  sim::SimConfig cfg;
  if (mode != "continuous" && mode != "sampled")
    throw cases::InputError(fmt::format("simulate: mode = '{}' is not one of continuous, sampled", mode));
  cfg.mode = mode == "sampled" ? sim::Mode::Sampled : sim::Mode::Continuous;
  if (solver == "dopri5")
    cfg.solver = sim::Solver::Dopri5;
  else if (solver == "rk4")
    cfg.solver = sim::Solver::Rk4Fixed;
  else
    throw cases::InputError(fmt::format("simulate: solver = '{}': a Python plant takes dopri5 or rk4 (rosenbrock4 "
                                        "differentiates the plant by autodiff, which Python code cannot be)",
                                        solver));
  for (auto [v, what] : {std::pair{T, "T"}, std::pair{Ts, "Ts"}, std::pair{output_dt, "output_dt"},
                         std::pair{rtol, "rtol"}, std::pair{atol, "atol"}, std::pair{h, "h"}})
    if (!(v > 0.0) || !std::isfinite(v))
      throw cases::InputError(fmt::format("simulate: {} = {} must be a positive number", what, v));
  cfg.T = T;
  cfg.Ts = Ts;
  cfg.output_dt = output_dt;
  cfg.rtol = rtol;
  cfg.atol = atol;
  cfg.h = h;
  cfg.max_output_bytes = 1e9;
  cfg.stop_requested = [] { return PyErr_CheckSignals() != 0; };  // Ctrl-C
  return cfg;
}

/// The run of a Python plant under an (erased) law, with the metrics and
/// figures of a case: `sigma_cols` the sliding function's columns,
/// `reaching_bound` the time (5.32) promises, `law_what` what the inputs are.
Result run_python_loop(const PyPlantDef& plant, ErasedLaw law, std::vector<std::string> sigma_cols,
                       const std::vector<double>& x0, const sim::SimConfig& cfg, double sigma0_norm,
                       double reaching_bound, const std::string& system, const std::string& law_what) {
  PyLoop loop;
  loop.plant.def = &plant;
  loop.controller = std::move(law);
  loop.signals.def = &plant;
  loop.signals.sigma_columns = sigma_cols;
  loop.sampled = cfg.mode == sim::Mode::Sampled;
  cases::CaseRun cr;
  cr.result = sim::simulate(loop, PyLoop::State(x0.begin(), x0.end()), cfg);
  if (PyErr_Occurred()) throw py::error_already_set();
  // the metrics of a case's run: status, reaching time against its bound (5.32)
  nlohmann::json mtr = sim::common_metrics(plant.name, cr.result);
  mtr["sigma0_norm"] = sigma0_norm;
  mtr["reaching_bound"] = reaching_bound;
  mtr["system"] = system;
  if (cr.result.rows) mtr["max_abs_u"] = cases::max_abs(cr.result, plant.inputs);
  std::vector<cases::ColumnDoc> docs{{"t", "s", "time"}};
  for (const auto& s : plant.states) docs.push_back({s, "", "state of the Python plant"});
  for (const auto& u : plant.inputs) docs.push_back({u, "", law_what});
  for (const auto& s : sigma_cols) docs.push_back({s, "", "sliding function sigma = C x (5.9)"});
  mtr["columns"] = cases::column_table(docs, cr.result.columns);
  std::vector<cases::FigurePanel> states;
  for (const auto& s : plant.states) states.push_back({{s}, s});
  std::vector<cases::FigurePanel> law_panels{{plant.inputs, "u"}, {sigma_cols, "$\\sigma$"}};
  mtr["figures"] = cases::figures_json({{plant.name + "_states.png", "states", states},
                                        {plant.name + "_sliding.png", "inputs and sliding functions (5.9)", law_panels}});
  cr.metrics = std::move(mtr);
  return result_of(plant.name, std::move(cr));
}

void check_law_fits(const PyPlantDef& plant, const PyGrfDef& law, const std::string& who) {
  const int n = plant.nx(), m = plant.nu();
  if (law.C.cols() != n || law.C.rows() != m)
    throw cases::InputError(fmt::format("simulate: {}sigma is {}x{}; {} has {} inputs and {} states (sigma = C x "
                                        "needs C of shape ({}, {}))",
                                        who.empty() ? "" : who + "'s ", law.C.rows(), law.C.cols(),
                                        who.empty() ? "the plant" : plant.name, m, n, m, n));
}

Result simulate(const PyPlantDef& plant, const PyGrfDef& law, const std::vector<double>& x0, double T,
                const std::string& mode, const std::string& solver, double Ts, double output_dt, double rtol,
                double atol, double h) {
  const int n = plant.nx(), m = plant.nu();
  check_law_fits(plant, law, "");
  if (static_cast<int>(x0.size()) != n)
    throw cases::InputError(fmt::format("simulate: x0 has {} entries; the plant has {} states ({})", x0.size(), n,
                                        fmt::join(plant.states, ", ")));
  const sim::SimConfig cfg = config_of(T, mode, solver, Ts, output_dt, rtol, atol, h);
  ErasedLaw e = dispatch(plant, law);
  double s0[kMaxInputs], n2 = 0.0;
  e.sigma_fn(x0.data(), s0);
  for (int i = 0; i < m; ++i) n2 += s0[i] * s0[i];
  return run_python_loop(plant, std::move(e), sigma_names(m), x0, cfg, std::sqrt(n2),
                         std::sqrt(n2) / law.eta.minCoeff(), "python plant", "input u of the GRF SMC (5.27)");
}

/// smc.Interconnected: N subsystems, each a smc.Plant whose f_i(t, x_i) and
/// g_i(t, x_i) are the nominal model its law is designed on, and the true
/// stacked plant dxdt(t, x, u) with the interconnections (None: the
/// subsystems side by side, each its own dxdt or f_i + g_i u_i).
struct PyInterconnectedDef {
  std::vector<PyPlantDef> subsystems;
  PyPlantDef stacked;  // the loop's plant: every state and input, in order
  std::vector<int> x_offset, u_offset;
};

/// smc.Decentralised: one smc.GrfSmc per subsystem, each reading x_i only.
struct PyDecentralisedDef {
  std::vector<PyGrfDef> laws;
};

/// The sliding functions' columns of a decentralised law: sigma_<name>
/// (sigma1_<name>, ... for several inputs) of each subsystem.
std::vector<std::string> decentralised_sigma_columns(const std::vector<PyPlantDef>& subs) {
  std::vector<std::string> c;
  for (const auto& sub : subs)
    for (const auto& s : sigma_names(sub.nu())) c.push_back(fmt::format("{}_{}", s, sub.name));
  return c;
}

PyInterconnectedDef make_interconnected(std::vector<PyPlantDef> subs, py::object dxdt, std::string name) {
  if (subs.empty()) throw cases::InputError("Interconnected: subsystems is empty");
  if (!dxdt.is_none() && !PyCallable_Check(dxdt.ptr()))
    throw cases::InputError("Interconnected: dxdt must be a function (t, x, u) of the stacked x and u, or None");
  PyInterconnectedDef d;
  d.subsystems = std::move(subs);
  d.stacked.name = std::move(name);
  int xo = 0, uo = 0;
  for (const auto& s : d.subsystems) {
    d.x_offset.push_back(xo);
    d.u_offset.push_back(uo);
    xo += s.nx();
    uo += s.nu();
    d.stacked.states.insert(d.stacked.states.end(), s.states.begin(), s.states.end());
    d.stacked.inputs.insert(d.stacked.inputs.end(), s.inputs.begin(), s.inputs.end());
  }
  check_plain_name(d.stacked.name, "Interconnected");
  for (std::size_t i = 0; i < d.subsystems.size(); ++i)
    for (std::size_t j = i + 1; j < d.subsystems.size(); ++j)
      if (d.subsystems[i].name == d.subsystems[j].name)
        throw cases::InputError(fmt::format("Interconnected: subsystems {} and {} are both named '{}' (it names "
                                            "their sliding functions' columns, sigma_<name>): name each smc.Plant",
                                            i + 1, j + 1, d.subsystems[i].name));
  std::vector<std::string> cols{"t"};
  cols.insert(cols.end(), d.stacked.states.begin(), d.stacked.states.end());
  cols.insert(cols.end(), d.stacked.inputs.begin(), d.stacked.inputs.end());
  for (const auto& s : decentralised_sigma_columns(d.subsystems)) cols.push_back(s);
  check_distinct(cols, "Interconnected");
  if (dxdt.is_none()) {  // the subsystems side by side
    const std::vector<PyPlantDef> subs_copy = d.subsystems;
    const std::vector<int> xoff = d.x_offset, uoff = d.u_offset;
    dxdt = py::cpp_function([subs_copy, xoff, uoff, xo](double t, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
      Eigen::VectorXd dx(xo);
      for (std::size_t i = 0; i < subs_copy.size(); ++i) {
        PyLoopPlant p;
        p.def = &subs_copy[i];
        p.derivative(t, x.data() + xoff[i], u.data() + uoff[i], dx.data() + xoff[i]);
      }
      return dx;
    });
  }
  d.stacked.dxdt = std::move(dxdt);
  return d;
}

Result simulate_decentralised(const PyInterconnectedDef& plant, const PyDecentralisedDef& dec,
                              const std::vector<double>& x0, double T, const std::string& mode,
                              const std::string& solver, double Ts, double output_dt, double rtol, double atol,
                              double h) {
  const std::size_t N = plant.subsystems.size();
  if (dec.laws.size() != N)
    throw cases::InputError(fmt::format("simulate: {} laws for {} subsystems (smc.Decentralised takes one "
                                        "smc.GrfSmc per subsystem, in order)",
                                        dec.laws.size(), N));
  const int n = plant.stacked.nx();
  if (static_cast<int>(x0.size()) != n)
    throw cases::InputError(fmt::format("simulate: x0 has {} entries; the subsystems have {} states ({})", x0.size(),
                                        n, fmt::join(plant.stacked.states, ", ")));
  const sim::SimConfig cfg = config_of(T, mode, solver, Ts, output_dt, rtol, atol, h);
  std::vector<ErasedLaw> laws;
  std::vector<int> s_offset;
  std::vector<std::string> sigma_cols;
  int so = 0;
  double s0_max = 0.0, bound = 0.0;
  for (std::size_t i = 0; i < N; ++i) {
    const PyPlantDef& sub = plant.subsystems[i];
    check_law_fits(sub, dec.laws[i], fmt::format("subsystem {} ({})", i + 1, sub.name));
    laws.push_back(dispatch(sub, dec.laws[i]));  // the law of subsystem i: its own nominal f_i, g_i
    s_offset.push_back(so);
    so += sub.nu();
    double s[kMaxInputs], n2 = 0.0;
    laws.back().sigma_fn(x0.data() + plant.x_offset[i], s);
    for (int k = 0; k < sub.nu(); ++k) n2 += s[k] * s[k];
    s0_max = std::max(s0_max, std::sqrt(n2));
    bound = std::max(bound, std::sqrt(n2) / dec.laws[i].eta.minCoeff());  // each reaches within ||sigma_i0||/eta_i
  }
  sigma_cols = decentralised_sigma_columns(plant.subsystems);  // distinct from every other column (make_interconnected)
  ErasedLaw all;
  all.nu = so;
  const std::vector<int> xoff = plant.x_offset, uoff = plant.u_offset;
  // the stop's message names its subsystem; kept here, the engine reads it when it stops
  auto what = std::make_shared<std::vector<std::string>>(N);
  std::vector<std::string> names;
  for (const auto& sub : plant.subsystems) names.push_back(sub.name);
  all.control_fn = [laws, xoff, uoff, what, names](double t, const double* x, double* u) {
    sim::LoopStatus st{};
    for (std::size_t i = 0; i < laws.size(); ++i) {  // law i is handed x_i, nothing else
      sim::LoopStatus si = laws[i].control_fn(t, x + xoff[i], u + uoff[i]);
      if (st.ok() && !si.ok()) {  // the first failing subsystem names the stop
        (*what)[i] = fmt::format("subsystem {} ({}): {}", i + 1, names[i], si.what);
        si.what = (*what)[i].c_str();
        st = si;
      }
    }
    return st;
  };
  all.sigma_fn = [laws, xoff, s_offset](const double* x, double* s) {
    for (std::size_t i = 0; i < laws.size(); ++i) laws[i].sigma_fn(x + xoff[i], s + s_offset[i]);
  };
  all.reached_fn = [laws, xoff](const double* x) {  // every subsystem's ||sigma_i|| <= eps_i
    for (std::size_t i = 0; i < laws.size(); ++i)
      if (!laws[i].reached(0.0, x + xoff[i])) return false;
    return true;
  };
  return run_python_loop(plant.stacked, std::move(all), sigma_cols, x0, cfg, s0_max, bound,
                         "python interconnected plant", "input of its subsystem's GRF SMC (5.27), decentralised");
}

}  // namespace

void bind_python_plants(py::module_& m) {
  py::class_<PyPlantDef>(m, "Plant", R"(A plant given as Python functions, for prototyping (like python-control's nlsys):

    plant = smc.Plant(f, g, states=['theta', 'omega'], inputs=['u'], dxdt=None, name='pendulum')

f(t, x) -> (nx,) and g(t, x) -> (nx, nu) are the nominal model x' = f + g u (5.1) the law is
designed on; dxdt(t, x, u) -> (nx,), when given, is the true plant that is simulated (with
its uncertainty); without it the plant is f + g u. states and inputs are names or counts.
Every step calls back into Python: the cart-pole in Python runs 25-55 times slower than the
same plant in C++ (bench/python_plant.py: about 50x continuous, 27x sampled); write the plant
in C++ as a plug-in (docs/adding-a-system.md) once it is settled.)")
      .def(py::init(&make_plant), py::arg("f"), py::arg("g"), py::kw_only(), py::arg("states"), py::arg("inputs"),
           py::arg("dxdt") = py::none(), py::arg("name") = "plant")
      .def_readonly("states", &PyPlantDef::states)
      .def_readonly("inputs", &PyPlantDef::inputs)
      .def_readonly("name", &PyPlantDef::name)
      .def("__repr__", [](const PyPlantDef& p) {
        return fmt::format("<smc.Plant {}: states {}, inputs {}>", p.name, fmt::join(p.states, ", "),
                           fmt::join(p.inputs, ", "));
      });
  py::class_<PyGrfDef>(m, "GrfSmc", R"(The GRF SMC (5.27) of the toolkit for a smc.Plant:

    law = smc.GrfSmc(C, eta=1.0, mu=0.0, delta=0.0, switching='boundary-layer', eps=0.01)

sigma = C x (5.9), C of shape (nu, nx) (a 1-D C for one input); eta the reaching gains (a
number or one per row of C); mu and delta the bounds ||Phi|| <= mu (matched) and
||Psi|| <= delta (mismatched) of (5.2)-(5.3), numbers or functions (t, x); switching one of
sign, unit-vector, boundary-layer, boundary-layer-elementwise, saturation, eps its width
and the reaching test ||sigma|| <= eps.)")
      .def(py::init([](const py::object& C, const py::object& eta, py::object mu, py::object delta,
                       const std::string& switching, double eps) {
             Eigen::MatrixXd c;
             const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(C);
             if (!a) throw cases::InputError("GrfSmc: C must be an array of numbers");
             if (a.ndim() == 1) {
               c = Eigen::Map<const Eigen::Matrix<double, 1, Eigen::Dynamic>>(a.data(), a.shape(0));
             } else if (a.ndim() == 2) {
               c = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
                   a.data(), a.shape(0), a.shape(1));
             } else {
               throw cases::InputError("GrfSmc: C must be 1-D (one input) or 2-D (nu, nx)");
             }
             return make_grf(c, eta, std::move(mu), std::move(delta), switching, eps);
           }),
           py::arg("C"), py::kw_only(), py::arg("eta") = 1.0, py::arg("mu") = 0.0, py::arg("delta") = 0.0,
           py::arg("switching") = "boundary-layer", py::arg("eps") = 0.01)
      .def_property_readonly("C", [](const PyGrfDef& d) { return d.C; })
      .def_property_readonly("eta", [](const PyGrfDef& d) { return d.eta; });
  m.def("simulate", &simulate, py::arg("plant"), py::arg("law"), py::arg("x0"), py::kw_only(), py::arg("T") = 10.0,
        py::arg("mode") = "continuous", py::arg("solver") = "dopri5", py::arg("Ts") = 0.01,
        py::arg("output_dt") = 1e-3, py::arg("rtol") = 1e-9, py::arg("atol") = 1e-12, py::arg("h") = 1e-4,
        R"(Simulate a smc.Plant under a smc.GrfSmc from x0 on [0, T] with the toolkit's engine:
mode 'continuous' or 'sampled' (zero-order hold at Ts), solver 'dopri5' (rtol, atol) or 'rk4'
(step h), output every output_dt. Returns a smc.Result as smc.run does: r.t, r['theta'],
r['u'], r['sigma'] (sigma1, ... for several inputs), r.metrics with reaching_time and its
bound ||sigma0||/eta (5.32); r.save(DIR) writes the run folder with figures. A Python error
in f, g, dxdt or a bound stops the run and is raised; Ctrl-C raises KeyboardInterrupt.)");
  py::class_<PyInterconnectedDef>(m, "Interconnected", R"(N subsystems of an interconnected plant, for a decentralised law:

    plant = smc.Interconnected([smc.Plant(f1, g1, states=['x11', 'x12'], inputs=['u1'], name='s1'),
                                smc.Plant(f2, g2, states=['x21', 'x22'], inputs=['u2'], name='s2')],
                               dxdt=None, name='pair')

Each subsystem's f_i(t, x_i), g_i(t, x_i) is the nominal model its law is designed on and
reads x_i only. dxdt(t, x, u) -> (sum n_i,), when given, is the true plant on the stacked
x = (x_1, ..., x_N) and u = (u_1, ..., u_N), with the interconnections the laws do not see;
without it the subsystems run side by side (each its own dxdt, or f_i + g_i u_i).)")
      .def(py::init(&make_interconnected), py::arg("subsystems"), py::kw_only(), py::arg("dxdt") = py::none(),
           py::arg("name") = "interconnected")
      .def_property_readonly("states", [](const PyInterconnectedDef& d) { return d.stacked.states; })
      .def_property_readonly("inputs", [](const PyInterconnectedDef& d) { return d.stacked.inputs; })
      .def("__repr__", [](const PyInterconnectedDef& d) {
        return fmt::format("<smc.Interconnected {}: {} subsystems, states {}, inputs {}>", d.stacked.name,
                           d.subsystems.size(), fmt::join(d.stacked.states, ", "), fmt::join(d.stacked.inputs, ", "));
      });
  py::class_<PyDecentralisedDef>(m, "Decentralised", R"(A decentralised law: one smc.GrfSmc per subsystem of a smc.Interconnected,

    law = smc.Decentralised([smc.GrfSmc(C1, eta=1.0, mu=mu1), smc.GrfSmc(C2, eta=1.0, mu=mu2)])

law i is the GRF SMC (5.27) on subsystem i's nominal model and is handed x_i only (as the
toolkit's decentralised laws of chapters 6-8): its bounds mu_i(t, x_i), delta_i(t, x_i) must
cover the interconnections' effect on subsystem i. The reaching test holds when every
||sigma_i|| <= eps_i; metrics reaching_bound is max_i ||sigma_i(0)|| / eta_i (5.32).)")
      .def(py::init([](std::vector<PyGrfDef> laws) {
             if (laws.empty()) throw cases::InputError("Decentralised: laws is empty");
             return PyDecentralisedDef{std::move(laws)};
           }),
           py::arg("laws"))
      .def("__len__", [](const PyDecentralisedDef& d) { return d.laws.size(); });
  m.def("simulate", &simulate_decentralised, py::arg("plant"), py::arg("law"), py::arg("x0"), py::kw_only(),
        py::arg("T") = 10.0, py::arg("mode") = "continuous", py::arg("solver") = "dopri5", py::arg("Ts") = 0.01,
        py::arg("output_dt") = 1e-3, py::arg("rtol") = 1e-9, py::arg("atol") = 1e-12, py::arg("h") = 1e-4,
        R"(Simulate a smc.Interconnected under a smc.Decentralised law, with the same options:
columns t, every state, every input, and sigma_<name> (sigma1_<name>, ... for several inputs)
of each subsystem.)");
}

}  // namespace smc::python
