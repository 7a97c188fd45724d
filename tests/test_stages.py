"""Staged analyses: `initial_state: {from: FILE, time: last | T}` (docs/stages.md).

The reference of a staged run is the same run unstaged: a scenario run to T1, then again
from its last frame for T2 − T1, gives at every frame after T1 what one run to T2 gives.
Not bit for bit: a fixed-step loop's step is h_n = t_{n+1} − t_n of rounded times, and the
stage's times count from 0 (the one run's from 0 through T1), so the two take steps that
differ by the rounding of the times, |δh|/h ≤ 2·ε·T2/h ≈ 4e-13 here (ε = 1.1e-16, T2 =
0.2 s, h = 1e-4 s); with the reconstructed accumulated rotations (a few ulps) that is all
that differs. A relative step error δ shifts an oscillation of frequency ω by a phase of
at most δ·ω·t ≈ 4e-13 · 6e3 s⁻¹ · 0.1 s ≈ 3e-10 (ω: the stiffest axial mode, sqrt(4k/m)):
the tolerance 1e-9 of each variable's largest magnitude (of the largest speed for vx and
vy) is that bound with a margin of 3. Measured: 3e-15 (x, y), 1e-11 (vx, vy), 5e-11 (the
spring forces: the elongation of a stiff spring cancels most digits of its points'
positions), 1e-13 (moments, rotations), 2e-14 (plastic elongation), 0 (damage). A wrong
start differs by far more: with the accumulated plastic elongation taken as the plastic
elongation's size (a result file without it), x differs by 5e-5 of its scale.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import fydik_cli as fydik
from fydik_cli.checkpoint import fingerprint
from fydik_cli.engine import codes
from fydik_cli.scenario import load_file
from fydik_cli.scenario.laws import HISTORY_TYPES

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "scenarios" / "stages"
TOLERANCE = 1e-9
"""Of each variable's largest magnitude: the bound of the module docstring, with a margin."""

CHAIN = """\
name: {name}
parameters: {{l: 0.1, EA: 1.0e5, EI: 100.0, m: 0.1}}
functions:
  axial: {{type: linear, k: EA / l}}
  bending: {{type: linear, k: EI / l}}
  weak: {{type: brittle, k: EA / l, tension_limit: 2.0e-5}}
  soft: {{type: softening, k: EA / l, limit: 1.0e-5, fracture_energy: 0.05, softening: {shape}}}
  yielding: {{type: plastic, k: EA / l, yield_force: 2.0, hardening: 1000.0}}
points:
  - {{id: p0, x: 0.0, y: 0.0, mass: m, fixed: [x, y]}}
  - {{id: p1, x: l, y: 0.0, mass: m, fixed: [x, y]}}
  - {{id: p2, x: 2 * l, y: 0.0, mass: m}}
  - {{id: p3, x: 3 * l, y: 0.0, mass: m}}
  - {{id: p4, x: 4 * l, y: 0.0, mass: m}}
  - {{id: q, x: 4 * l, y: -l, mass: m}}
  - {{id: r, x: 3 * l, y: l, mass: m, fixed: [x, y]}}
  - {{id: s, x: 2 * l, y: -l, mass: m, fixed: [x, y]}}
springs:
  - {{id: s0, points: [p0, p1], function: axial}}
  - {{id: s1, points: [p1, p2], function: axial}}
  - {{id: s2, points: [p2, p3], function: axial}}
  - {{id: s3, points: [p3, p4], function: axial}}
  - {{id: w, points: [p4, q], function: weak}}
  - {{id: d, points: [p3, r], function: soft}}
  - {{id: y, points: [p2, s], function: yielding}}
rotational_springs:
  - {{springs: [s0, s1], function: bending}}
  - {{springs: [s1, s2], function: bending}}
  - {{springs: [s2, s3], function: bending}}
loads:
  - {{point: p4, force: [0.0, -50.0]}}
{extra}solver: {{method: {method}, step: 1.0e-4, end_time: {end}}}
output: {{path: {name}.nc, every: 10}}
"""
"""A cantilever chain with a brittle hanger (it breaks at 8 ms), a softening tie (damaged,
not broken) and a plastic tie (yielding, with hardening): every kind of history."""

