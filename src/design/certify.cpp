// The certifier of design/certify.hpp: a branch and bound over the condition's
// domain on the interval scalar, shared by the worker threads, and the
// rigorous matrix tests it needs.
#include "smc/design/certify.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <queue>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>
#include <unsupported/Eigen/MatrixFunctions>

namespace smc::design {

const char* to_string(ConditionKind k) {
  switch (k) {
    case ConditionKind::Inequality: return "inequality";
    case ConditionKind::PositiveDefinite: return "positive definite";
    case ConditionKind::Nonsingular: return "nonsingular";
    case ConditionKind::Supremum: return "supremum";
  }
  return "?";
}

const char* to_string(Certified v) {
  switch (v) {
    case Certified::NotRun: return "not run";
    case Certified::Proved: return "proved";
    case Certified::Refuted: return "refuted";
    case Certified::Undecided: return "undecided";
    case Certified::NotApplicable: return "not certifiable";
  }
  return "?";
}

std::string DomainBox::describe() const {
  std::string s;
  for (int k = 0; k < dims(); ++k) {
    if (k) s += ", ";
    const std::string& u = k < static_cast<int>(units.size()) ? units[static_cast<std::size_t>(k)] : std::string();
    s += fmt::format("{} in [{:.6g}, {:.6g}]{}{}", names[static_cast<std::size_t>(k)], lo(k), hi(k),
                     u.empty() || u == "1" ? "" : " ", u == "1" ? "" : u);
  }
  return s;
}

IVec to_intervals(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  IVec z(lo.size());
  for (Eigen::Index k = 0; k < lo.size(); ++k) z(k) = Interval(lo(k), hi(k));
  return z;
}

double lambda_min_sym(const Eigen::MatrixXd& A) {
  if (!A.allFinite()) return NAN;
  const Eigen::MatrixXd S = 0.5 * (A + A.transpose());
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(S, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
}

namespace {

using interval_detail::down;
using interval_detail::up;

/// Whether the symmetric point matrix B (given exactly as doubles) is
/// positive definite, by a Cholesky factorisation in interval arithmetic:
/// every pivot certainly positive proves it (the exact factorisation of B
/// lies in the interval one).
bool cholesky_proves_pd(const Eigen::MatrixXd& B) {
  const Eigen::Index n = B.rows();
  IMat L = IMat::Zero(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    Interval d = B(j, j);
    for (Eigen::Index k = 0; k < j; ++k) d -= square(L(j, k));
    if (!(d.lo > 0.0)) return false;
    L(j, j) = sqrt(d);
    for (Eigen::Index i = j + 1; i < n; ++i) {
      Interval s = B(i, j);
      for (Eigen::Index k = 0; k < j; ++k) s -= L(i, k) * L(j, k);
      L(i, j) = s / L(j, j);
    }
  }
  return true;
}

}  // namespace

Interval lambda_min_enclosure(const IMat& A) {
  const Eigen::Index n = A.rows();
  if (n == 0 || A.cols() != n) return Interval::entire();
  // the symmetric part, S = (A + A^T)/2 (exactly: halving is exact)
  IMat S(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) {
      const Interval s = A(i, j) + A(j, i);
      S(i, j) = Interval(0.5 * s.lo, 0.5 * s.hi);  // halving is exact, except for subnormal results:
      const auto tiny = [](double v) { return v != 0.0 && std::fabs(v) < 1e-300; };  // halving 0 is exact
      if (tiny(s.lo) || tiny(s.hi)) S(i, j) = Interval(down(0.5 * s.lo), up(0.5 * s.hi));
      if (!S(i, j).is_finite()) return Interval::entire();
    }
  // Every S' in S splits as S' = Z' + E': Z' its off-diagonal entries
  // min(S'_ij, 0) (a Z-matrix, entrywise >= the Z-matrix L of the lower ends
  // min(lo_ij, 0), lo_ii), E' the rest, 0 <= E'_ij <= max(hi_ij, 0). For
  // symmetric Z-matrices Z' >= L entrywise implies lambda_min(Z') >=
  // lambda_min(L) (L - mu I a singular M-matrix, Z' - mu I a Z-matrix above
  // it, hence an M-matrix, hence positive semidefinite: Berman and Plemmons,
  // Nonnegative Matrices in the Mathematical Sciences, ch. 6), so
  //   lambda_min(S') >= lambda_min(L) - ||E||,
  // which for the M of Theorems 6.1, 7.1, 8.1 (off-diagonals <= 0, E = 0)
  // bounds a whole box without the radius of the midpoint test below.
  Eigen::MatrixXd Lz(n, n);
  double e_norm = 0.0;  // ||E||_2 <= max row sum of max(hi_ij, 0), rounded up
  for (Eigen::Index i = 0; i < n; ++i) {
    double row = 0.0;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (i == j) {
        Lz(i, i) = S(i, i).lo;
      } else {
        Lz(i, j) = std::min(S(i, j).lo, 0.0);
        row = up(row + std::max(S(i, j).hi, 0.0));
      }
    }
    e_norm = std::max(e_norm, row);
  }
  // midpoint Mc (symmetric, doubles) and radius R with S in [Mc - R, Mc + R]
  Eigen::MatrixXd Mc(n, n), R(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j <= i; ++j) {
      const double m = S(i, j).mid();
      Mc(i, j) = Mc(j, i) = m;
      R(i, j) = R(j, i) = up(std::max(up(S(i, j).hi - m), up(m - S(i, j).lo)));
    }
  // ||R||_2 <= ||R||_inf for a symmetric R >= 0 (rounded up)
  double rnorm = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    double row = 0.0;
    for (Eigen::Index j = 0; j < n; ++j) row = up(row + R(i, j));
    rnorm = std::max(rnorm, row);
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Mc);
  if (es.info() != Eigen::Success) return Interval::entire();
  const double lam = es.eigenvalues()(0);
  // lower: lambda_min(Mc) > s when Mc - s I is proved positive definite;
  // then lambda_min(S') >= s - ||R||_2 for every S' in S (Weyl)
  /// lambda_min(C) > s_eff for a symmetric point matrix C with (rough) lambda_min lam, or -inf.
  const auto certified_lambda_min = [](const Eigen::MatrixXd& C, double lam0) {
    const double scale = std::max(1.0, C.cwiseAbs().maxCoeff());
    for (double rel : {1e-12, 1e-9, 1e-6, 1e-3}) {
      const double s = lam0 - rel * scale;
      Eigen::MatrixXd B = C;
      for (Eigen::Index i = 0; i < C.rows(); ++i) B(i, i) = C(i, i) - s;  // rounding: B is what is tested, see below
      // the test proves B > 0; B(i,i) = fl(C_ii - s) may differ from C_ii - s,
      // so s is replaced by the s' that B really subtracts, bounded below:
      double s_eff = std::numeric_limits<double>::infinity();
      for (Eigen::Index i = 0; i < C.rows(); ++i) s_eff = std::min(s_eff, (Interval(C(i, i)) - Interval(B(i, i))).lo);
      if (cholesky_proves_pd(B)) return s_eff;  // C = B + diag(C_ii - B_ii) >= B + s_eff I > s_eff I
    }
    return -std::numeric_limits<double>::infinity();
  };
  double lower = -std::numeric_limits<double>::infinity();
  const double lm = certified_lambda_min(Mc, lam);
  if (std::isfinite(lm)) lower = (Interval(lm) - Interval(rnorm)).lo;
  {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> el(Lz, Eigen::EigenvaluesOnly);
    if (el.info() == Eigen::Success) {
      const double lz = certified_lambda_min(Lz, el.eigenvalues()(0));
      if (std::isfinite(lz)) lower = std::max(lower, (Interval(lz) - Interval(e_norm)).lo);
    }
  }
  // upper: the Rayleigh quotient of the midpoint's eigenvector bounds lambda_min of every S'
  const Eigen::VectorXd v = es.eigenvectors().col(0);
  IVec vi(n);
  for (Eigen::Index i = 0; i < n; ++i) vi(i) = v(i);
  Interval num = 0.0, den = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    den += square(vi(i));
    for (Eigen::Index j = 0; j < n; ++j) num += vi(i) * S(i, j) * vi(j);
  }
  const Interval q = num / den;
  return Interval(std::min(lower, q.hi), q.hi);
}

