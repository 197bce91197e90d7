// The generic closed loop: a plant (with its uncertainty realisation), a
// controller and the declared output signals, put together once here so that
// no case writes its own zero-order hold, status mapping or Jacobian.
//
//   continuous:  x' = f(t, x, k(t, x))
//   sampled:     u_k = k(t_k, x(t_k)) held on [t_k, t_k + Ts) (zero-order
//                hold), x' = f(t, x, u_k)
//
// The parts (all on raw arrays of the loop's sizes, so they stay free of the
// engine's State type):
//   Plant       static nx, nu; or nx = nu = kRuntimeSize with
//               std::size_t states() const, inputs() const (a platoon of N vehicles:
//               the State is then a std::vector sized once, the double path's
//               input buffer is sized on first use, so a step does not allocate);
//               template <class S> void derivative(double t, const S* x, const S* u, S* dx) const;
//               optional: LoopStatus check(double t, const double* x) const   (its domain)
//   Controller  template <class S> LoopStatus control(double t, const S* x, S* u) const;
//               (Completed = valid; otherwise it also writes the u to apply)
//               optional: static constexpr bool infallible = true  (the law has no
//               status of its own: continuous mode skips re-evaluating it in check)
//               bool reached(double t, const double* x) const             (the case's reaching test)
//               or, for a discrete law with memory (a PI's integrator), instead of control:
//               LoopStatus step(double t, const double* x, double* u)     (one sample; sampled mode only)
//               optional: LoopStatus check(double t, const double* x) const   (the region where the
//               design is valid, e.g. (4.8); checked in every mode, after the plant's domain)
//   Signals     std::vector<std::string> columns() const;
//               void record(const Plant&, const Controller&, double t, const double* x,
//                           const double* u, double* row) const;
//               u is what the plant receives at t: the held value in sampled mode.
//
// The loop is a ClosedLoop (simulate.hpp) for every mode and solver, and a
// ScalarGenericLoop (ad_jacobian.hpp: Rosenbrock4 by autodiff) whenever the
// plant and the controller accept the autodiff scalar.
#pragma once

#include <array>
#include <concepts>
#include <cstddef>
#include <string>
#include <type_traits>
#include <vector>

#include "smc/core/autodiff.hpp"
#include "smc/sim/ad_jacobian.hpp"
#include "smc/sim/simulate.hpp"

namespace smc::sim {

/// Plant::nx and Plant::nu of a plant whose size is set at run time.
inline constexpr int kRuntimeSize = -1;

template <class P, class S>
concept LoopPlantFor = requires(const P& p, double t, const S* x, const S* u, S* dx) {
  { P::nx } -> std::convertible_to<int>;
  { P::nu } -> std::convertible_to<int>;
  p.derivative(t, x, u, dx);
};
template <class C, class S>
concept LoopControllerFor = requires(const C& c, double t, const S* x, S* u, const double* xd) {
  { c.control(t, x, u) } -> std::same_as<LoopStatus>;
  { c.reached(t, xd) } -> std::convertible_to<bool>;
};
/// A discrete controller: one sample at a time, with its own memory.
template <class C>
concept DiscreteLoopController = requires(C& c, const C& cc, double t, const double* x, double* u) {
  { c.step(t, x, u) } -> std::same_as<LoopStatus>;
  { cc.reached(t, x) } -> std::convertible_to<bool>;
};
template <class P>
concept PlantWithDomain = requires(const P& p, double t, const double* x) {
  { p.check(t, x) } -> std::same_as<LoopStatus>;
};
template <class C>
concept ControllerWithDomain = requires(const C& c, double t, const double* x) {
  { c.check(t, x) } -> std::same_as<LoopStatus>;
};
template <class C>
concept InfallibleController = requires { requires C::infallible; };
template <class P>
concept RuntimeSizedPlant = P::nx == kRuntimeSize && requires(const P& p) {
  { p.states() } -> std::convertible_to<std::size_t>;
  { p.inputs() } -> std::convertible_to<std::size_t>;
};
template <class O, class P, class C>
concept LoopSignals = requires(const O& o, const P& p, const C& c, double t, const double* x, const double* u,
                               double* row) {
  { o.columns() } -> std::convertible_to<std::vector<std::string>>;
  o.record(p, c, t, x, u, row);
};

template <class Plant, class Controller, class Signals>
  requires LoopPlantFor<Plant, double> &&
           (LoopControllerFor<Controller, double> || DiscreteLoopController<Controller>) &&
           LoopSignals<Signals, Plant, Controller>
class FeedbackLoop {
 public:
  static constexpr bool discrete = DiscreteLoopController<Controller>;
  static constexpr bool runtime_size = RuntimeSizedPlant<Plant>;
  static constexpr int nx = Plant::nx;
  static constexpr int nu = Plant::nu;
  template <class S>
  using Buffer = std::conditional_t<runtime_size, std::vector<S>, std::array<S, static_cast<std::size_t>(runtime_size ? 1 : nu)>>;
  using State = std::conditional_t<runtime_size, std::vector<double>,
                                   std::array<double, static_cast<std::size_t>(runtime_size ? 1 : nx)>>;

