// The reaching test of a decentralised case with an element-wise boundary
// layer (docs/cases.md, grf-interconnected3 and ch8-platoon3): max over
// subsystems i and components k of |sigma_ik| <= eps, the first output-grid
// time it holds being the case's reaching_time.
#pragma once

#include "smc/core/types.hpp"

namespace smc::sim {

/// `sigma_i(i)` returns subsystem i's sigma (a fixed-size vector).
template <class Sigma>
bool all_sigma_within(int n, double eps, Sigma&& sigma_i) {
  for (int i = 0; i < n; ++i)
    if (sigma_i(i).cwiseAbs().maxCoeff() > eps) return false;
  return true;
}

}  // namespace smc::sim
