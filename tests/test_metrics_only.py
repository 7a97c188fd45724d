"""output.file: false: a run (and every case of a sweep) keeps only its metrics, in memory
(fydik_cli/memory.py), and they are the numbers a result file gives."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

import fydik_cli as fydik
from fydik_cli.runner import run

METRICS = """
metrics:
  - {name: amplitude, variable: displacement, at: mass, reduce: max}
  - {name: x_end, variable: x, at: mass, reduce: final}
  - {name: t_peak, variable: x, at: mass, reduce: time_of_max}
  - {name: crossing, variable: x, at: mass, reduce: first_time_below, threshold: 1.0}
  - {name: never, variable: x, at: mass, reduce: first_time_above, threshold: 5.0}
  - {name: max_force, variable: spring_force, reduce: max_abs}
  - {name: force_sum, variable: spring_force, reduce: mean, sum: true}
  - {name: wall_push, variable: reaction_x, at: wall, reduce: min}
  - {name: energy_end, variable: total_energy, reduce: final}
  - {name: speed_max, variable: speed, reduce: max}
"""


def _cli(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "fydik_cli", *args], capture_output=True, text=True, timeout=600, cwd=cwd
    )


def test_the_metrics_without_a_file_are_those_of_the_file(tmp_path, oscillator_text):
    """Every kind of metric (an element's value, a time, a threshold never crossed, an
    extreme over elements, a sum, a reaction, an energy) from memory equals, bit for bit,
    the same metric read back from the file."""
    with_file = run(fydik.load_text(oscillator_text + METRICS), tmp_path / "osc.nc")
    without = run(fydik.load_text(oscillator_text + METRICS, ["output.file=false"]), tmp_path / "none.nc")
    assert without.path is None and not (tmp_path / "none.nc").exists()
    assert without.metrics == with_file.metrics and with_file.metrics["never"] is None
    assert without.frames == with_file.frames and without.steps == with_file.steps


def test_fydik_run_without_a_file_prints_the_metrics_and_writes_nothing(tmp_path, oscillator_text):
    (tmp_path / "osc.yaml").write_text(oscillator_text + METRICS + "")
    done = _cli("run", "osc.yaml", "--set", "output.file=false", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "wrote no file (output.file: false)" in done.stderr and "metrics:" in done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["osc.yaml"]  # no result, partial or checkpoint
    again = _cli("run", "osc.yaml", "--set", "output.file=false", "--resume", cwd=tmp_path)
    assert again.returncode != 0 and "nothing to resume" in again.stderr and "Traceback" not in again.stderr


def test_a_sweep_without_files_keeps_its_metrics_and_collects_them(tmp_path, oscillator_text):
    """No case file; the manifest's metrics equal a sweep with files; a second run of the
    sweep finds every case done; collect gathers the metrics (summaries, saying why)."""
    sweep = "sweep:\n  grid:\n    parameters.k: [50, 100, 150]\n"
    (tmp_path / "files.yaml").write_text(oscillator_text + METRICS + sweep)
    (tmp_path / "bare.yaml").write_text(
        oscillator_text.replace("output: {every: 10}", "output: {every: 10, file: false}") + METRICS + sweep
    )
    for name in ("files", "bare"):
        done = _cli("sweep", f"{name}.yaml", "-o", name, "-q", cwd=tmp_path)
        assert done.returncode == 0, done.stderr
    assert not list((tmp_path / "bare").glob("*.nc")) and len(list((tmp_path / "files").glob("*.nc"))) == 3

    def manifest(name):
        lines = (tmp_path / name / "manifest.jsonl").read_text().splitlines()
        return {tuple(r["parameters"].values()): r for r in map(json.loads, lines)}

    bare, files = manifest("bare"), manifest("files")
    assert bare.keys() == files.keys()
    for key, record in bare.items():
        assert record["status"] == "done" and record["file"] is None
        assert record["metrics"] == files[key]["metrics"]
    again = _cli("sweep", "bare.yaml", "-o", "bare", cwd=tmp_path)
    assert again.returncode == 0 and len((tmp_path / "bare" / "manifest.jsonl").read_text().splitlines()) == 3
    collected = _cli("collect", "bare", "-o", "bare.nc", cwd=tmp_path)
    assert collected.returncode == 0, collected.stderr
    assert "metrics only" in collected.stderr
    with fydik.open_result(tmp_path / "bare.nc") as ds:
        assert ds.sizes["case"] == 3 and "time" not in ds.dims
        by_k = dict(zip(ds["k"].values.tolist(), ds["x_end"].values.tolist()))
    assert by_k == pytest.approx({k[0]: r["metrics"]["x_end"] for k, r in files.items()}, rel=0, abs=0)
