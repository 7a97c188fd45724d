"""Functions of time f(t) that scale loads and drive prescribed motions.

As the force laws (scenario/laws.py): each names its engine code by its `type`
(engine/codes.TIME_FUNCTION_CODES) and lists its parameters in the engine's pool order
(`pool_values`); engine/laws.time_value evaluates it. How to add one: docs/architecture.md.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal, Union, get_args

from pydantic import BeforeValidator, Field, PrivateAttr, StrictStr, ValidationInfo, model_validator
from pydantic_core import PydanticCustomError

from ..expressions import ExpressionError, program
from .base import Num, Positive, StrictModel


class TimeFunctionModel(StrictModel):
    """What every time function has: a `type: Literal[...]` field (its YAML tag and, through
    engine/codes.TIME_FUNCTION_CODES, its engine code) and its parameters in pool order."""

    def pool_values(self) -> list[float]:
        """The numbers the engine reads, in the order of the function's line in engine/codes.py."""
        raise NotImplementedError(f"{type(self).__name__} does not say how the engine stores it")


class Constant(TimeFunctionModel):
    """f(t) = value."""

    type: Literal["constant"]
    value: Num = 1.0

    def pool_values(self) -> list[float]:
        return [self.value]


class Ramp(TimeFunctionModel):
    """f(t) = amplitude · clip((t − start) / duration, 0, 1): 0 before start, amplitude after."""

    type: Literal["ramp"]
    duration: Positive
    """Rise time (s)."""
    start: Num = 0.0
    """Time at which the rise begins (s)."""
    amplitude: Num = 1.0

    def pool_values(self) -> list[float]:
        return [self.start, self.duration, self.amplitude]


class Harmonic(TimeFunctionModel):
    """f(t) = offset + amplitude · sin(2π · frequency · t + phase)."""

    type: Literal["harmonic"]
    frequency: Positive
    """Frequency (Hz)."""
    amplitude: Num = 1.0
    phase: Num = 0.0
    """Phase (rad)."""
    offset: Num = 0.0

    def pool_values(self) -> list[float]:
        return [2.0 * math.pi * self.frequency, self.amplitude, self.phase, self.offset]  # omega, not Hz


class TimeTable(TimeFunctionModel):
    """Piecewise-linear f(t) through (times[i], values[i]); the end values hold outside."""

    type: Literal["table"]
    times: Annotated[list[Num], Field(min_length=2, max_length=1_000_000)]
    """Times (s), strictly increasing."""
    values: Annotated[list[Num], Field(min_length=2, max_length=1_000_000)]

    @model_validator(mode="after")
    def _check_table(self):
        if len(self.times) != len(self.values):
            raise ValueError(f"times has {len(self.times)} values but values has {len(self.values)}")
        if any(b <= a for a, b in zip(self.times, self.times[1:])):
            raise ValueError("times must be strictly increasing")
        return self

    def pool_values(self) -> list[float]:
        return [len(self.times), *self.times, *self.values]


class Expression(TimeFunctionModel):
    """f(t) = an expression in the time t over the parameters, e.g. "1 - cos(2 * pi * t / T)"
    (the arithmetic and functions of the parameters' expressions, with t the time in s).
    A string where a time function belongs is this function. Its first and second
    derivatives (the velocity and acceleration of a prescribed displacement) are exact,
    differentiated with the expression, not by finite differences."""

    type: Literal["expression"]
    expression: StrictStr
    """The expression in t."""
    _program: tuple[list[float], int] = PrivateAttr()

    @model_validator(mode="after")
    def _compile(self, info: ValidationInfo):
        try:
            code, depth = program(self.expression, (info.context or {}).get("parameters", {}))
        except ExpressionError as exc:
            raise PydanticCustomError("expression", "{reason}", {"reason": str(exc)}) from None
        self._program = (code, depth)
        return self

    def pool_values(self) -> list[float]:
        code, depth = self._program
        return [len(code) // 2, depth, *code, *[0.0] * (3 * depth)]  # the engine's workspace last


TIME_FUNCTIONS: tuple[type[TimeFunctionModel], ...] = (Constant, Ramp, Harmonic, TimeTable, Expression)
"""Every time function, in the order of the reference and the schema: the one list of them."""


def time_function_tags() -> set[str]:
    """The YAML `type` of every time function (the tags pydantic names in its union errors)."""
    return {get_args(model.model_fields["type"].annotation)[0] for model in TIME_FUNCTIONS}


def _text_is_expression(value):
    return {"type": "expression", "expression": value} if isinstance(value, str) else value


class _OrText:
    """The JSON Schema of a time function: its models, or the text of an expression."""

    def __get_pydantic_json_schema__(self, core_schema, handler):
        return {"anyOf": [handler(core_schema), {"type": "string", "description": "an expression in t"}]}


TimeFunction = Annotated[
    Union[TIME_FUNCTIONS], Field(discriminator="type"), BeforeValidator(_text_is_expression), _OrText()
]
"""A function of time, chosen by its `type`, or an expression in t as text."""
