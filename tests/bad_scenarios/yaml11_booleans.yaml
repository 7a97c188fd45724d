# yes/no/on/off: booleans in YAML 1.1, text in YAML 1.2 (a name, a boolean, an id)
# expect: name (line 5): 'on' is true in YAML 1.1 but text in YAML 1.2: write true, or quote it if it is text
# expect: points[0].id (line 7): 'no' is false in YAML 1.1 but text in YAML 1.2: write false, or quote it if it is text
# expect: output.checkpoint (line 10): 'yes' is true in YAML 1.1 but text in YAML 1.2: write true, or quote it if it is text
name: on
points:
  - {id: no, x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {id: b, x: 1, y: 0, mass: 1}
solver: {step: 0.01, end_time: 1}
output: {checkpoint: yes}
