"""What the page is told about a result: the structure, the quantities it can colour and
plot, supports, loads and breaks (`describe`), and what it asks for later: frames as
binary float32 blocks (`frame_block`), one element's time history (`element_history`),
the energies with the balance residual (`energies`), a fixed colour scale (`Scales`), and
a collected sweep's cases and metrics (`sweep_summary`).

Everything is read as `plot.py` reads it (its functions, its colour maps), so that the
viewer and `fydik plot` agree.
"""

from __future__ import annotations

import math

import numpy as np

from .. import plot
from ..plot import (
    ELEMENTS,
    HISTORY,
    SPRING_COLORS,
    HistorySpec,
    PlotError,
    break_events,
    connectivity,
    element_ids,
    energy_balance,
    initial_positions,
    seconds,
    stored_scenario,
    supports,
)

COLORS = {  # quantity -> (variable, label, signed, what it colours)
    **{name: (*spec, "spring") for name, spec in SPRING_COLORS.items()},
    "moment": ("moment", "moment of rotational spring", True, "rotational"),
}
FRAME_LIMIT = 64 << 20
"""Most bytes one /frames answer carries (the page asks for blocks well below it)."""


def _finite(values) -> list:
    """A JSON-safe list (NaN and inf as None)."""
    array = np.asarray(values, float)
    return [None if not math.isfinite(v) else v for v in array.tolist()]


def colormap(cmap, n: int = 256) -> list[list[int]]:
    return (np.asarray(cmap(np.linspace(0.0, 1.0, n)))[:, :3] * 255).round().astype(int).tolist()


def support_points(ds) -> dict[str, list[int]]:
    """Point indices by kind of support ("fixed", "partly fixed", "prescribed", as
    `plot.supports` names them), from the file's `point_support`; a file written before it
    has them from its stored scenario (`plot.supports`, slow for large scenes)."""
    if "point_support" not in ds.variables:
        return {kind: points.tolist() for kind, points in supports(ds).items()}
    flags = np.asarray(ds["point_support"].values).astype(int)
    moved, both, any_held = (flags & 8) != 0, (flags & 3) == 3, (flags & 7) != 0
    kinds = {"fixed": ~moved & both, "partly fixed": ~moved & any_held & ~both, "prescribed": moved}
    return {kind: np.flatnonzero(chosen).tolist() for kind, chosen in kinds.items() if chosen.any()}


def loads(ds) -> dict:
    """The loads by point index (their force vectors summed, nominal), from the file's
    `load_fx`, `load_fy`; a file written before them has them from its stored scenario."""
    if "load_fx" in ds.variables:
        fx, fy = (np.asarray(ds[name].values, float) for name in ("load_fx", "load_fy"))
        points = np.flatnonzero((fx != 0) | (fy != 0))
        return {"points": points.tolist(), "fx": fx[points].tolist(), "fy": fy[points].tolist()}
    loaded = stored_scenario(ds) if "point_support" not in ds.variables else None  # new files: no loads
    forces: dict[int, list[float]] = {}
    if loaded is not None:
        index = {pid: i for i, pid in enumerate(element_ids(ds, "point"))}
        for load in loaded.scenario.loads:
            i = index.get(str(load.point))
            if i is not None and load.force is not None:
                entry = forces.setdefault(i, [0.0, 0.0])
                entry[0] += float(load.force[0])
                entry[1] += float(load.force[1])
    points = sorted(forces)
    return {"points": points, "fx": [forces[i][0] for i in points], "fy": [forces[i][1] for i in points]}


def frame_variables(ds) -> dict[str, str]:
    """The per-frame variables the page can ask for, with their dimension."""
    found = {}
    for name, var in ds.data_vars.items():
        if var.dims[:1] == ("time",) and len(var.dims) == 2 and var.dims[1] in ("point", "spring", "rotational_spring"):
            found[name] = var.dims[1]
    return found


