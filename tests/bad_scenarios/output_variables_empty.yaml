# no variable group: once silently the default, every group
# expect: output.variables (line 8): give at least one variable group, or leave out 'variables' to write all of them
name: t
points:
  - {id: a, x: 0, y: 0, mass: 1}
solver: {step: 0.01, end_time: 1}
output:
  variables: []
