# two generators with one name
# expect: generators[1].name (line 6): duplicate generator name 'beam1' (first at generators[0])
name: t
generators:
  - {type: beam, name: beam1, start: [0, 0], end: [1, 0], segments: 4, EA: 1.0e5, EI: 100, mass_per_length: 1}
  - {type: beam, name: beam1, start: [0, 1], end: [1, 1], segments: 4, EA: 1.0e5, EI: 100, mass_per_length: 1}
solver: {step: 0.01, end_time: 1}
