// The solvers of `smc tune` (design/synthesis.hpp): NLopt for the search over
// a box, SDPA for the linear matrix inequalities.
#include "smc/design/synthesis.hpp"
#include "smc/design/domain_check.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <stdexcept>

#include <fcntl.h>
#include <unistd.h>

#include <fmt/format.h>
#include <nlopt.hpp>
#include <sdpa_call.h>

namespace smc::design {

const char* to_string(TuneMethod m) {
  switch (m) {
    case TuneMethod::Bobyqa: return "bobyqa";
    case TuneMethod::Cobyla: return "cobyla";
    case TuneMethod::Mma: return "mma";
    case TuneMethod::Slsqp: return "slsqp";
  }
  return "?";
}

double worst_constraint(const TunePoint& p) {
  double w = 0.0;
  for (double c : p.constraints) w = std::min(w, std::isnan(c) ? -INFINITY : c);
  return w;
}

namespace {

bool feasible(const TunePoint& p) { return std::isfinite(p.objective) && worst_constraint(p) >= 0.0; }

/// a better than b: feasible beats infeasible; among feasible, the larger
/// objective; among infeasible, the smaller violation.
bool better(const TunePoint& a, const TunePoint& b) {
  const bool fa = feasible(a), fb = feasible(b);
  if (fa != fb) return fa;
  if (fa) return a.objective > b.objective;
  const double va = std::isfinite(a.objective) ? worst_constraint(a) : -INFINITY;
  const double vb = std::isfinite(b.objective) ? worst_constraint(b) : -INFINITY;
  return va > vb;
}

constexpr int kMaxKeys = 16;  // Halton's sequence in the first 16 primes (design/domain_check.hpp)
constexpr double kBad = -1e30;  // what NLopt sees of a point the model cannot evaluate

struct Search {
  Search(const TuneProblem& p, const TuneOptions& o) : pb(p), opt(o) {}
  const TuneProblem& pb;
  const TuneOptions& opt;
  TuneResult res;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  std::map<std::vector<double>, TunePoint> memo;  // NLopt asks the objective and each constraint at one x
  std::map<std::vector<double>, std::vector<Eigen::VectorXd>> grads;
  std::string phase = "start";

  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  bool out_of_budget() const {
    return res.evaluations >= opt.max_evaluations || elapsed() >= opt.seconds ||
           (opt.stop_requested && opt.stop_requested());
  }
  const TunePoint& at(const Eigen::VectorXd& x) {
    std::vector<double> key(x.data(), x.data() + x.size());
    auto it = memo.find(key);
    if (it != memo.end()) return it->second;
    if (out_of_budget()) throw nlopt::forced_stop();
    TunePoint p = pb.evaluate(x);
    if (static_cast<int>(p.constraints.size()) != pb.constraints)
      throw std::logic_error("tune: the evaluation returned the wrong number of constraints");
    ++res.evaluations;
    TuneHistoryRow row{res.evaluations, phase, x, p, feasible(p)};
    res.history.push_back(row);
    if (res.history.size() == 1 || better(p, res.value)) {
      res.value = p;
      res.x = x;
      res.feasible = feasible(p);
    }
    return memo.emplace(std::move(key), std::move(p)).first->second;
  }
  static double finite_or_bad(double v) { return std::isfinite(v) ? v : kBad; }
  /// Forward differences of the objective (row 0) and the constraints, inside the box.
  const std::vector<Eigen::VectorXd>& gradient(const Eigen::VectorXd& x) {
    std::vector<double> key(x.data(), x.data() + x.size());
    auto it = grads.find(key);
    if (it != grads.end()) return it->second;
    const TunePoint f0 = at(x);
    const int n = static_cast<int>(x.size());
    std::vector<Eigen::VectorXd> g(static_cast<std::size_t>(pb.constraints + 1), Eigen::VectorXd::Zero(n));
    for (int i = 0; i < n; ++i) {
      double h = 1e-6 * (pb.hi(i) - pb.lo(i));
      Eigen::VectorXd xi = x;
      if (xi(i) + h > pb.hi(i)) h = -h;
      xi(i) += h;
      const TunePoint fi = at(xi);
      g[0](i) = (finite_or_bad(fi.objective) - finite_or_bad(f0.objective)) / h;
      for (int k = 0; k < pb.constraints; ++k)
        g[static_cast<std::size_t>(k + 1)](i) =
            (finite_or_bad(fi.constraints[static_cast<std::size_t>(k)]) -
             finite_or_bad(f0.constraints[static_cast<std::size_t>(k)])) / h;
    }
    return grads.emplace(std::move(key), std::move(g)).first->second;
  }
};

struct ConstraintData {
  Search* s;
  int k;
};

double objective_cb(unsigned n, const double* x, double* grad, void* data) {
  auto* s = static_cast<Search*>(data);
  const Eigen::VectorXd xv = Eigen::Map<const Eigen::VectorXd>(x, n);
  const double v = Search::finite_or_bad(s->at(xv).objective);
  if (grad) {
    const auto& g = s->gradient(xv);
    for (unsigned i = 0; i < n; ++i) grad[i] = g[0](i);
  }
  return v;
}

double constraint_cb(unsigned n, const double* x, double* grad, void* data) {
  auto* d = static_cast<ConstraintData*>(data);
  const Eigen::VectorXd xv = Eigen::Map<const Eigen::VectorXd>(x, n);
  const TunePoint& p = d->s->at(xv);
  // NLopt's constraints are fc(x) <= 0; ours c(x) >= 0
  const double v = -Search::finite_or_bad(p.constraints[static_cast<std::size_t>(d->k)]);
  if (grad) {
    const auto& g = d->s->gradient(xv);
    for (unsigned i = 0; i < n; ++i) grad[i] = -g[static_cast<std::size_t>(d->k + 1)](i);
  }
  return v;
}

nlopt::algorithm algorithm_of(TuneMethod m) {
  switch (m) {
    case TuneMethod::Bobyqa: return nlopt::LN_BOBYQA;
    case TuneMethod::Cobyla: return nlopt::LN_COBYLA;
    case TuneMethod::Mma: return nlopt::LD_MMA;
    case TuneMethod::Slsqp: return nlopt::LD_SLSQP;
  }
  return nlopt::LN_COBYLA;
}

}  // namespace

TuneResult maximise(const TuneProblem& pb, const TuneOptions& opt) {
  const int n = static_cast<int>(pb.lo.size());
  if (n == 0 || pb.hi.size() != n) throw std::invalid_argument("tune: the box needs lo and hi of one size >= 1");
  for (int i = 0; i < n; ++i)
    if (!(std::isfinite(pb.lo(i)) && std::isfinite(pb.hi(i)) && pb.lo(i) < pb.hi(i)))
      throw std::invalid_argument(fmt::format("tune: coordinate {} of the box is not lo < hi", i + 1));
  if (n > kMaxKeys) throw std::invalid_argument(fmt::format("tune: at most {} parameters", kMaxKeys));
  Search s(pb, opt);
  try {
    // 1. quasi-random points over the box (the current design first): a local
    //    method started from the best of them does not stop at the first local
    //    optimum it meets as easily
    if (pb.x0.size() == n && ((pb.x0.array() >= pb.lo.array()) && (pb.x0.array() <= pb.hi.array())).all()) s.at(pb.x0);
    const long starts = opt.start_points > 0 ? opt.start_points : 4L * n + 4L;
    for (long k = 1; k <= starts; ++k) {
      Eigen::VectorXd x(n);
      for (int i = 0; i < n; ++i)
        x(i) = pb.lo(i) + detail::radical_inverse(k, detail::prime(i)) * (pb.hi(i) - pb.lo(i));
      s.at(x);
    }
    // 2. the local method from the best point
    s.phase = to_string(opt.method);
    const bool bobyqa_with_constraints = opt.method == TuneMethod::Bobyqa && pb.constraints > 0;
    nlopt::opt o(bobyqa_with_constraints ? nlopt::AUGLAG : algorithm_of(opt.method), static_cast<unsigned>(n));
    if (bobyqa_with_constraints) {  // BOBYQA takes bounds only: an augmented Lagrangian carries the constraints
      nlopt::opt local(nlopt::LN_BOBYQA, static_cast<unsigned>(n));
      local.set_xtol_rel(opt.xtol_rel);
      o.set_local_optimizer(local);
    }
    o.set_lower_bounds(std::vector<double>(pb.lo.data(), pb.lo.data() + n));
    o.set_upper_bounds(std::vector<double>(pb.hi.data(), pb.hi.data() + n));
    o.set_max_objective(objective_cb, &s);
    std::vector<ConstraintData> cd;
    cd.reserve(static_cast<std::size_t>(pb.constraints));
    for (int k = 0; k < pb.constraints; ++k) cd.push_back({&s, k});
    for (auto& d : cd) o.add_inequality_constraint(constraint_cb, &d, 1e-12);
    Eigen::VectorXd w = (pb.hi - pb.lo);
    o.set_xtol_abs(std::vector<double>(static_cast<std::size_t>(n), 0.0));
    std::vector<double> xtol(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) xtol[static_cast<std::size_t>(i)] = opt.xtol_rel * w(i);
    o.set_xtol_abs(xtol);
    // initial step: a tenth of the box (COBYLA's and BOBYQA's trust region)
    std::vector<double> dx(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) dx[static_cast<std::size_t>(i)] = 0.1 * w(i);
    o.set_initial_step(dx);
    std::vector<double> x(s.res.x.data(), s.res.x.data() + n);
    double f = 0.0;
    const nlopt::result r = o.optimize(x, f);
    s.res.stop = fmt::format("{} converged ({})", to_string(opt.method),
                             r == nlopt::XTOL_REACHED   ? "step below xtol"
                             : r == nlopt::FTOL_REACHED ? "objective change below ftol"
                             : r == nlopt::MAXEVAL_REACHED ? "evaluations"
                                                            : "success");
  } catch (const nlopt::forced_stop&) {
    s.res.stop = opt.stop_requested && opt.stop_requested() ? "interrupted"
                 : s.res.evaluations >= opt.max_evaluations ? fmt::format("budget of {} evaluations used", opt.max_evaluations)
                                                            : fmt::format("budget of {:g} s used", opt.seconds);
  } catch (const nlopt::roundoff_limited&) {
    s.res.stop = fmt::format("{} stopped: limited by roundoff", to_string(opt.method));
  } catch (const std::runtime_error& e) {
    // NLopt's generic failure (NLOPT_FAILURE) is a runtime_error; a model's own errors
    // are caught in `evaluate`: keep the best point found so far either way
    if (s.res.history.empty()) throw;
    s.res.stop = fmt::format("{} failed ({}): the best point so far", to_string(opt.method), e.what());
  }
  return s.res;
}

// ---- SDPA ----
namespace {

/// SDPA prints warnings ("Strange behavior : primal < dual") to stdout, which
/// is smc's report: point stdout at /dev/null while it runs.
class QuietStdout {
 public:
  QuietStdout() {
    std::fflush(stdout);
    saved_ = ::dup(STDOUT_FILENO);
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) {
      ::dup2(null, STDOUT_FILENO);
      ::close(null);
    }
  }
  ~QuietStdout() {
    std::fflush(stdout);
    if (saved_ >= 0) {
      ::dup2(saved_, STDOUT_FILENO);
      ::close(saved_);
    }
  }
  QuietStdout(const QuietStdout&) = delete;
  QuietStdout& operator=(const QuietStdout&) = delete;

