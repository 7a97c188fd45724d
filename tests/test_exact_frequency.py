"""The highest natural frequency, exactly (fydik_cli.modes.highest_frequency) and bounded
(the stable-step estimate, fydik_cli.stability): `fydik validate` prints both, and the bound
is an upper bound of the exact value on every kind of element.

The exact value is checked against the 1D chain's closed form; the bound against the exact
value on scenes with rotational springs, bent and pre-stressed, where its element matrices
(k_r g gᵀ + M H) have to be those of tangent.py for the bound to hold.
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest

import fydik_cli as fydik
from fydik_cli.compile import compile_scene
from fydik_cli.modes import highest_frequency
from fydik_cli.stability import estimate

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"


def chain_text(N: int, k: float = 100.0, m: float = 0.5) -> str:
    """N equal masses m in a line, joined by N springs k, the first spring to a held point."""
    lines = ["name: chain", "points:", "  - {id: p0, x: 0, y: 0, mass: 1, fixed: [x, y]}"]
    lines += [f"  - {{id: p{i}, x: {i}, y: 0, mass: {m}, fixed: [y]}}" for i in range(1, N + 1)]
    lines.append("springs:")
    lines += [f"  - {{points: [p{i}, p{i + 1}], function: {{type: linear, k: {k}}}}}" for i in range(N)]
    lines.append("solver: {method: rk4, step: 0.001, end_time: 0.01}")
    return "\n".join(lines) + "\n"


def test_validate_prints_the_chains_exact_highest_frequency(tmp_path):
    """The fixed–free chain of N springs k and masses m: ω_j = 2 √(k/m) sin((2j − 1) π /
    (2 (2N + 1))), the highest j = N (the chain's dispersion relation with a free end). The
    validate line gives it to its 9 digits; the estimate's bound is at least it."""
    N, k, m = 12, 100.0, 0.5
    scenario = tmp_path / "chain.yaml"
    scenario.write_text(chain_text(N, k, m))
    done = subprocess.run(
        [sys.executable, "-m", "fydik_cli", "validate", str(scenario)], capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    line = next(row for row in done.stdout.splitlines() if "highest natural frequency:" in row)
    exact = float(line.split("highest natural frequency:")[1].split()[0])
    closed = 2 * math.sqrt(k / m) * math.sin((2 * N - 1) * math.pi / (2 * (2 * N + 1)))
    assert exact == pytest.approx(closed, rel=5e-9)
    bound = float(line.split("bounds it by")[1].split()[0])
    assert bound >= exact * (1 - 1e-6)
    # and the stable step from it, exact for the undamped chain: rk4's limit 2 sqrt(2) / omega
    # (printed rounded down to 6 digits: at most the true step, within 1e-5 of it)
    step = float(line.split("stable step is h <=")[1].split()[0])
    true_step = 2 * math.sqrt(2) / closed
    assert true_step * (1 - 1e-5) <= step <= true_step


@pytest.mark.parametrize("name", ["cantilever_modes", "frame", "shallow_arch", "column"])
def test_the_estimates_bound_is_above_the_exact_highest_frequency(name):
    """Gershgorin's bound holds for the true stiffness: with rotational springs it did not
    (the gradient of a joint's rotation had its second arm's sign turned, so the stencil of a
    straight beam's joint was [1, 0, -1] instead of [1, -2, 1]: 1329 rad/s for the
    cantilever whose highest frequency is 1591 rad/s, and rk4 at its 'stable' step grows
    that mode 2x a step)."""
    compiled = compile_scene(fydik.load_file(SCENARIOS / f"{name}.yaml"))
    exact = highest_frequency(compiled)
    assert exact is not None and exact > 0
    assert estimate(compiled, "rk4").omega_max >= exact * (1 - 1e-9)
