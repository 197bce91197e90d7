// The conditions of chapter 5.
// Declared once (design/certify.hpp: sampled and certified from the same code):
//   regular_form_spec                   Definition 5.1 (5.11) on a surface known in closed form
//   input_gain_nonsingular_spec         Assumption 5.2 (5.12) for a time-invariant G
//   reaching_weight_positive_spec       Theorem 5.1 (5.25): w > 0
//   reaching_weight_nondecreasing_spec  Theorem 5.1 (5.25): w nondecreasing
//   gain_dominates_slope (certify.hpp)  Lemma 5.1 (5.18); involutivity_condition (involutivity.hpp)
// Sampled only, for systems these do not cover (a time-varying G, a surface
// only Newton finds): check_on_surface, check_regular_form, check_input_gain_nonsingular.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "smc/core/autodiff.hpp"
#include "smc/core/norms.hpp"
#include "smc/core/interval_ad.hpp"
#include "smc/design/certify.hpp"
#include "smc/design/condition.hpp"
#include "smc/design/domain_check.hpp"
#include "smc/design/involutivity.hpp"
#include "smc/design/surface.hpp"

namespace smc::design {

/// A margin evaluated on the sliding surface S: for (t, x1) in the box,
/// x2 = g(x1) solves sigma(x1, x2) = 0 by Newton (Lemma 5.1's g), and
/// `margin(t, x)` is evaluated at x = (x1, g(x1)); a failed solve is not finite.
template <int NX, int NU, class Sigma, class Margin>
CheckResult<1 + NX - NU> check_on_surface(const Sigma& sigma, const Box<1 + NX - NU>& box,
                                          const Margin& margin, const SamplingOptions& opt) {
  constexpr int N1 = NX - NU;
  return check_over_box<1 + N1>(
      [&](const Vecd<1 + N1>& z) {
        const Vecd<N1> x1 = z.template tail<N1>();
        const auto x2 = solve_surface<NX, NU>(sigma, x1);
        if (!x2) return std::nan("");
        Vecd<NX> x;
        x << x1, *x2;
        return static_cast<double>(margin(z(0), x));
      },
      box, opt);
}

/// Definition 5.1. `model_at(t)` gives the model at time t; the box is over
/// (t, x1). Margin: -||G1|| on S (holds when <= tol).
template <int NX, int NU, class ModelAt, class Sigma>
CheckResult<1 + NX - NU> check_regular_form(const ModelAt& model_at, const Sigma& sigma,
                                              const Box<1 + NX - NU>& box, SamplingOptions opt,
                                              double tol = 1e-10) {
  constexpr int N1 = NX - NU;
  opt.accept = -tol;
  opt.reject = -tol;
  return check_on_surface<NX, NU>(
      sigma, box,
      [&](double t, const Vecd<NX>& x) {
        const auto G = model_at(t).G(t, x);
        return -Matd<N1, NU>(G.template topRows<N1>()).norm();  // (5.11)
      },
      opt);
}

/// Assumption 5.2 over a box in (t, x): margin = smallest singular value of Gamma_G.
template <int NX, int NU, class ModelAt, class Sigma>
CheckResult<1 + NX> check_input_gain_nonsingular(const ModelAt& model_at, const Sigma& sigma,
                                         const Box<1 + NX>& box, SamplingOptions opt,
                                         double min_singular = 1e-8) {
  opt.accept = min_singular;
  opt.reject = 1e-14;
  return check_over_box<1 + NX>(
      [&](const Vecd<1 + NX>& z) {
        const double t = z(0);
        const Vecd<NX> x = z.template tail<NX>();
        const auto J = jacobian<NX>([&](const auto& xa) { return sigma(xa); }, x);
        const Matd<NU, NU> GG = J * model_at(t).G(t, x);  // (5.12)
        return smallest_singular_value<NU>(GG);
      },
      box, opt);
}

/// Assumption 5.2 declared once, for a model whose G(t, x) does not depend
/// on t (the caller says so: then a proof over x holds for every t):
/// Gamma_G(x) = (d sigma/dx) G(x) nonsingular, sigma generic in the scalar.
template <int NX, int NU, class Model, class Sigma>
ConditionSpec input_gain_nonsingular_spec(ConditionInfo info, DomainBox domain, const Model& model, const Sigma& sigma) {
  return nonsingular<NX>(std::move(info), std::move(domain), [model, sigma](const auto& x) {
    using S = typename std::remove_cvref_t<decltype(x)>::Scalar;
    const Mat<S, NU, NX> J = jacobian<NX>([&](const auto& xa) { return sigma(xa); }, x);
    return Mat<S, NU, NU>(J * model.G(0.0, x));  // (5.12)
  });
}

/// Definition 5.1 (5.11) declared once, for a time-invariant G and a surface
/// S known in closed form: x = (x1, surface(x1)) with `surface` generic in
/// the scalar. Margin -sum |G1 entries| on S (holds where it is 0).
template <int NX, int NU, class Model, class Surface>
ConditionSpec regular_form_spec(ConditionInfo info, DomainBox domain_x1, const Model& model, Surface surface) {
  constexpr int N1 = NX - NU;
  info.strict = false;
  return inequality<N1>(std::move(info), std::move(domain_x1), [model, surface](const auto& x1) {
    using S = typename std::remove_cvref_t<decltype(x1)>::Scalar;
    const Vec<S, NU> x2 = surface(x1);
    Vec<S, NX> x;
    x << x1, x2;
    const Mat<S, NX, NU> G = model.G(0.0, x);  // (5.11): G1 = the first NX - NU rows
    using std::abs;
    S m = S(0.0);
    for (int i = 0; i < N1; ++i)
      for (int j = 0; j < NU; ++j) m = m + abs(G(i, j));
    return S(-m);
  });
}

/// Theorem 5.1 (5.25): w(r) > 0 on the range of r, w generic in the scalar.
template <class W>
ConditionSpec reaching_weight_positive_spec(ConditionInfo info, DomainBox range, W w) {
  if (info.accept <= 0.0) info.accept = 1e-300;  // strictly positive
  return inequality<1>(std::move(info), std::move(range), [w](const auto& rv) {
    using S = typename std::remove_cvref_t<decltype(rv)>::Scalar;
    return S(w(rv));
  });
}

/// Theorem 5.1 asks w nondecreasing too: dw/dr >= 0 on the range, by
/// autodiff (on intervals: an enclosure of the derivative over the box).
template <class W>
ConditionSpec reaching_weight_nondecreasing_spec(ConditionInfo info, DomainBox range, W w) {
  info.strict = false;
  return inequality<1>(std::move(info), std::move(range), [w](const auto& rv) {
    using S = typename std::remove_cvref_t<decltype(rv)>::Scalar;
    const auto J = jacobian<1>(
        [&](const auto& ra) {
          using T = typename std::remove_cvref_t<decltype(ra)>::Scalar;
          return Vec<T, 1>(w(ra));
        },
        rv);
    return S(J(0, 0));
  });
}

}  // namespace smc::design
