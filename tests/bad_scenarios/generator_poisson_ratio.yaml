# Poisson ratios that a central-force lattice cannot have
# expect: generators[0].poisson_ratio (line 6): 0.2 is not possible: a square central-force lattice is isotropic only with poisson_ratio = 1/3 (plane stress; central-force springs obey the Cauchy relation C12 = C66); give 1/3 or leave poisson_ratio out
# expect: generators[1].poisson_ratio (line 9): 0.3 is not possible: a triangular central-force lattice is isotropic only with poisson_ratio = 1/3 (plane stress; central-force springs obey the Cauchy relation C12 = C66); give 1/3 or leave poisson_ratio out
name: t
generators:
  - {type: lattice, name: block, size: [1.0, 1.0], spacing: 0.25, young_modulus: 1.0e9, poisson_ratio: 0.2,
     density: 1000}
  - {type: lattice, name: tri, origin: [2, 0], size: [1.0, 1.0], spacing: 0.25, pattern: triangular,
     young_modulus: 1.0e9, poisson_ratio: 0.3, density: 1000}
solver: {step: 0.01, end_time: 1}
