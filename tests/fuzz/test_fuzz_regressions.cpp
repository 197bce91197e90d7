// Replays every input that once crashed, aborted or hung smc (found by the
// fuzzer or by hand) through the same path as the fuzzer. Each must end
// (CTest's timeout catches a hang) with a clear answer: bad input, or a run.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "fuzz_one.hpp"

namespace fs = std::filesystem;

TEST(FuzzRegressions, EveryOnceFailingInputGetsAClearAnswer) {
  const fs::path dir = fs::path(SMC_SOURCE_DIR) / "tests" / "fuzz" / "regressions";
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::ifstream in(e.path(), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string s = ss.str();
    const auto o = smc::fuzz::run_one(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
    // the file's first line says what it must give: "# expect: bad input" or "# expect: ran"/"verified"
    const std::string first = s.substr(0, s.find('\n'));
    const auto p = first.find("expect: ");
    ASSERT_NE(p, std::string::npos) << e.path() << ": first line must be '# expect: ...'";
    EXPECT_EQ(first.substr(p + 8), smc::fuzz::to_string(o)) << e.path() << "\n" << smc::fuzz::last_message();
    ++n;
  }
  EXPECT_GE(n, 15);
}

TEST(FuzzRegressions, EverySeedOfTheCorpusRuns) {
  // the seed corpus is cases/*.yaml: each shipped case runs (bounded) and verifies where it can
  int n = 0;
  for (const auto& e : fs::directory_iterator(fs::path(SMC_SOURCE_DIR) / "cases")) {
    if (e.path().extension() != ".yaml") continue;
    std::ifstream in(e.path(), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string s = ss.str();
    EXPECT_NE(smc::fuzz::run_one(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()), smc::fuzz::Outcome::BadInput)
        << e.path() << "\n" << smc::fuzz::last_message();
    ++n;
  }
  EXPECT_GE(n, 15);
}
