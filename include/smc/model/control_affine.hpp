// The control-affine system (5.1):
//   x' = F(t,x) + G(t,x) (u + Phi(t,x)) + Psi(t,x)
// F and G are the known nominal model, written once and templated on the
// scalar (double, AD<N>, later intervals). Phi (matched) and Psi (mismatched)
// are *realisations* of the uncertainty, plugged into the plant by a
// simulation; their bounds ||Psi|| <= delta, ||Phi|| <= mu (5.2)-(5.3) belong
// to the design model (Assumption 5.1).
#pragma once

#include <concepts>

#include "smc/core/autodiff.hpp"
#include "smc/core/types.hpp"

namespace smc {

/// A nominal control-affine model: sizes and scalar-templated F, G.
template <class S>
concept ControlAffineModel = requires(const S& s, double t, const Vecd<S::nx>& x,
                                      const Vec<AD<S::nx>, S::nx>& xa) {
  { S::nx } -> std::convertible_to<int>;
  { S::nu } -> std::convertible_to<int>;
  { s.F(t, x) } -> std::convertible_to<Vecd<S::nx>>;
  { s.G(t, x) } -> std::convertible_to<Matd<S::nx, S::nu>>;
  s.F(t, xa);
  s.G(t, xa);
};

/// No uncertainty: the realisation used by nominal runs.
struct NoUncertainty {
  template <int N>
  Vecd<N> operator()(double, const Vecd<N>&) const {
    return Vecd<N>::Zero();
  }
};

/// Uncertainty bounds of Assumption 5.1, as part of the design model.
/// `Delta` and `Mu` are callables (t, x) -> double >= 0.
template <class Delta, class Mu>
struct UncertaintyBounds {
  Delta delta;  // ||Psi(t,x)|| <= delta(t,x)   (5.2)
  Mu mu;        // ||Phi(t,x)|| <= mu(t,x)      (5.3)
};

/// Plant dynamics (5.1) with realisations of Phi (R^nu) and Psi (R^nx).
template <ControlAffineModel Model, class PhiReal = NoUncertainty, class PsiReal = NoUncertainty>
struct ControlAffinePlant {
  static constexpr int nx = Model::nx;
  static constexpr int nu = Model::nu;
  Model model;
  PhiReal phi{};
  PsiReal psi{};

  Vecd<nx> operator()(double t, const Vecd<nx>& x, const Vecd<nu>& u) const {
    Vecd<nu> um = u;
    if constexpr (!std::is_same_v<PhiReal, NoUncertainty>) um += phi(t, x);
    Vecd<nx> dx = model.F(t, x) + model.G(t, x) * um;  // (5.1)
    if constexpr (!std::is_same_v<PsiReal, NoUncertainty>) dx += psi(t, x);
    return dx;
  }
  /// (5.1) on raw arrays and any scalar the model and realisations accept:
  /// the plant part of sim::FeedbackLoop (the double path computes exactly
  /// what operator() computes).
  template <class S>
  void derivative(double t, const S* x, const S* u, S* dx) const {
    const Vec<S, nx> xv = Eigen::Map<const Vec<S, nx>>(x);
    Vec<S, nu> um = Eigen::Map<const Vec<S, nu>>(u);
    if constexpr (!std::is_same_v<PhiReal, NoUncertainty>) um += phi(t, xv);
    Vec<S, nx> d = model.F(t, xv) + model.G(t, xv) * um;  // (5.1)
    if constexpr (!std::is_same_v<PsiReal, NoUncertainty>) d += psi(t, xv);
    for (int k = 0; k < nx; ++k) dx[k] = d(k);
  }
};

}  // namespace smc
