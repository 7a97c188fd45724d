"""The `fydik` command line: the only module that prints, shows progress or exits."""

from __future__ import annotations

import signal
import sys
from collections.abc import Callable
from contextlib import contextmanager
from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import typer
from typer.core import TyperCommand

from . import __version__
from .errors import (
    FydikError,
    Interrupted,
    InvalidCases,
    NotInstalled,
    OptionError,
    OutputError,
    PlotError,
    RunError,
    ScenarioError,
    Stopped,
)


class HandledCommand(TyperCommand):
    """Every command runs inside `_failures`: the one place where an error becomes its
    message and its exit code."""

    def invoke(self, ctx):
        with _failures(ctx.params.get("scenario")):
            return super().invoke(ctx)


class _App(typer.Typer):
    """typer.Typer whose commands are `HandledCommand`s (tests/test_cli_failures.py checks every one is)."""

    def command(self, *args, **kwargs):
        kwargs["cls"] = kwargs.get("cls") or HandledCommand
        return super().command(*args, **kwargs)


app = _App(
    name="fydik",
    help="Simulate 2D structures as discrete dynamical systems (FyDiK2D): mass points, springs "
    "and rotational springs, integrated in time, written to netCDF.",
    no_args_is_help=True,
    add_completion=True,
    pretty_exceptions_enable=False,
    # help as click writes it: no rich markup, so every text shows as written ('points[c]' is
    # not a markup tag) and docstrings are rewrapped as paragraphs
    rich_markup_mode=None,
    context_settings={"help_option_names": ["-h", "--help"]},
)

ScenarioArg = Annotated[Path, typer.Argument(help="Scenario file (YAML).", show_default=False)]
SetOption = Annotated[
    Optional[list[str]],
    typer.Option(
        "--set",
        "-s",
        metavar="PATH=VALUE",
        help="Override a value of the file, e.g. --set solver.step=1e-4 --set 'points[c].velocity[1]=0.2' "
        "--set parameters.EI=3e3. Repeatable.",
    ),
]
QuietOption = Annotated[
    bool, typer.Option("--quiet", "-q", help="Print only errors and warnings (no progress, no 'wrote ...').")
]


DEPRECATED_SHORT_FLAGS = {
    "run": {"-t": "-t for --threads is deprecated and will be removed (in fydik plot, -t is --time): use --threads"},
}
"""Short flags that changed meaning, kept working (hidden) where they are unambiguous: the warning each prints."""


def _one_of(name: str, *values: str) -> type[Enum]:
    """The type of an option with a fixed set of values: an Enum, so that help and shell
    completion list them. Declare the option with callback=_plain: the command receives the
    value as a plain string."""
    return Enum(name, {value: value for value in values}, type=str)


def _plain(value):
    return value.value if isinstance(value, Enum) else value


SchemaFormat = _one_of("SchemaFormat", "json", "markdown")
Sampling = _one_of("Sampling", "independent", "latin_hypercube")  # as scenario.sweeps.RandomSamples.method
DaskCluster = _one_of("DaskCluster", "local")  # as sweep.make_executor
Coloring = _one_of("Coloring", "force", "elongation", "damage", "moment", "none")  # plot.COLORS
BrokenStyle = _one_of("BrokenStyle", "hide", "mark")  # plot.BROKEN
# (written out here, not imported: `fydik --help` imports neither pydantic nor matplotlib;
# tests/test_cli.py checks they equal the values the code accepts)


def _version(value: bool):
    if value:
        typer.echo(f"fydik {__version__}")
        raise typer.Exit()


@app.callback()
def _main(
    version: Annotated[
        bool, typer.Option("--version", "-V", callback=_version, is_eager=True, help="Show the version and exit.")
    ] = False,
):
    """Simulate 2D structures as discrete dynamical systems (FyDiK2D)."""


COMPILING = (
    "compiling the engine once (the first run after installing or updating fydik: from a quarter of a "
    "minute on a quiet machine to a few minutes on a busy one; later runs load it from the cache)"
)


def _err(message: str):
    typer.echo(message, err=True)


def _warn(message: str):
    typer.echo(f"warning: {message}", err=True)


# --- failures: the one handler, and what leads to it ------------------------------------


@contextmanager
def _failures(scenario: Path | None):
    """The CLI's one failure handler: a FydikError that a command raises is printed as its
    lines on stderr (`_failure_lines`) and exits with its exit code. Anything else is a bug
    and keeps its traceback. `scenario`: the command's scenario argument, named by a
    ScenarioError's header."""
    try:
        yield
    except FydikError as exc:
        for line in _failure_lines(exc, scenario):
            _err(line)
        raise typer.Exit(exc.exit_code) from None


def _failure_lines(exc: FydikError, scenario: Path | None) -> list[str]:
    """What the user reads for an error: 'error: ' and its message, with, for each kind,
    what is known besides (the problems of a scenario, the files a failed or stopped run
    left, how to resume)."""
    if isinstance(exc, ScenarioError):
        name = scenario if scenario is not None else exc.source or "the scenario"
        return [f"error: {name} is not a valid scenario:", *(f"  {problem}" for problem in exc.problems)]
    if isinstance(exc, InvalidCases):
        from .sweep.report import invalid_lines

        return invalid_lines(exc)
    if isinstance(exc, Interrupted):
        how = " by SIGTERM" if exc.signum == signal.SIGTERM else ""
        lines = [f"interrupted{how} at t = {exc.time:g} s; the frames so far are in {exc.partial}"]
        if exc.note:
            lines.append(f"note: {exc.note}")
        if exc.checkpoint is not None:
            lines.append(f"{_checkpoint_line(exc.checkpoint)}: run the same command with --resume to continue")
        return lines
    if isinstance(exc, Stopped):
        return [str(exc)]
    lines = [f"error: {exc}"]
    if isinstance(exc, RunError):
        if exc.partial is not None:
            lines.append(f"the frames up to the failure are in {exc.partial}")
        if exc.checkpoint is not None and Path(exc.checkpoint).exists():
            lines.append(f"{_checkpoint_line(exc.checkpoint)}: once that is fixed, run the same command with --resume")
    return lines


@contextmanager
def _stopping(says: Callable[[int | None], str]):
    """Ctrl-C (or a signal raised as one, runner.SignalInterrupt) inside stops the command
    with the message `says(signum)`: Stopped, exit code 130 or 128 + the signal."""
    try:
        yield
    except KeyboardInterrupt as exc:
        signum = getattr(exc, "signum", None)
        raise Stopped(says(signum), signum) from None


