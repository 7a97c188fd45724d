# one-point selections that match several points, and line loads on what is not a beam
# expect: loads[0].point (line 15): 2 points are equally near [1, 0] (beam1.2, beam1.3); one point belongs here (a load takes a selection as `points:`)
# expect: loads[1].beam (line 16): unknown beam 'beam2' (did you mean 'beam1'?) (lines that take a line_load: beam1)
# expect: loads[2].beam (line 17): 'block' is a lattice: a line_load acts along a beam, polyline, arc, ring or frame (or a frame member)
# expect: metrics[0].at (line 19): the region selects 3 points (beam1.1, beam1.2, beam1.3); one point belongs here (or sum them: `sum: true`)
name: t
parameters: {L: 2.0, N: 5}
generators:
  - {type: beam, name: beam1, start: [0, 0], end: [L, 0], segments: N, EA: 1.0e5, EI: 100, mass_per_length: 1,
     supports: {start: pinned, end: roller_x}}
  - {type: lattice, name: block, origin: [0, 1], size: [1, 1], spacing: 0.5, young_modulus: 1.0e6, density: 100}
solver: {step: 0.001, end_time: 0.01}
loads:
  # N = 5: no point is at mid-span
  - {point: {near: [L / 2, 0]}, force: [0, -1]}
  - {beam: beam2, line_load: [0, -1]}
  - {beam: block, line_load: [0, -1]}
metrics:
  - {name: mid, variable: y, at: {region: {x: [0.3, 1.3], y: [0, 0]}}, reduce: min}
