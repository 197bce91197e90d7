// A pendulum under sliding mode control, written against an installed smc
// (find_package(smc): smc::sim, smc::design). Nothing here is from the
// thesis's cases: the plant, the sliding function, the law and the
// condition are the user's own.
//
//   plant       th'' = -(g/l) sin th - b th' + u/(m l^2) + d(t),
//               b in [b0 - db, b0 + db] (unknown), |d| <= D
//   surface     s = c th + th', c from lqr on the reduced system th' = v
//   law         u = m l^2 ((g/l) sin th + b0 th' - c th' - k sat(s/eps)),
//               k = D + 1.1 eta + db |th'|_max   (bounds the worst case)
//   reaching    s s' <= -eta |s| outside |s| < eps, for every b and d:
//               s' = -k sat(s/eps) + (b0 - b) th' + d
//
// Exit 0 when the reaching condition holds over the box and the simulated
// run reaches |s| <= eps within (|s0| - eps)/eta; 1 otherwise.
#include <cmath>
#include <cstdio>
#include <string>

#include <Eigen/Dense>

#include "smc/design/domain_check.hpp"
#include "smc/design/linear.hpp"
#include "smc/sim/output.hpp"
#include "smc/sim/simulate.hpp"

namespace {

struct Params {
  double g = 9.81, l = 0.5, m = 0.2;
  double b0 = 0.3, db = 0.1;  // friction: nominal, uncertainty
  double D = 0.5;             // disturbance bound
  double eta = 1.0, eps = 0.02;  // the reaching rate claimed and checked
  double eta_law = 1.1;          // the rate the law is designed for (a 10 % reserve)
  double w_max = 4.0;         // |th'| over the box below
  double c = 0.0;             // from lqr
  double k() const { return D + eta_law + db * w_max; }
};

double sat(double x) { return std::clamp(x, -1.0, 1.0); }

struct PendulumLoop {
  using State = std::array<double, 2>;
  Params p;
  double b_true = 0.38;  // inside [b0 - db, b0 + db]
  double sigma(const State& x) const { return p.c * x[0] + x[1]; }
  double control(const State& x) const {
    const double s = sigma(x);
    return p.m * p.l * p.l * (p.g / p.l * std::sin(x[0]) + p.b0 * x[1] - p.c * x[1] - p.k() * sat(s / p.eps));
  }
  double disturbance(double t) const { return p.D * std::sin(3.0 * t); }

  std::vector<std::string> columns() const { return {"t", "theta", "omega", "s", "u"}; }
  void derivative(double t, const State& x, State& dx) const {
    const double u = control(x);
    dx = {x[1], -p.g / p.l * std::sin(x[0]) - b_true * x[1] + u / (p.m * p.l * p.l) + disturbance(t)};
  }
  smc::sim::LoopStatus sample(double, const State&) { return {}; }
  smc::sim::LoopStatus check(double, const State& x) const {
    if (std::abs(x[1]) > p.w_max) return {smc::sim::StopReason::LeftDomain, "|theta'| <= w_max (the box of the check)", p.w_max - std::abs(x[1])};
    return {};
  }
  bool reached(double, const State& x) const { return std::abs(sigma(x)) <= p.eps; }
  void record(double t, const State& x, double* row) const {
    row[0] = t, row[1] = x[0], row[2] = x[1], row[3] = sigma(x), row[4] = control(x);
  }
};

}  // namespace

int main(int argc, char** argv) {
  Params p;
  // c: lqr on the reduced-order system th' = v (A = 0, B = 1), Q = 4, R = 1 -> c = 2
  const smc::design::LqrSolution lq = smc::design::lqr(Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Ones(1, 1),
                                                       4.0 * Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1));
  p.c = lq.K(0, 0);
  std::printf("sliding function s = %.6g theta + theta' (lqr, pole %.6g)\n", p.c, lq.E[0].real());

  // The reaching condition over the box |theta| <= 1.5, |theta'| <= w_max,
  // worst case over the uncertainty (b at either end, d = D sign(s)):
  // margin = -(s s')/|s| - eta >= 0 outside the boundary layer.
  smc::design::Box<2> box{smc::Vecd<2>(-1.5, -p.w_max), smc::Vecd<2>(1.5, p.w_max)};
  auto margin = [&](const smc::Vecd<2>& x) {
    const double s = p.c * x(0) + x(1);
    if (std::abs(s) < p.eps) return 1e9;  // inside the boundary layer: not claimed
    double worst = -1e300;
    for (double b : {p.b0 - p.db, p.b0 + p.db}) {
      const double sdot = -p.k() * sat(s / p.eps) + (p.b0 - b) * x(1) + p.D * (s > 0 ? 1.0 : -1.0);
      worst = std::max(worst, s * sdot / std::abs(s));
    }
    return -worst - p.eta;
  };
  const auto res = smc::design::check_over_box(margin, box);
  std::printf("reaching condition s s' <= -eta |s|: %s (worst margin %.3g at theta = %.3g, theta' = %.3g; %ld samples)\n",
              smc::design::to_string(res.verdict), res.worst_margin, res.worst_point(0), res.worst_point(1),
              res.evaluations);

  PendulumLoop loop{p};
  const PendulumLoop::State x0{1.0, 0.0};
  smc::sim::SimConfig cfg;
  cfg.T = 5.0;
  cfg.output_dt = 1e-3;
  cfg.rtol = 1e-8;
  cfg.atol = 1e-10;
  const smc::sim::SimResult r = smc::sim::simulate(loop, x0, cfg);
  const double bound = (std::abs(loop.sigma(x0)) - p.eps) / p.eta;
  std::printf("simulated %s: reached |s| <= %.3g at t = %.4g s (bound (|s0| - eps)/eta = %.4g s), final theta = %.3g\n",
              smc::sim::to_string(r.reason), p.eps, r.reaching_time.value_or(NAN), bound, r.at(r.rows - 1, 1));
  if (argc > 1) smc::sim::write_trajectory_csv(argv[1], r);
  const bool ok = res.verdict == smc::design::Verdict::Holds && r.ok() && r.reaching_time && *r.reaching_time <= bound;
  std::printf("%s\n", ok ? "PASS" : "FAIL");
  return ok ? 0 : 1;
}
