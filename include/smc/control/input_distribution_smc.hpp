// Decentralised SMC under uncertainty in the input distribution, chapter 8:
// for subsystem i of (8.1)-(8.2),
//   x_i^a' = f_i^a(t, x_i) + psi_i^a(t, x)
//   x_i^b' = f_i^b(t, x_i) + (g_i(t, x_i) + g~_i(t, x_i)) u_i + psi_i^b(t, x),
// with sigma_i = x_i^b + phi_i(x_i^a) (8.17), the law (8.33)-(8.34)
//   u_i = -g_i^{-1} F_i - g_i^{-1} sgn(sigma_i) { 2/(2 - alpha_i sqrt(n_i)) W_i + zeta_i }
//   F_i = M_phi f_i^a + f_i^b,   M_phi = d phi_i / d x_i^a by autodiff
//   W_i = sum_j sqrt(beta_j) delta^a_ji(x_i) + sum_j eta_ji(t, x_i) + ||g_i^{-1} F_i|| rho_i
// It knows only the nominal g_i; Assumption 8.2's alpha_i (8.6) and the
// bound rho_i on g~_i (8.5) pay for the rest. sgn is element-wise (Lemma
// 8.1); a boundary layer replaces it through SwitchingLaw.
//
// `Sub` gives subsystem i's nominal parts on any scalar T:
//   Vec<T, NA> fa(double t, const Vec<T, NX>&), Vec<T, NB> fb(...),
//   Mat<T, NB, NB> g_inv(double t, const Vec<T, NX>&), Vec<T, NB> phi(const Vec<T, NA>&);
// `Carried`: (t, x_i) -> T, the interconnection terms x_i carries,
// sum_j sqrt(beta_j) delta^a_ji(x_i) + sum_j eta_ji(t, x_i) of (8.34);
// `Rho`, `Zeta`: (t, x_i) -> T, rho_i of (8.5) and zeta_i of (8.33).
// Every part is templated on the scalar (double; autodiff for the stiff
// solver's Jacobian of the closed loop). Fixed sizes, no heap. `control`
// reads a LocalState: the law of subsystem i cannot see x_j.
#pragma once

#include <cmath>

#include "smc/control/bounds.hpp"
#include "smc/control/grf_smc.hpp"
#include "smc/control/switching_law.hpp"
#include "smc/core/autodiff.hpp"
#include "smc/core/norms.hpp"
#include "smc/core/types.hpp"
#include "smc/model/interconnected.hpp"

namespace smc {

template <int NB, class S = double>
struct InputDistributionResult {
  Vec<S, NB> u = Vec<S, NB>::Zero();
  Vec<S, NB> sigma = Vec<S, NB>::Zero();
  Vec<S, NB> F = Vec<S, NB>::Zero();  // F_i of (8.34)
  S W = S(0.0);                       // W_i of (8.34)
  S gain = S(0.0);                    // 2/(2 - alpha sqrt(n)) W_i + zeta_i of (8.33)
  ControlStatus status = ControlStatus::Ok;
};

template <int NA, int NB, class Sub, class Carried, class Rho, class Zeta>
struct InputDistributionSmc {
  static constexpr int nx = NA + NB, nu = NB;
  Sub sub{};
  Carried carried{};
  Rho rho{};
  Zeta zeta{};
  double alpha = 0.0;  // alpha_i of Assumption 8.2
  double n = 1.0;      // n_i of (8.33): Lemma 8.1 needs sqrt of sgn's length (NB); the thesis uses n_i
  SwitchingLaw<NB> law{};

  /// 2/(2 - alpha_i sqrt(n_i)) of (8.33); Assumption 8.2 asks alpha_i < 2/sqrt(n_i).
  double w_factor() const { return 2.0 / (2.0 - alpha * std::sqrt(n)); }

  /// sigma_i (8.17).
  template <class T>
  Vec<T, NB> sigma(const Vec<T, nx>& x) const {
    return x.template tail<NB>() + sub.phi(Vec<T, NA>(x.template head<NA>()));
  }

  /// The law (8.33)-(8.34) at (t, x_i).
  template <class T>
  InputDistributionResult<NB, T> compute(double t, const Vec<T, nx>& x) const {
    InputDistributionResult<NB, T> r;
    const Vec<T, NA> xa = x.template head<NA>();
    const auto pj = value_and_jacobian<NA>([&](const auto& v) { return sub.phi(v); }, xa);  // phi_i, M_phi
    r.sigma = x.template tail<NB>() + pj.value;                                              // (8.17)
    r.F = pj.jacobian * sub.fa(t, x) + sub.fb(t, x);                                         // F_i (8.34)
    const Mat<T, NB, NB> gi = sub.g_inv(t, x);
    const Vec<T, NB> giF = gi * r.F;
    r.W = carried(t, x) + safe_sqrt(T(giF.squaredNorm())) * rho(t, x);  // W_i (8.34)
    r.gain = w_factor() * r.W + zeta(t, x);
    r.u = -giF - gi * law.apply(r.sigma) * r.gain;  // (8.33)
    for (int k = 0; k < NB; ++k)
      if (!std::isfinite(value_of_scalar(r.u(k)))) r.status = ControlStatus::NonFinite;
    return r;
  }
  /// u_i from (t, x_i) only: the LocalLaw form decentralised_control
  /// (control/decentralised_smc.hpp) applies per subsystem.
  template <class T>
  Vec<T, NB> control(double t, const LocalState<nx, T>& xi) const {
    return compute<T>(t, xi.x()).u;
  }
};

}  // namespace smc
