// `smc run`: load a scenario, simulate, write the run's files.
#pragma once

#include <string>
#include <vector>

namespace smc::app {

inline constexpr const char* kDefaultCase = "wmr-ch5-lemniscate-uncertain";

/// Exit codes: 0 success, 1 the run failed (diverged, left the domain), 2 bad input.
int run_command(const std::string& case_or_file, const std::vector<std::string>& sets,
                const std::string& out_dir, bool figures);

int list_command();

/// `smc verify`: 0 every condition holds; 1 some condition fails or is unknown; 2 bad input.
int verify_command(const std::string& case_or_file, const std::vector<std::string>& sets,
                   const std::string& json_file);

}  // namespace smc::app
