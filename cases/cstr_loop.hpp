// The three-tank CSTR cascade (model/cstr.hpp: (3.89)-(3.94), Table 6.1) under
// the decentralised SMC (6.28): docs/cases.md, cstr; thesis 6.5.1.
// Time in hours; Q_i in kJ/h. The closed loop is written once, templated on
// the scalar, so that the stiff solver gets its Jacobian by autodiff.
#pragma once

#include <array>
#include <memory>
#include <type_traits>
#include <cmath>
#include <string>
#include <vector>

#include "smc/control/cstr_law.hpp"
#include "smc/control/decentralised_smc.hpp"
#include "smc/core/autodiff.hpp"
#include "smc/model/cstr.hpp"
#include "smc/sim/controller_tape.hpp"
#include "smc/sim/domain_exit.hpp"
#include "smc/model/random_wave.hpp"
#include "smc/sim/feedback_loop.hpp"
#include "smc/sim/sample.hpp"
#include "smc/sim/signals.hpp"

namespace smc::cases {

// The law (6.28) of each tank: control/cstr_law.hpp (CstrLaw, cstr_law).

/// The plant part: the cascade (3.89)-(3.94) with the uncertainty realisation
/// of docs/cases.md, cstr (matched phi_i in the heat input, mismatched
/// psi_i = T_i^{-1} delta_i), and its domain D of 6.5.1.
struct CstrPlant {
  static constexpr int nx = 6;  // (C_A1, T_1, C_A2, T_2, C_A3, T_3)
  static constexpr int nu = 3;  // (Q_1, Q_2, Q_3), kJ/h
  CstrCascade p{};
  Matd<2, 2> T = Matd<2, 2>::Identity(), Tinv = Matd<2, 2>::Identity();  // the realisation is written in z = T x
  CstrBounds bounds{};  // model/cstr.hpp: the realisation stays inside them
  bool uncertain = true;
  /// A sweep's sample (docs/sweeps.md): each sinusoid of the realisation
  /// replaced by a random wave bounded by 1, at the full bound (not 0.9):
  /// phi_i = rho_i W_i0(t), delta_i = (D_i1 W_i1(t), D_i2 W_i2(t)); frequencies
  /// in [20, 190] rad/h (the thesis's are 40-95).
  bool drawn = false;
  std::array<std::array<RandomWave, 3>, 3> W{};
  void draw(sim::SampleStream& st) {
    drawn = true;
    for (auto& ws : W)
      for (auto& w : ws) w = st.wave(20.0, 190.0);
  }

  template <class S>
  void derivative(double t, const S* s, const S* Q, S* ds) const {
    using std::abs;
    using std::cos;
    using std::sin;
    using std::sqrt;
    Vec<S, 2> x[3], z[3];
    for (int i = 0; i < 3; ++i) {
      x[i] = Vec<S, 2>(s[2 * i] - p.Cs[i], s[2 * i + 1] - p.Ts[i]);
      z[i] = T.template cast<S>() * x[i];
    }
    S phi[3] = {S(0.0), S(0.0), S(0.0)};
    Vec<S, 2> psi[3] = {Vec<S, 2>::Zero(), Vec<S, 2>::Zero(), Vec<S, 2>::Zero()};
    if (uncertain && drawn) {
      const Vec<S, 2> D[3] = {bounds.delta(0, t, z), bounds.delta(1, t, z), bounds.delta(2, t, z)};
      for (int i = 0; i < 3; ++i) {
        const auto& w = W[static_cast<std::size_t>(i)];
        phi[i] = bounds.rho_x(i, x[i]) * w[0](t);  // rho_3 = 0
        psi[i] = Tinv.template cast<S>() * Vec<S, 2>(D[i](0) * w[1](t), D[i](1) * w[2](t));
      }
    } else if (uncertain) {  // strictly inside the model's bounds (0.9), docs/cases.md, cstr
      phi[0] = 0.9 * bounds.rho_x(0, x[0]) * sin(60.0 * t);
      phi[1] = 0.9 * bounds.rho_x(1, x[1]) * cos(85.0 * t);
      const Vec<S, 2> D1 = bounds.delta(0, t, z, 0.9), D2 = bounds.delta(1, t, z, 0.9), D3 = bounds.delta(2, t, z, 0.9);
      const Vec<S, 2> d1(D1(0) * sin(40.0 * t), D1(1) * cos(70.0 * t));
      const Vec<S, 2> d2(S(0.0), D2(1) * sin(55.0 * t));
      const Vec<S, 2> d3(D3(0) * cos(45.0 * t), D3(1) * sin(95.0 * t));
      psi[0] = Tinv.template cast<S>() * d1;  // psi_i = T_i^{-1} delta_i
      psi[1] = Tinv.template cast<S>() * d2;
      psi[2] = Tinv.template cast<S>() * d3;
    }
    for (int i = 0; i < 3; ++i) {
      const int u = p.up[i];
      const Vec<S, 2> f = p.tank<S>(i, s[2 * i], s[2 * i + 1], s[2 * u], s[2 * u + 1], Q[i] + phi[i]);  // (3.89)-(3.94)
      ds[2 * i] = f(0) + psi[i](0);
      ds[2 * i + 1] = f(1) + psi[i](1);
    }
  }
  /// D of 6.5.1 per tank (model/cstr.hpp), in deviation coordinates.
  sim::LoopStatus check(double, const double* s) const {
    sim::LoopStatus all;
    for (int i = 0; i < 3; ++i) {
      all = sim::worst_of(all, sim::domain_status(p.domain(i), Vecd<2>(s[2 * i] - p.Cs[i], s[2 * i + 1] - p.Ts[i])));
      if (!all.ok()) return all;
    }
    return all;
  }
};

/// The controller part: the three laws (6.28), each reading its own x_i
/// through LocalState, around the operating point of `model`.
struct CstrControl {
  static constexpr bool infallible = true;  // (6.28) has no status of its own
  CstrCascade model{};  // what the controller knows: the setpoints, and Xi_ii in CstrKnown
  std::array<CstrLaw, 3> laws{};
  Matd<2, 2> T = Matd<2, 2>::Identity();
  double eps = 0.01;  // reaching test max_i |sigma_i| <= eps
  /// When set (a sampled run with --controller-tape): tank i's (t, x_i) and
  /// (Q_i, sigma_i) at every sample, what its firmware image reads and computes.
  std::array<std::shared_ptr<sim::ControllerTape>, 3> tapes{};