def describe(ds, state, light: bool = False) -> dict:
    """The page's description of the result (JSON): everything but the frames; `light`:
    only what grows while a run goes on (frames, times, breaks, status)."""
    for needed in ("x", "y"):
        if needed not in ds.variables:
            raise PlotError(
                f"the viewer needs '{needed}' (positions), which the file does not have: add "
                "'position' to output.variables"
            )
    frames = state.frames
    t = seconds(ds)[:frames]
    x0, y0 = initial_positions(ds)
    variables = frame_variables(ds)
    colors = {}
    for quantity, (name, label, signed, kind) in COLORS.items():
        if name in variables:
            units = ds[name].attrs.get("units", "")
            colors[quantity] = {
                "variable": name,
                "label": label,
                "signed": signed,
                "kind": kind,
                "units": "" if units == "1" else units,
            }
    histories = {
        kind: [q for q, name in quantities.items() if name is None and "x" in variables or name in variables]
        for kind, quantities in HISTORY.items()
    }
    try:
        breaks = break_events(ds)
    except PlotError:
        breaks = []
    growing = {
        "status": state.status,
        "generation": state.generation,
        "frames": frames,
        "time": _finite(t),
        "breaks": [[float(time), int(kind), int(element)] for time, kind, element in breaks],
    }
    if light:
        return growing
    marked = support_points(ds)
    default = ds.attrs.get("fydik_view_color") or plot.default_color(ds)  # (set by view/modeshapes.py)
    has_energy = all(name in ds.variables for name in plot.ENERGY_REQUIRED)
    return {
        "title": str(ds.attrs.get("title", "") or "result"),
        "path": state.path,
        "points": {"count": len(x0), "ids": element_ids(ds, "point"), "x0": _finite(x0), "y0": _finite(y0)},
        "springs": {
            "count": int(ds.sizes.get("spring", 0)),
            "ids": element_ids(ds, "spring"),
            "points": connectivity(ds, "spring_points", 2).ravel().tolist(),
        },
        "rotational": {
            "count": int(ds.sizes.get("rotational_spring", 0)),
            "ids": element_ids(ds, "rotational"),
            "points": connectivity(ds, "rotational_spring_points", 3).ravel().tolist(),
        },
        "variables": variables,
        "units": {
            name: ("" if ds[name].attrs.get("units", "") == "1" else str(ds[name].attrs.get("units", "")))
            for name in variables
        },
        "colors": colors,
        "default_color": default if default in colors else "none",
        "damage": {"spring": "spring_damage" in variables, "rotational": "rotational_damage" in variables},
        "histories": histories,
        "supports": marked,
        "loads": loads(ds),
        **growing,
        "energy": has_energy,
        "colormaps": {"diverging": colormap(plot.DIVERGING), "damage": colormap(plot.DAMAGE)},
    }


def frame_block(ds, names: list[str], start: int, stop: int, read) -> bytes:
    """Frames start..stop-1 of the named variables as float32, frame after frame, each frame
    the variables in the order given (`read(names, start, stop)` reads them)."""
    values = read(names, start, stop)
    count = stop - start
    return np.concatenate([values[name].reshape(count, -1) for name in names], axis=1).astype("<f4").tobytes()


def element_history(ds, kind: str, index: int, frames: int) -> dict:
    """Every time history the file has of one element (kind: point, spring, rotational),
    by `plot.history`, as JSON."""
    if kind not in ELEMENTS:
        raise PlotError(f"no such kind of element: {kind}")
    ids = element_ids(ds, kind)
    if not 0 <= index < len(ids):
        raise PlotError(f"no {ELEMENTS[kind][2]} number {index} (there are {len(ids)})")
    ds = ds.isel(time=slice(0, frames))
    series = {}
    for quantity in HISTORY[kind]:
        try:
            values, label = plot.history(ds, HistorySpec(kind, ids[index], quantity))
        except PlotError:
            continue  # not in the file
        series[quantity] = {"label": label, "values": _finite(values)}
    return {"kind": kind, "index": index, "id": ids[index], "time": _finite(seconds(ds)), "series": series}


def energies(ds, frames: int) -> dict:
    """The energies and the balance residual of `fydik plot --energy` (plot.energy_balance)."""
    curves, residual = energy_balance(ds.isel(time=slice(0, frames)))
    return {
        "time": _finite(seconds(ds)[:frames]),
        "curves": {k: _finite(v) for k, v in curves.items()},
        "residual": _finite(residual),
    }


class Scales:
    """The colour scale of each quantity over every frame so far (symmetric about 0 for
    signed quantities, 0..1 for damage, as `plot.color_norm`), grown as frames come."""

    def __init__(self):
        self.known: dict[tuple, tuple[int, float]] = {}

    def top(self, ds, name: str, frames: int, key: tuple) -> float:
        done, top = self.known.get((*key, name), (0, 0.0))
        if done > frames:
            done, top = 0, 0.0
        step = max(1, (16 << 20) // max(1, 8 * int(np.prod(ds[name].shape[1:]))))
        for a in range(done, frames, step):
            values = np.asarray(ds[name].isel(time=slice(a, min(frames, a + step))).values, float)
            finite = values[np.isfinite(values)]
            if finite.size:
                top = max(top, float(np.abs(finite).max()))
        self.known[(*key, name)] = (frames, top)
        return top if top > 0 else 1.0


def sweep_summary(sweep, current: int) -> dict:
    """The swept coordinates of a collected sweep (values per case), its per-case numbers
    (metrics, times) and the case shown."""
    swept = [c for c in sweep.coords if "fydik_path" in sweep[c].attrs]
    numbers = {
        name: {"values": _finite(var.values), "units": str(var.attrs.get("units", ""))}
        for name, var in sweep.data_vars.items()
        if var.dims == ("case",) and var.dtype.kind == "f"
    }
    return {
        "cases": [int(v) for v in sweep["case"].values],
        "current": current,
        "swept": {
            c: {
                "values": [v.item() if hasattr(v, "item") else v for v in sweep[c].values],
                "path": sweep[c].attrs["fydik_path"],
            }
            for c in swept
        },
        "numbers": numbers,
        "status": [str(v) for v in sweep["status"].values] if "status" in sweep.variables else None,
    }
