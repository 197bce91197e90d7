// Closed loop of the chapter 5 robot: plant (5.33) in q with matched phi and
// mismatched psi realisations, reference (5.34) from a parametric curve,
// GRF SMC (5.27)/(5.56) on the error system (5.36) with sigma (5.45).
#pragma once

#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <type_traits>
#include <string>
#include <vector>

#include "smc/control/grf_smc.hpp"
#include "smc/control/super_twisting.hpp"
#include "smc/model/curve_reference.hpp"
#include "smc/model/unicycle.hpp"
#include "smc/model/wmr_grf.hpp"
#include "smc/sim/controller_tape.hpp"
#include "smc/sim/feedback_loop.hpp"
#include "smc/sim/grf_law.hpp"
#include "smc/sim/sample.hpp"
#include "smc/sim/signals.hpp"

namespace smc::cases {

using WmrGrfController = GrfSmc<WmrGrfErrorSystem, WmrGrfSigma, WmrGrfDelta, WmrGrfMu>;

/// The uncertainty realisation of docs/cases.md, wmr-ch5-*, in x = T(q):
///   Psi1 = a1 delta tanh(x1/0.05),  Psi21 = a2 mu sin(5t),
///   phi = a3 mu (sin 3t, cos 2t)/sqrt(2);  in q: psi = -T~(q)(Psi1, Psi21, 0).
/// In the form (5.40)-(5.42) the matched part is Phi = phi - (Psi21, 0).
/// A sweep's sample draws instead (draw(), docs/sweeps.md), with W_k random
/// waves bounded by 1 and s uniform in [0, 1]:
///   Psi1 = delta tanh(x1/0.05) W_1(t),  Psi21 = s mu W_2(t),
///   phi = (1 - s) mu (W_3(t), W_4(t))/sqrt(2),
/// so |Psi1| <= delta and ||Phi|| <= |Psi21| + ||phi|| <= mu at every instant.
struct WmrCh5Uncertainty {
  bool enabled = false;
  double a1 = 0.9, a2 = 0.3, a3 = 0.5;
  bool drawn = false;
  double split = 0.0;
  std::array<RandomWave, 4> W{};
  /// The band of the waves' frequencies: around the thesis's 2-5 rad/s.
  static constexpr double kOmegaLo = 1.0, kOmegaHi = 10.0;
  void draw(sim::SampleStream& s) {
    drawn = true;
    split = s.uniform();
    for (auto& w : W) w = s.wave(kOmegaLo, kOmegaHi);
  }
  template <class S = double>
  struct Value {
    Vec<S, 3> Psi = Vec<S, 3>::Zero();  // (Psi1, Psi21, 0), x-coordinates (5.39)
    Vec<S, 2> phi = Vec<S, 2>::Zero();  // matched, in the input channel of (5.33)
    Vec<S, 2> Phi = Vec<S, 2>::Zero();  // (5.42)
  };
  template <class S>
  Value<S> operator()(double t, const Vec<S, 3>& x, const S& delta, const S& mu) const {
    using std::tanh;
    Value<S> v;
    if (!enabled) return v;
    if (drawn) {
      v.Psi = Vec<S, 3>(delta * tanh(x(0) / 0.05) * W[0](t), split * mu * W[1](t), S(0.0));
      v.phi = (1.0 - split) * mu * Vec<S, 2>(S(W[2](t)), S(W[3](t))) / std::sqrt(2.0);
      v.Phi = v.phi - Vec<S, 2>(v.Psi(1), S(0.0));
      return v;
    }
    v.Psi = Vec<S, 3>(a1 * delta * tanh(x(0) / 0.05), a2 * mu * std::sin(5.0 * t), S(0.0));
    v.phi = a3 * mu * Vec<S, 2>(S(std::sin(3.0 * t)), S(std::cos(2.0 * t))) / std::sqrt(2.0);
    v.Phi = v.phi - Vec<S, 2>(v.Psi(1), S(0.0));
    return v;
  }
};

/// The error system (5.36) at t: the reference's v_r(t), omega_r(t).
/// The plant and the law each hold a copy and ask at the same t in every
/// evaluation of the loop: the copies share the last answer, so the curve's
/// derivatives (nested autodiff, four libm calls per sin of the curve) are
/// evaluated once per right-hand side (docs/performance.md). Host only; the
/// curve is set before the first evaluation, and copies are used by one
/// thread (a sweep builds a loop per sample).
template <class Curve>
struct WmrCh5ModelAt {
  CurveReference<Curve> ref{};
  struct Last {
    double t = std::numeric_limits<double>::quiet_NaN();  // NaN equals nothing: the first call evaluates
    WmrGrfErrorSystem model{};
  };
  std::shared_ptr<Last> last = std::make_shared<Last>();
  WmrGrfErrorSystem operator()(double t) const {
    if (t == last->t) return last->model;
    const CurvePoint cp = ref.at(t);
    *last = Last{t, WmrGrfErrorSystem{cp.v, cp.omega}};
    return last->model;
  }
};
/// x = T(q, q_r) of (5.35) from the loop's state (q, q_r), on any scalar.
struct WmrCh5Coordinates {
  template <class S>
  Vec<S, 3> operator()(const S* s) const {
    return grf_coordinates(Vec<S, 3>(s[0], s[1], s[2]), Vec<S, 3>(s[3], s[4], s[5]));
  }
};

/// The plant part: the robot (5.33) with the matched phi and mismatched psi
/// of WmrCh5Uncertainty (sized by the bounds delta, mu of the design model),
/// and its reference (5.34); state (q, q_r).
template <class Curve>
struct WmrCh5Plant {
  static constexpr int nx = 6, nu = 2;
  WmrCh5ModelAt<Curve> model{};
  WmrGrfDelta delta{};
  WmrGrfMu mu{};
  WmrCh5Uncertainty unc{};