  template <class S>
  sim::LoopStatus control(double t, const S* s, S* Q) const {
    S xs[6];  // stacked deviation state (x_1, x_2, x_3)
    for (int i = 0; i < 3; ++i) {
      xs[2 * i] = s[2 * i] - model.Cs[i];
      xs[2 * i + 1] = s[2 * i + 1] - model.Ts[i];
    }
    decentralised_control<2, 1>(laws.data(), GlobalStateView<2, S>(xs, 3), t, Q);
    if constexpr (std::is_same_v<S, double>) {
      for (std::size_t i = 0; i < 3; ++i) {
        if (!tapes[i]) continue;
        const Vecd<2> xi(xs[2 * i], xs[2 * i + 1]);
        const double in[3] = {t, xi(0), xi(1)}, out[2] = {Q[i], laws[i].sigma(xi)(0)};
        tapes[i]->push(in, out);
      }
    }
    return {};
  }
  double sigma(const double* s, int i) const {
    return (T * Vecd<2>(s[2 * i] - model.Cs[i], s[2 * i + 1] - model.Ts[i]))(1);  // sigma_i = z_i2 (6.13)
  }
  bool reached(double, const double* s) const {
    for (int i = 0; i < 3; ++i)
      if (std::abs(sigma(s, i)) > eps) return false;
    return true;
  }
};

/// trajectory.csv's columns, declared once (sim/signals.hpp): recorded from
/// here and documented from here (cstr.cpp: columns_of).
inline const sim::SignalList<CstrPlant, CstrControl>& cstr_signals() {
  using Row = sim::SignalRow<CstrPlant, CstrControl>;
  static const sim::SignalList<CstrPlant, CstrControl> s = [] {
    sim::SignalList<CstrPlant, CstrControl> l = {{"t", "h", "time (the model is in hours)", [](const Row& r) { return r.t; }}};
    for (int i = 0; i < 3; ++i) {
      const std::string n = std::to_string(i + 1);
      l.push_back({"CA" + n, "kmol/m^3", "concentration C_A" + n + " of tank " + n + " (3.89)-(3.94)",
                   [i](const Row& r) { return r.x[2 * i]; }});
      l.push_back({"T" + n, "K", "temperature T_" + n + " of tank " + n + " (3.89)-(3.94)",
                   [i](const Row& r) { return r.x[2 * i + 1]; }});
    }
    for (int i = 0; i < 3; ++i) {
      const std::string n = std::to_string(i + 1);
      l.push_back({"Q" + n, "kJ/h", "heat rate Q_" + n + " into tank " + n + ", the input u_" + n + " of (6.28)",
                   [i](const Row& r) { return r.u[i]; }});
    }
    for (int i = 0; i < 3; ++i) {
      const std::string n = std::to_string(i + 1);
      l.push_back({"sigma" + n, "K",
                   "sliding function sigma_" + n + " = z_" + n + "2 = x_" + n + "2 + K x_" + n +
                       "1 of (6.13), x_" + n + " the deviation from Table 6.2",
                   [i](const Row& r) { return r.law.sigma(r.x, i); }});
    }
    l.push_back({"x_norm", "mixed", "||x||, the deviations of all six states from Table 6.2 (kmol/m^3 and K together)",
                 [](const Row& r) {
                   double n2 = 0.0;
                   for (int i = 0; i < 3; ++i)
                     n2 += std::pow(r.x[2 * i] - r.plant.p.Cs[i], 2) + std::pow(r.x[2 * i + 1] - r.plant.p.Ts[i], 2);
                   return std::sqrt(n2);
                 }});
    return l;
  }();
  return s;
}
/// The loop's Signals part: the declared list, bound when the loop is made.
struct CstrSignals : sim::DeclaredSignals<CstrPlant, CstrControl> {
  CstrSignals() { list = &cstr_signals(); }
};

using CstrLoop = sim::FeedbackLoop<CstrPlant, CstrControl, CstrSignals>;

}  // namespace smc::cases
