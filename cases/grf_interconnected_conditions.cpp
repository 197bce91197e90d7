// Chapter 7's conditions for smc verify: (7.7), Assumption 7.1, Lemma 7.1
// and Theorem 7.1 over the domain, each declared once on any scalar (sampled,
// or certified by --certify).
#include <array>
#include <cmath>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "grf_interconnected_case.hpp"
#include "smc/control/grf_interconnected_law.hpp"
#include "smc/core/autodiff.hpp"
#include "smc/design/certify.hpp"
#include "smc/design/condition.hpp"
#include "smc/design/decentralised_checks.hpp"
#include "smc/design/grf_interconnected_checks.hpp"

namespace smc::cases::ch7 {
namespace {

/// The thesis's gamma_ij of section 7.4 and its mu_i3.
constexpr double kPrintedGamma[kN][kN] = {{0.51, 0.35, 0.45}, {0.35, 0.55, 0.41}, {0.45, 0.55, 0.45}};
constexpr double kPrintedMu3[kN] = {0.6, 0.5, 0.7};

/// What every chapter-7 condition reads: the design, the bounds and the region.
struct Ch7Checks {
  Ch7Params P;
  GrfInterconnected3 sys;
  GrfSigma7 sig;
  double xm = 0, x2m = 0, rmin = 0;
  design::SamplingOptions opt;
};

/// The smallest of f(i, j) over the pairs, on any scalar (min of intervals
/// encloses the min of the values).
template <class S, class F>
S min_over_pairs(F&& f) {
  using std::min;
  S m = f(0, 0);
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j)
      if (i + j > 0) m = min(m, f(i, j));
  return m;
}

/// (7.7): M_phi M_phi^T = diag(0, m^2) <= beta_i I, margin beta_i - m^2
/// (0 at X_i1 = 0: the supremum is attained; non-strict).
void check_phi_jacobian_bound(const Ch7Checks& c, VerifyReport& rep) {
  const GrfSigma7 sig = c.sig;
  rep.conditions.push_back(design::evaluate(
      design::shared_spec(design::inequality<1>(
          {"(7.7)", "(7.7)", "M_phi M_phi^T <= beta_i I (phi_i of section 7.4, the same for i = 1, 2, 3)",
           "beta_i - lambda_max(M_phi M_phi^T)", 0.0, false},
          design::domain_box(design::Box<1>{Vecd<1>(-c.xm), Vecd<1>(c.xm)}, {"X_i1"}, {"1"}),
          [sig](const auto& x) { return sig.m_phi_gap(x(0)); })),
      c.opt, "holds for every X_i1: M_phi M_phi^T = diag(0, beta c^3/(c + X_i1^2)^3)", true,
      "the supremum beta_i is attained at X_i1 = 0 (margin 0)"));
}

/// Assumption 7.1 for subsystem i: Gamma_i = (d sigma_i/d X_i) G_i (7.9)
/// nonsingular, on the domain and for every X_i2.
void check_assumption71(const Ch7Checks& c, int i, VerifyReport& rep) {
  const GrfSigma7 sig = c.sig;
  const GrfSubsystem7 model = c.sys.subsystem(i);
  const auto gamma = [sig, model](const auto& x) {
    const auto J = jacobian<3>([&](const auto& v) { return sig(v); }, x);  // d sigma_i / d X_i by autodiff
    return (J * model.G(0.0, x)).eval();
  };
  const std::vector<std::string> names = {fmt::format("X{}1", i + 1), fmt::format("X{}2", i + 1),
                                          fmt::format("X{}3", i + 1)};
  design::SamplingOptions o = c.opt;
  o.reject = 1e-9;  // sampled: sigma_min below 1e-9 counts as singular
  const auto spec = [&](std::string id, std::string statement, double x2) {
    return design::shared_spec(design::nonsingular<3>(
        {std::move(id), "(7.9)", std::move(statement), "smallest singular value of Gamma_i", 1e-9},
        design::domain_box(design::Box<3>{Vecd<3>(-c.xm, -x2, -c.xm), Vecd<3>(c.xm, x2, c.xm)}, names, {"1"}), gamma));
  };
  rep.conditions.push_back(design::evaluate(
      spec(fmt::format("Assumption 7.1 (i = {})", i + 1), "Gamma_i = G_i^b + M_phi G_i^a nonsingular on the domain", c.x2m),
      o, "Gamma_i nonsingular for X_i in R^3 (section 7.4)", true));
  rep.conditions.push_back(design::evaluate(
      spec(fmt::format("Assumption 7.1 on R^3 (i = {})", i + 1),
           "Gamma_i nonsingular for every X_i2 (the thesis: X_i in R^3)", kPi),
      o, "Gamma_i nonsingular for X_i in R^3", true,
      "det Gamma_i = 1 + sqrt(beta c) c sin(X_i2)/(c + X_i1^2)^{3/2} >= 0: 0 at X_i1 = 0, X_i2 = -pi/2 (beta = 1). "
      "The zero only touches 0 and lies at an irrational point no double reaches, so interval arithmetic can "
      "neither refute it (no sign change, no point with sigma_min < 0) nor prove it: --certify leaves it undecided, "
      "the algebra above refutes it"));
}

/// Lemma 7.1, and the printed gamma_ij as bounds of Xi^a_ij on S_j.
void check_lemma71(const Ch7Checks& c, VerifyReport& rep) {
  const GrfInterconnected3 sys = c.sys;
  const GrfSigma7 sig = c.sig;
  const auto dom = design::domain_box(design::Box<1>{Vecd<1>(-c.xm), Vecd<1>(c.xm)}, {"X_j1"}, {"1"});
  rep.conditions.push_back(design::evaluate(
      design::shared_spec(design::inequality<1>(
          {"Lemma 7.1", "(7.17)-(7.22)", "||H^s_ij|| <= Xi^a_ij(sqrt(1 + beta_j) ||X_j^a||) on S_j, every i, j",
           "min over i, j of (Xi^s_ij - Xi^a_ij on S_j)/|X_j1|", 0.0, false},
          dom,
          [sys, sig](const auto& x) {
            using S = std::remove_cvref_t<decltype(x(0))>;
            return min_over_pairs<S>([&](int i, int j) { return sys.surface_bound_gap(i, j, x(0), sig); });
          })),
      c.opt, "holds (with beta_j, errata)", true));
  const auto printed = design::shared_spec(design::inequality<1>(
      {"Section 7.4 gamma_ij", "(7.17), (7.25)", "the printed gamma_ij bound Xi^a_ij on S_j: Xi^a_ij <= gamma_ij |X_j1|",
       "min over i, j of gamma_ij - Xi^a_ij(X_j on S_j)/|X_j1|", 0.0, false},
      dom, [sys, sig](const auto& x) {
        using S = std::remove_cvref_t<decltype(x(0))>;
        return min_over_pairs<S>(
            [&](int i, int j) { return kPrintedGamma[i][j] - sys.xi_a_on_surface_ratio(i, j, x(0), sig); });
      }));
  design::Condition pc = design::evaluate(printed, c.opt, "gamma_11 = 0.51, ..., gamma_33 = 0.45 from Lemma 7.1", true);
  // the pair attaining the smallest margin, at the sampled worst point
  const double xw = pc.worst_point.empty() ? 0.0 : pc.worst_point[0].second;
  std::pair<double, std::string> worst{INFINITY, ""};
  std::string computed;
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j) {
      const double m = kPrintedGamma[i][j] - sys.xi_a_on_surface_ratio(i, j, xw, sig);
      if (m < worst.first) worst = {m, fmt::format("gamma_{}{}", i + 1, j + 1)};
      computed += fmt::format("{}gamma_{}{} = {:.3f} (printed {})", computed.empty() ? "" : ", ", i + 1, j + 1,
                              sys.ca[i][j] * std::sqrt(1.0 + c.P.beta), kPrintedGamma[i][j]);
    }
  pc.note = fmt::format(
      "worst {}; Lemma 7.1 gives gamma_ij = c^a_ij sqrt(1 + beta_j): {} (the print divides by sqrt(2) where (7.21) "
      "multiplies)",
      worst.second, computed);
  rep.conditions.push_back(std::move(pc));
}

