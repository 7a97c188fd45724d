"""A file of `fydik modes` as the viewer's frame source: each mode shape animated over one
cycle, the modes offered as the cases of a sweep (so the page's case picker chooses the mode
and its metric panel draws the frequencies or load factors against the mode number).

A mode's frames are the linearised motion x(t) = x0 + A·sin(2π t / T)·φ at `FRAMES` times
over one cycle (the playback loops): T is the mode's period 2π/ω for a natural mode, and one
second for a buckling mode, a rigid-body or an unstable one (no period). The amplitude A makes
the largest point displacement `AMPLITUDE` of the structure's size (the page's magnification
scales it further). The springs are coloured by their linearised elongation
(u_j − u_i)·e_ij, e_ij the spring's direction in the state linearised about.
"""

from __future__ import annotations

import math
import threading
from pathlib import Path

import numpy as np

from ..plot import is_modes_file
from .source import SourceError, SourceState

FRAMES = 48
"""Frames per cycle (the last one before the cycle closes, so that looping repeats none)."""
AMPLITUDE = 0.1
"""The largest point displacement of a shape, as a fraction of the structure's size."""


class ModeSource:
    """`fydik view modes.nc`: the FrameSource of a modes file (finished: it never changes)."""

    follow = False

    def __init__(self, path: str | Path, case: int | None = None):
        from .. import open_result

        self.path = Path(path)
        try:
            with open_result(self.path) as ds:
                ds.load()
                self._file = ds
        except (OSError, RuntimeError, ValueError) as exc:
            raise SourceError(f"cannot read {self.path}: {exc}") from None
        if not is_modes_file(self._file):
            raise SourceError(f"{self.path} is not a file of fydik modes")
        self.modes = [int(m) for m in self._file["mode"].values]
        if not self.modes:
            raise SourceError(f"{self.path} holds no modes")
        self.case = case if case is not None else self.modes[0]
        self._lock = threading.Lock()
        self._built: dict[int, object] = {}
        self._state = SourceState(FRAMES, "complete", str(self.path), 0)

    # --- the FrameSource interface ---------------------------------------------------

    def refresh(self, force: bool = False) -> SourceState:
        return self._state

    def wait(self, state: SourceState, timeout: float) -> SourceState:
        return self._state

    def dataset(self, case: int | None = None):
        """The animated shape of mode `case` (its number; default the one chosen) as a result
        dataset: time, x, y, spring_elongation, the points and springs."""
        mode = self.case if case is None else int(case)
        if mode not in self.modes:
            raise ValueError(f"no mode {mode} in {self.path} (it has {self.modes[0]} to {self.modes[-1]})")
        with self._lock:
            if mode not in self._built:
                self._built[mode] = self._animated(mode)
            return self._built[mode]

    def sweep(self):
        """The modes as a sweep's cases: the mode number swept, its frequencies or load factor
        as the per-case numbers."""
        import xarray as xr

        ds = self._file
        numbers = [
            name
            for name in ("frequency", "angular_frequency", "load_factor", "effective_mass_x", "effective_mass_y")
            if name in ds.variables
        ]
        return xr.Dataset(
            {name: ("case", np.asarray(ds[name].values, float), dict(ds[name].attrs)) for name in numbers},
            coords={"case": ("case", self.modes), "mode": ("case", self.modes, {"fydik_path": "mode"})},
        )

    def read(self, names: list[str], start: int, stop: int, case: int | None = None) -> dict[str, np.ndarray]:
        ds = self.dataset(case)
        return {name: np.asarray(ds[name].values[start:stop], dtype=np.float32) for name in names}

    def close(self):
        pass

    # --- the frames ------------------------------------------------------------------

    def _period(self, mode: int) -> float:
        ds = self._file.sel(mode=mode)
        if "angular_frequency" not in ds.variables:
            return 1.0
        omega = float(ds["angular_frequency"])
        rigid = "rigid_body" in ds.variables and bool(ds["rigid_body"])
        return 2 * math.pi / omega if omega > 0 and not rigid else 1.0

    def _animated(self, mode: int):
        import xarray as xr

        ds = self._file
        x0, y0 = np.asarray(ds["node_x"].values, float), np.asarray(ds["node_y"].values, float)
        shape = ds.sel(mode=mode)
        ux, uy = np.asarray(shape["mode_x"].values, float), np.asarray(shape["mode_y"].values, float)
        size = max(np.ptp(x0), np.ptp(y0)) if x0.size else 0.0
        largest = float(np.sqrt(ux * ux + uy * uy).max()) if ux.size else 0.0
        scale = AMPLITUDE * (size or 1.0) / largest if largest > 0 else 0.0
        period = self._period(mode)
        t = np.arange(FRAMES) * period / FRAMES
        wave = np.sin(2 * math.pi * np.arange(FRAMES) / FRAMES)[:, None] * scale
        variables = {
            "x": (("time", "point"), x0 + wave * ux, {"units": "m", "long_name": "x of the mass point"}),
            "y": (("time", "point"), y0 + wave * uy, {"units": "m", "long_name": "y of the mass point"}),
        }
        for name in ("point_id", "node_x", "node_y", "point_support"):
            if name in ds.variables:
                variables[name] = (ds[name].dims, ds[name].values, dict(ds[name].attrs))
        if "spring_points" in ds.variables:
            springs = np.asarray(ds["spring_points"].values, dtype=np.int64)
            i, j = springs[:, 0], springs[:, 1]
            dx, dy = x0[j] - x0[i], y0[j] - y0[i]
            length = np.hypot(dx, dy)
            length[length == 0] = 1.0
            elongation = ((ux[j] - ux[i]) * dx + (uy[j] - uy[i]) * dy) / length
            variables["spring_points"] = (ds["spring_points"].dims, springs, dict(ds["spring_points"].attrs))
            variables["spring_elongation"] = (
                ("time", "spring"),
                wave * elongation,
                {"units": "m", "long_name": "linearised spring elongation of the mode shape"},
            )
        what = self._caption(mode)
        animated = xr.Dataset(
            {name: xr.Variable(dims, values, attrs) for name, (dims, values, attrs) in variables.items()},
            coords={"time": ("time", t, {"units": "s", "long_name": "time over one cycle of the shape"})},
        )
        animated.attrs = {"title": what, "source": str(self.path), "fydik_view_color": "elongation"}
        return animated

    def _caption(self, mode: int) -> str:
        shape = self._file.sel(mode=mode)
        if self._file.attrs.get("analysis") == "buckling":
            return f"buckling mode {mode}: load factor {float(shape['load_factor']):.6g}"
        hertz = float(shape["frequency"])
        rigid = "rigid_body" in shape.variables and bool(shape["rigid_body"])
        kind = "rigid-body mode" if rigid else "unstable mode" if hertz < 0 else "natural mode"
        return f"{kind} {mode}: {hertz:.6g} Hz"