namespace {
/// ||M||_inf from above (the largest row sum of |m_ij|, rounded up).
double inf_norm_upper(const IMat& M) {
  double norm = 0.0;
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    Interval row = 0.0;
    for (Eigen::Index j = 0; j < M.cols(); ++j) row += abs(M(i, j));
    norm = std::max(norm, row.hi);
  }
  return norm;
}
}  // namespace

IMat product(const IMat& A, const IMat& B) {
  IMat C(A.rows(), B.cols());
  for (Eigen::Index i = 0; i < A.rows(); ++i)
    for (Eigen::Index j = 0; j < B.cols(); ++j) {
      Interval acc = 0.0;
      for (Eigen::Index k = 0; k < A.cols(); ++k) acc += A(i, k) * B(k, j);
      C(i, j) = acc;
    }
  return C;
}

Eigen::MatrixXd zoh_map(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double Ts) {
  const Eigen::Index n = A.rows(), m = B.cols();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = A * Ts;
  M.topRightCorner(n, m) = B * Ts;
  return M.exp();
}

IMat zoh_map_enclosure(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double Ts) {
  const Eigen::Index n = A.rows(), m = B.cols();
  IMat M = IMat::Constant(n + m, n + m, Interval(0.0));
  const Interval ts(Ts);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) M(i, j) = Interval(A(i, j)) * ts;
    for (Eigen::Index j = 0; j < m; ++j) M(i, n + j) = Interval(B(i, j)) * ts;
  }
  return expm_enclosure(M);
}

