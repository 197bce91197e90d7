// Typed parameters of a case: one struct whose `visit` names every field
// once (key, unit, meaning, admissible values), the way Drake's Serialize
// names a struct's fields to its archives. Two visitors walk it:
//   schema_of<P>()       the key list (with units, defaults and checks) that
//                        load_scenario validates a file against and that
//                        `smc params` prints;
//   read_params<P>(sc)   the validated scenario's values into the fields.
// So a key, its unit, its check and its field are written in one place, and
// a case reads `p.rho`, never a string key.
//
// In a struct's visit(V& v):
//   v.number(key, field, unit, doc, check = {}, default = Required)
//   v.count(key, int field, unit, doc, lo, hi, why)   an integer in [lo, hi]
//   v.choice(key, string field, {choices}, doc, default = Required)
//   v.flag(key, bool field, doc)                 "on" | "off"
// A default is the field's initial value in a default-constructed struct
// (Default::FromField), so it is written once, in the struct.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "scenario.hpp"

namespace smc::cases {

enum class Default { Required, FromField };

/// Builds the schema from a default-constructed struct.
class SchemaVisitor {
 public:
  std::vector<ParamSpec> specs;

  void number(const std::string& key, const double& field, const std::string& unit, const std::string& doc,
              std::function<std::string(double)> check = {}, Default d = Default::Required) {
    add({key, ParamType::Number, doc, {}, std::move(check), d == Default::FromField ? fmt::format("{}", field) : ""},
        unit);
  }
  void count(const std::string& key, const int& field, const std::string& unit, const std::string& doc, double lo,
             double hi, std::string why, Default d = Default::Required) {
    add({key, ParamType::Number, doc, {}, count_in(lo, hi, std::move(why)), d == Default::FromField ? std::to_string(field) : ""},
        unit);
  }
  void choice(const std::string& key, const std::string& field, std::vector<std::string> choices,
              const std::string& doc, Default d = Default::Required) {
    add({key, ParamType::Choice, doc, std::move(choices), {}, d == Default::FromField ? field : ""}, "");
  }
  void flag(const std::string& key, const bool&, const std::string& doc) {
    add({key, ParamType::Choice, doc, {"on", "off"}, {}, ""}, "");
  }

 private:
  void add(ParamSpec p, const std::string& unit) {
    p.unit = unit;
    if (!p.default_value.empty()) p.doc += " (default " + p.default_value + ")";
    specs.push_back(std::move(p));
  }
};

/// Copies a validated scenario's values into the fields.
class ReadVisitor {
 public:
  explicit ReadVisitor(const Scenario& sc) : sc_(sc) {}
  void number(const std::string& key, double& field, const std::string&, const std::string&,
              const std::function<std::string(double)>& = {}, Default = Default::Required) {
    field = sc_.number(key);
  }
  void count(const std::string& key, int& field, const std::string&, const std::string&, double, double,
             const std::string&, Default = Default::Required) {
    field = static_cast<int>(sc_.number(key));  // an integer in [lo, hi]: checked by count_in
  }
  void choice(const std::string& key, std::string& field, const std::vector<std::string>&, const std::string&,
              Default = Default::Required) {
    field = sc_.text(key);
  }
  void flag(const std::string& key, bool& field, const std::string&) { field = sc_.text(key) == "on"; }

 private:
  const Scenario& sc_;
};

template <class P>
std::vector<ParamSpec> schema_of() {
  P p{};  // its initial values are the defaults
  SchemaVisitor v;
  p.visit(v);
  return std::move(v.specs);
}

template <class P>
P read_params(const Scenario& sc) {
  P p{};
  ReadVisitor v(sc);
  p.visit(v);
  return p;
}

/// The simulation keys every case has (docs/conventions.md, simulation:
/// Dormand-Prince at rtol 1e-9 / atol 1e-12, a 1 ms output grid, the
/// thesis's 100 Hz controller): a scenario file sets only those it changes.
struct SimParams {
  std::string mode = "continuous", solver = "dopri5";
  double T = 10.0, Ts = 0.01, output_dt = 0.001, rtol = 1e-9, atol = 1e-12, h = 1e-4;
  /// The unit of the case's time (the CSTR's model is in hours).
  const char* time_unit = "s";
  static SimParams in_hours() {
    SimParams p;
    p.time_unit = "h";
    return p;
  }

  template <class V>
  void visit(V& v) {
    constexpr Default D = Default::FromField;
    v.choice("sim.mode", mode, {"continuous", "sampled"}, "continuous | sampled (zero-order hold at sim.Ts)", D);
    v.choice("sim.solver", solver, {"dopri5", "rk4", "rosenbrock4"},
             "dopri5 (adaptive, rtol/atol) | rk4 (fixed step sim.h) | rosenbrock4 (stiff, autodiff Jacobian)", D);
    v.number("sim.T", T, time_unit, "final time", positive("the run needs T > 0"), D);
    v.number("sim.Ts", Ts, time_unit, "sampling period of the controller", positive("a sampling period Ts > 0"), D);
    v.number("sim.output_dt", output_dt, time_unit, "output grid spacing", positive("the output grid needs a spacing > 0"),
             D);
    v.number("sim.rtol", rtol, "1", "relative tolerance of dopri5", positive("tolerance"), D);
    v.number("sim.atol", atol, "1", "absolute tolerance of dopri5", positive("tolerance"), D);
    v.number("sim.h", h, time_unit, "fixed step of rk4; first trial step of dopri5", positive("a step h > 0"), D);
  }
};

}  // namespace smc::cases
