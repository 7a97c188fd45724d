# yaml-language-server: $schema=../schemas/scenario.schema.json
#
# A flexible wall under water: the hydrostatic pressure of a liquid up to a level (a `fluid`
# load, docs/loads.md).
#
# A cantilever wall of height H, clamped at its foot (the beam generator's clamp), holds
# water of density rho up to h on its left (x < 0). The pressure rho g (h - y) acts on the
# wetted springs only (the one the surface cuts, on its wetted part), following the wall as
# it bends, and the wall settles under it (damping c, near the critical damping of its
# lowest mode). Whatever shape the wall takes, the horizontal force of the water on it is
# that on its vertical projection, from the surface down to the foot:
#
#     F = rho g h^2 / 2 = 4905 N,
#
# which the clamp carries: the sum of reaction_x at the end is -F (gravity is left out so
# that the clamp carries nothing else; the fluid's g is given instead).
#
# What to look at: reaction_x at the end (its sum, -F); x of the top point (the wall leans
# away from the water, +x); the energies: load_work (the water's work) = elastic energy +
# what damping dissipated.
name: dam_wall
description: a cantilever wall bent by water up to 2/3 of its height, settling; the clamp carries rho g h^2 / 2
parameters:
  H: 1.5             # wall height (m)
  h: 1.0             # water depth at the wall (m)
  rho: 1000.0        # water density (kg/m^3)
generators:
  - {type: beam, name: wall, start: [0, 0], end: [0, H], segments: 6, EA: 1.0e6, EI: 2.0e3,
     mass_per_length: 10, supports: {start: clamped}}
fluid:
  # the wall's own springs (not the clamp's, below the foot: in the ground)
  - {springs: [wall.s0, wall.s1, wall.s2, wall.s3, wall.s4, wall.s5], density: rho, level: h, g: 9.81}
damping: {c: 40.0}
solver: {method: rk4, step: 5.0e-4, end_time: 2.0}
output: {path: dam_wall.nc, every: 40}
