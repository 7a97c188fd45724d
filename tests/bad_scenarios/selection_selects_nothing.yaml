# selections that select no point, or several where one belongs
# expect: supports[0].at (line 11): unknown point or selection 'beam1.middle' (selections of beam1: beam1, beam1.start, beam1.end)
# expect: supports[1].at (line 12): the region (x 2..3, any y) selects no point
# expect: loads[0].point (line 14): 'beam1' selects 5 points (beam1.0, beam1.1, beam1.2, beam1.3, beam1.4); one point belongs here (a load takes a selection as `points:`)
# expect: loads[1].points (line 15): of: unknown generator 'beam2' (generators: beam1)
# expect: loads[2].points (line 16): unknown point or selection 'nowhere'
name: t
generators:
  - {type: beam, name: beam1, start: [0, 0], end: [1, 0], segments: 4, EA: 1.0e5, EI: 100, mass_per_length: 1}
supports:
  - {at: beam1.middle, fixed: [x, y]}
  - {at: {region: {x: [2.0, 3.0]}}, fixed: [x]}
loads:
  - {point: beam1, force: [0, -1]}
  - {points: {near: [0.5, 0.0], of: beam2}, force: [0, -1]}
  - {points: [beam1.end, nowhere], total_force: [0, -1]}
solver: {step: 0.01, end_time: 1}
