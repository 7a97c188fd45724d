"""Results → netCDF4, streamed frame block by frame block.

The file is written beside the target as '<stem>.partial.nc' and moved into place only
when complete, so the requested path never holds a half-written file. An interrupted or
failed run leaves the partial file, readable, with its `fydik_status` saying why. The
writer syncs when the runner says (after each block of frames and its events: what a
checkpoint then counts is on disk), and, when given a `digest.Digest`, keeps the checksums
of what it wrote that a checkpoint stores and a resume verifies (`verify_partial`).
"""

from __future__ import annotations

import os
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from . import __version__
from .compile import CompiledScene
from .digest import CREATED, Digest, differences, read_back, slab
from .engine.scene import FrameRecord
from .frames import scene_sizes
from .variables import in_groups, layout

# CF time coordinates need a reference time; the run starts at this arbitrary epoch.
# xarray decodes it to datetimes; open with decode_times=False (or fydik_cli.open_result)
# to get plain seconds.
TIME_UNITS = "seconds since 1970-01-01 00:00:00"
CHUNK_CACHE_BYTES = 4 << 20
EVENT_KINDS = {1: "yield", 2: "break", 3: "unload"}


SUPPORT_FLAGS = {1: "x_fixed", 2: "y_fixed", 4: "velocity_fixed", 8: "prescribed_motion"}
"""The bits of `point_support`: position held in x, in y; a velocity held; a prescribed motion."""


def support_flags(compiled: CompiledScene) -> np.ndarray:
    """`point_support` of every point, from the compiled prescriptions (a prescribed motion
    has a time function; a fixed value has none)."""
    sc = compiled.scene
    flags = np.zeros(compiled.n_points, dtype=np.int8)
    moved = sc.presc_tf >= 0
    held = ~moved
    position = ~sc.presc_velocity
    for bit, chosen in (
        (1, held & position & (sc.presc_axis == 0)),
        (2, held & position & (sc.presc_axis == 1)),
        (4, held & sc.presc_velocity),
        (8, moved),
    ):
        np.bitwise_or.at(flags, sc.presc_point[chosen], np.int8(bit))
    return flags


def partial_path(path: Path) -> Path:
    return path.with_name(path.stem + ".partial" + (path.suffix or ".nc"))


def rebuild_path(partial: Path) -> Path:
    """Where `NetcdfWriter.rebuild` writes a partial file again before moving it over it."""
    return partial.with_name(f".{partial.name}.rebuild")


def output_path(loaded, output: str | Path | None = None) -> Path:
    """Where a run writes: `output` (-o), else the scenario's output.path, else '<name>.nc'
    (a ScenarioError if the name cannot be a file's: it is free text, the file name is not)."""
    if output is not None or loaded.scenario.output.path:
        return Path(output if output is not None else loaded.scenario.output.path)
    name = loaded.scenario.name
    separators = [sep for sep in (os.sep, os.altsep) if sep and sep in name]
    why = (
        f"it contains '{separators[0]}'"
        if separators
        else "it is empty"
        if not name.strip()
        else "it is too long"
        if len(f"{name}.checkpoint.nc".encode("utf-8", "replace")) > NAME_MAX
        else None
    )
    if why is not None:
        from .errors import Problem, ScenarioError

        shown = name if len(name) <= 40 else name[:40] + "…"
        raise ScenarioError(
            [
                Problem(
                    ("name",),
                    f"{shown!r} cannot be the name of the output file ({why}): "
                    "give the file with -o FILE or output.path",
                )
            ]
        )
    return Path(f"{name}.nc")


NAME_MAX = 255
"""Bytes of a file name (ext4, xfs, apfs, ntfs)."""


