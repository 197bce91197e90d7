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

#include "registry.hpp"
#include "smc/control/grf_interconnected_law.hpp"
#include "smc/control/grf_smc.hpp"
#include "smc/core/autodiff.hpp"
#include "smc/design/certify.hpp"
#include "smc/design/condition.hpp"
#include "smc/design/decentralised_checks.hpp"
#include "smc/design/domain_check.hpp"
#include "smc/design/grf_interconnected_checks.hpp"
#include "smc/model/grf_interconnected.hpp"
#include "smc/model/interconnected.hpp"
#include "smc/sim/decentralised_control.hpp"
#include "smc/sim/domain_exit.hpp"
#include "smc/sim/feedback_loop.hpp"
#include "smc/sim/grf_law.hpp"
#include "smc/sim/reaching.hpp"

namespace smc::cases {
namespace {

constexpr int kN = GrfInterconnected3::N;

struct Ch7Params {
  SimParams sim;
  double beta = 0, c = 0, zeta = 0, epsilon = 0, eps = 0, x2_max = 0, verify_x_max = 0, verify_r_min = 0;
  bool uncertain = true;
  double x0[kN][3] = {};
  template <class V>
  void visit(V& v) {
    sim.visit(v);
    v.number("design.beta", beta, "1", "beta_i of phi_i and of (7.7)", positive("(7.7) needs beta_i > 0"));
    v.number("design.c", c, "1", "c_i of phi_i = (0, sqrt(beta_i c_i) X_i1/sqrt(c_i + X_i1^2))",
             positive("phi_i needs c_i > 0"));
    v.number("controller.zeta", zeta, "1", "zeta_i of (7.31)", positive("(7.39) needs zeta_i > 0"));
    v.number("controller.epsilon", epsilon, "1", "epsilon_j of (7.31) and (7.34)", positive("(7.34) needs epsilon_j > 0"));
    v.number("controller.eps", eps, "1", "element-wise boundary layer of sgn(sigma_i); the reaching test max |sigma| <= eps",
             positive("the boundary layer (3.45) needs eps > 0"));
    v.flag("uncertainty.enabled", uncertain, "realise H_ij and Phi_i inside their bounds (docs/cases.md, grf-interconnected3)");
    for (int i = 0; i < kN; ++i)
      for (int k = 0; k < 3; ++k)
        v.number(fmt::format("initial.X{}{}", i + 1, k + 1), x0[i][k], "1", fmt::format("X_{}{}(0)", i + 1, k + 1));
    v.number("domain.x2_max", x2_max, "rad",
             "the run stops when |X_i2| reaches it: Gamma_i (7.9) is nonsingular for |X_i2| < pi/2",
             [](double x) { return x > 0 && x < kPi / 2 ? std::string() : std::string("must be in (0, pi/2)"); });
    v.number("verify.x_max", verify_x_max, "1", "|X_i1|, |X_i3| range searched by smc verify", positive("x_max > 0"));
    v.number("verify.r_min", verify_r_min, "1", "ball around 0 left out of Theorem 7.1's check", positive("r_min > 0"));
  }
};

using Ch7Smc = GrfInterconnectedSmc;  // (7.31), control/grf_interconnected_law.hpp

/// The realisation of docs/cases.md, grf-interconnected3, inside the bounds (0.9 of each):
///   H^a_ij = 0.9 Xi^a_ij(X_j) sin(w_ij t + j - 1),  H^b_ij = 0.9 c^b_ij ||X_j|| (cos w_ij t, sin w_ij t),
///   Phi_i = 0.9 rho_i (cos(2t + i - 1), sin(2t + i - 1)),  w_ij = 1 + 0.5 (i - 1) + 0.3 (j - 1).
struct Ch7Realisation {
  GrfInterconnected3 sys{};
  bool enabled = true;
  static double w(int i, int j) { return 1.0 + 0.5 * i + 0.3 * j; }
  template <class S>
  Vec<S, 3> H(int i, int j, double t, const Vec<S, 3>& xj) const {
    if (!enabled) return Vec<S, 3>::Zero();
    const S b = 0.9 * sys.xi_b(i, j, xj);
    return Vec<S, 3>(0.9 * sys.xi_a(i, j, xj) * std::sin(w(i, j) * t + j), b * std::cos(w(i, j) * t),
                     b * std::sin(w(i, j) * t));
  }
  template <class S>
  Vec<S, 2> Phi(int i, double t, const Vec<S, 3>& xi) const {
    if (!enabled) return Vec<S, 2>::Zero();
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
    for (int i = 0; i < kN; ++i) {
      const sim::LoopStatus st = sim::domain_status(D, Vecd<3>(x[3 * i], x[3 * i + 1], x[3 * i + 2]));
      if (!st.ok()) return st;
    }
    return {};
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


/// The thesis's gamma_ij of section 7.4 and its mu_i3.
constexpr double kPrintedGamma[kN][kN] = {{0.51, 0.35, 0.45}, {0.35, 0.55, 0.41}, {0.45, 0.55, 0.45}};
constexpr double kPrintedMu3[kN] = {0.6, 0.5, 0.7};

/// What every chapter-7 condition reads: the design, the bounds and the region.
struct Ch7Checks {
  Ch7Params P;
  GrfInterconnected3 sys;
  GrfSigma7 sig;
  double xm = 0, x2m = 0, rmin = 0;
  design::SamplingOptions opt;
};


/// The smallest of f(i, j) over the pairs, on any scalar (min of intervals
/// encloses the min of the values).
template <class S, class F>
S min_over_pairs(F&& f) {
  using std::min;
  S m = f(0, 0);
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j)
      if (i + j > 0) m = min(m, f(i, j));
  return m;
}

/// (7.7): M_phi M_phi^T = diag(0, m^2) <= beta_i I, margin beta_i - m^2
/// (0 at X_i1 = 0: the supremum is attained; non-strict).
void check_77(const Ch7Checks& c, VerifyReport& rep) {
  const GrfSigma7 sig = c.sig;
  rep.conditions.push_back(design::evaluate(
      design::shared_spec(design::inequality<1>(
          {"(7.7)", "(7.7)", "M_phi M_phi^T <= beta_i I (phi_i of section 7.4, the same for i = 1, 2, 3)",
           "beta_i - lambda_max(M_phi M_phi^T)", 0.0, false},
          design::domain_box(design::Box<1>{Vecd<1>(-c.xm), Vecd<1>(c.xm)}, {"X_i1"}, {"1"}),
          [sig](const auto& x) { return sig.m_phi_gap(x(0)); })),
      c.opt, "holds for every X_i1: M_phi M_phi^T = diag(0, beta c^3/(c + X_i1^2)^3)", true,
      "the supremum beta_i is attained at X_i1 = 0 (margin 0)"));
}

/// Assumption 7.1 for subsystem i: Gamma_i = (d sigma_i/d X_i) G_i (7.9)
/// nonsingular, on the domain and for every X_i2.
void check_assumption71(const Ch7Checks& c, int i, VerifyReport& rep) {
  const GrfSigma7 sig = c.sig;
  const GrfSubsystem7 model = c.sys.subsystem(i);
  const auto gamma = [sig, model](const auto& x) {
    const auto J = jacobian<3>([&](const auto& v) { return sig(v); }, x);  // d sigma_i / d X_i by autodiff
    return (J * model.G(0.0, x)).eval();
  };
  const std::vector<std::string> names = {fmt::format("X{}1", i + 1), fmt::format("X{}2", i + 1),
                                          fmt::format("X{}3", i + 1)};
  design::SamplingOptions o = c.opt;
  o.reject = 1e-9;  // sampled: sigma_min below 1e-9 counts as singular
  const auto spec = [&](std::string id, std::string statement, double x2) {
    return design::shared_spec(design::nonsingular<3>(
        {std::move(id), "(7.9)", std::move(statement), "smallest singular value of Gamma_i", 1e-9},
        design::domain_box(design::Box<3>{Vecd<3>(-c.xm, -x2, -c.xm), Vecd<3>(c.xm, x2, c.xm)}, names, {"1"}), gamma));
  };
  rep.conditions.push_back(design::evaluate(
      spec(fmt::format("Assumption 7.1 (i = {})", i + 1), "Gamma_i = G_i^b + M_phi G_i^a nonsingular on the domain", c.x2m),
      o, "Gamma_i nonsingular for X_i in R^3 (section 7.4)", true));
  rep.conditions.push_back(design::evaluate(
      spec(fmt::format("Assumption 7.1 on R^3 (i = {})", i + 1),
           "Gamma_i nonsingular for every X_i2 (the thesis: X_i in R^3)", kPi),
      o, "Gamma_i nonsingular for X_i in R^3", true,
      "det Gamma_i = 1 + sqrt(beta c) c sin(X_i2)/(c + X_i1^2)^{3/2} >= 0: 0 at X_i1 = 0, X_i2 = -pi/2 (beta = 1). "
      "The zero only touches 0 and lies at an irrational point no double reaches, so interval arithmetic can "
      "neither refute it (no sign change, no point with sigma_min < 0) nor prove it: --certify leaves it undecided, "
      "the algebra above refutes it"));
}

/// Lemma 7.1, and the printed gamma_ij as bounds of Xi^a_ij on S_j.
void check_lemma71(const Ch7Checks& c, VerifyReport& rep) {
  const GrfInterconnected3 sys = c.sys;
  const GrfSigma7 sig = c.sig;
  const auto dom = design::domain_box(design::Box<1>{Vecd<1>(-c.xm), Vecd<1>(c.xm)}, {"X_j1"}, {"1"});
  rep.conditions.push_back(design::evaluate(
      design::shared_spec(design::inequality<1>(
          {"Lemma 7.1", "(7.17)-(7.22)", "||H^s_ij|| <= Xi^a_ij(sqrt(1 + beta_j) ||X_j^a||) on S_j, every i, j",
           "min over i, j of (Xi^s_ij - Xi^a_ij on S_j)/|X_j1|", 0.0, false},
          dom,
          [sys, sig](const auto& x) {
            using S = std::remove_cvref_t<decltype(x(0))>;
            return min_over_pairs<S>([&](int i, int j) { return sys.surface_bound_gap(i, j, x(0), sig); });
          })),
      c.opt, "holds (with beta_j, errata)", true));
  const auto printed = design::shared_spec(design::inequality<1>(
      {"Section 7.4 gamma_ij", "(7.17), (7.25)", "the printed gamma_ij bound Xi^a_ij on S_j: Xi^a_ij <= gamma_ij |X_j1|",
       "min over i, j of gamma_ij - Xi^a_ij(X_j on S_j)/|X_j1|", 0.0, false},
      dom, [sys, sig](const auto& x) {
        using S = std::remove_cvref_t<decltype(x(0))>;
        return min_over_pairs<S>(
            [&](int i, int j) { return kPrintedGamma[i][j] - sys.xi_a_on_surface_ratio(i, j, x(0), sig); });
      }));
  design::Condition pc = design::evaluate(printed, c.opt, "gamma_11 = 0.51, ..., gamma_33 = 0.45 from Lemma 7.1", true);
  // the pair attaining the smallest margin, at the sampled worst point
  const double xw = pc.worst_point.empty() ? 0.0 : pc.worst_point[0].second;
  std::pair<double, std::string> worst{INFINITY, ""};
  std::string computed;
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j) {
      const double m = kPrintedGamma[i][j] - sys.xi_a_on_surface_ratio(i, j, xw, sig);
      if (m < worst.first) worst = {m, fmt::format("gamma_{}{}", i + 1, j + 1)};
      computed += fmt::format("{}gamma_{}{} = {:.3f} (printed {})", computed.empty() ? "" : ", ", i + 1, j + 1,
                              sys.ca[i][j] * std::sqrt(1.0 + c.P.beta), kPrintedGamma[i][j]);
    }
  pc.note = fmt::format(
      "worst {}; Lemma 7.1 gives gamma_ij = c^a_ij sqrt(1 + beta_j): {} (the print divides by sqrt(2) where (7.21) "
      "multiplies)",
      worst.second, computed);
  rep.conditions.push_back(std::move(pc));
}

/// Theorem 7.1 with the computed gamma_ij, and with the thesis's own numbers.
void check_theorem71(const Ch7Checks& c, VerifyReport& rep) {
  const GrfInterconnected3 sys = c.sys;
  const GrfSigma7 sig = c.sig;
  const double beta = c.P.beta;
  // V_i = X_i1^2/2: on S_i, V_i' = X_i1 F^s_i = -mu_i3^2 X_i1^2 (7.15), mu_i4 = 1,
  // gamma_ij = c^a_ij sqrt(1 + beta_j) from Lemma 7.1 (7.28)
  const auto W = [sys, sig, beta](const auto& xi) {
    using S = std::remove_cvref_t<decltype(xi(0))>;
    const Eigen::Matrix<S, Eigen::Dynamic, 1> v = xi;
    return design::grf_interconnection_matrix(
        v,
        [&](int i, const S& x) {  // mu_i3 = sqrt(-F^s_i/X_i1), X_i on S_i, X_i1 > 0 in the box
          const S fs = sys.subsystem(i).F(0.0, Vec<S, 3>(x, S(0.0), -sig.phi2(x)))(0);
          using std::sqrt;
          return sqrt(-fs / x);
        },
        [](int, const S&) { return S(1.0); },
        [&](int i, int j, const S&) {
          using std::sqrt;
          return S(sys.ca[i][j]) * sqrt(S(1.0) + beta);
        });
  };
  rep.conditions.push_back(design::evaluate(
      design::shared_spec(design::positive_definite<3>(
          {"Theorem 7.1", "Theorem 7.1", "W^T + W > 0 on the sliding surface, gamma_ij from the bounds (Lemma 7.1)",
           "lambda_min((W + W^T)/2)", 1e-12},
          design::domain_box(design::Box<3>{Vecd<3>::Constant(c.rmin), Vecd<3>::Constant(c.xm)},
                             {"|X_11|", "|X_21|", "|X_31|"}, {"1"}),
          W)),
      c.opt, "W^T + W > 0 (section 7.4)", true,
      "w_ii = mu_i3^2 - gamma_ii as the proof's quadratic form has it; mu_i3^2 = a_i + sqrt(beta c)/sqrt(c + X_i1^2) "
      "from F^s_i (7.15)"));
  // the thesis's own numbers: mu_i3 = 0.6, 0.5, 0.7 (unsquared, as printed), mu_i4 = 1, the printed gamma_ij
  const auto printed = [](const auto& zero) {
    using S = std::remove_cvref_t<decltype(zero)>;
    const Eigen::Matrix<S, Eigen::Dynamic, 1> ones = Eigen::Matrix<S, Eigen::Dynamic, 1>::Constant(kN, S(1.0));
    const auto Wp = design::grf_interconnection_matrix(
        ones, [](int i, const S&) { return S(kPrintedMu3[i]); }, [](int, const S&) { return S(1.0); },
        [](int i, int j, const S&) { return S(kPrintedGamma[i][j]); }, true);
    if constexpr (std::is_same_v<S, double>)
      return design::lambda_min_sym(0.5 * (Wp + Wp.transpose()));
    else
      return design::lambda_min_enclosure(design::detail::to_imat(Wp));  // (W + W^T)/2 inside
  };
  rep.conditions.push_back(design::evaluate(
      design::shared_spec(design::fact({"Theorem 7.1 (printed numbers)", "Theorem 7.1",
                           "W^T + W > 0 with the printed mu_i3, mu_i4 and gamma_ij", "lambda_min((W + W^T)/2)"},
                          printed)),
      c.opt, "W^T + W > 0 \"by direct computation\"", true,
      fmt::format("w_22 = mu_23 - gamma_22 = {} - {} = {:.2f} < 0 already", kPrintedMu3[1], kPrintedGamma[1][1],
                  kPrintedMu3[1] - kPrintedGamma[1][1])));
}

VerifyReport verify(const Scenario& sc) {
  Ch7Checks c;
  c.P = read_params<Ch7Params>(sc);
  c.sig = GrfSigma7{c.P.beta, c.P.c};
  c.xm = c.P.verify_x_max;
  c.x2m = c.P.x2_max;
  c.rmin = c.P.verify_r_min;
  c.opt = sampling_options(sc);
  VerifyReport rep;
  rep.domain = fmt::format("|X_i1|, |X_i3| <= {}, |X_i2| <= {} (domain.x2_max); on S_i for Lemma 7.1 and Theorem 7.1",
                           c.xm, c.x2m);
  check_77(c, rep);
  for (int i = 0; i < kN; ++i) check_assumption71(c, i, rep);
  check_lemma71(c, rep);
  check_theorem71(c, rep);
  return rep;
}

}  // namespace

SystemDef grf_interconnected_system() {
  SystemDef d;
  d.name = "grf-interconnected";
  d.columns = columns_of(ch7_signals());
  d.params = schema_of<Ch7Params>();
  d.error_columns = {"X11", "X12", "X13", "X21", "X22", "X23", "X31", "X32", "X33"};  // final_state_norm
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
