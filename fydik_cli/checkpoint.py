"""Checkpoints: the complete state of a run in a small self-describing netCDF file, so that
`fydik run --resume` continues an interrupted run from where it was saved, to the same
result bit for bit.

A checkpoint holds, as variables (saved as they are, float64 or integer):

    state, committed, stages, guard[, control]   the integrator (runner._Integrator.snapshot)
    scene.<name>                                 the scene arrays the kernels write
                                                 (engine.scene.STATE_FIELDS: element history)

and, as attributes: the step reached and its time, how far the output file is written
(`fydik_counters`: frames, events), the time of its last frame, the checksums of what the
partial output holds up to there (`fydik_partial_checksums`, digest.py: a resume verifies
them), a hash of the validated scenario (with the JSON of each of its top-level sections,
or a hash of the large ones, to say what changed), the software versions and a checksum of
everything above. It is taken between blocks of steps only (the engine's state is then
complete: no stage is half-done), after the partial file is synced and fsynced (what the
checkpoint counts is on disk before the checkpoint says so), and written atomically: a
temporary file beside the target, fsync, os.replace, fsync of the folder, so the path holds
the previous complete checkpoint or the new one, never a mix.
"""

from __future__ import annotations

import errno
import glob
import hashlib
import json
import os
import re
import shutil
import weakref
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from . import __version__
from .errors import CheckpointError, OptionError
from .variables import size_text

FORMAT = 2
"""2: with the checksums of the partial output, and a checksum of every attribute."""
SUFFIX = ".checkpoint.nc"
DEFAULT_SECONDS = 30.0
_HASH_SALT = b"fydik-checkpoint-1\n"
_EXCLUDE = {"output": {"path", "file"}, "sweep": True, "metrics": True}
"""Left out of the scenario hash: where the output goes, and what only `fydik sweep` reads
(`output.checkpoint` is never dumped: its field is excluded in the model). `output.file`
too: a run with a checkpoint writes its file (it is true), and the checkpoints written
before the key existed resume still."""
_ABSENT_WHEN_NONE = {"initial_state"}
"""Keys added after checkpoints existed: left out of the hash when not given, so that the
checkpoints of scenarios without them resume still."""
_SECTION_TEXT_LIMIT = 4096
"""Sections whose JSON is longer are stored as a hash (and a length), not as text."""
DISK_FULL_BYTES = 1 << 20
"""A write that fails with less than this free on its disk is reported as a full disk
(netCDF reports a full disk only as 'NetCDF: HDF error')."""


@dataclass(frozen=True)
class Settings:
    """Where checkpoints go and how often they are taken (none when `enabled` is false;
    the path is still where `--resume` looks)."""

    path: Path
    every_steps: int | None = None
    every_seconds: float | None = DEFAULT_SECONDS
    enabled: bool = True


def default_path(output: Path) -> Path:
    """'<output stem>.checkpoint.nc' beside the output file (inside it for a path with no
    file name, such as '.': which the run then refuses as an output, runfiles.check)."""
    output = Path(output)
    return output.with_name(output.stem + SUFFIX) if output.name else output / SUFFIX.lstrip(".")


_EVERY = re.compile(r"^\s*(?P<number>\d+(\.\d*)?|\.\d+)\s*(?P<unit>steps?|s|sec|min|m|h)?\s*$")


def parse_every(text: str) -> tuple[int | None, float | None] | None:
    """`--checkpoint-every`: '500' or '500steps' (steps), '30s', '5min', '2h' (wall time),
    'off' (None). Raises OptionError (a ValueError) with what it accepts."""
    if text.strip().lower() in ("off", "no", "none", "false", "0"):
        return None
    match = _EVERY.match(text.lower())
    if not match:
        raise OptionError(
            f"--checkpoint-every takes a number of steps (500), a wall time (30s, 5min, 2h) or 'off', not '{text}'"
        )
    number, unit = match["number"], match["unit"] or "steps"
    if unit.startswith("step"):
        if "." in number or int(number) < 1:
            raise OptionError(f"--checkpoint-every {text}: a number of steps must be a whole number >= 1")
        return int(number), None
    seconds = float(number) * {"s": 1, "sec": 1, "m": 60, "min": 60, "h": 3600}[unit]
    if seconds <= 0:
        raise OptionError(f"--checkpoint-every {text}: the wall time must be > 0")
    return None, seconds


