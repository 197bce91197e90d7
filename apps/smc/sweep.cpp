// `smc sweep CASE --samples N --seed S`: seeded Monte Carlo over admissible
// uncertainty (cases/sweep.hpp, docs/sweeps.md), on all cores, and over MPI
// ranks when started by mpirun (built with OpenMPI: SMC_HAVE_MPI).
#include <fcntl.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <mutex>
#include <thread>

#include <fmt/format.h>

#ifdef SMC_HAVE_MPI
#include <mpi.h>
#endif

#include "run.hpp"
#include "signals.hpp"
#include "sweep.hpp"
#include "smc/sim/output.hpp"

extern char** environ;

namespace smc::app {

namespace fs = std::filesystem;

namespace {

/// Started by mpirun/mpiexec (OpenMPI, MPICH, Slurm's PMI): the sweep is split across the ranks.
bool under_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (const char* s = std::getenv(v); s && *s) return true;
  return false;
}

/// The progress line on stderr: on a terminal it rewrites itself four times
/// a second; in a log, a line every 10 s and at every tenth of the sweep.
class SweepProgressLine {
 public:
  SweepProgressLine(std::string name, long total, long already)
      : name_(std::move(name)), total_(total), already_(already), tty_(::isatty(2) == 1) {}
  void operator()(long done, long failed, double elapsed, bool last = false) {
    std::lock_guard<std::mutex> lock(m_);
    const long tenth = std::max<long>(1, (total_ - already_) / 10);
    const bool step = done / tenth != shown_tenth_;
    if (!last && elapsed - last_ < (tty_ ? 0.25 : 10.0) && !step) return;
    const long all = already_ + done;
    if (last && all == last_all_) {  // the closing call after the last sample: end the line once
      if (tty_) std::fprintf(stderr, "\n");
      return;
    }
    last_ = elapsed;
    last_all_ = all;
    shown_tenth_ = done / tenth;
    const double rate = done > 0 ? elapsed / static_cast<double>(done) : 0.0;
    const double eta = rate * static_cast<double>(total_ - all);
    const int w = 24, filled = total_ > 0 ? static_cast<int>(w * all / total_) : w;
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(w, '.');
    std::fprintf(stderr, "%ssmc sweep: %s [%s] %ld/%ld samples, %ld failed, %.1f s, ETA %s%s", tty_ ? "\r" : "",
                 name_.c_str(), bar.c_str(), all, total_, failed, elapsed,
                 done > 0 ? fmt::format("{:.0f} s", eta).c_str() : "?", tty_ && !last ? "" : "\n");
    std::fflush(stderr);
  }

