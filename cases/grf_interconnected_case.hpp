// Chapter 7's case, shared by its run (cases/grf_interconnected.cpp) and its
// conditions (cases/grf_interconnected_conditions.cpp): the parameters.
#pragma once

#include <cmath>
#include <string>

#include <fmt/format.h>

#include "registry.hpp"
#include "smc/model/grf_interconnected.hpp"

namespace smc::cases::ch7 {

constexpr int kN = GrfInterconnected3::N;

struct Ch7Params {
  SimParams sim;
  double beta = 0, c = 0, zeta = 0, epsilon = 0, eps = 0, x2_max = 0, verify_x_max = 0, verify_r_min = 0;
  bool uncertain = true;
  double x0[kN][3] = {};
  template <class V>
  void visit(V& v) {
    sim.visit(v);
    v.number("design.beta", beta, "1", "beta_i of phi_i and of (7.7)", positive("(7.7) needs beta_i > 0"));
    v.number("design.c", c, "1", "c_i of phi_i = (0, sqrt(beta_i c_i) X_i1/sqrt(c_i + X_i1^2))",
             positive("phi_i needs c_i > 0"));
    v.number("controller.zeta", zeta, "1", "zeta_i of (7.31)", positive("(7.39) needs zeta_i > 0"));
    v.number("controller.epsilon", epsilon, "1", "epsilon_j of (7.31) and (7.34)", positive("(7.34) needs epsilon_j > 0"));
    v.number("controller.eps", eps, "1", "element-wise boundary layer of sgn(sigma_i); the reaching test max |sigma| <= eps",
             positive("the boundary layer (3.45) needs eps > 0"));
    v.flag("uncertainty.enabled", uncertain, "realise H_ij and Phi_i inside their bounds (docs/cases.md, grf-interconnected3)");
    for (int i = 0; i < kN; ++i)
      for (int k = 0; k < 3; ++k)
        v.number(fmt::format("initial.X{}{}", i + 1, k + 1), x0[i][k], "1", fmt::format("X_{}{}(0)", i + 1, k + 1));
    v.number("domain.x2_max", x2_max, "rad",
             "the run stops when |X_i2| reaches it: Gamma_i (7.9) is nonsingular for |X_i2| < pi/2",
             [](double x) { return x > 0 && x < kPi / 2 ? std::string() : std::string("must be in (0, pi/2)"); });
    v.number("verify.x_max", verify_x_max, "1", "|X_i1|, |X_i3| range searched by smc verify", positive("x_max > 0"));
    v.number("verify.r_min", verify_r_min, "1", "ball around 0 left out of Theorem 7.1's check", positive("r_min > 0"));
  }
};

/// smc verify: (7.7), Assumption 7.1, Lemma 7.1 and Theorem 7.1 over the domain.
VerifyReport verify(const Scenario& sc);

}  // namespace smc::cases::ch7
