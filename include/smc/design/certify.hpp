// A theorem's condition declared once, on any scalar, and the two ways
// `smc verify` evaluates it: the sampled search (design/domain_check.hpp,
// quick: evidence) and the certifier (branch and bound with the interval
// scalar of core/interval.hpp: a proof over the whole domain, or a
// counterexample re-checked with intervals so that the failure is certain).
//
// The kinds (each made by one factory below from a generic lambda that is
// instantiated on double for the sampled search and on Interval for the
// certifier):
//   inequality:        g(z) > 0                     ((5.18), (6.29), (8.6), (8.35), ...)
//   positive_definite: M(z) + M(z)^T > 0            (Theorems 6.1, 7.1, 8.1)
//   nonsingular:       Gamma(z) nonsingular         (Assumptions 5.2, 7.1)
//   supremum:          an enclosure of sup_z f(z)   (beta_i of (8.18), sup |d phi/dx| of (5.18))
// A condition along a run (the reaching condition, (8.42), the spacing
// (6.61)) is a number of a simulated run, not of a box: cases report it with
// design::Condition directly, and the certifier says it does not apply.
//
// Margins: > 0 where the condition holds (their meaning is the condition's
// `margin_meaning`). The certified verdicts:
//   proved     every box of the domain has an enclosure of the margin above
//              `accept` (>= 0): the condition holds at every point of the domain
//   refuted    a point where the margin's enclosure is below 0 (or, for
//              nonsingularity, two points between which det Gamma changes sign)
//   undecided  the budget ended first: the share of the domain's volume proved
//              and the worst remaining boxes are reported
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>
#include <fmt/format.h>

#include "smc/core/autodiff.hpp"
#include "smc/core/interval.hpp"
#include "smc/core/interval_ad.hpp"
#include "smc/core/types.hpp"
#include "smc/design/domain_check.hpp"