@contextmanager
def _writing(target: Path | None = None, reason_only: bool = False):
    """An OSError inside is an output that cannot be written: OutputError naming `target`
    (None: the run's output, which the system's message names), with the system's message,
    or with its reason only (`reason_only`: 'Not a directory')."""
    try:
        yield
    except OSError as exc:
        raise OutputError(target, (exc.strerror or str(exc)) if reason_only else str(exc)) from None


def _load(path: Path, overrides: list[str] | None):
    from .scenario import load_file

    return load_file(path, overrides or [])


@app.command()
def run(
    scenario: ScenarioArg,
    output: Annotated[
        Optional[str],
        typer.Option("--output", "-o", help="Output netCDF file (default: output.path of the file, else <name>.nc)."),
    ] = None,
    set_: SetOption = None,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar or summary.")] = False,
    threads: Annotated[
        Optional[int],
        typer.Option(
            "--threads",
            min=1,
            help="Threads for the force "
            "evaluation (opt-in parallel engine; same as --set solver.threads=N). Its short flag "
            "-t is deprecated: -t is --time in fydik plot.",
        ),
    ] = None,
    threads_short: Annotated[Optional[int], typer.Option("-t", min=1, hidden=True)] = None,
    resume: Annotated[
        bool,
        typer.Option(
            "--resume",
            help="Continue an interrupted (or killed) run from its "
            "checkpoint to the original end time, into the same partial file: the same result as an "
            "uninterrupted run. Give the same scenario, --set and -o as the first run.",
        ),
    ] = False,
    force: Annotated[
        bool,
        typer.Option(
            "--force",
            help="With --resume: continue even though the scenario (or "
            "the fydik version) changed since the checkpoint; says what changed.",
        ),
    ] = False,
    checkpoint_every: Annotated[
        Optional[str],
        typer.Option(
            "--checkpoint-every",
            metavar="N|TIME|off",
            help="Save a checkpoint every N steps (500), every TIME of wall time (30s, 5min, "
            "2h) or never (off); replaces output.checkpoint's intervals (default: "
            "every 30 s).",
        ),
    ] = None,
    view_: Annotated[
        bool,
        typer.Option(
            "--view",
            help="Watch the run in the web browser as it computes (fydik "
            "view --follow on its partial file, in a process of its own); after the run the viewer goes "
            "on until Ctrl-C.",
        ),
    ] = False,
    view_port: Annotated[
        int, typer.Option("--view-port", min=0, max=65535, help="With --view: the port on 127.0.0.1 (0: a free one).")
    ] = 0,
    browser: Annotated[
        bool, typer.Option("--browser/--no-browser", help="With --view: open the page in the web browser.")
    ] = True,
):
    """Run a scenario and write its time history to netCDF.

    The file is written as <name>.partial.nc and moved into place when complete; an
    interrupted run (Ctrl-C, or SIGTERM) keeps the partial file, readable, saves a
    checkpoint and exits with code 130 (143 for SIGTERM). Checkpoints (every 30 s of wall
    time by default, to <name>.checkpoint.nc) let `fydik run SCENARIO --resume` continue an
    interrupted or killed run (docs/checkpoints.md). A run owns its files while it runs:
    a second run (or --resume) to the same output is refused (exit code 1); an output or
    checkpoint path the run must not use (a folder, the scenario, a file fydik did not
    write) is refused before anything runs (exit code 2).
    """
    from contextlib import nullcontext

    from .checkpoint import parse_every
    from .checkpoint import settings as checkpoint_settings
    from .output import output_path, partial_path

    if threads_short is not None:
        _warn(DEPRECATED_SHORT_FLAGS["run"]["-t"])
        threads = threads if threads is not None else threads_short
    if force and not resume:
        raise OptionError("--force goes with --resume (continue a checkpoint even though the scenario changed)")
    if checkpoint_every is not None:
        parse_every(checkpoint_every)
    loaded = _load(scenario, (set_ or []) + ([f"solver.threads={threads}"] if threads else []))
    path = output_path(loaded, output)
    checkpoint = checkpoint_settings(loaded.scenario.output, path, checkpoint_every)
    options = dict(notice=_warn, checkpoint=checkpoint, resume=resume, force=force)
    watching = _live_view(partial_path(path), view_port, browser, quiet) if view_ else nullcontext()
    with watching, _failures(scenario):  # the error printed while the viewer still runs (it says how it ends)
        _run_and_report(loaded, output, quiet, options, checkpoint)


def _run_and_report(loaded, output, quiet: bool, options: dict, checkpoint):
    """The run of `fydik run` and what it prints (the summary); its errors go to the one
    failure handler, with the exit codes documented there."""
    from .runner import run as run_scenario

    solver = loaded.scenario.solver

    def outside(signum):  # stopped while compiling or preparing, or finishing (in the loop: Interrupted)
        return (
            f"interrupted{' by SIGTERM' if signum == signal.SIGTERM else ''} outside the time loop "
            "(while preparing or finishing the run)"
        )

    with _terminate_as_interrupt(), _stopping(outside), _writing():
        if not quiet:
            from .engine import compiled_before

            if not compiled_before():
                _err(COMPILING)
        if quiet:
            result = run_scenario(loaded, output, **options)
        else:
            from rich.console import Console

            from .progress import run_progress

            with run_progress(solver.end_time, Console(stderr=True)) as update:
                result = run_scenario(loaded, output, progress=update, **options)
    if not quiet:
        done = result.steps - (result.resumed_from[1] if result.resumed_from else 0)
        rate = done / result.wall_time if result.wall_time > 0 else float("inf")
        if result.resumed_from is not None:
            t0, step0 = result.resumed_from
            _err(
                f"resumed from t = {t0:g} s (step {step0:,} of {result.steps:,}) with the checkpoint {checkpoint.path}"
            )
        wrote = f"wrote {result.path}" if result.path is not None else "wrote no file (output.file: false)"
        _err(
            f"{wrote}: {result.frames} frames, {done} steps of {solver.method} "
            f"in {result.wall_time:.2f} s ({rate:,.0f} steps/s)"
        )
        if result.accepted is not None:
            _err(
                f"dopri5: {result.accepted:,} accepted and {result.rejected:,} rejected steps "
                f"(rtol {solver.rtol:g}, atol {solver.atol:g})"
            )
        history = _history_summary(result.compiled)
        if history:
            _err(history)
        if result.metrics:
            _err(_metrics_table(loaded.scenario.metrics, result.metrics))


