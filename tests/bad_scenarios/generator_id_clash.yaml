# generated ids that the user's points and springs already have
# expect: generators[0].name (line 12): generated ids already taken: 'beam1.2' of points[0] (line 6); 'beam1.s0' of springs[0] (line 10)
# expect: generators[1].name (line 13): generated id already taken: 'arc1.end' of points[1] (line 7)
name: t
points:
  - {id: beam1.2, x: 5, y: 5, mass: 1}
  - {id: arc1.end, x: 6, y: 5, mass: 1}
  - {id: q, x: 7, y: 5, mass: 1}
springs:
  - {id: beam1.s0, points: [q, arc1.end], function: {type: linear, k: 1}}
generators:
  - {type: beam, name: beam1, start: [0, 0], end: [1, 0], segments: 4, EA: 1.0e5, EI: 100, mass_per_length: 1}
  - {type: arc, name: arc1, centre: [0, 0], radius: 1, start_angle: 0, end_angle: pi, segments: 4, EA: 1.0e5,
     EI: 1, mass_per_length: 1}
solver: {step: 0.01, end_time: 1}
