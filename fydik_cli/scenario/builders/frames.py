"""Frames: beams (members) joined at shared named nodes.

Ids: node points `<name>.<node>`, member points `<name>.<member>.<k>` (member: its `name`,
default `m<i>`), member springs `<name>.<member>.s<k>`, rotational springs
`<name>.<member>.r<k>` inside members and `<name>.<node>.r<q>` across a rigid node; a
clamped node adds the ghost point `<name>.<node>.clamp`, its spring `<...>.clamp.s` and its
joints `<...>.clamp.r<q>`. The formulas are in the docstring of `Frame` (structures.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..structures import MAX_COUNT, SUPPORT_FIXES, Frame
from .built import BuildError, Built, linear, straight


@dataclass(frozen=True)
class _Member:
    """A member with the frame's defaults filled in, and its segments laid out."""

    name: str
    start: str
    end: str
    segments: int
    EA: float
    EI: float
    mass_per_length: float
    coords: list[tuple[float, float]]
    length: float
    """Length of one segment (m)."""


@dataclass(frozen=True)
class _End:
    """A member's end at a node: its spring, and what the node's joints are made of."""

    spring: str
    bending: float
    """2 EI / l: the stiffness of the half segment next to the node."""
    axial: float
    """EA / l."""
    direction: tuple[float, float]
    """Unit vector from the node into the member."""
    length: float


def build_frame(gen: Frame) -> Built:
    b = Built()
    members = _members(gen)
    node_mass = _node_masses(gen, members)
    node_points = {node: f"{gen.name}.{node}" for node in gen.nodes}
    for node, (x, y) in gen.nodes.items():
        b.point(node_points[node], x, y, node_mass[node], SUPPORT_FIXES[gen.supports.get(node, "free")])
    ends: dict[str, list[_End]] = {node: [] for node in gen.nodes}
    for member in members:
        _member(b, gen, member, node_points, ends)
    for node in gen.nodes:
        if gen.supports.get(node) == "clamped":
            _clamp(b, gen, node, ends[node], node_mass[node], node_points[node])
        elif gen.joints == "rigid" and node not in gen.hinges and len(ends[node]) >= 2:
            _rigid_node(b, gen.name, node, ends[node])
        b.selections[f"{gen.name}.{node}"] = [node_points[node]]
    b.selections[gen.name] = [p["id"] for p in b.points if p["id"] not in b.ghosts]
    b.lines[gen.name] = [segment for member in members for segment in b.lines[f"{gen.name}.{member.name}"]]
    return b


def _members(gen: Frame) -> list[_Member]:
    """The members with the frame's defaults, checked against the nodes and each other."""
    nodes = gen.nodes
    members = []
    seen_pairs: dict[frozenset, int] = {}
    member_names: set[str] = set()
    for i, m in enumerate(gen.members):
        for key, node in (("from", m.from_), ("to", m.to)):
            if node not in nodes:
                raise BuildError(("members", i, key), f"unknown node '{node}' (nodes: {', '.join(nodes)})")
        if m.from_ == m.to:
            raise BuildError(("members", i), f"a member joins two different nodes, not '{m.from_}' twice")
        pair = frozenset((m.from_, m.to))
        if pair in seen_pairs:
            raise BuildError(("members", i), f"members[{seen_pairs[pair]}] already joins '{m.from_}' and '{m.to}'")
        seen_pairs[pair] = i
        props = {}
        for key in ("segments", "EA", "EI", "mass_per_length"):
            value = getattr(m, key)
            props[key] = value if value is not None else getattr(gen, key)
            if props[key] is None:
                raise BuildError(("members", i), f"missing '{key}': give it here or for the whole frame")
        mname = m.name or f"m{i}"
        if mname in nodes or mname in member_names:
            raise BuildError(("members", i, "name"), f"member name '{mname}' is taken (by a node or a member)")
        member_names.add(mname)
        if props["mass_per_length"] == 0 and gen.point_mass == 0:
            raise BuildError(("members", i), "the points need a mass: give mass_per_length > 0 or point_mass > 0")
        members.append((mname, m.from_, m.to, props))
    for node in gen.hinges:
        if node not in nodes:
            raise BuildError(("hinges",), f"unknown node '{node}' (nodes: {', '.join(nodes)})")
    for node in gen.supports:
        if node not in nodes:
            raise BuildError(("supports", node), f"unknown node '{node}' (nodes: {', '.join(nodes)})")
    if sum(p["segments"] for *_, p in members) > MAX_COUNT:
        raise BuildError(("members",), f"more than {MAX_COUNT:,} segments in all")
    laid_out = []
    for mname, a, c, props in members:
        coords, length = straight(nodes[a], nodes[c], props["segments"])
        if length == 0:
            raise BuildError(("nodes", c), f"nodes '{a}' and '{c}' coincide")
        laid_out.append(_Member(mname, a, c, coords=coords, length=length, **props))
    return laid_out


