# yaml-language-server: $schema=../schemas/scenario.schema.json
#
# Snap-through under load control, traced by arc-length continuation: the shallow two-bar
# (von Mises) truss, two linear bars (axial force k (l - l0)) from pinned supports at
# (-a, 0) and (a, 0) to an apex at (0, h), loaded down at the apex by P (docs/analyses.md).
# Its equilibrium path in closed form, the apex at height y:
#     P(y) = 2 k y (l0 / sqrt(a^2 + y^2) - 1),   l0 = sqrt(a^2 + h^2),
# rises to its limit load P_max at y* = sqrt(l*^2 - a^2), l* = (l0 a^2)^(1/3) (here
# 3.019 N at y* = 0.1147 m), falls through P = 0 at y = 0 (the bars flat) to -P_max at
# -y* and rises again on the inverted branch. Load control (`control: time`) stops at the
# limit point with no equilibrium beyond it; `control: arc_length` follows the whole path.
#
# What to look at: the load factor lambda (P = lambda x 5 N) in `load_factor` against the
# apex's y (30 increments of at most 0.02 m), and unstable_modes = 1 on the branch between
# the two limit points. tests/test_continuation.py checks every frame against P(y) and the
# limit load against P_max.
name: static_snap_through
description: the von Mises truss's snap-through path by arc-length continuation
parameters:
  a: 1.0          # half the span (m)
  h: 0.2          # rise of the apex (m)
  k: 1000.0       # bar stiffness (N/m)
  P: 5.0          # the load at lambda = 1 (N)
points:
  - {id: left, x: -a, y: 0, mass: 1, fixed: [x, y]}
  - {id: right, x: a, y: 0, mass: 1, fixed: [x, y]}
  - {id: apex, x: 0, y: h, mass: 1}
springs:
  - {id: bar_left, points: [left, apex], function: {type: linear, k: k}}
  - {id: bar_right, points: [right, apex], function: {type: linear, k: k}}
loads:
  - {point: apex, force: [0, -P], time: {type: ramp, duration: 1}}
solver: {method: static, control: arc_length, step: 1, end_time: 30, arc_length: {length: 0.01, max_length: 0.02}}
output: {path: static_snap_through.nc, every: 1, variables: [position, velocity, spring_force, energy, reaction, static]}