  Plant plant{};
  Controller controller{};
  Signals signals{};
  bool sampled = discrete;  // sim.mode = sampled: u held between samples (zero-order hold)

  /// The closed-loop right-hand side on any scalar the parts accept (a
  /// discrete law only holds: then the plant alone must accept it).
  template <class S>
    requires LoopPlantFor<Plant, S> && (discrete || LoopControllerFor<Controller, S>)
  void closed_loop(double t, const S* x, S* dx) const {
    rhs<S>(t, x, dx);
  }

  std::vector<std::string> columns() const { return signals.columns(); }
  /// The number of states and inputs.
  std::size_t states() const {
    if constexpr (runtime_size) return plant.states();
    else return static_cast<std::size_t>(nx);
  }
  std::size_t inputs() const {
    if constexpr (runtime_size) return plant.inputs();
    else return static_cast<std::size_t>(nu);
  }
  void derivative(double t, const State& x, State& dx) const {
    if constexpr (runtime_size)
      if (dx.size() != x.size()) dx.resize(x.size());
    rhs<double>(t, x.data(), dx.data());
  }
  /// Sampled mode: the law at t_k from x(t_k), held until t_{k+1}.
  LoopStatus sample(double t, const State& x) {
    sized(u_held_);
    if constexpr (discrete)
      return controller.step(t, x.data(), u_held_.data());
    else
      return controller.control(t, x.data(), u_held_.data());
  }
  /// The plant's domain, the design's region, then (continuous mode) the
  /// law's own validity.
  LoopStatus check(double t, const State& x) const {
    LoopStatus all;  // valid, with the smallest domain margin the parts report
    if constexpr (PlantWithDomain<Plant>) {
      all = worst_of(all, plant.check(t, x.data()));
      if (!all.ok()) return all;
    }
    if constexpr (ControllerWithDomain<Controller>) {
      all = worst_of(all, controller.check(t, x.data()));
      if (!all.ok()) return all;
    }
    if constexpr (discrete || InfallibleController<Controller>) {
      return all;
    } else {
      if (sampled) return all;
      return worst_of(all, controller.control(t, x.data(), sized(u_work_).data()));
    }
  }
  bool reached(double t, const State& x) const { return controller.reached(t, x.data()); }
  void record(double t, const State& x, double* row) const {
    double* u = sized(u_work_).data();
    applied(t, x.data(), u);
    signals.record(plant, controller, t, x.data(), u, row);
  }
  /// The control the plant receives at (t, x).
  template <class S>
  void applied(double t, const S* x, S* u) const {
    if constexpr (!discrete) {
      if (!sampled) {
        (void)controller.control(t, x, u);
        return;
      }
    } else {
      (void)t;  // a discrete law only holds
      (void)x;
    }
    const std::size_t m = inputs();
    for (std::size_t k = 0; k < m; ++k) u[k] = k < u_held_.size() ? S(u_held_[k]) : S(0.0);
  }

 private:
  template <class S>
  void rhs(double t, const S* x, S* dx) const {
    if constexpr (std::is_same_v<S, double>) {
      double* u = sized(u_work_).data();  // no allocation once sized
      applied(t, x, u);
      plant.derivative(t, x, u, dx);
    } else {
      Buffer<S> u{};  // the Jacobian's path (once per Rosenbrock step)
      if constexpr (runtime_size) u.assign(inputs(), S(0.0));
      applied(t, x, u.data());
      plant.derivative(t, x, u.data(), dx);
    }
  }
  /// A buffer of inputs() values: a runtime-sized one is sized on first use.
  template <class B>
  B& sized(B& b) const {
    if constexpr (runtime_size)
      if (b.size() != inputs()) b.assign(inputs(), 0.0);
    return b;
  }
  Buffer<double> u_held_{};
  mutable Buffer<double> u_work_{};  // the double path's input (rhs, record, check)
};

}  // namespace smc::sim
