// The highway platoon of section 6.5.2: N vehicles (model/vehicle.hpp: plant
// (3.95)-(3.97), design form (6.65) errata-corrected, domain (6.72), the
// bounds of the uncertainty) under the decentralised SMC (6.28) per vehicle,
// as the generic loop's three parts (sim/feedback_loop.hpp) with a run-time
// number of vehicles.
#pragma once

#include <algorithm>
#include <cmath>
#include <memory>
#include <type_traits>
#include <string>
#include <vector>

#include "smc/control/decentralised_smc.hpp"
#include "smc/control/platoon_law.hpp"
#include "smc/control/super_twisting.hpp"
#include "smc/model/interconnected.hpp"
#include "smc/model/vehicle.hpp"
#include "smc/sim/controller_tape.hpp"
#include "smc/sim/domain_exit.hpp"
#include "smc/model/random_wave.hpp"
#include "smc/sim/feedback_loop.hpp"
#include "smc/sim/sample.hpp"
#include "smc/sim/signals.hpp"
#include "v2v_network.hpp"

namespace smc::cases {

// The law (6.28) of each vehicle: control/platoon_law.hpp (PlatoonLaw, platoon_law).

/// Per-scalar workspace of N vehicles: x of (6.62)-(6.64) and z = T x. The
/// double path's is preallocated (no allocation per step); another scalar's
/// (the Jacobian's autodiff) is made per evaluation.
template <class S>
struct PlatoonWork {
  std::vector<S> x;
  std::vector<Vec<S, 3>> z;
  void resize(std::size_t n) {
    if (x.size() == 3 * n) return;
    x.assign(3 * n, S(0.0));
    z.assign(n, Vec<S, 3>::Zero());
  }
  /// x and z from the physical state (xi_i, v_i, f_i) of every vehicle.
  void fill(const Vehicle& p, const Matd<3, 3>& T, std::size_t n, const S* s) {
    resize(n);
    const Mat<S, 3, 3> Ts = T.template cast<S>();
    for (std::size_t i = 0; i < n; ++i) {
      const Vec<S, 3> xi = p.error(s[3 * i], s[3 * i + 1], s[3 * i + 2]);
      for (int k = 0; k < 3; ++k) x[3 * i + static_cast<std::size_t>(k)] = xi(k);
      z[i] = Ts * xi;
    }
  }
};
template <class S>
PlatoonWork<S>& platoon_work(PlatoonWork<double>& mine, PlatoonWork<S>& local) {
  if constexpr (std::is_same_v<S, double>) return mine;
  else return local;
}

/// The plant part: N vehicles (3.95)-(3.97), physical state (xi_i, v_i, f_i),
/// with the realisation of docs/cases.md, ahs-platoon6 inside the model's bounds
/// (matched phi_i at the input, mismatched psi_i = T^{-1} delta_i), and the
/// domain D_1 x ... x D_N of (6.72).
struct PlatoonPlant {
  static constexpr int nx = sim::kRuntimeSize, nu = sim::kRuntimeSize;
  std::size_t N = 6;
  Vehicle p{};
  Matd<3, 3> T = Matd<3, 3>::Identity(), Tinv = Matd<3, 3>::Identity();
  PlatoonBounds bounds{};
  bool uncertain = true;
  /// A sweep's sample (docs/sweeps.md): per vehicle, random waves bounded
  /// by 1 (frequencies in [0.5, 5] rad/s; the thesis's 1-3.75) at the full
  /// bounds: phi_i = rho_i W_i0(t), delta_i = (b^a_i (W_i1, W_i2)(t)/sqrt(2), b^b_i W_i3(t)).
  std::vector<std::array<RandomWave, 4>> W;
  void draw(sim::SampleStream& st) {
    W.resize(N);
    for (auto& ws : W)
      for (auto& w : ws) w = st.wave(0.5, 5.0);
  }
  mutable PlatoonWork<double> w_;

