"""A run that writes no file (`output.file: false`): its frames kept in memory, for its metrics.

Big sweeps of small cases often want only each case's summary numbers: a result file per
case costs more than the integration (creating it, writing and syncing its frames). This
writer stands in for output.NetcdfWriter in the runner: it keeps the frames the metrics read
as numpy blocks and offers them to measure.compute_in as the netCDF4 dataset it reads
(variables indexed by [frames, columns], dimensions with a size), so the metrics are the
same numbers a file would give. Nothing is written, so there is nothing to resume.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .compile import CompiledScene
from .frames import scene_sizes
from .variables import in_groups, layout


@dataclass(frozen=True)
class _Dimension:
    size: int


class _Variable:
    def __init__(self, values: np.ndarray, dimensions: tuple[str, ...]):
        self.values, self.dimensions = values, dimensions

    def __getitem__(self, key):
        return self.values[key]


class MemoryDataset:
    """What measure.compute_in reads of a result: `ds[name][...]`, `ds.variables`, `ds.dimensions`."""

    def __init__(self, variables: dict[str, _Variable], sizes: dict[str, int]):
        self.variables = variables
        self.dimensions = {name: _Dimension(size) for name, size in sizes.items()}

    def __getitem__(self, name: str) -> _Variable:
        return self.variables[name]

    def setncatts(self, attributes: dict) -> None:
        """Attributes of the run (its step counts): a file would keep them; here they go."""


class MemoryWriter:
    """output.NetcdfWriter's part that the runner uses, keeping the frames in memory."""

    partial = None
    """No partial file: nothing to keep after a failure, nothing to resume."""

    def __init__(self, compiled: CompiledScene, groups):
        self.compiled = compiled
        self.variables = [v for v in in_groups(groups) if v.present(scene_sizes(compiled))]
        self.columns = layout(scene_sizes(compiled))
        self.blocks: list[tuple[np.ndarray, dict[str, np.ndarray]]] = []
        self.frames = 0
        self.digest = None
        self._dataset: MemoryDataset | None = None

    def append(self, frames) -> None:
        """Keep a block of frames (copies: the runner reuses its buffer)."""
        if frames.time.size == 0:
            return
        values = {}
        for v in self.variables:
            field, start, stop = self.columns[v.name]
            block = getattr(frames, field)
            values[v.name] = block[:, start:stop].copy() if v.dim is not None else block[:, start].copy()
        self.blocks.append((frames.time.copy(), values))
        self.frames += frames.time.size
        self._dataset = None

    def append_events(self, *args, **kwargs) -> None:
        """Events have no metric: not kept."""

    def sync(self) -> None:
        """Nothing to make durable."""

    @property
    def ds(self) -> MemoryDataset:
        """The frames so far as the dataset measure.compute_in reads (built once per block
        appended: the runner asks for it more than once at the end)."""
        if self._dataset is None:
            self._dataset = self._build()
        return self._dataset

    def _build(self) -> MemoryDataset:
        c = self.compiled
        dims = {"point": c.n_points, "spring": len(c.spring_ids), "rotational_spring": len(c.rotational_ids)}
        time = np.concatenate([t for t, _ in self.blocks]) if self.blocks else np.zeros(0)
        variables = {"time": _Variable(time, ("time",))}
        for v in self.variables:
            stacked = [values[v.name] for _, values in self.blocks]
            width = (dims[v.dim],) if v.dim is not None else ()
            data = np.concatenate(stacked) if stacked else np.zeros((0, *width))
            variables[v.name] = _Variable(data, ("time", v.dim) if v.dim is not None else ("time",))
        labels = (("point_id", c.point_ids, "point"), ("spring_id", c.spring_ids, "spring"))
        for name, ids, dim in (*labels, ("rotational_spring_id", c.rotational_ids, "rotational_spring")):
            variables[name] = _Variable(np.array(ids, dtype=object), (dim,))
        n = c.n_points
        variables["node_x"] = _Variable(c.initial_state[:n].copy(), ("point",))
        variables["node_y"] = _Variable(c.initial_state[n : 2 * n].copy(), ("point",))
        return MemoryDataset(variables, {"time": time.size, **dims})

    def write_metrics(self, values, attributes) -> None:
        """The metrics are the result: returned by the run, nowhere to store them."""

    def finish(self) -> None:
        """No file to move into place."""
        return None

    def abandon(self, status: str) -> None:
        return None
