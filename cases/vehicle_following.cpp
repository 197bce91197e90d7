// Chapter 8: decentralised SMC under uncertainty in the input distribution,
// the three-car following system of section 8.5, (8.43)-(8.54):
// docs/cases.md, ch8-platoon3. The plant and its bounds are
// model/vehicle_following.hpp; the law of each car is the library's
// (8.33)-(8.34) (control/input_distribution_smc.hpp: M_phi by autodiff),
// knowing only the nominal g_i and reading x_i only (LocalState); beta_i of
// (8.18) is computed over the domain (8.53) (design/input_distribution_checks.hpp).
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "registry.hpp"
#include "smc/control/decentralised_smc.hpp"
#include "smc/control/input_distribution_smc.hpp"
#include "smc/control/vehicle_following_law.hpp"
#include "smc/core/autodiff.hpp"
#include "smc/design/certify.hpp"
#include "smc/design/condition.hpp"
#include "smc/design/decentralised_checks.hpp"
#include "smc/design/domain_check.hpp"
#include "smc/design/grf_interconnected_checks.hpp"
#include "smc/design/input_distribution_checks.hpp"
#include "smc/design/search_box.hpp"
#include "smc/model/interconnected.hpp"
#include "smc/model/vehicle_following.hpp"
#include "smc/sim/decentralised_control.hpp"
#include "smc/sim/domain_exit.hpp"
#include "smc/sim/feedback_loop.hpp"
#include "smc/sim/reaching.hpp"

