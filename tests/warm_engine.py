"""Fill numba's disk cache for the engine once, before the test workers start (conftest.py
runs this in a subprocess when the suite is spread over pytest-xdist workers).

A fresh clone has a cold cache: the engine's first compile is minutes of CPU. Two workers
that both start on a cold cache compile the same kernels side by side, and a test that
starts a `fydik` process and waits for it to get under way would wait on the compiler.
numba compiles a kernel per signature, and the scene is one structure whatever a scenario
holds, so one small scenario per stepping loop (each method's kind, the parallel engine)
and the static analysis, two steps each through `fydik run` in this one process, compile
what every test then loads from the cache. A kernel met only elsewhere is compiled where
it is first met, as without the warm-up. Only a warm-up: what fails here is left for the
tests to report; nothing is asserted.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OSCILLATOR = ROOT / "scenarios" / "oscillator.yaml"
RUNS = [
    (OSCILLATOR, ["solver.method=rk4"]),  # the explicit Runge-Kutta loop (every tableau)
    (OSCILLATOR, ["solver.method=rk4", "solver.threads=2"]),  # the parallel engine
    (OSCILLATOR, ["solver.method=verlet"]),
    (OSCILLATOR, ["solver.method=dopri5"]),  # the adaptive loop
    (ROOT / "scenarios" / "static_cantilever.yaml", []),  # the static analysis
]


def warm(folder: Path) -> list[str]:
    """Run each of RUNS for two steps (with its summary: the stable-step estimate too); the
    ones that did not run, with why."""
    from typer.testing import CliRunner

    import fydik_cli as fydik
    from fydik_cli.cli import app

    cli, failed = CliRunner(), []
    for index, (path, overrides) in enumerate(RUNS):
        try:
            step = fydik.load_file(path, overrides).scenario.solver.step
        except Exception as exc:  # noqa: BLE001 - a warm-up: the tests report what is wrong
            failed.append(f"{path.name} {overrides}: {exc}")
            continue
        settings = [*overrides, f"solver.end_time={2 * step!r}"]
        command = ["run", str(path), "-o", str(folder / f"{index}.nc")]
        result = cli.invoke(app, [*command, *(a for s in settings for a in ("--set", s))])
        if result.exit_code != 0:
            failed.append(f"{path.name} {settings}: exit {result.exit_code}: {result.output.strip()[-300:]}")
    return failed


if __name__ == "__main__":
    with tempfile.TemporaryDirectory(prefix="fydik-warm-") as folder:
        for line in warm(Path(folder)):
            print(f"warm-up: {line}", file=sys.stderr)
