// Must compile: the control sample that the two compile-fail files alter.
#include "smc/control/decentralised_smc.hpp"

struct Local {
  smc::Vecd<1> control(double, const smc::LocalState<3>& xi) const { return smc::Vecd<1>(-xi(0)); }
};

int main() {
  double state[6] = {1, 2, 3, 4, 5, 6};
  double u[2];
  const Local laws[2];
  smc::decentralised_control<3, 1>(laws, smc::GlobalStateView<3>(state, 2), 0.0, u);
  return u[1] == -4.0 ? 0 : 1;
}
