// Compiled with arm-none-eabi-g++ -mcpu=cortex-m3 -mthumb -fno-exceptions
// -fno-rtti: the core layer and the chapter-4 controller must build for the
// thesis's Arduino Due (Cortex-M3) and pull in no heap and no exceptions
// (the test inspects the object's undefined symbols).
#include "smc/control/double_integrator_smc.hpp"
#include "smc/control/input_distribution_smc.hpp"
#include "smc/control/wmr_ch4.hpp"
#include "smc/control/wmr_ch4_drive.hpp"
#include "smc/core/autodiff.hpp"
#include "smc/core/switching.hpp"
#include "smc/model/cstr.hpp"
#include "smc/model/dc_motor.hpp"
#include "smc/model/domain.hpp"
#include "smc/model/vehicle.hpp"
#include "smc/model/unicycle.hpp"
#include "smc/model/vehicle_following.hpp"

namespace {
smc::WmrCh4Drive g_drive;
smc::DoubleIntegratorSmc g_di;
}  // namespace

// The 100 Hz control step of section 4.4.1, as a firmware would call it.
extern "C" void smc_control_step(const double* q, const double* qr, double v_r, double omega_r,
                                 const double* w_meas, double* volts_out) {
  const smc::Vecd<3> qv(q[0], q[1], q[2]);
  const smc::Vecd<3> qrv(qr[0], qr[1], qr[2]);
  const auto o = g_drive.step(0.0, qv, qrv, v_r, omega_r, w_meas[0], w_meas[1]);
  volts_out[0] = o.volts(0);
  volts_out[1] = o.volts(1);
}

extern "C" double smc_di_step(double x1, double x2) { return g_di.control(smc::Vecd<2>(x1, x2)); }

extern "C" void smc_jacobian(const double* x, double* J) {
  const smc::WmrCh4Sigma s{0.6, 1.0};
  const auto Jm = smc::jacobian<3>([&](const auto& xa) { return s(xa); }, smc::Vecd<3>(x[0], x[1], x[2]));
  for (int i = 0; i < 6; ++i) J[i] = Jm.data()[i];
}

// The chapter-6 plants and their domains (model/cstr.hpp, model/vehicle.hpp):
// one vehicle's (3.95)-(3.97) and its (6.72) check, one tank's (3.89)-(3.94).
extern "C" int smc_plant_step(const double* s, double u, double* ds) {
  static const smc::Vehicle veh{};
  static const smc::CstrCascade cstr{};
  const smc::Vecd<3> d = veh.dynamics(s[1], 20.0, s[2], u);
  const smc::Vecd<2> t = cstr.tank(0, s[3], s[4], s[5], s[6], u);
  ds[0] = d(0);
  ds[1] = d(1);
  ds[2] = d(2);
  ds[3] = t(0);
  ds[4] = t(1);
  const smc::Vecd<3> x = veh.error(s[0], s[1], s[2]);
  return veh.domain().contains(x) && cstr.domain(0).contains(smc::Vecd<2>(s[3] - cstr.Cs[0], s[4] - cstr.Ts[0]));
}

// Chapter 8: car 2's law (8.33)-(8.34) (control/input_distribution_smc.hpp),
// M_phi by autodiff, with the bounds of section 8.5 (model/vehicle_following.hpp).
extern "C" void smc_ch8_step(const double* x, double* u) {
  static const smc::InputDistributionSmc<3, 2, smc::VehicleFollowingCar, smc::VehicleFollowingCarried,
                                         smc::ConstantBound, smc::AffineNormBound>
      law{{smc::VehicleFollowing3{}, 1}, {smc::VehicleFollowing3{}, 1, 520.0}, {0.00031}, {1.0, 1.19}, 0.65, 5.0,
          smc::SwitchingLaw<2>{smc::SwitchingKind::ElementwiseBoundaryLayer, smc::Vecd<2>::Constant(0.001)}};
  smc::Vecd<5> xv;
  for (int k = 0; k < 5; ++k) xv(k) = x[k];
  const auto r = law.compute(0.0, xv);
  u[0] = r.u(0);
  u[1] = r.u(1);
}
