"""What a generator builds: entries of an ordinary scenario (points, springs, rotational
springs as the YAML would write them), its named selections and its lines."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

MAX_POINTS = 2_000_000
"""Largest number of points all generators of a scenario may create."""


class BuildError(Exception):
    """A generator that cannot be built as declared: `where` is the path inside the generator."""

    def __init__(self, where: tuple, message: str):
        super().__init__(message)
        self.where, self.message = where, message


@dataclass
class Built:
    """The entries one generator adds to the scenario."""

    points: list[dict] = field(default_factory=list)
    springs: list[dict] = field(default_factory=list)
    rotational: list[dict] = field(default_factory=list)
    selections: dict[str, list[str]] = field(default_factory=dict)
    ghosts: set[str] = field(default_factory=set)
    """The fixed ghost points of clamps (in no selection)."""
    lines: dict[str, list[tuple[str, str, float]]] = field(default_factory=dict)
    """The segments (point, point, initial length) of each beam-like line a line_load can act
    along: chains, rings, frames and their members."""

    def point(self, pid: str, x: float, y: float, mass: float, fixed=()) -> str:
        entry = {"id": pid, "x": float(x), "y": float(y), "mass": float(mass)}
        if fixed:
            entry["fixed"] = list(fixed)
        self.points.append(entry)
        return pid

    def spring(self, sid: str, a: str, b: str, law: dict) -> str:
        self.springs.append({"id": sid, "points": [a, b], "function": law})
        return sid

    def rotational_spring(self, rid: str, s1: str, s2: str, kr: float, **extra) -> None:
        self.rotational.append({"id": rid, "springs": [s1, s2], "function": linear(kr), **extra})

    def fix(self, pid: str, variables) -> None:
        for entry in self.points:
            if entry["id"] == pid:
                fixed = entry.setdefault("fixed", [])
                fixed.extend(v for v in variables if v not in fixed)
                if not fixed:
                    del entry["fixed"]
                return


def linear(k: float) -> dict:
    """A linear law of stiffness k, as the YAML writes it."""
    return {"type": "linear", "k": float(k)}


def series(k1: float, k2: float) -> float:
    """Two stiffnesses in series (0 if either is 0)."""
    return k1 * k2 / (k1 + k2) if k1 > 0 and k2 > 0 else 0.0


def straight(start, end, n) -> tuple[list[tuple[float, float]], float]:
    """n + 1 points evenly from `start` to `end`, and the segment length."""
    dx, dy = (end[0] - start[0]) / n, (end[1] - start[1]) / n
    return [(start[0] + k * dx, start[1] + k * dy) for k in range(n + 1)], math.hypot(
        end[0] - start[0], end[1] - start[1]
    ) / n