def settings(output_settings, output_path: Path, every: str | None = None) -> Settings:
    """The checkpoint settings of a run: the scenario's `output.checkpoint`, with
    `--checkpoint-every` (if given) replacing its intervals."""
    declared = output_settings.checkpoint
    enabled = declared is not False
    steps, seconds, path = None, DEFAULT_SECONDS, None
    if not isinstance(declared, bool):
        steps, seconds, path = declared.every_steps, declared.every_seconds, declared.path
    if every is not None:
        parsed = parse_every(every)
        enabled = parsed is not None
        if parsed is not None:
            steps, seconds = parsed
    return Settings(Path(path) if path else default_path(output_path), steps, seconds, enabled)


def write_failure(exc: BaseException, path: Path) -> str:
    """A message for a failed write of `path`: says so when the disk is full."""
    free = _free_bytes(path)
    full = getattr(exc, "errno", None) in (errno.ENOSPC, errno.EDQUOT) or (free is not None and free < DISK_FULL_BYTES)
    if full:
        left = f"; {size_text(free)} free" if free is not None else ""
        return f"no space left on device writing {path} (the disk is full{left}): free some space"
    reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc) or type(exc).__name__
    return f"cannot write {path}: {reason}"


def _free_bytes(path: Path) -> int | None:
    try:
        return shutil.disk_usage(Path(path).parent).free
    except OSError:
        return None


# --- what the run is: the scenario's fingerprint --------------------------------------


def fingerprint(loaded) -> tuple[str, dict[str, dict]]:
    """(hash, sections) of the validated scenario: every expression evaluated, every default
    filled in; the output path, `checkpoint`, `sweep` and `metrics` left out. `sections`
    holds per top-level key the hash of its JSON, and its value when short (with sorted
    keys: mappings written in another order are the same); large sections (the points and
    springs of a big lattice) are hashed as pydantic writes them, in the model's order,
    which takes about 1 s for 10^5 points (so the last one is remembered)."""
    global _last_fingerprint
    if _last_fingerprint is not None and _last_fingerprint[0]() is loaded:
        return _last_fingerprint[1]
    scenario = loaded.scenario
    sections = {}
    for key in type(scenario).model_fields:
        if key in _EXCLUDE and _EXCLUDE[key] is True:
            continue
        if key in _ABSENT_WHEN_NONE and getattr(scenario, key) is None:
            continue
        exclude = {key: _EXCLUDE[key]} if key in _EXCLUDE else None
        piece = scenario.model_dump_json(include={key}, exclude=exclude)
        entry: dict = {}
        if len(piece) <= _SECTION_TEXT_LIMIT:
            value = json.loads(piece)[key]
            piece = json.dumps(value, sort_keys=True, separators=(",", ":"), allow_nan=False)
            entry["value"] = value
        else:
            value = getattr(scenario, key)
            if isinstance(value, (list, dict)):
                entry["items"] = len(value)
        entry["sha256"] = hashlib.sha256(piece.encode()).hexdigest()
        sections[key] = entry
    # the structure as resolved: table files and generators are not in the scenario's text
    sections["structure"] = {"sha256": loaded.topology.digest()}
    start = loaded.start
    if start is not None:  # a staged start: the file it was read from, by path and content
        sections["initial_state_file"] = {
            "value": {"path": str(start.path), "sha256": start.sha256, "frame": start.frame},
            "sha256": hashlib.sha256(f"{start.path}\n{start.sha256}\n{start.frame}".encode()).hexdigest(),
        }
    text = json.dumps({key: entry["sha256"] for key, entry in sections.items()}, sort_keys=True)
    result = hashlib.sha256(_HASH_SALT + text.encode()).hexdigest(), sections
    try:
        _last_fingerprint = (weakref.ref(loaded), result)
    except TypeError:  # not weak-referenceable: no memory
        pass
    return result


