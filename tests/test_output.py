"""The netCDF file: readable by xarray without warnings, CF-compliant, streamed, never half-written."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import netCDF4
import numpy as np
import pytest
import xarray as xr
from scenes import chain

import fydik_cli as fydik
from fydik_cli import checkpoint as ck
from fydik_cli.errors import RunError
from fydik_cli.output import partial_path
from fydik_cli.runner import Interrupted, run

CHAIN = chain("0.2")
SPRINGS_ONLY = """
name: springs_only
points:
  - {id: a, x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {id: b, x: 1, y: 0, mass: 1, velocity: [0.2, 0]}
springs:
  - {id: ab, points: [a, b], function: {type: linear, k: 100}}
solver: {method: rk4, step: 1.0e-3, end_time: 0.2}
output: {every: 20}
"""
POINTS_ONLY = """
name: points_only
points:
  - {id: a, x: 0, y: 0, mass: 1, velocity: [1, 0]}
  - {id: b, x: 1, y: 0, mass: 2}
gravity: [0, -9.81]
solver: {method: rk4, step: 1.0e-3, end_time: 0.2}
output: {every: 20}
"""
SCENES = {"chain": CHAIN, "springs_only": SPRINGS_ONLY, "points_only": POINTS_ONLY}


def fydik_run(folder: Path, text: str, name: str, *options: str) -> Path:
    """`fydik run` in its own process, as a user runs it; the result's path."""
    scenario, target = folder / f"{name}.yaml", folder / f"{name}.nc"
    scenario.write_text(text)
    done = subprocess.run(
        [sys.executable, "-m", "fydik_cli", "run", str(scenario), "-o", str(target), "-q", *options],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    return target


def open_ugrid(path: Path):
    import xugrid

    with warnings.catch_warnings():
        # xugrid says it takes node_x, node_y as projected (planar) coordinates: they are
        warnings.filterwarnings("ignore", "No (standard_name|CRS)", UserWarning)
        return xugrid.open_dataset(path, decode_times=False)


METRICS = """
metrics:
  - {name: tip_final, variable: y, at: %s, reduce: final}
  - {name: never, variable: y, reduce: first_time_above, threshold: 100}
"""


@pytest.fixture
def chain_file(tmp_path):
    """The chain, with metrics (scalar variables, one of them without a value)."""
    return run(fydik.load_text(CHAIN + METRICS % "c"), tmp_path / "chain.nc").path


def test_opens_without_warnings(chain_file):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with xr.open_dataset(chain_file) as ds:
            assert set(ds.sizes) >= {"time", "point", "spring", "rotational_spring"}
            assert ds.sizes["time"] == 11


def test_variables_units_labels_and_network(chain_file):
    with fydik.open_result(chain_file) as ds:
        np.testing.assert_allclose(ds.time.values, np.linspace(0, 0.2, 11), atol=1e-12)
        for name, units in [
            ("x", "m"),
            ("vx", "m s-1"),
            ("spring_force", "N"),
            ("spring_elongation", "m"),
            ("moment", "N m"),
            ("rotation", "rad"),
            ("kinetic_energy", "J"),
            ("elastic_energy", "J"),
            ("damping_dissipation", "J"),
            ("load_work", "J"),
            ("support_work", "J"),
        ]:
            assert ds[name].attrs["units"] == units and ds[name].attrs["long_name"]
        assert list(ds.point_id.values) == ["a", "b", "c"]
        assert list(ds.spring_id.values) == ["ab", "bc"]
        assert ds.spring_points.values.tolist() == [[0, 1], [1, 2]]
        assert ds.network.attrs["edge_node_connectivity"] == "spring_points"
        assert ds.attrs["fydik_status"] == "complete"
        assert "name: chain" in ds.attrs["fydik_scenario"]
        assert ds.attrs["solver_method"] == "rk4" and ds.attrs["numba_version"]
        # the initial frame is the initial state
        assert ds.vy.values[0, 2] == 0.5 and ds.x.values[0, 1] == 1.0


@pytest.mark.parametrize("scene", ["chain", "points_only"])
def test_cf_compliance(tmp_path, scene):
    path = run(fydik.load_text(SCENES[scene] + METRICS % "b"), tmp_path / f"{scene}.nc").path
    beside = Path(sys.executable).with_name("compliance-checker")  # the venv's, even if not activated
    checker = str(beside) if beside.exists() else shutil.which("compliance-checker")
    if checker is None:
        pytest.fail("compliance-checker is not installed (pip install -e '.[test]')")
    done = subprocess.run(
        [checker, "--test=cf:1.11", "--format=json", "--output=-", str(path)], capture_output=True, text=True
    )
    report = json.loads(done.stdout)["cf:1.11"]
    findings = [
        message
        for level in ("high", "medium", "low")
        for check in report[f"{level}_priorities"]
        if check["value"][0] < check["value"][1]
        for message in check["msgs"]
    ]
    # the one finding is the checker's gap: CF-1.11 takes in UGRID's cf_role by reference
    # (output.py); a scene without springs has no network, and no finding
    gap = ["mesh_topology is not a valid cf_role value. It must be one of timeseries_id, profile_id, trajectory_id"]
    assert findings == (gap if scene == "chain" else []), findings


def test_variable_selection_precision_and_compression(tmp_path):
    loaded = fydik.load_text(
        CHAIN, overrides=["output.variables=[position, energy]", "output.precision=float32", "output.compression=4"]
    )
    path = run(loaded, tmp_path / "sel.nc").path
    with fydik.open_result(path) as ds:
        assert "x" in ds and "kinetic_energy" in ds
        assert "vx" not in ds and "spring_force" not in ds and "moment" not in ds
        assert ds.x.dtype == np.float32
        assert ds.x.encoding.get("zlib") is True


def test_same_results_whatever_the_output_frequency(tmp_path):
    dense = run(fydik.load_text(CHAIN, overrides=["output.every=1"]), tmp_path / "a.nc").path
    sparse = run(fydik.load_text(CHAIN, overrides=["output.every=100"]), tmp_path / "b.nc").path
    with fydik.open_result(dense) as a, fydik.open_result(sparse) as b:
        assert b.sizes["time"] == 3  # t = 0, 0.1, 0.2
        for name in ("x", "y", "vx", "vy", "rotation", "elastic_energy"):
            np.testing.assert_array_equal(a[name].sel(time=b.time, method="nearest").values, b[name].values)


def test_last_frame_at_end_time_when_not_on_the_output_grid(tmp_path):
    path = run(fydik.load_text(CHAIN, overrides=["output.every=30"]), tmp_path / "c.nc").path
    with fydik.open_result(path) as ds:
        np.testing.assert_allclose(ds.time.values[-2:], [0.18, 0.2], atol=1e-12)


def test_output_dt(tmp_path):
    path = run(fydik.load_text(CHAIN, overrides=["output={dt: 0.05}"]), tmp_path / "d.nc").path
    with fydik.open_result(path) as ds:
        np.testing.assert_allclose(ds.time.values, [0, 0.05, 0.1, 0.15, 0.2], atol=1e-12)


def test_interrupted_run_leaves_readable_partial_file_only(tmp_path):
    target = tmp_path / "long.nc"
    calls = []

    def stop_after_50_steps(t, step):
        calls.append(step)
        if step >= 50:  # a few frames (every 20 steps) are on disk by now
            raise KeyboardInterrupt

    with pytest.raises(Interrupted) as info:
        run(fydik.load_text(CHAIN, overrides=["solver.end_time=100"]), target, progress=stop_after_50_steps)
    assert not target.exists()
    partial = partial_path(target)
    assert info.value.partial == partial and partial.exists()
    with fydik.open_result(partial) as ds:
        assert ds.attrs["fydik_status"].startswith("interrupted at t =")
        assert ds.sizes["time"] >= 2
        assert np.all(np.isfinite(ds.x.values))


def test_existing_output_untouched_until_run_completes(tmp_path):
    target = tmp_path / "keep.nc"
    target.write_bytes(b"previous result")

    def interrupt(t, step):
        raise KeyboardInterrupt

    with pytest.raises(Interrupted):
        run(fydik.load_text(CHAIN), target, progress=interrupt)
    assert target.read_bytes() == b"previous result"


def test_blow_up_is_reported_and_frames_kept(tmp_path):
    # explicit Euler far above its limit on a stiff spring: the energy check (or, failing
    # that, the overflow of the state) stops it
    loaded = fydik.load_text(
        CHAIN,
        overrides=["solver.method=euler", "solver.step=0.5", "solver.end_time=2000", "springs[ab].function.k=1e8"],
    )
    with pytest.raises(RunError, match="blew up|non-finite") as info:
        run(loaded, tmp_path / "boom.nc")
    assert not (tmp_path / "boom.nc").exists()
    with fydik.open_result(info.value.partial) as ds:
        assert ds.attrs["fydik_status"].startswith("failed")


def test_simulate_returns_dataset_in_memory():
    ds = fydik.simulate(fydik.load_text(CHAIN))
    assert isinstance(ds, xr.Dataset) and ds.sizes["time"] == 11
    assert ds.time.values[-1] == pytest.approx(0.2)


def test_ctrl_c_in_a_real_process(tmp_path):
    """SIGINT to `fydik run`: exit code 130, a readable partial file, nothing at the target."""
    import signal
    import sys
    import time

    scenario = tmp_path / "long.yaml"
    scenario.write_text(CHAIN.replace("end_time: 0.2", "end_time: 1.0e6"))
    target = tmp_path / "long.nc"
    process = subprocess.Popen(
        [sys.executable, "-m", "fydik_cli", "run", str(scenario), "-o", str(target), "-q"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    partial = partial_path(target)
    deadline = time.monotonic() + 600  # a real hang: the run itself never ends (end_time 1e6 s)
    while not partial.exists() and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.1)  # until the run is under way (a first compile can take minutes on a busy machine)
    time.sleep(1.0)
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=30)
    assert process.returncode == 130, err
    assert "interrupted at t =" in err and "Traceback" not in err
    assert not target.exists()
    with fydik.open_result(partial) as ds:
        assert ds.attrs["fydik_status"].startswith("interrupted")
        assert np.all(np.isfinite(ds.x.values))


def test_unwritten_energies_do_not_trip_the_blow_up_guard(tmp_path):
    """Leaving energies out of the file skips the dissipation integral, never the work of
    gravity that the guard's allowance needs (a pendulum falls under gravity)."""
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "scenarios" / "pendulum.yaml"
    loaded = fydik.load_file(path, ["solver.end_time=0.04", "solver.step=3.125e-6", "output.variables=[position]"])
    result = run(loaded, tmp_path / "p.nc")
    assert result.steps == 12800


def test_the_network_opens_as_ugrid_in_xugrid(tmp_path):
    """A `fydik run` result is a UGRID-1.0 1D network: one node per point, one edge per
    spring, point variables on the nodes and spring variables on the edges; xugrid draws them."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import xugrid

    path = fydik_run(tmp_path, CHAIN, "chain")
    uds = open_ugrid(path)
    grid = uds.ugrid.grid
    assert isinstance(grid, xugrid.Ugrid1d) and grid.name == "network"
    assert (grid.n_node, grid.n_edge) == (3, 2)
    assert (grid.node_dimension, grid.edge_dimension) == ("point", "spring")
    np.testing.assert_array_equal(grid.node_x, [0.0, 1.0, 2.0])
    np.testing.assert_array_equal(grid.edge_node_connectivity, [[0, 1], [1, 2]])
    with fydik.open_result(path) as ds:
        for name, location, dim in [
            ("x", "node", "point"),
            ("vy", "node", "point"),
            ("mass", "node", "point"),
            ("spring_force", "edge", "spring"),
            ("rest_length", "edge", "spring"),
        ]:
            assert (ds[name].attrs["mesh"], ds[name].attrs["location"]) == ("network", location), name
            assert dim in uds[name].dims and isinstance(uds[name], xugrid.UgridDataArray), name
        force = ds.spring_force.values[-1]
    figure, axes = plt.subplots()
    with warnings.catch_warnings():  # the straight chain is flat: matplotlib widens its y limits
        warnings.filterwarnings("ignore", "Attempting to set identical low and high ylims", UserWarning)
        drawn = uds["spring_force"].isel(time=-1).ugrid.plot(ax=axes)
    np.testing.assert_array_equal(drawn.get_array(), force)  # one segment per spring, coloured by its force
    assert len(drawn.get_segments()) == 2
    uds["y"].isel(time=-1).ugrid.plot(ax=axes)
    plt.close(figure)


@pytest.mark.parametrize("scene", SCENES)
def test_no_empty_dimension_and_xarray_resaves_without_warnings(tmp_path, scene):
    """netCDF makes a dimension of length 0 unlimited, and xarray warns on every re-save of
    such a file: an absent kind of element has no dimension. `time` is the one unlimited one."""
    path = run(fydik.load_text(SCENES[scene]), tmp_path / f"{scene}.nc").path
    with netCDF4.Dataset(path) as raw:
        assert [name for name, dim in raw.dimensions.items() if dim.isunlimited()] == ["time"]
        assert all(dim.size for dim in raw.dimensions.values())
        assert ("network" in raw.variables) == (scene != "points_only")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with fydik.open_result(path) as ds:
            ds.to_netcdf(tmp_path / "seconds.nc")
        with xr.open_dataset(path) as ds:  # decoded to datetimes
            ds.to_netcdf(tmp_path / "dates.nc")
    with fydik.open_result(tmp_path / "seconds.nc") as copy, fydik.open_result(path) as ds:
        assert copy.identical(ds)


@pytest.mark.parametrize("scene", ["springs_only", "points_only"])
def test_scenes_without_elements_plot_animate_and_resume(tmp_path, scene):
    import matplotlib

    matplotlib.use("Agg")
    loaded = fydik.load_text(SCENES[scene].replace("end_time: 0.2", "end_time: 2"))
    reference = run(loaded, tmp_path / "reference.nc").path
    target = tmp_path / "resumed.nc"
    settings = ck.settings(loaded.scenario.output, target, "300")

    def stop(t, step):
        if step >= 1000:
            raise KeyboardInterrupt

    with pytest.raises(Interrupted):
        run(loaded, target, progress=stop, checkpoint=settings)
    result = run(loaded, target, checkpoint=settings, resume=True)
    assert result.resumed_from is not None
    with fydik.open_result(target) as a, fydik.open_result(reference) as b:
        assert set(a.variables) == set(b.variables) and dict(a.sizes) == dict(b.sizes)
        for name in b.variables:
            np.testing.assert_array_equal(a[name].values, b[name].values)
        figure = fydik.plot_result(a, [0, 1], energy=True)
        assert figure.axes
        fydik.write_animation(a, tmp_path / "movie.gif", frames=4)
    assert (tmp_path / "movie.gif").stat().st_size > 0


@pytest.mark.parametrize(
    "given, says",
    [
        ("", "the output path is empty"),
        (".", "is a folder: give a file name"),
        ("./", "ends with a slash, so it names a folder"),
        ("{folder}", "is a folder: give a file name"),
        ("{folder}/", "ends with a slash, so it names a folder"),
        ("{folder}/out.nc", "is a folder: give a file name"),  # an existing folder named like a file
        ("{folder}/missing/run.nc", "folder {folder}/missing does not exist"),
        ("{folder}/missing/", "ends with a slash"),
        ("{folder}/notes.txt/run.nc", "which is a file, not a folder"),
        ("{folder}/chain.yaml", "would overwrite the scenario file"),
    ],
)
def test_unusable_output_paths_are_refused_before_anything_runs(tmp_path, monkeypatch, given, says):
    """`-o` that names no file the run may write: a clear message, exit code 2, and nothing
    written or removed (the scenario file above all)."""
    from typer.testing import CliRunner

    from fydik_cli.cli import app

    monkeypatch.chdir(tmp_path)
    scenario = tmp_path / "chain.yaml"
    scenario.write_text(CHAIN)
    (tmp_path / "out.nc").mkdir()
    (tmp_path / "notes.txt").write_text("my notes")
    before = {p: p.read_bytes() if p.is_file() else None for p in tmp_path.rglob("*")}
    given, says = given.format(folder=tmp_path), says.format(folder=tmp_path)
    result = CliRunner().invoke(app, ["run", str(scenario), "-o", given, "-q"])
    assert result.exit_code == 2, result.output
    assert f"error: -o {given!r}: " in result.output and says in result.output, result.output
    assert "Traceback" not in result.output and isinstance(result.exception, SystemExit)
    assert {p: p.read_bytes() if p.is_file() else None for p in tmp_path.rglob("*")} == before


def test_unusable_output_path_in_the_scenario_names_its_line(tmp_path):
    """output.path from the file: the message names the key and its line (a real process)."""
    import sys

    scenario = tmp_path / "chain.yaml"
    scenario.write_text(CHAIN.replace("output: {every: 20}", f"output:\n  every: 20\n  path: {tmp_path}/runs/\n"))
    done = subprocess.run(
        [sys.executable, "-m", "fydik_cli", "run", str(scenario), "-q"], capture_output=True, text=True, cwd=tmp_path
    )
    line = scenario.read_text().splitlines().index(f"  path: {tmp_path}/runs/") + 1
    assert done.returncode == 2, done.stderr
    assert f"output.path (line {line}): the output path '{tmp_path}/runs/' ends with a slash" in done.stderr
    assert "Traceback" not in done.stderr and sorted(p.name for p in tmp_path.iterdir()) == ["chain.yaml"]
