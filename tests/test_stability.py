"""Stability, predicted and detected: the stable-step estimate (fydik_cli/stability.py),
the blow-up stop of the engine (engine/guard.py), and what `validate` and `run` say.

References: the textbook stability functions of the methods (closed forms), the dense
eigenproblem of small scenes built from the engine's own forces by finite differences,
and runs of the engine just below and above the predicted limits.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

import fydik_cli as fydik
from fydik_cli.cli import app
from fydik_cli.compile import compile_scene
from fydik_cli.engine.rhs import evaluate
from fydik_cli.errors import RunError
from fydik_cli.solvers import METHODS
from fydik_cli.stability import (
    amplification_excess,
    damping_rates,
    estimate,
    free_dofs,
    highest_frequency,
    imaginary_limit,
    method_limit,
)

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"
OSCILLATOR = SCENARIOS / "oscillator.yaml"  # m = 1, k = 4 pi^2: omega = 2 pi exactly
OMEGA = 2 * math.pi
cli = CliRunner()


# --- the methods' limits ------------------------------------------------------------


def test_imaginary_axis_limits():
    """rk4: |R(iy)|^2 = 1 - y^6/72 + y^8/576 <= 1 up to y = 2 sqrt 2; Verlet: 2;
    euler (sqrt(1 + y^2)), midpoint and Heun (sqrt(1 + y^4/4)): nowhere but 0."""
    assert imaginary_limit("rk4") == pytest.approx(2 * math.sqrt(2), rel=1e-12)
    assert imaginary_limit("verlet") == 2.0
    for name in ("euler", "modified_euler", "heun"):
        assert imaginary_limit(name) == 0.0
    # dopri5: marginally stable up to y ~ 0.997, then |R(iy)| - 1 ~ 1e-5 … 1e-3 (y < 1.4)
    y_max = imaginary_limit("dopri5")
    poly = METHODS["dopri5"].stability_polynomial()[::-1]
    inside = np.abs(np.polyval(poly, 1j * np.linspace(1e-3, y_max * (1 - 1e-6), 200)))
    assert np.all(inside <= 1 + 1e-15)
    assert abs(np.polyval(poly, 1j * y_max * 1.01)) > 1


@pytest.mark.parametrize("method", ["euler", "modified_euler", "heun", "rk4", "dopri5"])
def test_the_radius_is_the_stability_polynomial(method):
    """amplification_excess of a tableau is |R(h lambda)| - 1 at the oscillator's eigenvalues."""
    h, omega, c = 0.05, 12.0, 1.5
    poly = METHODS[method].stability_polynomial()[::-1]
    lam = -c / 2 + 1j * math.sqrt(omega**2 - c**2 / 4)
    expected = max(abs(np.polyval(poly, h * lam)), abs(np.polyval(poly, h * lam.conjugate()))) - 1
    assert amplification_excess(method, h, omega, c) == pytest.approx(expected, rel=1e-10, abs=1e-15)


def test_limits_with_damping_match_their_closed_forms():
    omega, c = 10.0, 1.0
    # euler: |1 + h lambda|^2 = 1 - h c + h^2 omega^2 <= 1  <=>  h <= c / omega^2
    assert method_limit("euler", omega, c, c) == pytest.approx(c / omega**2, rel=1e-6)
    # midpoint and Heun, light damping: -h c + (h omega)^4 / 4 <= 0  =>  h ~ (4 c / omega^4)^(1/3)
    light = 0.01
    for name in ("modified_euler", "heun"):
        assert method_limit(name, omega, light, light) == pytest.approx((4 * light / omega**4) ** (1 / 3), rel=0.01)
    # real axis (pure damping, omega = 0): euler and rk2 2/c, rk4 2.7853/c, dopri5 3.3066/c
    for name, r in (("euler", 2.0), ("heun", 2.0), ("rk4", 2.785293563405282), ("dopri5", 3.3066)):
        assert method_limit(name, 0.0, c, c) == pytest.approx(r / c, rel=1e-4)
    # undamped: y_max / omega
    assert method_limit("rk4", omega, 0.0, 0.0) == pytest.approx(2 * math.sqrt(2) / omega)
    assert method_limit("euler", omega, 0.0, 0.0) == 0.0
    assert math.isinf(method_limit("rk4", 0.0, 0.0, 0.0))


# --- the frequency bound ------------------------------------------------------------


