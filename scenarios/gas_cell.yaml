# yaml-language-server: $schema=../schemas/scenario.schema.json
#
# A gas cell squeezed by a piston: p A^gamma = const (docs/loads.md).
#
# A rectangle of four springs (w = 2 m wide, h = 1 m high) encloses a gas of initial
# pressure p0 (per unit thickness, N/m) and exponent gamma = 1.4 (adiabatic air). The
# bottom is held; the top edge, the piston, is pushed down by a prescribed motion
# u(t) = -s (1 - cos(pi t)) / 2, from rest to rest, to half the height at t = 1 s.
# The enclosed area (the volume per unit thickness) is A = w (h + u), and the gas
# pressure follows it: p = p0 (A0 / A)^gamma, 2^1.4 p0 = 2.64 N/m at the end. The
# gas pushes on each point with p dA/dx; on the piston that is p w upwards in all.
#
# What to look at: reaction_y of the piston's points t0 and t1: their sum is
# m (a0 + a1) - (p w - T_left - T_right) (the side springs' tensions T pull the piston
# down); load_work is the work of the gas, -p0 A0^gamma (A^(1-gamma) - A0^(1-gamma)) /
# (gamma - 1), and support_work the piston's: their sum is the elastic and kinetic
# energy (the balance closes).
name: gas_cell
description: a gas cell compressed by a prescribed piston, p A^gamma = const
parameters:
  w: 2.0             # width (m)
  h: 1.0             # initial height (m)
  p0: 1.0            # initial pressure per unit thickness (N/m)
  gamma: 1.4         # adiabatic exponent
  stroke: 0.5        # piston travel (m)
functions:
  wall: {type: linear, k: 1.0}
points:
  - {id: b0, x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {id: b1, x: w, y: 0, mass: 1, fixed: [x, y]}
  - {id: t1, x: w, y: h, mass: 1, fixed: [x], prescribed: {y: "-stroke * (1 - cos(pi * t)) / 2"}}
  - {id: t0, x: 0, y: h, mass: 1, fixed: [x], prescribed: {y: "-stroke * (1 - cos(pi * t)) / 2"}}
springs:
  - {id: bottom, points: [b0, b1], function: wall}
  - {id: right, points: [b1, t1], function: wall}
  - {id: top, points: [t1, t0], function: wall}
  - {id: left, points: [t0, b0], function: wall}
gas:
  - {springs: [bottom, right, top, left], p0: p0, gamma: gamma}
solver: {method: rk4, step: 0.005, end_time: 1.0}
output: {path: gas_cell.nc, every: 4}
