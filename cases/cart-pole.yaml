# An inverted pendulum on a cart (not in the thesis): the example of
# docs/adding-a-system.md, a system added as cases/cart_pole.cpp + this file.
case: cart-pole
title: Pendulum on a cart, GRF SMC (5.27) with a drive error and a disturbance torque
thesis: "example outside the thesis; the law is (5.27), the checks 5.1, 5.2, (5.32)"
system: cart-pole
sim:                 # every other sim.* key has its default (dopri5, rtol 1e-9, 1 ms grid)
  T: 8.0
plant:
  l: 0.5             # m
  g: 9.81            # m/s^2
initial:
  p: 0.0
  theta: 0.2         # rad from upright
  theta_dot: 0.0
  v: 0.0
design:              # poles of the linearised sliding motion on S
  pole1: -1.0
  pole2: -2.0
  pole3: -3.0
controller:
  eta: 2.0
  switching: boundary-layer
  eps: 0.01
uncertainty:
  enabled: on
  mu0: 0.5           # |Phi| <= 0.5 + 0.2 |v|  (m/s^2)
  mu1: 0.2
  delta1: 0.5        # ||Psi|| <= 0.5 |sin theta|
domain:
  theta_max: 0.6
  p_max: 10.0
verify:              # the box smc verify searches; the quadratic V of the linear design
  p_max: 0.2         # certifies this small region only (|theta| < 0.1 fails:
  theta_max: 0.05    # docs/adding-a-system.md), the run converges from theta = 0.2
  w_max: 0.1
  r_min: 0.01
