"""The `sweep:` section: which values of the scenario vary, and over what.

A swept value is addressed by the same path as `fydik run --set` (`parameters.EI`,
`functions.axial.k`, `points[c].velocity[1]`). The cases are the Cartesian product of
the blocks present, in this order (the last varies fastest): each `grid` axis, the
`zip` block, the `random` block, the `cases` list. Values are plain numbers (or, in
lists, any YAML scalar such as a method name), never expressions: an expression that
should follow a swept value belongs in `parameters` (sweep `parameters.load_factor`,
let `P: load_factor * Pcr`).
"""

from __future__ import annotations

import math
from typing import Annotated, Literal, Optional, Union

from pydantic import (
    BeforeValidator,
    Discriminator,
    Field,
    PlainValidator,
    StrictInt,
    StrictStr,
    Tag,
    WithJsonSchema,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError

from .base import StrictModel
from .paths import normal_path, parse_path

FORBIDDEN_ROOTS = ("sweep", "metrics")
"""Sweeping these would change the sweep itself or only what is measured."""
EXECUTION = (("solver", "threads"), ("output", "compression"))
"""Settings of how a case runs, not of what it computes: the parallel engine sums the same
forces in another order (results agree to round-off), zlib is lossless. They are no part of
a case's identity, so they cannot be swept (nor can `output.checkpoint`, which `fydik sweep`
does not write); `--set` gives them to every case."""


def _scalar(value: object) -> bool | int | float | str:
    if isinstance(value, str):  # YAML 1.1 reads `1e3` as text: a value that reads as a number is one
        try:
            number = float(value)
        except ValueError:
            return value
        if not math.isfinite(number):
            raise PydanticCustomError("finite_number", "must be a finite number, not {value}", {"value": value})
        return int(value) if value.strip().lstrip("+-").isdigit() else number
    if isinstance(value, float) and not math.isfinite(value):
        raise PydanticCustomError("finite_number", "must be a finite number, not {value}", {"value": value})
    if not isinstance(value, (bool, int, float)):
        raise PydanticCustomError(
            "scalar_type", "must be a number, true/false or a text value, got {value}", {"value": repr(value)}
        )
    return value


def _number(value: object) -> int | float:
    value = _scalar(value)
    if isinstance(value, (bool, str)):
        raise PydanticCustomError("number_type", "must be a number, got {value}", {"value": repr(value)})
    return value


Number = Annotated[Union[int, float], PlainValidator(_number), WithJsonSchema({"type": "number"})]
"""A finite number (`1e3` is read as 1000.0, not as text)."""
Scalar = Annotated[
    Union[bool, int, float, str], PlainValidator(_scalar), WithJsonSchema({"type": ["number", "boolean", "string"]})
]
"""A number, true/false, or a text value (for example a solver method)."""


def _list_or_range(value: object) -> object:
    if not isinstance(value, (list, dict)):
        raise PydanticCustomError(
            "values_type",
            "must be a list of values or a range such as {type: linspace, start: 0, stop: 1, num: 11}, got {value}",
            {"value": repr(value)},
        )
    return value


class Linspace(StrictModel):
    """`num` values evenly spaced from `start` to `stop`, both included (numpy.linspace)."""

    type: Literal["linspace"]
    start: Number
    stop: Number
    num: StrictInt = Field(ge=1, le=10_000_000)
    """How many values."""


class Logspace(StrictModel):
    """`num` values from `start` to `stop` (the values themselves, both > 0 and included),
    evenly spaced in their logarithm (numpy.geomspace)."""

    type: Literal["logspace"]
    start: Number
    stop: Number
    num: StrictInt = Field(ge=1, le=10_000_000)
    """How many values."""

    @model_validator(mode="after")
    def _positive(self):
        if not (self.start > 0 and self.stop > 0):
            raise ValueError(
                f"start and stop must be > 0 (they are the values, not exponents), got {self.start} and {self.stop}"
            )
        return self


class Arange(StrictModel):
    """start, start + step, … up to `stop` excluded (numpy.arange; a value within 1e-9 steps
    of `stop` counts as reaching it). Integers if start, stop and step all are."""

    type: Literal["arange"]
    start: Number
    stop: Number
    step: Number

    @model_validator(mode="after")
    def _direction(self):
        if self.step == 0:
            raise ValueError("step must not be 0")
        if (self.stop - self.start) / self.step <= 0:
            raise ValueError(f"no values: from {self.start} a step of {self.step} never approaches {self.stop}")
        if (self.stop - self.start) / self.step > 10_000_000:
            raise ValueError("more than 10,000,000 values")
        return self


Range = Annotated[Union[Linspace, Logspace, Arange], Field(discriminator="type")]
"""A range of numbers, chosen by its `type`."""
Values = Annotated[
    Union[Annotated[list[Scalar], Field(min_length=1), Tag("list")], Annotated[Range, Tag("range")]],
    Discriminator(lambda value: "list" if isinstance(value, list) else "range"),
    BeforeValidator(_list_or_range),
]
"""An explicit list of values, or a range."""


class Uniform(StrictModel):
    """Uniform between `low` and `high`."""

    type: Literal["uniform"]
    low: Number
    high: Number

    @model_validator(mode="after")
    def _order(self):
        if not self.high > self.low:
            raise ValueError(f"high must be > low, got low = {self.low}, high = {self.high}")
        return self


class LogUniform(StrictModel):
    """Uniform in log between `low` and `high` (both > 0): each decade equally likely."""

    type: Literal["loguniform"]
    low: Number
    high: Number

    @model_validator(mode="after")
    def _order(self):
        if not 0 < self.low < self.high:
            raise ValueError(f"need 0 < low < high, got low = {self.low}, high = {self.high}")
        return self


class Normal(StrictModel):
    """Normal (Gaussian) with mean `mean` and standard deviation `std`; unbounded, so a
    sample may fall where the scenario rejects it (then the sweep reports that case)."""

    type: Literal["normal"]
    mean: Number
    std: Number

    @model_validator(mode="after")
    def _spread(self):
        if not self.std > 0:
            raise ValueError(f"std must be > 0, got {self.std}")
        return self


Distribution = Annotated[Union[Uniform, LogUniform, Normal], Field(discriminator="type")]
"""A distribution to sample from, chosen by its `type`."""


class RandomSamples(StrictModel):
    """`samples` seeded random draws of the listed values (one case each)."""

    samples: StrictInt = Field(ge=1, le=10_000_000)
    """Number of samples (cases)."""
    seed: StrictInt = Field(ge=0)
    """Seed of the generator: the same seed gives the same cases on every machine."""
    method: Literal["independent", "latin_hypercube"] = "independent"
    """'independent': each value drawn on its own; 'latin_hypercube': each value's range is
    cut into `samples` strata of equal probability and every stratum is used exactly once."""
    values: Annotated[dict[StrictStr, Distribution], Field(min_length=1)]
    """Path → distribution, for example `parameters.EI: {type: uniform, low: 50, high: 150}`."""


class Sweep(StrictModel):
    """Cases to run: the Cartesian product of the blocks given (the last varies fastest):
    each `grid` axis, then `zip`, `random` and `cases`. Paths are those of `--set`."""

    grid: dict[StrictStr, Values] = {}
    """Path → values; every combination of the axes is a case."""
    zip: dict[StrictStr, Annotated[list[Scalar], Field(min_length=1)]] = {}
    """Path → list of values, all lists of one length, advanced together (paired values)."""
    random: Optional[RandomSamples] = None
    """Seeded random samples (uniform, log-uniform or normal; independent or Latin hypercube)."""
    cases: list[dict[StrictStr, Scalar]] = []
    """An explicit list of cases, each a mapping path → value (all with the same paths)."""

    @field_validator("cases")
    @classmethod
    def _same_paths(cls, cases):
        if cases:
            first = set(cases[0])
            if not first:
                raise ValueError("a case must set at least one path")
            for n, case in enumerate(cases[1:], 1):
                if set(case) != first:
                    raise ValueError(
                        f"case {n} sets {sorted(case)} but case 0 sets {sorted(first)}: "
                        "every case must set the same paths"
                    )
        return cases

    @field_validator("zip")
    @classmethod
    def _same_length(cls, columns):
        lengths = {path: len(values) for path, values in columns.items()}
        if len(set(lengths.values())) > 1:
            shown = ", ".join(f"{path}: {n}" for path, n in lengths.items())
            raise ValueError(f"zipped lists must have the same length, got {shown}")
        return columns

    @model_validator(mode="after")
    def _paths(self):
        seen: dict[str, str] = {}
        blocks = [
            ("grid", self.grid),
            ("zip", self.zip),
            ("random", self.random.values if self.random else {}),
            ("cases", self.cases[0] if self.cases else {}),
        ]
        for block, paths in blocks:
            for path in paths:
                try:
                    parts = parse_path(path)
                except ValueError as exc:
                    raise ValueError(f"{block}: '{path}' is not a --set path: {exc}") from None
                if tuple(parts[:2]) in (*EXECUTION, ("output", "checkpoint")):
                    raise ValueError(
                        f"{block}: '{path}' cannot be swept: it sets how a case runs, not what it "
                        "computes (give it to every case with --set)"
                    )
                if parts[0] in FORBIDDEN_ROOTS or parts[:2] == ["output", "path"]:
                    raise ValueError(
                        f"{block}: '{path}' cannot be swept (each case's output path is set by the sweep)"
                        if parts[0] == "output"
                        else f"{block}: '{path}' cannot be swept"
                    )
                key = normal_path(path)
                if key in seen:
                    raise ValueError(f"'{path}' is swept twice (in {seen[key]} and {block})")
                seen[key] = block
        if not seen:
            raise ValueError("the sweep declares no values: give grid, zip, random or cases")
        return self

    def paths(self) -> list[str]:
        """The swept paths, in the order of the blocks."""
        return [
            *self.grid,
            *self.zip,
            *(self.random.values if self.random else {}),
            *(self.cases[0] if self.cases else {}),
        ]
