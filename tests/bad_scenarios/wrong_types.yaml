# lists, mappings and numbers where other types belong
# expect: name (line 9): input should be a valid string, got 5
# expect: points[0].y (line 11): must be a number or an expression, got [1]
# expect: points[0].mass (line 11): must be a number or an expression, got {'v': 1}
# expect: points[0].fixed (line 11): input should be a valid list, got 'x'
# expect: points[1].id (line 12): an id must be a name or an integer, got ['b']
# expect: points[1].velocity (line 12): list should have at most 2 items after validation, not 3
# expect: solver.method (line 13): input should be 'euler', 'modified_euler', 'heun', 'rk4', 'verlet', 'dopri5' or 'static', got 3
name: 5
points:
  - {id: a, x: 0, y: [1], mass: {v: 1}, fixed: x}
  - {id: [b], x: 1, y: 0, mass: 1, velocity: [1, 2, 3]}
solver: {method: 3, step: 0.01, end_time: 1}
