"""Shared fixtures; and a guard that turns 'no tests collected' into a loud failure."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"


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
