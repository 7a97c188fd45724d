"""Per-case overhead of a sweep, per executor and output mode: 1,000 cases of a 10-point scenario.

    python benchmarks/sweep_overhead.py [--cases 1000] [--workers 2] [--steps 2000] [--modes file,metrics]

Output modes: "file", a result file per case; "metrics", `output.file: false` (only the
metrics, kept in memory: fydik_cli/memory.py). "compute" is the runner's own clock, which
in the file mode includes streaming the frames to the file.

For each executor the whole sweep runs into a fresh folder. "compute" is the summed
time of the cases' time loops and output streaming (the runner's own clock); the
overhead per case is what the workers spend beyond that, (wall x workers - compute) /
cases: loading and validating the case, creating its file, metrics, moving it into
place, the manifest, scheduling and starting the workers ("in the worker": the part spent
in `run_case` outside the runner's clock, i.e. loading, the runner's own set-up and file
creation, metrics and the final move). Target (issue 5): wall time
<= 2 x the summed compute time, on 2 workers. The engine is warmed (compiled) before
the clock starts, as `fydik sweep` does; the plan (validating every case) is timed apart.
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path


def chain_scenario(points: int = 10, steps: int = 2000, files: bool = True) -> str:
    """A damped cantilever chain of `points` points under a tip load, swept over its stiffness."""
    lines = [
        "name: chain",
        "parameters: {EI: 100.0, EA: 1.0e5, l: 0.1, P: 1.0}",
        "functions:",
        "  axial: {type: linear, k: EA / l}",
        "  bending: {type: linear, k: EI / l}",
        "damping: {c: 30.0}",
        "points:",
    ]
    for i in range(points):
        fixed = ", fixed: [x, y]" if i < 2 else ""
        lines.append(f"  - {{id: p{i}, x: {i} * l, y: 0.0, mass: 0.1{fixed}}}")
    lines.append("springs:")
    lines += [f"  - {{id: s{i}, points: [p{i}, p{i + 1}], function: axial}}" for i in range(points - 1)]
    lines.append("rotational_springs:")
    lines += [f"  - {{springs: [s{i}, s{i + 1}], function: bending}}" for i in range(points - 2)]
    lines.append(f"loads:\n  - {{point: p{points - 1}, force: [0.0, -P], time: {{type: ramp, duration: 0.05}}}}")
    lines.append(f"solver: {{method: rk4, step: 1.0e-4, end_time: {steps * 1e-4!r}}}")
    lines.append("output: {every: 100}" if files else "output: {every: 100, file: false}")
    lines.append(f"metrics:\n  - {{name: tip, variable: y, at: p{points - 1}, reduce: final}}")
    return "\n".join(lines) + "\n"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=1000)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--steps", type=int, default=2000, help="time steps per case")
    parser.add_argument("--executors", default="serial,pool,dask")
    parser.add_argument("--modes", default="file,metrics", help="file: a file per case; metrics: output.file false")
    args = parser.parse_args()

    from fydik_cli.sweep import from_options, make_executor, make_plan, run_sweep

    work = Path(tempfile.mkdtemp(prefix="fydik-sweep-bench-"))
    try:
        sweep = from_options(grid=[f"parameters.EI=linspace(50,150,{args.cases})"])
        rows = []
        executors = {
            "serial": lambda: make_executor(1),
            "pool": lambda: make_executor(args.workers),
            "dask": lambda: make_executor(args.workers, dask="local"),
        }
        for mode in args.modes.split(","):
            scenario = work / f"chain-{mode}.yaml"
            scenario.write_text(chain_scenario(10, args.steps, files=mode == "file"))
            tick = time.perf_counter()
            plan = make_plan(scenario, sweep=sweep)
            planning = time.perf_counter() - tick
            print(
                f"{mode}: {len(plan.cases)} cases of a 10-point chain, {args.steps} rk4 steps each; "
                f"plan (expand + validate + compile every case): {planning:.2f} s "
                f"({planning / len(plan.cases) * 1e3:.2f} ms per case)"
            )
            for name in args.executors.split(","):
                executor = executors[name]()
                outcome = run_sweep(plan, work / f"{mode}-{name}", executor)
                assert outcome.complete, [r.error for r in outcome.records if r.status != "done"][:3]
                n, compute = len(outcome.records), outcome.compute_time
                overhead = (outcome.wall_time * outcome.workers - compute) / n
                in_worker = sum(r.wall_time - r.compute_time for r in outcome.records) / n
                rows.append(
                    (
                        f"{mode}, {outcome.executor} ({outcome.workers})",
                        outcome.wall_time,
                        compute,
                        compute / n * 1e3,
                        overhead * 1e3,
                        in_worker * 1e3,
                        outcome.wall_time / compute,
                    )
                )
        print()
        header = (
            "output, executor (workers)",
            "wall s",
            "compute s (sum)",
            "compute ms/case",
            "overhead ms/case",
            "of which in the worker",
            "wall / compute",
        )
        print("| " + " | ".join(header) + " |")
        print("|" + "---|" * len(header))
        for label, wall, compute, per_case, overhead, in_worker, ratio in rows:
            print(
                f"| {label} | {wall:.2f} | {compute:.2f} | {per_case:.2f} | {overhead:.2f} | {in_worker:.2f} "
                f"| {ratio:.2f} |"
            )
        print("\ntarget: wall / compute <= 2 on 2 workers")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
