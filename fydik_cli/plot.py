"""Pictures of a result: the structure at chosen times, time histories, the energy balance.

Every function takes an xarray Dataset (a fydik netCDF file opened with
`fydik_cli.open_result`, or `fydik_cli.simulate`'s result) and returns a matplotlib
`Figure`. Nothing here prints or touches pyplot's global state: the figures are plain
`matplotlib.figure.Figure` objects (save them with `fig.savefig(path)`; they display in a
notebook as they are). Requests the file cannot answer raise `PlotError` naming what is
missing and what the file has.

Variables are read as `output.py` writes them: x, y (time, point); spring_force,
spring_elongation (time, spring); moment, rotation (time, rotational_spring); the energies
(time); the network (`spring_points`, `rotational_spring_points`, `node_x`, `node_y`).
Fracture variables are used when present: `spring_damage`, `rotational_damage` (0 intact
… 1 broken), `spring_plastic_elongation`, `rotational_plastic_rotation`,
`material_dissipation`, and the event list (`event_time`, `event_kind`,
`event_element_type`, `event_element`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import PlotError

try:
    import matplotlib
except ImportError as exc:  # pragma: no cover - exercised only without the extra
    raise ImportError("pictures need matplotlib: pip install 'fydik[plot]'") from exc

from matplotlib.collections import LineCollection
from matplotlib.colors import LinearSegmentedColormap, ListedColormap, Normalize
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

COLORS = ("force", "elongation", "damage", "moment", "none")
BROKEN = ("hide", "mark")
# spring colouring: quantity -> (variable, colour-bar label, signed)
SPRING_COLORS = {
    "force": ("spring_force", "spring force, tension > 0", True),
    "elongation": ("spring_elongation", "spring elongation", True),
    "damage": ("spring_damage", "spring damage (1 = broken)", False),
}
# history quantities: kind -> quantity -> variable (None: computed)
HISTORY = {
    "point": {"x": "x", "y": "y", "vx": "vx", "vy": "vy", "displacement": None},
    "spring": {
        "force": "spring_force",
        "elongation": "spring_elongation",
        "damage": "spring_damage",
        "plastic_elongation": "spring_plastic_elongation",
    },
    "rotational": {
        "moment": "moment",
        "rotation": "rotation",
        "damage": "rotational_damage",
        "plastic_rotation": "rotational_plastic_rotation",
    },
}
KIND_ALIASES = {"point": "point", "spring": "spring", "rotational": "rotational", "rotational_spring": "rotational"}
ELEMENTS = {  # kind -> (dimension, id variable, what it is called)
    "point": ("point", "point_id", "point"),
    "spring": ("spring", "spring_id", "spring"),
    "rotational": ("rotational_spring", "rotational_spring_id", "rotational spring"),
}
# energy balance: stored + dissipated - supplied = its initial value
ENERGY_TERMS = (
    ("kinetic_energy", +1, "kinetic"),
    ("elastic_energy", +1, "elastic"),
    ("damping_dissipation", +1, "damping dissipation"),
    ("material_dissipation", +1, "material dissipation"),
    ("load_work", -1, "work of loads"),
    ("support_work", -1, "work of supports"),
)
ENERGY_REQUIRED = ("kinetic_energy", "elastic_energy", "damping_dissipation", "load_work", "support_work")

# blue (compression) - grey - red (tension): a diverging map whose centre, zero, stays
# visible on white paper (RdBu's white centre would make unloaded springs vanish)
DIVERGING = LinearSegmentedColormap.from_list("fydik_diverging", ["#1f4e9c", "#8e8e8e", "#c0282d"]).with_extremes(
    bad="#8e8e8e"
)
# intact (dark blue) -> broken (orange): plasma without its pale yellow end
_plasma = matplotlib.colormaps["plasma"]
DAMAGE = ListedColormap(_plasma(np.linspace(0.0, 0.82, 256)), name="fydik_damage")
PLAIN = "0.25"
BROKEN_STYLE = {"colors": "0.55", "linestyles": (0, (3, 3)), "alpha": 0.7}


# --- reading the file --------------------------------------------------------------------


def seconds(ds) -> np.ndarray:
    """Frame times in seconds since the start of the run (also for a dataset opened with
    CF time decoding, whose times are datetimes since 1970-01-01)."""
    if "time" not in ds.variables:
        raise PlotError("the file has no 'time': is it a fydik result?")
    t = np.asarray(ds["time"].values)
    if np.issubdtype(t.dtype, np.datetime64):
        return (t - np.datetime64("1970-01-01T00:00:00")) / np.timedelta64(1, "s")
    return t.astype(float)


def one_case(ds, case: str | None = None, name: str = "the file"):
    """The dataset of one case of a collected sweep (`fydik collect`, dimension `case`),
    chosen by `case`: its index in the sweep (`3`), its case id, or its swept values
    (`EI=3e3`, `load_factor=1.2,w0=0.001`, by coordinate name or path); a plain result
    is returned as it is. Without `case`, a sweep is a PlotError that says how to choose."""
    if "case" not in ds.dims:
        if case is not None:
            raise PlotError(f"--case {case}: {name} is one run, not a collected sweep (fydik collect)")
        return ds
    count = ds.sizes["case"]
    swept = [c for c in ds.coords if "fydik_path" in ds[c].attrs]
    how = (
        f"choose one with --case: its index in the sweep ({_index_range(ds)}), its case_id, or its swept "
        f"values ({', '.join(swept) or 'none'}), e.g. --case {int(ds['case'].values[0])}"
        + (f" or --case {_example(ds, swept)}" if swept else "")
    )
    if "x" not in ds.variables:
        raise PlotError(
            f"{name} holds the summaries of {count} cases only (no time histories): draw a case from "
            "its own file in the sweep folder (<case_id>.nc)"
        )
    if case is None:
        raise PlotError(f"{name} is a collected sweep of {count} case{'s' if count != 1 else ''}: {how}")
    matches = _matching_cases(ds, case.strip(), swept)
    if len(matches) != 1:
        if matches:
            shown = ", ".join(str(int(ds["case"].values[k])) for k in matches[:10])
            more = ", ..." if len(matches) > 10 else ""
            raise PlotError(
                f"--case {case} matches {len(matches)} cases ({shown}{more}): give more swept values, "
                f"e.g. --case {_example(ds, swept, matches[0])}"
            )
        raise PlotError(f"--case {case}: no such case in {name}; {how}")
    k = matches[0]
    chosen = ds.isel(case=k)
    label = ", ".join(f"{c}={_shown(chosen[c].values.item())}" for c in swept)
    title = f"{ds.attrs.get('title', '') or 'sweep'}, case {int(chosen['case'])}" + (f" ({label})" if label else "")
    chosen.attrs = {**ds.attrs, "title": title}  # a new dict: isel shares the sweep's own
    return chosen


def _index_range(ds) -> str:
    index = [int(v) for v in ds["case"].values]
    return ", ".join(map(str, index)) if len(index) <= 6 else f"{index[0]} ... {index[-1]}"


def _shown(value) -> str:
    return f"{value:.6g}" if isinstance(value, float) else str(value)


def _example(ds, swept: list[str], k: int = 0) -> str:
    return ",".join(f"{c}={_shown(ds[c].values[k].item())}" for c in swept)


def _matching_cases(ds, case: str, swept: list[str]) -> list[int]:
    positions = range(ds.sizes["case"])
    if case.lstrip("+-").isdigit():
        return [k for k in positions if int(ds["case"].values[k]) == int(case)]
    if "=" not in case:
        ids = [str(v) for v in ds["case_id"].values] if "case_id" in ds.variables else []
        return [k for k in positions if ids[k] == case]
    by_path = {ds[c].attrs["fydik_path"]: c for c in swept}
    chosen = list(positions)
    for condition in case.split(","):
        key, _, text = (part.strip() for part in condition.partition("="))
        coordinate = key if key in swept else by_path.get(key)
        if coordinate is None:
            raise PlotError(
                f"--case {case}: '{key}' is not a swept value of the sweep (swept: {', '.join(swept) or 'none'})"
            )
        values = ds[coordinate].values
        chosen = [k for k in chosen if _equal(values[k].item(), text)]
    return chosen


def _equal(value, text: str) -> bool:
    """A swept value against its text: numbers to 1e-9 (3e3 is 3000.0), true/false for flags."""
    word = text.lower()
    if word in ("true", "false") and isinstance(value, (bool, int)):
        return bool(value) == (word == "true")
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        try:
            wanted = float(text)
        except ValueError:
            return False
        return value == wanted or math.isclose(value, wanted, rel_tol=1e-9)
    return str(value) == text


def time_variables(ds) -> list[str]:
    return [name for name, var in ds.data_vars.items() if "time" in var.dims]


def _require(ds, name: str, asked: str):
    if name not in ds.variables:
        dim = (
            "spring"
            if name.startswith("spring_")
            else "rotational_spring"
            if name.startswith("rotational_") or name in ("moment", "rotation")
            else None
        )
        if dim is not None and not ds.sizes.get(dim, 0):
            what = dim.replace("_", " ")
            raise PlotError(f"{asked}: the structure has no {what}s, so the file has no '{name}'")
        have = ", ".join(time_variables(ds)) or "none"
        raise PlotError(
            f"{asked}: the file has no '{name}' (its time-dependent variables: {have}; "
            f"output.variables of the scenario selects what is written)"
        )
    return ds[name]


def frame_indices(ds, times=None) -> list[int]:
    """The frames nearest to the given times (s); default the first and the last frame."""
    t = seconds(ds)
    if t.size == 0:
        raise PlotError("the file has no frames")
    if not times:
        return [0] if t.size == 1 else [0, t.size - 1]
    tolerance = 0.5 * (t[-1] - t[0]) / max(t.size - 1, 1) + 1e-12 * max(abs(t[-1]), 1.0)
    frames = []
    for wanted in times:
        if not (t[0] - tolerance <= wanted <= t[-1] + tolerance):
            raise PlotError(f"--time {wanted:g}: the file covers t = {t[0]:g} to {t[-1]:g} s")
        frames.append(int(np.argmin(np.abs(t - wanted))))
    return frames


def default_color(ds) -> str:
    """damage when the file has fracture variables, else force, else none."""
    for quantity in ("damage", "force"):
        if SPRING_COLORS[quantity][0] in ds.variables:
            return quantity
    return "none"


def _choice(value, options, option):
    if value not in options:
        raise PlotError(f"{option} {value}: choose one of {', '.join(options)}")
    return value


def initial_positions(ds):
    """The points' initial coordinates (node_x, node_y; else the first frame)."""
    if "node_x" in ds.variables and "node_y" in ds.variables:
        return np.asarray(ds["node_x"].values, float), np.asarray(ds["node_y"].values, float)
    return np.asarray(ds["x"].isel(time=0).values, float), np.asarray(ds["y"].isel(time=0).values, float)


