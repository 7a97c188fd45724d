name: contact_collision
description: >
  Two equal discs meet head on (linear contact law, no damping): they touch for
  pi*sqrt(m*/k) with m* = m/2 and leave with their velocities exchanged (docs/contact.md).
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
output: {every: 10}
