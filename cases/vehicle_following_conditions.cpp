// Chapter 8's conditions for smc verify: (8.18), Assumptions 8.1-8.3,
// Theorems 8.1 and 8.2 over the domain (8.53), each declared once on any
// scalar (sampled, or certified by --certify), and the bounds along a run.
#include <array>
#include <cmath>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "smc/core/autodiff.hpp"
#include "smc/design/certify.hpp"
#include "smc/design/condition.hpp"
#include "smc/design/decentralised_checks.hpp"
#include "smc/design/grf_interconnected_checks.hpp"
#include "smc/design/input_distribution_checks.hpp"
#include "smc/design/search_box.hpp"
#include "vehicle_following_case.hpp"

namespace smc::cases::ch8 {
namespace {

std::string where3(const Vecd<3>& x) { return fmt::format("(x_i1, x_i2, x_i3) = ({:.4g}, {:.4g}, {:.4g})", x(0), x(1), x(2)); }

/// The thesis's numbers of section 8.5.
constexpr double kPrintedBeta[kN] = {22.8, 22.84, 22.82};
constexpr double kPrintedMu3Coeff[kN] = {0.902, 0.884, 0.89};  // mu_i3 = K_i sqrt(c sin(x_i3)/x_i3)

/// What every chapter-8 condition reads.
struct Ch8Checks {
  Ch8Params P;
  Ch8Loop L;
  Sys sys;
  std::array<design::Supremum<3>, kN> beta;
  design::Box<5> Di;  // the closure of D_i (8.53)
  design::SamplingOptions opt;
  design::SamplingOptions with(double accept, double reject) const {
    design::SamplingOptions o = opt;
    o.accept = accept;
    o.reject = reject;
    return o;
  }
};

design::Box<3> xa_box(const design::Box<5>& b) { return {b.lo.head<3>(), b.hi.head<3>()}; }
design::Box<1> x4_box(const design::Box<5>& b) { return {Vecd<1>(b.lo(3)), Vecd<1>(b.hi(3))}; }


/// lambda_max(M_phi M_phi^T) = ||M_phi||_2^2 at x_i^a, M_phi = d phi_i/d x_i^a
/// by autodiff, on any scalar (double, Interval).
template <class S>
S lambda_max_MMt(const Sys& sys, int i, const Vec<S, 3>& xa) {
  const auto M = jacobian<3>([&](const auto& v) { return sys.phi(i, v); }, xa);
  return square(spectral_norm(Mat<S, 2, 3>(M)));
}

/// (8.18): the computed beta_i, checked as a bound over D_i^a (the certifier
/// encloses the supremum itself), and the printed beta_i.
void check_phi_jacobian_bound(const Ch8Checks& c, VerifyReport& rep) {
  const Sys sys = c.sys;
  const auto dom = design::domain_box(xa_box(c.Di), {"x_i1", "x_i2", "x_i3"}, {"m", "m", "rad"});
  for (int i = 0; i < kN; ++i) {
    const auto& bi = c.beta[static_cast<std::size_t>(i)];
    rep.conditions.push_back(design::evaluate(
        design::shared_spec(design::supremum_bound<3>(
            {fmt::format("(8.18) (i = {})", i + 1), "(8.18)",
             fmt::format("M_phi M_phi^T <= beta_{} I over D_{}^a, beta_{} = {:.6g} computed (the supremum)", i + 1,
                         i + 1, i + 1, bi.value),
             "lambda_max(M_phi M_phi^T)"},
            dom, bi.value, [sys, i](const auto& xa) { return lambda_max_MMt(sys, i, xa); })),
        c.with(-1e-9, -1e-9),
        "M_phi M_phi^T <= beta_i I for a constant beta_i (the printed value: \"(8.18) printed beta_i\")", true,
        fmt::format("the supremum is attained at {}; sqrt(beta_{}) = {:.4g}: the printed {} is about ||M_phi||, "
                    "not its square. --certify encloses the supremum: the law's beta_i (a sampled maximum) is a "
                    "valid bound when it is at least the enclosure's upper end",
                    where3(bi.at), i + 1, std::sqrt(bi.value), kPrintedBeta[i])));
  }
  rep.conditions.push_back(design::evaluate(
      design::shared_spec(design::inequality<3>(
          {"(8.18) printed beta_i", "(8.18)", "the printed beta_i = 22.8, 22.84, 22.82 bound M_phi M_phi^T over D_i^a",
           "min_i printed beta_i - lambda_max(M_phi M_phi^T)", 0.0, false},
          dom,
          [sys](const auto& xa) {
            using S = std::remove_cvref_t<decltype(xa(0))>;
            using std::min;
            S m = kPrintedBeta[0] - lambda_max_MMt(sys, 0, xa);
            for (int i = 1; i < kN; ++i) m = min(m, S(kPrintedBeta[i] - lambda_max_MMt(sys, i, xa)));
            return m;
          })),
      c.opt, "M_phi M_phi^T <= beta_i I with the printed beta_i", true,
      "the law uses the computed beta_i (docs/cases.md, ch8-platoon3)"));
}

/// Assumption 8.1 (iii) (8.5) and Assumption 8.2 (8.6) over D_i: both depend on x_i4 only.
void check_input_distribution(const Ch8Checks& c, int i, VerifyReport& rep) {
  const Ch8Realisation real = c.L.plant.real;
  const Sys sys = c.sys;
  const auto g_tilde_at = [real, sys, i](const auto& z) {  // g~_i = g^_i - g_i at x_i = (0, 0, 0, x_i4, 0)
    using S = std::remove_cvref_t<decltype(z(0))>;
    Vec<S, 5> x = Vec<S, 5>::Constant(S(0.0));
    x(3) = z(0);
    return Mat<S, 2, 2>(real.g_actual(i, x) - sys.g(i).cast<S>());
  };
  const auto dom = design::domain_box(x4_box(c.Di), {"x_i4"}, {"m/s"});
  const double rho = c.sys.rho_bound[i];
  rep.conditions.push_back(design::evaluate(
      design::shared_spec(design::inequality<1>(
          {fmt::format("Assumption 8.1 (iii) (i = {})", i + 1), "(8.5)",
           fmt::format("||g~_{}|| <= rho_{} = {} over D_{} (m^ = {} m, k^ = {})", i + 1, i + 1, rho, i + 1,
                       c.P.mass_factor[i], c.P.k_hat),
           "rho_i - ||g~_i||", 0.0, false},
          dom, [g_tilde_at, rho](const auto& z) { return rho - spectral_norm(g_tilde_at(z)); })),
      c.opt, "rho_i bounds g~_i", true));
  const double alpha = c.P.alpha[i];
  const double limit = 2.0 / std::sqrt(c.P.n);
  // (8.6): lambda_min(A + A^T + alpha I) >= 0, A = g~ g^-1; as positive_definite's
  // lambda_min((M + M^T)/2) with M = 2 A + alpha I
  const Matd<2, 2> g_inv = c.sys.g_inv(i);
  auto a82 = design::evaluate(
      design::shared_spec(design::positive_definite<1>(
          {fmt::format("Assumption 8.2 (i = {})", i + 1), "(8.6)",
           fmt::format("g~ g^-1 + (g~ g^-1)^T + alpha_{} I >= 0 over D_{}, alpha_{} = {} < 2/sqrt(n_i) = {:.4f}{}", i + 1,
                       i + 1, i + 1, alpha, limit, alpha < limit ? "" : " (violated)"),
           "lambda_min of (8.6)", 0.0, false},
          dom,
          [g_tilde_at, g_inv, alpha](const auto& z) {
            using S = std::remove_cvref_t<decltype(z(0))>;
            const Mat<S, 2, 2> A = g_tilde_at(z) * g_inv.cast<S>();
            return Mat<S, 2, 2>(2.0 * A + Mat<S, 2, 2>(alpha * Matd<2, 2>::Identity().cast<S>()));
          })),
      c.opt, fmt::format("alpha_{} = {} satisfies (8.6)", i + 1, alpha), true);
  a82.note = fmt::format("the smallest alpha_i that (8.6) allows is {:.4f}", alpha - a82.margin);
  rep.conditions.push_back(std::move(a82));
}

/// (8.6) and the bounds (8.3)-(8.5) along a run of the case.
void check_along_run(const Scenario& sc, VerifyReport& rep) {
  Ch8Loop L;
  const CaseRun run = run_case(sc, {}, L);
  const auto& m = run.metrics;
  const long rows = static_cast<long>(run.result.rows);
  rep.conditions.push_back(design::along_run(
      {"Assumption 8.2 along the run", "(8.6)", "(8.6) at every output row of the run (i = 1, 2, 3)",
       "min lambda_min of (8.6)"},
      m.value("assumption82_margin_along_run", NAN), rows, "(8.6) holds", true,
      run.result.ok() ? "" : run.result.message));
  rep.conditions.push_back(design::along_run(
      {"Assumption 8.1 along the run", "(8.3)-(8.5)",
       "the realisation psi^a, psi^b, g~ inside delta^a, delta^b, rho at every row", "min of (bound - size)/(1 + bound)",
       -1e-12},
      -m.value("realisation_excess_over_bounds", NAN), rows, "the bounds hold", true,
      "||psi_i^a|| equals its bound sqrt(x_4^2 + (1 + a^2) Q^2): margin 0 up to rounding"));
  rep.conditions.push_back(design::along_run(
      {"(8.42) along the run", "(8.42)",
       "sum sigma_i^T sigma_i'/||sigma_i|| <= -sum (1 - alpha_i sqrt(n_i)/2) zeta_i + sum nu_i (ideal law, every row)",
       "min of the right side - the left side"},
      -m.value("reaching_condition_margin", NAN), rows, "the proof's bound (8.42)", true,
      fmt::format("(8.31) itself: max sum sigma_i^T sigma_i'/||sigma_i|| = {:.4g} along the run",
                  m.value("composite_reaching_max", NAN))));
}

double sinc(double x) { return x == 0.0 ? 1.0 : std::sin(x) / x; }

/// -x_i^a . f_i^s(x_i^a) / ||x_i^a||^2 on S_i (8.21): V_i' = -K_i times it times ||x_i^a||^2.
template <class S>
S decay_rate(const Sys& sys, int i, const Vec<S, 3>& xa) {
  return -xa.dot(sys.fa(i, sys.on_surface(i, xa))) / S(xa.squaredNorm());
}
/// gamma_ij(x_j^a) on S_j: delta^a_ij(x_j on S_j)/||x_j^a|| (the bound (8.3) with x_j^b = -phi_j).
template <class S>
S gamma_on_surface(const Sys& sys, int j, const Vec<S, 3>& xa) {
  using std::sqrt;
  return sys.delta_a_on_follower(j, sys.on_surface(j, xa)) / sqrt(S(xa.squaredNorm()));
}
/// The printed gamma_21 (8.56) and gamma_32 (8.57) at x_j^a.
template <class S>
S printed_gamma(int j, const Vec<S, 3>& xa) {
  using std::sqrt;
  return j == 0 ? 13.9 * sqrt(0.0001 + square(xa(2))) + 0.7 : 13.6 * sqrt(0.001 + square(xa(2))) + 0.84;
}

/// Theorem 8.1 with functions from the model, the printed gamma_21, gamma_32
/// as bounds, Assumption 8.3 (ii) with the printed varsigma_i3, and Theorem
/// 8.1 with the printed functions. M has limits at x_i^a = 0 but 0/0 values
/// there: each is asked outside the ball ||x_i^a|| <= r_min (verify.r_min).
void check_theorem81(const Ch8Checks& c, VerifyReport& rep) {
  const Sys sys = c.sys;
  const double r2 = c.P.r_min * c.P.r_min;
  const std::array<double, kN> K = {c.P.K[0], c.P.K[1], c.P.K[2]};
  design::Box<9> box;
  for (int i = 0; i < kN; ++i) {
    box.lo.segment<3>(3 * i) = c.Di.lo.head<3>();
    box.hi.segment<3>(3 * i) = c.Di.hi.head<3>();
  }
  std::vector<std::string> names;
  for (int i = 1; i <= kN; ++i)
    for (int k = 1; k <= 3; ++k) names.push_back(fmt::format("x{}{}", i, k));
  const auto dom9 = design::domain_box(box, names, {"m", "m", "rad", "m", "m", "rad", "m", "m", "rad"});
  const auto dom3 = design::domain_box(xa_box(c.Di), {"x_j1", "x_j2", "x_j3"}, {"m", "m", "rad"});
  const auto outside_ball9 = [r2](const auto& z) {  // min_i ||x_i^a||^2 - r_min^2 > 0
    using S = std::remove_cvref_t<decltype(z(0))>;
    using std::min;
    S m = S(z.template segment<3>(0).squaredNorm());
    for (int i = 1; i < kN; ++i) m = min(m, S(z.template segment<3>(3 * i).squaredNorm()));
    return m - r2;
  };
  const auto outside_ball3 = [r2](const auto& z) {
    using S = std::remove_cvref_t<decltype(z(0))>;
    return S(z.squaredNorm()) - r2;
  };
  // V_i = K_i/2 ||x_i^a||^2 (8.59): varsigma_i3^2 = -V_i' = K_i decay ||x||^2, mu_i4 = K_i,
  // gamma_ij only for j = i - 1 (psi_1^a = 0)
  const auto M_of = [sys, K](bool printed) {
    return [sys, K, printed](const auto& z) {
      using S = std::remove_cvref_t<decltype(z(0))>;
      using std::max;
      using std::sqrt;
      const auto xa = [&](int i) { return Vec<S, 3>(z.template segment<3>(3 * i)); };
      const Eigen::Matrix<S, Eigen::Dynamic, 1> ones = Eigen::Matrix<S, Eigen::Dynamic, 1>::Constant(kN, S(1.0));
      return design::grf_interconnection_matrix(
          ones,
          [&](int i, const S&) {
            if (!printed) return S(sqrt(max(S(0.0), S(K[i] * decay_rate(sys, i, xa(i))))));
            return S(K[i] * sqrt(kPrintedMu3Coeff[i] * sinc(xa(i)(2))));
          },
          [&](int i, const S&) { return S(K[i]); },
          [&](int i, int j, const S&) {
            if (j != i - 1) return S(0.0);
            return printed ? printed_gamma(j, xa(j)) : gamma_on_surface(sys, j, xa(j));
          },
          printed);
    };
  };
  auto t81 = design::positive_definite<9>(
      {"Theorem 8.1", "Theorem 8.1", "M^T + M > 0 on the sliding surface over D_1^a x D_2^a x D_3^a (V_i of (8.59))",
       "lambda_min((M + M^T)/2)", 1e-12},
      dom9, M_of(false));
  rep.conditions.push_back(design::evaluate(
      design::shared_spec(std::move(design::restrict_to<9>(t81, outside_ball9))), c.opt, "M^T + M > 0 \"by direct computation\"",
      true,
      fmt::format("m_ii = mu_i3^2 (the proof's quadratic form, as in Theorem 7.1) with mu_i3^2 = -V_i'/||x_i^a||^2 "
                  "from f_i^s (8.21); gamma_ij = delta^a_ij(x_j on S_j)/||x_j^a||; asked where every ||x_i^a|| > {}",
                  c.P.r_min)));
  auto t81p = design::positive_definite<9>(
      {"Theorem 8.1 (printed functions)", "Theorem 8.1",
       "M^T + M > 0 with the printed mu_i3 = K_i sqrt(c_i sin x_i3/x_i3), mu_i4 = K_i, gamma_21 (8.56), gamma_32 (8.57)",
       "lambda_min((M + M^T)/2), m_ii = mu_i3 as printed", 1e-12},
      dom9, M_of(true));
  rep.conditions.push_back(design::evaluate(design::shared_spec(std::move(design::restrict_to<9>(t81p, outside_ball9))), c.opt,
                                            "M^T + M > 0", true));
  // the printed gamma_21, gamma_32 as bounds on S_1, S_2
  auto gam = design::inequality<3>(
      {"(8.56)-(8.57)", "(8.56)-(8.57)", "||psi_i^s|| <= gamma_{i,i-1} ||x_{i-1}^a|| with the printed gamma_21, gamma_32",
       "min of printed gamma - delta^a on S_j / ||x_j^a||", 0.0, false},
      dom3, [sys](const auto& x) {
        using std::min;
        return min(printed_gamma(0, x) - gamma_on_surface(sys, 0, x), printed_gamma(1, x) - gamma_on_surface(sys, 1, x));
      });
  rep.conditions.push_back(design::evaluate(design::shared_spec(std::move(design::restrict_to<3>(gam, outside_ball3))), c.opt,
                                            "gamma_21, gamma_32 bound psi^s", true));
  // Assumption 8.3 (ii) with the printed varsigma_i3: V_i' <= -varsigma_i3^2
  for (int i = 0; i < kN; ++i) {
    auto a83 = design::inequality<3>(
        {fmt::format("Assumption 8.3 (ii) printed (i = {})", i + 1), "Assumption 8.3",
         fmt::format("V_{}' <= -varsigma_{}3^2 with the printed varsigma_{}3 = K_{} sqrt({} sin x_{}3/x_{}3) r, K_{} = {}",
                     i + 1, i + 1, i + 1, i + 1, kPrintedMu3Coeff[i], i + 1, i + 1, i + 1, K[i]),
         "(-V_i' - varsigma_i3^2)/||x_i^a||^2", 0.0, false},
        dom3, [sys, K, i](const auto& x) {
          using S = std::remove_cvref_t<decltype(x(0))>;
          return K[i] * decay_rate(sys, i, x) - S(K[i]) * K[i] * kPrintedMu3Coeff[i] * sinc(x(2));
        });
    rep.conditions.push_back(design::evaluate(
        design::shared_spec(std::move(design::restrict_to<3>(a83, outside_ball3))), c.opt, "varsigma_i3 as printed", true,
        "V_i' is linear in K_i and the printed varsigma_i3^2 quadratic: it holds only for K_i small enough"));
  }
}

/// Theorem 8.2's (8.35) over D_1 x D_2 x D_3.
void check_theorem82(const Ch8Checks& c, VerifyReport& rep) {
  design::Box<15> box;
  for (int i = 0; i < kN; ++i) {
    box.lo.segment<5>(5 * i) = c.Di.lo;
    box.hi.segment<5>(5 * i) = c.Di.hi;
  }
  std::vector<std::string> names, units;
  for (int i = 1; i <= kN; ++i)
    for (int k = 1; k <= 5; ++k) {
      names.push_back(fmt::format("x{}{}", i, k));
      units.push_back(k == 3 || k == 5 ? "rad" : k == 4 ? "m/s" : "m");
    }
  const auto laws = c.L.controller.laws;
  const Sys sys = c.sys;
  const auto lhs = [laws, sys](const auto& z) {
    using S = std::remove_cvref_t<decltype(z(0))>;
    const std::array<Vec<S, 5>, kN> X = {Vec<S, 5>(z.template segment<5>(0)), Vec<S, 5>(z.template segment<5>(5)),
                                         Vec<S, 5>(z.template segment<5>(10))};
    S s = S(0.0);
    for (int i = 0; i < kN; ++i) {
      const auto& w = laws[static_cast<std::size_t>(i)];
      s += design::distribution_error_weight(w.alpha, w.n) * w.zeta(0.0, X[static_cast<std::size_t>(i)]) - sys.nu_bound(i, X);
    }
    return s;
  };
  const double lhs0 = lhs(Vecd<15>::Zero().eval()) + 0.3 * c.sys.v0;  // sum of the weighted zeta_i at x = 0
  rep.conditions.push_back(design::evaluate(
      design::shared_spec(design::inequality<15>({"Theorem 8.2", "(8.35)", "sum_i (1 - alpha_i sqrt(n_i)/2) zeta_i > sum_i nu_i over D_1 x D_2 x D_3",
                                     "sum_i (1 - alpha_i sqrt(n_i)/2) zeta_i - sum_i nu_i", 1e-12},
                                    design::domain_box(box, names, units), lhs)),
      c.opt, "zeta_1 = 1 + 1.44||x_1||, zeta_2 = 1 + 1.19||x_2||, zeta_3 = 1 guarantee (8.35)", true,
      fmt::format("at x = 0 the left side is {:.4f} and nu_1 + nu_2 = 0.2 v0 + 0.1 v0 = {:.4g}: nu_i does not vanish "
                  "at the origin (|x_24 + v0|)",
                  lhs0, 0.3 * c.sys.v0)));
}

}  // namespace

VerifyReport verify(const Scenario& sc) {
  Ch8Checks c;
  c.P = read_params<Ch8Params>(sc);
  build(c.P, c.L, c.beta);
  c.sys = c.L.plant.sys;
  c.Di = design::box_of(c.sys.domain());
  c.opt = sampling_options(sc);
  VerifyReport rep;
  rep.domain = "D_i of (8.53), its closure; on S_i (x_i^b = -phi_i(x_i^a)) for Theorem 8.1";
  check_phi_jacobian_bound(c, rep);
  for (int i = 0; i < kN; ++i) check_input_distribution(c, i, rep);
  check_along_run(sc, rep);
  check_theorem81(c, rep);
  check_theorem82(c, rep);
  return rep;
}

}  // namespace smc::cases::ch8
