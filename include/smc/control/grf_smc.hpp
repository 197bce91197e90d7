// Sliding mode control in the generalised regular form, chapter 5.
//
// For x' = F(t,x) + G(t,x)(u + Phi) + Psi (5.1) and a sliding function
// sigma(x) (5.9), with J = d sigma/dx by autodiff:
//   Gamma_G = J G  (5.12),   Gamma_F = J F  (5.13)
//   u = -Gamma_G^{-1} ( Gamma_F + (||J|| delta + ||Gamma_G|| mu + k) sw(sigma) + diag(eta) sw(sigma) )
// This is (5.27) for a scalar eta (all entries equal) and, with delta = mu = 0
// and eta = (eta_1, ..., eta_m), the chapter-4 law (4.14), and with delta = 0,
// mu = rho_i and the gain k the interconnection terms, the decentralised
// law (7.31) of one subsystem (Gamma_G = Gamma_i of (7.9)): one machinery.
// With the unit-vector law, sigma^T sigma' <= -min(eta) ||sigma|| (5.32).
// Norms are spectral. No heap, no exceptions: a singular Gamma_G is reported.
#pragma once

#include <cmath>
#include <concepts>
#include <type_traits>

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

/// The law's parts at (t, x). S is the scalar of x: double for the
/// controller, an AD scalar for the stiff solver's Jacobian of the closed
/// loop (then sigma, J and u carry derivatives; lambda_rcond and status are
/// of the values).
template <int NX, int NU, class S = double>
struct GrfControlResult {
  Vec<S, NU> u = Vec<S, NU>::Zero();
  Vec<S, NU> sigma = Vec<S, NU>::Zero();
  Mat<S, NU, NX> J = Mat<S, NU, NX>::Zero();        // d sigma / dx
  Mat<S, NU, NU> Gamma_G = Mat<S, NU, NU>::Zero();  // (5.12); "Lambda" of (4.14)
  Vec<S, NU> Gamma_F = Vec<S, NU>::Zero();          // (5.13)
  S robust_gain = S(0.0);                           // ||J|| delta + ||Gamma_G|| mu
  double lambda_rcond = 0.0;                        // |det Gamma_G| / ||Gamma_G||_F^NU
  ControlStatus status = ControlStatus::Ok;
};

/// `Sigma`: callable templated on the scalar, Vec<T, NX> -> Vec<T, NU>.
/// `Delta`, `Mu`: the bounds (5.2)-(5.3), callables (model, t, x) -> S on the
/// scalar S of x (double here; autodiff and intervals in design/ checks): the
/// form (t, x) -> S of every bound in the toolkit (the chapter-6 ones are
/// (t, z_i) -> S, model/cstr.hpp, model/vehicle.hpp), with the design model
/// at t first, because (5.43)-(5.44) depend on the reference through it.
/// `Gain`: an optional reaching gain k(model, t, x) >= 0 added to the robust
/// gain, for terms not scaled by a norm (the interconnection terms of the
/// decentralised law (7.31)).
template <ControlAffineModel Model, class Sigma, class Delta = ZeroBound, class Mu = ZeroBound, class Gain = ZeroBound>
struct GrfSmc {
  static constexpr int nx = Model::nx;
  static constexpr int nu = Model::nu;
  using Result = GrfControlResult<nx, nu>;

  Sigma sigma{};
  Delta delta{};
  Mu mu{};
  Gain gain{};
  Vecd<nu> eta = Vecd<nu>::Ones();  // reaching gains
  SwitchingLaw<nu> law{};
  double singular_tol = 1e-9;       // Gamma_G treated as singular below this rcond

