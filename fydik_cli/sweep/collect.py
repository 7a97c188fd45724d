"""Collect a sweep folder into one netCDF dataset with a `case` dimension.

The swept values become coordinates along `case` (a parameter `parameters.EI` is named
`EI`; any other path its characters joined by `_`, e.g. `points_c_velocity_1`; the path
itself is in the `fydik_path` attribute), beside `case_id`, `status`, the wall and compute
times and every metric. When all finished cases share their topology (the same points,
springs, rotational springs) and their time axis, their time histories are stacked too,
streamed case by case (memory holds one case, whatever the number of cases); otherwise the
dataset holds the summaries only, and says why.

The cases' UGRID network (output.py) is kept when they also share their initial geometry
(node_x, node_y, then written once as its node coordinates); where a swept value moves the
points, node_x and node_y are per case and the dataset has no network (a UGRID mesh has one
set of node coordinates), as its `fydik_network` attribute says.
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import SweepError, UnreadableCase
from ..scenario.metrics import RESERVED
from .declare import show
from .manifest import CaseRecord, scan_manifests
from .snapshot import read_snapshot

TOPOLOGY = ("point_id", "spring_id", "rotational_spring_id", "spring_points", "rotational_spring_points")
SHARED = (*TOPOLOGY, "network", "time")
"""Variables written once, not per case: they must be the same in every case."""
GEOMETRY = ("node_x", "node_y")
"""Written once too when they are the same in every case (the network's node coordinates)."""


@dataclass
class Collected:
    path: Path
    cases: int
    """Cases in the dataset."""
    histories: bool
    """Whether the time histories are in it (else summaries only)."""
    reason: str | None = None
    """Why only summaries, when so."""
    left_out: dict[str, int] = field(default_factory=dict)
    """Cases without a time history, by status (failed, error, not run)."""
    torn: list[tuple[str, int]] = field(default_factory=list)
    """(manifest, line) of unfinished records (a killed driver's last write), skipped."""


@dataclass(frozen=True)
class _Case:
    index: int
    id: str
    parameters: dict
    record: CaseRecord | None

    @property
    def status(self) -> str:
        return self.record.status if self.record is not None else "not run"


def collect(folder: str | Path, output: str | Path, summaries_only: bool = False) -> Collected:
    """Write `output` from the sweep in `folder` (sweep.json and the manifests)."""
    folder, output = Path(folder), Path(output)
    if not folder.is_dir():
        raise SweepError(f"{folder} is not a folder")
    plan, manifests = read_snapshot(folder), scan_manifests(folder)
    records = manifests.records
    if plan is not None:
        cases = [_Case(c["index"], c["id"], c["parameters"], records.get(c["id"])) for c in plan["cases"]]
    elif records:
        cases = [_Case(r.index, r.case, r.parameters, r) for r in sorted(records.values(), key=lambda r: r.index)]
    else:
        raise SweepError(f"{folder} holds no sweep (no sweep.json, no manifest)")
    finished = [c for c in cases if c.status == "done"]
    done = [c for c in finished if c.record.file is not None and (folder / c.record.file).is_file()]
    reason = "asked for summaries only" if summaries_only else None
    if finished and all(c.record.file is None for c in finished) and reason is None:
        reason = "the cases kept their metrics only (output.file: false)"
    if not done and reason is None:
        reason = "no case has finished"
    network = False
    if reason is None:
        reason, network = _compare(folder, done)
    histories = reason is None
    chosen = done if histories else cases
    left_out = {}
    for case in cases:
        if histories and case not in done:
            left_out[case.status] = left_out.get(case.status, 0) + 1
    metrics = _metric_names(chosen)
    output.parent.mkdir(parents=True, exist_ok=True)
    partial = output.with_name(output.stem + ".partial" + (output.suffix or ".nc"))
    try:
        _write(partial, folder, plan, chosen, metrics, histories, network)
    except BaseException:
        partial.unlink(missing_ok=True)  # never a half-written dataset
        raise
    os.replace(partial, output)
    return Collected(output, len(chosen), histories, reason if not histories else None, left_out, manifests.torn)


def _unreadable(folder: Path, cases: list[tuple[_Case, Exception]]) -> UnreadableCase:
    lines = [
        f"{'a case file is' if len(cases) == 1 else f'{len(cases)} case files are'} unreadable, so the "
        "sweep cannot be collected:"
    ]
    for case, exc in cases[:20]:
        lines.append(f"  case {case.index} ({show(case.parameters)}): {folder / case.record.file}: {exc}")
    if len(cases) > 20:
        lines.append(f"  ... and {len(cases) - 20} more")
    lines.append(
        "remove " + ("it" if len(cases) == 1 else "them") + " and run the sweep again (a finished case "
        "whose file is missing runs again), or collect the summaries only (--summaries), which reads "
        "the manifest and not the case files"
    )
    return UnreadableCase("\n".join(lines))


def _read_failure(exc: Exception) -> str:
    return getattr(exc, "strerror", None) or str(exc) or type(exc).__name__


def _compare(folder: Path, done: list[_Case]) -> tuple[str | None, bool]:
    """Why the finished cases cannot share dimensions (None if they can), and whether they
    share their network too (its topology and initial geometry: GEOMETRY written once)."""
    import netCDF4

    reference, network, unreadable = None, True, []
    for case in done:
        try:
            with netCDF4.Dataset(folder / case.record.file) as ds:
                ds.set_auto_mask(False)
                signature = {name: np.asarray(ds[name][:]) for name in (*TOPOLOGY, "time") if name in ds.variables}
                geometry = [np.asarray(ds[name][:]) for name in GEOMETRY]
                layout = {name: var.dimensions for name, var in ds.variables.items() if name not in _metrics_in(ds)}
                network = network and "network" in ds.variables
        except (OSError, RuntimeError, KeyError, IndexError, ValueError) as exc:  # netCDF4 raises these for damage
            unreadable.append((case, _read_failure(exc)))
            continue
        if unreadable:
            continue  # only the list of unreadable files matters now
        if reference is None:
            reference, first, first_layout, first_geometry = signature, case, layout, geometry
            continue
        if layout != first_layout:
            return f"cases {first.index} and {case.index} write different variables", False
        for name, values in signature.items():
            other = reference.get(name)
            if other is None or other.shape != values.shape or not np.array_equal(other, values):
                what = "time axis" if name == "time" else "topology"
                return f"cases {first.index} and {case.index} differ in their {what} ({name})", False
        network = network and all(np.array_equal(a, b) for a, b in zip(geometry, first_geometry))
    if unreadable:
        raise _unreadable(folder, unreadable)
    return None, network


def _metrics_in(ds) -> set[str]:
    """The metric variables of a case's file: their values come from the manifest instead
    (which also holds those declared after the case ran)."""
    return set(ds.getncattr("fydik_metrics").split()) if "fydik_metrics" in ds.ncattrs() else set()


def _metric_names(cases: list[_Case]) -> list[str]:
    names: dict[str, None] = {}
    for case in cases:
        if case.record is not None:
            names.update(dict.fromkeys(case.record.metrics))
    return list(names)


def coordinate_names(paths: list[str], taken: set[str]) -> dict[str, str]:
    """Swept path -> coordinate name: `parameters.EI` -> `EI`, else the path with `_`."""
    names: dict[str, str] = {}
    for path in paths:
        short = path.split(".", 1)[1] if path.startswith("parameters.") and path.count(".") == 1 else None
        full = re.sub(r"\W+", "_", path).strip("_")
        name = short if short and short.isidentifier() and short not in taken else full
        while name in taken or name in names.values():
            name += "_"
        names[path] = name
    return names


def _column(values: list):
    if all(isinstance(v, bool) for v in values):
        return np.array(values, dtype="i1"), {
            "flag_values": np.array([0, 1], dtype="i1"),
            "flag_meanings": "false true",
        }
    if all(isinstance(v, int) and not isinstance(v, bool) for v in values):
        return np.array(values, dtype="i8"), {}
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) or v is None for v in values):
        return np.array([np.nan if v is None else float(v) for v in values]), {}
    return np.array(["" if v is None else str(v) for v in values], dtype=object), {}


