# yaml-language-server: $schema=../../schemas/scenario.schema.json
#
# A brittle plate with a central hole, pulled apart: the cracks start where the stress
# concentrates, at the two sides of the hole, and run across the plate, perpendicular to
# the load.
#
# The plate (width W, height H, thickness t) is a triangular lattice block (isotropic,
# nu = 1/3, E from young_modulus; docs/generators.md) with a hole of radius R. Its bottom
# edge is held in y (one corner also in x); its top edge is pulled up, the speed ramped up
# smoothly (over t1) and then held, until the plate has broken in two.
#
# Material: glass-like, every spring `brittle` (docs/laws.md): linear up to an elongation
# limit of ft/E times the spacing a (the elongation of a spring along the load when the
# material reaches ft), then broken for good. The limits are scattered (Weibull modulus 8,
# seeded). Under a remote stress s the elastic stress at the sides of a hole in a wide
# plate is 3 s (Kirsch; ~3.2 s at W/R = 10, finite width): the first springs break there at
# a remote stress of roughly ft/3 (a mean strain of ft/(3E) = 2.4e-4), well below the
# strength of the plate without the hole.
#
# What to look at: the event list (breaks: the first ones beside the hole, at x = +-R), the
# spring_damage field at the end (two cracks from the hole to the edges: `fydik plot
# plate_with_hole.nc --color damage --broken mark`), the load (support work) dropping to zero,
# the energy balance with the released energy (material_dissipation). ~10 s on one core.
name: plate_with_hole
description: brittle plate with a central hole in tension; cracks start at the hole's sides
parameters:
  W: 0.2                  # width (m)
  H: 0.2                  # height (m)
  R: 0.02                 # hole radius (m)
  t: 0.01                 # thickness (m)
  a: 0.005                # lattice spacing (m)
  E: 70.0e9               # Young's modulus (Pa)
  ft: 50.0e6              # tensile strength (Pa)
  rho: 2500.0             # density (kg/m^3)
  speed: 0.05             # pulling speed of the top edge (m/s)
  t1: 2.0e-4              # the speed is ramped up over t1 (s)
  duration: 2.5e-3        # simulated time (s)
  c: 2000.0               # mass-proportional damping (1/s)
functions:
  glass: {type: brittle, k: 1.0, tension_limit: ft / E * a}
generators:
  - type: lattice
    name: plate
    origin: [0, 0]
    size: [W, H]
    spacing: a
    pattern: triangular
    young_modulus: E
    density: rho
    thickness: t
    holes:
      - {centre: [W / 2, H / 2], radius: R}
    function: glass
    strength_scatter: {distribution: weibull, modulus: 8, seed: 3}
supports:
  - {at: plate.bottom, fixed: [y]}
  - {at: plate.bottom_left, fixed: [x]}
  - {at: plate.top, prescribed: {vy: {type: ramp, start: 0, duration: t1, amplitude: speed}}}
damping: {c: c}
solver: {method: rk4, step: 1.25e-7, end_time: duration}
output: {path: plate_with_hole.nc, every: 200, variables: [position, velocity, spring_force, damage, energy]}
