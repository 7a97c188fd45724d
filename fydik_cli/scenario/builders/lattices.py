"""Lattices: regular blocks of springs standing for an isotropic plane-stress material,
and the geometry they share with random lattices (random_lattice.py): notches, holes,
the limit fields of the springs' law and their scatter.

Ids: points `<name>.<i>.<j>` (column i, row j), springs `<name>.s<k>`. The lattice
constants are derived in the docstring of `Lattice` (structures.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from pydantic import TypeAdapter, ValidationError

from ..laws import Law
from ..structures import MAX_COUNT, Lattice, StrengthScatter
from .built import MAX_POINTS, BuildError, Built, linear

LIMIT_FIELDS = (
    "tension_limit",
    "compression_limit",
    "limit",
    "strength",
    "tension_strength",
    "compression_strength",
    "yield_force",
)
"""Fields of a spring law that `strength_scatter` multiplies (those the law has)."""
STIFFNESS_FIELD = "k"
"""The field of a lattice's `function` that the lattice sets from young_modulus."""
ISOTROPIC_NU = 1.0 / 3.0
NU_TOLERANCE = 0.005
"""poisson_ratio is accepted within this of 1/3 (0.33 and 0.333 mean 1/3)."""
LAW = TypeAdapter(Law)


def check_nu(gen, lattice: str) -> None:
    if gen.poisson_ratio is not None and abs(gen.poisson_ratio - ISOTROPIC_NU) > NU_TOLERANCE:
        raise BuildError(
            ("poisson_ratio",),
            f"{gen.poisson_ratio:g} is not possible: {lattice} is isotropic only "
            "with poisson_ratio = 1/3 (plane stress; central-force springs obey the "
            "Cauchy relation C12 = C66); give 1/3 or leave poisson_ratio out",
        )


