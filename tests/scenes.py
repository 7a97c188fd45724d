"""Scenes that several test files run (imported as `from scenes import chain`, as naive.py is)."""

from __future__ import annotations

_CHAIN = """
name: chain
points:
  - {id: a, x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {id: b, x: 1, y: 0, mass: 1}
  - {id: c, x: 2, y: 0, mass: 1, velocity: [0, 0.5], damping: {c: 0.1}}
springs:
  - {id: ab, points: [a, b], function: {type: linear, k: 100}}
  - {id: bc, points: [b, c], function: {type: linear, k: 100}}
rotational_springs:
  - {springs: [ab, bc], function: {type: linear, k: 5}}
LOADSgravity: [0, -1]
solver: {method: rk4, step: 1.0e-3, end_time: END}
output: {every: 20}
"""
_LOAD = "loads:\n  - {point: c, force: [0, -1], time: {type: harmonic, frequency: 1}}\n"


def chain(end_time: str, loaded: bool = True) -> str:
    """A damped chain of three points, bent by a rotational spring, under gravity, its tip
    loaded by a harmonic force (unless not `loaded`), run with rk4 to `end_time` (as written)."""
    return _CHAIN.replace("LOADS", _LOAD if loaded else "").replace("END", end_time)
