// Highway platoon, decentralised SMC: docs/cases.md, ahs-platoon6; thesis 6.5.2.
#include <cmath>

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include "platoon_loop.hpp"
#include "registry.hpp"
#include "smc/design/decentralised_checks.hpp"
#include "smc/design/domain_check.hpp"
#include "smc/design/search_box.hpp"
#include "smc/design/linear.hpp"

namespace smc::cases {

namespace {

constexpr double kBytesPerVehicle = 2048.0;  // estimate with margin, see build()
const double kX1[6] = {1, 0.5, 1.5, 0.8, 1.2, 0.6}, kX2[6] = {1, -1, 0.5, -0.5, 1.5, -1.5};

struct PlatoonParams {
  SimParams sim;
  Vehicle vehicle{};
  double pole1 = 0, pole2 = 0, eps = 0, Q[6] = {};
  int vehicles = 6, record_vehicles = 6;
  std::string bounds;
  bool uncertain = true;
  template <class V>
  void visit(V& v) {
    const auto neg = [](double x) { return x < 0 ? std::string() : std::string("must be < 0 (A_i1 of (6.7) must be Hurwitz)"); };
    sim.visit(v);
    v.number("vehicle.m", vehicle.m, "kg", "mass m_i", positive("(3.96)"));
    v.number("vehicle.A_p", vehicle.Ap, "N s^2/m^2", "aerodynamic coefficient A_ip", nonnegative("(3.96)"));
    v.number("vehicle.d", vehicle.d, "N", "constant friction d_i", nonnegative("(3.96)"));
    v.number("vehicle.kappa", vehicle.kappa, "s", "engine time constant kappa_i", positive("(3.97)"));
    v.number("vehicle.v0", vehicle.v0, "m/s", "leader speed v_0 = v_d", positive("(6.63)"));
    v.number("spacing.xi_d0", vehicle.xi_d0, "m", "standstill distance of (6.61)", nonnegative("(6.61)"));
    v.number("spacing.beta", vehicle.beta, "s", "headway time of (6.61)", nonnegative("(6.61)"));
    v.number("domain.x2_max", vehicle.x2_max, "m/s", "D_i of (6.72): |x_i2| < x2_max, the speed within x2_max of v0",
             positive("the domain (6.72) needs x2_max > 0"), Default::FromField);
    v.number("design.pole1", pole1, "1/s", "sliding-mode pole 1 (real)", neg);
    v.number("design.pole2", pole2, "1/s", "sliding-mode pole 2 (real)", neg);
    v.number("controller.eps", eps, "1", "boundary layer of sgn(z_i^b) in (6.28)",
             positive("the boundary layer (3.45) needs eps > 0"));
    v.count("platoon.vehicles", vehicles, "1", "number of following vehicles N", 1, 1e7,
            "the number of following vehicles");
    v.choice("platoon.bounds", bounds, {"printed6", "pattern"}, "printed6 (section 6.5.2, N = 6) | pattern (any N)");
    v.count("platoon.record_vehicles", record_vehicles, "1", "vehicles with their own columns in trajectory.csv", 0, 1e7,
            "a number of vehicles");
    v.flag("uncertainty.enabled", uncertain, "on: the realisation of cases.md; off");
    for (int i = 0; i < 6; ++i)
      v.number(fmt::format("design.Q{}", i + 1), Q[i], "1", fmt::format("Q_{} = q I_2 of (6.15) (cycled for N > 6)", i + 1),
               positive("(6.15) needs Q_i > 0"));
  }
};

struct Design {
  design::MatrixXd A, B, Tt, K, T, Az;
  double q1 = 0, q2 = 0;
};

Design design_of(const Vehicle& pp, double p1, double p2) {
  Design d;
  d.A = pp.A();  // (6.65)
  d.B = pp.B();
  d.q1 = pp.q1();  // errata: 0.15/1300
  d.q2 = pp.q2();
  d.Tt = design::regular_form(d.B);
  const design::MatrixXd At = d.Tt * d.A * d.Tt.inverse();
  d.K = design::place(At.topLeftCorner(2, 2), At.topRightCorner(2, 1), {{p1, 0.0}, {p2, 0.0}});
  d.T = design::sliding_transform(d.Tt, d.K);
  d.Az = d.T * d.A * d.T.inverse();
  return d;
}

/// The three parts of the loop from a scenario: the vehicles and the
/// model's bounds (plant), the laws (6.28) (controller), the columns.
void build(const Scenario& sc, PlatoonLoop& L, Design& D) {
  const auto P = read_params<PlatoonParams>(sc);
  PlatoonPlant& pl = L.plant;
  PlatoonControl& c = L.controller;
  const Vehicle& pp = pl.p = c.p = P.vehicle;
  const std::size_t N = pl.N = c.N = L.signals.N = static_cast<std::size_t>(P.vehicles);
  // The state and the per-vehicle laws, bounds and solver copies, measured at
  // about 1.3 kB a vehicle: refuse before allocating what cannot fit.
  double state_bytes = static_cast<double>(N) * kBytesPerVehicle;
  // rosenbrock4 holds four dense (3N+1)^2 matrices: the Jacobian, its copy in
  // the stepper, I/(gamma h) - J and its LU factors
  const bool stiff = P.sim.solver == "rosenbrock4";
  const double n1 = 3.0 * static_cast<double>(N) + 1.0;
  if (stiff) state_bytes += 4.0 * 8.0 * n1 * n1;
  if (state_bytes > sc.limits.max_state_bytes)
    throw InputError(fmt::format("{}: platoon.vehicles = {} needs about {:.3g} bytes of state and workspace ({} bytes a "
                                 "vehicle{}), more than the limit of {:.3g} bytes: lower --vehicles{} or raise --max-output",
                                 sc.values.at("platoon.vehicles").where, N, state_bytes, kBytesPerVehicle,
                                 stiff ? " and four dense Jacobian-sized matrices for sim.solver = rosenbrock4" : "",
                                 sc.limits.max_state_bytes, stiff ? ", use sim.solver = dopri5" : ""));
  const bool printed = P.bounds == "printed6";
  if (printed && N != 6)
    throw InputError(fmt::format("{}: platoon.bounds = printed6 are the bounds of six vehicles; use platoon.bounds = pattern for N = {}",
                                 sc.values.at("platoon.bounds").where, N));
  if (!design::is_controllable(pp.A(), pp.B()))
    throw InputError(fmt::format("{}: (A_i, B_i) of (6.65) is not controllable, numerically at the data's scale (Assumption 6.1)", sc.source));
  D = design_of(pp, P.pole1, P.pole2);
  const Matd<3, 3> T = D.T, Tinv = D.T.inverse();
  pl.T = c.T = T;
  pl.Tinv = Tinv;
  pl.bounds = printed ? PlatoonBounds::printed6(Tinv) : PlatoonBounds::pattern(N, Tinv);  // model/vehicle.hpp
  pl.uncertain = P.uncertain;
  c.eps = P.eps;
  L.signals.record_vehicles = static_cast<std::size_t>(P.record_vehicles);
  c.laws.clear();
  const Matd<1, 2> A3 = D.Az.block(2, 0, 1, 2);
  const double A4 = D.Az(2, 2), B2 = (D.T * D.B)(2, 0);
  for (std::size_t i = 0; i < N; ++i)  // (6.28), control/platoon_law.hpp
    c.laws.push_back(platoon_law(pp, T, Tinv, A3, A4, B2, D.q1, D.q2, pl.bounds, i, N, printed, c.eps));
}

PlatoonLoop::State initial_state(const PlatoonLoop& L) {
  const std::size_t N = L.plant.N;
  PlatoonLoop::State s(3 * N);
  for (std::size_t i = 0; i < N; ++i) {
    const Vecd<3> q = L.plant.p.physical(Vecd<3>(kX1[i % 6], kX2[i % 6], 0.0));  // (6.62)-(6.64) inverted
    for (int k = 0; k < 3; ++k) s[3 * i + static_cast<std::size_t>(k)] = q(k);
  }
  return s;
}

VerifyReport verify_platoon(const Scenario& sc) {
  PlatoonLoop L;
  Design D;
  build(sc, L, D);
  const auto P = read_params<PlatoonParams>(sc);
  const PlatoonPlant& pl = L.plant;
  if (pl.N != 6)
    throw InputError(fmt::format("{}: smc verify searches a fixed 12-dimensional domain: it needs platoon.vehicles = 6, not {}",
                                 sc.source, pl.N));
  VerifyReport rep;
  rep.domain = fmt::format("(6.72) on the sliding surface: |z_i2| = |x_i2| < {:g} m/s (domain.x2_max), z_i1 over one period "
                           "[-pi, pi] (the bounds are periodic in it)",
                           pl.p.x2_max);
  const design::SamplingOptions opt = sampling_options(sc);
  rep.conditions.push_back(design::controllability_condition("Assumption 6.1", "(6.65)", D.A, D.B));
  design::attach(rep.conditions.back(),
                 design::controllable_single_input({"Assumption 6.1", "(6.65)", "(A_i, B_i) controllable",
                                                    "|det [B_i, A_i B_i, A_i^2 B_i]| (0: not controllable)"},
                                                   D.A, D.B));
  design::claim(rep.conditions.back(), "holds (Assumption 6.1)", true);
  const design::MatrixXd A1 = D.Az.topLeftCorner(2, 2);
  std::vector<design::SlidingLyapunov> lyap;
  const double printedP11[6] = {1577.27, 369.08, 36.28, 2.05, 0.079, 0.016};
  for (int i = 0; i < 6; ++i) {
    const design::MatrixXd Q = P.Q[i] * design::MatrixXd::Identity(2, 2);
    lyap.push_back(design::sliding_lyapunov(A1, Q));
    const design::MatrixXd& Pm = lyap.back().P;
    design::Condition c = design::sliding_lyapunov_condition(fmt::format("Lyapunov (6.15), car {}", i + 1), lyap.back());
    design::attach(c, design::hurwitz({c.id, c.equation, "A_i1 Hurwitz: (6.15) has a unique solution P_i > 0 for Q_i > 0",
                                       "min(-trace, det) of A_i1 (Routh-Hurwitz; > 0: Hurwitz)"},
                                      A1));
    c.thesis_claim = fmt::format("printed P_{}(1,1) = {}", i + 1, printedP11[i]);
    c.agrees = std::abs(Pm(0, 0) - printedP11[i]) <= 0.01 * printedP11[i] + 0.001;
    if (!c.agrees) {
      const design::MatrixXd Pt = design::lyap(A1.transpose(), Q);
      c.note = fmt::format("the printed P_i solve the transposed equation A_i1 P + P A_i1^T = -Q_i (MATLAB's lyap(A, Q)): "
                           "that gives P(1,1) = {:.6g}, P(1,2) = {:.6g}",
                           Pt(0, 0), Pt(0, 1));
    }
    rep.conditions.push_back(c);
  }
  // The region: z = T x for x in D_i of (6.72); z_i1 and z_i3 are unbounded
  // there, and every bound is periodic in them (sin^2, cos^2 of z_i1, z_i3,
  // linear in norms the Lyapunov terms outgrow): one period [-pi, pi] each.
  const design::Box<3> z_i = design::fill_unbounded(design::image(pl.T, design::box_of(pl.p.domain())),
                                                    Vecd<3>(Vecd<3>::Constant(-kPi)), Vecd<3>(Vecd<3>::Constant(kPi)));
  std::vector<std::string> names;
  for (int i = 1; i <= 6; ++i) {
    names.push_back(fmt::format("z{}1", i));
    names.push_back(fmt::format("z{}2", i));
  }
  // Theorem 6.1 over z^a = (z_i1, z_i2), i = 1..6 (z_i3 = 0 on S); Gamma~_ij by (6.19)
  // from the model's own Xi_ii and the car ahead's Xi_i(i-1) (model/vehicle.hpp)
  const PlatoonBounds bounds = pl.bounds;
  auto t61 = std::make_shared<design::ConditionSpec>(design::interconnection_condition<Platoon, 12>(
      {"Theorem 6.1", "(6.25)", "M^T + M > 0 on the sliding surface over the domain", "lambda_min((M + M^T)/2)"},
      design::domain_box(design::stacked<2, 6>([&](int) { return design::Box<2>{z_i.lo.head<2>(), z_i.hi.head<2>()}; }),
                         names, {"m", "m/s"}),
      Platoon{pl.p, 6}, std::vector<Matd<3, 3>>(6, pl.T), lyap, [bounds](const auto& za) {
        // gamma_ij: the coefficient of ||z_j|| in the printed delta^a terms (target i, source j):
        // c cos^2 or c sin^2 of a component of z_j (0 on S for z_j3)
        using S = typename std::remove_cvref_t<decltype(za)>::Scalar;
        Mat<S, 6, 6> g = Mat<S, 6, 6>::Zero();
        for (std::size_t i = 0; i < 6; ++i)
          bounds.for_each_term_to(i, [&](const BoundTerm& t) {
            if (t.b_part) return;
            using std::cos;
            using std::sin;
            const S zk = t.k1 < 2 ? S(za(2 * t.source + t.k1)) : S(0.0);
            const S f = t.shape == BoundTerm::Shape::CosSqNorm ? S(square(cos(zk))) : S(square(sin(zk)));
            g(t.target, t.source) += t.c * f;
          });
        return g;
      }));
  rep.conditions.push_back(design::evaluate(t61, opt, "holds in T(D_1 x ... x D_6) (section 6.5.2)", true,
                                            "Gamma~ by the mean-value form (6.19); gamma_ij from the printed delta^a bounds "
                                            "(Lemma 6.1)"));
  // Theorem 6.2 (6.29) over z = T x, x in D
  std::vector<std::string> names3;
  for (int i = 1; i <= 6; ++i)
    for (int k = 1; k <= 3; ++k) names3.push_back(fmt::format("z{}{}", i, k));
  auto t62 = std::make_shared<design::ConditionSpec>(design::reaching_dominance_condition<3, 18>(
      {"Theorem 6.2", "(6.29)", "sum_i zeta_i(z_i) > sum_i nu_i(z) (nu_2 of the printed delta_2^b)", "sum zeta - sum nu"},
      design::domain_box(design::stacked<3, 6>([&](int) { return z_i; }), names3, {"m", "m/s", "kN"}), L.controller.laws,
      [bounds](const auto& zz) {
        using S = typename std::remove_cvref_t<decltype(zz)>::Scalar;
        Vec<S, 3> z[6];
        for (int i = 0; i < 6; ++i) z[i] = zz.template segment<3>(3 * i);
        S nu = S(0.0);
        for (std::size_t i = 0; i < 6; ++i) nu += bounds.nu(i, z);  // model/vehicle.hpp
        return nu;
      }));
  rep.conditions.push_back(design::evaluate(t62, opt, "satisfied (\"(8.35)\" in the text means (6.29))", true,
                                            "z_i1, z_i3 over one period: nu_2 depends on them through sin^2 only; it is "
                                            "linear in ||z_1||, ||z_3||, which the zeta_i outgrow"));
  // The safety spacing (6.61) along the thesis's run: every gap at least the
  // safe distance xi_d0 + beta v_i (the platoon's purpose; not a condition of
  // Theorems 6.1-6.2, which only bound the error x_i1 = gap - safe distance)
  {
    const CaseRun run = run_scenario(sc);
    rep.conditions.push_back(design::along_run(
        {"Safety spacing (6.61) along the run", "(6.61)",
         "gap_i(t) >= xi_d0 + beta v_i(t) for every vehicle at every output row of the scenario's run",
         "min over vehicles and time of gap - safe distance, m"},
        run.metrics.value("min_spacing_margin", NAN), static_cast<long>(run.result.rows),
        "the platoon keeps a safe spacing (section 6.5.2, Fig. 6.6)", true,
        run.result.ok() ? "x_i1 = gap - safe distance starts negative for some cars (the initial errors of the "
                          "scenario) and the sliding mode drives it to 0 from below"
                        : run.result.message));
  }
  return rep;
}

}  // namespace

void build_platoon(const Scenario& sc, PlatoonLoop& L) {
  Design D;
  build(sc, L, D);
}
PlatoonLoop::State platoon_initial_state(const PlatoonLoop& L) { return initial_state(L); }

SystemDef platoon_system() {
  SystemDef d;
  d.name = "ahs-platoon";
  d.columns = {
      {"t", "s", "time"},
      {"x{i}1", "m", "spacing error of vehicle {i}: gap minus the safe distance (6.61), (6.62)"},
      {"x{i}2", "m/s", "speed error of vehicle {i}, v_{i} - v0 (6.63)"},
      {"x{i}3", "kN", "force error of vehicle {i}, (f_{i} - A_p v0^2 - d)/1000 (6.64)"},
      {"gap{i}", "m", "gap xi_{i} from vehicle {i} to the vehicle ahead (3.95)"},
      {"v{i}", "m/s", "speed v_{i} of vehicle {i} (3.96)"},
      {"f{i}", "N", "engine force f_{i} of vehicle {i} (3.97)"},
      {"u{i}", "N", "engine command u_{i} = 220 + (6.28) of vehicle {i}"},
      {"sigma{i}", "mixed", "sliding function sigma_{i} = z_{i}3 = k1 x_{i}1 + k2 x_{i}2 + x_{i}3, the last row of T_{i} (6.6) (the thesis: k = 13, 20.79), (6.13)"},
      {"safe{i}", "m", "safe distance xi_d0 + beta v_{i} of vehicle {i} (6.61)"},
      {"x_norm", "mixed", "||x|| over all vehicles' x_{i} (m, m/s, kN together)"},
      {"max_abs_sigma", "mixed", "max over vehicles of |sigma_{i}|"},
      {"min_spacing_margin", "m", "min over vehicles of gap minus safe distance (6.61)"},
      {"max_abs_u", "N", "max over vehicles of |u_{i}|"},
  };
  d.params = schema_of<PlatoonParams>();
  d.run = [](const Scenario& sc, const Progress& progress) {
    sim::SimConfig cfg = sim_config(sc);
    cfg.progress = progress;
    PlatoonLoop L;
    Design D;
    build(sc, L, D);
    L.sampled = cfg.mode == sim::Mode::Sampled;
    const auto x0 = initial_state(L);
    CaseRun run;
    // for the firmware's replay (smc export): one tape per vehicle, each (t, x_i) -> (u_i, sigma_i)
    run.subsystem_tapes = subsystem_tapes_for(sc, cfg, L.columns().size(), "platoon", static_cast<int>(L.plant.N),
                                              {"x{i}1", "x{i}2", "x{i}3"}, {"u{i}"});
    L.controller.tapes = run.subsystem_tapes;
    run.result = sim::simulate(L, x0, cfg);
    const auto& r = run.result;
    auto& m = run.metrics;
    m["K_i"] = {D.K(0, 0), D.K(0, 1)};
    m["T_i"] = {{D.T(0, 0), D.T(0, 1), D.T(0, 2)}, {D.T(1, 0), D.T(1, 1), D.T(1, 2)}, {D.T(2, 0), D.T(2, 1), D.T(2, 2)}};
    m["A_i1"] = {{D.Az(0, 0), D.Az(0, 1)}, {D.Az(1, 0), D.Az(1, 1)}};
    m["vehicles"] = L.plant.N;
    add_large_scale_metrics(m, r, {"max_abs_u"});
    if (r.rows) {
      double mm = INFINITY;  // min over vehicles and time of gap - safe distance (6.61)
      for (double v : sim::column_values(r, "min_spacing_margin")) mm = std::min(mm, v);
      m["min_spacing_margin"] = mm;
    }
    m["in_domain"] = r.reason != sim::StopReason::LeftDomain;
    m["reaching_test"] = fmt::format("max_i |sigma_i| <= {}", L.controller.eps);
    return run;
  };
  auto per_car = [](const char* file, const char* title, const char* col, const char* ylabel) {
    return FigureSpec{file, title, {{{col}, ylabel, "t", "t (s)", {"car {i}"}}}};
  };
  d.figures = {
      {"fig6_3_states.png", "Fig. 6.3: states (6.62)-(6.64)",
       {{{"x{i}1"}, "$x_{i1}$ spacing error (m)", "t", "t (s)", {"car {i}"}},
        {{"x{i}2"}, "$x_{i2}$ speed error (m/s)", "t", "t (s)", {"car {i}"}},
        {{"x{i}3"}, "$x_{i3}$ (kN)", "t", "t (s)", {"car {i}"}}}},
      per_car("fig6_4_velocities.png", "Fig. 6.4: speeds", "v{i}", "speed (m/s)"),
      per_car("fig6_5_forces.png", "Fig. 6.5: engine forces", "f{i}", "force f_i (N)"),
      {"fig6_6_gaps.png", "Fig. 6.6: gaps and safe distances",
       {{{"gap{i}", "safe{i}"}, "distance (m); dashed: safe distance (6.61)", "t", "t (s)", {"gap {i}", "_safe {i}"}, {"-", "--"}}}},
      per_car("fig6_7_inputs.png", "Fig. 6.7: control inputs u_i = 220 + (6.28)", "u{i}", "input u_i (N)"),
      phase_portrait("platoon_phase.png", "phase portrait: speed error against spacing error (6.62), (6.63)", "x{i}1",
                     "$x_{i1}$ spacing error (m)", "x{i}2", "$x_{i2}$ speed error (m/s)", "car {i}"),
  };
  d.verify = verify_platoon;
  // smc export: one image per vehicle, (6.28) on x_i (firmware/laws/platoon.hpp), with the host's design
  FirmwareLaw fw;
  fw.header = "platoon.hpp";
  fw.step = "decentralised_state.hpp";  // the step on (t, x_i)
  fw.constants = [](const Scenario& sc) {
    PlatoonLoop L;
    Design D;
    build(sc, L, D);
    const Matd<3, 3> T = D.T, Tinv = D.T.inverse();
    const auto matrix = [](const char* name, const Matd<3, 3>& M, const char* what) {
      std::string s = fmt::format("inline constexpr double {}[9] = {{", name);
      for (int k = 0; k < 9; ++k) s += fmt::format("{}{:.17g}", k ? ", " : "", M(k / 3, k % 3));
      return s + fmt::format("}};  // {}, row-major\n", what);
    };
    const Vehicle& p = L.plant.p;
    return matrix("T", T, "T_i of (6.6), from design.pole1, design.pole2") +
           matrix("Tinv", Tinv, "T_i^{-1}") + fw_number("A3_1", D.Az(2, 0), "last row of T A T^{-1} (6.7)") +
           fw_number("A3_2", D.Az(2, 1), "last row of T A T^{-1} (6.7)") +
           fw_number("A4", D.Az(2, 2), "last row of T A T^{-1} (6.7)") +
           fw_number("B2", (D.T * D.B)(2, 0), "[T B]^b (6.7)") + fw_number("q1", D.q1, "Xi_ii of (6.65)") +
           fw_number("q2", D.q2, "Xi_ii of (6.65)") + fw_number("Ap", p.Ap, "vehicle.A_p, N s^2/m^2") +
           fw_number("d", p.d, "vehicle.d, N") + fw_number("v0", p.v0, "vehicle.v0, m/s") +
           fw_number("eps", L.controller.eps, "controller.eps: boundary layer of sgn(z_i^b)") +
           fmt::format("inline constexpr bool kPrintedBounds = {};  // platoon.bounds: {}\n",
                       sc.text("platoon.bounds") == "printed6", sc.text("platoon.bounds")) +
           fmt::format("inline constexpr int kSubsystems = {};  // platoon.vehicles: one image per vehicle, "
                       "-DSMC_SUBSYSTEM=1..{}\n",
                       L.plant.N, L.plant.N);
  };
  fw.subsystems = [](const Scenario& sc) { return static_cast<int>(sc.number("platoon.vehicles")); };
  d.firmware = fw;
  return d;
}

SMC_REGISTER_SYSTEM(platoon_system);

}  // namespace smc::cases
