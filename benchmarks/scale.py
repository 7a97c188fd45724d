"""Scale: the benchmark lattice at 1000×1000 (10^6 points, ~4·10^6 springs, ~2·10^6
rotational springs) from .npz tables, run for 100 RK4 steps through `fydik run`'s own path
(runner.run: validation, compilation, the compiled loop, streamed netCDF output). Prints a
markdown table: load, compile and stability estimate, the run, time per step and per point
per step, peak RSS; one thread and, with --threads, the parallel engine.

    python benchmarks/scale.py [--size 1000] [--steps 100] [--threads 1 2]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from large_input import write_tables  # noqa: E402

CHILD = r"""
import json, resource, sys, time
from pathlib import Path
import fydik_cli as fydik
from fydik_cli.runner import run
started = time.perf_counter()
loaded = fydik.load_file(sys.argv[1], sys.argv[3:])
loaded_at = time.perf_counter()
result = run(loaded, Path(sys.argv[2]))
done = time.perf_counter()
print(json.dumps({"load": loaded_at - started, "run": result.wall_time, "total": done - started,
                  "steps": result.steps, "points": result.compiled.n_points,
                  "springs": len(result.compiled.spring_ids), "rotational": len(result.compiled.rotational_ids),
                  "rss": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20}))
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=1000)
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="fydik-scale-") as folder:
        scenario = write_tables(Path(folder) / "tables", args.size, args.size, "npz")
        print(f"## {args.size}×{args.size} lattice, {args.steps} RK4 steps, h = 1e-3, output every 100 steps\n")
        print(
            "| threads | points | springs | rot. springs | load + validate (s) | run (s) | per step (ms) | "
            "ns per point per step | total (s) | peak RSS (GiB) |"
        )
        print("|---|---|---|---|---|---|---|---|---|---|")
        for threads in args.threads:
            overrides = [f"solver.end_time={args.steps * 1e-3}", "output.every=100", f"solver.threads={threads}"]
            out = subprocess.run(
                [sys.executable, "-c", CHILD, str(scenario), str(Path(folder) / "out.nc"), *overrides],
                capture_output=True,
                text=True,
                check=True,
            )
            r = json.loads(out.stdout.strip().splitlines()[-1])
            per_step = r["run"] / r["steps"]
            print(
                f"| {threads} | {r['points']:,} | {r['springs']:,} | {r['rotational']:,} | {r['load']:.1f} | "
                f"{r['run']:.1f} | {per_step * 1e3:.0f} | {per_step / r['points'] * 1e9:.0f} | {r['total']:.1f} | "
                f"{r['rss']:.2f} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
