// Hand-written baseline of ahs-platoon6 (docs/cases.md): six vehicles
// (3.95)-(3.97) behind a leader at v0, the realisation of the uncertainty
// inside the printed bounds of section 6.5.2, and the decentralised law (6.28)
// of each vehicle, typed out as straight-line code (the printed bound terms
// written as expressions, not walked as a table), integrated by Boost.Odeint's
// dense-output Dopri5 at the case's tolerances onto its output grid with the
// same 59 columns. The design (T of (6.6) by pole placement, the last row of
// T A T^-1, [T B]^b) is an input: a one-off computation, not the loop.
#pragma once

#include <array>
#include <cmath>
#include <vector>

#include "baseline_run.hpp"

namespace smc_bench {

struct PlatoonBaseline {
  static constexpr int N = 6;
  static constexpr int kColumns = 1 + 3 * N + 6 * N + 4;
  using State = std::array<double, 3 * N>;
  // cases/ahs-platoon6.yaml
  double m = 1300.0, Ap = 0.3, d = 100.0, kappa = 0.2, v0 = 20.0, xi_d0 = 1.0, beta = 0.5, eps = 0.05;
  double T_end = 15.0, output_dt = 1e-3, rtol = 1e-7, atol = 1e-9, h = 1e-4;
  // the design (6.6)-(6.7): T, T^-1, the last row (A3, A4) of T A T^-1, B2 = [T B]^b, Xi_ii = (q1, q2) x2^2
  double T[3][3] = {}, Ti[3][3] = {}, A3[2] = {}, A4 = 0.0, B2 = 1.0, q1 = 0.0, q2 = 0.0;

  static double sq(double a) { return a * a; }

  /// x_i (6.62)-(6.64) and z_i = T x_i of every vehicle.
  void coordinates(const State& s, double x[N][3], double z[N][3]) const {
    for (int i = 0; i < N; ++i) {
      const double xi = s[3 * i], v = s[3 * i + 1], f = s[3 * i + 2];
      x[i][0] = xi - (xi_d0 + beta * v);
      x[i][1] = v - v0;
      x[i][2] = (f - Ap * v0 * v0 - d) / 1000.0;
      for (int r = 0; r < 3; ++r) z[i][r] = T[r][0] * x[i][0] + T[r][1] * x[i][1] + T[r][2] * x[i][2];
    }
  }
  /// The printed bounds of section 6.5.2 at z: delta_i^a, delta_i^b (with nu_2),
  /// and mu_from[j] = sum_i mu_ij(z_j), what (6.28) of vehicle j carries.
  static void bounds(const double z[N][3], double da[N], double db[N], double mu_from[N]) {
    double n[N];
    for (int i = 0; i < N; ++i) n[i] = std::sqrt(z[i][0] * z[i][0] + z[i][1] * z[i][1] + z[i][2] * z[i][2]);
    const auto c2 = [](double a) { return sq(std::cos(a)); };
    const auto s2 = [](double a) { return sq(std::sin(a)); };
    da[0] = 0.01 * c2(z[0][1]) * n[0] + 0.008 * s2(z[1][0]) * n[1];
    da[1] = 0.009 * c2(z[1][0]) * n[1] + 0.016 * s2(z[0][2]) * n[0] + 0.0096 * c2(z[2][2]) * n[2];
    da[2] = 0.008 * s2(z[2][1]) * n[2] + 0.007 * c2(z[0][0]) * n[0] + 0.011 * c2(z[1][1]) * n[1] +
            0.0095 * c2(z[3][1]) * n[3];
    da[3] = 0.011 * c2(z[3][0]) * n[3] + 0.012 * c2(z[1][1]) * n[1] + 0.01 * c2(z[2][0]) * n[2] +
            0.0078 * c2(z[4][0]) * n[4];
    da[4] = 0.012 * s2(z[4][0]) * n[4] + 0.016 * c2(z[1][2]) * n[1] + 0.009 * s2(z[3][1]) * n[3] +
            0.0074 * c2(z[5][2]) * n[5];
    da[5] = 0.02 * s2(z[5][2]) * n[5] + 0.0075 * s2(z[0][2]) * n[0] + 0.012 * s2(z[4][0]) * n[4];
    // mu_ij (6.27): target i, source j
    const double m11 = 0.24 * c2(z[0][1]) * n[0], m12 = 0.192 * std::abs(z[1][1]);
    const double m22 = 0.18 * c2(z[1][0]) * n[1], m21 = 0.38 * s2(z[0][2]) * n[0];
    const double m32 = 0.2 * std::abs(z[1][0] + z[1][1]) + 0.1 * std::abs(z[1][2]);
    const double m41 = 0.3 * std::abs(z[0][0] + z[0][2]) + 0.2 * std::abs(z[0][1]);
    const double m45 = 0.6 * std::abs(z[4][0] + z[4][1]) + 0.4 * std::abs(z[4][2]);
    const double m62 = 0.6 * std::abs(z[1][0] + z[1][1]) + 0.4 * std::abs(z[1][2]);
    const double nu2 = 0.32 * s2(z[1][1]) * n[0] + 0.192 * s2(z[1][1] * z[2][2]) * n[2];
    db[0] = m11 + m12;
    db[1] = m22 + m21 + nu2;
    db[2] = m32;
    db[3] = m41 + m45;
    db[4] = 0.0;
    db[5] = m62;
    mu_from[0] = m11 + m21 + m41;
    mu_from[1] = m12 + m22 + m32 + m62;
    mu_from[2] = 0.0;
    mu_from[3] = 0.0;
    mu_from[4] = m45;
    mu_from[5] = 0.0;
  }
  /// rho_i of (6.66)-(6.71) at x_i.
  static double rho(int i, const double x[3]) {
    constexpr double a[N] = {20, 25, 30, 35, 40, 45}, b[N] = {80, 75, 70, 65, 60, 55};
    return a[i] * std::abs(x[0] + x[1]) + b[i] * std::abs(x[2]);
  }
  /// (6.28) of vehicle i from x_i, z_i and mu_from[i]: u_i = 220 + ...
  double law(int i, const double x[3], const double z[3], double mu_i) const {
    const double zeta = 200.0 + (i == 0 ? 0.32 : i == 2 ? 0.192 : 0.0) * std::sqrt(z[0] * z[0] + z[1] * z[1] + z[2] * z[2]);
    const double gain = std::abs(B2) * rho(i, x) + mu_i + zeta;
    const double x2s = x[1] * x[1];
    double known = T[2][0] * q1 * x2s + T[2][1] * q2 * x2s;  // [T Xi_ii]^b
    if (i + 1 < N) known += T[2][0] * (-x[1]);                 // [T Xi_(i+1)i]^b
    const double inner = A3[0] * z[0] + A3[1] * z[1] + A4 * z[2] + known;
    const double sw = z[2] / (std::abs(z[2]) + eps);
    return (Ap * v0 * v0 + d) - inner / B2 - sw * gain / B2;
  }

