// Conditions of chapter 6 for decentralised SMC, as functions of the model
// (A_i, B_i, the known interconnections Gamma^s_ij, the bounds) and of the
// region searched (design/search_box.hpp). A case's `smc verify` declares
// which apply; the arithmetic is here, once.
//   controllability_condition  (A_i, B_i) controllable and rank B_i = m_i (Assumption 6.1)
//   sliding_lyapunov           A_i1^T P_i + P_i A_i1 = -Q_i, P_i > 0 (6.15)
//   mean_value_jacobian        the decomposition (6.19) Gamma^s(z) - Gamma^s(0) = Gamma~^s(z) z,
//                              Gamma~^s(z) = int_0^1 dGamma^s/dz(s z) ds (exact; 5-point
//                              Gauss-Legendre on the autodiff Jacobian; cf. Remark 6.2)
//   interconnection_matrix     M of Theorem 6.1 (6.25) at one point z^a
//   symmetric_margin           lambda_min((M + M^T)/2): M^T + M > 0 where it is > 0
//   interconnection_check      Theorem 6.1's margin over a box of z^a = (z_1^a, ..., z_N^a);
//                              with (sys, T, ...): the same for an InterconnectedSystem (6.1),
//                              every Gamma~_ij computed from the model's known Xi_ij on the surface
//   interconnection_condition  Theorem 6.1 declared once (sampled and certified)
//   reaching_dominance_check   Theorem 6.2's (6.29): sum_i zeta_i(z_i) - sum_i nu_i(z) over a box of z
//   reaching_dominance_condition  the same, declared once
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <fmt/format.h>

#include "smc/core/autodiff.hpp"
#include "smc/core/interval.hpp"
#include "smc/core/interval_ad.hpp"
#include "smc/core/norms.hpp"
#include "smc/core/types.hpp"
#include "smc/design/certify.hpp"
#include "smc/design/condition.hpp"
#include "smc/design/domain_check.hpp"
#include "smc/design/linear.hpp"
#include "smc/model/interconnected.hpp"

