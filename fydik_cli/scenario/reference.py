"""The key tables of the scenario format, generated from the models so that every key is
documented exactly as it is validated: docs/scenario-format.md (`markdown`, printed by
`fydik schema --format markdown`) and the reference section of docs/generators.md
(`generators_markdown`). One renderer (`model_table`) writes both."""

from __future__ import annotations

import inspect
import typing
from types import UnionType

from annotated_types import MaxLen, MinLen
from pydantic import BaseModel
from pydantic_core import PydanticUndefined

from . import laws, metrics, models, pressures, structures, sweeps, timefunctions
from .base import TypeName

HEADER = """# Scenario format reference

Generated from the pydantic models by `fydik schema --format markdown`; do not edit by hand.
Every numeric field takes a number or an expression over `parameters` (`"EA / l"`, `"2*pi*sqrt(k/m)"`).
Unknown keys are errors. The JSON Schema is in `schemas/scenario.schema.json`.
"""


def format_models() -> list[type[BaseModel]]:
    """The models docs/scenario-format.md documents, in its order."""
    return [
        models.Scenario,
        models.Point,
        models.Damping,
        models.Spring,
        models.RotationalSpring,
        models.PointsFromTable,
        models.SpringsFromTable,
        models.RotationalSpringsFromTable,
        models.Load,
        *pressures.PRESSURE_MODELS,
        models.Gravity,
        models.Solver,
        models.ArcLength,
        models.Output,
        models.Checkpoint,
        models.InitialState,
        *laws.LAWS,
        *timefunctions.TIME_FUNCTIONS,
        metrics.Metric,
        sweeps.Sweep,
        sweeps.Linspace,
        sweeps.Logspace,
        sweeps.Arange,
        sweeps.RandomSamples,
        sweeps.Uniform,
        sweeps.LogUniform,
        sweeps.Normal,
    ]


def generator_models() -> list[type[BaseModel]]:
    """The models the reference section of docs/generators.md documents, in its order."""
    s = structures
    return [
        s.Beam,
        s.Polyline,
        s.Arc,
        s.Ring,
        s.Frame,
        s.Member,
        s.EndSupports,
        s.Lattice,
        s.RandomLattice,
        s.Notch,
        s.Hole,
        s.StrengthScatter,
        s.Support,
        s.SelectionQuery,
        s.Region,
    ]


def markdown() -> str:
    """docs/scenario-format.md."""
    tables = [model_table(model, level=2) for model in format_models()]
    return HEADER + "\n" + "\n".join(tables).rstrip() + "\n"


def generators_markdown() -> str:
    """The tables between the reference markers of docs/generators.md."""
    generator = set(structures.GENERATOR_TYPES.values())
    tables = [
        model_table(model, level=3, descriptions={"type": "The kind of generator."} if model in generator else None)
        for model in generator_models()
    ]
    return "\n".join(tables).rstrip() + "\n"


def model_table(model: type[BaseModel], level: int = 2, descriptions: dict[str, str] | None = None) -> str:
    """A model's heading, docstring and table of keys (type, default, meaning).
    `descriptions`: the meaning of keys whose field has no docstring."""
    lines = [f"{'#' * level} {model.__name__}\n"]
    doc = inspect.cleandoc(model.__doc__ or "")
    if doc:
        lines.append(doc + "\n")
    lines.append("| key | type | default | meaning |")
    lines.append("|---|---|---|---|")
    unless = models.REQUIRED_UNLESS if model is models.Scenario else {}
    for name, field in model.model_fields.items():
        kind = type_name(field.rebuild_annotation())
        if field.is_required():
            default = "**required**"
        elif name in unless:
            default = f"**required** unless `{unless[name]}`"
        elif field.default is PydanticUndefined or field.default is None:
            default = "–"
        elif isinstance(field.default, BaseModel):
            default = "all defaults"
        else:
            default = f"`{field.default!r}`".replace("'", "")
        description = field.description or (descriptions or {}).get(name, "")
        description = description.replace("\n", " ").replace("|", "\\|")
        lines.append(f"| `{field.alias or name}` | {kind} | {default} | {description} |")
    lines.append("")
    return "\n".join(lines)


def type_name(annotation) -> str:
    """A field type in words: 'number', '[number, number]', 'list of Point or PointsFromTable',
    'mapping text → law'."""
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if origin is typing.Annotated:
        named = [item for item in args[1:] if isinstance(item, TypeName)]
        if named:
            return named[-1].text
        constraints = [c for item in args[1:] for c in getattr(item, "metadata", [item])]  # a Field: its metadata
        least = [c.min_length for c in constraints if isinstance(c, MinLen)]
        most = [c.max_length for c in constraints if isinstance(c, MaxLen)]
        if typing.get_origin(args[0]) is list and least and most and least[-1] == most[-1] <= 3:
            item = type_name(typing.get_args(args[0])[0])
            return f"[{', '.join([item] * most[-1])}]"  # a fixed number of items: [x, y]
        return type_name(args[0])
    if origin in (typing.Union, UnionType):
        names = [type_name(a) for a in args if a is not type(None)]
        if len(names) > 3 and all(n[0].isupper() for n in names):
            return "law" if "Linear" in names else "time function"
        return " or ".join(dict.fromkeys(names))
    if origin is typing.Literal:
        return " \\| ".join(f"`{a}`" for a in args)
    if origin is list:
        return f"list of {type_name(args[0])}"
    if origin is dict:
        return f"mapping {type_name(args[0])} → {type_name(args[1])}"
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation.__name__
    return {str: "text", int: "integer", bool: "true/false", float: "number"}.get(annotation, str(annotation))
