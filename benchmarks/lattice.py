"""fydik against the hand-written C reference on the benchmark lattice (../shared/bench).

Builds the lattice scenario through fydik's own scenario path (pydantic validation,
cross-reference checks, compilation), builds and runs the C code in the same run, and
prints markdown tables: ns per point per RK4 step for both and their ratio (median of
alternating pairs), agreement of the final states, ns per spring and per rotational
spring evaluation, what a scene without rotational springs or damping costs, and a
vectorised numpy implementation for scale.

    python benchmarks/lattice.py                 # sizes 10, 32, 100, 316
    python benchmarks/lattice.py --sizes 10 32 --pairs 3
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from lattice_scenario import lattice_data  # noqa: E402

from fydik_cli.compile import compile_scene  # noqa: E402
from fydik_cli.engine.scene import new_frames  # noqa: E402
from fydik_cli.scenario.loader import LoadedScenario  # noqa: E402
from fydik_cli.scenario.models import Scenario  # noqa: E402
from fydik_cli.scenario.topology import resolve  # noqa: E402
from fydik_cli.solvers import METHODS  # noqa: E402

BENCH = Path(__file__).resolve().parents[2] / "shared" / "bench"
H = 1e-3
TARGET_SECONDS = 0.4  # per timed run


def scene(nx: int, steps: int, **variant):
    """Validate and compile the lattice exactly as `fydik run` would."""
    started = time.perf_counter()
    data = lattice_data(nx, nx, step=H, end_time=steps * H, **variant)
    scenario = Scenario.model_validate(data)
    topology, problems = resolve(scenario)
    assert not problems, problems
    compiled = compile_scene(LoadedScenario(scenario, topology, {}, ""))
    return compiled, time.perf_counter() - started


def fydik_run(compiled, steps: int, threads: int = 1):
    """Seconds for `steps` RK4 steps of the compiled time loop, and the final state."""
    from fydik_cli.engine.stepper import advance, allocate_work

    tableau = METHODS["rk4"]
    state = compiled.initial_state.copy()
    committed = compiled.initial_angles.copy()
    work, stages = allocate_work(state.size, compiled.n_points, committed.size, tableau.stages)
    frames = new_frames(2)
    started = time.perf_counter()
    status = advance(
        compiled.scene,
        tableau.a,
        tableau.b,
        tableau.c,
        state,
        committed,
        work,
        stages,
        0,
        steps,
        H,
        steps * H,
        steps,
        steps,
        frames,
        0,
    )
    elapsed = time.perf_counter() - started
    assert status[0] == 0, status
    return elapsed, state


def c_build(folder: Path) -> Path:
    binary = folder / "lattice"
    subprocess.run(["gcc", "-O3", "-march=native", "-o", str(binary), str(BENCH / "lattice.c"), "-lm"], check=True)
    return binary


def c_run(binary: Path, nx: int, steps: int, out: Path | None = None) -> float:
    args = [str(binary), "run", str(nx), str(nx), repr(H), str(steps), "1"] + ([str(out)] if out else [])
    text = subprocess.run(args, capture_output=True, text=True, check=True).stdout
    return float(text.split("time_s=")[1].split()[0])


def c_kernels(binary: Path, nx: int) -> tuple[float, float]:
    text = subprocess.run(
        [str(binary), "kern", str(nx), str(nx), "100"], capture_output=True, text=True, check=True
    ).stdout
    spring = float(text.split("ns_per_spring median=")[1].split()[0])
    rot = float(text.split("ns_per_rot median=")[1].split()[0])
    return spring, rot


def fydik_kernels(nx: int, reps: int = 30) -> dict[str, float]:
    """Median seconds of one right-hand-side evaluation, per scene variant."""
    from numba import njit

    from fydik_cli.engine.rhs import evaluate

    @njit(cache=False)
    def repeat(sc, state, deriv, committed, angles, fx, fy, count):
        for _ in range(count):
            evaluate(sc, 0.0, state, deriv, committed, angles, fx, fy)

    result = {}
    for name, variant in (
        ("full", {}),
        ("no rotational springs", {"rotational": False}),
        ("no damping", {"damping": False}),
        ("springs only", {"rotational": False, "damping": False}),
    ):
        compiled, _ = scene(nx, 1, **variant)
        n = compiled.n_points
        state = compiled.initial_state.copy()
        state[:n] += 0.01 * np.sin(0.7 * np.arange(n))
        state[n : 2 * n] += 0.01 * np.cos(1.3 * np.arange(n))
        args = (
            compiled.scene,
            state,
            np.zeros_like(state),
            compiled.initial_angles.copy(),
            np.zeros(compiled.initial_angles.size),
            np.zeros(n),
            np.zeros(n),
        )
        repeat(*args, 1)
        times = []
        for _ in range(7):
            started = time.perf_counter()
            repeat(*args, reps)
            times.append((time.perf_counter() - started) / reps)
        result[name] = float(np.median(times))
        result[name + ":ns"] = len(compiled.spring_ids)
        result[name + ":nr"] = len(compiled.rotational_ids)
        result[name + ":n"] = n
    return result


def numpy_step_time(compiled, steps: int) -> float:
    """A vectorised numpy RK4 of the same scene (np.add.at scatter), for scale."""
    sc = compiled.scene
    n = compiled.n_points
    si, sj, k, l0 = (
        sc.linear_spring_i.astype(np.intp),
        sc.linear_spring_j.astype(np.intp),
        sc.linear_spring_k,
        sc.linear_spring_rest,
    )
    ri, rj, rk = sc.rot_i, sc.rot_j, sc.rot_k
    kr, phi0 = sc.linear_rot_k, sc.rot_rest
    cm = sc.linear_damp_cm.copy() if sc.linear_damp_cm.size else np.zeros(n)
    free = np.ones(n)
    free[sc.presc_point] = 0.0
    inv_m = free / sc.mass

    def rhs(x, y, vx, vy):
        fx, fy = -cm * vx, -cm * vy
        dx, dy = x[sj] - x[si], y[sj] - y[si]
        length = np.hypot(dx, dy)
        f = k * (length - l0) / length
        np.add.at(fx, si, f * dx)
        np.add.at(fy, si, f * dy)
        np.add.at(fx, sj, -f * dx)
        np.add.at(fy, sj, -f * dy)
        ux, uy, wx, wy = x[rj] - x[ri], y[rj] - y[ri], x[rk] - x[rj], y[rk] - y[rj]
        m = kr * (np.arctan2(ux * wy - uy * wx, ux * wx + uy * wy) - phi0)
        a, b = m / (ux * ux + uy * uy), m / (wx * wx + wy * wy)
        np.add.at(fx, ri, a * uy)
        np.add.at(fy, ri, -a * ux)
        np.add.at(fx, rk, b * wy)
        np.add.at(fy, rk, -b * wx)
        np.add.at(fx, rj, -(a * uy + b * wy))
        np.add.at(fy, rj, a * ux + b * wx)
        return vx * free, vy * free, fx * inv_m, fy * inv_m

    s = compiled.initial_state
    x, y, vx, vy = s[:n].copy(), s[n : 2 * n].copy(), s[2 * n : 3 * n].copy(), s[3 * n : 4 * n].copy()
    started = time.perf_counter()
    for _ in range(steps):
        k1 = rhs(x, y, vx, vy)
        k2 = rhs(*(u + 0.5 * H * d for u, d in zip((x, y, vx, vy), k1)))
        k3 = rhs(*(u + 0.5 * H * d for u, d in zip((x, y, vx, vy), k2)))
        k4 = rhs(*(u + H * d for u, d in zip((x, y, vx, vy), k3)))
        x, y, vx, vy = (u + H / 6 * (a + 2 * b + 2 * c + d) for u, a, b, c, d in zip((x, y, vx, vy), k1, k2, k3, k4))
    return (time.perf_counter() - started) / steps


def machine() -> str:
    cpu = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import numba

    gcc = subprocess.run(["gcc", "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    return (
        f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, numba {numba.__version__}, "
        f"numpy {np.__version__}, {gcc}"
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[10, 32, 100, 316])
    parser.add_argument("--pairs", type=int, default=5, help="alternating fydik/C runs per size (median)")
    parser.add_argument("--parallel-sizes", type=int, nargs="*", default=[100, 316])
    parser.add_argument("--only-extras", action="store_true", help="skip the C comparison")
    args = parser.parse_args()
    if args.only_extras:
        print(f"Machine: {machine()}")
        extras(args)
        return
    if shutil.which("gcc") is None or not (BENCH / "lattice.c").exists():
        sys.exit(f"needs gcc and {BENCH / 'lattice.c'}")

    print(f"Machine: {machine()}\n")
    with tempfile.TemporaryDirectory() as folder:
        binary = c_build(Path(folder))
        rows, agreement, kernels, skips = [], [], [], []
        for nx in args.sizes:
            n = nx * nx
            c_seconds = c_run(binary, nx, 10)
            steps = max(10, int(TARGET_SECONDS / max(c_seconds / 10, 1e-7)))
            compiled, validation = scene(nx, steps)
            fydik_run(compiled, 1)  # compile or load from numba's cache
            f_times, c_times = [], []
            for _ in range(args.pairs):
                f_times.append(fydik_run(compiled, steps)[0])
                c_times.append(c_run(binary, nx, steps))
            f_times, c_times = np.array(f_times), np.array(c_times)
            ratios = f_times / c_times
            per = 1e9 / (n * steps)
            numpy_ns = numpy_step_time(compiled, max(2, min(steps, 20))) * 1e9 / n
            rows.append(
                (
                    nx,
                    n,
                    len(compiled.spring_ids),
                    len(compiled.rotational_ids),
                    steps,
                    np.median(f_times) * per,
                    np.median(c_times) * per,
                    np.median(ratios),
                    ratios.min(),
                    ratios.max(),
                    numpy_ns,
                    numpy_ns / (np.median(c_times) * per),
                    validation,
                )
            )
            # the same computation: final states agree
            check_steps = min(steps, 1000)
            out = Path(folder) / f"c{nx}.txt"
            c_run(binary, nx, check_steps, out)
            reference = np.loadtxt(out)
            mine = fydik_run(compiled if check_steps == steps else scene(nx, check_steps)[0], check_steps)[1]
            mine = mine[: 4 * n].reshape(4, n).T
            agreement.append((nx, check_steps, float(np.abs(mine - reference).max())))
            # cost per element
            spring_c, rot_c = c_kernels(binary, nx)
            k = fydik_kernels(nx)
            ns_spring = 1e9 * k["springs only"] / k["springs only:ns"]
            ns_rot = 1e9 * (k["no damping"] - k["springs only"]) / k["no damping:nr"]
            ns_damp = 1e9 * (k["no rotational springs"] - k["springs only"]) / n
            kernels.append((nx, ns_spring, spring_c, ns_rot, rot_c, ns_damp))
            skips.append((nx, *(1e6 * k[v] for v in ("full", "no rotational springs", "no damping", "springs only"))))

    print("## fydik vs C, RK4 h = 1e-3, one thread (ns per point per step; median of alternating pairs)\n")
    print(
        "| size | points | springs | rot. springs | steps | fydik | C | fydik/C (median) | min–max | "
        "numpy | numpy/C | validate+compile (s) |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(
            f"| {r[0]}×{r[0]} | {r[1]:,} | {r[2]:,} | {r[3]:,} | {r[4]:,} | {r[5]:.1f} | {r[6]:.1f} | "
            f"**{r[7]:.2f}** | {r[8]:.2f}–{r[9]:.2f} | {r[10]:.0f} | {r[11]:.1f} | {r[12]:.2f} |"
        )
    print("\n## Same computation: max |fydik − C| of the final state (x, y, vx, vy)\n")
    print("| size | steps | max difference |")
    print("|---|---|---|")
    for nx, steps, diff in agreement:
        print(f"| {nx}×{nx} | {steps} | {diff:.1e} |")
    print("\n## Cost per element evaluation (ns; fydik from scene variants, C from `lattice kern`)\n")
    print("| size | fydik spring | C spring | fydik rot. spring | C rot. spring | fydik linear damping per point |")
    print("|---|---|---|---|---|---|")
    for r in kernels:
        print(f"| {r[0]}×{r[0]} | {r[1]:.2f} | {r[2]:.2f} | {r[3]:.2f} | {r[4]:.2f} | {r[5]:.2f} |")
    print("\n## What a scene does not have costs nothing: one right-hand side evaluation (µs)\n")
    print("| size | full lattice | no rotational springs | no damping | springs only |")
    print("|---|---|---|---|---|")
    for r in skips:
        print(f"| {r[0]}×{r[0]} | {r[1]:.0f} | {r[2]:.0f} | {r[3]:.0f} | {r[4]:.0f} |")
    extras(args)
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"\nPeak RSS of this benchmark process: {rss:.0f} MiB")


# --- beyond one thread: parallel engine, output cost, start-up, memory, scale ----------------


def parallel_speedup(nx: int, steps: int, pairs: int = 5):
    """Median speed-up of the parallel engine (2 threads) over the serial one, and their
    largest difference in the final state."""
    import numba

    from fydik_cli.engine.parallel import advance_parallel
    from fydik_cli.engine.stepper import advance, allocate_work

    threads = numba.config.NUMBA_NUM_THREADS
    data = lattice_data(nx, nx, step=H, end_time=steps * H)
    scenario = Scenario.model_validate(data)
    topology, _ = resolve(scenario)
    loaded = LoadedScenario(scenario, topology, {}, "")
    compiled = {1: compile_scene(loaded), threads: compile_scene(loaded, threads=threads)}
    tableau = METHODS["rk4"]

    def once(count, n_steps):
        c = compiled[count]
        state, committed = c.initial_state.copy(), c.initial_angles.copy()
        work, stages = allocate_work(state.size, c.n_points, committed.size, tableau.stages)
        frames = new_frames(2)
        fn = advance if count == 1 else advance_parallel
        started = time.perf_counter()
        fn(
            c.scene,
            tableau.a,
            tableau.b,
            tableau.c,
            state,
            committed,
            work,
            stages,
            0,
            n_steps,
            H,
            n_steps * H,
            n_steps,
            n_steps,
            frames,
            0,
        )
        return time.perf_counter() - started, state

    once(1, 1), once(threads, 1)
    serial, parallel = [], []
    for _ in range(pairs):
        serial.append(once(1, steps))
        parallel.append(once(threads, steps))
    ratios = [s[0] / p[0] for s, p in zip(serial, parallel)]
    diff = float(np.abs(serial[-1][1] - parallel[-1][1]).max())
    n = nx * nx
    return (
        threads,
        np.median([s[0] for s in serial]) / steps / n * 1e9,
        np.median([p[0] for p in parallel]) / steps / n * 1e9,
        float(np.median(ratios)),
        diff,
    )


def output_share(nx: int, steps: int):
    """Share of a `fydik run` spent outside the time loop (writing frames), for output every
    step and every 100 steps."""
    import yaml

    from fydik_cli.runner import run

    rows = []
    with tempfile.TemporaryDirectory() as folder:
        for every in (1, 100):
            data = lattice_data(nx, nx, step=H, end_time=steps * H)
            data["output"] = {"every": every}
            loaded = __import__("fydik_cli").load_text(yaml.safe_dump(data, sort_keys=False))
            run(loaded, Path(folder) / "warm.nc")
            engine = fydik_run(compile_scene(loaded), steps)[0]
            result = run(loaded, Path(folder) / f"out{every}.nc")
            size = (Path(folder) / f"out{every}.nc").stat().st_size
            rows.append((every, result.frames, result.wall_time, engine, 1 - engine / result.wall_time, size))
    return rows


def startup_times():
    """Wall time of the commands a user types, with numba's cache warm, and a cold run."""
    fydik = [sys.executable, "-m", "fydik_cli"]
    root = Path(__file__).resolve().parents[1]
    example = root / "scenarios" / "oscillator.yaml"
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        small = Path(folder) / "ten.yaml"
        small.write_text(_ten_points())
        out = Path(folder) / "ten.nc"

        def timed(args, env=None, repeat=5):
            times = []
            for _ in range(repeat):
                started = time.perf_counter()
                subprocess.run(args, capture_output=True, check=True, env=env)
                times.append(time.perf_counter() - started)
            return float(np.median(times))

        rows.append(("fydik --help", timed(fydik + ["--help"])))
        rows.append(("fydik validate scenarios/oscillator.yaml", timed(fydik + ["validate", str(example)])))
        subprocess.run(fydik + ["run", str(small), "-o", str(out), "-q"], check=True)
        rows.append(("fydik run (10 points, warm cache)", timed(fydik + ["run", str(small), "-o", str(out), "-q"])))
        cold = dict(os.environ, FYDIK_NUMBA_BASE=str(Path(folder) / "cold-cache"))
        cold.pop("NUMBA_CACHE_DIR", None)
        started = time.perf_counter()
        subprocess.run(fydik + ["run", str(small), "-o", str(out), "-q"], check=True, env=cold, capture_output=True)
        rows.append(("fydik run (10 points, cold cache)", time.perf_counter() - started))
    return rows


