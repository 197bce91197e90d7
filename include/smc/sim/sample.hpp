// Seeded random draws of a sweep (`smc sweep`, docs/sweeps.md): every sample
// is deterministic from (seed, sample index) alone, on any number of threads
// or MPI ranks, and `smc run --sample K --seed S` draws sample K again.
//
// The generator is the standard library's std::mt19937_64, whose output
// sequence the C++ standard fixes; the conversion to [0, 1) is written here
// (53 high bits), because std::uniform_real_distribution's algorithm is left
// to each library and would give other samples with another standard library.
#pragma once

#include <cstdint>
#include <random>

#include "smc/model/random_wave.hpp"

namespace smc::sim {

/// What a stream is for: the draws of one sample are split into independent
/// streams, so that adding a swept key does not change the uncertainty
/// realisation of a sample (common random numbers across parameter values).
/// InitialState: a case whose initial state is not a key draws it itself (the platoon's).
/// Network: the losses of a V2V link (the quasi-decentralised platoon, docs/v2v.md).
enum class SampleStreamKind : std::uint64_t { Parameters = 1, Realisation = 2, InitialState = 3, Network = 4 };

/// The seed of one stream of sample `index` of a sweep seeded `seed`
/// (SplitMix64's finaliser over the three, so nearby seeds and indices give
/// unrelated streams).
std::uint64_t sample_stream_seed(std::uint64_t seed, std::uint64_t index, SampleStreamKind kind);

class SampleStream {
 public:
  explicit SampleStream(std::uint64_t seed) : g_(seed) {}
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(g_() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi] (lo when lo == hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// A wave bounded by 1 (model/random_wave.hpp): scale f uniform in [0, 1 - 1e-14],
  /// weights uniform and normalised, frequencies uniform in [w_lo, w_hi],
  /// phases uniform in [0, 2 pi).
  RandomWave wave(double w_lo, double w_hi);
  std::uint64_t next() { return g_(); }

 private:
  std::mt19937_64 g_;
};

}  // namespace smc::sim
