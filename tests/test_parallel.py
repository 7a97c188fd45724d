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
from fydik_cli.engine.scene import new_frames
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
        frames = new_frames(2)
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
            frames,
            0,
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


def spring_grids(side: int) -> str:
    """Two separate grids of points joined by linear springs, without loads, gravity or
    damping, the springs of each grid one half of the spring list: each part of the
    parallel engine then sums the forces of one grid in the serial order (onto zero point
    forces), and the two engines' right-hand sides agree bit for bit."""
    points, springs = [], []
    for g in range(2):

        def name(i, j, g=g):
            return f"g{g}_{i}_{j}"

        for i in range(side):
            for j in range(side):
                points.append(
                    {
                        "id": name(i, j),
                        "x": float(i + (side + 1) * g),
                        "y": float(j),
                        "mass": 1.0 + 0.1 * ((i * 7 + j * 3 + g) % 5),
                        "velocity": [0.05 * ((i + 2 * j + g) % 3 - 1), 0.03 * ((2 * i + j) % 5 - 2)],
                    }
                )
                for di, dj in ((1, 0), (0, 1), (1, 1)):
                    if i + di < side and j + dj < side:
                        springs.append(
                            {
                                "points": [name(i, j), name(i + di, j + dj)],
                                "function": {"type": "linear", "k": 100.0 + 10 * ((i + j + g) % 4)},
                            }
                        )
        points[side * side * g]["fixed"] = ["x", "y"]
    return yaml.safe_dump(
        {
            "name": "grids",
            "points": points,
            "springs": springs,
            "solver": {"method": "rk4", "step": 1e-3, "end_time": 0.2},
            "output": {"every": 7},
        }
    )


def test_parallel_loop_copies_agree_bit_for_bit_with_the_serial_loops():
    """engine/parallel.py keeps copies of stepper.advance and guard.guarded_advance (numba's
    cache allows no other way, see there): on a scene whose right-hand side both engines sum
    in the same order, the copies take the same steps, record the same frames and guard
    the same way, bit for bit."""
    from fydik_cli.engine.guard import guarded_advance, new_guard
    from fydik_cli.engine.parallel import guarded_advance_parallel

    loaded = load_text(spring_grids(5))
    serial, parallel = compile_scene(loaded), compile_scene(loaded, threads=2)
    assert parallel.scene.buffer_x.shape[0] == 2
    for method in ("rk4", "heun"):
        tableau = METHODS[method]
        results = []
        for compiled, fn, guarded in (
            (serial, advance, guarded_advance),
            (parallel, advance_parallel, guarded_advance_parallel),
        ):
            n = compiled.total_steps
            outcome = []
            for with_guard in (False, True):
                state, committed = compiled.initial_state.copy(), compiled.initial_angles.copy()
                work, stages = allocate_work(state.size, compiled.n_points, committed.size, tableau.stages)
                frames = new_frames(
                    compiled.n_frames, state=4 * compiled.n_points, spring_force=len(compiled.spring_ids), energy=6
                )
                common = (compiled.scene, tableau.a, tableau.b, tableau.c, state, committed, work, stages)
                tail = (0, n, compiled.step, compiled.end_time, n, compiled.every, frames)
                if with_guard:
                    guard = new_guard(1.0, 1e6, 1.0, 5)
                    status = guarded(*common, guard, *tail)
                    outcome.append(guard)
                else:
                    status = fn(*common, *tail, 0)
                assert status[0] == 0 and status[2] == compiled.n_frames - 1, status
                outcome += [np.array(status), state, *frames]
            results.append(outcome)
        for mine, theirs in zip(results[1], results[0]):
            np.testing.assert_array_equal(mine, theirs)


def test_parallel_loop_copies_are_the_serial_loops_but_for_the_right_hand_side():
    """The copies differ from their originals only by the parallel right-hand side and
    combination (and their names and docstrings): a change to one loop must be made to both."""
    import ast
    import inspect
    import textwrap

    from fydik_cli.engine import guard, parallel, stepper

    def body(fn, substitutions=()):
        tree = ast.parse(textwrap.dedent(inspect.getsource(fn.py_func)))
        function = tree.body[0]
        statements = function.body[1:]  # without the docstring
        text = "\n".join(ast.unparse(s) for s in statements)
        args = ast.unparse(function.args)
        for old, new in substitutions:
            text = text.replace(old, new)
        return args, text

    to_parallel = (
        ("evaluate_here(", "evaluate_parallel("),
        ("evaluate(", "evaluate_parallel("),
        ("advance(", "advance_parallel("),
    )
    combine = ("combine(state, stages, a[s], h, stage_state)", "combine(state, stages, b, h, state)")
    serial_args, serial_text = body(stepper.advance, to_parallel)
    for call in combine:
        serial_text = serial_text.replace(
            call, call.replace("combine(", "combine_parallel(")[:-1] + ", sc.buffer_x.shape[0])"
        )
    assert (serial_args, serial_text) == body(parallel.advance_parallel)
    assert body(guard.guarded_advance, to_parallel) == body(parallel.guarded_advance_parallel)
