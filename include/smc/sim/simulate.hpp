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

#include "smc/sim/rosenbrock4.hpp"

namespace smc::sim {

enum class Mode { Continuous, Sampled };
enum class Solver { Dopri5, Rk4Fixed, Rosenbrock4 };

enum class StopReason {
  Completed,
  LeftDomain,
  SingularControl,
  NonFinite,
  SolverFailure,  // step size collapsed, step limit, rejected steps
  Interrupted,    // cfg.stop_requested() said so (SIGINT/SIGTERM in `smc run`)
  TooLarge,       // refused before any work: the output would exceed cfg.max_output_bytes
};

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
  /// Polled after every accepted step and sample; true stops the run with
  /// StopReason::Interrupted, keeping what was recorded.
  std::function<bool()> stop_requested;
  /// Progress guards: a run stops with a named SolverFailure after this many
  /// solver steps, or when a step is shorter than min_step_fraction (T - t0)
  /// (a collapsed step size would otherwise never finish).
  long max_steps = 100'000'000;
  long max_samples = 10'000'000;  // sampled mode: controller samples (each restarts the solver)
  double min_step_fraction = 1e-13;
  /// Refuse (StopReason::TooLarge, before any work) when the estimated output
  /// (rows x columns, CSV text) exceeds this many bytes; 0: no limit.
  double max_output_bytes = 0.0;
};

/// What a run will produce, estimated before it starts.
struct RunPlan {
  double rows = 0;         // output grid points
  double columns = 0;
  double samples = 0;      // controller samples (sampled mode)
  double csv_bytes = 0;    // trajectory.csv: ~22 characters per value
  double memory_bytes = 0; // the recorded table in memory
};
/// Bytes of one value in trajectory.csv (15 significant digits, sign,
/// exponent, separator), used for the estimate.
inline constexpr double kCsvBytesPerValue = 22.0;

inline RunPlan plan_run(const SimConfig& cfg, std::size_t columns) {
  RunPlan p;
  p.rows = std::floor((cfg.T - cfg.t0) / cfg.output_dt + 1e-9) + 1.0;
  p.columns = static_cast<double>(columns);
  p.samples = cfg.mode == Mode::Sampled ? std::ceil((cfg.T - cfg.t0) / cfg.Ts - 1e-9) + 1.0 : 0.0;
  p.csv_bytes = p.rows * p.columns * kCsvBytesPerValue;
  p.memory_bytes = p.rows * p.columns * 8.0;
  return p;
}

