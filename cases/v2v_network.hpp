// The V2V radio of a quasi-decentralised platoon (docs/v2v.md): at every
// controller sample each vehicle broadcasts its error state x_i(t_k); its
// follower receives the packet tau later (rounded up to whole samples: the
// laws run at samples), unless it is lost (independently, with probability
// p, seeded). A receiver holds the last packet that arrived; before the first
// one it holds 0, the predecessor's equilibrium, under which the
// quasi-decentralised law is the decentralised (6.28) itself.
// Host-side (the case's closed loop); no allocation per sample once sized.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "smc/core/types.hpp"
#include "smc/sim/sample.hpp"

namespace smc::cases {

class V2VNetwork {
 public:
  /// N vehicles; the delay in samples D = ceil(tau/Ts) (tau/Ts within 1e-9 of
  /// an integer counts as that integer); loss probability p in [0, 1]; the
  /// stream of the losses.
  void configure(std::size_t N, double tau, double Ts, double p, std::uint64_t seed) {
    N_ = N;
    const double r = tau / Ts;
    D_ = static_cast<std::size_t>(std::ceil(r - 1e-9 * std::max(1.0, r)));
    p_ = p;
    rng_ = sim::SampleStream(seed);
    slots_.assign(N * (D_ + 1), Slot{});
    held_.assign(N, Vecd<3>::Zero());
    held_sent_.assign(N, -std::numeric_limits<double>::infinity());
    k_ = 0;
    t_last_ = -std::numeric_limits<double>::infinity();
    sent_ = delivered_ = 0;
    age_sum_ = 0.0;
    age_samples_ = informed_samples_ = 0;
  }
  std::size_t delay_samples() const { return D_; }

  /// Sample t: vehicle i - 1 sends x_(i-1)(t) (x: the 3N error states) to
  /// vehicle i for i = 1..N-1 (0-based; vehicle 0 follows the leader, whose
  /// error is 0 and known), and the packets sent D samples ago arrive. The
  /// same t again (a restart at the same time) changes nothing.
  void step(double t, const double* x) {
    if (t == t_last_) return;
    t_last_ = t;
    for (std::size_t i = 1; i < N_; ++i) {
      Slot& s = slots_[i * (D_ + 1) + k_ % (D_ + 1)];
      s.x = Vecd<3>(x[3 * (i - 1)], x[3 * (i - 1) + 1], x[3 * (i - 1) + 2]);
      s.sent = t;
      s.lost = rng_.uniform() < p_;  // p = 1: every packet lost; p = 0: none
      ++sent_;
    }
    if (k_ >= D_) {  // the packets of sample k - D arrive now
      for (std::size_t i = 1; i < N_; ++i) {
        const Slot& s = slots_[i * (D_ + 1) + (k_ - D_) % (D_ + 1)];
        if (s.lost) continue;
        held_[i] = s.x;
        held_sent_[i] = s.sent;
        ++delivered_;
      }
    }
    for (std::size_t i = 1; i < N_; ++i)
      if (std::isfinite(held_sent_[i])) age_sum_ += t - held_sent_[i], ++informed_samples_;
    age_samples_ += N_ > 1 ? N_ - 1 : 0;
    ++k_;
  }
  /// What vehicle i holds of its predecessor's state (0 before any packet).
  const Vecd<3>& held(std::size_t i) const { return held_[i]; }

  long sent() const { return sent_; }
  long delivered() const { return delivered_; }
  /// The mean age t - t_sent of the held packets over the samples at which a
  /// vehicle held one; NaN when none did.
  double mean_age() const { return informed_samples_ ? age_sum_ / static_cast<double>(informed_samples_) : NAN; }
  /// The share of (vehicle, sample) pairs without any packet yet.
  double uninformed_share() const {
    return age_samples_ ? 1.0 - static_cast<double>(informed_samples_) / static_cast<double>(age_samples_) : 0.0;
  }

 private:
  struct Slot {
    Vecd<3> x = Vecd<3>::Zero();
    double sent = 0.0;
    bool lost = true;
  };
  std::size_t N_ = 0, D_ = 0, k_ = 0;
  double p_ = 0.0, t_last_ = -std::numeric_limits<double>::infinity();
  sim::SampleStream rng_{1};
  std::vector<Slot> slots_;
  std::vector<Vecd<3>> held_;
  std::vector<double> held_sent_;
  long sent_ = 0, delivered_ = 0;
  double age_sum_ = 0.0;
  long age_samples_ = 0, informed_samples_ = 0;
};

}  // namespace smc::cases
