// Closed loop of the double integrator (3.13) with the SMC (3.14).
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "smc/control/double_integrator_smc.hpp"
#include "smc/model/control_affine.hpp"
#include "smc/model/double_integrator.hpp"
#include "smc/sim/simulate.hpp"

namespace smc::cases {

struct DoubleIntegratorLoop {
  using State = std::array<double, 2>;
  ControlAffinePlant<DoubleIntegrator> plant{};
  DoubleIntegratorSmc ctl{};
  bool sampled = false;
  double u_held = 0.0;
  double reach_eps = 0.0;  // reaching test |sigma| <= reach_eps

  static Vecd<2> vec(const State& x) { return Vecd<2>(x[0], x[1]); }
  double u_at(const State& x) const { return sampled ? u_held : ctl.control(vec(x)); }

  std::vector<std::string> columns() const { return {"t", "x1", "x2", "u", "sigma"}; }
  void derivative(double t, const State& x, State& dx) const {
    const Vecd<2> d = plant(t, vec(x), Vecd<1>(u_at(x)));
    dx = {d(0), d(1)};
  }
  sim::LoopStatus sample(double, const State& x) {
    u_held = ctl.control(vec(x));
    return {};
  }
  sim::LoopStatus check(double, const State&) const { return {}; }  // domain: all of R^2
  bool reached(double, const State& x) const { return std::abs(ctl.sigma(vec(x))) <= reach_eps; }
  void record(double t, const State& x, double* row) const {
    row[0] = t;
    row[1] = x[0];
    row[2] = x[1];
    row[3] = u_at(x);
    row[4] = ctl.sigma(vec(x));
  }
};

}  // namespace smc::cases