  struct Eval {
    double x[N][3], z[N][3], da[N], db[N], mu[N], u[N];
  };
  Eval eval(const State& s) const {
    Eval e;
    coordinates(s, e.x, e.z);
    bounds(e.z, e.da, e.db, e.mu);
    for (int i = 0; i < N; ++i) e.u[i] = law(i, e.x[i], e.z[i], e.mu[i]);
    return e;
  }

  void rhs(const State& s, State& ds, double t) const {
    const Eval e = eval(s);
    for (int i = 0; i < N; ++i) {
      const double v = s[3 * i + 1], f = s[3 * i + 2], v_prev = i == 0 ? v0 : s[3 * (i - 1) + 1];
      const double phi = 0.9 * rho(i, e.x[i]) * std::sin(2.0 * t + i);  // matched, inside rho_i
      const double wi = 1.0 + 0.3 * i;
      const double d0 = 0.9 * e.da[i] * std::cos(wi * t), d1 = 0.9 * e.da[i] * std::sin(wi * t);
      const double d2 = 0.9 * e.db[i] * std::sin(1.5 * wi * t + 0.5);
      double psi[3];  // psi_i = T^-1 delta_i, mismatched, x-coordinates
      for (int r = 0; r < 3; ++r) psi[r] = Ti[r][0] * d0 + Ti[r][1] * d1 + Ti[r][2] * d2;
      ds[3 * i] = (v - v_prev) + psi[0] + beta * psi[1];              // (3.95)
      ds[3 * i + 1] = (-Ap * v * v - d + f) / m + psi[1];            // (3.96)
      ds[3 * i + 2] = (-f + e.u[i] + phi) / kappa + 1000.0 * psi[2];  // (3.97)
    }
  }

  void row(double t, const State& s, double* out) const {
    const Eval e = eval(s);
    int c = 0;
    out[c++] = t;
    for (int i = 0; i < N; ++i)
      for (int k = 0; k < 3; ++k) out[c++] = e.x[i][k];
    double xn = 0.0, ms = 0.0, mm = INFINITY, mu = 0.0;
    for (int i = 0; i < N; ++i) {
      for (int k = 0; k < 3; ++k) xn += e.x[i][k] * e.x[i][k];
      ms = std::max(ms, std::abs(e.z[i][2]));
      mm = std::min(mm, s[3 * i] - (xi_d0 + beta * s[3 * i + 1]));
      mu = std::max(mu, std::abs(e.u[i]));
    }
    for (int i = 0; i < N; ++i) {
      const double vals[6] = {s[3 * i], s[3 * i + 1], s[3 * i + 2], e.u[i], e.z[i][2], xi_d0 + beta * s[3 * i + 1]};
      for (double v : vals) out[c++] = v;
    }
    out[c++] = std::sqrt(xn);
    out[c++] = ms;
    out[c++] = mm;
    out[c++] = mu;
  }

  std::vector<double> run(const State& s0, long* rhs_evaluations = nullptr) const {
    return run_on_grid(*this, s0, T_end, output_dt, atol, rtol, h, rhs_evaluations);
  }
};

}  // namespace smc_bench
