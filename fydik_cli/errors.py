"""Every error fydik reports to a user: one hierarchy, each class with its exit code and
its fields in its constructor; each message says what to change.

They are defined here rather than beside the code that raises them, so that the one
failure handler (cli.py) knows every class without importing the modules that raise
them (plot imports matplotlib, the runner numba), and so that this table is the whole
list. The modules that raise them re-export theirs (`fydik_cli.plot.PlotError` is
`fydik_cli.errors.PlotError`); tests/test_errors.py checks the table against the classes.

    class               exit code   raised by: what
    FydikError          1           the base: never shown as a traceback
    ScenarioError       2           scenario/: an invalid scenario, each problem with its YAML place
    PathError           2           runfiles.check: a path a run must not use
    InitialStateError   2           scenario.stages: initial_state cannot be read (the base of the four below)
    NoInitialFile       2           scenario.stages: initial_state.from names no file
    NotAResult          2           scenario.stages: initial_state.from is not a fydik result file
    TopologyMismatch    2           scenario.stages: the file's points, springs or rotational springs differ
    MissingVariable     2           scenario.stages: the file lacks a variable the start needs
    OptionError         2           cli, checkpoint.parse_every: an option's value, or options apart
    AccuracyError       2           accuracy.study: the options of a study
    AnalysisError       2           modes: the scenario cannot be analysed as asked (no free dof, ...)
    RunError            1           runner: the run could not finish (`partial`, `checkpoint`)
    CheckpointError     1           checkpoint, resume: cannot resume, or cannot save a checkpoint
    Busy                1           runfiles.claim: another process holds one of the run's files
    NoEquilibrium       1           static: a step of a static analysis found no equilibrium (`partial`)
    Stopped             130, 128+N  cli: Ctrl-C, or signal N, stopped a command
    Interrupted         130, 128+N  runner: ... stopped a run in its time loop (`partial`, `checkpoint`)
    SweepError          2           sweep/: a sweep cannot run as declared
    InvalidCases        2           sweep.cases: some cases are invalid scenarios (`cases`, `total`)
    PlanChanged         2           sweep.snapshot: the folder's sweep was planned from other inputs
    UnreadableCase      2           sweep.collect: a finished case's file cannot be read
    FolderBusy          1           sweep.lock: another driver runs these cases now
    PlotError           2 (or 1)    plot, animate: the file cannot answer the request
    OutputError         1           cli: an output file cannot be written (`target`, `reason`)
    NotInstalled        1           cli: a command needs an optional package
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


class FydikError(Exception):
    """Base of every error fydik reports to a user (never shown as a traceback)."""

    exit_code = 1


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a scenario: where (a path into the YAML) and what."""

    path: tuple[str | int, ...]
    message: str
    line: int | None = None

    def where(self) -> str:
        return format_path(self.path) or "<scenario>"

    def __str__(self) -> str:
        line = f" (line {self.line})" if self.line is not None else ""
        return f"{self.where()}{line}: {self.message}"


def format_path(path: tuple[str | int, ...]) -> str:
    """('springs', 3, 'points', 1) -> 'springs[3].points[1]'."""
    text = ""
    for part in path:
        if isinstance(part, int):
            text += f"[{part}]"
        else:
            text += f".{part}" if text else str(part)
    return text


# --- bad input ---------------------------------------------------------------------------


class ScenarioError(FydikError):
    """The scenario is invalid: one or more problems, each with its place in the YAML."""

    exit_code = 2

    def __init__(self, problems: list[Problem], source: str | None = None):
        self.problems = list(problems)
        self.source = source
        super().__init__("\n".join(str(p) for p in self.problems))


class InitialStateError(ScenarioError):
    """`initial_state` cannot give this scenario its start (docs/stages.md): a problem at
    initial_state.from or .time, with its line."""


class NoInitialFile(InitialStateError):
    """initial_state.from names no readable file."""


class NotAResult(InitialStateError):
    """initial_state.from is not a fydik result file (or has no frame at the time asked)."""


class TopologyMismatch(InitialStateError):
    """The result file's points, springs or rotational springs are not the scenario's."""


class MissingVariable(InitialStateError):
    """The result file lacks a variable the start needs (its output group was not written)."""


class PathError(FydikError):
    """A path a run must not use (empty, a folder, the scenario itself, a file fydik did
    not write, ...): bad input, refused before anything runs."""

    exit_code = 2


class OptionError(FydikError, ValueError):
    """A command-line option has a value it does not take, or goes without the option it
    needs (--force without --resume). Also a ValueError, as the parsers raise it."""

    exit_code = 2


