"""Peak memory of a long run: the 316×316 lattice through `fydik run`'s own path, output
every 100 steps. Memory must not grow with the number of steps (frames are streamed).
The lattice is given as YAML-style lists (one pydantic object per element) and as .npz
tables (docs/tables.md: numpy columns, no object per element).

    python benchmarks/memory.py 1000 10000      # steps; one subprocess per run and input
    python benchmarks/memory.py 1000 10000 --tables
"""

from __future__ import annotations

import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))


def one_run(steps: int, source: str, nx: int = 316) -> None:
    from fydik_cli.runner import run

    with tempfile.TemporaryDirectory() as folder:
        if source == "tables":
            from large_input import write_tables

            import fydik_cli as fydik

            path = write_tables(Path(folder) / "tables", nx, nx, "npz")
            loaded = fydik.load_file(path, [f"solver.end_time={steps * 1e-3}", "output.every=100"])
        else:
            from lattice_scenario import lattice_data

            from fydik_cli.scenario.loader import LoadedScenario
            from fydik_cli.scenario.models import Scenario
            from fydik_cli.scenario.topology import resolve

            data = lattice_data(nx, nx, end_time=steps * 1e-3)
            data["output"] = {"every": 100}
            scenario = Scenario.model_validate(data)
            topology, _ = resolve(scenario)
            loaded = LoadedScenario(scenario, topology, {}, "")
        started = time.perf_counter()
        result = run(loaded, Path(folder) / "lattice.nc")
        wall = time.perf_counter() - started
        size = result.path.stat().st_size
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(
        f"| {nx}×{nx} | {source} | {steps:,} | {result.frames} | {wall:.1f} | {1e3 * wall / steps:.1f} | {size / 1e6:.0f} MB "  # noqa: E501
        f"| {rss:.0f} MiB |",
        flush=True,
    )


def main():
    if sys.argv[1:2] == ["--one"]:
        one_run(int(sys.argv[2]), sys.argv[3])
        return
    print("| size | input | steps | frames | wall (s) | ms per step | file | peak RSS |")
    print("|---|---|---|---|---|---|---|---|")
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    sources = ("tables",) if "--tables" in sys.argv else ("lists", "tables")
    for source in sources:
        for steps in (int(a) for a in args or ["1000", "10000"]):
            subprocess.run([sys.executable, __file__, "--one", str(steps), source], check=True)


if __name__ == "__main__":
    main()
