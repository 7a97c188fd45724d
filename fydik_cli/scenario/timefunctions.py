"""Functions of time f(t) that scale loads and drive prescribed motions.

As the force laws (scenario/laws.py): each names its engine code by its `type`
(engine/codes.TIME_FUNCTION_CODES) and lists its parameters in the engine's pool order
(`pool_values`); engine/laws.time_value evaluates it. How to add one: docs/architecture.md.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal, Union, get_args

from pydantic import Field, model_validator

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


TIME_FUNCTIONS: tuple[type[TimeFunctionModel], ...] = (Constant, Ramp, Harmonic, TimeTable)
"""Every time function, in the order of the reference and the schema: the one list of them."""


def time_function_tags() -> set[str]:
    """The YAML `type` of every time function (the tags pydantic names in its union errors)."""
    return {get_args(model.model_fields["type"].annotation)[0] for model in TIME_FUNCTIONS}


TimeFunction = Annotated[Union[TIME_FUNCTIONS], Field(discriminator="type")]
"""A function of time, chosen by its `type`."""
