"""Time to an equilibrium: the static analysis against damped dynamic relaxation.

    python benchmarks/static.py [--sizes 10 40 160] [--residual 1e-8]

The scene: the large-deflection cantilever of tests/test_verification.py (`elastica_text`:
N links, EI = 1, EA = 1000, mu = 1, L = 1) under its tip load P L^2 / EI = 1.

- static: `solver.method: static`, one load step to the full load (Newton from the straight
  beam), `solver.tolerance` small enough that the largest unbalance is below the residual
  asked times P (the criterion is relative to the largest force, ~ P N: residual / (4 N)).
- dynamic: rk4 at h = 2.5 / omega_max (the scene's own step), mass-proportional damping
  critical for the lowest mode, c = 2 omega_1 (omega_1 = 1.8751^2 sqrt(EI / (mu L^4)), the
  beam's), the load applied at once. Every mode then decays at least as exp(-omega_1 t).
  Its time to equilibrium is the wall time of the run up to the first frame whose largest
  unbalanced force on a free dof is at most the residual times P (frames every 20 steps;
  the run's wall time scaled by that frame's share of the steps: the steps cost alike).

The lattice case (`--lattice 100`, 0 to leave it out): benchmarks/lattice_scenario.py's
100 x 100 lattice (bottom row held, axis springs k = 100, diagonals 50, bending 10, unit
masses) under a shear load Q = 0.1 N in x on each point of its top row, to a largest
unbalance of the residual times Q. static: one load step, `solver.tolerance` the residual
times Q over the total load (the force scale is at most that: checked). dynamic: rk4 at
the scene's step, mass-proportional damping c = 2 omega_1 with omega_1 the lattice's lowest
natural frequency (fydik_cli.modes.natural_modes), the load at once.

Both are timed after a warm-up run (numba's compile and cache load excluded); the best of
`--repeat` runs. The unbalance of a dynamic frame is the engine's own force evaluation at
its positions (fydik_cli.static.Equilibrium.forces), as the static analysis measures it.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from pathlib import Path

import numpy as np
import xarray as xr

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from test_verification import elastica_text  # noqa: E402

sys.path.insert(0, str(ROOT / "benchmarks"))
from lattice_scenario import lattice_data  # noqa: E402

import fydik_cli as fydik  # noqa: E402
from fydik_cli.compile import compile_scene  # noqa: E402
from fydik_cli.engine.stepper import allocate_work  # noqa: E402
from fydik_cli.static import Equilibrium  # noqa: E402

LOAD = 1.0  # P L^2 / EI
OMEGA_1 = 1.8751**2  # sqrt(EI / (mu L^4)) = 1


def run(text: str, overrides: list[str], repeat: int):
    return run_loaded(fydik.load_text(text, ["parameters.load_parameter=1.0", *overrides]), repeat)


def run_loaded(loaded, repeat: int):
    best = None
    with tempfile.TemporaryDirectory() as folder:
        for _ in range(repeat):
            result = fydik.run(loaded, Path(folder) / "out.nc")
            best = result if best is None or result.wall_time < best.wall_time else best
        return loaded, best, xr.load_dataset(best.path, decode_times=False)


def largest_unbalance(loaded, ds) -> np.ndarray:
    """max |F| over the free dofs at each frame's positions, at its time."""
    compiled = compile_scene(loaded)
    solver = Equilibrium(compiled, 1e-9, 1)
    n = compiled.n_points
    work, _ = allocate_work(compiled.initial_state.size, n, compiled.initial_angles.size, 1)
    state = compiled.initial_state.copy()
    out = np.empty(ds.sizes["time"])
    for f in range(ds.sizes["time"]):
        state[:n], state[n : 2 * n] = ds.x.values[f], ds.y.values[f]
        total, _ = solver.forces(float(ds.time.values[f]), state, compiled.initial_angles.copy(), work)
        out[f] = np.abs(total[solver.free]).max()
    return out


def measure(N: int, residual: float, repeat: int) -> tuple[float, float, int, float]:
    text = elastica_text(N)
    # the criterion is relative to the largest force, the joints' couples M / l <= P N: a
    # tolerance of residual / (4 N) keeps the unbalance below residual x P (checked below)
    tolerance = residual / (4 * N)
    static_overrides = ["solver.method=static", "solver.step=1", "solver.end_time=1", f"solver.tolerance={tolerance!r}"]
    run(text, static_overrides, 1)  # warm-up
    loaded, result, ds = run(text, static_overrides, repeat)
    static_seconds = result.wall_time
    static_residual = float(largest_unbalance(loaded, ds)[-1]) / LOAD
    assert static_residual <= residual, static_residual
    # dynamic: the load at once (a constant load), critically damped lowest mode
    end = 1.5 * math.log(1.0 / residual) / OMEGA_1 + 2.0
    dynamic_overrides = [
        f"parameters.c={2 * OMEGA_1!r}",
        f"solver.end_time={end!r}",
        "output.every=20",
        "output.variables=[position]",
    ]
    text_now = text.replace("time: {type: ramp, duration: 1.0}", "time: {type: constant, value: 1.0}")
    assert text_now != text
    run(text_now, dynamic_overrides, 1)  # warm-up
    loaded, result, ds = run(text_now, dynamic_overrides, repeat)
    unbalance = largest_unbalance(loaded, ds) / LOAD
    below = unbalance <= residual
    settled = np.flatnonzero(~below)
    first = settled[-1] + 1 if settled.size else 0
    if first >= below.size:
        raise SystemExit(f"N = {N}: the dynamic run did not reach {residual:g} by t = {end:g} s")
    share = float(ds.time.values[first]) / float(ds.time.values[-1])
    return static_seconds, result.wall_time * share, result.steps, float(ds.time.values[first])


