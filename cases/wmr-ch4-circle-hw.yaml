# Robot tracking of a circle through the 100 Hz hardware loop of section 4.4.1:
# SMC (4.14) -> wheel set-points (inverse of (4.3)) -> curvature-preserving limit ->
# discrete PI (4.20) per wheel -> DC motors (4.19). docs/cases.md, wmr-ch4-circle-hw.
case: wmr-ch4-circle-hw
title: Robot tracks a circle with DC motors and PI speed loops at 100 Hz
thesis: "4.4.1, 4.5, (4.1)-(4.20), Tables 4.1-4.2; Figs. 4.11-4.13"
system: wmr-ch4-hw
sim:
  mode: sampled
  solver: dopri5
  T: 20.0
  Ts: 0.01             # 100 Hz
  output_dt: 1.0e-3
  rtol: 1.0e-9
  atol: 1.0e-12
  h: 1.0e-4
reference:
  x0: 0.0
  y0: 0.0
  theta0: pi/4
  v: 0.25
  omega: 0.5
robot:
  x0: -0.2
  y0: -0.3
  theta0: 0.0
verify:                # the domain searched by smc verify
  xe_max: 1.0          # m, |x_e| <= xe_max (and inside Omega (4.8))
  ye_max: 1.0          # m
  thetae_max: pi       # rad
  ye_max_sliding: 5.0  # m, the sliding motion (4.13) on |y_e| <= ye_max_sliding
controller:
  c1: 0.6
  eta1: 1.2
  eta2: 0.1
  switching: boundary-layer-elementwise
  delta1: 0.05
  delta2: 0.01
hardware:
  r: 0.0315            # m, Table 4.2
  R: 0.09              # m, wheel separation
  motor_a: 15.385      # (4.19), w_m in rev/s (errata)
  motor_b: 3.846
  Kp: 6.96             # (4.20)
  Ki: 17.94
  u_max: 8.7           # V
  w_max: 2.175         # rev/s = 0.25 * 8.7
  setpoint_limit: scale
