"""The Python API as a notebook uses it: scenarios built as data, tab completion of the lazy
API, and progress shown when asked."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import yaml

import fydik_cli as fydik

OSCILLATOR = {
    "name": "osc",
    "parameters": {"k": 100.0, "m": 1.0},
    "points": [
        {"id": "wall", "x": 0, "y": 0, "mass": 1, "fixed": ["x", "y"]},
        {"id": "mass", "x": 1, "y": 0, "mass": "m", "velocity": [1.0, 0]},
    ],
    "springs": [{"points": ["wall", "mass"], "function": {"type": "linear", "k": "k"}}],
    "solver": {"method": "rk4", "step": 1.0e-3, "end_time": 0.2},
    "output": {"every": 10},
}


def test_load_data_is_the_scenario_of_the_same_yaml():
    data = copy.deepcopy(OSCILLATOR)
    loaded = fydik.load_data(data, ["parameters.k=400"])
    from_text = fydik.load_text(yaml.safe_dump(OSCILLATOR), ["parameters.k=400"])
    assert loaded.scenario == from_text.scenario and loaded.parameters == {"k": 400.0, "m": 1.0}
    assert data == OSCILLATOR  # the caller's data is left as it was (overrides included)
    assert yaml.safe_load(loaded.text) == OSCILLATOR  # the text kept in the output file
    assert fydik.load_text(data).scenario == fydik.load_data(data).scenario  # load_text takes a mapping too


def test_load_data_takes_tuples_and_numpy_values():
    data = copy.deepcopy(OSCILLATOR)
    data["points"] = tuple(data["points"])
    data["points"][1]["velocity"] = np.array([1.0, 0.0])
    data["points"][1]["x"] = np.float64(1.0)
    data["output"]["every"] = np.int64(10)
    loaded = fydik.load_data(data)
    assert loaded.scenario == fydik.load_data(OSCILLATOR).scenario
    ds = fydik.simulate(loaded)
    assert ds.x.shape == (21, 2)


def test_load_data_reports_the_same_problems_with_paths_and_no_lines():
    bad = copy.deepcopy(OSCILLATOR)
    bad["points"][1]["mass"] = 0
    bad["solver"]["metod"] = "rk4"
    bad["springs"][0]["points"][1] = "zz"
    with pytest.raises(fydik.ScenarioError) as from_data:
        fydik.load_data(bad)
    with pytest.raises(fydik.ScenarioError) as from_text:
        fydik.load_text(yaml.safe_dump(bad))
    assert [(p.path, p.message) for p in from_data.value.problems] == [
        (p.path, p.message) for p in from_text.value.problems
    ]
    assert all(p.line is None for p in from_data.value.problems)
    assert all(p.line is not None for p in from_text.value.problems)
    assert [str(p) for p in from_data.value.problems] == [
        "points[1].mass: must be > 0, got 0.0",
        "solver.metod: unknown key 'metod' (did you mean 'method'?)",
    ]


def test_load_data_refuses_what_yaml_cannot_hold():
    bad = copy.deepcopy(OSCILLATOR)
    bad["points"][0]["x"] = 1 + 2j
    bad["description"] = object
    with pytest.raises(fydik.ScenarioError) as info:
        fydik.load_data(bad)
    assert [str(p) for p in info.value.problems] == [
        "points[0].x: must be a number, text, true/false, null, a list or a mapping, got complex (1+2j)",
        "description: must be a number, text, true/false, null, a list or a mapping, got type <class 'object'>",
    ]
    with pytest.raises(TypeError):
        fydik.load_text(b"name: t")


def test_dir_shows_the_lazy_api():
    names = dir(fydik)
    for name in fydik.__all__:
        assert name in names, name
        assert getattr(fydik, name) is not None
    assert {"simulate", "load_text", "load_data", "plot_result"} <= set(names)
    from fydik_cli import load_data  # noqa: F401  (importable by name, as the rest)


def test_simulate_shows_progress_when_asked(capsys):
    loaded = fydik.load_data(OSCILLATOR)
    fydik.simulate(loaded)
    assert capsys.readouterr().out == ""  # silent by default
    ds = fydik.simulate(loaded, progress=True)
    out = capsys.readouterr().out
    assert "100.0%" in out and "t = 0.2 / 0.2 s" in out, out
    calls = []
    again = fydik.simulate(loaded, progress=lambda t, step: calls.append((t, step)))
    assert calls[0] == (0.0, 0) and calls[-1] == (pytest.approx(0.2), 200)
    assert all(a[1] <= b[1] for a, b in zip(calls, calls[1:]))
    np.testing.assert_array_equal(again.x.values, ds.x.values)


def test_the_progress_bar_updates_one_notebook_output_in_place(monkeypatch):
    """In Jupyter the bar is one output updated through IPython's display_id (rich's own live
    display there needs ipywidgets). IPython is faked: the test checks what fydik asks of it."""
    import sys
    import types

    from rich.console import Console

    from fydik_cli.progress import run_progress

    shown = []

    class Handle:
        def update(self, renderable):
            shown.append(renderable)

    def display(renderable, display_id=False):
        assert display_id is True
        shown.append(renderable)
        return Handle()

    ipython = types.ModuleType("IPython")
    ipython.display = types.ModuleType("IPython.display")
    ipython.display.display = display
    monkeypatch.setitem(sys.modules, "IPython", ipython)
    monkeypatch.setitem(sys.modules, "IPython.display", ipython.display)
    console = Console(force_jupyter=True, width=100)
    with run_progress(2.0, console) as update:
        for step in range(0, 201, 50):
            update(step / 100, step)
    import io

    recorder = Console(width=100, record=True, file=io.StringIO())
    recorder.print(shown[-1])
    last = recorder.export_text()
    assert len(shown) >= 3 and "t = 2 / 2 s" in last and "100.0%" in last, last
