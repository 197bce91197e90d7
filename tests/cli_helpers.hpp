// Running the `smc` binary from tests: exit code and output, in a folder,
// with extra environment, or in the background (to signal it).
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

namespace smc_test {

namespace fs = std::filesystem;

struct Result {
  int code;         // exit code; 128 + signal if killed by one
  std::string out;  // stdout + stderr
};

inline int decode(int st) { return WIFEXITED(st) ? WEXITSTATUS(st) : WIFSIGNALED(st) ? 128 + WTERMSIG(st) : -1; }

/// `smc ARGS` through the shell; `prefix` may set the folder or environment
/// ("cd DIR && ", "SMC_PYTHON=... ").
inline Result smc(const std::string& args, const std::string& prefix = "") {
  const std::string cmd = prefix + std::string(SMC_BINARY) + " " + args + " 2>&1";
  std::FILE* p = ::popen(cmd.c_str(), "r");
  std::string out;
  char buf[1024];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int st = ::pclose(p);
  return {decode(st), out};
}

/// The per-process test folder, removed with everything in it when the test
/// process ends (set SMC_KEEP_TEST_FILES=1 to keep it for a look).
inline const fs::path& test_root() {
  struct Root {
    fs::path path;
    ~Root() {
      std::error_code ec;
      if (!std::getenv("SMC_KEEP_TEST_FILES")) fs::remove_all(path, ec);
    }
  };
  static const Root root{fs::temp_directory_path() / ("smc_cli_test_" + std::to_string(::getpid()))};
  return root.path;
}

/// A fresh folder path (not created) below the per-process test folder.
inline fs::path tmpdir(const std::string& name) {
  const fs::path d = test_root() / name;
  fs::remove_all(d);
  fs::create_directories(d.parent_path());
  return d;
}

inline std::string slurp(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// `smc ARGS` in the background, output to `log`; returns its pid.
inline pid_t smc_background(const std::string& args, const fs::path& log, const std::string& prefix = "") {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string cmd = prefix + "exec " + std::string(SMC_BINARY) + " " + args + " > '" + log.string() + "' 2>&1";
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

/// Wait until `log` contains `text` (or `seconds` pass); true if it did.
inline bool wait_for_text(const fs::path& log, const std::string& text, double seconds) {
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds) {
    if (slurp(log).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

inline int wait_exit(pid_t pid) {
  int st = 0;
  ::waitpid(pid, &st, 0);
  return decode(st);
}

/// No hidden staging folder (".NAME.partial-PID") left in `dir`.
inline std::string staging_left(const fs::path& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().filename().string().find(".partial") != std::string::npos) return e.path().string();
  return "";
}

}  // namespace smc_test
