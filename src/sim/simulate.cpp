// The simulation engine (simulate.hpp), compiled once for every loop: Run
// drives a LoopInterface (a LoopAdapter around the loop's own type) with
// the state as std::vector<double>.
#include "smc/sim/simulate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>
#include <vector>

// Only the steppers the engine uses: <boost/numeric/odeint.hpp> would also
// parse uBLAS, Bulirsch-Stoer, Adams and Boost.Math.
#include <boost/numeric/odeint/stepper/controlled_runge_kutta.hpp>
#include <boost/numeric/odeint/stepper/dense_output_runge_kutta.hpp>
#include <boost/numeric/odeint/stepper/generation/generation_dense_output_runge_kutta.hpp>
#include <boost/numeric/odeint/stepper/generation/generation_runge_kutta_dopri5.hpp>
#include <boost/numeric/odeint/stepper/generation/make_dense_output.hpp>
#include <boost/numeric/odeint/stepper/runge_kutta4.hpp>
#include <boost/numeric/odeint/stepper/runge_kutta_dopri5.hpp>
#include <boost/numeric/odeint/util/odeint_error.hpp>

#include "smc/sim/rosenbrock4.hpp"

namespace smc::sim {

const char* to_string(StopReason r) {
  switch (r) {
    case StopReason::Completed: return "completed";
    case StopReason::LeftDomain: return "left the domain";
    case StopReason::SingularControl: return "singular control matrix";
    case StopReason::NonFinite: return "non-finite state";
    case StopReason::SolverFailure: return "solver failure";
    case StopReason::Interrupted: return "interrupted";
    case StopReason::TooLarge: return "refused: output too large";
  }
  return "unknown";
}

std::size_t SimResult::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return i;
  return columns.size();
}


namespace detail {

using State = std::vector<double>;

bool all_finite(const State& x) {
  for (double v : x)
    if (!std::isfinite(v)) return false;
  return true;
}

/// The observer: the uniform output grid t0 + i dt (as i/N when 1/dt is an
/// integer N, so 5770 ms prints as 5.77), recorded from the loop.
class GridRecorder {
 public:
  GridRecorder(LoopInterface& loop, SimResult& res, const SimConfig& cfg)
      : loop_(loop), res_(res), t0_(cfg.t0), dt_(cfg.output_dt), ncol_(res.columns.size()) {
    n_ = static_cast<long>(std::floor((cfg.T - cfg.t0) / cfg.output_dt + 1e-9)) + 1;
    // (a hint only: a very long run grows the table as it goes)
    res_.data.reserve(std::min<std::size_t>(static_cast<std::size_t>(n_) * ncol_, std::size_t{1} << 24));
    per_unit_ = 1.0 / dt_;
    integral_rate_ = std::abs(per_unit_ - std::round(per_unit_)) < 1e-9 * per_unit_;
  }
  bool more() const { return g_ < n_; }
  double next() const { return time(g_); }
  /// Record the next grid point with state x (the caller has it at next()).
  void emit(const State& x) {
    const double t = time(g_++);
    res_.data.resize(res_.data.size() + ncol_);
    loop_.record(t, x, res_.data.data() + res_.rows * ncol_);
    ++res_.rows;
    if (!res_.reaching_time && loop_.reached(t, x)) res_.reaching_time = t;
  }

 private:
  double time(long i) const {
    const double di = static_cast<double>(i);
    return t0_ + (integral_rate_ ? di / std::round(per_unit_) : di * dt_);
  }
  LoopInterface& loop_;
  SimResult& res_;
  double t0_, dt_;
  std::size_t ncol_;
  long n_ = 0, g_ = 0;
  double per_unit_ = 1.0;
  bool integral_rate_ = false;
};

/// One run of the engine: segments between sample times and breakpoints,
/// each integrated by one of the steppers (RK4 fixed, Dopri5 or Rosenbrock4
/// with dense output), the grid recorded from it, the loop's checks and the
/// progress guards after every step. Every method that can end the run
/// returns false after recording why (fail()).
class Run {
 public:
  Run(LoopInterface& loop, State x, const SimConfig& cfg) : loop_(loop), x_(std::move(x)), cfg_(cfg) {
    res_.columns = loop_.columns();
    tiny_ = 1e-9 * std::min(cfg.output_dt, cfg.mode == Mode::Sampled ? cfg.Ts : cfg.output_dt);
    min_step_ = cfg.min_step_fraction * (cfg.T - cfg.t0);
    // the case's own time scale: the finest of its output interval, its
    // sample time (sampled mode) and its step sim.h (the first trial step of
    // the adaptive solvers), not the output grid alone: a coarse grid (one
    // row at T) must not shrink the budget of a long run
    double scale = std::min(cfg.output_dt, cfg.h);
    if (cfg.mode == Mode::Sampled) scale = std::min(scale, cfg.Ts);
    intervals_ = scale > 0.0 ? (cfg.T - cfg.t0) / scale : 0.0;
    step_budget_ = std::min(static_cast<double>(cfg.max_steps),
                            std::max(cfg.min_step_budget, cfg.steps_per_interval * intervals_));
  }

