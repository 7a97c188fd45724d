# yaml-language-server: $schema=../../schemas/scenario.schema.json
#
# Stage 1 of 2 (docs/stages.md): a static preload. scenarios/static_cantilever.yaml's
# chain of N = 10 segments, its tip load ramped to P L^2 / EI = 1 over 1 s and solved
# with `solver.method: static` (each step an equilibrium, by Newton-Raphson). Its last
# frame is the start of stage 2, release.yaml, which takes the load away.
#
# Run both from this folder (the result file is written to the working directory,
# and release.yaml reads it relative to its own folder):
#
#     fydik run preload.yaml && fydik run release.yaml
#
# What to look at: the tip p10 at the last frame, y = -0.30333 m, x = 0.94350 m
# (the large-deflection equilibrium of scenarios/static_cantilever.yaml).
name: preload
description: stage 1 - a cantilever preloaded statically by its tip load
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
loads:
  - {point: p10, force: [0.0, -P], time: {type: ramp, duration: 1.0}}
solver: {method: static, step: 0.1, end_time: 1.0}
output: {path: preload.nc, every: 1}