struct SimResult {
  StopReason reason = StopReason::Completed;
  std::string message;             // empty when completed
  double stop_time = 0.0;          // time reached (failure time if failed)
  std::optional<double> reaching_time;
  std::vector<std::string> columns;
  std::vector<double> data;        // row-major, rows x columns.size()
  std::size_t rows = 0;
  long rhs_evaluations = 0;
  long jacobian_evaluations = 0;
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

/// A loop that also gives the Jacobian d f/dx (row-major n x n) and d f/dt,
/// for the stiff solver (Rosenbrock4).
template <class L>
concept StiffLoop = ClosedLoop<L> && requires(L& l, double t, const typename L::State& x, double* J, double* dfdt) {
  l.jacobian(t, x, J, dfdt);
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
  // Before any work: the output must be representable and within the limit,
  // and the sample count bounded (each sample restarts the solver).
  {
    const RunPlan plan = plan_run(cfg, ncol);
    char buf[400];
    if (!(plan.rows >= 1.0 && plan.rows < 1e15) ||
        (cfg.max_output_bytes > 0.0 && !(plan.csv_bytes <= cfg.max_output_bytes))) {
      std::snprintf(buf, sizeof buf,
                    "the output would be %.4g rows x %.0f columns = %.3g bytes of trajectory.csv "
                    "(%.3g bytes in memory); the limit is %.3g bytes",
                    plan.rows, plan.columns, plan.csv_bytes, plan.memory_bytes, cfg.max_output_bytes);
      res.reason = StopReason::TooLarge;
      res.message = buf;
      return res;
    }
    if (!(plan.samples <= static_cast<double>(cfg.max_samples))) {
      std::snprintf(buf, sizeof buf, "sampled mode would need %.4g controller samples, more than the limit of %ld",
                    plan.samples, cfg.max_samples);
      res.reason = StopReason::TooLarge;
      res.message = buf;
      return res;
    }
  }
  const long n_grid = static_cast<long>(std::floor((T - t0) / cfg.output_dt + 1e-9)) + 1;
  // (a hint only: a very long run grows the table as it goes)
  res.data.reserve(std::min<std::size_t>(static_cast<std::size_t>(n_grid) * ncol, std::size_t{1} << 24));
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
    char buf[400];
    if (st.reason == StopReason::LeftDomain || st.reason == StopReason::SingularControl)
      std::snprintf(buf, sizeof buf, "%s at t = %.6f s: %s (margin %.3g)", to_string(st.reason), t, st.what, st.margin);
    else
      std::snprintf(buf, sizeof buf, "%s at t = %.6f s: %s", to_string(st.reason), t, st.what);
    res.message = buf;
  };
  const double min_step = cfg.min_step_fraction * (T - t0);
  int tiny_steps = 0;  // consecutive steps shorter than min_step
  // Progress guards after a solver step from t_old to t_new: false (and the
  // run's failure recorded) when the step limit is hit, the step size has
  // collapsed, or a stop was requested.
  auto keep_going = [&](double t_old, double t_new) {
    if (res.steps > cfg.max_steps) {
      fail(LoopStatus{StopReason::SolverFailure, "more solver steps than the step limit (SimConfig::max_steps)", 0.0}, t_new);
      return false;
    }
    if (!(t_new > t_old)) {
      fail(LoopStatus{StopReason::SolverFailure, "the step no longer advances time (t + h == t)", 0.0}, t_old);
      return false;
    }
    tiny_steps = (t_new - t_old < min_step) ? tiny_steps + 1 : 0;
    if (tiny_steps >= 50) {
      fail(LoopStatus{StopReason::SolverFailure,
                      "the step size collapsed (50 steps shorter than 1e-13 of the run): the problem is stiff "
                      "or singular here (sim.solver = rosenbrock4 may help)",
                      0.0},
           t_new);
      return false;
    }
    if (cfg.stop_requested && cfg.stop_requested()) {
      fail(LoopStatus{StopReason::Interrupted, "stopped on request (signal)", 0.0}, t_new);
      return false;
    }
    return true;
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

  // One segment [t, b] with a dense-output stepper (Dopri5 or Rosenbrock4):
  // grid points from the dense output, checks after every accepted step,
  // bisection to the first failing time. Returns false when the run stops.
  auto dense_segment = [&](auto& stepper, auto system, auto to_s, auto from_s, double b,
                           auto in_segment) -> bool {
    auto sx = from_s(x);
    stepper.initialize(sx, t, std::min(dt_guess, b - t));
    auto si = sx;
    State xi = x, xc = x;
    auto state_at = [&](double tt, State& out) {
      stepper.calc_state(tt, si);
      to_s(si, out);
    };
    while (g < n_grid && in_segment(grid_t(g)) && grid_t(g) <= t + tiny) emit(grid_t(g++), x);
    while (stepper.current_time() < b - tiny) {
      std::pair<double, double> span;
      try {
        span = stepper.do_step(system);
      } catch (const std::exception&) {  // odeint: step size adjustment failed
        fail(LoopStatus{StopReason::SolverFailure, "the step size could not be adjusted", 0.0},
             stepper.current_time());
        return false;
      }
      ++res.steps;
      const double t_old = span.first;
      const double t_new = span.second;
      dt_guess = stepper.current_time_step();
      const double t_chk = std::min(t_new, b);
      if (t_new > b) state_at(b, xc);
      else to_s(stepper.current_state(), xc);
      if (LoopStatus s = status_of(t_chk, xc); !s.ok()) {
        double lo = t_old, hi = t_chk;
        for (int it = 0; it < 60 && hi - lo > 1e-12 * std::max(1.0, std::abs(hi)); ++it) {
          const double mid = 0.5 * (lo + hi);
          state_at(mid, xi);
          if (status_of(mid, xi).ok()) lo = mid;
          else hi = mid;
        }
        state_at(hi, xi);
        const LoopStatus sh = status_of(hi, xi);
        while (g < n_grid && grid_t(g) < hi && in_segment(grid_t(g))) {
          state_at(grid_t(g), xi);
          emit(grid_t(g++), xi);
        }
        fail(sh.ok() ? s : sh, hi);
        return false;
      }
      while (g < n_grid && in_segment(grid_t(g)) && grid_t(g) <= t_chk + tiny) {
        const double tg = grid_t(g++);
        state_at(std::min(tg, t_new), xi);
        emit(tg, xi);
      }
      if (cfg.progress) cfg.progress(t_chk);
      if (!keep_going(t_old, t_new)) {
        res.stop_time = t_chk;
        return false;
      }
    }
    state_at(b, x);
    t = b;
    return true;
  };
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
        if (!(tn > t)) {
          fail(LoopStatus{StopReason::SolverFailure, "the step no longer advances time (t + h == t): sim.h is too small", 0.0}, t);
          goto done;
        }
        rk4.do_step(rhs, x, t, tn - t);
        ++res.steps;
        const double t_old = t;
        t = tn;
        if (const LoopStatus s = status_of(t, x); !s.ok()) {
          fail(s, t);
          goto done;
        }
        while (g < n_grid && in_segment(grid_t(g)) && grid_t(g) <= t + tiny) emit(grid_t(g++), x);
        if (cfg.progress) cfg.progress(t);
        if (!keep_going(t_old, t)) goto done;
      }
      t = b;
    } else if (cfg.solver == Solver::Rosenbrock4) {
      if constexpr (StiffLoop<Loop>) {
        using UV = Eigen::VectorXd;
        using UM = Eigen::MatrixXd;
        const std::size_t n = x.size();
        std::vector<double> Jbuf(n * n), dfbuf(n);
        State a = x, da = x;
        // Autonomous form: time is state n, tau' = 1. Odeint's rosenbrock4
        // prints its d_i (time-derivative) coefficients to 4 digits, which costs
        // accuracy on non-autonomous problems; with tau in the state they drop out.
        const auto N1 = static_cast<Eigen::Index>(n) + 1;
        auto sys = [&](const UV& xs, UV& dx, double) {
          for (std::size_t k = 0; k < n; ++k) a[k] = xs[static_cast<Eigen::Index>(k)];
          rhs(a, da, xs[N1 - 1]);
          for (std::size_t k = 0; k < n; ++k) dx[static_cast<Eigen::Index>(k)] = da[k];
          dx[N1 - 1] = 1.0;
        };
        auto jac = [&](const UV& xs, UM& J, double, UV& dfdt) {
          for (std::size_t k = 0; k < n; ++k) a[k] = xs[static_cast<Eigen::Index>(k)];
          loop.jacobian(xs[N1 - 1], a, Jbuf.data(), dfbuf.data());
          ++res.jacobian_evaluations;
          J.setZero();
          dfdt.setZero();
          for (std::size_t r = 0; r < n; ++r) {
            J(static_cast<Eigen::Index>(r), N1 - 1) = dfbuf[r];  // d f / d tau
            for (std::size_t c = 0; c < n; ++c)
              J(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = Jbuf[r * n + c];
          }
        };
        auto to_s = [n](const UV& u, State& out) {
          for (std::size_t k = 0; k < n; ++k) out[k] = u[static_cast<Eigen::Index>(k)];
        };
        auto from_s = [n, &t](const State& in) {
          UV u(static_cast<Eigen::Index>(n) + 1);
          for (std::size_t k = 0; k < n; ++k) u[static_cast<Eigen::Index>(k)] = in[k];
          u[static_cast<Eigen::Index>(n)] = t;
          return u;
        };
        Rosenbrock4Dense stepper(cfg.atol, cfg.rtol);
        if (!dense_segment(stepper, std::make_pair(sys, jac), to_s, from_s, b, in_segment)) goto done;
      } else {
        fail(LoopStatus{StopReason::SolverFailure, "rosenbrock4 needs a loop with a jacobian()", 0.0}, t);
        goto done;
      }
    } else {
      auto stepper = ode::make_dense_output(cfg.atol, cfg.rtol, ode::runge_kutta_dopri5<State>());
      auto same = [](const State& a, State& out) { out = a; };
      auto copy = [](const State& a) { return a; };
      if (!dense_segment(stepper, rhs, same, copy, b, in_segment)) goto done;
    }
    if (!last && cfg.mode == Mode::Sampled) {
      const LoopStatus s = loop.sample(t, x);
      ++res.samples;
      if (!s.ok()) {
        fail(s, t);
        goto done;
      }
    }
    if (!last && cfg.stop_requested && cfg.stop_requested()) {
      fail(LoopStatus{StopReason::Interrupted, "stopped on request (signal)", 0.0}, t);
      goto done;
    }
  }
  res.stop_time = t;

done:
  res.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace smc::sim
