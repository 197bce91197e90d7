// The platoon's case, shared by its run (cases/platoon.cpp) and its
// conditions (cases/platoon_conditions.cpp): the parameters and the design.
#pragma once

#include <cmath>
#include <string>

#include <fmt/format.h>

#include "platoon_loop.hpp"
#include "registry.hpp"
#include "super_twisting_params.hpp"
#include "smc/design/linear.hpp"

namespace smc::cases::platoon {

constexpr double kBytesPerVehicle = 2048.0;  // estimate with margin, see build()
const double kX1[6] = {1, 0.5, 1.5, 0.8, 1.2, 0.6}, kX2[6] = {1, -1, 0.5, -0.5, 1.5, -1.5};

struct PlatoonParams {
  SimParams sim;
  Vehicle vehicle{};
  double pole1 = 0, pole2 = 0, eps = 0, Q[6] = {};
  int vehicles = 6, record_vehicles = 6;
  std::string bounds;
  bool uncertain = true;
  SuperTwistingParams sta;
  std::string v2v = "off";
  double tau = 0.0, loss = 0.0;
  int net_seed = 1;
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
    sta.visit(v);
    constexpr Default D = Default::FromField;
    v.choice("network.v2v", v2v, {"off", "on"},
             "off: decentralised, each law reads x_i only | on: quasi-decentralised, vehicle i also cancels its "
             "predecessor's coupling with the state received over V2V (docs/v2v.md; sim.mode = sampled)",
             D);
    v.number("network.tau", tau, "s", "V2V delay, rounded up to whole samples sim.Ts",
             [](double x) { return x >= 0.0 && x <= 1e6 ? std::string() : std::string("must be a delay in [0, 1e6] s (and at most 1e5 samples sim.Ts)"); }, D);
    v.number("network.p", loss, "1", "V2V packet loss probability (independent per packet, seeded)",
             [](double x) { return x >= 0.0 && x <= 1.0 ? std::string() : std::string("must be a probability in [0, 1]"); }, D);
    v.count("network.seed", net_seed, "1", "seed of the packet losses (a sweep's sample seeds them from its own)", 0,
            2147483647.0, "a seed", D);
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

inline Design design_of(const Vehicle& pp, double p1, double p2) {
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

/// The three parts of the loop from a scenario (cases/platoon.cpp): the
/// vehicles and the model's bounds (plant), the laws (6.28) (controller), the
/// columns; D gets the design (6.6)-(6.7).
void build(const Scenario& sc, PlatoonLoop& L, Design& D);
/// rosenbrock4's banded Jacobian for the pattern bounds (lower 5, upper 2).
void set_bandwidths(const Scenario& sc, sim::SimConfig& cfg);
/// The initial state of the scenario, cycled beyond six vehicles.
PlatoonLoop::State initial_state(const PlatoonLoop& L);

/// smc verify: the conditions of chapter 6 for six vehicles.
VerifyReport verify_platoon(const Scenario& sc);

}  // namespace smc::cases::platoon
