// Chapter 7: decentralised SMC of an interconnected system in the
// generalised regular form, the example of section 7.4, (7.40)-(7.45):
// docs/cases.md, grf-interconnected3. The plant and its bounds are
// model/grf_interconnected.hpp; the law of each subsystem is the library's
// GRF SMC (control/grf_smc.hpp: Gamma_i = (d sigma_i/dX_i) G_i of (7.9) by
// autodiff) with the terms of (7.31); each reads X_i only (LocalState).
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "sweep.hpp"
#include "grf_interconnected_case.hpp"
#include "smc/control/grf_interconnected_law.hpp"
#include "smc/control/grf_smc.hpp"
#include "smc/core/autodiff.hpp"
#include "smc/design/domain_check.hpp"
#include "smc/model/grf_interconnected.hpp"
#include "smc/model/interconnected.hpp"
#include "smc/sim/decentralised_control.hpp"
#include "smc/sim/domain_exit.hpp"
#include "smc/sim/feedback_loop.hpp"
#include "smc/sim/grf_law.hpp"
#include "smc/sim/reaching.hpp"

namespace smc::cases {
namespace ch7 {
namespace {

using Ch7Smc = GrfInterconnectedSmc;  // (7.31), control/grf_interconnected_law.hpp

/// The realisation of docs/cases.md, grf-interconnected3, inside the bounds (0.9 of each):
///   H^a_ij = 0.9 Xi^a_ij(X_j) sin(w_ij t + j - 1),  H^b_ij = 0.9 c^b_ij ||X_j|| (cos w_ij t, sin w_ij t),
///   Phi_i = 0.9 rho_i (cos(2t + i - 1), sin(2t + i - 1)),  w_ij = 1 + 0.5 (i - 1) + 0.3 (j - 1).
/// A sweep's sample draws instead (docs/sweeps.md), W random waves bounded by 1
/// with frequencies in [0.5, 5] (the thesis's are 1-2.6):
///   H^a_ij = Xi^a_ij(X_j) Wa_ij(t),  H^b_ij = c^b_ij ||X_j|| (Wb_ij1, Wb_ij2)(t)/sqrt(2),
///   Phi_i = rho_i (Wp_i1, Wp_i2)(t)/sqrt(2).
struct Ch7Realisation {
  GrfInterconnected3 sys{};
  bool enabled = true;
  bool drawn = false;
  std::array<std::array<RandomWave, 3>, kN * kN> Wh{};  // per (i, j): a, b1, b2
  std::array<std::array<RandomWave, 2>, kN> Wp{};
  void draw(sim::SampleStream& s) {
    drawn = true;
    for (auto& ws : Wh)
      for (auto& w : ws) w = s.wave(0.5, 5.0);
    for (auto& ws : Wp)
      for (auto& w : ws) w = s.wave(0.5, 5.0);
  }
  static double w(int i, int j) { return 1.0 + 0.5 * i + 0.3 * j; }
  template <class S>
  Vec<S, 3> H(int i, int j, double t, const Vec<S, 3>& xj) const {
    if (!enabled) return Vec<S, 3>::Zero();
    if (drawn) {
      const auto& W = Wh[static_cast<std::size_t>(kN * i + j)];
      const S b = sys.xi_b(i, j, xj) / std::sqrt(2.0);
      return Vec<S, 3>(sys.xi_a(i, j, xj) * W[0](t), b * W[1](t), b * W[2](t));
    }
    const S b = 0.9 * sys.xi_b(i, j, xj);
    return Vec<S, 3>(0.9 * sys.xi_a(i, j, xj) * std::sin(w(i, j) * t + j), b * std::cos(w(i, j) * t),
                     b * std::sin(w(i, j) * t));
  }
  template <class S>
  Vec<S, 2> Phi(int i, double t, const Vec<S, 3>& xi) const {
    if (!enabled) return Vec<S, 2>::Zero();
    if (drawn) {
      const auto& W = Wp[static_cast<std::size_t>(i)];
      return sys.rho(i, xi) / std::sqrt(2.0) * Vec<S, 2>(S(W[0](t)), S(W[1](t)));
    }
    return 0.9 * sys.rho(i, xi) * Vec<S, 2>(S(std::cos(2.0 * t + i)), S(std::sin(2.0 * t + i)));
  }
};

/// The plant part: (7.40)-(7.45) with the realisation; state (X_1, X_2, X_3),
/// domain GrfInterconnected3::domain (|X_i2| < domain.x2_max).
struct Ch7Plant {
  static constexpr int nx = 3 * kN, nu = 2 * kN;
  GrfInterconnected3 sys{};
  Ch7Realisation real{};
  double x2_max = 1.5;
  template <class S>
  void derivative(double t, const S* x, const S* u, S* dx) const {
    const GlobalStateView<3, S> X(x, kN);
    for (int i = 0; i < kN; ++i) {
      const Vec<S, 3> xi = X.sub(static_cast<std::size_t>(i));
      const GrfSubsystem7 m = sys.subsystem(i);
      const Vec<S, 2> ui(u[2 * i], u[2 * i + 1]);
      Vec<S, 3> d = m.F(t, xi) + m.G(t, xi) * (ui + real.Phi(i, t, xi));  // (7.1)
      for (int j = 0; j < kN; ++j) d += real.H(i, j, t, Vec<S, 3>(X.sub(static_cast<std::size_t>(j))));
      for (int k = 0; k < 3; ++k) dx[3 * i + k] = d(k);
    }
  }
  sim::LoopStatus check(double, const double* x) const {
    const auto D = GrfInterconnected3::domain(x2_max);
    sim::LoopStatus all;
    for (int i = 0; i < kN; ++i) {
      all = sim::worst_of(all, sim::domain_status(D, Vecd<3>(x[3 * i], x[3 * i + 1], x[3 * i + 2])));
      if (!all.ok()) return all;
    }
    return all;
  }
};

/// The controller part: one (7.31) per subsystem, each handed X_i only.
using Ch7Control = sim::DecentralisedControl<kN, 3, 2, sim::GrfSubsystemLaw<Ch7Smc, GrfSubsystem7>>;

/// trajectory.csv's columns, declared once (sim/signals.hpp): X_i, U_i, sigma_i
/// of every subsystem, recorded and documented from here.
using Ch7Row = sim::SignalRow<Ch7Plant, Ch7Control>;
const sim::SignalList<Ch7Plant, Ch7Control>& ch7_signals() {
  static const sim::SignalList<Ch7Plant, Ch7Control> s = [] {
    sim::SignalList<Ch7Plant, Ch7Control> l = {{"t", "s", "time (the thesis gives no unit)", [](const Ch7Row& r) { return r.t; }}};
    for (int i = 0; i < kN; ++i)
      for (int k = 0; k < 3; ++k)
        l.push_back({fmt::format("X{}{}", i + 1, k + 1), "1",
                     fmt::format("state X_{}{} of subsystem {} (7.40)-(7.45)", i + 1, k + 1, i + 1),
                     [i, k](const Ch7Row& r) { return r.x[3 * i + k]; }});
    const char* nth[2] = {"first", "second"};
    for (int i = 0; i < kN; ++i)
      for (int k = 0; k < 2; ++k)
        l.push_back({fmt::format("U{}{}", i + 1, k + 1), "1",
                     fmt::format("{} input of subsystem {}, control (7.31)", nth[k], i + 1),
                     [i, k](const Ch7Row& r) { return r.u[2 * i + k]; }});
    for (int i = 0; i < kN; ++i)
      for (int k = 0; k < 2; ++k)
        l.push_back({fmt::format("sigma{}{}", i + 1, k + 1), "1",
                     fmt::format("{} entry of the sliding function sigma_{} of subsystem {}, sigma_{} = X_{}^b + "
                                 "phi_{}(X_{}^a) (7.6)",
                                 nth[k], i + 1, i + 1, i + 1, i + 1, i + 1, i + 1),
                     [i, k](const Ch7Row& r) { return r.law.sigma(i, r.x)(k); }});
    return l;
  }();
  return s;
}
using Ch7Loop = sim::FeedbackLoop<Ch7Plant, Ch7Control, sim::DeclaredSignals<Ch7Plant, Ch7Control>>;

/// The composite reaching condition (7.30) at (t, x) for the ideal law
/// (sgn(sigma_i) = sigma_i/||sigma_i||, as the proof of Theorem 7.2 reads it)
/// with the plant's realisation: sum_i sigma_i^T sigma_i' / ||sigma_i|| + sum_i zeta_i,
/// <= 0 by (7.39). NaN where some sigma_i = 0 (the condition says nothing there).
double composite_reaching_margin(const Ch7Loop& L, double t, const double* x) {
  Ch7Control ideal = L.controller;
  for (auto& w : ideal.laws) w.smc.law = SwitchingLaw<2>{SwitchingKind::UnitVector, Vecd<2>::Zero()};
  for (auto& tp : ideal.tapes) tp.reset();  // the tapes hold the run's samples only
  std::array<double, Ch7Plant::nu> u{};
  std::array<double, Ch7Plant::nx> dx{};
  if (!ideal.control(t, x, u.data()).ok()) return std::nan("");
  L.plant.derivative(t, x, u.data(), dx.data());
  double sum = 0.0;
  for (int i = 0; i < kN; ++i) {
    const auto& [w, model] = ideal.laws[static_cast<std::size_t>(i)];
    const auto r = w.gammas(model, t, Vecd<3>(x[3 * i], x[3 * i + 1], x[3 * i + 2]));
    const double n = r.sigma.norm();
    if (!(n > 1e-9)) return std::nan("");
    sum += r.sigma.dot(r.J * Vecd<3>(dx[3 * i], dx[3 * i + 1], dx[3 * i + 2])) / n + w.eta(0);
  }
  return sum;
}

void build(const Ch7Params& P, Ch7Loop& L) {
  const GrfInterconnected3 sys{};
  L.plant.sys = sys;
  L.plant.real = Ch7Realisation{sys, P.uncertain};
  L.plant.x2_max = P.x2_max;
  L.controller.reach_eps = P.eps;
  L.controller.singular = "Gamma_i of (7.9) is singular (Assumption 7.1)";
  L.controller.non_finite = "control (7.31) is not finite";
  for (int i = 0; i < kN; ++i) {
    L.controller.laws[static_cast<std::size_t>(i)].smc = grf_interconnected_law(sys, i, P.beta, P.c, P.zeta, P.epsilon, P.eps);
    L.controller.laws[static_cast<std::size_t>(i)].model = sys.subsystem(i);
  }
}

CaseRun run(const Scenario& sc, const Progress& progress) {
  sim::SimConfig cfg = sim_config(sc);
  cfg.progress = progress;
  const auto P = read_params<Ch7Params>(sc);
  Ch7Loop L;
  L.signals.list = &ch7_signals();
  build(P, L);
  if (auto rs = realisation_stream(sc)) L.plant.real.draw(*rs);
  L.sampled = cfg.mode == sim::Mode::Sampled;
  Ch7Loop::State x0{};
  for (int i = 0; i < kN; ++i)
    for (int k = 0; k < 3; ++k) x0[static_cast<std::size_t>(3 * i + k)] = P.x0[i][k];
  const auto D = GrfInterconnected3::domain(P.x2_max);
  for (int i = 0; i < kN; ++i) {
    const Bound* b = D.violated(Vecd<3>(P.x0[i][0], P.x0[i][1], P.x0[i][2]));
    if (b != nullptr)
      throw InputError(fmt::format("{}: X_{}{}(0) = {} is outside the domain: {} = {}",
                                   sc.values.at(fmt::format("initial.X{}{}", i + 1, b->coordinate + 1)).where, i + 1,
                                   b->coordinate + 1, P.x0[i][b->coordinate], b->what, P.x2_max));
  }
  CaseRun r;
  // for the firmware's replay (smc export): one tape per subsystem, each (t, X_i) -> (U_i, sigma_i)
  r.subsystem_tapes = subsystem_tapes_for(sc, cfg, L.columns().size(), "ch7-grf", kN, {"X{i}1", "X{i}2", "X{i}3"},
                                          {"U{i}1", "U{i}2"});
  for (std::size_t i = 0; i < r.subsystem_tapes.size(); ++i) L.controller.tapes[i] = r.subsystem_tapes[i];
  r.result = sim::simulate(L, x0, cfg);
  auto& m = r.metrics;
  double s0 = 0.0;
  for (int i = 0; i < kN; ++i) s0 += L.controller.sigma(i, x0.data()).norm();
  m["sigma0_sum"] = s0;  // sum_i ||sigma_i(0)||
  m["in_domain"] = r.result.reason != sim::StopReason::LeftDomain;
  const auto& res = r.result;
  if (res.rows) {
    add_max_abs_u(m, res, {"U11", "U12", "U21", "U22", "U31", "U32"});
    // the realisation stays inside its bounds along the run (Assumption 7.2)
    double worst = -INFINITY;
    for (std::size_t k = 0; k < res.rows; ++k) {
      std::array<Vecd<3>, kN> X;
      for (int i = 0; i < kN; ++i)
        X[static_cast<std::size_t>(i)] = Vecd<3>(res.at(k, static_cast<std::size_t>(1 + 3 * i)), res.at(k, static_cast<std::size_t>(2 + 3 * i)),
                            res.at(k, static_cast<std::size_t>(3 + 3 * i)));
      const double t = res.at(k, 0);
      for (int i = 0; i < kN; ++i) {
        const auto& xi = X[static_cast<std::size_t>(i)];
        worst = std::max(worst, L.plant.real.Phi(i, t, xi).norm() - L.plant.sys.rho(i, xi));
        for (int j = 0; j < kN; ++j) {
          const auto& xj = X[static_cast<std::size_t>(j)];
          const Vecd<3> h = L.plant.real.H(i, j, t, xj);
          worst = std::max(worst, std::abs(h(0)) - L.plant.sys.xi_a(i, j, xj));
          worst = std::max(worst, h.tail<2>().norm() - L.plant.sys.xi_b(i, j, xj));
        }
      }
    }
    m["realisation_excess_over_bounds"] = worst;  // the largest ||H|| - Xi, ||Phi|| - rho
    // (7.30)/(7.39) along the run, for the ideal law at the recorded states
    double reach = -INFINITY;
    std::array<double, Ch7Plant::nx> x{};
    for (std::size_t k = 0; k < res.rows; ++k) {
      for (std::size_t c = 0; c < x.size(); ++c) x[c] = res.at(k, 1 + c);
      const double v = composite_reaching_margin(L, res.at(k, 0), x.data());
      if (std::isfinite(v)) reach = std::max(reach, v);
    }
    m["reaching_condition_margin"] = reach;  // max of sum_i sigma_i^T sigma_i'/||sigma_i|| + sum_i zeta_i: <= 0  // <= 0: (7.10)-(7.12) hold along the run
  }
  return r;
}

}  // namespace
}  // namespace ch7

using namespace ch7;

SystemDef grf_interconnected_system() {
  SystemDef d;
  d.name = "grf-interconnected";
  d.columns = columns_of(ch7_signals());
  d.params = schema_of<Ch7Params>();
  d.error_columns = {"X11", "X12", "X13", "X21", "X22", "X23", "X31", "X32", "X33"};  // final_state_norm
  for (int i = 1; i <= kN; ++i)
    for (int k = 1; k <= 3; ++k) d.initial_set.push_back({fmt::format("initial.X{}{}", i, k), -0.2, 0.2});  // |X_i2| <= 0.7 < 1.5
  d.random_realisation = true;
  d.run = run;
  d.verify = verify;
  // smc export: one image per subsystem, (7.31) on X_i (firmware/laws/grf_interconnected.hpp)
  FirmwareLaw fw;
  fw.header = "grf_interconnected.hpp";
  fw.constants = [](const Scenario& sc) {
    const auto P = read_params<Ch7Params>(sc);
    return fw_number("beta", P.beta, "design.beta: beta_i of phi_i (7.6)") +
           fw_number("c", P.c, "design.c: c_i of phi_i (7.6)") +
           fw_number("zeta", P.zeta, "controller.zeta: zeta_i of (7.31)") +
           fw_number("epsilon", P.epsilon, "controller.epsilon: epsilon_j of (7.31)") +
           fw_number("eps", P.eps, "controller.eps: element-wise boundary layer of sgn(sigma_i)") +
           fmt::format("inline constexpr int kSubsystems = {};  // one image per subsystem: -DSMC_SUBSYSTEM=1..{}\n", kN,
                       kN);
  };
  fw.subsystems = [](const Scenario&) { return kN; };
  d.firmware = fw;
  FigurePanel u{{"U{i}1", "U{i}2"}, "$U_i$ (solid: 1st, dashed: 2nd input)"},
      s{{"sigma{i}1", "sigma{i}2"}, "$\\sigma_i$ (solid: 1st, dashed: 2nd row)"};
  u.styles = s.styles = {"-", "--"};  // one colour per subsystem i
  d.figures = {
      {"fig7_1_states.png", "Fig. 7.1: states of (7.40)-(7.45) under (7.31)",
       {{{"X1{i}"}, "$X_1$"}, {{"X2{i}"}, "$X_2$"}, {{"X3{i}"}, "$X_3$"}}},
      {"fig7_2_control_sliding.png", "Fig. 7.2: controls (7.31) and sliding functions (7.6)", {u, s}},
      phase_portrait("ch7_phase.png", "phase portrait of each subsystem (7.40)-(7.45)", "X{i}1", "$X_{i1}$", "X{i}2",
                     "$X_{i2}$", "subsystem {i}"),
  };
  return d;
}

SMC_REGISTER_SYSTEM(grf_interconnected_system);

}  // namespace smc::cases
