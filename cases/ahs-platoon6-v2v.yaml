# Six-car highway platoon, quasi-decentralised over a lossy V2V link: docs/cases.md, ahs-platoon6-v2v; docs/v2v.md.
case: ahs-platoon6-v2v
title: Six-car highway platoon, super-twisting with the predecessor's state over V2V (delay, loss)
thesis: "beyond the thesis (chapter 9, quasi-decentralised control): the platoon of 6.5.2; docs/v2v.md"
system: ahs-platoon
sim:
  mode: sampled        # the super-twisting integrators advance at each sample
  solver: dopri5       # explicit: reaches the stiff-solver accuracy here (docs/cases.md)
  T: 15.0
  Ts: 0.01             # 100 Hz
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
domain:                # D_i of (6.72), where the design's conditions must hold (smc verify)
  x2_max: 20.0         # m/s, |x_i2| < x2_max: the speed within 20 m/s of v0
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
  eps: 0.05            # the reaching test max |sigma_i| <= eps
  law: super-twisting  # u_i = 220 - B2^{-1}(A3 z_a + A4 z_b + Gamma_ii - w_i), w_i of (ST) on sigma_i
  sta_L: 30.0          # |d_i'| <= L from t = 0.52 s on along this run (the start's transient reaches 924)
  sta_k2: 60.0         # Levant 1998: k2 > L
  sta_k1: 20.0         # and k1^2 >= 4 L (k2 + L)/(k2 - L) = 360
platoon:
  vehicles: 6
  bounds: printed6
  record_vehicles: 6
uncertainty:
  enabled: on
network:               # the V2V link (docs/v2v.md)
  v2v: on              # vehicle i cancels its predecessor's coupling [T Xi_i(i-1)]^b with the received state
  tau: 0.05            # s, rounded up to whole samples sim.Ts
  p: 0.2               # packet loss probability
  seed: 1              # of the losses