def _write(
    path: Path, folder: Path, plan: dict | None, cases: list[_Case], metrics: list[str], histories: bool, network: bool
):
    import netCDF4

    paths = list(plan["paths"]) if plan is not None else list(dict.fromkeys(p for c in cases for p in c.parameters))
    coordinates = coordinate_names(paths, RESERVED | set(metrics))
    with netCDF4.Dataset(path, "w", format="NETCDF4") as out:
        out.createDimension("case", len(cases))
        index = out.createVariable("case", "i8", ("case",))
        index[:] = np.array([c.index for c in cases], dtype="i8")
        index.setncatts({"long_name": "index of the case in the sweep"})
        aux = ["case_id", *coordinates.values()]
        _strings(out, "case_id", [c.id for c in cases], "case id (hash of the case's scenario)")
        for swept, name in coordinates.items():
            values, attrs = _column([c.parameters.get(swept) for c in cases])
            var = out.createVariable(name, str if values.dtype == object else values.dtype, ("case",))
            var[:] = values
            var.setncatts({"long_name": f"swept value {swept}", "fydik_path": swept, **attrs})
        _strings(out, "status", [c.status for c in cases], "outcome of the case: done, failed, error or not run", aux)
        _strings(
            out,
            "error",
            [(c.record.error or "") if c.record else "" for c in cases],
            "why the case failed (empty if it did not)",
            aux,
        )
        for name, unit, what in (
            ("wall_time", "s", "wall time of the case, loading to measured file"),
            ("compute_time", "s", "time of the case's time loop and output"),
        ):
            var = out.createVariable(name, "f8", ("case",), fill_value=np.nan)
            var[:] = np.array(
                [getattr(c.record, name) if c.record and getattr(c.record, name) is not None else np.nan for c in cases]
            )
            var.setncatts({"units": unit, "long_name": what, "coordinates": " ".join(aux)})
        for name in metrics:
            var = out.createVariable(name, "f8", ("case",), fill_value=np.nan)
            values = [c.record.metrics.get(name) if c.status == "done" else None for c in cases]
            var[:] = np.array([np.nan if v is None else v for v in values])
            var.setncatts(
                {
                    "long_name": f"metric {name}",
                    "coordinates": " ".join(aux),
                    "comment": "NaN where the case is not done (see status and error) or where the "
                    "metric has no value (a threshold never crossed)",
                }
            )
        out.setncatts(
            {
                "Conventions": "CF-1.11",
                "title": f"sweep {plan['name'] if plan else folder.name}",
                "fydik_sweep": json.dumps({k: v for k, v in (plan or {}).items() if k != "cases"}),
                "fydik_histories": "yes" if histories else "no (summaries only)",
            }
        )
        if histories:
            _histories(out, folder, cases, aux, network)


