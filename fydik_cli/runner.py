"""Orchestration: compiled scene → engine blocks → netCDF, with progress and clean stops.

The time loop runs compiled, a block of steps per call; between blocks (a fraction of a
second each) frames go to disk and Ctrl-C is honoured, so memory never grows with the
number of steps and an interrupted run leaves a readable partial file.
"""

from __future__ import annotations

import math
import time as wallclock
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from . import loops
from .compile import CompiledScene, compile_scene
from .errors import CheckpointError, Interrupted, RunError  # Interrupted: also importable from here
from .frames import Frames, scene_sizes
from .scenario import LoadedScenario
from .solvers import METHODS
from .status import LARGEST_FORCE, STATUSES, WHERE, WHERE_ADAPTIVE, is_failure, step_advice
from .variables import frame_bytes, groups

BLOCK_SECONDS = 0.25
PARALLEL_FROM_POINTS = 10_000
FRAME_BUFFER_BYTES = 64 << 20
# Blow-up: stop when the kinetic energy exceeds GROWTH_FACTOR times all the energy ever
# put in (initial + work of loads and supports), plus a floor of GROWTH_FLOOR times the
# scene's elastic scale (engine/guard.py); checked every ~CHECK_EVALUATIONS force
# evaluations (a check is one pass over the points: far cheaper than one evaluation).
GROWTH_FACTOR = 10.0
GROWTH_FLOOR = 1e-9
CHECK_EVALUATIONS = 32


@dataclass(frozen=True)
class RunResult:
    path: Path | None
    """The result file (None: output.file is false, only the metrics were kept)."""
    frames: int
    steps: int
    wall_time: float
    compiled: CompiledScene
    accepted: int | None = None
    """dopri5: accepted and rejected steps (None for the fixed-step methods)."""
    rejected: int | None = None
    resumed_from: tuple[float, int] | None = None
    """(time, step) the run resumed from (`--resume`); None for a run from t = 0."""
    checkpoint_seconds: tuple[float, ...] = ()
    """Wall time of each checkpoint written."""
    metrics: dict[str, float | None] = field(default_factory=dict)
    """The scenario's metrics, by name (None where one has no value), as stored in the file."""


