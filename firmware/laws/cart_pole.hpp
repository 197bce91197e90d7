// The cart-pole's GRF SMC (5.27) (cases/cart_pole.cpp): model, sigma (5.9)
// and bounds from smc/model/cart_pole.hpp, the case's values from
// smc_case.hpp; firmware/laws/grf_state.hpp runs it on (t, x).
#pragma once

#include "smc/control/grf_smc.hpp"
#include "smc/model/cart_pole.hpp"

namespace smc_case {

inline constexpr const char* kLaw = "cart-pole-grf";

inline smc::CartPole make_model() { return smc::CartPole{l, g}; }

inline smc::GrfSmc<smc::CartPole, smc::CartPoleSigma, smc::CartPoleDelta, smc::CartPoleMu> make_controller() {
  smc::GrfSmc<smc::CartPole, smc::CartPoleSigma, smc::CartPoleDelta, smc::CartPoleMu> c;
  c.sigma.K = smc::Vecd<3>(K1, K2, K3);
  c.eta = smc::Vecd<1>(eta);
  c.law.kind = kSwitching;
  c.law.eps = smc::Vecd<1>(eps);
  c.delta = smc::CartPoleDelta{delta1};
  c.mu = smc::CartPoleMu{mu0, mu1};
  return c;
}

}  // namespace smc_case
