"""Sweeps: declaring cases, validating them all first, running them on every executor with
identical results, sharding, resuming after a kill, metrics and collecting.

The scenario is the exact oscillator (conftest), small enough that a case takes
milliseconds; only the kill test makes cases long enough to be caught mid-way.
"""

from __future__ import annotations

import json
import math
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import netCDF4
import numpy as np
import pytest
import xarray as xr
import yaml
from typer.testing import CliRunner

import fydik_cli as fydik
from fydik_cli.cli import app
from fydik_cli.errors import InvalidCases, ScenarioError, SweepError
from fydik_cli.scenario.sweeps import Sweep
from fydik_cli.sweep import case_id, expand, from_options, make_executor, make_plan, run_sweep, select
from fydik_cli.sweep.collect import collect
from fydik_cli.sweep.declare import override, yaml_scalar
from fydik_cli.sweep.manifest import read_manifest

cli = CliRunner()

METRICS = """
metrics:
  - {name: amplitude, variable: displacement, at: mass, reduce: max}
  - {name: x_end, variable: x, at: mass, reduce: final}
  - {name: t_peak, variable: x, at: mass, reduce: time_of_max}
  - {name: crossing, variable: x, at: mass, reduce: first_time_below, threshold: 1.0}
  - {name: max_force, variable: spring_force, reduce: max_abs}
  - {name: energy_end, variable: total_energy, reduce: final}
"""
GRID = """
sweep:
  grid:
    parameters.k: [50, 100, 200]
    points[mass].velocity[0]: {type: linspace, start: 0.5, stop: 1.5, num: 2}
"""


@pytest.fixture
def sweep_file(tmp_path, oscillator_text) -> Path:
    path = tmp_path / "osc.yaml"
    path.write_text(oscillator_text + METRICS + GRID)
    return path


def datasets_equal(a: Path, b: Path) -> bool:
    """Every variable bit for bit (the history attribute holds a time stamp)."""
    with netCDF4.Dataset(a) as x, netCDF4.Dataset(b) as y:
        return set(x.variables) == set(y.variables) and all(
            np.array_equal(np.asarray(x[v][:]), np.asarray(y[v][:])) for v in x.variables
        )


def results(folder: Path) -> dict:
    return {r.case: (r.status, r.metrics) for r in read_manifest(folder).values()}


# --- declaring -----------------------------------------------------------------------


def test_grid_zip_random_and_cases_combine_as_a_product():
    sweep = Sweep.model_validate(
        {
            "grid": {"parameters.a": [1, 2], "parameters.b": {"type": "arange", "start": 0, "stop": 3, "step": 1}},
            "zip": {"parameters.c": [10, 20], "parameters.d": ["x", "y"]},
            "cases": [{"parameters.e": True}, {"parameters.e": False}],
        }
    )
    cases = expand(sweep)
    assert len(cases) == 2 * 3 * 2 * 2
    assert cases[0] == {
        "parameters.a": 1,
        "parameters.b": 0,
        "parameters.c": 10,
        "parameters.d": "x",
        "parameters.e": True,
    }
    assert cases[1]["parameters.e"] is False  # the last block varies fastest
    assert {(c["parameters.c"], c["parameters.d"]) for c in cases} == {(10, "x"), (20, "y")}  # paired


def test_ranges():
    def values(spec):
        return expand(Sweep.model_validate({"grid": {"parameters.p": spec}}))

    assert [c["parameters.p"] for c in values({"type": "linspace", "start": 0.5, "stop": 1.5, "num": 11})] == [
        0.5,
        0.6,
        0.7,
        0.8,
        0.9,
        1.0,
        1.1,
        1.2,
        1.3,
        1.4,
        1.5,
    ]  # tidied: 0.6, not 0.6000000000000001
    assert [c["parameters.p"] for c in values({"type": "logspace", "start": 1, "stop": 1000, "num": 4})] == [
        1.0,
        10.0,
        100.0,
        1000.0,
    ]
    assert [c["parameters.p"] for c in values({"type": "arange", "start": 0, "stop": 1, "step": 0.25})] == [
        0.0,
        0.25,
        0.5,
        0.75,
    ]  # stop excluded
    assert [c["parameters.p"] for c in values({"type": "arange", "start": 0, "stop": 0.3, "step": 0.1})] == [
        0.0,
        0.1,
        0.2,
    ]  # 0.30000000000000004 is 'stop' within round-off
    assert values([1e3, "2e3"])[1]["parameters.p"] == 2000.0  # YAML's text '2e3' is a number


def test_random_samples_are_seeded_and_latin_hypercube_fills_every_stratum():
    block = {
        "samples": 50,
        "seed": 7,
        "method": "latin_hypercube",
        "values": {
            "parameters.a": {"type": "uniform", "low": 2, "high": 4},
            "parameters.b": {"type": "normal", "mean": 10, "std": 2},
            "parameters.c": {"type": "loguniform", "low": 1, "high": 100},
        },
    }
    first = expand(Sweep.model_validate({"random": block}))
    again = expand(Sweep.model_validate({"random": block}))
    other = expand(Sweep.model_validate({"random": {**block, "seed": 8}}))
    assert first == again and first != other
    a = np.array([c["parameters.a"] for c in first])
    b = np.array([c["parameters.b"] for c in first])
    c = np.array([c["parameters.c"] for c in first])
    # Latin hypercube: each of the 50 equal-probability strata holds exactly one sample
    assert sorted(np.floor((a - 2) / 2 * 50).astype(int)) == list(range(50))
    from statistics import NormalDist

    cdf = np.array([NormalDist(10, 2).cdf(v) for v in b])
    assert sorted(np.floor(cdf * 50).astype(int)) == list(range(50))
    assert sorted(np.floor(np.log10(c) / 2 * 50).astype(int)) == list(range(50))
    independent = expand(Sweep.model_validate({"random": {**block, "method": "independent"}}))
    assert len(independent) == 50 and independent != first


@pytest.mark.parametrize("value", [0.1, 1e-5, 1e20, 2.5e-300, -3.0, 1 / 3, 123456789.123, 7, True, "rk4"])
def test_override_values_round_trip_exactly(value):
    parsed = yaml.safe_load(yaml_scalar(value))
    assert parsed == value and type(parsed) is type(value)


def test_command_line_declaration_matches_the_file_section(tmp_path):
    csv = tmp_path / "cases.csv"
    csv.write_text("parameters.e,solver.method\n1.5,rk4\n2,heun\n")
    sweep = from_options(
        grid=["parameters.a=1,2", "parameters.b=linspace(0,1,3)"],
        zips=["parameters.c=1,2"],
        samples_of=["parameters.d=normal(1,0.1)"],
        samples=3,
        seed=1,
        cases_file=csv,
    )
    assert sweep == Sweep.model_validate(
        {
            "grid": {"parameters.a": [1, 2], "parameters.b": {"type": "linspace", "start": 0, "stop": 1, "num": 3}},
            "zip": {"parameters.c": [1, 2]},
            "random": {"samples": 3, "seed": 1, "values": {"parameters.d": {"type": "normal", "mean": 1, "std": 0.1}}},
            "cases": [{"parameters.e": 1.5, "solver.method": "rk4"}, {"parameters.e": 2, "solver.method": "heun"}],
        }
    )
    assert from_options() is None
    with pytest.raises(ScenarioError, match="random samples need --seed"):
        from_options(samples_of=["parameters.d=uniform(0,1)"], samples=3)
    with pytest.raises(ScenarioError, match="unknown range 'linspase'"):
        from_options(grid=["parameters.a=linspase(0,1,3)"])


