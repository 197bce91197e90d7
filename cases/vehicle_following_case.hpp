// Chapter 8's case, shared by its run (cases/vehicle_following.cpp) and its
// conditions (cases/vehicle_following_conditions.cpp): the parameters, the
// realisation of the uncertainty, the plant (8.50)-(8.52) and one (8.33) per car.
#pragma once

#include <array>
#include <cmath>
#include <string>

#include <fmt/format.h>

#include "smc/sim/sample.hpp"
#include "registry.hpp"
#include "smc/control/vehicle_following_law.hpp"
#include "smc/design/domain_check.hpp"
#include "smc/model/interconnected.hpp"
#include "smc/model/vehicle_following.hpp"
#include "smc/sim/decentralised_control.hpp"
#include "smc/sim/domain_exit.hpp"
#include "smc/sim/feedback_loop.hpp"
#include "smc/sim/signals.hpp"

namespace smc::cases::ch8 {

using Sys = VehicleFollowing3;
constexpr int kN = Sys::N;
using X5 = Vecd<5>;

struct Ch8Params {
  SimParams sim;
  double v0 = 0, ts = 0, k1 = 0, k2 = 0, n = 0, eps = 0, k_hat = 0, scale = 0, r_min = 0;
  double K[kN] = {}, alpha[kN] = {}, zeta0[kN] = {}, zeta1[kN] = {}, mass_factor[kN] = {}, w[kN] = {};
  bool uncertain = true;
  double x0[kN][5] = {};
  template <class V>
  void visit(V& v) {
    sim.visit(v);
    v.number("road.v0", v0, "m/s", "speed of vehicle 0 (straight ahead)", positive("v0 > 0"));
    v.number("road.ts", ts, "s", "headway t_s of the spacing policy (8.48)", positive("t_s > 0"));
    v.number("design.k1", k1, "1", "k_i1 of phi_i (8.54)", positive("k_i1 > 0"));
    v.number("design.k2", k2, "1", "k_i2 of phi_i (8.54)", positive("k_i2 > 0"));
    v.number("controller.n", n, "1", "n_i of (8.33) and (8.35)", positive("n_i > 0"));
    v.number("controller.eps", eps, "1",
             "element-wise boundary layer of sgn(sigma_i); the reaching test max |sigma| <= eps",
             positive("the boundary layer (3.45) needs eps > 0"));
    for (int i = 0; i < kN; ++i) {
      const int c = i + 1;
      v.number(fmt::format("design.K{}", c), K[i], "1", fmt::format("K_{} of V_{} (8.59), Theorem 8.1", c, c),
               positive("K_i > 0"));
      v.number(fmt::format("controller.alpha{}", c), alpha[i], "1", fmt::format("alpha_{} of Assumption 8.2 (8.6)", c),
               [](double a) { return a >= 0 ? std::string() : std::string("Assumption 8.2 needs alpha_i >= 0"); });
      v.number(fmt::format("controller.zeta0_{}", c), zeta0[i], "1",
               fmt::format("zeta_{} = zeta0_{} + zeta1_{} ||x_{}|| of (8.33)", c, c, c, c), positive("zeta_i > 0"));
      v.number(fmt::format("controller.zeta1_{}", c), zeta1[i], "1", fmt::format("see controller.zeta0_{}", c),
               [](double a) { return a >= 0 ? std::string() : std::string("must be >= 0"); });
      v.number(fmt::format("uncertainty.mass_factor{}", c), mass_factor[i], "1",
               fmt::format("m^_{} = mass_factor{} m_{} in the actual g^_{}", c, c, c, c), positive("a mass > 0"));
      v.number(fmt::format("uncertainty.w{}", c), w[i], "rad/s", fmt::format("frequency of psi_{}^b", c),
               [](double a) { return std::isfinite(a) ? std::string() : std::string("must be finite"); });
    }
    v.number("uncertainty.k_hat", k_hat, "s", "k^ of the actual g^_i (steering rate into force)",
             [](double a) { return a >= 0 ? std::string() : std::string("must be >= 0"); });
    v.number("uncertainty.scale", scale, "1", "||psi_i^b|| = scale delta^b_i", [](double a) {
      return a >= 0 && a <= 1 ? std::string() : std::string("must be in [0, 1]: (8.4) bounds psi_i^b by delta^b_i");
    });
    v.flag("uncertainty.enabled", uncertain, "actual g^_i and psi_i^b (docs/cases.md, ch8-platoon3); off: g^_i = g_i, psi^b = 0");
    for (int i = 0; i < kN; ++i)
      for (int k = 0; k < 5; ++k)
        v.number(fmt::format("initial.x{}{}", i + 1, k + 1), x0[i][k], k == 2 || k == 4 ? "rad" : k == 3 ? "m/s" : "m",
                 fmt::format("x_{}{}(0)", i + 1, k + 1));
    v.number("verify.r_min", r_min, "1", "Theorem 8.1, (8.56)-(8.57) and Assumption 8.3 are asked where ||x_i^a|| > r_min (their functions are 0/0 at 0)",
             positive("r_min > 0"));
  }
};

using Ch8Smc = VehicleFollowingSmc;  // (8.33)-(8.34), control/vehicle_following_law.hpp

/// The realisation of docs/cases.md, ch8-platoon3: the actual input matrix g^_i
/// (mass m^_i, factor k^) and psi_i^b = scale delta^b_i (cos(w_i t + i - 1), sin(w_i t + i - 1)).
struct Ch8Realisation {
  Sys sys{};
  bool enabled = true;
  double m_hat[kN] = {}, k_hat = 0.0, w[kN] = {}, scale = 0.9;
  /// A sweep's sample (docs/sweeps.md): psi_i^b = delta^b_i (W_i1, W_i2)(t)/sqrt(2),
  /// random waves bounded by 1 with frequencies in [0.25, 2] rad/s (the
  /// thesis's 0.5-0.9); g^_i stays the scenario's (sweep the mass factors with --set).
  bool drawn = false;
  std::array<std::array<RandomWave, 2>, kN> W{};
  void draw(sim::SampleStream& s) {
    drawn = true;
    for (auto& ws : W)
      for (auto& x : ws) x = s.wave(0.25, 2.0);
  }
  template <class S>
  Mat<S, 2, 2> g_actual(int i, const Vec<S, 5>& x) const {
    return enabled ? sys.g_actual(x, m_hat[i], k_hat) : Mat<S, 2, 2>(sys.g(i).cast<S>());
  }
  template <class S>
  Vec<S, 2> psi_b(int i, double t, const std::array<Vec<S, 5>, kN>& X) const {
    if (!enabled) return Vec<S, 2>::Zero();
    if (drawn) {
      const auto& Wi = W[static_cast<std::size_t>(i)];
      const S b = sys.delta_b(i, X) / std::sqrt(2.0);
      return Vec<S, 2>(b * Wi[0](t), b * Wi[1](t));
    }
    const S b = scale * sys.delta_b(i, X);
    return Vec<S, 2>(b * std::cos(w[i] * t + i), b * std::sin(w[i] * t + i));
  }
};

template <class S>
std::array<Vec<S, 5>, kN> cars(const S* x) {
  std::array<Vec<S, 5>, kN> X;
  const GlobalStateView<5, S> V(x, kN);
  for (int i = 0; i < kN; ++i) X[static_cast<std::size_t>(i)] = V.sub(static_cast<std::size_t>(i));
  return X;
}

/// The plant: (8.50)-(8.52) with the actual g^_i and psi^b; the domain D_1 x D_2 x D_3 (8.53).
struct Ch8Plant {
  static constexpr int nx = 5 * kN, nu = 2 * kN;
  Sys sys{};
  Ch8Realisation real{};
  template <class S>
  void derivative(double t, const S* x, const S* u, S* dx) const {
    const auto X = cars(x);
    for (int i = 0; i < kN; ++i) {
      const auto& xi = X[static_cast<std::size_t>(i)];
      const Vec<S, 5> prev = i > 0 ? X[static_cast<std::size_t>(i - 1)] : Vec<S, 5>::Zero();
      const Vec<S, 3> da = sys.fa(i, xi) + sys.psi_a(i, xi, prev);                                       // (8.50), (8.52)
      const Vec<S, 2> db = real.g_actual(i, xi) * Vec<S, 2>(u[2 * i], u[2 * i + 1]) + real.psi_b(i, t, X);  // (8.51)
      for (int k = 0; k < 3; ++k) dx[5 * i + k] = da(k);
      for (int k = 0; k < 2; ++k) dx[5 * i + 3 + k] = db(k);
    }
  }
  sim::LoopStatus check(double, const double* x) const {
    const auto D = sys.domain();
    sim::LoopStatus all;
    for (int i = 0; i < kN; ++i) {
      all = sim::worst_of(all, sim::domain_status(D, X5(Eigen::Map<const X5>(x + 5 * i))));
      if (!all.ok()) return all;
    }
    return all;
  }
};

/// The controller: one (8.33) per car, each handed x_i only.
using Ch8Control = sim::DecentralisedControl<kN, 5, 2, Ch8Smc>;

/// trajectory.csv's columns (cases/vehicle_following.cpp).
const sim::SignalList<Ch8Plant, Ch8Control>& ch8_signals();
using Ch8Loop = sim::FeedbackLoop<Ch8Plant, Ch8Control, sim::DeclaredSignals<Ch8Plant, Ch8Control>>;

/// beta_{i+1} of (8.18) that car i's law carries: its follower's (0 for the last car).
double next_beta(const std::array<design::Supremum<3>, kN>& beta, int i);
/// The loop of the parameters: the model, the realisation, the laws (8.33)
/// with the beta_i of (8.18) computed over D_i^a.
void build(const Ch8Params& P, Ch8Loop& L, std::array<design::Supremum<3>, kN>& beta);
/// The scenario's run in the loop L (built here); the metrics along it.
CaseRun run_case(const Scenario& sc, const Progress& progress, Ch8Loop& L);
/// smc verify: the conditions of sections 8.3-8.5 (cases/vehicle_following_conditions.cpp).
VerifyReport verify(const Scenario& sc);

}  // namespace smc::cases::ch8