class NetcdfWriter:
    """Creates the file, appends frames, and finishes (rename) or abandons (keep partial).
    `partial`: where to write instead of '<stem>.partial.nc' (a rebuild of a damaged one)."""

    digest: Digest | None = None
    """The checksums of what is appended (None: none kept; a run with checkpoints sets it)."""

    def __init__(
        self,
        path: Path,
        compiled: CompiledScene,
        variables: list[str],
        attributes: dict,
        precision: str = "float64",
        compression: int = 0,
        mesh_positions=None,
        partial: Path | None = None,
    ):
        import netCDF4

        self.path = Path(path)
        self.partial = Path(partial) if partial is not None else partial_path(self.path)
        self.partial.unlink(missing_ok=True)
        self._columns(compiled, variables)
        self.frames = 0
        self.events = 0
        dtype = "f8" if precision == "float64" else "f4"
        comp = {"zlib": True, "complevel": compression} if compression else {}
        ds = self.ds = netCDF4.Dataset(self.partial, "w", format="NETCDF4")
        ds.setncatts(attributes)
        ds.createDimension("time", None)
        ds.createDimension("point", compiled.n_points)
        # netCDF makes a dimension of length 0 unlimited (and xarray then warns on every
        # re-save): a kind of element the scene lacks has no dimension, and no variables
        if compiled.spring_ids:
            ds.createDimension("spring", len(compiled.spring_ids))
            ds.createDimension("two", 2)
        if compiled.rotational_ids:
            ds.createDimension("rotational_spring", len(compiled.rotational_ids))
            ds.createDimension("three", 3)

        time = ds.createVariable("time", "f8", ("time",))
        time.setncatts(
            {
                "units": TIME_UNITS,
                "calendar": "standard",
                "units_metadata": "leap_seconds: none",
                "standard_name": "time",
                "axis": "T",
                "long_name": "simulated time since the start of the run",
            }
        )

        def labels(name, dim, ids, what):
            var = ds.createVariable(name, str, (dim,))
            var[:] = np.array(ids, dtype=object)
            var.setncatts({"long_name": f"{what} id"})

        labels("point_id", "point", compiled.point_ids, "mass point")
        if compiled.spring_ids:
            labels("spring_id", "spring", compiled.spring_ids, "translational spring")
        if compiled.rotational_ids:
            labels("rotational_spring_id", "rotational_spring", compiled.rotational_ids, "rotational spring")

        sc = compiled.scene
        n = compiled.n_points
        x0, y0 = compiled.initial_state[:n], compiled.initial_state[n : 2 * n]
        if compiled.spring_ids:
            # The UGRID-1.0 1D network of the structure: points are its nodes, springs its
            # edges (xugrid and other UGRID tools open it). CF-1.11 takes in UGRID by
            # reference (§5.9), so cf_role = "mesh_topology" is right; compliance-checker
            # (6.1) still knows only the discrete-sampling cf_roles and reports this one:
            # the checker's gap, its one finding on these files (tests/test_output.py).
            mesh = ds.createVariable("network", "i4")
            mesh.setncatts(
                {
                    "cf_role": "mesh_topology",
                    "long_name": "spring network of the structure",
                    "topology_dimension": np.int32(1),
                    "node_coordinates": "node_x node_y",
                    "node_dimension": "point",
                    "edge_dimension": "spring",
                    "edge_node_connectivity": "spring_points",
                }
            )
        on_node = {"mesh": "network", "location": "node"} if compiled.spring_ids else {}
        on_edge = {"mesh": "network", "location": "edge"}
        for name, values, what in (("node_x", x0, "x"), ("node_y", y0, "y")):
            var = ds.createVariable(name, "f8", ("point",))
            var[:] = values
            var.setncatts({"units": "m", "long_name": f"initial {what} coordinate of mass point"})
        ds.createVariable("mass", "f8", ("point",))[:] = sc.mass
        ds["mass"].setncatts({"units": "kg", "long_name": "mass of mass point", **on_node})
        if compiled.spring_ids:
            conn = ds.createVariable("spring_points", "i4", ("spring", "two"))
            conn[:] = np.stack([sc.spring_i, sc.spring_j], axis=1)
            conn.setncatts(
                {
                    "start_index": np.int32(0),
                    "long_name": "indices of the two points of each spring (point 1 -> point 2)",
                }
            )
            rest = ds.createVariable("rest_length", "f8", ("spring",))
            rest[:] = sc.spring_rest
            rest.setncatts({"units": "m", "long_name": "rest length of translational spring", **on_edge})
        if compiled.rotational_ids:
            conn = ds.createVariable("rotational_spring_points", "i4", ("rotational_spring", "three"))
            conn[:] = np.stack([sc.rot_i, sc.rot_j, sc.rot_k], axis=1)
            conn.setncatts(
                {
                    "start_index": np.int32(0),
                    "long_name": "indices of points i, j (centre), k of each rotational spring",
                }
            )

        # how the structure is held and loaded (for pictures: fydik view draws them)
        support = ds.createVariable("point_support", "i1", ("point",))
        support[:] = support_flags(compiled)
        support.setncatts(
            {
                "long_name": "how the mass point is supported (0: free)",
                "flag_masks": np.array(list(SUPPORT_FLAGS), "i1"),
                "flag_meanings": " ".join(SUPPORT_FLAGS.values()),
                **on_node,
            }
        )
        if compiled.load_force is not None and np.any(compiled.load_force):
            for axis, name in enumerate(("load_fx", "load_fy")):
                var = ds.createVariable(name, "f8", ("point",))
                var[:] = compiled.load_force[:, axis]
                var.setncatts(
                    {
                        "units": "N",
                        "long_name": f"{'xy'[axis]} component of the loads on the mass point "
                        "(nominal: each times its time function, if it has one; gravity not included)",
                        **on_node,
                    }
                )

        self.vars = {"time": time}
        sizes = scene_sizes(compiled)
        for variable in self.variables:
            if not variable.present(sizes):  # an absent kind of element, or one without history laws
                continue
            name = variable.name
            if variable.stored_at_precision:
                size = variable.width(sizes)
                var = ds.createVariable(
                    name, dtype, ("time", variable.dim), chunksizes=self._chunks(size, compiled.n_frames), **comp
                )
            else:
                var = ds.createVariable(name, "f8", ("time",))
            var.setncatts(variable.attributes(mesh=bool(compiled.spring_ids)))
            # frames are written once, in order: a small chunk cache is enough (netCDF's
            # default, tens of MB per variable, made the writer's memory grow with the run)
            var.set_var_chunk_cache(size=CHUNK_CACHE_BYTES, nelems=61, preemption=1.0)
            self.vars[name] = var
        if compiled.scene.spring_history.shape[0] + compiled.scene.rot_history.shape[0]:
            self._create_events(ds)
        self.set_status("running")

    def _create_events(self, ds):
        """The event list of history-dependent laws: when which element yielded, broke or unloaded."""
        ds.createDimension("event", None)
        specs = {
            "event_time": ("f8", {"units": "s", "long_name": "simulated time of the event (an accepted state)"}),
            "event_kind": (
                "i1",
                {
                    "long_name": "kind of event",
                    "flag_values": np.array(list(EVENT_KINDS), "i1"),
                    "flag_meanings": " ".join(EVENT_KINDS.values()),
                },
            ),
            "event_element_type": (
                "i1",
                {
                    "long_name": "kind of element of the event",
                    "flag_values": np.array([0, 1], "i1"),
                    "flag_meanings": "spring rotational_spring",
                },
            ),
            "event_element": (
                "i4",
                {
                    "long_name": "index of the element (into dimension spring or rotational_spring)",
                    "start_index": np.int32(0),
                },
            ),
        }
        self.event_vars = {}
        for name, (dtype, attributes) in specs.items():
            var = ds.createVariable(name, dtype, ("event",))
            var.setncatts(attributes)
            self.event_vars[name] = var
        ds.setncattr("fydik_events_dropped", np.int64(0))

    def append_events(self, times, kinds, types, elements, dropped: int = 0):
        """Append events (recorded by the kernels in time order)."""
        a, b = self.events, self.events + times.size
        for name, values in (
            ("event_time", times),
            ("event_kind", kinds),
            ("event_element_type", types),
            ("event_element", elements),
        ):
            self._put(name, self.event_vars[name], a, b, values)
        self.events = b
        if dropped:
            self.ds.setncattr("fydik_events_dropped", np.int64(self.ds.getncattr("fydik_events_dropped") + dropped))

    @staticmethod
    def _chunks(size: int, frames: int):
        """About 2 MB per chunk, never more frames than the run writes (a chunk is
        allocated whole, so an oversized one bloats a short file)."""
        return (max(1, min(frames, (1 << 18) // max(size, 1))), max(size, 1))

    def _put(self, name: str, var, a: int, b: int, values):
        """Write values a:b of a growing variable, as the file stores them (cast here, not by
        netCDF, so that the checksum is of the stored bytes: the same rounding)."""
        values = np.asarray(values)
        if values.dtype != var.dtype:
            with np.errstate(over="ignore"):  # float64 beyond float32's range: inf, as netCDF casts
                values = values.astype(var.dtype)
        if self.digest is not None:
            self.digest.add(name, values)
        var[a:b] = values

    def _columns(self, compiled: CompiledScene, groups):
        """The variables of the chosen groups, in the file's order, and where each is in a frame record."""
        self.variables = in_groups(groups)
        self.columns = layout(scene_sizes(compiled))

    def append(self, frames: FrameRecord):
        """Append a block of frames (engine/scene.FrameRecord, the frame index first); `sync`
        makes them durable."""
        count = frames.time.size
        if count == 0:
            return
        a, b = self.frames, self.frames + count
        self._put("time", self.vars["time"], a, b, frames.time)
        for name, var in self.vars.items():
            if name == "time":
                continue
            field, start, stop = self.columns[name]
            values = getattr(frames, field)
            self._put(name, var, a, b, values[:, start:stop] if var.ndim == 2 else values[:, start])
        self.frames = b

    def sync(self):
        """Hand everything written so far from HDF5's caches to the file (a killed process
        then leaves it readable, with all of it; an fsync makes it survive the machine)."""
        self.ds.sync()

    def counters(self) -> dict[str, int]:
        """How far each growing dimension is written: saved in a checkpoint and given back
        to `reopen` (a writer that appends along another dimension adds its counter here)."""
        counters = {"frames": self.frames}
        if getattr(self, "event_vars", None):
            counters["events"] = self.events
            counters["events_dropped"] = int(self.ds.getncattr("fydik_events_dropped"))
        return counters

    def checksums(self) -> dict[str, int]:
        """The digest's sums of what is written (empty without a digest); the first call
        reads back what the file was created with (digest.CREATED)."""
        if self.digest is None:
            return {}
        if not self.digest.has_created:
            self.digest.add_created(self.ds)
        return dict(self.digest.sums)

    @classmethod
    def reopen(
        cls,
        path: Path,
        compiled: CompiledScene,
        variables: list[str],
        attributes: dict,
        counters: dict[str, int],
        digest: Digest | None = None,
    ) -> NetcdfWriter:
        """Continue the partial file of an interrupted run (`fydik run --resume`): appending
        starts at the checkpoint's counters, over anything written after the checkpoint
        (`verify_partial` first: it checks what the checkpoint vouches for and gives the
        `digest` to go on with). Raises ValueError when the file does not fit the run, and
        whatever netCDF raises when it cannot be opened or written (`rebuild` then)."""
        import netCDF4

        self = cls.__new__(cls)
        self.path = Path(path)
        self.partial = partial_path(self.path)
        self._columns(compiled, variables)
        self.digest = digest
        ds = self.ds = netCDF4.Dataset(self.partial, "a")
        try:
            sizes = {
                "point": compiled.n_points,
                "spring": len(compiled.spring_ids),
                "rotational_spring": len(compiled.rotational_ids),
            }
            for dim, size in sizes.items():  # an absent kind of element has no dimension
                if (ds.dimensions[dim].size if dim in ds.dimensions else 0) != size:
                    raise ValueError(f"its dimension '{dim}' is not of size {size}")
            self.vars = {"time": ds.variables["time"]}
            for variable in self.variables:
                if variable.name in ds.variables:
                    var = self.vars[variable.name] = ds.variables[variable.name]
                    var.set_var_chunk_cache(size=CHUNK_CACHE_BYTES, nelems=61, preemption=1.0)
                elif variable.requires is None:  # the others exist only with their elements
                    raise ValueError(f"it has no variable '{variable.name}'")
            self.event_vars = {name: var for name, var in ds.variables.items() if var.dimensions == ("event",)}
            self.frames, self.events = int(counters["frames"]), int(counters.get("events", 0))
            if "events_dropped" in counters:
                ds.setncattr("fydik_events_dropped", np.int64(counters["events_dropped"]))
            written = ds.dimensions["time"].size
            if written < self.frames:
                raise ValueError(f"it has {written} frames, fewer than the {self.frames} the checkpoint counts")
            ds.setncatts(attributes)
            self.set_status("running")
            ds.sync()
        except BaseException:
            _close(ds)
            raise
        return self

    def write_metrics(self, values: dict[str, float | None], attributes: dict[str, dict]):
        """Store the scenario's metrics as scalar variables, one per metric, named as the
        metric, and list their names in the global attribute `fydik_metrics`.

        Variables rather than global attributes, because that is where xarray users look for
        numbers: `ds["midspan"]` is a 0-d DataArray with its `units` and `long_name` (which
        an attribute cannot carry), a metric without a value (a threshold never crossed) is
        NaN through `_FillValue` as in any netCDF variable, and the names are those of the
        variables of a collected sweep, where each metric is a variable along `case`
        (`xr.concat` of several runs lines them up the same way). Written again, in place,
        by a run that resumes after them."""
        for name, value in values.items():
            var = self.ds.variables.get(name)
            if var is None:
                var = self.ds.createVariable(name, "f8", (), fill_value=np.nan)
            var.setncatts(attributes.get(name, {}))
            var.assignValue(np.nan if value is None else value)
        self.ds.setncattr("fydik_metrics", " ".join(values))

    @classmethod
    def rebuild(
        cls,
        path: Path,
        compiled: CompiledScene,
        variables: list[str],
        attributes: dict,
        counters: dict[str, int],
        precision: str = "float64",
        compression: int = 0,
    ) -> Digest:
        """Write the partial file again, with its frames and events up to the checkpoint
        (verified before: `verify_partial`), when it cannot be continued in place (its
        metadata was damaged after the checkpoint, by a full disk say): a new file beside
        it, those values copied in, then moved over it (fsync, os.replace), so that the
        partial path holds the damaged file or the rebuilt one, never less. Returns the
        digest of what was copied; `reopen` continues the rebuilt file."""
        import netCDF4

        partial = partial_path(Path(path))
        temporary = rebuild_path(partial)
        frames, events = int(counters["frames"]), int(counters.get("events", 0))
        new = cls(
            path,
            compiled,
            variables,
            {k: v for k, v in attributes.items() if k != "history"},
            precision,
            compression,
            partial=temporary,
        )
        new.digest = Digest()
        try:
            with netCDF4.Dataset(partial, "r") as source:
                source.set_auto_mask(False)
                for name, var in [*new.vars.items(), *(getattr(new, "event_vars", None) or {}).items()]:
                    count = frames if var.dimensions[0] == "time" else events
                    step = slab(var)
                    for start in range(0, count, step):
                        stop = min(count, start + step)
                        new._put(name, var, start, stop, np.asarray(source.variables[name][start:stop]))
                try:
                    history = str(source.getncattr("history"))
                except Exception:  # noqa: BLE001 - a damaged attribute: the history is what is lost
                    history = "(the history of the run before this resume was lost with the damaged partial file)"
            new.frames, new.events = frames, events
            if "events_dropped" in counters:
                new.ds.setncattr("fydik_events_dropped", np.int64(counters["events_dropped"]))
            new.ds.setncattr("history", history)
            new.ds.close()
            with open(temporary, "rb") as handle:
                os.fsync(handle.fileno())
            os.replace(temporary, partial)
        except BaseException:
            _close(new.ds)
            temporary.unlink(missing_ok=True)
            raise
        return new.digest.growing()

    def add_history(self, line: str):
        """Add a line to the `history` attribute (a resumed run)."""
        old = self.ds.getncattr("history") if "history" in self.ds.ncattrs() else ""
        self.ds.setncattr("history", f"{old}\n{line}" if old else line)

    def set_status(self, status: str):
        self.ds.setncattr("fydik_status", status)

    def finish(self) -> Path:
        """Close and move the complete file to its requested path."""
        self.set_status("complete")
        self.ds.close()
        with open(self.partial, "rb") as handle:
            os.fsync(handle.fileno())
        os.replace(self.partial, self.path)
        return self.path

    def abandon(self, status: str) -> Path:
        """Close the partial file, readable, marked with why it is incomplete."""
        try:
            self.set_status(status)
        finally:
            self.ds.close()
        return self.partial


def _close(ds):
    """Close a dataset whose file may be damaged (its close fails too): never over the
    error being reported."""
    try:
        ds.close()
    except Exception:  # noqa: BLE001 - the file is already reported damaged
        pass


class PartialMismatch(ValueError):
    """The partial file is readable but does not hold what the checkpoint vouches for."""


def verify_partial(
    partial: Path, compiled: CompiledScene, counters: dict[str, int], checksums: dict[str, int], last_frame_time: float
) -> Digest:
    """Read the partial file of an interrupted run (read-only) and check what its
    checkpoint vouches for: this scene's dimensions, at least the frames and events it
    counts, its last frame at the checkpoint's time, and the same checksums of all of it
    (digest.py). Returns the digest to continue from. PartialMismatch says what differs;
    anything else raised (by netCDF: OSError, RuntimeError, AttributeError, ...) means the
    file cannot be read."""
    import netCDF4

    frames, events = int(counters["frames"]), int(counters.get("events", 0))
    ds = netCDF4.Dataset(partial, "r")
    try:
        ds.set_auto_mask(False)
        sizes = {
            "point": compiled.n_points,
            "spring": len(compiled.spring_ids),
            "rotational_spring": len(compiled.rotational_ids),
        }
        for dim, size in sizes.items():  # a file may have no dimension for an absent kind of element
            if (ds.dimensions[dim].size if dim in ds.dimensions else 0) != size:
                raise PartialMismatch(f"its dimension '{dim}' is not of size {size}")
        written = ds.dimensions["time"].size if "time" in ds.dimensions else 0
        if written < frames:
            raise PartialMismatch(f"it has {written} frames, fewer than the {frames} the checkpoint counts")
        if written > compiled.n_frames:
            raise PartialMismatch(f"it has {written} frames, more than this run writes ({compiled.n_frames})")
        if events and ("event" not in ds.dimensions or ds.dimensions["event"].size < events):
            raise PartialMismatch(f"it has fewer than the {events} events the checkpoint counts")
        found_time = float(ds.variables["time"][frames - 1]) if frames else last_frame_time
        if found_time != last_frame_time:
            raise PartialMismatch(
                f"its frame {frames} is at t = {found_time:g} s, the checkpoint's last at t = {last_frame_time:g} s"
            )
        try:
            found = read_back(ds, checksums, frames, events)
        except KeyError as exc:
            raise PartialMismatch(f"it has no variable '{str(exc.args[0]).removeprefix(CREATED)}'") from None
        wrong = differences(checksums, found)
        if wrong:
            what = ", ".join(
                f"{name[len(CREATED) :]} as created" if name.startswith(CREATED) else name for name in wrong
            )
            raise PartialMismatch(
                f"its values up to the checkpoint differ from those the checkpoint recorded "
                f"(checksums of {what}): the file was changed or damaged since"
            )
    finally:
        _close(ds)
    return found


def provenance(loaded, compiled: CompiledScene) -> dict:
    """Global attributes: CF conventions, what made the file, and from what."""
    import numba

    sc = loaded.scenario
    return {
        "Conventions": "CF-1.11 UGRID-1.0" if compiled.spring_ids else "CF-1.11",  # no springs: no network
        "title": sc.name,
        "summary": sc.description or f"FyDiK2D simulation '{sc.name}'",
        "source": f"fydik {__version__} (numba {numba.__version__}, numpy {np.__version__})",
        "history": f"{datetime.now(UTC).isoformat(timespec='seconds')} fydik run"
        + (f" {loaded.path}" if loaded.path else "")
        + "".join(f" --set {o}" for o in loaded.overrides),
        "fydik_version": __version__,
        "numba_version": numba.__version__,
        "fydik_scenario": loaded.text,
        "fydik_overrides": "\n".join(loaded.overrides),
        "solver_method": compiled.method,
        "solver_step": compiled.step,
        "solver_end_time": compiled.end_time,
        "solver_steps": compiled.total_steps,
        "output_every": compiled.every,
        **_start_attributes(loaded.start),
    }


def _start_attributes(start) -> dict:
    """Where a staged analysis started (docs/stages.md): its time is the stage's, from 0;
    the earlier run's time of the start is fydik_initial_state_time."""
    if start is None:
        return {}
    return {
        "fydik_initial_state": str(start.path),
        "fydik_initial_state_sha256": start.sha256,
        "fydik_initial_state_time": start.time,
        "fydik_initial_state_frame": np.int64(start.frame),
    }
