// Synthesis of design parameters (`smc tune`, docs/synthesis.md): the two
// solvers the tuner drives, from the field's libraries.
//   maximise   a box-constrained search of p in [lo, hi] maximising f(p) subject
//              to c_k(p) >= 0, by NLopt (Debian libnlopt-cxx-dev): BOBYQA and
//              COBYLA (derivative-free), MMA and SLSQP (gradient-based; the
//              gradient of a black-box f by forward differences, docs/synthesis.md
//              says why not autodiff), after a quasi-random start over the box
//   lmi_max_min_eigenvalue
//              max t over x in [lo, hi] subject to F_0^k + sum_i x_i F_i^k >= t I
//              for every block k (symmetric), by the SDP solver SDPA (Debian
//              libsdpa-dev): one domain point's LMI per block, the cutting-plane
//              loop of `smc tune --method sdp` adds the points the certifier finds
// Host only (heap, exceptions): not part of the bare-metal layers.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace smc::design {

enum class TuneMethod { Bobyqa, Cobyla, Mma, Slsqp };
const char* to_string(TuneMethod m);

/// One evaluation of the problem: the objective (to maximise) and the
/// constraints (each >= 0 where satisfied). A point where the model cannot be
/// evaluated returns a non-finite objective: the search treats it as infeasible.
struct TunePoint {
  double objective = 0.0;
  std::vector<double> constraints;
};

struct TuneProblem {
  Eigen::VectorXd lo, hi;   // the box (lo < hi, finite)
  Eigen::VectorXd x0;       // a start inside the box (the current design), or empty
  std::function<TunePoint(const Eigen::VectorXd&)> evaluate;
  int constraints = 0;
};

struct TuneOptions {
  TuneMethod method = TuneMethod::Cobyla;
  long max_evaluations = 200;  // in all, the start included
  long start_points = 0;       // quasi-random points over the box first (0: 4 n + 4)
  double seconds = 600.0;
  double xtol_rel = 1e-6;      // of the box's width
  std::function<bool()> stop_requested;  // Ctrl-C: end with the best so far
};

struct TuneHistoryRow {
  long evaluation = 0;
  std::string phase;  // "start" (the quasi-random points) or the method's name
  Eigen::VectorXd x;
  TunePoint value;
  bool feasible = false;
};

struct TuneResult {
  Eigen::VectorXd x;  // the best feasible point (or, with none, the least infeasible)
  TunePoint value;
  bool feasible = false;
  long evaluations = 0;
  std::string stop;  // why the search ended
  std::vector<TuneHistoryRow> history;
};

/// The feasible point of largest objective (a constraint's worst value below 0
/// makes a point infeasible; among infeasible points, the least violation wins).
TuneResult maximise(const TuneProblem& problem, const TuneOptions& options);

/// The point's feasibility and its worst constraint (0 with none).
double worst_constraint(const TunePoint& p);

// ---- SDP ----
struct LmiBlock {
  /// F[0] + sum_i x_i F[i + 1] >= t I; every F symmetric and of one size.
  std::vector<Eigen::MatrixXd> F;
};
struct LmiResult {
  bool solved = false;  // SDPA reports a feasible optimum (pdOPT, or pdFEAS with a small gap)
  Eigen::VectorXd x;
  double t = 0.0;       // the largest smallest eigenvalue
  std::string phase;    // SDPA's phase (pdOPT, pdFEAS, pINF, ...)
  int iterations = 0;
};
/// max t over lo <= x <= hi subject to F_0^k + sum_i x_i F_i^k - t I >= 0 for every block k.
LmiResult lmi_max_min_eigenvalue(const std::vector<LmiBlock>& blocks, const Eigen::VectorXd& lo,
                                 const Eigen::VectorXd& hi);

}  // namespace smc::design