_last_fingerprint = None


def versions() -> dict[str, str]:
    import numba

    return {"fydik": __version__, "numba": numba.__version__, "numpy": np.__version__}


# --- the file -------------------------------------------------------------------------


@dataclass
class Checkpoint:
    """A run's state at the end of a block: what `write` saves and `read` gives back."""

    step: int
    """Nominal steps done (dopri5: the nominal step whose time was reached)."""
    time: float
    counters: dict[str, int]
    """How far the output file is written: {'frames': N, ...} (NetcdfWriter.counters)."""
    last_frame_time: float
    """Time of the last frame written (checked against the partial file on resume)."""
    arrays: dict[str, np.ndarray]
    """The mutable state: runner._Integrator.snapshot()."""
    scenario_hash: str
    sections: dict[str, dict]
    method: str
    total_steps: int
    output: str = ""
    """The output file of the run (for messages)."""
    checksums: dict[str, int] = field(default_factory=dict)
    """CRC-32s of the partial output up to here (NetcdfWriter.checksums; digest.py)."""
    scenario_text: str = ""
    overrides: tuple[str, ...] = ()
    software: dict[str, str] = field(default_factory=versions)
    created: str = ""


def _checksum(checkpoint: Checkpoint) -> str:
    """sha256 of everything the checkpoint holds but the checksum itself."""
    digest = hashlib.sha256(_HASH_SALT)
    head = {
        "step": int(checkpoint.step),
        "time": float(checkpoint.time).hex(),
        "counters": {k: int(v) for k, v in checkpoint.counters.items()},
        "last_frame_time": float(checkpoint.last_frame_time).hex(),
        "scenario": checkpoint.scenario_hash,
        "method": checkpoint.method,
        "total_steps": int(checkpoint.total_steps),
        "checksums": {k: int(v) for k, v in checkpoint.checksums.items()},
        "sections": checkpoint.sections,
        "output": checkpoint.output,
        "scenario_text": checkpoint.scenario_text,
        "overrides": list(checkpoint.overrides),
        "software": checkpoint.software,
        "created": checkpoint.created,
    }
    digest.update(json.dumps(head, sort_keys=True).encode("utf-8", "surrogatepass"))
    for name in sorted(checkpoint.arrays):
        values = np.ascontiguousarray(checkpoint.arrays[name])
        digest.update(f"\n{name} {values.dtype.str} {values.shape}\n".encode())
        digest.update(values.view(np.uint8).reshape(-1) if values.size else b"")
    return digest.hexdigest()


