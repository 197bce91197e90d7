// Double integrator, (3.12)-(3.14), (3.44)-(3.45): docs/cases.md, double-integrator-*.
#include <cmath>

#include <fmt/format.h>

#include "double_integrator_loop.hpp"
#include "registry.hpp"
#include "switching_from.hpp"

namespace smc::cases {

namespace {

struct DoubleIntegratorParams {
  SimParams sim;
  double x1_0 = 0, x2_0 = 0, c = 0, rho = 0, eps = 0;
  std::string switching;
  template <class V>
  void visit(V& v) {
    sim.visit(v);
    v.number("plant.x1_0", x1_0, "1", "x1(0)");  // the thesis's double integrator has no units: x1 in 1, t in s
    v.number("plant.x2_0", x2_0, "1/s", "x2(0)");
    v.number("controller.c", c, "1/s", "slope of sigma = c x1 + x2",
             positive("the sliding motion x1' = -c x1 of (3.14) is stable only for c > 0"));
    v.number("controller.rho", rho, "1/s^2", "switching gain", positive("(3.14) needs rho > 0"));
    v.choice("controller.switching", switching, switching_choices(), "switching law");
    v.number("controller.eps", eps, "1/s", "boundary-layer width", positive("the boundary layer (3.45) needs eps > 0"));
  }
};

}  // namespace

SystemDef double_integrator_system() {
  SystemDef d;
  d.name = "double-integrator";
  d.columns = columns_of(double_integrator_signals());
  d.error_columns = {"x1", "x2"};  // final_state_norm
  d.params = schema_of<DoubleIntegratorParams>();

  d.run = [](const Scenario& sc, const Progress& progress) {
    sim::SimConfig cfg = sim_config(sc);
    cfg.progress = progress;
    const auto P = read_params<DoubleIntegratorParams>(sc);
    DoubleIntegratorLoop loop;
    DoubleIntegratorControl& c = loop.controller;
    c.ctl.c = P.c;
    c.ctl.rho = P.rho;
    c.ctl.law.kind = switching_kind(P.switching);
    c.ctl.law.eps(0) = P.eps;
    loop.sampled = cfg.mode == sim::Mode::Sampled;
    const bool smooth = c.ctl.law.kind != SwitchingKind::Sign &&
                        c.ctl.law.kind != SwitchingKind::UnitVector;
    // reaching test (docs/cases.md, double-integrator-*): |sigma| <= eps, eps = rho Ts for the ideal law
    c.reach_eps = smooth ? c.ctl.law.eps(0) : c.ctl.rho * (loop.sampled ? cfg.Ts : cfg.h);
    // for the firmware's replay (smc export)
    c.tape = state_tape_for(sc, cfg, loop.columns().size(), "double-integrator-smc", {"x1", "x2"}, {"u"});
    const DoubleIntegratorLoop::State x0 = {P.x1_0, P.x2_0};
    CaseRun run;
    run.result = sim::simulate(loop, x0, cfg);
    run.tape = c.tape;
    const double sigma0 = std::abs(c.ctl.sigma(Vecd<2>(x0[0], x0[1])));
    auto& m = run.metrics;
    m["reaching_eps"] = c.reach_eps;
    if (!smooth) {
      m["reaching_bound"] = sigma0 / c.ctl.rho;  // sigma' = -rho sign(sigma)
    } else if (c.ctl.law.kind == SwitchingKind::UnitVectorBoundaryLayer ||
               c.ctl.law.kind == SwitchingKind::ElementwiseBoundaryLayer) {
      const double e = c.ctl.law.eps(0);
      // sigma' = -rho sigma/(|sigma|+eps)  =>  time from sigma0 to eps
      if (sigma0 > e)
        m["reaching_time_theory"] = (sigma0 - e + e * std::log(sigma0 / e)) / c.ctl.rho;
    }
    const auto& r = run.result;
    if (r.rows) {
      const std::size_t last = r.rows - 1;
      m["final_state_norm"] = std::hypot(r.at(last, 1), r.at(last, 2));
    }
    add_max_abs_u(m, r, {"u"});
    m["in_domain"] = r.reason != sim::StopReason::LeftDomain;
    return run;
  };
  d.figures_for = [](const Scenario& sc) {
    const double c = read_params<DoubleIntegratorParams>(sc).c;
    FigurePanel phase{{"x2"}, "$x_2$", "x1", "$x_1$", {"trajectory"}};
    phase.start_markers = true;
    phase.lines = {FigureLine{-c, 0.0, fmt::format("sliding line $x_2 = -{:g} x_1$", c), "k--"}};  // sigma = 0 (3.14)
    return std::vector<FigureSpec>{
        {"fig3_5_time.png", "Fig. 3.5: time response, (3.13) with (3.14)",
         {{{"x1", "x2"}, "state", "t", "t (s)", {"$x_1$", "$x_2$"}}, {{"u"}, "u"}}},
        {"fig3_6_phase.png", "Fig. 3.6: phase portrait", {phase}},
    };
  };
  return d;
}

SMC_REGISTER_SYSTEM(double_integrator_system);

}  // namespace smc::cases