  std::size_t states() const { return 3 * N; }
  std::size_t inputs() const { return N; }
  template <class S>
  void derivative(double t, const S* s, const S* u, S* ds) const {
    PlatoonWork<S> local;
    PlatoonWork<S>& w = platoon_work<S>(w_, local);
    if (uncertain) w.fill(p, T, N, s);
    const Mat<S, 3, 3> Ti = Tinv.template cast<S>();
    for (std::size_t i = 0; i < N; ++i) {
      const S v = s[3 * i + 1], f = s[3 * i + 2];
      const S v_prev = i == 0 ? S(p.v0) : s[3 * (i - 1) + 1];  // the leader drives at v0
      S phi = S(0.0);
      Vec<S, 3> psi = Vec<S, 3>::Zero();
      if (uncertain && !W.empty()) {
        const auto& Wi = W[i];
        phi = bounds.rho(i, t, w.z[i]) * Wi[0](t);
        const S ba = bounds.delta(i, false, t, w.z.data()), bb = bounds.delta(i, true, t, w.z.data());
        const S ca = ba / std::sqrt(2.0);
        psi = Ti * Vec<S, 3>(ca * Wi[1](t), ca * Wi[2](t), bb * Wi[3](t));
      } else if (uncertain) {
        const double ti = static_cast<double>(i);
        phi = 0.9 * bounds.rho(i, t, w.z[i]) * std::sin(2.0 * t + ti);  // matched, i = 1.. -> i - 1
        // w_i = 1 + 0.3 (i - 1) for the six cars; cycled beyond six (docs/cases.md)
        const double wi = 1.0 + 0.3 * static_cast<double>(i % 6);
        const S ba = bounds.delta(i, false, t, w.z.data()), bb = bounds.delta(i, true, t, w.z.data());
        const Vec<S, 3> delta(0.9 * ba * std::cos(wi * t), 0.9 * ba * std::sin(wi * t), 0.9 * bb * std::sin(1.5 * wi * t + 0.5));
        psi = Ti * delta;  // mismatched, x-coordinates
      }
      const Vec<S, 3> d = p.dynamics(v, v_prev, f, u[i], phi);  // (3.95)-(3.97), matched phi_i at the input
      ds[3 * i] = d(0) + psi(0) + p.beta * psi(1);
      ds[3 * i + 1] = d(1) + psi(1);
      ds[3 * i + 2] = d(2) + 1000.0 * psi(2);
    }
  }
  /// D = D_1 x ... x D_N of (6.72) (model/vehicle.hpp).
  sim::LoopStatus check(double, const double* s) const {
    const BoxDomain<3, 1> D = p.domain();
    sim::LoopStatus all;
    for (std::size_t i = 0; i < N; ++i) {
      all = sim::worst_of(all, sim::domain_status(D, p.error(s[3 * i], s[3 * i + 1], s[3 * i + 2])));
      if (!all.ok()) return all;
    }
    return all;
  }
};

/// The controller part: (6.28) per vehicle, each law reading its own x_i
/// through LocalState; the reaching test max_i |sigma_i| <= eps.
struct PlatoonControl {
  static constexpr bool infallible = true;  // (6.28) has no status of its own
  std::size_t N = 6;
  Vehicle p{};  // what the controller knows: the error coordinates (6.62)-(6.64)
  Matd<3, 3> T = Matd<3, 3>::Identity();
  std::vector<PlatoonLaw> laws;
  double eps = 0.05;
  mutable PlatoonWork<double> w_;
  /// When set (a sampled run with --controller-tape): vehicle i's (t, x_i) and
  /// (u_i, sigma_i) at every sample, what its firmware image reads and computes.
  std::vector<std::shared_ptr<sim::ControllerTape>> tapes;
  /// controller.law = super-twisting (sampled only, docs/super-twisting.md):
  /// per vehicle u_i = 220 - B2^{-1}(A3 z_a + A4 z_b + known - w_i), w_i of (ST)
  /// on sigma_i = z_i^b; v_i is the law's memory (one sample per call of
  /// control, FeedbackLoop::sample; a repeated t starts again from the v before it).
  bool super_twisting = false;
  std::vector<PlatoonLaw> sta_laws;  // laws' parts on sigma_i only: Gamma^b_ii, not the follower's Gamma^b_(i+1)i
  SuperTwisting<1> sta{};
  double Ts = 0.01;
  mutable std::vector<double> sta_v, sta_v_before;
  mutable double sta_t = -INFINITY;
  /// network.v2v = on (sampled only, docs/v2v.md): vehicle i > 1 also cancels
  /// its predecessor's effect on sigma_i, [T Xi_i(i-1)(x^_(i-1))]^b of (6.65),
  /// with x^ the last state the V2V link delivered (V2VNetwork; 0 before the
  /// first packet, where the law is the decentralised one).
  bool v2v = false;
  mutable V2VNetwork net;
  /// With super-twisting: every sample's t and the N cancelled couplings
  /// gamma^_i, so that the run's perturbation d_i = sigma_i' - w_i can be
  /// measured (platoon.cpp); off otherwise.
  bool log_gamma = false;
  mutable std::vector<double> gamma_log;

