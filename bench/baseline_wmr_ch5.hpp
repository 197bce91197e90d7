// Hand-written baseline of wmr-ch5-lemniscate-uncertain (docs/cases.md): the
// equations of the case typed out in one place, as an engineer would write
// them without the toolkit, integrated by Boost.Odeint's dense-output Dopri5
// at the case's tolerances onto its output grid, recording the same 22
// columns. The benchmark (bench_loops.cpp) runs it and the toolkit's loop in
// the same process; the ratio of the two is the cost of the generic loop.
//
//   robot (5.33): q' = G(q)(u + phi) + psi_q, G(q) = [[cos th, 0], [sin th, 0], [0, 1]]
//   reference (5.34): q_r' = G(q_r)(v_r, omega_r), from the lemniscate
//     x = sin(2 pi t/6), y = sin(2 pi t/3) (analytic derivatives here)
//   coordinates (5.35): x = T~(th)(q_r - q), x22 wrapped to (-pi, pi]
//   sigma (5.45): (k1 x21, k2 x22 + x1/sqrt(c + x1^2 + x21^2)), J = d sigma/dx by hand
//   law (5.27): u = -Gamma_G^-1 (Gamma_F + (||J|| delta + ||Gamma_G|| mu + eta) sigma/(||sigma|| + eps))
//   bounds (5.43)-(5.44), realisation of docs/cases.md: Psi1 = 0.9 delta tanh(x1/0.05),
//   Psi21 = 0.3 mu sin 5t, phi = 0.5 mu (sin 3t, cos 2t)/sqrt 2, psi_q = -T~(th) (Psi1, Psi21, 0).
#pragma once

#include <array>
#include <cmath>
#include <vector>

#include "baseline_run.hpp"

namespace smc_bench {

struct WmrCh5Baseline {
  // cases/wmr-ch5-lemniscate-uncertain.yaml
  double k1 = 1.0, k2 = 1.0, c = 0.01, eta = 5.0, alpha = 5e-5, eps = 0.01;
  double a1 = 0.9, a2 = 0.3, a3 = 0.5;
  double T = 12.0, output_dt = 1e-3, rtol = 1e-9, atol = 1e-12, h = 1e-4;
  static constexpr double kPi = 3.14159265358979323846;

  using State = std::array<double, 6>;
  static constexpr int kColumns = 22;

  struct Eval {  // everything a step and a row need at (t, s)
    double vr, wr, x[3], delta, mu, Psi1, Psi21, phi[2], sigma[2], u[2];
  };

  static double wrap(double a) {
    a = std::remainder(a, 2.0 * kPi);
    return a <= -kPi ? a + 2.0 * kPi : a;
  }
  /// The largest eigenvalue of the symmetric 2x2 [[a, b], [b, d]].
  static double lambda_max(double a, double b, double d) {
    const double m = 0.5 * (a + d), r = std::hypot(0.5 * (a - d), b);
    return m + r;
  }

