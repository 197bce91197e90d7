// The highway platoon of section 6.5.2: N vehicles (model/vehicle.hpp: plant
// (3.95)-(3.97), design form (6.65) errata-corrected, domain (6.72)) under
// the decentralised SMC (6.28) per vehicle.
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "smc/control/decentralised_smc.hpp"
#include "smc/model/interconnected.hpp"
#include "smc/model/vehicle.hpp"
#include "smc/sim/domain_exit.hpp"
#include "smc/sim/simulate.hpp"

namespace smc::cases {

/// One term of an interconnection bound: c * shape(z_source), contributing to
/// the a- or b-part bound of subsystem `target` (0-based indices).
struct BoundTerm {
  enum class Shape { CosSqNorm, SinSqNorm, Abs, AbsSumPlusAbs };
  int target = 0, source = 0;
  bool b_part = false;
  Shape shape = Shape::Abs;
  double c = 0.0;
  int k1 = 0, k2 = 0;  // components of z_source
  double c2 = 0.0;
  int k3 = 0;
  template <class T>
  T eval(const Vec<T, 3>& z) const {
    using std::abs;
    using std::cos;
    using std::sin;
    using std::sqrt;
    const T n = sqrt(z(0) * z(0) + z(1) * z(1) + z(2) * z(2));
    switch (shape) {
      case Shape::CosSqNorm: { const T cz = cos(z(k1)); return c * cz * cz * n; }
      case Shape::SinSqNorm: { const T sz = sin(z(k1)); return c * sz * sz * n; }
      case Shape::Abs: return c * abs(z(k1));
      case Shape::AbsSumPlusAbs: return c * abs(z(k1) + z(k2)) + c2 * abs(z(k3));
    }
    return T(0.0);
  }
};

/// Known effects of x_i, b-rows in z: Gamma^b_ii(z_i) + Gamma^b_(i+1)i(z_i).
struct PlatoonKnown {
  Matd<3, 3> T = Matd<3, 3>::Identity(), Tinv = Matd<3, 3>::Identity();
  double q1 = 0.0, q2 = 0.0;  // Xi_ii = (q1 x2^2, q2 x2^2, 0)
  bool has_follower = false;
  template <class S>
  Vec<S, 1> operator()(double, const Vec<S, 3>& z) const {
    const Vec<S, 3> x = Tinv.template cast<S>() * z;
    const S x2s = x(1) * x(1);
    S g = T(2, 0) * q1 * x2s + T(2, 1) * q2 * x2s;  // [T Xi_ii]^b
    if (has_follower) g += T(2, 0) * (-x(1));      // [T Xi_(i+1)i]^b, Xi = (-x_i2, 0, 0)
    return Vec<S, 1>(g);
  }
};
/// rho_i of (6.66)-(6.71): a |x1 + x2| + b |x3|, x = T^{-1} z.
struct PlatoonRho {
  Matd<3, 3> Tinv = Matd<3, 3>::Identity();
  double a = 0.0, b = 0.0;
  template <class S>
  S operator()(double, const Vec<S, 3>& z) const {
    using std::abs;
    const Vec<S, 3> x = Tinv.template cast<S>() * z;
    return a * abs(x(0) + x(1)) + b * abs(x(2));
  }
};
/// sum_j mu_ji(t, z_i): the superposition terms whose source is this vehicle.
struct PlatoonMu {
  const BoundTerm* terms = nullptr;
  int n = 0;
  template <class S>
  S operator()(double, const Vec<S, 3>& z) const {
    S s = S(0.0);
    for (int k = 0; k < n; ++k) s += terms[k].eval(z);
    return s;
  }
};
struct PlatoonZeta {
  double base = 200.0, c = 0.0;
  template <class S>
  S operator()(double, const Vec<S, 3>& z) const {
    using std::sqrt;
    return base + c * sqrt(z(0) * z(0) + z(1) * z(1) + z(2) * z(2));
  }
};
using PlatoonLaw = DecentralisedSmc<3, 1, PlatoonKnown, PlatoonRho, PlatoonMu, PlatoonZeta>;

/// nu_2 of the printed delta_2^b (six cars): 0.32 sin^2(z22) ||z1|| + 0.192 sin^2(z22 z33) ||z3||,
/// the coupling part of the bound that (6.28) cannot take from z_2 alone.
template <class S>
S printed6_nu(std::size_t i, const Vec<S, 3>* z) {
  using std::sin;
  if (i != 1) return S(0.0);
  const S s1 = sin(z[1](1)), s2 = sin(z[1](1) * z[2](2));
  return 0.32 * (s1 * s1) * z[0].norm() + 0.192 * (s2 * s2) * z[2].norm();
}

/// Closed loop with N vehicles; physical state (xi_i, v_i, f_i) per vehicle.
/// The right-hand side is written once, templated on the scalar: double for
/// the integrators, autodiff for the stiff solver's Jacobian (sim/ad_jacobian.hpp).
struct PlatoonLoop {
  using State = std::vector<double>;
  std::size_t N = 6;
  Vehicle p{};  // every vehicle alike
  Matd<3, 3> T = Matd<3, 3>::Identity(), Tinv = Matd<3, 3>::Identity();
  std::vector<PlatoonLaw> laws;
  std::vector<BoundTerm> terms;                    // all bound terms (a and b)
  std::vector<std::vector<int>> terms_to;          // per target: term indices
  std::vector<std::vector<BoundTerm>> mu_out;      // per source: its b-terms (for the laws)
  bool printed_nu = false;                         // the coupling part nu_2 of the printed six-car bounds
  bool uncertain = true;
  double eps = 0.05;
  std::size_t record_vehicles = 6;
  bool sampled = false;        // sim.mode = sampled: u_held between samples
  std::vector<double> u_held;  // the held controls

