"""Summary metrics of one run, from its netCDF file (the frames the run wrote).

Read with netCDF4 directly, only the variables a metric needs: a few milliseconds per
case, where opening the file with xarray would cost more than a small run.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..scenario.metrics import GLOBAL_METRICS, POINT_METRICS, ROTATIONAL_METRICS, Metric

_ELEMENT_IDS = {**{k: "point_id" for k in POINT_METRICS}, "spring_force": "spring_id",
                "spring_elongation": "spring_id", "spring_damage": "spring_id",
                **{k: "rotational_spring_id" for k in ROTATIONAL_METRICS}}


def compute(metrics: list[Metric], path: Path) -> dict[str, float | None]:
    """Metric name → value (None where it has none)."""
    if not metrics:
        return {}
    import netCDF4

    with netCDF4.Dataset(path) as ds:
        ds.set_auto_mask(False)
        time = np.asarray(ds["time"][:], dtype=float)
        reader = _Reader(ds)
        return {m.name: _reduce(m, time, reader.series(m)) for m in metrics}


class _Reader:
    def __init__(self, ds):
        self.ds, self.cache = ds, {}

    def var(self, name: str) -> np.ndarray:
        if name not in self.cache:
            self.cache[name] = np.asarray(self.ds[name][:], dtype=float)
        return self.cache[name]

    def index(self, labels: str, at: str) -> int:
        ids = [str(v) for v in self.ds[labels][:]]
        return ids.index(at)

    def series(self, metric: Metric) -> np.ndarray:
        """(frames,) for one element or a global quantity, else (frames, elements)."""
        v = metric.variable
        if v in GLOBAL_METRICS:
            if v == "total_energy":
                return self.var("kinetic_energy") + self.var("elastic_energy")
            return self.var(v)
        column = slice(None) if metric.at is None else self.index(_ELEMENT_IDS[v], metric.at)
        if v in ("displacement", "displacement_x", "displacement_y"):
            dx = self.var("x")[:, column] - self.var("node_x")[column]
            dy = self.var("y")[:, column] - self.var("node_y")[column]
            return {"displacement": np.hypot(dx, dy), "displacement_x": dx, "displacement_y": dy}[v]
        if v == "speed":
            return np.hypot(self.var("vx")[:, column], self.var("vy")[:, column])
        return self.var(v)[:, column]


def _reduce(metric: Metric, time: np.ndarray, values: np.ndarray) -> float | None:
    how = metric.reduce
    if values.ndim == 2:  # over all elements: the extreme the reduction looks for, per frame
        if values.shape[1] == 0:
            return None
        if how in ("max_abs", "time_of_max_abs"):
            values = np.abs(values).max(axis=1)
        elif how in ("min", "time_of_min", "first_time_below"):
            values = values.min(axis=1)
        else:
            values = values.max(axis=1)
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
