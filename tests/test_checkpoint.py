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
from typer.testing import CliRunner

import fydik_cli as fydik
from fydik_cli import checkpoint as ck
from fydik_cli.cli import app
from fydik_cli.output import NetcdfWriter, partial_path
from fydik_cli.runner import Interrupted, _Integrator, run

# A damped, loaded, bent chain: ~1 s of wall time for 20,000 steps with a checkpoint
# every 200 steps (each costs a few ms, most of it fsync).
CHAIN = """
name: chain
points:
  - {id: a, x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {id: b, x: 1, y: 0, mass: 1}
  - {id: c, x: 2, y: 0, mass: 1, velocity: [0, 0.5], damping: {c: 0.1}}
springs:
  - {id: ab, points: [a, b], function: {type: linear, k: 100}}
  - {id: bc, points: [b, c], function: {type: linear, k: 100}}
rotational_springs:
  - {springs: [ab, bc], function: {type: linear, k: 5}}
loads:
  - {point: c, force: [0, -1], time: {type: harmonic, frequency: 1}}
gravity: [0, -1]
solver: {method: rk4, step: 1.0e-3, end_time: 20}
output: {every: 20}
"""
EVERY = "200"
TRIALS = {"SIGKILL": ["rk4", "verlet", "dopri5"], "SIGINT": ["rk4", "dopri5", "verlet"],
          "SIGTERM": ["rk4", "verlet", "dopri5"]}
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


def _same(resumed: Path, reference: Path):
    """Every variable bit for bit, every attribute but the time-stamped `history`."""
    with netCDF4.Dataset(resumed) as a, netCDF4.Dataset(reference) as b:
        assert set(a.variables) == set(b.variables)
        assert {k: len(v) for k, v in a.dimensions.items()} == {k: len(v) for k, v in b.dimensions.items()}
        for name in b.variables:
            x, y = np.asarray(a[name][...]), np.asarray(b[name][...])
            assert x.dtype == y.dtype and x.shape == y.shape, name
            assert np.array_equal(x, y), f"{name} differs"
            assert a[name].ncattrs() == b[name].ncattrs(), name
        attributes = set(b.ncattrs()) - {"history"}
        assert set(a.ncattrs()) - {"history"} == attributes
        for key in attributes:
            assert np.array_equal(a.getncattr(key), b.getncattr(key)), key
        assert "--resume (from t =" in a.getncattr("history")


def _resume(scenario: Path, target: Path, *extra: str):
    return cli.invoke(app, ["run", str(scenario), "-o", str(target), "-q", "--checkpoint-every", EVERY, "--resume",
                            *extra])


@pytest.mark.parametrize("signame", list(TRIALS))
def test_stop_at_a_random_point_and_resume_bit_for_bit(tmp_path, references, signame):
    """Start `fydik run` in a process, stop it with the signal at a random moment after the
    first checkpoint, resume it (--resume), and compare with an uninterrupted run."""
    rng = random.Random(f"{SEED}-{signame}")
    outcomes = OUTCOMES.setdefault(signame, [])
    for trial, method in enumerate(TRIALS[signame]):
        folder = tmp_path / f"trial{trial}"
        folder.mkdir()
        scenario, target = _scenario(folder, method), folder / "chain.nc"
        reference = references(method)
        partial, saved = partial_path(target), ck.default_path(target)
        window = 1.0
        for attempt in range(4):  # a run that finished before the signal is no trial: again, sooner
            process = subprocess.Popen([sys.executable, "-m", "fydik_cli", "run", str(scenario), "-o", str(target),
                                        "-q", "--checkpoint-every", EVERY], stdout=subprocess.PIPE,
                                       stderr=subprocess.PIPE, text=True)
            deadline = time.monotonic() + 120
            while not saved.exists() and process.poll() is None and time.monotonic() < deadline:
                time.sleep(0.005)
            delay = rng.uniform(0.0, window)
            time.sleep(delay)
            if process.poll() is None:
                process.send_signal(getattr(signal, signame))
            out, err = process.communicate(timeout=60)
            if process.returncode != 0 and not target.exists():  # stopped by the signal before the end
                break
            # finished before the signal (or the signal came after the output was complete)
            for path in (target, partial, saved):
                path.unlink(missing_ok=True)
            window /= 3
        else:
            pytest.fail(f"{method}: the run always finished before the signal")
        where = f"{signame} trial {trial} ({method}, {delay:.3f} s after the first checkpoint, seed {SEED})"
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
        run(fydik.load_file(scenario), target, progress=_stop_after(3000),
            checkpoint=ck.settings(fydik.load_file(scenario).scenario.output, target, EVERY))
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
    saved.write_text("not a netCDF file")
    result = _resume(scenario, target)
    assert result.exit_code == 1 and "is unreadable" in result.output
    assert partial_path(target).exists()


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


def test_output_path_that_is_a_folder(tmp_path, oscillator_text):
    scenario = tmp_path / "osc.yaml"
    scenario.write_text(oscillator_text)
    (tmp_path / "out.nc").mkdir()
    result = cli.invoke(app, ["run", str(scenario), "-o", str(tmp_path / "out.nc"), "-q"])
    assert result.exit_code == 1 and "is a folder" in result.output and "Traceback" not in result.output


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
        result = cli.invoke(app, ["run", str(scenario), "-o", str(tmp_path / "osc.nc"), "-q",
                                  "--set", f"output.checkpoint={{path: {locked / 'osc.ck.nc'}}}"])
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
    result = cli.invoke(app, ["run", str(scenario), "-o", str(target), "-q", "--checkpoint-every", "off",
                              "--set", "solver.end_time=0.5"])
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


def _notched(method: str) -> str:
    """A damped lattice with softening springs pulled apart: springs yield and break (per-
    element history in the scene, events in the file) during the run."""
    nx, ny = 8, 4
    points, springs = [], []
    for j in range(ny):
        for i in range(nx):
            extra = ", fixed: [x, y]" if i == 0 else ""
            if i == nx - 1:
                extra = ", fixed: [y], prescribed: {x: {type: ramp, start: 0, duration: 0.5, amplitude: 0.05}}"
            points.append(f"  - {{id: p{i}_{j}, x: {0.1 * i}, y: {0.1 * j + 0.0003 * ((i * 7 + j * 3) % 5)}, "
                          f"mass: 0.01{extra}}}")
            if i + 1 < nx:
                springs.append(f"  - {{points: [p{i}_{j}, p{i + 1}_{j}], function: weak}}")
            if j + 1 < ny:
                springs.append(f"  - {{points: [p{i}_{j}, p{i}_{j + 1}], function: stiff}}")
            if i + 1 < nx and j + 1 < ny:
                springs.append(f"  - {{points: [p{i}_{j}, p{i + 1}_{j + 1}], function: weak}}")
    return "\n".join([
        "name: notched", "functions:", "  weak: {type: softening, k: 2000, limit: 0.002, fracture_energy: 0.01}",
        "  stiff: {type: linear, k: 2000}", "points:", *points, "springs:", *springs, "damping: {c: 20}",
        f"solver: {{method: {method}, step: 2.0e-4, end_time: 0.6}}", "output: {every: 50}", ""])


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
