// The decentralised law (6.28) of one vehicle of the highway platoon (system
// ahs-platoon, cases/platoon.cpp), built by control/platoon_law.hpp from the
// case's design in smc_case.hpp, as the host simulated it. One image per
// vehicle: build with -DSMC_SUBSYSTEM=i (1..kSubsystems). The image reads
// (t, x_i), the vehicle's own errors (6.62)-(6.64) (spacing, speed, force / 1000),
// and writes (u_i, sigma_i = z_i3), u_i = 220 + (6.28) the engine command in N;
// laws/decentralised_state.hpp runs the step.
#pragma once

#include <cstddef>

#include "laws/subsystem.hpp"
#include "smc/control/platoon_law.hpp"

namespace smc_case {

inline constexpr const char* kLaw = "platoon-s" SMC_LAW_STR(SMC_SUBSYSTEM);
inline constexpr int kNx = 3, kNu = 1;

inline smc::PlatoonLaw make_law() {
  smc::Vehicle p;
  p.Ap = Ap;
  p.d = d;
  p.v0 = v0;
  const smc::Matd<3, 3> Tm = (smc::Matd<3, 3>() << T[0], T[1], T[2], T[3], T[4], T[5], T[6], T[7], T[8]).finished();
  const smc::Matd<3, 3> Ti =
      (smc::Matd<3, 3>() << Tinv[0], Tinv[1], Tinv[2], Tinv[3], Tinv[4], Tinv[5], Tinv[6], Tinv[7], Tinv[8]).finished();
  const smc::PlatoonBounds bounds =
      kPrintedBounds ? smc::PlatoonBounds::printed6(Ti) : smc::PlatoonBounds::pattern(kSubsystems, Ti);
  return smc::platoon_law(p, Tm, Ti, smc::Matd<1, 2>(A3_1, A3_2), A4, B2, q1, q2, bounds,
                          static_cast<std::size_t>(kSubsystem), kSubsystems, kPrintedBounds, eps);
}

}  // namespace smc_case
