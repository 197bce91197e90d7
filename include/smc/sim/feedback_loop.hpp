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
//   Plant       static nx, nu;
//               template <class S> void derivative(double t, const S* x, const S* u, S* dx) const;
//               optional: LoopStatus check(double t, const double* x) const   (its domain)
//   Controller  template <class S> LoopStatus control(double t, const S* x, S* u) const;
//               (Completed = valid; otherwise it also writes the u to apply)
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
#include <string>
#include <vector>

#include "smc/core/autodiff.hpp"
#include "smc/sim/ad_jacobian.hpp"
#include "smc/sim/simulate.hpp"

namespace smc::sim {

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
  static constexpr int nx = Plant::nx;
  static constexpr int nu = Plant::nu;
  using State = std::array<double, static_cast<std::size_t>(nx)>;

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
  void derivative(double t, const State& x, State& dx) const { rhs<double>(t, x.data(), dx.data()); }
  /// Sampled mode: the law at t_k from x(t_k), held until t_{k+1}.
  LoopStatus sample(double t, const State& x) {
    if constexpr (discrete)
      return controller.step(t, x.data(), u_held_.data());
    else
      return controller.control(t, x.data(), u_held_.data());
  }
  /// The plant's domain, the design's region, then (continuous mode) the
  /// law's own validity.
  LoopStatus check(double t, const State& x) const {
    if constexpr (PlantWithDomain<Plant>) {
      const LoopStatus st = plant.check(t, x.data());
      if (!st.ok()) return st;
    }
    if constexpr (ControllerWithDomain<Controller>) {
      const LoopStatus st = controller.check(t, x.data());
      if (!st.ok()) return st;
    }
    if constexpr (discrete) {
      return {};
    } else {
      if (sampled) return {};
      std::array<double, static_cast<std::size_t>(nu)> u{};
      return controller.control(t, x.data(), u.data());
    }
  }
  bool reached(double t, const State& x) const { return controller.reached(t, x.data()); }
  void record(double t, const State& x, double* row) const {
    std::array<double, static_cast<std::size_t>(nu)> u{};
    applied(t, x.data(), u.data());
    signals.record(plant, controller, t, x.data(), u.data(), row);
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
    for (int k = 0; k < nu; ++k) u[k] = S(u_held_[static_cast<std::size_t>(k)]);
  }
  const std::array<double, static_cast<std::size_t>(nu)>& held() const { return u_held_; }

 private:
  template <class S>
  void rhs(double t, const S* x, S* dx) const {
    S u[nu];
    applied(t, x, u);
    plant.derivative(t, x, u, dx);
  }
  std::array<double, static_cast<std::size_t>(nu)> u_held_{};
};

}  // namespace smc::sim
