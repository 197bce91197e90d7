// Three-tank CSTR, decentralised SMC (6.28): spec/cases.md section 4, thesis 6.5.1.
#include <cmath>

#include <fmt/format.h>

#include "cstr_loop.hpp"
#include "registry.hpp"
#include "smc/design/decentralised_checks.hpp"
#include "smc/design/domain_check.hpp"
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

VerifyReport verify_cstr(const Scenario& sc) {
  CstrLoop L;
  build(sc, L);
  const CstrParams& p = L.p;
  const double K = sc.number("design.K");
  VerifyReport rep;
  rep.domain = "D of 6.5.1: C_Ai in [0, 4] kmol/m^3 (0 to the largest feed), |T_i - T_i^s| <= 100 K";
  design::SamplingOptions opt = sampling_options(sc);
  // Assumption 6.1
  for (int i = 0; i < 3; ++i) {
    const design::MatrixXd A = p.a(i) * design::MatrixXd::Identity(2, 2);
    const design::MatrixXd B = (design::MatrixXd(2, 1) << 0.0, p.b(i)).finished();
    Eigen::JacobiSVD<design::MatrixXd> svd(design::ctrb(A, B));
    ConditionReport c;
    c.id = fmt::format("Assumption 6.1, tank {}", i + 1);
    c.equation = "(6.37)-(6.39)";
    c.statement = "(A_i, B_i) controllable and rank B_i = m_i";
    c.verdict = design::is_controllable(A, B) ? design::Verdict::Holds : design::Verdict::Fails;
    c.margin = svd.singularValues()(1) / svd.singularValues()(0);
    c.margin_meaning = "sigma_min / sigma_max of ctrb(A_i, B_i)";
    c.thesis_claim = "assumed for the design (Assumption 6.1)";
    c.agrees = c.verdict == design::Verdict::Holds;
    c.note = "A_i = a_i I: the concentration is not controllable from Q_i; the design survives because "
             "A_i1 = a_i < 0 is stable for any K (the sliding mode needs no placement)";
    rep.conditions.push_back(c);
  }
  // Lyapunov (6.15), Q_i = I
  double P[3];
  const double printed[3] = {-0.005, -0.0115, -0.0237};
  for (int i = 0; i < 3; ++i) {
    const design::MatrixXd A1 = (design::MatrixXd(1, 1) << p.a(i)).finished();
    const design::MatrixXd Pm = design::lyap(A1, design::MatrixXd::Identity(1, 1));
    P[i] = Pm(0, 0);
    ConditionReport c;
    c.id = fmt::format("Lyapunov (6.15), tank {}", i + 1);
    c.equation = "(6.15)";
    c.statement = "A_i1^T P_i + P_i A_i1 = -Q_i, Q_i = I, with P_i > 0";
    c.verdict = P[i] > 0 ? design::Verdict::Holds : design::Verdict::Fails;
    c.margin = P[i];
    c.margin_meaning = fmt::format("P_i = {:.6g} (residual {:.2g})", P[i], std::abs(2 * p.a(i) * P[i] + 1.0));
    c.thesis_claim = fmt::format("P_{} = {} (printed)", i + 1, printed[i]);
    c.agrees = false;
    c.note = "the printed P_i are negative, which (6.15) with Q_i > 0 and a stable A_i1 excludes: a sign typo; magnitudes agree";
    rep.conditions.push_back(c);
  }
  // Theorem 6.1 over z^a = (z_11, z_21, z_31)
  {
    auto gamma_s = [&](int i) {  // Gamma^s_ii(z) = [T Xi_ii(T^{-1}(z, 0))]^a
      return [&p, i, K](const auto& zv) {
        using S = typename std::remove_cvref_t<decltype(zv)>::Scalar;
        const Vec<S, 2> x(zv(0), -K * zv(0));
        return Vec<S, 1>(p.Xi_ii<S>(i, x)(0));
      };
    };
    design::Box<3> box{Vecd<3>(-p.Cs[0], -p.Cs[1], -p.Cs[2]), Vecd<3>(4.0 - p.Cs[0], 4.0 - p.Cs[1], 4.0 - p.Cs[2])};
    design::SamplingOptions o = opt;
    o.accept = 1e-9;
    o.reject = 0.0;
    double offset = 0.0;
    for (int i = 0; i < 3; ++i) offset = std::max(offset, std::abs(gamma_s(i)(Vecd<1>(0.0))(0)));
    const auto res = design::check_over_box<3>(
        [&](const Vecd<3>& za) {
          Eigen::MatrixXd M = Eigen::MatrixXd::Zero(3, 3);
          const double s11 = std::sin(za(0)), c31 = std::cos(za(2));
          const double gam[3] = {5.0 * s11 * s11, 0.0, 2.0 * c31 * c31};  // delta^a bounds on S (Lemma 6.1)
          for (int i = 0; i < 3; ++i) {
            const double Gt = design::mean_value_jacobian<1>(gamma_s(i), Vecd<1>(za(i)))(0, 0);  // (6.19)
            for (int j = 0; j < 3; ++j) {
              const bool own_row_gamma = (i == 0) || (i == 2 && j == 2);
              const double g = own_row_gamma ? gam[i] : 0.0;
              M(i, j) = -2.0 * P[i] * g;
            }
            M(i, i) += 1.0 - std::abs(2.0 * P[i] * Gt);                 // lambda_min(Q_i) - varsigma_ii
            const int u = p.up[i];
            M(i, u) -= std::abs(2.0 * P[i] * p.Fup(i) / p.V[i]);        // varsigma_i,up
          }
          return design::theorem61_margin(M);
        },
        box, o);
    rep.conditions.push_back(make_report(
        "Theorem 6.1", "(6.25)", "M^T + M > 0 on the sliding surface over the domain (z^a = (z_11, z_21, z_31))", res,
        {"z11", "z21", "z31"}, "lambda_min((M + M^T)/2)", "holds in D (verified with an LMI toolbox)", true,
        fmt::format("Gamma~_ii by the mean-value form of the model's Xi_ii; |Gamma^s_ii(0)| = {:.3g} (Table 6.2 is rounded); "
                    "gamma_1j = 5 sin^2(z11), gamma_33 = 2 cos^2(z31) from the delta^a bounds",
                    offset)));
  }
  // Theorem 6.2 (6.29): sum zeta_i > sum nu_i, nu_1 = 0.5 sin^2(z11)(||z2|| + ||z3||)
  {
    Vecd<6> lo, hi;
    for (int i = 0; i < 3; ++i) {
      lo(2 * i) = -p.Cs[i];
      hi(2 * i) = 4.0 - p.Cs[i];
      lo(2 * i + 1) = -100.0 - 0.4;
      hi(2 * i + 1) = 100.0 + 0.4;
    }
    design::SamplingOptions o = opt;
    o.accept = 1e-9;
    o.reject = 0.0;
    const auto res = design::check_over_box<6>(
        [&](const Vecd<6>& z) {
          double zeta = 0.0;
          for (int i = 0; i < 3; ++i) zeta += L.laws[static_cast<std::size_t>(i)].zeta(0.0, Vecd<2>(z.segment<2>(2 * i)));
          const double s11 = std::sin(z(0));
          const double nu = 0.5 * s11 * s11 * (z.segment<2>(2).norm() + z.segment<2>(4).norm());
          return zeta - nu;
        },
        design::Box<6>{lo, hi}, o);
    rep.conditions.push_back(make_report("Theorem 6.2", "(6.29)", "sum_i zeta_i(z_i) > sum_i nu_i(z) over D", res,
                                         {"z11", "z12", "z21", "z22", "z31", "z32"}, "sum zeta - sum nu",
                                         "holds in D (direct computation)", true));
  }
  return rep;
}

}  // namespace

SystemDef cstr_system() {
  SystemDef d;
  d.name = "cstr";
  d.solvers = {"dopri5", "rk4", "rosenbrock4"};
  d.params = params();
  d.run = [](const Scenario& sc, const Progress& progress) {
    sim::SimConfig cfg = sim_config(sc);
    cfg.progress = progress;
    CstrLoop L;
    build(sc, L);
    L.sampled = cfg.mode == sim::Mode::Sampled;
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
    add_large_scale_metrics(m, r, {"Q1", "Q2", "Q3"});
    m["in_domain"] = r.reason != sim::StopReason::LeftDomain;
    m["reaching_test"] = fmt::format("max_i |sigma_i| <= {}", L.eps);
    return run;
  };
  d.verify = verify_cstr;
  return d;
}

SMC_REGISTER_SYSTEM(cstr_system);

}  // namespace smc::cases