namespace smc::cases {
namespace {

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
  template <class S>
  Mat<S, 2, 2> g_actual(int i, const Vec<S, 5>& x) const {
    return enabled ? sys.g_actual(x, m_hat[i], k_hat) : Mat<S, 2, 2>(sys.g(i).cast<S>());
  }
  template <class S>
  Vec<S, 2> psi_b(int i, double t, const std::array<Vec<S, 5>, kN>& X) const {
    if (!enabled) return Vec<S, 2>::Zero();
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
    for (int i = 0; i < kN; ++i) {
      const sim::LoopStatus st = sim::domain_status(D, X5(Eigen::Map<const X5>(x + 5 * i)));
      if (!st.ok()) return st;
    }
    return {};
  }
};

/// The controller: one (8.33) per car, each handed x_i only.
using Ch8Control = sim::DecentralisedControl<kN, 5, 2, Ch8Smc>;

/// trajectory.csv's columns, declared once (sim/signals.hpp): every car's
/// x_i, inputs and sigma_i, then ||x|| and the spacing margin (8.48).
using Ch8Row = sim::SignalRow<Ch8Plant, Ch8Control>;
const sim::SignalList<Ch8Plant, Ch8Control>& ch8_signals() {
  static const sim::SignalList<Ch8Plant, Ch8Control> s = [] {
    sim::SignalList<Ch8Plant, Ch8Control> l = {{"t", "s", "time", [](const Ch8Row& r) { return r.t; }}};
    struct State {
      const char *unit, *meaning;
    };
    const State states[5] = {{"m", "lateral error q^e_x of vehicle {} (8.44), (8.49)"},
                             {"m", "spacing error q^e_y - t_s v0 of vehicle {} (8.45), (8.49)"},
                             {"rad", "heading error q^e_theta of vehicle {} (8.49)"},
                             {"m/s", "speed error v_{} - v0 of vehicle {} (8.49)"},
                             {"rad", "steering angle of vehicle {} (8.49)"}};
    for (int i = 0; i < kN; ++i)
      for (int k = 0; k < 5; ++k)
        l.push_back({fmt::format("x{}{}", i + 1, k + 1), states[k].unit,
                     fmt::format(fmt::runtime(states[k].meaning), i + 1, i + 1),
                     [i, k](const Ch8Row& r) { return r.x[5 * i + k]; }});
    for (int i = 0; i < kN; ++i) {
      l.push_back({fmt::format("F{}", i + 1), "N", fmt::format("traction force F_{}, first input of vehicle {} (8.33)", i + 1, i + 1),
                   [i](const Ch8Row& r) { return r.u[2 * i]; }});
      l.push_back({fmt::format("omega{}", i + 1), "rad/s",
                   fmt::format("steering rate omega_{}, second input of vehicle {} (8.33)", i + 1, i + 1),
                   [i](const Ch8Row& r) { return r.u[2 * i + 1]; }});
    }
    for (int i = 0; i < kN; ++i) {
      l.push_back({fmt::format("sigma{}1", i + 1), "m/s",
                   fmt::format("first entry of sigma_{} = x_{}^b + phi_{}(x_{}^a) (8.17), (8.54): the speed part", i + 1,
                               i + 1, i + 1, i + 1),
                   [i](const Ch8Row& r) { return r.law.sigma(i, r.x)(0); }});
      l.push_back({fmt::format("sigma{}2", i + 1), "rad",
                   fmt::format("second entry of sigma_{} (8.17), (8.54): the steering part", i + 1),
                   [i](const Ch8Row& r) { return r.law.sigma(i, r.x)(1); }});
    }
    l.push_back({"x_norm", "mixed", "||x|| over all vehicles' states (m, rad, m/s together)",
                 [](const Ch8Row& r) { return Eigen::Map<const Vecd<5 * kN>>(r.x).norm(); }});
    l.push_back({"min_spacing_margin", "m",
                 "min over vehicles of x_i2 - t_s x_i4, the spacing beyond the headway (8.48), xi_d0 = 0",
                 [](const Ch8Row& r) {
                   double gap = INFINITY;
                   for (int i = 0; i < kN; ++i) gap = std::min(gap, r.x[5 * i + 1] - r.plant.sys.ts * r.x[5 * i + 3]);
                   return gap;
                 }});
    return l;
  }();
  return s;
}
using Ch8Loop = sim::FeedbackLoop<Ch8Plant, Ch8Control, sim::DeclaredSignals<Ch8Plant, Ch8Control>>;

Sys model_of(const Ch8Params& P) {
  Sys s;
  s.v0 = P.v0;
  s.ts = P.ts;
  s.k1 = P.k1;
  s.k2 = P.k2;
  return s;
}

/// beta_i of (8.18) over D_i^a, the x^a part of (8.53) (its closure).
design::Supremum<3> beta_of(const Sys& sys, int i) {
  const design::Box<5> b = design::box_of(sys.domain());
  design::SamplingOptions o;
  o.grid_per_dim = 21;
  return design::beta_of_phi<3>([&](const auto& xa) { return sys.phi(i, xa); },
                                design::Box<3>{b.lo.head<3>(), b.hi.head<3>()}, o);
}

/// beta_{i+1} of (8.18) that car i's law carries: its follower's (0 for the last car).
double next_beta(const std::array<design::Supremum<3>, kN>& beta, int i) {
  return i + 1 < kN ? beta[static_cast<std::size_t>(i + 1)].value : 0.0;
}

void build(const Ch8Params& P, Ch8Loop& L, std::array<design::Supremum<3>, kN>& beta) {
  const Sys sys = model_of(P);
  for (int i = 0; i < kN; ++i) beta[static_cast<std::size_t>(i)] = beta_of(sys, i);
  L.plant.sys = sys;
  Ch8Realisation& re = L.plant.real;
  re.sys = sys;
  re.enabled = P.uncertain;
  re.k_hat = P.k_hat;
  re.scale = P.scale;
  for (int i = 0; i < kN; ++i) {
    re.m_hat[i] = P.mass_factor[i] * sys.m[i];
    re.w[i] = P.w[i];
  }
  L.controller.reach_eps = P.eps;
  L.controller.non_finite = "control (8.33) is not finite";
  for (int i = 0; i < kN; ++i)
    L.controller.laws[static_cast<std::size_t>(i)] = vehicle_following_law(
        sys, i, next_beta(beta, i), P.zeta0[i], P.zeta1[i], P.alpha[i], P.n, P.eps);
}

/// The actual g~_i = g^_i - g_i at x_i.
Matd<2, 2> g_tilde(const Ch8Loop& L, int i, const X5& x) {
  return L.plant.real.g_actual(i, x) - L.plant.sys.g(i);
}

/// The composite reaching condition of the proof of Theorem 8.2 at (t, x),
/// for the ideal law (element-wise sgn, as (8.33) is written) with the plant's
/// realisation: sum_i sigma_i^T sigma_i'/||sigma_i|| + sum_i (1 - alpha_i sqrt(n_i)/2) zeta_i
/// - sum_i nu_i, <= 0 by (8.42) whatever (8.35) says. NaN where some sigma_i = 0.
/// `composite` gets sum_i sigma_i^T sigma_i'/||sigma_i|| itself ((8.31) asks < 0).
double composite_reaching_margin(const Ch8Loop& L, const Ch8Control& ideal, double t, const double* x,
                                 double* composite = nullptr) {
  std::array<double, Ch8Plant::nu> u{};
  std::array<double, Ch8Plant::nx> dx{};
  if (!ideal.control(t, x, u.data()).ok()) return std::nan("");
  L.plant.derivative(t, x, u.data(), dx.data());
  const auto X = cars(x);
  double sum = 0.0, rest = 0.0;
  for (int i = 0; i < kN; ++i) {
    const auto& w = ideal.laws[static_cast<std::size_t>(i)];
    const X5 xi = X[static_cast<std::size_t>(i)];
    const auto J = jacobian<5>([&](const auto& v) { return L.plant.sys.sigma(i, v); }, xi);  // [M_phi, I]
    const Vecd<2> s = w.sigma(xi);
    const double n = s.norm();
    if (!(n > 1e-12)) return std::nan("");
    sum += s.dot(J * Eigen::Map<const X5>(dx.data() + 5 * i)) / n;
    rest += design::distribution_error_weight(w.alpha, w.n) * w.zeta(t, xi) - L.plant.sys.nu_bound(i, X);
  }
  if (composite) *composite = sum;
  return sum + rest;
}

Ch8Control ideal_control(const Ch8Loop& L) {
  Ch8Control ideal = L.controller;
  for (auto& w : ideal.laws) w.law = SwitchingLaw<2>{SwitchingKind::Sign, Vecd<2>::Zero()};
  for (auto& tp : ideal.tapes) tp.reset();  // the tapes hold the run's samples only
  return ideal;
}

/// Along the run: the realisation inside the bounds (8.3)-(8.5), the
/// smallest (8.6) margin, and the reaching conditions.
void along_the_run(const Ch8Loop& L, const sim::SimResult& res, nlohmann::json& m) {
  const Ch8Control ideal = ideal_control(L);
  double excess = -INFINITY, a82 = INFINITY, reach = -INFINITY, comp = -INFINITY;
  std::array<double, Ch8Plant::nx> x{};
  for (std::size_t k = 0; k < res.rows; ++k) {
    for (std::size_t c = 0; c < x.size(); ++c) x[c] = res.at(k, 1 + c);
    const double t = res.at(k, 0);
    const auto X = cars(x.data());
    for (int i = 0; i < kN; ++i) {
      const X5& xi = X[static_cast<std::size_t>(i)];
      const X5 prev = i > 0 ? X[static_cast<std::size_t>(i - 1)] : X5::Zero();
      const Matd<2, 2> gt = g_tilde(L, i, xi);
      const auto over = [&](double size, double bound) { excess = std::max(excess, (size - bound) / (1.0 + bound)); };
      over(L.plant.sys.psi_a(i, xi, prev).norm(), i > 0 ? L.plant.sys.delta_a_on_follower(i - 1, prev) : 0.0);  // (8.3)
      over(L.plant.real.psi_b(i, t, X).norm(), L.plant.sys.delta_b(i, X));                                       // (8.4)
      over(spectral_norm(gt), L.plant.sys.rho_bound[i]);                                                           // (8.5)
      a82 = std::min(a82, design::distribution_error_margin<2>(gt, L.plant.sys.g_inv(i), L.controller.laws[static_cast<std::size_t>(i)].alpha));
    }
    double c = 0.0;
    const double v = composite_reaching_margin(L, ideal, t, x.data(), &c);
    if (std::isfinite(v)) {
      reach = std::max(reach, v);
      comp = std::max(comp, c);
    }
  }
  // max of (size - bound)/(1 + bound) for psi^a, psi^b, g~: <= 0 (psi^a meets its bound: rounding only)
  m["realisation_excess_over_bounds"] = excess;
  m["assumption82_margin_along_run"] = a82;      // min lambda_min of (8.6): >= 0
  m["reaching_condition_margin"] = reach;        // max of (8.42)'s sum: <= 0
  m["composite_reaching_max"] = comp;            // max of (8.31)'s sum (for the ideal law): < 0 where (8.35) holds
}

std::string where3(const Vecd<3>& x) { return fmt::format("(x_i1, x_i2, x_i3) = ({:.4g}, {:.4g}, {:.4g})", x(0), x(1), x(2)); }

CaseRun run_case(const Scenario& sc, const Progress& progress, Ch8Loop& L) {
  L.signals.list = &ch8_signals();
  sim::SimConfig cfg = sim_config(sc);
  cfg.progress = progress;
  const auto P = read_params<Ch8Params>(sc);
  std::array<design::Supremum<3>, kN> beta;
  build(P, L, beta);
  L.sampled = cfg.mode == sim::Mode::Sampled;
  Ch8Loop::State x0{};
  for (int i = 0; i < kN; ++i)
    for (int k = 0; k < 5; ++k) x0[static_cast<std::size_t>(5 * i + k)] = P.x0[i][k];
  const auto D = L.plant.sys.domain();
  for (int i = 0; i < kN; ++i) {
    const Bound* b = D.violated(X5(Eigen::Map<const X5>(x0.data() + 5 * i)));
    if (b != nullptr)
      throw InputError(fmt::format("{}: x_{}(0) is outside the domain: {}",
                                   sc.values.at(fmt::format("initial.x{}{}", i + 1, b->coordinate + 1)).where, i + 1,
                                   b->what));
  }
  CaseRun r;
  // for the firmware's replay (smc export): one tape per car, each (t, x_i) -> (F_i, omega_i, sigma_i)
  r.subsystem_tapes = subsystem_tapes_for(sc, cfg, L.columns().size(), "ch8", kN,
                                          {"x{i}1", "x{i}2", "x{i}3", "x{i}4", "x{i}5"}, {"F{i}", "omega{i}"});
  for (std::size_t i = 0; i < r.subsystem_tapes.size(); ++i) L.controller.tapes[i] = r.subsystem_tapes[i];
  r.result = sim::simulate(L, x0, cfg);
  auto& m = r.metrics;
  for (int i = 0; i < kN; ++i) {
    const auto& bi = beta[static_cast<std::size_t>(i)];
    m[fmt::format("beta_{}", i + 1)] = bi.value;  // (8.18), computed
    m[fmt::format("beta_{}_attained_at", i + 1)] = std::vector<double>{bi.at(0), bi.at(1), bi.at(2)};
  }
  m["in_domain"] = r.result.reason != sim::StopReason::LeftDomain;
  m["reaching_test"] = fmt::format("max_i,k |sigma_ik| <= {}", P.eps);
  const auto& res = r.result;
  if (res.rows) {
    add_large_scale_metrics(m, res, {"F1", "omega1", "F2", "omega2", "F3", "omega3"});
    m["max_abs_F"] = max_abs(res, {"F1", "F2", "F3"});
    m["max_abs_omega"] = max_abs(res, {"omega1", "omega2", "omega3"});
    double mm = INFINITY;
    for (double v : sim::column_values(res, "min_spacing_margin")) mm = std::min(mm, v);
    m["min_spacing_margin"] = mm;
    m["safe_distance"] = "(8.48) xi_d0 + t_s v_i, xi_d0 = 0";
    along_the_run(L, res, m);
  }
  return r;
}

CaseRun run(const Scenario& sc, const Progress& progress) {
  Ch8Loop L;
  return run_case(sc, progress, L);
}

// ---- smc verify ----

/// The thesis's numbers of section 8.5.
constexpr double kPrintedBeta[kN] = {22.8, 22.84, 22.82};
constexpr double kPrintedMu3Coeff[kN] = {0.902, 0.884, 0.89};  // mu_i3 = K_i sqrt(c sin(x_i3)/x_i3)

/// What every chapter-8 condition reads.
struct Ch8Checks {
  Ch8Params P;
  Ch8Loop L;
  Sys sys;
  std::array<design::Supremum<3>, kN> beta;
  design::Box<5> Di;  // the closure of D_i (8.53)
  design::SamplingOptions opt;
  design::SamplingOptions with(double accept, double reject) const {
    design::SamplingOptions o = opt;
    o.accept = accept;
    o.reject = reject;
    return o;
  }
};

design::Box<3> xa_box(const design::Box<5>& b) { return {b.lo.head<3>(), b.hi.head<3>()}; }
design::Box<1> x4_box(const design::Box<5>& b) { return {Vecd<1>(b.lo(3)), Vecd<1>(b.hi(3))}; }


/// lambda_max(M_phi M_phi^T) = ||M_phi||_2^2 at x_i^a, M_phi = d phi_i/d x_i^a
/// by autodiff, on any scalar (double, Interval).
template <class S>
S lambda_max_MMt(const Sys& sys, int i, const Vec<S, 3>& xa) {
  const auto M = jacobian<3>([&](const auto& v) { return sys.phi(i, v); }, xa);
  return square(spectral_norm(Mat<S, 2, 3>(M)));
}

/// (8.18): the computed beta_i, checked as a bound over D_i^a (the certifier
/// encloses the supremum itself), and the printed beta_i.
void check_phi_jacobian_bound(const Ch8Checks& c, VerifyReport& rep) {
  const Sys sys = c.sys;
  const auto dom = design::domain_box(xa_box(c.Di), {"x_i1", "x_i2", "x_i3"}, {"m", "m", "rad"});
  for (int i = 0; i < kN; ++i) {
    const auto& bi = c.beta[static_cast<std::size_t>(i)];
    rep.conditions.push_back(design::evaluate(
        design::shared_spec(design::supremum_bound<3>(
            {fmt::format("(8.18) (i = {})", i + 1), "(8.18)",
             fmt::format("M_phi M_phi^T <= beta_{} I over D_{}^a, beta_{} = {:.6g} computed (the supremum)", i + 1,
                         i + 1, i + 1, bi.value),
             "lambda_max(M_phi M_phi^T)"},
            dom, bi.value, [sys, i](const auto& xa) { return lambda_max_MMt(sys, i, xa); })),
        c.with(-1e-9, -1e-9),
        "M_phi M_phi^T <= beta_i I for a constant beta_i (the printed value: \"(8.18) printed beta_i\")", true,
        fmt::format("the supremum is attained at {}; sqrt(beta_{}) = {:.4g}: the printed {} is about ||M_phi||, "
                    "not its square. --certify encloses the supremum: the law's beta_i (a sampled maximum) is a "
                    "valid bound when it is at least the enclosure's upper end",
                    where3(bi.at), i + 1, std::sqrt(bi.value), kPrintedBeta[i])));
  }
  rep.conditions.push_back(design::evaluate(
      design::shared_spec(design::inequality<3>(
          {"(8.18) printed beta_i", "(8.18)", "the printed beta_i = 22.8, 22.84, 22.82 bound M_phi M_phi^T over D_i^a",
           "min_i printed beta_i - lambda_max(M_phi M_phi^T)", 0.0, false},
          dom,
          [sys](const auto& xa) {
            using S = std::remove_cvref_t<decltype(xa(0))>;
            using std::min;
            S m = kPrintedBeta[0] - lambda_max_MMt(sys, 0, xa);
            for (int i = 1; i < kN; ++i) m = min(m, S(kPrintedBeta[i] - lambda_max_MMt(sys, i, xa)));
            return m;
          })),
      c.opt, "M_phi M_phi^T <= beta_i I with the printed beta_i", true,
      "the law uses the computed beta_i (docs/cases.md, ch8-platoon3)"));
}

/// Assumption 8.1 (iii) (8.5) and Assumption 8.2 (8.6) over D_i: both depend on x_i4 only.
void check_input_distribution(const Ch8Checks& c, int i, VerifyReport& rep) {
  const Ch8Realisation real = c.L.plant.real;
  const Sys sys = c.sys;
  const auto g_tilde_at = [real, sys, i](const auto& z) {  // g~_i = g^_i - g_i at x_i = (0, 0, 0, x_i4, 0)
    using S = std::remove_cvref_t<decltype(z(0))>;
    Vec<S, 5> x = Vec<S, 5>::Constant(S(0.0));
    x(3) = z(0);
    return Mat<S, 2, 2>(real.g_actual(i, x) - sys.g(i).cast<S>());
  };
  const auto dom = design::domain_box(x4_box(c.Di), {"x_i4"}, {"m/s"});
  const double rho = c.sys.rho_bound[i];
  rep.conditions.push_back(design::evaluate(
      design::shared_spec(design::inequality<1>(
          {fmt::format("Assumption 8.1 (iii) (i = {})", i + 1), "(8.5)",
           fmt::format("||g~_{}|| <= rho_{} = {} over D_{} (m^ = {} m, k^ = {})", i + 1, i + 1, rho, i + 1,
                       c.P.mass_factor[i], c.P.k_hat),
           "rho_i - ||g~_i||", 0.0, false},
          dom, [g_tilde_at, rho](const auto& z) { return rho - spectral_norm(g_tilde_at(z)); })),
      c.opt, "rho_i bounds g~_i", true));
  const double alpha = c.P.alpha[i];
  const double limit = 2.0 / std::sqrt(c.P.n);
  // (8.6): lambda_min(A + A^T + alpha I) >= 0, A = g~ g^-1; as positive_definite's
  // lambda_min((M + M^T)/2) with M = 2 A + alpha I
  const Matd<2, 2> g_inv = c.sys.g_inv(i);
  auto a82 = design::evaluate(
      design::shared_spec(design::positive_definite<1>(
          {fmt::format("Assumption 8.2 (i = {})", i + 1), "(8.6)",
           fmt::format("g~ g^-1 + (g~ g^-1)^T + alpha_{} I >= 0 over D_{}, alpha_{} = {} < 2/sqrt(n_i) = {:.4f}{}", i + 1,
                       i + 1, i + 1, alpha, limit, alpha < limit ? "" : " (violated)"),
           "lambda_min of (8.6)", 0.0, false},
          dom,
          [g_tilde_at, g_inv, alpha](const auto& z) {
            using S = std::remove_cvref_t<decltype(z(0))>;
            const Mat<S, 2, 2> A = g_tilde_at(z) * g_inv.cast<S>();
            return Mat<S, 2, 2>(2.0 * A + Mat<S, 2, 2>(alpha * Matd<2, 2>::Identity().cast<S>()));
          })),
      c.opt, fmt::format("alpha_{} = {} satisfies (8.6)", i + 1, alpha), true);
  a82.note = fmt::format("the smallest alpha_i that (8.6) allows is {:.4f}", alpha - a82.margin);
  rep.conditions.push_back(std::move(a82));
}

/// (8.6) and the bounds (8.3)-(8.5) along a run of the case.
void check_along_run(const Scenario& sc, VerifyReport& rep) {
  Ch8Loop L;
  const CaseRun run = run_case(sc, {}, L);
  const auto& m = run.metrics;
  const long rows = static_cast<long>(run.result.rows);
  rep.conditions.push_back(design::along_run(
      {"Assumption 8.2 along the run", "(8.6)", "(8.6) at every output row of the run (i = 1, 2, 3)",
       "min lambda_min of (8.6)"},
      m.value("assumption82_margin_along_run", NAN), rows, "(8.6) holds", true,
      run.result.ok() ? "" : run.result.message));
  rep.conditions.push_back(design::along_run(
      {"Assumption 8.1 along the run", "(8.3)-(8.5)",
       "the realisation psi^a, psi^b, g~ inside delta^a, delta^b, rho at every row", "min of (bound - size)/(1 + bound)",
       -1e-12},
      -m.value("realisation_excess_over_bounds", NAN), rows, "the bounds hold", true,
      "||psi_i^a|| equals its bound sqrt(x_4^2 + (1 + a^2) Q^2): margin 0 up to rounding"));
  rep.conditions.push_back(design::along_run(
      {"(8.42) along the run", "(8.42)",
       "sum sigma_i^T sigma_i'/||sigma_i|| <= -sum (1 - alpha_i sqrt(n_i)/2) zeta_i + sum nu_i (ideal law, every row)",
       "min of the right side - the left side"},
      -m.value("reaching_condition_margin", NAN), rows, "the proof's bound (8.42)", true,
      fmt::format("(8.31) itself: max sum sigma_i^T sigma_i'/||sigma_i|| = {:.4g} along the run",
                  m.value("composite_reaching_max", NAN))));
}

double sinc(double x) { return x == 0.0 ? 1.0 : std::sin(x) / x; }

/// -x_i^a . f_i^s(x_i^a) / ||x_i^a||^2 on S_i (8.21): V_i' = -K_i times it times ||x_i^a||^2.
template <class S>
S decay_rate(const Sys& sys, int i, const Vec<S, 3>& xa) {
  return -xa.dot(sys.fa(i, sys.on_surface(i, xa))) / S(xa.squaredNorm());
}
/// gamma_ij(x_j^a) on S_j: delta^a_ij(x_j on S_j)/||x_j^a|| (the bound (8.3) with x_j^b = -phi_j).
template <class S>
S gamma_on_surface(const Sys& sys, int j, const Vec<S, 3>& xa) {
  using std::sqrt;
  return sys.delta_a_on_follower(j, sys.on_surface(j, xa)) / sqrt(S(xa.squaredNorm()));
}
/// The printed gamma_21 (8.56) and gamma_32 (8.57) at x_j^a.
template <class S>
S printed_gamma(int j, const Vec<S, 3>& xa) {
  using std::sqrt;
  return j == 0 ? 13.9 * sqrt(0.0001 + square(xa(2))) + 0.7 : 13.6 * sqrt(0.001 + square(xa(2))) + 0.84;
}

/// Theorem 8.1 with functions from the model, the printed gamma_21, gamma_32
/// as bounds, Assumption 8.3 (ii) with the printed varsigma_i3, and Theorem
/// 8.1 with the printed functions. M has limits at x_i^a = 0 but 0/0 values
/// there: each is asked outside the ball ||x_i^a|| <= r_min (verify.r_min).
void check_theorem81(const Ch8Checks& c, VerifyReport& rep) {
  const Sys sys = c.sys;
  const double r2 = c.P.r_min * c.P.r_min;
  const std::array<double, kN> K = {c.P.K[0], c.P.K[1], c.P.K[2]};
  design::Box<9> box;
  for (int i = 0; i < kN; ++i) {
    box.lo.segment<3>(3 * i) = c.Di.lo.head<3>();
    box.hi.segment<3>(3 * i) = c.Di.hi.head<3>();
  }
  std::vector<std::string> names;
  for (int i = 1; i <= kN; ++i)
    for (int k = 1; k <= 3; ++k) names.push_back(fmt::format("x{}{}", i, k));
  const auto dom9 = design::domain_box(box, names, {"m", "m", "rad", "m", "m", "rad", "m", "m", "rad"});
  const auto dom3 = design::domain_box(xa_box(c.Di), {"x_j1", "x_j2", "x_j3"}, {"m", "m", "rad"});
  const auto outside_ball9 = [r2](const auto& z) {  // min_i ||x_i^a||^2 - r_min^2 > 0
    using S = std::remove_cvref_t<decltype(z(0))>;
    using std::min;
    S m = S(z.template segment<3>(0).squaredNorm());
    for (int i = 1; i < kN; ++i) m = min(m, S(z.template segment<3>(3 * i).squaredNorm()));
    return m - r2;
  };
  const auto outside_ball3 = [r2](const auto& z) {
    using S = std::remove_cvref_t<decltype(z(0))>;
    return S(z.squaredNorm()) - r2;
  };
  // V_i = K_i/2 ||x_i^a||^2 (8.59): varsigma_i3^2 = -V_i' = K_i decay ||x||^2, mu_i4 = K_i,
  // gamma_ij only for j = i - 1 (psi_1^a = 0)
  const auto M_of = [sys, K](bool printed) {
    return [sys, K, printed](const auto& z) {
      using S = std::remove_cvref_t<decltype(z(0))>;
      using std::max;
      using std::sqrt;
      const auto xa = [&](int i) { return Vec<S, 3>(z.template segment<3>(3 * i)); };
      const Eigen::Matrix<S, Eigen::Dynamic, 1> ones = Eigen::Matrix<S, Eigen::Dynamic, 1>::Constant(kN, S(1.0));
      return design::grf_interconnection_matrix(
          ones,
          [&](int i, const S&) {
            if (!printed) return S(sqrt(max(S(0.0), S(K[i] * decay_rate(sys, i, xa(i))))));
            return S(K[i] * sqrt(kPrintedMu3Coeff[i] * sinc(xa(i)(2))));
          },
          [&](int i, const S&) { return S(K[i]); },
          [&](int i, int j, const S&) {
            if (j != i - 1) return S(0.0);
            return printed ? printed_gamma(j, xa(j)) : gamma_on_surface(sys, j, xa(j));
          },
          printed);
    };
  };
  auto t81 = design::positive_definite<9>(
      {"Theorem 8.1", "Theorem 8.1", "M^T + M > 0 on the sliding surface over D_1^a x D_2^a x D_3^a (V_i of (8.59))",
       "lambda_min((M + M^T)/2)", 1e-12},
      dom9, M_of(false));
  rep.conditions.push_back(design::evaluate(
      design::shared_spec(std::move(design::restrict_to<9>(t81, outside_ball9))), c.opt, "M^T + M > 0 \"by direct computation\"",
      true,
      fmt::format("m_ii = mu_i3^2 (the proof's quadratic form, as in Theorem 7.1) with mu_i3^2 = -V_i'/||x_i^a||^2 "
                  "from f_i^s (8.21); gamma_ij = delta^a_ij(x_j on S_j)/||x_j^a||; asked where every ||x_i^a|| > {}",
                  c.P.r_min)));
  auto t81p = design::positive_definite<9>(
      {"Theorem 8.1 (printed functions)", "Theorem 8.1",
       "M^T + M > 0 with the printed mu_i3 = K_i sqrt(c_i sin x_i3/x_i3), mu_i4 = K_i, gamma_21 (8.56), gamma_32 (8.57)",
       "lambda_min((M + M^T)/2), m_ii = mu_i3 as printed", 1e-12},
      dom9, M_of(true));
  rep.conditions.push_back(design::evaluate(design::shared_spec(std::move(design::restrict_to<9>(t81p, outside_ball9))), c.opt,
                                            "M^T + M > 0", true));
  // the printed gamma_21, gamma_32 as bounds on S_1, S_2
  auto gam = design::inequality<3>(
      {"(8.56)-(8.57)", "(8.56)-(8.57)", "||psi_i^s|| <= gamma_{i,i-1} ||x_{i-1}^a|| with the printed gamma_21, gamma_32",
       "min of printed gamma - delta^a on S_j / ||x_j^a||", 0.0, false},
      dom3, [sys](const auto& x) {
        using std::min;
        return min(printed_gamma(0, x) - gamma_on_surface(sys, 0, x), printed_gamma(1, x) - gamma_on_surface(sys, 1, x));
      });
  rep.conditions.push_back(design::evaluate(design::shared_spec(std::move(design::restrict_to<3>(gam, outside_ball3))), c.opt,
                                            "gamma_21, gamma_32 bound psi^s", true));
  // Assumption 8.3 (ii) with the printed varsigma_i3: V_i' <= -varsigma_i3^2
  for (int i = 0; i < kN; ++i) {
    auto a83 = design::inequality<3>(
        {fmt::format("Assumption 8.3 (ii) printed (i = {})", i + 1), "Assumption 8.3",
         fmt::format("V_{}' <= -varsigma_{}3^2 with the printed varsigma_{}3 = K_{} sqrt({} sin x_{}3/x_{}3) r, K_{} = {}",
                     i + 1, i + 1, i + 1, i + 1, kPrintedMu3Coeff[i], i + 1, i + 1, i + 1, K[i]),
         "(-V_i' - varsigma_i3^2)/||x_i^a||^2", 0.0, false},
        dom3, [sys, K, i](const auto& x) {
          using S = std::remove_cvref_t<decltype(x(0))>;
          return K[i] * decay_rate(sys, i, x) - S(K[i]) * K[i] * kPrintedMu3Coeff[i] * sinc(x(2));
        });
    rep.conditions.push_back(design::evaluate(
        design::shared_spec(std::move(design::restrict_to<3>(a83, outside_ball3))), c.opt, "varsigma_i3 as printed", true,
        "V_i' is linear in K_i and the printed varsigma_i3^2 quadratic: it holds only for K_i small enough"));
  }
}

/// Theorem 8.2's (8.35) over D_1 x D_2 x D_3.
void check_theorem82(const Ch8Checks& c, VerifyReport& rep) {
  design::Box<15> box;
  for (int i = 0; i < kN; ++i) {
    box.lo.segment<5>(5 * i) = c.Di.lo;
    box.hi.segment<5>(5 * i) = c.Di.hi;
  }
  std::vector<std::string> names, units;
  for (int i = 1; i <= kN; ++i)
    for (int k = 1; k <= 5; ++k) {
      names.push_back(fmt::format("x{}{}", i, k));
      units.push_back(k == 3 || k == 5 ? "rad" : k == 4 ? "m/s" : "m");
    }
  const auto laws = c.L.controller.laws;
  const Sys sys = c.sys;
  const auto lhs = [laws, sys](const auto& z) {
    using S = std::remove_cvref_t<decltype(z(0))>;
    const std::array<Vec<S, 5>, kN> X = {Vec<S, 5>(z.template segment<5>(0)), Vec<S, 5>(z.template segment<5>(5)),
                                         Vec<S, 5>(z.template segment<5>(10))};
    S s = S(0.0);
    for (int i = 0; i < kN; ++i) {
      const auto& w = laws[static_cast<std::size_t>(i)];
      s += design::distribution_error_weight(w.alpha, w.n) * w.zeta(0.0, X[static_cast<std::size_t>(i)]) - sys.nu_bound(i, X);
    }
    return s;
  };
  const double lhs0 = lhs(Vecd<15>::Zero().eval()) + 0.3 * c.sys.v0;  // sum of the weighted zeta_i at x = 0
  rep.conditions.push_back(design::evaluate(
      design::shared_spec(design::inequality<15>({"Theorem 8.2", "(8.35)", "sum_i (1 - alpha_i sqrt(n_i)/2) zeta_i > sum_i nu_i over D_1 x D_2 x D_3",
                                     "sum_i (1 - alpha_i sqrt(n_i)/2) zeta_i - sum_i nu_i", 1e-12},
                                    design::domain_box(box, names, units), lhs)),
      c.opt, "zeta_1 = 1 + 1.44||x_1||, zeta_2 = 1 + 1.19||x_2||, zeta_3 = 1 guarantee (8.35)", true,
      fmt::format("at x = 0 the left side is {:.4f} and nu_1 + nu_2 = 0.2 v0 + 0.1 v0 = {:.4g}: nu_i does not vanish "
                  "at the origin (|x_24 + v0|)",
                  lhs0, 0.3 * c.sys.v0)));
}

VerifyReport verify(const Scenario& sc) {
  Ch8Checks c;
  c.P = read_params<Ch8Params>(sc);
  build(c.P, c.L, c.beta);
  c.sys = c.L.plant.sys;
  c.Di = design::box_of(c.sys.domain());
  c.opt = sampling_options(sc);
  VerifyReport rep;
  rep.domain = "D_i of (8.53), its closure; on S_i (x_i^b = -phi_i(x_i^a)) for Theorem 8.1";
  check_phi_jacobian_bound(c, rep);
  for (int i = 0; i < kN; ++i) check_input_distribution(c, i, rep);
  check_along_run(sc, rep);
  check_theorem81(c, rep);
  check_theorem82(c, rep);
  return rep;
}

}  // namespace