  SimResult run() {
    const auto wall0 = std::chrono::steady_clock::now();
    if (refused()) return std::move(res_);
    GridRecorder grid(loop_, res_, cfg_);
    grid_ = &grid;
    t_ = cfg_.t0;
    window_t_ = cfg_.t0;
    dt_guess_ = cfg_.h;
    if (start()) {
      const std::vector<Bound> bounds = segment_bounds();
      bool going = true;
      for (std::size_t k = 0; going && k < bounds.size(); ++k) {
        const bool last = k + 1 == bounds.size();
        going = segment(bounds[k].t, last) && (last || after_segment(bounds[k].sample));
      }
      if (going) res_.stop_time = t_;
    }
    grid_ = nullptr;
    res_.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    return std::move(res_);
  }

 private:
  // ---- before any work: the output must be representable and within the
  // limit, and the sample count bounded (each sample restarts the solver)
  bool refused() {
    const RunPlan plan = plan_run(cfg_, res_.columns.size());
    char buf[400];
    if (!(plan.rows >= 1.0 && plan.rows < 1e15) ||
        (cfg_.max_output_bytes > 0.0 && !(plan.csv_bytes <= cfg_.max_output_bytes))) {
      std::snprintf(buf, sizeof buf,
                    "the output would be %.4g rows x %.0f columns = %.3g bytes of trajectory.csv "
                    "(%.3g bytes in memory); the limit is %.3g bytes",
                    plan.rows, plan.columns, plan.csv_bytes, plan.memory_bytes, cfg_.max_output_bytes);
    } else if (!(plan.samples <= static_cast<double>(cfg_.max_samples))) {
      std::snprintf(buf, sizeof buf, "sampled mode would need %.4g controller samples, more than the limit of %ld",
                    plan.samples, cfg_.max_samples);
    } else {
      return false;
    }
    res_.reason = StopReason::TooLarge;
    res_.message = buf;
    return true;
  }

  /// The end of a segment, and whether the controller samples there.
  struct Bound {
    double t;
    bool sample;
  };
  /// Sample times (sampled mode), breakpoints and T, sorted, merged within
  /// tiny. Only a sample time is a sample: a breakpoint restarts the solver
  /// and leaves the held input alone (the law runs at t0 + k Ts, as on its
  /// processor: a law with memory, a PI or a super-twisting integrator,
  /// advances by Ts at every sample).
  std::vector<Bound> segment_bounds() const {
    const double T = cfg_.T, t0 = cfg_.t0;
    std::vector<Bound> b;
    if (cfg_.mode == Mode::Sampled) {
      const long nk = static_cast<long>(std::ceil((T - t0) / cfg_.Ts - 1e-9));
      for (long k = 1; k <= nk; ++k) b.push_back({std::min(T, t0 + static_cast<double>(k) * cfg_.Ts), true});
    }
    for (double p : cfg_.breakpoints)
      if (p > t0 && p < T) b.push_back({p, false});
    b.push_back({T, false});
    std::sort(b.begin(), b.end(), [](const Bound& x, const Bound& y) { return x.t < y.t; });
    std::vector<Bound> merged;
    for (const Bound& x : b) {
      if (!merged.empty() && std::abs(x.t - merged.back().t) <= tiny_) {
        merged.back().sample = merged.back().sample || x.sample;  // a breakpoint on a sample time samples
        continue;
      }
      merged.push_back(x);
    }
    return merged;
  }

