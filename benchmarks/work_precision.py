"""Work-precision of every method on the benchmark scenes: error against run time, and the
cost of one right-hand-side (force) evaluation.

    python benchmarks/work_precision.py [--steps 2000] [--levels 4] [--repeat 3] [--scenes oscillator ...]

Each scene (scenarios/NAME.yaml) runs over its first `--steps` scenario steps (or its whole
end time if shorter) with every method on a ladder of steps h0, h0/2, h0/4, h0/8 (h0: the
scenario's step; dopri5 at rtol = atol = 1e-3, 1e-5, 1e-7, 1e-9 with its largest step one
frame interval), through fydik_cli.accuracy.study: the error is the largest position error
over the points and the common frame times against an rk4 run with h = h0/64. Wall times are
the fastest of `--repeat` runs, the time loop only (compilation excluded, netCDF writing of
~20 frames included). The RHS cost is the wall time per step divided by the force
evaluations per step, at each method's finest level (the most steps, so the least overhead).
Output: Markdown, as committed in benchmarks/WORK_PRECISION.md.
"""

from __future__ import annotations

import argparse
import math
import platform
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from fydik_cli import accuracy  # noqa: E402
from fydik_cli.solvers import METHODS  # noqa: E402

SCENES = ("oscillator", "pendulum", "cantilever", "lattice")


def machine() -> list[str]:
    import numba
    import numpy

    try:
        cpu = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout.splitlines()[:10]
    except (OSError, subprocess.CalledProcessError):
        cpu = [platform.processor() or platform.machine()]
    return [
        "```",
        *cpu,
        "```",
        "",
        f"Python {platform.python_version()}, numba {numba.__version__}, numpy {numpy.__version__}",
    ]


def fmt(v, spec):
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def scene_report(name: str, steps: int, levels: int, repeat: int) -> list[str]:
    path = ROOT / "scenarios" / f"{name}.yaml"
    from fydik_cli.scenario import load_file

    h0 = float(load_file(path).scenario.solver.step)
    study = accuracy.study(path, levels=levels, end_time=steps * h0, repeat=repeat)
    lines = [
        f"### {name}",
        "",
        f"Window {study.window:g} s of {study.full_end_time:g} s, h0 = {study.scenario_step:g} s; reference "
        f"{study.reference_method} h = {study.reference_step:.4g} s ({study.reference_steps} steps, "
        f"{study.reference_wall_time:.3g} s); errors at {study.frames} frame times.",
        "",
        "| method | h (s) | rtol | steps | wall (s) | error end (m) | error max (m) | order end | order max |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in study.runs:
        if r.failure is not None:
            lines.append(f"| {r.method} | {r.step:.4g} | {fmt(r.rtol, 'g')} | - | - | blew up | blew up | - | - |")
            continue
        lines.append(
            f"| {r.method} | {r.step:.4g} | {fmt(r.rtol, 'g')} | {r.steps} | {r.wall_time:.3g} | "
            f"{r.error_end:.3g} | {r.error_max:.3g} | {fmt(r.order_end, '.2f')} | "
            f"{fmt(r.order_max, '.2f')} |"
        )
    lines += [
        "",
        "RHS cost (finest level): "
        + ", ".join(
            f"{m} {study.method_runs(m)[-1].time_per_evaluation * 1e6:.2f} µs/eval "
            f"({METHODS[m].evaluations_per_step}/step, {study.method_runs(m)[-1].time_per_step * 1e6:.2f} µs/step)"
            for m in dict.fromkeys(r.method for r in study.runs)
            if study.method_runs(m)[-1].failure is None
        ),
        "",
    ]
    failed = [r for r in study.runs if r.failure is not None]
    if failed:
        lines += [
            "Blew up: "
            + ", ".join(
                f"{r.method} " + (f"rtol {r.rtol:g}" if r.rtol is not None else f"h = {r.step:.4g} s") for r in failed
            )
            + " (above the stable step, or euler undamped, which is never stable).",
            "",
        ]
    for target in (1e-4, 1e-6, 1e-8):
        choice = accuracy.choose(study, target)
        if choice.run is None:
            lines.append(f"- target {target:g} m: no run reached it")
        else:
            r = choice.run
            how = f"rtol {r.rtol:g}" if r.rtol is not None else f"h = {r.step:.4g} s"
            lines.append(
                f"- target {target:g} m: cheapest {r.method}, {how} (error {r.error_max:.3g} m, fewest "
                f"{accuracy.COST}); full scenario ≈ {choice.full_run_time:.3g} s for "
                f"{choice.full_steps:,} steps"
            )
    return lines + [""]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000, help="window: this many scenario steps")
    parser.add_argument("--levels", type=int, default=4)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--scenes", nargs="+", default=list(SCENES))
    args = parser.parse_args(argv)
    out = [
        "# Work-precision benchmark",
        "",
        f"`python benchmarks/work_precision.py --steps {args.steps} --levels {args.levels} "
        f"--repeat {args.repeat}` (see its docstring for the method).",
        "",
        "## Machine",
        "",
        *machine(),
        "",
        "## Results",
        "",
    ]
    for name in args.scenes:
        out += scene_report(name, args.steps, args.levels, args.repeat)
    print("\n".join(out))


if __name__ == "__main__":
    main()