SystemDef vehicle_following_system() {
  SystemDef d;
  d.name = "vehicle-following";
  d.columns = columns_of(ch8_signals());
  d.params = schema_of<Ch8Params>();
  d.run = run;
  d.verify = verify;
  // smc export: one image per car, (8.33) on x_i (firmware/laws/vehicle_following.hpp), with the
  // host's beta_i of (8.18) (a search over D_i^a the board does not repeat)
  FirmwareLaw fw;
  fw.header = "vehicle_following.hpp";
  fw.step = "decentralised_state.hpp";  // the step on (t, x_i)
  fw.constants = [](const Scenario& sc) {
    const auto P = read_params<Ch8Params>(sc);
    Ch8Loop L;
    std::array<design::Supremum<3>, kN> beta;
    build(P, L, beta);
    const auto list = [](const char* name, const double* v, const char* what) {
      return fmt::format("inline constexpr double {}[{}] = {{{:.17g}, {:.17g}, {:.17g}}};  // {}\n", name, kN, v[0], v[1],
                         v[2], what);
    };
    double bn[kN];
    for (int i = 0; i < kN; ++i) bn[i] = next_beta(beta, i);
    return fw_number("v0", P.v0, "road.v0, m/s") + fw_number("ts", P.ts, "road.ts, s") +
           fw_number("k1", P.k1, "design.k1 of (8.54)") + fw_number("k2", P.k2, "design.k2 of (8.54)") +
           list("beta_next", bn, "beta_{i+1} of (8.18), computed over D_{i+1}^a (0 for the last car)") +
           list("zeta0", P.zeta0, "controller.zeta0_i") + list("zeta1", P.zeta1, "controller.zeta1_i") +
           list("alpha", P.alpha, "controller.alpha_i of Assumption 8.2") +
           fw_number("n", P.n, "controller.n: n_i of (8.33)") +
           fw_number("eps", P.eps, "controller.eps: element-wise boundary layer of sgn(sigma_i)") +
           fmt::format("inline constexpr int kSubsystems = {};  // one image per car: -DSMC_SUBSYSTEM=1..{}\n", kN, kN);
  };
  fw.subsystems = [](const Scenario&) { return kN; };
  d.firmware = fw;
  const auto cars3 = [](const char* col, const char* label) { return FigurePanel{{col}, label, "t", "t (s)", {"car {i}"}}; };
  d.figures = {
      {"fig8_3_states.png", "Fig. 8.3: states of (8.50)-(8.51) under (8.33)",
       {cars3("x{i}1", "x_i1 = q^e_x (m)"), cars3("x{i}2", "x_i2 = q^e_y - t_s v0 (m)"),
        cars3("x{i}3", "x_i3 = q^e_theta (rad)"), cars3("x{i}4", "x_i4 = v_i - v0 (m/s)"),
        cars3("x{i}5", "x_i5 = phi_i (rad)")}},
      {"fig8_4_controls.png", "Fig. 8.4: controls (8.33)",
       {cars3("F{i}", "F_i (N)"), cars3("omega{i}", "omega_i (rad/s)")}},
      phase_portrait("ch8_phase.png", "phase portrait: speed error against spacing error (8.49)", "x{i}2",
                     "$x_{i2} = q^e_y - t_s v_0$ (m)", "x{i}4", "$x_{i4} = v_i - v_0$ (m/s)", "car {i}"),
  };
  return d;
}

SMC_REGISTER_SYSTEM(vehicle_following_system);

}  // namespace smc::cases