@pytest.mark.parametrize(
    "section, message",
    [
        ("grid: {parameters.k: 5}", "must be a list of values or a range"),
        ("grid: {parameters.k: {type: linspace, start: 0, stop: 1}}", "missing required key 'num'"),
        ("zip: {parameters.k: [1, 2], parameters.m: [1]}", "zipped lists must have the same length"),
        ("grid: {output.path: [a.nc]}", "cannot be swept"),
        ("grid: {parameters.k: [1], 'parameters .k': [2]}", "swept twice"),
        ("grid: {parameters.k: [1, .inf]}", "must be a finite number"),
        (
            "random: {samples: 3, seed: 1, values: {parameters.k: {type: uniform, low: 2, high: 1}}}",
            "high must be > low",
        ),
        ("cases: [{parameters.k: 1}, {parameters.m: 2}]", "every case must set the same paths"),
    ],
)
def test_bad_sweep_sections_are_reported_with_their_place(oscillator_text, section, message):
    with pytest.raises(ScenarioError, match=message) as info:
        fydik.load_text(oscillator_text + "sweep:\n  " + section + "\n")
    assert all(p.line is not None for p in info.value.problems)


def test_bad_metrics_are_reported(oscillator_text):
    bad = (
        oscillator_text
        + """
metrics:
  - {name: a, variable: x, at: nowhere, reduce: max}
  - {name: a, variable: x, reduce: final}
  - {name: b, variable: kinetic_energy, reduce: first_time_above}
"""
    )
    with pytest.raises(ScenarioError) as info:
        fydik.load_text(bad)
    text = str(info.value)
    assert "needs 'at'" in text and "needs a threshold" in text
    with pytest.raises(ScenarioError, match="unknown point 'nowhere'"):
        fydik.load_text(oscillator_text + "metrics:\n  - {name: a, variable: x, at: nowhere, reduce: max}\n")
    with pytest.raises(ScenarioError, match="needs 'energy' in output.variables"):
        fydik.load_text(
            oscillator_text.replace("output: {every: 10}", "output: {every: 10, variables: [position]}")
            + "metrics:\n  - {name: e, variable: kinetic_energy, reduce: max}\n"
        )


def test_case_id_is_the_normalised_scenario(oscillator_text):
    base = fydik.load_text(oscillator_text)
    same = fydik.load_text(oscillator_text.replace("k: 100.0", "k: 50 * 2"), ["output.path=elsewhere.nc"])
    other = fydik.load_text(oscillator_text, ["parameters.k=100.0000001"])
    with_sweep = fydik.load_text(oscillator_text + METRICS + GRID)
    assert case_id(base) == case_id(same) == case_id(with_sweep) != case_id(other)
    assert len(case_id(base)) == 16


# --- planning ------------------------------------------------------------------------


def test_plan_lists_every_case_with_count_size_and_time(sweep_file, tmp_path):
    result = cli.invoke(app, ["sweep", str(sweep_file), "--plan", "-o", str(tmp_path / "out"), "--workers", "2"])
    assert result.exit_code == 0, result.output
    out = result.output
    assert "osc: 6 cases over parameters.k (3 values) x points[mass].velocity[0] (2 values)" in out
    assert re.search(r"output: about \d+ kB uncompressed", out) and "of compute" in out and "on 2 workers" in out
    rows = [line for line in out.splitlines() if line.split()[-2:] == ["to", "run"]]
    assert len(rows) == 6
    assert not (tmp_path / "out").exists()  # nothing ran, nothing was written


def test_an_invalid_case_is_reported_with_its_values_and_nothing_runs(sweep_file, tmp_path):
    folder = tmp_path / "out"
    result = cli.invoke(
        app,
        ["sweep", str(sweep_file), "-o", str(folder), "--grid", "parameters.m=1,-2", "--grid", "solver.step=1e-3,2"],
    )
    assert result.exit_code == 2
    assert "3 of 4 cases are invalid scenarios; nothing was run" in result.output
    assert "case 1 (parameters.m=1, solver.step=2):" in result.output
    assert "solver.step (line 9): step 2 is larger than end_time 1" in result.output
    assert "case 2 (parameters.m=-2, solver.step=0.001):" in result.output
    assert "points[1].mass (line 6): must be > 0, got -2.0" in result.output
    assert not folder.exists()


def test_sweeping_an_unknown_parameter_or_nothing_is_an_error(sweep_file, tmp_path, oscillator_text):
    with pytest.raises(ScenarioError, match="'parameters.kk' is not a parameter"):
        make_plan(sweep_file, sweep=from_options(grid=["parameters.kk=1,2"]))
    with pytest.raises(InvalidCases, match="1 of 2 cases"):
        make_plan(sweep_file, sweep=from_options(grid=["parameters.k=1.0,1"]))  # the same case twice
    plain = tmp_path / "plain.yaml"
    plain.write_text(oscillator_text)
    with pytest.raises(SweepError, match="declares no sweep"):
        make_plan(plain)


# --- running -------------------------------------------------------------------------


def test_dask_process_pool_and_serial_give_identical_results(sweep_file, tmp_path):
    plan = make_plan(sweep_file)
    folders = {}
    for name, executor in (
        ("serial", make_executor(1)),
        ("pool", make_executor(2)),
        ("dask", make_executor(2, dask="local")),
    ):
        folders[name] = tmp_path / name
        outcome = run_sweep(plan, folders[name], executor)
        assert outcome.complete and len(outcome.records) == 6, [r.error for r in outcome.records]
        if name == "pool":  # measured, not assumed: from starting a worker to its being ready
            assert outcome.worker_start is not None and outcome.worker_start > 0
    assert {r.worker for r in read_manifest(folders["pool"]).values()} != {
        r.worker for r in read_manifest(folders["serial"]).values()
    }
    reference = results(folders["serial"])
    for name in ("pool", "dask"):
        assert results(folders[name]) == reference
        for case in plan.cases:
            assert datasets_equal(folders["serial"] / f"{case.id}.nc", folders[name] / f"{case.id}.nc")


def test_shards_cover_every_case_once_and_collect_like_the_whole(sweep_file, tmp_path):
    plan = make_plan(sweep_file)
    for n in (1, 2, 4, 7):
        ids = [c.id for k in range(n) for c in plan.shard(k, n)]
        assert sorted(ids) == sorted(c.id for c in plan.cases)
    folder = tmp_path / "sharded"
    for k in range(4):
        result = cli.invoke(app, ["sweep", str(sweep_file), "-o", str(folder), "--shard", f"{k}/4", "-w", "1", "-q"])
        assert result.exit_code == 0, result.output
    assert sorted(p.name for p in folder.glob("manifest*")) == [f"manifest.shard-{k}-of-4.jsonl" for k in range(4)]
    whole = tmp_path / "whole"
    run_sweep(plan, whole, make_executor(1))
    assert results(folder) == results(whole)
    collect(folder, tmp_path / "a.nc")
    collect(whole, tmp_path / "b.nc")
    with fydik.open_result(tmp_path / "a.nc") as a, fydik.open_result(tmp_path / "b.nc") as b:
        xr.testing.assert_identical(
            a.drop_vars(["wall_time", "compute_time"]), b.drop_vars(["wall_time", "compute_time"])
        )
    assert cli.invoke(app, ["sweep", str(sweep_file), "-o", str(folder), "--shard", "4/4"]).exit_code == 2


