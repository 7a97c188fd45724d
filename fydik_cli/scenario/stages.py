"""Staged analyses: the state a scenario starts from when it declares `initial_state:
{from: FILE, time: last | T}`, read from an earlier result file and checked against this
scenario's topology (docs/stages.md).

What a result file holds of a state: positions and velocities (the `position` and
`velocity` groups, exact in a float64 file), the rotation of each rotational spring from
its rest angle (`rotation`: the accumulated rotation is the angle of the frame's geometry
in the turn that rotation implies, compile.start_rotations), and the damage and
plastic deformation of the elements with history-dependent laws (`damage`). Everything is
read here, once, when the scenario is loaded, so that a bad file is reported with the
scenario's other problems and before any output is opened; compile.py makes the engine's
arrays of it.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import MissingVariable, NoInitialFile, NotAResult, Problem, TopologyMismatch
from .laws import HISTORY_TYPES

FROM = ("initial_state", "from")
TIME = ("initial_state", "time")
FRAME_MATCH = 1e-6
"""`time: T` names the frame within this fraction of the interval to its nearest neighbour frame."""


@dataclass(frozen=True, eq=False)
class StartState:
    """The state of one frame of an earlier result, in this scenario's element order."""

    path: Path
    """The file, resolved."""
    sha256: str
    """Digest of the file's bytes (part of the checkpoint identity of a run that starts from it)."""
    time: float
    """The frame's time in the earlier run."""
    frame: int
    x: np.ndarray
    y: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    rotation: np.ndarray | None
    """Rotation of each rotational spring from the earlier run's rest angle (None: no rotational springs)."""
    spring_history: np.ndarray | None
    """(3, springs): damage, plastic and accumulated plastic elongation (None: no spring has a
    history-dependent law; the accumulated one zero when no spring is plastic)."""
    rotational_history: np.ndarray | None
    """(3, rotational springs): the same of the rotational springs."""


def read_start(scenario, topology, folder: Path | None) -> StartState | None:
    """The start of a scenario with `initial_state` (None without). Raises NoInitialFile,
    NotAResult, TopologyMismatch or MissingVariable, each with its place in the YAML (the
    loader adds the line)."""
    declared = scenario.initial_state
    if declared is None:
        return None
    path = Path(declared.from_).expanduser()
    if not path.is_absolute():
        path = (folder if folder is not None else Path.cwd()) / path
    path = path.absolute()
    if not path.is_file():
        why = "it is a folder" if path.is_dir() else "no such file"
        raise NoInitialFile([Problem(FROM, f"cannot read the earlier result {path}: {why}")])
    try:
        digest = _sha256(path)
    except OSError as exc:
        raise NoInitialFile([Problem(FROM, f"cannot read the earlier result {path}: {exc.strerror or exc}")]) from None
    import netCDF4

    try:
        ds = netCDF4.Dataset(path, "r")
    except OSError as exc:
        raise NotAResult(
            [Problem(FROM, f"{path} is not a netCDF file ({exc}): give a result file of `fydik run`")]
        ) from None
    try:
        ds.set_auto_mask(False)
        return _read(ds, path, digest, declared.time, scenario, topology)
    finally:
        ds.close()


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _read(ds, path: Path, digest: str, wanted, scenario, topology) -> StartState:
    names = set(ds.variables)
    if "fydik_version" not in ds.ncattrs() or not {"time", "point_id"} <= names:
        raise NotAResult(
            [
                Problem(
                    FROM,
                    f"{path} is not a fydik result file (no fydik_version, time or point_id): "
                    "give a result file of `fydik run`",
                )
            ]
        )
    _same_topology(ds, path, topology)
    times = np.asarray(ds.variables["time"][:], dtype=float)
    frame = _frame(times, wanted, path)

    def at(name: str, group: str) -> np.ndarray:
        if name not in ds.variables:
            raise MissingVariable(
                [
                    Problem(
                        FROM,
                        f"{path} has no variable '{name}', which the start needs: run the earlier stage "
                        f"with the output group '{group}' in output.variables (or all of them)",
                    )
                ]
            )
        return np.asarray(ds.variables[name][frame], dtype=float)

    x, y, vx, vy = at("x", "position"), at("y", "position"), at("vx", "velocity"), at("vy", "velocity")
    rotation = None
    if topology.rotational.i.size:
        rotation = at("rotation", "rotation")
    spring_laws, rotational_laws = _history_laws(scenario, topology)
    spring_history = rotational_history = None
    if spring_laws:
        spring_history = _history(
            at, "spring_damage", "spring_plastic_elongation", "spring_accumulated_plastic_elongation", spring_laws
        )
    if rotational_laws:
        rotational_history = _history(
            at,
            "rotational_damage",
            "rotational_plastic_rotation",
            "rotational_accumulated_plastic_rotation",
            rotational_laws,
        )
    return StartState(
        path,
        digest,
        float(times[frame]),
        frame,
        x,
        y,
        vx,
        vy,
        rotation,
        spring_history,
        rotational_history,
    )