def _strings(out, name: str, values: list[str], long_name: str, aux: list[str] | None = None):
    var = out.createVariable(name, str, ("case",))
    var[:] = np.array(values, dtype=object)
    var.setncatts({"long_name": long_name, **({"coordinates": " ".join(aux)} if aux else {})})


def _histories(out, folder: Path, cases: list[_Case], aux: list[str], network: bool):
    """Stack every case's variables along `case`; the shared ones (time, ids,
    connectivity, and with the network its node coordinates) once. One case in memory at a time."""
    import netCDF4

    shared = (*SHARED, *GEOMETRY) if network else SHARED
    with netCDF4.Dataset(folder / cases[0].record.file) as first:
        first.set_auto_mask(False)
        if network:
            out.setncattr("Conventions", "CF-1.11 UGRID-1.0")
        elif "network" in first.variables:
            out.setncattr(
                "fydik_network",
                "none: the cases' initial coordinates differ (node_x, node_y are per "
                "case, and a UGRID mesh has one set of node coordinates)",
            )
        growing = {name for name, dim in first.dimensions.items() if dim.isunlimited() and name != "time"}
        for name, dim in first.dimensions.items():  # `event`: as long as the longest case's list
            out.createDimension(name, None if name in growing else dim.size)
        for key in (
            "source",
            "fydik_version",
            "numba_version",
            "fydik_scenario",
            "solver_method",
            "solver_step",
            "solver_end_time",
            "output_every",
        ):
            if key in first.ncattrs():
                out.setncattr(key, first.getncattr(key))
        per_case = []
        for name, var in first.variables.items():
            unmeshed = ("_FillValue",) if network else ("_FillValue", "mesh", "location")
            attrs = {k: var.getncattr(k) for k in var.ncattrs() if k not in unmeshed}
            kind = str if var.dtype is str else var.dtype
            if name == "network" and not network:
                continue
            if name in _metrics_in(first):  # one value per case, from the manifest (below: its units)
                continue
            if name in shared:
                copy = out.createVariable(name, kind, var.dimensions)
                copy.setncatts(attrs)
                copy[...] = var[...]
                continue
            dims = ("case", *var.dimensions)
            sizes = [1, *(first.dimensions[d].size for d in var.dimensions)]
            chunks = [max(1, s) for s in sizes] if var.dimensions else None
            # a case with fewer events than another leaves the rest of its row empty: masked
            empty = {"fill_value": np.nan if var.dtype.kind == "f" else -1} if growing & set(var.dimensions) else {}
            copy = out.createVariable(name, kind, dims, chunksizes=chunks, **empty)
            coords = " ".join([*aux, *attrs.pop("coordinates", "").split()])
            copy.setncatts({**attrs, "coordinates": coords})
            per_case.append(name)
    described: set[str] = set()
    unreadable = []
    for n, case in enumerate(cases):
        try:
            ds = netCDF4.Dataset(folder / case.record.file)
        except OSError as exc:
            unreadable.append((case, _read_failure(exc)))
            continue
        with ds:
            ds.set_auto_mask(False)
            for name in per_case:
                try:
                    values = ds[name][...]
                except (OSError, RuntimeError, KeyError, IndexError, ValueError) as exc:  # damage inside the file
                    unreadable.append((case, f"{name}: {_read_failure(exc)}"))
                    break
                # a failure here is one of writing the output
                out[name][(n, *(slice(0, size) for size in np.shape(values)))] = values
            for name in _metrics_in(ds) - described:  # a case that ran after the metric was declared
                if name in out.variables:
                    var = ds[name]
                    out[name].setncatts({k: var.getncattr(k) for k in ("long_name", "units") if k in var.ncattrs()})
                described.add(name)
    if unreadable:
        raise _unreadable(folder, unreadable)