def connectivity(ds, name: str, width: int) -> np.ndarray:
    """spring_points or rotational_spring_points as indices from 0 (none: an empty array)."""
    if name in ds.variables:
        values = np.asarray(ds[name].values, dtype=np.int64)
        return values - int(ds[name].attrs.get("start_index", 0))
    return np.zeros((0, width), dtype=np.int64)


def element_ids(ds, kind: str) -> list[str]:
    """The scenario's ids of the points, springs or rotational springs (kind as in ELEMENTS)."""
    dim, name, _ = ELEMENTS[kind]
    if name in ds.variables:
        return [str(v) for v in ds[name].values]
    return [str(i) for i in range(ds.sizes.get(dim, 0))]


def stored_scenario(ds):
    """The scenario the file was made from (`fydik_scenario` with `fydik_overrides`,
    validated again), or None when it is absent or no longer valid (a file from another
    fydik version): for decorations (supports, loads), never a reason to fail."""
    text = ds.attrs.get("fydik_scenario")
    if not text:
        return None
    from .scenario import load_text

    overrides = [line for line in str(ds.attrs.get("fydik_overrides", "")).split("\n") if line.strip()]
    for attempt in (overrides, []):
        try:
            return load_text(str(text), attempt)
        except Exception:  # noqa: BLE001 - a best-effort decoration, never a reason to fail
            continue
    return None


