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
from pathlib import Path

import numpy as np

from .compile import CompiledScene, compile_scene
from .engine.codes import ENERGIES, EVENTS_FULL
from .errors import RunError
from .scenario import LoadedScenario
from .scenario.models import VARIABLES
from .solvers import METHODS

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
    path: Path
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


class Frames:
    """A reusable buffer of frames for the kernel to fill (zero-width for unrequested variables)."""

    def __init__(self, compiled: CompiledScene, variables: list[str], capacity: int):
        n, ns, nr = compiled.n_points, len(compiled.spring_ids), len(compiled.rotational_ids)
        want = set(variables)
        self.time = np.zeros(capacity)
        self.state = np.zeros((capacity, 4 * n if want & {"position", "velocity"} else 0))
        self.spring_force = np.zeros((capacity, ns if "spring_force" in want else 0))
        self.spring_elongation = np.zeros((capacity, ns if "spring_elongation" in want else 0))
        self.moment = np.zeros((capacity, nr if "moment" in want else 0))
        self.rotation = np.zeros((capacity, nr if "rotation" in want else 0))
        history = "damage" in want and compiled.features.get("history_laws", False)
        self.history = np.zeros((capacity, 2 * (ns + nr) if history else 0))
        self.energy = np.zeros((capacity, len(ENERGIES) if "energy" in want else 0))

    def arrays(self):
        return (self.time, self.state, self.spring_force, self.spring_elongation, self.moment,
                self.rotation, self.history, self.energy)

    def head(self, count: int):
        return [a[:count] for a in self.arrays()]

    @staticmethod
    def bytes_per_frame(compiled: CompiledScene) -> int:
        return frame_bytes(compiled.n_points, len(compiled.spring_ids), len(compiled.rotational_ids))


def frame_bytes(points: int, springs: int, rotational_springs: int) -> int:
    """Bytes of one frame in float64 (state, forces, elongations, moments, rotations, energies)."""
    return 8 * (4 * points + 4 * springs + 4 * rotational_springs + 7)


