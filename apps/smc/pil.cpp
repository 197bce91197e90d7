#include "pil.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

#include <fmt/format.h>

#include "registry.hpp"
#include "run.hpp"

namespace smc::app {

namespace fs = std::filesystem;

namespace {

bool on_path(const std::string& tool) {
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "");
  std::string dir;
  while (std::getline(ss, dir, ':'))
    if (!dir.empty() && ::access((fs::path(dir) / tool).c_str(), X_OK) == 0) return true;
  return false;
}

/// The last lines of a log, for an error message.
std::string tail_of(const fs::path& log, std::size_t lines = 25) {
  std::ifstream f(log);
  std::vector<std::string> all;
  for (std::string l; std::getline(f, l);) all.push_back(l);
  std::string s;
  for (std::size_t i = all.size() > lines ? all.size() - lines : 0; i < all.size(); ++i) s += "  " + all[i] + "\n";
  return s;
}

/// Starts argv[0] (looked up on PATH) in `cwd` with stdout and stderr
/// appended to `log`; returns its pid (the child's exec failure: exit 127).
/// own_group: in a process group of its own, so that a Ctrl-C at the terminal
/// reaches smc alone, which then ends the loop and lets the firmware finish.
pid_t spawn(const std::vector<std::string>& argv, const fs::path& cwd, const fs::path& log, bool own_group = false) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(fmt::format("cannot start {}: {}", argv[0], std::strerror(errno)));
  if (pid == 0) {  // the child: only async-signal-safe calls until exec
    if (own_group) ::setpgid(0, 0);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::close(fd);
    }
    const int null = ::open("/dev/null", O_RDONLY);
    if (null >= 0) ::dup2(null, 0);
    if (::chdir(cwd.c_str()) != 0) ::_exit(127);
    ::execvp(args[0], args.data());
    ::_exit(127);
  }
  return pid;
}

/// Runs a tool to its end; throws with the log's tail when it fails.
void run_tool(const std::vector<std::string>& argv, const fs::path& cwd, const fs::path& log, const char* what) {
  const pid_t pid = spawn(argv, cwd, log);
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(st) || WEXITSTATUS(st) != 0)
    throw std::runtime_error(fmt::format("{} failed (log {}):\n{}", what, log.string(), tail_of(log)));
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

void check_pil_tools() {
  for (const char* tool : {"arm-none-eabi-g++", "arm-none-eabi-size", "cmake", "ninja", "qemu-system-arm"})
    if (!on_path(tool))
      throw cases::InputError(fmt::format("--pil cortex-m3 needs {} on PATH (Debian: gcc-arm-none-eabi, "
                                          "libnewlib-arm-none-eabi, libstdc++-arm-none-eabi-newlib, cmake, ninja-build, "
                                          "qemu-system-arm; scripts/setup.sh installs them)",
                                          tool));
}

PilImage build_pil_image(const cases::Scenario& sc, const std::vector<std::string>& sets, const fs::path& work) {
  check_pil_tools();
  PilImage img;
  img.precision = sc.values.count("controller.precision") ? sc.text("controller.precision") : "double";
  const fs::path project = work / "fw", build = work / "build", log = work / "build.log";
  write_firmware_project(sc, sets, project);
  run_tool({"cmake", "-S", project.string(), "-B", build.string(), "-G", "Ninja",
            "-DCMAKE_TOOLCHAIN_FILE=cortex-m3/arm-none-eabi.cmake", "-DSMC_HOOKS=pil", "-DSMC_PRECISION=" + img.precision},
           work, log, "configuring the firmware (cmake)");
  run_tool({"cmake", "--build", build.string()}, work, log, "building the firmware (arm-none-eabi-g++)");
  img.elf = build / "firmware.elf";
  const fs::path size_log = work / "size.txt";
  run_tool({"arm-none-eabi-size", img.elf.string()}, work, size_log, "arm-none-eabi-size");
  std::ifstream f(size_log);
  std::string header, line;
  std::getline(f, header);
  std::getline(f, line);
  std::istringstream ls(line);
  long text = 0, data = 0, bss = 0;
  ls >> text >> data >> bss;
  img.size = {{"text", text}, {"data", data}, {"bss", bss}, {"flash_bytes", text + data}, {"ram_bytes", data + bss}};
  return img;
}

