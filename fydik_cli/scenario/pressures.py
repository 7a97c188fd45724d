"""Pressure loads on chains of springs (docs/loads.md): a follower pressure on one side of
each listed spring. The spring ids are resolved with the topology (topology.py), which
also checks what the chains must be."""

from __future__ import annotations

from typing import Literal, Optional, Union

from pydantic import StrictStr

from ..errors import Problem
from .base import Id, Num, StrictModel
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


PRESSURE_MODELS = (Pressure,)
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


def pressure_problems(scenario, spring_ids) -> list[Problem]:
    """The spring choices of the pressure loads that name no spring."""
    problems = []
    for n, pressure in enumerate(scenario.pressures):
        try:
            chosen = chosen_springs(pressure.springs, spring_ids)
        except ValueError as exc:
            problems.append(Problem(("pressures", n, "springs"), str(exc)))
            continue
        if not chosen:
            problems.append(Problem(("pressures", n, "springs"), "the list names no spring"))
    if scenario.pressures and scenario.solver.method == "static":
        problems.append(
            Problem(
                ("solver", "method"),
                "the static solver does not take pressure loads (a follower load has no symmetric "
                "tangent): settle the structure with a dynamic method and damping instead",
            )
        )
    return problems