SHEAR = 0.1
"""The lattice's load on each top point (N, in x)."""


def lattice_case(n: int, **solver) -> dict:
    """The benchmark lattice, its top row loaded in shear instead of moved, with `solver`."""
    data = lattice_data(n, n, damping=False)
    for point in data["points"][-n:]:
        point.pop("velocity", None)
    data["loads"] = [{"point": point["id"], "force": [SHEAR, 0.0]} for point in data["points"][-n:]]
    data["solver"] = solver
    static = solver["method"] == "static"
    data["output"] = {"every": solver.pop("every", 1), "variables": ["position", "static"] if static else ["position"]}
    return data


def measure_lattice(n: int, residual: float, repeat: int) -> tuple[float, int, float, int, float, float]:
    """(static seconds, its iterations, dynamic seconds to the residual, its steps, the time
    it settled at, omega_1) on the n x n lattice."""
    from fydik_cli.modes import natural_modes
    from fydik_cli.stability import estimate

    total = SHEAR * n
    static = fydik.load_data(
        lattice_case(n, method="static", step=1.0, end_time=1.0, tolerance=residual * SHEAR / total)
    )
    run_loaded(static, 1)  # warm-up
    _, result, ds = run_loaded(static, repeat)
    static_residual = float(largest_unbalance(static, ds)[-1]) / SHEAR
    assert static_residual <= residual, static_residual
    iterations = int(ds.static_iterations.values[-1])
    compiled = compile_scene(static)
    omega_1 = float(natural_modes(compiled, 1, "sparse").angular_frequency[0])
    probe = lattice_case(n, method="rk4", step=1.0, end_time=1.0)
    probe["damping"] = {"c": 2 * omega_1}
    step = 0.9 * estimate(compile_scene(fydik.load_data(probe))).step  # just inside the stable step
    end = 1.5 * math.log(1.0 / residual) / omega_1
    every = 20
    dynamic_data = lattice_case(
        n, method="rk4", step=step, end_time=every * step * math.ceil(end / (every * step)), every=every
    )
    dynamic_data["damping"] = {"c": 2 * omega_1}
    dynamic = fydik.load_data(dynamic_data)
    run_loaded(dynamic, 1)  # warm-up
    _, result_dynamic, ds = run_loaded(dynamic, repeat)
    unbalance = largest_unbalance(dynamic, ds) / SHEAR
    below = unbalance <= residual
    settled = np.flatnonzero(~below)
    first = settled[-1] + 1 if settled.size else 0
    if first >= below.size:
        raise SystemExit(f"lattice {n}: the dynamic run did not reach {residual:g} by t = {ds.time.values[-1]:g} s")
    share = float(ds.time.values[first]) / float(ds.time.values[-1])
    return (
        result.wall_time,
        iterations,
        result_dynamic.wall_time * share,
        result_dynamic.steps,
        float(ds.time.values[first]),
        omega_1,
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="*", default=[10, 40, 160])
    parser.add_argument("--residual", type=float, default=1e-8)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--lattice", type=int, default=100, help="the lattice's points per side (0: leave it out)")
    args = parser.parse_args()
    print(f"cantilever, P L^2 / EI = {LOAD:g}, equilibrium to a largest unbalance of {args.residual:g} P")
    print(f"{'N':>5} {'static (s)':>11} {'dynamic (s)':>12} {'dynamic steps':>14} {'settled at (s)':>15} {'ratio':>8}")
    for N in args.sizes:
        static_seconds, dynamic_seconds, steps, settled = measure(N, args.residual, args.repeat)
        print(
            f"{N:>5} {static_seconds:>11.4f} {dynamic_seconds:>12.4f} {steps:>14,} {settled:>15.2f} "
            f"{dynamic_seconds / static_seconds:>8.1f}"
        )
    if args.lattice:
        n = args.lattice
        static_seconds, iterations, dynamic_seconds, steps, settled, omega_1 = measure_lattice(
            n, args.residual, args.repeat
        )
        print(f"lattice {n} x {n}, shear {SHEAR:g} N on each top point, to {args.residual:g} of it")
        print(f"  static {static_seconds:.3f} s ({iterations} Newton iterations)")
        print(
            f"  dynamic {dynamic_seconds:.3f} s ({steps:,} steps in the whole run, omega_1 = {omega_1:.4g} rad/s, "
            f"settled at {settled:.1f} s), ratio {dynamic_seconds / static_seconds:.1f}"
        )


if __name__ == "__main__":
    main()
