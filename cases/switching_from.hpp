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

/// The C++ name of a switching kind, for generated firmware sources.
inline const char* switching_enum_name(SwitchingKind k) {
  switch (k) {
    case SwitchingKind::Sign: return "smc::SwitchingKind::Sign";
    case SwitchingKind::UnitVector: return "smc::SwitchingKind::UnitVector";
    case SwitchingKind::UnitVectorBoundaryLayer: return "smc::SwitchingKind::UnitVectorBoundaryLayer";
    case SwitchingKind::ElementwiseBoundaryLayer: return "smc::SwitchingKind::ElementwiseBoundaryLayer";
    case SwitchingKind::Saturation: return "smc::SwitchingKind::Saturation";
  }
  return "";
}

}  // namespace smc::cases
