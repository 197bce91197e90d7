// Existence of the classical regular form (section 3.2.4): the regular form
// exists (locally) iff the distribution spanned by the columns g_1..g_m of
// G(x) is nonsingular and involutive (Frobenius). Involutive: every Lie
// bracket [g_i, g_j] = (d g_j/dx) g_i - (d g_i/dx) g_j lies in span{g_1..g_m}.
// Measured at a point by the (m+1)-th singular value of [G, brackets],
// relative to the largest: 0 when involutive.
#pragma once

#include <Eigen/SVD>

#include "smc/core/autodiff.hpp"
#include "smc/core/types.hpp"

namespace smc::design {

template <int NX, int NU>
struct InvolutivityAtPoint {
  static constexpr int NB = NU * (NU - 1) / 2;
  Mat<double, NX, NB> brackets;
  double rank_gap = 0.0;   // sigma_{m+1}/sigma_1 of [G, brackets]; 0 = involutive
  double g_rank_min = 0.0; // sigma_m/sigma_1 of G: > 0 = nonsingular distribution
};

/// Lie brackets of the input vector fields of `model` at (t, x), by autodiff.
template <class Model>
InvolutivityAtPoint<Model::nx, Model::nu> involutivity(const Model& model, double t,
                                                       const Vecd<Model::nx>& x) {
  constexpr int NX = Model::nx, NU = Model::nu;
  InvolutivityAtPoint<NX, NU> r;
  const Matd<NX, NU> G = model.G(t, x);
  // Jacobians of every column
  Matd<NX, NX> Dg[NU];
  for (int j = 0; j < NU; ++j)
    Dg[j] = jacobian<NX>(
        [&](const auto& xa) {
          using T = typename std::remove_cvref_t<decltype(xa)>::Scalar;
          return Vec<T, NX>(model.G(t, xa).col(j));
        },
        x);
  int b = 0;
  for (int i = 0; i < NU; ++i)
    for (int j = i + 1; j < NU; ++j) r.brackets.col(b++) = Dg[j] * G.col(i) - Dg[i] * G.col(j);
  constexpr int NC = NU + InvolutivityAtPoint<NX, NU>::NB;
  Matd<NX, NC> A;
  A << G, r.brackets;
  Eigen::JacobiSVD<Matd<NX, NC>> svd(A);
  const auto s = svd.singularValues();
  r.rank_gap = (NU < s.size() && s(0) > 0) ? s(NU) / s(0) : 0.0;
  Eigen::JacobiSVD<Matd<NX, NU>> svg(G);
  const auto sg = svg.singularValues();
  r.g_rank_min = sg(0) > 0 ? sg(NU - 1) / sg(0) : 0.0;
  return r;
}

}  // namespace smc::design
