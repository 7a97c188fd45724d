# a negative seed of strength scatter (numpy's SeedSequence refused it: ValueError traceback)
# expect: generators[0].strength_scatter.seed (line 14): input should be greater than or equal to 0, got -1
name: t
generators:
  - type: lattice
    name: plate
    origin: [0, 0]
    size: [0.02, 0.02]
    spacing: 0.01
    pattern: square
    young_modulus: 1.0e9
    density: 1000
    thickness: 0.01
    strength_scatter: {distribution: weibull, modulus: 8, seed: -1}
solver: {step: 1.0e-6, end_time: 1.0e-5}
