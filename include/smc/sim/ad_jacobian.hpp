// The Jacobian of a closed loop, for the stiff solver (Rosenbrock4), owned by
// sim/ so that no case writes its own: d f/dx by forward autodiff of the
// loop's scalar-templated right-hand side
//   template <class S> void closed_loop(double t, const S* x, S* dx) const;
// in chunks of kJacobianChunk columns (AD<8>: fixed-size derivative vectors,
// so a 3000-state platoon costs n/8 evaluations instead of one evaluation
// with 3000-long heap-allocated derivatives), and d f/dt by central
// differences of the double right-hand side (the loop is smooth in t).
// Forward AD evaluates the same operations as the double path, so this is
// the exact derivative of what is integrated, not of a re-typed copy.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "smc/core/autodiff.hpp"

namespace smc::sim {

inline constexpr int kJacobianChunk = 8;

/// A loop whose closed-loop right-hand side is templated on the scalar.
template <class L>
concept ScalarGenericLoop = requires(const L& l, double t, const AD<kJacobianChunk>* x, AD<kJacobianChunk>* dx) {
  l.template closed_loop<AD<kJacobianChunk>>(t, x, dx);
};

/// J (row-major n x n) = d f/dx and dfdt = d f/dt at (t, s). Allocates its
/// AD work vectors: it runs once per Rosenbrock step, never in a controller
/// step.
template <class Loop>
  requires ScalarGenericLoop<Loop>
void ad_jacobian(const Loop& loop, double t, const typename Loop::State& s, double* J, double* dfdt) {
  using A = AD<kJacobianChunk>;
  const std::size_t n = s.size();
  std::vector<A> xa(n), dxa(n);
  for (std::size_t c0 = 0; c0 < n; c0 += kJacobianChunk) {
    const std::size_t m = std::min<std::size_t>(kJacobianChunk, n - c0);
    for (std::size_t k = 0; k < n; ++k) xa[k] = A(s[k], A::DerType::Zero());
    for (std::size_t j = 0; j < m; ++j) xa[c0 + j].derivatives()(static_cast<Eigen::Index>(j)) = 1.0;
    loop.template closed_loop<A>(t, xa.data(), dxa.data());
    for (std::size_t r = 0; r < n; ++r)
      for (std::size_t j = 0; j < m; ++j) J[r * n + c0 + j] = dxa[r].derivatives()(static_cast<Eigen::Index>(j));
  }
  const double h = 1e-7 * std::max(1.0, std::abs(t));
  typename Loop::State fp = s, fm = s;
  loop.derivative(t + h, s, fp);
  loop.derivative(t - h, s, fm);
  for (std::size_t r = 0; r < n; ++r) dfdt[r] = (fp[r] - fm[r]) / (2 * h);
}

/// The same for a banded d f/dx, lower bandwidth ml and upper mu (J(r, c) = 0
/// unless r - ml <= c <= r + mu): the columns of one colour c mod (ml + mu + 1)
/// touch disjoint rows, so they are seeded together and one AD evaluation per
/// kJacobianChunk colours gives them all (Curtis, Powell and Reid's grouping):
/// the cost does not grow with n. J goes to band[r * w + (c - r + ml)],
/// w = ml + mu + 1 (entries outside the matrix are 0).
template <class Loop>
  requires ScalarGenericLoop<Loop>
void ad_jacobian_banded(const Loop& loop, double t, const typename Loop::State& s, std::size_t ml, std::size_t mu,
                        double* band, double* dfdt) {
  using A = AD<kJacobianChunk>;
  const std::size_t n = s.size(), w = ml + mu + 1, colours = std::min(w, n);
  std::vector<A> xa(n), dxa(n);
  std::fill(band, band + n * w, 0.0);
  for (std::size_t c0 = 0; c0 < colours; c0 += kJacobianChunk) {
    const std::size_t m = std::min<std::size_t>(kJacobianChunk, colours - c0);
    for (std::size_t k = 0; k < n; ++k) {
      xa[k] = A(s[k], A::DerType::Zero());
      const std::size_t colour = k % colours;
      if (colour >= c0 && colour < c0 + m) xa[k].derivatives()(static_cast<Eigen::Index>(colour - c0)) = 1.0;
    }
    loop.template closed_loop<A>(t, xa.data(), dxa.data());
    for (std::size_t r = 0; r < n; ++r) {
      const std::size_t lo = r >= ml ? r - ml : 0, hi = std::min(n - 1, r + mu);
      for (std::size_t c = lo; c <= hi; ++c) {
        const std::size_t colour = c % colours;
        if (colour >= c0 && colour < c0 + m)
          band[r * w + (c + ml - r)] = dxa[r].derivatives()(static_cast<Eigen::Index>(colour - c0));
      }
    }
  }
  const double h = 1e-7 * std::max(1.0, std::abs(t));
  typename Loop::State fp = s, fm = s;
  loop.derivative(t + h, s, fp);
  loop.derivative(t - h, s, fm);
  for (std::size_t r = 0; r < n; ++r) dfdt[r] = (fp[r] - fm[r]) / (2 * h);
}

}  // namespace smc::sim