def _metrics_table(metrics, values: dict) -> str:
    """'metrics:' and one line per metric: name, value and units, what it measures."""
    from .measure import describe, units

    def value(m):
        if values.get(m.name) is None:
            return "no value"
        return f"{values[m.name]:.6g}" + ("" if units(m) == "1" else f" {units(m)}")

    rows = [(m.name, value(m), describe(m)) for m in metrics]
    widths = [max(len(row[k]) for row in rows) for k in range(2)]
    return "metrics:\n" + "\n".join(
        f"  {name:<{widths[0]}}  {value:<{widths[1]}}  {what}" for name, value, what in rows
    )


def _history_summary(compiled) -> str | None:
    """'history: 12 of 7,106 springs broken, …' for scenes with history-dependent laws."""
    sc = compiled.scene
    parts = []
    for what, total, live in (
        ("springs", sc.spring_history.shape[0], sc.hist_counts[0]),
        ("rotational springs", sc.rot_history.shape[0], sc.hist_counts[1]),
    ):
        if total:
            parts.append(f"{total - int(live):,} of {total:,} {what} with history-dependent laws broken")
    return ("history: " + "; ".join(parts) + " (events in event_time, event_kind, event_element)") if parts else None


def _terminate_as_interrupt():
    """During a run, SIGTERM (a batch system's stop, `kill`) stops it as Ctrl-C does:
    partial file kept, checkpoint saved (runner.raise_interrupt). The previous handler is
    restored after."""
    import signal
    import threading
    from contextlib import contextmanager

    from .runner import raise_interrupt

    @contextmanager
    def context():
        if threading.current_thread() is not threading.main_thread():
            yield
            return
        previous = signal.signal(signal.SIGTERM, raise_interrupt)
        try:
            yield
        finally:
            if previous is not None:
                signal.signal(signal.SIGTERM, previous)

    return context()


def _checkpoint_line(path) -> str:
    from .checkpoint import peek

    found = peek(path)
    where = f" (t = {found[1]:g} s, step {found[0]:,} of {found[2]:,})" if found else ""
    return f"the checkpoint{where} is in {path}"


@app.command()
def validate(scenario: ScenarioArg, set_: SetOption = None):
    """Check a scenario and print a summary of what it declares and what a run will cost."""
    from .compile import compile_scene
    from .summary import describe, warnings

    loaded = _load(scenario, set_)
    compiled = compile_scene(loaded)
    typer.echo(f"{scenario}: valid")
    for line in describe(loaded, compiled):
        typer.echo(f"  {line}")
    for line in warnings(compiled):
        _warn(line)


EigenSolver = _one_of("EigenSolver", "auto", "dense", "sparse")  # as modes._choose


@app.command()
def modes(
    scenario: ScenarioArg,
    count: Annotated[
        Optional[int], typer.Option("--count", "-k", help="How many modes, the lowest first (default 10, or all).")
    ] = None,
    output: Annotated[
        Optional[Path],
        typer.Option("--output", "-o", help="The netCDF file to write (default: <scenario>_modes.nc or _buckling.nc)."),
    ] = None,
    buckling: Annotated[
        bool, typer.Option("--buckling", help="Critical load factors of the loads (linear buckling), not vibrations.")
    ] = False,
    time: Annotated[
        Optional[float],
        typer.Option(
            "--time", help="With --buckling: the loads at this time (default: the end time); with --from: the frame."
        ),
    ] = None,
    from_: Annotated[
        Optional[Path],
        typer.Option("--from", help="Natural modes about a frame of this result file (with --time) instead."),
    ] = None,
    solver: Annotated[
        EigenSolver,
        typer.Option("--solver", callback=_plain, help="dense, sparse (shift-invert), or auto (by the size)."),
    ] = "auto",
    set_: SetOption = None,
    quiet: QuietOption = False,
):
    """Natural modes (frequencies, shapes, effective masses) or, with --buckling, critical load
    factors of a scenario, linearised about its initial state; prints a table, writes netCDF."""
    from .compile import compile_scene
    from .modes import buckling_modes, natural_modes, state_from_result, table, write

    if from_ is not None and (buckling or time is None):
        raise OptionError("--from goes with --time (the frame), and with natural modes only (not --buckling)")
    if time is not None and not buckling and from_ is None:
        raise OptionError("--time applies to --buckling or --from (natural modes are about the initial state)")
    loaded = _load(scenario, set_)
    compiled = compile_scene(loaded)
    if buckling:
        analysis = buckling_modes(compiled, count, time, solver)
    else:
        about = None if from_ is None else state_from_result(compiled, from_, time)
        analysis = natural_modes(compiled, count, solver, about)
    if output is None:
        output = Path(f"{scenario.stem}_{analysis.kind}.nc")
    write(analysis, output, str(scenario))
    if quiet:
        return
    header, rows = table(analysis)
    widths = [max(len(text) for text in column) for column in zip(header, *rows)]
    for line in [header, *rows]:
        typer.echo("  ".join(text.rjust(width) for text, width in zip(line, widths)).rstrip())
    what = f"loads at t = {analysis.time:g} s" if buckling else "the initial state" if from_ is None else "a result"
    typer.echo(f"{analysis.free} free degrees of freedom, {analysis.solver} eigensolver, about {what}")
    for note in analysis.notes:
        typer.echo(f"note: {note}")
    _err(f"wrote {output}")


@app.command()
def schema(
    output: Annotated[
        Optional[Path], typer.Option("--output", "-o", help="Write to this file instead of standard output.")
    ] = None,
    format_: Annotated[
        SchemaFormat,
        typer.Option(
            "--format",
            "-f",
            callback=_plain,
            help="json (JSON Schema) or markdown (the reference of every key, as in docs/scenario-format.md).",
        ),
    ] = "json",
    quiet: QuietOption = False,
):
    """Print (or write) the JSON Schema of the scenario format, for editors and validators."""
    if format_ == "json":
        from .schema import schema_text

        text = schema_text()
    else:
        from .scenario.reference import markdown

        text = markdown()
    if output is None:
        sys.stdout.write(text)
    else:
        with _writing(output, reason_only=True):
            output.write_text(text)
        if not quiet:
            _err(f"wrote {output}")


# --- expand ------------------------------------------------------------------------------


@app.command()
def expand(
    scenario: ScenarioArg,
    output: Annotated[
        Optional[Path], typer.Option("--output", "-o", help="Write to this file instead of standard output.")
    ] = None,
    set_: SetOption = None,
    quiet: QuietOption = False,
):
    """Print the scenario with its generators, supports and selections written out as ordinary
    points, springs, rotational springs and loads (YAML that loads to the same scenario)."""
    from .scenario.expanded import expanded_data, to_yaml

    loaded = _load(scenario, set_)  # every problem reported with its line, as by validate
    data = expanded_data(loaded.text, set_ or [])  # (a ScenarioError here is not reached for a file that loaded)
    overrides = "".join(f" --set {item}" for item in set_ or [])
    header = (
        f"# Expanded by `fydik expand {scenario}{overrides}`: generators, supports and selections\n"
        "# written out as ordinary points, springs, rotational springs and loads.\n"
    )
    text = to_yaml(data, header)
    if output is None:
        sys.stdout.write(text)
    else:
        with _writing(output, reason_only=True):
            output.write_text(text, encoding="utf-8")
        if not quiet:
            _err(f"wrote {output}")


