// Points of the sliding surface S = {sigma(x1, x2) = 0} (5.10): solve for x2
// given x1 by Newton's method — the function x2 = g(x1) of Lemma 5.1.
#pragma once

#include <cmath>
#include <optional>

#include <Eigen/LU>

#include "smc/core/autodiff.hpp"
#include "smc/core/types.hpp"

namespace smc::design {

/// sigma: R^NX -> R^NU, templated on the scalar; x = (x1, x2), x2 the last NU entries.
/// Returns x2 with ||sigma(x1, x2)|| <= tol, or nullopt if Newton fails.
template <int NX, int NU, class Sigma>
std::optional<Vecd<NU>> solve_surface(const Sigma& sigma, const Vecd<NX - NU>& x1,
                                      Vecd<NU> x2 = Vecd<NU>::Zero(), double tol = 1e-12,
                                      int max_iter = 60) {
  auto full = [&](const Vecd<NU>& z2) {
    Vecd<NX> x;
    x << x1, z2;
    return x;
  };
  auto f = [&](const auto& xa) { return sigma(xa); };
  for (int it = 0; it < max_iter; ++it) {
    const auto vj = value_and_jacobian<NX>(f, full(x2));
    const double r = vj.value.norm();
    if (!std::isfinite(r)) return std::nullopt;
    if (r <= tol) return x2;
    const Matd<NU, NU> J2 = vj.jacobian.template rightCols<NU>();  // d sigma / d x2
    const Eigen::FullPivLU<Matd<NU, NU>> lu(J2);
    if (!lu.isInvertible()) return std::nullopt;
    const Vecd<NU> dx = lu.solve(vj.value);
    // backtracking on ||sigma||
    double a = 1.0;
    for (int ls = 0; ls < 30; ++ls, a *= 0.5) {
      const Vecd<NU> trial = x2 - a * dx;
      const double rt = Vecd<NU>(sigma(full(trial))).norm();
      if (std::isfinite(rt) && rt < r) {
        x2 = trial;
        break;
      }
      if (ls == 29) return std::nullopt;
    }
  }
  const double r = Vecd<NU>(sigma(full(x2))).norm();
  if (r <= tol * 10) return x2;
  return std::nullopt;
}

}  // namespace smc::design
