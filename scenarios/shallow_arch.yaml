# yaml-language-server: $schema=../schemas/scenario.schema.json
#
# Snap-through of a shallow arch: a pinned-pinned circular arch (span S, rise h) pushed down
# at its crown under displacement control, through the inverted position.
#
# The arch is one `arc` generator (docs/generators.md): N chords, k = EA/l, kr = EI/l_trib,
# pinned ends; its crown point arch.10 is driven down by 2.4 h over T, slowly against its
# first period (~0.6 s) and with light damping, so the run follows the equilibrium path.
# The load P on the crown is the drive's force on it, -reaction_y (output group reaction).
#
# Under load control a shallow arch cannot pass its limit point: P rises (stiffness
# falling as the arch flattens), peaks at the limit load, and the arch then snaps through
# to the inverted branch at the same load. Under displacement control the run traces what
# lies between: past the peak the load falls, turns negative (the arch pulls the crown
# down: negative stiffness, the unstable branch), and rises again once the arch hangs
# inverted, stretched. Measured (N = 20, h/r = 5 with r = sqrt(EI/EA) the radius of
# gyration): the limit load 6.35 N at a crown displacement of 0.58 h; a kink near 0.8 h
# where the path leaves the symmetric shape for an asymmetric one (the arch snaps
# asymmetrically); P = 0 at 1.40 h, a minimum of -2.07 N at 1.69 h, P = 0 again at
# 1.87 h, then the stretched inverted arch stiffens.
#
# What to look at: P against the crown displacement (scripts/plot_arch.py draws it,
# docs/pictures/shallow_arch.png): a limit point, the negative branch, the stiffening
# inverted branch; the shape at the limit point and at the inversion.
name: shallow_arch
description: snap-through of a shallow pinned arch under displacement control at the crown
parameters:
  S: 1.0                  # span (m)
  h: 0.05                 # rise (m)
  R: (S**2 / 4 + h**2) / (2 * h)   # radius (m)
  half: asin(S / (2 * R)) # half the opening angle (rad)
  N: 20                   # chords (the crown is point arch.10)
  EI: 1.0                 # bending stiffness (N m^2)
  EA: 1.0e4               # axial stiffness (N): r = sqrt(EI/EA) = 0.01 m, h/r = 5
  mu: 1.0                 # mass per length (kg/m)
  T: 20.0                 # duration of the drive (s)
  c: 2.0                  # damping (1/s)
damping: {c: c}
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
solver: {method: rk4, step: 4.0e-4, end_time: T}
output: {path: shallow_arch.nc, every: 200, variables: [position, velocity, energy, reaction]}
