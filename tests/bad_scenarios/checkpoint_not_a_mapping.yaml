# a checkpoint that is neither a mapping nor true/false: one line that says what it may be
# expect: output.checkpoint (line 7): must be a mapping or true/false, got 5
name: t
points:
  - {id: a, x: 0, y: 0, mass: 1}
solver: {step: 0.01, end_time: 1}
output: {checkpoint: 5}