def write(path: Path, checkpoint: Checkpoint) -> int:
    """Write atomically (temporary file, fsync, os.replace, fsync of the folder); returns
    the size in bytes. A failure leaves the previous checkpoint in place and raises
    CheckpointError (saying so when the disk is full)."""
    import netCDF4

    path = Path(path)
    temporary = path.with_name(f".{path.name}.{os.getpid()}{_TEMPORARY}")
    checkpoint.created = datetime.now(UTC).isoformat(timespec="seconds")
    try:
        ds = netCDF4.Dataset(temporary, "w", format="NETCDF4")
        try:
            ds.setncatts(
                {
                    "title": "fydik checkpoint",
                    "summary": "complete state of an interrupted fydik run; `fydik run SCENARIO --resume` continues it",
                    "fydik_checkpoint_format": np.int32(FORMAT),
                    "fydik_created": checkpoint.created,
                    "fydik_step": np.int64(checkpoint.step),
                    "fydik_time": float(checkpoint.time),
                    "fydik_total_steps": np.int64(checkpoint.total_steps),
                    "fydik_method": checkpoint.method,
                    "fydik_last_frame_time": float(checkpoint.last_frame_time),
                    "fydik_counters": json.dumps({k: int(v) for k, v in checkpoint.counters.items()}),
                    "fydik_partial_checksums": json.dumps({k: int(v) for k, v in checkpoint.checksums.items()}),
                    "fydik_scenario_hash": checkpoint.scenario_hash,
                    "fydik_scenario_sections": json.dumps(checkpoint.sections, sort_keys=True),
                    "fydik_scenario": checkpoint.scenario_text,
                    "fydik_overrides": "\n".join(checkpoint.overrides),
                    "fydik_output": checkpoint.output,
                    "fydik_software": json.dumps(checkpoint.software, sort_keys=True),
                    "fydik_checksum": _checksum(checkpoint),
                }
            )
            for name, values in checkpoint.arrays.items():
                values = np.asarray(values)
                stored = values.view(np.uint8) if values.dtype == np.bool_ else values
                dims = tuple(f"{name}_{axis}" for axis in range(values.ndim))
                for dim, size in zip(dims, values.shape):
                    ds.createDimension(dim, size)
                var = ds.createVariable(name, stored.dtype, dims)
                if values.size:
                    var[...] = stored
                var.setncatts({"dtype": values.dtype.str, "shape": json.dumps(list(values.shape))})
        finally:
            ds.close()
        with open(temporary, "rb") as handle:
            os.fsync(handle.fileno())
        os.replace(temporary, path)
        _fsync_folder(path.parent)
    except (OSError, RuntimeError) as exc:
        message = write_failure(exc, path)
        try:
            temporary.unlink(missing_ok=True)
        except OSError:
            pass
        kept = " (the previous checkpoint is kept)" if path.exists() else ""
        raise CheckpointError(f"cannot save the checkpoint {path}: {message}{kept}") from None
    except BaseException:  # interrupted while writing: the previous checkpoint stays
        temporary.unlink(missing_ok=True)
        raise
    return path.stat().st_size


_TEMPORARY = ".tmp"


def remove_temporaries(path: Path):
    """Remove the temporary files of checkpoints of `path` that were being written when
    their run was killed ('.<name>.<pid>.tmp'); only for a run that claims `path`
    (runfiles.claim: no other run is writing one)."""
    path = Path(path)
    for stale in path.parent.glob(f".{glob.escape(path.name)}.*{_TEMPORARY}"):
        if stale.name[len(path.name) + 2 : -len(_TEMPORARY)].isdigit():
            try:
                stale.unlink()
            except OSError:
                pass


