// Closed loop of the chapter 5 robot: plant (5.33) in q with matched phi and
// mismatched psi realisations, reference (5.34) from a parametric curve,
// GRF SMC (5.27)/(5.56) on the error system (5.36) with sigma (5.45).
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "smc/control/grf_smc.hpp"
#include "smc/model/curve_reference.hpp"
#include "smc/model/unicycle.hpp"
#include "smc/model/wmr_grf.hpp"
#include "smc/sim/simulate.hpp"

namespace smc::cases {

using WmrGrfController = GrfSmc<WmrGrfErrorSystem, WmrGrfSigma, WmrGrfDelta, WmrGrfMu>;

/// The uncertainty realisation of spec/cases.md section 3, in x = T(q):
///   Psi1 = a1 delta tanh(x1/0.05),  Psi21 = a2 mu sin(5t),
///   phi = a3 mu (sin 3t, cos 2t)/sqrt(2);  in q: psi = -T~(q)(Psi1, Psi21, 0).
/// In the form (5.40)-(5.42) the matched part is Phi = phi - (Psi21, 0).
struct WmrCh5Uncertainty {
  bool enabled = false;
  double a1 = 0.9, a2 = 0.3, a3 = 0.5;
  struct Value {
    Vecd<3> Psi = Vecd<3>::Zero();   // (Psi1, Psi21, 0), x-coordinates (5.39)
    Vecd<2> phi = Vecd<2>::Zero();   // matched, in the input channel of (5.33)
    Vecd<2> Phi = Vecd<2>::Zero();   // (5.42)
  };
  Value operator()(double t, const Vecd<3>& x, double delta, double mu) const {
    Value v;
    if (!enabled) return v;
    v.Psi = Vecd<3>(a1 * delta * std::tanh(x(0) / 0.05), a2 * mu * std::sin(5.0 * t), 0.0);
    v.phi = a3 * mu * Vecd<2>(std::sin(3.0 * t), std::cos(2.0 * t)) / std::sqrt(2.0);
    v.Phi = v.phi - Vecd<2>(v.Psi(1), 0.0);
    return v;
  }
};

template <class Curve>
struct WmrCh5Loop {
  using State = std::array<double, 6>;  // (q, q_r)
  CurveReference<Curve> ref{};
  WmrGrfController ctl{};
  WmrCh5Uncertainty unc{};
  bool sampled = false;
  Vecd<2> u_held = Vecd<2>::Zero();
  double reach_eps = 0.01;  // reaching test ||sigma|| <= eps

  static Vecd<3> q_of(const State& s) { return Vecd<3>(s[0], s[1], s[2]); }
  static Vecd<3> qr_of(const State& s) { return Vecd<3>(s[3], s[4], s[5]); }
  static Vecd<3> x_of(const State& s) { return grf_coordinates(q_of(s), qr_of(s)); }  // (5.35)
  WmrGrfErrorSystem model_at(double t) const {
    const CurvePoint cp = ref.at(t);
    return WmrGrfErrorSystem{cp.v, cp.omega};
  }

  struct Eval {
    WmrGrfErrorSystem model;
    Vecd<3> x;
    WmrGrfController::Result r;
    Vecd<2> u;
    double delta, mu;
    WmrCh5Uncertainty::Value w;
  };
  Eval evaluate(double t, const State& s) const {
    Eval e;
    e.model = model_at(t);
    e.x = x_of(s);
    e.r = ctl.compute(e.model, t, e.x);  // (5.27)
    e.u = sampled ? u_held : (e.r.status == ControlStatus::Ok ? e.r.u : Vecd<2>::Zero());
    e.delta = ctl.delta(e.model, t, e.x);
    e.mu = ctl.mu(e.model, t, e.x);
    e.w = unc(t, e.x, e.delta, e.mu);
    return e;
  }

  std::vector<std::string> columns() const {
    return {"t",      "qx",     "qy",   "theta", "qrx",  "qry",   "thetar", "x1",
            "x21",    "x22",    "v",    "omega", "sigma1", "sigma2", "vr",   "omegar",
            "Psi1",   "Psi21",  "Phi1", "Phi2",  "delta", "mu"};
  }
  void derivative(double t, const State& s, State& ds) const {
    const Eval e = evaluate(t, s);
    const Vecd<3> q = q_of(s);
    const Vecd<3> psi_q = -grf_rotation(q(2)) * e.w.Psi;             // (5.39) inverted, T~^{-1} = T~
    const Vecd<3> dq = Unicycle{}.G(t, q) * (e.u + e.w.phi) + psi_q;  // (5.33)
    const Vecd<3> dqr = Unicycle{}.G(t, qr_of(s)) * Vecd<2>(e.model.v_r, e.model.omega_r);  // (5.34)
    ds = {dq(0), dq(1), dq(2), dqr(0), dqr(1), dqr(2)};
  }
  sim::LoopStatus status_of(const WmrGrfController::Result& r) const {
    if (r.status == ControlStatus::SingularLambda)
      return {sim::StopReason::SingularControl, "Gamma_G of (5.12) is singular (Assumption 5.2)",
              r.lambda_rcond};
    if (r.status == ControlStatus::NonFinite)
      return {sim::StopReason::NonFinite, "control (5.27) is not finite", 0.0};
    return {};
  }
  sim::LoopStatus sample(double t, const State& s) {
    const WmrGrfErrorSystem m = model_at(t);
    const auto r = ctl.compute(m, t, x_of(s));
    u_held = r.u;
    return status_of(r);
  }
  sim::LoopStatus check(double t, const State& s) const {
    if (sampled) return {};
    return status_of(ctl.compute(model_at(t), t, x_of(s)));
  }
  bool reached(double, const State& s) const {
    return Vecd<2>(ctl.sigma(x_of(s))).norm() <= reach_eps;
  }
  void record(double t, const State& s, double* row) const {
    const Eval e = evaluate(t, s);
    const Vecd<2> sg = ctl.sigma(e.x);
    const double vals[] = {t,        s[0],     s[1],     s[2],     s[3],     s[4],
                           s[5],     e.x(0),   e.x(1),   e.x(2),   e.u(0),   e.u(1),
                           sg(0),    sg(1),    e.model.v_r, e.model.omega_r, e.w.Psi(0), e.w.Psi(1),
                           e.w.Phi(0), e.w.Phi(1), e.delta, e.mu};
    for (int i = 0; i < 22; ++i) row[i] = vals[i];
  }
};

}  // namespace smc::cases
