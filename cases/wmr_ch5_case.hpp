// Chapter 5's robot case, shared by its run (cases/wmr_ch5.cpp) and its
// conditions (cases/wmr_ch5_conditions.cpp): the parameters, the controller
// of (5.45), the checks of section 5.5.2 on alpha and the reference's speed.
#pragma once

#include <algorithm>
#include <string>

#include <fmt/format.h>

#include "registry.hpp"
#include "smc/model/curves.hpp"
#include "super_twisting_params.hpp"
#include "switching_from.hpp"
#include "wmr_ch5_loop.hpp"

namespace smc::cases::ch5 {

struct WmrCh5Params {
  SimParams sim;
  std::string curve;
  double beta = 0, V_m = 0, x0 = 0, y0 = 0, theta0 = 0;
  double k1 = 0, k2 = 0, c = 0, eta = 0, alpha = 0, eps = 0;
  std::string switching;
  std::string precision = "double";
  SuperTwistingParams sta;
  bool uncertain = true;
  double psi1_gain = 0, psi21_gain = 0, phi_gain = 0;
  double x1_max = 0, x21_max = 0, x22_max = 0, r_max = 0, samples = 0;
  template <class V>
  void visit(V& v) {
    sim.visit(v);
    v.choice("reference.curve", curve, {"lemniscate", "corner", "experiment"},
             "lemniscate (5.57)-(5.58) | corner (5.59)-(5.60) | experiment (5.64)-(5.65)");
    v.number("reference.beta", beta, "1/m", "corner smoothing beta of (5.59)-(5.60)", positive("(5.59) needs beta > 0"));
    v.number("reference.V_m", V_m, "m/s", "minimum reference speed V_m of section 5.5.2",
             positive("section 5.5.2 needs v_r >= V_m > 0"));
    v.number("robot.x0", x0, "m", "q_x(0)");
    v.number("robot.y0", y0, "m", "q_y(0)");
    v.number("robot.theta0", theta0, "rad", "theta(0)");
    v.number("controller.k1", k1, "1", "k1 of (5.45)", positive("(5.9) needs K = diag(k_i), k_i > 0"));
    v.number("controller.k2", k2, "1", "k2 of (5.45)", positive("(5.9) needs K = diag(k_i), k_i > 0"));
    v.number("controller.c", c, "1", "c of (5.45)", positive("(5.45) needs c > 0"));
    v.number("controller.eta", eta, "1/s", "reaching gain eta of (5.27)", positive("(5.27) needs eta > 0"));
    v.number("controller.alpha", alpha, "m^2/s^2", "alpha of the bound (5.43)", positive("(5.43) needs alpha > 0"));
    v.choice("controller.switching", switching, switching_choices(), "switching law");
    v.number("controller.eps", eps, "1", "boundary-layer width", positive("the boundary layer (3.45) needs eps > 0"));
    v.choice("controller.precision", precision, {"double", "float"},
             "the law's arithmetic at a sample: double, or float as the firmware's float build (sim.mode = "
             "sampled; docs/firmware.md)",
             Default::FromField);
    sta.visit(v);
    v.flag("uncertainty.enabled", uncertain, "on: the realisation of cases.md; off: nominal");
    v.number("uncertainty.psi1_gain", psi1_gain, "1", "Psi1 = gain delta tanh(x1/0.05)",
             nonnegative("a realisation amplitude"));
    v.number("uncertainty.psi21_gain", psi21_gain, "1", "Psi21 = gain mu sin(5t)", nonnegative("a realisation amplitude"));
    v.number("uncertainty.phi_gain", phi_gain, "1", "phi = gain mu (sin 3t, cos 2t)/sqrt 2",
             nonnegative("a realisation amplitude"));
    v.number("verify.x1_max", x1_max, "m", "domain of smc verify: |x1| <= x1_max", positive("a domain"));
    v.number("verify.x21_max", x21_max, "m", "domain of smc verify: |x21| <= x21_max", positive("a domain"));
    v.number("verify.x22_max", x22_max, "rad", "domain of smc verify: |x22| <= x22_max (<= pi)", positive("a domain"));
    v.number("verify.r_max", r_max, "1", "Theorem 5.1: w(r) > 0 checked on [1e-3, r_max]", positive("a range"));
    v.number("verify.samples", samples, "1", "quasi-random samples per condition",
             count_in(1, 1e7, "a sample count; 1e7 samples take about a minute"));
  }
};

inline WmrGrfController make_controller(const WmrCh5Params& P) {
  WmrGrfController c;
  c.sigma = WmrGrfSigma{P.k1, P.k2, P.c};
  c.delta = WmrGrfDelta{P.alpha};
  c.eta = Vecd<2>::Constant(P.eta);
  c.law.kind = switching_kind(P.switching);
  c.law.eps = Vecd<2>::Constant(P.eps);
  return c;
}

inline void check_alpha(const Scenario& sc, const WmrCh5Params& P) {
  const double a = P.alpha, vm = P.V_m;
  if (!(a < vm * vm))
    throw InputError(fmt::format("{}: controller.alpha = {} must be < V_m^2 = {} (section 5.5.2, below (5.44))",
                                 sc.values.at("controller.alpha").where, a, vm * vm));
}

/// The reference must keep v_r >= V_m on [0, T] (section 5.5.2).
template <class Curve>
void check_reference_speed(const Scenario& sc, const WmrCh5Params& P, const CurveReference<Curve>& ref, double T,
                           double dt) {
  const double vm = P.V_m;
  const auto ms = ref.min_speed(0.0, T, dt);
  const double vmin = ms.v, tmin = ms.t;
  if (!(vmin >= vm))
    throw InputError(fmt::format(
        "{}: the reference curve '{}' has v_r = {:.4g} m/s < V_m = {} at t = {:.4f} s; the design of "
        "section 5.5.2 needs v_r(t) >= V_m > 0 (and (5.34) needs v_r != 0)",
        sc.source, P.curve, vmin, vm, tmin));
}

template <class F>
auto with_curve(const Scenario& sc, F&& f) {
  const auto P = read_params<WmrCh5Params>(sc);
  if (P.curve == "lemniscate") return f(LemniscateCurve{});
  if (P.curve == "corner") return f(CornerCurve{P.beta});
  return f(ExperimentCurve{});
}

/// The closed loop of the parameters on `curve` (the run's, and the
/// benchmark's against a hand-written loop): plant, law, signals, the
/// realisation, the solver's restarts at the curve's kinks; returns x0 (the
/// robot's pose and the reference's start pose).
template <class Curve>
typename WmrCh5Loop<Curve>::State configure_loop(const WmrCh5Params& P, const Curve& curve, sim::SimConfig& cfg,
                                                 WmrCh5Loop<Curve>& loop) {
  loop.signals.list = &wmr_ch5_signals<Curve>();
  WmrCh5Plant<Curve>& plant = loop.plant;
  WmrCh5Law<Curve>& law = loop.controller;
  plant.model.ref.curve = curve;
  plant.model.last = std::make_shared<typename WmrCh5ModelAt<Curve>::Last>();  // this loop's own (a copied loop shares none)
  for (double b : curve.breakpoints()) cfg.breakpoints.push_back(b);  // restart at kinks
  law.ctl = make_controller(P);
  law.model = plant.model;
  law.reach_eps = P.eps;
  plant.delta = law.ctl.delta;  // the realisation is sized by the design model's bounds
  plant.mu = law.ctl.mu;
  loop.sampled = cfg.mode == sim::Mode::Sampled;
  law.float_precision = P.precision == "float";
  law.sampled = loop.sampled;
  law.super_twisting = P.sta.on();
  law.sta = P.sta.gains<2>();
  law.Ts = cfg.Ts;
  plant.unc.enabled = P.uncertain;
  plant.unc.a1 = P.psi1_gain;
  plant.unc.a2 = P.psi21_gain;
  plant.unc.a3 = P.phi_gain;
  const Vecd<3> qr0 = plant.model.ref.start_pose(0.0);
  return {P.x0, P.y0, P.theta0, qr0(0), qr0(1), qr0(2)};
}

/// smc verify: Definition 5.1, Lemma 5.1, Assumptions 5.2-5.3, Theorem 5.1,
/// the bound (5.24) and the classical regular form, over the domain.
VerifyReport verify(const Scenario& sc);

}  // namespace smc::cases::ch5
