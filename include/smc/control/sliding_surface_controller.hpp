// Sliding mode control through the Jacobian of a sliding function.
//
// For x' = F(t,x) + G(t,x) u and a sliding function sigma(x) in R^m,
//   sigma' = J F + Lambda u,   J = d sigma/dx (autodiff),  Lambda = J G   (4.15)
// and the control
//   u = -Lambda^{-1} ( J F + diag(eta) sw(sigma) )                      (4.14)
// gives sigma' = -diag(eta) sw(sigma) (4.16), so sigma^T sigma' <= -min(eta) ||sigma||
// for the sign law (errata: (4.17)). This is the nominal part of (5.27) too:
// the chapter-4 law is one instance (sigma of (4.9)/(4.18) on (4.7)).
//
// No heap, no exceptions: a singular Lambda is reported in the result.
#pragma once

#include <cmath>

#include <Eigen/LU>

#include "smc/control/switching_law.hpp"
#include "smc/core/autodiff.hpp"
#include "smc/core/types.hpp"
#include "smc/model/control_affine.hpp"

namespace smc {

enum class ControlStatus { Ok, SingularLambda, NonFinite };

template <int NX, int NU>
struct SlidingControlResult {
  Vecd<NU> u = Vecd<NU>::Zero();
  Vecd<NU> sigma = Vecd<NU>::Zero();
  Matd<NU, NX> J = Matd<NU, NX>::Zero();   // d sigma / dx
  Matd<NU, NU> Lambda = Matd<NU, NU>::Zero();
  double lambda_rcond = 0.0;  // |det Lambda| / ||Lambda||_F^NU, scale-free
  ControlStatus status = ControlStatus::Ok;
};

/// `Sigma` is a callable templated on the scalar:
///   template <class T> Vec<T, NU> operator()(const Vec<T, NX>& x) const;
template <ControlAffineModel Model, class Sigma>
struct SlidingSurfaceController {
  static constexpr int nx = Model::nx;
  static constexpr int nu = Model::nu;
  using Result = SlidingControlResult<nx, nu>;

  Sigma sigma;
  Vecd<nu> eta = Vecd<nu>::Ones();     // reaching gains
  SwitchingLaw<nu> law{};
  double singular_tol = 1e-9;          // Lambda treated as singular below this rcond

  Result compute(const Model& model, double t, const Vecd<nx>& x) const {
    Result r;
    const auto vj = value_and_jacobian<nx>([this](const auto& xa) { return sigma(xa); }, x);
    r.sigma = vj.value;
    r.J = vj.jacobian;
    r.Lambda = r.J * model.G(t, x);  // (4.15)
    const double det = r.Lambda.determinant();
    const double scale = std::pow(r.Lambda.norm(), nu);
    r.lambda_rcond = scale > 0.0 ? std::abs(det) / scale : 0.0;
    if (!(r.lambda_rcond > singular_tol)) {
      r.status = ControlStatus::SingularLambda;
      return r;
    }
    const Vecd<nu> rhs = r.J * model.F(t, x) + eta.cwiseProduct(law(r.sigma));
    r.u = -r.Lambda.inverse() * rhs;  // (4.14)
    if (!r.u.allFinite()) r.status = ControlStatus::NonFinite;
    return r;
  }
};

}  // namespace smc