namespace smc::design {

using IVec = Eigen::Matrix<Interval, Eigen::Dynamic, 1>;
using IMat = Eigen::Matrix<Interval, Eigen::Dynamic, Eigen::Dynamic>;

enum class ConditionKind { Inequality, PositiveDefinite, Nonsingular, Supremum };
const char* to_string(ConditionKind k);

enum class Certified { NotRun, Proved, Refuted, Undecided, NotApplicable };
const char* to_string(Certified v);

/// The box a condition is stated on: named coordinates with units.
struct DomainBox {
  std::vector<std::string> names;
  std::vector<std::string> units;
  Eigen::VectorXd lo, hi;
  int dims() const { return static_cast<int>(lo.size()); }
  /// "z11 in [0, 1.57] rad, ..." for reports.
  std::string describe() const;
};

/// A DomainBox from a search box and its coordinate names (one unit for all, or one each).
template <int N>
DomainBox domain_box(const Box<N>& b, std::vector<std::string> names, std::vector<std::string> units) {
  DomainBox d;
  d.lo = b.lo;
  d.hi = b.hi;
  d.names = std::move(names);
  if (units.size() == 1) units.resize(static_cast<std::size_t>(N), units[0]);
  d.units = std::move(units);
  return d;
}

/// A box [lo, hi] as an interval vector.
IVec to_intervals(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi);

// ---- the certifier ----
struct CertifyOptions {
  double seconds = 30.0;   // wall-clock budget
  long max_boxes = 2000000;
  int max_depth = 60;      // bisections of one box
  int threads = 2;         // workers (the branch and bound is shared)
  long sample_points = 4000;  // quick sampled search first (finds a counterexample fast)
  /// Bisect the most sensitive dimension (the one whose freezing narrows the
  /// enclosure most; costs one enclosure per dimension a split) instead of
  /// the widest relative to the domain.
  bool sensitive_split = true;
};

struct BoxReport {
  std::vector<std::pair<double, double>> box;
  double lower = 0.0, upper = 0.0;  // the enclosure of the margin on it
};

/// The supremum's enclosure [lower, upper] after `certify` on a Supremum condition.
struct SupremumEnclosure {
  double lower = NAN, upper = NAN;
  bool complete = false;  // every box accounted for (upper is a bound over the whole domain)
};

struct CertifyResult {
  Certified verdict = Certified::NotRun;
  long boxes = 0;           // enclosures evaluated
  int max_depth = 0;        // deepest bisection reached
  double proved_share = 0;  // share of the domain's volume proved (boxes outside the region included)
  double certified_lower = NAN;  // smallest enclosure lower bound over the proved boxes
  double margin_upper = NAN;     // smallest margin found at a point (an upper bound of the minimum)
  Eigen::VectorXd counterexample;  // refuted: the point (or the first of two points for a det sign change)
  Eigen::VectorXd counterexample2;
  Interval counterexample_margin;  // the margin's enclosure there (hi < 0: certain)
  std::vector<BoxReport> worst_boxes;  // undecided: the remaining boxes with the lowest lower bounds
  double seconds = 0.0;
  std::string how;  // one line: what decided it
  SupremumEnclosure supremum;  // a Supremum condition: the enclosure of its supremum
};

/// A condition, declared once. `margin` at a point (double), `enclose` over a
/// box (rigorous). Made by the factories below.
struct ConditionSpec {
  std::string id, equation, statement;
  ConditionKind kind = ConditionKind::Inequality;
  std::string margin_meaning;
  DomainBox domain;
  double accept = 0.0;  // the condition holds where margin > accept (>= when not strict)
  bool strict = true;   // holds iff margin > accept; refuted where margin <= 0 for certain (else: < 0)
  std::function<double(const Eigen::VectorXd&)> margin;
  std::function<Interval(const IVec&)> enclose;
  /// Where the condition is asked, inside the box: h(z) > 0 (e.g. an open
  /// domain shrunk by a distance, a surface's neighbourhood); none: the box.
  /// A box where h <= 0 for certain is outside: it needs no proof.
  std::function<double(const Eigen::VectorXd&)> region;
  std::function<Interval(const IVec&)> region_enclose;
  /// A condition that is not "margin(z) > 0 at every z" (one on suprema, say:
  /// (5.18)) certifies itself: certify() calls this instead, and sample()
  /// calls `custom_sample`.
  std::function<CertifyResult(const CertifyOptions&)> custom;
  std::function<CheckResult<Eigen::Dynamic>(const SamplingOptions&)> custom_sample;
  /// A supremum the design uses as a constant (beta_i of (8.18)): the
  /// condition is sup f <= bound. Sampled: margin (bound - f)/|bound| >= accept;
  /// certified: proved when the enclosure's upper end is at most `bound`,
  /// refuted when its lower end (a value attained) exceeds it. NaN: no bound.
  double bound = NAN;
  /// Nonsingularity: an enclosure of det Gamma at a point (a sign change
  /// between two points of the connected domain proves a singular point).
  std::function<Interval(const IVec&)> det;
  /// A positive_definite condition: M(z) itself at a point (double), for
  /// synthesis (`smc tune --method sdp` probes how M depends on the design).
  std::function<Eigen::MatrixXd(const Eigen::VectorXd&)> matrix;
};

/// Branch and bound of `c` over its domain.
CertifyResult certify(const ConditionSpec& c, const CertifyOptions& opt = {});

/// The sampled search of `c` (grid, Halton points, pattern search).
CheckResult<Eigen::Dynamic> sample(const ConditionSpec& c, SamplingOptions opt);

// ---- rigorous matrix tests (every matrix in the interval matrix) ----
/// An enclosure [l, u] of lambda_min((A + A^T)/2) valid for every A in `A`:
/// l from an interval Cholesky of mid - s I and the radius's norm, u from a
/// Rayleigh quotient (Rump's approach; docs/verification.md).
Interval lambda_min_enclosure(const IMat& A);
/// lambda_min((A + A^T)/2) of a double matrix.
double lambda_min_sym(const Eigen::MatrixXd& A);
/// An enclosure of det A (square, up to 4 x 4 by cofactors; else entire).
Interval det_enclosure(const IMat& A);
/// An enclosure of exp(M) for a square interval matrix M: a Taylor
/// polynomial of degree 20 in intervals with its remainder bounded in the
/// infinity norm (||R|| <= ||A||^21/21! / (1 - ||A||/22)), after scaling M by
/// 2^-s so that ||A|| <= 1/2, then squared s times in intervals. The
/// sampled-data loops' zero-order-hold map exp([A B; 0 0] Ts) (Van Loan).
IMat expm_enclosure(const IMat& M);
/// The product of two interval matrices (Eigen's needs == on the scalar).
IMat product(const IMat& A, const IMat& B);

// ---- factories: a generic lambda instantiated on double and on Interval ----
struct ConditionInfo {
  std::string id, equation, statement, margin_meaning;
  double accept = 0.0;  // sampled: holds where margin >= accept; certified: proved where the enclosure is above it
  bool strict = true;   // the condition is margin > 0 (refuted by margin <= 0); false: margin >= 0
};

namespace detail {
template <int N, class S>
Vec<S, N> fixed(const Eigen::Matrix<S, Eigen::Dynamic, 1>& z) {
  return Vec<S, N>(z);
}
inline ConditionSpec base(ConditionInfo info, ConditionKind kind, DomainBox domain) {
  ConditionSpec c;
  c.id = std::move(info.id);
  c.equation = std::move(info.equation);
  c.statement = std::move(info.statement);
  c.margin_meaning = std::move(info.margin_meaning);
  c.accept = info.accept;
  c.strict = info.strict;
  c.kind = kind;
  c.domain = std::move(domain);
  return c;
}
template <class M>
IMat to_imat(const M& m) {
  IMat r(m.rows(), m.cols());
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) r(i, j) = m(i, j);
  return r;
}
}  // namespace detail