def _node_masses(gen: Frame, members: list[_Member]) -> dict[str, float]:
    """Each node's mass: the point mass and half a segment of each member that ends there."""
    node_mass = {node: gen.point_mass for node in gen.nodes}
    for m in members:
        node_mass[m.start] += m.mass_per_length * m.length / 2
        node_mass[m.end] += m.mass_per_length * m.length / 2
    for node in gen.nodes:
        if not any(m.start == node or m.end == node for m in members):
            raise BuildError(("nodes", node), f"node '{node}' is not joined by any member")
    return node_mass


def _member(b: Built, gen: Frame, m: _Member, node_points: dict, ends: dict[str, list[_End]]) -> None:
    """A member's inner points, springs and joints; its two ends join `ends` of its nodes."""
    name, n, l = gen.name, m.segments, m.length
    ids = [node_points[m.start]] + [f"{name}.{m.name}.{k}" for k in range(1, n)] + [node_points[m.end]]
    for k in range(1, n):
        b.point(ids[k], *m.coords[k], m.mass_per_length * l + gen.point_mass)
    springs = [b.spring(f"{name}.{m.name}.s{k}", ids[k], ids[k + 1], linear(m.EA / l)) for k in range(n)]
    if m.EI > 0:
        for k in range(1, n):
            b.rotational_spring(f"{name}.{m.name}.r{k}", springs[k - 1], springs[k], m.EI / l)
    direction = ((m.coords[1][0] - m.coords[0][0]) / l, (m.coords[1][1] - m.coords[0][1]) / l)
    ends[m.start].append(_End(springs[0], 2 * m.EI / l, m.EA / l, direction, l))
    ends[m.end].append(_End(springs[-1], 2 * m.EI / l, m.EA / l, (-direction[0], -direction[1]), l))
    b.selections[f"{name}.{m.name}"] = list(ids)
    b.lines[f"{name}.{m.name}"] = [(ids[k], ids[k + 1], l) for k in range(n)]


def _clamp(b: Built, gen: Frame, node: str, here: list[_End], mass: float, point: str) -> None:
    """A clamped node: a fixed ghost point in the widest gap between its members, joined to
    each member by a clamp joint of the member's half-segment stiffness."""
    if not any(end.bending > 0 for end in here):
        raise BuildError(("supports", node), f"a clamped node needs a member with EI > 0 at '{node}'")
    angles = sorted(math.atan2(end.direction[1], end.direction[0]) for end in here)
    gaps = [((angles[(q + 1) % len(angles)] - angles[q]) % (2 * math.pi)) or 2 * math.pi for q in range(len(angles))]
    q = max(range(len(gaps)), key=gaps.__getitem__)
    bisector = angles[q] + gaps[q] / 2
    length = min(end.length for end in here)
    x, y = gen.nodes[node]
    ghost = b.point(
        f"{gen.name}.{node}.clamp", x + length * math.cos(bisector), y + length * math.sin(bisector), mass, ["x", "y"]
    )
    b.ghosts.add(ghost)
    ghost_spring = b.spring(f"{gen.name}.{node}.clamp.s", ghost, point, linear(max(end.axial for end in here)))
    for q, end in enumerate(here):
        if end.bending > 0:
            b.rotational_spring(f"{gen.name}.{node}.clamp.r{q}", ghost_spring, end.spring, end.bending)


def _rigid_node(b: Built, name: str, node: str, here: list[_End]) -> None:
    """The member ends joined pairwise: kr = k_i k_j / Σ k (the node's rotation eliminated)."""
    total = sum(end.bending for end in here)
    q = 0
    for i in range(len(here)):
        for j in range(i + 1, len(here)):
            ki, kj = here[i].bending, here[j].bending
            if ki > 0 and kj > 0:
                b.rotational_spring(f"{name}.{node}.r{q}", here[i].spring, here[j].spring, ki * kj / total)
                q += 1