  /// Per-scalar workspace: x of (6.62)-(6.64), z = T x, the controls.
  template <class S>
  struct Work {
    std::vector<S> x, u;
    std::vector<Vec<S, 3>> z;
    void resize(std::size_t n) {
      x.assign(3 * n, S(0.0));
      u.assign(n, S(0.0));
      z.assign(n, Vec<S, 3>::Zero());
    }
  };
  mutable Work<double> w_;  // the double path's (preallocated: no allocation per step)

  void finish_setup() {
    terms_to.assign(N, {});
    for (std::size_t k = 0; k < terms.size(); ++k) terms_to[static_cast<std::size_t>(terms[k].target)].push_back(static_cast<int>(k));
    u_held.assign(N, 0.0);
    w_.resize(N);
  }
  /// x of (6.62)-(6.64) from the physical state.
  template <class S>
  Vec<S, 3> x_of(const S* s, std::size_t i) const {
    return p.error(s[3 * i], s[3 * i + 1], s[3 * i + 2]);
  }
  template <class S>
  void fill_x(const S* s, Work<S>& w) const {
    const Mat<S, 3, 3> Ts = T.template cast<S>();
    for (std::size_t i = 0; i < N; ++i) {
      const Vec<S, 3> x = x_of(s, i);
      for (int k = 0; k < 3; ++k) w.x[3 * i + k] = x(k);
      w.z[i] = Ts * x;
    }
  }
  template <class S>
  void controls(double t, Work<S>& w) const {
    if (sampled) {
      for (std::size_t i = 0; i < N; ++i) w.u[i] = S(u_held[i]);  // zero-order hold
      return;
    }
    // (6.28): each law gets x_i only, through LocalState
    decentralised_control<3, 1>(laws.data(), GlobalStateView<3, S>(w.x.data(), N), t, w.u.data());
  }
  template <class S>
  S bound(std::size_t i, bool b_part, const Work<S>& w) const {
    S s = S(0.0);
    for (int k : terms_to[i])
      if (terms[static_cast<std::size_t>(k)].b_part == b_part)
        s += terms[static_cast<std::size_t>(k)].eval(w.z[static_cast<std::size_t>(terms[static_cast<std::size_t>(k)].source)]);
    if (b_part && printed_nu) s += printed6_nu(i, w.z.data());
    return s;
  }