def test_resume_skips_finished_cases_keeps_failed_ones_and_force_reruns(sweep_file, tmp_path):
    folder = tmp_path / "out"
    # solver.method=euler with a large step blows up for the stiff springs: 'failed'
    unstable = from_options(grid=["parameters.k=1,1e12"], zips=["solver.step=0.01"])
    plan = make_plan(sweep_file, ["solver.method=euler"], unstable)
    first = run_sweep(plan, folder, make_executor(1))
    assert [r.status for r in sorted(first.records, key=lambda r: r.index)] == ["done", "failed"]
    assert all(bool(r.error) == (r.status == "failed") for r in first.records)
    failed = next(r for r in first.records if r.status == "failed")
    assert (folder / f"{failed.case}.partial.nc").exists()  # its frames up to the blow-up
    again = run_sweep(plan, folder, make_executor(1))
    assert again.records == [] and len(again.selection.done) == 1 and len(again.selection.failed) == 1
    retried = run_sweep(plan, folder, make_executor(1), retry_failed=True)
    assert [r.status for r in retried.records] == ["failed"]
    forced = run_sweep(plan, folder, make_executor(1), force=True)
    assert len(forced.records) == 2


def test_metrics_agree_with_the_time_history(sweep_file, tmp_path):
    plan = make_plan(sweep_file)
    run_sweep(plan, tmp_path / "out", make_executor(1))
    for case in plan.cases:
        record = read_manifest(tmp_path / "out")[case.id]
        with fydik.open_result(tmp_path / "out" / record.file) as ds:
            x, t = ds.x.values[:, 1], ds.time.values
            m = record.metrics
            assert m["amplitude"] == pytest.approx(np.abs(x - 1).max())
            assert m["x_end"] == x[-1] and m["t_peak"] == t[np.argmax(x)]
            assert m["crossing"] == t[np.flatnonzero(x < 1.0)[0]]
            assert m["max_force"] == np.abs(ds.spring_force.values).max()
            assert m["energy_end"] == float(ds.kinetic_energy[-1] + ds.elastic_energy[-1])
            k, v0 = case.values["parameters.k"], case.values["points[mass].velocity[0]"]
            assert m["amplitude"] == pytest.approx(v0 / math.sqrt(k), rel=1e-3)  # frames every 0.01 s


def test_metrics_added_later_are_computed_from_the_files(sweep_file, tmp_path, oscillator_text):
    folder = tmp_path / "out"
    bare = tmp_path / "bare.yaml"
    bare.write_text(oscillator_text + GRID)
    run_sweep(make_plan(bare), folder, make_executor(1))
    assert all(r.metrics == {} for r in read_manifest(folder).values())
    outcome = run_sweep(make_plan(sweep_file), folder, make_executor(1))  # same cases, now with metrics
    assert outcome.records == []
    assert all(
        set(r.metrics) == {"amplitude", "x_end", "t_peak", "crossing", "max_force", "energy_end"}
        for r in read_manifest(folder).values()
    )


def test_cases_run_before_their_metrics_were_declared_collect_with_the_others(sweep_file, tmp_path, oscillator_text):
    """A case's file stores the metrics its run knew; the manifest holds them all, and the
    collected dataset takes them from there: files with and without them stack alike."""
    folder = tmp_path / "out"
    bare = tmp_path / "bare.yaml"
    bare.write_text(oscillator_text)
    run_sweep(make_plan(bare, sweep=from_options(grid=["parameters.k=50,100"])), folder, make_executor(1))
    outcome = run_sweep(
        make_plan(sweep_file, sweep=from_options(grid=["parameters.k=50,100,200"])),
        folder,
        make_executor(1),
        replan=True,
    )  # a new plan (metrics, a case more) into the folder
    assert len(outcome.records) == 1  # k = 200 ran with the metrics, k = 50 and 100 got them from their files
    collected = collect(folder, tmp_path / "all.nc")
    assert collected.histories, collected.reason
    with fydik.open_result(tmp_path / "all.nc") as ds:
        assert ds.x.dims == ("case", "time", "point") and list(ds.k.values) == [50, 100, 200]
        assert ds.amplitude.dims == ("case",) and ds.amplitude.attrs["units"] == "m"
        np.testing.assert_allclose(ds.amplitude, 1 / np.sqrt(ds.k), rtol=1e-3)


def test_a_torn_manifest_line_is_skipped_and_fenced_off(sweep_file, tmp_path):
    plan = make_plan(sweep_file)
    folder = tmp_path / "out"
    run_sweep(plan, folder, make_executor(1))
    manifest = folder / "manifest.jsonl"
    lines = manifest.read_text().splitlines()
    manifest.write_text("\n".join(lines[:-1]) + "\n" + lines[-1][:30])  # killed mid-write
    outcome = run_sweep(plan, folder, make_executor(1))
    assert len(outcome.records) == 1  # only the torn case reruns
    assert len(read_manifest(folder)) == 6
    assert all(json.loads(line) for line in manifest.read_text().splitlines() if not line.startswith(lines[-1][:30]))


def _slow_sweep(tmp_path, oscillator_text, end_time: int = 60) -> Path:
    path = tmp_path / "slow.yaml"
    text = oscillator_text.replace("end_time: 1", f"end_time: {end_time}").replace(
        "output: {every: 10}", "output: {every: 5000}"
    )
    path.write_text(
        text + METRICS + "sweep:\n  grid:\n    parameters.k: {type: linspace, start: 50, stop: 150, num: 10}\n"
    )
    return path


def _wait_for(predicate, timeout=180.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.05)
    return False


def _lines(path: Path) -> int:
    return len(path.read_text().splitlines()) if path.exists() else 0


def test_a_killed_sweep_resumes_and_completes_with_the_same_results(tmp_path, oscillator_text):
    scenario = _slow_sweep(tmp_path, oscillator_text)
    folder = tmp_path / "out"
    command = [sys.executable, "-m", "fydik_cli", "sweep", str(scenario), "-o", str(folder), "-w", "2", "-q"]
    driver = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        assert _wait_for(lambda: _lines(folder / "manifest.jsonl") >= 2), (
            driver.stderr.read() if driver.poll() is not None else "no case finished"
        )
        os.kill(driver.pid, signal.SIGKILL)
        driver.wait(10)
    finally:
        if driver.poll() is None:
            driver.kill()
    done_before = len(read_manifest(folder))
    assert 2 <= done_before < 10
    resumed = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    final = read_manifest(folder)
    assert len(final) == 10 and all(r.status == "done" for r in final.values())
    assert _lines(folder / "manifest.jsonl") < 10 + 2 + 2  # the resumed run reran at most the running cases
    reference = tmp_path / "reference"
    run_sweep(make_plan(scenario), reference, make_executor(1))
    assert results(folder) == results(reference)
    for record in final.values():
        assert datasets_equal(folder / record.file, reference / record.file)
    # no killed worker's own partial file ('<id>.<pid>-<hex>.partial.nc', worker.run_case) is left
    assert not [p.name for p in folder.glob("*.partial.nc") if re.fullmatch(r".+\.\d+-[0-9a-f]+\.partial\.nc", p.name)]


def test_a_killed_worker_costs_only_its_case(tmp_path, oscillator_text):
    psutil = pytest.importorskip("psutil")
    scenario = _slow_sweep(tmp_path, oscillator_text)
    folder = tmp_path / "out"
    command = [sys.executable, "-m", "fydik_cli", "sweep", str(scenario), "-o", str(folder), "-w", "2", "-q"]
    driver = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        assert _wait_for(lambda: _lines(folder / "manifest.jsonl") >= 1)
        parent = psutil.Process(driver.pid)
        workers = [p for p in parent.children(recursive=True) if p.ppid() != driver.pid]  # the fork server's
        assert workers
        workers[0].kill()
        _, stderr = driver.communicate(timeout=300)
    finally:
        if driver.poll() is None:
            driver.kill()
    assert driver.returncode == 1  # one case lost: reported, the rest done
    assert "error: the worker process died (signal 9)" in stderr
    records = read_manifest(folder)
    assert len(records) == 10 and sum(r.status == "error" for r in records.values()) == 1
    resumed = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    final = read_manifest(folder)
    assert all(r.status == "done" for r in final.values()), (folder / "manifest.jsonl").read_text()


