"""A new force law needs four files: scenario/laws.py, engine/codes.py, engine/laws.py and
tests/naive.py (docs/architecture.md, "How to add a force law").

The proof: a copy of the package in which only those four files are edited, as the
section says, to add a cubic spring F = k·dl³; the copy validates a scenario using it,
runs it through the CLI, predicts its stable step, and passes the law tests of
tests/test_law_slope.py. The run is checked against the exact period of the cubic
oscillator u'' = −(k/m)·u³ of amplitude A:

    T = 4/A · sqrt(2m/k) · ∫₀¹ du / sqrt(1 − u⁴),  where ∫₀¹ du / sqrt(1 − u⁴) = Γ(1/4)² / (4√(2π)),

its elastic energy k·A⁴/4, and the stiffness the estimate must use at the start, 3k·A².
"""

from __future__ import annotations

import math
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import fydik_cli

TESTS = Path(__file__).parent
HANG = 1800  # s: a real hang (the copy compiles the engine from scratch)

CUBIC_MODEL = '''
class Cubic(LawModel):
    """F = k · dl³ (energy k·dl⁴/4): a hardening spring."""

    type: Literal["cubic"]
    k: Num
    """N/m³ (N·m/rad³ for rotational springs)."""

    def pool_values(self) -> list[float]:
        return [self.k]


'''

ENGINE_BRANCHES = {  # function of engine/laws.py → its branch for the new code
    "law_value": "    if kind == CUBIC:\n        return pool[start] * x * x * x\n",
    "law_energy": "    if kind == CUBIC:\n        return 0.25 * pool[start] * x * x * x * x\n",
    "law_slope": "    if kind == CUBIC:\n        return 3.0 * pool[start] * x * x\n",
}

NAIVE_BRANCHES = [  # (the text of tests/naive.py it goes before, the new law's lines)
    ('    raise ValueError(f"unknown law kind', '    if kind == codes.CUBIC:\n        return {"k": pool[start]}\n'),
    ("    return _table(p, x)\n", '    if kind == codes.CUBIC:\n        return p["k"] * x ** 3\n'),
    ('    return p["k"]  # linear', '    if kind == codes.CUBIC:\n        return 3 * p["k"] * x ** 2\n'),
    (']\n"""Every law type', '    ({"type": "cubic", "k": 2.0}, [(-2.0, 2.0)], 6 * 2.0),\n'),  # LAW_EXAMPLES
]

K, MASS, A, L = 16.0, 1.0, 0.5, 1.0
SCENARIO = f"""
name: cubic
parameters: {{c: {K}, m: {MASS}, A: {A}, L: {L}, T: PERIOD}}
functions:
  hardening: {{type: cubic, k: c}}
points:
  - {{id: anchor, x: 0.0, y: 0.0, mass: m, fixed: [x, y]}}
  - {{id: mass, x: L + A, y: 0.0, mass: m, fixed: [y]}}
springs:
  - {{id: spring, points: [anchor, mass], function: hardening, rest_length: L}}
solver: {{method: rk4, step: T / 4000, end_time: 2 * T}}
output: {{path: cubic.nc, every: 1}}
"""


def period() -> float:
    lemniscate = math.gamma(0.25) ** 2 / (4.0 * math.sqrt(2.0 * math.pi))  # ∫₀¹ du / sqrt(1 − u⁴)
    return 4.0 / A * math.sqrt(2.0 * MASS / K) * lemniscate


def insert(path: Path, anchor: str, new: str, *, after: str = "") -> None:
    """Put `new` before the first `anchor` of a file that follows the text `after`."""
    text = path.read_text()
    at = text.index(anchor, text.index(after))
    path.write_text(text[:at] + new + text[at:])


