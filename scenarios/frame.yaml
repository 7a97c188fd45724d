# yaml-language-server: $schema=../schemas/scenario.schema.json
#
# A portal frame under a lateral load, written as one `frame` generator (docs/generators.md).
#
# Two columns of height h, clamped at their feet A and D, and a beam of span b rigidly
# joined to them at B and C; all three members have the same EI, EA and mass per length,
# and 16 segments each (`fydik expand scenarios/frame.yaml` prints the 49 points, 2 fixed
# ghost points of the clamps, 50 springs and 49 rotational springs it makes: 45 inside the
# members, one at each corner, one at each clamp). A lateral force F, shared by B and C
# (`total_force` over the selection [frame.B, frame.C]), is ramped up over 1 s and held.
#
# Slope-deflection (axially rigid members): with rho = (EI_b / b) / (EI_c / h) = 2/3 the
# sway stiffness is
#
#     K = 24 EI / h^3 * (1 + 6 rho) / (4 + 6 rho) = 1500 N/m,  Delta = F / K = 0.6667 mm
#
# (rigid beam: 24 EI / h^3, two clamped-guided columns; no beam: 6 EI / h^3). The columns'
# axial stretch adds 0.21 % (EI / (EA h^2) = 1e-3), so the continuum frame sways 0.6681 mm.
# The chain converges to it at second order in N, from the soft side: its clamps (2 EI / l)
# and corner joints (the two half segments in series, EI / l) are the models that converge
# at second order (docs/verification.md); 2.9 % at N = 8, 0.72 % at N = 16.
#
# The first sway period is about 0.24 s, so the 1 s ramp is quasi-static, and the
# mass-proportional damping c = 20 1/s (damping ratio 0.4 in that mode) takes every transient
# down by exp(-c t / 2) = 3e-7 between the end of the ramp and t = 2.5 s.
#
# What to look at: x of frame.B and frame.C settles at 0.6729 mm (0.9 % above the
# slope-deflection value). The columns bend in double curvature: by statics each carries
# the shear F / 2, and slope-deflection gives the moments 0.3 F h at the feet (the clamp
# joints frame.A.clamp.r0, frame.D.clamp.r0) and 0.2 F h at the corners (frame.B.r0,
# frame.C.r0), so the moment changes sign at 0.6 h.
name: frame
description: portal frame (clamped feet, rigid corners) under a ramped lateral load; compare with 24 EI / h^3 (1 + 6 rho) / (4 + 6 rho)
parameters:
  h: 1.0         # column height (m)
  b: 1.5         # beam span (m)
  N: 16          # segments per member
  EI: 100.0      # bending stiffness of every member (N m^2)
  EA: 1.0e5      # axial stiffness (N)
  mu: 1.0        # mass per length (kg/m)
  F: 1.0         # lateral load (N), shared by B and C
  c: 20.0        # damping coefficient (1/s)
damping: {c: c}
generators:
  - type: frame
    name: frame
    nodes: {A: [0, 0], B: [0, h], C: [b, h], D: [b, 0]}
    members:
      - {name: left, from: A, to: B}
      - {name: beam, from: B, to: C}
      - {name: right, from: D, to: C}
    segments: N
    EA: EA
    EI: EI
    mass_per_length: mu
    joints: rigid
    supports: {A: clamped, D: clamped}
loads:
  - {points: [frame.B, frame.C], total_force: [F, 0.0], time: {type: ramp, duration: 1.0}}
solver: {method: rk4, step: 1.25e-4, end_time: 2.5}
output: {path: frame.nc, every: 80}
