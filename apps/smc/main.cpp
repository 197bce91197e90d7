// The `smc` command: list the case studies, run one, verify one.
//   smc [--plugin FILE.smc.so ...] COMMAND ...
//   smc list
//   smc run [CASE|FILE.yaml] [--set key=value ...] [--out DIR] [--force] [--no-figures] [--max-output BYTES]
//   smc params [CASE|FILE.yaml] [--set key=value ...]
//   smc verify [CASE|FILE.yaml] [--set key=value ...] [--json FILE] [--force]
//   smc export [CASE|FILE.yaml] [--set key=value ...] --out DIR
//   smc compare RUN1 RUN2 [--out DIR]
//   smc tune [CASE|FILE.yaml] --params KEY=lo:hi ... --maximize CONDITION ... | --minimize KEY --require CONDITION ...
//   smc sweep [CASE|FILE.yaml] --samples N --seed S [--set key=lo:hi|a,b,c ...] [--threads T] [--resume]
// Exit codes: see run.hpp and the README. No exception leaves main: every
// failure becomes a message and an exit code.
#include <cstdio>
#include <exception>
#include <new>
#include <algorithm>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "registry.hpp"
#include "run.hpp"
#include "tune.hpp"
#include "smc/version.hpp"

namespace {

int run_main(int argc, char** argv) {
  CLI::App app{"smc - design, simulate and verify sliding mode controllers (thesis: J. Mu, Kent 2018)"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all");
  app.footer(
      "Exit codes: 0 ok; 1 run failed / a condition fails or is undecided; 2 bad input; 3 I/O error; "
      "130 interrupted (smc run keeps the trajectory so far).");

  app.set_version_flag("--version", std::string("smc ") + SMC_VERSION_STRING);
  // a user's systems (docs/adding-a-system.md): before or after the subcommand
  std::vector<std::string> plugin_files;
  app.add_option("--plugin", plugin_files,
                 "load a plug-in (NAME.smc.so, built by smc_add_system) before the command; repeatable. The "
                 "directories of SMC_PLUGIN_PATH and LIBDIR/smc/plugins are searched too")
      ->allow_extra_args(false);
  app.fallthrough();
  auto* list = app.add_subcommand("list", "List the case studies with their thesis sections, and the plug-ins' systems");

  std::string target = smc::app::kDefaultCase;
  std::vector<std::string> sets;
  smc::app::RunOptions ro;
  bool no_figures = false;
  std::string max_output = "1G";
  auto* run = app.add_subcommand("run", "Run a case study or a scenario file");
  run->add_option("case", target, "case name (see `smc list`) or scenario FILE.yaml")->capture_default_str();
  run->add_option("--set", sets, "override a parameter, key=value (repeatable)")->allow_extra_args(false);
  run->add_option("--out", ro.out_dir, "output folder (default out/CASE); see README for the rules");
  run->add_flag("--force", ro.force, "write into a non-empty folder smc did not create (replaces only smc's own file names)");
  run->add_flag("--no-figures", no_figures, "do not draw figures");
  run->add_flag("--strict", ro.strict,
                "exit 1 when the result breaks a condition the case declares (a platoon's safe spacing, settling "
                "within 2 %, reaching within ||sigma0||/eta (5.32)); they are listed in metrics.json either way");
  run->add_option("--format", ro.formats,
                  "trajectory file formats, comma-separated: csv (trajectory.csv), mat (trajectory.mat for "
                  "MATLAB/Octave: one variable per column, metrics as a struct)")
      ->delimiter(',')
      ->check(CLI::IsMember({"csv", "mat"}))
      ->capture_default_str();
  run->add_option("--figures", ro.figure_formats, "figure file formats, comma-separated: png, pdf, svg")
      ->delimiter(',')
      ->check(CLI::IsMember({"png", "pdf", "svg"}))
      ->capture_default_str();
  run->add_flag("--controller-tape", ro.controller_tape,
                "write controller_tape.bin: what the sampled controller read and computed at every sample, for "
                "replay on the firmware (docs/firmware.md; in sampled mode, the systems smc export writes firmware for)");
  run->add_option("--pil", ro.pil,
                  "processor-in-the-loop: build the case's firmware and run its law in QEMU's Cortex-M3 with the plant "
                  "here, one exchange per sample (sampled mode; systems wmr-ch4-hw, wmr-ch5); writes the host's own "
                  "run as host_trajectory.csv and the comparison and instruction counts in pil.json (docs/firmware.md)")
      ->check(CLI::IsMember({"cortex-m3"}));
  run->add_option("--max-output", max_output, "refuse runs whose trajectory.csv (or state) would exceed this size, "
                                              "e.g. 1G, 500M, 2e9")
      ->capture_default_str();
  run->add_option("--steps-per-interval", ro.steps_per_interval,
                  "the adaptive solvers' step budget: solver steps per output interval or controller sample "
                  "(at least 1e5 in all); a run that would need more ends with \"no progress\" (docs/conventions.md)")
      ->check(CLI::Range(1.0, 1e9))
      ->capture_default_str();
  long vehicles = 0;
  run->add_option("--vehicles", vehicles, "platoon length N (same as --set platoon.vehicles=N)")
      ->check(CLI::PositiveNumber);
  run->add_option("--sample", ro.sample,
                  "run sample K of the sweep seeded --seed (`smc sweep`, same --set arguments): its initial state "
                  "and uncertainty realisation, bit for bit")
      ->check(CLI::NonNegativeNumber);
  run->add_option("--seed", ro.seed, "the sweep's seed for --sample")->capture_default_str();
  bool run_no_initial_set = false;
  run->add_flag("--no-initial-set", run_no_initial_set, "with --sample: as smc sweep --no-initial-set");

  std::string starget = smc::app::kDefaultCase;
  std::vector<std::string> ssets;
  smc::app::SweepCliOptions swo;
  bool sw_no_figures = false;
  std::string sw_max_output = "1G";
  auto* sweep = app.add_subcommand(
      "sweep", "Monte Carlo over admissible uncertainty: N seeded samples of a case on all cores (and MPI ranks "
               "under mpirun), sweep.csv, summary.json and figures (docs/sweeps.md)");
  sweep->add_option("case", starget, "case name or scenario FILE.yaml")->capture_default_str();
  sweep->add_option("--samples", swo.samples, "samples (per combination of --set lists)")
      ->check(CLI::Range(1L, 10000000L))
      ->capture_default_str();
  sweep->add_option("--seed", swo.seed, "the seed: sample K is a function of (seed, K) alone")->capture_default_str();
  sweep->add_option("--set", ssets,
                    "key=value (fixed), key=lo:hi (uniform per sample) or key=a,b,c (each value, with the same "
                    "draws); repeatable")
      ->allow_extra_args(false);
  sweep->add_option("--threads", swo.threads,
                    "worker threads (default: the cores of this machine; 1 per rank under mpirun, which starts a rank "
                    "per core)")
      ->check(CLI::Range(1, 1024));
  sweep->add_option("--out", swo.out_dir, "output folder (default out/CASE-sweep)");
  sweep->add_flag("--resume", swo.resume, "continue the sweep in --out: run only the samples not on disk");
  sweep->add_flag("--force", swo.force, "start over in a folder holding another sweep, or write into a user's folder");
  sweep->add_flag("--no-figures", sw_no_figures, "do not draw figures");
  bool sw_no_initial_set = false;
  sweep->add_flag("--no-initial-set", sw_no_initial_set,
                  "keep the scenario's initial state (draw only the uncertainty and the --set ranges)");
  sweep->add_flag("--strict", swo.strict, "exit 1 when a sample failed or broke a condition of the case");
  sweep->add_option("--figures", swo.figure_formats, "figure file formats, comma-separated: png, pdf, svg")
      ->delimiter(',')
      ->check(CLI::IsMember({"png", "pdf", "svg"}))
      ->capture_default_str();
  sweep->add_option("--max-output", sw_max_output, "refuse samples whose trajectory (kept in memory) would exceed this size")
      ->capture_default_str();

  std::string ptarget = smc::app::kDefaultCase;
  std::vector<std::string> psets;
  auto* params = app.add_subcommand("params", "List a case's keys with their values, units and meanings");
  params->add_option("case", ptarget, "case name or scenario FILE.yaml")->capture_default_str();
  params->add_option("--set", psets, "override a parameter, key=value (repeatable)")->allow_extra_args(false);

  std::string vtarget = smc::app::kDefaultCase;
  std::vector<std::string> vsets;
  smc::app::VerifyOptions vo;
  auto* verify = app.add_subcommand("verify", "Check the design conditions of a case over its domain");
  verify->add_option("case", vtarget, "case name or scenario FILE.yaml")->capture_default_str();
  verify->add_option("--set", vsets, "override a parameter, key=value (repeatable)")->allow_extra_args(false);
  verify->add_option("--json", vo.json_file, "JSON report (default out/CASE/verify.json)");
  verify->add_flag("--force", vo.force, "replace a --json file smc did not write");
  verify->add_flag("--certify", vo.certify,
                   "prove each condition over its whole domain, or refute it at a point, by interval branch and bound");
  verify->add_option("--budget", vo.budget, "seconds for --certify over all conditions of the case")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  verify->add_option("--threads", vo.threads, "worker threads of --certify")->check(CLI::Range(1, 256))->capture_default_str();

  std::string ttarget = smc::app::kDefaultCase;
  std::vector<std::string> tsets;
  smc::app::TuneCliOptions to;
  bool t_no_figures = false;
  auto* tune = app.add_subcommand(
      "tune", "Synthesis: the design parameters (scenario keys in a box) for which the named conditions of smc verify "
              "hold with the largest margin, or the smallest/largest key for which they hold (docs/synthesis.md)");
  tune->add_option("case", ttarget, "case name or scenario FILE.yaml")->capture_default_str();
  tune->add_option("--set", tsets, "override a parameter, key=value (repeatable)")->allow_extra_args(false);
  tune->add_option("--params", to.params,
                   "a design parameter and its box, KEY=lo:hi; one per flag: repeat --params for each key")
      ->allow_extra_args(false)
      ->type_name("KEY=lo:hi");
  tune->add_option("--maximize", to.maximize,
                   "a condition of smc verify, by id ('Theorem 6.1'), equation ('(5.18)') or the start of ids "
                   "('Lyapunov (6.15)'): maximise the smallest margin of those named (repeatable); or one --params KEY")
      ->allow_extra_args(false);
  tune->add_option("--minimize", to.minimize, "a --params KEY to make as small as the --require conditions allow")
      ->allow_extra_args(false);
  tune->add_option("--require", to.require, "a condition that must hold (one per flag, repeatable; quote names with spaces)")
      ->allow_extra_args(false)
      ->type_name("CONDITION");
  tune->add_option("--limit", to.limits,
                   "a bound on a metric of the nominal run, METRIC<=V or METRIC>=V (metrics.json; repeatable), "
                   "e.g. max_abs_u<=12")
      ->allow_extra_args(false);
  tune->add_option("--limit-samples", to.limit_samples,
                   "measure each --limit over this many samples of smc sweep (admissible uncertainty and initial set, "
                   "seeded --seed), their worst value, instead of the nominal run")
      ->check(CLI::Range(1L, 100000L));
  tune->add_option("--seed", to.seed, "the seed of --limit-samples' sweep")->capture_default_str();
  bool t_no_initial_set = false;
  tune->add_flag("--no-initial-set", t_no_initial_set,
                 "--limit-samples: keep the scenario's initial state (draw only the uncertainty), as smc sweep --no-initial-set");
  tune->add_option("--method", to.method,
                   "auto (bobyqa without --require/--limit, cobyla with: measured), cobyla, bobyqa (derivative-free, NLopt), mma, slsqp (gradient-based, NLopt), sdp "
                   "(a matrix inequality affine in the keys: SDPA in a cutting-plane loop with the certifier)")
      ->capture_default_str();
  tune->add_option("--evaluations", to.evaluations, "designs evaluated at most (the search)")
      ->check(CLI::Range(2L, 1000000L))
      ->capture_default_str();
  tune->add_option("--seconds", to.seconds, "the search's wall-clock budget")->check(CLI::PositiveNumber)->capture_default_str();
  tune->add_flag("--certify", to.certify,
                 "prove the named conditions by interval branch and bound: the result's, and with --minimize/--maximize "
                 "KEY every trial value's (the bisection then runs on proofs)");
  tune->add_option("--budget", to.budget, "seconds of the certifier for each design it certifies (--method sdp: for all its cuts)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  tune->add_option("--threads", to.threads, "worker threads of the certifier")->check(CLI::Range(1, 256))->capture_default_str();
  tune->add_option("--cuts", to.cuts, "--method sdp: SDP solves at most")->check(CLI::Range(1L, 10000L))->capture_default_str();
  tune->add_option("--out", to.out_dir, "output folder (default out/CASE-tune)");
  tune->add_flag("--force", to.force, "write into a non-empty folder smc did not create");
  tune->add_flag("--no-figures", t_no_figures, "do not draw figures/history.png");

  std::string etarget = smc::app::kDefaultCase;
  std::vector<std::string> esets;
  smc::app::ExportOptions eo;
  auto* exp = app.add_subcommand("export", "Write a firmware project of a case's law (docs/firmware.md)");
  exp->add_option("case", etarget, "case name or scenario FILE.yaml (systems wmr-ch4-hw, wmr-ch5, cart-pole, plug-ins that declare firmware)")->capture_default_str();
  exp->add_option("--set", esets, "override a parameter, key=value (repeatable)")->allow_extra_args(false);
  exp->add_option("--target", eo.target, "the target: cortex-m3")->capture_default_str();
  exp->add_option("--out", eo.out_dir, "a new or empty folder (default out/CASE-firmware)");

  std::string crun1, crun2;
  smc::app::CompareOptions co;
  bool c_no_figures = false;
  auto* cmp = app.add_subcommand("compare", "Two run folders side by side: the parameters that differ, every metric, "
                                            "and the figures overlaid");
  cmp->add_option("run1", crun1, "a folder smc run wrote")->required();
  cmp->add_option("run2", crun2, "another one, overlaid dashed")->required();
  cmp->add_option("--out", co.out_dir, "output folder (default out/compare-RUN1-RUN2)");
  cmp->add_flag("--force", co.force, "write into a non-empty folder smc did not create");
  cmp->add_flag("--no-figures", c_no_figures, "do not draw the overlaid figures");
  cmp->add_option("--figures", co.figure_formats, "figure file formats, comma-separated: png, pdf, svg")
      ->delimiter(',')
      ->check(CLI::IsMember({"png", "pdf", "svg"}))
      ->capture_default_str();

  // "--set sim.T 5": the shell split key=value; say how to write it before
  // the parser reports the 5 as an unexpected argument
  for (int i = 1; i + 1 < argc; ++i) {
    const std::string a = argv[i], next = argv[i + 1];
    if (a != "--set" || next.find('=') != std::string::npos) continue;
    try {
      smc::cases::check_override_syntax({next}, i + 2 < argc ? argv[i + 2] : "");
    } catch (const smc::cases::InputError& e) {
      std::fprintf(stderr, "smc: error: %s\n", e.what());
      return smc::app::kBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return smc::app::kBadInput;
  }
  if (const int rc = smc::app::load_plugins(plugin_files); rc != smc::app::kOk) return rc;
  if (*list) return smc::app::list_command();
  if (*run) {
    if (vehicles > 0) sets.push_back("platoon.vehicles=" + std::to_string(vehicles));
    ro.figures = !no_figures;
    ro.initial_set = !run_no_initial_set;
    ro.max_output = smc::app::parse_bytes(max_output);
    if (!(ro.max_output > 0)) {
      std::fprintf(stderr, "smc: error: --max-output %s: expected a size such as 1G, 500M or 2e9 bytes\n",
                   max_output.c_str());
      return smc::app::kBadInput;
    }
    return smc::app::run_command(target, sets, ro);
  }
  if (*sweep) {
    swo.figures = !sw_no_figures;
    swo.initial_set = !sw_no_initial_set;
    swo.max_output = smc::app::parse_bytes(sw_max_output);
    if (!(swo.max_output > 0)) {
      std::fprintf(stderr, "smc: error: --max-output %s: expected a size such as 1G, 500M or 2e9 bytes\n",
                   sw_max_output.c_str());
      return smc::app::kBadInput;
    }
    return smc::app::sweep_command(starget, ssets, swo);
  }
  if (*params) return smc::app::params_command(ptarget, psets);
  if (*verify) return smc::app::verify_command(vtarget, vsets, vo);
  if (*tune) {
    to.figures = !t_no_figures;
    to.initial_set = !t_no_initial_set;
    std::string cmd = "smc";
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      cmd += a.find_first_of(" ()'") == std::string::npos ? " " + a : " '" + a + "'";
    }
    return smc::app::tune_command(ttarget, tsets, to, cmd);
  }
  if (*exp) return smc::app::export_command(etarget, esets, eo);
  if (*cmp) {
    co.figures = !c_no_figures;
    return smc::app::compare_command(crun1, crun2, co);
  }
  return smc::app::kBadInput;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run_main(argc, argv);
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "smc: error: out of memory (the run needs more memory than this machine has; "
                         "lower sim.T, the output rate or the size of the system)\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "smc: internal error: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "smc: internal error (unknown exception)\n");
  }
  return smc::app::kFailed;
}
