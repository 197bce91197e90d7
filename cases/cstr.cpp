// Three-tank CSTR, decentralised SMC (6.28): spec/cases.md section 4, thesis 6.5.1.
#include <cmath>

#include <fmt/format.h>

#include "cstr_loop.hpp"
#include "registry.hpp"
#include "smc/design/linear.hpp"

namespace smc::cases {

namespace {

std::vector<ParamSpec> params() {
  std::vector<ParamSpec> p = sim_params();
  const std::vector<ParamSpec> own = {
      {"design.K", ParamType::Number, "K_i of T_i = [[1, 0], [K, 1]] (6.6) (the thesis: -0.1)", {}, {}},
      {"controller.eps", ParamType::Number, "boundary layer of sgn(z_i2) in (6.28), K", {},
       positive("the boundary layer (3.45) needs eps > 0")},
      {"uncertainty.enabled", ParamType::Choice, "on: the realisation of cases.md; off", {"on", "off"}, {}},
  };
  p.insert(p.end(), own.begin(), own.end());
  for (int i = 1; i <= 3; ++i) {
    p.push_back({fmt::format("initial.dCA{}", i), ParamType::Number, fmt::format("C_A{}(0) - C_A{}^s, kmol/m^3", i, i), {}, {}});
    p.push_back({fmt::format("initial.dT{}", i), ParamType::Number, fmt::format("T_{}(0) - T_{}^s, K", i, i), {}, {}});
  }
  return p;
}

void build(const Scenario& sc, CstrLoop& L) {
  const double K = sc.number("design.K");
  const design::MatrixXd B = (design::MatrixXd(2, 1) << 0.0, L.p.b(0)).finished();
  const design::MatrixXd Tt = design::regular_form(B);  // = I: B is already (0, b)
  const design::MatrixXd T = design::sliding_transform(Tt, (design::MatrixXd(1, 1) << K).finished());
  L.T = T;
  L.Tinv = T.inverse();
  L.eps = sc.number("controller.eps");
  L.uncertain = sc.text("uncertainty.enabled") == "on";
  const double rho_a[3] = {1000, 2000, 0}, rho_b[3] = {800, 600, 0};  // (6.46)-(6.47), rho_3 = 0
  const double zeta_base[3] = {250, 100, 100}, zeta_c[3] = {0.5, 0, 0};
  for (int i = 0; i < 3; ++i) {
    CstrLaw& w = L.laws[static_cast<std::size_t>(i)];
    const double a = L.p.a(i);
    const design::MatrixXd A = a * design::MatrixXd::Identity(2, 2);
    const design::MatrixXd Bi = (design::MatrixXd(2, 1) << 0.0, L.p.b(i)).finished();
    const design::MatrixXd Az = T * A * T.inverse();
    w.T = L.T;
    w.A3 = Az.block(1, 0, 1, 1);
    w.A4 = Az.block(1, 1, 1, 1);
    w.B2 = (T * Bi).block(1, 0, 1, 1);
    const int down = (i + 1) % 3;  // the tank fed by tank i
    w.known = CstrKnown{&L.p, i, L.T, L.Tinv, L.p.Fup(down) / L.p.V[down]};
    w.rho = CstrRho{L.Tinv, rho_a[i], rho_b[i]};
    w.mu = CstrMu{i};
    w.zeta = CstrZeta{zeta_base[i], zeta_c[i]};
    w.law = SwitchingLaw<1>{SwitchingKind::ElementwiseBoundaryLayer, Vecd<1>(L.eps)};
  }
}

}  // namespace

SystemDef cstr_system() {
  SystemDef d;
  d.name = "cstr";
  d.params = params();
  d.run = [](const Scenario& sc, const Progress& progress) {
    sim::SimConfig cfg = sim_config(sc);
    cfg.progress = progress;
    CstrLoop L;
    build(sc, L);
    CstrLoop::State x0;
    for (int i = 0; i < 3; ++i) {
      x0[static_cast<std::size_t>(2 * i)] = L.p.Cs[i] + sc.number(fmt::format("initial.dCA{}", i + 1));
      x0[static_cast<std::size_t>(2 * i + 1)] = L.p.Ts[i] + sc.number(fmt::format("initial.dT{}", i + 1));
    }
    CaseRun run;
    run.result = sim::simulate(L, x0, cfg);
    const auto& r = run.result;
    auto& m = run.metrics;
    m["T_i"] = {{L.T(0, 0), L.T(0, 1)}, {L.T(1, 0), L.T(1, 1)}};
    m["B2_inverse"] = {1.0 / L.laws[0].B2(0, 0), 1.0 / L.laws[1].B2(0, 0), 1.0 / L.laws[2].B2(0, 0)};
    m["jacobian_evaluations"] = r.jacobian_evaluations;
    if (r.rows) {
      const auto xn = sim::column_values(r, "x_norm");
      const auto t = sim::column_values(r, "t");
      std::optional<double> settle;
      for (std::size_t i = 0; i < r.rows; ++i)
        if (xn[i] > 0.02 * xn[0]) settle = t[i];
      m["settling_time_2pct"] = (settle && *settle >= t.back()) ? nlohmann::json(nullptr)
                                : settle ? nlohmann::json(*settle) : nlohmann::json(0.0);
      m["final_state_norm"] = xn.back();
      m["max_abs_u"] = max_abs(r, {"Q1", "Q2", "Q3"});
    }
    m["in_domain"] = r.reason != sim::StopReason::LeftDomain;
    m["reaching_test"] = fmt::format("max_i |sigma_i| <= {}", L.eps);
    return run;
  };
  return d;
}

}  // namespace smc::cases