/// g(z) > accept over the domain; `g(const Vec<S, N>&) -> S` for S = double, Interval.
template <int N, class G>
ConditionSpec inequality(ConditionInfo info, DomainBox domain, G g) {
  ConditionSpec c = detail::base(std::move(info), ConditionKind::Inequality, std::move(domain));
  c.margin = [g](const Eigen::VectorXd& z) { return static_cast<double>(g(detail::fixed<N>(z))); };
  c.enclose = [g](const IVec& z) { return Interval(g(detail::fixed<N>(z))); };
  return c;
}

namespace detail {
/// The centred (mean-value) form of a scalar g over the box z: g(m) +
/// sum_k dg/dz_k(z) (z_k - m_k), m the box's midpoint, the gradient enclosed
/// by autodiff over intervals (for a Lipschitz g, abs's Clarke enclosure
/// keeps it valid: Lebourg's mean-value theorem). Its overestimate shrinks
/// with the square of the box's width, the natural form's only linearly.
template <int N, class G>
Interval centred_form(const G& g, const Vec<Interval, N>& z) {
  Vec<Interval, N> m;
  for (int k = 0; k < N; ++k) m(k) = Interval(std::clamp(z(k).mid(), z(k).lo, z(k).hi));  // inside the box
  Interval r = Interval(g(m));
  const auto J = jacobian<N>(
      [&](const auto& za) {
        using T = typename std::remove_cvref_t<decltype(za)>::Scalar;
        return Vec<T, 1>(g(za));
      },
      z);
  for (int k = 0; k < N; ++k) r += J(0, k) * (z(k) - m(k));
  return r;
}
}  // namespace detail

/// g(z) > accept like `inequality`, enclosed on a box by the natural interval
/// form intersected with the centred form (detail::centred_form): for a
/// margin the natural form overestimates near its minimum. g must also run on
/// autodiff over Interval (one level: g itself may not differentiate).
template <int N, class G>
ConditionSpec inequality_centred(ConditionInfo info, DomainBox domain, G g) {
  ConditionSpec c = inequality<N>(std::move(info), std::move(domain), g);
  c.enclose = [g](const IVec& z) {
    const Vec<Interval, N> zb = detail::fixed<N>(z);
    const Interval nat = Interval(g(zb));
    const Interval cen = detail::centred_form<N>(g, zb);
    if (!(cen.lo <= nat.hi && nat.lo <= cen.hi)) return nat;  // (disjoint only if one is not finite)
    return intersect(nat, cen);
  };
  return c;
}

/// M(z) + M(z)^T > 0 over the domain; `m(const Vec<S, N>&)` -> a square matrix of S.
/// The margin is lambda_min((M + M^T)/2).
template <int N, class M>
ConditionSpec positive_definite(ConditionInfo info, DomainBox domain, M m) {
  ConditionSpec c = detail::base(std::move(info), ConditionKind::PositiveDefinite, std::move(domain));
  c.margin = [m](const Eigen::VectorXd& z) { return lambda_min_sym(Eigen::MatrixXd(m(detail::fixed<N>(z)))); };
  c.enclose = [m](const IVec& z) { return lambda_min_enclosure(detail::to_imat(m(detail::fixed<N>(z)))); };
  c.matrix = [m](const Eigen::VectorXd& z) { return Eigen::MatrixXd(m(detail::fixed<N>(z))); };
  return c;
}

