// The conditions of chapter 5, checked over a domain with check_over_box:
//   Definition 5.1 (5.11): G1(t, x) = 0 on S, at points x = (x1, g(x1)) found by Newton;
//   Lemma 5.1 (5.18): k_i >= eps + sum_j sup |d phi_i / d x2_j|;
//   Assumption 5.2: Gamma_G(t, x) = (d sigma/dx) G nonsingular (smallest singular value);
//   Theorem 5.1 (5.25): w(r) > 0 on a range of r;
// and, as condition records for `smc verify` (a case adds the thesis's claim):
//   lemma51_condition, theorem51_condition (w positive and nondecreasing),
//   involutivity_condition (the classical regular form, (3.48)-(3.52)).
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
CheckResult<1 + NX - NU> check_definition_5_1(const ModelAt& model_at, const Sigma& sigma,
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

/// Lemma 5.1's condition (5.18) with the Jacobian d phi/d x2 the proof uses.
struct Lemma51Result {
  double margin = 0.0;   // min_i (k_i - eps - sum_j sup|d phi_i/d x2_j|)
  int worst_row = 0;
  std::vector<std::vector<double>> sup;  // sup |d phi_i / d x2_j| found
  Verdict verdict = Verdict::Unknown;
  long evaluations = 0;
};

template <int NX, int NU, class Phi, int NB>
Lemma51Result check_lemma_5_1(const Vecd<NU>& K, const Phi& phi, const Box<NB>& box, double eps,
                              SamplingOptions opt, Vecd<NB>* worst_point = nullptr) {
  static_assert(NB == NX, "the box is over x");
  Lemma51Result r;
  r.sup.assign(NU, std::vector<double>(NU, 0.0));
  r.margin = INFINITY;
  double worst_entry = -1.0;
  for (int i = 0; i < NU; ++i) {
    double rowsum = 0.0;
    for (int j = 0; j < NU; ++j) {
      const auto res = check_over_box<NX>(
          [&](const Vecd<NX>& x) {
            const auto J = jacobian<NX>([&](const auto& xa) { return phi(xa); }, x);
            return -std::abs(J(i, NX - NU + j));
          },
          box, opt);
      r.evaluations += res.evaluations;
      r.sup[i][j] = -res.worst_margin;
      rowsum += r.sup[i][j];
      if (worst_point && r.sup[i][j] > worst_entry) {
        worst_entry = r.sup[i][j];
        *worst_point = res.worst_point;
      }
    }
    const double m = K(i) - eps - rowsum;  // (5.18)
    if (m < r.margin) {
      r.margin = m;
      r.worst_row = i;
    }
  }
  // a sampled sup is a lower bound of the true sup: a negative margin is certain
  r.verdict = r.margin < 0.0 ? Verdict::Fails : Verdict::Holds;
  return r;
}

/// Assumption 5.2 over a box in (t, x): margin = smallest singular value of Gamma_G.
template <int NX, int NU, class ModelAt, class Sigma>
CheckResult<1 + NX> check_assumption_5_2(const ModelAt& model_at, const Sigma& sigma,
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
ConditionSpec assumption52_spec(ConditionInfo info, DomainBox domain, const Model& model, const Sigma& sigma) {
  return nonsingular<NX>(std::move(info), std::move(domain), [model, sigma](const auto& x) {
    using S = typename std::remove_cvref_t<decltype(x)>::Scalar;
    const Mat<S, NU, NX> J = jacobian<NX>([&](const auto& xa) { return sigma(xa); }, x);
    return Mat<S, NU, NU>(J * model.G(0.0, x));  // (5.12)
  });
}

/// Theorem 5.1's (5.25): w(r) > 0 for r in [r_lo, r_hi].
template <class W>
CheckResult<1> check_theorem_5_1(const W& w, double r_lo, double r_hi, SamplingOptions opt) {
  opt.accept = 1e-300;  // strictly positive
  opt.reject = 0.0;
  Box<1> box{Vecd<1>(r_lo), Vecd<1>(r_hi)};
  return check_over_box<1>([&](const Vecd<1>& r) { return w(r(0)); }, box, opt);
}

/// Lemma 5.1 (5.18) over a box in x (coordinates named by `names`), eps -> 0+.
template <int NX, int NU, class Phi>
Condition lemma51_condition(const Vecd<NU>& K, const Phi& phi, const Box<NX>& box, const SamplingOptions& opt,
                            const std::vector<std::string>& names) {
  Vecd<NX> wp = Vecd<NX>::Zero();
  const Lemma51Result lr = check_lemma_5_1<NX, NU>(K, phi, box, 0.0, opt, &wp);
  Condition c;
  c.id = "Lemma 5.1";
  c.equation = "(5.18)";
  c.statement = "k_i >= eps + sum_j sup |d phi_i/d x2_j| (the Jacobian in x2 the proof (5.19)-(5.20) uses), eps -> 0+";
  c.verdict = lr.margin > 0.0 ? Verdict::Holds : Verdict::Fails;
  c.margin = lr.margin;
  std::string sup = "[";
  for (int i = 0; i < NU; ++i) {
    sup += i ? ", [" : "[";
    for (int j = 0; j < NU; ++j) sup += fmt::format("{}{:.4g}", j ? ", " : "", lr.sup[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)]);
    sup += "]";
  }
  sup += "]";
  c.margin_meaning = fmt::format("min_i (k_i - sum_j sup|d phi_i/d x2_j|); worst row i = {}; sup = {}", lr.worst_row + 1, sup);
  for (int i = 0; i < NX; ++i) c.worst_point.emplace_back(names[static_cast<std::size_t>(i)], wp(i));
  c.evaluations = lr.evaluations;
  return c;
}

/// Theorem 5.1 (5.25): w(r) > 0 on [r_lo, r_hi], and w nondecreasing there
/// (checked on `steps` increments; a decrease makes the condition fail).
template <class W>
Condition theorem51_condition(const W& w, double r_lo, double r_hi, const SamplingOptions& opt, int steps = 2000) {
  const auto res = check_theorem_5_1(w, r_lo, r_hi, opt);
  double worst_inc = INFINITY;
  for (int i = 0; i < steps; ++i) {
    const double r0 = r_lo + (r_hi - r_lo) * i / static_cast<double>(steps);
    const double r1 = r_lo + (r_hi - r_lo) * (i + 1) / static_cast<double>(steps);
    worst_inc = std::min(worst_inc, w(r1) - w(r0));
  }
  Condition c = make_report("Theorem 5.1", "(5.25)", fmt::format("w(r) > 0 on [{:g}, r_max]", r_lo), res, {"r"},
                            "min w(r)", "", true,
                            fmt::format("w nondecreasing on the range: {} (min increment {:.3g})",
                                        worst_inc >= 0.0 ? "yes" : "no", worst_inc));
  if (worst_inc < 0.0) c.verdict = Verdict::Fails;
  return c;
}

/// The classical regular form's condition (3.48)-(3.52): span{g_1, ..., g_m}
/// of G involutive over a box in (t, x); margin -sigma_min/sigma_max of
/// [G, brackets] (0 = involutive).
template <int NX, class ModelAt>
Condition involutivity_condition(const ModelAt& model_at, const Box<1 + NX>& box, SamplingOptions opt,
                                 const std::vector<std::string>& names) {
  opt.accept = -1e-10;
  opt.reject = -1e-8;
  const auto res = check_over_box<1 + NX>(
      [&](const Vecd<1 + NX>& z) {
        const Vecd<NX> x = z.template tail<NX>();
        return -involutivity(model_at(z(0)), z(0), x).rank_gap;
      },
      box, opt);
  return make_report("Classical regular form", "(3.48)-(3.52)",
                     "span{g1, g2} of G involutive ([g1, g2] in span{g1, g2}), needed for the classical regular form",
                     res, names, "-sigma_3/sigma_1 of [g1 g2 [g1,g2]] (0 = involutive)", "", true);
}

}  // namespace smc::design