  void fail(const LoopStatus& st, double t) {
    res_.reason = st.reason;
    res_.stop_time = t;
    char buf[1000];
    if (st.reason == StopReason::LeftDomain || st.reason == StopReason::SingularControl)
      std::snprintf(buf, sizeof buf, "%s at t = %.6f %s: %s (margin %.3g)", to_string(st.reason), t, cfg_.time_unit,
                    st.what, st.margin);
    else
      std::snprintf(buf, sizeof buf, "%s at t = %.6f %s: %s", to_string(st.reason), t, cfg_.time_unit, st.what);
    res_.message = buf;
  }

  /// Valid state: finite, and whatever the loop requires.
  LoopStatus status_of(double t, const State& xs) {
    if (!all_finite(xs)) return LoopStatus{StopReason::NonFinite, "non-finite state", 0.0};
    const LoopStatus s = loop_.check(t, xs);
    if (s.ok()) res_.min_domain_margin = std::fmin(res_.min_domain_margin, s.domain_margin);
    return s;
  }

  void rhs(const State& xs, State& dx, double t) {
    ++res_.rhs_evaluations;
    loop_.derivative(t, xs, dx);
  }

  /// The controller's first sample and the checks at t0.
  bool start() {
    if (cfg_.mode == Mode::Sampled && !sample()) return false;
    if (const LoopStatus s = status_of(t_, x_); !s.ok()) {
      fail(s, t_);
      return false;
    }
    return true;
  }
  bool sample() {
    const LoopStatus s = loop_.sample(t_, x_);
    ++res_.samples;
    if (!s.ok()) fail(s, t_);
    return s.ok();
  }
  /// Between segments: the next sample, and a requested stop.
  bool after_segment(bool sample_here) {
    if (cfg_.mode == Mode::Sampled && sample_here && !sample()) return false;
    if (cfg_.stop_requested && cfg_.stop_requested()) {
      fail(LoopStatus{StopReason::Interrupted, "stopped on request (signal)", 0.0}, t_);
      return false;
    }
    return true;
  }

  /// Progress guards after a solver step from t_old to t_new: the step
  /// limit, a step that no longer advances time, a collapsed step size, and
  /// a requested stop.
  bool keep_going(double t_old, double t_new) {
    if (res_.steps > cfg_.max_steps) {
      fail(LoopStatus{StopReason::SolverFailure, "more solver steps than the step limit (SimConfig::max_steps)", 0.0}, t_new);
      return false;
    }
    if (cfg_.solver != Solver::Rk4Fixed && !within_step_budget(t_new)) return false;
    if (!(t_new > t_old)) {
      fail(LoopStatus{StopReason::SolverFailure, "the step no longer advances time (t + h == t)", 0.0}, t_old);
      return false;
    }
    tiny_steps_ = (t_new - t_old < min_step_) ? tiny_steps_ + 1 : 0;
    if (tiny_steps_ >= 50) {
      fail(LoopStatus{StopReason::SolverFailure,
                      "the step size collapsed (50 steps shorter than 1e-13 of the run): the problem is stiff "
                      "or singular here (a stiff solver may help: sim.solver = rosenbrock4, where the case offers it)",
                      0.0},
           t_new);
      return false;
    }
    if (cfg_.stop_requested && cfg_.stop_requested()) {
      fail(LoopStatus{StopReason::Interrupted, "stopped on request (signal)", 0.0}, t_new);
      return false;
    }
    return true;
  }