def dense_highest_frequency(compiled) -> float:
    """sqrt of the largest eigenvalue of -d(acceleration)/d(position) over the free DOFs,
    by central differences of the engine's own right-hand side (velocities zero)."""
    sc = compiled.scene
    n = compiled.n_points
    free = np.flatnonzero(free_dofs(compiled).T.ravel())  # x DOFs then y DOFs, as in the state
    base = compiled.initial_state.copy()
    base[2 * n : 4 * n] = 0.0
    work = (np.zeros(compiled.initial_angles.size), np.zeros(n), np.zeros(n))
    columns = []
    eps = 1e-6
    for a in free:
        accel = []
        for sign in (1, -1):
            state = base.copy()
            state[a] += sign * eps
            deriv = np.zeros(state.size)
            evaluate(sc, 0.0, state, deriv, compiled.initial_angles.copy(), *work)
            accel.append(deriv[2 * n : 4 * n][free])
        columns.append(-(accel[0] - accel[1]) / (2 * eps))
    eigenvalues = np.linalg.eigvals(np.array(columns).T)
    return math.sqrt(max(eigenvalues.real.max(), 0.0))


PRESTRESSED = """
name: prestressed
functions:
  cable: {type: asymmetric_linear, k_tension: 2000.0, k_compression: 0.0}
  stiff: {type: polynomial, coefficients: [0, 500.0, 0, 1.0e5]}
points:
  - {id: a, x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {id: b, x: 1, y: 0.1, mass: 0.5}
  - {id: c, x: 2, y: 0, mass: 2}
  - {id: d, x: 3, y: 0, mass: 1, fixed: [x, y]}
  - {id: e, x: 1.5, y: 1, mass: 0.3}
springs:
  - {id: ab, points: [a, b], function: cable, rest_length: 0.9}
  - {id: bc, points: [b, c], function: stiff, rest_length: 0.95}
  - {id: cd, points: [c, d], function: cable, rest_length: 0.97}
  - {id: be, points: [b, e], function: stiff}
  - {id: ce, points: [c, e], function: stiff}
rotational_springs:
  - {springs: [ab, bc], function: {type: linear, k: 30.0}, rest_angle: 0.3}
  - {springs: [bc, cd], function: {type: linear, k: 10.0}}
  - {points: [b, e, c], function: {type: polynomial, coefficients: [0, 5.0, 0, 50.0]}, rest_angle: -1.2}
solver: {method: rk4, step: 1.0e-4, end_time: 0.1}
"""


@pytest.mark.parametrize(
    "source", ["oscillator.yaml", "lattice.yaml", "cantilever.yaml", "ring.yaml", "pendulum.yaml", "prestressed"]
)
def test_the_gershgorin_bound_is_above_the_true_highest_frequency_and_close_to_it(source):
    """The bound never undershoots the dense eigenproblem (which would make the step
    estimate unsafe) and is tight: within 1.5 in omega (2.25 in omega^2; measured
    1.00 for the oscillator, 1.0-1.3 for the others). The prestressed scene has tension
    and compression (geometric stiffness), a cable law, cubic laws at a nonzero
    elongation and moments at nonzero rotations, with unequal masses."""
    loaded = fydik.load_text(PRESTRESSED) if source == "prestressed" else fydik.load_file(SCENARIOS / source)
    compiled = compile_scene(loaded)
    true = dense_highest_frequency(compiled)
    bound = highest_frequency(compiled)
    assert true > 0
    assert bound >= true * (1 - 1e-6)
    assert bound <= 1.5 * true
    if source == "oscillator.yaml":
        assert bound == pytest.approx(OMEGA, rel=1e-12)


def test_damping_rates_are_linearised_at_the_initial_velocities():
    text = OSCILLATOR.read_text()
    loaded = fydik.load_text(
        text, ["points[mass].damping={c: 2.0, c2: 0.5, c3: 4.0}", "points[mass].velocity=[0.3, -0.4]"]
    )
    # d/dv [c v (1 + c2 |v| + c3 |v|^2)] = c (1 + 2 c2 |v| + 3 c3 |v|^2), |v| = 0.5
    assert damping_rates(compile_scene(loaded)) == pytest.approx((2.0 * (1 + 0.5 + 3.0), 2.0 * (1 + 0.5 + 3.0)))
    # only free points count: the damped anchor is fixed
    loaded = fydik.load_text(text, ["points[anchor].damping={c: 9.0}"])
    assert damping_rates(compile_scene(loaded)) == (0.0, 0.0)


# --- the engine obeys the prediction ------------------------------------------------