/// Gamma(z) nonsingular over the domain (square); margin sigma_min(Gamma),
/// certified through lambda_min(Gamma^T Gamma) = sigma_min^2.
template <int N, class M>
ConditionSpec nonsingular(ConditionInfo info, DomainBox domain, M m) {
  ConditionSpec c = detail::base(std::move(info), ConditionKind::Nonsingular, std::move(domain));
  c.margin = [m](const Eigen::VectorXd& z) {
    const Eigen::MatrixXd G = m(detail::fixed<N>(z));
    return Eigen::JacobiSVD<Eigen::MatrixXd>(G).singularValues().minCoeff();
  };
  c.enclose = [m](const IVec& z) {
    const IMat G = detail::to_imat(m(detail::fixed<N>(z)));
    const Interval l = lambda_min_enclosure(product(G.transpose(), G));
    double lower = l.lo > 0.0 ? interval_detail::down(std::sqrt(l.lo)) : 0.0;
    // square: sigma_min = |det| / (product of the others) >= |det| / ||G||_F^(n-1)
    if (G.rows() == G.cols() && G.rows() <= 4) {
      const Interval d = abs(det_enclosure(G));
      Interval fro = 0.0;
      for (Eigen::Index i = 0; i < G.rows(); ++i)
        for (Eigen::Index j = 0; j < G.cols(); ++j) fro += square(G(i, j));
      const Interval f = sqrt(fro);
      Interval pw = 1.0;
      for (Eigen::Index k = 1; k < G.rows(); ++k) pw *= Interval(f.hi);
      if (d.lo > 0.0) lower = std::max(lower, (Interval(d.lo) / pw).lo);
    }
    return Interval(lower, l.hi > 0.0 ? interval_detail::up(std::sqrt(l.hi)) : 0.0);
  };
  c.det = [m](const IVec& z) { return det_enclosure(detail::to_imat(m(detail::fixed<N>(z)))); };
  return c;
}

/// sup_z f(z) over the domain: `certify` gives an enclosure [lower, upper]
/// (lower from the best point, upper from the boxes); the "margin" is -f, so
/// the same branch and bound works on it.
template <int N, class F>
ConditionSpec supremum(ConditionInfo info, DomainBox domain, F f) {
  ConditionSpec c = detail::base(std::move(info), ConditionKind::Supremum, std::move(domain));
  c.margin = [f](const Eigen::VectorXd& z) { return -static_cast<double>(f(detail::fixed<N>(z))); };
  c.enclose = [f](const IVec& z) { return -Interval(f(detail::fixed<N>(z))); };
  return c;
}

/// sup_z f(z) <= bound, for a constant the design uses in place of the
/// supremum (beta_i of (8.18)): the sampled search checks the bound at every
/// sample (margin (bound - f)/|bound|, relative), the certifier encloses the
/// supremum and compares (ConditionSpec::bound).
template <int N, class F>
ConditionSpec supremum_bound(ConditionInfo info, DomainBox domain, double bound, F f) {
  ConditionSpec c = supremum<N>(std::move(info), std::move(domain), std::move(f));
  c.bound = bound;
  return c;
}

/// A fact without a domain (a property of constant matrices, say): the
/// domain has no coordinates, and `g(zero)` is the margin, zero being 0.0 or
/// Interval(0) (it only selects the scalar).
template <class G>
ConditionSpec fact(ConditionInfo info, G g) {
  ConditionSpec c = detail::base(std::move(info), ConditionKind::Inequality, DomainBox{{}, {}, Eigen::VectorXd(0), Eigen::VectorXd(0)});
  c.margin = [g](const Eigen::VectorXd&) { return static_cast<double>(g(0.0)); };
  c.enclose = [g](const IVec&) { return Interval(g(Interval(0.0))); };
  return c;
}