# --- accuracy ----------------------------------------------------------------------------


def _complete_methods(incomplete: str) -> list[str]:
    """Shell completion of a comma-separated list of methods, from the registry (the methods that integrate in time)."""
    from .accuracy import INTEGRATORS

    done, comma, last = incomplete.rpartition(",")
    chosen = set(done.split(",")) if comma else set()
    return [done + comma + name for name in INTEGRATORS if name.startswith(last) and name not in chosen]


@app.command()
def accuracy(
    scenario: ScenarioArg,
    set_: SetOption = None,
    methods: Annotated[
        Optional[str],
        typer.Option(
            "--methods",
            "-m",
            autocompletion=_complete_methods,
            help="Comma-separated methods of euler, modified_euler, heun, rk4, verlet, dopri5 (default: "
            "all; dopri5 on a ladder of rtol).",
        ),
    ] = None,
    levels: Annotated[
        int,
        typer.Option(
            "--levels",
            "-l",
            help="Steps per method: h0, h0/2, ... (h0: the scenario's step); dopri5: rtol 1e-3, 1e-5, ...",
        ),
    ] = 4,
    end_time: Annotated[
        Optional[float],
        typer.Option("--end-time", help="Simulated window (s); default min(end time, 200 scenario steps)."),
    ] = None,
    target: Annotated[
        Optional[float],
        typer.Option(
            "--target",
            help="Target position error (m): which method "
            "and step reach it with the fewest force evaluations, and the predicted run time of the "
            "full scenario.",
        ),
    ] = None,
    csv_: Annotated[
        Optional[Path], typer.Option("--csv", help="The table as CSV (default <name>-accuracy.csv).")
    ] = None,
    plot_: Annotated[
        Optional[Path],
        typer.Option("--plot", help="Work-precision diagram, PNG (default <name>-accuracy.png; needs matplotlib)."),
    ] = None,
    quiet: QuietOption = False,
):
    """Work-precision on your scenario: the error of each method over a ladder of steps
    against a fine rk4 reference, its wall time (the fastest of 3 runs), its observed order."""
    from rich.console import Console
    from rich.table import Table

    from . import accuracy as acc

    loaded = _load(scenario, set_)
    chosen = [m.strip() for m in methods.split(",") if m.strip()] if methods else None
    console = Console(stderr=True, quiet=quiet)
    stopped = "interrupted: the accuracy study was stopped; nothing was written"
    with _stopping(lambda signum: stopped):
        try:
            with console.status("accuracy") as status:
                study = acc.study(
                    scenario,
                    set_ or [],
                    chosen,
                    levels,
                    end_time,
                    repeat=3,
                    progress=None if quiet else lambda text: status.update(f"running {text}"),
                )
        except RunError as exc:  # its partial file was in a temporary folder, gone now
            raise RunError(f"a run of the study failed: {exc}") from None
        except Interrupted as exc:  # likewise
            raise Stopped(stopped, exc.signum) from None
    name = loaded.scenario.name
    out = Console()
    if not out.is_terminal:
        out = Console(width=160)
    out.print(acc.heading(study, scenario), highlight=False)
    table = Table(title=f"accuracy of {name}")
    for column in acc.TABLE_COLUMNS:
        table.add_column(column, justify="left" if column == "method" else "right", no_wrap=True)
    for cells in acc.table_rows(study, blew_up="[red]blew up[/]"):
        table.add_row(*cells)
    out.print(table)
    out.print(acc.legend(study), highlight=False)
    if target is not None:
        out.print(acc.choice_text(study, target), highlight=False)
    csv_path = csv_ or Path(f"{name}-accuracy.csv")
    with _writing(csv_path):
        csv_path = acc.write_csv(study, csv_path)
    if not quiet:
        _err(f"wrote {csv_path}")
    try:
        plot_path = plot_ or Path(f"{name}-accuracy.png")
        with _writing(plot_path):
            plot_path = acc.plot(study, plot_path)
        if not quiet:
            _err(f"wrote {plot_path}")
    except ImportError:
        _warn("matplotlib is not installed: no plot (pip install 'fydik[plot]')")


# --- sweeps ------------------------------------------------------------------------------

ListOption = Optional[list[str]]


