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
// own steps are not the output grid (spec/conventions.md). After every
// accepted step the engine checks for a non-finite state and asks the loop
// whether it is still valid (domain, singular matrices); on a failure the
// first failing time is located by bisection on the dense output and the
// run stops there. The library prints nothing: progress goes to a callback.
#pragma once

#include <array>
#include <chrono>
#include <cmath>
#include <concepts>
#include <cstdio>
#include <algorithm>
#include <functional>
#include <optional>
#include <stdexcept>
#include <utility>
#include <string>
#include <vector>

#include <boost/numeric/odeint.hpp>

namespace smc::sim {

enum class Mode { Continuous, Sampled };
enum class Solver { Dopri5, Rk4Fixed };

enum class StopReason { Completed, LeftDomain, SingularControl, NonFinite, SolverFailure };

const char* to_string(StopReason r);

/// What a closed loop reports about its state.
struct LoopStatus {
  StopReason reason = StopReason::Completed;  // Completed means: valid
  const char* what = "";                       // e.g. "(4.8) x_e > -c1 (1 + y_e^2)"
  double margin = 0.0;                         // signed margin of the condition
  bool ok() const { return reason == StopReason::Completed; }
};

struct SimConfig {
  Mode mode = Mode::Continuous;
  Solver solver = Solver::Dopri5;
  double t0 = 0.0;
  double T = 1.0;          // final time
  double Ts = 0.01;        // sampling period (sampled mode)
  double output_dt = 1e-3; // output grid spacing
  double rtol = 1e-9;
  double atol = 1e-12;
  double h = 1e-3;         // step of the fixed-step solver; first trial step of Dopri5
  std::vector<double> breakpoints;       // restart the solver here
  std::function<void(double)> progress;  // called with t after accepted steps
};

struct SimResult {
  StopReason reason = StopReason::Completed;
  std::string message;             // empty when completed
  double stop_time = 0.0;          // time reached (failure time if failed)
  std::optional<double> reaching_time;
  std::vector<std::string> columns;
  std::vector<double> data;        // row-major, rows x columns.size()
  std::size_t rows = 0;
  long rhs_evaluations = 0;
  long steps = 0;
  long samples = 0;
  double wall_seconds = 0.0;

