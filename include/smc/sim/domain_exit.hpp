// The simulation side of a case's domain (model/domain.hpp): a loop's
// check() reports the first bound the state crossed as the stop reason
// "left the domain", named by the bound itself ("(6.72) |x_i2| < 20").
#pragma once

#include "smc/model/domain.hpp"
#include "smc/sim/simulate.hpp"

namespace smc::sim {

template <int NX, int NB, class V>
LoopStatus domain_status(const BoxDomain<NX, NB>& d, const V& x) {
  double margin = 0.0;
  const Bound* b = d.violated(x, &margin);
  if (b == nullptr) {
    LoopStatus s;
    s.domain_margin = d.relative_margin(x);
    return s;
  }
  return {StopReason::LeftDomain, b->what, margin};
}

}  // namespace smc::sim
