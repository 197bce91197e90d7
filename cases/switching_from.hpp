// Switching law from its scenario name.
#pragma once

#include <string>

#include "smc/core/switching.hpp"

namespace smc::cases {

inline SwitchingKind switching_kind(const std::string& s) {
  if (s == "sign") return SwitchingKind::Sign;
  if (s == "unit-vector") return SwitchingKind::UnitVector;
  if (s == "boundary-layer") return SwitchingKind::UnitVectorBoundaryLayer;
  if (s == "boundary-layer-elementwise") return SwitchingKind::ElementwiseBoundaryLayer;
  return SwitchingKind::Saturation;
}

}  // namespace smc::cases
