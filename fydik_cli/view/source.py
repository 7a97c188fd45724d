"""Where the viewer's frames come from: the `FrameSource` interface, and `FileSource`, a
result file read as it is or followed while a run writes it.

The viewer asks a source three things: how many frames there are so far (`refresh`), the
values of some variables over frames i..j (`read`), and to wait until that changes
(`wait`). `fydik view result.nc` reads a finished file; `fydik view --follow
result.partial.nc` (and `fydik run --view`, which starts such a follower beside the run)
follows a partial file as the run appends to it, block by block:

- HDF5 locks the files it writes, so this process must read without locks: set
  `HDF5_USE_FILE_LOCKING=FALSE` before netCDF4 is first imported (`reading_without_locks`);
  it reopens the file whenever it changed, closing its old handle first (HDF5 shares one
  handle per file within a process, with the metadata it read: a second open beside the
  first would never see the new frames).
- The writer syncs after each block; a read that lands in the middle of one (a torn
  read: an HDF5 error, or frames not yet filled) is retried on a freshly opened file.
- When the run ends, the partial file is renamed to the final name (followed there), or
  stays with its `fydik_status` saying why it stopped; a resume reopens it and writes over
  the frames after its checkpoint (fewer frames than before: the `generation` grows and the
  page drops what it cached), and a fresh run replaces it (a new file: likewise).
"""

from __future__ import annotations

import os
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np

FILL_LIMIT = 9.0e36
"""netCDF's default fill value for floats is 9.97e36: a value this large is a frame not yet written."""
RETRIES = 8


class SourceError(Exception):
    """The file cannot be read (not yet there, or unreadable after every retry)."""


@dataclass(frozen=True)
class SourceState:
    """What a source holds now: `frames` readable, the file's `status` (`complete`,
    `running`, or why a partial file stopped), the `path` read, and a `generation` that
    changes when frames already read may have changed (a resume, a new run)."""

    frames: int
    status: str
    path: str
    generation: int

    @property
    def running(self) -> bool:
        return self.status == "running"


class FrameSource(Protocol):
    """The viewer's data source: a result file, a followed partial file, or (later) a run in
    this process."""

    def refresh(self, force: bool = False) -> SourceState:
        """Look again (cheap when nothing changed) and say what is there."""

    def read(self, names: list[str], start: int, stop: int, case: int | None = None) -> dict[str, np.ndarray]:
        """Each variable over frames start..stop-1 (frame index first), as float32."""

    def wait(self, state: SourceState, timeout: float) -> SourceState:
        """Block until the state differs from `state`, or `timeout` seconds passed."""

    def dataset(self, case: int | None = None):
        """The xarray dataset as it is now (for the structure, the energies, the events)."""


def reading_without_locks():
    """Let this process read files that another one is writing (HDF5 takes file locks
    unless told otherwise before it starts). True when that holds."""
    if os.environ.get("HDF5_USE_FILE_LOCKING") == "FALSE":
        return True
    if "netCDF4" in sys.modules:  # too late: HDF5 read the setting when it started
        return False
    os.environ["HDF5_USE_FILE_LOCKING"] = "FALSE"
    return True


def final_path(partial: Path) -> Path:
    """The name a partial file gets when its run completes (output.partial_path's inverse)."""
    name = partial.name
    if ".partial." in name:
        head, _, tail = name.rpartition(".partial.")
        return partial.with_name(f"{head}.{tail}")
    return partial