 private:
  std::mutex m_;
  std::string name_;
  long total_, already_;
  bool tty_;
  double last_ = -1e9;
  long shown_tenth_ = -1, last_all_ = -1;
};

// tools/plot_sweep.py (embedded) on the folder's summary.json and sweep.csv
bool draw_sweep_figures(const fs::path& dir, const std::vector<std::string>& formats) {
  const fs::path script = dir / ".plot_sweep.py";
  {
    std::ofstream f(script);
    f << cases::sweep_plot_script();
    if (!f) return false;
  }
  std::string fmts;
  for (const auto& s : formats) fmts += (fmts.empty() ? "" : ",") + s;
  const bool ok = run_python({script.string(), dir.string(), fmts}) == 0;
  std::error_code ec;
  fs::remove(script, ec);
  return ok;
}

std::string fmt_count(const nlohmann::json& c) {
  if (c.is_null()) return "n/a";
  return fmt::format("{}/{}", c["count"].get<long>(), c["of"].get<long>());
}

void print_summary(const cases::SweepPlan& plan, const nlohmann::json& s, const fs::path& dir) {
  const auto& r = s["robustness"];
  std::printf("%s: %ld samples (seed %llu)\n", plan.base().case_name.c_str(), plan.total(),
              static_cast<unsigned long long>(plan.definition().seed));
  std::printf("  completed %s, stayed in the domain %s, reached within ||sigma0||/eta %s, safe spacing %s, "
              "converged %s, no violation %s\n",
              fmt_count(r["completed"]).c_str(), fmt_count(r["stayed_in_domain"]).c_str(),
              fmt_count(r["reached_within_bound"]).c_str(), fmt_count(r["safe_spacing"]).c_str(),
              fmt_count(r["converged"]).c_str(), fmt_count(r["no_violation"]).c_str());
  const auto& q = s["quantiles"];
  for (const char* c : {"reaching_time", "final_error", "max_abs_u", "domain_margin", "min_spacing_margin",
                        "chattering_index", "string_stability_gain"})
    if (q.contains(c))
      std::printf("  %-22s min %-11.4g median %-11.4g p95 %-11.4g max %.4g\n", c, q[c]["min"].get<double>(),
                  q[c]["median"].get<double>(), q[c]["p95"].get<double>(), q[c]["max"].get<double>());
  if (s.contains("by_value"))  // a list's values side by side, on the same draws
    for (const auto& [key, values] : s["by_value"].items())
      for (const auto& [v, e] : values.items()) {
        const auto& rv = e["robustness"];
        std::string line = fmt::format("  {} = {}: completed {}, within bound {}, safe spacing {}, no violation {}",
                                       key, v, fmt_count(rv["completed"]), fmt_count(rv["reached_within_bound"]),
                                       fmt_count(rv["safe_spacing"]), fmt_count(rv["no_violation"]));
        for (const char* c : {"reaching_time", "max_abs_u", "min_spacing_margin"})
          if (e.contains(c)) line += fmt::format(", {} median {:.4g}", c, e[c]["median"].get<double>());
        std::printf("%s\n", line.c_str());
      }
  std::printf("  wrote %s/{sweep.csv, traces.csv, sweep.json, summary.json}\n", dir.string().c_str());
}

#ifdef SMC_HAVE_MPI
// tags of the rows a worker rank sends to rank 0
constexpr int kTagRow = 1, kTagDone = 2;

void mpi_send_string(const std::string& s, int tag) {
  MPI_Send(s.data(), static_cast<int>(s.size()), MPI_CHAR, 0, tag, MPI_COMM_WORLD);
}
#endif

}  // namespace

int sweep_command(const std::string& case_or_file, const std::vector<std::string>& sets, const SweepCliOptions& o) {
  g_signal.store(0);
  int rank = 0, size = 1;
  const bool mpi = under_mpi();
#ifdef SMC_HAVE_MPI
  struct MpiSession {
    bool on = false;
    ~MpiSession() {
      if (on) MPI_Finalize();
    }
  } session;
  if (mpi) {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);  // only this thread calls MPI
    session.on = true;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
  }
#else
  if (mpi) {
    std::fprintf(stderr,
                 "smc: error: smc sweep was started by mpirun, but this smc was built without MPI (install "
                 "libopenmpi-dev and rebuild: scripts/setup.sh does); run it without mpirun to use the cores of "
                 "this machine\n");
    return kBadInput;
  }
#endif
  const int threads = o.threads > 0 ? o.threads
                      : mpi           ? 1
                                      : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  auto say = [&](const char* kind, const std::string& msg) {
    if (rank == 0) std::fprintf(stderr, "smc: %s: %s\n", kind, msg.c_str());
  };
  cases::SweepDefinition def;
  def.target = case_or_file;
  def.sets = sets;
  def.samples = o.samples;
  def.seed = o.seed;
  def.initial_set = o.initial_set;
  cases::RunLimits limits;
  limits.max_output_bytes = o.max_output;
  limits.max_state_bytes = o.max_output;
  std::optional<cases::SweepPlan> plan;
  int plan_rc = kOk;
  try {
    plan.emplace(def, limits);
  } catch (const cases::InputError& e) {
    std::fprintf(stderr, "smc: error: %s%s\n", mpi ? fmt::format("rank {}: ", rank).c_str() : "", e.what());
    plan_rc = kBadInput;
  }
#ifdef SMC_HAVE_MPI
  if (mpi) MPI_Allreduce(MPI_IN_PLACE, &plan_rc, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);  // a rank without the case stops all
