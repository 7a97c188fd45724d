"""Work-precision studies: how the error of each method falls with its step, and what it costs.

`study(path, ...)` runs a scenario over a short window with every chosen method on a ladder
of steps (h0, h0/2, h0/4, ...; dopri5 on a ladder of tolerances), measures the position
error of each run against a reference (a much finer rk4 run: h_ref = smallest h / refine),
and returns the numbers; `choose(study, target)` answers which method and step reach a
target error with the fewest force evaluations and predicts the run time of the full scenario.
The cost is counted, not timed: the wall times of short runs are mostly noise and a fixed
overhead, and would reorder runs whose cost differs twofold. Nothing here prints:
the `fydik accuracy` command (cli.py) shows the table, and `write_csv` / `plot` write it.
"""

from __future__ import annotations

import csv
import math
import tempfile
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .errors import AccuracyError, RunError
from .solvers import METHODS

INTEGRATORS = tuple(name for name, method in METHODS.items() if method.dynamic)
"""The methods that integrate the motion in time (not `static`): the ones a study compares."""
FIXED_METHODS = tuple(name for name in INTEGRATORS if not METHODS[name].adaptive)
DEFAULT_METHODS = FIXED_METHODS + tuple(name for name in INTEGRATORS if METHODS[name].adaptive)
DEFAULT_WINDOW_STEPS = 200
FRAMES_IN_WINDOW = 20
REFERENCE_METHOD = "rk4"
DOPRI5_RTOL = 1.0e-3  # the loosest tolerance of dopri5's ladder; each level is 100 times tighter
DOPRI5_FACTOR = 100.0
ROUNDOFF = 1.0e3 * np.finfo(float).eps  # errors below this times the size of the scene: at round-off


@dataclass(frozen=True)
class Run:
    """One run of the ladder and its error against the reference."""

    method: str
    level: int
    step: float  # h (dopri5: the mean accepted step)
    rtol: float | None  # dopri5 only
    steps: int  # steps taken (dopri5: accepted + rejected)
    evaluations: int  # force evaluations
    wall_time: float  # s, the time loop only (compilation excluded)
    error_end: float  # max over points of |r - r_ref| at the end of the window (m)
    error_max: float  # the same, max over the common frame times (m)
    order_end: float = math.nan  # log2(error of the level before / this error); nan on level 0
    order_max: float = math.nan
    failure: str | None = None  # the run stopped (blew up): its message; errors are inf

    @property
    def time_per_step(self) -> float:
        return self.wall_time / self.steps if self.steps else math.nan

    @property
    def time_per_evaluation(self) -> float:
        return self.wall_time / self.evaluations if self.evaluations else math.nan


@dataclass(frozen=True)
class Study:
    name: str
    window: float  # the simulated time of every run (s)
    full_end_time: float  # the scenario's end time (s)
    scenario_step: float  # the scenario's h, the first level (s)
    levels: int
    frame_interval: float  # errors are compared at multiples of this (s)
    frames: int
    reference_method: str
    reference_step: float
    reference_steps: int
    reference_evaluations: int
    reference_wall_time: float
    scale: float  # the size of the scene (m): errors below ROUNDOFF * scale are round-off
    runs: list[Run] = field(default_factory=list)

    def rows(self) -> list[dict]:
        """One dict per run: the table's columns, as written to CSV."""
        rows = []
        for r in self.runs:
            row = asdict(r)
            row["time_per_step"] = r.time_per_step
            row["full_run_time"] = predicted_full_time(self, r)
            rows.append(row)
        return rows

    def method_runs(self, method: str) -> list[Run]:
        return [r for r in self.runs if r.method == method]

    @property
    def cost_per_evaluation(self) -> float:
        """Wall time of one force evaluation (s), measured on the reference run: the run with
        the most evaluations, where the fixed overhead of a run weighs least."""
        return self.reference_wall_time / self.reference_evaluations


@dataclass(frozen=True)
class Choice:
    """The cheapest run (fewest force evaluations) whose error (max over time) is within the
    target, if any."""

    target: float
    run: Run | None
    full_steps: int | None
    full_run_time: float | None
    full_evaluations: int | None = None


COST = "force evaluations"
"""What `choose` minimises: counted, so that noise in the wall times cannot reorder the runs."""


