# misspelled keys at the top level, in a point and in the solver
# expect: solvr (line 7): unknown key 'solvr' (did you mean 'solver'?)
# expect: points[1].masss (line 10): unknown key 'masss' (did you mean 'mass'?)
# expect: points[1].mass (line 10): missing required key 'mass'
# expect: solver.metod (line 11): unknown key 'metod' (did you mean 'method'?)
name: t
solvr: {step: 0.01, end_time: 1}
points:
  - {id: a, x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {id: b, x: 1, y: 0, masss: 1}
solver: {step: 0.01, end_time: 1, metod: rk4}
