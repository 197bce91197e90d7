// Every built-in case gives the trajectory, metrics and verify verdicts it
// gave before the toolkit refactor: tests/regression/CASE.json holds 25
// sampled rows (all columns), the metrics and the verdicts, written by
// tools/regression_baseline.py from the build before it (commit 69c6378);
// cart-pole.json, grf-interconnected3.json, ch8-platoon3.json and
// ch8-platoon3-eps0.01.json (cases added after it) from the builds that added them.
// Values agree to 1e-12 relative to the column's scale. One stored value was
// changed since, with its reason: the cstr Theorem 6.2 margin (350.3626 ->
// 350.5515) when the search region became the exact image T(D) of the
// domain (model/cstr.hpp, design::image) instead of a hand-widened box
// (|z_i2| <= 100.4); the verdict is the same. And the ch8 (8.56)-(8.57)
// margin (-1.70426 -> -1.70435) when its check left the ball ||x_j^a|| <=
// r_min out instead of moving points inside it out to its sphere (the
// declared condition is asked on the same set by the sampled search and the
// certifier); the verdict is the same. The chapter-5 verify lists gained
// the row "Theorem 5.1, w nondecreasing" (a note of the Theorem 5.1 row
// before) when every condition became a declared one: their verify lists
// were rewritten from that build; the run rows and metrics are the old ones.
// cart-pole.json was rewritten when its model moved to smc/model/cart_pole.hpp
// for the firmware and took smc::math::sin/cos (bit-identical on host and
// Cortex-M3) instead of glibc's, which differ in the last bit: the
// trajectory moved by up to 2e-10 (v, theta_dot; the solver's rtol is 1e-9),
// 6 fewer right-hand sides of 17 221, the same verdicts. The stored
// "figures" (the declarations for the plotter) of cart-pole.json and
// grf-interconnected3.json were rewritten when their labels became TeX and
// cart-pole gained its phase portrait; nothing else in them changed. The
// stored "figures" of every baseline that holds them gained the case's phase
// portrait (platoon_phase, ch5_phase, ch7_phase, ch8_phase): only that figure
// was added, every other value is the same. ahs-platoon.json and
// ahs-platoon6.json were rewritten when the platoon's law was exported to the
// Cortex-M3 (one image per vehicle): the bounds' sines and cosines became
// smc::math::sin/cos (bit-identical on host and firmware; glibc's differ in
// the last bit) and zeta_i the library's AffineNormBound. The trajectories
// moved by up to about 1e-10 relative (the solver's rtol is 1e-7), the
// right-hand sides by 1 % (136 765 against 135 385, 137 575 against
// 138 277), final_state_norm by 2e-8 relative; every verdict, the reaching
// and settling times and the spacing margins to 1e-11 are the same.
// cstr.json was rewritten when the CSTR's law was exported the same way: the
// cascade's Arrhenius terms take smc::math::exp, its bounds smc::math::sin/cos.
// The run moved by at most 1.6e-11 of a column's scale (Q1), final_state_norm
// by 7e-10 relative, the Theorem 6.1 margin by 4e-17; the same steps (105),
// right-hand sides (762), reaching and settling times and verdicts.
// ch8-platoon3.json and ch8-platoon3-eps0.01.json were rewritten when
// chapter 8's law was exported: its model's tan, sin, cos and atan became
// smc::math's. The runs moved by at most 1.3e-9 of a column's scale (F2, x35;
// the boundary layer eps = 0.001 amplifies last-bit changes), the right-hand
// sides by 0.4 %, final_state_norm by 6e-13 relative; every verdict is the same.
// The six wmr-ch5-*.json were rewritten when the law (5.27) took J = d sigma/dx
// of (5.45) in closed form (WmrGrfSigma::value_and_jacobian, equal to autodiff's
// to 1e-14) instead of by autodiff: the runs moved at the solver's tolerance
// (rtol 1e-9): the states by at most 1.7e-8 of a column's scale (qy of the
// corner), 6.6e-10 absolute in the nominal runs' errors that sit below 5e-10
// (x21 of experiment-nominal), the inputs by up to 3.7e-7 of their scale
// (omega of lemniscate-nominal: the boundary layer eps = 0.01 amplifies the
// state's last bits); steps and right-hand sides within 2 %, position errors
// to 1e-13, every verdict the same.
// wmr-ch5-lemniscate-sta.json, ahs-platoon6-sta.json (the super-twisting
// cases, beyond the thesis: docs/super-twisting.md) and ahs-platoon6-v2v.json
// (docs/v2v.md) are from the build that added them; the other baselines were
// untouched by it. cart-pole.json was rewritten again when smc came to
// depend on SDPA (smc tune): Debian's libsdpa-dev pulls in OpenBLAS, whose
// priority makes it the system's BLAS and LAPACK (update-alternatives), so
// SLICOT's pole placement gives K_3 one bit different (-1.5606523955147815
// -> ...813); the trajectory moved by at most 4.4e-9 of a column's scale
// (u), 17 191 right-hand sides instead of 17 215, the same verdicts. The
// other baselines are unchanged under OpenBLAS.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "registry.hpp"

