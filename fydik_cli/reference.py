"""The scenario-format reference (docs/scenario-format.md), generated from the models,
so that every key is documented exactly as it is validated."""
from __future__ import annotations

import inspect
import typing
from types import UnionType

from pydantic import BaseModel
from pydantic_core import PydanticUndefined

HEADER = """# Scenario format reference

Generated from the pydantic models by `fydik schema --format markdown`; do not edit by hand.
Every numeric field takes a number or an expression over `parameters` (`"EA / l"`, `"2*pi*sqrt(k/m)"`).
Unknown keys are errors. The JSON Schema is in `schemas/scenario.schema.json`.
"""


def _models() -> list[type[BaseModel]]:
    from .scenario import laws, metrics, models, sweeps, timefunctions

    return [models.Scenario, models.Point, models.Damping, models.Spring, models.RotationalSpring,
            models.PointsFromTable, models.SpringsFromTable, models.RotationalSpringsFromTable,
            models.Load, models.Gravity, models.Solver, models.Output, models.Checkpoint,
            *laws.LAWS, *timefunctions.TIME_FUNCTIONS,
            metrics.Metric, sweeps.Sweep, sweeps.Linspace, sweeps.Logspace, sweeps.Arange,
            sweeps.RandomSamples, sweeps.Uniform, sweeps.LogUniform, sweeps.Normal]


def _type_name(annotation) -> str:
    from .scenario.generators import Selection

    if annotation == Selection:
        return "selection"
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if origin is typing.Annotated:
        base = args[0]
        if base is float:
            return "number"
        if base is str and any(getattr(m, "json_schema", None) for m in args[1:]):
            return "id"
        if typing.get_origin(base) is list and len(args) > 1 and getattr(args[1], "max_length", None) == 2 \
                and getattr(args[1], "min_length", None) == 2:
            return "[number, number]"
        return _type_name(base)
    if origin in (typing.Union, UnionType):
        names = [_type_name(a) for a in args if a is not type(None)]
        if len(names) > 3 and all(n[0].isupper() for n in names):
            return "law" if "Linear" in names else "time function"
        return " or ".join(dict.fromkeys(names))
    if origin is typing.Literal:
        return " \\| ".join(f"`{a}`" for a in args)
    if origin is list:
        return f"list of {_type_name(args[0])}"
    if origin is dict:
        return f"mapping {_type_name(args[0])} → {_type_name(args[1])}"
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation.__name__
    return {str: "text", int: "integer", bool: "true/false", float: "number"}.get(annotation, str(annotation))


def markdown() -> str:
    from .scenario.models import REQUIRED_UNLESS, Scenario

    lines = [HEADER]
    for model in _models():
        lines.append(f"## {model.__name__}\n")
        doc = inspect.cleandoc(model.__doc__ or "")
        if doc:
            lines.append(doc + "\n")
        lines.append("| key | type | default | meaning |")
        lines.append("|---|---|---|---|")
        for name, field in model.model_fields.items():
            annotation = field.rebuild_annotation() if hasattr(field, "rebuild_annotation") else field.annotation
            kind = _type_name(annotation)
            if field.is_required():
                default = "**required**"
            elif model is Scenario and name in REQUIRED_UNLESS:
                default = f"**required** unless `{REQUIRED_UNLESS[name]}`"
            elif field.default is PydanticUndefined or field.default is None:
                default = "–"
            elif isinstance(field.default, BaseModel):
                default = "all defaults"
            else:
                default = f"`{field.default!r}`".replace("'", "")
            description = (field.description or "").replace("\n", " ").replace("|", "\\|")
            lines.append(f"| `{name}` | {kind} | {default} | {description} |")
        lines.append("")
    return "\n".join(lines).rstrip() + "\n"