namespace smc::design {

/// Gamma~(z) with Gamma(z) - Gamma(0) = Gamma~(z) z; `f` templated on the scalar, R^N -> R^M.
template <int N, class F>
auto mean_value_jacobian(F&& f, const Vecd<N>& z) {
  static const double xg[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831, 0.9061798459386640};
  static const double wg[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                               0.2369268850561891};
  using J = decltype(jacobian<N>(f, z));
  J acc = J::Zero();
  for (int k = 0; k < 5; ++k) {
    const double s = 0.5 * (xg[k] + 1.0);
    acc += 0.5 * wg[k] * jacobian<N>(f, Vecd<N>(s * z));
  }
  return acc;
}

/// Theorem 6.1 holds at a point when M^T + M > 0: the margin is lambda_min((M + M^T)/2).
inline double symmetric_margin(const Eigen::MatrixXd& M) {
  const Eigen::MatrixXd S = 0.5 * (M + M.transpose());
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(S, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
}

/// Assumption 6.1 for one subsystem: the verdict, with the margin
/// sigma_min / sigma_max of ctrb(A_i, B_i) (0 when not controllable).
inline Condition controllability_condition(std::string id, std::string equation, const MatrixXd& A, const MatrixXd& B) {
  Condition c;
  c.id = std::move(id);
  c.equation = std::move(equation);
  c.statement = fmt::format("(A_i, B_i) controllable and rank B_i = m_i = {}", B.cols());
  const bool full_rank = rank(B) == B.cols();
  c.verdict = is_controllable(A, B) && full_rank ? Verdict::Holds : Verdict::Fails;
  Eigen::JacobiSVD<MatrixXd> svd(ctrb(A, B));
  const auto& sv = svd.singularValues();
  c.margin = sv(sv.size() - 1) / sv(0);
  c.margin_meaning = "sigma_min / sigma_max of ctrb(A_i, B_i)";
  return c;
}

/// The solution of (6.15) for one subsystem, with what Theorem 6.1 needs of it.
struct SlidingLyapunov {
  MatrixXd A, P, Q;  // A = A_i1
  double residual = 0.0;      // ||A^T P + P A + Q|| / ||Q||
  double lambda_min_P = 0.0;  // P > 0 iff > 0
  double lambda_min_Q = 0.0;  // enters M of (6.25)
  double norm_P = 0.0;        // ||P_i||, enters M of (6.25)
  bool holds() const { return lambda_min_P > 0.0 && residual < 1e-10; }
};

inline SlidingLyapunov sliding_lyapunov(const MatrixXd& A1, const MatrixXd& Q) {
  SlidingLyapunov r;
  r.A = A1;
  r.Q = Q;
  r.P = lyap(A1, Q);
  r.residual = (A1.transpose() * r.P + r.P * A1 + Q).norm() / Q.norm();
  r.lambda_min_P = Eigen::SelfAdjointEigenSolver<MatrixXd>(r.P, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
  r.lambda_min_Q = Eigen::SelfAdjointEigenSolver<MatrixXd>(Q, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
  r.norm_P = Eigen::JacobiSVD<MatrixXd>(r.P).singularValues()(0);
  return r;
}

/// The condition record of (6.15) for one subsystem.
inline Condition sliding_lyapunov_condition(std::string id, const SlidingLyapunov& l) {
  Condition c;
  c.id = std::move(id);
  c.equation = "(6.15)";
  c.statement = l.Q.isApprox(l.Q(0, 0) * MatrixXd::Identity(l.Q.rows(), l.Q.cols()))
                    ? fmt::format("A_i1^T P_i + P_i A_i1 = -Q_i, Q_i = {} I, P_i > 0", l.Q(0, 0))
                    : std::string("A_i1^T P_i + P_i A_i1 = -Q_i, P_i > 0");
  c.verdict = l.holds() ? Verdict::Holds : Verdict::Fails;
  c.margin = l.lambda_min_P;
  std::string p = "[";
  for (Eigen::Index r = 0; r < l.P.rows(); ++r) {
    p += r ? ", [" : "[";
    for (Eigen::Index k = 0; k < l.P.cols(); ++k) p += fmt::format("{}{:.6g}", k ? ", " : "", l.P(r, k));
    p += "]";
  }
  p += "]";
  c.margin_meaning = fmt::format("lambda_min(P_i); P_i = {}, relative residual {:.2g}", p, l.residual);
  return c;
}

/// M of Theorem 6.1 (6.25) at z^a = (z_1^a, ..., z_N^a), z_i^a in R^NA:
///   m_ii = lambda_min(Q_i) - varsigma_ii - 2 ||P_i|| gamma_ii,
///   m_ij = -varsigma_ij - 2 ||P_i|| gamma_ij,
///   varsigma_ij = ||P_i Gamma~_ij + Gamma~_ij^T P_i|| (the known interconnections, (6.19)),
/// with gamma_ij the coefficient of ||z_j^a|| in the bound of the mismatched
/// uncertainty delta_i^a (Lemma 6.1). The thesis prints one gamma_i(t, z^a)
/// for every j; a j-dependent gamma_ij is the same proof with a finer bound.
/// `gamma_tilde(i, j, za)` -> Matd<NA, NA> (zero where x_j does not enter
/// subsystem i); `gamma(za)` -> the N x N matrix of the gamma_ij.
template <int NA, int NZ, class GammaTilde, class Gamma>
Eigen::MatrixXd interconnection_matrix(const std::vector<SlidingLyapunov>& lyap, const Vecd<NZ>& za, GammaTilde&& gamma_tilde,
                                 Gamma&& gamma) {
  static_assert(NZ % NA == 0, "z^a stacks N subsystems of NA coordinates");
  constexpr int N = NZ / NA;
  const Eigen::MatrixXd g = gamma(za);
  Eigen::MatrixXd M(N, N);
  for (int i = 0; i < N; ++i) {
    const SlidingLyapunov& l = lyap[static_cast<std::size_t>(i)];
    const Matd<NA, NA> P = l.P;
    for (int j = 0; j < N; ++j) {
      const Matd<NA, NA> G = gamma_tilde(i, j, za);
      const double varsigma = G.isZero(0.0) ? 0.0 : spectral_norm<NA, NA>(Matd<NA, NA>(P * G + G.transpose() * P));
      M(i, j) = -varsigma - 2.0 * l.norm_P * g(i, j);
    }
    M(i, i) += l.lambda_min_Q;
  }
  return M;
}

/// Theorem 6.1's margin over a box of z^a (on the sliding surface z^b = 0).
template <int NA, int NZ, class GammaTilde, class Gamma>
CheckResult<NZ> interconnection_check(const std::vector<SlidingLyapunov>& lyap, const Box<NZ>& box, GammaTilde&& gamma_tilde,
                                Gamma&& gamma, SamplingOptions opt) {
  if (static_cast<int>(lyap.size()) * NA != NZ)
    throw DesignError(fmt::format("interconnection_check: {} Lyapunov solutions for a z^a of {} coordinates in blocks of {}",
                                  lyap.size(), NZ, NA));
  opt.accept = 1e-9;  // M^T + M > 0 strictly (with a tolerance of rounding)
  opt.reject = 0.0;
  return check_over_box<NZ>(
      [&](const Vecd<NZ>& za) { return symmetric_margin(interconnection_matrix<NA, NZ>(lyap, za, gamma_tilde, gamma)); }, box,
      opt);
}

/// Theorem 6.1 for an interconnected system (6.1) (model/interconnected.hpp)
/// with sliding coordinates z_i = T_i x_i (6.6): the known interconnections on
/// the surface, Gamma^s_ij(z_j^a) = [T_i Xi_ij(T_j^{-1} (z_j^a, 0))]^a, are
/// taken from the model and decomposed by (6.19) (mean_value_jacobian) for
/// every coupled pair; `gamma(za)` gives the gamma_ij of the mismatched bounds.
template <InterconnectedSystem Sys, int NZ, class Gamma>
CheckResult<NZ> interconnection_check(const Sys& sys, const std::vector<Matd<Sys::nx, Sys::nx>>& T,
                                const std::vector<SlidingLyapunov>& lyap, const Box<NZ>& box, Gamma&& gamma,
                                SamplingOptions opt) {
  constexpr int NX = Sys::nx, NA = Sys::nx - Sys::nu;
  if (static_cast<int>(T.size()) != sys.subsystems() || NZ != NA * sys.subsystems())
    throw DesignError(fmt::format("interconnection_check: {} subsystems, {} transformations T_i, z^a of {} coordinates",
                                  sys.subsystems(), T.size(), NZ));
  std::vector<Matd<NX, NX>> Tinv;
  for (const auto& Ti : T) Tinv.push_back(Ti.inverse());
  const auto gamma_tilde = [&](int i, int j, const Vecd<NZ>& za) -> Matd<NA, NA> {
    if (!sys.coupled(i, j)) return Matd<NA, NA>::Zero();
    const auto on_surface = [&, i, j](const auto& zja) {
      using S = typename std::remove_cvref_t<decltype(zja)>::Scalar;
      Vec<S, NX> z = Vec<S, NX>::Zero();
      z.template head<NA>() = zja;
      const Vec<S, NX> x = Tinv[static_cast<std::size_t>(j)].template cast<S>() * z;
      return Vec<S, NA>((T[static_cast<std::size_t>(i)].template cast<S>() * sys.Xi(i, j, x)).template head<NA>());
    };
    return mean_value_jacobian<NA>(on_surface, Vecd<NA>(za.template segment<NA>(NA * j)));  // (6.19)
  };
  return interconnection_check<NA, NZ>(lyap, box, gamma_tilde, gamma, opt);
}

/// Theorem 6.2's (6.29) over a box of z = (z_1, ..., z_N), z_i in R^NX:
/// sum_i zeta_i(z_i) - sum_i nu_i(z) > 0, with `laws[i].zeta(t, z_i)` the
/// reachability functions of (6.28) and `nu(z)` the sum of the coupling parts.
template <int NX, int NZ, class Laws, class Nu>
CheckResult<NZ> reaching_dominance_check(const Laws& laws, Nu&& nu, const Box<NZ>& box, SamplingOptions opt) {
  static_assert(NZ % NX == 0, "z stacks N subsystems of NX coordinates");
  opt.accept = 1e-9;
  opt.reject = 0.0;
  return check_over_box<NZ>(
      [&](const Vecd<NZ>& z) {
        double zeta = 0.0;
        for (int i = 0; i < NZ / NX; ++i)
          zeta += laws[static_cast<std::size_t>(i)].zeta(0.0, Vecd<NX>(z.template segment<NX>(NX * i)));
        return zeta - nu(z);
      },
      box, opt);
}

// ---- the same conditions declared once, on any scalar (design/certify.hpp) ----

/// ||A||_2 of a small matrix on double (core/norms.hpp) or Interval (core/interval.hpp).
template <class S, int R, int C>
S matrix_norm(const Mat<S, R, C>& A) {
  if constexpr (std::is_same_v<S, double>)
    return spectral_norm<R, C>(A);
  else
    return spectral_norm(A);
}

/// Gamma~(z) of (6.19), Gamma(z) - Gamma(0) = Gamma~(z) z, Gamma~(z) = int_0^1
/// dGamma/dz(s z) ds: by 5-point Gauss-Legendre in double (mean_value_jacobian),
/// and on intervals enclosed by the Jacobian over the box hull(0, z) (the
/// integrand's values all lie in it), by autodiff on Interval.
/// `degree`: the polynomial degree of f when known (else -1). For degree <= 4
/// the integrand J(s z) is a polynomial of degree <= 3 in s and Simpson's rule
/// (nodes 0, 1/2, 1; weights 1/6, 4/6, 1/6 enclosed) is exact: the enclosure
/// is as tight as the Jacobian's. Otherwise 8 pieces [s_k, s_k+1] z, each
/// enclosed by the Jacobian over it.
template <int N, int Degree = -1, class F, class S>
Mat<S, std::remove_cvref_t<decltype(std::declval<F>()(std::declval<Vecd<N>>()))>::RowsAtCompileTime, N> mean_value_matrix(
    F&& f, const Vec<S, N>& z) {
  if constexpr (std::is_same_v<S, double>) {
    return mean_value_jacobian<N>(f, z);
  } else if constexpr (Degree >= 0 && Degree <= 4) {
    using J = decltype(jacobian<N>(f, Vec<Interval, N>()));
    const Interval sixth = Interval(1.0) / Interval(6.0);
    const Vec<Interval, N> half = z * Interval(0.5);
    const J j0 = jacobian<N>(f, Vec<Interval, N>(Vec<Interval, N>::Zero()));
    const J jm = jacobian<N>(f, half);
    const J j1 = jacobian<N>(f, z);
    return J((j0 + jm * Interval(4.0) + j1) * sixth);
  } else {
    // int_0^1 J(s z) ds = sum_k int_{s_k}^{s_k+1} J(s z) ds, each piece in
    // (1/K) J([s_k, s_k+1] z): K pieces make the enclosure about K times
    // tighter than J(hull(0, z)), tight enough to refute at a point
    constexpr int K = 8;
    using J = decltype(jacobian<N>(f, Vec<Interval, N>()));
    J acc = J::Zero();
    for (int k = 0; k < K; ++k) {
      const Interval s(static_cast<double>(k) / K, static_cast<double>(k + 1) / K);  // exact: K is a power of 2
      Vec<Interval, N> h;
      for (int d = 0; d < N; ++d) h(d) = s * z(d);
      acc += jacobian<N>(f, h);
    }
    return J(acc * Interval(1.0 / K));
  }
}

/// Theorem 6.1 (6.25) for an interconnected system (6.1) with z_i = T_i x_i,
/// declared once: M(z^a) on double (the sampled search) and on Interval (the
/// certifier). `gamma` is generic, (const Vec<S, NZ>& za) -> Mat<S, N, N>,
/// the gamma_ij of the mismatched bounds (Lemma 6.1). The P_i, ||P_i|| and
/// lambda_min(Q_i) are those of `lyap` (the floating-point solutions of
/// (6.15), residuals reported by the (6.15) conditions): the proof is of M
/// built with them.
template <InterconnectedSystem Sys, int NZ, class Gamma>
ConditionSpec interconnection_condition(ConditionInfo info, DomainBox domain, const Sys& sys,
                                  const std::vector<Matd<Sys::nx, Sys::nx>>& T, const std::vector<SlidingLyapunov>& lyap,
                                  Gamma gamma) {
  constexpr int NX = Sys::nx, NA = Sys::nx - Sys::nu, N = NZ / NA;
  static_assert(NZ % NA == 0, "z^a stacks N subsystems of NA coordinates");
  if (sys.subsystems() != N || static_cast<int>(T.size()) != N || static_cast<int>(lyap.size()) != N ||
      domain.dims() != NZ)
    throw DesignError(fmt::format("interconnection_condition: {} subsystems, {} T_i, {} Lyapunov solutions, a domain of {} "
                                  "coordinates; z^a has {}",
                                  sys.subsystems(), T.size(), lyap.size(), domain.dims(), NZ));
  std::vector<Matd<NX, NX>> Tinv;
  for (const auto& Ti : T) Tinv.push_back(Ti.inverse());
  std::vector<Matd<NA, NA>> P;
  std::vector<double> normP, lminQ;
  // On intervals, M is built with the P_i as computed and the Q'_i that they
  // solve exactly, Q'_i = -(A_i1^T P_i + P_i A_i1) (enclosed), so that the
  // proof does not lean on the floating-point solution's residual: lambda_min(Q'_i)
  // from below and ||P_i|| from above, both in intervals.
  std::vector<Interval> lminQ_i, normP_i;
  for (const auto& l : lyap) {
    P.push_back(l.P);
    normP.push_back(l.norm_P);
    lminQ.push_back(l.lambda_min_Q);
    IMat Qp(NA, NA);
    for (int r = 0; r < NA; ++r)
      for (int c = 0; c < NA; ++c) {
        Interval acc = 0.0;
        for (int k = 0; k < NA; ++k) acc += Interval(l.A(k, r)) * Interval(l.P(k, c)) + Interval(l.P(r, k)) * Interval(l.A(k, c));
        Qp(r, c) = -acc;
      }
    lminQ_i.push_back(Interval(lambda_min_enclosure(Qp).lo));
    Mat<Interval, NA, NA> Pi;
    for (int r = 0; r < NA; ++r)
      for (int c = 0; c < NA; ++c) Pi(r, c) = l.P(r, c);
    normP_i.push_back(Interval(spectral_norm(Pi).hi));
  }
  auto M = [sys, T, Tinv, P, normP, lminQ, lminQ_i, normP_i, gamma](const auto& za) {
    using S = typename std::remove_cvref_t<decltype(za)>::Scalar;
    const auto norm_P = [&](int i) -> S {
      if constexpr (std::is_same_v<S, double>)
        return normP[static_cast<std::size_t>(i)];
      else
        return normP_i[static_cast<std::size_t>(i)];
    };
    const auto lambda_Q = [&](int i) -> S {
      if constexpr (std::is_same_v<S, double>)
        return lminQ[static_cast<std::size_t>(i)];
      else
        return lminQ_i[static_cast<std::size_t>(i)];
    };
    const Mat<S, N, N> g = gamma(za);
    Mat<S, N, N> m;
    for (int i = 0; i < N; ++i) {
      for (int j = 0; j < N; ++j) {
        S varsigma = S(0.0);
        if (sys.coupled(i, j)) {
          const auto on_surface = [&, i, j](const auto& zja) {  // Gamma^s_ij(z_j^a) = [T_i Xi_ij(T_j^{-1} (z_j^a, 0))]^a
            using A = typename std::remove_cvref_t<decltype(zja)>::Scalar;
            Vec<A, NX> z = Vec<A, NX>::Zero();
            z.template head<NA>() = zja;
            const Vec<A, NX> x = Tinv[static_cast<std::size_t>(j)].template cast<A>() * z;
            return Vec<A, NA>((T[static_cast<std::size_t>(i)].template cast<A>() * sys.Xi(i, j, x)).template head<NA>());
          };
          const Mat<S, NA, NA> G = mean_value_matrix<NA, xi_polynomial_degree<Sys>()>(
              on_surface, Vec<S, NA>(za.template segment<NA>(NA * j)));
          const Mat<S, NA, NA> Pi = P[static_cast<std::size_t>(i)].template cast<S>();
          varsigma = matrix_norm<S, NA, NA>(Mat<S, NA, NA>(Pi * G + G.transpose() * Pi));
        }
        m(i, j) = -varsigma - 2.0 * norm_P(i) * g(i, j);
      }
      m(i, i) += lambda_Q(i);
    }
    return m;
  };
  return positive_definite<NZ>(std::move(info), std::move(domain), M);
}

/// Theorem 6.2's (6.29), declared once: sum_i zeta_i(z_i) - nu(z) > 0, with
/// `laws[i].zeta(t, z_i)` and `nu(z)` generic in the scalar.
template <int NX, int NZ, class Laws, class Nu>
ConditionSpec reaching_dominance_condition(ConditionInfo info, DomainBox domain, const Laws& laws, Nu nu) {
  static_assert(NZ % NX == 0, "z stacks N subsystems of NX coordinates");
  std::vector<std::remove_cvref_t<decltype(laws[0].zeta)>> zeta;
  for (const auto& l : laws) zeta.push_back(l.zeta);
  return inequality<NZ>(std::move(info), std::move(domain), [zeta, nu](const auto& z) {
    using S = typename std::remove_cvref_t<decltype(z)>::Scalar;
    S sum = S(0.0);
    for (int i = 0; i < NZ / NX; ++i)
      sum += zeta[static_cast<std::size_t>(i)](0.0, Vec<S, NX>(z.template segment<NX>(NX * i)));
    return S(sum - nu(z));
  });
}

}  // namespace smc::design