namespace fs = std::filesystem;
using namespace smc;

namespace {

constexpr double kRel = 1e-12;

bool close(double a, double b, double scale) { return std::abs(a - b) <= kRel * std::max({std::abs(b), scale, 1e-300}); }

/// Numbers to 1e-12 relative (also inside arrays), everything else equal. A
/// metric at rounding level (|value| < 1e-14, e.g. ch8's
/// realisation_excess_over_bounds, 2e-16: psi^a meets its bound exactly) is
/// compared absolutely: its digits are rounding, not a result.
void expect_same(const nlohmann::json& got, const nlohmann::json& want, const std::string& key) {
  if (want.is_number() && got.is_number()) {
    EXPECT_TRUE(close(got.get<double>(), want.get<double>(), 1e-2)) << key << ": " << got << " vs " << want;
  } else if (want.is_array() && got.is_array() && want.size() == got.size()) {
    for (std::size_t i = 0; i < want.size(); ++i) expect_same(got[i], want[i], key + "[" + std::to_string(i) + "]");
  } else {
    EXPECT_EQ(got, want) << key;
  }
}

class Regression : public ::testing::TestWithParam<std::string> {};

TEST_P(Regression, SameTrajectoryMetricsAndVerdicts) {
  const fs::path f = fs::path(SMC_SOURCE_DIR) / "tests" / "regression" / (GetParam() + ".json");
  nlohmann::json base;
  std::ifstream(f) >> base;
  const cases::CaseRun run = cases::run_scenario(cases::load_case(GetParam(), {}));
  const sim::SimResult& r = run.result;
  EXPECT_EQ(r.ok(), base["exit"].get<int>() == 0);
  ASSERT_EQ(r.rows, base["rows"].get<std::size_t>());
  ASSERT_EQ(r.columns, base["columns"].get<std::vector<std::string>>());
  const std::size_t nc = r.columns.size();
  std::vector<double> scale(nc, 0.0);
  for (const auto& [i, row] : base["samples"].items())
    for (std::size_t c = 0; c < nc; ++c) scale[c] = std::max(scale[c], std::abs(row[c].get<double>()));
  int bad = 0;
  for (const auto& [i, row] : base["samples"].items()) {
    const std::size_t k = std::stoul(i);
    for (std::size_t c = 0; c < nc; ++c) {
      const double want = row[c].get<double>(), got = r.at(k, c);
      if (!close(got, want, scale[c]) && bad++ < 10)
        ADD_FAILURE() << GetParam() << " row " << k << " column " << r.columns[c] << ": " << got << " vs " << want
                      << " (diff " << got - want << ", scale " << scale[c] << ")";
    }
  }
  // metrics.json documents every column: name in order, a unit, a meaning.
  const nlohmann::json& cols = run.metrics["columns"];
  ASSERT_EQ(cols.size(), nc);
  for (std::size_t c = 0; c < nc; ++c) {
    EXPECT_EQ(cols[c]["name"], r.columns[c]);
    EXPECT_TRUE(cols[c]["unit"].is_string() && !cols[c]["unit"].get<std::string>().empty())
        << GetParam() << ": column " << r.columns[c] << " has no unit";
    EXPECT_TRUE(cols[c]["meaning"].is_string() && !cols[c]["meaning"].get<std::string>().empty())
        << GetParam() << ": column " << r.columns[c] << " has no meaning";
  }
  for (const auto& [key, want] : base["metrics"].items()) {
    if (key == "parameters") continue;  // inputs, compared through the trajectory
    ASSERT_TRUE(run.metrics.contains(key)) << key;
    const auto& got = run.metrics[key];
    expect_same(got, want, key);
  }
  if (base["verify"].is_null()) return;
  const cases::VerifyReport rep = cases::verify_scenario(cases::load_case(GetParam(), {}));
  ASSERT_EQ(rep.conditions.size(), base["verify"].size());
  for (std::size_t k = 0; k < rep.conditions.size(); ++k) {
    const auto& want = base["verify"][k];
    EXPECT_EQ(rep.conditions[k].id, want["id"].get<std::string>());
    EXPECT_EQ(design::to_string(rep.conditions[k].verdict), want["verdict"].get<std::string>()) << want["id"];
    if (want["margin"].is_number()) {
      EXPECT_NEAR(rep.conditions[k].margin, want["margin"].get<double>(), 1e-9 * (1 + std::abs(want["margin"].get<double>())))
          << want["id"];
    }
  }
}

std::vector<std::string> all_cases() {
  std::vector<std::string> v;
  for (const auto& c : cases::builtin_cases()) v.push_back(c.name);
  return v;
}

std::string test_name(const ::testing::TestParamInfo<std::string>& p) {
  std::string n = p.param;
  for (char& ch : n)  // gtest names: letters, digits and '_' ("ch8-platoon3-eps0.01")
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(AllCases, Regression, ::testing::ValuesIn(all_cases()), test_name);



}  // namespace
