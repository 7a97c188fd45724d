"""Predicted against measured stable steps, for every method, on a chain and on the
benchmark lattice.

    python benchmarks/stability.py [--lattice 32] [--steps 4000] [--methods rk4 verlet ...]

Prediction: fydik_cli.stability (Gershgorin bound on the highest frequency at the initial
state times the method's stability limit). Measurement: bisection on the step for the
largest h at which a run of N steps stays bounded, from random initial velocities on
every free point (so that the highest modes are excited; seeded). A run counts as
unstable if its state becomes non-finite or its stored energy (kinetic + elastic) in the
last quarter of the run exceeds twice its largest value in the first quarter (the
engine's blow-up stop is off while measuring). dopri5 is measured as a fixed-step method (rtol = atol = 1e6:
no step is ever rejected, every step is the nominal one); used adaptively, its error
control keeps it stable at any nominal step.

Each scene is run undamped and with damping c = 0.2 omega_bound (a damping ratio of 0.1
on the highest mode): undamped, euler, modified_euler and heun are never stable, and the
table says so (and checks that the energy grows at a step far below the other methods'
limits); with damping they have a limit too.

A finite run can only detect growth faster than ~10/N per step, so the measured limit is
slightly above the true one (most visibly for dopri5, whose amplification exceeds 1 by
only ~1e-5 just past its imaginary-axis limit y = 1.0): a conservative prediction must lie
below the measurement.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time
from pathlib import Path

import numpy as np
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))

from lattice_scenario import lattice_data  # noqa: E402

from fydik_cli.compile import compile_scene  # noqa: E402
from fydik_cli.engine.guard import G_E0, G_FACTOR  # noqa: E402
from fydik_cli.runner import Frames, _Integrator  # noqa: E402
from fydik_cli.scenario import load_text  # noqa: E402
from fydik_cli.solvers import METHODS  # noqa: E402
from fydik_cli.stability import estimate  # noqa: E402

NEVER = ("euler", "modified_euler", "heun")


def chain_data(n: int = 30) -> dict:
    """A clamped cantilever of n segments, l = 0.1 m, EA = 1e4 N, EI = 10 N m^2, masses
    alternating 0.1 and 0.2 kg (so no two modes are alike)."""
    l = 0.1
    points = [
        {"id": "c", "x": -l, "y": 0.0, "mass": 0.1, "fixed": ["x", "y"]},
        {"id": 0, "x": 0.0, "y": 0.0, "mass": 0.1, "fixed": ["x", "y"]},
    ]
    points += [{"id": i, "x": i * l, "y": 0.0, "mass": 0.1 if i % 2 else 0.2} for i in range(1, n + 1)]
    springs = [{"id": "s0", "points": ["c", 0], "function": "axial"}]
    springs += [{"id": f"s{i}", "points": [i - 1, i], "function": "axial"} for i in range(1, n + 1)]
    rotational = [{"springs": [f"s{i}", f"s{i + 1}"], "function": "bending"} for i in range(n)]
    return {
        "name": "chain",
        "functions": {"axial": {"type": "linear", "k": 1e4 / l}, "bending": {"type": "linear", "k": 10.0 / l}},
        "points": points,
        "springs": springs,
        "rotational_springs": rotational,
        "solver": {"method": "rk4", "step": 1e-5, "end_time": 1.0},
    }


def compiled_scene(data: dict, damping: float | None):
    """Validate and compile scenario data (through YAML, as a file would be)."""
    data = dict(data)
    data.pop("damping", None)
    if damping:
        data["damping"] = {"c": damping}
    return compile_scene(load_text(yaml.safe_dump(data, sort_keys=False)))


def with_method(compiled, method: str):
    tolerances = {"rtol": 1e6, "atol": 1e6} if method == "dopri5" else {}
    return dataclasses.replace(compiled, method=method, **tolerances)


def perturbed(compiled, rng, scale: float):
    """Random velocities (normal, `scale` m/s) on every point."""
    n = compiled.n_points
    state = compiled.initial_state.copy()
    state[2 * n : 4 * n] += rng.normal(scale=scale, size=2 * n)
    return dataclasses.replace(compiled, initial_state=state)


def bounded(compiled, h: float, steps: int) -> bool:
    """True if `steps` steps of size h stay bounded: no non-finite state, and the stored
    energy (kinetic + elastic) of the last quarter of the run stays below twice its
    largest value in the first quarter (the engine's own blow-up stop is switched off, so
    that the bounded-but-marginal runs next to the limit count as stable)."""
    every = max(1, steps // 40)
    c = dataclasses.replace(compiled, step=h, end_time=steps * h, total_steps=steps, every=every)
    integrator = _Integrator(c)
    integrator.guard[G_FACTOR] = math.inf
    frames = Frames(c, ["energy"], steps // every + 2)
    status, _, recorded, _ = integrator.advance(0, steps, frames)
    if status != 0:
        return False
    stored = frames.record.energy[:recorded, 0] + frames.record.energy[:recorded, 1]
    if not np.all(np.isfinite(stored)):
        return False
    quarter = max(1, recorded // 4)
    first = max(integrator.guard[G_E0], stored[:quarter].max())
    return bool(stored[-quarter:].max() <= 2.0 * first)


def measure_limit(compiled, predicted: float, steps: int) -> float:
    lo, hi = 0.5 * predicted, 2.0 * predicted
    for _ in range(30):
        if bounded(compiled, lo, steps):
            break
        hi, lo = lo, lo / 2
    for _ in range(30):
        if not bounded(compiled, hi, steps):
            break
        lo, hi = hi, hi * 2
    while hi / lo > 1.002:
        mid = math.sqrt(lo * hi)
        if bounded(compiled, mid, steps):
            lo = mid
        else:
            hi = mid
    return lo


def grows(compiled, h: float, steps: int) -> float:
    """Stored energy after `steps` steps of h over the initial one (> 1: the method pumps energy)."""
    c = dataclasses.replace(compiled, step=h, end_time=steps * h, total_steps=steps, every=steps)
    integrator = _Integrator(c)
    integrator.guard[G_FACTOR] = math.inf  # measure only, never stop
    frames = Frames(c, ["energy"], 4)
    integrator.advance(0, steps, frames)
    return float((frames.record.energy[0, 0] + frames.record.energy[0, 1]) / integrator.guard[G_E0])


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--lattice", type=int, default=32, help="lattice size n (n x n points)")
    parser.add_argument("--chain", type=int, default=30, help="chain segments")
    parser.add_argument("--steps", type=int, default=4000, help="steps per trial run")
    parser.add_argument("--methods", nargs="*", default=list(METHODS))
    args = parser.parse_args(argv)
    rng = np.random.default_rng(1)
    scenes = {
        f"chain {args.chain}": chain_data(args.chain),
        f"lattice {args.lattice}x{args.lattice}": lattice_data(args.lattice, args.lattice),
    }
    rows = []
    omegas = {}
    started = time.perf_counter()
    print(
        f"{'scene':<16} {'damping c':>10} {'method':<15} {'predicted h':>12} {'measured h':>12} "
        f"{'measured/predicted':>19}"
    )
    for scene, data in scenes.items():
        omega = estimate(compiled_scene(data, None), "rk4").omega_max
        omegas[scene] = omega
        for damping in (None, 0.2 * omega):
            base = perturbed(compiled_scene(data, damping), rng, 0.01)
            for method in args.methods:
                compiled = with_method(base, method)
                predicted = estimate(compiled).step
                label = f"{damping:.4g}" if damping else "0"
                if predicted == 0.0:
                    h = 0.1 * 2 / omega
                    growth = grows(compiled, h, args.steps)
                    print(
                        f"{scene:<16} {label:>10} {method:<15} {'never':>12} {'never':>12} "
                        f"   (energy x{growth:.3g} in {args.steps} steps at h = {h:.2g})",
                        flush=True,
                    )
                    rows.append((scene, damping, method, predicted, None, growth))
                    continue
                measured = measure_limit(compiled, predicted, args.steps)
                ratio = measured / predicted
                flag = "" if 1.0 <= ratio <= 2.0 else "   <-- outside [1, 2]"
                print(
                    f"{scene:<16} {label:>10} {method:<15} {predicted:>12.4g} {measured:>12.4g} {ratio:>19.3f}{flag}",
                    flush=True,
                )
                rows.append((scene, damping, method, predicted, measured, ratio))
    print(
        f"({time.perf_counter() - started:.0f} s; {args.steps} steps per trial; highest frequency bounds: "
        + ", ".join(f"{s}: {w:.4g} rad/s" for s, w in omegas.items())
        + ")"
    )
    bad = [r for r in rows if r[4] is not None and not 1.0 <= r[5] <= 2.0]
    bad += [r for r in rows if r[4] is None and not r[5] > 1]
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
