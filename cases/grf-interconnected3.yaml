# Three interconnected subsystems in the generalised regular form, decentralised
# SMC (7.31): docs/cases.md, grf-interconnected3; thesis section 7.4.
case: grf-interconnected3
title: Three interconnected GRF subsystems (7.40)-(7.45), decentralised SMC (7.31)
thesis: "7.4, (7.40)-(7.45), (7.31); Figs. 7.1-7.2"
system: grf-interconnected
sim:                 # every other sim.* key has its default (dopri5, rtol 1e-9, 1 ms grid)
  T: 10.0
design:
  beta: 1.0          # beta_i of phi_i and (7.7)
  c: 0.25            # c_i of phi_i
controller:
  zeta: 1.0          # zeta_i of (7.31)
  epsilon: 0.5       # epsilon_j of (7.31)
  eps: 0.01          # element-wise boundary layer; reaching test max |sigma| <= eps
uncertainty:
  enabled: on        # H_ij, Phi_i at 0.9 of their bounds (docs/cases.md, grf-interconnected3)
initial:
  X11: 1.0
  X12: 0.5
  X13: -0.5
  X21: -0.8
  X22: -0.4
  X23: 0.6
  X31: 0.6
  X32: 0.3
  X33: -0.4
domain:
  x2_max: 1.5        # |X_i2| < 1.5 < pi/2: Gamma_i (7.9) is nonsingular there (not on R^3: smc verify)
verify:
  x_max: 2.0         # |X_i1|, |X_i3| <= 2 searched
  r_min: 0.01        # ball around X^a = 0 left out of Theorem 7.1's check
