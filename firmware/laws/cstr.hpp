// The decentralised law (6.28) of one tank of the CSTR cascade (system cstr,
// cases/cstr.cpp), built by control/cstr_law.hpp from the case's design in
// smc_case.hpp, as the host simulated it (the cascade's Table 6.1 values,
// its Xi_ii with smc::math::exp). One image per tank: build with
// -DSMC_SUBSYSTEM=i (1..3). The image reads (t, x_i), the tank's deviation
// from Table 6.2 (C_Ai - C_Ai^s in kmol/m^3, T_i - T_i^s in K), and writes
// (Q_i, sigma_i = z_i2), the heat rate in kJ/h.
#pragma once

#include <cmath>

#include "smc/control/cstr_law.hpp"
#include "smc/model/interconnected.hpp"

#ifndef SMC_SUBSYSTEM
#define SMC_SUBSYSTEM 0
#endif
#define SMC_LAW_STR2(x) #x
#define SMC_LAW_STR(x) SMC_LAW_STR2(x)

namespace smc_case {
static_assert(SMC_SUBSYSTEM >= 1 && SMC_SUBSYSTEM <= kSubsystems,
              "a decentralised law: configure with -DSMC_SUBSYSTEM=i, i = 1..kSubsystems (one image per subsystem)");
inline constexpr int kSubsystem = SMC_SUBSYSTEM - 1;  // 0-based
}  // namespace smc_case

namespace smc_fw {

template <class Real>
struct Law {
  static constexpr const char* kName = "cstr-s" SMC_LAW_STR(SMC_SUBSYSTEM);
  static constexpr int kIn = 3;   // t, x_i1, x_i2
  static constexpr int kOut = 2;  // Q_i, sigma_i

  smc::CstrCascade cascade{};  // what the law knows of the plant: Xi_ii (6.37)-(6.39)
  smc::CstrLaw law{};

  Law() {
    using namespace smc_case;
    cascade.C_max = C_max;
    cascade.dT_max = dT_max;
    const smc::Matd<2, 2> Tm = (smc::Matd<2, 2>() << T[0], T[1], T[2], T[3]).finished();
    const smc::Matd<2, 2> Ti = (smc::Matd<2, 2>() << Tinv[0], Tinv[1], Tinv[2], Tinv[3]).finished();
    law = smc::cstr_law(cascade, Tm, Ti, A3[kSubsystem], A4[kSubsystem], B2[kSubsystem], kSubsystem,
                        zeta_base[kSubsystem], zeta_c[kSubsystem], eps);
  }
  Law(const Law&) = delete;  // the law points at this object's cascade
  Law& operator=(const Law&) = delete;

  /// One sample of (6.28); false when Q_i is not finite.
  bool step(const Real* in, Real* out) {
    const Real x[2] = {in[1], in[2]};
    const smc::GlobalStateView<2, Real> X(x, 1);  // this tank's own state only
    const smc::Vec<Real, 1> q = law.control(static_cast<double>(in[0]), X.local(0));  // (6.28)
    out[0] = q(0);
    out[1] = static_cast<Real>(law.sigma(smc::Vecd<2>(in[1], in[2]))(0));  // z_i2 (6.13)
    return std::isfinite(static_cast<double>(out[0]));
  }
};

}  // namespace smc_fw