@app.command()
def sweep(
    scenario: ScenarioArg,
    output: Annotated[
        Optional[Path],
        typer.Option(
            "--output",
            "-o",
            help="Sweep folder: one netCDF per case, manifest.jsonl, sweep.json (default: <name>-sweep).",
        ),
    ] = None,
    set_: SetOption = None,
    grid: Annotated[
        ListOption,
        typer.Option(
            "--grid",
            metavar="PATH=VALUES",
            help="A grid axis: "
            "PATH=1,2,3 or PATH=linspace(a,b,n) | logspace(a,b,n) | arange(a,b,step). Repeatable; the "
            "sweep options replace the file's sweep: section.",
        ),
    ] = None,
    zip_: Annotated[
        ListOption,
        typer.Option("--zip", metavar="PATH=VALUES", help="Paired values (every --zip of one length). Repeatable."),
    ] = None,
    sample: Annotated[
        ListOption,
        typer.Option(
            "--sample",
            metavar="PATH=DIST",
            help="Random values: PATH=uniform(a,b) | loguniform(a,b) | normal(mean,std); with --samples and --seed.",
        ),
    ] = None,
    samples: Annotated[Optional[int], typer.Option(help="Number of random samples.")] = None,
    seed: Annotated[Optional[int], typer.Option(help="Seed of the random samples.")] = None,
    sampling: Annotated[
        Optional[Sampling],
        typer.Option(
            "--sampling", callback=_plain, help="How random samples are drawn: independent or latin_hypercube."
        ),
    ] = None,
    cases: Annotated[
        Optional[Path],
        typer.Option("--cases", help="Explicit cases: a CSV file with a header of paths and a row per case."),
    ] = None,
    plan: Annotated[
        bool,
        typer.Option(
            "--plan",
            help="Show the cases (a summary when there are many), their count, output size and run time; run nothing.",
        ),
    ] = False,
    list_: Annotated[bool, typer.Option("--list", help="With --plan: every case, however many.")] = False,
    workers: Annotated[
        Optional[int],
        typer.Option(
            "--workers",
            "-w",
            help="Worker processes (default: the "
            "CPUs allocated to the job (SLURM_CPUS_PER_TASK, PBS_NUM_PPN, NCPUS, NSLOTS) or else "
            "that this process may use; 1 runs in this process).",
        ),
    ] = None,
    dask: Annotated[
        Optional[DaskCluster],
        typer.Option("--dask", callback=_plain, help="local: run on a Dask LocalCluster of --workers processes."),
    ] = None,
    scheduler: Annotated[
        Optional[str], typer.Option("--scheduler", help="Run on the Dask cluster at this address (tcp://host:port).")
    ] = None,
    shard: Annotated[
        Optional[str],
        typer.Option(
            "--shard",
            metavar="K/N",
            help="Run only the K-th of N deterministic shards (K from 0), e.g. --shard $SLURM_ARRAY_TASK_ID/100.",
        ),
    ] = None,
    retry_failed: Annotated[
        bool,
        typer.Option(
            "--retry-failed", help="Rerun cases that failed before (errors and unfinished cases are rerun anyway)."
        ),
    ] = False,
    force: Annotated[bool, typer.Option("--force", help="Rerun every case, even finished ones.")] = False,
    replan: Annotated[
        bool,
        typer.Option(
            "--replan",
            help="Plan the sweep anew from the inputs as they are now, "
            "though the folder was planned from others (finished cases still in "
            "the new plan are kept).",
        ),
    ] = False,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar or summary.")] = False,
):
    """Run many cases of a scenario: a grid, paired lists, ranges, random samples or an
    explicit list over any value addressed as by --set.

    Every case is validated before any runs, and the plan is kept in the folder: re-running
    the same command (or another --shard) runs the planned cases and resumes (finished
    cases are skipped); a changed scenario is refused unless --replan. Collect the results
    with `fydik collect FOLDER` (into <name>-sweep.nc).
    """
    from .errors import SweepError
    from .sweep import from_options, make_executor, run_sweep
    from .sweep.executors import default_workers
    from .sweep.report import plan_report
    from .sweep.snapshot import plan_in

    declared = from_options(grid or (), zip_ or (), sample or (), samples, seed, sampling, cases)
    shard_pair = _shard(shard)
    executor = make_executor(workers, dask, scheduler)
    if list_ and not plan:
        raise SweepError("--list goes with --plan (it lists the planned cases)")
    base = _load(scenario, set_)
    folder = output or Path(f"{base.scenario.name}-sweep")
    the_plan, changed = plan_in(folder, scenario, set_ or [], declared, base)
    if plan:
        why = default_workers()[1] if workers is None and dask is None and scheduler is None else None
        report = plan_report(the_plan, folder, changed, shard_pair, retry_failed, force, executor.workers, list_, why)
        for line in report.lines:
            typer.echo(line)
        if report.warning is not None:
            _warn(report.warning)
        if report.note is not None:
            _err(report.note)
        return
    from rich.console import Console

    console = Console(stderr=True)
    events = None if quiet else _SweepProgress(console)
    options = dict(shard=shard_pair, retry_failed=retry_failed, force=force, replan=replan)

    def stopped(signum):
        return (
            f"interrupted{f' by {signal.Signals(signum).name}' if signum else ''}: the running cases were "
            f"stopped; finished cases are in {folder}/manifest*.jsonl: run the same command to resume"
        )

    # SIGTERM (scancel, a walltime limit) stops the sweep as Ctrl-C does
    with _terminate_as_interrupt(), _stopping(stopped):
        if events is None:
            outcome = run_sweep(the_plan, folder, executor, **options)
        else:
            with events:
                outcome = run_sweep(the_plan, folder, executor, events=events, **options)
    _show_outcome(outcome, console, the_plan.name, folder, quiet)
    if not outcome.complete:
        raise typer.Exit(1)


def _show_outcome(outcome, console, name: str, folder: Path, quiet: bool):
    """What `fydik sweep` prints after the run: its notes, then its failed cases (quiet) or
    a summary table, the first failures and how to collect the results."""
    from .sweep.report import failure_line, failures, summary_rows

    for note in outcome.notes:
        _err(f"note: {note}")
    if quiet:
        for record in failures(outcome):
            _err(failure_line(record))
        return
    from rich.table import Table

    table = Table(title=f"sweep {name} → {folder}", show_header=False)
    for what, value in summary_rows(outcome):
        table.add_row(what, value)
    console.print(table)
    bad = failures(outcome)
    for record in bad[:20]:
        console.print(f"  {failure_line(record)}", markup=False, highlight=False)
    if len(bad) > 20:
        console.print(f"  ... and {len(bad) - 20} more (see the manifest)")
    if outcome.complete:
        console.print(f"collect: fydik collect {folder} -o {name}-sweep.nc", highlight=False)


def _shard(text: str | None):
    if text is None:
        return None
    from .errors import SweepError

    k, sep, n = text.partition("/")
    try:
        pair = int(k), int(n)
    except ValueError:
        raise SweepError(f"--shard takes K/N (e.g. 3/100), not '{text}'") from None
    if not sep or not (pair[1] >= 1 and 0 <= pair[0] < pair[1]):
        raise SweepError(f"--shard {text}: need 0 <= K < N (K counts from 0)")
    return pair


class _SweepProgress:
    """A live bar over the cases (done, failed, running, ETA); failures printed as they come."""

    def __init__(self, console):
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self.console = console
        self.progress = Progress(
            TextColumn("[bold]cases"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[failed]} failed, {task.fields[running]} running"),
            TimeElapsedColumn(),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            console=console,
            refresh_per_second=4,
        )
        self.task = None
        self.running = self.failed = 0

    def __enter__(self):
        self.progress.start()
        return self

    def __exit__(self, *exc):
        self.progress.stop()

    def begin(self, selection, executor):
        skipped = len(selection.done) + len(selection.failed)
        if skipped:
            self.console.print(
                f"resuming: {len(selection.done)} done and {len(selection.failed)} failed cases "
                f"kept, {len(selection.to_run)} to run on {executor.workers} "
                f"worker{'s' if executor.workers != 1 else ''} ({executor.name})"
            )
        self.failed = len(selection.failed)
        self.task = self.progress.add_task(
            "cases", total=selection.total, completed=skipped, failed=self.failed, running=0
        )

    def started(self, task):
        self.running += 1
        self.progress.update(self.task, running=self.running)

    def finished(self, record):
        from .sweep.report import failure_line

        self.running = max(0, self.running - 1)
        if record.status != "done":
            self.failed += 1
            self.progress.console.print(f"[red]{record.status}[/]: ", end="")
            self.progress.console.print(failure_line(record), markup=False, highlight=False)
        self.progress.update(self.task, advance=1, failed=self.failed, running=self.running)


