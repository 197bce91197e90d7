#include "smc/sim/sample.hpp"

namespace smc::sim {

namespace {
// SplitMix64's output function (Steele, Lea, Flood 2014), a bijection of 64 bits.
std::uint64_t mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
}  // namespace

std::uint64_t sample_stream_seed(std::uint64_t seed, std::uint64_t index, SampleStreamKind kind) {
  constexpr std::uint64_t golden = 0x9e3779b97f4a7c15ULL;
  return mix(mix(mix(seed + golden) + index * golden) + static_cast<std::uint64_t>(kind));
}

RandomWave SampleStream::wave(double w_lo, double w_hi) {
  RandomWave r;
  // below 1 by more than the rounding of the normalised sum (a few ulp): |W(t)| < 1 in floating point too
  r.f = uniform() * (1.0 - 1e-14);
  double sum = 0.0;
  for (auto& a : r.a) sum += (a = uniform() + 1e-3);  // > 0: the normalisation never divides by 0
  for (auto& a : r.a) a /= sum;
  for (auto& w : r.w) w = uniform(w_lo, w_hi);
  constexpr double two_pi = 6.283185307179586;
  for (auto& p : r.p) p = two_pi * uniform();
  return r;
}

}  // namespace smc::sim