double schur_margin(const Eigen::MatrixXd& Phi) {
  return 1.0 - Eigen::EigenSolver<Eigen::MatrixXd>(Phi).eigenvalues().cwiseAbs().maxCoeff();
}

Eigen::MatrixXd stein_solution(const Eigen::MatrixXd& Phi) {
  const Eigen::Index n = Phi.rows();
  // vec(Phi^T P Phi) = (Phi^T kron Phi^T) vec(P)
  Eigen::MatrixXd kron(n * n, n * n);
  for (Eigen::Index a = 0; a < n; ++a)
    for (Eigen::Index b = 0; b < n; ++b) kron.block(n * a, n * b, n, n) = Phi(b, a) * Phi.transpose();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  const Eigen::VectorXd vecP = (kron - Eigen::MatrixXd::Identity(n * n, n * n))
                                   .fullPivLu()
                                   .solve(-Eigen::Map<const Eigen::VectorXd>(I.data(), n * n));
  const Eigen::MatrixXd P = Eigen::Map<const Eigen::MatrixXd>(vecP.data(), n, n);
  return 0.5 * (P + P.transpose());
}

Interval schur_margin_enclosure(const IMat& Phi, const Eigen::MatrixXd& P) {
  const IMat Pi = detail::to_imat(P);
  const IMat Q = Pi - product(product(Phi.transpose(), Pi), Phi);
  const Interval q = lambda_min_enclosure(Q);
  if (!(q.lo > 0.0)) return Interval::entire();  // V does not decrease for certain: nothing decided
  const Interval lp = lambda_min_enclosure(Pi);
  const Interval ql(q.lo);
  const double nrm = inf_norm_upper(Pi);  // >= lambda_max(P) and >= |x^T P x|/|x|^2
  if (lp.lo > 0.0) {  // P > 0: rho^2 <= 1 - q/lambda_max(P)
    const Interval r2 = Interval(1.0) - ql / Interval(nrm);
    return Interval((Interval(1.0) - sqrt(Interval(std::max(0.0, r2.hi)))).lo, 1.0);
  }
  if (lp.hi < 0.0) {  // a negative eigenvalue: rho^2 >= 1 + q/||P||
    const Interval r2 = Interval(1.0) + ql / Interval(nrm);
    return Interval(-std::numeric_limits<double>::infinity(), (Interval(1.0) - sqrt(Interval(r2.lo))).hi);
  }
  return Interval::entire();
}

IMat expm_enclosure(const IMat& M) {
  const Eigen::Index n = M.rows();
  double norm = inf_norm_upper(M);
  if (!std::isfinite(norm)) return IMat::Constant(n, n, Interval::entire());
  int s = 0;
  while (norm > 0.5 && s < 60) {  // scaling: ||M / 2^s|| <= 1/2 (halving is exact)
    norm *= 0.5;
    ++s;
  }
  IMat A = M;
  const double scale = std::ldexp(1.0, -s);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) A(i, j) = A(i, j) * Interval(scale);
  constexpr int kDegree = 20;
  IMat term = IMat::Identity(n, n), sum = IMat::Identity(n, n);
  for (int k = 1; k <= kDegree; ++k) {
    term = product(term, A);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j) {
        term(i, j) = term(i, j) / Interval(static_cast<double>(k));
        sum(i, j) += term(i, j);
      }
  }
  // the remainder sum_{k > 20} A^k/k!: every entry within ||A||^21/21! / (1 - ||A||/22)
  Interval r = Interval(norm);
  Interval fact = 1.0;
  for (int k = 1; k <= kDegree + 1; ++k) fact *= Interval(static_cast<double>(k));
  Interval pw = 1.0;
  for (int k = 0; k <= kDegree; ++k) pw *= r;
  const Interval rem = pw / fact / (Interval(1.0) - r / Interval(kDegree + 2.0));
  // the bound needs ||A|| < 22 (here <= 1/2); a norm the scaling could not
  // bring down (above 2^59) gives no enclosure
  if (norm > 0.5 || !(rem.hi >= 0.0) || !std::isfinite(rem.hi)) return IMat::Constant(n, n, Interval::entire());
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) sum(i, j) += Interval(-rem.hi, rem.hi);
  for (int k = 0; k < s; ++k) sum = product(sum, sum);  // exp(M) = exp(M / 2^s)^(2^s)
  return sum;
}