  /// The adaptive solvers' step budget (SimConfig::steps_per_interval): a
  /// run whose steps are far shorter than the case's own time scale (an
  /// absurd parameter, an ideal switching law chattering in continuous mode)
  /// ends with a verdict within bounded work instead of crawling to T.
  bool within_step_budget(double t) {
    const double steps = static_cast<double>(res_.steps);
    const double span = cfg_.T - cfg_.t0;
    // the projection to T at the mean step since the start, and at the rate
    // of the last 1000-step windows (a step size that collapsed after a long
    // easy start: 20 windows in a row projected past the budget)
    const double done = t - cfg_.t0;
    const double mean_projection = done > 0.0 ? steps * span / done : INFINITY;
    double window_projection = 0.0;
    if (res_.steps % 1000 == 0) {
      const double advanced = t - window_t_;
      window_projection = advanced > 0.0 ? steps + 1000.0 * (cfg_.T - t) / advanced : INFINITY;
      const bool slow = window_projection > 10.0 * step_budget_;
      if (slow && slow_windows_ == 0) slow_start_t_ = window_t_;
      slow_windows_ = slow ? slow_windows_ + 1 : 0;
      window_t_ = t;
    }
    const bool spent = steps > step_budget_;
    const bool slow_start = res_.steps >= 20'000 && res_.steps % 1000 == 0 && mean_projection > 10.0 * step_budget_;
    const bool slowed_down = slow_windows_ >= 20;
    if (!spent && !slow_start && !slowed_down) return true;
    const double projected = slow_start || spent ? mean_projection : window_projection;
    const double h = slow_start || spent ? done / steps : (t - window_start_of_slow(t)) / 20'000.0;
    std::snprintf(no_progress_, sizeof no_progress_,
                  "no progress: %ld steps reached t = %.4g %s, %s %.3g %s; reaching T = %.4g %s would take "
                  "about %.3g steps, over the budget of %.3g (%.0f per step of the case's time scale, the finest of "
                  "sim.output_dt, sim.Ts and sim.h; smc run "
                  "--steps-per-interval, SimConfig::steps_per_interval). The dynamics here are far faster than the "
                  "case's time scale: look for an absurd parameter, or run a chattering law sampled (sim.mode = "
                  "sampled)",
                  res_.steps, t, cfg_.time_unit, slow_start || spent ? "a mean step of" : "lately a step of", h,
                  cfg_.time_unit, cfg_.T, cfg_.time_unit, projected, step_budget_, cfg_.steps_per_interval);
    fail(LoopStatus{StopReason::SolverFailure, no_progress_, 0.0}, t);
    return false;
  }
  /// Where the last 20 slow windows began (their mean step is reported).
  double window_start_of_slow(double t) const { return slow_start_t_ < t ? slow_start_t_ : cfg_.t0; }

  /// Grid points in [t, b) belong to a segment; the last also takes b.
  bool in_segment(double tg, double b, bool last) const { return last ? tg <= b + tiny_ : tg < b - tiny_; }

  bool segment(double b, bool last) {
    switch (cfg_.solver) {
      case Solver::Rk4Fixed: return rk4_segment(b, last);
      case Solver::Rosenbrock4: return rosenbrock_segment(b, last);
      case Solver::Dopri5: break;
    }
    namespace ode = boost::numeric::odeint;
    auto stepper = ode::make_dense_output(cfg_.atol, cfg_.rtol, ode::runge_kutta_dopri5<State>());
    auto same = [](const State& a, State& out) { out = a; };
    auto copy = [](const State& a) { return a; };
    auto system = [this](const State& xs, State& dx, double t) { rhs(xs, dx, t); };
    return dense_segment(stepper, system, same, copy, b, last);
  }

  /// RK4 with the fixed step h; a step never crosses a grid point. A domain
  /// exit or singularity inside a step is located by bisection on the cubic
  /// Hermite interpolant of the step (its error O(h^4) is below RK4's global
  /// O(h^4)); before, the failure was reported at the end of the step.
  bool rk4_segment(double b, bool last) {
    boost::numeric::odeint::runge_kutta4<State> rk4;
    auto system = [this](const State& xs, State& dx, double t) { rhs(xs, dx, t); };
    State x_prev = x_;  // sized once: copying into it does not allocate
    while (grid_->more() && in_segment(grid_->next(), b, last) && grid_->next() <= t_ + tiny_) grid_->emit(x_);
    while (t_ < b - tiny_) {
      const double h = std::min(cfg_.h, b - t_);
      double tn = t_ + h;
      if (grid_->more() && grid_->next() < tn - tiny_ && in_segment(grid_->next(), b, last)) tn = grid_->next();
      if (!(tn > t_)) {
        fail(LoopStatus{StopReason::SolverFailure, "the step no longer advances time (t + h == t): sim.h is too small", 0.0}, t_);
        return false;
      }
      x_prev = x_;
      rk4.do_step(system, x_, t_, tn - t_);
      ++res_.steps;
      const double t_old = t_;
      t_ = tn;
      if (const LoopStatus s = status_of(t_, x_); !s.ok()) {
        State f0 = x_, f1 = x_, xi = x_;
        rhs(x_prev, f0, t_old);
        rhs(x_, f1, t_);
        const double hh = t_ - t_old;
        auto state_at = [&](double tt, State& out) {  // cubic Hermite on [t_old, t_]
          const double u = (tt - t_old) / hh, u2 = u * u, u3 = u2 * u;
          const double h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2, h11 = u3 - u2;
          for (std::size_t k = 0; k < out.size(); ++k)
            out[k] = h00 * x_prev[k] + h10 * hh * f0[k] + h01 * x_[k] + h11 * hh * f1[k];
        };
        locate_failure(state_at, xi, s, t_old, t_, b, last);
        return false;
      }
      while (grid_->more() && in_segment(grid_->next(), b, last) && grid_->next() <= t_ + tiny_) grid_->emit(x_);
      if (cfg_.progress) cfg_.progress(t_);
      if (!keep_going(t_old, t_)) return false;
    }
    t_ = b;
    return true;
  }

