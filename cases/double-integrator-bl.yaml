# Double integrator (3.12)-(3.13), SMC (3.14) with the boundary layer (3.45): docs/cases.md, double-integrator-*.
case: double-integrator-bl
title: Double integrator, boundary-layer SMC (3.45), continuous
thesis: "3.2, (3.12)-(3.14), (3.45); Figs. 3.5-3.6"
system: double-integrator
sim:
  mode: continuous
  solver: dopri5
  T: 10.0
  Ts: 1.0e-4           # unused in continuous mode
  output_dt: 1.0e-3
  rtol: 1.0e-9
  atol: 1.0e-12
  h: 1.0e-4
plant:
  x1_0: 1.0
  x2_0: 0.0
controller:
  c: 1.0
  rho: 1.0
  switching: boundary-layer   # sigma/(|sigma| + eps); reaching test |sigma| <= eps
  eps: 0.01
