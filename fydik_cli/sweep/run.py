"""Run a planned sweep into its folder: choose what still needs running, hand it to an
executor, and record every case in the manifest as it finishes.

Resume is the default: a case whose latest record is `done` (and whose file is there)
is skipped; `failed` cases (the run stopped for a reason of the model: a blow-up, a
degenerate element) are outcomes and are kept unless `retry_failed`; `error` cases (a
worker died, a disk filled) and cases without a record (running when the sweep was
killed) are run again. `force` reruns everything. A driver first locks the folder for
its cases (lock.py) and makes sure the folder's plan is its own (snapshot.py). Progress
goes to an `events` object; nothing here prints.
"""

from __future__ import annotations

import glob
import re
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from ..errors import SweepError
from ..runfiles import remove_unless_claimed
from .cases import Plan, PlannedCase
from .lock import FolderBusy, FolderLock
from .manifest import CaseRecord, ManifestWriter, manifest_name, read_manifest
from .snapshot import FORMAT, plan_differences, read_snapshot, refusal, same_cases, save_snapshot
from .worker import CaseTask, warm


@dataclass
class Selection:
    """The cases of this run (a shard or all), split by what the folder already holds."""

    to_run: list[PlannedCase]
    done: list[CaseRecord] = field(default_factory=list)
    """Finished earlier: skipped."""
    failed: list[CaseRecord] = field(default_factory=list)
    """Failed earlier, kept as outcomes (rerun with retry_failed)."""

    @property
    def total(self) -> int:
        return len(self.to_run) + len(self.done) + len(self.failed)


class Events(Protocol):
    def begin(self, selection: Selection, executor) -> None: ...
    def started(self, task: CaseTask) -> None: ...
    def finished(self, record: CaseRecord) -> None: ...


@dataclass
class Outcome:
    selection: Selection
    records: list[CaseRecord]
    """The records of the cases run now."""
    wall_time: float
    """From the warmed engine to the last case's record (starting workers included)."""
    executor: str
    workers: int
    warm_time: float = 0.0
    """Seconds to compile the engine (or load it from the cache) before the cases, not in wall_time."""
    notes: list[str] = field(default_factory=list)
    """Things the user should know (a folder that could not be locked, a plan updated)."""
    worker_start: float | None = None
    """Mean seconds a worker process took to start (import, load the compiled engine), when measured."""

    def count(self, status: str) -> int:
        return sum(r.status == status for r in self.records)

    @property
    def compute_time(self) -> float:
        return sum(r.compute_time or 0.0 for r in self.records)

    @property
    def complete(self) -> bool:
        """Every case of the selection is done."""
        return not self.selection.failed and all(r.status == "done" for r in self.records)


def select(
    plan: Plan, folder: Path, shard: tuple[int, int] | None = None, retry_failed: bool = False, force: bool = False
) -> Selection:
    cases = plan.shard(*shard) if shard is not None else plan.cases
    plan_metrics = [m.name for m in plan.metrics]
    existing = read_manifest(folder) if Path(folder).is_dir() else {}
    selection = Selection([])
    for case in cases:
        record = existing.get(case.id)
        if force or record is None:
            selection.to_run.append(case)
        elif record.status == "done" and record.file and (Path(folder) / record.file).is_file():
            selection.done.append(record)
        elif record.status == "done" and record.file is None and set(plan_metrics) <= set(record.metrics):
            selection.done.append(record)  # output.file false: its metrics are all it has, and all it needs
        elif record.status == "failed" and not retry_failed:
            selection.failed.append(record)
        else:
            selection.to_run.append(case)
    return selection


