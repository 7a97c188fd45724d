# supports that contradict the points' own fixed and prescribed values
# expect: supports[0] (line 13): point 'a': 'x' is already prescribed; it cannot also be fixed
# expect: supports[1] (line 14): point 'beam1.0': 'y' is already fixed; it cannot also be prescribed
# expect: supports[2] (line 15): point 'beam1.0': x is fixed, so vx is 0; it cannot be prescribed
# expect: supports[3] (line 16): point 'beam1.3': fixing x also holds vx at 0, but vx is already prescribed (and 1 more point)
name: t
points:
  - {id: a, x: -1, y: 0, mass: 1, prescribed: {x: {type: ramp, duration: 1}}}
generators:
  - {type: beam, name: beam1, start: [0, 0], end: [1, 0], segments: 4, EA: 1.0e5, EI: 100, mass_per_length: 1,
     supports: {start: pinned}}
supports:
  - {at: a, fixed: [x]}
  - {at: beam1.start, prescribed: {y: {type: ramp, duration: 1}}}
  - {at: beam1, prescribed: {vx: {type: constant, value: 0.1}}}
  - {at: [beam1.3, beam1.4], fixed: [x]}
solver: {step: 0.01, end_time: 1}