Interval det_enclosure(const IMat& A) {
  const Eigen::Index n = A.rows();
  if (A.cols() != n) return Interval::entire();
  if (n == 1) return A(0, 0);
  if (n == 2) return A(0, 0) * A(1, 1) - A(0, 1) * A(1, 0);
  if (n > 4) return Interval::entire();
  Interval d = 0.0;
  for (Eigen::Index j = 0; j < n; ++j) {  // expansion along the first row
    IMat minor(n - 1, n - 1);
    for (Eigen::Index r = 1; r < n; ++r)
      for (Eigen::Index c = 0, cc = 0; c < n; ++c)
        if (c != j) minor(r - 1, cc++) = A(r, c);
    const Interval t = A(0, j) * det_enclosure(minor);
    d = (j % 2 == 0) ? d + t : d - t;
  }
  return d;
}

CheckResult<Eigen::Dynamic> sample(const ConditionSpec& c, SamplingOptions opt) {
  if (c.custom_sample) return c.custom_sample(opt);
  if (c.kind == ConditionKind::Supremum && std::isfinite(c.bound)) {  // sup f <= bound: (bound - f)/|bound| >= accept
    const double b = c.bound, scale = std::max(std::fabs(c.bound), 1e-300);
    ConditionSpec rel = c;
    rel.kind = ConditionKind::Inequality;
    rel.bound = NAN;
    rel.accept = opt.accept;  // the relative tolerance is the caller's (a sampled maximum sits at 0)
    rel.margin = [m = c.margin, b, scale](const Eigen::VectorXd& z) { return (b + m(z)) / scale; };  // margin = -f
    return sample(rel, opt);
  }
  // the condition's own threshold (strictly positive, say) wins over a caller's tolerance;
  // a threshold of 0 leaves the caller's (a non-strict condition sampled with accept -1e-12)
  if (c.accept > 0.0) opt.accept = std::max(opt.accept, c.accept);
  // sigma_min >= 0 always: a nonsingularity condition fails where it is 0 to
  // rounding (the pattern search reaches a singular point to about 1e-13;
  // the certifier decides it for certain, by a sign change of det)
  if (c.kind == ConditionKind::Nonsingular) opt.reject = std::max(opt.reject, 1e-12);
  if (c.domain.dims() == 0) {  // a fact: one evaluation
    CheckResult<Eigen::Dynamic> r;
    r.worst_point = Eigen::VectorXd(0);
    r.evaluations = 1;
    r.worst_margin = c.margin(r.worst_point);
    if (!std::isfinite(r.worst_margin)) r.verdict = Verdict::Unknown;
    else if (c.strict ? r.worst_margin > opt.accept : r.worst_margin >= opt.accept) r.verdict = Verdict::Holds;
    else r.verdict = Verdict::Fails;
    return r;
  }
  Box<Eigen::Dynamic> b{c.domain.lo, c.domain.hi};
  if (c.region) {  // outside the region: no constraint on the margin
    const auto& h = c.region;
    const auto& m = c.margin;
    return check_over_box<Eigen::Dynamic>([&](const Eigen::VectorXd& z) { return h(z) > 0.0 ? m(z) : 1e300; }, b, opt);
  }
  return check_over_box<Eigen::Dynamic>(c.margin, b, opt);
}

namespace {

/// An enclosure of the margin, and whether some function in it met an
/// argument outside its domain (then it proves and refutes nothing).
struct Guarded {
  Interval e;
  bool defined = true;
};
Guarded guarded(const std::function<Interval(const IVec&)>& f, const IVec& box) {
  interval_detail::g_outside_domain = false;
  Guarded g{f(box), true};
  g.defined = !interval_detail::g_outside_domain;
  interval_detail::g_outside_domain = false;
  return g;
}

struct Node {
  Eigen::VectorXd lo, hi;
  int depth = 0;
  double key = 0.0;  // the parent's lower bound (the root: -inf)
};
// Shallowest first (the largest boxes: the proved volume grows fastest and
// the queue stays short), then the lowest lower bound (the worst first).
struct ByKey {
  bool operator()(const Node& a, const Node& b) const {
    if (a.depth != b.depth) return a.depth > b.depth;
    return a.key > b.key;
  }
};

double relative_volume(const Node& n, const DomainBox& d) {
  double v = 1.0;
  for (int k = 0; k < d.dims(); ++k) {
    const double w = d.hi(k) - d.lo(k);
    if (w > 0.0) v *= (n.hi(k) - n.lo(k)) / w;
  }
  return v;
}

/// The dimension to bisect: the widest relative to the domain's width.
int split_dim(const Node& n, const DomainBox& d) {
  int best = 0;
  double bw = -1.0;
  for (int k = 0; k < d.dims(); ++k) {
    const double w = d.hi(k) - d.lo(k);
    const double r = w > 0.0 ? (n.hi(k) - n.lo(k)) / w : 0.0;
    if (r > bw) {
      bw = r;
      best = k;
    }
  }
  return best;
}

BoxReport report_of(const Node& n, double lower, double upper) {
  BoxReport b;
  for (Eigen::Index k = 0; k < n.lo.size(); ++k) b.box.emplace_back(n.lo(k), n.hi(k));
  b.lower = lower;
  b.upper = upper;
  return b;
}

/// The shared state of one branch and bound.
struct Search {
  const ConditionSpec& c;
  const CertifyOptions& opt;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  std::mutex m;
  std::condition_variable cv;
  std::priority_queue<Node, std::vector<Node>, ByKey> queue;
  int busy = 0;
  bool stop = false;
  bool budget_hit = false;
  std::exception_ptr error;
  long boxes = 0;
  int max_depth = 0;
  std::vector<BoxReport> open;  // undecided leaves (depth limit) and, at the end, the queue

