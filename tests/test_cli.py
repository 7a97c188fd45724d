"""The command line as a user meets it: help, version, validate, run, --set, -o, schema and docs."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import typing
from pathlib import Path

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
    result = runner.invoke(
        app,
        [
            "run",
            str(path),
            "-o",
            str(out),
            "--set",
            "points[mass].velocity[0]=2.0",
            "--set",
            "solver.end_time=0.5",
            "--quiet",
        ],
    )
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
    from fydik_cli.reference import format_models

    text = markdown()
    for model in format_models():
        for name, field in model.model_fields.items():
            key = field.alias or name  # the YAML key (initial_state's `from` is the field from_)
            assert f"| `{key}` |" in text, key


# --- help as printed by the real process ---------------------------------------------


def _commands():
    import typer.main

    return typer.main.get_command(app).commands


def _squeezed(text: str) -> str:
    """The text without whitespace: help is rewrapped to the terminal, never reworded."""
    return "".join(text.split())


@pytest.mark.parametrize("name", sorted(_commands()))
def test_help_of_every_command_shows_its_texts_literally(name):
    done = subprocess.run(
        [sys.executable, "-m", "fydik_cli", name, "--help"],
        capture_output=True,
        text=True,
        env={**os.environ, "COLUMNS": "100"},
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith(f"Usage: fydik {name} ")
    shown = _squeezed(done.stdout)
    command = _commands()[name]
    texts = [command.help] + [
        param.help for param in command.params if getattr(param, "help", None) and not getattr(param, "hidden", False)
    ]
    for text in texts:  # brackets ([c], [x, y]) and every other character, as written
        assert _squeezed(text) in shown, (name, text)


@pytest.mark.parametrize("name", ["run", "sweep"])
def test_set_example_keeps_its_brackets(name):
    done = subprocess.run([sys.executable, "-m", "fydik_cli", name, "--help"], capture_output=True, text=True)
    assert "'points[c].velocity[1]=0.2'" in done.stdout


# --- one meaning per flag ------------------------------------------------------------


def _options(command):
    return [p for p in command.params if p.param_type_name == "option" and not p.hidden]


def test_no_short_flag_has_two_meanings():
    meanings: dict[str, set[str]] = {}
    for name, command in _commands().items():
        for option in _options(command):
            longs = [o for o in option.opts + option.secondary_opts if o.startswith("--")]
            for flag in option.opts + option.secondary_opts:
                if not flag.startswith("--"):
                    meanings.setdefault(flag, set()).add(longs[0] if longs else f"{name} {flag}")
    assert meanings, "no short flags found: the walk is broken"
    assert {flag: longs for flag, longs in meanings.items() if len(longs) > 1} == {}


def test_every_command_that_reports_progress_has_quiet():
    # validate prints only its report, on standard output; every other command reports
    # progress or what it wrote on standard error, which -q turns off
    for name, command in _commands().items():
        if name == "validate":
            continue
        quiet = [o for o in _options(command) if "--quiet" in o.opts]
        assert quiet and "-q" in quiet[0].opts and quiet[0].is_flag, name


def test_hidden_options_are_only_the_deprecated_short_flags():
    from fydik_cli.cli import DEPRECATED_SHORT_FLAGS

    hidden = {
        (name, flag)
        for name, command in _commands().items()
        for p in command.params
        if p.param_type_name == "option" and p.hidden
        for flag in p.opts
    }
    assert hidden == {(name, flag) for name, flags in DEPRECATED_SHORT_FLAGS.items() for flag in flags}


def test_run_short_t_still_sets_threads_with_a_warning(tmp_path, oscillator_text):
    path = tmp_path / "osc.yaml"
    path.write_text(oscillator_text)
    out = tmp_path / "osc.nc"
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "fydik_cli",
            "run",
            str(path),
            "-o",
            str(out),
            "-q",
            "-t",
            "1",
            "--set",
            "solver.end_time=0.05",
        ],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    assert "-t for --threads is deprecated" in done.stderr and "use --threads" in done.stderr
    with xr.open_dataset(out, decode_times=False) as ds:
        assert "solver.threads=1" in ds.attrs["fydik_overrides"]


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """The oscillator (a short window), its result and a finished two-case sweep of it."""
    folder = tmp_path_factory.mktemp("quiet")
    scenario = folder / "osc.yaml"
    scenario.write_text((ROOT / "scenarios" / "oscillator.yaml").read_text())
    short = ["--set", "solver.end_time=0.05"]
    result = folder / "osc.nc"
    assert runner.invoke(app, ["run", str(scenario), "-o", str(result), "-q", *short]).exit_code == 0
    sweep = folder / "osc-sweep"
    done = runner.invoke(
        app, ["sweep", str(scenario), "-o", str(sweep), "--grid", "parameters.A=0.1,0.2", "-w", "1", "-q", *short]
    )
    assert done.exit_code == 0, done.output
    return {"scenario": scenario, "result": result, "sweep": sweep, "folder": folder}


QUIET_CASES = {
    "plot": lambda m: (["plot", m["result"], "-o", m["folder"] / "osc.png", "--dpi", "40"], "osc.png"),
    "collect": lambda m: (["collect", m["sweep"], "-o", m["folder"] / "all.nc"], "all.nc"),
    "expand": lambda m: (["expand", m["scenario"], "-o", m["folder"] / "expanded.yaml"], "expanded.yaml"),
    "schema": lambda m: (["schema", "-o", m["folder"] / "schema.json"], "schema.json"),
    "accuracy": lambda m: (
        [
            "accuracy",
            m["scenario"],
            "--methods",
            "heun",
            "--levels",
            "1",
            "--end-time",
            "0.01",
            "--csv",
            m["folder"] / "acc.csv",
            "--plot",
            m["folder"] / "acc.png",
        ],
        "acc.csv",
    ),
}


@pytest.mark.parametrize("name", sorted(QUIET_CASES))
def test_quiet_leaves_standard_error_empty(made, name):
    args, written = QUIET_CASES[name](made)
    command = [sys.executable, "-m", "fydik_cli", *map(str, args)]
    loud = subprocess.run(command, capture_output=True, text=True, cwd=made["folder"])
    assert loud.returncode == 0 and "wrote" in loud.stderr, loud.stderr
    (made["folder"] / written).unlink()
    quiet = subprocess.run(command + ["-q"], capture_output=True, text=True, cwd=made["folder"])
    assert quiet.returncode == 0 and quiet.stderr == "", quiet.stderr
    assert (made["folder"] / written).stat().st_size > 0
    assert quiet.stdout == loud.stdout or name == "accuracy"  # the result itself (accuracy: wall times differ)


# --- options with a fixed set of values ------------------------------------------------


def _choices():
    """(command, option, its values) for every option declared with a fixed set of values."""
    from fydik_cli.plot import BROKEN, COLORS
    from fydik_cli.scenario.sweeps import RandomSamples

    sampling = typing.get_args(RandomSamples.model_fields["method"].annotation)
    return [
        ("schema", "--format", ("json", "markdown")),
        ("sweep", "--sampling", sampling),
        ("sweep", "--dask", ("local",)),
        ("plot", "--color", COLORS),
        ("animate", "--color", COLORS),
        ("plot", "--broken", BROKEN),
        ("animate", "--broken", BROKEN),
    ]


@pytest.mark.parametrize("name, flag, values", _choices())
def test_help_and_completion_list_the_choices(name, flag, values):
    """The values come from where the code checks them: the help and the completion list
    exactly these (a value the code accepts cannot be missing, nor one it refuses offered)."""
    fydik = [sys.executable, "-m", "fydik_cli"]
    help_text = subprocess.run(fydik + [name, "--help"], capture_output=True, text=True).stdout
    assert re.search(re.escape(flag) + r" [<\[]" + re.escape("|".join(values)) + r"[>\]]", help_text), help_text
    words = f"fydik {name} {flag} "
    env = {**os.environ, "_FYDIK_COMPLETE": "complete_bash", "COMP_WORDS": words, "COMP_CWORD": "3"}
    done = subprocess.run(fydik, capture_output=True, text=True, env=env)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == list(values)


@pytest.mark.parametrize(
    "args, named",
    [
        (["schema", "--format", "xml"], "'xml' is not one of 'json', 'markdown'"),
        (["plot", "missing.nc", "--color", "stress"], "'stress' is not one of 'force', 'elongation', 'damage'"),
        (["animate", "missing.nc", "--broken", "grey"], "'grey' is not one of 'hide', 'mark'"),
        (["sweep", "missing.yaml", "--sampling", "sobol"], "'sobol' is not one of 'independent', 'latin_hypercube'"),
        (["sweep", "missing.yaml", "--dask", "remote"], "'remote' is not one of 'local'"),
    ],
)
def test_a_value_outside_the_choices_exits_2_naming_them(tmp_path, args, named):
    done = subprocess.run([sys.executable, "-m", "fydik_cli", *args], capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert named in done.stderr  # refused before any file is read
    assert list(tmp_path.iterdir()) == []


def test_choices_reach_the_command_as_plain_values():
    assert runner.invoke(app, ["schema", "-f", "markdown"]).output == markdown()
    assert runner.invoke(app, ["schema"]).output == schema_text()


def test_accuracy_methods_are_listed_and_completed_one_after_another():
    from fydik_cli.accuracy import INTEGRATORS as METHODS  # every method but static

    fydik = [sys.executable, "-m", "fydik_cli"]
    help_text = _squeezed(subprocess.run(fydik + ["accuracy", "--help"], capture_output=True, text=True).stdout)
    assert _squeezed("Comma-separated methods of " + ", ".join(METHODS)) in help_text

    def complete(word):
        env = {
            **os.environ,
            "_FYDIK_COMPLETE": "complete_bash",
            "COMP_WORDS": f"fydik accuracy --methods {word}",
            "COMP_CWORD": "3",
        }
        return subprocess.run(fydik, capture_output=True, text=True, env=env, check=True).stdout.split()

    assert complete("") == list(METHODS)
    assert complete("rk4,") == [f"rk4,{m}" for m in METHODS if m != "rk4"]
    assert complete("rk4,eu") == ["rk4,euler"]


def test_collect_writes_by_default_the_file_that_sweep_suggests(made, tmp_path):
    folder = tmp_path / "results"  # the folder's name says nothing: the name comes from its sweep.json
    suggested = runner.invoke(
        app,
        [
            "sweep",
            str(made["scenario"]),
            "-o",
            str(folder),
            "-w",
            "1",
            "--grid",
            "parameters.A=0.1,0.2",
            "--set",
            "solver.end_time=0.05",
        ],
    )
    assert suggested.exit_code == 0, suggested.output
    hint = suggested.output.split("collect: ", 1)[1].split()
    assert hint[:4] == ["fydik", "collect", str(folder), "-o"] and hint[4] == "oscillator-sweep.nc"
    done = subprocess.run(
        [sys.executable, "-m", "fydik_cli", "collect", str(folder)], capture_output=True, text=True, cwd=tmp_path
    )
    assert done.returncode == 0, done.stderr
    assert f"wrote {hint[4]}:" in done.stderr
    with xr.open_dataset(tmp_path / hint[4], decode_times=False) as ds:
        assert ds.sizes["case"] == 2


def test_the_first_run_says_it_compiles_and_ctrl_c_then_stops_it_cleanly(tmp_path, oscillator_text):
    """An empty numba cache (the first run after installing or updating): `fydik run` says it
    compiles before it starts; Ctrl-C while it compiles stops it with exit code 130. (Stopped
    as soon as it says so: the compilation itself is not paid here.)"""
    import signal

    from fydik_cli.cli import COMPILING

    (tmp_path / "osc.yaml").write_text(oscillator_text)
    env = {**os.environ, "FYDIK_NUMBA_BASE": str(tmp_path / "empty-cache")}
    proc = subprocess.Popen(
        [sys.executable, "-m", "fydik_cli", "run", "osc.yaml"],
        cwd=tmp_path,
        env=env,
        stderr=subprocess.PIPE,
        text=True,
    )
    first = proc.stderr.readline()
    proc.send_signal(signal.SIGINT)
    rest = proc.stderr.read()
    assert proc.wait(timeout=600) == 130, first + rest
    assert first.strip() == COMPILING
    assert "Traceback" not in rest and "interrupted" in rest
    assert not (tmp_path / "osc.nc").exists()


def test_a_run_with_the_engine_in_the_cache_does_not_say_it_compiles(tmp_path, oscillator_text):
    from fydik_cli.cli import COMPILING

    (tmp_path / "osc.yaml").write_text(oscillator_text)
    for _ in range(2):  # the first may compile (a fresh machine's first run of the suite); the second loads
        done = subprocess.run(
            [sys.executable, "-m", "fydik_cli", "run", "osc.yaml"], cwd=tmp_path, capture_output=True, text=True
        )
        assert done.returncode == 0, done.stderr
    assert COMPILING not in done.stderr
