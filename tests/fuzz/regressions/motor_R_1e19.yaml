# expect: verified
#set motor.R=1e19
# DC motor (5.62) with a 100 Hz discrete PI speed loop (cf. Figs. 5.7-5.8).
# The thesis prints the motor parameters but no PI gains: Kp, Ki are our
# choice (docs/cases.md); the set-points likewise.
case: dc-motor-ch5-constant
title: DC motor (5.62) with a PI speed loop, constant set-point
thesis: "5.5.4, (5.62)-(5.63); Figs. 5.7-5.8"
system: dc-motor-ch5
sim:
  mode: sampled
  solver: dopri5
  T: 5.0
  Ts: 0.01
  output_dt: 1.0e-3
  rtol: 1.0e-9
  atol: 1.0e-12
  h: 1.0e-4
motor:                 # (5.62) as printed (errata: L_m in henry)
  J: 0.0012
  L: 0.0054
  Kt: 0.034
  Ke: 1.04
  R: 2.4
  TL: 0.0
pi:
  Kp: 2.0
  Ki: 30.0
  u_max: 12.0          # the 12 V battery of section 5.5.3
setpoint:
  kind: constant
  value: 5.0           # rad/s
  amplitude: 0.0
  frequency: 0.5       # Hz
  tolerance: 0.1
