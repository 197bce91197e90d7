// The controller part of a loop (sim/feedback_loop.hpp) of N subsystems under
// decentralised laws, the same for chapters 7 and 8 (and any N-subsystem
// system of a user): subsystem i's law is handed x_i only (a LocalState, so it
// cannot read x_j), its u_i is stacked into u, the first subsystem whose law
// fails names the stop, and the reaching test is max_i,k |sigma_ik| <= reach_eps
// (sim/reaching.hpp).
//
// `Law` (one per subsystem) gives, on any scalar S of the state:
//   control(double t, const LocalState<NX, S>& x_i) -> Vec<S, NU>, a law without
//     a status of its own (a non-finite u_i stops the run, `non_finite`), or ->
//     a result with .u and .status (GrfControlResult: a singular Gamma_i stops
//     it, `singular`; u = 0 is applied where the law fails);
//   sigma(const Vecd<NX>& x_i) -> Vecd<NU>.
// GrfSubsystemLaw puts a GrfSmc (5.27) and its subsystem's model together so.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <memory>
#include <string>
#include <type_traits>

#include "smc/core/autodiff.hpp"
#include "smc/core/types.hpp"
#include "smc/model/interconnected.hpp"
#include "smc/sim/controller_tape.hpp"
#include "smc/sim/grf_law.hpp"
#include "smc/sim/run_types.hpp"
#include "smc/sim/reaching.hpp"

namespace smc::sim {

namespace detail {
template <class R>
concept HasControlStatus = requires(const R& r) {
  r.u;
  r.status;
};
}  // namespace detail

template <int N, int NX, int NU, class Law>
struct DecentralisedControl {
  std::array<Law, N> laws{};
  double reach_eps = 0.0;  // the reaching test max_i,k |sigma_ik| <= reach_eps
  const char* singular = "Gamma_i is singular";
  const char* non_finite = "the control is not finite";
  /// When set (a sampled run with --controller-tape): subsystem i's (t, x_i)
  /// and (u_i, sigma_i) at every sample, what its exported firmware image
  /// reads and computes (smc export, one image per subsystem). A copy shares
  /// them: reset them in a copy used for anything but the run itself.
  std::array<std::shared_ptr<ControllerTape>, N> tapes{};

  template <class S>
  LoopStatus control(double t, const S* x, S* u) const {
    const GlobalStateView<NX, S> X(x, N);
    LoopStatus st{};
    for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
      const LocalState<NX, S> xi = X.local(i);
      const auto r = laws[i].control(t, xi);  // the law of subsystem i sees x_i, nothing else
      if constexpr (detail::HasControlStatus<std::remove_cvref_t<decltype(r)>>) {
        const bool ok = r.status == ControlStatus::Ok;
        for (int k = 0; k < NU; ++k) u[i * NU + static_cast<std::size_t>(k)] = ok ? r.u(k) : S(0.0);
        if (st.ok()) st = named(i, control_status(r, singular, non_finite));  // the first failing subsystem names the stop
      } else {
        for (int k = 0; k < NU; ++k) u[i * NU + static_cast<std::size_t>(k)] = r(k);
      }
      if constexpr (std::is_same_v<S, double>) {
        if (tapes[i]) {
          double in[1 + NX], out[2 * NU];
          in[0] = t;
          for (int k = 0; k < NX; ++k) in[1 + k] = xi(k);
          Vecd<NU> s;
          if constexpr (detail::HasControlStatus<std::remove_cvref_t<decltype(r)>>)
            s = r.sigma;
          else
            s = laws[i].sigma(xi.x());
          for (int k = 0; k < NU; ++k) {
            out[k] = u[i * NU + static_cast<std::size_t>(k)];
            out[NU + k] = s(k);
          }
          tapes[i]->push(in, out);
        }
      }
    }
    if constexpr (!detail::HasControlStatus<std::remove_cvref_t<decltype(laws[0].control(t, X.local(0)))>>) {
      for (int k = 0; k < N * NU; ++k)
        if (!std::isfinite(value_of_scalar(u[k])))
          return named(static_cast<std::size_t>(k / NU), {StopReason::NonFinite, non_finite, 0.0});
    }
    return st;
  }
  /// The stop of subsystem i, its message prefixed "subsystem i: " (kept here:
  /// the engine reads it when it stops).
  LoopStatus named(std::size_t i, LoopStatus st) const {
    if (st.ok()) return st;
    what_[i] = "subsystem " + std::to_string(i + 1) + ": " + st.what;
    st.what = what_[i].c_str();
    return st;
  }
  mutable std::array<std::string, N> what_{};

  /// sigma_i at the stacked state x.
  Vecd<NU> sigma(int i, const double* x) const {
    return laws[static_cast<std::size_t>(i)].sigma(Vecd<NX>(Eigen::Map<const Vecd<NX>>(x + NX * i)));
  }
  bool reached(double, const double* x) const {
    return all_sigma_within(N, reach_eps, [&](int i) { return sigma(i, x); });
  }
};

/// A GrfSmc (5.27) with its subsystem's model, as one subsystem's law of a
/// DecentralisedControl (chapter 7's (7.31): Gamma_i of (7.9) by autodiff).
template <class Smc, class Model>
struct GrfSubsystemLaw {
  Smc smc{};
  Model model{};
  template <class S>
  auto control(double t, const LocalState<Smc::nx, S>& x) const {
    return smc.template compute<S>(model, t, x.x());
  }
  Vecd<Smc::nu> sigma(const Vecd<Smc::nx>& x) const { return smc.sigma(x); }
};

}  // namespace smc::sim
