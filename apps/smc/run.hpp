// `smc run`: load a scenario, simulate, write the run's files.
#pragma once

#include <string>
#include <vector>

namespace smc::app {

inline constexpr const char* kDefaultCase = "wmr-ch4-circle-hw";

/// Exit codes: 0 success, 1 the run failed (diverged, left the domain), 2 bad input.
int run_command(const std::string& case_or_file, const std::vector<std::string>& sets,
                const std::string& out_dir, bool figures);

int list_command();

}  // namespace smc::app
