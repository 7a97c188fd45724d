# yaml-language-server: $schema=../../schemas/scenario.schema.json
#
# Stage 2 of 2 (docs/stages.md): the release. The same chain starts from the last frame
# of preload.yaml (`initial_state`: positions, velocities, accumulated joint rotations;
# the rest lengths and rest angles stay the straight beam's), and the tip load is gone:
# the cantilever springs back and vibrates about the straight position, undamped, with
# the energy stored by the preload (its elastic energy at the start, constant after).
# The stage's time starts at 0 (the file's fydik_initial_state_time says where in
# stage 1 it started: 1 s).
#
# Run preload.yaml first, from this folder:
#
#     fydik run preload.yaml && fydik run release.yaml
#
# What to look at: y of the tip p10 swings between -0.303 m and about +0.30 m
# (the large-deflection release is nearly the linear first mode, period
# 2 pi / (1.875^2 sqrt(EI / (mu L^4))) = 0.18 s), and kinetic + elastic energy stays at
# the preload's elastic energy.
name: release
description: stage 2 - the preloaded cantilever released from its static deflection
parameters:
  N: 10                # segments (the point list below has N + 1 beam points)
  L: 1.0               # length (m)
  l: L / N             # segment length (m)
  EI: 100.0            # bending stiffness (N m^2)
  EA: 1.0e5            # axial stiffness (N)
  mu: 1.0              # mass per length (kg/m)
  m: mu * l            # mass of each point (kg)
  P: 100.0             # tip load (N): P L^2 / EI = 1
functions:
  axial: {type: linear, k: EA / l}
  bending: {type: linear, k: EI / l}
  clamp_bending: {type: linear, k: 2 * EI / l}   # the clamp joint: half a segment
points:
  - {id: clamp, x: -l, y: 0.0, mass: m, fixed: [x, y]}
  - {id: p0, x: 0.0, y: 0.0, mass: m, fixed: [x, y]}
  - {id: p1, x: 1 * l, y: 0.0, mass: m}
  - {id: p2, x: 2 * l, y: 0.0, mass: m}
  - {id: p3, x: 3 * l, y: 0.0, mass: m}
  - {id: p4, x: 4 * l, y: 0.0, mass: m}
  - {id: p5, x: 5 * l, y: 0.0, mass: m}
  - {id: p6, x: 6 * l, y: 0.0, mass: m}
  - {id: p7, x: 7 * l, y: 0.0, mass: m}
  - {id: p8, x: 8 * l, y: 0.0, mass: m}
  - {id: p9, x: 9 * l, y: 0.0, mass: m}
  - {id: p10, x: 10 * l, y: 0.0, mass: m / 2}       # the tip: half a segment's mass
springs:
  - {id: s0, points: [clamp, p0], function: axial}
  - {id: s1, points: [p0, p1], function: axial}
  - {id: s2, points: [p1, p2], function: axial}
  - {id: s3, points: [p2, p3], function: axial}
  - {id: s4, points: [p3, p4], function: axial}
  - {id: s5, points: [p4, p5], function: axial}
  - {id: s6, points: [p5, p6], function: axial}
  - {id: s7, points: [p6, p7], function: axial}
  - {id: s8, points: [p7, p8], function: axial}
  - {id: s9, points: [p8, p9], function: axial}
  - {id: s10, points: [p9, p10], function: axial}
rotational_springs:
  - {id: j0, springs: [s0, s1], function: clamp_bending}
  - {id: j1, springs: [s1, s2], function: bending}
  - {id: j2, springs: [s2, s3], function: bending}
  - {id: j3, springs: [s3, s4], function: bending}
  - {id: j4, springs: [s4, s5], function: bending}
  - {id: j5, springs: [s5, s6], function: bending}
  - {id: j6, springs: [s6, s7], function: bending}
  - {id: j7, springs: [s7, s8], function: bending}
  - {id: j8, springs: [s8, s9], function: bending}
  - {id: j9, springs: [s9, s10], function: bending}
initial_state: {from: preload.nc, time: last}
solver: {method: rk4, step: 1.0e-4, end_time: 0.4}
output: {path: release.nc, dt: 0.001}