def supports(ds) -> dict[str, np.ndarray]:
    """Point indices by support kind ("fixed": x and y held; "partly fixed"; "prescribed"),
    read from the scenario stored in the file's attributes. The netCDF file does not carry
    supports as variables, so this re-validates `fydik_scenario` with `fydik_overrides`;
    when that is absent or fails (a file from another fydik version), nothing is marked."""
    loaded = stored_scenario(ds) if "point_id" in ds.variables else None
    if loaded is None:
        return {}
    index = {pid: i for i, pid in enumerate(element_ids(ds, "point"))}
    kinds: dict[str, list[int]] = {"fixed": [], "partly fixed": [], "prescribed": []}
    columns = loaded.topology.points  # YAML points, table rows and generated points alike
    for n, pid in enumerate(loaded.topology.point_ids):
        i = index.get(str(pid))
        if i is None:
            continue
        held = columns.fixed[n]
        if columns.prescribed.get(n):
            kinds["prescribed"].append(i)
        elif held[0] and held[1]:
            kinds["fixed"].append(i)
        elif held.any():
            kinds["partly fixed"].append(i)
    return {kind: np.array(points, dtype=np.int64) for kind, points in kinds.items() if points}


def break_events(ds) -> list[tuple[float, int, int]]:
    """(time, element type 0 spring / 1 rotational spring, element index) of every break."""
    names = ("event_time", "event_kind", "event_element_type", "event_element")
    missing = [name for name in names if name not in ds.variables]
    if missing:
        raise PlotError(
            f"--events: the file has no event list (no {', '.join(missing)}); it is written by scenarios with fracture"
        )
    kind = ds["event_kind"]
    code = 2
    meanings = str(kind.attrs.get("flag_meanings", "")).split()
    values = np.atleast_1d(kind.attrs.get("flag_values", []))
    if "break" in meanings and len(values) == len(meanings):
        code = int(values[meanings.index("break")])
    kinds = np.asarray(kind.values).astype(int)
    chosen = kinds == code
    elements = np.asarray(ds["event_element"].values).astype(int) - int(ds["event_element"].attrs.get("start_index", 0))
    return list(
        zip(
            np.asarray(ds["event_time"].values, float)[chosen].tolist(),
            np.asarray(ds["event_element_type"].values).astype(int)[chosen].tolist(),
            elements[chosen].tolist(),
        )
    )