  Search(const ConditionSpec& cs, const CertifyOptions& o) : c(cs), opt(o) {}
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  /// Run `visit(node) -> children` on the workers until the queue is empty or the budget ends.
  template <class Visit>
  void run(Visit&& visit) {
    const int nthreads = std::max(1, opt.threads);
    auto worker = [&] {
      std::unique_lock<std::mutex> lk(m);
      for (;;) {
        cv.wait(lk, [&] { return stop || !queue.empty() || busy == 0; });
        if (stop || (queue.empty() && busy == 0)) break;
        Node n = queue.top();
        queue.pop();
        ++busy;
        lk.unlock();
        std::vector<Node> children;
        try {
          children = visit(n);
        } catch (...) {  // kept for the caller: a thread must not end in an exception
          lk.lock();
          if (!error) error = std::current_exception();
          stop = true;
          --busy;
          cv.notify_all();
          break;
        }
        lk.lock();
        --busy;
        ++boxes;
        max_depth = std::max(max_depth, n.depth);
        for (auto& ch : children) queue.push(std::move(ch));
        const bool finished = queue.empty() && busy == 0;
        if (!stop && !finished && (boxes >= opt.max_boxes || elapsed() > opt.seconds)) {
          stop = true;
          budget_hit = true;
        }
        cv.notify_all();
      }
      cv.notify_all();
    };
    std::vector<std::thread> pool;
    for (int k = 1; k < nthreads; ++k) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
    if (error) std::rethrow_exception(error);
    while (!queue.empty()) {
      open.push_back(report_of(queue.top(), queue.top().key, NAN));
      queue.pop();
    }
  }
  /// Bisect `n` (whose margin's enclosure is `e`) in the dimension that
  /// matters most: the one whose freezing at its midpoint raises the
  /// enclosure's lower end most, which is what a proof needs, or, for a
  /// supremum (`narrow`), narrows it most (a derivative-free sensitivity: a
  /// coordinate the condition does not depend on is not chosen while another
  /// helps). The widest relative to the domain when no freezing helps (or the
  /// enclosure is unbounded). The extra enclosures are not counted in
  /// `boxes`. Measured on the cases: docs/verification.md.
  std::vector<Node> split(const Node& n, double lower, const Interval& e, bool narrow = false) {
    int k = split_dim(n, c.domain);
    if (opt.sensitive_split && c.domain.dims() > 1 && std::isfinite(e.lo) && std::isfinite(e.hi)) {
      const double W = e.hi - e.lo;
      const IVec box = to_intervals(n.lo, n.hi);
      double best = 1e-3 * W;  // a reduction below this is noise: keep the widest
      for (int q = 0; q < c.domain.dims(); ++q) {
        if (!(n.hi(q) > n.lo(q))) continue;
        IVec b = box;
        b(q) = Interval(0.5 * n.lo(q) + 0.5 * n.hi(q));
        const Guarded g = guarded(c.enclose, b);
        if (!g.defined || !std::isfinite(g.e.lo) || !std::isfinite(g.e.hi)) continue;
        const double red = narrow ? W - (g.e.hi - g.e.lo) : g.e.lo - e.lo;
        if (red > best) {
          best = red;
          k = q;
        }
      }
    }
    const double midk = 0.5 * n.lo(k) + 0.5 * n.hi(k);
    Node a = n, b = n;
    a.hi(k) = midk;
    b.lo(k) = midk;
    a.depth = b.depth = n.depth + 1;
    a.key = b.key = lower;
    return {std::move(a), std::move(b)};
  }
};

Eigen::VectorXd midpoint(const Node& n) { return 0.5 * n.lo + 0.5 * n.hi; }
IVec point(const Eigen::VectorXd& x) { return to_intervals(x, x); }

std::vector<BoxReport> worst(std::vector<BoxReport> v, std::size_t k) {
  std::sort(v.begin(), v.end(), [](const BoxReport& a, const BoxReport& b) { return a.lower < b.lower; });
  if (v.size() > k) v.resize(k);
  return v;
}

/// Two points with det certainly of opposite signs, joined by a segment inside
/// the region (the box is convex; with a region, the two points' bounding box
/// must lie in it for certain): a singular point lies between.
bool det_sign_change(const ConditionSpec& c, CertifyResult& r) {
  if (!c.det) return false;
  const int n = c.domain.dims();
  std::vector<Eigen::VectorXd> pos, neg;
  for (long i = 0; i <= 4000 && (pos.size() < 40 || neg.size() < 40); ++i) {
    Eigen::VectorXd z(n);
    for (int d = 0; d < n; ++d)
      z(d) = c.domain.lo(d) + (c.domain.hi(d) - c.domain.lo(d)) * (i == 0 ? 0.5 : detail::radical_inverse(i, detail::prime(d)));
    if (c.region_enclose && !(c.region_enclose(point(z)).lo > 0.0)) continue;
    const Guarded gz = guarded(c.det, point(z));
    if (!gz.defined) continue;
    const Interval dz = gz.e;
    if (dz.lo > 0.0 && pos.size() < 40) pos.push_back(z);
    if (dz.hi < 0.0 && neg.size() < 40) neg.push_back(z);
  }
  for (const auto& a : pos)
    for (const auto& b : neg) {
      const IVec hullbox = to_intervals(a.cwiseMin(b), a.cwiseMax(b));
      if (c.region_enclose && !(c.region_enclose(hullbox).lo > 0.0)) continue;
      // det continuous on the segment: its enclosure over the segment's box finite and defined (no pole)
      const Guarded dh = guarded(c.det, hullbox);
      if (!dh.defined || !dh.e.is_finite()) continue;
      r.counterexample = a;
      r.counterexample2 = b;
      r.counterexample_margin = Interval(0.0);
      r.how = "det Gamma is certainly > 0 at one point and certainly < 0 at another, joined by a segment inside the "
              "domain: by continuity Gamma is singular at a point of the segment";
      return true;
    }
  return false;
}

}  // namespace

