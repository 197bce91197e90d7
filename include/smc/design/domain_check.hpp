// Checks of a design's conditions over a whole domain, by sampling.
//
// A condition is a margin function m(z) on a box: the condition holds at z
// when m(z) >= accept, fails when m(z) < reject. The box is searched with a
// regular grid (corners and centre included), Halton quasi-random points,
// then a pattern search that refines around the worst point found. The
// verdict:
//   Holds   - min m >= accept at every sample (evidence, not a proof: a
//             certified check over the box needs interval arithmetic)
//   Fails   - some sample has m < reject; `worst_point` is a witness
//   Unknown - the worst margin is in [reject, accept), or m was not finite
//             (e.g. Newton did not converge) where nothing failed.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "smc/core/types.hpp"

namespace smc::design {

enum class Verdict { Holds, Fails, Unknown };

inline const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::Holds: return "holds";
    case Verdict::Fails: return "fails";
    case Verdict::Unknown: return "unknown";
  }
  return "unknown";
}

template <int N>
struct Box {
  Vecd<N> lo;
  Vecd<N> hi;
};

struct SamplingOptions {
  int grid_per_dim = 9;        // points per dimension of the regular grid (capped in total)
  long max_grid = 20000;       // cap on grid points (per-dimension count is reduced to fit)
  long quasi_random = 4000;    // Halton points
  int refine_iters = 400;      // pattern-search iterations around the worst point
  double accept = 0.0;         // holds where m >= accept
  double reject = 0.0;         // fails where m < reject
  /// The grid has at least 2 points a dimension (the corners): in many
  /// dimensions that exceeds max_grid (2^18 corners for 18). false: all of
  /// them (thorough); true: max_grid of them, evenly strided (a quick look).
  bool strict_grid_cap = false;
};

template <int N>
struct CheckResult {
  Verdict verdict = Verdict::Unknown;
  double worst_margin = 0.0;
  Vecd<N> worst_point = Vecd<N>::Zero(N == Eigen::Dynamic ? 0 : N);
  long evaluations = 0;
  long non_finite = 0;  // samples where the margin was not finite
  std::string detail;   // what a composite condition found (Lemma 5.1's sups), for the report
};

namespace detail {
inline double radical_inverse(long i, int base) {
  double f = 1.0, r = 0.0;
  while (i > 0) {
    f /= base;
    r += f * static_cast<double>(i % base);
    i /= base;
  }
  return r;
}
inline int prime(int k) {
  static const int p[] = {2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53};
  return p[k % 16];
}
}  // namespace detail

/// Search the box for the smallest margin of m.
template <int N, class Margin>
CheckResult<N> check_over_box(Margin&& m, const Box<N>& box, const SamplingOptions& opt = {}) {
  CheckResult<N> res;
  res.worst_margin = INFINITY;
  bool any_finite = false;
  auto eval = [&](const Vecd<N>& z) {
    ++res.evaluations;
    const double v = m(z);
    if (!std::isfinite(v)) {
      ++res.non_finite;
      return;
    }
    if (!any_finite || v < res.worst_margin) {
      res.worst_margin = v;
      res.worst_point = z;
      any_finite = true;
    }
  };
  const Vecd<N> width = box.hi - box.lo;
  const int n = static_cast<int>(box.lo.size());  // N, or the box's size when N is Eigen::Dynamic
  if constexpr (N == Eigen::Dynamic) res.worst_point = Vecd<N>::Zero(n);
  // 1. regular grid
  int per = std::max(2, opt.grid_per_dim);
  while (per > 2 && std::pow(static_cast<double>(per), n) > static_cast<double>(opt.max_grid)) --per;
  long total = 1;
  for (int d = 0; d < n; ++d) total *= per;
  const long stride = opt.strict_grid_cap && total > opt.max_grid ? (total + opt.max_grid - 1) / std::max(1L, opt.max_grid) : 1;
  for (long k = 0; k < total; k += stride) {
    long rem = k;
    Vecd<N> z = box.lo;
    for (int d = 0; d < n; ++d) {
      const long i = rem % per;
      rem /= per;
      z(d) = box.lo(d) + width(d) * static_cast<double>(i) / static_cast<double>(per - 1);
    }
    eval(z);
  }
  eval(box.lo + 0.5 * width);
  // 2. Halton points
  for (long i = 1; i <= opt.quasi_random; ++i) {
    Vecd<N> z = box.lo;
    for (int d = 0; d < n; ++d) z(d) = box.lo(d) + width(d) * detail::radical_inverse(i, detail::prime(d));
    eval(z);
  }
  // 3. pattern search around the worst point
  if (any_finite) {
    Vecd<N> step = 0.1 * width;
    for (int it = 0; it < opt.refine_iters && step.maxCoeff() > 1e-12 * (1.0 + width.maxCoeff()); ++it) {
      const double before = res.worst_margin;
      const Vecd<N> centre = res.worst_point;
      for (int d = 0; d < n; ++d) {
        for (double sgn : {-1.0, 1.0}) {
          Vecd<N> z = centre;
          z(d) = std::clamp(z(d) + sgn * step(d), box.lo(d), box.hi(d));
          eval(z);
        }
      }
      if (!(res.worst_margin < before)) step *= 0.5;
    }
  }
  if (!any_finite) {
    res.verdict = Verdict::Unknown;
    res.worst_margin = NAN;
  } else if (res.worst_margin < opt.reject) {
    res.verdict = Verdict::Fails;
  } else if (res.worst_margin >= opt.accept && res.non_finite == 0) {
    res.verdict = Verdict::Holds;
  } else {
    res.verdict = Verdict::Unknown;
  }
  return res;
}

}  // namespace smc::design
