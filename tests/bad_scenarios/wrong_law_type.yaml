# misspelled or missing law and time-function types
# expect: functions.f (line 8): unknown type 'linaer' (expected one of 'linear', 'asymmetric_linear', 'polynomial', 'table', 'tension_only', 'compression_only', 'brittle', 'softening', 'plastic')
# expect: functions.g (line 9): missing required key 'type' (one of the law or function types)
# expect: springs[0].function (line 14): unknown type 'springy' (expected one of 'linear', 'asymmetric_linear', 'polynomial', 'table', 'tension_only', 'compression_only', 'brittle', 'softening', 'plastic')
# expect: loads[0].time (line 16): unknown type 'sine' (expected one of 'constant', 'ramp', 'harmonic', 'table', 'expression')
name: t
functions:
  f: {type: linaer, k: 1}
  g: {k: 1}
points:
  - {id: a, x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {id: b, x: 1, y: 0, mass: 1}
springs:
  - {points: [a, b], function: {type: springy, k: 1}}
loads:
  - {point: b, force: [1, 0], time: {type: sine, frequency: 1}}
solver: {step: 0.01, end_time: 1}
