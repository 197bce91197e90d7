// One input through the whole path a user's scenario file takes: parse,
// --set overrides, validation, case build, a short bounded simulation, and
// `smc verify` with a reduced sampling effort. Used by the libFuzzer harness
// (fuzz_scenario.cpp) and by the regression test that replays every input
// that once crashed or hung (tests/fuzz/regressions/).
//
// Input format: a scenario file. Lines "#set key=value" (YAML comments) are
// --set overrides, applied as the command line applies them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace smc::fuzz {

enum class Outcome {
  BadInput,   // refused with an InputError (exit 2 in the command)
  Ran,        // simulated (completed or a named failure), verify not available
  Verified,   // simulated and verified
};

/// Runs one input. Anything but an InputError escaping, a crash, or a
/// completed run with a non-finite number in its output is a finding
/// (the function aborts on the last).
Outcome run_one(const std::uint8_t* data, std::size_t size);

/// The message of the last InputError (for test diagnostics).
const std::string& last_message();

/// Name of an outcome, for messages.
const char* to_string(Outcome o);

}  // namespace smc::fuzz
