# yaml-language-server: $schema=../schemas/scenario.schema.json
#
# Natural modes and the buckling load of a cantilever column, by `fydik modes`.
#
# A cantilever of length L along x (the beam generator: N links, a clamp that converges at
# second order, the tip carrying half a segment's mass) under an axial compressive dead load
# P at its tip, half of Euler's critical load P_E = pi^2 EI / (4 L^2), applied at t = 0.
#
#   fydik modes scenarios/cantilever_modes.yaml -k 3
#       the natural modes about the initial (straight, unloaded) state: the bending
#       frequencies (beta_n L)^2 sqrt(EI / (mu L^4)) = 3.5160, 22.034 rad/s of Euler-Bernoulli
#       (beta_n L = 1.8751, 4.6941), here 3.5086 and 21.801 (errors -2.1e-3 and -1.06e-2,
#       falling as N^-2), and between them the first axial mode, (pi / 2) sqrt(EA / mu) / L
#       = 49.673 rad/s of the bar, here 49.660 (-2.6e-4);
#   fydik modes scenarios/cantilever_modes.yaml --buckling -k 2
#       the critical load factors of P: 2 (P_cr = 2 P = P_E) and 18 (the second mode, at
#       9 P_E), here 1.99897 and 17.917 (the chain's, -5.1e-4 and -4.6e-3 below them).
#
# The run: the load, applied suddenly, rings the column axially in that first axial mode:
# x of the tip swings between 0 and about -2 P L / EA (twice the static shortening, 2.5 mm) with
# the period 2 pi / 49.66 = 0.1265 s, higher axial modes riding on it. The straight column
# stays straight (a perfect column below its buckling load); the modes are about the
# initial state, before the load has compressed it (the compression would lower the
# bending frequency to about omega_1 sqrt(1 - P / P_cr)).
#
# What to look at: the table `fydik modes` prints, and x of the tip (beam.20) in the run.
name: cantilever_modes
description: cantilever column under half its buckling load; fydik modes gives its frequencies and buckling factors
parameters:
  N: 20                   # links
  L: 1.0                  # length (m)
  EI: 1.0                 # bending stiffness (N m^2)
  EA: 1000.0              # axial stiffness (N)
  mu: 1.0                 # mass per length (kg/m)
  P: 0.5 * pi**2 * EI / (4 * L**2)   # the tip load (N): half of Euler's critical load
  omega_max: sqrt(max(20 * EI / (mu * (L / N)**4), 4 * EA / (mu * (L / N)**2)))   # above the highest frequency (rad/s): bending 1591, axial 1265
generators:
  - {type: beam, name: beam, start: [0, 0], end: [L, 0], segments: N, EA: EA, EI: EI,
     mass_per_length: mu, supports: {start: clamped}}
loads:
  - {point: beam.end, force: [-P, 0.0]}
solver: {method: rk4, step: 2.5 / omega_max, end_time: 1.0}
output: {path: cantilever_modes.nc, every: 2}
