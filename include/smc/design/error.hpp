// The one exception type of design/ (host-only): a design function refuses
// input it cannot solve correctly, the way a numerical library returns an
// INFO code (SLICOT, LAPACK) — with the violated condition in the message.
#pragma once

#include <stdexcept>
#include <string>

#include <Eigen/Dense>

namespace smc::design {

/// Thrown by ctrb, rank, is_controllable, regular_form, acker, place,
/// sliding_transform and lyap for wrong dimensions, non-finite entries, a
/// non-symmetric Q, a singular or uncontrollable problem, or poles that
/// cannot be placed. what() = "FUNCTION: condition".
struct DesignError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

namespace detail {

[[noreturn]] inline void design_fail(const char* fn, const std::string& why) {
  throw DesignError(std::string(fn) + ": " + why);
}

template <class M>
void require_finite(const char* fn, const char* name, const M& m) {
  if (!m.allFinite()) design_fail(fn, std::string(name) + " has a NaN or infinite entry");
}

inline std::string dims(Eigen::Index r, Eigen::Index c) { return std::to_string(r) + "x" + std::to_string(c); }

}  // namespace detail
}  // namespace smc::design