#endif
  if (plan_rc != kOk) return plan_rc;
  const fs::path dir = o.out_dir.empty() ? fs::path("out") / (plan->base().case_name + "-sweep") : fs::path(o.out_dir);
  const cases::SweepFiles files{dir};
  // rank 0 opens the folder; the others learn what is done from it
  cases::SweepState state;
  int open_rc = kOk;
  std::string open_msg;
  int lock_fd = -1;
  fs::path lock_path;
  struct LockRelease {
    int& fd;
    fs::path& path;
    ~LockRelease() {
      if (fd < 0) return;
      ::unlink(path.c_str());  // while held: the next sweep there creates its own
      ::close(fd);
    }
  } lock_release{lock_fd, lock_path};
  if (rank == 0) {
    try {
      // one sweep at a time in a folder: a lock next to it (released when the process ends, however it ends)
      std::error_code ec;
      if (fs::is_directory(dir, ec) || !fs::exists(dir, ec)) {
        fs::create_directories(dir.parent_path().empty() ? fs::path(".") : dir.parent_path(), ec);
        const fs::path lock = dir.parent_path() / ("." + dir.filename().string() + ".sweep-lock");
        lock_fd = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
        if (lock_fd >= 0 && ::flock(lock_fd, LOCK_EX | LOCK_NB) != 0) {
          ::close(lock_fd);
          lock_fd = -1;
          throw sim::OutputRefused(fmt::format("--out {}: another smc sweep is running in it", dir.string()));
        }
        lock_path = lock;
      }
      cases::SweepOptions so;
      so.resume = o.resume;
      so.force = o.force;
      state = cases::open_sweep_folder(*plan, files, so);
    } catch (const sim::OutputRefused& e) {
      open_rc = kBadInput;
      open_msg = e.what();
    } catch (const std::exception& e) {
      open_rc = kIoError;
      open_msg = std::string("cannot write the sweep's folder: ") + e.what();
    }
  }
#ifdef SMC_HAVE_MPI
  if (mpi) {
    MPI_Bcast(&open_rc, 1, MPI_INT, 0, MPI_COMM_WORLD);
    long n = static_cast<long>(state.done.size());
    MPI_Bcast(&n, 1, MPI_LONG, 0, MPI_COMM_WORLD);
    state.done.resize(static_cast<std::size_t>(n));
    if (n > 0) MPI_Bcast(state.done.data(), static_cast<int>(n), MPI_LONG, 0, MPI_COMM_WORLD);
  }
