# Robot tracking in the generalised regular form, chapter 5: docs/cases.md, wmr-ch5-*.
case: wmr-ch5-lemniscate-sta
title: Robot tracks a lemniscate, super-twisting on the GRF surface (5.45), matched + mismatched uncertainty
thesis: "beyond the thesis (chapter 9): the plant, surface and uncertainty of 5.5.2; docs/super-twisting.md"
system: wmr-ch5
sim:
  mode: sampled        # the super-twisting integrator advances at each sample
  solver: dopri5
  T: 12.0
  Ts: 0.01             # the thesis's 100 Hz
  output_dt: 1.0e-3
  rtol: 1.0e-9
  atol: 1.0e-12
  h: 1.0e-4
reference:             # model-based (5.34) from the curve; starts at the curve's pose
  curve: lemniscate
  beta: 0.81           # corner smoothing (5.59)-(5.60); unused by other curves
  V_m: 0.01            # section 5.5.2
robot:
  x0: -0.3
  y0: -0.4
  theta0: 1.707
controller:            # (5.45), (5.56)
  k1: 1.0
  k2: 1.0
  c: 0.01
  eta: 5.0
  alpha: 5.0e-5        # (5.43), alpha < V_m^2
  switching: boundary-layer   # unused by the super-twisting law
  eps: 0.01            # the reaching test ||sigma|| <= eps
  law: super-twisting  # u = Gamma_G^{-1}(w - Gamma_F), w = -k1 |sigma|^(1/2) sign(sigma) + v, v' = -k2 sign(sigma)
  sta_L: 15.0          # |d'| <= L: 13.2 is the largest rate along this run (metrics.json)
  sta_k2: 30.0         # Levant 1998: k2 > L
  sta_k1: 14.0         # and k1^2 >= 4 L (k2 + L)/(k2 - L) = 180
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