QemuLink::QemuLink(const PilImage& image, const fs::path& work, double timeout_s) : work_(work), timeout_s_(timeout_s) {
  try {
    start(image);
  } catch (...) {
    shutdown();  // QEMU, the pipes and their files do not outlive a failed start
    throw;
  }
}

void QemuLink::start(const PilImage& image) {
  const fs::path& work = work_;
  const fs::path pin = work / "pil_in", pout = work / "pil_out";
  for (const auto& p : {pin, pout})
    if (::mkfifo(p.c_str(), 0600) != 0)
      throw std::runtime_error(fmt::format("cannot create the pipe {}: {}", p.string(), std::strerror(errno)));
  // the read end first (it never blocks), then QEMU, whose firmware opens
  // pil_out for writing and pil_in for reading, then our write end of pil_in
  out_fd_ = ::open(pout.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (out_fd_ < 0) throw std::runtime_error(fmt::format("cannot open {}: {}", pout.string(), std::strerror(errno)));
  pid_ = spawn({"qemu-system-arm", "-M", "lm3s6965evb", "-nographic", "-monitor", "none", "-serial", "none",
                "-semihosting-config", "enable=on,target=native", "-icount", "shift=7", "-kernel", image.elf.string()},
               work, work / "qemu.log", true);
  const auto t0 = std::chrono::steady_clock::now();
  while ((in_fd_ = ::open(pin.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC)) < 0) {
    if (errno != ENXIO) fail(fmt::format("cannot open {}: {}", pin.string(), std::strerror(errno)));
    int st = 0;
    if (::waitpid(pid_, &st, WNOHANG) == pid_) {
      pid_ = -1;
      fail("QEMU stopped before the firmware opened its pipes");
    }
    if (seconds_since(t0) > timeout_s_) fail(fmt::format("the firmware did not open its pipes within {} s", timeout_s_));
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ::fcntl(in_fd_, F_SETFL, ::fcntl(in_fd_, F_GETFL) & ~O_NONBLOCK);  // writes block (a record is one atomic write)
  char hello[48];
  read_exact(hello, sizeof hello, "its greeting");
  if (std::memcmp(hello, "SMCPIL01", 8) != 0) fail("its greeting is not SMCPIL01");
  law.assign(hello + 8, strnlen(hello + 8, 24));
  std::uint32_t v[4];
  std::memcpy(v, hello + 32, sizeof v);
  n_in = v[0];
  n_out = v[1];
  if (n_in > 64 || n_out > 64) fail("its greeting announces more than 64 inputs or outputs");
  if (v[2] != (image.precision == "float" ? 4u : 8u)) fail("its precision is not the one it was built for");
}

QemuLink::~QemuLink() { shutdown(); }

void QemuLink::shutdown() {
  if (in_fd_ >= 0) ::close(in_fd_);
  if (out_fd_ >= 0) ::close(out_fd_);
  in_fd_ = out_fd_ = -1;
  if (pid_ > 0) {
    ::kill(pid_, SIGKILL);
    int st = 0;
    ::waitpid(pid_, &st, 0);
    pid_ = -1;
  }
  std::error_code ec;
  fs::remove(work_ / "pil_in", ec);
  fs::remove(work_ / "pil_out", ec);
}

void QemuLink::fail(const std::string& what) {
  throw std::runtime_error(fmt::format("processor-in-the-loop: {} (after {} samples); QEMU's output:\n{}", what,
                                       exchanges, tail_of(work_ / "qemu.log", 10)));
}

void QemuLink::read_exact(void* buf, std::size_t n, const char* what) {
  auto* p = static_cast<char*>(buf);
  std::size_t got = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (got < n) {
    pollfd pfd{out_fd_, POLLIN, 0};
    const int r = ::poll(&pfd, 1, 100);
    if (r < 0 && errno != EINTR) fail(fmt::format("poll: {}", std::strerror(errno)));
    if (r > 0) {
      const ssize_t k = ::read(out_fd_, p + got, n - got);
      if (k > 0) {
        got += static_cast<std::size_t>(k);
        continue;
      }
      if (k == 0) fail(fmt::format("the firmware closed its pipe before {}", what));
      if (errno != EAGAIN && errno != EINTR) fail(fmt::format("reading {}: {}", what, std::strerror(errno)));
    }
    int st = 0;
    if (pid_ > 0 && ::waitpid(pid_, &st, WNOHANG) == pid_) {
      pid_ = -1;
      fail(fmt::format("QEMU stopped before {}", what));
    }
    if (seconds_since(t0) > timeout_s_) fail(fmt::format("no answer within {} s for {}", timeout_s_, what));
  }
}

bool QemuLink::exchange(const double* in, double* out) {
  const std::size_t bytes = sizeof(double) * n_in;
  // one write of <= 512 bytes (< PIPE_BUF): atomic, and a broken pipe is EPIPE (SIGPIPE is ignored while we run)
  struct sigaction ign{}, old{};
  ign.sa_handler = SIG_IGN;
  ::sigaction(SIGPIPE, &ign, &old);
  const ssize_t w = ::write(in_fd_, in, bytes);
  const int err = errno;
  ::sigaction(SIGPIPE, &old, nullptr);
  if (w != static_cast<ssize_t>(bytes))
    fail(fmt::format("writing sample {}'s inputs: {}", exchanges, w < 0 ? std::strerror(err) : "a short write"));
  double rec[66];
  read_exact(rec, sizeof(double) * (n_out + 2), "the sample's outputs");
  for (std::size_t k = 0; k < n_out; ++k) out[k] = rec[k];
  ticks_.push_back(rec[n_out + 1]);
  ++exchanges;
  return rec[n_out] != 0.0;
}

nlohmann::json QemuLink::finish() {
  ::close(in_fd_);  // the firmware's next read is short: its loop ends
  in_fd_ = -1;
  char tr[40];
  read_exact(tr, sizeof tr, "its trailer");
  if (std::memcmp(tr, "SMCEND01", 8) != 0) fail("its trailer is not SMCEND01");
  std::uint32_t v[8];
  std::memcpy(v, tr + 8, sizeof v);
  const auto t0 = std::chrono::steady_clock::now();
  int st = 0;
  while (pid_ > 0 && ::waitpid(pid_, &st, WNOHANG) != pid_) {
    if (seconds_since(t0) > 10.0) fail("QEMU did not exit after the trailer");
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  pid_ = -1;
  if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) fail("the firmware exited with a failure");
  // tools/compare_tape.py's calibration: ticks per instruction from two loops
  // of known length (2 instructions per iteration), an empty step's ticks off
  const double ratio = (static_cast<double>(v[4]) - static_cast<double>(v[3])) / (2.0 * static_cast<double>(v[2]));
  double sum = 0.0, mx = 0.0;
  for (double t : ticks_) {
    const double ins = (t - static_cast<double>(v[5])) / ratio;
    sum += ins;
    mx = std::max(mx, ins);
  }
  const double mean = ticks_.empty() ? 0.0 : sum / static_cast<double>(ticks_.size());
  return {{"samples", v[0]},
          {"refused", v[1]},
          {"ticks_per_instruction", ratio},
          {"instructions_per_step_mean", mean},
          {"instructions_per_step_max", mx},
          {"stack_bytes", v[6]}};
}

}  // namespace smc::app
