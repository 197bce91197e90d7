// Interconnected systems (6.1): N subsystems with local states x_i in R^NX,
//   x_i' = A_i x_i + B_i (u_i + phi_i) + sum_j Xi_ij(t, x_j) + psi_i(t, x)
// (the concept InterconnectedSystem below says what a model of one provides).
// The stacked state lives in one contiguous buffer; a decentralised
// controller is handed a LocalState — x_i and nothing else. LocalState can
// only be made by GlobalStateView::local(i), and it has no way to reach
// another subsystem: reading x_j in the law of subsystem i does not compile.
// Both are templated on the scalar S (double for the controller, autodiff
// for the Jacobian of the closed loop, intervals later), so that the stiff
// solver's Jacobian goes through the same "sees only x_i" path.
#pragma once

#include <concepts>
#include <cstddef>

#include "smc/core/types.hpp"

namespace smc {

template <int NX, class S>
class GlobalStateView;

/// What the controller of subsystem i may see: its own state x_i.
template <int NX, class S = double>
class LocalState {
 public:
  using Scalar = S;
  const Vec<S, NX>& x() const { return x_; }
  const S& operator()(int k) const { return x_(k); }
  int index() const { return i_; }  // which subsystem this is (for per-subsystem parameters)

 private:
  LocalState(const S* p, int i) : x_(Eigen::Map<const Vec<S, NX>>(p)), i_(i) {}
  friend class GlobalStateView<NX, S>;
  Vec<S, NX> x_;
  int i_;
};

/// The stacked state (x_1, ..., x_N) of an interconnected system, for the
/// plant and the simulation — never handed to a decentralised law.
template <int NX, class S = double>
class GlobalStateView {
 public:
  GlobalStateView(const S* p, std::size_t n) : p_(p), n_(n) {}
  std::size_t size() const { return n_; }
  Eigen::Map<const Vec<S, NX>> sub(std::size_t i) const { return Eigen::Map<const Vec<S, NX>>(p_ + NX * i); }
  LocalState<NX, S> local(std::size_t i) const { return LocalState<NX, S>(p_ + NX * i, static_cast<int>(i)); }

 private:
  const S* p_;
  std::size_t n_;
};

/// An interconnected system (6.1) in design form: N subsystems, each
///   x_i' = A_i x_i + B_i (u_i + phi_i) + sum_j Xi_ij(x_j) + psi_i(t, x),
/// with x_i in R^nx, u_i in R^nu. The model says which subsystems are
/// coupled through known terms Xi_ij (Xi_ii: the subsystem's own
/// nonlinearity beyond A_i x_i), gives them templated on the scalar (for the
/// mean-value decomposition (6.19) by autodiff, and intervals later), and
/// the domain D_i of each subsystem. The uncertainties phi_i, psi_i and their
/// bounds (rho_i, mu_ij, nu_i of (6.27)) belong to the case's realisation.
/// Implemented by CstrCascade (model/cstr.hpp) and Platoon (model/vehicle.hpp).
template <class Sys>
concept InterconnectedSystem = requires(const Sys& s, int i, int j, const Vecd<Sys::nx>& x) {
  { Sys::nx } -> std::convertible_to<int>;
  { Sys::nu } -> std::convertible_to<int>;
  { s.subsystems() } -> std::convertible_to<int>;
  { s.A(i) } -> std::convertible_to<Matd<Sys::nx, Sys::nx>>;
  { s.B(i) } -> std::convertible_to<Matd<Sys::nx, Sys::nu>>;
  { s.coupled(i, j) } -> std::convertible_to<bool>;
  { s.Xi(i, j, x) } -> std::convertible_to<Vecd<Sys::nx>>;
  s.domain(i);
};

/// The polynomial degree of a system's Xi_ij in x, when it declares one
/// (`static constexpr int xi_polynomial_degree`), else -1 (not a polynomial,
/// or not declared). The certifier encloses the mean-value matrix (6.19)
/// exactly for a polynomial of low degree (design/decentralised_checks.hpp).
template <class Sys>
constexpr int xi_polynomial_degree() {
  if constexpr (requires { Sys::xi_polynomial_degree; })
    return Sys::xi_polynomial_degree;
  else
    return -1;
}

}  // namespace smc
