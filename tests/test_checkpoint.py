"""Checkpoints and restart: a run killed (SIGKILL), interrupted (SIGINT) or terminated
(SIGTERM) at a random point resumes to the same file, bit for bit, as an uninterrupted
run; what cannot resume says why; failures to write keep the partial file and the
checkpoint."""

from __future__ import annotations

import errno
import os
import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import netCDF4
import numpy as np
import pytest
from scenes import chain
from typer.testing import CliRunner

import fydik_cli as fydik
from fydik_cli import checkpoint as ck
from fydik_cli.cli import app
from fydik_cli.output import NetcdfWriter, partial_path
from fydik_cli.runner import Interrupted, _Integrator, run

# A damped, loaded, bent chain: ~1 s of wall time for 20,000 steps with a checkpoint
# every 200 steps (each costs a few ms, most of it fsync).
CHAIN = chain("20")
EVERY = "200"
TRIALS = {
    "SIGKILL": ["rk4", "verlet", "dopri5"],
    "SIGINT": ["rk4", "dopri5", "verlet"],
    "SIGTERM": ["rk4", "verlet", "dopri5"],
}
SEED = int(os.environ.get("FYDIK_KILL_SEED", random.SystemRandom().randrange(1 << 20)))
OUTCOMES: dict[str, list[str]] = {}

cli = CliRunner()


@pytest.fixture(scope="module")
def references(tmp_path_factory):
    """Uninterrupted runs, one per method (in this process; no checkpoints)."""
    folder = tmp_path_factory.mktemp("reference")
    made = {}

    def get(method: str) -> Path:
        if method not in made:
            made[method] = run(fydik.load_text(_text(method)), folder / f"{method}.nc").path
        return made[method]

    return get


def _text(method: str) -> str:
    return CHAIN.replace("method: rk4", f"method: {method}")


def _scenario(folder: Path, method: str = "rk4") -> Path:
    path = folder / "chain.yaml"
    path.write_text(_text(method))
    return path


def _same(resumed: Path, reference: Path, was_resumed: bool = True):
    """Every variable bit for bit (as stored: masked values too), every attribute but the
    time-stamped `history`."""
    with netCDF4.Dataset(resumed) as a, netCDF4.Dataset(reference) as b:
        a.set_auto_mask(False)
        b.set_auto_mask(False)
        assert set(a.variables) == set(b.variables)
        assert {k: len(v) for k, v in a.dimensions.items()} == {k: len(v) for k, v in b.dimensions.items()}
        for name in b.variables:
            x, y = np.asarray(a[name][...]), np.asarray(b[name][...])
            assert x.dtype == y.dtype and x.shape == y.shape, name
            assert np.array_equal(x, y), f"{name} differs"
            assert a[name].ncattrs() == b[name].ncattrs(), name
            for key in b[name].ncattrs():
                assert np.array_equal(a[name].getncattr(key), b[name].getncattr(key)), f"{name}.{key}"
        attributes = set(b.ncattrs()) - {"history"}
        assert set(a.ncattrs()) - {"history"} == attributes
        for key in attributes:
            assert np.array_equal(a.getncattr(key), b.getncattr(key)), key
        assert ("--resume (from t =" in a.getncattr("history")) == was_resumed


def _equal(resumed: Path, reference: Path, was_resumed: bool = True) -> bool:
    try:
        _same(resumed, reference, was_resumed)
    except AssertionError:
        return False
    return True


def _resume(scenario: Path, target: Path, *extra: str):
    return cli.invoke(
        app, ["run", str(scenario), "-o", str(target), "-q", "--checkpoint-every", EVERY, "--resume", *extra]
    )


SIGNAL_AT = """
import os, signal, sys
from fydik_cli import output

when, name, phase = float(os.environ["FYDIK_TEST_AT"]), os.environ["FYDIK_TEST_SIGNAL"], os.environ["FYDIK_TEST_PHASE"]
original, sent = output.NetcdfWriter.append, []

def append(self, frames):  # the block that reaches `when`: signalled before or after it is written
    due = not sent and frames.time.size > 0 and frames.time[-1] >= when
    if due and phase == "before":
        sent.append(os.kill(os.getpid(), getattr(signal, name)))
    original(self, frames)
    if due and phase == "after":
        sent.append(os.kill(os.getpid(), getattr(signal, name)))

output.NetcdfWriter.append = append
from fydik_cli.cli import app
app(sys.argv[1:], prog_name="fydik")
"""


@pytest.mark.parametrize("signame", list(TRIALS))
def test_stop_at_a_random_point_and_resume_bit_for_bit(tmp_path, references, signame):
    """Start `fydik run` in a process, stop it with the signal at a random point after the
    first checkpoint, resume it (--resume), and compare with an uninterrupted run. The point
    is a random simulated time: the process signals itself as it writes the block of frames
    that reaches it (just before or just after writing it), so where it stops does not depend
    on the machine's speed, and it never finishes first."""
    rng = random.Random(f"{SEED}-{signame}")
    outcomes = OUTCOMES.setdefault(signame, [])
    first_checkpoint, end = int(EVERY) * 1.0e-3, 20.0  # the chain: step 1e-3 s, end_time 20 s
    for trial, method in enumerate(TRIALS[signame]):
        folder = tmp_path / f"trial{trial}"
        folder.mkdir()
        scenario, target = _scenario(folder, method), folder / "chain.nc"
        reference = references(method)
        partial, saved = partial_path(target), ck.default_path(target)
        when, phase = rng.uniform(2 * first_checkpoint, 0.95 * end), rng.choice(["before", "after"])
        env = dict(os.environ, FYDIK_TEST_AT=repr(when), FYDIK_TEST_SIGNAL=signame, FYDIK_TEST_PHASE=phase)
        command = ["run", str(scenario), "-o", str(target), "-q", "--checkpoint-every", EVERY]
        process = subprocess.run(
            [sys.executable, "-c", SIGNAL_AT, *command], capture_output=True, text=True, env=env, timeout=300
        )
        err = process.stderr
        where = f"{signame} trial {trial} ({method}, {phase} the block reaching t = {when:.3f} s, seed {SEED})"
        assert not target.exists() and partial.exists() and saved.exists(), where
        if signame == "SIGKILL":
            assert process.returncode == -signal.SIGKILL, where
        else:
            assert process.returncode == 128 + getattr(signal, signame), f"{where}: {err}"
            assert "Traceback" not in err and "interrupted" in err and "--resume" in err, f"{where}: {err}"
            with fydik.open_result(partial) as ds:  # readable, saying where it stopped
                status = ds.attrs["fydik_status"]
                assert status.startswith("interrupted at t ="), where
                assert np.all(np.isfinite(ds.x.values)), where
            step, t, total = ck.peek(saved)  # the checkpoint is the state at the interruption
            assert f"(step {step} of {total})" in status, f"{where}: {status}"
        stopped = ck.peek(saved)
        result = _resume(scenario, target)
        if result.exit_code == 1 and "is unreadable" in result.output:  # killed mid-write: refused, with advice
            assert "run without --resume" in result.output and "Traceback" not in result.output
            outcomes.append(f"{method}: partial unreadable, refused")
            continue
        assert result.exit_code == 0, f"{where}: {result.output}"
        _same(target, reference)
        assert not saved.exists() and not partial.exists()  # a complete run leaves neither
        outcomes.append(f"{method}: resumed from t = {stopped[1]:g} s, identical")
    print(f"\n{signame} (seed {SEED}): " + "; ".join(outcomes))
    assert sum("identical" in o for o in outcomes) >= len(TRIALS[signame]) - 1, outcomes


