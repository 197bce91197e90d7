// Switching laws used by every sliding mode controller.
//   sign            (3.44), element-wise, sign(0) = 0
//   unit vector     sigma/||sigma||, the nonlinear part of (3.42); 0 at sigma = 0
//   unit-vector boundary layer   sigma/(||sigma|| + eps)        (3.45)
//   element-wise boundary layer  sigma_k/(|sigma_k| + eps_k)    (3.45) per component
//   saturation      sat(sigma_k/eps_k), clipped to [-1, 1]
#pragma once

#include <cmath>
#include <concepts>
#include <type_traits>

#include "smc/core/types.hpp"

namespace smc {

enum class SwitchingKind {
  Sign,
  UnitVector,
  UnitVectorBoundaryLayer,
  ElementwiseBoundaryLayer,
  Saturation,
};

/// Scalar sign function (3.44): sign(0) = 0.
inline double sign(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }

/// A switching law chosen at run time (per scenario). `eps` holds the
/// boundary-layer widths: eps(0) for the unit-vector form, eps(k) per
/// component for the element-wise and saturation forms.
template <int M>
struct SwitchingLaw {
  SwitchingKind kind = SwitchingKind::Sign;
  Vecd<M> eps = Vecd<M>::Zero();

  /// The law on any scalar type (autodiff included): the smooth laws are
  /// differentiable; sign and unit vector use the value only.
  template <class T>
  Vec<T, M> apply(const Vec<T, M>& s) const {
    if constexpr (std::is_floating_point_v<T>) {
      return eval<T>(s);
    } else {
      using std::abs;
      using std::sqrt;
      using R = real_t<T>;
      Vec<T, M> out;
      switch (kind) {
        case SwitchingKind::ElementwiseBoundaryLayer:
          for (int k = 0; k < M; ++k) out(k) = s(k) / (abs(s(k)) + R(eps(k)));
          return out;
        case SwitchingKind::UnitVectorBoundaryLayer: {
          T n2 = T(0.0);
          for (int k = 0; k < M; ++k) n2 += s(k) * s(k);
          // At s = 0 the norm has no derivative (sqrt'(0) = inf times ds = 0 is
          // NaN in autodiff), but s/(||s|| + eps) has: I/eps, because s d||s||
          // vanishes there. So the norm is left out of the denominator at 0
          // (its value is 0 anyway): the stiff solver's Jacobian on the surface.
          const T den = value_of_scalar(n2) > 0.0 ? T(sqrt(n2) + R(eps(0))) : T(R(eps(0)));
          for (int k = 0; k < M; ++k) out(k) = s(k) / den;
          return out;
        }
        default: {
          Vecd<M> v;
          for (int k = 0; k < M; ++k) v(k) = value_of_scalar(s(k));
          const Vecd<M> w = (*this)(v);
          for (int k = 0; k < M; ++k) out(k) = T(w(k));
          return out;
        }
      }
    }
  }

  Vecd<M> operator()(const Vecd<M>& s) const { return eval<double>(s); }

  /// The law in plain floating point F (double; float in the firmware's
  /// float build, where eps is rounded to float).
  template <std::floating_point F>
  Vec<F, M> eval(const Vec<F, M>& s) const {
    using std::abs;
    Vec<F, M> out;
    switch (kind) {
      case SwitchingKind::Sign:
        for (int k = 0; k < M; ++k) out(k) = s(k) > F(0) ? F(1) : (s(k) < F(0) ? F(-1) : F(0));  // (3.44)
        break;
      case SwitchingKind::UnitVector: {
        const F n = s.norm();
        out = n > F(0) ? Vec<F, M>(s / n) : Vec<F, M>::Zero();
        break;
      }
      case SwitchingKind::UnitVectorBoundaryLayer:
        out = s / (s.norm() + F(eps(0)));
        break;
      case SwitchingKind::ElementwiseBoundaryLayer:
        for (int k = 0; k < M; ++k) out(k) = s(k) / (abs(s(k)) + F(eps(k)));
        break;
      case SwitchingKind::Saturation:
        for (int k = 0; k < M; ++k) {
          const F r = s(k) / F(eps(k));
          out(k) = r > F(1) ? F(1) : (r < F(-1) ? F(-1) : r);
        }
        break;
    }
    return out;
  }
};

}  // namespace smc