CertifyResult certify(const ConditionSpec& c, const CertifyOptions& opt) {
  CertifyResult r;
  const auto t0 = std::chrono::steady_clock::now();
  auto finish = [&](CertifyResult& res) {
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
  };
  if (c.custom) {
    r = c.custom(opt);
    return finish(r);
  }
  if (c.accept < 0.0) {  // "margin > accept" would not be the condition "margin > 0"
    r.verdict = Certified::NotApplicable;
    r.how = "accept < 0: a proof of margin > accept is not a proof of the condition";
    return finish(r);
  }
  if (c.kind == ConditionKind::Supremum) {
    const SupremumEnclosure e = certify_supremum(c, opt);
    r.supremum = e;
    const double b = c.bound;
    if (!std::isfinite(b)) {
      r.verdict = Certified::NotApplicable;
      r.how = "a supremum: enclosed, not proved";
      return finish(r);
    }
    r.certified_lower = (Interval(b) - Interval(e.upper)).lo;  // bound - sup, enclosed
    r.margin_upper = (Interval(b) - Interval(e.lower)).hi;
    r.counterexample_margin = Interval(std::min(r.certified_lower, r.margin_upper), r.margin_upper);
    if (e.complete && e.upper <= b) {  // sup f <= upper <= bound
      r.verdict = Certified::Proved;
      r.proved_share = 1.0;
      r.how = fmt::format("the supremum's enclosure [{:.9g}, {:.9g}] is at most the bound {:.9g}", e.lower, e.upper, b);
    } else if (e.lower > b) {  // a value attained (enclosed at a point) exceeds the bound
      r.verdict = Certified::Refuted;
      r.how = fmt::format("a value of at least {:.9g} is attained (enclosed at a point), above the bound {:.9g}; the "
                          "supremum is in [{:.9g}, {:.9g}]",
                          e.lower, b, e.lower, e.upper);
    } else {
      r.verdict = Certified::Undecided;
      r.how = fmt::format("the bound {:.9g} is inside the supremum's enclosure [{:.9g}, {:.9g}]", b, e.lower, e.upper);
    }
    return finish(r);
  }
  // 1. a quick sampled search: a counterexample found there is re-checked with intervals
  SamplingOptions so;
  so.grid_per_dim = 3;
  so.max_grid = 729;
  so.strict_grid_cap = true;
  so.quasi_random = opt.sample_points;
  so.refine_iters = 200;
  const auto s = sample(c, so);
  r.margin_upper = s.worst_margin;
  if (std::isfinite(s.worst_margin) && (c.strict ? s.worst_margin <= 0.0 : s.worst_margin < 0.0)) {
    // the grid's last point lo + (hi - lo) may round past hi: clamp into the box
    const Eigen::VectorXd x = s.worst_point.cwiseMax(c.domain.lo).cwiseMin(c.domain.hi);
    const Guarded ge = guarded(c.enclose, point(x));
    const Interval e = ge.e;
    const bool in = !c.region_enclose || c.region_enclose(point(x)).lo > 0.0;
    if (in && ge.defined && (c.strict ? e.hi <= 0.0 : e.hi < 0.0)) {
      r.verdict = Certified::Refuted;
      r.counterexample = x;
      r.counterexample_margin = e;
      r.how = "the margin's interval enclosure at the point found by sampling is below 0";
      return finish(r);
    }
  }
  if (c.kind == ConditionKind::Nonsingular && det_sign_change(c, r)) {
    r.verdict = Certified::Refuted;
    r.margin_upper = 0.0;
    return finish(r);
  }
  // 2. branch and bound
  Search S(c, opt);
  Node root{c.domain.lo, c.domain.hi, 0, -std::numeric_limits<double>::infinity()};
  S.queue.push(root);
  std::mutex rm;  // guards the results below
  double proved_volume = 0.0, certified_lower = std::numeric_limits<double>::infinity();
  double margin_upper = r.margin_upper;
  bool refuted = false;
  S.run([&](const Node& n) -> std::vector<Node> {
    const IVec box = to_intervals(n.lo, n.hi);
    bool inside = true;  // the whole box in the region
    if (c.region_enclose) {
      const Interval h = c.region_enclose(box);
      if (h.hi <= 0.0) {  // outside for certain: nothing to prove here
        std::lock_guard<std::mutex> g(rm);
        proved_volume += relative_volume(n, c.domain);
        return {};
      }
      inside = h.lo > 0.0;
    }
    const Guarded ge = guarded(c.enclose, box);
    const Interval e = ge.e;
    if (ge.defined && std::isfinite(e.lo) && (c.strict ? e.lo > c.accept : e.lo >= c.accept)) {
      std::lock_guard<std::mutex> g(rm);
      proved_volume += relative_volume(n, c.domain);
      certified_lower = std::min(certified_lower, e.lo);
      return {};
    }
    const auto fails = [&](const Interval& v) { return c.strict ? v.hi <= 0.0 : v.hi < 0.0; };
    const Eigen::VectorXd x = midpoint(n);
    const bool x_inside = inside || !c.region_enclose || c.region_enclose(point(x)).lo > 0.0;
    // the box's own enclosure refutes when it is below 0 everywhere (the midpoint is then a point where it fails)
    const Guarded gp = ge.defined && fails(e) && inside ? ge : guarded(c.enclose, point(x));
    const Interval pe = gp.e;
    if (x_inside && gp.defined && fails(pe)) {
      std::lock_guard<std::mutex> g(rm);
      if (!refuted) {
        refuted = true;
        r.counterexample = x;
        r.counterexample_margin = pe;
        r.how = c.strict ? "the margin's interval enclosure at a point of the domain is <= 0"
                         : "the margin's interval enclosure at a point of the domain is below 0";
      }
      std::lock_guard<std::mutex> g2(S.m);
      S.stop = true;
      return {};
    }
    if (x_inside) {
      std::lock_guard<std::mutex> g(rm);
      const double mx = c.margin(x);
      if (std::isfinite(mx)) margin_upper = std::isfinite(margin_upper) ? std::min(margin_upper, mx) : mx;
    }
    if (n.depth >= opt.max_depth || c.domain.dims() == 0) {
      std::lock_guard<std::mutex> g(S.m);
      S.open.push_back(report_of(n, e.lo, e.hi));
      return {};
    }
    return S.split(n, e.lo, e);
  });
  r.boxes = S.boxes;
  r.max_depth = S.max_depth;
  r.proved_share = std::min(1.0, proved_volume);
  r.certified_lower = std::isfinite(certified_lower) ? certified_lower : NAN;
  r.margin_upper = margin_upper;
  if (refuted) {
    r.verdict = Certified::Refuted;
  } else if (S.open.empty() && !S.budget_hit) {
    r.verdict = Certified::Proved;
    r.proved_share = 1.0;
    r.how = fmt::format("every one of the boxes has an interval enclosure of the margin above {}", c.accept);
  } else {
    r.verdict = Certified::Undecided;
    r.worst_boxes = worst(S.open, 5);
    r.how = S.budget_hit ? "the budget ended with boxes left" : "boxes at the depth limit remain undecided";
  }
  return finish(r);
}

