// The decentralised law (6.28) of one vehicle of the highway platoon (system
// ahs-platoon, cases/platoon.cpp), built by control/platoon_law.hpp from the
// case's design in smc_case.hpp, as the host simulated it. One image per
// vehicle: build with -DSMC_SUBSYSTEM=i (1..kSubsystems). The image reads
// (t, x_i), the vehicle's own errors (6.62)-(6.64) (spacing, speed, force / 1000),
// and writes (u_i, sigma_i = z_i3), u_i = 220 + (6.28) the engine command in N.
#pragma once

#include <cmath>

#include "smc/control/platoon_law.hpp"
#include "smc/model/interconnected.hpp"

#ifndef SMC_SUBSYSTEM
#define SMC_SUBSYSTEM 0
#endif
#define SMC_LAW_STR2(x) #x
#define SMC_LAW_STR(x) SMC_LAW_STR2(x)

namespace smc_case {
static_assert(SMC_SUBSYSTEM >= 1 && SMC_SUBSYSTEM <= kSubsystems,
              "a decentralised law: configure with -DSMC_SUBSYSTEM=i, i = 1..kSubsystems (one image per subsystem)");
inline constexpr std::size_t kSubsystem = SMC_SUBSYSTEM - 1;  // 0-based
}  // namespace smc_case

namespace smc_fw {

template <class Real>
struct Law {
  static constexpr const char* kName = "platoon-s" SMC_LAW_STR(SMC_SUBSYSTEM);
  static constexpr int kIn = 4;   // t, x_i1, x_i2, x_i3
  static constexpr int kOut = 2;  // u_i, sigma_i

  smc::PlatoonLaw law = [] {
    using namespace smc_case;
    smc::Vehicle p;
    p.Ap = Ap;
    p.d = d;
    p.v0 = v0;
    const smc::Matd<3, 3> Tm = (smc::Matd<3, 3>() << T[0], T[1], T[2], T[3], T[4], T[5], T[6], T[7], T[8]).finished();
    const smc::Matd<3, 3> Ti =
        (smc::Matd<3, 3>() << Tinv[0], Tinv[1], Tinv[2], Tinv[3], Tinv[4], Tinv[5], Tinv[6], Tinv[7], Tinv[8]).finished();
    const smc::PlatoonBounds bounds = kPrintedBounds ? smc::PlatoonBounds::printed6(Ti)
                                                     : smc::PlatoonBounds::pattern(kSubsystems, Ti);
    return smc::platoon_law(p, Tm, Ti, smc::Matd<1, 2>(A3_1, A3_2), A4, B2, q1, q2, bounds, kSubsystem, kSubsystems,
                            kPrintedBounds, eps);
  }();

  /// One sample of (6.28); false when u_i is not finite.
  bool step(const Real* in, Real* out) {
    const Real x[3] = {in[1], in[2], in[3]};
    const smc::GlobalStateView<3, Real> X(x, 1);  // this vehicle's own state only
    const smc::Vec<Real, 1> u = law.control(static_cast<double>(in[0]), X.local(0));  // (6.28)
    out[0] = u(0);
    out[1] = static_cast<Real>(law.sigma(smc::Vecd<3>(in[1], in[2], in[3]))(0));  // z_i3 (6.13)
    return std::isfinite(static_cast<double>(out[0]));
  }
};

}  // namespace smc_fw
