// The simulation engine: continuous and sampled-data closed loops, recorded
// on a uniform output grid.
//
//  Continuous: the closed-loop right-hand side (controller inside) is
//    integrated by adaptive Dormand-Prince 5(4) with dense output
//    (Boost.Odeint), restarted at the given breakpoints.
//  Sampled-data: the controller samples the state at t_k = t0 + k Ts, its
//    output is held (zero-order hold) until t_{k+1}; the plant is integrated
//    between samples with the same solver, restarted at every sample.
//
// Grid points are interpolated from the solver's dense output: the solver's
// own steps are not the output grid (docs/conventions.md). After every
// accepted step the engine checks for a non-finite state and asks the loop
// whether it is still valid (domain, singular matrices); on a failure the
// first failing time is located by bisection on the dense output and the
// run stops there. The library prints nothing: progress goes to a callback.
//
// The engine itself (its three steppers, the dense outputs, the grid, the
// checks and the bisection) is compiled once, in src/sim/simulate.cpp, on a
// type-erased loop (LoopInterface, state std::vector<double>): each loop
// type adds only the thin LoopAdapter below. Instantiating the whole engine
// per loop type cost about 8 s of compile time per loop (38 % of
// cases/wmr_ch5.cpp, docs/build-time.md). The arithmetic is the same as on
// the loop's own State: Odeint's range algebra on a vector performs the same
// element operations in the same order as its array algebra.
#pragma once

#include <algorithm>
#include <concepts>
#include <cstddef>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "smc/sim/ad_jacobian.hpp"
#include "smc/sim/run_types.hpp"

namespace smc::sim {

/// A closed loop the engine can run. `State` is a std::array<double, N>.
template <class L>
concept ClosedLoop = requires(L& l, const L& cl, double t, const typename L::State& x,
                              typename L::State& dx, double* row) {
  { cl.columns() } -> std::convertible_to<std::vector<std::string>>;
  l.derivative(t, x, dx);                      // plant (+ controller in continuous mode)
  { l.sample(t, x) } -> std::same_as<LoopStatus>;  // sampled mode: compute and hold
  { l.check(t, x) } -> std::same_as<LoopStatus>;   // domain, singularities
  { l.reached(t, x) } -> std::convertible_to<bool>;  // the case's reaching test
  l.record(t, x, row);                          // one output row
};

/// A loop the stiff solver (Rosenbrock4) can run: its right-hand side is
/// templated on the scalar (the engine differentiates it, ad_jacobian.hpp),
/// or it gives the Jacobian d f/dx (row-major n x n) and d f/dt itself.
template <class L>
concept HasJacobian = requires(L& l, double t, const typename L::State& x, double* J, double* dfdt) {
  l.jacobian(t, x, J, dfdt);
};
template <class L>
concept StiffLoop = ClosedLoop<L> && (HasJacobian<L> || ScalarGenericLoop<L>);

/// d f/dx and d f/dt of a stiff loop: its own, or by autodiff.
template <class Loop>
  requires StiffLoop<Loop>
void loop_jacobian(const Loop& loop, double t, const typename Loop::State& x, double* J, double* dfdt) {
  if constexpr (HasJacobian<Loop>)
    loop.jacobian(t, x, J, dfdt);
  else
    ad_jacobian(loop, t, x, J, dfdt);
}

/// The engine's view of a closed loop: the operations of ClosedLoop on a
/// state held as std::vector<double> (simulate() wraps any ClosedLoop in a
/// LoopAdapter; a user may also implement it directly).
class LoopInterface {
 public:
  virtual ~LoopInterface() = default;
  virtual std::vector<std::string> columns() const = 0;
  virtual void derivative(double t, const std::vector<double>& x, std::vector<double>& dx) = 0;
  virtual LoopStatus sample(double t, const std::vector<double>& x) = 0;
  virtual LoopStatus check(double t, const std::vector<double>& x) = 0;
  virtual bool reached(double t, const std::vector<double>& x) = 0;
  virtual void record(double t, const std::vector<double>& x, double* row) = 0;
  /// Whether jacobian() is available (a StiffLoop: Rosenbrock4 can run it).
  virtual bool stiff() const = 0;
  /// d f/dx (row-major n x n) and d f/dt at (t, x).
  virtual void jacobian(double t, const std::vector<double>& x, double* J, double* dfdt) = 0;
  /// d f/dx in band storage (ad_jacobian_banded: band[r * (ml + mu + 1) + c - r + ml])
  /// and d f/dt, for a loop whose Jacobian is banded (SimConfig::jacobian_lower/upper).
  virtual void jacobian_banded(double t, const std::vector<double>& x, std::size_t ml, std::size_t mu, double* band,
                               double* dfdt) = 0;
};

/// Simulate a type-erased loop from x at cfg.t0 to cfg.T (src/sim/simulate.cpp).
SimResult simulate_erased(LoopInterface& loop, std::vector<double> x, const SimConfig& cfg);

/// A ClosedLoop seen through LoopInterface. A loop whose State is a
/// std::vector<double> gets the engine's vectors as they are; a fixed-size
/// one (std::array) gets copies in buffers of its own, sized once (no
/// allocation in a step).
template <ClosedLoop Loop>
class LoopAdapter final : public LoopInterface {
 public:
  using State = typename Loop::State;
  static constexpr bool same_state = std::is_same_v<State, std::vector<double>>;

