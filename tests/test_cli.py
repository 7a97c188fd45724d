"""The command line as a user meets it: help, version, validate, run, --set, -o, schema and docs."""
from __future__ import annotations

import json
from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

from fydik_cli import __version__
from fydik_cli.cli import app
from fydik_cli.reference import markdown
from fydik_cli.schema import schema_text

ROOT = Path(__file__).resolve().parents[1]

runner = CliRunner()


def test_help_lists_every_command():
    result = runner.invoke(app, ["--help"])
    assert result.exit_code == 0
    for command in ("run", "validate", "schema"):
        assert command in result.output


@pytest.mark.parametrize("command", ["run", "validate", "schema"])
def test_every_subcommand_has_help(command):
    result = runner.invoke(app, [command, "--help"])
    assert result.exit_code == 0
    assert "Usage" in result.output


def test_version():
    result = runner.invoke(app, ["--version"])
    assert result.exit_code == 0
    assert result.output.strip() == f"fydik {__version__}"


def test_console_script_entry_point():
    done = subprocess.run([sys.executable, "-m", "fydik_cli", "--version"], capture_output=True, text=True)
    assert done.returncode == 0 and __version__ in done.stdout


def test_validate_prints_summary(tmp_path, oscillator_text):
    path = tmp_path / "osc.yaml"
    path.write_text(oscillator_text)
    result = runner.invoke(app, ["validate", str(path)])
    assert result.exit_code == 0, result.output
    assert "points: 2, springs: 1, rotational springs: 0" in result.output
    assert "1,000 steps" in result.output and "101 frames" in result.output


def test_run_with_output_override_and_set(tmp_path, oscillator_text, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "osc.yaml"
    path.write_text(oscillator_text)
    out = tmp_path / "custom.nc"
    result = runner.invoke(app, ["run", str(path), "-o", str(out), "--set", "points[mass].velocity[0]=2.0",
                                 "--set", "solver.end_time=0.5", "--quiet"])
    assert result.exit_code == 0, result.output
    assert not (tmp_path / "osc.nc").exists()
    with xr.open_dataset(out, decode_times=False) as ds:
        assert ds.sizes["time"] == 51
        t = ds.time.values
        # amplitude doubled by the override: x = 1 + 2 sin(10 t) / 10
        np.testing.assert_allclose(ds.x.values[:, 1], 1 + 0.2 * np.sin(10 * t), atol=1e-8)
        assert "points[mass].velocity[0]=2.0" in ds.attrs["fydik_overrides"]


def test_run_default_path_is_name_in_working_directory(tmp_path, oscillator_text, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.yaml").write_text(oscillator_text)
    result = runner.invoke(app, ["run", "s.yaml"])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "osc.nc").exists()
    assert "wrote" in result.output


def test_run_into_missing_folder_is_a_clear_error(tmp_path, oscillator_text):
    (tmp_path / "s.yaml").write_text(oscillator_text)
    result = runner.invoke(app, ["run", str(tmp_path / "s.yaml"), "-o", str(tmp_path / "nope" / "x.nc")])
    assert result.exit_code == 2  # bad input (issue 13): the -o names no file the run can write
    assert "does not exist" in result.output


def test_committed_schema_is_current():
    committed = (ROOT / "schemas" / "scenario.schema.json").read_text()
    assert committed == schema_text(), "run: fydik schema -o schemas/scenario.schema.json"
    json.loads(committed)


def test_committed_reference_is_current():
    committed = (ROOT / "docs" / "scenario-format.md").read_text()
    assert committed == markdown(), "run: fydik schema --format markdown -o docs/scenario-format.md"


def test_reference_documents_every_key():
    from fydik_cli.reference import _models

    text = markdown()
    for model in _models():
        for name in model.model_fields:
            assert f"| `{name}` |" in text
