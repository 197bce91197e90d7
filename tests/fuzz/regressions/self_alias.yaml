# expect: bad input
# Robot tracking of a circle, chapter 4, kinematic SMC (4.14): docs/cases.md, wmr-ch4-circle; Table 4.2.
case: wmr-ch4-circle
title: Robot tracks a circle, kinematic SMC (4.14), continuous
thesis: "4.3, 4.5, (4.1)-(4.18), Table 4.2; Figs. 4.11-4.13"
system: wmr-ch4
sim:
  mode: continuous
  solver: dopri5
  T: 20.0
  Ts: 0.01             # unused in continuous mode
  output_dt: 1.0e-3
  rtol: 1.0e-9
  atol: 1.0e-12
  h: 1.0e-4
reference:             # model-based (4.4), a circle
  x0: 0.0
  y0: 0.0
  theta0: pi/4
  v: 0.25
  omega: 0.5
robot:
  x0: -0.2
  y0: -0.3
  theta0: 0.0
controller:            # (4.9), (4.14), Table 4.2
  c1: 0.6
  eta1: 1.2
  eta2: 0.1
  switching: boundary-layer-elementwise
  delta1: 0.05
  delta2: 0.01
a: &a {b: *a}
