# generators with an unknown type, an unknown key, a missing key, a wrong type and a bad name
# expect: generators[0].type (line 10): unknown type 'girder' (expected one of 'beam', 'polyline', 'arc', 'ring', 'frame', 'lattice', 'random_lattice')
# expect: generators[1].name (line 11): 'b.1' must be letters, digits, _ and - (no dots or spaces; the generated ids are '<name>.<k>')
# expect: generators[1].colour (line 12): unknown key 'colour'
# expect: generators[2].EA (line 13): missing required key 'EA'
# expect: generators[2].end (line 13): list should have at least 2 items after validation, not 1
# expect: generators[3] (line 14): missing required key 'type' (one of 'beam', 'polyline', 'arc', 'ring', 'frame', 'lattice', 'random_lattice')
name: t
generators:
  - {type: girder, name: g1}
  - {type: beam, name: b.1, start: [0, 0], end: [1, 0], segments: 4, EA: 1.0e5, EI: 100, mass_per_length: 1,
     colour: red}
  - {type: beam, name: b2, start: [0, 0], end: [1], segments: 4, EI: 100, mass_per_length: 1}
  - {name: b3, start: [0, 0]}
solver: {step: 0.01, end_time: 1}