def oscillator_run(method: str, ratio: float, damping: float = 0.0, steps: int = 3000):
    """Run the oscillator at `ratio` times the predicted stable step."""
    overrides = [f"solver.method={method}", "output.every=100"]
    if damping:
        overrides.append(f"points[mass].damping={{c: {damping}}}")
    if method == "dopri5":
        overrides += ["solver.rtol=1e6", "solver.atol=1e6"]  # a fixed-step DP5
    predicted = estimate(compile_scene(fydik.load_file(OSCILLATOR, overrides))).step
    h = ratio * predicted
    overrides += [f"solver.step={h!r}", f"solver.end_time={steps * h!r}"]
    return predicted, fydik.load_file(OSCILLATOR, overrides)


@pytest.mark.parametrize(
    "method, damping",
    [("rk4", 0.0), ("verlet", 0.0), ("dopri5", 0.0)] + [(m, 2.0) for m in METHODS if METHODS[m].dynamic],
)
def test_the_oscillator_is_stable_below_the_prediction_and_blows_up_above(method, damping):
    """For the oscillator the bound is exact (omega = 2 pi), so the prediction is the
    method's true limit: at 0.97 of it the energy stays bounded, at 1.1 of it (dopri5
    undamped: 1.5, where |R| - 1 = 3e-3 makes the growth visible in 3000 steps) the
    engine stops the run as a blow-up."""
    predicted, loaded = oscillator_run(method, 0.97, damping)
    ds = fydik.simulate(loaded)
    total = ds.kinetic_energy.values + ds.elastic_energy.values
    assert total.max() <= total[0] * (1 + 1e-9)
    above = 1.5 if (method == "dopri5" and not damping) else 1.1
    _, loaded = oscillator_run(method, above, damping)
    with pytest.raises(RunError, match="blew up"):
        fydik.simulate(loaded)


@pytest.mark.parametrize("method", ["euler", "modified_euler", "heun"])
def test_methods_never_stable_undamped_say_so_and_grow(method):
    predicted = estimate(compile_scene(fydik.load_file(OSCILLATOR, [f"solver.method={method}"])))
    assert predicted.never
    ds = fydik.simulate(fydik.load_file(OSCILLATOR, [f"solver.method={method}", "solver.step=0.01"]))
    total = ds.kinetic_energy.values + ds.elastic_energy.values
    assert np.all(np.diff(total) > 0)  # |R(iy)| > 1: the energy grows at every frame


# --- what the user sees -------------------------------------------------------------


def test_validate_prints_the_stable_step():
    result = cli.invoke(app, ["validate", str(OSCILLATOR)])
    assert result.exit_code == 0
    assert "stability: stable step h <= 0.45 s for rk4 (highest frequency <= 6.284 rad/s" in result.output
    result = cli.invoke(app, ["validate", str(OSCILLATOR), "--set", "solver.method=euler"])
    assert "euler is never stable for an undamped oscillation" in result.output
    result = cli.invoke(app, ["validate", str(OSCILLATOR), "--set", "solver.step=0.5"])
    assert "EXCEEDS it" in result.output
    result = cli.invoke(app, ["validate", str(OSCILLATOR), "--set", "solver.method=dopri5"])
    assert "stability will cap the adaptive step near" in result.output
    assert "force evaluations per accepted step" in result.output


def test_run_warns_then_stops_a_blow_up_with_a_useful_message(tmp_path):
    """RK4 at omega h = pi (> 2 sqrt 2): |R| = 2.02 per step. The warning comes before
    the run; the run stops at an energy check (every 8 steps) with the time, the step,
    the spring with the largest force and the step to try; exit code 1; the frames so far
    are in the partial file."""
    out = tmp_path / "osc.nc"
    result = cli.invoke(
        app,
        [
            "run",
            str(OSCILLATOR),
            "-o",
            str(out),
            "--set",
            "solver.step=0.5",
            "--set",
            "solver.end_time=100",
            "--set",
            "output.every=2",
            "--quiet",
        ],
    )
    assert result.exit_code == 1
    text = result.output
    assert "warning: solver.step = 0.5 s exceeds the estimated stable step 0.45 s of rk4" in text
    assert text.index("warning:") < text.index("error:")
    assert "error: the run blew up at t = 4 s (step 8)" in text
    assert "the largest force is in spring 'spring'" in text
    assert "try solver.step=0.45" in text
    partial = tmp_path / "osc.partial.nc"
    assert not out.exists() and partial.exists()
    with xr.open_dataset(partial, decode_times=False) as ds:
        assert ds.sizes["time"] == 1 + 4  # t = 0 and every 2 steps up to step 8
        assert ds.attrs["fydik_status"].startswith("failed: the run blew up")