def predicted_full_time(study: Study, run: Run) -> float:
    """The force evaluations of the full scenario times the measured cost of one."""
    return full_evaluations(study, run) * study.cost_per_evaluation if run.failure is None else math.nan


def full_steps(study: Study, run: Run) -> int:
    """Steps of the full scenario: the window's, scaled by simulated time (dopri5: its mean step)."""
    return int(round(run.steps * study.full_end_time / study.window))


def full_evaluations(study: Study, run: Run) -> int:
    return int(round(run.evaluations * study.full_end_time / study.window))


def study(
    path: str | Path,
    overrides: list[str] | tuple[str, ...] = (),
    methods: list[str] | None = None,
    levels: int = 4,
    end_time: float | None = None,
    refine: int = 8,
    repeat: int = 1,
    progress=None,
) -> Study:
    """Run the work-precision ladder of a scenario (see the module's docstring).

    `end_time`: the window (default: min(end time, DEFAULT_WINDOW_STEPS scenario steps));
    `refine`: h_ref = smallest h / refine; `repeat`: time each run this many times, keep the
    fastest (the wall times are shown, not used to choose); `progress(text)` is called before each run."""
    from .scenario import load_file

    methods = list(methods or DEFAULT_METHODS)
    unknown = [m for m in methods if m not in INTEGRATORS]
    if unknown:
        raise AccuracyError(f"unknown method {', '.join(unknown)}; choose from {', '.join(INTEGRATORS)}")
    if levels < 1:
        raise AccuracyError("--levels must be at least 1")
    if refine < 2:
        raise AccuracyError("the reference must be at least 2 times finer (refine >= 2)")
    base = load_file(path, list(overrides))
    solver = base.scenario.solver
    h0, full_end = float(solver.step), float(solver.end_time)
    if end_time is not None and end_time <= 0:
        raise AccuracyError("--end-time must be positive")
    window = min(full_end, end_time if end_time is not None else DEFAULT_WINDOW_STEPS * h0)
    n0 = max(1, math.ceil(window / h0 - 1e-9))
    if abs(n0 * h0 - window) <= 1e-9 * window:
        window = n0 * h0
    every0 = max(1, n0 // FRAMES_IN_WINDOW)
    frame_interval = every0 * h0
    common = list(overrides) + [
        f"solver.end_time={window!r}",
        "output.dt=null",
        "output.variables=[position, energy]",
        "output.precision=float64",
        "solver.threads=1",
    ]
    # energy is kept: without it the runner's blow-up guard does not see the work of the loads
    # (gravity) and stops a swinging pendulum as if it blew up

    def execute(method: str, h: float, every: int, rtol: float | None = None, repeat: int = repeat):
        extra = [f"solver.method={method}", f"solver.step={h!r}", f"output.every={every}"]
        if rtol is not None:
            extra += [f"solver.rtol={rtol!r}", f"solver.atol={rtol!r}"]
        loaded = load_file(path, common + extra)
        return _timed(loaded, repeat)

    h_min = h0 / 2 ** (levels - 1)
    h_ref = h_min / refine
    if progress:
        progress(f"reference: {REFERENCE_METHOD}, h = {h_ref:.4g} s")
    ref, ref_result = execute(REFERENCE_METHOD, h_ref, every0 * 2 ** (levels - 1) * refine, repeat=1)
    ref_evaluations = METHODS[REFERENCE_METHOD].evaluations_per_step * ref_result.steps
    ref_frames = _by_frame(ref, frame_interval)
    scale = float(max(np.nanmax(np.abs(ref.x.values)), np.nanmax(np.abs(ref.y.values)), 1e-300))
    floor = ROUNDOFF * scale

    runs: list[Run] = []
    for method in methods:
        spec = METHODS[method]
        previous = None
        for level in range(levels):
            if spec.adaptive:
                # the largest step is one frame interval, so the frames still fall on common times
                rtol = DOPRI5_RTOL / DOPRI5_FACTOR**level
                h, every = frame_interval, 1
            else:
                rtol, h, every = None, h0 / 2**level, every0 * 2**level
            if progress:
                progress(f"{method}, " + (f"rtol = {rtol:g}" if rtol is not None else f"h = {h:.4g} s"))
            try:
                ds, result = execute(method, h, every, rtol)
            except RunError as exc:  # e.g. euler undamped: kept in the table as a failed run
                run = Run(method, level, h, rtol, 0, 0, math.nan, math.inf, math.inf, failure=str(exc))
                runs.append(run)
                previous = run
                continue
            err_t = _errors(ds, ref, ref_frames, frame_interval)
            if spec.adaptive:
                steps = result.accepted + result.rejected
                evaluations = spec.evaluations_per_step * steps + 1
                h = window / max(1, result.accepted)
            else:
                steps = result.steps
                evaluations = spec.evaluations_per_step * steps
            run = Run(
                method, level, h, rtol, steps, evaluations, result.wall_time, float(err_t[-1]), float(err_t.max())
            )
            if previous is not None and not spec.adaptive:
                run = Run(
                    **{
                        **asdict(run),
                        "order_end": _order(previous.error_end, run.error_end, floor),
                        "order_max": _order(previous.error_max, run.error_max, floor),
                    }
                )
            runs.append(run)
            previous = run
    return Study(
        base.scenario.name,
        window,
        full_end,
        h0,
        levels,
        frame_interval,
        len(ref_frames),
        REFERENCE_METHOD,
        h_ref,
        ref_result.steps,
        ref_evaluations,
        ref_result.wall_time,
        scale,
        runs,
    )


def _timed(loaded, repeat: int):
    import xarray as xr

    from .runner import run

    best = None
    with tempfile.TemporaryDirectory(prefix="fydik-accuracy-") as folder:
        for _ in range(max(1, repeat)):
            result = run(loaded, Path(folder) / "run.nc")
            if best is None or result.wall_time < best.wall_time:
                best = result
        ds = xr.load_dataset(result.path, decode_times=False)
    return ds, best


def _by_frame(ds, interval: float) -> dict[int, int]:
    """Frame number (time / interval, where it is a whole number) → index in ds."""
    out = {}
    for index, t in enumerate(ds.time.values):
        k = round(t / interval)
        if abs(t - k * interval) <= 1e-9 * max(interval, abs(t)):
            out[k] = index
    end = len(ds.time) - 1
    out.setdefault(-1, end)  # the end of the window (may fall between frames)
    out[-1] = end
    return out


def _errors(ds, ref, ref_frames: dict[int, int], interval: float) -> np.ndarray:
    """Max over points of the position error at each common frame time; the last entry is the end."""
    mine = _by_frame(ds, interval)
    keys = [k for k in sorted(mine) if k >= 0 and k in ref_frames and mine[k] != mine[-1]] + [-1]
    i = np.array([mine[k] for k in keys])
    j = np.array([ref_frames[k] for k in keys])
    dx = ds.x.values[i] - ref.x.values[j]
    dy = ds.y.values[i] - ref.y.values[j]
    err = np.hypot(dx, dy)
    err = np.where(np.isfinite(err), err, np.inf)
    return err.max(axis=1) if err.shape[1] else np.zeros(len(keys))


def _order(coarse: float, fine: float, floor: float) -> float:
    """log2 of the error ratio of two successive halvings; nan when either is at round-off."""
    if not (math.isfinite(coarse) and math.isfinite(fine)) or coarse <= floor or fine <= floor:
        return math.nan
    return math.log2(coarse / fine)


def choose(result: Study, target: float) -> Choice:
    """The run with error (max over time) ≤ target and the fewest force evaluations (of equal
    counts, the smaller error). Wall times play no part: see the module's docstring."""
    within = [r for r in result.runs if r.failure is None and r.error_max <= target]
    if not within:
        return Choice(target, None, None, None)
    best = min(within, key=lambda r: (r.evaluations, r.error_max))
    return Choice(
        target, best, full_steps(result, best), predicted_full_time(result, best), full_evaluations(result, best)
    )


COLUMNS = (
    "method",
    "level",
    "step",
    "rtol",
    "steps",
    "evaluations",
    "wall_time",
    "time_per_step",
    "error_end",
    "error_max",
    "order_end",
    "order_max",
    "full_run_time",
    "failure",
)


def write_csv(result: Study, path: str | Path) -> Path:
    path = Path(path)
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS, extrasaction="ignore")
        writer.writeheader()
        for row in result.rows():
            writer.writerow({k: ("" if v is None else v) for k, v in row.items()})
    return path


