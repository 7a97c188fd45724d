"""Time functions as expressions in t: the engine's program (fydik_cli/expressions.program
run by engine/laws.expression_value) against sympy's exact derivatives, the example's
closed form, an expression equal to a built-in function, and bad input."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy

import fydik_cli as fydik
from fydik_cli import expressions
from fydik_cli.engine import codes
from fydik_cli.engine.laws import time_value
from fydik_cli.scenario.timefunctions import Expression

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
PARAMETERS = {"w": 3.0, "T": 0.7, "A": 0.05}
EXPRESSIONS = [
    "1 - cos(2 * pi * t / T)",
    "A * sin(w * t) * (1 - exp(-t / T))",
    "t**3 - 2 * t**2 + t / w",
    "(t - 2)**3 + (t - 2)**-2",  # a negative base under a whole exponent
    "t**t + 2**t",  # exponents that depend on t
    "sqrt(1 + t**2) / (1 + t)",
    "tan(t / 2) + atan(t) - asin(t / 3) + acos(t / 4)",
    "log(1 + t) * exp(-w * t)",
    "atan2(sin(t), 1 + t) + atan2(-t, -2)",
    "abs(t - 0.5) + -t**2 + +t",
    "min(t, 1 - t, 0.3 * t) + max(sin(t), cos(t), 0.2)",
    "A",  # no t at all: a constant
]


def sympy_jet(text: str, t: float) -> tuple[float, float, float]:
    """f, f', f'' at t from sympy's symbolic derivatives of the same text."""
    s = sympy.Symbol("t", real=True)
    names = {"t": s, "pi": sympy.pi, "e": sympy.E, **{k: sympy.Float(v) for k, v in PARAMETERS.items()}}
    names.update(atan2=sympy.atan2, Min=sympy.Min, Max=sympy.Max)
    f = sympy.sympify(text.replace("min(", "Min(").replace("max(", "Max("), locals=names)
    return tuple(float(sympy.diff(f, s, k).subs(s, t).evalf(30)) for k in range(3))


def engine_jet(text: str, t: float) -> tuple[float, float, float]:
    model = Expression.model_validate({"type": "expression", "expression": text}, context={"parameters": PARAMETERS})
    pool = np.array([0.0, *model.pool_values()])  # at an offset, as in a scene's pool
    return time_value(codes.T_EXPRESSION, pool, 1, t)


@pytest.mark.parametrize("text", EXPRESSIONS)
@pytest.mark.parametrize("t", [0.1, 0.45, 1.3, 2.9])
def test_the_engine_differentiates_exactly(text, t):
    """Values and both derivatives equal sympy's to round-off: each operation carries
    its exact derivatives, so the only error is float arithmetic, a few ulps times the
    terms' size (1e-12 relative to the largest of |f|, |f'|, |f''| and 1)."""
    got, expected = engine_jet(text, t), sympy_jet(text, t)
    scale = max(1.0, *map(abs, expected))
    for k in range(3):
        assert abs(got[k] - expected[k]) <= 1e-12 * scale, (k, got, expected)


def test_the_operations_are_numbered_alike_on_both_sides():
    assert expressions.OPERATIONS == codes.EXPRESSION_OPERATIONS
    assert codes.OP_MAX == len(codes.EXPRESSION_OPERATIONS) - 1


def test_only_what_depends_on_t_is_left_for_the_engine():
    code, depth = expressions.program("sin(w) * exp(A) * t + sqrt(w)", PARAMETERS)
    ops = [expressions.OPERATIONS[int(op)] for op in code[::2]]
    assert ops == ["constant", "t", "mul", "constant", "add"] and depth == 2
    assert code[1] == pytest.approx(math.sin(3.0) * math.exp(0.05)) and code[7] == pytest.approx(math.sqrt(3.0))


def test_the_base_excitation_example_follows_its_closed_form():
    """scenarios/base_excitation.yaml: the base follows A sin(W t) exactly (value and
    velocity), the mass the closed form of its comment to RK4's error (~2e-11 m measured
    at omega h = 2 pi / 1000; 1e-9 bounds it), and the energy balance closes."""
    ds = fydik.simulate(fydik.load_file(SCENARIOS / "base_excitation.yaml"))
    t = ds.time.values
    omega, big_w, amplitude = 2 * np.pi, 0.6 * 2 * np.pi, 0.05
    np.testing.assert_allclose(ds.x.values[:, 0], amplitude * np.sin(big_w * t), rtol=0, atol=1e-15)
    np.testing.assert_allclose(ds.vx.values[:, 0], amplitude * big_w * np.cos(big_w * t), rtol=0, atol=1e-15)
    u = amplitude * omega**2 / (omega**2 - big_w**2) * (np.sin(big_w * t) - big_w / omega * np.sin(omega * t))
    np.testing.assert_allclose(ds.x.values[:, 1] - 1.0, u, rtol=0, atol=1e-9)
    balance = ds.kinetic_energy.values + ds.elastic_energy.values - ds.support_work.values
    assert np.abs(balance - balance[0]).max() < 1e-9 * ds.support_work.values.max()


def test_an_expression_runs_as_the_builtin_function_it_spells():
    """`offset + A sin(2 pi f t)` as text and as `type: harmonic`: the same run to round-off
    (the two differ only in the order of their multiplications)."""
    path = SCENARIOS / "base_excitation.yaml"
    text = fydik.simulate(fydik.load_file(path))
    harmonic = fydik.simulate(
        fydik.load_file(path, ["points[0].prescribed.x={type: harmonic, frequency: 0.6, amplitude: 0.05}"])
    )
    np.testing.assert_allclose(text.x.values, harmonic.x.values, rtol=0, atol=1e-13)


BASE = """
name: bad
parameters: {w: 3.0}
points:
  - {id: a, x: 0, y: 0, mass: 1, fixed: [y], prescribed: {x: TEXT}}
  - {id: b, x: 1, y: 0, mass: 1}
springs:
  - {id: s, points: [a, b], function: {type: linear, k: 1}}
solver: {method: rk4, step: 0.01, end_time: 0.1}
"""


@pytest.mark.parametrize(
    "text, message",
    [
        ('"q * t"', "unknown name 'q' (parameters: w; and t, the time)"),
        ("\"__import__('os')\"", "unknown function '__import__'"),
        ('"sin(t, w)"', "sin() takes 1 argument, got 2"),
        ('"t +"', "is not a valid expression"),
        ('"t[0]"', "forbidden syntax"),
    ],
)
def test_bad_expressions_are_refused_with_their_place(tmp_path, text, message):
    path = tmp_path / "bad.yaml"
    path.write_text(BASE.replace("TEXT", text))
    done = subprocess.run(
        [sys.executable, "-m", "fydik_cli", "validate", str(path)], capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 2, done.stdout + done.stderr
    assert message in done.stderr and "points[0].prescribed.x" in done.stderr and "line 5" in done.stderr, done.stderr
    assert "Traceback" not in done.stderr


def test_a_parameter_named_t_is_refused(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(BASE.replace("TEXT", '"w * t"').replace("{w: 3.0}", "{w: 3.0, t: 1.0}"))
    done = subprocess.run(
        [sys.executable, "-m", "fydik_cli", "validate", str(path)], capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 2 and "rename the parameter 't'" in done.stderr, done.stderr