def overlap(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether the open interiors of two convex polygons intersect (a polygon of zero area,
    a slit, counts by its relative interior): no separating axis, touching separates."""
    axes = [np.array([1.0, 0.0]), np.array([0.0, 1.0])]
    for poly in (a, b):
        edges = np.roll(poly, -1, axis=0) - poly
        for ex, ey in edges:
            if ex or ey:
                axes.append(np.array([-ey, ex]))
    with np.errstate(over="ignore", invalid="ignore"):  # absurd coordinates (1e308) overflow: no crash
        for axis in axes:
            pa, pb = a @ axis, b @ axis
            scale = 1e-12 * max(1.0, float(np.abs(pa).max()), float(np.abs(pb).max()))
            if pa.max() <= pb.min() + scale or pb.max() <= pa.min() + scale:
                return False
    return True


def rectangle(x: tuple, y: tuple) -> np.ndarray:
    return np.array([[x[0], y[0]], [x[1], y[0]], [x[1], y[1]], [x[0], y[1]]], dtype=float)


def overlapping(polygons: np.ndarray, shape: np.ndarray) -> np.ndarray:
    """Which of the polygons (an array n × corners × 2) overlap the convex `shape`: a
    bounding-box test for all, the separating-axis test for those that pass it."""
    lo, hi = shape.min(axis=0), shape.max(axis=0)
    near = np.flatnonzero(
        (polygons[:, :, 0].max(axis=1) > lo[0])
        & (polygons[:, :, 0].min(axis=1) < hi[0])
        & (polygons[:, :, 1].max(axis=1) > lo[1])
        & (polygons[:, :, 1].min(axis=1) < hi[1])
    )
    hit = np.zeros(len(polygons), dtype=bool)
    hit[near] = [overlap(polygons[c], shape) for c in near]
    return hit


def remove_cells(gen, cells: list[tuple], corners: dict, block: np.ndarray) -> np.ndarray:
    """Active flag of each cell after the notches and holes; checks each removes something."""
    active = np.ones(len(cells), dtype=bool)
    polygons = np.array([[corners[c] for c in cell] for cell in cells], dtype=float)
    for n, notch in enumerate(gen.notches):
        shape = rectangle(notch.x, notch.y)
        if not overlap(shape, block):
            raise BuildError(
                ("notches", n),
                f"the notch x {notch.x[0]:g}..{notch.x[1]:g}, y {notch.y[0]:g}.."
                f"{notch.y[1]:g} lies outside the block (x {block[0, 0]:g}.."
                f"{block[1, 0]:g}, y {block[0, 1]:g}..{block[2, 1]:g})",
            )
        hit = overlapping(polygons, shape)
        if not hit.any():
            raise BuildError(
                ("notches", n),
                "the notch removes no cell (it lies on the lines between cells): "
                "widen it or move it off the grid lines",
            )
        active &= ~hit
    centroids = polygons.mean(axis=1)
    for n, hole in enumerate(gen.holes):
        (cx, cy), r = hole.centre, hole.radius
        inside = np.hypot(centroids[:, 0] - cx, centroids[:, 1] - cy) < r
        if not inside.any():
            far = cx + r < block[0, 0] or cx - r > block[1, 0] or cy + r < block[0, 1] or cy - r > block[2, 1]
            raise BuildError(
                ("holes", n),
                "the hole lies outside the block"
                if far
                else "the hole removes no cell (no cell centroid lies inside it): enlarge it",
            )
        active &= ~inside
    if not active.any():
        raise BuildError(("notches",), "the notches and holes remove every cell")
    return active


def _check_cells(count: float) -> None:
    """A spacing so small that the block would have more cells along a side than allowed
    (or infinitely many: a spacing of 5e-324) is an error before anything is rounded."""
    if not count <= MAX_COUNT:
        shown = f"{count:.3g}" if math.isfinite(count) else "infinitely many"
        raise BuildError(("spacing",), f"{shown} cells along a side: at most {MAX_COUNT:,}")


def _lattice_grid(gen: Lattice) -> tuple[float, int, int]:
    (Lx, Ly) = gen.size
    if gen.pattern == "square":
        if gen.spacing is not None:
            a = gen.spacing
            counts = []
            for axis, L in (("x", Lx), ("y", Ly)):
                c = L / a
                _check_cells(c)
                if abs(c - round(c)) > 1e-6 * max(1.0, c) or round(c) < 1:
                    raise BuildError(
                        ("spacing",),
                        f"size {L:g} along {axis} is {c:g} cells of {a:g}, not a whole "
                        "number: adjust size or spacing, or give cells: [nx, ny]",
                    )
                counts.append(int(round(c)))
            if max(counts) > MAX_COUNT:
                raise BuildError(
                    ("spacing",), f"{counts[0]:,} x {counts[1]:,} cells: at most {MAX_COUNT:,} along a side"
                )
            return a, counts[0], counts[1]
        nx, ny = gen.cells
        a, ay = Lx / nx, Ly / ny
        if abs(a - ay) > 1e-9 * a:
            raise BuildError(
                ("cells",),
                f"cells of {a:g} x {ay:g}: a square lattice needs square cells "
                "(size[0] / cells[0] = size[1] / cells[1]); rectangular cells are anisotropic",
            )
        return a, nx, ny
    if gen.spacing is not None:
        a = gen.spacing
        c = Lx / a
        _check_cells(c)
        _check_cells(Ly / (a * math.sqrt(3) / 2))
        if abs(c - round(c)) > 1e-6 * max(1.0, c) or round(c) < 1:
            raise BuildError(
                ("spacing",),
                f"size {Lx:g} along x is {c:g} triangles of side {a:g}, not a whole "
                "number: adjust size[0] or spacing, or give cells: [nx, ny]",
            )
        nx = int(round(c))
        ny = max(1, int(round(Ly / (a * math.sqrt(3) / 2))))
    else:
        nx, ny = gen.cells
        a = Lx / nx
    if nx > MAX_COUNT or ny > MAX_COUNT:
        raise BuildError(
            ("spacing",) if gen.spacing is not None else ("cells",),
            f"{nx:,} x {ny:,} cells: at most {MAX_COUNT:,} along a side",
        )
    if nx < 2 and ny > 1:
        raise BuildError(
            ("spacing",) if gen.spacing is not None else ("cells",),
            "a triangular lattice of more than one row needs at least 2 triangles along x",
        )
    return a, nx, ny


def build_lattice(gen: Lattice, law) -> Built:
    check_nu(gen, f"a {gen.pattern} central-force lattice")
    a, nx, ny = _lattice_grid(gen)
    if (nx + 1) * (ny + 1) > MAX_POINTS:
        raise BuildError(("size",), f"about {(nx + 1) * (ny + 1):,} points, more than {MAX_POINTS:,}")
    x0, y0 = gen.origin
    cells = (_square_cells if gen.pattern == "square" else _triangular_cells)(gen, a, nx, ny)
    block = rectangle((x0, x0 + nx * a), (y0, y0 + cells.height))
    active = remove_cells(gen, cells.cells, cells.corners, block)
    stiffness, mass = _lumped(cells, active, gen.density * gen.thickness)
    b = Built()
    name = gen.name
    corners = cells.corners
    pid = {c: f"{name}.{c[0]}.{c[1]}" for c in corners}
    kept = sorted(mass, key=lambda c: (c[1], c[0]))
    for c in kept:
        b.point(pid[c], *corners[c], mass[c])
    pairs = [(pid[p], pid[q], kk) for p, q, kk in stiffness.values()]
    lattice_springs(b, gen, name, pairs, law)
    rows = {}
    for c in kept:
        rows.setdefault(c[1], []).append(c)
    xs = [corners[c][0] for c in kept]
    tol = 1e-9 * max(1.0, abs(a) * (nx + 1))
    b.selections[name] = [pid[c] for c in kept]
    b.selections[f"{name}.bottom"] = [pid[c] for c in rows.get(0, [])]
    b.selections[f"{name}.top"] = [pid[c] for c in rows.get(ny, [])]
    left_edge = x0 + (0.5 * a if gen.pattern == "triangular" else 0.0)
    right_edge = x0 + nx * a - (0.5 * a if gen.pattern == "triangular" else 0.0)
    b.selections[f"{name}.left"] = [pid[c] for c, x in zip(kept, xs) if x <= left_edge + tol]
    b.selections[f"{name}.right"] = [pid[c] for c, x in zip(kept, xs) if x >= right_edge - tol]
    corner_selections(b, name, [corners[c] for c in kept], [pid[c] for c in kept], block)
    return b


@dataclass
class _Cells:
    """A lattice's grid: corner positions, cells (tuples of corners) and each cell's share of
    the springs on its edges (corner, corner, k)."""

    corners: dict[tuple[int, int], tuple[float, float]] = field(default_factory=dict)
    cells: list[tuple] = field(default_factory=list)
    edges: list[list[tuple]] = field(default_factory=list)
    height: float = 0.0


def _square_cells(gen: Lattice, a: float, nx: int, ny: int) -> _Cells:
    """Square cells with both diagonals: k_s / 2 per side, k_d per diagonal."""
    x0, y0 = gen.origin
    E, t = gen.young_modulus, gen.thickness
    k_side, k_diag = 3 * E * t / 4, 3 * E * t / 8
    grid = _Cells(height=ny * a)
    for j in range(ny + 1):
        for i in range(nx + 1):
            grid.corners[(i, j)] = (x0 + i * a, y0 + j * a)
    for j in range(ny):
        for i in range(nx):
            c = ((i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1))
            grid.cells.append(c)
            grid.edges.append(
                [
                    (c[0], c[1], k_side / 2),
                    (c[3], c[2], k_side / 2),
                    (c[0], c[3], k_side / 2),
                    (c[1], c[2], k_side / 2),
                    (c[0], c[2], k_diag),
                    (c[1], c[3], k_diag),
                ]
            )
    return grid


def _triangular_cells(gen: Lattice, a: float, nx: int, ny: int) -> _Cells:
    """Equilateral triangles in rows a√3/2 apart: k / 2 per side."""
    x0, y0 = gen.origin
    k = math.sqrt(3) * gen.young_modulus * gen.thickness / 2
    h = a * math.sqrt(3) / 2
    grid = _Cells(height=ny * h)
    corners = grid.corners
    for j in range(ny + 1):
        odd = j % 2
        for i in range(nx + 1 - odd):
            corners[(i, j)] = (x0 + (i + 0.5 * odd) * a, y0 + j * h)
    for j in range(ny):
        if j % 2 == 0:  # even row j (nx + 1 points) below odd row j + 1 (nx points)
            tris = [((i, j), (i + 1, j), (i, j + 1)) for i in range(nx)]
            tris += [((i, j + 1), (i + 1, j + 1), (i + 1, j)) for i in range(nx - 1)]
        else:  # odd row j below even row j + 1
            tris = [((i, j), (i + 1, j), (i + 1, j + 1)) for i in range(nx - 1)]
            tris += [((i, j + 1), (i + 1, j + 1), (i, j)) for i in range(nx)]
        tris.sort(key=lambda tri: sum(corners[c][0] for c in tri))
        for tri in tris:
            grid.cells.append(tri)
            grid.edges.append([(tri[0], tri[1], k / 2), (tri[1], tri[2], k / 2), (tri[2], tri[0], k / 2)])
    return grid


def _lumped(grid: _Cells, active: np.ndarray, mass_per_area: float) -> tuple[dict[frozenset, list], dict]:
    """The springs (summed over the cells that share an edge) and the corner masses (an
    equal share of each active cell's mass) of the active cells."""
    stiffness: dict[frozenset, list] = {}
    mass: dict[tuple, float] = {}
    for cell, edges, on in zip(grid.cells, grid.edges, active):
        if not on:
            continue
        poly = np.array([grid.corners[c] for c in cell])
        area = 0.5 * abs(
            float(np.dot(poly[:, 0], np.roll(poly[:, 1], -1)) - np.dot(poly[:, 1], np.roll(poly[:, 0], -1)))
        )
        for c in cell:
            mass[c] = mass.get(c, 0.0) + mass_per_area * area / len(cell)
        for p, q, kk in edges:
            key = frozenset((p, q))
            if key in stiffness:
                stiffness[key][2] += kk
            else:
                stiffness[key] = [p, q, kk]
    return stiffness, mass


def corner_selections(b: Built, name: str, xy, ids, block: np.ndarray) -> None:
    if not ids:
        return
    xy = np.asarray(xy, dtype=float)
    for label, corner in (
        ("bottom_left", block[0]),
        ("bottom_right", block[1]),
        ("top_right", block[2]),
        ("top_left", block[3]),
    ):
        d = np.hypot(xy[:, 0] - corner[0], xy[:, 1] - corner[1])
        b.selections[f"{name}.{label}"] = [ids[int(np.argmin(d))]]


def lattice_springs(b: Built, gen, name: str, pairs: list[tuple[str, str, float]], law) -> None:
    """Springs of a lattice: linear k, or the given law with its k set per spring and its
    limit fields scaled by the strength scatter."""
    factors = _scatter(gen.strength_scatter, len(pairs)) if gen.strength_scatter is not None else None
    base = law.model_dump(exclude_none=True) if law is not None else None
    if factors is not None:
        template = base if base is not None else {"type": "linear"}
        present = [f for f in LIMIT_FIELDS if template.get(f) is not None]
        if not present:
            raise BuildError(
                ("strength_scatter",),
                f"the springs' law ('{template['type']}') has no limit field to "
                f"scatter ({', '.join(LIMIT_FIELDS)}): give a function such as "
                "brittle, softening or plastic",
            )
    checked: set[float] = set()
    for s, (p, q, k) in enumerate(pairs):
        if base is None:
            spring_law = linear(k)
        else:
            spring_law = dict(base)
            spring_law[STIFFNESS_FIELD] = float(k)
            if k not in checked:
                checked.add(k)
                try:
                    LAW.validate_python(spring_law)
                except ValidationError as exc:
                    msg = exc.errors(include_url=False)[0]["msg"].removeprefix("Value error, ")
                    raise BuildError(
                        ("function",), f"with the stiffness k = {k:.6g} of spring '{name}.s{s}': {msg}"
                    ) from None
            if factors is not None:
                f = float(factors[s])
                for key in LIMIT_FIELDS:
                    if spring_law.get(key) is not None:
                        spring_law[key] = spring_law[key] * f
                if spring_law.get("type") == "softening" and "fracture_energy" in spring_law:
                    spring_law["fracture_energy"] = spring_law["fracture_energy"] * f * f
        b.spring(f"{name}.s{s}", p, q, spring_law)


def _scatter(scatter: StrengthScatter, n: int) -> np.ndarray:
    rng = np.random.default_rng(scatter.seed)
    if scatter.distribution == "weibull":
        m = scatter.modulus
        return rng.weibull(m, n) / math.gamma(1 + 1 / m)
    if scatter.distribution == "uniform":
        w = math.sqrt(3) * scatter.cov
        return rng.uniform(1 - w, 1 + w, n)
    factors = 1 + scatter.cov * rng.standard_normal(n)
    for _ in range(1000):
        bad = factors <= 0
        if not bad.any():
            break
        factors[bad] = 1 + scatter.cov * rng.standard_normal(int(bad.sum()))
    return np.maximum(factors, 1e-12)


def main_stiffness(gen) -> float:
    """k of the interior springs of a lattice (the equilateral triangle's for a random one)."""
    E, t = gen.young_modulus, gen.thickness
    if isinstance(gen, Lattice) and gen.pattern == "square":
        return 3 * E * t / 4
    return math.sqrt(3) * E * t / 2
