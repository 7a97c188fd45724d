"""The strict base model and the numeric field types shared by every scenario model.

A numeric field takes a number or an expression over `parameters` (a string such as
"EA / l"); the expression is evaluated during validation with the parameters passed in
the validation context, so every number the engine sees is a plain float.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, PlainValidator, ValidationInfo, WithJsonSchema
from pydantic_core import PydanticCustomError

from ..expressions import ExpressionError, evaluate


@dataclass(frozen=True)
class TypeName:
    """How the reference (docs/scenario-format.md, reference.py) names a field type, where
    its annotation alone would name it poorly ('whole number', not 'number'). Metadata of an
    `Annotated` type; validation and the JSON Schema ignore it."""

    text: str


class StrictModel(BaseModel):
    """Unknown keys are errors, no NaN or infinity, no silent type coercion."""

    model_config = ConfigDict(
        extra="forbid", strict=True, allow_inf_nan=False, use_attribute_docstrings=True, frozen=True
    )


def _resolve(value: object, info: ValidationInfo) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise PydanticCustomError(
            "number_type", "must be a number or an expression, got {value}", {"value": repr(value)}
        )
    if isinstance(value, str):
        parameters = (info.context or {}).get("parameters", {})
        try:
            return evaluate(value, parameters)
        except ExpressionError as exc:
            raise PydanticCustomError("expression", "{reason}", {"reason": str(exc)}) from None
    try:
        value = float(value)
    except OverflowError:  # an integer beyond the float range
        raise PydanticCustomError(
            "finite_number",
            "must be a finite number, got an integer too large for a float ({digits} digits)",
            {"digits": len(str(abs(value)))},
        ) from None
    if not math.isfinite(value):
        raise PydanticCustomError("finite_number", "must be a finite number, not {value}", {"value": value})
    return value


def _positive(value: float) -> float:
    if not value > 0:
        raise PydanticCustomError("positive", "must be > 0, got {value}", {"value": value})
    return value


LEAST_MASS = 2.2250738585072014e-308
"""The least normal float64 (kg): below it a mass is subnormal, its inverse overflows and
it keeps fewer than 53 bits; no choice of units needs one."""
SUBNORMAL_MASS = (
    f"must be at least {LEAST_MASS:.1e} kg, the least normal float (below it 1/mass overflows: "
    "choose units in which the masses are ordinary numbers)"
)


def mass_problem(value: float) -> str | None:
    """Why `value` cannot be a mass, or None: one rule for points, table rows and generators."""
    if not value > 0:
        return f"must be > 0, got {value!r}"
    if not math.isfinite(value):
        return f"must be a finite number, got {value!r}"
    if not value >= LEAST_MASS:
        return f"{SUBNORMAL_MASS}, got {value!r}"
    return None


def _mass(value: float) -> float:
    problem = mass_problem(value)
    if problem is not None:
        raise PydanticCustomError("mass", problem)
    return value


def _non_negative(value: float) -> float:
    if not value >= 0:
        raise PydanticCustomError("non_negative", "must be >= 0, got {value}", {"value": value})
    return value


NUM_SCHEMA = {"anyOf": [{"type": "number"}, {"type": "string", "description": "expression over parameters"}]}
"""The JSON Schema of a numeric field: a number, or an expression over parameters."""

Num = Annotated[float, PlainValidator(_resolve), WithJsonSchema(NUM_SCHEMA), TypeName("number")]
"""A number, or an arithmetic expression over the scenario's parameters."""
Positive = Annotated[Num, AfterValidator(_positive)]
NonNegative = Annotated[Num, AfterValidator(_non_negative)]
Mass = Annotated[Num, AfterValidator(_mass)]
"""A mass (kg): > 0 and a normal float (at least LEAST_MASS)."""
Pair = Annotated[list[Num], Field(min_length=2, max_length=2)]
"""Two numbers: [x, y]."""


def _as_id(value: object) -> str:
    if isinstance(value, bool) or not isinstance(value, (str, int)):
        raise PydanticCustomError("id_type", "an id must be a name or an integer, got {value}", {"value": repr(value)})
    return str(value)


Id = Annotated[
    str, PlainValidator(_as_id), WithJsonSchema({"anyOf": [{"type": "string"}, {"type": "integer"}]}), TypeName("id")
]
"""A name (string or integer) that other entries refer to."""

STATE_VARIABLES = ("x", "y", "vx", "vy")
"""The state of a point, in the order of the engine's state columns."""
StateVariable = Literal[STATE_VARIABLES]
"""A state variable that `fixed` holds or `prescribed` drives."""