def test_partial_with_more_frames_than_the_checkpoint(tmp_path, references):
    """Killed after a checkpoint, the partial file holds frames past it: they are rewritten."""
    scenario, target = _scenario(tmp_path), tmp_path / "chain.nc"
    loaded = fydik.load_file(scenario)
    settings = ck.settings(loaded.scenario.output, target, "1000")

    def stop_at(step_limit):
        def progress(t, step):
            if step >= step_limit:
                raise KeyboardInterrupt

        return progress

    with pytest.raises(Interrupted) as first:
        run(loaded, target, progress=stop_at(5000), checkpoint=settings)
    assert first.value.checkpoint == settings.path
    early = tmp_path / "early.nc"
    shutil.copy(settings.path, early)
    with pytest.raises(Interrupted):
        run(loaded, target, progress=stop_at(12000), checkpoint=settings, resume=True)
    with netCDF4.Dataset(partial_path(target)) as ds:
        frames = ds.dimensions["time"].size
    shutil.copy(early, settings.path)  # the partial now has more frames than this checkpoint
    assert frames > ck.read(settings.path).counters["frames"]
    result = run(loaded, target, checkpoint=settings, resume=True)
    assert result.resumed_from[1] == ck.read(early).step
    _same(target, references("rk4"))


def test_snapshot_and_restore(tmp_path):
    from fydik_cli.compile import compile_scene
    from fydik_cli.engine.scene import STATE_FIELDS

    for method in ("rk4", "verlet", "dopri5"):
        compiled = compile_scene(fydik.load_text(CHAIN, [f"solver.method={method}"]))
        integrator = _Integrator(compiled)
        snapshot = integrator.snapshot()
        expected = {"state", "committed", "guard"} | {f"scene.{n}" for n in STATE_FIELDS}
        if method == "rk4":  # every stage is recomputed before it is read: none is saved
            assert set(snapshot) == expected
        else:  # the stage that carries over (verlet's a_n, dopri5's FSAL stage)
            assert set(snapshot) == expected | {"stages"} | ({"control"} if method == "dopri5" else set())
            assert snapshot["stages"].shape == integrator.stages[0].shape
        snapshot["state"] += 1.0
        state = integrator.state
        integrator.restore(snapshot)
        assert integrator.state is state and np.array_equal(state, snapshot["state"])  # in place
        snapshot["state"] = snapshot["state"][:-1]
        with pytest.raises(ValueError, match="state"):
            integrator.restore(snapshot)


def test_changed_scenario_is_refused_unless_forced(tmp_path):
    scenario, target = _scenario(tmp_path), tmp_path / "chain.nc"
    with pytest.raises(Interrupted):
        run(
            fydik.load_file(scenario),
            target,
            progress=_stop_after(3000),
            checkpoint=ck.settings(fydik.load_file(scenario).scenario.output, target, EVERY),
        )
    refused = _resume(scenario, target, "--set", "solver.end_time=21", "--set", "gravity=[0, -2]")
    assert refused.exit_code == 1
    assert "the scenario changed since the checkpoint" in refused.output
    assert "solver (end_time: 20.0 → 21.0)" in refused.output
    assert "gravity: [0.0,-1.0] → [0.0,-2.0]" in refused.output
    assert "--force" in refused.output and "Traceback" not in refused.output
    assert partial_path(target).exists() and ck.default_path(target).exists()  # nothing touched
    # the checkpoint settings are not part of the scenario: changing them is no change
    forced = _resume(scenario, target, "--set", "solver.end_time=21", "--force", "--checkpoint-every", "off")
    assert forced.exit_code == 0, forced.output
    assert "--force: resuming under changes since the checkpoint: solver (end_time: 20.0 → 21.0)" in forced.output
    with fydik.open_result(target) as ds:
        assert ds.time.values[-1] == pytest.approx(21.0) and ds.attrs["fydik_status"] == "complete"
    assert not ck.default_path(target).exists()


def _stop_after(steps):
    def progress(t, step):
        if step >= steps:
            raise KeyboardInterrupt

    return progress


def test_nothing_to_resume(tmp_path, oscillator_text):
    scenario, target = tmp_path / "osc.yaml", tmp_path / "osc.nc"
    scenario.write_text(oscillator_text)
    result = cli.invoke(app, ["run", str(scenario), "-o", str(target), "-q", "--resume"])
    assert result.exit_code == 1 and "no checkpoint at" in result.output and "without --resume" in result.output
    assert cli.invoke(app, ["run", str(scenario), "-o", str(target), "-q"]).exit_code == 0
    assert not ck.default_path(target).exists()
    result = cli.invoke(app, ["run", str(scenario), "-o", str(target), "-q", "--resume"])
    assert result.exit_code == 1 and "nothing to resume: the run is complete" in result.output
    result = cli.invoke(app, ["run", str(scenario), "-o", str(target), "-q", "--force"])
    assert result.exit_code == 2 and "--force goes with --resume" in result.output
    result = cli.invoke(app, ["run", str(scenario), "-o", str(target), "--checkpoint-every", "often"])
    assert result.exit_code == 2 and "--checkpoint-every takes" in result.output


