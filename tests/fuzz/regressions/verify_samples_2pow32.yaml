# expect: bad input
#set verify.samples=4294967296
# Robot tracking in the generalised regular form, chapter 5: docs/cases.md, wmr-ch5-*.
case: wmr-ch5-corner-uncertain
title: Robot tracks a smoothed sharp corner, GRF SMC (5.56), with uncertainty
thesis: "5.5.2, (5.59)-(5.60); Figs. 5.4-5.6, 5.12-5.14"
system: wmr-ch5
sim:
  mode: continuous
  solver: dopri5
  T: 10.0
  Ts: 0.01             # unused in continuous mode
  output_dt: 1.0e-3
  rtol: 1.0e-9
  atol: 1.0e-12
  h: 1.0e-4
reference:             # model-based (5.34) from the curve; starts at the curve's pose
  curve: corner
  beta: 0.81           # corner smoothing (5.59)-(5.60); unused by other curves
  V_m: 0.01            # section 5.5.2
robot:
  x0: 0.5
  y0: 0.1
  theta0: 2.17
controller:            # (5.45), (5.56)
  k1: 1.0
  k2: 1.0
  c: 0.01
  eta: 5.0
  alpha: 5.0e-5        # (5.43), alpha < V_m^2
  switching: boundary-layer   # sigma/(||sigma|| + eps) in (5.27)
  eps: 0.01
uncertainty:           # docs/cases.md, wmr-ch5-*
  enabled: on
  psi1_gain: 0.9
  psi21_gain: 0.3
  phi_gain: 0.5
verify:                # the domain searched by smc verify
  x1_max: 1.0
  x21_max: 1.0
  x22_max: pi
  r_max: 5.0
  samples: 3000
