"""What each generator builds: one module per family of generators (chains, frames,
lattices, random lattices), each turning a validated generator model (structures.py)
into the points, springs, rotational springs, selections and lines of a `Built`."""

from __future__ import annotations

from ..structures import Continuum, GeneratorModel
from .built import MAX_POINTS, BuildError, Built
from .chains import build_arc, build_beam, build_polyline, build_ring
from .frames import build_frame
from .lattices import build_lattice
from .random_lattice import build_random_lattice

BUILDERS = {
    "beam": build_beam,
    "polyline": build_polyline,
    "arc": build_arc,
    "ring": build_ring,
    "frame": build_frame,
    "lattice": build_lattice,
    "random_lattice": build_random_lattice,
}
"""The builder of each generator type (structures.GENERATOR_TYPES)."""

__all__ = ["BUILDERS", "MAX_POINTS", "BuildError", "Built", "build"]


def build(gen: GeneratorModel, law=None) -> Built:
    """The entries of one generator; `law`: the springs' law of a lattice (None: linear).
    Raises BuildError with the path inside the generator."""
    builder = BUILDERS[gen.type]
    return builder(gen, law) if isinstance(gen, Continuum) else builder(gen)