# --- the structure -----------------------------------------------------------------------


@dataclass
class StructureStyle:
    """What a structure view shows; `resolve` checks it against the file."""

    color: str | None = None
    broken: str | None = None
    scale: float = 1.0
    events: bool = False

    def resolve(self, ds) -> StructureStyle:
        color = default_color(ds) if self.color is None else _choice(self.color, COLORS, "--color")
        broken = "mark" if self.broken is None else _choice(self.broken, BROKEN, "--broken")
        if not (math.isfinite(self.scale) and self.scale > 0):
            raise PlotError(f"--scale {self.scale:g}: must be a positive number")
        if color in SPRING_COLORS:
            _require(ds, SPRING_COLORS[color][0], f"--color {color}")
        elif color == "moment":
            _require(ds, "moment", "--color moment")
            if "rotational_spring_points" not in ds.variables:
                raise PlotError("--color moment: the file has no rotational_spring_points")
        return StructureStyle(color, broken, float(self.scale), self.events)


class Structure:
    """The network drawn on one Axes, redrawn at any frame (`draw`): springs as a line
    collection coloured by the chosen quantity, broken springs (damage >= 1) hidden or
    dashed, points as dots, supports and break events as markers. The animation reuses one
    instance for every frame."""

    def __init__(self, ds, ax, style: StructureStyle, norm=None, support_points=None):
        """support_points: `supports(ds)`, when the caller has it already (it re-reads the scenario)."""
        self.ds, self.ax, self.style = ds, ax, style
        self.t = seconds(ds)
        self.x0, self.y0 = initial_positions(ds)
        self.springs = connectivity(ds, "spring_points", 2)
        self.joints = connectivity(ds, "rotational_spring_points", 3)
        n_springs, n_points = len(self.springs), len(self.x0)
        self.width = 2.2 if n_springs < 200 else 1.2 if n_springs < 3000 else 0.5
        self.damage = ds["spring_damage"] if "spring_damage" in ds.variables and n_springs else None
        self.joint_damage = ds["rotational_damage"] if "rotational_damage" in ds.variables else None
        self.norm = norm
        self.cmap = None
        self.value = None
        if style.color in SPRING_COLORS:
            self.value = ds[SPRING_COLORS[style.color][0]]
            self.cmap = DAMAGE if style.color == "damage" else DIVERGING
        elif style.color == "moment":
            self.cmap = DIVERGING
        self.intact = LineCollection([], linewidths=self.width, capstyle="round", zorder=2)
        if self.cmap is not None and style.color != "moment":
            self.intact.set_cmap(self.cmap)
            self.intact.set_norm(self.norm)
        else:
            self.intact.set_color(PLAIN if style.color != "moment" else "0.6")
        ax.add_collection(self.intact)
        self.broken = LineCollection([], linewidths=max(0.6, self.width * 0.5), zorder=1, **BROKEN_STYLE)
        ax.add_collection(self.broken)
        dot = min(12.0, max(1.0, 3000.0 / max(n_points, 1)))
        self.points = ax.scatter([], [], s=dot, c="0.05", zorder=4, linewidths=0)
        self.joint_markers = None
        if style.color == "moment" or (style.color == "damage" and self.joint_damage is not None):
            cmap = DIVERGING if style.color == "moment" else DAMAGE
            self.joint_markers = ax.scatter(
                [],
                [],
                c=np.empty(0),
                s=4 * dot + 12,
                cmap=cmap,
                norm=self.norm,
                zorder=5,
                edgecolors="0.1",
                linewidths=0.4,
            )
        self.support_markers = {}
        for kind, points in (supports(ds) if support_points is None else support_points).items():
            marker = {
                "fixed": dict(marker="s", c="0.1", s=6 * dot + 30),
                "partly fixed": dict(marker="^", facecolors="white", edgecolors="0.1", s=7 * dot + 34),
                "prescribed": dict(marker="D", c="#e08a00", s=6 * dot + 26),
            }[kind]
            # under the points and the joint markers, larger, so both show
            self.support_markers[kind] = (points, ax.scatter([], [], zorder=3, linewidths=0.8, label=kind, **marker))
        self.breaks = break_events(ds) if style.events else []
        self.break_markers = (
            ax.scatter([], [], marker="x", c="#d62020", s=5 * dot + 25, linewidths=1.6, zorder=7, label="break")
            if style.events
            else None
        )
        ax.set_aspect("equal", adjustable="box")
        ax.tick_params(labelsize=8)

    def positions(self, frame: int):
        x = np.asarray(self.ds["x"].isel(time=frame).values, float)
        y = np.asarray(self.ds["y"].isel(time=frame).values, float)
        s = self.style.scale
        return (x, y) if s == 1 else (self.x0 + s * (x - self.x0), self.y0 + s * (y - self.y0))

    def draw(self, frame: int):
        x, y = self.positions(frame)
        xy = np.column_stack([x, y])
        segments = xy[self.springs] if len(self.springs) else np.zeros((0, 2, 2))
        broken = np.zeros(len(self.springs), dtype=bool)
        if self.damage is not None:
            broken = np.asarray(self.damage.isel(time=frame).values, float) >= 1.0
        self.intact.set_segments(segments[~broken])
        if self.value is not None:
            self.intact.set_array(np.asarray(self.value.isel(time=frame).values, float)[~broken])
        self.broken.set_segments(segments[broken] if self.style.broken == "mark" else [])
        self.points.set_offsets(xy)
        if self.joint_markers is not None and len(self.joints):
            centres = xy[self.joints[:, 1]]
            if self.style.color == "moment":
                value = np.asarray(self.ds["moment"].isel(time=frame).values, float)
                shown = np.ones(len(value), dtype=bool)
            else:
                value = np.asarray(self.joint_damage.isel(time=frame).values, float)
                shown = value > 0
                if self.style.broken == "hide":
                    shown &= value < 1.0
            order = np.argsort(np.abs(np.where(shown, value, 0.0)))  # the largest on top
            order = order[shown[order]]
            self.joint_markers.set_offsets(centres[order] if len(order) else np.zeros((0, 2)))
            self.joint_markers.set_array(value[order])
        for points, marker in self.support_markers.values():
            marker.set_offsets(xy[points])
        if self.break_markers is not None:
            now = self.t[frame] + 1e-12 * max(abs(self.t[frame]), 1.0)
            where = [
                (xy[self.springs[e]].mean(axis=0) if etype == 0 else xy[self.joints[e, 1]])
                for time, etype, e in self.breaks
                if time <= now and ((etype == 0 and e < len(self.springs)) or (etype == 1 and e < len(self.joints)))
            ]
            self.break_markers.set_offsets(np.array(where) if where else np.zeros((0, 2)))
        return self

    def mappable(self):
        if self.cmap is None:
            return None
        return self.joint_markers if self.style.color == "moment" else self.intact

    def legend_handles(self):
        handles = [marker for _, marker in self.support_markers.values()]
        if self.break_markers is not None:
            handles.append(self.break_markers)
        if self.damage is not None and self.style.broken == "mark":
            handles.append(Line2D([], [], color="0.55", linestyle=(0, (3, 3)), label="broken"))
        return handles