# --- collecting ----------------------------------------------------------------------


def test_collect_gives_one_dataset_with_a_case_dimension(sweep_file, tmp_path):
    plan = make_plan(sweep_file)
    folder = tmp_path / "out"
    run_sweep(plan, folder, make_executor(1))
    result = cli.invoke(app, ["collect", str(folder), "-o", str(tmp_path / "all.nc")])
    assert result.exit_code == 0, result.output
    assert "6 cases, time histories and summaries" in result.output
    with fydik.open_result(tmp_path / "all.nc") as ds:
        assert ds.sizes["case"] == 6 and ds.x.dims == ("case", "time", "point")
        assert list(ds.k.values) == [50, 50, 100, 100, 200, 200]
        assert ds.points_mass_velocity_0.attrs["fydik_path"] == "points[mass].velocity[0]"
        assert set(ds.coords) >= {"case", "case_id", "k", "points_mass_velocity_0", "time"}
        assert list(ds.status.values) == ["done"] * 6
        for n, case in enumerate(plan.cases):
            assert ds.case_id.values[n] == case.id
            with fydik.open_result(folder / f"{case.id}.nc") as one:
                np.testing.assert_array_equal(ds.x.values[n], one.x.values)
                # each case's file holds its metrics as the run stored them: the manifest's values
                assert one.attrs["fydik_metrics"].split() == [m.name for m in plan.metrics]
                for metric in plan.metrics:
                    np.testing.assert_array_equal(ds[metric.name].values[n], one[metric.name].values)
        assert ds.amplitude.dims == ("case",) and ds.amplitude.attrs["units"] == "m"
        assert (
            ds.t_peak.attrs["units"] == "s"
            and ds.max_force.attrs["long_name"] == "max_abs of spring_force over all springs"
        )
        # summaries answer questions without the histories: the amplitude v0 / sqrt(k)
        np.testing.assert_allclose(ds.amplitude, ds.points_mass_velocity_0 / np.sqrt(ds.k), rtol=1e-3)
        picked = ds.where(ds.k == 100, drop=True)
        assert picked.sizes["case"] == 2


def test_collected_cases_of_one_geometry_keep_the_ugrid_network(sweep_file, tmp_path):
    """Cases that share their points, springs and initial coordinates share one network,
    written once: xugrid opens the collected file and draws any case's springs."""
    import warnings

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import xugrid

    scenario = tmp_path / "chain.yaml"  # two springs (xugrid cannot draw a mesh of one edge)
    scenario.write_text("""
name: chain
parameters: {k: 100.0}
points:
  - {id: a, x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {id: b, x: 1, y: 0, mass: 1}
  - {id: c, x: 2, y: 1, mass: 1, velocity: [0.5, 0]}
springs:
  - {points: [a, b], function: {type: linear, k: k}}
  - {points: [b, c], function: {type: linear, k: k}}
solver: {method: rk4, step: 1.0e-3, end_time: 0.1}
output: {every: 10}
sweep: {grid: {parameters.k: [50, 100, 200]}}
""")
    folder = tmp_path / "out"
    run_sweep(make_plan(scenario), folder, make_executor(1))
    collect(folder, tmp_path / "all.nc")
    with warnings.catch_warnings():  # xugrid takes node_x, node_y as planar coordinates: they are
        warnings.filterwarnings("ignore", "No (standard_name|CRS)", UserWarning)
        uds = xugrid.open_dataset(tmp_path / "all.nc", decode_times=False)
    grid = uds.ugrid.grid
    assert isinstance(grid, xugrid.Ugrid1d) and (grid.n_node, grid.n_edge) == (3, 2)
    assert uds["node_x"].dims == ("point",) and uds["x"].dims == ("case", "time", "point")
    force = uds["spring_force"].isel(case=2, time=-1)
    figure, axes = plt.subplots()
    drawn = force.ugrid.plot(ax=axes)
    np.testing.assert_array_equal(drawn.get_array(), force.values)
    assert force.values.std() > 0  # the springs differ: the colours mean something
    plt.close(figure)


def test_collected_cases_of_different_geometries_have_no_network(sweep_file, tmp_path):
    """A swept coordinate moves the nodes: node_x is per case, and one UGRID mesh cannot
    hold several geometries, so the collected file has none (and says why)."""
    folder = tmp_path / "out"
    run_sweep(make_plan(sweep_file, sweep=from_options(grid=["points[mass].x=1,1.5"])), folder, make_executor(1))
    collect(folder, tmp_path / "all.nc")
    with fydik.open_result(tmp_path / "all.nc") as ds:
        assert "x" in ds and ds.node_x.dims == ("case", "point")
        np.testing.assert_array_equal(ds.node_x.values[:, 1], [1.0, 1.5])
        assert "network" not in ds and "coordinates differ" in ds.attrs["fydik_network"]
        assert not any("mesh" in ds[name].attrs for name in ds.variables)
        assert "UGRID" not in ds.attrs["Conventions"]


def test_cases_with_different_numbers_of_events_collect_each_its_own(tmp_path):
    """The event lists of history-dependent laws have a length per case: the collected
    `event` dimension is the longest, a shorter list's rest is masked (once: a traceback when
    a case had fewer events than the first, fill values shown as numbers when it had more)."""
    scenario = tmp_path / "brittle.yaml"
    scenario.write_text("""
name: brittle
parameters: {limit: 0.01}
points:
  - {id: a, x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {id: b, x: 1, y: 0, mass: 1, velocity: [0.5, 0]}
  - {id: c, x: 2, y: 0, mass: 1, velocity: [1.0, 0]}
springs:
  - {points: [a, b], function: {type: brittle, k: 100, tension_limit: limit}}
  - {points: [b, c], function: {type: brittle, k: 100, tension_limit: limit}}
solver: {method: rk4, step: 1.0e-3, end_time: 0.5}
output: {every: 10}
sweep: {grid: {parameters.limit: [0.04, 10, 0.001]}}
""")
    plan = make_plan(scenario)
    folder = tmp_path / "out"
    run_sweep(plan, folder, make_executor(1))
    assert collect(folder, tmp_path / "all.nc").histories
    counts = []
    with fydik.open_result(tmp_path / "all.nc") as ds:
        for n, case in enumerate(plan.cases):
            with fydik.open_result(folder / f"{case.id}.nc") as one:
                count = one.sizes["event"]
                counts.append(count)
                for name in ("event_time", "event_kind", "event_element_type", "event_element"):
                    np.testing.assert_array_equal(ds[name].values[n, :count], one[name].values, err_msg=name)
                    assert np.isnan(ds[name].values[n, count:]).all(), name
        assert ds.sizes["event"] == max(counts)
    assert counts[1] == 0 < counts[0] and counts[2] > 0  # the middle case breaks nothing


def test_cases_of_different_time_axes_collect_summaries_only(sweep_file, tmp_path):
    folder = tmp_path / "out"
    run_sweep(make_plan(sweep_file, sweep=from_options(grid=["solver.end_time=0.5,1"])), folder, make_executor(1))
    result = cli.invoke(app, ["collect", str(folder), "-o", str(tmp_path / "s.nc")])
    assert result.exit_code == 0, result.output
    assert "differ in their time axis" in result.output and "summaries only" in result.output
    with xr.open_dataset(tmp_path / "s.nc") as ds:
        assert dict(ds.sizes) == {"case": 2} and "x_end" in ds and "x" not in ds
        assert list(ds.solver_end_time.values) == [0.5, 1.0]


