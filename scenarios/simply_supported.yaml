# yaml-language-server: $schema=../schemas/scenario.schema.json
#
# A simply supported beam (pinned at the start, on a roller at the end) under a distributed
# load q and its own weight mu g, both ramped up over 0.5 s and held (docs/generators.md).
#
# The load is a `line_load` along the beam (N/m), lumped by tributary length: q l on each
# inner point, q l / 2 on the two supported ends. (A `total_force` over the beam's points
# would give every point, the supports too, the same share: not a uniform load.) The self
# weight is `gravity` with a `time` function: switched on at once it would overshoot to twice
# the static deflection first. Euler-Bernoulli theory gives, for w = q_total = q + mu g,
#
#     delta = 5 w L^4 / (384 EI) = 3.085e-3 m      (here w = 29.62 N/m, L = 2 m, EI = 2000 N m^2)
#
# and the chain of N segments (joints kr = EI / l, which the lumped loads bend by exactly the
# beam's moment at each point) is its discrete version, second order in 1/N:
#
#     delta_chain = 5 w L^4 / (384 EI) * (1 + 0.8 / N^2) = 3.110e-3 m   (1.008 for N = 10)
#
# The first mode (omega_1 = pi^2 / L^2 sqrt(EI / mu) = 78 rad/s, period 0.08 s) sees the 0.5 s
# ramp as quasi-static, and damping c = 2 omega_1 (critical for that mode) takes what is left
# of the transient down to ~1e-9 by t = 1 s.
#
# What to look at: y of the mid-span point (the metric `midspan`, taken {near: [L/2, 0]}, so
# it stays at mid-span with `--set parameters.N=20`) settles at -3.110e-3 m; try
# `--set parameters.N=20` (1.002) and `--set parameters.N=5` (an error: no point is at
# mid-span, two are equally near).
name: simply_supported
description: simply supported beam under a ramped line load and self weight; compare with 5 w L^4 / (384 EI) (1 + 0.8 / N^2)
parameters:
  L: 2.0         # span (m)
  N: 10          # segments
  EI: 2000.0     # bending stiffness (N m^2)
  EA: 1.0e5      # axial stiffness (N)
  mu: 2.0        # mass per length (kg/m)
  q: 10.0        # distributed load (N/m), downward
  g: 9.81        # gravitational acceleration (m/s^2)
  c: 2 * pi**2 / L**2 * sqrt(EI / mu)   # damping (1/s): critical for the first mode
damping: {c: c}
generators:
  - {type: beam, name: beam, start: [0, 0], end: [L, 0], segments: N, EA: EA, EI: EI,
     mass_per_length: mu, supports: {start: pinned, end: roller_x}}
loads:
  - {beam: beam, line_load: [0, -q], time: {type: ramp, duration: 0.5}}
gravity: {acceleration: [0, -g], time: {type: ramp, duration: 0.5}}
solver: {method: rk4, step: 2.0e-4, end_time: 1.0}
output: {path: simply_supported.nc, every: 50}
metrics:
  - {name: midspan, variable: displacement_y, at: {near: [L / 2, 0]}, reduce: final}
  # the supports' reactions (output group `reaction`): w L / 2 = 29.62 N each, w L in all
  - {name: left_support, variable: reaction_y, at: beam.start, reduce: final}
  - {name: support_total, variable: reaction_y, reduce: final, sum: true}