def _frame(times: np.ndarray, wanted, path: Path) -> int:
    """The frame of `time: last` or `time: T`: T must be a frame's time, to FRAME_MATCH of
    the interval to the nearest other frame (frame times are multiples of the step, rounded)."""
    if times.size == 0:
        raise NotAResult([Problem(FROM, f"{path} holds no frame")])
    if wanted == "last":
        return times.size - 1
    t = float(wanted)
    if t < times[0] - _slack(times, 0) or t > times[-1] + _slack(times, times.size - 1):
        raise NotAResult(
            [Problem(TIME, f"t = {t:g} s is outside the frames of {path} ({times[0]:g} to {times[-1]:g} s)")]
        )
    k = int(np.argmin(np.abs(times - t)))
    if abs(times[k] - t) > _slack(times, k):
        below = times[times <= t]
        above = times[times >= t]
        raise NotAResult(
            [
                Problem(
                    TIME,
                    f"{path} has no frame at t = {t:g} s: the nearest are at {below[-1]:g} and "
                    f"{above[0]:g} s (give a frame's time, or 'last')",
                )
            ]
        )
    return k


def _slack(times: np.ndarray, k: int) -> float:
    gaps = np.diff(times[max(0, k - 1) : k + 2])
    return FRAME_MATCH * float(gaps.min()) if gaps.size else 0.0


def _same_topology(ds, path: Path, topology) -> None:
    """TopologyMismatch naming the first difference: counts, point ids in order, the points of
    each spring and rotational spring."""

    def mismatch(message: str):
        return TopologyMismatch([Problem(FROM, f"{path} is of another structure: {message}")])

    ids = [str(v) for v in ds.variables["point_id"][:]]
    ours = [str(v) for v in topology.point_ids]
    if len(ids) != len(ours):
        raise mismatch(f"the file has {len(ids)} points, the scenario {len(ours)}")
    for n, (theirs, mine) in enumerate(zip(ids, ours)):
        if theirs != mine:
            raise mismatch(f"point {n}: the file's is '{theirs}', the scenario's '{mine}'")
    for kind, variable, columns, size in (
        ("springs", "spring_points", (topology.springs.i, topology.springs.j), topology.springs.i.size),
        (
            "rotational springs",
            "rotational_spring_points",
            (topology.rotational.i, topology.rotational.j, topology.rotational.k),
            topology.rotational.i.size,
        ),
    ):
        found = np.asarray(ds.variables[variable][:], dtype=np.int64) if variable in ds.variables else None
        count = 0 if found is None else found.shape[0]
        if count != size:
            raise mismatch(f"the file has {count} {kind}, the scenario {size}")
        if not size:
            continue
        mine = np.stack(columns, axis=1).astype(np.int64)
        wrong = np.flatnonzero(np.any(found != mine, axis=1))
        if wrong.size:
            e = int(wrong[0])
            names = ", ".join(ids[int(p)] if 0 <= p < len(ids) else str(p) for p in found[e])
            meant = ", ".join(ours[int(p)] for p in mine[e])
            raise mismatch(f"{kind[:-1]} {e} joins points {names} in the file, {meant} in the scenario")


def _history(at, damage: str, plastic: str, accumulated: str, laws: set[str]) -> np.ndarray:
    """(3, elements): damage, plastic and accumulated plastic deformation at the frame (the
    last only needed, and read, when a law is plastic: it drives the hardening)."""
    values = [at(damage, "damage"), at(plastic, "damage")]
    values.append(at(accumulated, "damage") if "plastic" in laws else np.zeros_like(values[0]))
    return np.stack(values)


def _history_laws(scenario, topology) -> tuple[set[str], set[str]]:
    """The history-dependent laws (types) of the springs, of the rotational springs."""

    def used(columns) -> set[str]:
        kinds = set()
        for n in np.unique(columns.law) if columns.law.size else ():
            ref = columns.laws[int(n)]
            law = scenario.functions[ref] if isinstance(ref, str) else ref
            if law.type in HISTORY_TYPES:
                kinds.add(law.type)
        return kinds

    return used(topology.springs), used(topology.rotational)
