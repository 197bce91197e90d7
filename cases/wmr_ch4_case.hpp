// Chapter 4's robot case, shared by its runs (cases/wmr_ch4.cpp) and its
// conditions (cases/wmr_ch4_conditions.cpp): the parameters.
#pragma once

#include <cmath>
#include <string>

#include <fmt/format.h>

#include "registry.hpp"
#include "switching_from.hpp"
#include "wmr_ch4_loop.hpp"

namespace smc::cases::ch4 {

/// The keys of both chapter-4 systems: reference (4.4), initial pose, SMC (4.9)-(4.14).
struct WmrCh4Params {
  SimParams sim;
  double ref_x0 = 0, ref_y0 = 0, ref_theta0 = 0, v_r = 0, omega_r = 0;
  double x0 = 0, y0 = 0, theta0 = 0;
  double c1 = 0, eta1 = 0, eta2 = 0, delta1 = 0, delta2 = 0;
  std::string switching;
  double xe_max = 1.0, ye_max = 1.0, thetae_max = kPi, ye_max_sliding = 5.0;  // smc verify's domain
  template <class V>
  void visit(V& v) {
    sim.visit(v);
    v.number("verify.xe_max", xe_max, "m", "domain of smc verify: |x_e| <= xe_max (inside Omega (4.8))",
             positive("a domain"), Default::FromField);
    v.number("verify.ye_max", ye_max, "m", "domain of smc verify: |y_e| <= ye_max", positive("a domain"),
             Default::FromField);
    v.number("verify.thetae_max", thetae_max, "rad", "domain of smc verify: |theta_e| <= thetae_max",
             positive("a domain"), Default::FromField);
    v.number("verify.ye_max_sliding", ye_max_sliding, "m", "the sliding motion (4.13) is checked on |y_e| <= it",
             positive("a domain"), Default::FromField);
    v.number("reference.x0", ref_x0, "m", "q_xr(0)");
    v.number("reference.y0", ref_y0, "m", "q_yr(0)");
    v.number("reference.theta0", ref_theta0, "rad", "theta_r(0)");
    v.number("reference.v", v_r, "m/s", "v_r", nonzero("(4.4) requires v_r != 0: no rest configuration"));
    v.number("reference.omega", omega_r, "rad/s", "omega_r");
    v.number("robot.x0", x0, "m", "q_x(0)");
    v.number("robot.y0", y0, "m", "q_y(0)");
    v.number("robot.theta0", theta0, "rad", "theta(0)");
    v.number("controller.c1", c1, "1", "sliding surface parameter of (4.9)",
             greater_than(0.5, "the domain (4.8) requires c1 > 0.5"));
    v.number("controller.eta1", eta1, "m/s^2", "reaching gain eta1 of (4.14)",
             positive("(4.14) needs positive reaching gains"));
    v.number("controller.eta2", eta2, "rad/s^2", "reaching gain eta2 of (4.14)",
             positive("(4.14) needs positive reaching gains"));
    v.choice("controller.switching", switching, switching_choices(), "switching law");
    v.number("controller.delta1", delta1, "m/s", "boundary layer of sigma1",
             positive("the boundary layer (3.45) needs delta > 0"));
    v.number("controller.delta2", delta2, "rad/s", "boundary layer of sigma2",
             positive("the boundary layer (3.45) needs delta > 0"));
  }
};

/// The hardware loop adds the wheels (4.3), the motors (4.19) and the PI (4.20).
struct WmrCh4HwParams : WmrCh4Params {
  double r = 0, R = 0, motor_a = 0, motor_b = 0, Kp = 0, Ki = 0, u_max = 0, w_max = 0;
  std::string setpoint_limit;
  std::string precision = "double";
  template <class V>
  void visit(V& v) {
    WmrCh4Params::visit(v);
    v.choice("controller.precision", precision, {"double", "float"},
             "the firmware step's arithmetic: double, or float as the firmware's float build (docs/firmware.md)",
             Default::FromField);
    v.number("hardware.r", r, "m", "wheel radius r of (4.3)", positive("(4.3)"));
    v.number("hardware.R", R, "m", "wheel separation R of (4.3)", positive("(4.3)"));
    v.number("hardware.motor_a", motor_a, "1/s", "pole a of (4.19) w' = -a w + b u", positive("a stable motor (4.19)"));
    v.number("hardware.motor_b", motor_b, "(rev/s)/(V s)", "gain b of (4.19)", positive("(4.19)"));
    v.number("hardware.Kp", Kp, "V/(rev/s)", "PI proportional gain of (4.20)", nonnegative("PI gains of (4.20) are >= 0"));
    v.number("hardware.Ki", Ki, "V/rev", "PI integral gain of (4.20)", nonnegative("PI gains of (4.20) are >= 0"));
    v.number("hardware.u_max", u_max, "V", "supply voltage, saturation of the PI output",
             positive("a supply voltage > 0"));
    v.number("hardware.w_max", w_max, "rev/s", "wheel set-point limit (0.25 * 8.7)", positive("a set-point limit > 0"));
    v.choice("hardware.setpoint_limit", setpoint_limit, {"scale", "clip", "none"},
             "scale (curvature-preserving) | clip (per wheel) | none");
  }
};

/// smc verify: the design checks of chapter 4 (both systems).
VerifyReport verify_ch4(const Scenario& sc);

}  // namespace smc::cases::ch4
