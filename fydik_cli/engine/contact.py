"""Contact of the points' discs with each other and with rigid walls (docs/contact.md).

Forces. Two discs i, j of radii r_i, r_j at distance d overlap by δ = r_i + r_j − d > 0;
the normal force on j, along n = (x_j − x_i)/d, is P = F(δ) + c·dδ/dt (on i: −P n), F the
law (linear k δ, Hertz k δ^1.5, or a table of δ), c the damping coefficient (given, or
2ζ·sqrt(m*·k) of a target restitution, m* = m_i m_j/(m_i + m_j)). Friction, with t the
tangent (−n_y, n_x) and v_t = (v_j − v_i)·t the sliding speed, adds −min(μ·max(P, 0),
c_t·|v_t|)·sign(v_t)·t on j (regularised Coulomb: below the limit a contact creeps at
v_t = F_t/c_t). A wall (a point p, a unit outward normal n) pushes a disc out by the same
laws with δ = r − (x − p)·n and m* = m. Damping and friction powers are dissipated.

Neighbour list (Verlet list with a skin, built by a cell list): the pairs of discs nearer
than r_i + r_j + skin that no intact spring or rotational spring joins, and the discs
nearer than r + skin to a wall. `refresh` rebuilds it between steps (never inside a step:
every stage of a step sees one pair set) when some point has moved more than skin/2 since
the last build (no pair can then have closed the skin), or when an element broke (its
points may touch from then on). The build is O(n): the discs are hashed into square cells
of side 2 r_max + skin (a table of a power of two ≥ 2n buckets, so that no grid of the
whole, moving, domain is allocated), each disc's pairs found in its own and the eight
neighbouring cells. The pairs are kept sorted by (i, j), so the forces are summed in an
order that does not depend on when the list was built (a run is bit for bit the same
whatever its rebuilds, resumed runs included).

Scene arrays (all of size 0 without contact: `active` is then one branch):
  contact_radius    (n,) the radius of each point (0: no contact)
  contact_law       the CL_* numbers below
  contact_pairs     (capacity, 2): disc pairs (i, j), then (point, wall) pairs
  contact_counts    the N_* counters below
  contact_reference (2, n): the positions at the last build
  contact_cells     workspace of the build: bucket heads, then per point: next, cell x, cell y
  contact_bonds     per point the elements joining it to others: offsets (n + 1), then
                    (other point, kind, index) triples; kind 0: an element that never
                    breaks, 1: history spring q, 2: history rotational spring q
  walls             (n_walls, W_*): point, unit normal, friction
"""

from __future__ import annotations

import math

from numba import njit

from .codes import CONTACTS_FULL, OK, TABLE
from .history import BROKEN
from .jit import internal
from .laws import law_energy, law_value

# contact_law
# (CL_OVERLAP: the expected overlap of the stable-step estimate, fydik_cli/stability.py)
CL_KIND, CL_K, CL_TABLE, CL_DAMPING, CL_ZETA2K, CL_MU, CL_VISCOSITY, CL_SKIN, CL_CELL, CL_BUCKETS, CL_OVERLAP = range(
    11
)
N_LAW = 11
K_LINEAR, K_HERTZ, K_TABLE = 0, 1, 2
# contact_counts: disc pairs, wall pairs, live history elements at the build, built?, builds
N_PAIRS, N_WALL_PAIRS, N_LIVE, N_BUILT, N_BUILDS = range(5)
N_COUNTS = 5
# walls
W_X, W_Y, W_NX, W_NY, W_MU, W_VISCOSITY = range(6)
N_WALL = 6
BOND_NEVER_BREAKS, BOND_SPRING, BOND_ROTATIONAL = 0, 1, 2
CELL_LIMIT = 1.0e15
"""Cell coordinates are clamped to ±this (a point flying off to 1e300 m stays an integer)."""


@njit(cache=True, error_model="numpy", inline="always")
def normal_force(law, pool, delta):
    """F(δ) of the law, δ > 0."""
    kind = law[CL_KIND]
    if kind == K_LINEAR:
        return law[CL_K] * delta
    if kind == K_HERTZ:
        return law[CL_K] * delta * math.sqrt(delta)
    return law_value(TABLE, pool, int(law[CL_TABLE]), delta)


@njit(cache=True, error_model="numpy", inline="always")
def normal_energy(law, pool, delta):
    """∫₀^δ F: the elastic energy of an overlap δ > 0."""
    kind = law[CL_KIND]
    if kind == K_LINEAR:
        return 0.5 * law[CL_K] * delta * delta
    if kind == K_HERTZ:
        return 0.4 * law[CL_K] * delta * delta * math.sqrt(delta)
    return law_energy(TABLE, pool, int(law[CL_TABLE]), delta)


