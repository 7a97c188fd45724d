"""Random lattices: random points in a block, joined by the edges of their Delaunay
triangulation (the method is in the docstring of `RandomLattice`, structures.py).

Ids: points `<name>.<k>`, springs `<name>.s<k>`.
"""

from __future__ import annotations

import math

import numpy as np

from ..structures import RandomLattice
from .built import MAX_POINTS, BuildError, Built
from .lattices import check_nu, corner_selections, lattice_springs, overlap, overlapping, rectangle


def build_random_lattice(gen: RandomLattice, law) -> Built:
    from scipy.spatial import Delaunay  # scipy only for the scenarios that need it (it takes a while to import)

    check_nu(gen, "a random central-force network")
    (x0, y0), (Lx, Ly), r = gen.origin, gen.size, gen.spacing
    estimate = Lx * Ly / (r * r) * 1.2
    if estimate > MAX_POINTS:
        raise BuildError(("spacing",), f"about {estimate:,.0f} points, more than {MAX_POINTS:,}")
    block = rectangle((x0, x0 + Lx), (y0, y0 + Ly))
    notches = _notches_in(gen, block)
    seed_xy = np.array(_boundary_points(gen, block), dtype=float)
    trial = _interior_points(gen, seed_xy)
    xy = np.vstack([seed_xy, trial]) if len(trial) else seed_xy
    tri = Delaunay(xy).simplices
    tri, area = _kept_triangles(gen, xy, tri, notches)
    used = np.unique(tri.ravel())
    index = {int(p): n for n, p in enumerate(used)}
    name = gen.name
    ids = [f"{name}.{n}" for n in range(len(used))]
    E, t, rho = gen.young_modulus, gen.thickness, gen.density
    mass = np.zeros(len(xy))
    np.add.at(mass, tri.ravel(), np.repeat(rho * t * area / 3, 3))
    b = Built()
    for n, p in enumerate(used):
        b.point(ids[n], xy[p, 0], xy[p, 1], mass[p])
    stiffness: dict[tuple[int, int], float] = {}
    for (i, j, k), A in zip(tri, area):
        for p, q in ((i, j), (j, k), (k, i)):
            key = (min(p, q), max(p, q))
            length2 = float(np.sum((xy[p] - xy[q]) ** 2))
            stiffness[key] = stiffness.get(key, 0.0) + E * t * A / length2
    pairs = [(ids[index[p]], ids[index[q]], kk) for (p, q), kk in sorted(stiffness.items())]
    lattice_springs(b, gen, name, pairs, law)
    kept = xy[used]
    tol = 1e-9 * max(1.0, abs(x0) + Lx, abs(y0) + Ly)
    b.selections[name] = list(ids)
    b.selections[f"{name}.bottom"] = [ids[n] for n in range(len(used)) if kept[n, 1] <= y0 + tol]
    b.selections[f"{name}.top"] = [ids[n] for n in range(len(used)) if kept[n, 1] >= y0 + Ly - tol]
    b.selections[f"{name}.left"] = [ids[n] for n in range(len(used)) if kept[n, 0] <= x0 + tol]
    b.selections[f"{name}.right"] = [ids[n] for n in range(len(used)) if kept[n, 0] >= x0 + Lx - tol]
    corner_selections(b, name, kept, ids, block)
    return b


def _notches_in(gen: RandomLattice, block: np.ndarray) -> list[np.ndarray]:
    """The notches as polygons; each notch and hole must reach into the block."""
    (x0, y0), (Lx, Ly) = gen.origin, gen.size
    notches = [rectangle(n.x, n.y) for n in gen.notches]
    for n, shape in enumerate(notches):
        if not overlap(shape, block):
            raise BuildError(
                ("notches", n),
                f"the notch x {gen.notches[n].x[0]:g}..{gen.notches[n].x[1]:g}, "
                f"y {gen.notches[n].y[0]:g}..{gen.notches[n].y[1]:g} lies outside the "
                f"block (x {x0:g}..{x0 + Lx:g}, y {y0:g}..{y0 + Ly:g})",
            )
    for n, hole in enumerate(gen.holes):
        (cx, cy), rad = hole.centre, hole.radius
        if cx + rad <= x0 or cx - rad >= x0 + Lx or cy + rad <= y0 or cy - rad >= y0 + Ly:
            raise BuildError(("holes", n), "the hole lies outside the block")
    return notches


def _in_block(gen: RandomLattice, x: float, y: float) -> bool:
    (x0, y0), (Lx, Ly) = gen.origin, gen.size
    return x0 <= x <= x0 + Lx and y0 <= y <= y0 + Ly


def _removed(gen: RandomLattice, x: float, y: float) -> bool:
    """A boundary point strictly inside a notch, or inside a hole."""
    if any(n.x[0] < x < n.x[1] and n.y[0] < y < n.y[1] for n in gen.notches):
        return True
    return any(math.hypot(x - h.centre[0], y - h.centre[1]) < h.radius * (1 - 1e-9) for h in gen.holes)


def _removed_array(gen: RandomLattice, xy: np.ndarray) -> np.ndarray:
    """Points in a (closed) notch or in a hole."""
    out = np.zeros(len(xy), dtype=bool)
    for notch in gen.notches:
        out |= (xy[:, 0] >= notch.x[0]) & (xy[:, 0] <= notch.x[1]) & (xy[:, 1] >= notch.y[0]) & (xy[:, 1] <= notch.y[1])
    for h in gen.holes:
        out |= np.hypot(xy[:, 0] - h.centre[0], xy[:, 1] - h.centre[1]) < h.radius * (1 - 1e-9)
    return out


