// The interval backends on one expression typical of the models and bounds
// (a sin^2 times a norm, as in the CSTR's and the platoon's bounds, plus an
// Arrhenius term of (3.89)-(3.94)): core/interval.hpp (outward rounding by
// nextafter, libm widened by 4 ulps), Boost.Interval (rounding-mode switching,
// transcendental functions from the C library in a directed mode) and Arb
// (rigorous balls at 53 bits). docs/verification.md gives the ratios.
#include <arb.h>
#include <benchmark/benchmark.h>

#include <boost/numeric/interval.hpp>

#include "smc/core/interval.hpp"

namespace {
constexpr double kX0 = 0.3, kX1 = 0.31, kY0 = -1.2, kY1 = -1.19, kT0 = 430.0, kT1 = 431.0;

/// The expression, on any interval type with sin, square, sqrt, exp.
template <class I>
I expression(const I& x, const I& y, const I& T, const I& C) {
  return 5.0 * square(sin(x)) * sqrt(square(x) + square(y)) + 3.0e6 * exp(I(-6014.0) / T) * C;
}

template <class I>
void run_expression(benchmark::State& st) {
  const I x(kX0, kX1), y(kY0, kY1), T(kT0, kT1), C(1.8, 1.9);
  for (auto _ : st) benchmark::DoNotOptimize(expression(x, y, T, C));
}

void BM_Interval_Smc(benchmark::State& st) { run_expression<smc::Interval>(st); }
BENCHMARK(BM_Interval_Smc);

namespace bi = boost::numeric::interval_lib;
using BoostInterval =
    boost::numeric::interval<double, bi::policies<bi::save_state<bi::rounded_transc_std<double>>, bi::checking_base<double>>>;
void BM_Interval_Boost(benchmark::State& st) { run_expression<BoostInterval>(st); }
BENCHMARK(BM_Interval_Boost);

void BM_Interval_Arb(benchmark::State& st) {
  constexpr slong p = 53;
  arb_t x, y, T, C, s, a, b, r;
  for (arb_ptr v : {x, y, T, C, s, a, b, r}) arb_init(v);
  auto set = [](arb_t v, double lo, double hi) {
    arb_set_d(v, 0.5 * (lo + hi));
    arb_add_error_2exp_si(v, -6);  // about the width of the boxes above
    (void)lo;
    (void)hi;
  };
  set(x, kX0, kX1);
  set(y, kY0, kY1);
  set(T, kT0, kT1);
  set(C, 1.8, 1.9);
  for (auto _ : st) {
    arb_sin(s, x, p);
    arb_sqr(s, s, p);
    arb_mul_si(s, s, 5, p);
    arb_sqr(a, x, p);
    arb_sqr(b, y, p);
    arb_add(a, a, b, p);
    arb_sqrt(a, a, p);
    arb_mul(s, s, a, p);
    arb_set_si(a, -6014);
    arb_div(a, a, T, p);
    arb_exp(a, a, p);
    arb_mul_si(a, a, 3000000, p);
    arb_mul(a, a, C, p);
    arb_add(r, s, a, p);
    benchmark::DoNotOptimize(r);
  }
  for (arb_ptr v : {x, y, T, C, s, a, b, r}) arb_clear(v);
}
BENCHMARK(BM_Interval_Arb);

void BM_Double(benchmark::State& st) {
  double x = 0.305, y = -1.195, T = 430.5, C = 1.85;
  for (auto _ : st) {
    benchmark::DoNotOptimize(x);
    const double s = std::sin(x);
    const double r = 5.0 * s * s * std::sqrt(x * x + y * y) + 3.0e6 * std::exp(-6014.0 / T) * C;
    benchmark::DoNotOptimize(r);
  }
  (void)y;
  (void)T;
  (void)C;
}
BENCHMARK(BM_Double);
}  // namespace
