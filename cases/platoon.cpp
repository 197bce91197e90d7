// Highway platoon, decentralised SMC: docs/cases.md, ahs-platoon6; thesis 6.5.2.
#include <cmath>

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include "sweep.hpp"
#include "platoon_loop.hpp"
#include "platoon_case.hpp"
#include "smc/design/linear.hpp"

namespace smc::cases {
namespace platoon {

/// The three parts of the loop from a scenario: the vehicles and the
/// model's bounds (plant), the laws (6.28) (controller), the columns.
void build(const Scenario& sc, PlatoonLoop& L, Design& D) {
  const auto P = read_params<PlatoonParams>(sc);
  PlatoonPlant& pl = L.plant;
  PlatoonControl& c = L.controller;
  const Vehicle& pp = pl.p = c.p = P.vehicle;
  const std::size_t N = pl.N = c.N = static_cast<std::size_t>(P.vehicles);
  // The state and the per-vehicle laws, bounds and solver copies, measured at
  // about 1.3 kB a vehicle: refuse before allocating what cannot fit.
  double state_bytes = static_cast<double>(N) * kBytesPerVehicle;
  // rosenbrock4 holds four Jacobian-sized matrices (the Jacobian, its copy in
  // the stepper, I/(gamma h) - J and its LU factors): dense (3N+1)^2 with the
  // printed bounds, banded (5, 2) with the pattern bounds (set_bandwidths)
  const bool stiff = P.sim.solver == "rosenbrock4";
  const double n1 = 3.0 * static_cast<double>(N) + 1.0;
  if (stiff) state_bytes += P.bounds == "pattern" ? 4.0 * 12.0 * 16.0 * n1 : 4.0 * 8.0 * n1 * n1;
  if (state_bytes > sc.limits.max_state_bytes)
    throw InputError(fmt::format("{}: platoon.vehicles = {} needs about {:.3g} bytes of state and workspace ({} bytes a "
                                 "vehicle{}), more than the limit of {:.3g} bytes: lower --vehicles{} or raise --max-output",
                                 sc.values.at("platoon.vehicles").where, N, state_bytes, kBytesPerVehicle,
                                 stiff ? " and four Jacobian-sized matrices for sim.solver = rosenbrock4" : "",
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
  L.signals.record_vehicles(std::min(N, static_cast<std::size_t>(P.record_vehicles)));
  c.laws.clear();
  const Matd<1, 2> A3 = D.Az.block(2, 0, 1, 2);
  const double A4 = D.Az(2, 2), B2 = (D.T * D.B)(2, 0);
  for (std::size_t i = 0; i < N; ++i)  // (6.28), control/platoon_law.hpp
    c.laws.push_back(platoon_law(pp, T, Tinv, A3, A4, B2, D.q1, D.q2, pl.bounds, i, N, printed, c.eps));
  c.v2v = P.v2v == "on";
  if (c.v2v && !(P.tau / P.sim.Ts <= 1e5))
    throw InputError(fmt::format("{}: network.tau = {} s is more than 1e5 samples of sim.Ts = {} s",
                                 sc.values.at("network.tau").where, P.tau, P.sim.Ts));
  // the packets in flight: (tau/Ts + 1) per vehicle, about 48 bytes each
  if (const double bytes = c.v2v ? static_cast<double>(N) * (std::ceil(P.tau / P.sim.Ts) + 1.0) * 48.0 : 0.0;
      bytes > sc.limits.max_state_bytes)
    throw InputError(fmt::format("{}: network.tau = {} s holds about {:.3g} bytes of packets in flight for {} vehicles, "
                                 "more than the limit of {:.3g} bytes: a shorter delay, fewer vehicles or --max-output",
                                 sc.values.at("network.tau").where, P.tau, bytes, N, sc.limits.max_state_bytes));
  // the losses' stream: a sweep's sample seeds it from its own realisation (docs/sweeps.md)
  const std::uint64_t net_seed =
      sc.sample ? sim::sample_stream_seed(sc.sample->realisation_seed, 0, sim::SampleStreamKind::Network)
                : sim::sample_stream_seed(static_cast<std::uint64_t>(P.net_seed), 0, sim::SampleStreamKind::Network);
  if (c.v2v) c.net.configure(N, P.tau, P.sim.Ts, P.loss, net_seed);
  c.log_gamma = c.v2v && P.sta.on() && static_cast<std::size_t>(P.record_vehicles) >= N;  // for the d_i metric
  c.gamma_log.clear();
  c.super_twisting = P.sta.on();
  c.sta = P.sta.gains1();
  c.Ts = P.sim.Ts;
  c.sta_laws.clear();
  if (c.super_twisting) {
    c.sta_laws = c.laws;
    for (auto& l : c.sta_laws) l.known.has_follower = false;
  }
}

/// The perturbation d_i of sigma_i' = w_i + d_i under the super-twisting law
/// at every output row (all vehicles recorded): sigma_i' from the plant's
/// right-hand side at the row's state and held input, minus the part the law
/// cancels, A3 z_a + A4 z_b + Gamma^b_ii + B2 (u_i - 220), and with V2V minus
/// the coupling gamma^_i it cancelled too (u_i holds -gamma^_i/B2).
static void add_super_twisting_metrics(const Scenario& sc, const PlatoonLoop& L, const sim::SimResult& r, nlohmann::json& m) {
  const std::size_t N = L.plant.N;
  std::vector<std::size_t> cols;  // gap, v, f, u of each vehicle
  for (std::size_t i = 1; i <= N; ++i)
    for (const char* f : {"gap{}", "v{}", "f{}", "u{}"}) cols.push_back(r.column(fmt::format(fmt::runtime(f), i)));
  for (std::size_t c : cols)
    if (c >= r.columns.size()) return;  // not every vehicle recorded (platoon.record_vehicles)
  std::vector<double> s(3 * N), u(N), ds(3 * N);
  PlatoonWork<double> w;
  const auto& glog = L.controller.gamma_log;  // (t, gamma^_1..N) per sample, with V2V
  const std::size_t stride = N + 1;
  std::size_t g = 0;
  const Vehicle& p = L.plant.p;
  const auto d_at = [&](std::size_t row) {
    const double t = r.at(row, 0);
    for (std::size_t i = 0; i < N; ++i) {
      for (std::size_t k = 0; k < 3; ++k) s[3 * i + k] = r.at(row, cols[4 * i + k]);
      u[i] = r.at(row, cols[4 * i + 3]);
    }
    L.plant.derivative(t, s.data(), u.data(), ds.data());
    w.fill(p, L.controller.T, N, s.data());
    while (g + stride < glog.size() && glog[g + stride] <= t + 1e-12) g += stride;  // the sample holding at t
    Eigen::VectorXd d(static_cast<Eigen::Index>(N));
    for (std::size_t i = 0; i < N; ++i) {
      const PlatoonLaw& l = L.controller.sta_laws[i];
      const Vecd<3> xdot(ds[3 * i] - p.beta * ds[3 * i + 1], ds[3 * i + 1], ds[3 * i + 2] / 1000.0);  // (6.62)-(6.64)
      const Vecd<3>& z = w.z[i];
      const double known = (l.A3 * z.head<2>())(0) + l.A4(0, 0) * z(2) + l.known(t, z)(0) + l.B2(0, 0) * (u[i] - l.offset(0));
      const double gamma = L.controller.v2v && g + stride <= glog.size() ? glog[g + 1 + i] : 0.0;
      d(static_cast<Eigen::Index>(i)) = L.controller.T.row(2).dot(xdot) - known - gamma;
    }
    return d;
  };
  const auto P = read_params<PlatoonParams>(sc);
  sim::add_perturbation_rate_metrics(m, r, P.sta.L, P.sim.Ts, d_at);
  P.sta.add_metrics(m);
}

void set_bandwidths(const Scenario& sc, sim::SimConfig& cfg) {
  // with the pattern bounds vehicle i reads itself and the vehicle ahead
  // (v_{i-1} in (3.95), z_{i-1} in its bounds), its law x_i only: rows 3i..3i+2
  // of the closed-loop Jacobian have columns 3(i-1)..3i+2, lower bandwidth 5,
  // upper 2 (tested against the dense Jacobian). The printed six-car bounds
  // couple any pair: dense.
  if (read_params<PlatoonParams>(sc).bounds == "pattern") {
    cfg.jacobian_lower = 5;
    cfg.jacobian_upper = 2;
  }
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

}  // namespace platoon

using namespace platoon;

void build_platoon(const Scenario& sc, PlatoonLoop& L) {
  Design D;
  build(sc, L, D);
}
PlatoonLoop::State platoon_initial_state(const PlatoonLoop& L) { return initial_state(L); }

SystemDef platoon_system() {
  SystemDef d;
  d.name = "ahs-platoon";
  d.columns = columns_of(platoon_signal_layout());
  d.params = schema_of<PlatoonParams>();
  d.random_realisation = true;
  d.draws_initial_state = true;  // x_i1, x_i2 within 0.3 of the scenario's: not keys
  d.run = [](const Scenario& sc, const Progress& progress) {
    sim::SimConfig cfg = sim_config(sc);
    cfg.progress = progress;
    PlatoonLoop L;
    Design D;
    build(sc, L, D);
    set_bandwidths(sc, cfg);
    L.sampled = cfg.mode == sim::Mode::Sampled;
    read_params<PlatoonParams>(sc).sta.check(sc, L.sampled);
    if (L.controller.v2v && !L.sampled)
      throw InputError(fmt::format("{}: network.v2v = on needs sim.mode = sampled (the V2V packets go out and arrive "
                                   "at the controller's samples)",
                                   sc.values.at("network.v2v").where));
    auto x0 = initial_state(L);
    if (auto rs = realisation_stream(sc); rs && L.plant.uncertain) L.plant.draw(*rs);  // a sweep's sample (docs/sweeps.md)
    if (auto rs = initial_state_stream(sc)) {
      // the initial set: x_i1 and x_i2 within 0.3 of the scenario's (6.62)-(6.63), x_i3 = 0 (inside D_i of (6.72))
      for (std::size_t i = 0; i < L.plant.N; ++i) {
        const double d1 = rs->uniform(-0.3, 0.3), d2 = rs->uniform(-0.3, 0.3);
        const Vecd<3> q = L.plant.p.physical(Vecd<3>(kX1[i % 6] + d1, kX2[i % 6] + d2, 0.0));
        for (int k = 0; k < 3; ++k) x0[3 * i + static_cast<std::size_t>(k)] = q(k);
      }
    }
    CaseRun run;
    if (sc.limits.controller_tape && (L.controller.super_twisting || L.controller.v2v))
      throw InputError(fmt::format("{}: --controller-tape records the exported law (6.28) on (t, x_i); this scenario's "
                                   "law ({}) is not exported to the firmware yet",
                                   sc.source, L.controller.v2v ? "network.v2v = on" : "controller.law = super-twisting"));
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
    // over the recorded vehicles: the chattering of u_i (after reaching) and the string stability of x_i1
    std::vector<std::string> u_cols;
    for (std::size_t i = 1; r.column(fmt::format("u{}", i)) < r.columns.size(); ++i) u_cols.push_back(fmt::format("u{}", i));
    const bool reached = r.reaching_time.has_value();
    add_chattering_metrics(m, r, u_cols, reached ? *r.reaching_time : -INFINITY);
    add_string_stability_metrics(m, r, "x{i}1", L.plant.N);
    if (r.rows) {
      double mm = INFINITY;  // min over vehicles and time of gap - safe distance (6.61)
      for (double v : sim::column_values(r, "min_spacing_margin")) mm = std::min(mm, v);
      m["min_spacing_margin"] = mm;
    }
    if (L.controller.super_twisting) add_super_twisting_metrics(sc, L, r, m);
    if (L.controller.v2v) {  // what the V2V link delivered (docs/v2v.md)
      const V2VNetwork& net = L.controller.net;
      m["v2v"] = {{"delay_samples", net.delay_samples()},
                  {"packets_sent", net.sent()},
                  {"packets_delivered", net.delivered()},
                  {"delivered_fraction", net.sent() ? static_cast<double>(net.delivered()) / static_cast<double>(net.sent()) : 0.0},
                  {"mean_age", net.mean_age()},
                  {"uninformed_share", net.uninformed_share()}};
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
    if (read_params<PlatoonParams>(sc).v2v == "on")
      throw InputError(fmt::format("{}: network.v2v = on: the quasi-decentralised law reads its predecessor's state "
                                   "over V2V, which the firmware's hooks do not receive yet; export the decentralised law "
                                   "(network.v2v = off{})",
                                   sc.values.at("network.v2v").where,
                                   read_params<PlatoonParams>(sc).sta.on()
                                       ? " and controller.law = first-order: the super-twisting one is not exported either"
                                       : ""));
    if (read_params<PlatoonParams>(sc).sta.on())
      throw InputError(fmt::format("{}: controller.law = super-twisting: the platoon's super-twisting law is not "
                                   "exported to the firmware yet (the chapter-5 robot's is: wmr-ch5-lemniscate-sta)",
                                   sc.values.at("controller.law").where));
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
