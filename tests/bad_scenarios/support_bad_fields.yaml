# supports without anything to hold, with an unknown state variable, or an unknown key
# expect: supports[0] (line 10): give 'fixed' or 'prescribed' (or both)
# expect: supports[1].fixed[0] (line 11): input should be 'x', 'y', 'vx' or 'vy', got 'z'
# expect: supports[2].clamp (line 12): unknown key 'clamp'
# expect: supports[3].at (line 13): give exactly one of 'region' or 'near'
name: t
generators:
  - {type: beam, name: beam1, start: [0, 0], end: [1, 0], segments: 4, EA: 1.0e5, EI: 100, mass_per_length: 1}
supports:
  - {at: beam1.end}
  - {at: beam1.end, fixed: [z]}
  - {at: beam1.start, fixed: [x], clamp: true}
  - {at: {region: {x: [0, 1]}, near: [0, 0]}, fixed: [x]}
solver: {step: 0.01, end_time: 1}