  template <class S = double>
  struct Eval {
    WmrGrfErrorSystem model;
    Vec<S, 3> x;
    S delta, mu;
    WmrCh5Uncertainty::Value<S> w;
  };
  template <class S>
  Eval<S> realise(double t, const S* s) const {
    Eval<S> e;
    e.model = model(t);
    e.x = WmrCh5Coordinates{}(s);
    e.delta = delta(e.model, t, e.x);
    e.mu = mu(e.model, t, e.x);
    e.w = unc(t, e.x, e.delta, e.mu);
    return e;
  }
  template <class S>
  void derivative(double t, const S* s, const S* u, S* ds) const {
    const Eval<S> e = realise(t, s);
    const Vec<S, 3> q(s[0], s[1], s[2]);
    const Vec<S, 3> psi_q = -grf_rotation(q(2)) * e.w.Psi;                              // (5.39) inverted, T~^{-1} = T~
    const Vec<S, 3> dq = Unicycle{}.G(t, q) * (Vec<S, 2>(u[0], u[1]) + e.w.phi) + psi_q;  // (5.33)
    const Vec<S, 2> vr(S(e.model.v_r), S(e.model.omega_r));
    const Vec<S, 3> dqr = Unicycle{}.G(t, Vec<S, 3>(s[3], s[4], s[5])) * vr;           // (5.34)
    for (int k = 0; k < 3; ++k) {
      ds[k] = dq(k);
      ds[3 + k] = dqr(k);
    }
  }
};

/// The law (5.27) as the loop's controller part. At a sample (S = double) it
/// can run in float, as the firmware's float build (controller.precision =
/// float: the inputs rounded to float, u widened back), and record a
/// controller tape (firmware/laws/wmr_ch5_grf.hpp reads the same inputs).
template <class Curve>
struct WmrCh5Law : sim::GrfLaw<WmrGrfController, WmrCh5ModelAt<Curve>, WmrCh5Coordinates> {  // (5.27)
  using Base = sim::GrfLaw<WmrGrfController, WmrCh5ModelAt<Curve>, WmrCh5Coordinates>;
  bool float_precision = false;
  bool sampled = false;  // sampled mode: the law runs as the firmware computes it, taped or not
  // the tape is GrfLaw's member, filled here with this law's inputs (make_tape)
  /// controller.law = super-twisting (sampled only): w of (ST) in place of the
  /// switching part, u = Gamma_G^{-1}(w - Gamma_F) (docs/super-twisting.md);
  /// firmware/laws/wmr_ch5_sta.hpp. The integrator v is the law's memory:
  /// sample() runs once per sample (FeedbackLoop::sample); a repeated t starts
  /// again from the v before it.
  bool super_twisting = false;
  SuperTwisting<2> sta{};
  double Ts = 0.01;
  struct StaMemory {
    Vecd<2> v = Vecd<2>::Zero(), v_before = Vecd<2>::Zero();
    double t = -INFINITY;
  };
  mutable StaMemory sta_mem{};
  /// Processor-in-the-loop (smc run --pil): the sample's inputs go to the
  /// firmware, its (v, omega) come back; null: the host computes them.
  std::shared_ptr<sim::ControllerLink> link{};

