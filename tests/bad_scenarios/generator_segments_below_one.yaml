# segment counts that are not whole numbers >= 1 (expressions evaluated first)
# expect: generators[0].segments (line 8): must be a whole number >= 1, got 0
# expect: generators[1].segments (line 9): segments[1]: must be a whole number >= 1, got 2.5
# expect: generators[2].segments (line 11): a ring needs at least 3 segments, got 2
name: t
parameters: {N: 0}
generators:
  - {type: beam, name: b1, start: [0, 0], end: [1, 0], segments: N, EA: 1.0e5, EI: 100, mass_per_length: 1}
  - {type: polyline, name: p1, vertices: [[0, 0], [1, 0], [1, 1]], segments: [4, 2.5], EA: 1.0e5, EI: 100,
     mass_per_length: 1}
  - {type: ring, name: r1, centre: [0, 0], radius: 1, segments: 2, EA: 1.0e5, EI: 1, mass_per_length: 1}
solver: {step: 0.01, end_time: 1}