def test_a_damped_blow_up_is_caught_by_the_energy_check_not_only_by_overflow():
    """A damped unstable mode dissipates much of the energy the integrator makes, but its
    stored energy still grows past the allowance long before it overflows."""
    _, loaded = oscillator_run("euler", 1.5, damping=2.0, steps=100000)
    with pytest.raises(RunError, match="blew up") as info:
        fydik.simulate(loaded)
    assert "above the stable step of euler" in str(info.value)


def test_run_warns_for_a_method_never_stable(tmp_path):
    result = cli.invoke(
        app,
        [
            "run",
            str(OSCILLATOR),
            "-o",
            str(tmp_path / "o.nc"),
            "--set",
            "solver.method=euler",
            "--set",
            "solver.end_time=0.2",
            "--quiet",
        ],
    )
    assert result.exit_code == 0
    assert "warning: solver.method euler is never stable for an undamped oscillation" in result.output


def test_no_warning_below_the_limit_and_dopri5_reports_its_steps(tmp_path):
    result = cli.invoke(app, ["run", str(OSCILLATOR), "-o", str(tmp_path / "o.nc"), "--set", "solver.end_time=0.2"])
    assert result.exit_code == 0 and "warning:" not in result.output
    result = cli.invoke(
        app,
        [
            "run",
            str(OSCILLATOR),
            "-o",
            str(tmp_path / "d.nc"),
            "--set",
            "solver.method=dopri5",
            "--set",
            "solver.step=0.05",
            "--set",
            "output.every=1",
        ],
    )
    assert result.exit_code == 0, result.output
    assert "dopri5:" in result.output and "accepted and" in result.output and "rejected steps" in result.output


# --- bounds are printed rounded toward safety -----------------------------------------

ROOT = Path(__file__).resolve().parent.parent
TEN_RAD = """\
name: ten
points:
  - {id: wall, x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {id: mass, x: 1, y: 0, mass: 1, velocity: [0.1, 0]}
springs:
  - {points: [wall, mass], function: {type: linear, k: 100}}
solver: {method: rk4, step: 0.01, end_time: 1}
"""
"""omega = 10 rad/s exactly: rk4's limit is 2 sqrt(2) / 10 = 0.28284 s, which rounds to
nearest as 0.283, an unstable step."""