/// Hurwitz stability of a constant A (n <= 3) by Routh-Hurwitz on its
/// characteristic polynomial s^n + a1 s^(n-1) + ... + an, in intervals:
/// margin min(a1, ..., an, a1 a2 - a3) (> 0 iff Hurwitz). With Q > 0 it
/// proves that A^T P + P A = -Q has a unique solution P > 0 (Lyapunov).
ConditionSpec hurwitz(ConditionInfo info, const Eigen::MatrixXd& A);
/// (A, B) controllable, one input: |det [B, AB, ..., A^(n-1) B]| > 0, in
/// intervals (an A = a I gives an exact 0: refuted for certain).
ConditionSpec controllable_single_input(ConditionInfo info, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B);

// ---- a sampled linear loop: a plant x' = A x + B u held by a zero-order hold ----
/// E = exp([A B; 0 0] Ts) (Van Loan): its top rows are [A_d B_d].
Eigen::MatrixXd zoh_map(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double Ts);
/// An enclosure of the same E (expm_enclosure of the interval [A B; 0 0] Ts).
IMat zoh_map_enclosure(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double Ts);
/// 1 - rho(Phi), rho the spectral radius.
double schur_margin(const Eigen::MatrixXd& Phi);
/// An enclosure of 1 - rho(Phi) valid for every Phi in `Phi`, from the Stein
/// equation's P (Phi_c^T P Phi_c - P = -I for the midpoint, in double: any
/// symmetric P serves) and Q = P - Phi^T P Phi over the enclosure. With
/// lambda_min(Q) >= q > 0 (else: the whole line), V = x^T P x along Phi says:
/// P > 0 gives rho^2 <= 1 - q/lambda_max(P), so 1 - rho >= 1 - sqrt(1 -
/// q/lambda_max(P)) > 0; P with a negative eigenvalue gives rho^2 >= 1 +
/// q/||P||, so 1 - rho <= 1 - sqrt(1 + q/||P||) < 0 (the inertia theorem of
/// the Stein equation: as many eigenvalues outside the unit circle as P has
/// negative ones).
Interval schur_margin_enclosure(const IMat& Phi, const Eigen::MatrixXd& P);
/// P of the Stein equation Phi^T P Phi - P = -I (Kronecker solve, symmetrised).
Eigen::MatrixXd stein_solution(const Eigen::MatrixXd& Phi);

/// The sampled loop Schur stable, max |lambda(Phi)| < 1, declared once: `phi(E)`
/// builds the closed-loop map from E = zoh_map(A, B, Ts) on any scalar (a
/// matrix of double, or of Interval from zoh_map_enclosure). Margin 1 - rho.
template <class Phi>
ConditionSpec sampled_loop_stable(ConditionInfo info, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double Ts,
                                  Phi phi) {
  const Eigen::MatrixXd Phid = phi(zoh_map(A, B, Ts));
  const Eigen::MatrixXd P = stein_solution(Phid);
  return fact(std::move(info), [=](const auto& zero) {
    using S = std::remove_cvref_t<decltype(zero)>;
    if constexpr (std::is_same_v<S, double>)
      return schur_margin(Phid);
    else
      return schur_margin_enclosure(phi(zoh_map_enclosure(A, B, Ts)), P);
  });
}

/// Restrict a condition to the part of its box where h(z) > 0 (h generic in
/// the scalar): the sampled search skips points outside, the certifier boxes
/// outside for certain.
template <int N, class H>
ConditionSpec& restrict_to(ConditionSpec& c, H h) {
  c.region = [h](const Eigen::VectorXd& z) { return static_cast<double>(h(detail::fixed<N>(z))); };
  c.region_enclose = [h](const IVec& z) { return Interval(h(detail::fixed<N>(z))); };
  return c;
}

SupremumEnclosure certify_supremum(const ConditionSpec& c, const CertifyOptions& opt);

