"""The manifest: one JSON line per finished case, appended as cases finish.

Append-only and flushed line by line, so a killed driver (kill -9) loses nothing that
had finished; a torn last line is skipped on reading and fenced off by a newline before
the next append. Each writer has its own file (`manifest.jsonl`, or
`manifest.shard-K-of-N.jsonl` for a job-array task), so concurrent shards on a shared
file system never interleave; readers merge them all, the latest record of a case winning.
A line that is JSON but no case record is damage no kill leaves: an error naming the file.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from ..errors import SweepError

MANIFEST = "manifest.jsonl"
STATUSES = ("done", "failed", "error")
"""done: the file is written. failed: the run stopped with a reason (a blow-up, a
degenerate element): an outcome of that case, kept on resume unless --retry-failed.
error: something outside the case went wrong (a worker died, a disk was full): rerun on
resume."""
FSYNC_SECONDS = 1.0


@dataclass
class CaseRecord:
    """What the manifest says about one case."""

    case: str
    """Case id (hash of its scenario)."""
    index: int
    """Position in the sweep's list of cases."""
    parameters: dict
    """Swept path → value."""
    status: str
    """done, failed or error (see STATUSES)."""
    wall_time: float
    """Seconds from receiving the case to having its file and metrics (s)."""
    compute_time: float | None = None
    """Seconds of the time loop and its output (the runner's own clock), s."""
    steps: int | None = None
    frames: int | None = None
    file: str | None = None
    """The case's netCDF file, relative to the sweep folder (None unless done)."""
    error: str | None = None
    metrics: dict = field(default_factory=dict)
    """Metric name → value (None when it has none, e.g. a threshold never crossed)."""
    finished: float = 0.0
    """Unix time at which the case finished."""
    worker: str = ""
    """host:pid that ran it."""

    def to_json(self) -> str:
        return json.dumps(asdict(self), separators=(",", ":"), allow_nan=False)

    @classmethod
    def from_dict(cls, data: dict) -> CaseRecord:
        known = {k: v for k, v in data.items() if k in cls.__dataclass_fields__}
        return cls(**known)


def manifest_name(shard: tuple[int, int] | None = None) -> str:
    return MANIFEST if shard is None else f"manifest.shard-{shard[0]}-of-{shard[1]}.jsonl"


class ManifestWriter:
    """Appends records to one manifest file of a sweep folder."""

    def __init__(self, folder: Path, name: str = MANIFEST):
        self.path = Path(folder) / name
        self.handle = open(self.path, "a+b")
        self.handle.seek(0, os.SEEK_END)
        if self.handle.tell() > 0:
            self.handle.seek(-1, os.SEEK_END)
            if self.handle.read(1) != b"\n":  # a torn line from a killed writer: fence it off
                self.handle.write(b"\n")
        self.synced = time.monotonic()

    def append(self, record: CaseRecord):
        self.handle.write(record.to_json().encode() + b"\n")
        self.handle.flush()  # in the kernel now: survives a kill of this process
        if time.monotonic() - self.synced > FSYNC_SECONDS:  # and on disk at least once a second
            os.fsync(self.handle.fileno())
            self.synced = time.monotonic()

    def close(self):
        if not self.handle.closed:
            self.handle.flush()
            os.fsync(self.handle.fileno())
            self.handle.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


@dataclass
class Manifests:
    """What the manifest files of a folder hold."""

    records: dict[str, CaseRecord]
    """The latest record of each case id."""
    torn: list[tuple[str, int]] = field(default_factory=list)
    """(file, line) of each line that is not JSON: the unfinished last write of a killed driver,
    skipped (its case counts as not run, and runs again)."""


_FIELDS = {
    "case": str,
    "index": int,
    "parameters": dict,
    "status": str,
    "wall_time": (int, float),
    "compute_time": (int, float, type(None)),
    "steps": (int, type(None)),
    "frames": (int, type(None)),
    "file": (str, type(None)),
    "error": (str, type(None)),
    "metrics": dict,
    "finished": (int, float),
    "worker": str,
}
_REQUIRED = ("case", "index", "parameters", "status", "wall_time")


def scan_manifests(folder: Path) -> Manifests:
    """Every manifest file of the folder, merged (the latest record of a case wins). A line
    that is JSON but not a case record is damage that no kill leaves behind: an error naming
    the file and the line."""
    found = Manifests({})
    for path in sorted(Path(folder).glob("manifest*.jsonl")):
        try:
            with open(path, "rb") as handle:
                lines = list(handle)
        except OSError as exc:
            raise SweepError(f"cannot read the manifest {path}: {exc.strerror or exc}") from None
        for number, line in enumerate(lines, 1):
            if not line.strip():
                continue
            try:
                data = json.loads(line)
            except ValueError:
                found.torn.append((str(path), number))
                continue
            problem = _record_problem(data)
            if problem:
                raise SweepError(
                    f"{path} line {number} is not a case record: {problem}. The manifest was "
                    "changed by hand or damaged: restore it, or remove that line (its case then "
                    "runs again)"
                )
            record = CaseRecord.from_dict(data)
            old = found.records.get(record.case)
            if old is None or record.finished >= old.finished:
                found.records[record.case] = record
    return found


def _record_problem(data) -> str | None:
    if not isinstance(data, dict):
        return f"expected an object, got {type(data).__name__}"
    missing = [key for key in _REQUIRED if key not in data]
    if missing:
        return "missing " + ", ".join(f"'{key}'" for key in missing)
    for key, kind in _FIELDS.items():
        if key in data and (not isinstance(data[key], kind) or isinstance(data[key], bool) and kind is not dict):
            return f"'{key}' is {json.dumps(data[key])[:40]}"
    if data["status"] not in STATUSES:
        return f"'status' is '{data['status']}', not one of {', '.join(STATUSES)}"
    return None


def read_manifest(folder: Path) -> dict[str, CaseRecord]:
    """The latest record of each case id over all manifest files of the folder."""
    return scan_manifests(folder).records
