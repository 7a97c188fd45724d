# yaml-language-server: $schema=../../schemas/scenario.schema.json
#
# Three-point bending of a notched quasi-brittle (concrete-like) beam under displacement
# control: the load rises, peaks and falls along a softening branch as a crack grows from
# the notch tip to the loading point.
#
# The beam (length L, depth D, thickness t) is a square lattice block (docs/generators.md:
# springs on the sides and diagonals, isotropic with nu = 1/3 in plane stress, E from
# young_modulus) with a notch of depth a0 = 0.3 D at midspan. It rests on two rollers a span
# S apart (left one pinned), and the three points at the middle of the top edge are pushed
# down at a constant speed after a smooth start (a ramp of the velocity over t1).
#
# Material: every spring softens linearly after its peak (`softening`, docs/laws.md). The
# peak elongation is ft/E times the cell size a (a spring along x reaches it when the
# material reaches its tensile strength ft under uniaxial tension); the fracture energy per
# spring is G_f t a / 3, because a straight crack across the lattice cuts three springs per
# row of cells (one side, two diagonals), so a crack of area t * h dissipates G_f t h. The
# strengths are scattered (Weibull modulus 12, seeded) so that the crack finds its own path.
#
# Dynamics: the lattice's highest frequency (~1.6e6 rad/s) sets the step; the beam's first
# bending mode (~1 ms) is resolved by ~600 steps, and the loading takes ~30 of its periods
# (quasi-static up to the peak; after it the crack runs and the load drops in a fast
# snap, cushioned by the mass-proportional damping c). The energy balance (kinetic + elastic
# + damping + material dissipation = work of the supports) closes to the integration error.
#
# What to look at (scripts/plot_three_point_bending.py draws it, docs/pictures/):
# the load P (minus the summed reaction_y of the loaded points) against the deflection: linear, a peak of
# 2.2 kN at 72 um, a softening branch down to 0.39 kN at 294 um; spring_damage at the end
# shows the crack path from the notch tip upwards; material_dissipation, 0.26 J by then,
# against G_f t (D - a0) = 0.35 J for a crack across the whole ligament. The energy balance
# closes to 1e-9 J of the 0.32 J the supports put in. ~30 s on one core.
name: three_point_bending
description: notched quasi-brittle beam in three-point bending under displacement control (softening lattice)
parameters:
  L: 0.44                 # beam length (m)
  S: 0.40                 # span (m)
  D: 0.10                 # depth (m)
  t: 0.05                 # thickness (m)
  a: 0.005                # lattice cell (m)
  a0: 0.3 * D             # notch depth (m)
  E: 30.0e9               # Young's modulus (Pa)
  ft: 3.0e6               # tensile strength (Pa)
  Gf: 100.0               # fracture energy (J/m^2)
  rho: 2400.0             # density (kg/m^3)
  rate: 6.0e-3            # deflection speed (m/s)
  t1: 2.0e-3              # the speed is ramped up over t1 (s)
  duration: 0.05          # simulated time (s): 3e-4 m of deflection
  c: 1000.0               # mass-proportional damping (1/s)
functions:
  concrete: {type: softening, k: 1.0, limit: ft / E * a, fracture_energy: Gf * t * a / 3}
generators:
  - type: lattice
    name: beam
    origin: [0, 0]
    size: [L, D]
    spacing: a
    pattern: square
    young_modulus: E
    poisson_ratio: 0.3333333333333333
    density: rho
    thickness: t
    notches:
      - {x: [L / 2 - a / 4, L / 2 + a / 4], y: [0, a0]}
    function: concrete
    strength_scatter: {distribution: weibull, modulus: 12, seed: 1}
supports:
  - {at: {near: [(L - S) / 2, 0], of: beam}, fixed: [x, y]}
  - {at: {near: [(L + S) / 2, 0], of: beam}, fixed: [y]}
  - at: {region: {x: [L / 2 - 1.01 * a, L / 2 + 1.01 * a], y: [D, D]}, of: beam}
    prescribed: {vy: {type: ramp, start: 0, duration: t1, amplitude: -rate}}
damping: {c: c}
solver: {method: rk4, step: 1.25e-6, end_time: duration}
output: {path: three_point_bending.nc, every: 400, variables: [position, velocity, spring_force, damage, energy, reaction]}
metrics:
  # the press's peak force P: the reactions on the loaded points push down (negative)
  - {name: peak_press, variable: reaction_y, at: {region: {x: [L / 2 - 1.01 * a, L / 2 + 1.01 * a], y: [D, D]}, of: beam}, reduce: min, sum: true}
