// Must compile: the control sample that the two compile-fail files alter,
// on double and, through the same LocalState path, on autodiff.
#include "smc/control/decentralised_smc.hpp"
#include "smc/core/autodiff.hpp"

struct Local {
  template <class S>
  smc::Vec<S, 1> control(double, const smc::LocalState<3, S>& xi) const { return smc::Vec<S, 1>(-xi(0)); }
};

int main() {
  double state[6] = {1, 2, 3, 4, 5, 6};
  double u[2];
  const Local laws[2];
  smc::decentralised_control<3, 1>(laws, smc::GlobalStateView<3>(state, 2), 0.0, u);
  smc::AD<1> sa[6], ua[2];
  for (int k = 0; k < 6; ++k) sa[k] = smc::AD<1>(state[k], 1, 0);
  smc::decentralised_control<3, 1>(laws, smc::GlobalStateView<3, smc::AD<1>>(sa, 2), 0.0, ua);
  return u[1] == -4.0 && ua[1].value() == -4.0 && ua[1].derivatives()(0) == -1.0 ? 0 : 1;
}