  /// Gamma_G, Gamma_F and sigma at (t, x), without the control. On an AD
  /// scalar S, J = d sigma/dx comes from AD over S (nested forward mode).
  template <class S>
  GrfControlResult<nx, nu, S> gammas(const Model& model, double t, const Vec<S, nx>& x) const {
    GrfControlResult<nx, nu, S> r;
    if constexpr (requires { sigma.value_and_jacobian(x); }) {
      // a sliding function that gives J = d sigma/dx itself (in closed form,
      // checked against autodiff in the tests): no derivative propagation
      const auto vj = sigma.value_and_jacobian(x);
      r.sigma = vj.value;
      r.J = vj.jacobian;
    } else {
      const auto vj = value_and_jacobian<nx>([this](const auto& xa) { return sigma(xa); }, x);
      r.sigma = vj.value;
      r.J = vj.jacobian;
    }
    r.Gamma_G = r.J * model.G(t, x);  // (5.12)
    r.Gamma_F = r.J * model.F(t, x);  // (5.13)
    // rcond in the law's precision (float in the firmware's float build);
    // ||.||_F^nu by repeated products (pow costs thousands of soft-float
    // instructions on a Cortex-M3).
    using R = real_t<S>;
    Mat<R, nu, nu> Gv;
    if constexpr (std::is_floating_point_v<S>)
      Gv = r.Gamma_G;
    else
      Gv = value_of(r.Gamma_G);
    const R det = Gv.determinant();
    const R fro = Gv.norm();
    R scale = R(1);
    for (int k = 0; k < nu; ++k) scale *= fro;
    r.lambda_rcond = scale > R(0) ? static_cast<double>(std::abs(det) / scale) : 0.0;
    if (!(r.lambda_rcond > singular_tol)) r.status = ControlStatus::SingularLambda;
    return r;
  }
  Result gammas(const Model& model, double t, const Vecd<nx>& x) const { return gammas<double>(model, t, x); }

  /// u of (5.27) at (t, x), on double or (for the Jacobian) an AD scalar.
  template <class S>
  GrfControlResult<nx, nu, S> compute(const Model& model, double t, const Vec<S, nx>& x) const {
    GrfControlResult<nx, nu, S> r = gammas<S>(model, t, x);
    if (r.status != ControlStatus::Ok) return r;
    const S d = delta(model, t, x);
    const S m = mu(model, t, x);
    r.robust_gain = (value_of(d) != 0.0 ? S(spectral_norm(r.J) * d) : S(0.0)) +
                    (value_of(m) != 0.0 ? S(spectral_norm(r.Gamma_G) * m) : S(0.0));
    if constexpr (!std::is_same_v<Gain, ZeroBound>) r.robust_gain += gain(model, t, x);  // e.g. (7.31)
    Vec<S, nu> s;
    if constexpr (std::is_floating_point_v<S>)
      s = law.template eval<S>(r.sigma);  // double, or float in the firmware's float build
    else
      s = law.apply(r.sigma);  // the same law, differentiable where it is smooth
    const Vec<S, nu> rhs = r.Gamma_F + r.robust_gain * s + eta.template cast<S>().cwiseProduct(s);
    r.u = -r.Gamma_G.inverse() * rhs;  // (5.27) / (4.14)
    bool finite;
    if constexpr (std::is_floating_point_v<S>)
      finite = r.u.allFinite();
    else
      finite = value_of(r.u).allFinite();
    if (!finite) r.status = ControlStatus::NonFinite;
    return r;
  }
  Result compute(const Model& model, double t, const Vecd<nx>& x) const { return compute<double>(model, t, x); }

  /// u = Gamma_G^{-1} (w - Gamma_F) at (t, x), with w = w_of(sigma): the known
  /// part of sigma' cancelled and sigma' = w + J Psi + Gamma_G Phi left, for a
  /// law that chooses w itself (the super-twisting algorithm,
  /// control/super_twisting.hpp). Plain floating point (double, or float in
  /// the firmware's float build); w_of runs once, after the gammas succeed.
  template <std::floating_point S, class W>
  GrfControlResult<nx, nu, S> compute_given(const Model& model, double t, const Vec<S, nx>& x, W&& w_of) const {
    GrfControlResult<nx, nu, S> r = gammas<S>(model, t, x);
    if (r.status != ControlStatus::Ok) return r;
    const Vec<S, nu> w = w_of(r.sigma);
    r.u = r.Gamma_G.inverse() * (w - r.Gamma_F);
    if (!r.u.allFinite()) r.status = ControlStatus::NonFinite;
    return r;
  }
};

/// Without uncertainty bounds: the law (4.14).
template <ControlAffineModel Model, class Sigma>
using SlidingSurfaceController = GrfSmc<Model, Sigma>;

}  // namespace smc
