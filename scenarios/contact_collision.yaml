# yaml-language-server: $schema=../schemas/scenario.schema.json
# Two equal discs meet head on: contact of the points' discs (docs/contact.md).
#
# Each point has a disc of radius 0.1 m (contact.radius); the discs push apart by the
# linear contact law F = k·δ of their overlap δ = r1 + r2 − d, along the line of centres,
# without damping. The two discs, 1 kg each, approach at 1 m/s each. The contact is one
# oscillator of the overlap with the reduced mass m* = m/2: it lasts half a period,
# π·sqrt(m*/k) = 22.2 ms, with a largest overlap v_rel·sqrt(m*/k) = 1.41 cm, and the discs
# leave with their velocities exchanged (an elastic impact of equal masses); the momentum
# stays zero to round-off and the energy moves into the contact (elastic_energy) and back.
#
# Look at: contact_count (1 while the discs touch), vx of both points, and
# kinetic_energy + elastic_energy (constant).
name: contact_collision
description: Two equal discs meet head on (linear contact law, no damping) and exchange their velocities.
parameters:
  k: 1.0e4        # contact stiffness (N/m)
  m: 1.0          # mass of each disc (kg)
  v: 1.0          # speed of each disc towards the other (m/s)
points:
  - {id: left, x: -0.2, y: 0.0, mass: m, velocity: [v, 0.0]}
  - {id: right, x: 0.2, y: 0.0, mass: m, velocity: ["-v", 0.0]}
contact:
  law: {type: linear, k: k}
  radius: 0.1
solver: {method: rk4, step: 1.0e-4, end_time: 0.3}
output: {path: contact_collision.nc, every: 10}
