# loads that mix a point and a selection, or a force and a total force
# expect: loads[0] (line 9): give exactly one of 'point' (a point id), 'points' (a selection) or 'beam' (with a line_load)
# expect: loads[1] (line 10): give exactly one of 'force', 'total_force' or 'line_load'
# expect: loads[2] (line 11): total_force is shared by the points of a selection: give 'points', or 'force' for one point
name: t
generators:
  - {type: beam, name: beam1, start: [0, 0], end: [1, 0], segments: 4, EA: 1.0e5, EI: 100, mass_per_length: 1}
loads:
  - {point: beam1.end, points: beam1, force: [0, -1]}
  - {points: beam1, force: [0, -1], total_force: [0, -4]}
  - {point: beam1.end, total_force: [0, -1]}
solver: {step: 0.01, end_time: 1}