def plot(result: Study, path: str | Path) -> Path:
    """Work-precision diagram: error (max over time) against force evaluations (the cost `choose`
    counts), log-log, a line per method. Raises ImportError when matplotlib is missing."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    for method in dict.fromkeys(r.method for r in result.runs):
        runs = [r for r in result.method_runs(method) if r.error_max > 0 and math.isfinite(r.error_max)]
        if runs:
            ax.loglog([r.evaluations for r in runs], [r.error_max for r in runs], marker="o", label=method)
    ax.set_xlabel("force evaluations")
    ax.set_ylabel("position error, max over points and time (m)")
    ax.set_title(
        f"{result.name}: work-precision over {result.window:g} s "
        f"(reference {result.reference_method}, h = {result.reference_step:.3g} s)",
        fontsize=9,
    )
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


# --- what `fydik accuracy` prints: text of a study, printed by the command line ------------

TABLE_COLUMNS = (
    "method",
    "h (s)",
    "rtol",
    "steps",
    "evals",
    "wall (s)",
    "err end (m)",
    "err max (m)",
    "p end",
    "p max",
    "full (s)",
)


def heading(result: Study, scenario) -> str:
    """What the study compared: its window, its levels and its reference run."""
    return (
        f"{scenario}: {len(result.runs)} runs over the first {result.window:g} s of {result.full_end_time:g} s "
        f"(h0 = {result.scenario_step:g} s, {result.levels} levels halving h); errors against a reference "
        f"{result.reference_method} run with h = {result.reference_step:.4g} s = smallest h / "
        f"{result.scenario_step / 2 ** (result.levels - 1) / result.reference_step:g} "
        f"({result.reference_steps} steps), compared at {result.frames} common frame times "
        f"every {result.frame_interval:g} s"
    )


def table_rows(result: Study, blew_up: str = "blew up") -> list[tuple[str, ...]]:
    """The cells of the table under TABLE_COLUMNS, a row per run (a failed one: `blew_up`)."""

    def number(v, fmt):
        return "-" if v is None or v != v else format(v, fmt)

    rows = []
    for row in result.rows():
        first = (row["method"], f"{row['step']:.4g}", number(row["rtol"], "g"))
        if row["failure"] is not None:
            rows.append((*first, "-", "-", "-", blew_up, blew_up, "-", "-", "-"))
            continue
        rows.append(
            (
                *first,
                str(row["steps"]),
                str(row["evaluations"]),
                f"{row['wall_time']:.3g}",
                f"{row['error_end']:.3g}",
                f"{row['error_max']:.3g}",
                number(row["order_end"], ".2f"),
                number(row["order_max"], ".2f"),
                f"{row['full_run_time']:.3g}",
            )
        )
    return rows


def legend(result: Study) -> str:
    """What the table's columns mean, and the measured cost of one evaluation."""
    return (
        "err end: max over points at the end of the window; err max: also max over the frame times; "
        "p: observed order, log2 of the error ratio to the level before ('-': first level, dopri5, or at "
        "round-off); evals: force evaluations; full: the predicted run time of the full scenario, its "
        f"force evaluations × {result.cost_per_evaluation * 1e6:.3g} µs, the cost of one evaluation measured "
        f"on the reference run ({result.reference_evaluations:,} evaluations in "
        f"{result.reference_wall_time:.3g} s)"
    )


def choice_text(result: Study, target: float) -> str:
    """Which method and step reach `target` most cheaply and what the full run should cost
    (or that none reached it, and how to get closer)."""
    choice = choose(result, target)
    if choice.run is None:
        best = min(result.runs, key=lambda r: r.error_max)
        return (
            f"target {target:g} m: no run reached it (the smallest error is {best.error_max:.3g} m, "
            f"{best.method} with h = {best.step:.4g} s): add --levels or lower solver.step"
        )
    r = choice.run
    how = f"rtol = {r.rtol:g}" if r.rtol is not None else f"h = {r.step:.4g} s"
    return (
        f"target {target:g} m: cheapest is {r.method} with {how} (error {r.error_max:.3g} m, "
        f"{r.evaluations:,} {COST} in the window); the full scenario ({result.full_end_time:g} s, "
        f"about {choice.full_steps:,} steps, {choice.full_evaluations:,} evaluations) should take "
        f"about {choice.full_run_time:.3g} s. Chosen by the count of {COST}, not by wall time: "
        "the wall times of short runs are mostly noise"
    )
