// The decentralised law (6.28) of one tank of the CSTR cascade (system cstr,
// cases/cstr.cpp), built by control/cstr_law.hpp from the case's design in
// smc_case.hpp, as the host simulated it (the cascade's Table 6.1 values,
// its Xi_ii with smc::math::exp). One image per tank: build with
// -DSMC_SUBSYSTEM=i (1..3). The image reads (t, x_i), the tank's deviation
// from Table 6.2 (C_Ai - C_Ai^s in kmol/m^3, T_i - T_i^s in K), and writes
// (Q_i, sigma_i = z_i2), the heat rate in kJ/h; laws/decentralised_state.hpp
// runs the step.
#pragma once

#include "laws/subsystem.hpp"
#include "smc/control/cstr_law.hpp"

namespace smc_case {

inline constexpr const char* kLaw = "cstr-s" SMC_LAW_STR(SMC_SUBSYSTEM);
inline constexpr int kNx = 2, kNu = 1;

/// What the law knows of the plant: Xi_ii (6.37)-(6.39); static, the law points at it.
inline constexpr smc::CstrCascade kCascade = [] {
  smc::CstrCascade c;
  c.C_max = C_max;
  c.dT_max = dT_max;
  return c;
}();

inline smc::CstrLaw make_law() {
  const smc::Matd<2, 2> Tm = (smc::Matd<2, 2>() << T[0], T[1], T[2], T[3]).finished();
  const smc::Matd<2, 2> Ti = (smc::Matd<2, 2>() << Tinv[0], Tinv[1], Tinv[2], Tinv[3]).finished();
  return smc::cstr_law(kCascade, Tm, Ti, A3[kSubsystem], A4[kSubsystem], B2[kSubsystem], kSubsystem,
                       zeta_base[kSubsystem], zeta_c[kSubsystem], eps);
}

}  // namespace smc_case