  std::vector<std::string> columns() const {
    std::vector<std::string> c = {"t"};
    for (std::size_t i = 1; i <= std::min(N, record_vehicles); ++i)
      for (const char* n : {"1", "2", "3"}) c.push_back("x" + std::to_string(i) + n);
    for (std::size_t i = 1; i <= std::min(N, record_vehicles); ++i)
      for (const char* n : {"gap", "v", "f", "u", "sigma", "safe"}) c.push_back(n + std::to_string(i));
    for (const char* n : {"x_norm", "max_abs_sigma", "min_spacing_margin", "max_abs_u"}) c.emplace_back(n);
    return c;
  }
  /// Plant (3.95)-(3.97) under (6.28), with the realisation of docs/cases.md.
  template <class S>
  void closed_loop(double t, const S* s, S* ds, Work<S>& w) const {
    using std::cos;
    using std::sin;
    fill_x(s, w);
    controls(t, w);
    const Mat<S, 3, 3> Ti = Tinv.template cast<S>();
    for (std::size_t i = 0; i < N; ++i) {
      const S v = s[3 * i + 1], f = s[3 * i + 2];
      const S v_prev = i == 0 ? S(p.v0) : s[3 * (i - 1) + 1];  // the leader drives at v0
      S phi = S(0.0);
      Vec<S, 3> psi = Vec<S, 3>::Zero();
      if (uncertain) {
        const double ti = static_cast<double>(i);
        phi = 0.9 * laws[i].rho(t, w.z[i]) * std::sin(2.0 * t + ti);  // matched, i = 1.. -> i - 1
        // w_i = 1 + 0.3 (i - 1) for the six cars; cycled beyond six (docs/cases.md)
        const double wi = 1.0 + 0.3 * static_cast<double>(i % 6);
        const S ba = bound(i, false, w), bb = bound(i, true, w);
        const Vec<S, 3> delta(0.9 * ba * std::cos(wi * t), 0.9 * ba * std::sin(wi * t), 0.9 * bb * std::sin(1.5 * wi * t + 0.5));
        psi = Ti * delta;  // mismatched, x-coordinates
      }
      const Vec<S, 3> d = p.dynamics(v, v_prev, f, w.u[i], phi);  // (3.95)-(3.97), matched phi_i at the input
      ds[3 * i] = d(0) + psi(0) + p.beta * psi(1);
      ds[3 * i + 1] = d(1) + psi(1);
      ds[3 * i + 2] = d(2) + 1000.0 * psi(2);
    }
  }
  /// The scalar-generic right-hand side the engine differentiates (allocates
  /// its own workspace: used for the Jacobian, once per Rosenbrock step).
  template <class S>
  void closed_loop(double t, const S* s, S* ds) const {
    Work<S> w;
    w.resize(N);
    closed_loop(t, s, ds, w);
  }
  void derivative(double t, const State& s, State& ds) const {
    if (ds.size() != s.size()) ds.resize(s.size());
    closed_loop(t, s.data(), ds.data(), w_);
  }
  /// Sampled mode: (6.28) per vehicle at t_k, held until t_{k+1}.
  sim::LoopStatus sample(double t, const State& s) {
    fill_x(s.data(), w_);
    decentralised_control<3, 1>(laws.data(), GlobalStateView<3>(w_.x.data(), N), t, u_held.data());
    return {};
  }
  /// D = D_1 x ... x D_N of (6.72) (model/vehicle.hpp).
  sim::LoopStatus check(double, const State& s) const {
    const BoxDomain<3, 1> D = p.domain();
    for (std::size_t i = 0; i < N; ++i) {
      const sim::LoopStatus st = sim::domain_status(D, x_of(s.data(), i));
      if (!st.ok()) return st;
    }
    return {};
  }
  bool reached(double, const State& s) const {
    fill_x(s.data(), w_);
    for (std::size_t i = 0; i < N; ++i)
      if (std::abs(w_.z[i](2)) > eps) return false;
    return true;
  }
  void record(double t, const State& s, double* row) const {
    fill_x(s.data(), w_);
    controls(t, w_);
    const auto& xw = w_.x;
    const auto& zw = w_.z;
    const auto& uw = w_.u;
    std::size_t c = 0;
    row[c++] = t;
    const std::size_t R = std::min(N, record_vehicles);
    for (std::size_t i = 0; i < R; ++i)
      for (int k = 0; k < 3; ++k) row[c++] = xw[3 * i + k];
    double xn = 0.0, ms = 0.0, mm = INFINITY, mu = 0.0;
    for (std::size_t i = 0; i < N; ++i) {
      for (int k = 0; k < 3; ++k) xn += xw[3 * i + k] * xw[3 * i + k];
      ms = std::max(ms, std::abs(zw[i](2)));
      mm = std::min(mm, s[3 * i] - (p.xi_d0 + p.beta * s[3 * i + 1]));
      mu = std::max(mu, std::abs(uw[i]));
    }
    for (std::size_t i = 0; i < R; ++i) {
      const double safe = p.xi_d0 + p.beta * s[3 * i + 1];  // (6.61)
      const double vals[] = {s[3 * i], s[3 * i + 1], s[3 * i + 2], uw[i], zw[i](2), safe};
      for (double v : vals) row[c++] = v;
    }
    row[c++] = std::sqrt(xn);
    row[c++] = ms;
    row[c++] = mm;
    row[c++] = mu;
  }
};

}  // namespace smc::cases
