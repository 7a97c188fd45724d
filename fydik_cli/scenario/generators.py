"""The names `fydik_cli.scenario.generators` offered before it was split (issue 19), so that
code importing them keeps working. Nothing in the package imports this module: the models
are in structures.py and selections.py, the builders in builders/, the expansion in
expand.py, `fydik expand`'s YAML in expanded.py and the doc tables in reference.py."""

from __future__ import annotations

from .base import StateVariable
from .builders.built import MAX_POINTS
from .builders.lattices import ISOTROPIC_NU, LIMIT_FIELDS, NU_TOLERANCE, STIFFNESS_FIELD
from .expand import expand, needs_expansion
from .expanded import expanded_data, to_yaml
from .reference import generators_markdown as reference_markdown
from .structures import (
    MAX_COUNT,
    Arc,
    Beam,
    Count,
    EndSupports,
    Frame,
    Generator,
    Hole,
    Lattice,
    Member,
    Name,
    Notch,
    Polyline,
    RandomLattice,
    Region,
    Ring,
    SegmentCounts,
    Selection,
    SelectionQuery,
    StrengthScatter,
    Support,
    SupportKind,
)

__all__ = [
    "ISOTROPIC_NU",
    "LIMIT_FIELDS",
    "MAX_COUNT",
    "MAX_POINTS",
    "NU_TOLERANCE",
    "STIFFNESS_FIELD",
    "Arc",
    "Beam",
    "Count",
    "EndSupports",
    "Frame",
    "Generator",
    "Hole",
    "Lattice",
    "Member",
    "Name",
    "Notch",
    "Polyline",
    "RandomLattice",
    "Region",
    "Ring",
    "SegmentCounts",
    "Selection",
    "SelectionQuery",
    "StateVariable",
    "StrengthScatter",
    "Support",
    "SupportKind",
    "expand",
    "expanded_data",
    "needs_expansion",
    "reference_markdown",
    "to_yaml",
]
