// Sliding mode control in the generalised regular form, chapter 5.
//
// For x' = F(t,x) + G(t,x)(u + Phi) + Psi (5.1) and a sliding function
// sigma(x) (5.9), with J = d sigma/dx by autodiff:
//   Gamma_G = J G  (5.12),   Gamma_F = J F  (5.13)
//   u = -Gamma_G^{-1} ( Gamma_F + (||J|| delta + ||Gamma_G|| mu) sw(sigma) + diag(eta) sw(sigma) )
// This is (5.27) for a scalar eta (all entries equal) and, with delta = mu = 0
// and eta = (eta_1, ..., eta_m), the chapter-4 law (4.14): one machinery.
// With the unit-vector law, sigma^T sigma' <= -min(eta) ||sigma|| (5.32).
// Norms are spectral. No heap, no exceptions: a singular Gamma_G is reported.
#pragma once

#include <cmath>

#include <Eigen/LU>

#include "smc/control/switching_law.hpp"
#include "smc/core/autodiff.hpp"
#include "smc/core/norms.hpp"
#include "smc/core/types.hpp"
#include "smc/model/control_affine.hpp"

namespace smc {

enum class ControlStatus { Ok, SingularLambda, NonFinite };

/// A bound that is identically zero (no uncertainty assumed).
struct ZeroBound {
  template <class Model, class X>
  typename X::Scalar operator()(const Model&, double, const X&) const {
    return typename X::Scalar(0.0);
  }
};

template <int NX, int NU>
struct GrfControlResult {
  Vecd<NU> u = Vecd<NU>::Zero();
  Vecd<NU> sigma = Vecd<NU>::Zero();
  Matd<NU, NX> J = Matd<NU, NX>::Zero();          // d sigma / dx
  Matd<NU, NU> Gamma_G = Matd<NU, NU>::Zero();    // (5.12); "Lambda" of (4.14)
  Vecd<NU> Gamma_F = Vecd<NU>::Zero();            // (5.13)
  double robust_gain = 0.0;                       // ||J|| delta + ||Gamma_G|| mu
  double lambda_rcond = 0.0;                      // |det Gamma_G| / ||Gamma_G||_F^NU
  ControlStatus status = ControlStatus::Ok;
};

/// `Sigma`: callable templated on the scalar, Vec<T, NX> -> Vec<T, NU>.
/// `Delta`, `Mu`: the bounds (5.2)-(5.3), callables (model, t, x) -> S on the
/// scalar S of x (double here; autodiff and intervals in design/ checks): the
/// form (t, x) -> S of every bound in the toolkit (the chapter-6 ones are
/// (t, z_i) -> S, model/cstr.hpp, model/vehicle.hpp), with the design model
/// at t first, because (5.43)-(5.44) depend on the reference through it.
template <ControlAffineModel Model, class Sigma, class Delta = ZeroBound, class Mu = ZeroBound>
struct GrfSmc {
  static constexpr int nx = Model::nx;
  static constexpr int nu = Model::nu;
  using Result = GrfControlResult<nx, nu>;

  Sigma sigma{};
  Delta delta{};
  Mu mu{};
  Vecd<nu> eta = Vecd<nu>::Ones();  // reaching gains
  SwitchingLaw<nu> law{};
  double singular_tol = 1e-9;       // Gamma_G treated as singular below this rcond

  /// Gamma_G, Gamma_F and sigma at (t, x), without the control.
  Result gammas(const Model& model, double t, const Vecd<nx>& x) const {
    Result r;
    const auto vj = value_and_jacobian<nx>([this](const auto& xa) { return sigma(xa); }, x);
    r.sigma = vj.value;
    r.J = vj.jacobian;
    r.Gamma_G = r.J * model.G(t, x);  // (5.12)
    r.Gamma_F = r.J * model.F(t, x);  // (5.13)
    const double det = r.Gamma_G.determinant();
    const double scale = std::pow(r.Gamma_G.norm(), nu);
    r.lambda_rcond = scale > 0.0 ? std::abs(det) / scale : 0.0;
    if (!(r.lambda_rcond > singular_tol)) r.status = ControlStatus::SingularLambda;
    return r;
  }

  Result compute(const Model& model, double t, const Vecd<nx>& x) const {
    Result r = gammas(model, t, x);
    if (r.status != ControlStatus::Ok) return r;
    const double d = delta(model, t, x);
    const double m = mu(model, t, x);
    r.robust_gain = (d != 0.0 ? spectral_norm(r.J) * d : 0.0) +
                    (m != 0.0 ? spectral_norm(r.Gamma_G) * m : 0.0);
    const Vecd<nu> s = law(r.sigma);
    const Vecd<nu> rhs = r.Gamma_F + r.robust_gain * s + eta.cwiseProduct(s);
    r.u = -r.Gamma_G.inverse() * rhs;  // (5.27) / (4.14)
    if (!r.u.allFinite()) r.status = ControlStatus::NonFinite;
    return r;
  }
};

/// Without uncertainty bounds: the law (4.14).
template <ControlAffineModel Model, class Sigma>
using SlidingSurfaceController = GrfSmc<Model, Sigma>;

}  // namespace smc