class _Integrator:
    """One method's compiled loop behind one call: `advance(first_step, n_steps, frames)`
    returns (status, steps taken, frames recorded, element), as engine/stepper.advance.
    What differs between kinds of method is the method's loop (loops.py)."""

    def __init__(self, compiled: CompiledScene):
        from .engine.guard import new_guard
        from .engine.rhs import measure
        from .engine.stepper import allocate_work
        from .stability import elastic_scale, imposed_initial_state

        self.compiled = compiled
        threads = compiled.scene.buffer_x.shape[0]
        if threads > 1:
            import numba

            numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
        self.method = METHODS[compiled.method]
        sc = compiled.scene
        self.state = imposed_initial_state(compiled)  # prescriptions imposed
        self.committed = compiled.initial_angles.copy()
        self.work, self.stages = allocate_work(
            self.state.size, compiled.n_points, self.committed.size, self.method.stages
        )
        energy = Frames(compiled, ("energy",), 1).record
        measure(sc, 0.0, self.state, self.committed, *(w.copy() for w in self.work[:3]), energy, 0)
        interval = max(1, CHECK_EVALUATIONS // self.method.evaluations_per_step)
        self.guard = new_guard(
            energy.energy[0, 0] + energy.energy[0, 1],
            GROWTH_FACTOR,
            GROWTH_FLOOR * elastic_scale(compiled) + 1e-300,
            interval,
        )
        self.loop = loops.of(self.method)(self)

    def advance(self, first_step: int, n_steps: int, frames: Frames):
        return self.loop.advance(first_step, n_steps, frames.record)

    def drain_events(self, writer) -> None:
        """Move the events the kernels recorded to the file (the buffer is emptied)."""
        sc = self.compiled.scene
        count = int(sc.hist_counts[2])
        if count == 0:
            return
        events = sc.events[: min(count, sc.events.shape[0])]
        writer.append_events(
            events[:, 0],
            events[:, 1].astype(np.int8),
            events[:, 2].astype(np.int8),
            events[:, 3].astype(np.int32),
            dropped=count - len(events),
        )
        sc.hist_counts[2] = 0

    def settle(self, step: int) -> None:
        """Commit the history of the final state (its events: what broke in the last step)."""
        if self.compiled.features.get("history_laws"):
            from .engine.stepper import settle

            settle(self.compiled.scene, self.time(step), self.state, self.stages[-1].copy(), self.committed, self.work)

    def time(self, step: int) -> float:
        """Simulated time reached after `step` nominal steps (dopri5: where it stopped)."""
        return self.loop.time(step)

    def counts(self) -> tuple[int | None, int | None]:
        """(accepted, rejected) steps of an error-controlled method (None, None for the others)."""
        return self.loop.counts()

    def _mutable(self) -> dict[str, np.ndarray]:
        from .engine.scene import STATE_FIELDS

        arrays = {"state": self.state, "committed": self.committed, "guard": self.guard, **self.loop.carried()}
        for name in STATE_FIELDS:
            arrays[f"scene.{name}"] = getattr(self.compiled.scene, name)
        return arrays

    def snapshot(self) -> dict[str, np.ndarray]:
        """Copies of the complete mutable state between blocks: the state (with its energy
        integrals), the accumulated angles, the stage that carries over (verlet: a_n in
        stages[0]; dopri5: its FSAL stage; the fixed-step Runge–Kutta methods recompute every
        stage), the blow-up guard, dopri5's controller, and the scene arrays the kernels write
        (engine.scene.STATE_FIELDS). What a checkpoint saves."""
        return {name: np.array(values, copy=True) for name, values in self._mutable().items()}

    def restore(self, arrays: dict[str, np.ndarray]) -> None:
        """Take a snapshot back, in place (the compiled loops hold these very arrays).
        ValueError, saying what differs, if it is not a snapshot of this scene and method."""
        live = self._mutable()
        if set(arrays) != set(live):
            missing, extra = sorted(set(live) - set(arrays)), sorted(set(arrays) - set(live))
            raise ValueError(
                "it holds "
                + "; ".join(
                    ([f"no {', '.join(missing)}"] if missing else [])
                    + ([f"unknown {', '.join(extra)}"] if extra else [])
                )
            )
        for name, target in live.items():
            values = np.asarray(arrays[name])
            if values.shape != target.shape or values.dtype != target.dtype:
                raise ValueError(
                    f"its {name} is {values.dtype}{list(values.shape)}, this run's {target.dtype}{list(target.shape)}"
                )
        for name, target in live.items():
            target[...] = arrays[name]

    def block(self, step: int, wanted: int, capacity: int) -> int:
        """Steps for the next call: fits the frame buffer, and the method's loop may end it
        earlier (dopri5's blocks end on frame times)."""
        c = self.compiled
        limit = (step // c.every + capacity - 1) * c.every - step
        return self.loop.block(step, int(min(wanted, limit, c.total_steps - step)))


def run(
    loaded: LoadedScenario,
    output: str | Path | None = None,
    progress: Callable[[float, int], None] | None = None,
    notice: Callable[[str], None] | None = None,
    checkpoint=None,
    resume: bool = False,
    force: bool = False,
) -> RunResult:
    """Run a validated scenario and write its netCDF time history; returns where and how long.

    `notice` receives warnings before the run starts (a step above the stable estimate).
    `checkpoint` (fydik_cli.checkpoint.Settings; None: none, as for sweeps and `simulate`)
    saves the run's complete state between blocks; `resume` continues the run saved at its
    path into the same partial file, `force` even when the scenario changed since
    (docs/checkpoints.md).

    Before anything runs, the paths are checked (runfiles.check: PathError, exit code 2,
    for one the run must not use) and the run claims its output, partial file and
    checkpoint for as long as it lives (runfiles.claim: Busy, naming the process, if
    another run has one of them)."""
    from .checkpoint import remove_temporaries
    from .checkpoint import settings as checkpoint_settings
    from .output import output_path, partial_path, rebuild_path
    from .runfiles import check, claim

    if not loaded.scenario.output.file:  # the metrics only, nothing written (memory.py)
        if resume:
            raise CheckpointError("output.file is false: the run writes nothing, so there is nothing to resume")
        return _run(loaded, None, progress, notice, None, False, False)
    path = output_path(loaded, output)
    if resume and checkpoint is None:
        checkpoint = checkpoint_settings(loaded.scenario.output, path)
    check(loaded, output, path, checkpoint)
    files = {path: "output", partial_path(path): "partial output"}
    if checkpoint is not None:
        files[Path(checkpoint.path)] = "checkpoint"
    with claim(files, notice):  # what killed runs of these files left half-written: no one else writes them now
        rebuild_path(partial_path(path)).unlink(missing_ok=True)
        if checkpoint is not None:
            remove_temporaries(checkpoint.path)
        return _run(loaded, path, progress, notice, checkpoint, resume, force)


def _run(loaded: LoadedScenario, path: Path, progress, notice, checkpoint, resume: bool, force: bool) -> RunResult:
    """`run`, once its files are checked and claimed."""
    one = _Run(loaded, path, progress, notice, checkpoint)
    one.prepare(resume, force)
    one.blocks()
    return one.finish()


class _Run:
    """One run in its three phases, `prepare`, `blocks` and `finish`. What they share lives
    here, so that a stop's handlers see the loop's last word: the step reached, the last
    frame's time, and whether the state and the files agree (`consistent`)."""

    def __init__(self, loaded: LoadedScenario, path: Path, progress, notice, checkpoint):
        self.loaded, self.path, self.progress, self.notice, self.checkpoint = loaded, path, progress, notice, checkpoint

    @cached_property
    def predicted(self):
        """The stable-step estimate (stability.estimate), made when something asks: a notice,
        the file's attribute, a failure's advice. A run that writes no file and tells no one
        (a sweep's metrics-only case) never pays for it."""
        from .stability import estimate

        return estimate(self.compiled)

    def prepare(self, resume: bool, force: bool) -> None:
        """Everything before the clock starts: compile, warn, build the integrator, its frame
        buffer, the file (fresh or continued from the checkpoint) and the checkpointer."""
        from .cost import long_run_warning
        from .resume import checkpoint_to_resume
        from .stability import step_warning

        loaded, notice = self.loaded, self.notice
        self.saved = checkpoint_to_resume(loaded, self.path, self.checkpoint, force, notice) if resume else None
        self.compiled = compiled = compile_scene(loaded)
        self.variables = list(loaded.scenario.output.variables or groups())
        if notice is not None:
            warnings = (step_warning(compiled, self.predicted), long_run_warning(compiled), _threads_warning(compiled))
            for warning in warnings:
                if warning is not None:
                    notice(warning)
        self.integrator = _Integrator(compiled)
        bytes_per_frame = Frames.bytes_per_frame(compiled, self.variables)
        self.capacity = int(max(2, min(4096, FRAME_BUFFER_BYTES // bytes_per_frame)))
        self.frames = Frames(compiled, self.variables, self.capacity)
        # compile (or load from numba's cache) before the clock starts: a zero-step call
        self.integrator.advance(0, 0, self.frames)
        self.writer = self._open_writer()
        self.started = wallclock.perf_counter()
        self.step = 0 if self.saved is None else self.saved.step
        self.last_frame = 0.0 if self.saved is None else self.saved.last_frame_time
        self.checkpoints = self._checkpointer()

    def _open_writer(self):
        """A fresh file (stale checkpoints discarded, the disk space checked), or the resumed
        run's partial file, continued."""
        from .output import NetcdfWriter, provenance
        from .resume import continue_from, discard_stale

        out, compiled = self.loaded.scenario.output, self.compiled
        if self.path is None:
            from .memory import MemoryWriter

            return MemoryWriter(compiled, self.variables)
        attributes = provenance(self.loaded, compiled)
        if math.isfinite(self.predicted.step):
            attributes["solver_stable_step_estimate"] = self.predicted.step
        if self.saved is not None:
            return continue_from(
                self.integrator, self.saved, self.path, compiled, self.variables, attributes, out, self.notice
            )
        if self.checkpoint is not None:
            discard_stale(self.checkpoint.path, self.notice)
        _storage_notice(self.path, compiled, self.variables, out.precision, self.checkpoint, self.notice)
        return NetcdfWriter(self.path, compiled, self.variables, attributes, out.precision, out.compression)

    def _checkpointer(self):
        """The Checkpointer (None when checkpoints are off: then no checksums are kept, as
        nothing will vouch for the file)."""
        from .checkpoint import Checkpointer
        from .digest import Digest

        checkpoint = self.checkpoint
        if checkpoint is None or not checkpoint.enabled:
            self.writer.digest = None
            return None
        checkpoints = Checkpointer(checkpoint, self.loaded, self.compiled, self.path, self.step, self.started)
        if self.saved is None:
            self.writer.digest = Digest()
        return checkpoints

    @property
    def _last_checkpoint(self):
        """The last checkpoint saved, to resume from after a failure (None: checkpoints off or none yet)."""
        return self.checkpoints.saved if self.checkpoints is not None else None

    def blocks(self) -> None:
        """Run the time loop; a stop (Ctrl-C, SIGTERM, a failed block, a full disk) closes the
        partial file with its status and raises the error that says what can be resumed."""
        from .checkpoint import write_failure

        writer = self.writer
        self.consistent = self.saved is not None  # the state and the files agree: true between blocks
        self.interrupts = _DeferredInterrupts()
        try:
            self.interrupts.start()
            self._loop()
        except KeyboardInterrupt as exc:
            raise self._interrupted(exc) from None
        except RunError as exc:  # a checkpoint that could not be saved can still be resumed from the last one
            _count_steps(writer, self.integrator)
            saved_last = self._last_checkpoint if isinstance(exc, CheckpointError) else None
            raise exc.with_files(_abandon(writer, f"failed: {exc}"), saved_last) from None
        except (OSError, RuntimeError) as exc:
            if not _write_error(exc):
                _abandon(writer, "failed: internal error")
                raise
            message = write_failure(exc, writer.partial)
            raise RunError(
                message, partial=_abandon(writer, f"failed: {message}"), checkpoint=self._last_checkpoint
            ) from None
        except BaseException:
            _abandon(writer, "failed: internal error")
            raise
        finally:
            self.interrupts.stop()

    def _loop(self) -> None:
        """Frame 0 (unless resumed), then blocks until the end time, then the end's checks."""
        from .engine.codes import ENERGY_GROWTH
        from .engine.guard import energy_exceeded
        from .engine.rhs import measure

        integrator, writer, frames = self.integrator, self.writer, self.frames
        if self.saved is None:
            # frame 0: the initial state with its prescriptions imposed
            scene, state, committed = self.compiled.scene, integrator.state, integrator.committed
            measure(scene, 0.0, state, committed, *integrator.work[:3], frames.record, 0)  # as the loops record
            writer.append(frames.head(1))
            writer.sync()
            self.consistent = True
        self._report()
        block = 1
        while self.step < self.compiled.total_steps:
            self.interrupts.check()  # a Ctrl-C or SIGTERM during the last block stops here
            block = self._block(block)
        self.consistent = False  # the end of the run: nothing left to resume
        if energy_exceeded(self.compiled.scene, integrator.state, integrator.guard):  # the steps since the last check
            raise _failure(integrator, self.predicted, ENERGY_GROWTH, self.step, -1)
        integrator.settle(self.step)
        integrator.drain_events(writer)

    def _block(self, block: int) -> int:
        """One block of about `block` steps, its frames and events on disk, and a checkpoint
        when one is due; returns the next block's size (about BLOCK_SECONDS of work)."""
        integrator, writer, checkpoints = self.integrator, self.writer, self.checkpoints
        wanted = block if checkpoints is None else min(block, checkpoints.steps_left(self.step) or block)
        n_steps = integrator.block(self.step, wanted, self.capacity)
        self.consistent = False
        tick = wallclock.perf_counter()
        status, taken, recorded, element = integrator.advance(self.step, n_steps, self.frames)
        elapsed = wallclock.perf_counter() - tick
        writer.append(self.frames.head(recorded))
        integrator.drain_events(writer)
        writer.sync()  # the block's frames and events together, before a checkpoint counts them
        self.step += taken
        if is_failure(status):  # EVENTS_FULL is not: drained, go on
            raise _failure(integrator, self.predicted, status, self.step, element)
        if recorded:
            self.last_frame = float(self.frames.time[recorded - 1])
        self.consistent = True  # all of this block is on disk: a checkpoint now is complete
        if (
            checkpoints is not None
            and self.step < self.compiled.total_steps
            and checkpoints.due(self.step, wallclock.perf_counter())
        ):
            checkpoints.save(integrator, writer, self.step, self.last_frame)
        self._report()
        return int(max(1, min(taken * BLOCK_SECONDS / max(elapsed, 1e-6), 2 * taken + 1, 1 << 30)))

    def _report(self) -> None:
        """Tell the progress callback the time and step reached."""
        if self.progress is not None:
            self.progress(self.integrator.time(self.step), self.step)

    def _interrupted(self, exc: KeyboardInterrupt) -> Interrupted:
        """A stop by Ctrl-C or SIGTERM: a checkpoint where the state and the files agree (else
        a note why none), the partial file closed with where it stopped."""
        checkpoints, writer, step = self.checkpoints, self.writer, self.step
        t = self.integrator.time(step)
        _count_steps(writer, self.integrator)
        saved_now, note = None, None
        if checkpoints is not None and self.consistent:
            try:
                saved_now = checkpoints.save(self.integrator, writer, step, self.last_frame)
            except RunError as failure:
                note = str(failure)
        elif checkpoints is not None:
            note = "stopped inside a block: no checkpoint at the interruption"
        status = f"interrupted at t = {t:g} s (step {step} of {self.compiled.total_steps})"
        partial = _abandon(writer, status) or writer.partial
        signum = self.interrupts.signum or getattr(exc, "signum", None)
        return Interrupted(partial, t, saved_now or (checkpoints and checkpoints.saved), signum, note)

    def finish(self) -> RunResult:
        """Store the metrics, move the file into place, drop the checkpoint, say what ran."""
        from .checkpoint import write_failure

        writer, checkpoints, saved = self.writer, self.checkpoints, self.saved
        _count_steps(writer, self.integrator)
        try:
            metrics = _store_metrics(writer, self.loaded.scenario.metrics)
            final = writer.finish()
        except (OSError, RuntimeError) as exc:
            raise RunError(
                write_failure(exc, writer.partial),
                partial=writer.partial if writer.partial.exists() else None,
                checkpoint=self._last_checkpoint,
            ) from None
        if checkpoints is not None:
            checkpoints.discard()
        elif saved is not None:  # resumed with checkpoints off: the one it came from is done with
            self.checkpoint.path.unlink(missing_ok=True)
        accepted, rejected = self.integrator.counts()
        return RunResult(
            final,
            writer.frames,
            self.step,
            wallclock.perf_counter() - self.started,
            self.compiled,
            accepted,
            rejected,
            resumed_from=None if saved is None else (saved.time, saved.step),
            checkpoint_seconds=tuple(checkpoints.write_seconds) if checkpoints is not None else (),
            metrics=metrics,
        )


def _threads_warning(compiled: CompiledScene) -> str | None:
    """The notice that a parallel run is too small to gain from its threads (None: it is not)."""
    threads = compiled.scene.buffer_x.shape[0]
    if threads > 1 and compiled.n_points < PARALLEL_FROM_POINTS:
        return (
            f"solver.threads = {threads} on {compiled.n_points} points: the parallel engine pays off from "
            f"about {PARALLEL_FROM_POINTS:,} points (each parallel region costs tens of microseconds); "
            "one thread is likely faster here"
        )
    return None


def _store_metrics(writer, metrics) -> dict[str, float | None]:
    """The scenario's metrics, computed from every frame in the file (those before a resume
    too) and stored in it (NetcdfWriter.write_metrics says how)."""
    if not metrics:
        return {}
    from .measure import compute_in, describe, units

    values = compute_in(metrics, writer.ds)
    writer.write_metrics(values, {m.name: {"long_name": describe(m), "units": units(m)} for m in metrics})
    return values


def _count_steps(writer, integrator: _Integrator):
    accepted, rejected = integrator.counts()
    if accepted is not None:
        writer.ds.setncatts({"solver_accepted_steps": np.int64(accepted), "solver_rejected_steps": np.int64(rejected)})


class SignalInterrupt(KeyboardInterrupt):
    """KeyboardInterrupt raised by a signal handler; `signum` says which signal."""

    def __init__(self, signum: int):
        self.signum = signum
        super().__init__(signum)


def raise_interrupt(signum, frame):
    """A signal handler that stops a run as Ctrl-C does (the CLI installs it for SIGTERM)."""
    raise SignalInterrupt(signum)


class _DeferredInterrupts:
    """While the block loop runs, Ctrl-C (and SIGTERM, when its handler is `raise_interrupt`)
    only take note, and the loop stops at the next block boundary (a fraction of a second
    later), where the state, the file and a checkpoint agree: a stop landing between the
    engine's call and the bookkeeping of its steps would lose them. A second signal stops
    at once. Only in the main thread (the only one that receives signals); other handlers
    (a sweep worker's, say) are left alone."""

    def __init__(self):
        self.signum: int | None = None
        self._previous: dict = {}

    def start(self):
        import signal
        import threading

        if threading.current_thread() is not threading.main_thread():
            return
        for signum in (signal.SIGINT, signal.SIGTERM):
            if signal.getsignal(signum) in (signal.default_int_handler, raise_interrupt):
                self._previous[signum] = signal.signal(signum, self._note)

    def _note(self, signum, frame):
        if self.signum is not None:
            raise SignalInterrupt(signum)
        self.signum = signum

    def check(self):
        if self.signum is not None:
            raise KeyboardInterrupt

    def stop(self):
        import signal

        for signum, handler in self._previous.items():
            signal.signal(signum, handler)
        self._previous = {}


def _abandon(writer, status: str) -> Path | None:
    """Close the partial file with its status; a failure to (a full disk) is not reported
    over the error that stopped the run."""
    try:
        return writer.abandon(status)
    except (OSError, RuntimeError):
        return writer.partial if writer.partial.exists() else None


def _write_error(exc: BaseException) -> bool:
    """An error of the file system or of netCDF/HDF5 (which reports a full disk as
    RuntimeError('NetCDF: HDF error')), not of the engine."""
    return isinstance(exc, OSError) or "NetCDF" in str(exc) or "HDF" in str(exc)


def _storage_notice(path: Path, compiled: CompiledScene, variables, precision: str, checkpoint, notice):
    """Warn before the run when the output (uncompressed) and a checkpoint may not fit on their disks."""
    import shutil

    if notice is None:
        return
    n, nr = compiled.n_points, len(compiled.rotational_ids)
    needed = compiled.n_frames * frame_bytes(scene_sizes(compiled), variables, precision)
    wanted = {path.parent.resolve(): needed}
    if checkpoint is not None and checkpoint.enabled:  # the new one is written beside the old one
        state = 4 * n + 8
        stages = METHODS[compiled.method].stages
        folder = checkpoint.path.parent.resolve()
        wanted[folder] = wanted.get(folder, 0) + 2 * 8 * (state * (1 + stages) + 2 * nr)
    for folder, bytes_needed in wanted.items():
        try:
            free = shutil.disk_usage(folder).free
        except OSError:
            continue
        if bytes_needed > free:
            notice(
                f"the output and checkpoints need up to {bytes_needed / 1e6:,.1f} MB in {folder}, which has "
                f"{free / 1e6:,.1f} MB free: the run will stop when the disk is full (resume it with --resume "
                f"once there is space)"
            )


def _failure(integrator: _Integrator, predicted, status: int, step: int, element: int) -> RunError:
    """The RunError of a failed kernel status: its message and advice from status.STATUSES,
    filled in with the facts of this run."""
    return RunError(STATUSES[status].text(FailureFacts(integrator, predicted, step, element)))


class FailureFacts:
    """The facts of a failed block that the templates of status.STATUSES name (status.py
    lists them), each computed only when a template asks for it: the largest force costs
    a force evaluation, and the collapsed spring's facts exist only for DEGENERATE_SPRING.
    `step` is the step reached, `element` the index the kernel returned (-1: none)."""

    def __init__(self, integrator: _Integrator, predicted, step: int, element: int):
        self._integrator, self._predicted, self._step, self._element = integrator, predicted, step, element
        self._compiled = integrator.compiled

    def __getitem__(self, name: str):
        if not isinstance(getattr(type(self), name, None), property):
            raise KeyError(name)
        return getattr(self, name)

    @property
    def where(self) -> str:
        t = self._integrator.time(self._step)
        accepted, rejected = self._integrator.counts()
        if accepted is None:
            return WHERE.format(time=t, step=self._step)
        return WHERE_ADAPTIVE.format(time=t, accepted=accepted, rejected=rejected)

    @property
    def largest_force(self) -> str:
        """The largest spring force at the integrator's current state, or '' (no spring, none finite)."""
        from .engine.rhs import measure

        integrator = self._integrator
        sc = self._compiled.scene
        if sc.spring_i.size == 0:
            return self.deepest_contact
        frames = Frames(self._compiled, ("spring_force",), 1).record
        force = frames.spring_force[0]
        with np.errstate(all="ignore"):
            measure(sc, 0.0, integrator.state, integrator.committed, *integrator.work[:3], frames, 0)
            magnitude = np.where(np.isfinite(force), np.abs(force), -1.0)
        s = int(np.argmax(magnitude))
        if magnitude[s] < 0:
            return self.deepest_contact
        return LARGEST_FORCE.format(spring=self._compiled.spring_ids[s], force=force[s]) + self.deepest_contact

    @property
    def deepest_contact(self) -> str:
        """The listed pair of discs that overlaps most at the integrator's state, or ''."""
        from .engine.contact import N_PAIRS

        sc, n, state = self._compiled.scene, self._compiled.n_points, self._integrator.state
        if sc.contact_radius.size == 0:
            return ""
        i, j = sc.contact_pairs[: sc.contact_counts[N_PAIRS]].T
        with np.errstate(all="ignore"):
            overlap = (
                sc.contact_radius[i] + sc.contact_radius[j] - np.hypot(state[j] - state[i], state[n + j] - state[n + i])
            )
            overlap = np.where(np.isfinite(overlap), overlap, -np.inf)
        if overlap.size == 0 or not overlap.max() > 0:
            return ""
        q = int(np.argmax(overlap))
        ids = self._compiled.point_ids
        return (
            f"; the deepest contact is of points '{ids[i[q]]}' and '{ids[j[q]]}' ({overlap[q]:.3g} m of overlap, "
            f"radii {sc.contact_radius[i[q]]:.3g} and {sc.contact_radius[j[q]]:.3g} m)"
        )

    @property
    def step_advice(self) -> str:
        c = self._compiled
        return step_advice(c.method, c.step, self._predicted, c.rtol, c.atol)

    @property
    def spring(self) -> str:
        return self._compiled.spring_ids[self._element]

    @property
    def rest_length(self) -> float:
        return float(self._compiled.scene.spring_rest[self._element])

    @property
    def length(self) -> float:
        """The spring's length at the start of the failed step."""
        sc, n, state = self._compiled.scene, self._compiled.n_points, self._integrator.state
        i, j = int(sc.spring_i[self._element]), int(sc.spring_j[self._element])
        return math.hypot(state[j] - state[i], state[n + j] - state[n + i])

    @property
    def limit(self) -> float:
        return math.sqrt(self._compiled.scene.degenerate_length2)

    @property
    def fraction(self) -> float:
        from .engine.codes import DEGENERATE_FRACTION

        return DEGENERATE_FRACTION

    @property
    def kinetic(self) -> float:
        from .engine.guard import G_KINETIC

        return float(self._integrator.guard[G_KINETIC])

    @property
    def factor(self) -> float:
        from .engine.guard import G_FACTOR

        return float(self._integrator.guard[G_FACTOR])

    @property
    def energy_limit(self) -> float:
        from .engine.guard import G_LIMIT

        return float(self._integrator.guard[G_LIMIT])

    @property
    def rtol(self) -> float:
        return self._compiled.rtol

    @property
    def atol(self) -> float:
        return self._compiled.atol

    @property
    def step_floor(self) -> float:
        return self._compiled.step * 1e-12


def simulate(loaded: LoadedScenario, progress: bool | Callable[[float, int], None] = False):
    """Run in a temporary folder and return the time history as an in-memory xarray.Dataset
    (time in plain seconds, as `open_result` gives it). `progress=True` shows a progress bar
    (in a terminal or a Jupyter notebook); a function is called as `progress(t, step)`."""
    import tempfile
    from contextlib import nullcontext

    import xarray as xr

    from .progress import run_progress

    bar = run_progress(loaded.scenario.solver.end_time) if progress is True else nullcontext(progress or None)
    with tempfile.TemporaryDirectory(prefix="fydik-") as folder, bar as update:
        result = run(loaded, Path(folder) / "result.nc", progress=update)
        return xr.load_dataset(result.path, decode_times=False)