  Eval eval(double t, const State& s) const {
    Eval e;
    // reference (5.34)
    const double w1 = 2.0 * kPi / 6.0, w2 = 2.0 * kPi / 3.0;
    const double dx = w1 * std::cos(w1 * t), dy = w2 * std::cos(w2 * t);
    const double ddx = -w1 * w1 * std::sin(w1 * t), ddy = -w2 * w2 * std::sin(w2 * t);
    const double v2 = dx * dx + dy * dy;
    e.vr = std::sqrt(v2);
    e.wr = (dx * ddy - dy * ddx) / v2;
    // coordinates (5.35)
    const double st = std::sin(s[2]), ct = std::cos(s[2]);
    const double ex = s[3] - s[0], ey = s[4] - s[1];
    e.x[0] = -st * ex + ct * ey;
    e.x[1] = ct * ex + st * ey;
    e.x[2] = wrap(s[5] - s[2]);
    const double x1 = e.x[0], x21 = e.x[1], x22 = e.x[2];
    // bounds (5.43)-(5.44) and the realisation
    const double s22 = std::sin(x22), c22 = std::cos(x22);
    const double rr = std::sqrt(x21 * x21 + alpha);
    e.delta = s22 * s22 * rr + 0.1 * std::abs(x1 * x21) * rr;
    e.mu = 0.5 * std::sqrt(x1 * x1 + x21 * x21 + x22 * x22) + 0.6 * std::abs(e.vr * e.wr);
    e.Psi1 = a1 * e.delta * std::tanh(x1 / 0.05);
    e.Psi21 = a2 * e.mu * std::sin(5.0 * t);
    e.phi[0] = a3 * e.mu * std::sin(3.0 * t) / std::sqrt(2.0);
    e.phi[1] = a3 * e.mu * std::cos(2.0 * t) / std::sqrt(2.0);
    // sigma (5.45) and J = d sigma / dx
    const double q = c + x1 * x1 + x21 * x21, rq = 1.0 / std::sqrt(q), rq3 = rq / q;
    e.sigma[0] = k1 * x21;
    e.sigma[1] = k2 * x22 + x1 * rq;
    const double J10 = (c + x21 * x21) * rq3, J11 = -x1 * x21 * rq3;  // J = [[0, k1, 0], [J10, J11, k2]]
    // Gamma_G = J G, G = [[0, -x21], [-1, x1], [0, -1]]; Gamma_F = J F, F = (vr sin x22, vr cos x22, wr)
    const double G00 = -k1, G01 = k1 * x1;
    const double G10 = -J11, G11 = -J10 * x21 + J11 * x1 - k2;
    const double F0 = e.vr * s22, F1 = e.vr * c22, F2 = e.wr;
    const double GF0 = k1 * F1, GF1 = J10 * F0 + J11 * F1 + k2 * F2;
    // ||J||_2, ||Gamma_G||_2 from their 2x2 Gram matrices
    const double nJ = std::sqrt(lambda_max(k1 * k1, k1 * J11, J10 * J10 + J11 * J11 + k2 * k2));
    const double nG = std::sqrt(lambda_max(G00 * G00 + G01 * G01, G00 * G10 + G01 * G11, G10 * G10 + G11 * G11));
    const double ns = std::hypot(e.sigma[0], e.sigma[1]);
    const double gain = nJ * e.delta + nG * e.mu + eta;
    const double w0 = GF0 + gain * e.sigma[0] / (ns + eps), w1r = GF1 + gain * e.sigma[1] / (ns + eps);
    const double det = G00 * G11 - G01 * G10;  // u = -Gamma_G^-1 w (5.27)
    e.u[0] = -(G11 * w0 - G01 * w1r) / det;
    e.u[1] = -(-G10 * w0 + G00 * w1r) / det;
    return e;
  }

  void rhs(const State& s, State& ds, double t) const {
    const Eval e = eval(t, s);
    const double st = std::sin(s[2]), ct = std::cos(s[2]);
    const double v = e.u[0] + e.phi[0], w = e.u[1] + e.phi[1];
    // psi_q = -T~(th) (Psi1, Psi21, 0), T~ = [[-s, c, 0], [c, s, 0], [0, 0, 1]]
    const double p0 = -(-st * e.Psi1 + ct * e.Psi21), p1 = -(ct * e.Psi1 + st * e.Psi21);
    ds[0] = ct * v + p0;
    ds[1] = st * v + p1;
    ds[2] = w;
    const double sr = std::sin(s[5]), cr = std::cos(s[5]);
    ds[3] = cr * e.vr;
    ds[4] = sr * e.vr;
    ds[5] = e.wr;
  }

  void row(double t, const State& s, double* out) const {
    const Eval e = eval(t, s);
    const double v[kColumns] = {t,        s[0],     s[1],     s[2],     s[3],        s[4],    s[5],    e.x[0],
                                e.x[1],   e.x[2],   e.u[0],   e.u[1],   e.sigma[0],  e.sigma[1], e.vr, e.wr,
                                e.Psi1,   e.Psi21,  e.phi[0] - e.Psi21, e.phi[1], e.delta, e.mu};
    for (int k = 0; k < kColumns; ++k) out[k] = v[k];
  }

  /// The run: x0 = the robot's pose of the scenario and the reference's start
  /// pose; returns the table (rows x 22, row-major).
  std::vector<double> run(long* rhs_evaluations = nullptr) const {
    const double w1 = 2.0 * kPi / 6.0, w2 = 2.0 * kPi / 3.0;
    const State s = {-0.3, -0.4, 1.707, 0.0, 0.0, std::atan2(w2, w1)};  // q_r(0) on the curve, heading atan2(y', x')
    return run_on_grid(*this, s, T, output_dt, atol, rtol, h, rhs_evaluations);
  }
};

}  // namespace smc_bench
