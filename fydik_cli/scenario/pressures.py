"""Pressure loads on chains of springs (docs/loads.md): a follower pressure on one side of
each listed spring. The spring ids are resolved with the topology (topology.py), which
also checks what the chains must be."""

from __future__ import annotations

from typing import Literal, Optional, Union

from pydantic import StrictStr

from ..errors import Problem
from .base import Id, Num, Positive, StrictModel
from .timefunctions import TimeFunction

SpringChoice = Union[list[Id], StrictStr]
"""A list of spring ids, or one name: the spring of that id, else every spring whose id
starts with '<name>.' (a generator's springs: 'ring1' selects ring1.s0, ring1.s1, …)."""

Side = Literal["left", "right"]


class Pressure(StrictModel):
    """A pressure p (N/m: a pressure in Pa times the thickness) on each listed spring: the force p·l along
    the spring's normal, half on each of its points, turning with the spring (a follower
    load). The normal is the spring's direction point1 → point2 turned clockwise by 90°:
    the pressure acts from the left of point1 → point2 and pushes towards its right (outwards
    for a chain that goes round counter-clockwise)."""

    springs: SpringChoice
    """The loaded springs: a list of spring ids, or a name (a spring id or a generator's name: all its springs)."""
    p: Num
    """Pressure per unit thickness (N/m: the force per length of spring); negative pulls."""
    time: Optional[TimeFunction] = None
    """Time factor f(t) multiplying p, as a load's `time`; default: constant 1."""
    side: Side = "left"
    """The side of point1 → point2 the pressure acts from: 'left' (pushes towards the right,
    the default) or 'right' (the other way)."""


class Gas(StrictModel):
    """A gas enclosed by a closed chain of springs (a cell, a balloon): its pressure follows
    the enclosed area A (the volume per unit thickness) as p = p0 (A0 / A)^gamma, A0 the
    initial area, and pushes outwards on the chain: the force p ∂A/∂x on each point."""

    springs: SpringChoice
    """The chain, in order round the cell: a list of spring ids, or a name (a generator's
    springs, e.g. a ring's). Each spring shares a point with the next, the last with the
    first; either direction of each spring and either sense round the cell."""
    p0: Positive
    """Initial pressure per unit thickness (N/m) at the initial area A0."""
    gamma: Positive
    """Exponent of p A^gamma = const: 1 isothermal, 1.4 adiabatic air."""


class Fluid(StrictModel):
    """A liquid at rest up to a level: the hydrostatic pressure rho g (level − y), where
    positive, on the wetted part of each listed spring only (a tank wall, a dam, a body at its
    waterline). Along a spring the pressure varies linearly; each point gets its consistent
    share (the exact integral of the pressure times the point's linear shape function),
    partially wetted springs included. The normal and `side` are those of `pressures`."""

    springs: SpringChoice
    """The wetted structure: a list of spring ids, or a name (a spring id or a generator's name)."""
    density: Positive
    """Density rho of the liquid (kg/m³); the force is per unit thickness (N/m of spring)."""
    level: Num
    """y of the free surface (m): the depth below it is level − y."""
    g: Optional[Positive] = None
    """Gravitational acceleration (m/s²); default: −gy of the scenario's `gravity` (its
    acceleration where it has a time function, which does not scale the fluid)."""
    side: Side = "left"
    """The side of point1 → point2 the liquid is on: 'left' (it pushes towards the right) or 'right'."""


PRESSURE_MODELS = (Pressure, Gas, Fluid)
"""The models of the pressure loads, in the order of docs/scenario-format.md."""


def chosen_springs(choice: SpringChoice, spring_ids) -> list[int]:
    """Indices of the springs a choice names, in its order; raises ValueError naming an unknown one."""
    position = {sid: s for s, sid in enumerate(spring_ids)}
    if isinstance(choice, list):
        unknown = [sid for sid in choice if sid not in position]
        if unknown:
            raise ValueError(f"unknown spring '{unknown[0]}'")
        return [position[sid] for sid in choice]
    if choice in position:
        return [position[choice]]
    prefix = choice + "."
    found = [s for sid, s in position.items() if sid.startswith(prefix)]
    if not found:
        raise ValueError(f"'{choice}' is neither a spring id nor a name that spring ids start with ('{prefix}…')")
    return found


