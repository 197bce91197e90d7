// The region `smc verify` searches, from a case's domain (model/domain.hpp):
// the box of its finite bounds, mapped into design coordinates z = T x, and
// stacked over the subsystems of an interconnected system. A coordinate the
// domain leaves unbounded has to be given an interval by the caller, with
// its reason (e.g. one period of bounds periodic in it): `fill_unbounded`.
#pragma once

#include <cmath>
#include <string>
#include <type_traits>

#include "smc/core/types.hpp"
#include "smc/design/domain_check.hpp"
#include "smc/design/error.hpp"
#include "smc/model/domain.hpp"

namespace smc::design {

/// The box [lo, hi] of the domain's bounds (infinite where D is unbounded).
template <int NX, int NB>
Box<NX> box_of(const BoxDomain<NX, NB>& d) {
  Box<NX> b{Vecd<NX>::Constant(-kUnbounded), Vecd<NX>::Constant(kUnbounded)};
  for (int k = 0; k < NX; ++k) d.interval(k, b.lo(k), b.hi(k));
  return b;
}

/// The smallest box holding {T x : x in b} (interval arithmetic on T x; a
/// coordinate is unbounded when a nonzero T_kj meets an unbounded x_j).
template <int NZ, int NX>
Box<NZ> image(const Matd<NZ, NX>& T, const Box<NX>& b) {
  Box<NZ> z{Vecd<NZ>::Zero(), Vecd<NZ>::Zero()};
  for (int k = 0; k < NZ; ++k)
    for (int j = 0; j < NX; ++j) {
      const double c = T(k, j);
      if (c == 0.0) continue;
      z.lo(k) += std::fmin(c * b.lo(j), c * b.hi(j));
      z.hi(k) += std::fmax(c * b.lo(j), c * b.hi(j));
    }
  return z;
}

/// Give every unbounded coordinate k the interval [lo(k), hi(k)] (the caller
/// says why that suffices, e.g. the bounds are periodic in it).
template <int N>
Box<N> fill_unbounded(Box<N> b, const std::type_identity_t<Vecd<N>>& lo, const std::type_identity_t<Vecd<N>>& hi) {
  for (int k = 0; k < N; ++k)
    if (!std::isfinite(b.lo(k)) || !std::isfinite(b.hi(k))) {
      b.lo(k) = lo(k);
      b.hi(k) = hi(k);
    }
  return b;
}

/// The box of N subsystems of NX coordinates each, side by side (D = D_1 x ... x D_N).
template <int NX, int N, class Part>
Box<NX * N> stacked(Part&& part) {
  Box<NX * N> b;
  for (int i = 0; i < N; ++i) {
    const Box<NX> p = part(i);
    b.lo.template segment<NX>(NX * i) = p.lo;
    b.hi.template segment<NX>(NX * i) = p.hi;
  }
  return b;
}

/// A search box must be bounded: throw DesignError otherwise (names `what`).
template <int N>
const Box<N>& require_bounded(const Box<N>& b, const std::string& what) {
  for (int k = 0; k < N; ++k)
    if (!std::isfinite(b.lo(k)) || !std::isfinite(b.hi(k)) || !(b.lo(k) <= b.hi(k)))
      throw DesignError(what + ": the region searched is unbounded or empty in coordinate " + std::to_string(k) +
                        " (give it an interval with fill_unbounded)");
  return b;
}

}  // namespace smc::design