#endif
  if (open_rc != kOk) {
    say("error", open_msg);
    return open_rc;
  }
  // the samples still missing, dealt to the ranks in turn (the same list on every rank)
  std::vector<char> mine(static_cast<std::size_t>(plan->total()), 0);
  long pending = 0;
  {
    std::size_t j = 0;
    for (long k = 0; k < plan->total(); ++k) {
      while (j < state.done.size() && state.done[j] < k) ++j;
      if (j < state.done.size() && state.done[j] == k) continue;
      if (pending++ % size == rank) mine[static_cast<std::size_t>(k)] = 1;
    }
  }
  const long already = static_cast<long>(state.done.size());
  if (rank == 0 && already > 0) say("note", fmt::format("--resume: {} of {} samples on disk, {} to run", already, plan->total(), pending));
  if (rank == 0 && mpi) say("note", fmt::format("{} MPI ranks x {} threads", size, threads));
  SignalGuard signals;
  SweepProgressLine line(plan->base().case_name, plan->total(), already);
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  cases::SweepOptions so;
  so.threads = threads;
  so.stop = [] { return SignalGuard::raised(); };
  so.mine = [&](long k) { return mine[static_cast<std::size_t>(k)] != 0; };
  bool complete = true;
  std::string failure;
  try {
    if (!mpi) {
      so.progress = [&](const cases::SweepProgress& p) { line(p.done, p.failed, p.elapsed); };
      complete = cases::run_samples(*plan, files, state, so);
    }
#ifdef SMC_HAVE_MPI
    else if (rank == 0) {
      // rank 0: its own samples on worker threads, the other ranks' rows received here
      std::atomic<long> done{0}, failed{0};
      std::atomic<bool> local_finished{false}, local_complete{true};
      std::exception_ptr local_error;
      std::atomic<long> local_failed{0};
      so.progress = [&](const cases::SweepProgress& p) {
        ++done;
        local_failed = p.failed;
      };
      std::thread local([&] {
        try {
          local_complete = cases::run_samples(*plan, files, state, so);
        } catch (...) {
          local_error = std::current_exception();
        }
        local_finished = true;
      });
      int workers_left = size - 1;
      bool remote_complete = true;
      std::exception_ptr recv_error;
      while (workers_left > 0 || !local_finished) {
        int flag = 0;
        MPI_Status st;
        MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
        if (!flag) {
          std::this_thread::sleep_for(std::chrono::milliseconds(2));
          line(done.load(), failed.load() + local_failed.load(), elapsed());
          continue;
        }
        int n = 0;
        MPI_Get_count(&st, MPI_CHAR, &n);
        std::string msg(static_cast<std::size_t>(n), '\0');
        MPI_Recv(msg.data(), n, MPI_CHAR, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        if (st.MPI_TAG == kTagDone) {
          --workers_left;
          if (msg != "complete") remote_complete = false;
          if (msg.rfind("error: ", 0) == 0)
            std::fprintf(stderr, "smc: error: rank %d: %s\n", st.MPI_SOURCE, msg.substr(7).c_str());
          continue;
        }
        const auto nl = msg.find('\n');
        const std::string csv = msg.substr(nl + 1);
        if (!recv_error) try {
            cases::append_sample_lines(files, msg.substr(0, nl), csv);
          } catch (...) {
            recv_error = std::current_exception();  // kept; the loop drains the other ranks, then rethrows
          }
        ++done;
        if (csv.find(",completed,") == std::string::npos) ++failed;
        line(done.load(), failed.load() + local_failed.load(), elapsed());
      }
      local.join();
      if (local_error) std::rethrow_exception(local_error);
      if (recv_error) std::rethrow_exception(recv_error);
      complete = local_complete && remote_complete;
    } else {
      // a worker rank: rows go to rank 0 as they finish (from this thread: MPI_THREAD_FUNNELED)
      std::mutex qm;
      std::deque<std::string> queue;
      std::atomic<bool> finished{false};
      bool ok = true;
      std::exception_ptr error;
      std::string error_text;
      so.sink = [&](const cases::SampleRow& r) {
        std::lock_guard<std::mutex> lock(qm);
        queue.push_back(cases::sample_trace_line(r) + "\n" + r.csv);
      };
      std::thread local([&] {
        try {
          ok = cases::run_samples(*plan, files, state, so);
        } catch (const std::exception& e) {
          error = std::current_exception();
          error_text = e.what();
          ok = false;
        } catch (...) {
          error = std::current_exception();
          error_text = "unknown exception";
          ok = false;
        }
        finished = true;
      });
      for (;;) {
        std::deque<std::string> batch;
        {
          std::lock_guard<std::mutex> lock(qm);
          batch.swap(queue);
        }
        for (const auto& s : batch) mpi_send_string(s, kTagRow);
        if (batch.empty()) {
          if (finished) {
            std::lock_guard<std::mutex> lock(qm);
            if (queue.empty()) break;
          }
          std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
      }
      local.join();
      mpi_send_string(ok ? "complete" : error ? "error: " + error_text : "stopped", kTagDone);
      return ok ? kOk : error ? kFailed : kInterrupted;
    }
#endif
  } catch (const sim::OutputError& e) {
    say("error", fmt::format("writing {}: {}", dir.string(), e.what()));
    return kIoError;
  } catch (const std::exception& e) {
    failure = e.what();
  }
  if (!failure.empty()) {
    say("error", fmt::format("the sweep stopped: {} (the finished samples are in {}; --resume continues)", failure,
                             dir.string()));
    return kFailed;
  }
  if (!complete || SignalGuard::raised()) {
    say("note", fmt::format("interrupted ({}): the finished samples are in {}; run the same command with --resume "
                            "to run only the missing ones",
                            SignalGuard::name(), dir.string()));
    return kInterrupted;
  }
  nlohmann::json summary;
  try {
    summary = cases::finish_sweep(*plan, files);
  } catch (const std::exception& e) {
    say("error", e.what());
    return kIoError;
  }
  const auto& rob = summary["robustness"];
  line(pending, plan->total() - rob["completed"]["count"].get<long>(), elapsed(), true);
  if (o.figures && !draw_sweep_figures(dir, o.figure_formats))
    say("warning", fmt::format("the figures were not drawn (/usr/bin/python3 with matplotlib; see {}/figures)", dir.string()));
  print_summary(*plan, summary, dir);
  if (o.strict) {
    const long bad = plan->total() - rob["clean"]["count"].get<long>();
    if (bad > 0) {
      say("error", fmt::format("--strict: {} samples failed or broke a condition (sweep.csv: status, violations)", bad));
      return kFailed;
    }
  }
  return kOk;
}

}  // namespace smc::app
