# expect: bad input
#set sim.Ts=1e-12
# Double integrator (3.12)-(3.13) with the ideal SMC (3.14): docs/cases.md, double-integrator-*.
case: double-integrator-ideal
title: Double integrator, ideal sign SMC (3.14), sampled at 1e-4 s
thesis: "3.2, (3.12)-(3.14), (3.44); Figs. 3.5-3.6"
system: double-integrator
sim:
  mode: sampled        # controller at t_k = k Ts, zero-order hold
  solver: dopri5
  T: 10.0
  Ts: 1.0e-4
  output_dt: 1.0e-4    # = Ts: a coarser grid aliases the chattering and hides the reaching time
  rtol: 1.0e-9
  atol: 1.0e-12
  h: 1.0e-4
plant:
  x1_0: 1.0
  x2_0: 0.0
controller:
  c: 1.0
  rho: 1.0
  switching: sign      # (3.44); reaching test |sigma| <= rho Ts
  eps: 0.01            # unused by the sign law
