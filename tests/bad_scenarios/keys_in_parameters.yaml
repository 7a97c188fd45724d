# a number as a parameter's name: the key is its text, refused as a name at its line
# expect: parameters.1.5 (line 4): '1.5' is not a valid parameter name (letters, digits, _)
name: t
parameters: {1.5: 2}
points:
  - {id: a, x: 0, y: 0, mass: 1}
solver: {step: 0.01, end_time: 1}
