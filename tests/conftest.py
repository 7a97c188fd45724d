"""Shared fixtures; a guard that turns 'no tests collected' into a loud failure; and, when
the suite is spread over pytest-xdist workers (`-n auto` in pyproject.toml's addopts), the
engine's numba cache filled once before they start (warm_engine.py) and the longest files
handed out first (docs/testing.md)."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"

LONGEST_FIRST = (
    "test_new_law.py",  # compiles an edited copy of the engine from scratch (its own cache)
    "test_fuzz.py",
    "test_checkpoint.py",
    "test_verification.py",
    "test_sweep.py",
    "test_view.py",
    "test_examples.py",
    "test_slurm.py",
)
"""Test files handed to the workers first, longest first (measured: docs/testing.md): a
long file started last would keep one worker busy while the other has nothing left. The
others follow in their usual order."""
WARM_HANG = 1800
"""s: a warm-up still running after this is a hang (a cold compile is ~45 s of CPU)."""


def _distributed(config) -> bool:
    """This is the controller of an xdist run (not a worker, not a plain single-process run)."""
    return not hasattr(config, "workerinput") and bool(getattr(config.option, "numprocesses", None))


def pytest_sessionstart(session):
    """Fill numba's disk cache before the workers start, so that they do not compile the
    same kernels side by side, and no process a test starts waits on the compiler."""
    config = session.config
    if not _distributed(config) or config.option.collectonly:
        return
    start, cpu = time.perf_counter(), _children_cpu()
    done = subprocess.run([sys.executable, str(Path(__file__).with_name("warm_engine.py"))], timeout=WARM_HANG)
    line = f"numba cache warmed for the workers: {time.perf_counter() - start:.0f} s, {_children_cpu() - cpu:.0f} s CPU"
    config.stash[WARMED] = line if done.returncode == 0 else f"{line}; the warm-up failed (exit {done.returncode})"


WARMED = pytest.StashKey[str]()


def _children_cpu() -> float:
    import resource

    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def pytest_report_header(config):
    return config.stash.get(WARMED, None)


def pytest_collection_modifyitems(config, items):
    """The files of LONGEST_FIRST first (the order of the tests within a file is kept)."""
    rank = {name: k for k, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))


def pytest_collection_finish(session):
    if not session.items and not session.config.option.collectonly:
        raise pytest.UsageError("no tests were collected: check the test paths (tests/) and -k/-m filters")


@pytest.fixture
def oscillator_text() -> str:
    """A one-spring oscillator: x(t) = 1 + sin(10 t) / 10 exactly."""
    return """
name: osc
parameters: {k: 100.0, m: 1.0}
points:
  - {id: wall, x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {id: mass, x: 1, y: 0, mass: m, velocity: [1.0, 0]}
springs:
  - {points: [wall, mass], function: {type: linear, k: k}}
solver: {method: rk4, step: 1.0e-3, end_time: 1}
output: {every: 10}
"""


OSCILLATOR_SWEEP = """
name: osc
parameters: {k: 100.0}
points:
  - {id: wall, x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {id: mass, x: 1, y: 0, mass: 1, velocity: [1.0, 0]}
springs:
  - {points: [wall, mass], function: {type: linear, k: k}}
%ssolver: {method: rk4, step: 1.0e-3, end_time: 0.5}
output: {every: 10}
"""


def collected_oscillator_sweep(folder: Path, metrics: bool = False, summaries: bool = False):
    """A sweep of 6 oscillator cases (k = 50, 100, 200 x the mass's initial speed 0.5, 1.5),
    run in `folder`/out and collected into `folder`/all.nc (and summaries.nc); its plan.
    For the tests of what reads collected sweeps (plot, animate, view)."""
    from fydik_cli.sweep import from_options, make_executor, make_plan, run_sweep
    from fydik_cli.sweep.collect import collect

    scenario = folder / "osc.yaml"
    peak = "metrics:\n  - {name: peak, variable: spring_force, reduce: max_abs}\n" if metrics else ""
    scenario.write_text(OSCILLATOR_SWEEP % peak)
    plan = make_plan(scenario, [], from_options(grid=["parameters.k=50,100,200", "points[mass].velocity[0]=0.5,1.5"]))
    run_sweep(plan, folder / "out", make_executor(1))
    collect(folder / "out", folder / "all.nc")
    if summaries:
        collect(folder / "out", folder / "summaries.nc", summaries_only=True)
    return plan