def run_sweep(
    plan: Plan,
    folder: str | Path,
    executor,
    *,
    shard: tuple[int, int] | None = None,
    retry_failed: bool = False,
    force: bool = False,
    replan: bool = False,
    events: Events | None = None,
) -> Outcome:
    """Run what the folder does not hold yet; the manifest is appended as cases finish.

    The folder is locked for the cases this driver runs (FolderBusy if another driver runs
    them), and its plan must be this one (PlanChanged if its cases differ, unless `replan`)."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise SweepError(f"{folder} is a file; the sweep needs a folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise SweepError(f"cannot create the sweep folder {folder}: {exc.strerror or exc}") from None
    with FolderLock(folder, shard) as lock:
        with lock.planning():  # drivers starting together settle the plan one after the other
            notes = claim(folder, plan, replan, lock)
            lock.hold()
        notes = ([lock.note] if lock.note else []) + notes
        return _run(plan, folder, executor, shard, retry_failed, force, events, notes)


def claim(folder: Path, plan: Plan, replan: bool = False, lock: FolderLock | None = None) -> list[str]:
    """Make the folder's snapshot this plan's: written if there is none; kept (or brought up
    to date) if its cases are this plan's; replaced on `replan` if no other driver runs the
    folder (FolderBusy if one does); else PlanChanged."""
    snapshot = read_snapshot(folder)
    if snapshot is None and save_snapshot(folder, plan):
        return []
    snapshot = snapshot or read_snapshot(folder)  # another driver's, written a moment ago
    if snapshot is None:
        raise SweepError(f"the plan of the sweep in {folder} ({folder / 'sweep.json'}) vanished while it was written")
    if same_cases(snapshot, plan):
        current = plan_differences(snapshot, plan)
        if current or snapshot["format"] != FORMAT:
            save_snapshot(folder, plan, replace=True)  # the same cases: the inputs as they are now
            return (
                [
                    "the inputs changed since the sweep was planned, but none of its cases did (a comment, a "
                    "metric, an execution setting): the plan in the folder now records them"
                ]
                if current
                else []
            )
        return []
    if not replan:
        raise refusal(folder, snapshot, plan)
    running = lock.others() if lock is not None else None
    if running:
        raise FolderBusy(
            f"cannot replan the sweep in {folder} while drivers of its current plan run ({running}): "
            "a new plan under them would mix two versions of the sweep in one folder. Wait for them "
            "to finish, or stop them, and run again"
        )
    save_snapshot(folder, plan, replace=True)
    before = {c["id"] for c in snapshot["cases"]}
    kept = sum(c.id in before for c in plan.cases)
    return [
        f"replanned: {len(plan.cases):,} cases, {kept:,} of them planned before (their finished runs are "
        f"kept); {len(before) - kept:,} cases of the old plan are no longer in the sweep"
    ]


def _run(plan: Plan, folder: Path, executor, shard, retry_failed: bool, force: bool, events, notes) -> Outcome:
    selection = select(plan, folder, shard, retry_failed, force)
    writer = ManifestWriter(folder, manifest_name(shard))
    started = warmed = time.perf_counter()
    records: list[CaseRecord] = []
    try:
        _refresh_metrics(plan, folder, selection, writer)
        for case in selection.to_run:  # what killed runs of these cases left behind (not a live worker's files)
            _clear_leftovers(folder, case.id)
        tasks = [CaseTask(c.index, c.id, c.values, c.overrides, str(folder)) for c in selection.to_run]
        if tasks:  # compile the engine (or load it from the disk cache) once, before any worker starts
            warm(plan.template, tasks[0])
        warmed = time.perf_counter()
        if events is not None:
            events.begin(selection, executor)
        for record in executor.run(plan.template, tasks, events.started if events is not None else None):
            writer.append(record)
            records.append(record)
            if events is not None:
                events.finished(record)
    finally:
        writer.close()
    startup = getattr(executor, "startup", None)
    return Outcome(
        selection,
        records,
        time.perf_counter() - warmed,
        executor.name,
        executor.workers,
        warmed - started,
        notes,
        sum(startup) / len(startup) if startup else None,
    )


def _clear_leftovers(folder: Path, case: str):
    """Remove what killed runs of `case` left: their partial files and the lock files of
    their outputs ('<id>.<pid>-<hex>.nc', worker.run_case). A worker still running (an
    orphan of a killed sweep) claims its files: they are left alone, and it finishes."""
    for stale in folder.glob(f"{glob.escape(case)}.*.partial.nc"):
        remove_unless_claimed(stale)
    own = re.compile(rf"\.{re.escape(case)}\.\d+-[0-9a-f]+\.nc\.lock")
    for lock in folder.glob(f".{glob.escape(case)}.*.lock"):
        if own.fullmatch(lock.name):
            remove_unless_claimed(lock.with_name(lock.name[1 : -len(".lock")]), keep=True)


def _refresh_metrics(plan: Plan, folder: Path, selection: Selection, writer: ManifestWriter):
    """Metrics declared after a case finished are computed from its file (no rerun)."""
    from ..measure import compute

    names = {m.name for m in plan.metrics}
    overrides = {case.id: case.overrides for case in plan.cases}
    for _n, record in enumerate(selection.done):
        if names - set(record.metrics):
            # the case's own metrics: a selection (`at: {near: …}`) resolves to its own mesh's point
            metrics = (
                plan.template.load(overrides[record.case]).scenario.metrics
                if record.case in overrides
                else plan.metrics
            )
            record.metrics = compute(metrics, folder / record.file)
            record.finished = time.time()
            writer.append(record)
