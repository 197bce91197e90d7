# A pendulum driven by a torque, with uncertain friction and a bounded
# disturbance: the system of examples/pendulum/pendulum.cpp, a plug-in.
#   smc run pendulum.yaml --plugin build/pendulum/pendulum.smc.so
case: pendulum
title: Pendulum with uncertain friction under the GRF SMC (5.27)
system: pendulum           # the name pendulum.cpp registers
sim:
  T: 5.0                   # s; every other sim.* key has its default
plant:
  g: 9.81                  # m/s^2
  l: 0.5                   # m
  m: 0.2                   # kg
  b0: 0.3                  # nominal friction, 1/s
initial:
  theta: 1.0               # rad
  omega: 0.0               # rad/s
design:
  pole: -2.0               # the sliding motion theta' = pole theta
controller:
  eta: 1.0                 # reaching gain of (5.27), rad/s^2
  switching: boundary-layer
  eps: 0.02                # rad/s
uncertainty:
  enabled: on
  db: 0.1                  # |b - b0| <= db, 1/s
  D: 0.5                   # |d(t)| <= D, rad/s^2
  b: 0.38                  # the true friction of the run (inside b0 +- db)
domain:
  omega_max: 6.0           # rad/s: the run stops beyond it
verify:                    # the box smc verify searches
  theta_max: 1.5
  omega_max: 4.0
