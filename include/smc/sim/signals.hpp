// The signals of a loop declared once: each column of trajectory.csv as its
// name, unit, meaning and how it is computed from (t, x, u) and the loop's
// parts. The loop's Signals part (columns(), record()) and the column docs of
// metrics.json (cases::columns_of) are generated from the same list, so a
// column cannot be recorded without its unit and meaning, or documented and
// not recorded.
//
//   const sim::SignalList<Plant, Law> signals = {
//       {"t", "s", "time", [](const auto& r) { return r.t; }},
//       {"p", "m", "cart position p", [](const auto& r) { return r.x[0]; }},
//       {"sigma", "m/s", "sliding function (5.9)", [](const auto& r) { return r.law.ctl.sigma(r.state())(0); }},
//   };
//   using Loop = sim::FeedbackLoop<Plant, Law, sim::DeclaredSignals<Plant, Law>>;
//   loop.signals.list = &signals;
// Host only (std::function, std::string): recording is not the controller step.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace smc::sim {

/// What a signal is computed from at one output row.
template <class Plant, class Controller>
struct SignalRow {
  const Plant& plant;
  const Controller& law;
  double t;
  const double* x;  // the loop's state
  const double* u;  // what the plant receives at t (the held value in sampled mode)
  /// x as a fixed-size vector of N entries (the model's state, for sigma(x)).
  template <int N>
  Eigen::Matrix<double, N, 1> state() const {
    return Eigen::Map<const Eigen::Matrix<double, N, 1>>(x);
  }
};

template <class Plant, class Controller>
struct Signal {
  std::string name;     // the column, e.g. "theta"
  std::string unit;     // SI-style text, "1" dimensionless, "mixed" (spelled out in meaning)
  std::string meaning;  // e.g. "pendulum angle theta, 0 upright"
  std::function<double(const SignalRow<Plant, Controller>&)> value;
};

template <class Plant, class Controller>
using SignalList = std::vector<Signal<Plant, Controller>>;

/// The loop's Signals part from a declared list (which outlives the loop).
template <class Plant, class Controller>
struct DeclaredSignals {
  const SignalList<Plant, Controller>* list = nullptr;
  std::vector<std::string> columns() const {
    std::vector<std::string> c;
    for (const auto& s : *list) c.push_back(s.name);
    return c;
  }
  void record(const Plant& p, const Controller& c, double t, const double* x, const double* u, double* row) const {
    const SignalRow<Plant, Controller> r{p, c, t, x, u};
    std::size_t k = 0;
    for (const auto& s : *list) row[k++] = s.value(r);
  }
};

}  // namespace smc::sim
