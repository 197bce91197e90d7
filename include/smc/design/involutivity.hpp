// Existence of the classical regular form (section 3.2.4): the regular form
// exists (locally) iff the distribution spanned by the columns g_1..g_m of
// G(x) is nonsingular and involutive (Frobenius). Involutive: every Lie
// bracket [g_i, g_j] = (d g_j/dx) g_i - (d g_i/dx) g_j lies in span{g_1..g_m}.
// Measured at a point by the (m+1)-th singular value of [G, brackets],
// relative to the largest: 0 when involutive.
#pragma once

#include <Eigen/SVD>

#include "smc/core/autodiff.hpp"
#include "smc/core/interval_ad.hpp"
#include "smc/core/types.hpp"
#include "smc/design/certify.hpp"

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

/// Involutivity of span{g1, g2} for a model with 3 states and 2 inputs, as a
/// condition declared once: margin -|det [g1 g2 [g1, g2]]| (0 where the
/// bracket lies in the span; a point where |det| > 0 for certain refutes it).
template <class Model>
ConditionSpec involutivity_condition(ConditionInfo info, DomainBox domain, const Model& model, double t) {
  static_assert(Model::nx == 3 && Model::nu == 2, "involutivity_condition: 3 states, 2 inputs");
  info.strict = false;  // involutive iff the margin is >= 0, i.e. = 0
  return inequality<3>(std::move(info), std::move(domain), [model, t](const auto& x) {
    using S = typename std::remove_cvref_t<decltype(x)>::Scalar;
    const Mat<S, 3, 2> G = model.G(t, x);
    Mat<S, 3, 3> Dg[2];
    for (int j = 0; j < 2; ++j)
      Dg[j] = jacobian<3>(
          [&](const auto& xa) {
            using T = typename std::remove_cvref_t<decltype(xa)>::Scalar;
            return Vec<T, 3>(model.G(t, xa).col(j));
          },
          x);
    const Vec<S, 3> br = Dg[1] * G.col(0) - Dg[0] * G.col(1);  // [g1, g2]
    const Vec<S, 3> a = G.col(0), b = G.col(1);
    const S det = a(0) * (b(1) * br(2) - b(2) * br(1)) - a(1) * (b(0) * br(2) - b(2) * br(0)) + a(2) * (b(0) * br(1) - b(1) * br(0));
    using std::abs;
    return S(-abs(det));
  });
}

}  // namespace smc::design