class FileSource:
    """A result file (`follow=False`: read once, as it is), or a partial file followed as it
    grows (`follow=True`; it may not exist yet). `case`: of a collected sweep, the case
    (its `case` coordinate value); `select(case)` changes it."""

    def __init__(self, path: str | Path, follow: bool = False, case: int | None = None, poll: float = 0.25):
        self.path = Path(path)
        self.follow = follow
        self.poll = poll
        self.case = case
        self.final = final_path(self.path) if follow else self.path
        self._lock = threading.RLock()
        self._changed = threading.Condition(self._lock)
        self._ds = None  # the opened dataset (the whole file, a sweep with all its cases)
        self._signature = None  # (inode, size, mtime) of the file opened
        self._reading: Path | None = None
        self._state = SourceState(0, "waiting for the file", str(self.path), 0)
        self._checked = 0.0
        if not follow:
            self._open(self.path)

    # --- opening ---------------------------------------------------------------------

    def _where(self) -> Path | None:
        if not self.follow:
            return self.path
        for candidate in (self.path, self.final):  # the partial while running, then its final name
            if candidate.exists():
                return candidate
        return None

    def _open(self, path: Path):
        from .. import open_result

        if self._ds is not None:  # first: HDF5 shares one handle (and its stale metadata) per file
            self._ds.close()
            self._ds = None
        last = None
        for attempt in range(RETRIES if self.follow else 1):
            try:
                before = _signature(path)
                ds = open_result(path, cache=False)
                frames = self._complete_frames(ds)
                status = str(ds.attrs.get("fydik_status", "complete"))
                break
            except (OSError, RuntimeError, KeyError, IndexError, ValueError) as exc:
                last = exc
                time.sleep(0.05 * (attempt + 1))
        else:
            raise SourceError(f"cannot read {path}: {last}")
        self._ds = ds
        generation = self._state.generation
        if self._state.frames and (
            frames < self._state.frames
            or (self._signature and before[0] != self._signature[0] and path == self._reading)
        ):
            generation += 1  # frames already shown may differ now (a resume wrote over them, a new run)
        self._signature, self._reading = before, path
        self._state = SourceState(frames, status, str(path), generation)

    def _complete_frames(self, ds) -> int:
        """Frames whose every variable is written: the time axis may be ahead of the data of a
        block being written (the writer appends time first)."""
        frames = ds.sizes.get("time", 0)
        if not self.follow or frames == 0:
            return frames
        growing = [name for name, var in ds.data_vars.items() if var.dims[:1] == ("time",)]
        while frames:
            last = [np.asarray(ds[name].isel(time=frames - 1).values, float) for name in growing]
            if all(not np.any(np.abs(v) >= FILL_LIMIT) for v in last):
                break
            frames -= 1
        return frames

    # --- the interface ---------------------------------------------------------------

    def refresh(self, force: bool = False) -> SourceState:
        with self._lock:
            if not self.follow:
                return self._state
            now = time.monotonic()
            if now - self._checked < self.poll and not force:
                return self._state
            self._checked = now
            where = self._where()
            if where is None:
                if self._ds is not None:  # the file went away (a failed rename, a new run starting)
                    self._state = SourceState(
                        self._state.frames,
                        "the file is gone (a new run starting?)",
                        self._state.path,
                        self._state.generation,
                    )
                return self._state
            signature = _signature(where)
            if signature != self._signature or where != self._reading:
                old = self._state
                try:
                    self._open(where)
                except SourceError:
                    return self._state  # mid-write: the next look will do
                if self._state != old:
                    self._changed.notify_all()
            return self._state

    def wait(self, state: SourceState, timeout: float) -> SourceState:
        deadline = time.monotonic() + timeout
        while True:
            now = self.refresh()
            left = deadline - time.monotonic()
            if now != state or left <= 0 or not self.follow:
                return now
            with self._changed:
                self._changed.wait(min(self.poll, left))

    def dataset(self, case: int | None = None):
        from ..plot import one_case

        with self._lock:
            if self._ds is None:
                self.refresh()
            if self._ds is None:
                raise SourceError(f"{self.path} is not there yet (waiting for the run to create it)")
            ds = self._ds
            if "case" in ds.dims:
                case = case if case is not None else self.case if self.case is not None else int(ds["case"].values[0])
                ds = one_case(ds, str(case), str(self.path))
            return ds

    def sweep(self):
        """The whole collected sweep (None for one run's file)."""
        with self._lock:
            return self._ds if self._ds is not None and "case" in self._ds.dims else None

    def read(self, names: list[str], start: int, stop: int, case: int | None = None) -> dict[str, np.ndarray]:
        last = None
        for attempt in range(RETRIES if self.follow else 1):
            with self._lock:
                try:
                    ds = self.dataset(case)
                    return {
                        name: np.asarray(ds[name].isel(time=slice(start, stop)).values, dtype=np.float32)
                        for name in names
                    }
                except SourceError:
                    raise
                except (OSError, RuntimeError, KeyError, IndexError, ValueError) as exc:
                    last = exc
                    if not self.follow:
                        break
                    self._signature = None  # reopen: a torn read of a file being written
            time.sleep(0.05 * (attempt + 1))
            self.refresh(force=True)
        raise SourceError(f"cannot read {', '.join(names)} of {self.path}: {last}")

    def close(self):
        with self._lock:
            if self._ds is not None:
                self._ds.close()
                self._ds = None


def _signature(path: Path):
    st = path.stat()
    return st.st_ino, st.st_size, st.st_mtime_ns