COMPARED = ("x", "y", "vx", "vy", "spring_force", "moment", "rotation", "spring_damage", "spring_plastic_elongation")


def chain(folder: Path, name: str, end: float, extra: str = "", method: str = "rk4", shape: str = "linear") -> Path:
    path = folder / f"{name}.yaml"
    path.write_text(CHAIN.format(name=name, end=end, extra=extra, method=method, shape=shape))
    return path


def run_in(folder: Path, path: Path) -> xr.Dataset:
    result = fydik.run(load_file(path), folder / f"{path.stem}.nc")
    return xr.load_dataset(result.path, decode_times=False)


def cli(folder: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "fydik_cli", *args], capture_output=True, text=True, cwd=folder)


@pytest.fixture(scope="module")
def staged(tmp_path_factory):
    """One run to 0.2 s, and the same as two stages of 0.1 s (each kind of softening)."""
    folder = tmp_path_factory.mktemp("stages")
    out = {}
    for shape in ("linear", "exponential"):
        one = run_in(folder, chain(folder, f"one_{shape}", 0.2, shape=shape))
        first = run_in(folder, chain(folder, f"first_{shape}", 0.1, shape=shape))
        extra = f"initial_state: {{from: first_{shape}.nc}}\n"
        second = run_in(folder, chain(folder, f"second_{shape}", 0.1, extra, shape=shape))
        out[shape] = one, first, second
    # three stages: the third starts from a file whose initial geometry is already deformed
    half = run_in(folder, chain(folder, "half", 0.05, "initial_state: {from: first_linear.nc}\n"))
    third = run_in(folder, chain(folder, "third", 0.05, "initial_state: {from: half.nc}\n"))
    out["three"] = out["linear"][0], half, third
    return folder, out


@pytest.mark.parametrize("shape", ["linear", "exponential", "three"])
def test_two_stages_are_one_run(staged, shape):
    """(`three`: the stages 0–0.1, 0.1–0.15 and 0.15–0.2 s: the last starts from a file whose
    own start is deformed, so its joints' angles are reckoned from a bent geometry.)"""
    _, out = staged
    one, first, second = out[shape]
    start = 0.15 if shape == "three" else 0.1
    after = one.time.values >= start - 1e-12
    assert after.sum() == second.time.size == (51 if shape == "three" else 101)
    np.testing.assert_allclose(one.time.values[after] - start, second.time.values, rtol=0, atol=1e-12)
    for name in COMPARED:
        reference = one[name].values[after]
        scale = np.abs(one[["vx", "vy"] if name in ("vx", "vy") else [name]].to_array().values).max()
        assert scale > 0, name
        assert np.abs(second[name].values - reference).max() <= TOLERANCE * scale, name
    # the history did something before the last stage (else the comparison proves little)
    damage = first.spring_damage.values[-1]
    assert damage[4] == 1.0 and 0.0 < damage[5] < 1.0
    assert first.spring_plastic_elongation.values[-1, 6] != 0.0


def test_a_spring_broken_in_stage_one_stays_broken(staged):
    _, out = staged
    one, first, second = out["linear"]
    assert first.event_kind.values.tolist().count(2) == 1  # the hanger broke, once
    assert int(first.event_element.values[first.event_kind.values == 2][0]) == 4
    assert np.all(second.spring_force.values[:, 4] == 0.0)
    assert np.all(second.spring_damage.values[:, 4] == 1.0)
    assert second.sizes.get("event", 0) == 0 or 2 not in second.event_kind.values  # not broken again
    # the softening tie starts with its damage of stage 1 (its force follows from it)
    assert second.spring_damage.values[0, 5] == pytest.approx(first.spring_damage.values[-1, 5], rel=1e-12)
    assert second.spring_force.values[0, 5] == pytest.approx(first.spring_force.values[-1, 5], rel=1e-9)


