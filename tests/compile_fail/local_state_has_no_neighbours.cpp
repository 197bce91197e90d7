// Must NOT compile: a law that tries to reach a neighbour through LocalState.
#include "smc/control/decentralised_smc.hpp"

struct Neighbourly {
  smc::Vecd<1> control(double, const smc::LocalState<3>& xi) const {
    return smc::Vecd<1>(xi.neighbour(1)(0));
  }
};

int main() {
  double state[6] = {};
  double u[2];
  const Neighbourly laws[2];
  smc::decentralised_control<3, 1>(laws, smc::GlobalStateView<3>(state, 2), 0.0, u);
}
