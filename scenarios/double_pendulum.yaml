# yaml-language-server: $schema=../schemas/scenario.schema.json
#
# Chaos: a double pendulum released from high up, twice, the second time with the
# lower arm turned by delta = 1e-9 rad.
#
#     fydik run scenarios/double_pendulum.yaml                              # delta = 0
#     fydik run scenarios/double_pendulum.yaml --set parameters.delta=1e-9 -o dp2.nc
#     fydik sweep scenarios/double_pendulum.yaml                            # both cases
#     python scripts/plot_chaos.py                                          # the picture
#
# Two equal bobs (m = 1 kg) on nearly rigid rods of L = 1 m (stiff springs, static
# stretch 1e-5 L, axial frequency ~1400 rad/s), the upper arm at theta1 = 120 deg and
# the lower at theta2 = 150 deg from the downward vertical, released from rest,
# undamped. Its energy is far above what confines the motion to small swings, so the
# motion is chaotic: the separation of the two runs grows exponentially, by about
# e^(lambda t) with a largest Lyapunov exponent lambda of order 1/s (for this energy
# about 1.4/s, fitted over 2-10 s), until it saturates at the size of the pendulum.
# The integration error itself also grows this way, which is why the comparison is
# made between runs with the same step: each run is a trajectory of the same discrete
# map, and their separation measures the map's sensitivity (RK4 at h = 1e-4 keeps the
# energy to ~1e-8 of its swing of 47 J over the 20 s).
#
# What to look at: the distance between the lower bobs of the two runs, on a log
# scale: ~1e-9 m at first, growing by ~10^9 before it saturates near 1 m at ~14 s
# (docs/pictures/chaos.png). Energy: kinetic + elastic - load_work stays constant.
name: double_pendulum
description: chaotic double pendulum; two runs 1e-9 rad apart diverge exponentially
parameters:
  L: 1.0                  # rod lengths (m)
  m: 1.0                  # bob masses (kg)
  g: 9.81                 # gravity (m/s^2)
  theta1: 2 * pi / 3      # upper arm from the downward vertical (rad)
  delta: 0.0              # the perturbation of the lower arm (rad)
  theta2: 5 * pi / 6 + delta   # lower arm (rad)
  k_rod: 2.0e5 * m * g / L     # rod stiffness (N/m)
functions:
  rod: {type: linear, k: k_rod}
points:
  - {id: pivot, x: 0.0, y: 0.0, mass: m, fixed: [x, y]}
  - {id: bob1, x: L * sin(theta1), y: -L * cos(theta1), mass: m}
  - {id: bob2, x: L * sin(theta1) + L * sin(theta2), y: -L * cos(theta1) - L * cos(theta2), mass: m}
springs:
  - {id: upper, points: [pivot, bob1], function: rod}
  - {id: lower, points: [bob1, bob2], function: rod}
gravity: [0.0, -g]
solver: {method: rk4, step: 1.0e-4, end_time: 20.0}
output: {path: double_pendulum.nc, every: 100, variables: [position, velocity, energy]}
sweep:
  cases:
    - {parameters.delta: 0.0}
    - {parameters.delta: 1.0e-9}