/// Lemma 5.1's (5.18): k_i - sum_j sup_x |d phi_i/d x2_j| > 0 for every row
/// i, phi generic in the scalar, R^NX -> R^NU, over the domain. Sampled: the
/// sups from the search (lower bounds: a negative margin is certain); certified
/// by enclosing each sup (certify_supremum): proved when k_i exceeds the sum of
/// the upper ends, refuted when the sum of the lower ends reaches k_i.
template <int NX, int NU, class Phi>
ConditionSpec gain_dominates_slope(ConditionInfo info, DomainBox domain, const Vecd<NU>& K, Phi phi) {
  ConditionSpec c = detail::base(std::move(info), ConditionKind::Inequality, domain);
  std::vector<ConditionSpec> sups;  // sup |d phi_i / d x2_j|, row-major
  for (int i = 0; i < NU; ++i)
    for (int j = 0; j < NU; ++j)
      sups.push_back(supremum<NX>({fmt::format("sup |d phi_{}/d x2_{}|", i + 1, j + 1), "", "", ""}, domain,
                                  [phi, i, j](const auto& x) {
                                    using std::abs;
                                    const auto J = jacobian<NX>([&](const auto& xa) { return phi(xa); }, x);
                                    return abs(J(i, NX - NU + j));
                                  }));
  c.margin = [](const Eigen::VectorXd&) { return NAN; };  // not pointwise: see `custom`
  c.enclose = [](const IVec&) { return Interval::entire(); };
  // sampled: each sup from the search is a lower bound of the true sup, so a
  // negative margin is certain; the worst point is where the largest entry was found
  c.custom_sample = [sups, K](const SamplingOptions& opt) {
    CheckResult<Eigen::Dynamic> r;
    r.worst_margin = INFINITY;
    double largest = -1.0;
    int worst_row = 0;
    std::string sup = "[";
    for (int i = 0; i < NU; ++i) {
      double rowsum = 0.0;
      sup += i ? ", [" : "[";
      for (int j = 0; j < NU; ++j) {
        const auto s = sample(sups[static_cast<std::size_t>(i * NU + j)], opt);
        r.evaluations += s.evaluations;
        r.non_finite += s.non_finite;
        const double v = -s.worst_margin;
        rowsum += v;
        sup += fmt::format("{}{:.4g}", j ? ", " : "", v);
        if (v > largest) {
          largest = v;
          r.worst_point = s.worst_point;
        }
      }
      sup += "]";
      const double m = K(i) - rowsum;  // (5.18), eps -> 0+
      if (std::isnan(m)) ++r.non_finite;
      if (m < r.worst_margin) {
        r.worst_margin = m;
        worst_row = i;
      }
    }
    // a sampled sup is a lower bound of the true one: a negative margin is certain; a sup
    // that was not finite somewhere decides nothing
    const bool finite = std::isfinite(r.worst_margin) && r.non_finite == 0;
    r.verdict = !finite ? (std::isfinite(r.worst_margin) && r.worst_margin <= 0.0 ? Verdict::Fails : Verdict::Unknown)
                        : (r.worst_margin > 0.0 ? Verdict::Holds : Verdict::Fails);
    r.detail = fmt::format("worst row i = {}; sup = {}]", worst_row + 1, sup);
    return r;
  };
  c.custom = [sups, K](const CertifyOptions& opt) {
    CertifyResult r;
    CertifyOptions o = opt;
    o.seconds = opt.seconds / static_cast<double>(sups.size());
    double worst_hi = INFINITY, worst_lo = INFINITY;  // min_i of k_i - sum upper, k_i - sum lower
    std::string rows;
    for (int i = 0; i < NU; ++i) {
      double up = 0.0, lo = 0.0;
      for (int j = 0; j < NU; ++j) {
        const SupremumEnclosure e = certify_supremum(sups[static_cast<std::size_t>(i * NU + j)], o);
        up = interval_detail::up(up + e.upper);
        lo = interval_detail::down(lo + e.lower);
        rows += fmt::format("{}sup|d phi_{}/d x2_{}| in [{:.6g}, {:.6g}]", rows.empty() ? "" : ", ", i + 1, j + 1, e.lower,
                            e.upper);
      }
      worst_hi = std::min(worst_hi, (Interval(K(i)) - Interval(up)).lo);
      worst_lo = std::min(worst_lo, (Interval(K(i)) - Interval(lo)).hi);
    }
    r.certified_lower = worst_hi;
    r.margin_upper = worst_lo;
    r.counterexample_margin = Interval(worst_hi, worst_lo);
    if (worst_hi > 0.0) {
      r.verdict = Certified::Proved;
      r.proved_share = 1.0;
    } else if (worst_lo <= 0.0) {
      r.verdict = Certified::Refuted;
    } else {
      r.verdict = Certified::Undecided;
    }
    r.how = "suprema enclosed by branch and bound: " + rows;
    return r;
  };
  return c;
}

}  // namespace smc::design