def replace(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert text.count(old) == 1, old
    path.write_text(text.replace(old, new))


def add_cubic_law(root: Path) -> None:
    """What docs/architecture.md asks of a new law, file by file, and nothing else."""
    package = root / "fydik_cli"
    # 1. scenario/laws.py: the model, which encodes itself, and its place in LAWS
    laws = package / "scenario" / "laws.py"
    insert(laws, "LAWS: tuple[", CUBIC_MODEL)
    replace(laws, "    Plastic,\n)", "    Plastic,\n    Cubic,\n)")
    # 2. engine/codes.py: a code below HISTORY (a law without history) and its tag
    codes = package / "engine" / "codes.py"
    codes.write_text(codes.read_text() + '\nCUBIC = 6\nLAW_CODES["cubic"] = CUBIC\n')
    # 3. engine/laws.py: a branch in law_value, law_energy and law_slope
    engine = package / "engine" / "laws.py"
    insert(engine, "from .jit import", "from .codes import CUBIC\n")
    for function, branch in ENGINE_BRANCHES.items():
        insert(engine, "    return math.nan\n", branch, after=f"def {function}(")
    # 4. tests/naive.py: the plain formulas and an example
    naive = root / "naive.py"
    for anchor, branch in NAIVE_BRANCHES:
        insert(naive, anchor, branch)
    replace(
        naive,
        "    if kind == codes.POLYNOMIAL:\n        nodes",  # law_energy: Gauss–Legendre, exact
        "    if kind in (codes.POLYNOMIAL, codes.CUBIC):\n        nodes",
    )


@pytest.fixture(scope="module")
def copy(tmp_path_factory) -> tuple[Path, dict]:
    root = tmp_path_factory.mktemp("newlaw")
    shutil.copytree(Path(fydik_cli.__file__).parent, root / "fydik_cli", ignore=shutil.ignore_patterns("__pycache__"))
    for name in ("naive.py", "test_law_slope.py"):
        shutil.copy(TESTS / name, root / name)
    add_cubic_law(root)
    env = {**os.environ, "PYTHONPATH": str(root), "FYDIK_NUMBA_BASE": str(root / "numba")}
    (root / "cubic.yaml").write_text(SCENARIO.replace("PERIOD", repr(period())))
    return root, env


def run(copy, *args, check=True) -> subprocess.CompletedProcess:
    root, env = copy
    done = subprocess.run([sys.executable, *args], cwd=root, env=env, capture_output=True, text=True, timeout=HANG)
    assert not check or done.returncode == 0, done.stdout + done.stderr
    return done


def test_the_copy_is_what_runs(copy):
    root, _ = copy
    where = run(copy, "-c", "import fydik_cli; print(fydik_cli.__file__)").stdout.strip()
    assert Path(where) == root / "fydik_cli" / "__init__.py"


def test_only_the_four_files_differ(copy):
    root, _ = copy
    original = Path(fydik_cli.__file__).parent
    changed = sorted(
        str(path.relative_to(root / "fydik_cli"))
        for path in (root / "fydik_cli").rglob("*.py")
        if path.read_bytes() != (original / path.relative_to(root / "fydik_cli")).read_bytes()
    )
    assert changed == ["engine/codes.py", "engine/laws.py", "scenario/laws.py"]
    assert (root / "naive.py").read_bytes() != (TESTS / "naive.py").read_bytes()


def test_the_law_tests_cover_the_new_law(copy):
    done = run(copy, "-m", "pytest", "-q", "-p", "no:cacheprovider", "test_law_slope.py", check=False)
    assert done.returncode == 0, done.stdout + done.stderr
    assert re.search(
        r"\bcubic\b",
        run(copy, "-m", "pytest", "-q", "--collect-only", "-p", "no:cacheprovider", "test_law_slope.py").stdout,
    )


def test_a_scenario_with_the_new_law_validates_and_predicts_its_stable_step(copy):
    done = run(copy, "-m", "fydik_cli", "validate", "cubic.yaml")
    assert "valid" in done.stdout
    omega = math.sqrt(3.0 * K * A * A / MASS)  # the slope 3k·A² at the start; only x is free
    printed = float(re.search(r"highest frequency <= ([0-9.]+) rad/s", done.stdout).group(1))  # rounded up
    assert omega <= printed <= omega * (1 + 1e-3), done.stdout
    script = (
        "from fydik_cli.compile import compile_scene; from fydik_cli.scenario import load_file; "
        "from fydik_cli.stability import estimate; print(repr(estimate(compile_scene(load_file('cubic.yaml')))"
        ".omega_max))"
    )
    assert float(run(copy, "-c", script).stdout) == pytest.approx(omega, rel=1e-12)


def test_the_cubic_oscillator_has_its_exact_period_and_energy(copy):
    root, _ = copy
    run(copy, "-m", "fydik_cli", "run", "-q", "cubic.yaml")
    with xr.open_dataset(root / "cubic.nc", decode_times=False) as ds:
        t, u = ds.time.values, ds.x.values[:, 1] - L
        energy = ds.kinetic_energy.values + ds.elastic_energy.values
        elastic0 = float(ds.elastic_energy.values[0])
    assert elastic0 == pytest.approx(K * A**4 / 4, rel=1e-12)
    np.testing.assert_allclose(energy, K * A**4 / 4, rtol=1e-9)
    # every 1000 steps a quarter period: through 0, at −A, through 0, back at +A, … (RK4's
    # phase error at ω·h ≈ 3e-3 is ~1e-12 of A here; a wrong law is off by the first digit)
    assert t[-1] == pytest.approx(2 * period(), rel=1e-12)
    for quarter, expected in enumerate([A, 0.0, -A, 0.0, A, 0.0, -A, 0.0, A]):
        assert u[1000 * quarter] == pytest.approx(expected, abs=1e-9 * A), (quarter, u[1000 * quarter])
