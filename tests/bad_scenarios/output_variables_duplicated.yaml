# a variable group listed twice (it once gave a netCDF error and a partial file)
# expect: output.variables (line 10): each variable group is written once: 'position' at items 0, 2
name: t
points:
  - {id: a, x: 0, y: 0, mass: 1}
  - {id: b, x: 1, y: 0, mass: 1}
springs:
  - {points: [a, b], function: {type: linear, k: 1}}
solver: {step: 0.01, end_time: 1}
output: {variables: [position, energy, position]}