def test_sweep_command_runs_resumes_and_reports(sweep_file, tmp_path):
    folder = tmp_path / "out"
    first = cli.invoke(app, ["sweep", str(sweep_file), "-o", str(folder), "-w", "1"])
    assert first.exit_code == 0, first.output
    assert "done now" in first.output and "fydik collect" in first.output
    again = cli.invoke(app, ["sweep", str(sweep_file), "-o", str(folder), "-w", "1"])
    assert again.exit_code == 0 and "resuming: 6 done and 0 failed cases kept, 0 to run" in again.output
    plan = cli.invoke(app, ["sweep", str(sweep_file), "--plan", "-o", str(folder)])
    assert "already in the folder: 6 done" in plan.output
    assert cli.invoke(app, ["sweep", str(sweep_file), "--dask", "remote"]).exit_code == 2
    assert override("parameters.k", 1e-5) == "parameters.k=1.0e-05"
    assert len(select(make_plan(sweep_file), folder).done) == 6


def test_random_sweep_from_the_command_line(sweep_file, tmp_path):
    folder = tmp_path / "random"
    args = [
        "sweep",
        str(sweep_file),
        "-o",
        str(folder),
        "--sample",
        "parameters.k=loguniform(50,200)",
        "--sample",
        "points[mass].velocity[0]=normal(1,0.1)",
        "--samples",
        "4",
        "--seed",
        "3",
        "--sampling",
        "latin_hypercube",
        "-w",
        "1",
        "-q",
    ]
    assert cli.invoke(app, args).exit_code == 0
    records = read_manifest(folder)
    assert len(records) == 4 and all(r.status == "done" for r in records.values())
    ks = sorted(r.parameters["parameters.k"] for r in records.values())
    assert sorted(np.floor(np.log(np.array(ks) / 50) / np.log(4) * 4).astype(int)) == [0, 1, 2, 3]
    assert cli.invoke(app, args).exit_code == 0 and len(read_manifest(folder)) == 4  # same seed: same cases
    bad = cli.invoke(app, ["sweep", str(sweep_file), "--samples", "4", "--plan"])
    assert bad.exit_code == 2 and "--samples, --seed and --sampling go with --sample" in bad.output


@pytest.mark.parametrize(
    "header, message",
    [
        ("parameters.k,parameters.m,parameters.k", r"names 'parameters.k' twice \(columns 1 and 3\)"),
        ("parameters.k,parameters .k", r"names 'parameters .k' twice \(columns 1 \('parameters.k'\) and 2\)"),
        ("parameters.k,,parameters.m", "column 2 of the header is empty"),
    ],
)
def test_a_cases_file_with_a_repeated_or_empty_column_is_an_error(sweep_file, tmp_path, header, message):
    csv = tmp_path / "cases.csv"
    csv.write_text(header + "\n" + ",".join(["1"] * (header.count(",") + 1)) + "\n")
    with pytest.raises(ScenarioError, match=message):
        from_options(cases_file=csv)
    result = subprocess.run(
        [sys.executable, "-m", "fydik_cli", "sweep", str(sweep_file), "--cases", str(csv), "--plan"],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert f"--cases: {csv}: " in result.stderr and re.search(message, result.stderr)


def test_a_failed_case_has_no_metrics_and_its_status_says_why(sweep_file, tmp_path):
    folder = tmp_path / "out"
    unstable = from_options(grid=["parameters.k=1,1e12"], zips=["solver.step=0.01"])  # 1e12 blows up with euler
    outcome = run_sweep(make_plan(sweep_file, ["solver.method=euler"], unstable), folder, make_executor(1))
    failed = next(r for r in outcome.records if r.status == "failed")
    assert failed.metrics == dict.fromkeys(["amplitude", "x_end", "t_peak", "crossing", "max_force", "energy_end"])
    assert "non-finite" in failed.error or "blew up" in failed.error or "energy" in failed.error, failed.error
    with netCDF4.Dataset(folder / f"{failed.case}.partial.nc") as partial:  # its frames are still there to look at
        assert len(partial["time"]) > 1
    # a folder written before, whose failed record carries metrics of the partial frames
    manifest = folder / "manifest.jsonl"
    manifest.write_text(manifest.read_text().replace('"amplitude":null', '"amplitude":0.001'))
    assert read_manifest(folder)[failed.case].metrics["amplitude"] == 0.001
    result = subprocess.run(
        [sys.executable, "-m", "fydik_cli", "collect", str(folder), "-o", str(tmp_path / "c.nc"), "--summaries"],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr
    with xr.open_dataset(tmp_path / "c.nc") as ds:
        row = list(ds.status.values).index("failed")
        assert ds.error.values[row] == failed.error
        assert all(np.isnan(ds[m].values[row]) for m in failed.metrics)
        assert not np.isnan(ds.amplitude.values[1 - row])  # the done case keeps its metrics


# --- clusters: workers, snapshots, locks, signals -------------------------------------


@pytest.mark.parametrize("variable", ["SLURM_CPUS_PER_TASK", "PBS_NUM_PPN", "NCPUS", "NSLOTS"])
def test_the_default_workers_follow_the_batch_systems_allocation(monkeypatch, variable):
    from fydik_cli.sweep.executors import ALLOCATIONS, default_workers

    for name, _ in ALLOCATIONS:
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: set(range(8)), raising=False)
    assert default_workers() == (8, "the CPU affinity mask: 8")
    monkeypatch.setenv(variable, "3")
    count, why = default_workers()
    assert count == 3 and why.startswith(f"{variable}=3")
    assert make_executor().workers == 3
    monkeypatch.setenv(variable, "1")
    assert make_executor().name == "serial"  # a 1-CPU task runs in the driver, not in 2 processes
    monkeypatch.setenv(variable, "64")  # more than this process may use: the mask wins
    assert default_workers()[0] == 8
    for bad in ("", "0", "two", "-4"):
        monkeypatch.setenv(variable, bad)
        assert default_workers()[0] == 8


def test_the_default_workers_follow_the_affinity_mask(monkeypatch):
    from fydik_cli.sweep.executors import ALLOCATIONS, default_workers

    for name, _ in ALLOCATIONS:
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {5}, raising=False)
    assert default_workers() == (1, "the CPU affinity mask: 1")
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 1, 2, 3}, raising=False)
    monkeypatch.setenv("SLURM_CPUS_PER_TASK", "2")
    monkeypatch.setenv("NSLOTS", "3")
    assert default_workers() == (2, "SLURM_CPUS_PER_TASK=2 (SLURM)")  # the fewest of every source


def test_plan_says_how_many_workers_a_one_cpu_task_gets(sweep_file, tmp_path):
    env = {**os.environ, "SLURM_CPUS_PER_TASK": "1"}
    result = subprocess.run(
        [sys.executable, "-m", "fydik_cli", "sweep", str(sweep_file), "--plan", "-o", str(tmp_path / "out")],
        capture_output=True,
        text=True,
        env=env,
    )
    assert result.returncode == 0, result.stderr
    assert "on 1 worker (SLURM_CPUS_PER_TASK=1 (SLURM))" in result.stdout
    assert "0.5 s" not in result.stdout  # no made-up start-up constant


def test_how_a_case_runs_is_not_what_it_is(oscillator_text):
    base = fydik.load_text(oscillator_text)
    for setting in ("solver.threads=4", "output.compression=5", "output.checkpoint=false"):
        assert case_id(fydik.load_text(oscillator_text, [setting])) == case_id(base), setting
    for result in ("output.precision=float32", "output.every=20", "solver.method=heun"):
        assert case_id(fydik.load_text(oscillator_text, [result])) != case_id(base), result
    for path in ("solver.threads", "output.compression", "output.checkpoint"):
        with pytest.raises(ScenarioError, match=f"'{re.escape(path)}' cannot be swept: it sets how a case runs"):
            fydik.load_text(oscillator_text + f"sweep:\n  grid:\n    {path}: [1, 2]\n")