ConditionSpec hurwitz(ConditionInfo info, const Eigen::MatrixXd& A) {
  const Eigen::Index n = A.rows();
  if (n < 1 || n > 3 || A.cols() != n) throw std::invalid_argument("hurwitz: a square A of size 1 to 3");
  const Eigen::MatrixXd Ad = A;
  return fact(std::move(info), [Ad](const auto& zero) {
    using S = std::remove_cvref_t<decltype(zero)>;
    const auto a = [&](Eigen::Index i, Eigen::Index j) { return S(Ad(i, j)); };
    const auto min = [](const S& x, const S& y) -> S {
      if constexpr (std::is_same_v<S, double>)
        return std::min(x, y);
      else
        return smc::min(x, y);
    };
    if (Ad.rows() == 1) return S(-a(0, 0));
    if (Ad.rows() == 2) {
      const S a1 = -(a(0, 0) + a(1, 1)), a2 = a(0, 0) * a(1, 1) - a(0, 1) * a(1, 0);
      return S(min(a1, a2));
    }
    // 3x3: a1 = -trace, a2 = sum of principal 2x2 minors, a3 = -det
    const S a1 = -(a(0, 0) + a(1, 1) + a(2, 2));
    const S a2 = (a(0, 0) * a(1, 1) - a(0, 1) * a(1, 0)) + (a(0, 0) * a(2, 2) - a(0, 2) * a(2, 0)) +
                 (a(1, 1) * a(2, 2) - a(1, 2) * a(2, 1));
    const S det = a(0, 0) * (a(1, 1) * a(2, 2) - a(1, 2) * a(2, 1)) - a(0, 1) * (a(1, 0) * a(2, 2) - a(1, 2) * a(2, 0)) +
                  a(0, 2) * (a(1, 0) * a(2, 1) - a(1, 1) * a(2, 0));
    const S a3 = -det;
    return S(min(min(a1, a3), S(a1 * a2 - a3)));
  });
}

