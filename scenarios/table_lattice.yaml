# yaml-language-server: $schema=../schemas/scenario.schema.json
#
# The lattice block of lattice.yaml, with its points, springs and rotational springs read
# from CSV tables (docs/tables.md) instead of written out one per YAML line.
#
# tables/lattice_points.csv: one row per point (id, x, y, mass, vy, fixed); the bottom row
# has `fixed` = "x y", the top row vy = 0.1 m/s (the kick). tables/lattice_springs.csv:
# point1, point2 and the law's name (axis: horizontal and vertical, diagonal: both
# diagonals of every cell). tables/lattice_bending.csv: the three points i, j (centre), k of
# each rotational spring; they all take the item's `function: bending`. Rest lengths and
# rest angles are the initial ones, as the tables leave them out.
#
# Tables carry plain numbers, not expressions: `parameters` and --set reach the YAML only
# (here the laws and the damping), and a table row cannot be addressed by --set.
#
# What to look at:
# - the result is that of lattice.yaml to the last bit: same elements in the same order.
# - energy: kinetic + elastic + damping_dissipation stays equal to the kick,
#   5 * m v0^2 / 2 = 0.025 J, and the vibration decays like exp(-c t).
# - for a structure of 10^6 points the YAML stays this short and `fydik validate` takes
#   seconds (docs/tables.md has the measured times).
name: table_lattice
description: 5 x 4 lattice block from CSV tables, bottom row fixed, top row kicked upward
parameters:
  k_axis: 100.0 # horizontal and vertical springs (N/m)
  k_diag: 50.0  # diagonal springs (N/m)
  kr: 10.0      # rotational springs (N m/rad)
  c: 0.01       # damping (1/s)
functions:
  axis: {type: linear, k: k_axis}
  diagonal: {type: linear, k: k_diag}
  bending: {type: linear, k: kr}
damping: {c: c}
points:
  - {table: tables/lattice_points.csv}
springs:
  - {table: tables/lattice_springs.csv}
rotational_springs:
  - {table: tables/lattice_bending.csv, function: bending}
solver: {method: rk4, step: 1.0e-3, end_time: 20.0}
output: {path: table_lattice.nc, every: 20}
