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
//
// Two extensions for loops whose columns share work or repeat per subsystem:
// - a row context: `Context(plant, law, t, x, u)` is built once per output row
//   and handed to every signal as `r.ctx` (the robots' realisation of the
//   uncertainty, the platoon's aggregates over all vehicles), so what several
//   columns read is computed once;
// - SignalLayout: single signals and per-subsystem groups ("x{i}1", value of
//   (row, i)) expanded for a count known at run time (the platoon's recorded
//   vehicles); its docs keep the "{i}" patterns.
// Host only (std::function, std::string): recording is not the controller step.
#pragma once

#include <cstddef>
#include <functional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include <Eigen/Core>

namespace smc::sim {

/// No row context: the signals read (t, x, u) and the loop's parts only.
struct NoContext {};

/// What a signal is computed from at one output row.
template <class Plant, class Controller, class Context = NoContext>
struct SignalRow {
  const Plant& plant;
  const Controller& law;
  double t;
  const double* x;  // the loop's state
  const double* u;  // what the plant receives at t (the held value in sampled mode)
  const Context& ctx;  // built once per row from (plant, law, t, x, u)
  /// x as a fixed-size vector of N entries (the model's state, for sigma(x)).
  template <int N>
  Eigen::Matrix<double, N, 1> state() const {
    return Eigen::Map<const Eigen::Matrix<double, N, 1>>(x);
  }
};

template <class Plant, class Controller, class Context = NoContext>
struct Signal {
  std::string name;     // the column, e.g. "theta"
  std::string unit;     // SI-style text, "1" dimensionless, "mixed" (spelled out in meaning)
  std::string meaning;  // e.g. "pendulum angle theta, 0 upright"
  std::function<double(const SignalRow<Plant, Controller, Context>&)> value;
};

template <class Plant, class Controller, class Context = NoContext>
using SignalList = std::vector<Signal<Plant, Controller, Context>>;

/// A signal of subsystem i: "{i}" in name and meaning is i (1-based), the
/// value reads (row, i) with i 0-based.
template <class Plant, class Controller, class Context = NoContext>
struct SubsystemSignal {
  std::string name;     // e.g. "x{i}1"
  std::string unit;
  std::string meaning;  // e.g. "spacing error of vehicle {i}"
  std::function<double(const SignalRow<Plant, Controller, Context>&, std::size_t)> value;
};

/// A group of subsystem signals, repeated subsystem after subsystem:
/// x11 x12 x13 x21 x22 x23 ...
template <class Plant, class Controller, class Context = NoContext>
struct PerSubsystem {
  std::vector<SubsystemSignal<Plant, Controller, Context>> group;
};

/// `text` with every "{i}" replaced by `i`.
inline std::string with_index(std::string text, std::size_t i) {
  const std::string k = std::to_string(i);
  for (std::size_t p = text.find("{i}"); p != std::string::npos; p = text.find("{i}", p + k.size()))
    text.replace(p, 3, k);
  return text;
}

/// Columns in order: single signals and per-subsystem groups.
template <class Plant, class Controller, class Context = NoContext>
struct SignalLayout {
  using Part = std::variant<Signal<Plant, Controller, Context>, PerSubsystem<Plant, Controller, Context>>;
  std::vector<Part> parts;
  /// The list for `count` subsystems.
  SignalList<Plant, Controller, Context> expand(std::size_t count) const {
    SignalList<Plant, Controller, Context> l;
    for (const Part& p : parts) {
      if (const auto* s = std::get_if<0>(&p)) {
        l.push_back(*s);
        continue;
      }
      for (std::size_t i = 0; i < count; ++i)
        for (const auto& g : std::get<1>(p).group)
          l.push_back({with_index(g.name, i + 1), g.unit, with_index(g.meaning, i + 1),
                       [v = g.value, i](const SignalRow<Plant, Controller, Context>& r) { return v(r, i); }});
    }
    return l;
  }
  /// (name, unit, meaning) of each column, the groups' "{i}" patterns kept.
  template <class Doc>
  std::vector<Doc> docs() const {
    std::vector<Doc> d;
    for (const Part& p : parts) {
      if (const auto* s = std::get_if<0>(&p)) d.push_back({s->name, s->unit, s->meaning});
      else
        for (const auto& g : std::get<1>(p).group) d.push_back({g.name, g.unit, g.meaning});
    }
    return d;
  }
};

/// The loop's Signals part from a declared list (which outlives the loop).
/// With a Context, it is built as Context(plant, law, t, x, u) once per row.
template <class Plant, class Controller, class Context = NoContext>
struct DeclaredSignals {
  const SignalList<Plant, Controller, Context>* list = nullptr;
  std::vector<std::string> columns() const {
    if (list == nullptr) throw std::logic_error("sim::DeclaredSignals: the loop's signal list is not set");
    std::vector<std::string> c;
    for (const auto& s : *list) c.push_back(s.name);
    return c;
  }
  void record(const Plant& p, const Controller& c, double t, const double* x, const double* u, double* row) const {
    if constexpr (std::is_same_v<Context, NoContext>) {
      static constexpr NoContext none{};
      emit({p, c, t, x, u, none}, row);
    } else {
      const Context ctx(p, c, t, x, u);
      emit({p, c, t, x, u, ctx}, row);
    }
  }

 private:
  void emit(const SignalRow<Plant, Controller, Context>& r, double* row) const {
    std::size_t k = 0;
    for (const auto& s : *list) row[k++] = s.value(r);
  }
};

}  // namespace smc::sim
