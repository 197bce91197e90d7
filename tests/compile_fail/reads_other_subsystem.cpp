// Must NOT compile: a "decentralised" law that reads the whole state.
#include "smc/control/decentralised_smc.hpp"

struct Peeking {
  smc::Vecd<1> control(double, const smc::GlobalStateView<3>& x) const {
    return smc::Vecd<1>(x.sub(1)(0));  // another subsystem's state
  }
};

int main() {
  double state[6] = {};
  double u[2];
  const Peeking laws[2];
  smc::decentralised_control<3, 1>(laws, smc::GlobalStateView<3>(state, 2), 0.0, u);
}
