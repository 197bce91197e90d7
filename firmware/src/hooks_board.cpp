// The hooks on a real board: FILL IN for yours (README, "On an Arduino Due").
// As exported, this builds and runs, but reads no sensor: hook_inputs
// reports "no sample" and the loop ends at once. What each hook must do:
//   hook_init     clocks (84 MHz on a Due), a timer interrupt at smc_case::Ts,
//                 the wheel encoders, the motor PWM; reset the odometry.
//   hook_inputs   wait for the timer's tick; fill `in` in the order
//                 Law<Real>::kIn documents (firmware/laws/*.hpp): time, the
//                 pose q from odometry, the reference pose q_r and its
//                 velocities from your trajectory generator, and for the
//                 chapter-4 drive the measured motor speeds in rev/s.
//   hook_outputs  apply the outputs: the voltages u_R, u_L as PWM duty
//                 (u / supply voltage) and direction; on !ok stop the motors.
//   hook_finish   motors off.
// The control loop is in main.cpp; the law and its parameters in smc_case.hpp.
#include "hooks.hpp"

namespace smc_fw {

bool hook_init(const char*, int, int, std::size_t) { return true; }
bool hook_inputs(SMC_REAL*) { return false; }
void hook_outputs(const SMC_REAL*, bool, std::uint32_t) {}
int hook_finish() { return 0; }

}  // namespace smc_fw