def test_compression_changes_no_value(tmp_path, oscillator_text):
    """Why compression is an execution setting: zlib is lossless (and why threads are one:
    the parallel engine agrees with the serial one to round-off, test_parallel.py)."""
    plain, packed = tmp_path / "plain.nc", tmp_path / "packed.nc"
    fydik.run(fydik.load_text(oscillator_text), plain)
    fydik.run(fydik.load_text(oscillator_text, ["output.compression=4"]), packed)
    assert datasets_equal(plain, packed)


def _fydik(*args, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "fydik_cli", *map(str, args)], capture_output=True, text=True, **kwargs
    )


def test_a_shard_after_the_file_changed_is_refused_unless_replanned(sweep_file, tmp_path):
    folder = tmp_path / "out"
    first = _fydik("sweep", sweep_file, "-o", folder, "--shard", "0/2", "-w", "1", "-q")
    assert first.returncode == 0, first.stderr
    snapshot = json.loads((folder / "sweep.json").read_text())
    assert snapshot["text"] == sweep_file.read_text() and len(snapshot["cases"]) == 6
    assert all({"frames", "bytes", "work"} <= set(c) for c in snapshot["cases"])
    sweep_file.write_text(sweep_file.read_text().replace("end_time: 1}", "end_time: 0.5}"))  # edited meanwhile
    refused = _fydik("sweep", sweep_file, "-o", folder, "--shard", "1/2", "-w", "1", "-q")
    assert refused.returncode == 2, refused.stderr
    assert f"the sweep in {folder} was planned from other inputs" in refused.stderr
    assert (
        "the scenario file changed" in refused.stderr
        and "+solver: {method: rk4, step: 1.0e-3, end_time: 0.5}" in refused.stderr
        and "-solver: {method: rk4, step: 1.0e-3, end_time: 1}" in refused.stderr
    )
    assert "6 of the 6 planned cases are not in the new plan" in refused.stderr and "--replan" in refused.stderr
    assert not (folder / "manifest.shard-1-of-2.jsonl").exists()  # nothing of the new version ran
    plan = _fydik("sweep", sweep_file, "--plan", "-o", folder)  # --plan says so too, and runs nothing
    assert plan.returncode == 0 and "a run of this plan into it would mix" in plan.stderr
    replanned = _fydik("sweep", sweep_file, "-o", folder, "--shard", "1/2", "-w", "1", "-q", "--replan")
    assert replanned.returncode == 0, replanned.stderr
    assert "replanned: 6 cases, 0 of them planned before" in replanned.stderr
    assert json.loads((folder / "sweep.json").read_text())["text"] == sweep_file.read_text()


def test_an_edit_that_changes_no_case_runs_on(sweep_file, tmp_path):
    folder = tmp_path / "out"
    assert _fydik("sweep", sweep_file, "-o", folder, "--shard", "0/2", "-w", "1", "-q").returncode == 0
    sweep_file.write_text("# a comment\n" + sweep_file.read_text())
    again = _fydik("sweep", sweep_file, "-o", folder, "--shard", "1/2", "-w", "1", "-q", "--set", "solver.threads=2")
    assert again.returncode == 0, again.stderr
    assert "none of its cases did" in again.stderr
    assert len(read_manifest(folder)) == 6 and all(r.status == "done" for r in read_manifest(folder).values())


def test_a_resume_with_the_same_inputs_validates_no_case(sweep_file, tmp_path, monkeypatch):
    from fydik_cli.sweep import snapshot

    folder = tmp_path / "out"
    planned = make_plan(sweep_file)
    run_sweep(planned, folder, make_executor(1))
    base = fydik.load_file(sweep_file)
    monkeypatch.setattr(snapshot, "make_plan", lambda *a, **k: pytest.fail("validated the cases again"))
    again, changed = snapshot.plan_in(folder, sweep_file, [], None, base)
    assert changed == [] and again.cases == planned.cases and again.paths == planned.paths
    assert [m.name for m in again.metrics] == [m.name for m in planned.metrics]
    assert again.template.text == planned.template.text and again.sweep == planned.sweep
    monkeypatch.undo()
    _, changed = snapshot.plan_in(
        folder, sweep_file, ["solver.step=5e-4"], None, fydik.load_file(sweep_file, ["solver.step=5e-4"])
    )
    assert changed == ["the --set overrides changed: none -> ['solver.step=5e-4']"]


def test_a_changed_table_file_is_refused(tmp_path):
    import shutil

    shutil.copytree(Path(__file__).parents[1] / "scenarios" / "tables", tmp_path / "tables")
    scenario = tmp_path / "t.yaml"
    text = (Path(__file__).parents[1] / "scenarios" / "table_lattice.yaml").read_text()
    scenario.write_text(
        text.replace("end_time: 20.0", "end_time: 0.02").replace("path: table_lattice.nc, ", "")
        + "sweep:\n  grid:\n    parameters.kr: [5, 10]\n"
    )
    folder = tmp_path / "out"
    assert _fydik("sweep", scenario, "-o", folder, "--shard", "0/2", "-w", "1", "-q").returncode == 0
    snapshot = json.loads((folder / "sweep.json").read_text())
    assert set(snapshot["tables"]) == {
        "tables/lattice_points.csv",
        "tables/lattice_springs.csv",
        "tables/lattice_bending.csv",
    }
    points = tmp_path / "tables" / "lattice_points.csv"
    assert points.read_text().endswith("19,4,3,1,0.1,\n")
    points.write_text(points.read_text().replace("19,4,3,1,0.1,", "19,4,3,1.5,0.1,"))  # a heavier corner
    refused = _fydik("sweep", scenario, "-o", folder, "--shard", "1/2", "-w", "1", "-q")
    assert refused.returncode == 2 and "the table tables/lattice_points.csv changed" in refused.stderr, refused.stderr


def test_two_drivers_planning_at_once_keep_one_snapshot(sweep_file, tmp_path):
    from fydik_cli.sweep.snapshot import read_snapshot, save_snapshot

    tmp_path.joinpath("out").mkdir()
    plan = make_plan(sweep_file)
    assert save_snapshot(tmp_path / "out", plan) is True
    other = make_plan(sweep_file, ["solver.end_time=0.5"])
    assert save_snapshot(tmp_path / "out", other) is False  # the first one's stays
    assert read_snapshot(tmp_path / "out")["overrides"] == []
    assert not list((tmp_path / "out").glob(".*tmp"))


def test_a_folder_planned_before_snapshots_resumes(sweep_file, tmp_path):
    folder = tmp_path / "out"
    plan = make_plan(sweep_file)
    run_sweep(plan, folder, make_executor(1))
    old = json.loads((folder / "sweep.json").read_text())
    (folder / "sweep.json").write_text(
        json.dumps(
            {  # what fydik wrote before snapshots
                "format": "fydik-sweep-1",
                "name": old["name"],
                "scenario": old["scenario"],
                "overrides": [],
                "paths": old["paths"],
                "sweep": old["sweep"],
                "cases": [{"index": c["index"], "id": c["id"], "parameters": c["parameters"]} for c in old["cases"]],
            }
        )
    )
    again = run_sweep(make_plan(sweep_file), folder, make_executor(1))
    assert again.records == [] and len(again.selection.done) == 6
    assert json.loads((folder / "sweep.json").read_text())["format"] == "fydik-sweep-2"


