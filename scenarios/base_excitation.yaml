# yaml-language-server: $schema=../schemas/scenario.schema.json
#
# Base excitation: a mass on a spring whose other end, the base, is shaken along the spring
# by a prescribed displacement written as an expression in t (docs/model.md, time functions).
#
# The base moves as x_b(t) = A sin(W t) (its velocity A W cos(W t) and acceleration follow
# from the expression exactly: fydik differentiates it). The mass starts at rest at the
# spring's rest length L; with u = x - L and omega = sqrt(k/m), u'' + omega^2 u = omega^2 x_b,
# u(0) = u'(0) = 0:
#
#     u(t) = A omega^2 / (omega^2 - W^2) * (sin(W t) - (W / omega) sin(omega t))
#
# Here omega = 2 pi rad/s and W = 0.6 omega: the response beats between the drive and the
# free vibration; the amplification A omega^2 / (omega^2 - W^2) = 1.5625 A.
#
# What to look at: x of 'mass' against the formula (RK4 at omega h = 2 pi / 1000 keeps it
# to ~1e-11 m), the base's reaction_x (the force that shakes it), and the energy balance:
# kinetic + elastic = support_work (the base's work on the system).
name: base_excitation
description: a mass on a spring shaken at its base by an expression in t; compare with the closed form
parameters:
  m: 1.0           # mass (kg)
  k: 4 * pi**2     # stiffness (N/m): omega = 2 pi rad/s
  L: 1.0           # rest length (m)
  A: 0.05          # base amplitude (m)
  W: 0.6 * sqrt(k / m)   # drive frequency (rad/s)
points:
  - {id: base, x: 0.0, y: 0.0, mass: m, fixed: [y], prescribed: {x: "A * sin(W * t)"}}
  - {id: mass, x: L, y: 0.0, mass: m, fixed: [y]}
springs:
  - {id: spring, points: [base, mass], function: {type: linear, k: k}, rest_length: L}
solver: {method: rk4, step: 1.0e-3, end_time: 5.0}
output: {path: base_excitation.nc, every: 10}
metrics:
  - {name: peak_response, variable: displacement_x, at: mass, reduce: max_abs}