def fydik_process(args, cwd):
    import os
    import subprocess
    import sys

    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run(
        [sys.executable, "-m", "fydik_cli", *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=300
    )


@pytest.mark.parametrize("seed", range(3))
def test_rounded_bounds_never_cross_the_value(seed):
    from fydik_cli.stability import bound_text, rounded

    rng = np.random.default_rng(seed)
    values = np.concatenate(
        [
            10.0 ** rng.uniform(-300, 300, 2000),
            rng.uniform(0, 10, 2000),
            [0.28284271247461906, 0.45015815807855303, 2.0, 1e-320, 5e-324, 1.7976931348623157e308],
        ]
    )
    for value in values.tolist():
        for digits in (2, 3, 4):
            down, up = float(bound_text(value, "down", digits)), float(bound_text(value, "up", digits))
            assert down <= value <= up, (value, digits)
            assert down == rounded(value, "down", digits) and up == rounded(value, "up", digits)
            if value >= 1e-300:  # normal numbers: off by less than one unit of the last digit
                unit = 10.0 ** (math.floor(math.log10(value)) - digits + 1)
                assert value - down < unit * (1 + 1e-9)
                assert up - value < unit * (1 + 1e-9) or up == math.inf  # 1.8e308 is beyond the floats
    assert bound_text(0.28284271247461906, "down") == "0.282"
    assert bound_text(6.283185307179586, "up", 4) == "6.284"
    from fydik_cli.stability import StableStep

    predicted = StableStep("rk4", 0.28284271247461906, 10.0, (0.0, 0.0))
    assert predicted.step_text() == "0.282" and predicted.suggestion() == 0.28
    # a step within the estimate (the blow-up advice for a structure that stiffened) is
    # never printed as above it: more digits, still rounded down
    assert predicted.step_text(at_least=0.2828) == "0.2828" and predicted.step_text(at_least=0.28284) == "0.28284"


def test_validate_prints_a_stable_step_that_is_stable(tmp_path):
    (tmp_path / "ten.yaml").write_text(TEN_RAD)
    done = fydik_process(["validate", "ten.yaml"], tmp_path)
    assert done.returncode == 0, done.stderr
    assert "stable step h <= 0.282 s for rk4 (highest frequency <= 10 rad/s" in done.stdout
    # what is printed is stable, the value rounded to nearest is not
    assert amplification_excess("rk4", 0.282, 10.0, 0.0) <= 1e-12 < amplification_excess("rk4", 0.283, 10.0, 0.0)
    done = fydik_process(["validate", str(OSCILLATOR)], tmp_path)
    assert "highest frequency <= 6.284 rad/s" in done.stdout  # 2 pi = 6.28318…: a bound rounds up


def test_run_warning_and_blow_up_advice_print_the_step_rounded_down(tmp_path):
    (tmp_path / "ten.yaml").write_text(TEN_RAD)
    done = fydik_process(
        ["run", "ten.yaml", "-q", "-o", "ten.nc", "--set", "solver.step=0.3", "--set", "solver.end_time=300"], tmp_path
    )
    assert done.returncode == 1, done.stderr
    warning, error = (
        next(line for line in done.stderr.splitlines() if line.startswith(start))
        for start in ("warning: solver.step", "error: the run blew up")
    )
    assert "exceeds the estimated stable step 0.282 s of rk4" in warning and "try solver.step=0.28" in warning
    assert "above the stable step of rk4 estimated at 0.282 s" in error and "try solver.step=0.28" in error
    assert "0.283" not in done.stderr


# --- any finite positive input --------------------------------------------------------

EXTREMES = [1e-320, 5e-324, 1e-300, 1e-150, 1.0, 1e150, 1e300, 1.7e308]


def one_spring(mass: float, k: float, method: str = "rk4", damping: float = 0.0):
    """The wall-and-mass oscillator with any mass (set in the compiled scene, past the
    validation that refuses subnormal masses): omega = sqrt(k / m) exactly for Gershgorin."""
    text = TEN_RAD.replace("k: 100", f"k: {k!r}").replace("rk4", method)
    if damping:
        text += f"damping: {{c: {damping!r}}}\n"
    compiled = compile_scene(fydik.load_text(text))
    with np.errstate(all="ignore"):
        masses = np.full(2, mass)
        compiled.scene = compiled.scene._replace(mass=masses, inverse_mass=1.0 / masses)
        if damping:
            compiled.scene.linear_damp_cm[:] = damping * masses
    return compiled


@pytest.mark.parametrize("mass", EXTREMES)
@pytest.mark.parametrize("k", EXTREMES)
def test_the_estimate_survives_any_finite_mass_and_stiffness(mass, k):
    """No exception, no numpy warning, and the true bound: omega = sqrt(k / m) (computed in
    logarithms here), rk4's step 2 sqrt(2) / omega; beyond the float range (omega^2 > 1e616)
    it says so and gives no stable step."""
    import warnings

    log_omega = 0.5 * (math.log(k) - math.log(mass))
    omega = math.exp(log_omega) if log_omega < 709.0 else math.inf
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        predicted = estimate(one_spring(mass, k))
        text = predicted.describe()
    if omega > 1.7e308:
        assert predicted.beyond_floats and predicted.step == 0.0 and "no step is stable" in text
        return
    assert predicted.omega_max == pytest.approx(omega, rel=1e-12)
    assert predicted.step == pytest.approx(2 * math.sqrt(2) / omega, rel=1e-12) or (
        predicted.step == 0.0 and 2 * math.sqrt(2) / omega < 5e-324
    )


@pytest.mark.parametrize("method", ["euler", "heun", "verlet", "dopri5"])
@pytest.mark.parametrize("mass, k", [(1e-300, 1e300), (1e-300, 1e-300), (1e300, 1e-300), (1e-320, 1.0)])
def test_a_damped_estimate_is_scale_free(method, mass, k):
    """With damping c = omega / 2 the limit is h = L / omega, L the method's limit at
    omega = 1, c = 1/2, at any scale of omega."""
    import warnings

    omega = math.exp(0.5 * (math.log(k) - math.log(mass)))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        predicted = estimate(one_spring(mass, k, method, damping=omega / 2))
    unit = method_limit(method, 1.0, 0.5, 0.5)
    assert predicted.damping == pytest.approx((omega / 2, omega / 2), rel=1e-12)
    assert predicted.step * omega == pytest.approx(unit, rel=1e-9)


# --- a collapsed spring stops the run -------------------------------------------------

COLLAPSE = """\
name: collapse
points:
  - {id: wall, x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {id: mass, x: 1, y: 0, mass: 1, prescribed: {x: {type: ramp, duration: 0.5, amplitude: -0.999999999}}}
springs:
  - {id: s, points: [wall, mass], function: {type: linear, k: 100}}
solver: {method: rk4, step: 0.01, end_time: 1}
"""
"""The mass is driven to 1e-9 m from the wall (a millionth of a millionth of the rest
length 1 m) and held there: the spring went on at 1e-9 m before (only exactly zero
stopped a run)."""


@pytest.mark.parametrize("method", ["euler", "heun", "rk4", "verlet", "dopri5"])
@pytest.mark.parametrize(
    "law",
    [
        "{type: linear, k: 100}",
        "{type: polynomial, coefficients: [0, 100, 0, 5]}",
        "{type: brittle, k: 100, tension_limit: 10}",
    ],
)
def test_a_spring_shorter_than_a_millionth_of_the_rest_length_stops_the_run(method, law):
    text = COLLAPSE.replace("{type: linear, k: 100}", law).replace("rk4", method)
    with pytest.raises(RunError) as info:
        fydik.simulate(fydik.load_text(text))
    message = str(info.value)
    # the step that reaches t = 0.5 s (euler evaluates at its start, the others within it too)
    assert re.match(r"spring 's' collapsed at t = 0\.(49|5) s \(", message), message
    assert "shorter than 1e-06 m, 1e-06 of the shortest rest length in the scene (its own is 1 m;" in message, message


def test_a_slack_cable_may_pass_through_any_length():
    """No force, no direction needed: a tension-only spring at 1e-9 m is no failure."""
    ds = fydik.simulate(fydik.load_text(COLLAPSE.replace("{type: linear, k: 100}", "{type: tension_only, k: 100}")))
    assert ds["spring_elongation"].values[-1, 0] + 1.0 == pytest.approx(1e-9, abs=1e-12)


def test_a_collapse_through_the_cli_names_the_spring_and_keeps_the_frames(tmp_path):
    (tmp_path / "c.yaml").write_text(COLLAPSE)
    done = fydik_process(["run", "c.yaml", "-q", "-o", "c.nc"], tmp_path)
    assert done.returncode == 1 and "Traceback" not in done.stderr, done.stderr
    assert done.stderr.splitlines()[0] == (
        "error: spring 's' collapsed at t = 0.49 s (step 49): in an evaluation of this step it was shorter than "
        "1e-06 m, 1e-06 of the shortest rest length in the scene (its own is 1 m; at the start of the step it was "
        "0.02 m long): its two points nearly coincide and its direction is lost in round-off; the structure has "
        "collapsed there (a load beyond what it carries, a step far too large, or a point driven onto another)"
    )
    assert not (tmp_path / "c.nc").exists()
    with xr.open_dataset(tmp_path / "c.partial.nc", decode_times=False) as ds:
        assert ds.sizes["time"] == 50 and ds.attrs["fydik_status"].startswith("failed: spring 's' collapsed")


def test_points_driven_together_at_the_start_name_the_collapsed_spring_not_a_later_one():
    """The prescribed motion puts 'mass' onto 'wall' at t = 0: spring 's' has no length;
    the NaN it makes in the later stages is not a second collapse (spring 't', 1.41 m long,
    was reported before: the largest index of any spring with a NaN length)."""
    text = COLLAPSE.replace(
        "{type: ramp, duration: 0.5, amplitude: -0.999999999}",
        "{type: harmonic, frequency: 1, amplitude: -1, phase: 1.5707963267948966}",
    )
    text = text.replace("springs:\n", "  - {id: c, x: 1, y: 1, mass: 1}\nsprings:\n")
    text += (
        "  - {id: t, points: [mass, c], function: {type: linear, k: 100}}\n"
        "rotational_springs:\n  - {springs: [s, t], function: {type: linear, k: 1}}\n"
    )
    text = (
        text.replace("solver: {method: rk4, step: 0.01, end_time: 1}\n", "")
        + "solver: {method: rk4, step: 0.01, end_time: 1}\n"
    )
    loaded = fydik.load_text(text)
    assert "no step is stable" in estimate(compile_scene(loaded)).describe()  # and no exception
    with pytest.raises(RunError) as info:
        fydik.simulate(loaded)
    assert str(info.value).startswith(
        "spring 's' collapsed at t = 0 s (step 0)"
    ) and "at the start of the step it was 0 m long" in str(info.value), str(info.value)