def test_the_start_is_the_files_frame_and_the_stage_time_starts_at_zero(staged):
    folder, out = staged
    _, first, second = out["linear"]
    for name in ("x", "y", "vx", "vy"):
        assert np.array_equal(second[name].values[0], first[name].values[-1]), name
    assert second.time.values[0] == 0.0
    assert second.attrs["fydik_initial_state"] == str(folder / "first_linear.nc")
    assert second.attrs["fydik_initial_state_time"] == pytest.approx(0.1)
    # the rest lengths are the scenario's, not the deformed ones of the file
    assert np.array_equal(second.rest_length.values, first.rest_length.values)


def test_time_t_picks_that_frame_and_refuses_a_time_between_frames_or_outside(staged, tmp_path):
    folder, _ = staged
    for name in ("first_linear.nc",):
        shutil.copy(folder / name, tmp_path / name)
    path = chain(tmp_path, "mid", 0.01, "initial_state: {from: first_linear.nc, time: 0.05}\n")
    loaded = load_file(path)
    first = xr.load_dataset(tmp_path / "first_linear.nc", decode_times=False)
    assert loaded.start.frame == 50 and loaded.start.time == pytest.approx(0.05)
    assert np.array_equal(loaded.start.x, first.x.values[50])
    for time, expected in (
        ("0.0505", "no frame at t = 0.0505 s: the nearest are at 0.05 and 0.051 s"),
        ("0.2", "t = 0.2 s is outside the frames"),
    ):
        bad = chain(tmp_path, "bad", 0.01, f"initial_state: {{from: first_linear.nc, time: {time}}}\n")
        done = cli(tmp_path, "run", str(bad))
        assert done.returncode == 2, done.stderr
        line = bad.read_text().splitlines().index(f"initial_state: {{from: first_linear.nc, time: {time}}}") + 1
        assert expected in done.stderr and f"initial_state.time (line {line})" in done.stderr, done.stderr
        assert "Traceback" not in done.stderr


def test_bad_initial_states_are_refused_with_their_place(staged, tmp_path):
    folder, _ = staged
    shutil.copy(folder / "first_linear.nc", tmp_path / "earlier.nc")
    (tmp_path / "notes.nc").write_text("not a result\n")
    fewer = (
        chain(tmp_path, "fewer", 0.01).read_text().replace("  - {id: s, x: 2 * l, y: -l, mass: m, fixed: [x, y]}\n", "")
    )
    fewer = fewer.replace("  - {id: y, points: [p2, s], function: yielding}\n", "")
    rewired = chain(tmp_path, "rewired", 0.01).read_text().replace("[p3, r], function: soft", "[p2, r], function: soft")
    only_positions = chain(tmp_path, "positions", 0.01, "", "rk4").read_text()
    only_positions = only_positions.replace("every: 10}", "every: 10, variables: [position, rotation, damage]}")
    (tmp_path / "positions.yaml").write_text(only_positions)
    assert cli(tmp_path, "run", "positions.yaml").returncode == 0
    start = "initial_state: {{from: {}}}\n"
    cases = {
        "missing": (chain(tmp_path, "missing", 0.01, start.format("gone.nc")).read_text(), "no such file"),
        "not_a_result": (chain(tmp_path, "nar", 0.01, start.format("notes.nc")).read_text(), "is not a netCDF file"),
        "fewer_points": (
            fewer.replace("solver:", start.format("earlier.nc") + "solver:"),
            "the file has 8 points, the scenario 7",
        ),
        "rewired": (
            rewired.replace("solver:", start.format("earlier.nc") + "solver:"),
            "spring 5 joins points p3, r in the file, p2, r in the scenario",
        ),
        "no_velocity": (
            chain(tmp_path, "nv", 0.01, start.format("positions.nc")).read_text(),
            "has no variable 'vx', which the start needs: run the earlier stage with the output group 'velocity'",
        ),
    }
    for name, (text, expected) in cases.items():
        path = tmp_path / f"{name}.yaml"
        path.write_text(
            text.replace(f"path: {path.stem}.nc", f"path: {name}.nc").replace("name: ", f"name: {name}_", 1)
        )
        done = cli(tmp_path, "run", path.name)
        assert done.returncode == 2, (name, done.stderr)
        assert expected in done.stderr, (name, done.stderr)
        line = next(n for n, text_line in enumerate(text.splitlines(), 1) if text_line.startswith("initial_state:"))
        assert f"initial_state.from (line {line})" in done.stderr, (name, done.stderr)
        assert "Traceback" not in done.stderr
        assert not list(tmp_path.glob(f"{name}*.nc")), name  # nothing written, not even a partial file


