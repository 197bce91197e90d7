# Three-car following, lateral and longitudinal, under the decentralised SMC
# (8.33)-(8.34) with uncertain input distribution: docs/cases.md, ch8-platoon3;
# thesis section 8.5. The controller knows only g_i = diag(1/m_i, 1); the
# plant has g^_i with the masses and the factor k^ below.
case: ch8-platoon3
title: Three-car following (8.43)-(8.54), decentralised SMC (8.33) under uncertain input distribution
thesis: "8.5, (8.43)-(8.54), (8.33)-(8.34), Table 8.1; Figs. 8.3-8.4"
system: vehicle-following
sim:                 # every other sim.* key has its default (dopri5, rtol 1e-9, atol 1e-12, 1 ms grid)
  T: 15.0
road:
  v0: 30.0           # m/s, vehicle 0 straight ahead
  ts: 0.35           # s, headway (not in the thesis: docs/cases.md, errata)
design:
  k1: 1.0            # k_i1 of phi_i (8.54)
  k2: 1.0            # k_i2
  K1: 1000.0         # V_i = K_i/2 ||x_i^a||^2 (8.59), for Theorem 8.1
  K2: 20.0
  K3: 0.05
controller:
  n: 5               # n_i of (8.33), as printed
  alpha1: 0.61       # Assumption 8.2
  alpha2: 0.65
  alpha3: 0.63
  zeta0_1: 1.0       # zeta_1 = 1 + 1.44 ||x_1||
  zeta1_1: 1.44
  zeta0_2: 1.0       # zeta_2 = 1 + 1.19 ||x_2||
  zeta1_2: 1.19
  zeta0_3: 1.0       # zeta_3 = 1
  zeta1_3: 0.0
  eps: 0.001         # element-wise boundary layer; reaching test max |sigma| <= eps
uncertainty:
  enabled: on
  mass_factor1: 1.25 # m^_i = factor m_i
  mass_factor2: 1.15
  mass_factor3: 1.30
  k_hat: 0.015
  scale: 0.9         # ||psi_i^b|| = 0.9 delta^b_i
  w1: 0.5            # psi_i^b = 0.9 delta^b_i (cos(w_i t + i - 1), sin(w_i t + i - 1))
  w2: 0.7
  w3: 0.9
initial:             # (lateral, spacing, heading, speed, steer) per car
  x11: 0.5
  x12: 2.0
  x13: 0.05
  x14: -2.0
  x15: 0.0
  x21: -0.4
  x22: -1.5
  x23: -0.04
  x24: 1.5
  x25: 0.0
  x31: 0.3
  x32: 1.0
  x33: 0.03
  x34: -1.0
  x35: 0.0
verify:
  r_min: 0.01        # Theorem 8.1's check leaves out ||x_i^a|| <= r_min (0/0 at 0)