def _subdivide(p, q, r) -> list[tuple[float, float]]:
    """Points from p to q (p included, q not) at a spacing of at most r."""
    length = math.hypot(q[0] - p[0], q[1] - p[1])
    n = max(1, math.ceil(length / r - 1e-9))
    return [(p[0] + (q[0] - p[0]) * k / n, p[1] + (q[1] - p[1]) * k / n) for k in range(n)]


def _boundary_points(gen: RandomLattice, block: np.ndarray) -> list[tuple[float, float]]:
    """Points on the block's boundary, on those of wide notches and of holes, at about
    `spacing`: block corners and notch corners first, then the edges."""
    r = gen.spacing
    seeds: list[tuple[float, float]] = []
    corners = [tuple(c) for c in block]
    edges = [(corners[q], corners[(q + 1) % 4]) for q in range(4)]
    wide = [n for n in gen.notches if n.x[1] - n.x[0] >= r and n.y[1] - n.y[0] >= r]
    for notch in wide:
        rect = [tuple(c) for c in rectangle(notch.x, notch.y)]
        corners += [c for c in rect if _in_block(gen, *c)]
        for q in range(4):
            p, s = rect[q], rect[(q + 1) % 4]
            edges.append((p, s))
    candidates = list(corners)
    for p, s in edges:
        candidates += _subdivide(p, s, r)
    for hole in gen.holes:
        n = max(8, math.ceil(2 * math.pi * hole.radius / r))
        candidates += [
            (
                hole.centre[0] + hole.radius * math.cos(2 * math.pi * k / n),
                hole.centre[1] + hole.radius * math.sin(2 * math.pi * k / n),
            )
            for k in range(n)
        ]
    for x, y in candidates:
        if not _in_block(gen, x, y) or _removed(gen, x, y):
            continue
        if all(math.hypot(x - sx, y - sy) >= 0.5 * r for sx, sy in seeds):
            seeds.append((x, y))
    return seeds


def _interior_points(gen: RandomLattice, seed_xy: np.ndarray) -> np.ndarray:
    """The interior points: a Poisson-disk sample (random sequential adsorption of uniform
    candidates) or a jittered triangular grid, kept away from the boundary points."""
    from scipy.spatial import cKDTree

    (x0, y0), (Lx, Ly), r = gen.origin, gen.size, gen.spacing
    rng = np.random.default_rng(gen.seed)
    if gen.method == "poisson_disk":
        count = int(10 * Lx * Ly / (r * r)) + 10
        trial = np.column_stack([x0 + Lx * rng.random(count), y0 + Ly * rng.random(count)])
    else:
        nx, ny = max(1, round(Lx / r)), max(1, round(Ly / (r * math.sqrt(3) / 2)))
        ax, ay = Lx / nx, Ly / ny  # a triangular grid (rows shifted by half a spacing), jittered
        rows = [(x0 + (i + 0.5 * (j % 2)) * ax, y0 + j * ay) for j in range(1, ny) for i in range(nx + 1)]
        trial = np.array(rows, dtype=float).reshape(-1, 2)
        trial += rng.uniform(-gen.jitter / 2, gen.jitter / 2, trial.shape) * np.array([ax, ay])
    trial = trial.reshape(-1, 2)
    keep = (
        ~_removed_array(gen, trial)
        & (trial[:, 0] > x0)
        & (trial[:, 0] < x0 + Lx)
        & (trial[:, 1] > y0)
        & (trial[:, 1] < y0 + Ly)
    )
    trial = trial[keep]
    minimum = r if gen.method == "poisson_disk" else 0.5 * r
    if len(trial):
        alive = np.ones(len(trial), dtype=bool)
        near_seed = cKDTree(seed_xy).query(trial, k=1)[0]
        alive &= near_seed >= minimum
        if gen.method == "poisson_disk":
            tree = cKDTree(trial)
            accepted = []
            for i in range(len(trial)):
                if alive[i]:
                    accepted.append(i)
                    alive[tree.query_ball_point(trial[i], minimum - 1e-12 * minimum)] = False
            trial = trial[accepted]
        else:
            trial = trial[alive]
    return trial


def _kept_triangles(
    gen: RandomLattice, xy: np.ndarray, tri: np.ndarray, notches: list[np.ndarray]
) -> tuple[np.ndarray, np.ndarray]:
    """The triangles (and their areas) that are not degenerate, overlap no notch and have
    their centroid outside every hole."""
    r = gen.spacing
    pa, pb, pc = xy[tri[:, 0]], xy[tri[:, 1]], xy[tri[:, 2]]
    area = 0.5 * np.abs((pb[:, 0] - pa[:, 0]) * (pc[:, 1] - pa[:, 1]) - (pb[:, 1] - pa[:, 1]) * (pc[:, 0] - pa[:, 0]))
    good = area > 1e-9 * r * r
    centroid = (pa + pb + pc) / 3
    for shape in notches:
        good &= ~overlapping(xy[tri], shape)
    for hole in gen.holes:
        good &= np.hypot(centroid[:, 0] - hole.centre[0], centroid[:, 1] - hole.centre[1]) >= hole.radius
    tri, area = tri[good], area[good]
    if not len(tri):
        raise BuildError(("notches",), "the notches and holes remove every triangle")
    return tri, area
