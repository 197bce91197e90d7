// The controller tape: what a sampled controller read and what it computed,
// at every sample of a host run, so that a firmware build of the same law can
// replay the inputs on its target and be compared output by output
// (docs/firmware.md, "host-in-the-loop replay").
//
// File layout (little-endian; doubles are IEEE-754 binary64, written as their
// bytes, so the replay sees exactly the host's values):
//   0   char[8]   "SMCTAPE1"
//   8   char[24]  the law, NUL-padded ("wmr-ch4-drive", "wmr-ch5-grf")
//   32  uint32    n_in, uint32 n_out
//   40  uint64    count (records)
//   48  uint32    names_bytes: the column names, NUL-terminated, n_in + n_out
//                 of them, padded with NULs to a multiple of 8
//   52  uint32    0
//   56  names, then count records of n_in inputs and n_out outputs (doubles)
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace smc::sim {

struct ControllerTape {
  std::string law;                  // <= 23 characters
  std::vector<std::string> inputs;  // column names of what the law reads
  std::vector<std::string> outputs;  // column names of what it computes
  std::vector<double> data;         // records, row-major, inputs then outputs

  std::size_t width() const { return inputs.size() + outputs.size(); }
  std::size_t count() const { return width() ? data.size() / width() : 0; }
  /// Append one sample: n_in inputs, n_out outputs.
  void push(const double* in, const double* out);
};

/// A sampled law that runs elsewhere, one exchange per sample
/// (processor-in-the-loop: the exported firmware in QEMU, `smc run --pil`,
/// docs/firmware.md): the law's inputs go out as its tape records them, its
/// outputs come back. Implementations throw std::runtime_error when the link
/// fails (the firmware stopped, a timeout), naming what happened.
struct ControllerLink {
  virtual ~ControllerLink() = default;
  /// in: the law's n_in inputs; out: its n_out outputs. Returns the law's own
  /// status (false: it refused, e.g. a singular Gamma_G; the outputs are 0).
  virtual bool exchange(const double* in, double* out) = 0;
  /// What the other side runs, to check against the case's law: its tape name
  /// (<= 23 characters) and sizes.
  std::string law;
  std::size_t n_in = 0, n_out = 0;
  /// The exchanges so far.
  long exchanges = 0;
};

/// The tape of a law on the state, (t, x) -> (u, sigma) (firmware/laws/grf_state.hpp,
/// firmware/laws/double_integrator.hpp): law name (<= 23 characters), the names
/// of x and of u; the sigma columns are named sigma (one input) or sigma1, sigma2, ...
std::shared_ptr<ControllerTape> state_tape(std::string law, std::vector<std::string> x, std::vector<std::string> u);

/// Write the tape to `file` (throws std::runtime_error on an I/O error).
void write_controller_tape(const std::filesystem::path& file, const ControllerTape& tape);
/// Read a tape written by write_controller_tape (throws std::runtime_error
/// naming the file and what is wrong).
ControllerTape read_controller_tape(const std::filesystem::path& file);

}  // namespace smc::sim