ConditionSpec controllable_single_input(ConditionInfo info, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  const Eigen::Index n = A.rows();
  if (B.cols() != 1 || B.rows() != n || n > 4) throw std::invalid_argument("controllable_single_input: n <= 4, one input");
  const Eigen::MatrixXd Ad = A, Bd = B;
  return fact(std::move(info), [Ad, Bd](const auto& zero) {
    using S = std::remove_cvref_t<decltype(zero)>;
    const Eigen::Index m = Ad.rows();
    Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> C(m, m), As(m, m);
    for (Eigen::Index i = 0; i < m; ++i)
      for (Eigen::Index j = 0; j < m; ++j) As(i, j) = S(Ad(i, j));
    Eigen::Matrix<S, Eigen::Dynamic, 1> v(m);
    for (Eigen::Index i = 0; i < m; ++i) v(i) = S(Bd(i, 0));
    for (Eigen::Index k = 0; k < m; ++k) {
      C.col(k) = v;
      Eigen::Matrix<S, Eigen::Dynamic, 1> w(m);  // A v by hand: Eigen's dynamic product needs == on S
      for (Eigen::Index i = 0; i < m; ++i) {
        S acc = S(0.0);
        for (Eigen::Index j = 0; j < m; ++j) acc += As(i, j) * v(j);
        w(i) = acc;
      }
      v = w;
    }
    if constexpr (std::is_same_v<S, double>)
      return std::abs(C.determinant());
    else
      return abs(det_enclosure(C));
  });
}

SupremumEnclosure certify_supremum(const ConditionSpec& c, const CertifyOptions& opt) {
  // maximise f = -margin: prune boxes whose enclosure of f lies below the best point's
  SupremumEnclosure out;
  Search S(c, opt);
  Node root{c.domain.lo, c.domain.hi, 0, -std::numeric_limits<double>::infinity()};
  S.queue.push(root);
  std::mutex rm;
  double best = -std::numeric_limits<double>::infinity();  // a rigorous lower bound of sup f
  S.run([&](const Node& n) -> std::vector<Node> {
    const IVec box = to_intervals(n.lo, n.hi);
    if (c.region_enclose && c.region_enclose(box).hi <= 0.0) return {};  // outside the region
    const Guarded gf = guarded(c.enclose, box);
    const Interval f = gf.defined ? -gf.e : Interval::entire();
    const Eigen::VectorXd x = midpoint(n);
    const Guarded gp = guarded(c.enclose, point(x));
    const bool x_in = !c.region_enclose || c.region_enclose(point(x)).lo > 0.0;
    const Interval fp = -gp.e;
    double b;
    {
      std::lock_guard<std::mutex> g(rm);
      if (x_in && gp.defined && fp.lo > best) best = fp.lo;  // a value attained in the region: a lower bound of sup
      b = best;
    }
    if (f.hi <= b) return {};  // nothing above the best here
    const double tol = 1e-9 * std::max(1.0, std::fabs(b));
    if (f.hi - b <= tol || n.depth >= opt.max_depth) {
      std::lock_guard<std::mutex> g(S.m);
      S.open.push_back(report_of(n, -f.hi, -f.lo));  // in margin terms
      return {};
    }
    return S.split(n, -f.hi, f, true);  // key: the margin's lower bound = -(f's upper), lowest first = largest f first
  });
  double upper = best;
  for (const auto& o : S.open) {  // o.lower: margin lower = -f upper (or the parent's)
    const double u = -o.lower;
    upper = std::isnan(u) ? std::numeric_limits<double>::infinity() : std::max(upper, u);  // NaN: no bound there
  }
  out.lower = best;
  out.upper = upper;
  out.complete = std::isfinite(upper);
  return out;
}

}  // namespace smc::design