def _fsync_folder(folder: Path):
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def read(path: Path) -> Checkpoint:
    """Read and verify a checkpoint (format, completeness, checksum); CheckpointError if it
    is missing or corrupt."""
    import netCDF4

    path = Path(path)
    if not path.exists():
        raise CheckpointError(
            f"no checkpoint at {path}: nothing to resume (run without --resume to start "
            "the run; checkpoints are written every 30 s of wall time by default)"
        )
    advice = "run without --resume to start over"
    try:
        ds = netCDF4.Dataset(path, "r")
    except Exception as exc:  # noqa: BLE001 - netCDF raises OSError, RuntimeError, AttributeError, ... on damage
        raise CheckpointError(
            f"the checkpoint {path} is unreadable ({_reason(exc)}): it is corrupt or not a checkpoint; {advice}"
        ) from None
    try:
        ds.set_auto_mask(False)
        attrs = {k: ds.getncattr(k) for k in ds.ncattrs()}
        if attrs.get("title") != "fydik checkpoint" or "fydik_checkpoint_format" not in attrs:
            raise CheckpointError(f"{path} is not a fydik checkpoint; {advice}")
        if int(np.asarray(attrs["fydik_checkpoint_format"]).reshape(-1)[0]) != FORMAT:
            raise CheckpointError(
                f"the checkpoint {path} has format {attrs['fydik_checkpoint_format']}, this "
                f"fydik reads format {FORMAT}; {advice}"
            )
        arrays = {}
        for name, var in ds.variables.items():
            shape = tuple(json.loads(var.getncattr("shape")))
            dtype = np.dtype(var.getncattr("dtype"))
            values = np.asarray(var[...]) if np.prod(shape, dtype=np.int64) else np.zeros(shape, var.dtype)
            if values.shape != shape:
                raise ValueError(f"variable {name} has shape {values.shape}, not {shape}")
            arrays[name] = values.view(np.bool_) if dtype == np.bool_ else values.astype(dtype, copy=False)
        checkpoint = Checkpoint(
            step=int(attrs["fydik_step"]),
            time=float(attrs["fydik_time"]),
            counters={k: int(v) for k, v in json.loads(attrs["fydik_counters"]).items()},
            last_frame_time=float(attrs["fydik_last_frame_time"]),
            arrays=arrays,
            checksums={k: int(v) for k, v in json.loads(attrs["fydik_partial_checksums"]).items()},
            scenario_hash=str(attrs["fydik_scenario_hash"]),
            sections=json.loads(attrs["fydik_scenario_sections"]),
            method=str(attrs["fydik_method"]),
            total_steps=int(attrs["fydik_total_steps"]),
            output=str(attrs.get("fydik_output", "")),
            scenario_text=str(attrs.get("fydik_scenario", "")),
            overrides=tuple(o for o in str(attrs.get("fydik_overrides", "")).split("\n") if o),
            software=json.loads(attrs["fydik_software"]),
            created=str(attrs.get("fydik_created", "")),
        )
        expected = str(attrs["fydik_checksum"])
    except CheckpointError:
        raise
    except Exception as exc:  # noqa: BLE001 - any damage (netCDF's errors, bad JSON, shapes, types)
        raise CheckpointError(f"the checkpoint {path} is corrupt ({_reason(exc)}); {advice}") from None
    finally:
        try:
            ds.close()
        except Exception:  # noqa: BLE001 - already reported, or read in full
            pass
    try:
        matches = _checksum(checkpoint) == expected
    except Exception:  # noqa: BLE001 - values no checkpoint holds (the checksum cannot even be computed)
        matches = False
    if not matches:
        raise CheckpointError(f"the checkpoint {path} is corrupt (its checksum does not match its contents); {advice}")
    return checkpoint


def _reason(exc: BaseException) -> str:
    text = str(exc)
    return f"{type(exc).__name__}: {text[:200]}" if text else type(exc).__name__


def peek(path: Path) -> tuple[int, float, int] | None:
    """(step, time, total steps) of a checkpoint, or None if there is none or it is
    unreadable (for the notice that a fresh run discards it)."""
    import netCDF4

    try:
        with netCDF4.Dataset(path, "r") as ds:
            return (
                int(ds.getncattr("fydik_step")),
                float(ds.getncattr("fydik_time")),
                int(ds.getncattr("fydik_total_steps")),
            )
    except Exception:  # noqa: BLE001 - any unreadable file: nothing to report
        return None


# --- what changed ---------------------------------------------------------------------


def changes(checkpoint: Checkpoint, loaded) -> list[str]:
    """What differs between the run that wrote the checkpoint and this one: the changed
    top-level sections of the scenario (with old → new values where they are short), and
    the software versions. Empty when the resume continues the same run."""
    digest, sections = fingerprint(loaded)
    found = []
    if digest != checkpoint.scenario_hash:
        for key in sorted(set(sections) | set(checkpoint.sections)):
            old, new = checkpoint.sections.get(key), sections.get(key)
            if old is None or new is None:
                found.append(f"{key} ({'added' if old is None else 'removed'})")
            elif old["sha256"] != new["sha256"]:
                found.append(_describe(key, old, new))
        if not found:
            found.append("the scenario (same sections, different hash)")
    now = versions()
    for name in ("fydik", "numba", "numpy"):
        before = checkpoint.software.get(name)
        if before != now[name]:
            found.append(f"{name} version {before} → {now[name]}")
    return found


