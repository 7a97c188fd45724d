"""`fydik accuracy`: the work-precision ladder on the pendulum (a short window, 4 halvings of h)."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from fydik_cli import accuracy
from fydik_cli.cli import app
from fydik_cli.errors import FydikError
from fydik_cli.solvers import METHODS

ROOT = Path(__file__).resolve().parents[1]
PENDULUM = ROOT / "scenarios" / "pendulum.yaml"
METHODS_UNDER_TEST = ["euler", "modified_euler", "heun", "rk4", "verlet", "dopri5"]
TARGET = 1e-6

runner = CliRunner()


@pytest.fixture(scope="module")
def command(tmp_path_factory):
    folder = tmp_path_factory.mktemp("accuracy")
    csv_path, png_path = folder / "table.csv", folder / "wp.png"
    result = runner.invoke(
        app,
        [
            "accuracy",
            str(PENDULUM),
            "--methods",
            ",".join(METHODS_UNDER_TEST),
            "--levels",
            "4",
            "--target",
            str(TARGET),
            "--csv",
            str(csv_path),
            "--plot",
            str(png_path),
        ],
    )
    rows = list(csv.DictReader(csv_path.open())) if csv_path.exists() else []
    return result, rows, csv_path, png_path


@pytest.fixture(scope="module")
def study():
    return accuracy.study(PENDULUM, methods=METHODS_UNDER_TEST, levels=4)


def test_command_writes_csv_and_png(command):
    result, rows, csv_path, png_path = command
    assert result.exit_code == 0, result.output
    assert csv_path.stat().st_size > 0 and len(rows) == 4 * len(METHODS_UNDER_TEST)
    assert png_path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # it says what it did: the window and the reference
    assert "first 0.04 s of 5.6 s" in result.output and "reference rk4" in result.output


@pytest.mark.parametrize("method", ["euler", "modified_euler", "heun", "rk4", "verlet"])
def test_observed_order_at_the_finest_level(study, method):
    # the pendulum starts from rest at 120 degrees: euler's first halvings are pre-asymptotic,
    # so the order is read between the two finest levels (where every method is asymptotic)
    finest = study.method_runs(method)[-1]
    expected = METHODS[method].order
    assert abs(finest.order_end - expected) <= 0.4, (method, finest)
    assert abs(finest.order_max - expected) <= 0.4, (method, finest)


def test_errors_fall_with_h(study):
    for method in ("euler", "heun", "rk4", "verlet"):
        errors = [r.error_max for r in study.method_runs(method)]
        assert errors == sorted(errors, reverse=True), (method, errors)


def test_target_is_met(command, study):
    result, rows, *_ = command
    choice = accuracy.choose(study, TARGET)
    assert choice.run is not None and choice.run.error_max <= TARGET
    assert choice.full_run_time > 0 and choice.full_steps > 0
    assert f"target {TARGET:g} m: cheapest is" in result.output
    assert "Chosen by the count of force evaluations, not by wall time" in result.output
    chosen = result.output.split("cheapest is ", 1)[1].split()[0]
    within = [r for r in rows if float(r["error_max"]) <= TARGET]
    fewest = min(int(r["evaluations"]) for r in within)
    assert any(r["method"] == chosen and int(r["evaluations"]) == fewest for r in within)
    assert choice.run.evaluations == min(r.evaluations for r in study.runs if r.error_max <= TARGET)


def test_the_module_returns_the_numbers_of_the_table(command, study):
    _, rows, *_ = command
    assert len(rows) == len(study.runs)
    for row, run in zip(rows, study.runs):
        assert row["method"] == run.method and int(row["steps"]) == run.steps
        assert float(row["step"]) == pytest.approx(run.step, rel=1e-12)
        # the runs are deterministic: the same errors and orders (wall times differ)
        for key in ("error_end", "error_max", "order_end", "order_max"):
            a, b = float(row[key]), getattr(run, key)
            assert (math.isnan(a) and math.isnan(b)) or a == pytest.approx(b, rel=1e-9), (key, row, run)
    table = study.rows()
    assert [r["error_max"] for r in table] == [r.error_max for r in study.runs]


def test_bad_input_exits_2(tmp_path):
    bad = runner.invoke(app, ["accuracy", str(ROOT / "tests" / "bad_scenarios" / "wrong_types.yaml")])
    assert bad.exit_code == 2
    unknown = runner.invoke(app, ["accuracy", str(PENDULUM), "--methods", "rk5"])
    assert unknown.exit_code == 2 and "unknown method rk5" in unknown.output
    assert issubclass(accuracy.AccuracyError, FydikError) and accuracy.AccuracyError.exit_code == 2
    levels = runner.invoke(app, ["accuracy", str(PENDULUM), "--levels", "0"])
    assert levels.exit_code == 2


def synthetic_study(runs):
    return accuracy.Study(
        "synthetic",
        window=0.1,
        full_end_time=1.0,
        scenario_step=1e-3,
        levels=3,
        frame_interval=0.01,
        frames=10,
        reference_method="rk4",
        reference_step=1e-5,
        reference_steps=10_000,
        reference_evaluations=40_000,
        reference_wall_time=0.04,
        scale=1.0,
        runs=runs,
    )


def test_the_choice_is_the_fewest_evaluations_whatever_the_timings():
    """Runs that all reach the target: the cheapest by count wins however noisy the clock
    (wall times of ~0.1 s drawn at random, the larger runs often timed faster)."""
    rng = np.random.default_rng(12)
    ladder = [
        ("rk4", 0, 1e-3, 100, 400, 6e-13),
        ("rk4", 1, 5e-4, 200, 800, 4e-14),
        ("heun", 2, 2.5e-4, 400, 800, 9e-7),
        ("modified_euler", 2, 2.5e-4, 400, 800, 8e-7),
        ("verlet", 2, 2.5e-4, 400, 400, 5e-7),
        ("dopri5", 0, 1e-2, 10, 61, 9e-4),
    ]
    for _ in range(200):
        runs = [
            accuracy.Run(method, level, h, None, steps, evaluations, float(rng.uniform(0.05, 0.15)), error, error)
            for method, level, h, steps, evaluations, error in ladder
        ]
        study = synthetic_study(runs)
        loose = accuracy.choose(study, 1e-6)  # rk4 at h0 and verlet both take 400: the smaller error wins
        assert (loose.run.method, loose.run.step) == ("rk4", 1e-3)
        assert loose.full_evaluations == 4_000
        assert loose.full_run_time == pytest.approx(4_000 * 0.04 / 40_000)  # the reference's cost, not the run's
        tight = accuracy.choose(study, 1e-13)
        assert (tight.run.method, tight.run.step) == ("rk4", 5e-4)
        assert accuracy.choose(study, 1e-3).run.method == "dopri5"
        assert accuracy.choose(study, 1e-15).run is None
