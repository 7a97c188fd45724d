# yaml-language-server: $schema=../schemas/scenario.schema.json
#
# A ring inflated by an internal pressure: a follower load (docs/loads.md).
#
# N springs of stiffness k = EA / l0 round a circle of radius R (the ring generator,
# counter-clockwise, so the left of each spring point1 -> point2 is the inside). The
# pressure p acts from the left: on each spring the force p l along its normal,
# half on each point, turning with the spring as the ring grows. It is raised from
# 0 to p over the first seconds and the ring settles (damping c) at the exact
# equilibrium of the inflated N-gon: every spring carries
#
#     T = p R' cos(pi / N),    k (l - l0) = T,    l = 2 R' sin(pi / N)
#
# with R' the deformed circumradius, so R' = k l0 / (2 k sin(pi/N) - p cos(pi/N)):
# here R' = 1.0402 m and T = 2.0095 N (p = 2 N/m, EA = 50 N, N = 12).
#
# What to look at: spring_force at the end (every spring T, to round-off); the
# energies: load_work (the work of the pressure) = elastic energy + what damping
# dissipated. `fydik plot pressure_ring.nc` draws the inflated ring over the circle.
name: pressure_ring
description: a ring of springs inflated by a follower pressure, settling at T = p R' cos(pi/N)
parameters:
  N: 12              # springs round the ring
  R: 1.0             # initial radius (m)
  EA: 50.0           # axial stiffness (N): k = EA / l0
  EI: 0.05           # a little bending stiffness (N m^2): the joints stay at rest as the ring grows evenly
  p: 2.0             # internal pressure per unit thickness (N/m)
generators:
  - {type: ring, name: ring1, centre: [0, 0], radius: R, segments: N, EA: EA, EI: EI, mass_per_length: 0.1}
pressures:
  - {springs: ring1, p: p, time: {type: ramp, duration: 2.0}}
damping: {c: 3.0}
solver: {method: rk4, step: 0.005, end_time: 15}
output: {path: pressure_ring.nc, every: 20}
