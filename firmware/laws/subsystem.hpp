// Which subsystem's image this is, for a decentralised law (one image per
// subsystem, docs/firmware.md): -DSMC_SUBSYSTEM=i, i = 1..kSubsystems
// (smc_case.hpp defines kSubsystems before it includes the law header).
#pragma once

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
