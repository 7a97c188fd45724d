# keys that YAML 1.1 reads as a boolean and an integer are names (true: was reported at [1], the wrong place)
# expect: points[0].1 (line 6): unknown key '1'
# expect: true (line 8): unknown key 'true'
name: t
points:
  - {id: a, x: 0, y: 0, mass: 1, 1: 2}
solver: {step: 0.01, end_time: 1}
true: 4