@njit(cache=True, error_model="numpy", inline="always")
def damping_coefficient(law, reduced_mass):
    """c of a pair: the given coefficient, or 2ζ·sqrt(k)·sqrt(m*) of a restitution."""
    return law[CL_DAMPING] + law[CL_ZETA2K] * math.sqrt(reduced_mass)


@njit(cache=True, error_model="numpy", inline="always")
def friction(normal, slip, mu, viscosity):
    """The friction force along t (against the slip speed) and its (non-negative) power."""
    if viscosity <= 0.0:
        return 0.0, 0.0
    f = min(mu * max(normal, 0.0), viscosity * abs(slip))
    if slip > 0.0:
        f = -f
    return f, -f * slip


@internal
def add_contact_forces(sc, state, fx, fy):
    """Add the contact forces of the listed pairs (those that overlap); returns the power
    dissipated by their damping and friction. A function of its own, not inlined: compiled
    once, not into each of the right-hand sides that call it (cold start)."""
    n = sc.mass.size
    x, y, vx, vy = state[0:n], state[n : 2 * n], state[2 * n : 3 * n], state[3 * n : 4 * n]
    law, pool, radius, mass, pairs = sc.contact_law, sc.law_pool, sc.contact_radius, sc.mass, sc.contact_pairs
    mu, viscosity = law[CL_MU], law[CL_VISCOSITY]
    n_pairs = sc.contact_counts[N_PAIRS]
    dissipation = 0.0
    for q in range(n_pairs):
        i, j = pairs[q, 0], pairs[q, 1]
        dx, dy = x[j] - x[i], y[j] - y[i]
        reach = radius[i] + radius[j]
        d2 = dx * dx + dy * dy
        if not d2 < reach * reach or d2 == 0.0:  # apart (or on top of each other: no direction)
            continue
        d = math.sqrt(d2)
        nx, ny = dx / d, dy / d
        ux, uy = vx[j] - vx[i], vy[j] - vy[i]
        rate = -(ux * nx + uy * ny)
        c = damping_coefficient(law, mass[i] * mass[j] / (mass[i] + mass[j]))
        p = normal_force(law, pool, reach - d) + c * rate
        ft, power = friction(p, uy * nx - ux * ny, mu, viscosity)
        gx, gy = p * nx - ft * ny, p * ny + ft * nx
        fx[j] += gx
        fy[j] += gy
        fx[i] -= gx
        fy[i] -= gy
        dissipation += c * rate * rate + power
    walls = sc.walls
    for q in range(n_pairs, n_pairs + sc.contact_counts[N_WALL_PAIRS]):
        i, w = pairs[q, 0], pairs[q, 1]
        nx, ny = walls[w, W_NX], walls[w, W_NY]
        delta = radius[i] - ((x[i] - walls[w, W_X]) * nx + (y[i] - walls[w, W_Y]) * ny)
        if not delta > 0.0:
            continue
        u, v = vx[i], vy[i]
        rate = -(u * nx + v * ny)
        c = damping_coefficient(law, mass[i])
        p = normal_force(law, pool, delta) + c * rate
        ft, power = friction(p, v * nx - u * ny, walls[w, W_MU], walls[w, W_VISCOSITY])
        fx[i] += p * nx - ft * ny
        fy[i] += p * ny + ft * nx
        dissipation += c * rate * rate + power
    return dissipation


@internal
def contact_measure(sc, state):
    """(contacts that overlap, their elastic energy) in a state."""
    n = sc.mass.size
    x, y = state[0:n], state[n : 2 * n]
    law, pool, radius, pairs, walls = sc.contact_law, sc.law_pool, sc.contact_radius, sc.contact_pairs, sc.walls
    n_pairs = sc.contact_counts[N_PAIRS]
    count = 0
    energy = 0.0
    for q in range(n_pairs):
        i, j = pairs[q, 0], pairs[q, 1]
        delta = radius[i] + radius[j] - math.hypot(x[j] - x[i], y[j] - y[i])
        if delta > 0.0:
            count += 1
            energy += normal_energy(law, pool, delta)
    for q in range(n_pairs, n_pairs + sc.contact_counts[N_WALL_PAIRS]):
        i, w = pairs[q, 0], pairs[q, 1]
        delta = radius[i] - ((x[i] - walls[w, W_X]) * walls[w, W_NX] + (y[i] - walls[w, W_Y]) * walls[w, W_NY])
        if delta > 0.0:
            count += 1
            energy += normal_energy(law, pool, delta)
    return count, energy


@njit(cache=True, error_model="numpy", inline="always")
def cell_of(coordinate, inverse_cell):
    v = math.floor(coordinate * inverse_cell)
    return int(min(CELL_LIMIT, max(-CELL_LIMIT, v)))


