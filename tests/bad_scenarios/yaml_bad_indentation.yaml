# a list item indented less than the one before
# expect: <scenario> (line 6): YAML syntax error: did not find expected key
name: t
points:
  - {id: a, x: 0, y: 0, mass: 1}
 - {id: b, x: 1, y: 0, mass: 1}
solver: {step: 0.01, end_time: 1}