  static std::shared_ptr<sim::ControllerTape> make_tape(bool super_twisting = false) {
    auto t = std::make_shared<sim::ControllerTape>();
    t->law = super_twisting ? "wmr-ch5-sta" : "wmr-ch5-grf";
    t->inputs = {"t", "qx", "qy", "theta", "qrx", "qry", "thetar", "v_r", "omega_r"};
    t->outputs = {"v", "omega", "sigma1", "sigma2"};
    return t;
  }

  template <class S>
  sim::LoopStatus control(double t, const S* s, S* u) const {
    if constexpr (std::is_same_v<S, double>) {
      if (float_precision || sampled) return sample(t, s, u);
    }
    return Base::control(t, s, u);
  }

 private:
  template <class R>
  GrfControlResult<3, 2, R> compute_in(const WmrGrfErrorSystem& m, double t, const double* in) const {
    using V3 = Vec<R, 3>;
    const V3 q{static_cast<R>(in[1]), static_cast<R>(in[2]), static_cast<R>(in[3])};
    const V3 qr{static_cast<R>(in[4]), static_cast<R>(in[5]), static_cast<R>(in[6])};
    const WmrGrfErrorSystem mr{static_cast<double>(R(m.v_r)), static_cast<double>(R(m.omega_r))};
    const Vec<R, 3> x = grf_coordinates(q, qr);  // (5.35)
    if (!super_twisting) return this->ctl.template compute<R>(mr, t, x);  // (5.27)
    // (ST): v in the law's precision (a float v widened to double is exact)
    Vec<R, 2> v = sta_mem.v.template cast<R>();
    const auto r = this->ctl.template compute_given<R>(mr, t, x, [&](const Vec<R, 2>& sigma) {
      return sta.template step<R>(sigma, static_cast<R>(Ts), v);
    });
    sta_mem.v = v.template cast<double>();
    return r;
  }
  sim::LoopStatus sample(double t, const double* s, double* u) const {
    const WmrGrfErrorSystem m = this->model_at(t);
    const double in[9] = {t, s[0], s[1], s[2], s[3], s[4], s[5], m.v_r, m.omega_r};
    if (link) {  // processor-in-the-loop: the firmware computes the sample (its own v for super-twisting)
      double out[4];
      const bool ok = link->exchange(in, out);
      u[0] = out[0];
      u[1] = out[1];
      if (this->tape) this->tape->push(in, out);
      if (ok) return {};
      return {sim::StopReason::SingularControl, "the firmware's law refused the sample (Gamma_G of (5.12) singular, or u not finite)", 0.0};
    }
    if (super_twisting) {  // this sample's v: a repeated t starts again from the v before it
      if (t == sta_mem.t) sta_mem.v = sta_mem.v_before;
      sta_mem.v_before = sta_mem.v;
      sta_mem.t = t;
    }
    GrfControlResult<3, 2> r;
    if (float_precision) {
      const auto rf = compute_in<float>(m, t, in);
      r.u = rf.u.template cast<double>();
      r.sigma = rf.sigma.template cast<double>();
      r.status = rf.status;
      r.lambda_rcond = rf.lambda_rcond;
    } else {
      r = compute_in<double>(m, t, in);
    }
    const bool ok = r.status == ControlStatus::Ok;
    for (int k = 0; k < 2; ++k) u[k] = ok ? r.u(k) : 0.0;
    if (this->tape) {
      const double out[4] = {u[0], u[1], r.sigma(0), r.sigma(1)};
      this->tape->push(in, out);
    }
    return sim::grf_status(r);
  }
};

/// What several columns of one output row read: the realisation at (t, x)
/// and sigma (5.45), computed once per row.
template <class Curve>
struct WmrCh5RowContext {
  typename WmrCh5Plant<Curve>::template Eval<double> e;
  Vecd<2> sigma;
  WmrCh5RowContext(const WmrCh5Plant<Curve>& p, const WmrCh5Law<Curve>& c, double t, const double* s, const double*)
      : e(p.realise(t, s)), sigma(c.ctl.sigma(e.x)) {}
};

/// trajectory.csv's columns, declared once (sim/signals.hpp).
template <class Curve>
using WmrCh5SignalList = sim::SignalList<WmrCh5Plant<Curve>, WmrCh5Law<Curve>, WmrCh5RowContext<Curve>>;
template <class Curve>
const WmrCh5SignalList<Curve>& wmr_ch5_signals() {
  using Row = sim::SignalRow<WmrCh5Plant<Curve>, WmrCh5Law<Curve>, WmrCh5RowContext<Curve>>;
  static const WmrCh5SignalList<Curve> l = {
      {"t", "s", "time", [](const Row& r) { return r.t; }},
      {"qx", "m", "robot position x of (5.33)", [](const Row& r) { return r.x[0]; }},
      {"qy", "m", "robot position y of (5.33)", [](const Row& r) { return r.x[1]; }},
      {"theta", "rad", "robot heading of (5.33)", [](const Row& r) { return r.x[2]; }},
      {"qrx", "m", "reference position x (5.34)", [](const Row& r) { return r.x[3]; }},
      {"qry", "m", "reference position y (5.34)", [](const Row& r) { return r.x[4]; }},
      {"thetar", "rad", "reference heading atan2(y', x') (5.34)", [](const Row& r) { return r.x[5]; }},
      {"x1", "m", "error coordinate x1 of (5.35), x = T~(q)(q_r - q)", [](const Row& r) { return r.ctx.e.x(0); }},
      {"x21", "m", "error coordinate x21 of (5.35)", [](const Row& r) { return r.ctx.e.x(1); }},
      {"x22", "rad", "heading error x22 of (5.35), wrapped to (-pi, pi]", [](const Row& r) { return r.ctx.e.x(2); }},
      {"v", "m/s", "linear velocity command v, control (5.27)/(5.56)", [](const Row& r) { return r.u[0]; }},
      {"omega", "rad/s", "angular velocity command omega, control (5.27)/(5.56)", [](const Row& r) { return r.u[1]; }},
      {"sigma1", "m", "sigma1 = k1 x21 of (5.45)", [](const Row& r) { return r.ctx.sigma(0); }},
      {"sigma2", "mixed", "sigma2 = k2 x22 + x1/sqrt(c + x1^2 + x21^2) of (5.45) (rad and a ratio of lengths)",
       [](const Row& r) { return r.ctx.sigma(1); }},
      {"vr", "m/s", "reference speed v_r = sqrt(x'^2 + y'^2) (5.34)", [](const Row& r) { return r.ctx.e.model.v_r; }},
      {"omegar", "rad/s", "reference turn rate omega_r (5.34)", [](const Row& r) { return r.ctx.e.model.omega_r; }},
      {"Psi1", "m/s", "mismatched uncertainty Psi1 = psi1_gain delta tanh(x1/0.05) in x1'",
       [](const Row& r) { return r.ctx.e.w.Psi(0); }},
      {"Psi21", "m/s", "mismatched uncertainty Psi21 = psi21_gain mu sin(5t) in x21'",
       [](const Row& r) { return r.ctx.e.w.Psi(1); }},
      {"Phi1", "m/s", "matched uncertainty phi, first entry (with v)", [](const Row& r) { return r.ctx.e.w.Phi(0); }},
      {"Phi2", "rad/s", "matched uncertainty phi, second entry (with omega)", [](const Row& r) { return r.ctx.e.w.Phi(1); }},
      {"delta", "m/s", "bound delta(t, x) on ||Psi1|| (5.43)", [](const Row& r) { return r.ctx.e.delta; }},
      {"mu", "mixed", "bound mu(t, x) on ||Phi|| (5.44) (m/s and rad/s together)", [](const Row& r) { return r.ctx.e.mu; }},
  };
  return l;
}
template <class Curve>
using WmrCh5Signals = sim::DeclaredSignals<WmrCh5Plant<Curve>, WmrCh5Law<Curve>, WmrCh5RowContext<Curve>>;

/// The chapter-5 closed loop, continuous or sampled.
template <class Curve>
using WmrCh5Loop = sim::FeedbackLoop<WmrCh5Plant<Curve>, WmrCh5Law<Curve>, WmrCh5Signals<Curve>>;

}  // namespace smc::cases