 private:
  int saved_ = -1;
};

}  // namespace

LmiResult lmi_max_min_eigenvalue(const std::vector<LmiBlock>& blocks, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  const int n = static_cast<int>(lo.size());
  if (n == 0 || hi.size() != n) throw std::invalid_argument("lmi: the box needs lo and hi of one size >= 1");
  if (blocks.empty()) throw std::invalid_argument("lmi: no blocks");
  for (const auto& b : blocks) {
    if (static_cast<int>(b.F.size()) != n + 1) throw std::invalid_argument("lmi: a block needs F_0, ..., F_n");
    for (const auto& F : b.F)
      if (F.rows() != b.F[0].rows() || F.cols() != F.rows() || !F.allFinite())
        throw std::invalid_argument("lmi: the F of a block must be finite, square and of one size");
  }
  // SDPA's primal: min c^T y subject to sum_k y_k G_k - G_0 >= 0 (block
  // diagonal); y = (x, t), c = (0, -1): max t. Block 1 is the box (an LP
  // block: x_i - lo_i >= 0, hi_i - x_i >= 0), blocks 2... the LMIs.
  const int m = n + 1;
  LmiResult res;
  SDPA p;
  p.setParameterType(SDPA::PARAMETER_DEFAULT);
  p.setDisplay(nullptr);
  p.inputConstraintNumber(m);
  p.inputBlockNumber(static_cast<int>(blocks.size()) + 1);
  p.inputBlockSize(1, 2 * n);
  p.inputBlockType(1, SDPA::LP);
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    p.inputBlockSize(static_cast<int>(b) + 2, static_cast<int>(blocks[b].F[0].rows()));
    p.inputBlockType(static_cast<int>(b) + 2, SDPA::SDP);
  }
  p.initializeUpperTriangleSpace();
  p.inputCVec(m, -1.0);
  for (int i = 0; i < n; ++i) {
    p.inputElement(i + 1, 1, i + 1, i + 1, 1.0);
    if (lo(i) != 0.0) p.inputElement(0, 1, i + 1, i + 1, lo(i));
    p.inputElement(i + 1, 1, n + i + 1, n + i + 1, -1.0);
    if (hi(i) != 0.0) p.inputElement(0, 1, n + i + 1, n + i + 1, -hi(i));
  }
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    const int l = static_cast<int>(b) + 2;
    const auto& F = blocks[b].F;
    const int s = static_cast<int>(F[0].rows());
    for (int r = 0; r < s; ++r) {
      for (int c = r; c < s; ++c) {
        const double f0 = 0.5 * (F[0](r, c) + F[0](c, r));
        if (f0 != 0.0) p.inputElement(0, l, r + 1, c + 1, -f0);
        for (int i = 0; i < n; ++i) {
          const double fi = 0.5 * (F[static_cast<std::size_t>(i + 1)](r, c) + F[static_cast<std::size_t>(i + 1)](c, r));
          if (fi != 0.0) p.inputElement(i + 1, l, r + 1, c + 1, fi);
        }
      }
      p.inputElement(m, l, r + 1, r + 1, -1.0);  // - t I
    }
  }
  {
    QuietStdout quiet;
    p.initializeUpperTriangle();
    p.initializeSolve();
    p.solve();
  }
  char phase[64] = {};
  p.getPhaseString(phase);
  res.phase = phase;
  res.phase.erase(res.phase.find_last_not_of(' ') + 1);
  const SDPA::PhaseType ph = p.getPhaseValue();
  const double* y = p.getResultXVec();
  res.x = Eigen::Map<const Eigen::VectorXd>(y, n);
  res.t = y[n];
  res.iterations = p.getIteration();
  const double gap = std::abs(p.getPrimalObj() - p.getDualObj()) / std::max(1.0, std::abs(p.getPrimalObj()));
  res.solved = ph == SDPA::pdOPT || (ph == SDPA::pdFEAS && gap < 1e-5);
  // the solution inside the box (an interior-point method's rounding)
  for (int i = 0; i < n; ++i) res.x(i) = std::clamp(res.x(i), lo(i), hi(i));
  p.terminate();
  return res;
}

}  // namespace smc::design