def _collected_name(folder: Path) -> Path:
    """<name>-sweep.nc, the file `fydik sweep` suggests; <folder>.nc for a folder without sweep.json."""
    from .errors import SweepError
    from .sweep.snapshot import read_snapshot

    try:
        name = (read_snapshot(folder) or {}).get("name")
    except SweepError:
        name = None  # not a sweep folder: collect says so
    return Path(f"{name}-sweep.nc" if isinstance(name, str) and name else f"{folder.resolve().name}.nc")


@app.command()
def collect(
    folder: Annotated[Path, typer.Argument(help="Sweep folder (written by fydik sweep).", show_default=False)],
    output: Annotated[
        Optional[Path],
        typer.Option(
            "--output",
            "-o",
            help="The netCDF file to write (default: "
            "<name>-sweep.nc, <name> from the folder's sweep.json, as fydik sweep suggests).",
        ),
    ] = None,
    quiet: QuietOption = False,
    summaries: Annotated[
        bool,
        typer.Option(
            "--summaries",
            help="Only the per-case summaries (swept values, status, times, metrics), not the time histories.",
        ),
    ] = False,
):
    """Collect a sweep into one netCDF dataset with a `case` dimension, the swept values as
    coordinates, the metrics, and (when the cases share their topology) the time histories."""
    from .sweep.collect import collect as collect_sweep

    output = output or _collected_name(folder)
    with _writing(output):
        done = collect_sweep(folder, output, summaries)
    what = "time histories and summaries" if done.histories else "summaries only"
    for manifest, line in done.torn:
        _err(
            f"note: {manifest} line {line} is an unfinished record (the last write of a killed driver): "
            "skipped; its case counts as not run, and the next `fydik sweep` runs it again"
        )
    if done.reason and not summaries:
        _err(f"note: {done.reason}: collected the summaries only")
    left = ", ".join(f"{n} {status}" for status, n in done.left_out.items())
    if not quiet:
        _err(f"wrote {done.path}: {done.cases} cases, {what}" + (f" (left out: {left})" if left else ""))


# --- pictures ----------------------------------------------------------------------------

ResultArg = Annotated[Path, typer.Argument(help="Result file (netCDF, written by fydik run).", show_default=False)]
ColorOption = Annotated[
    Optional[Coloring],
    typer.Option(
        "--color",
        "-c",
        callback=_plain,
        help="Colour the springs by force (diverging, centred on 0), elongation or damage, or the rotational "
        "springs by moment; none: plain. Default: damage when the file has spring_damage, else force.",
    ),
]
BrokenOption = Annotated[
    Optional[BrokenStyle],
    typer.Option(
        "--broken",
        callback=_plain,
        help="Broken springs (spring_damage >= 1): hidden, or drawn as faint dashed lines (default: mark).",
    ),
]
ScaleOption = Annotated[
    float,
    typer.Option(
        "--scale",
        help="Magnify displacements from the initial positions by this factor (small deflections made visible).",
    ),
]
EventsOption = Annotated[
    bool,
    typer.Option(
        "--events", help="Mark where springs broke (the file's event list, written by scenarios with fracture)."
    ),
]
CaseOption = Annotated[
    Optional[str],
    typer.Option(
        "--case",
        metavar="CASE",
        help="Of a collected sweep (fydik "
        "collect): the case to draw, by its index in the sweep (3), its case_id, or its swept "
        "values (EI=3e3, or load_factor=1.2,w0=0.001).",
    ),
]


def _pictures():
    """matplotlib, headless; a clear message when it is not installed."""
    try:
        import matplotlib
    except ImportError:
        raise NotInstalled("pictures need matplotlib: pip install 'fydik[plot]'") from None
    matplotlib.use("Agg")


def _open_result(path: Path):
    from . import open_result

    if not path.is_file():
        raise PlotError(f"cannot read {path}: no such file")
    try:
        return open_result(path)
    except Exception as exc:  # noqa: BLE001 - netCDF4/xarray raise many kinds for a bad file
        raise PlotError(f"{path} is not a readable netCDF file: {exc}") from None


@app.command()
def plot(
    result: ResultArg,
    output: Annotated[
        Optional[Path], typer.Option("--output", "-o", help="PNG to write (default: the result's name with .png).")
    ] = None,
    time_: Annotated[
        Optional[list[float]],
        typer.Option(
            "--time",
            "-t",
            metavar="T",
            help="Draw the "
            "structure at the frame nearest to T (s); repeatable, a panel each (default: the first "
            "and the last frame).",
        ),
    ] = None,
    color: ColorOption = None,
    broken: BrokenOption = None,
    history: Annotated[
        Optional[list[str]],
        typer.Option(
            "--history",
            "-H",
            metavar="SPEC",
            help="A time "
            "history below the structure: point:<id>:x|y|vx|vy|displacement, "
            "spring:<id>:force|elongation|damage|plastic_elongation, "
            "rotational:<id>:moment|rotation|damage|plastic_rotation. Repeatable; the same "
            "quantity of several elements shares a panel.",
        ),
    ] = None,
    energy: Annotated[
        bool,
        typer.Option(
            "--energy",
            help="Every energy variable and the balance residual "
            "(kinetic + elastic + dissipated - work of loads and supports - its "
            "initial value).",
        ),
    ] = False,
    events: EventsOption = False,
    scale: ScaleOption = 1.0,
    quiet: QuietOption = False,
    structure: Annotated[
        bool,
        typer.Option(
            "--structure/--no-structure", help="Draw the structure panels (--no-structure: only the histories)."
        ),
    ] = True,
    dpi: Annotated[int, typer.Option("--dpi", min=20, max=1200, help="Resolution of the PNG.")] = 150,
    case: CaseOption = None,
):
    """Draw a result: the structure at chosen times (springs coloured by force, elongation,
    damage or moment), time histories and the energy balance, into one PNG; or the lowest
    mode shapes of a `fydik modes` file."""
    _pictures()
    from .plot import is_modes_file, one_case, plot_modes, plot_result

    ds = _open_result(result)
    target = output or result.with_suffix(".png")
    if is_modes_file(ds):  # `fydik modes` wrote it: the lowest mode shapes
        timed = {"--time": time_, "--history": history, "--energy": energy, "--events": events, "--case": case}
        given = [name for name, value in timed.items() if value]
        if given:
            ds.close()
            verb = "does" if len(given) == 1 else "do"
            raise PlotError(f"{result} holds mode shapes, not a time history: {', '.join(given)} {verb} not apply")
        with _writing(target), ds:
            plot_modes(ds, scale=scale, dpi=dpi).savefig(target)
        if not quiet:
            _err(f"wrote {target}")
        return
    with _writing(target), ds:
        figure = plot_result(
            one_case(ds, case, str(result)),
            time_,
            color=color,
            broken=broken,
            scale=scale,
            events=events,
            histories=history or (),
            energy=energy,
            structure=structure,
            dpi=dpi,
        )
        figure.savefig(target)
    if not quiet:
        _err(f"wrote {target}")