  LoopAdapter(Loop& loop, const State& x0) : loop_(loop), a_(x0), b_(x0) {}

  std::vector<std::string> columns() const override { return loop_.columns(); }
  void derivative(double t, const std::vector<double>& x, std::vector<double>& dx) override {
    if constexpr (same_state) {
      loop_.derivative(t, x, dx);
    } else {
      loop_.derivative(t, in(x), b_);
      std::copy(b_.begin(), b_.end(), dx.begin());
    }
  }
  LoopStatus sample(double t, const std::vector<double>& x) override { return loop_.sample(t, in(x)); }
  LoopStatus check(double t, const std::vector<double>& x) override { return loop_.check(t, in(x)); }
  bool reached(double t, const std::vector<double>& x) override { return loop_.reached(t, in(x)); }
  void record(double t, const std::vector<double>& x, double* row) override { loop_.record(t, in(x), row); }
  bool stiff() const override { return StiffLoop<Loop>; }
  void jacobian(double t, const std::vector<double>& x, double* J, double* dfdt) override {
    if constexpr (StiffLoop<Loop>) loop_jacobian(loop_, t, in(x), J, dfdt);
    else (void)t, (void)x, (void)J, (void)dfdt;
  }
  void jacobian_banded(double t, const std::vector<double>& x, std::size_t ml, std::size_t mu, double* band,
                       double* dfdt) override {
    if constexpr (ScalarGenericLoop<Loop>) {
      ad_jacobian_banded(loop_, t, in(x), ml, mu, band, dfdt);
    } else if constexpr (StiffLoop<Loop>) {  // a loop's own dense Jacobian, its band taken
      const std::size_t n = x.size(), w = ml + mu + 1;
      std::vector<double> J(n * n);
      loop_jacobian(loop_, t, in(x), J.data(), dfdt);
      for (std::size_t r = 0; r < n; ++r)
        for (std::size_t k = 0; k < w; ++k) {
          const long c = static_cast<long>(r) + static_cast<long>(k) - static_cast<long>(ml);
          band[r * w + k] = c >= 0 && c < static_cast<long>(n) ? J[r * n + static_cast<std::size_t>(c)] : 0.0;
        }
    } else {
      (void)t, (void)x, (void)ml, (void)mu, (void)band, (void)dfdt;
    }
  }

 private:
  const State& in(const std::vector<double>& x) {
    if constexpr (same_state) {
      return x;
    } else {
      std::copy(x.begin(), x.end(), a_.begin());
      return a_;
    }
  }
  Loop& loop_;
  State a_, b_;
};

/// Simulate a closed loop from x at cfg.t0 to cfg.T (see the file comment).
template <ClosedLoop Loop>
SimResult simulate(Loop& loop, typename Loop::State x, const SimConfig& cfg) {
  LoopAdapter<Loop> adapter(loop, x);
  return simulate_erased(adapter, std::vector<double>(x.begin(), x.end()), cfg);
}

}  // namespace smc::sim
