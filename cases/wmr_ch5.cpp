// Chapter 5 robot tracking in the generalised regular form, (5.33)-(5.56):
// docs/cases.md, wmr-ch5-*.
#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>

#include "registry.hpp"
#include "smc/design/grf_checks.hpp"
#include "smc/design/certify.hpp"
#include "smc/design/involutivity.hpp"
#include "smc/model/curves.hpp"
#include "switching_from.hpp"
#include "wmr_ch5_loop.hpp"

namespace smc::cases {

namespace {

struct WmrCh5Params {
  SimParams sim;
  std::string curve;
  double beta = 0, V_m = 0, x0 = 0, y0 = 0, theta0 = 0;
  double k1 = 0, k2 = 0, c = 0, eta = 0, alpha = 0, eps = 0;
  std::string switching;
  std::string precision = "double";
  bool uncertain = true;
  double psi1_gain = 0, psi21_gain = 0, phi_gain = 0;
  double x1_max = 0, x21_max = 0, x22_max = 0, r_max = 0, samples = 0;
  template <class V>
  void visit(V& v) {
    sim.visit(v);
    v.choice("reference.curve", curve, {"lemniscate", "corner", "experiment"},
             "lemniscate (5.57)-(5.58) | corner (5.59)-(5.60) | experiment (5.64)-(5.65)");
    v.number("reference.beta", beta, "1/m", "corner smoothing beta of (5.59)-(5.60)", positive("(5.59) needs beta > 0"));
    v.number("reference.V_m", V_m, "m/s", "minimum reference speed V_m of section 5.5.2",
             positive("section 5.5.2 needs v_r >= V_m > 0"));
    v.number("robot.x0", x0, "m", "q_x(0)");
    v.number("robot.y0", y0, "m", "q_y(0)");
    v.number("robot.theta0", theta0, "rad", "theta(0)");
    v.number("controller.k1", k1, "1", "k1 of (5.45)", positive("(5.9) needs K = diag(k_i), k_i > 0"));
    v.number("controller.k2", k2, "1", "k2 of (5.45)", positive("(5.9) needs K = diag(k_i), k_i > 0"));
    v.number("controller.c", c, "1", "c of (5.45)", positive("(5.45) needs c > 0"));
    v.number("controller.eta", eta, "1/s", "reaching gain eta of (5.27)", positive("(5.27) needs eta > 0"));
    v.number("controller.alpha", alpha, "m^2/s^2", "alpha of the bound (5.43)", positive("(5.43) needs alpha > 0"));
    v.choice("controller.switching", switching, switching_choices(), "switching law");
    v.number("controller.eps", eps, "1", "boundary-layer width", positive("the boundary layer (3.45) needs eps > 0"));
    v.choice("controller.precision", precision, {"double", "float"},
             "the law's arithmetic at a sample: double, or float as the firmware's float build (sim.mode = "
             "sampled; docs/firmware.md)",
             Default::FromField);
    v.flag("uncertainty.enabled", uncertain, "on: the realisation of cases.md; off: nominal");
    v.number("uncertainty.psi1_gain", psi1_gain, "1", "Psi1 = gain delta tanh(x1/0.05)",
             nonnegative("a realisation amplitude"));
    v.number("uncertainty.psi21_gain", psi21_gain, "1", "Psi21 = gain mu sin(5t)", nonnegative("a realisation amplitude"));
    v.number("uncertainty.phi_gain", phi_gain, "1", "phi = gain mu (sin 3t, cos 2t)/sqrt 2",
             nonnegative("a realisation amplitude"));
    v.number("verify.x1_max", x1_max, "m", "domain of smc verify: |x1| <= x1_max", positive("a domain"));
    v.number("verify.x21_max", x21_max, "m", "domain of smc verify: |x21| <= x21_max", positive("a domain"));
    v.number("verify.x22_max", x22_max, "rad", "domain of smc verify: |x22| <= x22_max (<= pi)", positive("a domain"));
    v.number("verify.r_max", r_max, "1", "Theorem 5.1: w(r) > 0 checked on [1e-3, r_max]", positive("a range"));
    v.number("verify.samples", samples, "1", "quasi-random samples per condition",
             count_in(1, 1e7, "a sample count; 1e7 samples take about a minute"));
  }
};

WmrGrfController make_controller(const WmrCh5Params& P) {
  WmrGrfController c;
  c.sigma = WmrGrfSigma{P.k1, P.k2, P.c};
  c.delta = WmrGrfDelta{P.alpha};
  c.eta = Vecd<2>::Constant(P.eta);
  c.law.kind = switching_kind(P.switching);
  c.law.eps = Vecd<2>::Constant(P.eps);
  return c;
}

void check_alpha(const Scenario& sc, const WmrCh5Params& P) {
  const double a = P.alpha, vm = P.V_m;
  if (!(a < vm * vm))
    throw InputError(fmt::format("{}: controller.alpha = {} must be < V_m^2 = {} (section 5.5.2, below (5.44))",
                                 sc.values.at("controller.alpha").where, a, vm * vm));
}

/// The reference must keep v_r >= V_m on [0, T] (section 5.5.2).
template <class Curve>
void check_reference_speed(const Scenario& sc, const WmrCh5Params& P, const CurveReference<Curve>& ref, double T,
                           double dt) {
  const double vm = P.V_m;
  const auto ms = ref.min_speed(0.0, T, dt);
  const double vmin = ms.v, tmin = ms.t;
  if (!(vmin >= vm))
    throw InputError(fmt::format(
        "{}: the reference curve '{}' has v_r = {:.4g} m/s < V_m = {} at t = {:.4f} s; the design of "
        "section 5.5.2 needs v_r(t) >= V_m > 0 (and (5.34) needs v_r != 0)",
        sc.source, P.curve, vmin, vm, tmin));
}

template <class Curve>
CaseRun run_curve(const Scenario& sc, const Progress& progress, const Curve& curve) {
  sim::SimConfig cfg = sim_config(sc);
  cfg.progress = progress;
  const auto P = read_params<WmrCh5Params>(sc);
  check_alpha(sc, P);
  WmrCh5Loop<Curve> loop;
  WmrCh5Plant<Curve>& plant = loop.plant;
  WmrCh5Law<Curve>& law = loop.controller;
  plant.model.ref.curve = curve;
  const CurveReference<Curve>& ref = plant.model.ref;
  check_reference_speed(sc, P, ref, cfg.T, 1e-3);
  for (double b : curve.breakpoints()) cfg.breakpoints.push_back(b);  // restart at kinks
  law.ctl = make_controller(P);
  law.model = plant.model;
  law.reach_eps = P.eps;
  plant.delta = law.ctl.delta;  // the realisation is sized by the design model's bounds
  plant.mu = law.ctl.mu;
  loop.sampled = cfg.mode == sim::Mode::Sampled;
  if (P.precision == "float" && !loop.sampled)
    throw InputError(fmt::format("{}: controller.precision = float needs sim.mode = sampled (the firmware's law "
                                 "runs at samples; in continuous mode the solver evaluates it on AD scalars too)",
                                 sc.values.at("controller.precision").where));
  law.float_precision = P.precision == "float";
  law.sampled = loop.sampled;
  if (loop.sampled && sc.limits.controller_tape) {  // only when asked for: it holds every sample in memory
    law.tape = WmrCh5Law<Curve>::make_tape();
    require_tape_fits(sc, cfg, loop.columns().size(), law.tape->width());
  }
  plant.unc.enabled = P.uncertain;
  plant.unc.a1 = P.psi1_gain;
  plant.unc.a2 = P.psi21_gain;
  plant.unc.a3 = P.phi_gain;
  const Vecd<3> qr0 = ref.start_pose(0.0);
  typename WmrCh5Loop<Curve>::State x0 = {P.x0, P.y0, P.theta0, qr0(0), qr0(1), qr0(2)};
  CaseRun run;
  const Vecd<2> sigma0 = law.ctl.sigma(law.x_of(x0.data()));
  run.result = sim::simulate(loop, x0, cfg);
  run.tape = loop.controller.tape;
  auto& m = run.metrics;
  m["controller_precision"] = P.precision;
  const auto& r = run.result;
  m["reaching_bound"] = sigma0.norm() / P.eta;  // ||sigma(0)||/eta
  m["sigma0_norm"] = sigma0.norm();
  m["reference_start"] = {qr0(0), qr0(1), qr0(2)};
  add_position_error_metrics(m, r);
  if (r.rows) {
    const std::size_t last = r.rows - 1;
    m["final_state_norm"] = std::sqrt(std::pow(r.at(last, r.column("x1")), 2) +
                                      std::pow(r.at(last, r.column("x21")), 2) +
                                      std::pow(r.at(last, r.column("x22")), 2));
    add_max_abs_u(m, r, {"v", "omega"});
    // the realisation respects its bounds: |Psi1| <= delta, ||Phi|| <= mu
    double worst_psi = -INFINITY, worst_phi = -INFINITY;
    for (std::size_t i = 0; i < r.rows; ++i) {
      worst_psi = std::max(worst_psi, std::abs(r.at(i, r.column("Psi1"))) - r.at(i, r.column("delta")));
      worst_phi = std::max(worst_phi, std::hypot(r.at(i, r.column("Phi1")), r.at(i, r.column("Phi2"))) -
                                          r.at(i, r.column("mu")));
    }
    m["max_Psi1_minus_delta"] = worst_psi;
    m["max_Phi_norm_minus_mu"] = worst_phi;
  }
  m["in_domain"] = r.reason != sim::StopReason::LeftDomain;
  m["reaching_test"] = fmt::format("||sigma|| <= {}", law.reach_eps);
  return run;
}

template <class Curve>
VerifyReport verify_curve(const Scenario& sc, const Curve& curve) {
  const auto P = read_params<WmrCh5Params>(sc);
  check_alpha(sc, P);
  CurveReference<Curve> ref{curve};
  const double T = P.sim.T;
  check_reference_speed(sc, P, ref, T, 1e-3);
  const WmrGrfController ctl = make_controller(P);
  const WmrGrfSigma& sg = ctl.sigma;
  const double X1 = P.x1_max, X21 = P.x21_max, X22 = std::min(P.x22_max, kPi);
  const double Vm = P.V_m, alpha = P.alpha;
  design::SamplingOptions opt = sampling_options(sc);
  opt.quasi_random = std::max(1L, static_cast<long>(std::min(P.samples,
                                                             static_cast<double>(sc.limits.max_verify_samples)) *
                                                    std::clamp(sc.limits.verify_effort, 1e-4, 1.0)));
  auto model_at = [&](double t) {
    const CurvePoint cp = ref.at(t);
    return WmrGrfErrorSystem{cp.v, cp.omega};
  };
  VerifyReport rep;
  rep.domain = fmt::format("t in [0, {}], |x1| <= {}, |x21| <= {}, |x22| <= {:.4g}", T, X1, X21, X22);
  // G of (5.36) does not depend on t (nor on v_r, omega_r): conditions on G hold for every t once proved over x
  const WmrGrfErrorSystem m0 = model_at(0.0);
  const design::DomainBox dx = design::domain_box(design::Box<3>{Vecd<3>(-X1, -X21, -X22), Vecd<3>(X1, X21, X22)},
                                                  {"x1", "x21", "x22"}, {"m", "m", "rad"});
  const design::DomainBox dx1 = design::domain_box(design::Box<1>{Vecd<1>(-X1), Vecd<1>(X1)}, {"x1"}, {"m"});
  const design::DomainBox dtx1 =
      design::domain_box(design::Box<2>{Vecd<2>(0.0, -X1), Vecd<2>(T, X1)}, {"t", "x1"}, {"s", "m"});
  // S in closed form: sigma = 0 iff x21 = 0 and x22 = -a(x1), a(x1) = x1/(k2 sqrt(c + x1^2)) ((5.45), k1 != 0)
  const double k2 = sg.k2, cc = sg.c;
  const auto a_of = [k2, cc](const auto& x1) {
    using S = std::remove_cvref_t<decltype(x1)>;
    using std::sqrt;
    return S(x1 / (k2 * sqrt(S(cc + square(x1)))));
  };
  const auto on_S = [a_of](const auto& x1v) {
    using S = typename std::remove_cvref_t<decltype(x1v)>::Scalar;
    return Vec<S, 2>(S(0.0), S(-a_of(x1v(0))));
  };
  using design::shared_spec;
  design::SamplingOptions nonstrict = opt;  // the non-strict conditions: margin 0 where they hold with equality
  nonstrict.accept = -1e-12;
  nonstrict.reject = -1e-12;

  // Definition 5.1 (5.11) on S
  rep.conditions.push_back(design::evaluate(
      shared_spec(design::regular_form_spec<3, 2>(
          {"Definition 5.1", "(5.11)", "G1(x) = 0 on S, S in closed form: x21 = 0, x22 = -x1/(k2 sqrt(c + x1^2))",
           "-sum |G1 entries| on S (0 = holds)"},
          dx1, m0, on_S)),
      nonstrict, "holds: on S, x21 = 0 so G1 = [0, -x21] = 0", true));
  // Lemma 5.1 (5.18)
  rep.conditions.push_back(design::evaluate(
      shared_spec(design::gain_dominates_slope<3, 2>(
          {"Lemma 5.1", "(5.18)",
           "k_i >= eps + sum_j sup |d phi_i/d x2_j| (the Jacobian in x2 the proof (5.19)-(5.20) uses), eps -> 0+",
           "min_i (k_i - sum_j sup|d phi_i/d x2_j|)"},
          dx, sg.K(), [sg](const auto& x) { return sg.phi(x); })),
      opt, "the design k1 = k2 = 1 is used with Lemma 5.1 (section 5.5.2; (5.45) itself asks k2 > 1)", true,
      "sufficient condition only: sigma = 0 gives x21 = 0, x22 = -x1/(k2 sqrt(c + x1^2)) explicitly, so g exists "
      "(Definition 5.1's S) even where (5.18) fails"));
  // Assumption 5.2
  rep.conditions.push_back(design::evaluate(
      shared_spec(design::input_gain_nonsingular_spec<3, 2>(
          {"Assumption 5.2", "(5.12)", "Gamma_G(x) = (d sigma/dx) G(x) nonsingular (G of (5.36) is independent of t)",
           "smallest singular value of Gamma_G", 1e-8},
          dx, m0, sg)),
      opt, "holds: (5.48) is nonsingular when k2 >= 1", true));
  // Theorem 5.1 (5.25) with w of (5.55), positive and nondecreasing:
  // w = s (V_m - sqrt(alpha) s) r, s = sin(a(r)): the factored form of (5.55), tight on intervals
  {
    const design::DomainBox dr =
        design::domain_box(design::Box<1>{Vecd<1>(1e-3), Vecd<1>(P.r_max)}, {"r"}, {"1"});
    const auto w = [a_of, Vm, alpha](const auto& rv) {
      using S = typename std::remove_cvref_t<decltype(rv)>::Scalar;
      using std::sin;
      const S s = sin(a_of(rv(0)));
      return S(s * (Vm - std::sqrt(alpha) * s) * rv(0));
    };
    rep.conditions.push_back(design::evaluate(
        shared_spec(design::reaching_weight_positive_spec({"Theorem 5.1", "(5.25)", "w(r) > 0 on [1e-3, r_max], w of (5.55)", "w(r)"},
                                           dr, w)),
        opt, "holds: w of (5.55) is positive definite", true));
    rep.conditions.push_back(design::evaluate(
        shared_spec(design::reaching_weight_nondecreasing_spec(
            {"Theorem 5.1, w nondecreasing", "(5.25)", "dw/dr >= 0 on [1e-3, r_max], w of (5.55)", "dw/dr"}, dr, w)),
        nonstrict, "w of (5.55) is used as nondecreasing (class K) in Theorem 5.1", true));
  }
  // Assumption 5.3 (5.22) with V = x1^2/2 and varsigma_3 of (5.51), v_r(t) of the curve: on S,
  // F1^s = v_r(t) sin(x22) = -v_r(t) sin(a(x1)), so -varsigma_3 - x1 F1^s = -V_m sin(a(|x1|)) |x1| + x1 v_r sin(a(x1))
  // = |x1| sin(a(|x1|)) (v_r(t) - V_m) (a is odd): the factored form, whose sign intervals can decide
  rep.conditions.push_back(design::evaluate(
      shared_spec(design::inequality<2>(
          {"Assumption 5.3", "(5.22), (5.51)",
           "dV/dx1 F1^s(t, x1) <= -varsigma_3(|x1|) on S, V = x1^2/2, v_r(t) of the curve",
           "-varsigma_3 - dV/dx1 F1^s = |x1| sin(a(|x1|)) (v_r(t) - V_m)", 0.0, false},
          dtx1,
          [a_of, ref, Vm](const auto& z) {
            using S = typename std::remove_cvref_t<decltype(z)>::Scalar;
            using std::abs;
            using std::sin;
            const S ax = abs(z(1));
            return S(ax * sin(a_of(ax)) * (ref.speed(z(0)) - Vm));
          })),
      nonstrict, "holds (5.51)", true));
  // (5.24): gamma of (5.50) bounds delta on S
  {
    const double sa = std::sqrt(alpha);
    const WmrGrfDelta delta = ctl.delta;
    design::Condition c = design::evaluate(
        shared_spec(design::inequality<1>(
            {"Bound (5.24)", "(5.24), (5.50)", "delta(x)|_S <= gamma(x1): the mismatched bound on the surface",
             "gamma - delta on S", 0.0, false},
            dx1,
            [a_of, on_S, sa, delta, m0](const auto& x1v) {
              using S = typename std::remove_cvref_t<decltype(x1v)>::Scalar;
              using std::sin;
              const Vec<S, 2> x2 = on_S(x1v);
              const Vec<S, 3> x(x1v(0), x2(0), x2(1));
              const S s = sin(a_of(x1v(0)));
              return S(sa * s * s - delta(m0, 0.0, x));  // (5.50) minus (5.43)
            })),
        nonstrict, "holds (5.50)", true);
    c.not_certifiable =
        "an identity of the design, not a property of the domain: on S, x21 = 0, so delta of (5.43) is sqrt(alpha) "
        "sin^2(a(x1)), which is gamma of (5.50); the margin is 0 up to rounding everywhere, and interval arithmetic "
        "cannot prove a difference of two enclosures of the same number >= 0";
    rep.conditions.push_back(std::move(c));
  }
  // Classical regular form, section 3.2.4
  rep.conditions.push_back(design::evaluate(
      shared_spec(design::involutivity_condition({"Classical regular form (5.36)", "(3.48)-(3.52)",
                                                  "span{g1, g2} of G involutive (G is independent of t)",
                                                  "-|det [g1 g2 [g1, g2]]| (0 = involutive)"},
                                                 dx, m0, 0.0)),
      opt, "not involutive: the classical regular form does not exist (chapter 5 introduction)", false,
      "[g1, g2] = (1, 0, 0) is never in span{g1, g2}: no classical regular form, hence the generalised one"));
  return rep;
}

template <class F>
auto with_curve(const Scenario& sc, F&& f) {
  const auto P = read_params<WmrCh5Params>(sc);
  if (P.curve == "lemniscate") return f(LemniscateCurve{});
  if (P.curve == "corner") return f(CornerCurve{P.beta});
  return f(ExperimentCurve{});
}

/// The thesis numbers the chapter-5 figures by the reference curve: an x-y
/// plane, the errors (5.35) and the controls, per figure set of the curve.
std::vector<FigureSpec> ch5_figures(const Scenario& sc) {
  const std::string c = read_params<WmrCh5Params>(sc).curve;
  std::vector<std::array<const char*, 3>> sets;  // (x-y, errors, controls) figure numbers
  if (c == "lemniscate") sets = {{"5.1", "5.2", "5.3"}};
  else if (c == "corner") sets = {{"5.4", "5.5", "5.6"}, {"5.12", "5.13", "5.14"}};
  else sets = {{"5.9", "5.10", "5.11"}};
  const auto file = [](const char* no, const char* what) {
    std::string n = no;
    std::replace(n.begin(), n.end(), '.', '_');
    return fmt::format("fig{}_{}.png", n, what);
  };
  std::vector<FigureSpec> f;
  for (const auto& [xy, err, u] : sets) {
    f.push_back({file(xy, "xy"), fmt::format("Fig. {}: x-y plane", xy),
                 {robot_xy_panel("reference $q_r$ (5.34)", "robot $q$ (5.33)")}});
    f.push_back({file(err, "errors"), fmt::format("Fig. {}: tracking errors (5.35)", err),
                 {{{"x1"}, "$x_1$ (m)"}, {{"x21"}, "$x_{21}$ (m)"}, {{"x22"}, "$x_{22}$ (rad)"}}});
    f.push_back({file(u, "controls"), fmt::format("Fig. {}: control (v, omega)", u),
                 {{{"v", "vr"}, "v (m/s)", "t", "t (s)", {"v (5.56)", "$v_r$"}, {"-", "k--"}},
                  {{"omega", "omegar"}, "$\\omega$ (rad/s)", "t", "t (s)", {"$\\omega$ (5.56)", "$\\omega_r$"}, {"-", "k--"}}}});
  }
  // on the surface (5.45) x21 = 0 and x22 = -x1 / (k2 sqrt(c + x1^2))
  f.push_back(phase_portrait("ch5_phase.png", "phase portrait: heading against along-track error (5.35)",
                             "x1", "$x_1$ (m)", "x22", "$x_{22}$ (rad)", "error path"));
  return f;
}

}  // namespace

SystemDef wmr_ch5_system() {
  SystemDef d;
  d.name = "wmr-ch5";
  d.columns = {
      {"t", "s", "time"},
      {"qx", "m", "robot position x of (5.33)"},
      {"qy", "m", "robot position y of (5.33)"},
      {"theta", "rad", "robot heading of (5.33)"},
      {"qrx", "m", "reference position x (5.34)"},
      {"qry", "m", "reference position y (5.34)"},
      {"thetar", "rad", "reference heading atan2(y', x') (5.34)"},
      {"x1", "m", "error coordinate x1 of (5.35), x = T~(q)(q_r - q)"},
      {"x21", "m", "error coordinate x21 of (5.35)"},
      {"x22", "rad", "heading error x22 of (5.35), wrapped to (-pi, pi]"},
      {"v", "m/s", "linear velocity command v, control (5.27)/(5.56)"},
      {"omega", "rad/s", "angular velocity command omega, control (5.27)/(5.56)"},
      {"sigma1", "m", "sigma1 = k1 x21 of (5.45)"},
      {"sigma2", "mixed", "sigma2 = k2 x22 + x1/sqrt(c + x1^2 + x21^2) of (5.45) (rad and a ratio of lengths)"},
      {"vr", "m/s", "reference speed v_r = sqrt(x'^2 + y'^2) (5.34)"},
      {"omegar", "rad/s", "reference turn rate omega_r (5.34)"},
      {"Psi1", "m/s", "mismatched uncertainty Psi1 in x1' (spec: 0.9 delta tanh(x1/0.05))"},
      {"Psi21", "m/s", "mismatched uncertainty Psi21 in x21' (spec: 0.3 mu sin 5t)"},
      {"Phi1", "m/s", "matched uncertainty phi, first entry (with v)"},
      {"Phi2", "rad/s", "matched uncertainty phi, second entry (with omega)"},
      {"delta", "m/s", "bound delta(t, x) on ||Psi1|| (5.43)"},
      {"mu", "mixed", "bound mu(t, x) on ||Phi|| (5.44) (m/s and rad/s together)"},
  };
  d.error_columns = {"x1", "x21", "x22"};  // final_state_norm
  d.params = schema_of<WmrCh5Params>();
  d.run = [](const Scenario& sc, const Progress& progress) {
    return with_curve(sc, [&](const auto& curve) { return run_curve(sc, progress, curve); });
  };
  d.verify = [](const Scenario& sc) {
    return with_curve(sc, [&](const auto& curve) { return verify_curve(sc, curve); });
  };
  d.figures_for = ch5_figures;
  return d;
}

SMC_REGISTER_SYSTEM(wmr_ch5_system);

}  // namespace smc::cases
