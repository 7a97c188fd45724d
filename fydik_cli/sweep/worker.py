"""One case, run where an executor puts it: load, run, measure, move into place.

Each run writes under a name of its own (`<id>.<pid>-<random>.nc`, streamed through the
runner's `.partial.nc`) and is moved to `<id>.nc` only when complete and measured: two
runs of one case (a resumed sweep while an orphaned worker still finishes) both leave a
whole file, never a mixed one. Never prints; everything goes into the returned record.
"""

from __future__ import annotations

import os
import secrets
import socket
import time
from dataclasses import dataclass
from pathlib import Path

from .cases import Template
from .manifest import CaseRecord

_WARMED: set[str] = set()


@dataclass(frozen=True)
class CaseTask:
    """What a worker needs to run one case (small: sent per case). The fields it shares with
    cases.PlannedCase are copied, not the case: the plan's cost figures stay home."""

    index: int
    id: str
    values: dict
    overrides: tuple[str, ...]
    folder: str


def warm(template: Template, task: CaseTask):
    """Compile the engine for this case's method (or load it from numba's disk cache) in
    this process, with the case cut to two steps, so that the first case's clock measures
    the case and not the compiler."""
    import tempfile

    from ..runner import Interrupted, SignalInterrupt, run
    from .declare import override

    loaded = template.load(task.overrides)
    solver = loaded.scenario.solver
    if solver.method in _WARMED:
        return
    try:
        short = template.load((*task.overrides, override("solver.end_time", 2 * solver.step)))
        with tempfile.TemporaryDirectory(prefix="fydik-warm-") as folder:
            run(short, Path(folder) / "warm.nc")
    except Interrupted as exc:  # a Ctrl-C or SIGTERM stops the sweep, not only its warm-up
        raise (SignalInterrupt(exc.signum) if exc.signum else KeyboardInterrupt()) from None
    except Exception:  # noqa: BLE001 - only a warm-up: the case itself will report any problem
        return
    _WARMED.add(solver.method)


def run_case(template: Template, task: CaseTask) -> CaseRecord:
    """Run one case into its folder and return its manifest record (status done, failed
    or error); only a Ctrl-C of an in-process run escapes, as KeyboardInterrupt."""
    from ..errors import RunError
    from ..runner import Interrupted, SignalInterrupt, run

    start = time.perf_counter()
    folder = Path(task.folder)
    own = folder / f"{task.id}.{os.getpid()}-{secrets.token_hex(3)}.nc"
    record = CaseRecord(
        case=task.id,
        index=task.index,
        parameters=task.values,
        status="error",
        wall_time=0.0,
        worker=f"{socket.gethostname()}:{os.getpid()}",
    )
    try:
        loaded = template.load(task.overrides)
        try:
            result = run(loaded, own)
        except RunError as exc:
            # no metrics from the frames before the failure: a maximum or a final value of a run
            # that stopped part-way looks like a real outcome and is not one (NaN in `collect`)
            record.status, record.error = "failed", str(exc)
            record.metrics = dict.fromkeys(m.name for m in loaded.scenario.metrics)
            if exc.partial is not None and Path(exc.partial).exists():  # kept to look at, not measured
                os.replace(exc.partial, folder / f"{task.id}.partial.nc")
        else:
            record.metrics = dict(result.metrics)  # computed by the run, as it stored them in its file
            (folder / f"{task.id}.partial.nc").unlink(missing_ok=True)
            record.status = "done"
            if result.path is not None:  # else output.file is false: the metrics are the result
                os.replace(result.path, folder / f"{task.id}.nc")
                record.file = f"{task.id}.nc"
            record.compute_time, record.steps, record.frames = result.wall_time, result.steps, result.frames
    except Interrupted as exc:
        _remove(own)
        raise (SignalInterrupt(exc.signum) if exc.signum else KeyboardInterrupt()) from None
    except KeyboardInterrupt:  # a Ctrl-C or SIGTERM outside the time loop (preparing, finishing)
        _remove(own)
        raise
    except Exception as exc:  # noqa: BLE001 - reported in the record, the sweep goes on
        record.status, record.error = "error", f"{type(exc).__name__}: {exc}"
        _remove(own)
    record.wall_time = time.perf_counter() - start
    record.finished = time.time()
    return record


def lost(task: CaseTask, reason: str, started: float | None = None) -> CaseRecord:
    """The record of a case whose worker disappeared."""
    now = time.time()
    return CaseRecord(
        case=task.id,
        index=task.index,
        parameters=task.values,
        status="error",
        wall_time=now - started if started else 0.0,
        error=reason,
        finished=now,
    )


def _remove(own: Path):
    from ..output import partial_path

    for path in (own, partial_path(own)):
        path.unlink(missing_ok=True)