def color_norm(ds, style: StructureStyle, frames) -> Normalize | None:
    """One colour scale for all the frames shown: symmetric about 0 for signed quantities."""
    if style.color == "damage":
        return Normalize(0.0, 1.0)
    if style.color == "none":
        return None
    name = "moment" if style.color == "moment" else SPRING_COLORS[style.color][0]
    values = np.asarray(ds[name].isel(time=list(frames)).values, float)
    finite = values[np.isfinite(values)]
    top = float(np.abs(finite).max()) if finite.size else 0.0
    top = top if top > 0 else 1.0
    return Normalize(-top, top)


def color_label(ds, style: StructureStyle) -> str:
    if style.color == "moment":
        name, label = "moment", "moment of rotational spring"
    else:
        name, label, _ = SPRING_COLORS[style.color]
    units = ds[name].attrs.get("units", "")
    return f"{label} ({units})" if units and units != "1" else label


def limits(ds, frames, scale: float = 1.0):
    """Axis limits (x0, x1, y0, y1) covering the structure at every given frame, padded."""
    frames = list(frames)
    x = np.asarray(ds["x"].isel(time=frames).values, float)
    y = np.asarray(ds["y"].isel(time=frames).values, float)
    if scale != 1:
        x0, y0 = initial_positions(ds)
        x, y = x0 + scale * (x - x0), y0 + scale * (y - y0)
    finite = np.isfinite(x) & np.isfinite(y)
    if not finite.any():
        return -1.0, 1.0, -1.0, 1.0
    xa, xb, ya, yb = x[finite].min(), x[finite].max(), y[finite].min(), y[finite].max()
    span = max(xb - xa, yb - ya)
    span = span if span > 0 else 1.0
    pad = 0.06 * span
    # a flat structure (a chain along x) still gets some height, and vice versa
    xpad = max(pad, (0.15 * span - (xb - xa)) / 2)
    ypad = max(pad, (0.15 * span - (yb - ya)) / 2)
    return xa - xpad, xb + xpad, ya - ypad, yb + ypad


