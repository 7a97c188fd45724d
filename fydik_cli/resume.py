"""Resuming a run (`fydik run --resume`): which checkpoint to continue, and the partial
output reopened after it, verified against what the checkpoint vouches for.

Beside checkpoint.py, which writes and reads the checkpoint file; the runner calls
`checkpoint_to_resume` before it compiles and `continue_from` once its integrator exists
(the integrator is taken as it comes: `restore(arrays)` puts a snapshot back). A fresh
run discards an earlier run's checkpoint (`discard_stale`). Every refusal is a
CheckpointError that says what to do (docs/checkpoints.md).
"""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path

from .checkpoint import changes, peek, read
from .errors import CheckpointError
from .output import NetcdfWriter, PartialMismatch, partial_path, verify_partial

AGAIN = "run without --resume to start over"


def checkpoint_to_resume(loaded, path: Path, settings, force: bool, notice=None):
    """The checkpoint to resume from, checked against this run; CheckpointError saying why not."""
    partial = partial_path(path)
    if not settings.path.exists():
        if path.exists() and not partial.exists():
            raise CheckpointError(f"nothing to resume: the run is complete ({path}); {AGAIN}")
        held = (
            f" (the partial output {partial} has frames, but they cannot be continued without one)"
            if partial.exists()
            else ""
        )
        raise CheckpointError(f"no checkpoint at {settings.path}: nothing to resume{held}; {AGAIN}")
    saved = read(settings.path)
    changed = changes(saved, loaded)
    if changed and not force:
        raise CheckpointError(
            f"the scenario changed since the checkpoint {settings.path} was written: "
            f"{'; '.join(changed)}. Resuming would not give the run that was started: {AGAIN}, "
            f"or add --force to continue the saved state under the changed scenario"
        )
    if changed and notice is not None:
        notice(f"--force: resuming under changes since the checkpoint: {'; '.join(changed)}")
    if not partial.exists():
        if path.exists():
            raise CheckpointError(f"nothing to resume: the run is complete ({path}); {AGAIN}")
        raise CheckpointError(
            f"the partial output {partial} is missing: the checkpoint alone cannot rebuild the "
            f"{saved.counters.get('frames', 0)} frames before t = {saved.time:g} s; {AGAIN}"
        )
    return saved


def continue_from(integrator, saved, path: Path, compiled, variables, attributes: dict, output, notice=None):
    """Restore the checkpoint into the integrator and reopen the partial file after it,
    once what the checkpoint vouches for is verified (output.verify_partial); a partial
    file that cannot be continued in place (damaged after the checkpoint) is rebuilt from
    its verified frames (`output`: the scenario's output settings, for the new file).
    CheckpointError, saying what to do, when neither can be done."""
    partial = partial_path(path)
    frames = saved.counters.get("frames", 0)
    if saved.step > compiled.total_steps:
        raise CheckpointError(
            f"the checkpoint is at step {saved.step}, beyond the end of this run "
            f"({compiled.total_steps} steps); {AGAIN}"
        )
    try:
        integrator.restore(saved.arrays)
    except ValueError as exc:
        raise CheckpointError(
            f"the checkpoint does not fit this scenario ({exc}): its structure or method "
            f"changed, which even --force cannot continue; {AGAIN}"
        ) from None
    if in_use(partial):  # written by another program (fydik runs are kept out by the claim); asked before
        # this process opens it: a failed open can leave HDF5's own lock behind
        raise CheckpointError(
            f"the partial output {partial} is in use by another process: stop it or let it finish, then --resume"
        ) from None
    try:
        verified = verify_partial(partial, compiled, saved.counters, saved.checksums, saved.last_frame_time)
    except PartialMismatch as exc:
        raise CheckpointError(
            f"the partial output {partial} does not hold what the checkpoint vouches for ({exc}); {AGAIN}"
        ) from None
    except Exception as exc:  # noqa: BLE001 - netCDF's errors on a damaged file are of many types
        raise CheckpointError(
            f"the partial output {partial} is unreadable ({type(exc).__name__}: {exc}): a run killed while writing "
            f"can leave it so, and its {frames} frames up to the checkpoint (t = {saved.time:g} s) cannot be "
            f"rebuilt from the checkpoint. If `h5clear -s {partial}` (HDF5 tools) makes it readable, --resume "
            f"again; else {AGAIN}"
        ) from None
    attributes = dict(attributes)
    now = attributes.pop("history", "")
    stamp = datetime.now(UTC).isoformat(timespec="seconds")
    resumed = now.split(" ", 1)[1] if " " in now else "fydik run"
    line = f"{stamp} {resumed} --resume (from t = {saved.time:g} s, step {saved.step})"
    writer = None
    try:
        writer = NetcdfWriter.reopen(path, compiled, variables, attributes, saved.counters, verified)
        writer.add_history(line)
        return writer
    except ValueError as exc:
        _close_quietly(writer)
        raise CheckpointError(
            f"the partial output {partial} does not belong to the checkpoint ({exc}); {AGAIN}"
        ) from None
    except Exception as exc:  # noqa: BLE001 - readable, verified, but not writable in place: rebuilt
        _close_quietly(writer)
        damage = f"{type(exc).__name__}: {exc}"
    try:
        copied = NetcdfWriter.rebuild(
            path, compiled, variables, attributes, saved.counters, output.precision, output.compression
        )
        wrong = sorted(name for name, value in copied.sums.items() if verified.sums.get(name, value) != value)
        if wrong:  # read differently from the verification: the failed attempt to append changed them
            raise ValueError(f"{', '.join(wrong)} read back differently")
        writer = NetcdfWriter.reopen(path, compiled, variables, attributes, saved.counters, copied)
        writer.add_history(line)
    except Exception as exc:  # noqa: BLE001 - reported with what can be done
        _close_quietly(writer)
        raise CheckpointError(
            f"the partial output {partial} cannot be continued ({damage}) nor written again from "
            f"its {frames} verified frames ({type(exc).__name__}: {exc}); {AGAIN}"
        ) from None
    if notice is not None:
        notice(
            f"the partial output {partial} was damaged after the checkpoint ({damage}): written again from its "
            f"{frames} frames up to the checkpoint, verified against the checkpoint's checksums"
        )
    return writer


def _close_quietly(writer):
    if writer is not None:
        try:
            writer.ds.close()
        except Exception:  # noqa: BLE001 - a damaged file: its error is the one reported
            pass


def in_use(path: Path) -> bool:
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


def discard_stale(path: Path, notice):
    """A fresh run replaces the partial file, so an earlier run's checkpoint is of no use."""
    if not path.exists():
        return
    found = peek(path)
    if found is not None and notice is not None:
        step, t, total = found
        notice(
            f"discarding the checkpoint {path} of an earlier run (at t = {t:g} s, step {step} of {total}); "
            "--resume would have continued it"
        )
    elif notice is not None:
        notice(f"discarding the unreadable checkpoint {path} of an earlier run")
    try:
        path.unlink()
    except OSError:
        pass