  template <class S>
  sim::LoopStatus control(double t, const S* s, S* u) const {
    PlatoonWork<S> local;
    PlatoonWork<S>& w = platoon_work<S>(w_, local);
    w.fill(p, T, N, s);
    if constexpr (std::is_same_v<S, double>) {
      if (super_twisting) {
        super_twisting_control(t, w, u);
        quasi_decentralised(t, w, u);
        tape(t, w, u);
        return {};
      }
    }
    decentralised_control<3, 1>(laws.data(), GlobalStateView<3, S>(w.x.data(), N), t, u);  // (6.28): x_i only
    if constexpr (std::is_same_v<S, double>) {
      quasi_decentralised(t, w, u);
      tape(t, w, u);
    }
    return {};
  }
  /// The V2V term: u_i -= B2^{-1} [T Xi_i(i-1)(x^_(i-1))]^b for every vehicle
  /// with a predecessor (the first follows the leader, whose error is 0).
  void quasi_decentralised(double t, const PlatoonWork<double>& w, double* u) const {
    if (!v2v) return;
    net.step(t, w.x.data());  // this sample's packets out, the delayed ones in
    if (log_gamma) gamma_log.push_back(t), gamma_log.push_back(0.0);  // vehicle 1 follows the leader
    for (std::size_t i = 1; i < N; ++i) {
      const double gamma = T.row(2).dot(p.Xi_prev(net.held(i)));  // (6.65): Xi_i(i-1) = (-x_(i-1)2, 0, 0)
      u[i] -= gamma / laws[i].B2(0, 0);
      if (log_gamma) gamma_log.push_back(gamma);
    }
  }
  /// The super-twisting step of every vehicle, each on its own x_i.
  void super_twisting_control(double t, const PlatoonWork<double>& w, double* u) const {
    if (sta_v.size() != N) sta_v.assign(N, 0.0), sta_v_before.assign(N, 0.0);
    if (t == sta_t) sta_v = sta_v_before;  // the same sample again
    sta_v_before = sta_v;
    sta_t = t;
    const GlobalStateView<3, double> x(w.x.data(), N);
    for (std::size_t i = 0; i < N; ++i) {
      Vecd<1> vi(sta_v[i]);
      u[i] = sta_laws[i].control_given<double>(t, x.local(i), [&](const Vecd<1>& zb) { return sta.step<double>(zb, Ts, vi); })(0);
      sta_v[i] = vi(0);
    }
  }
  void tape(double t, const PlatoonWork<double>& w, const double* u) const {
    for (std::size_t i = 0; i < tapes.size(); ++i) {
      const Vecd<3> xi(w.x[3 * i], w.x[3 * i + 1], w.x[3 * i + 2]);
      const double in[4] = {t, xi(0), xi(1), xi(2)}, out[2] = {u[i], laws[i].sigma(xi)(0)};
      tapes[i]->push(in, out);
    }
  }
  bool reached(double, const double* s) const {
    w_.fill(p, T, N, s);
    for (std::size_t i = 0; i < N; ++i)
      if (std::abs(w_.z[i](2)) > eps) return false;
    return true;
  }
};

/// What the columns of one output row read, computed once per row: x and z
/// of every vehicle (the controller's workspace) and the aggregates over all N.
struct PlatoonRowContext {
  const PlatoonWork<double>& w;
  double x_norm = 0.0, max_abs_sigma = 0.0, min_margin = INFINITY, max_abs_u = 0.0;
  PlatoonRowContext(const PlatoonPlant& pl, const PlatoonControl& ctl, double, const double* s, const double* u)
      : w(ctl.w_) {
    ctl.w_.fill(pl.p, ctl.T, ctl.N, s);
    double xn = 0.0;
    for (std::size_t i = 0; i < ctl.N; ++i) {
      for (std::size_t k = 0; k < 3; ++k) xn += w.x[3 * i + k] * w.x[3 * i + k];
      max_abs_sigma = std::max(max_abs_sigma, std::abs(w.z[i](2)));
      min_margin = std::min(min_margin, s[3 * i] - safe_distance(pl.p, s, i));
      max_abs_u = std::max(max_abs_u, std::abs(u[i]));
    }
    x_norm = std::sqrt(xn);
  }
  /// xi_d0 + beta v_i (6.61).
  static double safe_distance(const Vehicle& p, const double* s, std::size_t i) { return p.xi_d0 + p.beta * s[3 * i + 1]; }
};

/// trajectory.csv's columns, declared once (sim/signals.hpp): per recorded
/// vehicle x_i, then gap, speed, force, input, sigma and the safe distance
/// (6.61); over all vehicles ||x||, max |sigma|, the smallest spacing margin
/// and max |u|.
using PlatoonSignalLayout = sim::SignalLayout<PlatoonPlant, PlatoonControl, PlatoonRowContext>;
inline const PlatoonSignalLayout& platoon_signal_layout() {
  using Row = sim::SignalRow<PlatoonPlant, PlatoonControl, PlatoonRowContext>;
  using Each = sim::PerSubsystem<PlatoonPlant, PlatoonControl, PlatoonRowContext>;
  using One = sim::Signal<PlatoonPlant, PlatoonControl, PlatoonRowContext>;
  static const PlatoonSignalLayout l = {{
      One{"t", "s", "time", [](const Row& r) { return r.t; }},
      Each{{{"x{i}1", "m", "spacing error of vehicle {i}: gap minus the safe distance (6.61), (6.62)",
             [](const Row& r, std::size_t i) { return r.ctx.w.x[3 * i]; }},
            {"x{i}2", "m/s", "speed error of vehicle {i}, v_{i} - v0 (6.63)",
             [](const Row& r, std::size_t i) { return r.ctx.w.x[3 * i + 1]; }},
            {"x{i}3", "kN", "force error of vehicle {i}, (f_{i} - A_p v0^2 - d)/1000 (6.64)",
             [](const Row& r, std::size_t i) { return r.ctx.w.x[3 * i + 2]; }}}},
      Each{{{"gap{i}", "m", "gap xi_{i} from vehicle {i} to the vehicle ahead (3.95)",
             [](const Row& r, std::size_t i) { return r.x[3 * i]; }},
            {"v{i}", "m/s", "speed v_{i} of vehicle {i} (3.96)", [](const Row& r, std::size_t i) { return r.x[3 * i + 1]; }},
            {"f{i}", "N", "engine force f_{i} of vehicle {i} (3.97)", [](const Row& r, std::size_t i) { return r.x[3 * i + 2]; }},
            {"u{i}", "N", "engine command u_{i} = 220 + (6.28) of vehicle {i}", [](const Row& r, std::size_t i) { return r.u[i]; }},
            {"sigma{i}", "mixed",
             "sliding function sigma_{i} = z_{i}3 = k1 x_{i}1 + k2 x_{i}2 + x_{i}3, the last row of T_{i} (6.6) (the "
             "thesis: k = 13, 20.79), (6.13)",
             [](const Row& r, std::size_t i) { return r.ctx.w.z[i](2); }},
            {"safe{i}", "m", "safe distance xi_d0 + beta v_{i} of vehicle {i} (6.61)",
             [](const Row& r, std::size_t i) { return PlatoonRowContext::safe_distance(r.plant.p, r.x, i); }}}},
      One{"x_norm", "mixed", "||x|| over all vehicles' x_{i} (m, m/s, kN together)", [](const Row& r) { return r.ctx.x_norm; }},
      One{"max_abs_sigma", "mixed", "max over vehicles of |sigma_{i}|", [](const Row& r) { return r.ctx.max_abs_sigma; }},
      One{"min_spacing_margin", "m", "min over vehicles of gap minus safe distance (6.61)",
          [](const Row& r) { return r.ctx.min_margin; }},
      One{"max_abs_u", "N", "max over vehicles of |u_{i}|", [](const Row& r) { return r.ctx.max_abs_u; }},
  }};
  return l;
}

/// The loop's Signals part: the layout expanded for the recorded vehicles
/// (min(N, platoon.record_vehicles)); copies share the list.
struct PlatoonSignals : sim::DeclaredSignals<PlatoonPlant, PlatoonControl, PlatoonRowContext> {
  std::shared_ptr<const sim::SignalList<PlatoonPlant, PlatoonControl, PlatoonRowContext>> expanded;
  void record_vehicles(std::size_t n) {
    expanded = std::make_shared<const sim::SignalList<PlatoonPlant, PlatoonControl, PlatoonRowContext>>(
        platoon_signal_layout().expand(n));
    list = expanded.get();
  }
};

using PlatoonLoop = sim::FeedbackLoop<PlatoonPlant, PlatoonControl, PlatoonSignals>;

class Scenario;
/// The loop of a scenario (cases/platoon.cpp): the design (6.6)-(6.7) by
/// place, the bounds, the laws; throws InputError for a design that fails.
void build_platoon(const Scenario& sc, PlatoonLoop& L);
/// The initial state of docs/cases.md, ahs-platoon6, cycled beyond six vehicles.
PlatoonLoop::State platoon_initial_state(const PlatoonLoop& L);

}  // namespace smc::cases