class AccuracyError(OptionError):
    """Bad options of a study (unknown method, no levels, ...)."""


class AnalysisError(FydikError):
    """`fydik modes` cannot answer for this scenario as asked: no free degree of freedom,
    more modes than degrees of freedom, nothing that loads it, a mechanism."""

    exit_code = 2


# --- runs --------------------------------------------------------------------------------


class RunError(FydikError):
    """The simulation could not finish (blow-up, non-finite state, degenerate element, a
    file that cannot be written). `partial`: the partial output holding the frames up to
    the failure, if any; `checkpoint`: a checkpoint to resume from once the cause is fixed
    (set only where resuming can help: a failed write, not a blow-up)."""

    exit_code = 1

    def __init__(self, message: str, *, partial: Path | None = None, checkpoint: Path | None = None):
        super().__init__(message)
        self.partial, self.checkpoint = partial, checkpoint

    def with_files(self, partial: Path | None, checkpoint: Path | None = None) -> RunError:
        """The same error (class, message, traceback) naming the run's files, which the
        runner knows only once it has closed them after the failure."""
        return type(self)(str(self), partial=partial, checkpoint=checkpoint).with_traceback(self.__traceback__)


class CheckpointError(RunError):
    """A run cannot resume (no checkpoint, a corrupt one, a changed scenario, an unusable
    partial file), or a checkpoint cannot be written."""


class Busy(RunError):
    """Another process holds one of the run's files (runfiles.claim)."""


class NoEquilibrium(RunError):
    """A step of a static analysis (`solver.method: static`) did not converge: no
    equilibrium was found from the previous one (a load beyond a limit point, a mechanism,
    too large a step). The frames before it are kept in the partial file."""


class Stopped(FydikError):
    """Ctrl-C, or a signal (`signum`: SIGTERM from a batch system's stop or `kill`), stopped
    a command. Exit code 130 (as a shell reports Ctrl-C), or 128 + the signal."""

    exit_code = 130

    def __init__(self, message: str, signum: int | None = None):
        super().__init__(message)
        self.signum = signum
        self.exit_code = 128 + signum if signum else 130


class Interrupted(Stopped):
    """The user stopped the run in its time loop (Ctrl-C, or SIGTERM through
    `runner.raise_interrupt`); the partial file holds the frames so far, `checkpoint` (if
    any) the state to resume from, `signum` the signal (None when not stopped by one),
    `note` why no checkpoint was written."""

    def __init__(
        self,
        partial: Path,
        time: float,
        checkpoint: Path | None = None,
        signum: int | None = None,
        note: str | None = None,
    ):
        super().__init__(f"interrupted at t = {time:g} s; frames so far are in {partial}", signum)
        self.partial, self.time, self.checkpoint, self.note = partial, time, checkpoint, note


# --- sweeps ------------------------------------------------------------------------------


class SweepError(FydikError):
    """A sweep cannot run as declared (no values, too many cases, an unusable output folder)."""

    exit_code = 2


class InvalidCases(SweepError):
    """Some cases of a sweep are invalid scenarios; nothing was run. `cases` holds, for each,
    its index, its swept values and its problems."""

    def __init__(self, cases: list[tuple[int, dict, list[Problem]]], total: int):
        self.cases, self.total = cases, total
        super().__init__(f"{len(cases)} of {total} cases are invalid; nothing was run")


class PlanChanged(SweepError):
    """The folder's sweep was planned from other inputs, and its cases differ."""


class UnreadableCase(SweepError):
    """A finished case's file cannot be read (damaged, truncated)."""


class FolderBusy(SweepError):
    """Another driver runs these cases now."""

    exit_code = 1


# --- results and files -------------------------------------------------------------------


class PlotError(FydikError):
    """The file cannot answer the request (a missing variable, an unknown id, a bad option);
    exit code 2, or the one given (1: a missing tool, such as ffmpeg)."""

    exit_code = 2

    def __init__(self, message: str, exit_code: int = 2):
        super().__init__(message)
        self.exit_code = exit_code


class OutputError(FydikError):
    """An output file cannot be written (`target`, None for a run's output, whose reason
    names it; `reason`: what the system said)."""

    exit_code = 1

    def __init__(self, target: Path | str | None, reason: str):
        self.target, self.reason = target, reason
        super().__init__(f"cannot write {target if target is not None else 'the output'}: {reason}")


class NotInstalled(FydikError):
    """A command needs an optional package that is not installed (the message says how to
    install it)."""

    exit_code = 1