def _describe(key: str, old: dict, new: dict) -> str:
    if "value" in old and "value" in new:
        a, b = old["value"], new["value"]
        if isinstance(a, dict) and isinstance(b, dict):
            parts = [
                f"{k}: {_short(a.get(k))} → {_short(b.get(k))}" for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)
            ]
            more = f", and {len(parts) - 4} more" if len(parts) > 4 else ""
            return f"{key} ({', '.join(parts[:4])}{more})"
        if isinstance(a, list) and isinstance(b, list) and len(json.dumps(a) + json.dumps(b)) > 80:
            return f"{key} ({len(a)} → {len(b)} items)" if len(a) != len(b) else f"{key} (changed)"
        return f"{key}: {_short(a)} → {_short(b)}"
    a, b = old.get("items"), new.get("items")
    if a is not None and b is not None and a != b:
        return f"{key} ({a} → {b} items)"
    return f"{key} (changed)"


def _short(value) -> str:
    text = json.dumps(value, separators=(",", ":")) if not isinstance(value, str) else value
    return text if len(text) <= 40 else text[:37] + "..."


# --- when and what: one run's checkpoints ---------------------------------------------

SCENARIO_TEXT_LIMIT = 1 << 16
"""Longer scenario texts are not copied into checkpoints (the output file holds it)."""


class Checkpointer:
    """Takes the checkpoints of one run: when one is due (every `every_steps` steps and/or
    every `every_seconds` of wall time since the last, or since the start) and of what (the
    integrator's snapshot, the writer's counters). The scenario's hash is computed once."""

    def __init__(self, settings: Settings, loaded, compiled, output: Path, step: int, now: float):
        self.settings, self.loaded, self.compiled, self.output = settings, loaded, compiled, Path(output)
        self._identity: tuple[str, dict] | None = None
        self.last_step, self.last_time = step, now
        self.saved: Path | None = None
        """The checkpoint this run last wrote (None before the first)."""
        self.write_seconds: list[float] = []

    @property
    def identity(self) -> tuple[str, dict]:
        """The scenario's fingerprint, computed at the first checkpoint (about 1 s for 10^5
        points: a short run that never saves one does not pay it)."""
        if self._identity is None:
            self._identity = fingerprint(self.loaded)
        return self._identity

    def steps_left(self, step: int) -> int | None:
        """Steps to the next step-driven checkpoint (caps the next block), or None."""
        if not self.settings.every_steps:
            return None
        return max(1, self.last_step + self.settings.every_steps - step)

    def due(self, step: int, now: float) -> bool:
        s = self.settings
        if step <= self.last_step:
            return False
        return bool(
            (s.every_steps and step >= self.last_step + s.every_steps)
            or (s.every_seconds and now - self.last_time >= s.every_seconds)
        )

    def save(self, integrator, writer, step: int, last_frame_time: float) -> Path:
        """Write a checkpoint of the run as it is between two blocks."""
        import time as wallclock

        tick = wallclock.perf_counter()
        text = self.loaded.text
        if len(text) > SCENARIO_TEXT_LIMIT:
            text = f"({len(text):,} characters: see fydik_scenario in the output file)"
        checkpoint = Checkpoint(
            step=step,
            time=integrator.time(step),
            counters=writer.counters(),
            last_frame_time=last_frame_time,
            arrays=integrator.snapshot(),
            scenario_hash=self.identity[0],
            sections=self.identity[1],
            method=self.compiled.method,
            total_steps=self.compiled.total_steps,
            output=str(self.output),
            checksums=writer.checksums(),
            scenario_text=text,
            overrides=tuple(self.loaded.overrides),
        )
        try:  # what the checkpoint counts reaches the file (a killed process), then the disk (a crash)
            writer.sync()
            with open(writer.partial, "rb") as handle:
                os.fsync(handle.fileno())
        except (OSError, RuntimeError) as exc:
            raise CheckpointError(
                f"cannot save the checkpoint {self.settings.path}: {write_failure(exc, writer.partial)}"
            ) from None
        write(self.settings.path, checkpoint)
        now = wallclock.perf_counter()
        self.write_seconds.append(now - tick)
        self.last_step, self.last_time = step, now
        self.saved = self.settings.path
        return self.settings.path

    def discard(self):
        """The run is complete: its checkpoint is of no more use."""
        try:
            self.settings.path.unlink(missing_ok=True)
        except OSError:
            pass