def test_the_checkpoint_identity_holds_the_files_content(staged, tmp_path):
    folder, _ = staged
    shutil.copy(folder / "first_linear.nc", tmp_path / "earlier.nc")
    path = chain(tmp_path, "later", 0.01, "initial_state: {from: earlier.nc}\n")
    digest, sections = fingerprint(load_file(path))
    assert sections["initial_state_file"]["value"]["path"] == str(tmp_path / "earlier.nc")
    shutil.copy(folder / "first_exponential.nc", tmp_path / "earlier.nc")  # same path, other content
    changed, _ = fingerprint(load_file(path))
    assert changed != digest
    # a scenario without initial_state keeps its hash (no new section): older checkpoints resume
    plain = chain(tmp_path, "plain", 0.01)
    assert "initial_state" not in fingerprint(load_file(plain))[1]


def test_a_prescribed_coordinate_moves_from_the_files_position(staged, tmp_path):
    """x = x_file + u(t): a prescription is a displacement from the stage's start."""
    folder, _ = staged
    shutil.copy(folder / "first_linear.nc", tmp_path / "earlier.nc")
    text = chain(tmp_path, "moved", 0.01, "initial_state: {from: earlier.nc}\n").read_text()
    text = text.replace(
        "{id: p4, x: 4 * l, y: 0.0, mass: m}",
        "{id: p4, x: 4 * l, y: 0.0, mass: m, prescribed: {y: {type: ramp, duration: 0.01}}}",
    )
    path = tmp_path / "moved.yaml"
    path.write_text(text)
    earlier = xr.load_dataset(tmp_path / "earlier.nc", decode_times=False)
    moved = run_in(tmp_path, path)
    y0 = earlier.y.values[-1, 4]
    np.testing.assert_allclose(moved.y.values[:, 4], y0 + moved.time.values / 0.01, rtol=0, atol=1e-12)


def test_the_example_pair_preloads_statically_then_releases(tmp_path):
    for path in EXAMPLES.glob("*.yaml"):
        shutil.copy(path, tmp_path / path.name)
    for name in ("preload", "release"):
        done = cli(tmp_path, "run", f"{name}.yaml", "-q")
        assert done.returncode == 0, done.stderr
    preload = xr.load_dataset(tmp_path / "preload.nc", decode_times=False)
    release = xr.load_dataset(tmp_path / "release.nc", decode_times=False)
    assert preload.y.values[-1, -1] == pytest.approx(-0.30333, abs=5e-5)  # static_cantilever's equilibrium
    assert np.array_equal(release.y.values[0], preload.y.values[-1])
    stored = float(preload.elastic_energy[-1])
    assert float(release.elastic_energy[0]) == pytest.approx(stored, rel=1e-12)
    total = release.kinetic_energy.values + release.elastic_energy.values
    assert np.abs(total - stored).max() < 1e-4 * stored  # undamped, no load: the preload's energy stays
    tip = release.y.values[:, -1]
    assert tip.max() > 0.25  # it swings through the straight position to the other side


def test_history_laws_are_the_engines():
    assert set(HISTORY_TYPES) == {name for name, code in codes.LAW_CODES.items() if code >= codes.HISTORY}
