# a checkpoint interval of zero: one line for the mapping the user wrote (there was a second, 'input should be a valid boolean', at output.checkpoint.Checkpoint)
# expect: output.checkpoint.every_steps (line 9): input should be greater than or equal to 1, got 0
# expect: output.checkpoint.every_seconds (line 9): must be a finite number, not nan
name: t
points:
  - {id: a, x: 0, y: 0, mass: 1}
solver: {step: 0.01, end_time: 1}
output:
  checkpoint: {every_steps: 0, every_seconds: .nan}