def chain_points(chosen: list[int], ends_i, ends_j) -> list[int]:
    """The points of a closed chain of springs (indices `chosen` into ends_i, ends_j) in the
    order round it, the first spring's point i first; raises ValueError saying where it
    does not close."""
    if len(chosen) < 3:
        raise ValueError(f"a closed chain needs at least 3 springs, got {len(chosen)}")
    first = chosen[0]
    order = [int(ends_i[first]), int(ends_j[first])]
    for k, s in enumerate(chosen[1:], start=1):
        a, b = int(ends_i[s]), int(ends_j[s])
        if order[-1] == a:
            order.append(b)
        elif order[-1] == b:
            order.append(a)
        elif k == 1 and order[0] in (a, b):  # the first spring runs the other way
            order.reverse()
            order.append(b if order[-1] == a else a)
        else:
            raise ValueError(f"the chain is open: spring {k} shares no point with spring {k - 1}")
    if order[-1] != order[0]:
        raise ValueError("the chain does not close: its last spring does not end where its first begins")
    points = order[:-1]
    if len(set(points)) < len(points):
        raise ValueError("the chain passes through a point twice: give one simple closed loop")
    return points


def enclosed_area(points: list[int], x, y) -> float:
    """The signed area the points enclose in their order (shoelace; > 0 counter-clockwise)."""
    following = points[1:] + points[:1]
    return 0.5 * sum(float(x[a]) * float(y[b]) - float(x[b]) * float(y[a]) for a, b in zip(points, following))


def fluid_gravity(scenario, fluid: Fluid) -> float:
    """The fluid's g: its own, else −gy of the scenario's gravity (its acceleration at f = 1)."""
    if fluid.g is not None:
        return fluid.g
    gravity = scenario.gravity
    return -float((gravity if isinstance(gravity, list) else gravity.acceleration)[1])


def pressure_problems(scenario, spring_ids, ends_i, ends_j, x, y) -> list[Problem]:
    """The spring choices of the pressure loads that name no spring, the gas cells whose
    springs make no closed chain or enclose no area (x, y: the points' initial positions)."""
    problems = []
    for n, gas in enumerate(scenario.gas):
        try:
            points = chain_points(chosen_springs(gas.springs, spring_ids), ends_i, ends_j)
        except ValueError as exc:
            problems.append(Problem(("gas", n, "springs"), str(exc)))
            continue
        if min(points) < 0:
            continue  # a spring with an unknown point, reported with the springs
        area = enclosed_area(points, x, y)
        size = max(float(max(abs(x[p]) for p in points)), float(max(abs(y[p]) for p in points)), 1e-300)
        if not abs(area) > 1e-12 * size * size:
            problems.append(Problem(("gas", n, "springs"), "the chain encloses no area: the gas has no volume"))
    for n, pressure in enumerate(scenario.pressures):
        try:
            chosen = chosen_springs(pressure.springs, spring_ids)
        except ValueError as exc:
            problems.append(Problem(("pressures", n, "springs"), str(exc)))
            continue
        if not chosen:
            problems.append(Problem(("pressures", n, "springs"), "the list names no spring"))
    for n, fluid in enumerate(scenario.fluid):
        try:
            chosen_springs(fluid.springs, spring_ids)
        except ValueError as exc:
            problems.append(Problem(("fluid", n, "springs"), str(exc)))
        if fluid.g is None and fluid_gravity(scenario, fluid) <= 0:
            problems.append(
                Problem(
                    ("fluid", n),
                    "the scenario's gravity does not point down (gy < 0): give the fluid's `g`",
                )
            )
    if (scenario.pressures or scenario.gas or scenario.fluid) and scenario.solver.method == "static":
        problems.append(
            Problem(
                ("solver", "method"),
                "the static solver does not take pressure loads (a follower load has no symmetric "
                "tangent): settle the structure with a dynamic method and damping instead",
            )
        )
    return problems
