// The bound functions a decentralised law reads, (t, z_i) -> value on any
// scalar (double; autodiff for the stiff solver's Jacobian):
//   ConstantBound   c, e.g. rho_i of (8.5) in section 8.5;
//   AffineNormBound c0 + c1 ||z_i||, e.g. zeta_i of (6.28) (the platoon's
//                   200 + c_i ||z_i||, the CSTR's) and of (8.33);
//   SubsystemRho, SubsystemMu  rho_i(t, z_i) and sum_j mu_ji(t, z_i) of (6.28)
//                   from a model's bounds object (its rho(i, t, z_i) and
//                   mu_from(i, t, z_i)), for subsystem i.
// No heap, no exceptions, no I/O.
#pragma once

#include "smc/core/norms.hpp"
#include "smc/core/types.hpp"

namespace smc {

/// A constant bound (t, x) -> c, e.g. rho_i of (8.5) in section 8.5.
struct ConstantBound {
  double c = 0.0;
  template <class T, int NX>
  T operator()(double, const Vec<T, NX>&) const {
    return T(c);
  }
};

/// c0 + c1 ||x||, e.g. zeta_i of (6.28) and of section 8.5.
struct AffineNormBound {
  double c0 = 0.0, c1 = 0.0;
  template <class T, int NX>
  T operator()(double, const Vec<T, NX>& x) const {
    return c0 + c1 * safe_sqrt(T(x.squaredNorm()));
  }
};

/// rho_i(t, z_i) of (6.28): the matched bound of subsystem i, read from the
/// model's bounds (Bounds::rho(i, t, z_i)).
template <class Bounds, class Index = int>
struct SubsystemRho {
  Bounds bounds{};
  Index i{};
  template <class S, int NX>
  S operator()(double t, const Vec<S, NX>& z) const {
    return bounds.rho(i, t, z);
  }
};

/// sum_j mu_ji(t, z_i) of (6.28): the superposition parts (6.27) of the
/// other subsystems' bounds that z_i contributes (Bounds::mu_from(i, t, z_i)).
template <class Bounds, class Index = int>
struct SubsystemMu {
  Bounds bounds{};
  Index i{};
  template <class S, int NX>
  S operator()(double t, const Vec<S, NX>& z) const {
    return bounds.mu_from(i, t, z);
  }
};

}  // namespace smc