def _ten_points() -> str:
    points = "\n".join(
        f"  - {{id: p{i}, x: {i}, y: 0, mass: 1{', fixed: [x, y]' if i == 0 else ''}}}" for i in range(10)
    )
    springs = "\n".join(f"  - {{id: s{i}, points: [p{i}, p{i + 1}], function: axial}}" for i in range(9))
    bends = "\n".join(f"  - {{springs: [s{i}, s{i + 1}], function: bending}}" for i in range(8))
    return (
        f"name: ten\nfunctions:\n  axial: {{type: linear, k: 1000}}\n  bending: {{type: linear, k: 1}}\n"
        f"points:\n{points}\nsprings:\n{springs}\nrotational_springs:\n{bends}\n"
        "gravity: [0, -9.81]\nsolver: {method: rk4, step: 1.0e-3, end_time: 1}\noutput: {every: 10}\n"
    )


def extras(args):
    print("\n## Parallel engine (numba prange, per-thread force buffers), RK4, ns per point per step\n")
    print("| size | threads | serial | parallel | speed-up (median) | max difference |")
    print("|---|---|---|---|---|---|")
    for nx in args.parallel_sizes:
        steps = max(5, int(2e6 / (nx * nx)))
        threads, serial, parallel, speedup, diff = parallel_speedup(nx, steps)
        print(f"| {nx}×{nx} | {threads} | {serial:.1f} | {parallel:.1f} | **{speedup:.2f}** | {diff:.1e} |")
    print("\n## Output cost: `fydik run` of the 100×100 lattice, 200 steps\n")
    print("| output every | frames | run (s) | time loop alone (s) | share writing | file size |")
    print("|---|---|---|---|---|---|")
    for every, frames, wall, engine, share, size in output_share(100, 200):
        print(f"| {every} | {frames} | {wall:.2f} | {engine:.2f} | {100 * share:.0f} % | {size / 1e6:.0f} MB |")
    print("\n## Start-up (median of 5; wall time of the whole command)\n")
    print("| command | seconds |")
    print("|---|---|")
    for name, seconds in startup_times():
        print(f"| {name} | {seconds:.2f} |")


if __name__ == "__main__":
    main()
