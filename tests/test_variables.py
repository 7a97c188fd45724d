"""The output-variable table (fydik_cli/variables.py) is the one list: a run writes each
of its rows with the declared dimensions and attributes, the size estimate is the bytes the
file's data variables hold, and a new row alone reaches the frame record, the writer and
the estimate."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from test_output import CHAIN, POINTS_ONLY

import fydik_cli as fydik
from fydik_cli import variables
from fydik_cli.compile import compile_scene
from fydik_cli.frames import scene_sizes
from fydik_cli.runner import run
from fydik_cli.scenario.models import VARIABLES
from fydik_cli.summary import describe

LINEAR_AB = "{id: ab, points: [a, b], function: {type: linear, k: 100}}"
PLASTIC_AB = "{id: ab, points: [a, b], function: {type: plastic, k: 100, yield_force: 0.01, hardening: 20}}"
PLASTIC_CHAIN = CHAIN.replace(LINEAR_AB, PLASTIC_AB)
assert PLASTIC_CHAIN != CHAIN
SCENES = {
    "all variables, no history": (CHAIN, []),
    "all variables, a plastic spring": (PLASTIC_CHAIN, ["solver.method=dopri5"]),
    "some groups, float32": (
        PLASTIC_CHAIN,
        ["output.variables=[moment, position, damage, energy]", "output.precision=float32", "output.compression=4"],
    ),
    "a static analysis": (CHAIN, ["solver.method=static"]),
    "no elements": (POINTS_ONLY, ["solver.method=verlet"]),
    "no elements, element groups asked": (POINTS_ONLY, ["output.variables=[spring_force, rotation, velocity]"]),
}


def written(tmp_path, text, overrides):
    loaded = fydik.load_text(text, overrides)
    result = run(loaded, tmp_path / "out.nc")
    return loaded, result, xr.open_dataset(result.path, decode_times=False)


def data_bytes(ds) -> int:
    """Bytes of the variables along time, uncompressed (the time coordinate included)."""
    return sum(ds[name].size * ds[name].dtype.itemsize for name in ds.variables if ds[name].dims[:1] == ("time",))


@pytest.mark.parametrize("scene", SCENES)
def test_every_row_is_written_as_declared_and_the_estimate_is_its_bytes(tmp_path, scene):
    text, overrides = SCENES[scene]
    loaded, result, ds = written(tmp_path, text, overrides)
    out = loaded.scenario.output
    chosen = out.variables or variables.groups()
    sizes = scene_sizes(result.compiled)
    expected = [v for v in variables.in_groups(chosen) if v.present(sizes)]
    assert expected, scene
    along_time = [name for name in ds.variables if ds[name].dims[:1] == ("time",) and name != "time"]
    assert sorted(along_time) == sorted(v.name for v in expected)  # nothing more along time, nothing less
    for v in expected:
        var = ds[v.name]
        assert var.dims == (("time", v.dim) if v.dim else ("time",))
        assert var.shape[1:] == ((sizes[v.dim],) if v.dim else ())
        assert var.attrs["units"] == v.units and var.attrs["long_name"] == v.long_name
        assert var.dtype == (np.float32 if out.precision == "float32" and v.stored_at_precision else np.float64)
    frames = ds.sizes["time"]
    assert frames == result.frames == result.compiled.n_frames
    estimate = variables.frame_bytes(sizes, out.variables, out.precision)
    assert frames * estimate == data_bytes(ds)
    size = [line for line in describe(loaded, result.compiled) if line.startswith("output:")][0]
    assert f"about {frames * estimate / 1000:.0f} kB" in size or f"about {frames * estimate:.0f} B" in size


def test_the_table_feeds_the_scenario_groups():
    assert VARIABLES == variables.groups()
    assert set(VARIABLES) == {v.group for v in variables.TABLE}
    assert len({v.name for v in variables.TABLE}) == len(variables.TABLE)


def test_a_new_row_reaches_the_frame_record_the_file_and_the_estimate(tmp_path, monkeypatch):
    """A toy variable: one more row, a column of an existing field that `measure` leaves
    at zero. The frame record widens, the writer writes it with its attributes and the size
    estimate counts it, with no other change."""
    toy = variables.Variable(
        "toy_energy", "toy", None, "J", "a toy energy nobody measures", "energy", stored_at_precision=False
    )
    monkeypatch.setattr(variables, "TABLE", variables.TABLE + (toy,))
    assert "toy" in variables.groups()
    loaded, result, ds = written(tmp_path, CHAIN, [])
    assert ds["toy_energy"].dims == ("time",) and ds["toy_energy"].attrs == {"units": "J", "long_name": toy.long_name}
    np.testing.assert_array_equal(ds["toy_energy"].values, 0.0)  # measure writes the six energies only
    assert ds.sizes["time"] * variables.frame_bytes(scene_sizes(result.compiled)) == data_bytes(ds)
    widths = variables.field_widths(scene_sizes(compile_scene(loaded)), ["toy"])
    assert widths["energy"] == 7 and sum(widths.values()) == 7
