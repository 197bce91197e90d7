// Scenario files: numbers, locations in error messages, schema validation.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "registry.hpp"

using namespace smc::cases;

namespace {
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
const std::string& circle_yaml() { return find_case("wmr-ch4-circle")->yaml; }
std::string load_text_error(const std::string& text) {
  return error_of([&] {
    std::vector<std::string> names;
    for (const auto& s : systems()) names.push_back(s.name);
    load_scenario(text, "my.yaml", {},
                  [](const std::string& s) -> const std::vector<ParamSpec>* {
                    auto* d = find_system(s);
                    return d ? &d->params : nullptr;
                  },
                  names);
  });
}
std::string replace(std::string s, const std::string& a, const std::string& b) {
  const auto p = s.find(a);
  EXPECT_NE(p, std::string::npos) << a;
  return s.replace(p, a.size(), b);
}
}  // namespace

TEST(ParseNumber, DecimalsAndMultiplesOfPi) {
  EXPECT_DOUBLE_EQ(*parse_number("1.5e-3"), 1.5e-3);
  EXPECT_DOUBLE_EQ(*parse_number("-2"), -2.0);
  EXPECT_DOUBLE_EQ(*parse_number("pi/4"), M_PI / 4);
  EXPECT_DOUBLE_EQ(*parse_number("-pi"), -M_PI);
  EXPECT_DOUBLE_EQ(*parse_number("3*pi/4"), 3 * M_PI / 4);
  EXPECT_FALSE(parse_number("abc"));
  EXPECT_FALSE(parse_number("1.0x"));
  EXPECT_FALSE(parse_number("pi/0"));
  EXPECT_FALSE(parse_number("nan"));
  EXPECT_FALSE(parse_number(""));
}

TEST(Scenario, EveryBuiltinCaseLoadsAndNamesItsSection) {
  // the build globs cases/*.yaml: as many built-in cases as files, none listed by hand
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(SMC_SOURCE_DIR) / "cases"))
    files += e.path().extension() == ".yaml";
  EXPECT_EQ(builtin_cases().size(), files);
  EXPECT_GE(files, 15u);
  for (const auto& c : builtin_cases()) {
    const Scenario sc = load_case(c.name, {});
    EXPECT_EQ(sc.case_name, c.name);
    EXPECT_FALSE(sc.thesis.empty());
    EXPECT_FALSE(sc.title.empty());
  }
  EXPECT_DOUBLE_EQ(load_case("wmr-ch4-circle", {}).number("reference.theta0"), M_PI / 4);
}

