// Decentralised sliding mode control of interconnected systems, (6.28).
//
// In the coordinates z_i = T_i x_i of (6.6)-(6.7), z_i = (z_i^a, z_i^b),
//   u_i = -B2^{-1} ( A_i3 z_a + A_i4 z_b + sum_j Gamma^b_ji(t, z_i) )
//         -B2^{-1} sw(z_b) ( ||B2|| rho_i(t, z_i) + sum_j mu_ji(t, z_i) + zeta_i(t, z_i) )   (6.28)
// Every term depends on (t, z_i) only: sum_j Gamma^b_ji(t, z_i) is the known
// effect of x_i on all subsystems (b-rows), sum_j mu_ji the superposition
// parts (6.27) of the bounds that x_i contributes; the coupling parts nu_i
// are covered by zeta_i (Theorem 6.2's (6.29)).
// No heap, no exceptions, no I/O.
#pragma once

#include <concepts>

#include <Eigen/LU>

#include "smc/control/bounds.hpp"
#include "smc/control/switching_law.hpp"
#include "smc/core/norms.hpp"
#include "smc/core/types.hpp"
#include "smc/model/interconnected.hpp"

namespace smc {

/// A decentralised law: u_i from (t, x_i) only, on the scalar S of the state.
template <class L, int NX, int NU, class S = double>
concept LocalLaw = requires(const L& l, double t, const LocalState<NX, S>& xi) {
  { l.control(t, xi) } -> std::convertible_to<Vec<S, NU>>;
};

/// Apply one law per subsystem; the law sees LocalState only. S is double
/// for the controller and autodiff for the Jacobian of the closed loop.
template <int NX, int NU, class Law, class S>
void decentralised_control(const Law* laws, const GlobalStateView<NX, S>& x, double t, S* u_out) {
  static_assert(LocalLaw<Law, NX, NU, S>,
                "decentralised: the law of subsystem i may read only (t, x_i): it must be callable as "
                "law.control(double t, const LocalState<NX, S>& x_i)");
  for (std::size_t i = 0; i < x.size(); ++i) {
    const Vec<S, NU> u = laws[i].control(t, x.local(i));
    for (int k = 0; k < NU; ++k) u_out[i * NU + k] = u(k);
  }
}

/// Callables (t, z_i) -> value, templated on the scalar of z_i: `Known`
/// returns Vec<S, NU> (sum_j Gamma^b_ji), `Rho`, `Mu`, `Zeta` return S.
template <int NX, int NU, class Known, class Rho, class Mu, class Zeta>
struct DecentralisedSmc {
  static constexpr int NA = NX - NU;
  Matd<NX, NX> T = Matd<NX, NX>::Identity();  // (6.6)
  Matd<NU, NA> A3 = Matd<NU, NA>::Zero();    // rows of T A T^{-1} (6.7)
  Matd<NU, NU> A4 = Matd<NU, NU>::Zero();
  Matd<NU, NU> B2 = Matd<NU, NU>::Identity();
  Vecd<NU> offset = Vecd<NU>::Zero();        // added to u_i (e.g. the platoon's 220 N)
  Known known{};
  Rho rho{};
  Mu mu{};
  Zeta zeta{};
  SwitchingLaw<NU> law{};

  Vecd<NX> z_of(const Vecd<NX>& x) const { return T * x; }
  /// sigma_i = z_i^b (6.13)
  Vecd<NU> sigma(const Vecd<NX>& x) const { return z_of(x).template tail<NU>(); }

  /// (6.28) on any scalar type: double for the controller, autodiff for the
  /// Jacobian a stiff solver needs. Takes x_i only, as a LocalState.
  template <class S>
  Vec<S, NU> control(double t, const LocalState<NX, S>& xi) const {
    const Vec<S, NX> z = T.template cast<S>() * xi.x();
    const Vec<S, NA> za = z.template head<NA>();
    const Vec<S, NU> zb = z.template tail<NU>();
    const Matd<NU, NU> B2inv = B2.inverse();
    const S gain = spectral_norm(B2) * rho(t, z) + mu(t, z) + zeta(t, z);
    const Vec<S, NU> inner = A3.template cast<S>() * za + A4.template cast<S>() * zb + known(t, z);
    return offset.template cast<S>() - B2inv.template cast<S>() * inner -
           B2inv.template cast<S>() * (law.apply(zb) * gain);  // (6.28)
  }

  /// (6.28)'s known part cancelled and w chosen by the caller from sigma_i
  /// (the super-twisting algorithm, control/super_twisting.hpp):
  ///   u_i = offset - B2^{-1} (A_i3 z_a + A_i4 z_b + sum_j Gamma^b_ji(t, z_i) - w(z_b)),
  /// so that z_b' = w + (the interconnections and uncertainty). x_i only.
  template <std::floating_point S, class W>
  Vec<S, NU> control_given(double t, const LocalState<NX, S>& xi, W&& w_of) const {
    const Vec<S, NX> z = T.template cast<S>() * xi.x();
    const Vec<S, NU> zb = z.template tail<NU>();
    const Vec<S, NU> inner = A3.template cast<S>() * z.template head<NA>() + A4.template cast<S>() * zb + known(t, z);
    return offset.template cast<S>() - B2.inverse().template cast<S>() * (inner - w_of(zb));
  }
};

}  // namespace smc