def structure_title(ds, style: StructureStyle) -> str:
    """The title of structure panels: the run's title, what the colours show, the scale
    (plot_structure and the movie of animate.py)."""
    name = ds.attrs.get("title", "") or "result"
    what = {"none": "", "moment": "rotational springs coloured by moment"}.get(
        style.color, f"springs coloured by {style.color}"
    )
    scale = f" (displacements x{style.scale:g})" if style.scale != 1 else ""
    return f"{name}" + (f": {what}" if what else "") + scale


def _draw_structures(ds, container, frames, style: StructureStyle):
    """Structure panels (one per frame, sharing limits and one colour bar) in a Figure or SubFigure."""
    n = len(frames)
    nrows, ncols = _grid(n)
    axes = np.atleast_1d(container.subplots(nrows, ncols, squeeze=False).ravel())
    for ax in axes[n:]:
        ax.set_visible(False)
    axes = axes[:n]
    norm = color_norm(ds, style, frames)
    x0, x1, y0, y1 = limits(ds, frames, style.scale)
    t = seconds(ds)
    drawn, marked = [], supports(ds)
    for ax, frame in zip(axes, frames):
        structure = Structure(ds, ax, style, norm, marked).draw(frame)
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_title(f"t = {t[frame]:.4g} s", fontsize=10)
        drawn.append(structure)
    for ax in axes[1:]:
        ax.sharex(axes[0])
        ax.sharey(axes[0])
    for i, ax in enumerate(axes):
        if i + ncols >= n:  # the lowest panel of its column
            ax.set_xlabel("x (m)", fontsize=9)
        if i % ncols == 0:
            ax.set_ylabel("y (m)", fontsize=9)
    mappable = drawn[0].mappable()
    if mappable is not None:
        flat = (y1 - y0) < 0.4 * (x1 - x0) and nrows == 1
        bar = container.colorbar(mappable, ax=list(axes), shrink=0.7 if flat else 0.9, aspect=20 if flat else 25)
        bar.set_label(color_label(ds, style), fontsize=9)
        bar.ax.tick_params(labelsize=8)
    handles = drawn[0].legend_handles()
    if handles:
        container.legend(handles=handles, loc="outside lower center", ncols=len(handles), fontsize=8, frameon=False)
    container.suptitle(structure_title(ds, style), fontsize=11)
    return axes


def _grid(n: int) -> tuple[int, int]:
    """(rows, columns) of n panels: at most 3 a row, rows filled evenly (4 -> 2 x 2)."""
    ncols = n if n <= 3 else 2 if n == 4 else 3
    return math.ceil(n / ncols), ncols


def structure_size(ds, frames, style: StructureStyle, panels: int | None = None):
    """(width, height) in inches of `panels` structure panels (default: one per frame)
    whose limits cover the frames (plot_structure and the movie of animate.py)."""
    nrows, ncols = _grid(len(frames) if panels is None else panels)
    x0, x1, y0, y1 = limits(ds, frames, style.scale)
    aspect = (y1 - y0) / (x1 - x0)
    bar = 1.1 if style.color != "none" else 0.0
    width = 4.6 + 3.6 * (ncols - 1) + bar
    panel = (width - bar - 0.6) / ncols - 0.5  # the axes' own width: less the tick labels
    height = min(max(panel * aspect, 1.0), 6.0) + 0.55  # + title and tick labels
    return width, nrows * height + 0.9  # + suptitle, x label and legend


def plot_structure(
    ds,
    times=None,
    *,
    color: str | None = None,
    broken: str | None = None,
    scale: float = 1.0,
    events: bool = False,
    dpi: int = 100,
) -> Figure:
    """The structure at the frames nearest to `times` (default: the first and the last), one
    panel per time with shared limits and one colour bar.

    color: force | elongation | damage | moment | none (default: damage if the file has
    spring_damage, else force); broken: hide | mark (dashed) springs with damage >= 1;
    scale: magnify displacements from the initial positions; events: mark breaks."""
    return plot_result(ds, times, color=color, broken=broken, scale=scale, events=events, dpi=dpi)


# --- time histories ----------------------------------------------------------------------


@dataclass(frozen=True)
class HistorySpec:
    """One time history: `point:ID:x`, `spring:ID:force`, `rotational:ID:moment`, …"""

    kind: str
    element: str
    quantity: str

    @classmethod
    def parse(cls, text: str) -> HistorySpec:
        kind, sep, rest = text.partition(":")
        element, sep2, quantity = rest.rpartition(":")
        kinds = ", ".join(f"{k}:ID:{'|'.join(q)}" for k, q in HISTORY.items())
        if not sep or not sep2 or not element:
            raise PlotError(f"--history {text}: write KIND:ID:QUANTITY, one of {kinds}")
        if kind not in KIND_ALIASES:
            raise PlotError(f"--history {text}: unknown kind '{kind}' (point, spring or rotational)")
        kind = KIND_ALIASES[kind]
        if quantity not in HISTORY[kind]:
            raise PlotError(f"--history {text}: a {ELEMENTS[kind][2]} has {', '.join(HISTORY[kind])}, not '{quantity}'")
        return cls(kind, element, quantity)

    def __str__(self) -> str:
        return f"{self.kind}:{self.element}:{self.quantity}"