@app.command()
def animate(
    result: ResultArg,
    output: Annotated[
        Optional[Path],
        typer.Option(
            "--output",
            "-o",
            help="Movie to write: .gif, or .mp4 when ffmpeg is installed (default: the result's name with .gif).",
        ),
    ] = None,
    fps: Annotated[float, typer.Option("--fps", min=0.1, help="Frames per second of the movie.")] = 20.0,
    frames: Annotated[
        int,
        typer.Option(
            "--frames",
            "-n",
            min=1,
            help="At most this many frames, evenly subsampled from the file (first and last included).",
        ),
    ] = 200,
    color: ColorOption = None,
    broken: BrokenOption = None,
    events: EventsOption = False,
    scale: ScaleOption = 1.0,
    dpi: Annotated[int, typer.Option("--dpi", min=20, max=600, help="Resolution of the frames.")] = 100,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar.")] = False,
    case: CaseOption = None,
):
    """Make a movie of a result: the structure over time, with fixed axis limits and one
    colour scale covering every frame."""
    _pictures()
    from .animate import Movie
    from .plot import one_case

    ds = _open_result(result)
    target = output or result.with_suffix(".gif")
    with _stopping(lambda signum: f"interrupted; {target} holds the frames drawn so far"), _writing(target), ds:
        # the drawing options plot passes to plot_result too: the options one type each, two calls
        movie = Movie(
            one_case(ds, case, str(result)),
            target,
            fps=fps,
            frames=frames,
            color=color,
            broken=broken,
            scale=scale,
            events=events,
            dpi=dpi,
        )
        if quiet:
            movie.write()
        else:
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )

            columns = (
                TextColumn("[bold]frames"),
                BarColumn(),
                MofNCompleteColumn(),
                TimeElapsedColumn(),
                TextColumn("ETA"),
                TimeRemainingColumn(),
            )
            with Progress(*columns, console=Console(stderr=True), refresh_per_second=4) as progress:
                task = progress.add_task("frames", total=len(movie.frames))
                movie.write(lambda done, total: progress.update(task, completed=done))
    if not quiet:
        _err(f"wrote {target}: {len(movie.frames)} frames at {fps:g} fps")


# --- the viewer and the export -----------------------------------------------------------

ExportFormat = _one_of("ExportFormat", "vtu", "xdmf")  # export.FORMATS


def _viewer_parts():
    """starlette, uvicorn, websockets, matplotlib (the `view` extra): a clear message when one is
    missing. Looked up, not imported: `fydik run --view` pays nothing for them (its viewer does)."""
    from importlib.util import find_spec

    for name in ("starlette", "uvicorn", "websockets", "matplotlib"):  # (matplotlib: plot.py's colour maps)
        if find_spec(name) is None:
            raise NotInstalled(f"the viewer needs {name}: pip install 'fydik[view]'")


def _viewed_case(path: Path, case: str | None) -> int | None:
    """The `case` coordinate value of --case (by index, case_id or swept values), checked
    as fydik plot checks it; None for one run's file or no --case."""
    from .plot import one_case

    ds = _open_result(path)
    with ds:
        if "case" not in ds.dims:
            if case is not None:
                raise OptionError(f"--case {case}: {path} is one run, not a collected sweep (fydik collect)")
            return None
        if "x" not in ds.variables:
            raise PlotError(
                f"{path} holds the summaries of {ds.sizes['case']} cases only (no time histories): view "
                "a case from its own file in the sweep folder (<case_id>.nc)"
            )
        return int(one_case(ds, case or str(int(ds["case"].values[0])), str(path))["case"])


def _is_modes(path: Path) -> bool:
    from .plot import is_modes_file

    with _open_result(path) as ds:
        return is_modes_file(ds)


def _viewed_mode(path: Path, case: str | None) -> int | None:
    """The mode number --case names in a file of fydik modes (None: the first)."""
    if case is None:
        return None
    with _open_result(path) as ds:
        modes = [int(m) for m in ds["mode"].values]
    if not case.isdigit() or int(case) not in modes:
        raise OptionError(f"--case {case}: {path} holds modes {modes[0]} to {modes[-1]}: give a mode number")
    return int(case)


@app.command()
def view(
    result: Annotated[
        Path,
        typer.Argument(
            help="Result file (netCDF, written by fydik run), a partial file to "
            "follow (--follow), a collected sweep (fydik collect), or a file of fydik modes (each "
            "mode shape animated; --case chooses the mode by its number).",
            show_default=False,
        ),
    ],
    follow: Annotated[
        bool,
        typer.Option(
            "--follow",
            help="Follow a run going on elsewhere: show new "
            "frames as it writes them into its partial file (<name>.partial.nc), and go on after it "
            "ends (renamed to its final name), fails or is resumed.",
        ),
    ] = False,
    port: Annotated[int, typer.Option("--port", "-p", min=0, max=65535, help="Port on 127.0.0.1 (0: a free one).")] = 0,
    browser: Annotated[bool, typer.Option("--browser/--no-browser", help="Open the page in the web browser.")] = True,
    case: CaseOption = None,
    html: Annotated[
        Optional[Path],
        typer.Option(
            "--html",
            metavar="FILE",
            help="Instead of serving, write one "
            "self-contained HTML file with the frames embedded (subsampled to stay under --max-size).",
        ),
    ] = None,
    max_size: Annotated[
        float,
        typer.Option(
            "--max-size",
            metavar="MB",
            min=1,
            help="With --html: the largest file to write, in MB; frames are subsampled evenly to fit.",
        ),
    ] = 50.0,
    quiet: QuietOption = False,
):
    """Look at a result in the web browser: the structure over time (springs coloured by
    force, elongation or damage, rotational springs by moment), time histories of any
    element by clicking it, the energy balance; a running simulation with --follow; a
    collected sweep case by case; the mode shapes of a fydik modes file, animated. Serves
    on 127.0.0.1 until Ctrl-C (docs/viewer.md)."""
    _viewer_parts()
    if follow:
        from .view.source import final_path, reading_without_locks

        if html is not None:
            raise OptionError("--html writes a finished file's frames: it does not go with --follow")
        if not reading_without_locks():
            raise OptionError("HDF5 was started with file locking on: set HDF5_USE_FILE_LOCKING=FALSE to follow a run")
        if not (result.exists() or final_path(result).exists() or ".partial." in result.name):
            raise OptionError(f"cannot follow {result}: no such file (a run writes <name>.partial.nc while it runs)")
        if result.exists() and result.is_dir():
            raise OptionError(f"cannot follow {result}: it is a folder")
        chosen = None
        modes = False
    else:
        modes = _is_modes(result)
        chosen = _viewed_mode(result, case) if modes else _viewed_case(result, case)
    from .view.source import FileSource, SourceError

    try:
        if modes:
            from .view.modeshapes import ModeSource

            source = ModeSource(result, case=chosen)
        else:
            source = FileSource(result, follow=follow, case=chosen)
        if html is not None:
            from .view.standalone import write_html

            with _writing(html):
                written = write_html(source, html, int(max_size * 1e6))
            if not quiet:
                _err(
                    f"wrote {html}: {written.frames} of {written.total} frames, {written.size / 1e6:.1f} MB"
                    + (f" (subsampled to stay under {max_size:g} MB)" if written.frames < written.total else "")
                )
            return
        if not follow:
            from .view.scene import describe

            describe(source.dataset(), source.refresh(), light=True)  # a file the viewer cannot show: said now
    except SourceError as exc:  # the viewer's own (internal) error: the file cannot be shown
        raise PlotError(str(exc)) from None
    except KeyError as exc:
        raise PlotError(f"{result} has no {exc}: is it a fydik result?") from None
    except OSError as exc:
        raise PlotError(f"cannot read {result}: {exc.strerror or exc}", exit_code=1) from None
    _serve(source, port, browser, quiet, _inherited_socket())


