# yaml-language-server: $schema=../schemas/scenario.schema.json
#
# The shallow arch's snap-through path by static analysis: scenarios/shallow_arch.yaml's
# pinned arch (span S = 1 m, rise h = 0.05 m, N = 20 chords, h/r = 5), its crown arch.10
# driven down by 2.4 h in 500 steps of `solver.method: static` (docs/analyses.md): each
# step the equilibrium with the crown at its prescribed position, so displacement control
# passes the limit point that load control cannot. The load on the crown is the drive's
# force, P = -reaction_y of arch.10.
#
# What to look at: P against the crown displacement d, and unstable_modes (the tangent's
# negative eigenvalues with the crown held). tests/test_examples.py checks:
#   - the limit load 6.344 N at d = 0.57 h (the dynamic, lightly damped shallow_arch.yaml
#     measures 6.35 N at 0.58 h);
#   - the path stays symmetric (nothing breaks the symmetry: Newton follows the symmetric
#     branch), P = 0 at d = 1.32 h and again at 1.88 h, a least P of -2.38 N at 1.60 h
#     (the dynamic run leaves this branch near 0.8 h for an asymmetric one: -2.07 N at 1.69 h);
#   - that symmetric branch is unstable from d = 0.59 h to 1.69 h: unstable_modes = 1
#     there (the asymmetric mode the dynamic run follows), 0 before and after.
name: static_arch
description: the shallow arch's snap-through path by static analysis under displacement control
parameters:
  S: 1.0                  # span (m)
  h: 0.05                 # rise (m)
  R: (S**2 / 4 + h**2) / (2 * h)   # radius (m)
  half: asin(S / (2 * R)) # half the opening angle (rad)
  N: 20                   # chords (the crown is point arch.10)
  EI: 1.0                 # bending stiffness (N m^2)
  EA: 1.0e4               # axial stiffness (N): r = sqrt(EI/EA) = 0.01 m, h/r = 5
  mu: 1.0                 # mass per length (kg/m)
  T: 1.0                  # the drive's path parameter (no dynamics: any duration)
generators:
  - type: arc
    name: arch
    centre: [S / 2, h - R]
    radius: R
    start_angle: pi / 2 + half
    end_angle: pi / 2 - half
    segments: N
    EA: EA
    EI: EI
    mass_per_length: mu
    supports: {start: pinned, end: pinned}
supports:
  - {at: arch.10, prescribed: {y: {type: ramp, start: 0, duration: T, amplitude: -2.4 * h}}}
solver: {method: static, step: T / 500, end_time: T}
output: {path: static_arch.nc, every: 1, variables: [position, velocity, energy, reaction, static]}