def _interrupted_run(tmp_path) -> tuple[Path, Path, Path]:
    scenario, target = _scenario(tmp_path), tmp_path / "chain.nc"
    loaded = fydik.load_file(scenario)
    with pytest.raises(Interrupted):
        run(loaded, target, progress=_stop_after(3000), checkpoint=ck.settings(loaded.scenario.output, target, EVERY))
    return scenario, target, ck.default_path(target)


def test_corrupt_checkpoint_is_a_clear_error(tmp_path):
    scenario, target, saved = _interrupted_run(tmp_path)
    good = saved.read_bytes()
    saved.write_bytes(good[: len(good) // 3])  # truncated
    result = _resume(scenario, target)
    assert result.exit_code == 1 and "is unreadable" in result.output and "checkpoint" in result.output
    assert "Traceback" not in result.output
    saved.write_bytes(good)
    with netCDF4.Dataset(saved, "a") as ds:  # one value changed by a bit of the last place
        ds["state"][1] = np.nextafter(ds["state"][1], np.inf)
    result = _resume(scenario, target)
    assert result.exit_code == 1 and "checksum does not match" in result.output
    saved.write_text("not a netCDF file")  # not fydik's: refused as a checkpoint path (a run would delete it)
    result = _resume(scenario, target)
    assert result.exit_code == 2 and "holds a file that is not a fydik checkpoint" in result.output
    assert saved.read_text() == "not a netCDF file" and partial_path(target).exists()


def test_corrupt_partial_is_refused_with_advice(tmp_path):
    scenario, target, saved = _interrupted_run(tmp_path)
    partial = partial_path(target)
    partial.write_bytes(partial.read_bytes()[:5000])
    result = _resume(scenario, target)
    assert result.exit_code == 1 and "Traceback" not in result.output
    assert f"the partial output {partial} is unreadable" in result.output
    assert "h5clear" in result.output and "run without --resume to start over" in result.output
    assert saved.exists() and partial.exists()  # nothing deleted: it may be repairable
    partial.unlink()
    result = _resume(scenario, target)
    assert result.exit_code == 1 and "is missing" in result.output


@pytest.mark.skipif(os.geteuid() == 0, reason="root ignores file permissions")
def test_unwritable_folder(tmp_path, oscillator_text):
    scenario = tmp_path / "osc.yaml"
    scenario.write_text(oscillator_text)
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        result = cli.invoke(app, ["run", str(scenario), "-o", str(locked / "osc.nc"), "-q"])
        assert result.exit_code == 1 and "permission denied" in result.output and "Traceback" not in result.output
        result = cli.invoke(
            app,
            [
                "run",
                str(scenario),
                "-o",
                str(tmp_path / "osc.nc"),
                "-q",
                "--set",
                f"output.checkpoint={{path: {locked / 'osc.ck.nc'}}}",
            ],
        )
        assert result.exit_code == 1 and "cannot write the checkpoint" in result.output
        assert not (tmp_path / "osc.partial.nc").exists()  # refused before anything ran
    finally:
        locked.chmod(0o700)


def test_disk_full_keeps_partial_and_checkpoint(tmp_path, monkeypatch, references):
    scenario, target = _scenario(tmp_path), tmp_path / "chain.nc"
    append = NetcdfWriter.append
    calls = []

    def full_disk(self, *arrays):
        calls.append(1)
        if len(calls) > 40:  # well after the first checkpoints
            raise OSError(errno.ENOSPC, "No space left on device")
        return append(self, *arrays)

    monkeypatch.setattr(NetcdfWriter, "append", full_disk)
    result = cli.invoke(app, ["run", str(scenario), "-o", str(target), "-q", "--checkpoint-every", EVERY])
    assert result.exit_code == 1, result.output
    assert "no space left on device" in result.output and "disk is full" in result.output
    assert "Traceback" not in result.output and "--resume" in result.output
    assert partial_path(target).exists() and ck.default_path(target).exists() and not target.exists()
    with fydik.open_result(partial_path(target)) as ds:
        assert ds.attrs["fydik_status"].startswith("failed: no space left")
    monkeypatch.setattr(NetcdfWriter, "append", append)  # space freed: resume
    result = _resume(scenario, target)
    assert result.exit_code == 0, result.output
    _same(target, references("rk4"))


def test_sigterm_handler_is_restored(tmp_path, oscillator_text):
    scenario = tmp_path / "osc.yaml"
    scenario.write_text(oscillator_text)
    before = signal.getsignal(signal.SIGTERM)
    assert cli.invoke(app, ["run", str(scenario), "-o", str(tmp_path / "o.nc"), "-q"]).exit_code == 0
    assert signal.getsignal(signal.SIGTERM) is before
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_fresh_run_discards_an_old_checkpoint(tmp_path):
    scenario, target, saved = _interrupted_run(tmp_path)
    result = cli.invoke(
        app,
        ["run", str(scenario), "-o", str(target), "-q", "--checkpoint-every", "off", "--set", "solver.end_time=0.5"],
    )
    assert result.exit_code == 0, result.output
    assert "discarding the checkpoint" in result.output and "--resume would have continued it" in result.output
    assert not saved.exists()


def test_summary_says_it_resumed(tmp_path):
    scenario, target, saved = _interrupted_run(tmp_path)
    result = cli.invoke(app, ["run", str(scenario), "-o", str(target), "--resume"])
    assert result.exit_code == 0, result.output
    assert "resumed from t = 3 s (step 3,000 of 20,000)" in result.output
    assert "17000 steps of rk4" in result.output


def test_settings():
    assert ck.parse_every("500") == (500, None) and ck.parse_every("500 steps") == (500, None)
    assert ck.parse_every("30s") == (None, 30.0) and ck.parse_every("5min") == (None, 300.0)
    assert ck.parse_every("2h") == (None, 7200.0) and ck.parse_every("off") is None
    for bad in ("1.5", "-3", "soon", "0.0s"):
        with pytest.raises(ValueError):
            ck.parse_every(bad)
    target = Path("runs/x.nc")
    default = ck.settings(fydik.load_text(CHAIN).scenario.output, target)
    assert default == ck.Settings(Path("runs/x.checkpoint.nc"), None, 30.0, True)
    off = ck.settings(fydik.load_text(CHAIN, ["output.checkpoint=false"]).scenario.output, target)
    assert not off.enabled
    declared = fydik.load_text(CHAIN, ["output.checkpoint={every_steps: 7, every_seconds: null, path: k.nc}"])
    assert ck.settings(declared.scenario.output, target) == ck.Settings(Path("k.nc"), 7, None, True)
    assert ck.settings(declared.scenario.output, target, "10s") == ck.Settings(Path("k.nc"), None, 10.0, True)
    # not part of the scenario's identity (nor of a sweep case's id)
    assert ck.fingerprint(declared)[0] == ck.fingerprint(fydik.load_text(CHAIN))[0]


def test_checkpoint_file_describes_itself(tmp_path):
    scenario, target, saved = _interrupted_run(tmp_path)
    with netCDF4.Dataset(saved) as ds:
        assert ds.getncattr("title") == "fydik checkpoint"
        assert ds.getncattr("fydik_step") == 3000 and ds.getncattr("fydik_method") == "rk4"
        assert "name: chain" in ds.getncattr("fydik_scenario")
        assert {"state", "committed", "guard"} <= set(ds.variables)
        assert "stages" not in ds.variables  # rk4 recomputes every stage
    assert not list(tmp_path.glob(".*.tmp"))  # no temporary file left behind


def _notched(method: str, nx: int = 8, ny: int = 4, every: int = 50) -> str:
    """A damped lattice with softening springs pulled apart: springs yield and break (per-
    element history in the scene, events in the file) during the run."""
    points, springs = [], []
    for j in range(ny):
        for i in range(nx):
            extra = ", fixed: [x, y]" if i == 0 else ""
            if i == nx - 1:
                extra = ", fixed: [y], prescribed: {x: {type: ramp, start: 0, duration: 0.5, amplitude: 0.05}}"
            points.append(
                f"  - {{id: p{i}_{j}, x: {0.1 * i}, y: {0.1 * j + 0.0003 * ((i * 7 + j * 3) % 5)}, mass: 0.01{extra}}}"
            )
            if i + 1 < nx:
                springs.append(f"  - {{points: [p{i}_{j}, p{i + 1}_{j}], function: weak}}")
            if j + 1 < ny:
                springs.append(f"  - {{points: [p{i}_{j}, p{i}_{j + 1}], function: stiff}}")
            if i + 1 < nx and j + 1 < ny:
                springs.append(f"  - {{points: [p{i}_{j}, p{i + 1}_{j + 1}], function: weak}}")
    return "\n".join(
        [
            "name: notched",
            "functions:",
            "  weak: {type: softening, k: 2000, limit: 0.002, fracture_energy: 0.01}",
            "  stiff: {type: linear, k: 2000}",
            "points:",
            *points,
            "springs:",
            *springs,
            "damping: {c: 20}",
            f"solver: {{method: {method}, step: 2.0e-4, end_time: 0.6}}",
            f"output: {{every: {every}}}",
            "",
        ]
    )


@pytest.mark.parametrize("method", ["rk4", "dopri5"])
def test_element_history_and_events_resume_bit_for_bit(tmp_path, method):
    """Stopped twice while springs break, and resumed from the earlier checkpoint (the
    partial then holds frames and events past it): the same file as an uninterrupted run."""
    loaded = fydik.load_text(_notched(method))
    reference = run(loaded, tmp_path / "reference.nc").path
    target = tmp_path / "notched.nc"
    settings = ck.settings(loaded.scenario.output, target, "100")
    with pytest.raises(Interrupted):
        run(loaded, target, progress=_stop_after(700), checkpoint=settings)
    early = tmp_path / "early.nc"
    shutil.copy(settings.path, early)
    assert any(name.startswith("scene.") for name in ck.read(early).arrays)
    with pytest.raises(Interrupted):
        run(loaded, target, progress=_stop_after(2100), checkpoint=settings, resume=True)
    later = ck.read(settings.path).counters
    shutil.copy(early, settings.path)
    assert later["events"] > ck.read(early).counters["events"]  # springs broke in between
    run(loaded, target, checkpoint=settings, resume=True)
    _same(target, reference)


# --- a run owns its files ------------------------------------------------------------------


def _start(scenario: Path, target: Path, *extra: str, program: str | None = None) -> subprocess.Popen:
    """`fydik run` in a process of its own (`program`: python code that runs the CLI)."""
    head = [sys.executable, "-c", program] if program else [sys.executable, "-m", "fydik_cli"]
    return subprocess.Popen(
        [*head, "run", str(scenario), "-o", str(target), "-q", "--checkpoint-every", EVERY, *extra],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _wait_for(path: Path, process: subprocess.Popen, timeout: float = 120.0):
    deadline = time.monotonic() + timeout
    while not path.exists() and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.002)


def test_a_second_run_to_the_same_files_is_refused(tmp_path, references):
    """While a run holds its files (here: stopped by SIGSTOP after its first checkpoint), a
    second run to the same output, a --resume of it, and a run elsewhere sharing its
    checkpoint path are refused, naming its pid, and touch nothing; the first then
    completes as if it had been alone."""
    scenario, target = _scenario(tmp_path), tmp_path / "chain.nc"
    partial, saved = partial_path(target), ck.default_path(target)
    first = _start(scenario, target)
    try:
        _wait_for(saved, first)
        first.send_signal(signal.SIGSTOP)
        assert first.poll() is None and saved.exists(), "the first run ended before its first checkpoint"
        held = {path: path.read_bytes() for path in (partial, saved)}
        for extra, output in (
            ([], target),
            (["--resume"], target),
            (["--set", f"output.checkpoint={{path: {saved}}}"], tmp_path / "other.nc"),
        ):
            second = _start(scenario, output, *extra)
            out, err = second.communicate(timeout=300)
            assert second.returncode == 1, err
            assert f"is in use by another fydik run (pid {first.pid} since " in err, err
            assert "Traceback" not in err
            assert {path: path.read_bytes() for path in held} == held
    finally:
        first.send_signal(signal.SIGCONT)
    out, err = first.communicate(timeout=300)
    assert first.returncode == 0, err
    _same(target, references("rk4"), was_resumed=False)
    assert not partial.exists() and not saved.exists() and not (tmp_path / "other.nc").exists()
    assert not list(tmp_path.glob(".*.lock"))  # a finished run leaves no lock file


def test_two_runs_started_together_leave_one_complete_result(tmp_path, references):
    """Two runs to one output started at the same moment: each completes or is refused as
    busy; the output is the complete result of one of them, never a mix."""
    scenario, target = _scenario(tmp_path), tmp_path / "chain.nc"
    other = run(fydik.load_text(_text("rk4"), ["gravity=[0, -2]"]), tmp_path / "other.nc").path
    runs = [_start(scenario, target), _start(scenario, target, "--set", "gravity=[0, -2]")]
    ended = [process.communicate(timeout=300) for process in runs]
    codes = [process.returncode for process in runs]
    for code, (_out, err) in zip(codes, ended):
        assert code == 0 or (code == 1 and "is in use by another fydik run" in err), err
        assert "Traceback" not in err
    assert 0 in codes
    results = [references("rk4"), other]
    if codes.count(0) == 1:  # overlapped: the one that ran wrote the file
        _same(target, results[codes.index(0)], was_resumed=False)
    else:  # one after the other: the file is the later one's
        assert _equal(target, results[0], False) or _equal(target, results[1], False)
    assert not partial_path(target).exists() and not ck.default_path(target).exists()


def test_a_lock_left_by_a_killed_run_claims_nothing(tmp_path, references):
    """SIGKILL leaves the lock files; the kernel released their locks: --resume goes on."""
    scenario, target = _scenario(tmp_path), tmp_path / "chain.nc"
    process = _start(scenario, target)
    _wait_for(ck.default_path(target), process)
    process.kill()
    process.communicate(timeout=60)
    assert list(tmp_path.glob(".*.lock"))
    result = _resume(scenario, target)
    assert result.exit_code == 0, result.output
    _same(target, references("rk4"))
    assert not list(tmp_path.glob(".*.lock"))


def test_checkpoint_path_must_be_the_runs_own(tmp_path, monkeypatch):
    """output.checkpoint.path on a file the run does not own (it would delete it when it
    completes): refused before anything runs, exit code 2, naming the key, nothing touched."""
    monkeypatch.chdir(tmp_path)
    scenario, target = _scenario(tmp_path), tmp_path / "chain.nc"
    notes = tmp_path / "notes.txt"
    notes.write_text("my notes")
    other = run(fydik.load_text(CHAIN, ["solver.end_time=0.1"]), tmp_path / "other.nc").path  # netCDF, not a checkpoint
    cases = {
        notes: "holds a file that is not a fydik checkpoint",
        other: "holds a file that is not a fydik checkpoint",
        scenario: "is the scenario file",
        target: "is the output of the run",
        partial_path(target): "is the partial output of the run",
        tmp_path: "is a folder",
    }
    before = {path: path.read_bytes() for path in tmp_path.iterdir() if path.is_file()}
    for path, says in cases.items():
        result = cli.invoke(
            app, ["run", str(scenario), "-o", str(target), "-q", "--set", f"output.checkpoint={{path: '{path}'}}"]
        )
        assert result.exit_code == 2, result.output
        assert "output.checkpoint.path: " in result.output and says in result.output, result.output
        assert "(set by --set)" in result.output and "Traceback" not in result.output
        assert {p: p.read_bytes() for p in tmp_path.iterdir() if p.is_file()} == before
    # in the file: the key and its line
    scenario.write_text(
        CHAIN.replace("output: {every: 20}", "output:\n  every: 20\n  checkpoint:\n    path: notes.txt")
    )
    line = scenario.read_text().splitlines().index("    path: notes.txt") + 1
    result = cli.invoke(app, ["run", str(scenario), "-o", str(target), "-q"])
    assert (
        result.exit_code == 2
        and f"output.checkpoint.path (line {line}): the checkpoint path notes.txt holds a "
        "file that is not a fydik checkpoint"
        in result.output
    ), result.output
    assert notes.read_text() == "my notes"


def test_output_path_must_not_destroy_a_checkpoint(tmp_path):
    """-o on an interrupted run's checkpoint is refused (exit 2); the checkpoint is kept."""
    scenario, target, saved = _interrupted_run(tmp_path)
    held = saved.read_bytes()
    result = cli.invoke(app, ["run", str(scenario), "-o", str(saved), "-q"])
    assert result.exit_code == 2 and "is a fydik checkpoint" in result.output, result.output
    assert saved.read_bytes() == held
    # and the default checkpoint path of an output on a file fydik did not write
    notes = tmp_path / "notes.checkpoint.nc"
    notes.write_text("not mine")
    result = cli.invoke(app, ["run", str(scenario), "-o", str(tmp_path / "notes.nc"), "-q"])
    assert (
        result.exit_code == 2
        and f"-o '{tmp_path / 'notes.nc'}': its checkpoint path {notes} holds a file that is not a fydik checkpoint"
        in result.output
    ), result.output
    assert "set output.checkpoint.path" in result.output and notes.read_text() == "not mine"


# --- what a checkpoint vouches for is on disk, and verified on resume ----------------------

KILL_AT_CHECKPOINT = """
import os, signal, sys
from fydik_cli import checkpoint, output

write, append, append_events, fresh = checkpoint.write, output.NetcdfWriter.append, \\
    output.NetcdfWriter.append_events, []

def appending(self, *arrays):  # a block's frames: the events after them are the block's
    fresh.clear()
    return append(self, *arrays)

def appending_events(self, times, *rest, **options):
    fresh.append(times.size)
    return append_events(self, times, *rest, **options)

def write_then_die(path, saved):  # SIGKILL right after a checkpoint that counts the last block's events
    size = write(path, saved)
    if sum(fresh):
        os.kill(os.getpid(), signal.SIGKILL)
    return size

output.NetcdfWriter.append, output.NetcdfWriter.append_events = appending, appending_events
checkpoint.write = write_then_die
from fydik_cli.cli import app
app(sys.argv[1:], prog_name="fydik")
"""


@pytest.mark.parametrize("method", ["rk4", "dopri5"])
def test_kill_right_after_a_checkpoint_loses_no_event(tmp_path, method):
    """SIGKILL at the instant a checkpoint is written, after a block in which springs broke:
    the resumed file has every event (and every frame) of an uninterrupted run."""
    text = _notched(method)
    reference = run(fydik.load_text(text), tmp_path / "reference.nc").path
    scenario, target = tmp_path / "notched.yaml", tmp_path / "notched.nc"
    scenario.write_text(text)
    process = _start(scenario, target, "--checkpoint-every", "10", program=KILL_AT_CHECKPOINT)
    out, err = process.communicate(timeout=300)
    assert process.returncode == -signal.SIGKILL, err
    assert ck.read(ck.default_path(target)).counters["events"] > 0
    result = _resume(scenario, target)
    assert result.exit_code == 0, result.output
    _same(target, reference)


BOUNDARY_TRIALS = int(os.environ.get("FYDIK_BOUNDARY_TRIALS", "2"))


def _kill_at_checkpoint_changes(tmp_path, references_of, trials: int, seed: str):
    """Start real runs of a scene with events and SIGKILL each as soon as its checkpoint
    file changes for the k-th time (k random), resume, compare bit for bit."""
    rng = random.Random(seed)
    done = []
    for trial in range(trials):
        method = rng.choice(["rk4", "dopri5", "verlet"])
        folder = tmp_path / f"trial{trial}"
        folder.mkdir()
        scenario, target = folder / "notched.yaml", folder / "notched.nc"
        scenario.write_text(_notched(method))
        saved, changes = ck.default_path(target), rng.randint(1, 100)
        process = _start(scenario, target, "--checkpoint-every", "25")
        seen, last = 0, None
        while process.poll() is None and seen < changes:
            try:
                stat = os.stat(saved)
                now = (stat.st_ino, stat.st_mtime_ns)
            except FileNotFoundError:
                now = None
            if now is not None and now != last:
                seen, last = seen + 1, now
            time.sleep(0.0005)
        process.kill()
        process.communicate(timeout=60)
        where = f"trial {trial} ({method}, killed at checkpoint change {seen} of {changes}, seed {seed})"
        if target.exists():  # finished first: no trial
            done.append(f"{where}: finished before the kill")
            continue
        result = _resume(scenario, target)
        assert result.exit_code == 0, f"{where}: {result.output}"
        _same(target, references_of(method))
        done.append(f"{where}: identical")
    print("\n" + "\n".join(done))
    return done


@pytest.fixture(scope="module")
def notched_references(tmp_path_factory):
    folder = tmp_path_factory.mktemp("notched")
    made = {}

    def get(method: str) -> Path:
        if method not in made:
            made[method] = run(fydik.load_text(_notched(method)), folder / f"{method}.nc").path
        return made[method]

    return get


def test_kill_as_the_checkpoint_changes_resumes_bit_for_bit(tmp_path, notched_references):
    _kill_at_checkpoint_changes(tmp_path, notched_references, BOUNDARY_TRIALS, f"{SEED}-boundary")


@pytest.mark.slow
def test_kill_as_the_checkpoint_changes_many_times(tmp_path, notched_references):
    _kill_at_checkpoint_changes(tmp_path, notched_references, 30, f"{SEED}-boundary-slow")


def test_frames_changed_since_the_checkpoint_are_refused(tmp_path):
    """64 bytes overwritten inside frames the checkpoint vouches for: --resume refuses,
    naming the variable, rather than finishing with wrong values."""
    scenario, target, saved = _interrupted_run(tmp_path)
    partial = partial_path(target)
    with netCDF4.Dataset(partial) as ds:
        pattern = np.asarray(ds["x"][5, 1:3]).tobytes()
    data = bytearray(partial.read_bytes())
    at = data.find(pattern)
    assert at > 0 and data.count(pattern) == 1
    data[at : at + 64] = np.full(8, 0.5).tobytes()
    partial.write_bytes(bytes(data))
    result = _resume(scenario, target)
    assert result.exit_code == 1, result.output
    assert "does not hold what the checkpoint vouches for" in result.output
    assert "checksums of x)" in result.output and "run without --resume" in result.output
    assert partial.read_bytes() == data and saved.exists()  # nothing changed: it is the user's to inspect


def test_partial_that_cannot_be_appended_to_is_written_again(tmp_path, monkeypatch, references):
    """A partial file whose frames verify but which cannot be opened for appending (its
    metadata damaged after the checkpoint): rebuilt from its verified frames, with a notice."""
    scenario, target, saved = _interrupted_run(tmp_path)
    reopen, calls = NetcdfWriter.reopen.__func__, []

    def damaged_once(cls, *args, **kwargs):
        calls.append(1)
        if len(calls) == 1:
            raise AttributeError("NetCDF: Can't open HDF5 attribute")
        return reopen(cls, *args, **kwargs)

    monkeypatch.setattr(NetcdfWriter, "reopen", classmethod(damaged_once))
    result = _resume(scenario, target)
    assert result.exit_code == 0, result.output
    assert (
        "was damaged after the checkpoint (AttributeError: NetCDF: Can't open HDF5 attribute): written again "
        "from its 151 frames up to the checkpoint" in result.output
    )
    _same(target, references("rk4"))
    assert not list(tmp_path.glob(".*.rebuild"))


# --- damaged files: reported, never trusted ------------------------------------------------

FUZZ_TRIALS = int(os.environ.get("FYDIK_FUZZ_TRIALS", "16"))
SHORT_CHAIN = CHAIN.replace("end_time: 20", "end_time: 4")


@pytest.fixture(scope="module")
def interrupted_chain(tmp_path_factory):
    """An interrupted run's checkpoint and partial file (bytes), and the uninterrupted result."""
    folder = tmp_path_factory.mktemp("interrupted")
    loaded = fydik.load_text(SHORT_CHAIN)
    reference = run(loaded, folder / "reference.nc").path
    target = folder / "chain.nc"
    with pytest.raises(Interrupted):
        run(loaded, target, progress=_stop_after(2000), checkpoint=ck.settings(loaded.scenario.output, target, EVERY))
    return ck.default_path(target).read_bytes(), partial_path(target).read_bytes(), reference


def _damage(data: bytes, rng: random.Random) -> tuple[bytes, str]:
    data = bytearray(data)
    how = rng.choice(["flip", "flip", "flips", "overwrite", "truncate"])
    at = rng.randrange(len(data))
    if how == "flip":
        data[at] ^= rng.randrange(1, 256)
    elif how == "flips":
        for _ in range(8):
            data[rng.randrange(len(data))] ^= rng.randrange(1, 256)
    elif how == "overwrite":
        data[at : at + 64] = bytes(rng.randrange(256) for _ in range(64))
    else:
        del data[at:]
    return bytes(data), f"{how} at {at}"


def _fuzz_resume(tmp_path, interrupted_chain, which: str, trials: int, seed: str):
    """Damage the checkpoint or the partial file at random, resume: the result is the
    uninterrupted run's, bit for bit, or a clear refusal saying what to do; never a
    traceback, never other values."""
    checkpoint_bytes, partial_bytes, reference = interrupted_chain
    rng = random.Random(seed)
    tally: dict[str, int] = {}
    for trial in range(trials):
        folder = tmp_path / f"trial{trial}"
        folder.mkdir()
        scenario, target = folder / "chain.yaml", folder / "chain.nc"
        scenario.write_text(SHORT_CHAIN)
        saved, partial = ck.default_path(target), partial_path(target)
        saved.write_bytes(checkpoint_bytes)
        partial.write_bytes(partial_bytes)
        damaged, how = _damage(checkpoint_bytes if which == "checkpoint" else partial_bytes, rng)
        (saved if which == "checkpoint" else partial).write_bytes(damaged)
        result = _resume(scenario, target)
        where = f"{which} {how} (trial {trial}, seed {seed}): {result.output}"
        assert result.exception is None or isinstance(result.exception, SystemExit), where
        assert "Traceback" not in result.output, where
        if result.exit_code == 0:
            _same(target, reference)
            outcome = "resumed, identical"
        else:
            assert result.exit_code in (1, 2), where
            assert str(saved if which == "checkpoint" else partial) in result.output, where
            assert any(advice in result.output for advice in ("run without --resume", "remove it")), where
            outcome = f"refused ({result.exit_code})"
        tally[outcome] = tally.get(outcome, 0) + 1
        shutil.rmtree(folder)
    print(f"\n{which} (seed {seed}): {tally}")


@pytest.mark.parametrize("which", ["checkpoint", "partial"])
def test_damaged_files_are_reported_never_trusted(tmp_path, interrupted_chain, which):
    _fuzz_resume(tmp_path, interrupted_chain, which, FUZZ_TRIALS, f"{SEED}-{which}")


@pytest.mark.slow
@pytest.mark.parametrize("which", ["checkpoint", "partial"])
def test_damaged_files_many_times(tmp_path, interrupted_chain, which):
    _fuzz_resume(tmp_path, interrupted_chain, which, 300, f"{SEED}-{which}-slow")


# --- a full disk, for real: a small tmpfs ----------------------------------------------------

FILL_DISK = """
import os, sys
from pathlib import Path
from fydik_cli import checkpoint, output

where, count = os.environ["FYDIK_TEST_FILL"].split(":")
count, calls = int(count), []
owner = checkpoint if where == "write" else output.NetcdfWriter
original = getattr(owner, where)

def fill_first(*args, **kwargs):  # the disk fills just before this call: its writes fail
    calls.append(1)
    if len(calls) == count:
        with open(Path(sys.argv[sys.argv.index("-o") + 1]).parent / "filler", "wb") as handle:
            for size in (1 << 16, 512, 1):
                try:
                    while True:
                        handle.write(b"\\0" * size)
                        handle.flush()
                except OSError:
                    pass
    return original(*args, **kwargs)

setattr(owner, where, fill_first)
from fydik_cli.cli import app
app(sys.argv[1:], prog_name="fydik")
"""


@pytest.fixture
def small_disk(tmp_path):
    """mount(megabytes): a tmpfs of that size at tmp_path/'disk' (mounted again if it is;
    root only)."""
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root")
    folder = tmp_path / "disk"
    folder.mkdir()

    def mount(megabytes: int) -> Path:
        subprocess.run(["umount", str(folder)], capture_output=True)
        done = subprocess.run(
            ["mount", "-t", "tmpfs", "-o", f"size={megabytes}m", "tmpfs", str(folder)], capture_output=True, text=True
        )
        if done.returncode:
            pytest.skip(f"cannot mount a tmpfs: {done.stderr.strip()}")
        return folder

    try:
        yield mount
    finally:
        subprocess.run(["umount", "-l", str(folder)], capture_output=True)


@pytest.mark.parametrize("fill", [None, "append:30", "write:4", "append_events:5", "finish:1"])
def test_resume_after_the_disk_filled(small_disk, tmp_path, monkeypatch, fill):
    """The disk fills while the run writes (on its own: the frames outgrow a small disk; or
    just before a block of frames, a checkpoint, a block of events, the final status
    attribute and close); once there is space, --resume completes the run bit for bit.
    (On its own, with these relative paths, the failed run leaves the partial file's
    attributes unreadable, as in issue 13: the resume writes it again.)"""
    text = _notched("rk4", nx=20, ny=5, every=1)  # 3001 frames of 11 kB
    reference = run(fydik.load_text(text), tmp_path / "reference.nc").path
    monkeypatch.chdir(tmp_path)
    scenario = Path("notched.yaml")
    scenario.write_text(text)
    env = dict(os.environ, FYDIK_TEST_FILL=fill or "none:0")
    program = FILL_DISK if fill else "from fydik_cli.cli import app; app()"
    for megabytes in [64] if fill else [18, 20, 24, 28]:  # on its own: the first disk that fills after a checkpoint
        target = small_disk(megabytes).relative_to(tmp_path) / "notched.nc"
        process = subprocess.Popen(
            [sys.executable, "-c", program, "run", str(scenario), "-o", str(target), "-q", "--checkpoint-every", "100"],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=env,
        )
        out, err = process.communicate(timeout=300)
        if ck.default_path(target).exists() or process.returncode == 0:
            break
    assert process.returncode == 1, err
    assert "no space left on device" in err and "Traceback" not in err, err
    assert ck.default_path(target).exists(), err
    (target.parent / "filler").unlink(missing_ok=True)
    subprocess.run(["mount", "-o", "remount,size=64m", str(target.parent)], check=True)
    result = _resume(scenario, target)
    assert result.exit_code == 0, f"{err}\n{result.output}"
    _same(target, reference)
    print(f"\n{fill or 'on its own'}: {result.output.strip() or 'resumed in place'}")


def test_a_resumed_sweep_spares_the_files_of_a_worker_still_running(tmp_path, oscillator_text):
    """A sweep clears what killed runs of a case left (partial files, lock files), but not
    the partial file of a worker that still runs it (an orphan of a killed sweep driver):
    that one claims its files and goes on to finish."""
    from fydik_cli.runfiles import claim, lock_path
    from fydik_cli.sweep import make_executor, make_plan, run_sweep

    scenario = tmp_path / "osc.yaml"
    scenario.write_text(oscillator_text + "sweep:\n  grid:\n    parameters.k: [50, 100]\n")
    plan = make_plan(scenario)
    folder = tmp_path / "out"
    folder.mkdir()
    case = plan.cases[0].id
    live, dead = folder / f"{case}.4242-abcdef.partial.nc", folder / f"{case}.4243-abcdef.partial.nc"
    dead_lock = lock_path(folder / f"{case}.4243-abcdef.nc")
    for path in (live, dead, dead_lock):
        path.write_text("left by a worker")
    with claim({live: "partial output"}):  # as the live worker's run claims it
        run_sweep(plan, folder, make_executor(1))
        assert live.read_text() == "left by a worker"
    assert not dead.exists() and not dead_lock.exists() and not lock_path(dead).exists()
    assert not list(folder.glob(".*.lock"))


def test_what_a_killed_run_left_does_not_block_a_fresh_run(tmp_path, oscillator_text):
    """An empty partial file (killed as it was created), a damaged checkpoint: a fresh run
    replaces them (saying so for the checkpoint); a file that is no netCDF at the partial
    path is not fydik's: refused, kept."""
    scenario, target = tmp_path / "osc.yaml", tmp_path / "osc.nc"
    scenario.write_text(oscillator_text)
    partial, saved = partial_path(target), ck.default_path(target)
    partial.write_bytes(b"")
    saved.write_bytes(b"\x89HDF\r\n\x1a\n" + bytes(100))
    result = cli.invoke(app, ["run", str(scenario), "-o", str(target), "-q"])
    assert result.exit_code == 0, result.output
    assert f"discarding the unreadable checkpoint {saved}" in result.output
    assert target.exists() and not partial.exists() and not saved.exists()
    partial.write_text("my own notes")
    result = cli.invoke(app, ["run", str(scenario), "-o", str(target), "-q"])
    assert (
        result.exit_code == 2
        and f"the partial output {partial} exists and is not a netCDF file fydik wrote" in result.output
    ), result.output
    assert partial.read_text() == "my own notes"


def test_partial_held_by_another_program_is_refused(tmp_path, references):
    """The partial file open for writing elsewhere (HDF5 locks it): refused, saying so; once
    it is closed, the resume goes on."""
    scenario, target, saved = _interrupted_run(tmp_path)
    with netCDF4.Dataset(partial_path(target), "a"):
        result = _resume(scenario, target)
    assert (
        result.exit_code == 1
        and f"the partial output {partial_path(target)} is in use by another process" in result.output
    ), result.output
    result = _resume(scenario, target)
    assert result.exit_code == 0, result.output
    _same(target, references("rk4"))


def test_a_variable_added_after_the_checkpoint_does_not_block_the_resume(tmp_path, references):
    """What a checkpoint vouches for is what it names: a variable added to the partial file
    after it (as a run's metrics are, at its end, before a failed close) is not refused."""
    scenario, target, saved = _interrupted_run(tmp_path)
    with netCDF4.Dataset(partial_path(target), "a") as ds:
        ds.createVariable("added_later", "f8", ()).assignValue(1.5)
    result = _resume(scenario, target)
    assert result.exit_code == 0, result.output
    with netCDF4.Dataset(target) as a, netCDF4.Dataset(references("rk4")) as b:
        assert set(a.variables) - set(b.variables) == {"added_later"}
        for name in b.variables:
            assert np.array_equal(np.asarray(a[name][...]), np.asarray(b[name][...])), name


def test_an_output_name_that_is_not_utf8_is_refused(tmp_path):
    """netCDF takes file names as UTF-8: `-o` with bytes that are not (a Linux name may hold
    any) gave a UnicodeEncodeError traceback from the writer."""
    scenario = tmp_path / "osc.yaml"
    scenario.write_text((Path(__file__).resolve().parent.parent / "scenarios" / "oscillator.yaml").read_text())
    name = os.fsdecode(b"a\xffb.nc")
    done = subprocess.run(
        [sys.executable, "-m", "fydik_cli", "run", str(scenario), "-q", "-o", name],
        capture_output=True,
        text=True,
        errors="replace",
        cwd=tmp_path,
    )
    assert done.returncode == 2, done.stderr
    assert "holds the byte 0xff, which is not UTF-8" in done.stderr and "Traceback" not in done.stderr
    assert not list(tmp_path.glob("a*"))