def test_locks_let_shards_side_by_side_and_refuse_a_second_driver_of_the_same_cases(tmp_path):
    from fydik_cli.sweep.lock import FolderBusy, FolderLock

    me = f"pid {os.getpid()} on {__import__('socket').gethostname()}"
    zero = FolderLock(tmp_path, (0, 2)).hold()
    one = FolderLock(tmp_path, (1, 2)).hold()  # another shard: side by side
    with pytest.raises(FolderBusy, match=f"in use by another fydik sweep \\({me}, shard 0/2 since"):
        FolderLock(tmp_path, (0, 2)).hold()
    with pytest.raises(FolderBusy, match=f"{me}, shard 0/2 since .*; {me}, shard 1/2 since"):
        FolderLock(tmp_path, None).hold()  # the whole sweep beside its shards
    assert f"{me}, shard 1/2 since" in FolderLock(tmp_path, (1, 2)).others()  # what a replan asks
    zero.release()
    one.release()
    assert FolderLock(tmp_path, (1, 2)).others() is None
    with FolderLock(tmp_path, None).hold():
        with pytest.raises(FolderBusy, match=f"\\({me}, the whole sweep since"):
            FolderLock(tmp_path, (1, 2)).hold()
    assert (tmp_path / "sweep.lock").read_text() == ""  # nobody named once free
    FolderLock(tmp_path, (1, 2)).hold().release()


def test_a_replan_is_refused_while_a_driver_of_the_current_plan_runs(sweep_file, tmp_path):
    from fydik_cli.sweep.lock import FolderBusy, FolderLock

    folder = tmp_path / "out"
    run_sweep(make_plan(sweep_file), folder, make_executor(1), shard=(0, 2))
    running = FolderLock(folder, (1, 2)).hold()  # shard 1 of the current plan, running
    other = make_plan(sweep_file, ["solver.end_time=0.5"])
    with pytest.raises(FolderBusy, match="cannot replan the sweep .* while drivers of its current plan run"):
        run_sweep(other, folder, make_executor(1), shard=(0, 2), replan=True)
    running.release()
    outcome = run_sweep(other, folder, make_executor(1), shard=(0, 2), replan=True)
    assert outcome.notes and outcome.notes[0].startswith("replanned: 6 cases, 0 of them planned before")
    again = run_sweep(other, folder, make_executor(1), shard=(1, 2), replan=True)  # the array's next task
    assert not any(n.startswith("replanned") for n in again.notes)  # the plan is already this one