  bool ok() const { return reason == StopReason::Completed; }
  double at(std::size_t row, std::size_t col) const { return data[row * columns.size() + col]; }
  /// Index of a named column; columns.size() if absent.
  std::size_t column(const std::string& name) const;
};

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

namespace detail {

template <class State>
bool all_finite(const State& x) {
  for (double v : x)
    if (!std::isfinite(v)) return false;
  return true;
}

}  // namespace detail

template <ClosedLoop Loop>
SimResult simulate(Loop& loop, typename Loop::State x, const SimConfig& cfg) {
  using State = typename Loop::State;
  namespace ode = boost::numeric::odeint;
  const auto wall0 = std::chrono::steady_clock::now();

  SimResult res;
  res.columns = loop.columns();
  const std::size_t ncol = res.columns.size();
  const double T = cfg.T;
  const double t0 = cfg.t0;
  const long n_grid = static_cast<long>(std::floor((T - t0) / cfg.output_dt + 1e-9)) + 1;
  res.data.reserve(static_cast<std::size_t>(n_grid) * ncol);
  const double tiny = 1e-9 * std::min(cfg.output_dt, cfg.mode == Mode::Sampled ? cfg.Ts : cfg.output_dt);

  long g = 0;  // next grid index
  // grid times t0 + i dt; when 1/dt is an integer N, as i/N (so 5770 ms prints as 5.77)
  const double per_unit = 1.0 / cfg.output_dt;
  const bool integral_rate = std::abs(per_unit - std::round(per_unit)) < 1e-9 * per_unit;
  auto grid_t = [&](long i) {
    const double di = static_cast<double>(i);
    return t0 + (integral_rate ? di / std::round(per_unit) : di * cfg.output_dt);
  };
  auto emit = [&](double t, const State& xs) {
    res.data.resize(res.data.size() + ncol);
    loop.record(t, xs, res.data.data() + res.rows * ncol);
    ++res.rows;
    if (!res.reaching_time && loop.reached(t, xs)) res.reaching_time = t;
  };
  auto fail = [&](const LoopStatus& st, double t) {
    res.reason = st.reason;
    res.stop_time = t;
    char buf[320];
    std::snprintf(buf, sizeof buf, "%s at t = %.6f s: %s (margin %.3g)", to_string(st.reason), t,
                  st.what, st.margin);
    res.message = buf;
  };

  auto rhs = [&](const State& xs, State& dx, double t) {
    ++res.rhs_evaluations;
    loop.derivative(t, xs, dx);
  };

  // Validity of a state: finite, and whatever the loop requires.
  auto status_of = [&](double t, const State& xs) {
    if (!detail::all_finite(xs)) return LoopStatus{StopReason::NonFinite, "non-finite state", 0.0};
    return loop.check(t, xs);
  };

  // Segment boundaries: sample times (sampled mode), breakpoints, T.
  std::vector<double> bounds;
  if (cfg.mode == Mode::Sampled) {
    const long nk = static_cast<long>(std::ceil((T - t0) / cfg.Ts - 1e-9));
    for (long k = 1; k <= nk; ++k) bounds.push_back(std::min(T, t0 + static_cast<double>(k) * cfg.Ts));
  }
  for (double b : cfg.breakpoints)
    if (b > t0 && b < T) bounds.push_back(b);
  bounds.push_back(T);
  std::sort(bounds.begin(), bounds.end());
  bounds.erase(std::unique(bounds.begin(), bounds.end(),
                           [&](double a, double b) { return std::abs(a - b) <= tiny; }),
               bounds.end());

  double t = t0;
  double dt_guess = cfg.h;
  // Checks at t0.
  if (cfg.mode == Mode::Sampled) {
    const LoopStatus s = loop.sample(t, x);
    ++res.samples;
    if (!s.ok()) {
      fail(s, t);
      goto done;
    }
  }
  if (const LoopStatus s = status_of(t, x); !s.ok()) {
    fail(s, t);
    goto done;
  }

  for (std::size_t seg = 0; seg < bounds.size(); ++seg) {
    const double b = bounds[seg];
    const bool last = seg + 1 == bounds.size();
    // grid points in [t, b) belong to this segment; the last also takes b.
    auto in_segment = [&](double tg) { return last ? tg <= b + tiny : tg < b - tiny; };

    if (cfg.solver == Solver::Rk4Fixed) {
      ode::runge_kutta4<State> rk4;
      while (g < n_grid && in_segment(grid_t(g)) && grid_t(g) <= t + tiny) emit(grid_t(g++), x);
      while (t < b - tiny) {
        const double h = std::min(cfg.h, b - t);
        // a fixed step may not cross a grid point: stop on it
        double tn = t + h;
        if (g < n_grid && grid_t(g) < tn - tiny && in_segment(grid_t(g))) tn = grid_t(g);
        rk4.do_step(rhs, x, t, tn - t);
        ++res.steps;
        t = tn;
        if (const LoopStatus s = status_of(t, x); !s.ok()) {
          fail(s, t);
          goto done;
        }
        while (g < n_grid && in_segment(grid_t(g)) && grid_t(g) <= t + tiny) emit(grid_t(g++), x);
        if (cfg.progress) cfg.progress(t);
      }
      t = b;
    } else {
      auto stepper = ode::make_dense_output(cfg.atol, cfg.rtol, ode::runge_kutta_dopri5<State>());
      stepper.initialize(x, t, std::min(dt_guess, b - t));
      State xi;
      // a grid point at the segment start
      while (g < n_grid && in_segment(grid_t(g)) && grid_t(g) <= t + tiny) emit(grid_t(g++), x);
      while (stepper.current_time() < b - tiny) {
        std::pair<double, double> span;
        try {
          span = stepper.do_step(rhs);
        } catch (const std::exception&) {  // odeint: step size adjustment failed
          fail(LoopStatus{StopReason::SolverFailure, "the step size could not be adjusted", 0.0},
               stepper.current_time());
          goto done;
        }
        ++res.steps;
        const double t_old = span.first;
        const double t_new = span.second;
        dt_guess = stepper.current_time_step();
        const State& xn = stepper.current_state();
        const double t_chk = std::min(t_new, b);
        State xc;
        if (t_new > b) stepper.calc_state(b, xc);
        else xc = xn;
        if (LoopStatus s = status_of(t_chk, xc); !s.ok()) {
          // locate the first failing time by bisection on the dense output
          double lo = t_old, hi = t_chk;
          for (int it = 0; it < 60 && hi - lo > 1e-12 * std::max(1.0, std::abs(hi)); ++it) {
            const double mid = 0.5 * (lo + hi);
            stepper.calc_state(mid, xi);
            if (status_of(mid, xi).ok()) lo = mid;
            else hi = mid;
          }
          stepper.calc_state(hi, xi);
          const LoopStatus sh = status_of(hi, xi);
          while (g < n_grid && grid_t(g) < hi && in_segment(grid_t(g))) {
            stepper.calc_state(grid_t(g), xi);
            emit(grid_t(g++), xi);
          }
          fail(sh.ok() ? s : sh, hi);
          goto done;
        }
        while (g < n_grid && in_segment(grid_t(g)) && grid_t(g) <= t_chk + tiny) {
          const double tg = grid_t(g++);
          stepper.calc_state(std::min(tg, t_new), xi);
          emit(tg, xi);
        }
        if (cfg.progress) cfg.progress(t_chk);
      }
      stepper.calc_state(b, x);
      t = b;
    }
    if (!last && cfg.mode == Mode::Sampled) {
      const LoopStatus s = loop.sample(t, x);
      ++res.samples;
      if (!s.ok()) {
        fail(s, t);
        goto done;
      }
    }
  }
  res.stop_time = t;

done:
  res.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace smc::sim
