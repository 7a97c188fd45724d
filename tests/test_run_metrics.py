"""`metrics:` of a scenario in a single run: computed at its end (by the code a sweep uses),
printed by `fydik run`, stored in the result file (and in `simulate`'s dataset), also
when the run resumed; the values checked against the time histories through xarray."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import netCDF4
import numpy as np
import pytest
from scenes import chain

import fydik_cli as fydik
from fydik_cli import checkpoint as ck
from fydik_cli.measure import compute
from fydik_cli.runner import Interrupted, run
from fydik_cli.scenario.metrics import RESERVED

SCENE = (
    chain("2", loaded=False)
    + """metrics:
  - {name: tip_final, variable: y, at: c, reduce: final}
  - {name: tip_initial_speed, variable: speed, at: c, reduce: initial}
  - {name: peak_force, variable: spring_force, reduce: max_abs}
  - {name: t_lowest, variable: y, at: c, reduce: time_of_min}
  - {name: energy_end, variable: total_energy, reduce: final}
  - {name: never, variable: y, at: c, reduce: first_time_above, threshold: 100}
  - {name: worst_damage, variable: spring_damage, reduce: max}
"""
)


def expected(ds) -> dict[str, float]:
    """The metrics of SCENE from the time histories, by xarray."""
    c = list(ds.point_id.values).index("c")
    return {
        "tip_final": float(ds.y[-1, c]),
        "tip_initial_speed": float(np.hypot(ds.vx[0, c], ds.vy[0, c])),
        "peak_force": float(abs(ds.spring_force).max()),
        "t_lowest": float(ds.time[int(np.argmin(ds.y.values[:, c]))]),
        "energy_end": float(ds.kinetic_energy[-1] + ds.elastic_energy[-1]),
        "never": math.nan,
        "worst_damage": 0.0,
    }  # no spring has a history-dependent law: none is damaged


def assert_metrics_stored(path: Path):
    with fydik.open_result(path) as ds:
        assert ds.attrs["fydik_metrics"].split() == list(expected(ds))
        for name, value in expected(ds).items():
            assert ds[name].dims == () and "time" not in ds[name].coords, name
            np.testing.assert_array_equal(ds[name].values, value, err_msg=name)
        assert ds.tip_final.attrs == {"long_name": "final of y at point c", "units": "m"}
        assert ds.t_lowest.attrs["units"] == "s" and ds.tip_initial_speed.attrs["units"] == "m s-1"
        assert ds.peak_force.attrs["long_name"] == "max_abs of spring_force over all springs"
        assert ds.never.attrs["long_name"] == "first_time_above 100 m of y at point c"
        return {name: float(ds[name]) for name in expected(ds)}


def test_fydik_run_prints_and_stores_the_metrics(tmp_path):
    scenario, target = tmp_path / "chain.yaml", tmp_path / "chain.nc"
    scenario.write_text(SCENE)
    command = [sys.executable, "-m", "fydik_cli", "run", str(scenario), "-o", str(target)]
    done = subprocess.run(command, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    values = assert_metrics_stored(target)
    table = done.stderr[done.stderr.index("metrics:") :].splitlines()
    assert len(table) == 1 + len(values)
    for line, (name, value) in zip(table[1:], values.items()):
        assert line.split()[0] == name
        if math.isnan(value):
            assert "no value" in line
        else:
            assert float(line.split()[1]) == pytest.approx(value, rel=1e-5), line
    assert table[1].endswith("m  final of y at point c")
    quiet = subprocess.run(command + ["-q"], capture_output=True, text=True, timeout=600)
    assert quiet.returncode == 0 and quiet.stderr == "", quiet.stderr


def test_a_resumed_run_stores_the_metrics_of_all_its_frames(tmp_path):
    """`initial` and `time_of_min` look at frames the first, interrupted process wrote."""
    loaded = fydik.load_text(SCENE)
    reference = run(loaded, tmp_path / "whole.nc")
    target = tmp_path / "resumed.nc"
    settings = ck.settings(loaded.scenario.output, target, "200")

    def stop(t, step):
        if step >= 1200:
            raise KeyboardInterrupt

    with pytest.raises(Interrupted):
        run(loaded, target, progress=stop, checkpoint=settings)
    with netCDF4.Dataset(partial_path := target.with_name("resumed.partial.nc")) as partial:
        assert "fydik_metrics" not in partial.ncattrs() and partial_path.exists()
    resumed = run(loaded, target, checkpoint=settings, resume=True)
    assert resumed.resumed_from is not None and resumed.resumed_from[1] >= 1000
    assert assert_metrics_stored(target) == pytest.approx(assert_metrics_stored(reference.path), nan_ok=True)
    assert resumed.metrics == reference.metrics
    assert resumed.metrics == compute(loaded.scenario.metrics, target)  # what a sweep computes from the file


def test_simulate_carries_the_metrics():
    ds = fydik.simulate(fydik.load_text(SCENE))
    for name, value in expected(ds).items():
        np.testing.assert_array_equal(ds[name].values, value, err_msg=name)


def test_metric_extremes_over_all_elements_read_the_frames_in_blocks(tmp_path, monkeypatch):
    """An extreme over every element reads a block of frames at a time (bounded memory):
    the same value whatever the block."""
    from fydik_cli import measure

    path = run(fydik.load_text(SCENE), tmp_path / "chain.nc").path
    metrics = fydik.load_text(SCENE).scenario.metrics
    whole = compute(metrics, path)
    monkeypatch.setattr(measure, "BLOCK_VALUES", 5)  # two frames of two springs, three of points
    assert compute(metrics, path) == pytest.approx(whole, nan_ok=True)


def test_every_name_in_a_result_file_is_reserved_for_metrics(tmp_path):
    """A metric is a variable of the run's file and of the collected sweep: it cannot take
    the name of any variable or dimension either holds (history laws and events included)."""
    text = SCENE.replace(
        "{id: ab, points: [a, b], function: {type: linear, k: 100}}",
        "{id: ab, points: [a, b], function: {type: brittle, k: 100, tension_limit: 1.0e-3}}",
    )
    text = text.replace(
        "{springs: [ab, bc], function: {type: linear, k: 5}}",
        "{springs: [ab, bc], function: {type: plastic, k: 5, yield_force: 1.0e-3}}",
    )
    path = run(fydik.load_text(text), tmp_path / "all.nc").path
    with netCDF4.Dataset(path) as ds:
        metrics = set(ds.getncattr("fydik_metrics").split())
        names = (set(ds.variables) | set(ds.dimensions)) - metrics
        assert {"event_time", "spring_damage", "rotational_plastic_rotation"} <= names
    assert names - RESERVED == set()