class _Integrator:
    """One method's compiled loop behind one call: `advance(first_step, n_steps, frames)`
    returns (status, steps taken, frames recorded, element), as engine/stepper.advance."""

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
        self.kind = self.method.kind
        sc = compiled.scene
        self.state = imposed_initial_state(compiled)  # prescriptions imposed
        self.committed = compiled.initial_angles.copy()
        self.work, self.stages = allocate_work(self.state.size, compiled.n_points, self.committed.size,
                                               self.method.stages)
        energy = np.zeros(len(ENERGIES))
        empty = np.zeros(0)
        measure(sc, self.state, self.committed, self.work[0].copy(), empty, empty, empty, empty, empty, energy)
        interval = max(1, CHECK_EVALUATIONS // self.method.evaluations_per_step)
        self.guard = new_guard(energy[0] + energy[1], GROWTH_FACTOR,
                               GROWTH_FLOOR * elastic_scale(compiled) + 1e-300, interval)
        if self.kind == "adaptive":
            from .engine.adaptive import C_STEP, N_CONTROL

            self.control = np.zeros(N_CONTROL)
            self.control[C_STEP] = compiled.step
            n = compiled.n_points
            self.error_weight = np.ones(4 * n)
            for i, axis, velocity in zip(sc.presc_point, sc.presc_axis, sc.presc_velocity):
                self.error_weight[(2 + axis) * n + i] = 0.0
                if not velocity:
                    self.error_weight[axis * n + i] = 0.0

    def advance(self, first_step: int, n_steps: int, frames: Frames):
        c, m = self.compiled, self.method
        common = (first_step, n_steps, c.step, c.end_time, c.total_steps, c.every, *frames.arrays())
        if self.kind == "explicit":
            if c.scene.buffer_x.shape[0] > 1:  # compiled for threads: the parallel engine
                from .engine.parallel import guarded_advance_parallel as loop
            else:
                from .engine.guard import guarded_advance as loop

            return loop(c.scene, m.a, m.b, m.c, self.state, self.committed, self.work, self.stages, self.guard,
                        *common)
        if self.kind == "verlet":
            from .engine.verlet import verlet_advance

            return verlet_advance(c.scene, self.state, self.committed, self.work, self.stages, self.guard, *common)
        from .engine.adaptive import adaptive_advance

        return adaptive_advance(c.scene, m.a, m.b, m.error_weights, m.c, self.state, self.committed, self.work,
                                self.stages, self.control, self.guard, self.error_weight, first_step, n_steps,
                                c.step, c.end_time, c.total_steps, c.every, c.rtol, c.atol, *frames.arrays())

    def drain_events(self, writer) -> None:
        """Move the events the kernels recorded to the file (the buffer is emptied)."""
        sc = self.compiled.scene
        count = int(sc.hist_counts[2])
        if count == 0:
            return
        events = sc.events[:min(count, sc.events.shape[0])]
        writer.append_events(events[:, 0], events[:, 1].astype(np.int8), events[:, 2].astype(np.int8),
                             events[:, 3].astype(np.int32), dropped=count - len(events))
        sc.hist_counts[2] = 0

    def settle(self, step: int) -> None:
        """Commit the history of the final state (its events: what broke in the last step)."""
        if self.compiled.features.get("history_laws"):
            from .engine.stepper import settle

            settle(self.compiled.scene, self.time(step), self.state, self.stages[-1].copy(), self.committed, self.work)

    def time(self, step: int) -> float:
        """Simulated time reached after `step` nominal steps (dopri5: where it stopped)."""
        if self.kind == "adaptive":
            from .engine.adaptive import C_TIME

            return float(self.control[C_TIME])
        return min(step * self.compiled.step, self.compiled.end_time)

    def counts(self) -> tuple[int | None, int | None]:
        if self.kind != "adaptive":
            return None, None
        from .engine.adaptive import C_ACCEPTED, C_REJECTED

        return int(self.control[C_ACCEPTED]), int(self.control[C_REJECTED])

    def _mutable(self) -> dict[str, np.ndarray]:
        from .engine.scene import STATE_FIELDS

        arrays = {"state": self.state, "committed": self.committed, "guard": self.guard}
        if self.kind != "explicit":  # verlet's a_n (and powers) and dopri5's FSAL stage carry
            arrays["stages"] = self.stages[0]  # over; every other stage is recomputed before use
        if self.kind == "adaptive":
            arrays["control"] = self.control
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
            raise ValueError("it holds " + "; ".join(
                ([f"no {', '.join(missing)}"] if missing else []) + ([f"unknown {', '.join(extra)}"] if extra else [])))
        for name, target in live.items():
            values = np.asarray(arrays[name])
            if values.shape != target.shape or values.dtype != target.dtype:
                raise ValueError(f"its {name} is {values.dtype}{list(values.shape)}, this run's "
                                 f"{target.dtype}{list(target.shape)}")
        for name, target in live.items():
            target[...] = arrays[name]

    def block(self, step: int, wanted: int, capacity: int) -> int:
        """Steps for the next call: fits the frame buffer; dopri5 blocks end on frame times
        (so that where the runner splits the run never changes the steps taken)."""
        c = self.compiled
        limit = (step // c.every + capacity - 1) * c.every - step
        n_steps = int(min(wanted, limit, c.total_steps - step))
        if self.kind == "adaptive" and step + n_steps < c.total_steps:
            n_steps = max(c.every, n_steps - (step + n_steps) % c.every)
            n_steps = min(n_steps, c.total_steps - step)
        return n_steps


def run(loaded: LoadedScenario, output: str | Path | None = None,
        progress: Callable[[float, int], None] | None = None,
        notice: Callable[[str], None] | None = None, checkpoint=None, resume: bool = False,
        force: bool = False) -> RunResult:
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
    from .checkpoint import remove_temporaries, settings as checkpoint_settings
    from .output import output_path, partial_path, rebuild_path
    from .runfiles import check, claim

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
    from .checkpoint import CheckpointError, Checkpointer, write_failure
    from .digest import Digest
    from .engine.rhs import measure
    from .cost import long_run_warning
    from .output import NetcdfWriter, provenance
    from .stability import estimate, step_warning

    out = loaded.scenario.output
    saved = _resumable(loaded, path, checkpoint, force, notice) if resume else None
    compiled = compile_scene(loaded)
    variables = list(out.variables or VARIABLES)
    predicted = estimate(compiled)
    for warning in (step_warning(compiled, predicted), long_run_warning(compiled)):
        if warning is not None and notice is not None:
            notice(warning)
    threads = compiled.scene.buffer_x.shape[0]
    if threads > 1 and notice is not None and compiled.n_points < PARALLEL_FROM_POINTS:
        notice(f"solver.threads = {threads} on {compiled.n_points} points: the parallel engine pays off from "
               f"about {PARALLEL_FROM_POINTS:,} points (each parallel region costs tens of microseconds); "
               "one thread is likely faster here")
    integrator = _Integrator(compiled)
    sc = compiled.scene
    state, committed = integrator.state, integrator.committed
    capacity = int(max(2, min(4096, FRAME_BUFFER_BYTES // Frames.bytes_per_frame(compiled))))
    frames = Frames(compiled, variables, capacity)

    # compile (or load from numba's cache) before the clock starts: a zero-step call
    integrator.advance(0, 0, frames)
    attributes = provenance(loaded, compiled)
    if math.isfinite(predicted.step):
        attributes["solver_stable_step_estimate"] = predicted.step
    if saved is None:
        if checkpoint is not None:
            _discard_stale(checkpoint.path, notice)
        _storage_notice(path, compiled, variables, out.precision, checkpoint, notice)
        writer = NetcdfWriter(path, compiled, variables, attributes, out.precision, out.compression)
    else:
        writer = _continue(integrator, saved, path, compiled, variables, attributes, out, notice)
    started = wallclock.perf_counter()
    step = 0 if saved is None else saved.step
    last_frame = 0.0 if saved is None else saved.last_frame_time
    checkpoints = (Checkpointer(checkpoint, loaded, compiled, path, step, started)
                   if checkpoint is not None and checkpoint.enabled else None)
    if checkpoints is None:
        writer.digest = None  # nothing will vouch for the file: no checksums to keep
    elif saved is None:
        writer.digest = Digest()
    consistent = saved is not None  # the state and the files agree: true between blocks
    interrupts = _DeferredInterrupts()
    try:
        interrupts.start()
        if saved is None:
            # frame 0: the initial state with its prescriptions imposed
            frames.time[0] = 0.0  # as engine.stepper.record, through `measure` (compiled already)
            frames.state[0] = state[:frames.state.shape[1]]
            measure(sc, state, committed, integrator.work[0], *(a[0] for a in frames.arrays()[2:]))
            writer.append(*frames.head(1))
            writer.sync()
            consistent = True
        if progress is not None:
            progress(integrator.time(step), step)
        block = 1
        while step < compiled.total_steps:
            interrupts.check()  # a Ctrl-C or SIGTERM during the last block stops here
            wanted = block if checkpoints is None else min(block, checkpoints.steps_left(step) or block)
            n_steps = integrator.block(step, wanted, capacity)
            consistent = False
            tick = wallclock.perf_counter()
            status, taken, recorded, element = integrator.advance(step, n_steps, frames)
            elapsed = wallclock.perf_counter() - tick
            writer.append(*frames.head(recorded))
            integrator.drain_events(writer)
            writer.sync()  # the block's frames and events together, before a checkpoint counts them
            step += taken
            if status not in (0, EVENTS_FULL):  # EVENTS_FULL: drained, go on
                raise _failure(integrator, predicted, status, step, element)
            if recorded:
                last_frame = float(frames.time[recorded - 1])
            consistent = True  # all of this block is on disk: a checkpoint now is complete
            if checkpoints is not None and step < compiled.total_steps and \
                    checkpoints.due(step, wallclock.perf_counter()):
                checkpoints.save(integrator, writer, step, last_frame)
            if progress is not None:
                progress(integrator.time(step), step)
            block = int(max(1, min(taken * BLOCK_SECONDS / max(elapsed, 1e-6), 2 * taken + 1, 1 << 30)))
        consistent = False  # the end of the run: nothing left to resume
        from .engine.codes import ENERGY_GROWTH
        from .engine.guard import energy_exceeded

        if energy_exceeded(sc, state, integrator.guard):  # the last steps since the last check
            raise _failure(integrator, predicted, ENERGY_GROWTH, step, -1)
        integrator.settle(step)
        integrator.drain_events(writer)
    except KeyboardInterrupt as exc:
        t = integrator.time(step)
        _count_steps(writer, integrator)
        saved_now, note = None, None
        if checkpoints is not None and consistent:
            try:
                saved_now = checkpoints.save(integrator, writer, step, last_frame)
            except RunError as failure:
                note = str(failure)
        elif checkpoints is not None:
            note = "stopped inside a block: no checkpoint at the interruption"
        partial = _abandon(writer, f"interrupted at t = {t:g} s (step {step} of {compiled.total_steps})") \
            or writer.partial
        raise Interrupted(partial, t, saved_now or (checkpoints and checkpoints.saved),
                          interrupts.signum or getattr(exc, "signum", None), note) from None
    except RunError as exc:
        _count_steps(writer, integrator)
        exc.partial = _abandon(writer, f"failed: {exc}")
        if isinstance(exc, CheckpointError):
            exc.checkpoint = checkpoints.saved if checkpoints is not None else None
        raise
    except (OSError, RuntimeError) as exc:
        if not _write_error(exc):
            _abandon(writer, "failed: internal error")
            raise
        error = RunError(write_failure(exc, writer.partial))
        error.partial = _abandon(writer, f"failed: {error}")
        error.checkpoint = checkpoints.saved if checkpoints is not None else None
        raise error from None
    except BaseException:
        _abandon(writer, "failed: internal error")
        raise
    finally:
        interrupts.stop()
    _count_steps(writer, integrator)
    try:
        metrics = _store_metrics(writer, loaded.scenario.metrics)
        final = writer.finish()
    except (OSError, RuntimeError) as exc:
        error = RunError(write_failure(exc, writer.partial))
        error.partial = writer.partial if writer.partial.exists() else None
        error.checkpoint = checkpoints.saved if checkpoints is not None else None
        raise error from None
    if checkpoints is not None:
        checkpoints.discard()
    elif saved is not None:  # resumed with checkpoints off: the one it came from is done with
        checkpoint.path.unlink(missing_ok=True)
    accepted, rejected = integrator.counts()
    return RunResult(final, writer.frames, step, wallclock.perf_counter() - started, compiled, accepted, rejected,
                     resumed_from=None if saved is None else (saved.time, saved.step),
                     checkpoint_seconds=tuple(checkpoints.write_seconds) if checkpoints is not None else (),
                     metrics=metrics)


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


class Interrupted(Exception):
    """The user stopped the run (Ctrl-C, or SIGTERM through `raise_interrupt`); the partial
    file holds the frames so far, `checkpoint` (if any) the state to resume from, `signum`
    the signal (None when not stopped by one), `note` why no checkpoint was written."""

    def __init__(self, partial: Path, time: float, checkpoint: Path | None = None, signum: int | None = None,
                 note: str | None = None):
        self.partial, self.time, self.checkpoint, self.signum, self.note = partial, time, checkpoint, signum, note
        super().__init__(f"interrupted at t = {time:g} s; frames so far are in {partial}")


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


def _resumable(loaded: LoadedScenario, path: Path, settings, force: bool, notice):
    """The checkpoint to resume from, checked against this run; CheckpointError saying why not."""
    from .checkpoint import CheckpointError, changes, read
    from .output import partial_path

    partial = partial_path(path)
    again = "run without --resume to start over"
    if not settings.path.exists():
        if path.exists() and not partial.exists():
            raise CheckpointError(f"nothing to resume: the run is complete ({path}); {again}")
        held = f" (the partial output {partial} has frames, but they cannot be continued without one)" \
            if partial.exists() else ""
        raise CheckpointError(f"no checkpoint at {settings.path}: nothing to resume{held}; {again}")
    saved = read(settings.path)
    changed = changes(saved, loaded)
    if changed and not force:
        raise CheckpointError(f"the scenario changed since the checkpoint {settings.path} was written: "
                              f"{'; '.join(changed)}. Resuming would not give the run that was started: {again}, "
                              f"or add --force to continue the saved state under the changed scenario")
    if changed and notice is not None:
        notice(f"--force: resuming under changes since the checkpoint: {'; '.join(changed)}")
    if not partial.exists():
        if path.exists():
            raise CheckpointError(f"nothing to resume: the run is complete ({path}); {again}")
        raise CheckpointError(f"the partial output {partial} is missing: the checkpoint alone cannot rebuild the "
                              f"{saved.counters.get('frames', 0)} frames before t = {saved.time:g} s; {again}")
    return saved


def _continue(integrator: _Integrator, saved, path: Path, compiled: CompiledScene, variables, attributes: dict,
              output, notice=None):
    """Restore the checkpoint into the integrator and reopen the partial file after it,
    once what the checkpoint vouches for is verified (output.verify_partial); a partial
    file that cannot be continued in place (damaged after the checkpoint) is rebuilt from
    its verified frames (`output`: the scenario's output settings, for the new file).
    CheckpointError, saying what to do, when neither can be done."""
    from datetime import datetime, timezone

    from .checkpoint import CheckpointError
    from .output import NetcdfWriter, PartialMismatch, partial_path, verify_partial

    partial = partial_path(path)
    again = "run without --resume to start over"
    frames = saved.counters.get("frames", 0)
    if saved.step > compiled.total_steps:
        raise CheckpointError(f"the checkpoint is at step {saved.step}, beyond the end of this run "
                              f"({compiled.total_steps} steps); {again}")
    try:
        integrator.restore(saved.arrays)
    except ValueError as exc:
        raise CheckpointError(f"the checkpoint does not fit this scenario ({exc}): its structure or method "
                              f"changed, which even --force cannot continue; {again}") from None
    if _in_use(partial):  # written by another program (fydik runs are kept out by the claim); asked before
        # this process opens it: a failed open can leave HDF5's own lock behind
        raise CheckpointError(f"the partial output {partial} is in use by another process: stop it or let it "
                              "finish, then --resume") from None
    try:
        verified = verify_partial(partial, compiled, saved.counters, saved.checksums, saved.last_frame_time)
    except PartialMismatch as exc:
        raise CheckpointError(f"the partial output {partial} does not hold what the checkpoint vouches for "
                              f"({exc}); {again}") from None
    except Exception as exc:  # noqa: BLE001 - netCDF's errors on a damaged file are of many types
        raise CheckpointError(
            f"the partial output {partial} is unreadable ({type(exc).__name__}: {exc}): a run killed while writing "
            f"can leave it so, and its {frames} frames up to the checkpoint (t = {saved.time:g} s) cannot be "
            f"rebuilt from the checkpoint. If `h5clear -s {partial}` (HDF5 tools) makes it readable, --resume "
            f"again; else {again}") from None
    attributes = dict(attributes)
    now = attributes.pop("history", "")
    stamp = datetime.now(timezone.utc).isoformat(timespec="seconds")
    resumed = now.split(" ", 1)[1] if " " in now else "fydik run"
    line = f"{stamp} {resumed} --resume (from t = {saved.time:g} s, step {saved.step})"
    writer = None
    try:
        writer = NetcdfWriter.reopen(path, compiled, variables, attributes, saved.counters, verified)
        writer.add_history(line)
        return writer
    except ValueError as exc:
        _close_quietly(writer)
        raise CheckpointError(f"the partial output {partial} does not belong to the checkpoint ({exc}); "
                              f"{again}") from None
    except Exception as exc:  # noqa: BLE001 - readable, verified, but not writable in place: rebuilt
        _close_quietly(writer)
        damage = f"{type(exc).__name__}: {exc}"
    try:
        copied = NetcdfWriter.rebuild(path, compiled, variables, attributes, saved.counters, output.precision,
                                      output.compression)
        wrong = sorted(name for name, value in copied.sums.items() if verified.sums.get(name, value) != value)
        if wrong:  # read differently from the verification: the failed attempt to append changed them
            raise ValueError(f"{', '.join(wrong)} read back differently")
        writer = NetcdfWriter.reopen(path, compiled, variables, attributes, saved.counters, copied)
        writer.add_history(line)
    except Exception as exc:  # noqa: BLE001 - reported with what can be done
        _close_quietly(writer)
        raise CheckpointError(f"the partial output {partial} cannot be continued ({damage}) nor written again from "
                              f"its {frames} verified frames ({type(exc).__name__}: {exc}); {again}") from None
    if notice is not None:
        notice(f"the partial output {partial} was damaged after the checkpoint ({damage}): written again from its "
               f"{frames} frames up to the checkpoint, verified against the checkpoint's checksums")
    return writer


def _close_quietly(writer):
    if writer is not None:
        try:
            writer.ds.close()
        except Exception:  # noqa: BLE001 - a damaged file: its error is the one reported
            pass


def _in_use(path: Path) -> bool:
    """Another process holds the file locked (HDF5 locks the files it writes, with flock)."""
    try:
        import fcntl
    except ImportError:
        return False
    try:
        with open(path, "rb") as handle:
            try:
                fcntl.flock(handle.fileno(), fcntl.LOCK_SH | fcntl.LOCK_NB)
            except BlockingIOError:
                return True
            fcntl.flock(handle.fileno(), fcntl.LOCK_UN)
    except OSError:
        return False
    return False


def _discard_stale(path: Path, notice):
    """A fresh run replaces the partial file, so an earlier run's checkpoint is of no use."""
    from .checkpoint import peek

    if not path.exists():
        return
    found = peek(path)
    if found is not None and notice is not None:
        step, t, total = found
        notice(f"discarding the checkpoint {path} of an earlier run (at t = {t:g} s, step {step} of {total}); "
               "--resume would have continued it")
    elif notice is not None:
        notice(f"discarding the unreadable checkpoint {path} of an earlier run")
    try:
        path.unlink()
    except OSError:
        pass


def _storage_notice(path: Path, compiled: CompiledScene, variables, precision: str, checkpoint, notice):
    """Warn before the run when the output (uncompressed) and a checkpoint may not fit on their disks."""
    import shutil

    if notice is None:
        return
    n, ns, nr = compiled.n_points, len(compiled.spring_ids), len(compiled.rotational_ids)
    width = {"position": 2 * n, "velocity": 2 * n, "spring_force": ns, "spring_elongation": ns, "moment": nr,
             "rotation": nr}
    size = 4 if precision == "float32" else 8
    needed = compiled.n_frames * (sum(width.get(v, 0) for v in variables) * size + 8 * (1 + 5))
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
            notice(f"the output and checkpoints need up to {bytes_needed / 1e6:,.1f} MB in {folder}, which has "
                   f"{free / 1e6:,.1f} MB free: the run will stop when the disk is full (resume it with --resume "
                   f"once there is space)")


def _failure(integrator: _Integrator, predicted, status: int, step: int, element: int) -> RunError:
    from .engine.codes import DEGENERATE_SPRING, ENERGY_GROWTH, STEP_TOO_SMALL
    from .engine.guard import G_FACTOR, G_KINETIC, G_LIMIT

    compiled = integrator.compiled
    t = integrator.time(step)
    where = f"t = {t:g} s (step {step})"
    if integrator.kind == "adaptive":
        accepted, rejected = integrator.counts()
        where = f"t = {t:g} s (after {accepted} accepted and {rejected} rejected steps)"
    if status == DEGENERATE_SPRING:
        return RunError(_degenerate(integrator, element, where))
    if status == STEP_TOO_SMALL:
        return RunError(f"dopri5 could not meet rtol = {compiled.rtol:g}, atol = {compiled.atol:g} at {where}: "
                        f"the step fell below {compiled.step * 1e-12:.3g} s; loosen solver.rtol/atol, or look for "
                        "a singular event (points meeting, a law with a jump)")
    largest = _largest_force(integrator)
    if status == ENERGY_GROWTH:
        guard = integrator.guard
        what = (f"the run blew up at {where}: its kinetic energy, {guard[G_KINETIC]:.3g} J, is more than "
                f"{guard[G_FACTOR]:g} times all the energy the initial state, the loads and the supports put "
                f"in (limit {guard[G_LIMIT]:.3g} J)")
    else:
        what = f"the state became non-finite at {where}"
    return RunError(f"{what}{largest}; {_advice(compiled, predicted)}")


def _degenerate(integrator: _Integrator, spring: int, where: str) -> str:
    """The message of DEGENERATE_SPRING: which spring, how short it was, why that stops the run."""
    from .engine.codes import DEGENERATE_FRACTION

    compiled = integrator.compiled
    sc, n = compiled.scene, compiled.n_points
    i, j = int(sc.spring_i[spring]), int(sc.spring_j[spring])
    state = integrator.state
    length = math.hypot(state[j] - state[i], state[n + j] - state[n + i])
    return (f"spring '{compiled.spring_ids[spring]}' collapsed at {where}: in an evaluation of this step it was "
            f"shorter than {math.sqrt(sc.degenerate_length2):.3g} m, {DEGENERATE_FRACTION:g} of the shortest rest "
            f"length in the scene (its own is {sc.spring_rest[spring]:.3g} m; at the start of the step it was "
            f"{length:.3g} m long): its two points nearly coincide and its direction is lost in round-off; the "
            f"structure has collapsed there (a load beyond what it carries, a step far too large, or a point "
            f"driven onto another)")


def _largest_force(integrator: _Integrator) -> str:
    """', the largest force is in spring ...' at the integrator's current state."""
    from .engine.rhs import measure

    sc = integrator.compiled.scene
    if sc.spring_i.size == 0:
        return ""
    force = np.zeros(sc.spring_i.size)
    empty = np.zeros(0)
    with np.errstate(all="ignore"):
        measure(sc, integrator.state, integrator.committed, integrator.work[0], force, empty, empty, empty, empty,
                empty)
        magnitude = np.where(np.isfinite(force), np.abs(force), -1.0)
    s = int(np.argmax(magnitude))
    if magnitude[s] < 0:
        return ""
    return f"; the largest force is in spring '{integrator.compiled.spring_ids[s]}' ({force[s]:.3g} N)"


def _advice(compiled: CompiledScene, predicted) -> str:
    from .stability import BEYOND_FLOATS

    method, h = compiled.method, compiled.step
    if predicted.adaptive:
        return (f"dopri5 keeps its error within rtol/atol only for accepted steps: tighten solver.rtol "
                f"(now {compiled.rtol:g}) and solver.atol (now {compiled.atol:g}), or lower solver.step")
    if predicted.beyond_floats:
        return f"no step is stable: {BEYOND_FLOATS}; check the masses, stiffnesses and damping"
    if predicted.never:
        return (f"{method} is never stable for an undamped oscillation (its energy grows at every step): "
                "use solver.method=rk4 or verlet, or damp every point")
    if h > predicted.step:
        return (f"the step h = {h:g} is above the stable step of {method} estimated at {predicted.step_text()} s "
                f"({predicted.frequency()}): try solver.step={predicted.suggestion():g}")
    return (f"the step h = {h:g} is within the stable step of {method} estimated at the initial state "
            f"({predicted.step_text(at_least=h)} s), so the structure has probably stiffened since (large "
            f"deformation, a stiffening law, growing tension): try a smaller solver.step, e.g. {h / 4:g}")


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