  /// Rosenbrock4 in autonomous form: time is state n, tau' = 1. Odeint's
  /// rosenbrock4 prints its d_i (time-derivative) coefficients to 4 digits,
  /// which costs accuracy on non-autonomous problems; with tau in the state
  /// they drop out. The loop gives the Jacobian (StiffLoop).
  bool rosenbrock_segment(double b, bool last) {
    if (loop_.stiff()) {
      using UV = Eigen::VectorXd;
      using UM = Eigen::MatrixXd;
      const std::size_t n = x_.size();
      const bool banded = cfg_.jacobian_lower >= 0 && cfg_.jacobian_upper >= 0;
      std::vector<double> Jbuf(banded ? 0 : n * n), dfbuf(n);  // the dense Jacobian only when dense
      State a = x_, da = x_;
      const auto N1 = static_cast<Eigen::Index>(n) + 1;
      auto sys = [&](const UV& xs, UV& dx, double) {
        for (std::size_t k = 0; k < n; ++k) a[k] = xs[static_cast<Eigen::Index>(k)];
        rhs(a, da, xs[N1 - 1]);
        for (std::size_t k = 0; k < n; ++k) dx[static_cast<Eigen::Index>(k)] = da[k];
        dx[N1 - 1] = 1.0;
      };
      auto jac = [&](const UV& xs, UM& J, double, UV& dfdt) {
        for (std::size_t k = 0; k < n; ++k) a[k] = xs[static_cast<Eigen::Index>(k)];
        loop_.jacobian(xs[N1 - 1], a, Jbuf.data(), dfbuf.data());
        ++res_.jacobian_evaluations;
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
      auto from_s = [n, this](const State& in) {
        UV u(static_cast<Eigen::Index>(n) + 1);
        for (std::size_t k = 0; k < n; ++k) u[static_cast<Eigen::Index>(k)] = in[k];
        u[static_cast<Eigen::Index>(n)] = t_;
        return u;
      };
      if (banded) return banded_rosenbrock_segment(sys, to_s, from_s, b, last);
      Rosenbrock4Dense stepper(cfg_.atol, cfg_.rtol);
      return dense_segment(stepper, std::make_pair(sys, jac), to_s, from_s, b, last);
    } else {
      fail(LoopStatus{StopReason::SolverFailure, "rosenbrock4 needs a loop with a scalar-templated closed_loop() or a jacobian()", 0.0}, t_);
      return false;
    }
  }

  /// Rosenbrock4 on a banded closed loop (SimConfig::jacobian_lower/upper):
  /// the Jacobian in band storage by grouped autodiff, d f/dt as the time
  /// column of the autonomous form, LAPACK's banded LU (sim/rosenbrock4.hpp).
  template <class Sys, class ToS, class FromS>
  bool banded_rosenbrock_segment(Sys& sys, ToS& to_s, FromS& from_s, double b, bool last) {
    const std::size_t n = x_.size();
    BandedJacobian J0;
    J0.n = n;
    J0.ml = static_cast<std::size_t>(std::min<long>(cfg_.jacobian_lower, static_cast<long>(n) - 1));
    J0.mu = static_cast<std::size_t>(std::min<long>(cfg_.jacobian_upper, static_cast<long>(n) - 1));
    J0.band.resize(n * (J0.ml + J0.mu + 1));
    J0.dfdt.resize(n);
    const auto N1 = static_cast<Eigen::Index>(n) + 1;
    State a = x_;
    auto jac = [&](const Eigen::VectorXd& xs, BandedJacobian& J, double, Eigen::VectorXd& dfdt) {
      for (std::size_t k = 0; k < n; ++k) a[k] = xs[static_cast<Eigen::Index>(k)];
      loop_.jacobian_banded(xs[N1 - 1], a, J.ml, J.mu, J.band.data(), J.dfdt.data());
      ++res_.jacobian_evaluations;
      dfdt.setZero();  // the autonomous form: d f/d tau is the time column of J
    };
    res_.jacobian_lower = static_cast<long>(J0.ml);  // the run says which solve it took
    res_.jacobian_upper = static_cast<long>(J0.mu);
    Rosenbrock4Banded stepper(cfg_.atol, cfg_.rtol, std::move(J0));
    return dense_segment(stepper, std::make_pair(sys, jac), to_s, from_s, b, last);
  }

  /// One segment [t, b] with a dense-output stepper: grid points from the
  /// dense output, checks after every accepted step, bisection to the first
  /// failing time.
  template <class Stepper, class System, class ToS, class FromS>
  bool dense_segment(Stepper& stepper, System system, ToS to_s, FromS from_s, double b, bool last) {
    auto sx = from_s(x_);
    stepper.initialize(sx, t_, std::min(dt_guess_, b - t_));
    auto si = sx;
    State xi = x_, xc = x_;
    auto state_at = [&](double tt, State& out) {
      stepper.calc_state(tt, si);
      to_s(si, out);
    };
    while (grid_->more() && in_segment(grid_->next(), b, last) && grid_->next() <= t_ + tiny_) grid_->emit(x_);
    while (stepper.current_time() < b - tiny_) {
      std::pair<double, double> span;
      try {
        span = stepper.do_step(system);
      } catch (const boost::numeric::odeint::odeint_error&) {
        // odeint: step size adjustment failed. Only odeint's own errors: an
        // exception of the plant's (a Python plant's error, say) is the
        // caller's, not a solver failure.
        fail(LoopStatus{StopReason::SolverFailure, "the step size could not be adjusted", 0.0}, stepper.current_time());
        return false;
      }
      ++res_.steps;
      const double t_old = span.first, t_new = span.second;
      dt_guess_ = stepper.current_time_step();
      const double t_chk = std::min(t_new, b);
      if (t_new > b) state_at(b, xc);
      else to_s(stepper.current_state(), xc);
      if (LoopStatus s = status_of(t_chk, xc); !s.ok()) {
        locate_failure(state_at, xi, s, t_old, t_chk, b, last);
        return false;
      }
      while (grid_->more() && in_segment(grid_->next(), b, last) && grid_->next() <= t_chk + tiny_) {
        state_at(std::min(grid_->next(), t_new), xi);
        grid_->emit(xi);
      }
      if (cfg_.progress) cfg_.progress(t_chk);
      if (!keep_going(t_old, t_new)) {
        res_.stop_time = t_chk;
        return false;
      }
    }
    state_at(b, x_);
    t_ = b;
    return true;
  }

  /// The first failing time in (lo, hi] by bisection on the dense output;
  /// the grid is recorded up to it.
  template <class StateAt>
  void locate_failure(StateAt& state_at, State& xi, const LoopStatus& s, double lo, double hi, double b, bool last) {
    for (int it = 0; it < 60 && hi - lo > 1e-12 * std::max(1.0, std::abs(hi)); ++it) {
      const double mid = 0.5 * (lo + hi);
      state_at(mid, xi);
      if (status_of(mid, xi).ok()) lo = mid;
      else hi = mid;
    }
    state_at(hi, xi);
    const LoopStatus sh = status_of(hi, xi);
    while (grid_->more() && grid_->next() < hi && in_segment(grid_->next(), b, last)) {
      state_at(grid_->next(), xi);
      grid_->emit(xi);
    }
    fail(sh.ok() ? s : sh, hi);
  }

  LoopInterface& loop_;
  State x_;
  const SimConfig& cfg_;
  SimResult res_;
  GridRecorder* grid_ = nullptr;
  double t_ = 0.0, dt_guess_ = 0.0, tiny_ = 0.0, min_step_ = 0.0;
  int tiny_steps_ = 0;  // consecutive steps shorter than min_step_
  double intervals_ = 0.0, step_budget_ = 0.0;
  double window_t_ = 0.0, slow_start_t_ = 0.0;  // the step-budget windows (within_step_budget)
  int slow_windows_ = 0;
  char no_progress_[600] = {};  // the message of a run stopped by the step budget (LoopStatus::what points here)
};

}  // namespace detail


SimResult simulate_erased(LoopInterface& loop, std::vector<double> x, const SimConfig& cfg) {
  return detail::Run(loop, std::move(x), cfg).run();
}

}  // namespace smc::sim
