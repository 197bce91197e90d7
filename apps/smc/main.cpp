// The `smc` command: list the case studies, run one.
//   smc list
//   smc run [CASE|FILE.yaml] [--set key=value ...] [--out DIR] [--no-figures]
//   smc verify [CASE|FILE.yaml] [--set key=value ...] [--json FILE]
// Exit codes: 0 success; 1 the run failed / a condition does not hold; 2 bad input.
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "run.hpp"

int main(int argc, char** argv) {
  CLI::App app{"smc - design, simulate and verify sliding mode controllers (thesis: J. Mu, Kent 2018)"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all");

  auto* list = app.add_subcommand("list", "List the case studies with their thesis sections");

  std::string target = smc::app::kDefaultCase;
  std::vector<std::string> sets;
  std::string out = "out";
  bool no_figures = false;
  auto* run = app.add_subcommand("run", "Run a case study or a scenario file");
  run->add_option("case", target, "case name (see `smc list`) or scenario FILE.yaml")
      ->capture_default_str();
  run->add_option("--set", sets, "override a parameter, key=value (repeatable)")
      ->allow_extra_args(false);
  run->add_option("--out", out, "output folder")->capture_default_str();
  run->add_flag("--no-figures", no_figures, "do not draw figures");
  long vehicles = 0;
  run->add_option("--vehicles", vehicles, "platoon length N (same as --set platoon.vehicles=N)")
      ->check(CLI::PositiveNumber);

  std::string vtarget = smc::app::kDefaultCase;
  std::vector<std::string> vsets;
  std::string vjson;
  auto* verify = app.add_subcommand("verify", "Check the design conditions of a case over its domain");
  verify->add_option("case", vtarget, "case name or scenario FILE.yaml")->capture_default_str();
  verify->add_option("--set", vsets, "override a parameter, key=value (repeatable)")->allow_extra_args(false);
  verify->add_option("--json", vjson, "JSON report (default out/verify-CASE.json)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  if (*list) return smc::app::list_command();
  if (*run) {
    if (vehicles > 0) sets.push_back("platoon.vehicles=" + std::to_string(vehicles));
    return smc::app::run_command(target, sets, out, !no_figures);
  }
  if (*verify) return smc::app::verify_command(vtarget, vsets, vjson);
  return 2;
}
