"""Summary metrics of one run (the scenario's `metrics:`), from its netCDF frames.

One computation for every place that needs it: `fydik run` (and `simulate`) at the end of
the run, on the file it is writing, to store them in it and print them; a sweep to put
them in its manifest, also for metrics declared after its cases ran. Read with netCDF4,
only the variables a metric needs, one element's column where the metric names it, else
a block of frames at a time: a few milliseconds for a small run, and bounded memory for a
large one.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .scenario.metrics import GLOBAL_METRICS, POINT_METRICS, ROTATIONAL_METRICS, Metric
from .scenario.words import listing
from .variables import TABLE

_ELEMENT_IDS = {
    **{k: "point_id" for k in POINT_METRICS},
    "spring_force": "spring_id",
    "spring_elongation": "spring_id",
    "spring_damage": "spring_id",
    **{k: "rotational_spring_id" for k in ROTATIONAL_METRICS},
}
_KINDS = {"point_id": "point", "spring_id": "spring", "rotational_spring_id": "rotational spring"}
UNITS = {
    **{v.name: v.units for v in TABLE if v.dim is not None},
    "displacement": "m",
    "displacement_x": "m",
    "displacement_y": "m",
    "speed": "m s-1",
    **dict.fromkeys(GLOBAL_METRICS, "J"),
}
"""Units of each metric variable (as in the file; times of an event are in s)."""
BLOCK_VALUES = 1 << 20
"""Values read at once for an extreme over all elements (8 MB of float64)."""


def compute(metrics: list[Metric], path: Path) -> dict[str, float | None]:
    """Metric name → value (None where it has none), from the file at `path`."""
    if not metrics:
        return {}
    import netCDF4

    with netCDF4.Dataset(path) as ds:
        ds.set_auto_mask(False)
        return compute_in(metrics, ds)


def compute_in(metrics: list[Metric], ds) -> dict[str, float | None]:
    """As `compute`, from a netCDF4.Dataset already open (the runner's, before it closes)."""
    time = np.asarray(ds["time"][:], dtype=float)
    reader = _Reader(ds)
    return {m.name: _reduce(m, time, reader.series(m)) for m in metrics}


def units(metric: Metric) -> str:
    """The units of a metric's value: its variable's, or s for the times of an event."""
    return "s" if metric.reduce.startswith(("time_of", "first_time")) else UNITS[metric.variable]


def describe(metric: Metric) -> str:
    """'max_abs of spring_force over all springs', 'final y at point p3', … (a long_name)."""
    ids = _ELEMENT_IDS.get(metric.variable)
    level = f" {metric.threshold:g} {UNITS[metric.variable]}" if metric.threshold is not None else ""
    if metric.sum:
        chosen = metric.elements()
        over = f"all {_KINDS[ids]}s" if chosen is None else f"{_KINDS[ids]}s {listing(chosen, 3)}"
        return f"{metric.reduce}{level} of the sum of {metric.variable} over {over}"
    where = (
        ""
        if ids is None
        else f" at {_KINDS[ids]} {metric.at}"
        if metric.at is not None
        else f" over all {_KINDS[ids]}s"
    )
    return f"{metric.reduce}{level} of {metric.variable}{where}"


class _Reader:
    def __init__(self, ds):
        self.ds, self.cache, self.indices = ds, {}, {}

    def var(self, name: str) -> np.ndarray:
        """A whole variable (for the small ones: energies, initial coordinates)."""
        if name not in self.cache:
            self.cache[name] = np.asarray(self.ds[name][:], dtype=float)
        return self.cache[name]

    def index(self, labels: str, at: str) -> int:
        if labels not in self.indices:
            self.indices[labels] = {str(v): n for n, v in enumerate(self.ds[labels][:])}
        return self.indices[labels][at]

    def values(self, v: str, frames: slice, column) -> np.ndarray:
        """The metric variable `v` of the frames and elements given (a column or a slice)."""
        if v in ("displacement", "displacement_x", "displacement_y"):
            dx = np.asarray(self.ds["x"][frames, column], dtype=float) - self.var("node_x")[column]
            dy = np.asarray(self.ds["y"][frames, column], dtype=float) - self.var("node_y")[column]
            return {"displacement": np.hypot(dx, dy), "displacement_x": dx, "displacement_y": dy}[v]
        if v == "speed":
            return np.hypot(
                np.asarray(self.ds["vx"][frames, column], dtype=float),
                np.asarray(self.ds["vy"][frames, column], dtype=float),
            )
        if v == "spring_damage" and v not in self.ds.variables:
            # no spring has a history-dependent law (nothing is written): none is ever damaged
            whole = (self.ds.dimensions["time"].size, self.ds.dimensions["spring"].size)
            return np.zeros(np.broadcast_to(0.0, whole)[frames, column].shape)
        return np.asarray(self.ds[v][frames, column], dtype=float)

    def series(self, metric: Metric) -> np.ndarray:
        """(frames,): the variable of one element or a global quantity, or over all elements
        the extreme the reduction looks for, per frame."""
        v = metric.variable
        if v in GLOBAL_METRICS:
            if v == "total_energy":
                return self.var("kinetic_energy") + self.var("elastic_energy")
            return self.var(v)
        frames = self.ds.dimensions["time"].size
        if metric.at is not None and not metric.sum:
            return self.values(v, slice(None), self.index(_ELEMENT_IDS[v], metric.at))
        if metric.at is not None:  # a sum over the elements named
            columns = sorted({self.index(_ELEMENT_IDS[v], a) for a in metric.elements()})
            return self.values(v, slice(None), columns).sum(axis=1)
        elements = self.ds.dimensions[self.ds[_ELEMENT_IDS[v]].dimensions[0]].size
        rows = max(1, BLOCK_VALUES // max(1, elements))
        per_frame = (
            (lambda values: values.sum(axis=1)) if metric.sum else (lambda values: _extreme(metric.reduce, values))
        )
        return np.concatenate(
            [per_frame(self.values(v, slice(a, min(a + rows, frames)), slice(None))) for a in range(0, frames, rows)]
            or [np.zeros(0)]
        )


def _extreme(how: str, values: np.ndarray) -> np.ndarray:
    """Per frame, over all elements: the extreme that the reduction `how` looks for."""
    if values.shape[1] == 0:
        return np.full(values.shape[0], np.nan)
    if how in ("max_abs", "time_of_max_abs"):
        return np.abs(values).max(axis=1)
    if how in ("min", "time_of_min", "first_time_below"):
        return values.min(axis=1)
    return values.max(axis=1)


def _reduce(metric: Metric, time: np.ndarray, values: np.ndarray) -> float | None:
    how = metric.reduce
    if values.size == 0:
        return None
    if how == "final":
        result = values[-1]
    elif how == "initial":
        result = values[0]
    elif how == "mean":
        result = values.mean()
    elif how == "max":
        result = values.max()
    elif how == "min":
        result = values.min()
    elif how == "max_abs":
        result = np.abs(values).max()
    elif how == "time_of_max":
        result = time[np.argmax(values)]
    elif how == "time_of_min":
        result = time[np.argmin(values)]
    elif how == "time_of_max_abs":
        result = time[np.argmax(np.abs(values))]
    else:
        crossed = values > metric.threshold if how == "first_time_above" else values < metric.threshold
        hits = np.flatnonzero(crossed)
        if hits.size == 0:
            return None
        result = time[hits[0]]
    result = float(result)
    return result if math.isfinite(result) else None
