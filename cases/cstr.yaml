# Three-tank CSTR cascade with recycle, decentralised SMC (6.28): docs/cases.md, cstr.
case: cstr
title: Three-tank CSTR with recycle, decentralised SMC (6.28), stiff solver
thesis: "6.5.1, (3.89)-(3.94), (6.37)-(6.60), Tables 6.1-6.2; Figs. 6.1-6.2"
system: cstr
sim:
  mode: continuous
  solver: rosenbrock4  # stiff (Boost.Odeint), Jacobian by autodiff of the closed loop
  T: 1.0               # hours
  Ts: 0.001            # unused in continuous mode
  output_dt: 1.0e-3    # hours
  rtol: 1.0e-7
  atol: 1.0e-9
  h: 1.0e-6
design:
  K: -0.1              # T_i = [[1, 0], [-0.1, 1]]
controller:
  eps: 0.01            # K
uncertainty:
  enabled: on
domain:                # D of 6.5.1: where the design's conditions must hold (smc verify)
  CA_max: 4.0          # kmol/m^3, 0 <= C_Ai <= CA_max (the largest feed; the printed D has no upper bound)
  dT_max: 100.0        # K, |T_i - T_i^s| <= dT_max
initial:               # (dC_A, dT) per tank
  dCA1: 0.20
  dT1: 5.0
  dCA2: -0.20
  dT2: -4.0
  dCA3: 0.15
  dT3: 3.0
