"""Texts and tables about a sweep, for the command line to show (nothing here prints)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..errors import InvalidCases
from ..variables import size_text
from .cases import Plan
from .declare import show
from .manifest import CaseRecord
from .run import Outcome, Selection

MAX_LISTED = 20
"""Invalid or failed cases listed one by one; the rest are counted."""


@dataclass(frozen=True)
class PlanReport:
    """What `fydik sweep --plan` shows: the plan's lines, and a warning or a note when the
    folder was planned from other inputs."""

    lines: list[str]
    warning: str | None = None
    note: str | None = None


def plan_report(
    plan: Plan,
    folder: Path,
    changed: list[str],
    shard: tuple[int, int] | None,
    retry_failed: bool,
    force: bool,
    workers: int,
    every_case: bool = False,
    workers_why: str | None = None,
) -> PlanReport:
    """The plan with what is left to run in `folder`, its run time from a short calibration
    run, and how it stands against the folder's own plan (`changed`: what differs)."""
    from .cases import calibrate
    from .run import select
    from .snapshot import read_snapshot, refusal, same_cases

    selection = select(plan, folder, shard, retry_failed, force) if folder.is_dir() else None
    snapshot = read_snapshot(folder) if changed else None
    rate = calibrate(plan)
    lines = plan_lines(plan, selection, rate, workers, shard, every_case, workers_why)
    if snapshot is not None and not same_cases(snapshot, plan):
        return PlanReport(lines, warning=str(refusal(folder, snapshot, plan, doing="a run of this plan")))
    if snapshot is not None:
        return PlanReport(lines, note="note: the inputs changed since the folder's plan, but none of its cases did")
    return PlanReport(lines)


def plan_lines(
    plan: Plan,
    selection: Selection | None,
    rate: float | None,
    workers: int,
    shard: tuple[int, int] | None = None,
    every_case: bool = False,
    workers_why: str | None = None,
) -> list[str]:
    """The plan: what varies, how many cases, their cost; every case when there are few or
    `every_case`, else a summary (one line per swept path, the counts by status)."""
    cases = plan.shard(*shard) if shard else plan.cases
    distinct = {p: _distinct([c.values[p] for c in plan.cases]) for p in plan.paths}
    axes = " x ".join(f"{p} ({len(distinct[p])} values)" for p in plan.paths)
    lines = [f"{plan.name}: {len(plan.cases):,} cases over {axes}"]
    if shard:
        lines.append(f"shard {shard[0]}/{shard[1]}: {len(cases):,} of them")
    size = sum(c.bytes for c in cases)
    frames = sorted({c.frames for c in cases})
    shown = f"{frames[0]:,}" if len(frames) == 1 else f"{frames[0]:,} to {frames[-1]:,}"
    lines.append(f"output: about {size_text(size)} uncompressed, one file per case of {shown} frames")
    if rate:
        compute = sum(c.work for c in cases) / rate
        why = f" ({workers_why})" if workers_why else ""
        lines.append(
            f"run time: about {_duration(compute)} of compute, {_duration(compute / max(1, workers))} "
            f"on {workers} worker{'s' if workers != 1 else ''}{why}, plus the start-up of the workers (not "
            "measured here; the run's summary gives it)"
        )
    if selection is not None and (selection.done or selection.failed):
        lines.append(
            f"already in the folder: {len(selection.done):,} done, {len(selection.failed):,} failed "
            f"(kept; --retry-failed reruns them); {len(selection.to_run):,} to run"
        )
    status = {}
    if selection is not None:
        status.update({r.case: "done" for r in selection.done})
        status.update({r.case: "failed" for r in selection.failed})
    if not every_case and len(cases) > MAX_LISTED:
        lines.append("")
        lines.extend(f"  {p}: {_values_line(distinct[p])}" for p in plan.paths)
        lines.append(f"({len(cases):,} cases: --list shows every one)")
        return lines
    header = ["case", "id", *plan.paths, "frames", "size", "status"]
    rows = [
        [
            str(c.index),
            c.id,
            *(_value(c.values[p]) for p in plan.paths),
            f"{c.frames:,}",
            size_text(c.bytes),
            status.get(c.id, "to run"),
        ]
        for c in cases
    ]
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]
    lines.append("")
    lines.append("  ".join(h.ljust(w) for h, w in zip(header, widths)).rstrip())
    lines.extend("  ".join(v.ljust(w) for v, w in zip(row, widths)).rstrip() for row in rows)
    return lines


def _distinct(values: list) -> list:
    """The distinct values, in order of first appearance (1 and 1.0 and True kept apart)."""
    return list({(type(v).__name__, v): v for v in values}.values())


def _values_line(values: list) -> str:
    numbers = [v for v in values if isinstance(v, (int, float)) and not isinstance(v, bool)]
    if len(values) > 6 and len(numbers) == len(values):
        return f"{len(values):,} values from {_value(min(numbers))} to {_value(max(numbers))}"
    shown = ", ".join(_value(v) for v in values[:6])
    return shown + (f", ... ({len(values):,} values)" if len(values) > 6 else "")


def invalid_lines(exc: InvalidCases) -> list[str]:
    lines = [f"error: {len(exc.cases)} of {exc.total} cases are invalid scenarios; nothing was run:"]
    for index, values, problems in exc.cases[:MAX_LISTED]:
        lines.append(f"  case {index} ({show(values)}):")
        lines.extend(f"    {problem}" for problem in problems)
    if len(exc.cases) > MAX_LISTED:
        lines.append(f"  ... and {len(exc.cases) - MAX_LISTED} more")
    return lines


def failure_line(record: CaseRecord) -> str:
    return f"case {record.index} ({show(record.parameters)}) {record.status}: {record.error}"


def summary_rows(outcome: Outcome) -> list[tuple[str, str]]:
    """(what, how many / how long) rows of the final table."""
    sel = outcome.selection
    rows = [("cases in this run", f"{sel.total:,}")]
    for label, count in (
        ("done now", outcome.count("done")),
        ("done before (skipped)", len(sel.done)),
        ("failed now", outcome.count("failed")),
        ("failed before (kept)", len(sel.failed)),
        ("errors (rerun on resume)", outcome.count("error")),
    ):
        if count or label == "done now":
            rows.append((label, f"{count:,}"))
    if outcome.records:
        n = len(outcome.records)
        overhead = (outcome.wall_time * outcome.workers - outcome.compute_time) / n
        rows += [("engine warm-up", _duration(outcome.warm_time))]
        if outcome.worker_start is not None:
            rows.append(("worker start-up", f"{_duration(outcome.worker_start)} each (measured)"))
        rows += [
            ("wall time", _duration(outcome.wall_time)),
            ("compute time, summed", _duration(outcome.compute_time)),
            ("executor", f"{outcome.executor}, {outcome.workers} worker{'s' if outcome.workers != 1 else ''}"),
            ("overhead per case", f"{overhead * 1e3:,.1f} ms (worker time not spent in the time loop)"),
        ]
    return rows


def failures(outcome: Outcome) -> list[CaseRecord]:
    return [r for r in outcome.records if r.status != "done"] + list(outcome.selection.failed)


def _duration(seconds: float) -> str:
    if seconds < 60:
        return f"{seconds:.2f} s" if seconds < 10 else f"{seconds:.0f} s"
    minutes, seconds = divmod(round(seconds), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours} h {minutes:02d} min" if hours else f"{minutes} min {seconds:02d} s"


def _value(value) -> str:
    return f"{value:.6g}" if isinstance(value, float) else str(value)
