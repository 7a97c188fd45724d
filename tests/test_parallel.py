"""The opt-in parallel engine computes what the serial one does, to round-off."""

from __future__ import annotations

from pathlib import Path

import naive
import numpy as np
import pytest
import yaml

from fydik_cli.compile import compile_scene
from fydik_cli.engine.parallel import advance_parallel, evaluate_parallel
from fydik_cli.engine.rhs import evaluate
from fydik_cli.engine.stepper import advance, allocate_work
from fydik_cli.scenario import load_file, load_text
from fydik_cli.solvers import METHODS


def compiled_pair(seed):
    text = yaml.safe_dump(naive.random_network(seed))
    loaded = load_text(text)
    return compile_scene(loaded), compile_scene(loaded, threads=2)


@pytest.mark.parametrize("seed", [0, 3])
def test_parallel_right_hand_side_matches_serial(seed):
    serial, parallel = compiled_pair(seed)
    n = serial.n_points
    rng = np.random.default_rng(seed)
    state = serial.initial_state.copy()
    state[: 2 * n] += rng.normal(scale=0.01, size=2 * n)
    state[2 * n : 4 * n] = rng.normal(size=2 * n)
    results = []
    for compiled, fn in ((serial, evaluate), (parallel, evaluate_parallel)):
        deriv, s = np.zeros_like(state), state.copy()
        angles = np.zeros(compiled.initial_angles.size)
        assert fn(compiled.scene, 0.3, s, deriv, compiled.initial_angles.copy(), angles, np.zeros(n), np.zeros(n)) == 0
        results.append((deriv, angles))
    # the same terms summed in another order: round-off relative to the largest force
    scale = np.abs(results[0][0]).max()
    np.testing.assert_allclose(results[1][0], results[0][0], rtol=0, atol=1e-13 * scale)
    np.testing.assert_array_equal(results[1][1], results[0][1])


def test_parallel_time_loop_matches_serial():
    loaded = load_file(Path(__file__).resolve().parents[1] / "scenarios" / "lattice.yaml")
    serial, parallel = compile_scene(loaded), compile_scene(loaded, threads=2)
    tableau = METHODS["rk4"]
    finals = []
    for compiled, fn in ((serial, advance), (parallel, advance_parallel)):
        state, committed = compiled.initial_state.copy(), compiled.initial_angles.copy()
        work, stages = allocate_work(state.size, compiled.n_points, committed.size, tableau.stages)
        frames = [np.zeros(2), np.zeros((2, 0))] + [np.zeros((2, 0))] * 6
        h = compiled.step
        status = fn(
            compiled.scene,
            tableau.a,
            tableau.b,
            tableau.c,
            state,
            committed,
            work,
            stages,
            0,
            200,
            h,
            200 * h,
            200,
            200,
            *frames,
        )
        assert status[0] == 0
        finals.append(state)
    np.testing.assert_allclose(finals[1], finals[0], rtol=0, atol=1e-11 * np.abs(finals[0]).max())


def test_run_with_threads_matches_serial_run(tmp_path):
    """`solver.threads: 2` (or `fydik run --threads 2`) runs the parallel engine end to end."""
    import fydik_cli as fydik

    path = Path(__file__).resolve().parents[1] / "scenarios" / "lattice.yaml"
    serial = fydik.run(load_file(path, ["solver.end_time=0.3"]), tmp_path / "serial.nc")
    parallel = fydik.run(load_file(path, ["solver.end_time=0.3", "solver.threads=2"]), tmp_path / "parallel.nc")
    assert parallel.compiled.scene.buffer_x.shape[0] == 2
    with fydik.open_result(serial.path) as a, fydik.open_result(parallel.path) as b:
        for name in ("x", "y", "vx", "vy"):
            np.testing.assert_allclose(b[name].values, a[name].values, rtol=0, atol=1e-12)
