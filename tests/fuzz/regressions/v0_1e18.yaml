# expect: bad input
#set vehicle.v0=1e18
# Six-car highway platoon with the printed bounds: docs/cases.md, ahs-platoon6.
case: ahs-platoon6
title: Six-car highway platoon, decentralised SMC (6.28)
thesis: "6.5.2, (3.95)-(3.97), (6.61)-(6.72); Figs. 6.3-6.7"
system: ahs-platoon
sim:
  mode: continuous
  solver: dopri5       # explicit: reaches the stiff-solver accuracy here (docs/cases.md)
  T: 15.0
  Ts: 0.01             # unused in continuous mode
  output_dt: 1.0e-3
  rtol: 1.0e-7
  atol: 1.0e-9
  h: 1.0e-4
vehicle:               # section 6.5.2
  m: 1300.0
  A_p: 0.3
  d: 100.0
  kappa: 0.2
  v0: 20.0
spacing:               # (6.61)
  xi_d0: 1.0
  beta: 0.5
design:                # sliding-mode poles of A_i1; Q_i of (6.15)
  pole1: -1.0
  pole2: -10.0
  Q1: 1000.0
  Q2: 234.0
  Q3: 23.0
  Q4: 1.3
  Q5: 0.05
  Q6: 0.01
controller:
  eps: 0.05
platoon:
  vehicles: 6
  bounds: printed6
  record_vehicles: 6
uncertainty:
  enabled: on