TEST(Scenario, MalformedYamlNamesFileLineAndColumn) {
  const std::string bad = replace(circle_yaml(), "  c1: 0.6", "  c1: [0.6");
  const std::string e = load_text_error(bad);
  EXPECT_NE(e.find("my.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("malformed YAML"), std::string::npos) << e;
}

TEST(Scenario, UnknownKeyListsTheValidOnes) {
  const std::string bad = replace(circle_yaml(), "  c1: 0.6", "  c1: 0.6\n  c2: 0.6");
  const std::string e = load_text_error(bad);
  EXPECT_NE(e.find("unknown key 'controller.c2'"), std::string::npos) << e;
  EXPECT_NE(e.find("controller.eta1"), std::string::npos) << e;
  // and it names the line of the key
  const auto line = std::count(circle_yaml().begin(), circle_yaml().begin() + circle_yaml().find("  c1: 0.6"), '\n') + 2;
  EXPECT_NE(e.find("my.yaml:" + std::to_string(line) + ":"), std::string::npos) << e;
}

TEST(Scenario, OutOfRangeValuesNameTheirCondition) {
  auto e = error_of([] { load_case("wmr-ch4-circle", {"controller.c1=0.5"}); });
  EXPECT_NE(e.find("(4.8)"), std::string::npos) << e;
  EXPECT_NE(e.find("c1 > 0.5"), std::string::npos) << e;
  e = error_of([] { load_case("wmr-ch4-circle", {"controller.eta1=-1"}); });
  EXPECT_NE(e.find("(4.14)"), std::string::npos) << e;
  e = error_of([] { load_case("double-integrator-ideal", {"sim.Ts=0"}); });
  EXPECT_NE(e.find("sim.Ts = 0 must be > 0"), std::string::npos) << e;
  e = error_of([] { load_case("wmr-ch4-circle", {"reference.v=0"}); });
  EXPECT_NE(e.find("(4.4)"), std::string::npos) << e;
  e = error_of([] { load_case("double-integrator-bl", {"controller.rho=abc"}); });
  EXPECT_NE(e.find("is not a number"), std::string::npos) << e;
  e = error_of([] { load_case("double-integrator-bl", {"controller.switching=magic"}); });
  EXPECT_NE(e.find("is not one of"), std::string::npos) << e;
  e = error_of([] { load_case("double-integrator-bl", {"noequals"}); });
  EXPECT_NE(e.find("expected key=value"), std::string::npos) << e;
}

TEST(Scenario, MissingKeyAndUnknownCase) {
  const std::string bad = replace(circle_yaml(), "  eta2: 0.1\n", "");
  EXPECT_NE(load_text_error(bad).find("missing key 'controller.eta2'"), std::string::npos);
  const std::string e = error_of([] { load_case("no-such-case", {}); });
  EXPECT_NE(e.find("unknown case 'no-such-case'"), std::string::npos);
  EXPECT_NE(e.find("wmr-ch4-circle-hw"), std::string::npos);
}

TEST(Scenario, InconsistentParametersAreRejectedBeforeRunning) {
  // the hardware loop is sampled by nature
  auto e = error_of([] { run_scenario(load_case("wmr-ch4-circle-hw", {"sim.mode=continuous"})); });
  EXPECT_NE(e.find("sim.mode = sampled"), std::string::npos) << e;
  // a robot starting outside Omega (4.8)
  e = error_of([] { run_scenario(load_case("wmr-ch4-circle", {"robot.x0=2.0", "robot.y0=0"})); });
  EXPECT_NE(e.find("outside the domain"), std::string::npos) << e;
  EXPECT_NE(e.find("(4.8)"), std::string::npos) << e;
}

TEST(Registry, EverySystemRegisteredItselfAndTheCasesAreInThesisOrder) {
  std::vector<std::string> names;
  for (const auto& d : systems()) names.push_back(d.name);
  for (const char* n : {"ahs-platoon", "cstr", "dc-motor-ch5", "double-integrator", "wmr-ch4", "wmr-ch4-hw", "wmr-ch5"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
  // every built-in case names a registered system
  for (const auto& c : builtin_cases()) EXPECT_NE(find_system(load_case(c.name, {}).system), nullptr) << c.name;
  // thesis order: chapter 3 first, the chapter-6 platoons last, sections non-decreasing
  EXPECT_EQ(builtin_cases().front().name.rfind("double-integrator", 0), 0u);
  const auto order = in_thesis_order({{"user-case", "u.yaml", "case: u\nsystem: x\n"},
                                      {"b", "b.yaml", "case: b\nthesis: \"6.5.1, (3.89)\"\n"},
                                      {"a", "a.yaml", "case: a\nthesis: \"5.5.10, x\"\n"},
                                      {"c", "c.yaml", "case: c\nthesis: \"5.5.2\"\n"}});
  ASSERT_EQ(order.size(), 4u);
  EXPECT_EQ(order[0].name, "c");  // 5.5.2 < 5.5.10 (numbers, not text)
  EXPECT_EQ(order[1].name, "a");
  EXPECT_EQ(order[2].name, "b");
  EXPECT_EQ(order[3].name, "user-case");  // no thesis section: last
}

TEST(Scenario, SimKeysHaveDefaultsAndAFileSetsOnlyWhatItChanges) {
  // the double-integrator case without its sim: block, but sampled (the ideal law needs it)
  std::string y = find_case("double-integrator-ideal")->yaml;
  const auto a = y.find("sim:"), b = y.find("plant:");
  ASSERT_NE(a, std::string::npos);
  ASSERT_NE(b, std::string::npos);
  y = y.substr(0, a) + "sim:\n  mode: sampled\n  T: 2\n" + y.substr(b);
  const Scenario sc = load_text(y, "minimal.yaml", {});
  EXPECT_EQ(sc.text("sim.solver"), "dopri5");
  EXPECT_DOUBLE_EQ(sc.number("sim.T"), 2.0);  // set by the file
  EXPECT_DOUBLE_EQ(sc.number("sim.Ts"), 0.01);
  EXPECT_DOUBLE_EQ(sc.number("sim.output_dt"), 1e-3);
  EXPECT_DOUBLE_EQ(sc.number("sim.rtol"), 1e-9);
  EXPECT_DOUBLE_EQ(sc.number("sim.atol"), 1e-12);
  EXPECT_NE(sc.values.at("sim.rtol").where.find("default of sim.rtol"), std::string::npos);
  const CaseRun r = run_scenario(sc);
  EXPECT_TRUE(r.result.ok()) << r.result.message;
  EXPECT_NEAR(r.result.at(r.result.rows - 1, 0), 2.0, 1e-12);
  // a non-sim key stays required, and a default is validated like a value
  const std::string no_c = [&] {
    std::string t = y;
    t.erase(t.find("  c: 1.0"), std::string("  c: 1.0\n").size());
    return t;
  }();
  EXPECT_NE(error_of([&] { load_text(no_c, "no_c.yaml", {}); }).find("missing key 'controller.c'"), std::string::npos);
  EXPECT_NE(error_of([&] { load_text(y, "m.yaml", {"sim.rtol=-1"}); }).find("sim.rtol"), std::string::npos);
}

// Typed parameters (cases/params.hpp): one visit per struct gives the schema
// and reads the values; the key list carries units.
namespace {
struct ToyParams {
  SimParams sim;
  double gain = 0;
  int count = 3;
  std::string kind = "a";
  bool on = false;
  template <class V>
  void visit(V& v) {
    sim.visit(v);
    v.number("toy.gain", gain, "N/m", "a gain", positive("(9.9) needs gain > 0"));
    v.count("toy.count", count, "1", "a count", 1, 10, "a number of things", Default::FromField);
    v.choice("toy.kind", kind, {"a", "b"}, "a kind");
    v.flag("toy.on", on, "a switch");
  }
};
struct DiKeys {
  SimParams sim;
  double x1 = 0, x2 = 0, c = 0, rho = 0, eps = 0;
  std::string sw;
  template <class V>
  void visit(V& v) {
    sim.visit(v);
    v.number("plant.x1_0", x1, "1", "");
    v.number("plant.x2_0", x2, "1/s", "");
    v.number("controller.c", c, "1/s", "");
    v.number("controller.rho", rho, "1/s^2", "");
    v.choice("controller.switching", sw, {}, "");
    v.number("controller.eps", eps, "1/s", "");
  }
};
}  // namespace

TEST(TypedParams, OneVisitGivesTheSchemaWithUnitsChecksAndDefaults) {
  const std::vector<ParamSpec> s = schema_of<ToyParams>();
  ASSERT_EQ(s.size(), 8u + 4u);  // the eight sim.* keys, then the toy's
  EXPECT_EQ(s[8].key, "toy.gain");
  EXPECT_EQ(s[8].unit, "N/m");
  EXPECT_TRUE(s[8].default_value.empty());  // required
  ASSERT_TRUE(s[8].check);
  EXPECT_EQ(s[8].check(-1.0), "must be > 0 ((9.9) needs gain > 0)");
  EXPECT_EQ(s[8].check(2.0), "");
  EXPECT_EQ(s[9].default_value, "3");  // the field's initial value
  EXPECT_NE(s[9].check(2.5), "");      // not an integer
  EXPECT_NE(s[9].check(11.0), "");     // out of range
  EXPECT_EQ(s[10].type, ParamType::Choice);
  EXPECT_EQ(s[11].choices, (std::vector<std::string>{"on", "off"}));
  // the sim.* defaults are SimParams' initial values
  const auto T = std::find_if(s.begin(), s.end(), [](const ParamSpec& p) { return p.key == "sim.T"; });
  ASSERT_NE(T, s.end());
  EXPECT_EQ(T->default_value, "10");
  EXPECT_EQ(T->unit, "s");
}

TEST(TypedParams, EveryNumberKeyOfEverySystemHasAUnit) {
  std::size_t keys = 0;
  for (const SystemDef& d : systems())
    for (const ParamSpec& p : d.params) {
      if (p.type == ParamType::Choice) continue;
      ++keys;
      EXPECT_FALSE(p.unit.empty()) << d.name << ": " << p.key << " has no unit";
    }
  EXPECT_GT(keys, 60u);
}

TEST(TypedParams, TheReadVisitorGivesTheScenariosValuesToTheFields) {
  // the double integrator's file, read through a struct of the same keys
  const Scenario sc = load_case("double-integrator-bl", {"controller.rho=2.5", "sim.mode=sampled"});
  const DiKeys p = read_params<DiKeys>(sc);
  EXPECT_EQ(p.rho, 2.5);
  EXPECT_EQ(p.sim.mode, "sampled");
  EXPECT_EQ(p.x1, sc.number("plant.x1_0"));
  EXPECT_EQ(p.sw, sc.text("controller.switching"));
  EXPECT_EQ(p.sim.rtol, 1e-9);  // a default
}