def _driver(scenario: Path, folder: Path, *extra) -> subprocess.Popen:
    command = [sys.executable, "-m", "fydik_cli", "sweep", str(scenario), "-o", str(folder), "-q", *extra]
    return subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def test_a_second_driver_is_refused_and_sigterm_stops_the_first_with_its_workers(tmp_path, oscillator_text):
    psutil = pytest.importorskip("psutil")
    scenario = _slow_sweep(tmp_path, oscillator_text, end_time=600)  # seconds a case: still running when asked
    folder = tmp_path / "out"
    driver = _driver(scenario, folder, "-w", "2")
    try:
        assert _wait_for(lambda: _lines(folder / "manifest.jsonl") >= 1), "no case finished"
        second = subprocess.run(
            [sys.executable, "-m", "fydik_cli", "sweep", str(scenario), "-o", str(folder), "-q"],
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert second.returncode == 1, second.stderr
        assert f"is in use by another fydik sweep (pid {driver.pid} on " in second.stderr
        workers = psutil.Process(driver.pid).children(recursive=True)  # the fork server and its workers
        assert len(workers) >= 3
        done_before = len(read_manifest(folder))
        driver.send_signal(signal.SIGTERM)  # what scancel and a walltime limit send
        _, stderr = driver.communicate(timeout=120)
    finally:
        if driver.poll() is None:
            driver.kill()
    assert driver.returncode == 143, stderr
    assert "interrupted by SIGTERM" in stderr and "run the same command to resume" in stderr
    _, alive = psutil.wait_procs(workers, timeout=60)
    assert alive == [], f"still running after the driver stopped: {alive}"
    assert 1 <= done_before <= len(read_manifest(folder)) < 10
    assert all(r.status == "done" for r in read_manifest(folder).values())  # the stopped cases have no record


def test_sigterm_stops_a_sweep_in_the_drivers_process(tmp_path, oscillator_text):
    scenario = _slow_sweep(tmp_path, oscillator_text, end_time=600)
    folder = tmp_path / "out"
    driver = _driver(scenario, folder, "-w", "1")
    try:
        assert _wait_for(lambda: _lines(folder / "manifest.jsonl") >= 1), "no case finished"
        driver.send_signal(signal.SIGTERM)
        _, stderr = driver.communicate(timeout=120)
    finally:
        if driver.poll() is None:
            driver.kill()
    assert driver.returncode == 143, stderr
    assert "interrupted by SIGTERM" in stderr and "Traceback" not in stderr
    assert not list(folder.glob(f"*.{driver.pid}-*")), "the stopped case's own files are left"
    assert len(read_manifest(folder)) < 10


@pytest.mark.parametrize(
    "name, content, message",
    [
        ("sweep.json", "{}", r"sweep.json is not a fydik sweep plan: 'format' is null"),
        (
            "sweep.json",
            '{"format": "fydik-sweep-2", "name": "osc"}',
            r"sweep.json is not a fydik sweep plan: 'paths' is missing",
        ),
        (
            "sweep.json",
            '{"format": "fydik-sweep-1", "name": "osc", "paths": [], "overrides": [], "sweep": {}, '
            '"cases": [{"index": 0, "id": 7}]}',
            r"cases\[0\].id is not valid",
        ),
        ("sweep.json", '{"format": "fydik-sweep-2", "cases": [', r"sweep.json is not valid JSON"),
        (
            "manifest.jsonl",
            '{"case": "abc"}\n',
            r"manifest.jsonl line 1 is not a case record: missing 'index', "
            r"'parameters', 'status', 'wall_time'",
        ),
        (
            "manifest.shard-0-of-2.jsonl",
            "[1, 2]\n",
            r"manifest.shard-0-of-2.jsonl line 1 is not a case record: "
            r"expected an object, got list",
        ),
        (
            "manifest.jsonl",
            '{"case": "a", "index": 0, "parameters": {}, "status": "fine", "wall_time": 1}\n',
            r"'status' is 'fine', not one of done, failed, error",
        ),
    ],
)
def test_a_malformed_sweep_folder_file_is_an_error_naming_it(sweep_file, tmp_path, name, content, message):
    folder = tmp_path / "out"
    run_sweep(make_plan(sweep_file), folder, make_executor(1))
    (folder / name).write_text(content)
    for command in (
        ["collect", folder, "-o", tmp_path / "c.nc"],
        ["sweep", sweep_file, "-o", folder, "-w", "1"],
        ["sweep", sweep_file, "-o", folder, "--plan"],
    ):
        result = _fydik(*command)
        assert result.returncode == 2, (command, result.stderr)
        assert "Traceback" not in result.stderr and re.search(message, result.stderr), (command, result.stderr)
        assert str(folder / name) in result.stderr
    assert not (tmp_path / "c.nc").exists() and not list(tmp_path.glob("c.partial*"))


def test_a_torn_manifest_line_is_named_by_collect(sweep_file, tmp_path):
    folder = tmp_path / "out"
    run_sweep(make_plan(sweep_file), folder, make_executor(1))
    manifest = folder / "manifest.jsonl"
    lines = manifest.read_text().splitlines()
    manifest.write_text("\n".join(lines[:-1]) + "\n" + lines[-1][:30])  # a driver killed while writing
    result = _fydik("collect", folder, "-o", tmp_path / "c.nc")
    assert result.returncode == 0, result.stderr
    assert f"note: {manifest} line 6 is an unfinished record" in result.stderr and "5 cases" in result.stderr


def test_collect_names_an_unreadable_case_file_and_what_to_do(sweep_file, tmp_path):
    folder = tmp_path / "out"
    plan = make_plan(sweep_file)
    run_sweep(plan, folder, make_executor(1))
    damaged = folder / f"{plan.cases[3].id}.nc"
    damaged.write_bytes(damaged.read_bytes()[: damaged.stat().st_size // 2])  # truncated
    result = _fydik("collect", folder, "-o", tmp_path / "c.nc")
    assert result.returncode == 2, result.stderr
    assert "cannot write" not in result.stderr and "Traceback" not in result.stderr
    assert f"case 3 ({plan.cases[3].label()}): {damaged}: " in result.stderr
    assert "remove it and run the sweep again" in result.stderr
    assert not (tmp_path / "c.nc").exists() and not list(tmp_path.glob("c.partial*"))
    assert _fydik("collect", folder, "-o", tmp_path / "s.nc", "--summaries").returncode == 0
    damaged.unlink()
    again = run_sweep(plan, folder, make_executor(1))  # the advice works: that case, and only it, runs again
    assert [r.index for r in again.records] == [3]
    assert _fydik("collect", folder, "-o", tmp_path / "c.nc").returncode == 0


def test_plan_of_many_cases_is_a_summary_and_list_shows_every_one(sweep_file, tmp_path):
    many = ["--grid", "parameters.k=linspace(50,150,15)", "--grid", "solver.method=rk4,heun"]
    summary = _fydik("sweep", sweep_file, "--plan", "-o", tmp_path / "out", *many)
    assert summary.returncode == 0, summary.stderr
    out = summary.stdout
    assert "osc: 30 cases over parameters.k (15 values) x solver.method (2 values)" in out
    assert "  parameters.k: 15 values from 50 to 150\n" in out and "  solver.method: rk4, heun\n" in out
    assert "(30 cases: --list shows every one)" in out
    assert len(out.splitlines()) < 12 and "to run" not in out
    listed = _fydik("sweep", sweep_file, "--plan", "--list", "-o", tmp_path / "out", *many)
    assert listed.returncode == 0, listed.stderr
    assert len([line for line in listed.stdout.splitlines() if line.endswith("to run")]) == 30
    assert _fydik("sweep", sweep_file, "--list").returncode == 2  # --list goes with --plan


def test_planning_compiles_nothing_and_parses_each_expression_once(tmp_path, monkeypatch):
    """The plan's work per case is the validation of its scenario: no scene is compiled (the
    sizes and costs are counted from the topology) and the file's expressions are parsed
    once, not once per case."""
    import fydik_cli.compile
    import fydik_cli.expressions as expressions

    scenario = tmp_path / "column.yaml"
    text = (Path(__file__).parents[1] / "scenarios" / "column_sweep.yaml").read_text()
    scenario.write_text(
        text[: text.rindex("\nsweep:")] + "\nsweep:\n  grid:\n    parameters.load_factor: "
        "{type: linspace, start: 0.5, stop: 1.5, num: 40}\n    parameters.w0: [0.001, 0.002, 0.005]\n"
    )
    calls = {"compile": 0, "parse": 0}
    real_parse = expressions._parse

    def parse(text):
        calls["parse"] += 1
        return real_parse(text)

    monkeypatch.setattr(
        fydik_cli.compile, "compile_scene", lambda *a, **k: calls.__setitem__("compile", calls["compile"] + 1)
    )
    monkeypatch.setattr(expressions, "_parse", parse)
    expressions._checked.cache_clear()
    expressions._names.cache_clear()
    plan = make_plan(scenario)
    assert len(plan.cases) == 120 and calls["compile"] == 0

    def texts(node):
        if isinstance(node, dict):
            return set().union(*map(texts, node.values())) if node else set()
        if isinstance(node, list):
            return set().union(*map(texts, node)) if node else set()
        return {node} if isinstance(node, str) else set()

    assert 0 < calls["parse"] <= len(texts(yaml.safe_load(scenario.read_text()))), calls  # not x 120
    monkeypatch.undo()
    loaded = fydik.load_file(scenario, list(plan.cases[7].overrides))
    real = fydik_cli.compile.compile_scene(loaded)
    from fydik_cli.variables import frame_bytes, sizes

    assert plan.cases[7].frames == real.n_frames  # the counted sizes are the compiled ones
    counted = sizes(real.n_points, len(real.spring_ids), len(real.rotational_ids))
    assert plan.cases[7].bytes == real.n_frames * frame_bytes(
        counted, loaded.scenario.output.variables, loaded.scenario.output.precision
    )


def test_a_folder_whose_cases_another_fydik_named_is_refused_saying_so(sweep_file, tmp_path):
    from fydik_cli.sweep.snapshot import PlanChanged

    folder = tmp_path / "out"
    plan = make_plan(sweep_file)
    run_sweep(plan, folder, make_executor(1))
    old = json.loads((folder / "sweep.json").read_text())
    old["cases"][0]["id"] = "0" * 16  # as a fydik that hashed cases otherwise would have named it
    (folder / "sweep.json").write_text(json.dumps(old))
    with pytest.raises(
        PlanChanged,
        match=r"no input differs that the plan records, but the cases do: this fydik "
        r"identifies cases differently(.|\n)*so 1 of the 6 planned cases",
    ):
        run_sweep(plan, folder, make_executor(1))


def test_metrics_declared_later_are_computed_at_each_cases_own_selection(tmp_path):
    """A metric `at: {near: …}` resolves per case (the nearest point moves with a swept
    coordinate); computed afterwards from a finished case's file, it must use that case's
    point, not the first case's."""
    text = """name: near
parameters: {a: 0.5}
points:
  - {id: p0, x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {id: p1, x: a, y: 0, mass: 1, fixed: [x, y]}
  - {id: p2, x: 2, y: 0, mass: 1, fixed: [x, y]}
solver: {method: rk4, step: 0.01, end_time: 0.02}
"""
    metric = "metrics:\n  - {name: x_near, variable: x, at: {near: [1.2, 0]}, reduce: final}\n"
    bare, measured = tmp_path / "bare.yaml", tmp_path / "measured.yaml"
    bare.write_text(text)
    measured.write_text(text + metric)
    folder = tmp_path / "out"
    grid = from_options(grid=["parameters.a=0.5,0.1"])  # nearest to x = 1.2: p1 (x = 0.5), then p2 (x = 2)
    run_sweep(make_plan(bare, sweep=grid), folder, make_executor(1))
    outcome = run_sweep(make_plan(measured, sweep=grid), folder, make_executor(1), replan=True)
    assert outcome.records == []  # nothing reran: the metrics came from the files
    values = {round(r.parameters["parameters.a"], 3): r.metrics["x_near"] for r in read_manifest(folder).values()}
    assert values == {0.5: 0.5, 0.1: 2.0}


@pytest.mark.parametrize("kind", ["fifo", "folder", "not_utf8"])
def test_a_cases_file_that_is_not_a_regular_text_file_is_an_error(tmp_path, kind):
    """A FIFO given as --cases blocked forever (an open() with no writer); a folder gave a
    traceback-free but vague message. Each is refused, naming what it is."""
    path = tmp_path / "cases.csv"
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "folder":
        path.mkdir()
    else:
        path.write_bytes(b"parameters.k\n\xff\n")
    with pytest.raises(ScenarioError) as info:
        from_options(cases_file=path)
    message = str(info.value.problems[0])
    assert message.startswith(f"--cases: {path}: ")
    assert {"fifo": "a FIFO, not a regular file", "folder": "a folder, not a regular file", "not_utf8": "not UTF-8"}[
        kind
    ] in message
