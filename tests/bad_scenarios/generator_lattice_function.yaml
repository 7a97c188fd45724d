# lattice spring laws: one without a stiffness to set, an unknown name, an incomplete law, a bad scatter
# expect: generators[0].function (line 11): the springs take their stiffness k from young_modulus: give a law that has one (such as linear, brittle, softening or plastic), not 'table'
# expect: generators[1].function (line 12): unknown function 'glu' (functions: glue)
# expect: generators[2].function (line 14): give a limit in tension or in compression (tension_limit, tension_strength, compression_limit or compression_strength); without one the law is linear
# expect: generators[3].strength_scatter (line 16): normal takes 'cov' (and no modulus)
name: t
functions:
  glue: {type: brittle, k: 1, tension_limit: 1.0e-3}
generators:
  - {type: lattice, name: a, size: [1, 1], spacing: 0.5, young_modulus: 1.0e9, density: 1000,
     function: {type: table, x: [0, 1], y: [0, 1]}}
  - {type: lattice, name: b, size: [1, 1], spacing: 0.5, young_modulus: 1.0e9, density: 1000, function: glu}
  - {type: lattice, name: c, size: [1, 1], spacing: 0.5, young_modulus: 1.0e9, density: 1000,
     function: {type: brittle}}
  - {type: random_lattice, name: d, size: [1, 1], spacing: 0.25, young_modulus: 1.0e9, density: 1000,
     function: glue, strength_scatter: {distribution: normal, modulus: 3}}
solver: {step: 0.01, end_time: 1}
