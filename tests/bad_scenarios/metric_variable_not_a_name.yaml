# a metric's variable that is a list, with a selection (the selection walk hashed it: TypeError traceback)
# expect: metrics[0].variable (line 8): input should be 'x', 'y', 'displacement', 'displacement_x', 'displacement_y', 'vx', 'vy', 'speed', 'reaction_x', 'reaction_y', 'spring_force', 'spring_elongation', 'spring_damage', 'moment', 'rotation', 'kinetic_energy', 'elastic_energy', 'total_energy', 'damping_dissipation', 'load_work', 'support_work' or 'material_dissipation', got []
name: t
generators:
  - {type: beam, name: beam, start: [0, 0], end: [1, 0], segments: 2, EA: 1, EI: 1, mass_per_length: 1}
solver: {step: 0.01, end_time: 1}
metrics:
  - {name: m, variable: [], at: {near: [0.5, 0]}, reduce: final}