def history(ds, spec: HistorySpec | str):
    """(values over time, axis label) of one history spec; PlotError if the file lacks it."""
    spec = HistorySpec.parse(spec) if isinstance(spec, str) else spec
    dim, _, what = ELEMENTS[spec.kind]
    ids = element_ids(ds, spec.kind)
    if spec.element not in ids:
        if not ids:
            raise PlotError(f"--history {spec}: the file has no {what}s")
        shown = ", ".join(ids[:12]) + (", ..." if len(ids) > 12 else "")
        raise PlotError(f"--history {spec}: no {what} '{spec.element}' in the file ({what}s: {shown})")
    index = ids.index(spec.element)
    name = HISTORY[spec.kind][spec.quantity]
    if name is None:  # displacement from the initial position
        for needed in ("x", "y"):
            _require(ds, needed, f"--history {spec}")
        x0, y0 = initial_positions(ds)
        x = np.asarray(ds["x"].isel(point=index).values, float)
        y = np.asarray(ds["y"].isel(point=index).values, float)
        return np.hypot(x - x0[index], y - y0[index]), "displacement (m)"
    var = _require(ds, name, f"--history {spec}")
    values = np.asarray(var.isel({dim: index}).values, float)
    units = var.attrs.get("units", "")
    label = spec.quantity.replace("_", " ")
    return values, (f"{label} ({units})" if units and units != "1" else label)


def energy_balance(ds) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """The energies in the file ({label: values}) and the balance residual
    kinetic + elastic + damping_dissipation + material_dissipation − load_work − support_work,
    minus its initial value (zero up to the integrator's error)."""
    missing = [name for name in ENERGY_REQUIRED if name not in ds.variables]
    if missing:
        have = ", ".join(time_variables(ds)) or "none"
        raise PlotError(
            f"--energy: the file has no {', '.join(missing)} (its time-dependent variables: "
            f"{have}; add 'energy' to output.variables)"
        )
    curves, total = {}, 0.0
    for name, sign, label in ENERGY_TERMS:
        if name in ds.variables:
            values = np.asarray(ds[name].values, float)
            curves[label] = values
            total = total + sign * values
    residual = total - total[0]
    return curves, residual


def _draw_histories(ds, container, specs, energy: bool, marks=()):
    """History panels: one per (kind, quantity), a line per element; energies and residual."""
    t = seconds(ds)
    groups: dict[tuple[str, str], list[HistorySpec]] = {}
    for spec in specs:
        groups.setdefault((spec.kind, spec.quantity), []).append(spec)
    count = len(groups) + (2 if energy else 0)
    axes = np.atleast_1d(container.subplots(count, 1, sharex=True, squeeze=False).ravel())
    for ax, ((kind, _quantity), members) in zip(axes, groups.items()):
        label = ""
        for spec in members:
            values, label = history(ds, spec)
            ax.plot(t, values, lw=1.3, label=f"{ELEMENTS[kind][2]} {spec.element}")
        ax.set_ylabel(label, fontsize=9)
        ax.legend(fontsize=8, loc="best")
    if energy:
        curves, residual = energy_balance(ds)
        ax = axes[len(groups)]
        for label, values in curves.items():
            ax.plot(t, values, lw=1.3, label=label)
        ax.set_ylabel("energy (J)", fontsize=9)
        ax.legend(fontsize=8, loc="best", ncols=2)
        ax = axes[len(groups) + 1]
        ax.plot(t, residual, lw=1.1, color="0.15")
        terms = " + ".join(label for name, sign, label in ENERGY_TERMS if sign > 0 and label in curves)
        supplied = " - ".join(label for name, sign, label in ENERGY_TERMS if sign < 0 and label in curves)
        ax.set_title(f"balance residual: {terms} - {supplied} - its initial value", fontsize=8)
        ax.set_ylabel("residual (J)", fontsize=9)
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.tick_params(labelsize=8)
        for mark in marks:
            ax.axvline(mark, color="0.55", lw=0.8, ls=":")
    axes[-1].set_xlabel("t (s)", fontsize=9)
    return axes


def plot_histories(ds, histories=(), energy: bool = False, dpi: int = 100) -> Figure:
    """Time histories (specs as for `fydik plot --history`) and, with energy=True, every
    energy variable and the balance residual."""
    return plot_result(ds, histories=histories, energy=energy, structure=False, dpi=dpi)


