"""Support reactions (output group `reaction`): the force the supports and prescribed motions
exert on each point, checked against closed forms, the springs' own forces, the supports'
work and statics; and the metrics that sum them over a selection."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import fydik_cli as fydik

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"


def test_the_oscillators_anchor_holds_the_spring_and_the_free_mass_has_none():
    """The anchor is held: its reaction is minus the spring's pull on it, R_x = −k (x − L)
    (spring_force, tension positive), at every frame to round-off; and since the engine's
    x(t) is the exact L + A cos(omega t) to RK4's ~4e-11 m (the scenario's comment), R_x =
    −k A cos(omega t) to k·1e-10 N. Nothing else has a reaction."""
    ds = fydik.simulate(fydik.load_file(SCENARIOS / "oscillator.yaml"))
    k, amplitude, omega = 4 * np.pi**2, 0.1, 2 * np.pi
    rx, ry = ds.reaction_x.values, ds.reaction_y.values
    assert ds.reaction_x.attrs["units"] == "N" and ds.reaction_x.dims == ("time", "point")
    np.testing.assert_allclose(rx[:, 0], -ds.spring_force.values[:, 0], rtol=0, atol=1e-14 * k)
    np.testing.assert_allclose(rx[:, 0], -k * amplitude * np.cos(omega * ds.time.values), rtol=0, atol=k * 1e-10)
    assert np.all(ry[:, 0] == 0.0)  # the spring stays on the x axis: the y support carries nothing
    assert np.all(rx[:, 1] == 0.0) and np.all(ry[:, 1] == 0.0)  # the mass is free


def test_the_supports_work_is_the_integral_of_their_reactions_power():
    """support_work = ∫ Σ R·v dt over the prescribed axes, here a clamp shaken vertically
    under damping, gravity and a load. The engine integrates the power with RK4 (error
    O(h^4)); the frames (every step) give the trapezoid rule, error O(h^2): on the frames
    of every step and of every other step (Richardson) its own error is about a third of
    their difference, so the two must agree to that (with a factor 2 to spare)."""
    loaded = fydik.load_file(
        SCENARIOS / "verification" / "energy_balance.yaml",
        ["output.every=1", "output.variables=[velocity, reaction, energy]", "solver.end_time=0.5"],
    )
    ds = fydik.simulate(loaded)
    t = ds.time.values
    power = (ds.reaction_x.values * ds.vx.values + ds.reaction_y.values * ds.vy.values).sum(axis=1)
    fine = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(t))])
    coarse = np.concatenate([[0.0], np.cumsum(0.5 * (power[2::2] + power[:-2:2]) * np.diff(t[::2]))])
    work = ds.support_work.values
    richardson = np.abs(fine[::2][: coarse.size] - coarse) / 3
    assert np.abs(work).max() > 1e-3  # the shaking does work
    assert np.all(np.abs(work[::2][: coarse.size] - fine[::2][: coarse.size]) <= 2 * richardson + 1e-15)
    moving = ds.point_id.values.tolist().index("clamp")
    assert np.abs(ds.reaction_y.values[:, moving]).max() > 0.1


def test_the_press_reaction_is_the_springs_pull_plus_the_points_inertia_and_damping():
    """Three-point bending: the press drives the top-middle points at a prescribed vy, so
    its reaction on them is m (a_y + c v_y) minus the springs' pull on them (the lattice's
    only other force), point by point and exactly (the pull computed here from the
    spring forces and positions in the file). After the ramp a_y = 0."""
    sys.path.insert(0, str(ROOT / "scripts"))
    from plot_three_point_bending import load_deflection

    loaded = fydik.load_file(
        SCENARIOS / "studies" / "three_point_bending.yaml",
        ["parameters.a=0.02", "solver.step=5e-6", "output.every=100", "solver.end_time=4e-3"],
    )
    ds = fydik.simulate(loaded)
    _, load, middle = load_deflection(ds)
    ends = ds.spring_points.values
    x, y, force = ds.x.values, ds.y.values, ds.spring_force.values
    pull = np.zeros((ds.sizes["time"], ds.sizes["point"]))
    dx, dy = x[:, ends[:, 1]] - x[:, ends[:, 0]], y[:, ends[:, 1]] - y[:, ends[:, 0]]
    fy = force * dy / np.hypot(dx, dy)  # tension pulls the first point towards the second
    np.add.at(pull.T, ends[:, 0], fy.T)
    np.add.at(pull.T, ends[:, 1], -fy.T)
    late = ds.time.values > 2.0e-3  # after the ramp t1
    mass, c = ds.mass.values[middle], 1000.0
    expected = mass * c * ds.vy.values[:, middle] - pull[:, middle]
    scale = np.abs(pull[:, middle]).max()
    np.testing.assert_allclose(ds.reaction_y.values[late][:, middle], expected[late], rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(load, -ds.reaction_y.values[:, middle].sum(axis=1))  # the script's load P
    assert load.max() > 100.0


def test_a_summed_reaction_metric_gives_the_statics_of_the_simply_supported_beam(tmp_path):
    """The example's metrics: each support carries half the load and weight, w L / 2 (w =
    q + mu g), and together w L; the beam has settled to ~1e-9 of the static state by the
    end (its comment), so 1e-6 relative is generous. Through `fydik run` as users run it."""
    target = tmp_path / "beam.nc"
    done = subprocess.run(
        [sys.executable, "-m", "fydik_cli", "run", str(SCENARIOS / "simply_supported.yaml"), "-o", str(target)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    w, span = 10.0 + 2.0 * 9.81, 2.0
    with fydik.open_result(target) as ds:
        assert float(ds.support_total) == pytest.approx(w * span, rel=1e-6)
        assert float(ds.left_support) == pytest.approx(w * span / 2, rel=1e-6)
        assert ds.support_total.attrs["long_name"] == "final of the sum of reaction_y over all points"
        total = ds.reaction_y.values[-1].sum()
    assert float(total) == pytest.approx(w * span, rel=1e-6)
    line = next(line for line in done.stderr.splitlines() if line.split()[:1] == ["support_total"])
    assert float(line.split()[1]) == pytest.approx(w * span, rel=1e-5)


CHAIN = """
name: chain
points:
  - {id: a, x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {id: b, x: 1, y: 0, mass: 1}
  - {id: c, x: 2, y: 0, mass: 1, fixed: [y]}
springs:
  - {id: s1, points: [a, b], function: {type: linear, k: 100}}
  - {id: s2, points: [b, c], function: {type: linear, k: 100}}
gravity: [0, -9.81]
solver: {method: rk4, step: 1.0e-3, end_time: 0.01}
"""


@pytest.mark.parametrize(
    "metric, message",
    [
        ("{name: m, variable: load_work, reduce: final, sum: true}", "nothing to sum"),
        ("{name: m, variable: spring_force, at: [s1, s2], reduce: final}", "with sum: true, a list of ids"),
        ("{name: m, variable: spring_force, at: [s1, s9], reduce: final, sum: true}", "unknown spring 's9'"),
        ("{name: m, variable: reaction_y, at: [a, zz], reduce: final, sum: true}", "zz"),
        ("{name: reaction_y, variable: reaction_y, reduce: final, sum: true}", "name of a variable"),
        ("{name: m, variable: reaction_y, reduce: final}", "needs 'at'"),
    ],
)
def test_bad_summed_metrics_are_refused_with_their_place(tmp_path, metric, message):
    path = tmp_path / "chain.yaml"
    path.write_text(CHAIN + f"metrics:\n  - {metric}\n")
    done = subprocess.run(
        [sys.executable, "-m", "fydik_cli", "validate", str(path)], capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 2, done.stdout + done.stderr
    assert message in done.stderr and "metrics" in done.stderr and "Traceback" not in done.stderr, done.stderr


def test_summed_metrics_over_a_list_a_selection_and_everything(tmp_path):
    """Sums of the chain's reactions: over the listed points, over a region and over all
    points, and a sum of spring forces over a list, against the file's own columns."""
    metrics = """metrics:
  - {name: both_y, variable: reaction_y, at: [a, c], reduce: final, sum: true}
  - {name: region_y, variable: reaction_y, at: {region: {x: [-0.5, 1.5]}}, reduce: max, sum: true}
  - {name: all_y, variable: reaction_y, reduce: mean, sum: true}
  - {name: forces, variable: spring_force, at: [s1, s2], reduce: max_abs, sum: true}
"""
    path = tmp_path / "chain.yaml"
    path.write_text(CHAIN + metrics)
    result = fydik.run(fydik.load_file(path), tmp_path / "chain.nc")
    with fydik.open_result(result.path) as ds:
        ry = ds.reaction_y.values
        assert float(ds.both_y) == pytest.approx(ry[-1, [0, 2]].sum(), rel=1e-12)
        assert float(ds.region_y) == pytest.approx(ry[:, [0, 1]].sum(axis=1).max(), rel=1e-12)
        assert float(ds.all_y) == pytest.approx(ry.sum(axis=1).mean(), rel=1e-12)
        assert float(ds.forces) == pytest.approx(np.abs(ds.spring_force.values.sum(axis=1)).max(), rel=1e-12)
        assert ds.region_y.attrs["long_name"] == "max of the sum of reaction_y over points a, b"
