// Three-tank CSTR, decentralised SMC (6.28): docs/cases.md, cstr; thesis 6.5.1.
#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "sweep.hpp"
#include "cstr_loop.hpp"
#include "registry.hpp"
#include "smc/design/decentralised_checks.hpp"
#include "smc/design/domain_check.hpp"
#include "smc/design/search_box.hpp"
#include "smc/design/linear.hpp"

namespace smc::cases {

namespace {

struct CstrParams {
  SimParams sim = SimParams::in_hours();  // the model (3.89)-(3.94) is in hours
  double K = 0, eps = 0;
  bool uncertain = true;
  double dCA[3] = {}, dT[3] = {};
  double CA_max = 4.0, dT_max = 100.0;  // D of 6.5.1
  double Q[3] = {1.0, 1.0, 1.0};        // Q_i of (6.15): the thesis takes Q_i = 1 (its P_i = 1/(2|a_i|))
  template <class V>
  void visit(V& v) {
    sim.visit(v);
    v.number("domain.CA_max", CA_max, "kmol/m^3",
             "D: 0 <= C_Ai <= CA_max (4: the largest feed; the printed D has no upper bound)",
             positive("the domain needs CA_max > 0"), Default::FromField);
    v.number("domain.dT_max", dT_max, "K", "D: |T_i - T_i^s| <= dT_max (6.5.1)", positive("the domain needs dT_max > 0"),
             Default::FromField);
    v.number("design.K", K, "K m^3/kmol", "K_i of T_i = [[1, 0], [K, 1]] (6.6) (the thesis: -0.1)");
    for (int i = 1; i <= 3; ++i)
      v.number(fmt::format("design.Q{}", i), Q[i - 1], "1",
               fmt::format("Q_{} of (6.15), A_i1^T P_i + P_i A_i1 = -Q_i (1 x 1; the thesis: 1); Theorem 6.1 only", i),
               positive("(6.15) needs Q_i > 0"), Default::FromField);
    v.number("controller.eps", eps, "K", "boundary layer of sgn(z_i2) in (6.28)",
             positive("the boundary layer (3.45) needs eps > 0"));
    v.flag("uncertainty.enabled", uncertain, "on: the realisation of cases.md; off");
    for (int i = 1; i <= 3; ++i) {
      v.number(fmt::format("initial.dCA{}", i), dCA[i - 1], "kmol/m^3", fmt::format("C_A{}(0) - C_A{}^s", i, i));
      v.number(fmt::format("initial.dT{}", i), dT[i - 1], "K", fmt::format("T_{}(0) - T_{}^s", i, i));
    }
  }
};

/// zeta_i = base_i + c_i ||z_i|| of (6.28) (docs/cases.md, cstr).
constexpr double kZetaBase[3] = {250, 100, 100}, kZetaC[3] = {0.5, 0, 0};

void build(const Scenario& sc, CstrLoop& L) {
  const CstrParams P = read_params<CstrParams>(sc);
  L.controller.model.C_max = L.plant.p.C_max = P.CA_max;
  L.controller.model.dT_max = L.plant.p.dT_max = P.dT_max;
  const CstrCascade& p = L.controller.model;
  const double K = P.K;
  const design::MatrixXd B = (design::MatrixXd(2, 1) << 0.0, p.b(0)).finished();
  const design::MatrixXd Tt = design::regular_form(B);  // = I: B is already (0, b)
  const design::MatrixXd T = design::sliding_transform(Tt, (design::MatrixXd(1, 1) << K).finished());
  L.controller.T = L.plant.T = T;
  L.plant.Tinv = T.inverse();
  L.controller.eps = P.eps;
  L.plant.uncertain = P.uncertain;
  if (auto rs = realisation_stream(sc)) L.plant.draw(*rs);
  const Matd<2, 2> Tf = T, Tinv = T.inverse();
  const CstrBounds bounds{Tinv};  // model/cstr.hpp, (6.46)-(6.47) and docs/cases.md, cstr
  L.plant.bounds = bounds;
  for (int i = 0; i < 3; ++i) {  // (6.28), control/cstr_law.hpp
    const design::MatrixXd A = p.a(i) * design::MatrixXd::Identity(2, 2);
    const design::MatrixXd Bi = (design::MatrixXd(2, 1) << 0.0, p.b(i)).finished();
    const design::MatrixXd Az = T * A * T.inverse();
    L.controller.laws[static_cast<std::size_t>(i)] = cstr_law(p, Tf, Tinv, Az(1, 0), Az(1, 1), (T * Bi)(1, 0), i,
                                                              kZetaBase[i], kZetaC[i], L.controller.eps);
  }
}

VerifyReport verify_cstr(const Scenario& sc) {
  const CstrParams params = read_params<CstrParams>(sc);
  CstrLoop L;
  build(sc, L);
  const CstrCascade& p = L.plant.p;
  const Matd<2, 2>& T = L.controller.T;
  VerifyReport rep;
  rep.domain = fmt::format("D of 6.5.1: C_Ai in [0, {:g}] kmol/m^3 (domain.CA_max), |T_i - T_i^s| <= {:g} K (domain.dT_max)",
                           p.C_max, p.dT_max);
  const design::SamplingOptions opt = sampling_options(sc);
  std::vector<design::SlidingLyapunov> lyap;
  const double printed[3] = {-0.005, -0.0115, -0.0237};
  for (int i = 0; i < 3; ++i) {
    const design::MatrixXd A = p.a(i) * design::MatrixXd::Identity(2, 2);
    const design::MatrixXd B = (design::MatrixXd(2, 1) << 0.0, p.b(i)).finished();
    design::Condition c = design::controllability_condition(fmt::format("Assumption 6.1, tank {}", i + 1), "(6.37)-(6.39)", A, B);
    design::attach(c, design::controllable_single_input(
                          {c.id, c.equation, c.statement, "|det [B_i, A_i B_i]| (0: not controllable)"}, A, B));
    rep.conditions.push_back(design::claim(c, "assumed for the design (Assumption 6.1)", true,
                                           "A_i = a_i I: the concentration is not controllable from Q_i; the design survives "
                                           "because A_i1 = a_i < 0 is stable for any K (the sliding mode needs no placement)"));
  }
  for (int i = 0; i < 3; ++i) {
    const design::MatrixXd A1 = (design::MatrixXd(1, 1) << p.a(i)).finished();  // A_i1 of (6.7): A_i = a_i I
    lyap.push_back(design::sliding_lyapunov(A1, params.Q[i] * design::MatrixXd::Identity(1, 1)));
    design::Condition c = design::sliding_lyapunov_condition(fmt::format("Lyapunov (6.15), tank {}", i + 1), lyap.back());
    design::attach(c, design::hurwitz({c.id, c.equation, "A_i1 Hurwitz: (6.15) has a unique solution P_i > 0 for Q_i > 0",
                                       "-a_i (Routh-Hurwitz; > 0: A_i1 Hurwitz)"},
                                      A1));
    c.thesis_claim = fmt::format("P_{} = {} (printed)", i + 1, printed[i]);
    c.agrees = false;
    c.note = "the printed P_i are negative, which (6.15) with Q_i > 0 and a stable A_i1 excludes: a sign typo; magnitudes agree";
    rep.conditions.push_back(c);
  }
  // Theorem 6.1 over z^a = (z_11, z_21, z_31) = (x_11, x_21, x_31), from D
  const design::Box<3> za_box = design::stacked<1, 3>([&](int i) {
    const design::Box<2> x = design::box_of(p.domain(i));
    return design::Box<1>{x.lo.head<1>(), x.hi.head<1>()};
  });
  const CstrBounds& bounds = L.plant.bounds;  // model/cstr.hpp
  double offset = 0.0;  // |Gamma^s_ii(0)|: Table 6.2 is rounded
  for (int i = 0; i < 3; ++i) offset = std::max(offset, std::abs(p.Xi_ii<double>(i, Vecd<2>::Zero())(0)));
  // the known Xi_ii and upstream inflows of the model (6.37)-(6.39), decomposed by (6.19)
  auto t61 = std::make_shared<design::ConditionSpec>(design::interconnection_condition<CstrCascade, 3>(
      {"Theorem 6.1", "(6.25)", "M^T + M > 0 on the sliding surface over the domain (z^a = (z_11, z_21, z_31))",
       "lambda_min((M + M^T)/2)"},
      design::domain_box(za_box, {"z11", "z21", "z31"}, {"kmol/m^3"}), p, std::vector<Matd<2, 2>>(3, T), lyap,
      [bounds](const auto& za) { return bounds.gamma_a(za); }));  // Lemma 6.1 on S
  // on S (z_i2 = 0) the temperature deviation is x_i2 = -K x_i1: the points of
  // the box whose temperature leaves D (|x_i2| <= dT_max) are not asked
  design::restrict_to<3>(*t61, [K = params.K, dT = p.dT_max](const auto& za) {
    using S = typename std::remove_cvref_t<decltype(za)>::Scalar;
    using std::abs;
    S h = S(dT) - abs(S(K) * za(0));
    for (int i = 1; i < 3; ++i) {
      const S hi = S(dT) - abs(S(K) * za(i));
      using std::min;
      h = min(h, hi);
    }
    return h;
  });
  rep.conditions.push_back(design::evaluate(
      t61, opt, "holds in D (verified with an LMI toolbox)", true,
      fmt::format("Gamma~_ii by the mean-value form of the model's Xi_ii; |Gamma^s_ii(0)| = {:.3g} (Table 6.2 is rounded); "
                  "gamma_1j = 5 sin^2(z11), gamma_33 = 2 cos^2(z31) from the delta^a bounds",
                  offset)));
  // Theorem 6.2 (6.29) over z = T x, x in D: nu_1 = 0.5 sin^2(z11)(||z2|| + ||z3||)
  const design::Box<6> z_box = design::require_bounded(
      design::stacked<2, 3>([&](int i) { return design::image(T, design::box_of(p.domain(i))); }), "Theorem 6.2");
  auto t62 = std::make_shared<design::ConditionSpec>(design::reaching_dominance_condition<2, 6>(
      {"Theorem 6.2", "(6.29)", "sum_i zeta_i(z_i) > sum_i nu_i(z) over D", "sum zeta - sum nu"},
      design::domain_box(z_box, {"z11", "z12", "z21", "z22", "z31", "z32"}, {"kmol/m^3", "K", "kmol/m^3", "K", "kmol/m^3", "K"}),
      L.controller.laws, [bounds](const auto& z) {
        using S = typename std::remove_cvref_t<decltype(z)>::Scalar;
        const Vec<S, 2> zi[3] = {z.template segment<2>(0), z.template segment<2>(2), z.template segment<2>(4)};
        return bounds.nu(0.0, zi);
      }));
  rep.conditions.push_back(design::evaluate(t62, opt, "holds in D (direct computation)", true));
  return rep;
}

}  // namespace

SystemDef cstr_system() {
  SystemDef d;
  d.name = "cstr";
  d.columns = columns_of(cstr_signals());
  d.params = schema_of<CstrParams>();
  for (int i = 1; i <= 3; ++i) {  // around (0.20, 5), (-0.20, -4), (0.15, 3): inside 0 <= C_A, |dT| <= 100
    d.initial_set.push_back({fmt::format("initial.dCA{}", i), -0.1, 0.1});
    d.initial_set.push_back({fmt::format("initial.dT{}", i), -3.0, 3.0});
  }
  d.random_realisation = true;
  d.run = [](const Scenario& sc, const Progress& progress) {
    sim::SimConfig cfg = sim_config(sc);
    cfg.progress = progress;
    const CstrParams P = read_params<CstrParams>(sc);
    CstrLoop L;
    build(sc, L);
    L.sampled = cfg.mode == sim::Mode::Sampled;
    const CstrCascade& p = L.plant.p;
    const CstrControl& c = L.controller;
    CstrLoop::State x0;
    for (int i = 0; i < 3; ++i) {
      x0[static_cast<std::size_t>(2 * i)] = p.Cs[i] + P.dCA[i];
      x0[static_cast<std::size_t>(2 * i + 1)] = p.Ts[i] + P.dT[i];
    }
    CaseRun run;
    // for the firmware's replay (smc export): one tape per tank, each (t, x_i) -> (Q_i, sigma_i)
    run.subsystem_tapes = subsystem_tapes_for(sc, cfg, L.columns().size(), "cstr", 3, {"x{i}1", "x{i}2"}, {"Q{i}"});
    for (std::size_t i = 0; i < run.subsystem_tapes.size(); ++i) L.controller.tapes[i] = run.subsystem_tapes[i];
    run.result = sim::simulate(L, x0, cfg);
    const auto& r = run.result;
    auto& m = run.metrics;
    m["T_i"] = {{c.T(0, 0), c.T(0, 1)}, {c.T(1, 0), c.T(1, 1)}};
    m["B2_inverse"] = {1.0 / c.laws[0].B2(0, 0), 1.0 / c.laws[1].B2(0, 0), 1.0 / c.laws[2].B2(0, 0)};
    m["jacobian_evaluations"] = r.jacobian_evaluations;
    add_large_scale_metrics(m, r, {"Q1", "Q2", "Q3"});
    m["in_domain"] = r.reason != sim::StopReason::LeftDomain;
    m["reaching_test"] = fmt::format("max_i |sigma_i| <= {}", c.eps);
    return run;
  };
  d.figures = {
      {"fig6_1_states.png", "Fig. 6.1: CSTR states (3.89)-(3.94)",
       {{{"CA{i}"}, "concentration (kmol/m$^3$)", "t", "t (h)", {"$C_{A{i}}$"}},
        {{"T{i}"}, "temperature (K)", "t", "t (h)", {"$T_{i}$"}}}},
      {"fig6_2_inputs.png", "Fig. 6.2: control inputs (6.28)", {{{"Q{i}"}, "heat rate Q_i (kJ/h)", "t", "t (h)", {"$Q_{i}$"}}}},
      phase_portrait("cstr_phase.png", "phase portrait of each tank: temperature against concentration", "CA{i}",
                     "$C_{Ai}$ (kmol/m$^3$)", "T{i}", "$T_i$ (K)", "tank {i}"),
  };
  d.verify = verify_cstr;
  // smc export: one image per tank, (6.28) on x_i (firmware/laws/cstr.hpp), with the host's design
  FirmwareLaw fw;
  fw.header = "cstr.hpp";
  fw.step = "decentralised_state.hpp";  // the step on (t, x_i)
  fw.constants = [](const Scenario& sc) {
    CstrLoop L;
    build(sc, L);
    const CstrCascade& p = L.controller.model;
    const Matd<2, 2> T = L.controller.T, Tinv = L.plant.Tinv;
    std::string h = fmt::format("inline constexpr double T[4] = {{{:.17g}, {:.17g}, {:.17g}, {:.17g}}};  // T_i of (6.6), row-major\n",
                                T(0, 0), T(0, 1), T(1, 0), T(1, 1));
    h += fmt::format("inline constexpr double Tinv[4] = {{{:.17g}, {:.17g}, {:.17g}, {:.17g}}};  // T_i^-1, row-major\n",
                     Tinv(0, 0), Tinv(0, 1), Tinv(1, 0), Tinv(1, 1));
    std::string a3 = "inline constexpr double A3[3] = {", a4 = "inline constexpr double A4[3] = {",
                b2 = "inline constexpr double B2[3] = {";
    for (int i = 0; i < 3; ++i) {
      const auto& w = L.controller.laws[static_cast<std::size_t>(i)];
      a3 += fmt::format("{}{:.17g}", i ? ", " : "", w.A3(0, 0));
      a4 += fmt::format("{}{:.17g}", i ? ", " : "", w.A4(0, 0));
      b2 += fmt::format("{}{:.17g}", i ? ", " : "", w.B2(0, 0));
    }
    h += a3 + "};  // T A_i T^-1 (6.7), per tank\n" + a4 + "};  // T A_i T^-1 (6.7), per tank\n" + b2 +
         "};  // [T B_i]^b (6.7), per tank\n";
    h += fmt::format("inline constexpr double zeta_base[3] = {{{}}}, zeta_c[3] = {{{}}};  // zeta_i of (6.28)\n",
                     fmt::join(kZetaBase, ", "), fmt::join(kZetaC, ", "));
    h += fw_number("eps", L.controller.eps, "controller.eps: boundary layer of sgn(z_i2)");
    h += fw_number("C_max", p.C_max, "domain.CA_max, kmol/m^3") + fw_number("dT_max", p.dT_max, "domain.dT_max, K");
    h += "inline constexpr int kSubsystems = 3;  // one image per tank: -DSMC_SUBSYSTEM=1..3\n";
    return h;
  };
  fw.subsystems = [](const Scenario&) { return 3; };
  d.firmware = fw;
  return d;
}

SMC_REGISTER_SYSTEM(cstr_system);

}  // namespace smc::cases