/// Theorem 7.1 with the computed gamma_ij, and with the thesis's own numbers.
void check_theorem71(const Ch7Checks& c, VerifyReport& rep) {
  const GrfInterconnected3 sys = c.sys;
  const GrfSigma7 sig = c.sig;
  const double beta = c.P.beta;
  // V_i = X_i1^2/2: on S_i, V_i' = X_i1 F^s_i = -mu_i3^2 X_i1^2 (7.15), mu_i4 = 1,
  // gamma_ij = c^a_ij sqrt(1 + beta_j) from Lemma 7.1 (7.28)
  const auto W = [sys, sig, beta](const auto& xi) {
    using S = std::remove_cvref_t<decltype(xi(0))>;
    const Eigen::Matrix<S, Eigen::Dynamic, 1> v = xi;
    return design::grf_interconnection_matrix(
        v,
        [&](int i, const S& x) {  // mu_i3 = sqrt(-F^s_i/X_i1), X_i on S_i, X_i1 > 0 in the box
          const S fs = sys.subsystem(i).F(0.0, Vec<S, 3>(x, S(0.0), -sig.phi2(x)))(0);
          using std::sqrt;
          return sqrt(-fs / x);
        },
        [](int, const S&) { return S(1.0); },
        [&](int i, int j, const S&) {
          using std::sqrt;
          return S(sys.ca[i][j]) * sqrt(S(1.0) + beta);
        });
  };
  rep.conditions.push_back(design::evaluate(
      design::shared_spec(design::positive_definite<3>(
          {"Theorem 7.1", "Theorem 7.1", "W^T + W > 0 on the sliding surface, gamma_ij from the bounds (Lemma 7.1)",
           "lambda_min((W + W^T)/2)", 1e-12},
          design::domain_box(design::Box<3>{Vecd<3>::Constant(c.rmin), Vecd<3>::Constant(c.xm)},
                             {"|X_11|", "|X_21|", "|X_31|"}, {"1"}),
          W)),
      c.opt, "W^T + W > 0 (section 7.4)", true,
      "w_ii = mu_i3^2 - gamma_ii as the proof's quadratic form has it; mu_i3^2 = a_i + sqrt(beta c)/sqrt(c + X_i1^2) "
      "from F^s_i (7.15)"));
  // the thesis's own numbers: mu_i3 = 0.6, 0.5, 0.7 (unsquared, as printed), mu_i4 = 1, the printed gamma_ij
  const auto printed = [](const auto& zero) {
    using S = std::remove_cvref_t<decltype(zero)>;
    const Eigen::Matrix<S, Eigen::Dynamic, 1> ones = Eigen::Matrix<S, Eigen::Dynamic, 1>::Constant(kN, S(1.0));
    const auto Wp = design::grf_interconnection_matrix(
        ones, [](int i, const S&) { return S(kPrintedMu3[i]); }, [](int, const S&) { return S(1.0); },
        [](int i, int j, const S&) { return S(kPrintedGamma[i][j]); }, true);
    if constexpr (std::is_same_v<S, double>)
      return design::lambda_min_sym(0.5 * (Wp + Wp.transpose()));
    else
      return design::lambda_min_enclosure(design::detail::to_imat(Wp));  // (W + W^T)/2 inside
  };
  rep.conditions.push_back(design::evaluate(
      design::shared_spec(design::fact({"Theorem 7.1 (printed numbers)", "Theorem 7.1",
                           "W^T + W > 0 with the printed mu_i3, mu_i4 and gamma_ij", "lambda_min((W + W^T)/2)"},
                          printed)),
      c.opt, "W^T + W > 0 \"by direct computation\"", true,
      fmt::format("w_22 = mu_23 - gamma_22 = {} - {} = {:.2f} < 0 already", kPrintedMu3[1], kPrintedGamma[1][1],
                  kPrintedMu3[1] - kPrintedGamma[1][1])));
}

}  // namespace

VerifyReport verify(const Scenario& sc) {
  Ch7Checks c;
  c.P = read_params<Ch7Params>(sc);
  c.sig = GrfSigma7{c.P.beta, c.P.c};
  c.xm = c.P.verify_x_max;
  c.x2m = c.P.x2_max;
  c.rmin = c.P.verify_r_min;
  c.opt = sampling_options(sc);
  VerifyReport rep;
  rep.domain = fmt::format("|X_i1|, |X_i3| <= {}, |X_i2| <= {} (domain.x2_max); on S_i for Lemma 7.1 and Theorem 7.1",
                           c.xm, c.x2m);
  check_phi_jacobian_bound(c, rep);
  for (int i = 0; i < kN; ++i) check_assumption71(c, i, rep);
  check_lemma71(c, rep);
  check_theorem71(c, rep);
  return rep;
}

}  // namespace smc::cases::ch7
