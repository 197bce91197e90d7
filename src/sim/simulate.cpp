#include "smc/sim/simulate.hpp"

namespace smc::sim {

const char* to_string(StopReason r) {
  switch (r) {
    case StopReason::Completed: return "completed";
    case StopReason::LeftDomain: return "left the domain";
    case StopReason::SingularControl: return "singular control matrix";
    case StopReason::NonFinite: return "non-finite state";
    case StopReason::SolverFailure: return "solver failure";
    case StopReason::Interrupted: return "interrupted";
    case StopReason::TooLarge: return "refused: output too large";
  }
  return "unknown";
}

std::size_t SimResult::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return i;
  return columns.size();
}

}  // namespace smc::sim