def plot_result(
    ds,
    times=None,
    *,
    color: str | None = None,
    broken: str | None = None,
    scale: float = 1.0,
    events: bool = False,
    histories=(),
    energy: bool = False,
    structure: bool = True,
    dpi: int = 100,
) -> Figure:
    """One figure: the structure panels on top (unless structure=False), the time histories
    and the energy balance below, on a common time axis with the panels' times dotted."""
    specs = [HistorySpec.parse(s) if isinstance(s, str) else s for s in histories]
    if not structure and not specs and not energy:
        raise PlotError("nothing to draw: ask for the structure, a --history or --energy")
    for spec in specs:  # check every request before drawing anything
        history(ds, spec)
    if energy:
        energy_balance(ds)
    t = seconds(ds)
    if t.size == 0:
        raise PlotError("the file has no frames")
    frames = []
    if structure:
        for needed in ("x", "y"):
            _require(ds, needed, "the structure view")
        style = StructureStyle(color, broken, scale, events).resolve(ds)
        frames = frame_indices(ds, times)
        width, top = structure_size(ds, frames, style)
    else:
        width, top = 8.0, 0.0
    groups = len({(s.kind, s.quantity) for s in specs}) + (2 if energy else 0)
    bottom = 2.1 * groups + (0.5 if groups else 0.0)
    width = max(width, 8.0) if groups else width
    fig = Figure(figsize=(width, top + bottom), dpi=dpi, layout="constrained")
    if structure and groups:
        upper, lower = fig.subfigures(2, 1, height_ratios=[top, bottom])
    else:
        upper = lower = fig
    if structure:
        _draw_structures(ds, upper, frames, style)
    if groups:
        _draw_histories(ds, lower, specs, energy, marks=[t[f] for f in frames] if structure else ())
        if not structure:
            fig.suptitle(ds.attrs.get("title", "") or "result", fontsize=11)
    return fig


MODE_PANELS = 6
"""Mode shapes drawn by `plot_modes`: the lowest ones."""


def is_modes_file(ds) -> bool:
    """A file of `fydik modes` (natural or buckling modes), not a time history."""
    return ds.attrs.get("analysis") in ("modes", "buckling") and "mode_x" in ds


def plot_modes(ds, scale: float = 1.0, count: int = MODE_PANELS, dpi: int = 100) -> Figure:
    """The lowest mode shapes of a `fydik modes` file, a panel each: the structure as it was
    linearised (grey) and displaced along the mode, scaled so that its largest displacement
    is a tenth of the structure's size (times `scale`), titled by its frequency or load factor."""
    x0, y0 = ds.node_x.values, ds.node_y.values
    size = max(float(np.ptp(x0)), float(np.ptp(y0)), 1e-300)
    springs = ds.spring_points.values if "spring_points" in ds else np.zeros((0, 2), dtype=int)
    shown = min(count, ds.sizes["mode"])
    nrows, ncols = _grid(shown)
    figure = Figure(figsize=(4.2 * ncols, 3.4 * nrows), dpi=dpi, layout="constrained")
    buckling = ds.attrs["analysis"] == "buckling"
    for k in range(shown):
        ax = figure.add_subplot(nrows, ncols, k + 1)
        ux, uy = ds.mode_x.values[k], ds.mode_y.values[k]
        largest = float(np.max(np.hypot(ux, uy))) or 1.0
        factor = scale * 0.1 * size / largest
        for xs, ys, style in ((x0, y0, {"color": "0.75", "lw": 1.0}), (x0 + factor * ux, y0 + factor * uy, {})):
            if springs.size:
                segments = np.stack(
                    [np.c_[xs[springs[:, 0]], ys[springs[:, 0]]], np.c_[xs[springs[:, 1]], ys[springs[:, 1]]]], 1
                )
                ax.add_collection(
                    LineCollection(segments, colors=style.get("color", "C0"), linewidths=style.get("lw", 1.6))
                )
            ax.plot(xs, ys, "o", ms=2.5, color=style.get("color", "C0"))
        if buckling:
            title = f"mode {int(ds.mode.values[k])}: load factor {float(ds.load_factor.values[k]):.5g}"
        else:
            title = f"mode {int(ds.mode.values[k])}: {float(ds.frequency.values[k]):.5g} Hz"
        ax.set_title(title, fontsize=10)
        ax.set_aspect("equal", adjustable="datalim")
        ax.autoscale_view()
    kind = "buckling modes" if buckling else "natural modes"
    source = str(ds.attrs.get("source", "the scenario")).replace("\\", "/").rsplit("/", 1)[-1]
    figure.suptitle(f"{kind} of {source} (shapes scaled for display)", fontsize=11)
    return figure
