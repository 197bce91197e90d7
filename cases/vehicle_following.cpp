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
#include <vector>

#include <fmt/format.h>

#include "sweep.hpp"
#include "smc/core/autodiff.hpp"
#include "smc/design/grf_interconnected_checks.hpp"
#include "smc/design/input_distribution_checks.hpp"
#include "smc/design/search_box.hpp"
#include "smc/sim/reaching.hpp"
#include "vehicle_following_case.hpp"

namespace smc::cases {
namespace ch8 {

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

CaseRun run_case(const Scenario& sc, const Progress& progress, Ch8Loop& L) {
  L.signals.list = &ch8_signals();
  sim::SimConfig cfg = sim_config(sc);
  cfg.progress = progress;
  const auto P = read_params<Ch8Params>(sc);
  std::array<design::Supremum<3>, kN> beta;
  build(P, L, beta);
  if (auto rs = realisation_stream(sc)) L.plant.real.draw(*rs);  // a sweep's sample (docs/sweeps.md)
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
    add_string_stability_metrics(m, res, "x{i}2", kN);  // the spacing errors q^e_y - t_s v0
    along_the_run(L, res, m);
  }
  return r;
}

CaseRun run(const Scenario& sc, const Progress& progress) {
  Ch8Loop L;
  return run_case(sc, progress, L);
}

}  // namespace ch8

using namespace ch8;

SystemDef vehicle_following_system() {
  SystemDef d;
  d.name = "vehicle-following";
  d.columns = columns_of(ch8_signals());
  d.params = schema_of<Ch8Params>();
  // the initial set: lateral, spacing and speed errors, heading around the scenario's (inside (8.53))
  for (int i = 1; i <= kN; ++i) {
    d.initial_set.push_back({fmt::format("initial.x{}1", i), -0.2, 0.2});
    d.initial_set.push_back({fmt::format("initial.x{}2", i), -0.5, 0.5});
    d.initial_set.push_back({fmt::format("initial.x{}3", i), -0.02, 0.02});
    d.initial_set.push_back({fmt::format("initial.x{}4", i), -0.5, 0.5});
  }
  d.random_realisation = true;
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