@njit(cache=True, error_model="numpy", inline="always")
def bucket(cx, cy, mask):
    return ((cx * 73856093) ^ (cy * 19349663)) & mask


@njit(cache=True, error_model="numpy", inline="always")
def joined(sc, i, j):
    """Whether an intact spring or rotational spring joins points i and j."""
    bonds = sc.contact_bonds
    base = sc.mass.size + 1
    for e in range(bonds[i], bonds[i + 1]):
        at = base + 3 * e
        if bonds[at] != j:
            continue
        kind, q = bonds[at + 1], bonds[at + 2]
        if kind == BOND_NEVER_BREAKS:
            return True
        if kind == BOND_SPRING and sc.spring_history[q, 0, BROKEN] == 0.0:
            return True
        if kind == BOND_ROTATIONAL and sc.rot_history[q, 0, BROKEN] == 0.0:
            return True
    return False


@internal
def build(sc, x, y):
    """The neighbour list of positions x, y (see the module docstring); returns OK or
    CONTACTS_FULL when more pairs are in reach than contact_pairs holds."""
    radius, law, pairs, walls = sc.contact_radius, sc.contact_law, sc.contact_pairs, sc.walls
    n = radius.size
    skin = law[CL_SKIN]
    inverse_cell = 1.0 / law[CL_CELL]
    size = int(law[CL_BUCKETS])
    mask = size - 1
    cells = sc.contact_cells
    for b in range(size):
        cells[b] = -1
    nxt, cxs, cys = size, size + n, size + 2 * n  # offsets of the per-point columns
    for i in range(n):
        if radius[i] > 0.0:
            cx, cy = cell_of(x[i], inverse_cell), cell_of(y[i], inverse_cell)
            cells[cxs + i], cells[cys + i] = cx, cy
            b = bucket(cx, cy, mask)
            cells[nxt + i] = cells[b]
            cells[b] = i  # each chain runs from the highest index down
    capacity = pairs.shape[0]
    count = 0
    for i in range(n):
        if radius[i] <= 0.0:
            continue
        first = count
        for ox in range(-1, 2):
            for oy in range(-1, 2):
                tx, ty = cells[cxs + i] + ox, cells[cys + i] + oy
                j = cells[bucket(tx, ty, mask)]
                while j > i:  # j < i: that pair is i's partner's, listed there
                    if cells[cxs + j] == tx and cells[cys + j] == ty:  # (not a hash collision)
                        reach = radius[i] + radius[j] + skin
                        dx, dy = x[j] - x[i], y[j] - y[i]
                        if dx * dx + dy * dy < reach * reach and not joined(sc, i, j):
                            if count >= capacity:
                                return CONTACTS_FULL
                            k = count
                            while k > first and pairs[k - 1, 1] > j:  # sorted by j within i
                                pairs[k, 1] = pairs[k - 1, 1]
                                k -= 1
                            pairs[count, 0] = i
                            pairs[k, 1] = j
                            count += 1
                    j = cells[nxt + j]
    sc.contact_counts[N_PAIRS] = count
    for i in range(n):
        if radius[i] <= 0.0:
            continue
        for w in range(walls.shape[0]):
            gap = (x[i] - walls[w, W_X]) * walls[w, W_NX] + (y[i] - walls[w, W_Y]) * walls[w, W_NY]
            if gap < radius[i] + skin:
                if count >= capacity:
                    return CONTACTS_FULL
                pairs[count, 0] = i
                pairs[count, 1] = w
                count += 1
    sc.contact_counts[N_WALL_PAIRS] = count - sc.contact_counts[N_PAIRS]
    return OK


@internal
def refresh(sc, state):
    """Between steps: rebuild the neighbour list if a point has moved more than skin/2
    since the last build, or an element broke (or it was never built). Returns OK or
    CONTACTS_FULL."""
    n = sc.mass.size
    x, y = state[0:n], state[n : 2 * n]
    counts, reference = sc.contact_counts, sc.contact_reference
    live = sc.hist_counts[0] + sc.hist_counts[1]
    stale = counts[N_BUILT] == 0 or live != counts[N_LIVE]
    if not stale:
        limit = 0.25 * sc.contact_law[CL_SKIN] * sc.contact_law[CL_SKIN]
        moved = 0.0
        for i in range(n):
            dx, dy = x[i] - reference[0, i], y[i] - reference[1, i]
            moved = max(moved, dx * dx + dy * dy)
        stale = not moved <= limit
    if not stale:
        return OK
    counts[N_BUILDS] += 1
    if build(sc, x, y) != OK:
        counts[N_BUILT] = 0  # a partial list: the next refresh tries again (and stops the run)
        return CONTACTS_FULL
    for i in range(n):
        reference[0, i] = x[i]
        reference[1, i] = y[i]
    counts[N_LIVE] = live
    counts[N_BUILT] = 1
    return OK
