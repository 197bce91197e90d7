#include "fuzz_one.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <vector>

#include "registry.hpp"

namespace smc::fuzz {

namespace {

/// Bounds that keep one execution to milliseconds while every code path
/// stays reachable: a step budget instead of a shorter sim.T, a reduced
/// verify effort, small state and output limits.
cases::RunLimits fuzz_limits() {
  cases::RunLimits l;
  l.max_output_bytes = 3e7;
  l.max_state_bytes = 4e5;  // about 200 vehicles
  l.max_steps = 50;
  l.max_verify_samples = 50;
  l.verify_effort = 0.002;
  return l;
}

[[noreturn]] void finding(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz finding: %s: %s\n", what, detail.c_str());
  std::abort();
}

void require_finite_json(const nlohmann::json& j, const std::string& path) {
  if (j.is_number_float() && !std::isfinite(j.get<double>())) finding("non-finite number in metrics", path);
  if (j.is_object())
    for (auto it = j.begin(); it != j.end(); ++it) require_finite_json(it.value(), path + "." + it.key());
  if (j.is_array())
    for (std::size_t i = 0; i < j.size(); ++i) require_finite_json(j[i], path + "[" + std::to_string(i) + "]");
}

std::string g_last_message;

}  // namespace

const std::string& last_message() { return g_last_message; }

const char* to_string(Outcome o) {
  switch (o) {
    case Outcome::BadInput: return "bad input";
    case Outcome::Ran: return "ran";
    case Outcome::Verified: return "verified";
  }
  return "?";
}

Outcome run_one(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> sets;
  {
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);)
      if (line.rfind("#set ", 0) == 0) sets.push_back(line.substr(5));
  }
  try {
    cases::Scenario sc = cases::load_text(text, "fuzz.yaml", sets);
    sc.limits = fuzz_limits();
    const cases::CaseRun run = cases::run_scenario(sc);
    const auto& r = run.result;
    if (r.ok()) {
      // a completed run writes no non-finite number
      for (double v : r.data)
        if (!std::isfinite(v)) finding("non-finite value in a completed run's trajectory", sc.case_name);
      require_finite_json(run.metrics, "metrics");
    } else if (r.message.empty()) {
      finding("a failed run without a message", sc.case_name);
    }
    const cases::SystemDef* d = cases::find_system(sc.system);
    if (!d || !d->verify) return Outcome::Ran;
    cases::VerifyReport rep;
    try {
      rep = cases::verify_scenario(sc);
    } catch (const cases::InputError& e) {  // e.g. verify needs N = 6: the run itself was fine
      g_last_message = e.what();
      return Outcome::Ran;
    }
    for (const auto& c : rep.conditions)
      if (!std::isfinite(c.margin) && c.verdict == design::Verdict::Holds)
        finding("a condition holds with a non-finite margin", c.id);
    return Outcome::Verified;
  } catch (const cases::InputError& e) {
    g_last_message = e.what();
    return Outcome::BadInput;
  }
}

}  // namespace smc::fuzz
