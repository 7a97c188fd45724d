"""Chains: beam, polyline and arc (open chains of segments) and ring (a closed one).

Ids: points `<name>.<k>`, springs `<name>.s<k>` (point k to k+1), rotational springs
`<name>.r<k>` (at point k); a clamped end adds the ghost point `<name>.start.clamp` (or
`.end.clamp`), its spring `<...>.clamp.s` and its joint `<...>.clamp.r0`. The formulas are
in the docstrings of the models (structures.py).
"""

from __future__ import annotations

import math

from ..structures import MAX_COUNT, SUPPORT_FIXES, Arc, Beam, Polyline, Ring
from .built import BuildError, Built, linear, series, straight


def chain(b: Built, name: str, coords: list[tuple[float, float]], lengths: list[float], gen, supports) -> list[str]:
    """Points, springs and joints of an open chain through `coords` (segment lengths given:
    the nominal ones, so that a straight beam is exact to the last bit)."""
    n = len(coords) - 1
    EA, EI, mu = gen.EA, gen.EI, gen.mass_per_length
    ids = [f"{name}.{k}" for k in range(n + 1)]
    masses = [
        mu * ((lengths[k - 1] if k > 0 else 0.0) + (lengths[k] if k < n else 0.0)) / 2 + gen.point_mass
        for k in range(n + 1)
    ]
    kinds = (supports.start, supports.end)
    if "clamped" in kinds and EI == 0:
        raise BuildError(("supports",), "a clamped end needs EI > 0 (it holds the rotation through a joint)")
    ghost_start = ghost_end = None
    if kinds[0] == "clamped":
        (x0, y0), (x1, y1) = coords[0], coords[1]
        ghost_start = b.point(f"{name}.start.clamp", x0 - (x1 - x0), y0 - (y1 - y0), masses[0], ["x", "y"])
    for k in range(n + 1):
        b.point(ids[k], *coords[k], masses[k])
    if kinds[1] == "clamped":
        (x0, y0), (x1, y1) = coords[-2], coords[-1]
        ghost_end = b.point(f"{name}.end.clamp", x1 + (x1 - x0), y1 + (y1 - y0), masses[-1], ["x", "y"])
    springs = []
    if ghost_start is not None:
        b.spring(f"{name}.start.clamp.s", ghost_start, ids[0], linear(EA / lengths[0]))
    for k in range(n):
        springs.append(b.spring(f"{name}.s{k}", ids[k], ids[k + 1], linear(EA / lengths[k])))
    if ghost_end is not None:
        b.spring(f"{name}.end.clamp.s", ids[-1], ghost_end, linear(EA / lengths[-1]))
    if EI > 0:
        if ghost_start is not None:
            b.rotational_spring(f"{name}.start.clamp.r0", f"{name}.start.clamp.s", springs[0], 2 * EI / lengths[0])
        for k in range(1, n):
            l1, l2 = lengths[k - 1], lengths[k]
            kr = EI / l1 if l1 == l2 else series(2 * EI / l1, 2 * EI / l2)
            b.rotational_spring(f"{name}.r{k}", springs[k - 1], springs[k], kr)
        if ghost_end is not None:
            b.rotational_spring(f"{name}.end.clamp.r0", springs[-1], f"{name}.end.clamp.s", 2 * EI / lengths[-1])
    for _where, kind, pid in (("start", kinds[0], ids[0]), ("end", kinds[1], ids[-1])):
        b.fix(pid, SUPPORT_FIXES[kind])
    b.ghosts.update(g for g in (ghost_start, ghost_end) if g is not None)
    b.selections[name] = list(ids)
    b.selections[f"{name}.start"] = [ids[0]]
    b.selections[f"{name}.end"] = [ids[-1]]
    b.lines[name] = [(ids[k], ids[k + 1], lengths[k]) for k in range(n)]
    return ids


def build_beam(gen: Beam) -> Built:
    if gen.start == gen.end:
        raise BuildError(("end",), "start and end coincide: a beam needs a length")
    coords, l = straight(gen.start, gen.end, gen.segments)
    b = Built()
    chain(b, gen.name, coords, [l] * gen.segments, gen, gen.supports)
    return b


def build_polyline(gen: Polyline) -> Built:
    parts = len(gen.vertices) - 1
    counts = gen.segments if isinstance(gen.segments, list) else [gen.segments] * parts
    if len(counts) != parts:
        raise BuildError(
            ("segments",), f"{len(counts)} counts for {parts} straight parts: give one count, or one per part"
        )
    coords, lengths, vertex_index = [tuple(gen.vertices[0])], [], [0]
    for i in range(parts):
        a, c = gen.vertices[i], gen.vertices[i + 1]
        if a == c:
            raise BuildError(("vertices", i + 1), f"vertex {i + 1} coincides with vertex {i}")
        part, l = straight(a, c, counts[i])
        coords.extend(part[1:])
        lengths.extend([l] * counts[i])
        vertex_index.append(len(coords) - 1)
    if sum(counts) > MAX_COUNT:
        raise BuildError(("segments",), f"{sum(counts):,} segments in all, more than {MAX_COUNT:,}")
    b = Built()
    ids = chain(b, gen.name, coords, lengths, gen, gen.supports)
    for v, k in enumerate(vertex_index):
        b.selections[f"{gen.name}.v{v}"] = [ids[k]]
    return b


def build_arc(gen: Arc) -> Built:
    sweep = gen.end_angle - gen.start_angle
    if sweep == 0:
        raise BuildError(("end_angle",), "end_angle equals start_angle: the arc has no length")
    if abs(sweep) >= 2 * math.pi:
        raise BuildError(
            ("end_angle",), f"the arc spans {abs(sweep):g} rad, a whole turn or more: use a ring for a closed loop"
        )
    n, (cx, cy), r = gen.segments, gen.centre, gen.radius
    angles = [gen.start_angle + sweep * k / n for k in range(n + 1)]
    coords = [(cx + r * math.cos(t), cy + r * math.sin(t)) for t in angles]
    chord = 2 * r * abs(math.sin(sweep / (2 * n)))
    b = Built()
    chain(b, gen.name, coords, [chord] * n, gen, gen.supports)
    return b


def build_ring(gen: Ring) -> Built:
    n, (cx, cy), r = gen.segments, gen.centre, gen.radius
    l = 2 * r * math.sin(math.pi / n)
    mass = gen.mass_per_length * l + gen.point_mass
    b = Built()
    ids = [
        b.point(
            f"{gen.name}.{k}",
            cx + r * math.cos(gen.start_angle + 2 * math.pi * k / n),
            cy + r * math.sin(gen.start_angle + 2 * math.pi * k / n),
            mass,
        )
        for k in range(n)
    ]
    springs = [b.spring(f"{gen.name}.s{k}", ids[k], ids[(k + 1) % n], linear(gen.EA / l)) for k in range(n)]
    if gen.EI > 0:
        for k in list(range(1, n)) + [0]:
            b.rotational_spring(
                f"{gen.name}.r{k}",
                springs[k - 1],
                springs[k],
                gen.EI / l,
                rest_angle=2 * math.pi / n,
                correct_angle=True,
            )
    b.selections[gen.name] = list(ids)
    b.lines[gen.name] = [(ids[k], ids[(k + 1) % n], l) for k in range(n)]
    return b