def _live_view(partial: Path, port: int, browser: bool, quiet: bool):
    """`fydik run --view`: a viewer following the run's partial file, in a child process of its
    own (its reads then cost the run no interpreter time, and it reads without HDF5's file
    locks without turning them off for the run's writer), on a socket opened here (so the
    URL is known at once). After the run it goes on until Ctrl-C; an interrupted run stops it."""
    import os
    import subprocess
    from contextlib import contextmanager

    _viewer_parts()
    sock = _listen(port)
    url = f"http://127.0.0.1:{sock.getsockname()[1]}/"

    @contextmanager
    def context():
        env = {**os.environ, "HDF5_USE_FILE_LOCKING": "FALSE", VIEW_SOCKET: str(sock.fileno())}
        child = subprocess.Popen(
            [sys.executable, "-m", "fydik_cli", "view", "--follow", str(partial), "--no-browser", "-q"],
            pass_fds=[sock.fileno()],
            env=env,
            stdout=subprocess.DEVNULL,
            start_new_session=True,
        )  # Ctrl-C here is the run's
        sock.close()
        typer.echo(url)
        if not quiet:
            _err(f"viewing the run at {url}")
        if browser:
            import webbrowser

            webbrowser.open(url)
        interrupted = False
        try:
            yield url
        except typer.Exit as exc:
            interrupted = exc.exit_code >= 128
            raise
        finally:
            try:
                if not interrupted and child.poll() is None:
                    _err(f"the run has ended; the viewer goes on at {url}: Ctrl-C to stop")
                    child.wait()
            except KeyboardInterrupt:
                pass
            finally:
                _stop(child)

    return context()


def _stop(child):
    import signal
    import subprocess

    if child.poll() is None:
        child.send_signal(signal.SIGINT)  # uvicorn's graceful shutdown
        try:
            child.wait(timeout=10)
        except subprocess.TimeoutExpired:
            child.kill()
            child.wait()


def _listen(port: int):
    from .view import listening_socket

    try:
        return listening_socket(port)
    except OSError as exc:  # a port asked for is an option's value (2); a free one not found is the system's (1)
        raise (OptionError if port else FydikError)(
            f"cannot listen on 127.0.0.1:{port}: {exc.strerror or exc}"
        ) from None


VIEW_SOCKET = "FYDIK_VIEW_SOCKET"
"""`fydik run --view` hands its viewer the listening socket's descriptor in this variable."""


def _inherited_socket() -> int | None:
    import os

    fd = os.environ.pop(VIEW_SOCKET, None)
    return int(fd) if fd and fd.isdigit() else None


def _serve(source, port: int, browser: bool, quiet: bool, fd: int | None = None):
    """Serve the viewer of `source` until Ctrl-C (exit code 130, as any interrupted command)."""
    import socket

    from .view.server import serve

    sock = socket.socket(fileno=fd) if fd is not None else _listen(port)
    url = f"http://127.0.0.1:{sock.getsockname()[1]}/"

    def ready():
        typer.echo(url)  # on standard output, even with -q: the one thing a script needs
        if not quiet:
            _err(f"viewing {source.path}: Ctrl-C to stop")
        if browser:
            import webbrowser

            webbrowser.open(url)

    try:
        serve(source, sock, on_ready=ready)
    except KeyboardInterrupt:
        if not quiet:
            _err("stopped")
        raise typer.Exit(130) from None
    finally:
        source.close()


@app.command()
def export(
    result: ResultArg,
    format_: Annotated[
        ExportFormat,
        typer.Option(
            "--format",
            "-f",
            callback=_plain,
            help="vtu: a ParaView time "
            "series (.pvd, one .vtu per frame); xdmf: one .xdmf with one .h5 holding every frame "
            "(the mesh once: better for long or large runs).",
        ),
    ] = "vtu",
    output: Annotated[
        Optional[Path],
        typer.Option(
            "--output", "-o", help="Folder to write into (default: <result name>-vtu or -xdmf beside the result)."
        ),
    ] = None,
    case: CaseOption = None,
    quiet: QuietOption = False,
):
    """Export a result for ParaView (and pyvista): points as points, springs as line cells,
    rotational springs as vertex cells at their centre point; point data displacement and
    velocity, cell data spring force, elongation, damage (and moment, rotation)."""
    try:
        import meshio  # noqa: F401
    except ImportError:
        raise NotInstalled("the export needs meshio: pip install 'fydik[view]'") from None
    from .export import export_result
    from .plot import one_case

    ds = _open_result(result)
    target = output or result.with_name(f"{result.stem}-{format_}")
    with ds, _writing(target, reason_only=True):
        written = export_result(one_case(ds, case, str(result)), target, format_)
    if written.note:
        _err(f"note: {written.note}")
    if not quiet:
        _err(f"wrote {written.index}: {written.frames} frames (open it in ParaView)")


def main():
    app(prog_name="fydik")  # also under `python -m fydik_cli`


if __name__ == "__main__":
    main()
