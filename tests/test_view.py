"""`fydik view` (the browser viewer), `fydik export` (ParaView), and what the result file
records of supports and loads.

The viewer runs as users run it, `fydik view ...` in its own process, and the page is
driven in Debian's Chromium by Playwright (never a downloaded browser): the tests skip,
loudly, only where no chromium is installed (.ci/run installs it). Screenshots are kept in
an artifacts folder (FYDIK_TEST_ARTIFACTS, else <tmp>/fydik-view-artifacts), printed at
the end. Waits are on events (the page's `window.fydik` state) with generous hang
timeouts, never on the machine's speed.
"""

from __future__ import annotations

import base64
import json
import os
import re
import selectors
import shutil
import signal
import subprocess
import sys
import tempfile
import urllib.error
import urllib.request
import xml.etree.ElementTree as ET
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from conftest import collected_oscillator_sweep

import fydik_cli as fydik

pytest.importorskip("starlette")
pytest.importorskip("uvicorn")
pytest.importorskip("matplotlib")

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"
HANG = 120_000  # ms: a wait this long is a hang, not a slow machine
CHROMIUM = shutil.which("chromium") or ("/usr/bin/chromium" if Path("/usr/bin/chromium").exists() else None)
ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
BROKEN = [12, 13, 31, 44]  # springs of the lattice that break in the fracture file


def fydik_cmd(*args) -> list[str]:
    return [sys.executable, "-m", "fydik_cli", *map(str, args)]


def run_cli(*args) -> subprocess.CompletedProcess:
    return subprocess.run(fydik_cmd(*args), capture_output=True, text=True)


# --- results ---------------------------------------------------------------------------

SUPPORTED = """
name: held
points:
  - {id: a, x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {id: b, x: 1, y: 0, mass: 1, fixed: [y]}
  - {id: c, x: 2, y: 0, mass: 1}
  - {id: d, x: 3, y: 0, mass: 1, prescribed: {vx: {type: ramp, start: 0, duration: 0.1, amplitude: 0.1}}}
  - {id: e, x: 1, y: 1, mass: 1, fixed: [vx]}
springs:
  - {points: [a, b], function: {type: linear, k: 100}}
  - {points: [b, c], function: {type: linear, k: 100}}
  - {points: [c, d], function: {type: linear, k: 100}}
  - {points: [b, e], function: {type: linear, k: 100}}
  - {points: [c, e], function: {type: linear, k: 100}}
loads:
  - {point: c, force: [0, -2]}
  - {point: c, force: [1, 0], time: {type: ramp, start: 0, duration: 0.1, amplitude: 1}}
  - {point: e, force: [0.5, 0]}
gravity: [0, -9.81]
solver: {method: rk4, step: 1.0e-3, end_time: 0.05}
output: {every: 10}
"""


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    folder = tmp_path_factory.mktemp("view")
    lattice = fydik.run(fydik.load_file(SCENARIOS / "lattice.yaml", ["solver.end_time=4"]), folder / "lattice.nc").path
    (folder / "held.yaml").write_text(SUPPORTED)
    held = fydik.run(fydik.load_file(folder / "held.yaml"), folder / "held.nc").path
    return {
        "folder": folder,
        "lattice": lattice,
        "fracture": with_fracture(lattice, folder / "fracture.nc"),
        "held": held,
        "held_yaml": folder / "held.yaml",
    }


def with_fracture(source: Path, target: Path) -> Path:
    """The lattice result with damage: four springs break at t = 1, 1.5, 2, 2.5 s."""
    ds = xr.load_dataset(source, decode_times=False)
    t = ds.time.values
    damage = np.zeros((ds.sizes["time"], ds.sizes["spring"]))
    for k, spring in enumerate(BROKEN):
        damage[:, spring] = np.clip((t - 0.5 - 0.5 * k) / 0.5, 0.0, 1.0)
    ds["spring_damage"] = (("time", "spring"), damage, {"units": "1"})
    ds["material_dissipation"] = (("time",), np.zeros(ds.sizes["time"]), {"units": "J"})
    ds["event_time"] = (("event",), 1.0 + 0.5 * np.arange(len(BROKEN)), {"units": "s"})
    ds["event_kind"] = (
        ("event",),
        np.full(len(BROKEN), 2, "i1"),
        {"flag_values": np.array([1, 2, 3], "i1"), "flag_meanings": "yield break unload"},
    )
    ds["event_element_type"] = (("event",), np.zeros(len(BROKEN), "i1"))
    ds["event_element"] = (("event",), np.array(BROKEN, "i4"))
    ds.to_netcdf(target)
    return target


# --- what the file records of supports and loads ---------------------------------------


def test_supports_and_loads_are_recorded_in_the_file(results):
    from fydik_cli.plot import supports
    from fydik_cli.view.scene import loads, support_points

    with fydik.open_result(results["held"]) as ds:
        flags = dict(zip(ds["point_id"].values.tolist(), ds["point_support"].values.tolist()))
        assert flags == {"a": 3, "b": 2, "c": 0, "d": 8, "e": 4}
        assert ds["point_support"].attrs["flag_meanings"] == "x_fixed y_fixed velocity_fixed prescribed_motion"
        # the same classification as the stored scenario gives (plot.supports)
        assert support_points(ds) == {kind: points.tolist() for kind, points in supports(ds).items()}
        assert support_points(ds) == {"fixed": [0], "partly fixed": [1, 4], "prescribed": [3]}
        # loads summed per point, the time-dependent one at its nominal force, gravity not included
        np.testing.assert_array_equal(ds["load_fx"].values, [0, 0, 1, 0, 0.5])
        np.testing.assert_array_equal(ds["load_fy"].values, [0, 0, -2, 0, 0])
        assert loads(ds) == {"points": [2, 4], "fx": [1.0, 0.5], "fy": [-2.0, 0.0]}


def test_files_without_the_support_variables_take_them_from_the_stored_scenario(results, tmp_path):
    from fydik_cli.view.scene import loads, support_points

    old = tmp_path / "old.nc"
    xr.load_dataset(results["held"], decode_times=False).drop_vars(["point_support", "load_fx", "load_fy"]).to_netcdf(
        old
    )
    with fydik.open_result(old) as ds:
        assert support_points(ds) == {"fixed": [0], "partly fixed": [1, 4], "prescribed": [3]}
        assert loads(ds) == {"points": [2, 4], "fx": [1.0, 0.5], "fy": [-2.0, 0.0]}


def test_no_loads_no_load_variables(results):
    with fydik.open_result(results["lattice"]) as ds:
        assert "load_fx" not in ds.variables and "point_support" in ds.variables


# --- fydik export ----------------------------------------------------------------------

SPRING_ARRAYS = ("spring_force", "spring_elongation", "spring_damage", "spring_plastic_elongation")
ROTATIONAL_ARRAYS = ("moment", "rotation", "rotational_damage", "rotational_plastic_rotation")


def _compare_frame(ds, frame, points, point_data, cells, cell_data, rotational=True):
    """Every array of one exported frame against the netCDF file, and no array beside them."""
    x, y = ds["x"].values[frame], ds["y"].values[frame]
    np.testing.assert_array_equal(points, np.column_stack([x, y, np.zeros_like(x)]))
    assert set(point_data) == {"displacement", "velocity"}
    np.testing.assert_array_equal(point_data["displacement"], np.column_stack([x - ds.node_x, y - ds.node_y, 0 * x]))
    np.testing.assert_array_equal(point_data["velocity"], np.column_stack([ds.vx[frame], ds.vy[frame], 0 * x]))
    kinds = [c.type for c in cells]
    line = kinds.index("line")
    np.testing.assert_array_equal(cells[line].data, ds["spring_points"].values)
    expected = {n for n in SPRING_ARRAYS if n in ds} | (
        {n for n in ROTATIONAL_ARRAYS if n in ds} if rotational else set()
    )
    assert set(cell_data) == expected and {"spring_force", "spring_elongation"} <= expected
    for name in expected & set(SPRING_ARRAYS):
        np.testing.assert_array_equal(cell_data[name][line], ds[name].values[frame])
    if rotational and "rotational_spring" in ds.dims:
        assert kinds == ["line", "vertex"]
        np.testing.assert_array_equal(cells[1].data[:, 0], ds["rotational_spring_points"].values[:, 1])
        for name in expected & set(ROTATIONAL_ARRAYS):
            np.testing.assert_array_equal(cell_data[name][1], ds[name].values[frame])
            assert np.isnan(cell_data[name][line]).all()
        for name in expected & set(SPRING_ARRAYS):
            assert np.isnan(cell_data[name][1]).all()
    else:
        assert kinds == ["line"]


def test_export_vtu_reads_back_as_the_netcdf_file(results, tmp_path):
    import meshio

    done = run_cli("export", results["fracture"], "--format", "vtu", "-o", tmp_path / "out")
    assert done.returncode == 0, done.stderr
    index = tmp_path / "out" / "lattice.pvd"
    assert f"wrote {index}" in done.stderr
    entries = ET.parse(index).getroot().find("Collection").findall("DataSet")
    with fydik.open_result(results["fracture"]) as ds:
        assert len(entries) == ds.sizes["time"]
        np.testing.assert_array_equal([float(e.get("timestep")) for e in entries], ds.time.values)
        assert "rotational_spring" in ds.dims and "spring_damage" in ds
        for frame in range(ds.sizes["time"]):
            mesh = meshio.read(tmp_path / "out" / entries[frame].get("file"))
            _compare_frame(ds, frame, mesh.points, mesh.point_data, mesh.cells, mesh.cell_data)


def test_export_xdmf_reads_back_as_the_netcdf_file(results, tmp_path):
    import meshio

    pytest.importorskip("h5py")
    done = run_cli("export", results["lattice"], "--format", "xdmf", "-o", tmp_path / "x")
    assert done.returncode == 0, done.stderr
    assert "holds the springs only" in done.stderr  # lines + vertices: meshio cannot write the mixed topology
    assert sorted(p.name for p in (tmp_path / "x").iterdir()) == ["lattice.h5", "lattice.xdmf"]
    with (
        fydik.open_result(results["lattice"]) as ds,
        meshio.xdmf.TimeSeriesReader(tmp_path / "x" / "lattice.xdmf") as reader,
    ):
        points, cells = reader.read_points_cells()
        np.testing.assert_array_equal(points[:, :2], np.column_stack([ds.node_x, ds.node_y]))
        assert reader.num_steps == ds.sizes["time"]
        for frame in range(ds.sizes["time"]):
            t, point_data, cell_data = reader.read_data(frame)
            assert t == ds.time.values[frame]
            position = point_data.pop("position")
            _compare_frame(ds, frame, position, point_data, cells, cell_data, rotational=False)


def test_export_errors(results, tmp_path):
    missing = run_cli("export", tmp_path / "none.nc")
    assert missing.returncode == 2 and "no such file" in missing.stderr
    (tmp_path / "file").write_text("x")
    onto_a_file = run_cli("export", results["lattice"], "-o", tmp_path / "file")
    assert onto_a_file.returncode == 2 and "not a folder" in onto_a_file.stderr
    for done in (missing, onto_a_file):
        assert "Traceback" not in done.stderr


# --- fydik view: bad input, --html -----------------------------------------------------


def test_view_bad_input_exits_2(results, tmp_path):
    (tmp_path / "junk.nc").write_text("not netCDF")
    for args, said in (
        (["view", tmp_path / "none.nc"], "no such file"),
        (["view", tmp_path / "junk.nc"], "not a readable netCDF file"),
        (["view", results["lattice"], "--case", "3"], "one run, not a collected sweep"),
        (["view", "--follow", tmp_path / "none.nc"], "cannot follow"),
        (["view", "--follow", results["lattice"], "--html", tmp_path / "a.html"], "does not go with"),
    ):
        done = run_cli(*args, "--no-browser")
        assert done.returncode == 2, (args, done.stderr)
        assert said in done.stderr and "Traceback" not in done.stderr


def _embedded(path: Path) -> dict:
    text = path.read_text()
    found = re.search(r"window\.FYDIK_EMBEDDED = (.*?);</script>", text, re.S)
    return json.loads(found.group(1).replace("<\\/", "</"))


def test_html_embeds_the_frames(results, tmp_path):
    target = tmp_path / "lattice.html"
    done = run_cli("view", results["fracture"], "--html", target)
    assert done.returncode == 0, done.stderr
    data = _embedded(target)
    # the page needs no server nor network: every script and style sheet is inline
    assert 'src="static/' not in target.read_text() and 'href="static/' not in target.read_text()
    with fydik.open_result(results["fracture"]) as ds:
        assert data["meta"]["frames"] == ds.sizes["time"]
        for name in ("x", "y", "spring_force", "spring_damage"):
            values = np.frombuffer(base64.b64decode(data["frames"][name]), "<f4").reshape(ds[name].shape)
            np.testing.assert_array_equal(values, ds[name].values.astype("f4"))


def _points_only(path: Path, points: int, frames: int) -> Path:
    rng = np.random.default_rng(1)
    xr.Dataset(
        {
            "x": (("time", "point"), rng.random((frames, points))),
            "y": (("time", "point"), rng.random((frames, points))),
        },
        coords={"time": np.arange(frames, dtype=float)},
    ).to_netcdf(path)
    return path


def test_html_above_the_size_limit_is_subsampled_or_refused(tmp_path):
    source = _points_only(tmp_path / "cloud.nc", 10_000, 40)
    target = tmp_path / "small.html"
    done = run_cli("view", source, "--html", target, "--max-size", "1")
    assert done.returncode == 0, done.stderr
    data = _embedded(target)
    assert target.stat().st_size <= 1e6
    assert 2 <= data["meta"]["frames"] < 40
    assert data["meta"]["time"][0] == 0 and data["meta"]["time"][-1] == 39  # first and last kept
    assert f"{data['meta']['frames']} of 40 frames" in done.stderr and "subsampled to stay under 1 MB" in done.stderr
    # a structure that alone is larger than the limit: refused, and nothing written
    big = _points_only(tmp_path / "big.nc", 200_000, 3)
    refused = run_cli("view", big, "--html", tmp_path / "no.html", "--max-size", "1")
    assert refused.returncode == 2 and "not even two frames fit" in refused.stderr
    assert not (tmp_path / "no.html").exists()


# --- the server, by HTTP (follow mode) ---------------------------------------------------


@contextmanager
def viewer(*args, expect=130):
    """`fydik view ARGS --no-browser` in its own process: its URL; stopped by Ctrl-C (SIGINT)."""
    proc = subprocess.Popen(
        fydik_cmd("view", *args, "--no-browser"), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:
        url = _first_line(proc)
        assert url.startswith("http://127.0.0.1:"), proc.stderr.read()
        yield url
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
        code = proc.wait(timeout=HANG / 1000)
        err = proc.stderr.read()
        assert "Traceback" not in err, err
        if expect is not None:
            assert code == expect, err


def _first_line(proc) -> str:
    with selectors.DefaultSelector() as sel:
        sel.register(proc.stdout, selectors.EVENT_READ)
        if not sel.select(timeout=HANG / 1000):
            raise AssertionError("the viewer did not start (no URL printed)")
    return proc.stdout.readline().strip()


def get(url: str):
    with urllib.request.urlopen(url, timeout=HANG / 1000) as answer:
        body = answer.read()
        return json.loads(body) if answer.headers.get_content_type() == "application/json" else (body, answer.headers)


def wait_for(check, what: str, polls: int = 2400):
    import time

    for _ in range(polls):  # a bound on the count of looks (0.05 s apart): a hang, not a slow machine
        try:
            value = check()
        except urllib.error.HTTPError as exc:  # 503: the file is being created or written; ask again, as the page does
            if exc.code != 503:
                raise
            value = None
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"never: {what}")


class PartialWriter:
    """Writes a partial file as a run does (this process holds it open, HDF5-locked, and
    appends frames, syncing after each block), from the frames of a finished result."""

    def __init__(self, source: Path, partial: Path, frames: int):
        import netCDF4

        self.source = xr.load_dataset(source, decode_times=False)
        first = self.source.isel(time=slice(0, frames))
        first.attrs["fydik_status"] = "running"
        first.to_netcdf(partial, unlimited_dims=["time"])
        self.partial, self.frames = partial, frames
        self.ds = netCDF4.Dataset(partial, "a")

    def append(self, count: int):
        a, b = self.frames, self.frames + count
        for name, var in self.source.data_vars.items():
            if var.dims[:1] == ("time",):
                self.ds[name][a:b] = var.values[a:b]
        self.ds["time"][a:b] = self.source.time.values[a:b]
        self.ds.sync()
        self.frames = b

    def finish(self, final: Path):
        self.ds.setncattr("fydik_status", "complete")
        self.ds.close()
        os.replace(self.partial, final)


def test_follow_sees_frames_as_they_are_written_and_the_rename(results, tmp_path):
    final, partial = tmp_path / "run.nc", tmp_path / "run.partial.nc"
    writer = PartialWriter(results["lattice"], partial, 5)
    with viewer("--follow", partial) as url:
        light = url + "api/meta?light=1"
        assert wait_for(lambda: get(light)["frames"] == 5, "5 frames")
        writer.append(20)
        state = wait_for(lambda: (s := get(light))["frames"] == 25 and s, "25 frames")
        assert state["status"] == "running" and state["generation"] == 0
        body, headers = get(url + "api/frames?start=20&stop=25&vars=x,spring_force")
        values = np.frombuffer(body, "<f4").reshape(5, -1)
        np.testing.assert_array_equal(values[:, :20], writer.source.x.values[20:25].astype("f4"))
        writer.finish(final)
        done = wait_for(lambda: (s := get(url + "api/meta"))["status"] == "complete" and s, "the rename")
        assert done["path"] == str(final) and done["frames"] == 25
        # a new run replaces the partial file: fewer frames, a new generation (the page starts again)
        again = PartialWriter(results["lattice"], partial, 3)
        state = wait_for(lambda: (s := get(light))["frames"] == 3 and s, "the new run")
        assert state["generation"] == 1 and state["status"] == "running"
        again.ds.close()


def test_follow_waits_for_a_partial_file_not_yet_there(results, tmp_path):
    partial = tmp_path / "later.partial.nc"
    with viewer("--follow", partial) as url:
        with pytest.raises(urllib.error.HTTPError) as caught:
            get(url + "api/meta")
        assert caught.value.code == 503  # not yet: the page asks again
        writer = PartialWriter(results["lattice"], partial, 4)
        assert wait_for(lambda: get(url + "api/meta?light=1")["frames"] == 4, "the file")
        writer.ds.close()


# --- in the browser ----------------------------------------------------------------------


@pytest.fixture(scope="module")
def artifacts(request):
    folder = Path(os.environ.get("FYDIK_TEST_ARTIFACTS") or Path(tempfile.gettempdir()) / "fydik-view-artifacts")
    folder.mkdir(parents=True, exist_ok=True)
    yield folder
    reporter = request.config.pluginmanager.get_plugin("terminalreporter")
    if reporter is not None:
        reporter.write_line(f"\nviewer screenshots: {folder}")


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    required = os.environ.get("FYDIK_REQUIRE_BROWSER") == "1"  # set by .ci/run once chromium is installed
    if CHROMIUM is None:
        (pytest.fail if required else pytest.skip)(
            "BROWSER TESTS SKIPPED: no chromium on this machine (apt-get install chromium, as root; .ci/run installs it)"  # noqa: E501
        )
    try:
        import playwright.sync_api as playwright_api
    except ImportError:
        (pytest.fail if required else pytest.skip)("BROWSER TESTS SKIPPED: pip install playwright (in the test extra)")
    with playwright_api.sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            str(tmp_path_factory.mktemp("chromium-profile")),
            executable_path=CHROMIUM,
            headless=True,
            args=ARGS,
            viewport={"width": 1280, "height": 760},
        )
        context.set_default_timeout(HANG)
        yield context
        context.close()


@contextmanager
def page_of(browser, url):
    page = browser.new_page()
    errors = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    page.goto(url)
    page.wait_for_function("window.fydik && window.fydik.ready && window.fydik.drawn > 0")
    try:
        yield page
    finally:
        page.close()
    assert not errors, errors


def canvas_pixels(page, artifacts: Path, name: str) -> np.ndarray:
    from PIL import Image

    path = artifacts / f"{name}.png"
    page.locator("#wrap").screenshot(path=str(path))
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB")).astype(int)


def coloured(pixels: np.ndarray) -> np.ndarray:
    """Pixels clearly red or blue (springs coloured by a signed quantity), not grey or white."""
    r, g, b = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    return (np.abs(r - b) > 40) & (np.maximum(r, b) > g + 20)


@pytest.fixture(scope="module")
def served(results):
    with viewer(results["fracture"]) as url:
        yield url


@pytest.mark.parametrize("renderer", ["2d", "raster", "webgl"])
def test_the_page_draws_springs_coloured_and_the_slider_changes_the_picture(browser, served, artifacts, renderer):
    with page_of(browser, f"{served}?renderer={renderer}") as page:
        if page.evaluate("fydik.renderer.kind") != renderer:
            pytest.skip(f"no {renderer} in this browser (fell back to {page.evaluate('fydik.renderer.kind')})")
        page.select_option("#color", "force")
        page.wait_for_function("fydik.color === 'force' && fydik.drawnFrame === 0")
        page.evaluate(
            "s => { const e = document.getElementById('slider'); e.value = s; e.dispatchEvent(new Event('input')); }",
            60,
        )
        page.wait_for_function("fydik.drawnFrame === 60")
        at_60 = canvas_pixels(page, artifacts, f"lattice-{renderer}-frame60")
        assert coloured(at_60).sum() > 500  # the springs, in red and blue
        # where the springs are: along the bottom spring 0-1 (a fixed support row, force ~0 there: any ink)
        spring = page.evaluate("""() => { const v = fydik, t = v.transform, xy = v.xy, r = devicePixelRatio;
              const [i, j] = [v.meta.springs.points[2 * 20], v.meta.springs.points[2 * 20 + 1]];
              return [(t.ox + t.scale * (xy[2*i] + xy[2*j]) / 2) / r, (t.oy - t.scale * (xy[2*i+1] + xy[2*j+1]) / 2) / r]; }""")  # noqa: E501
        x, y = int(round(spring[0])), int(round(spring[1]))
        assert (at_60[y - 2 : y + 3, x - 2 : x + 3] < 230).any()  # ink where spring 20 is
        page.evaluate(
            "s => { const e = document.getElementById('slider'); e.value = s; e.dispatchEvent(new Event('input')); }",
            150,
        )
        page.wait_for_function("fydik.drawnFrame === 150")
        at_150 = canvas_pixels(page, artifacts, f"lattice-{renderer}-frame150")
        assert (np.abs(at_150 - at_60).sum(axis=2) > 60).sum() > 200  # the picture moved and recoloured


def _spring_on_screen(page, index: int):
    return page.evaluate(
        """k => { const v = fydik, t = v.transform, xy = v.xy, r = devicePixelRatio;
          const [i, j] = [v.meta.springs.points[2 * k], v.meta.springs.points[2 * k + 1]];
          const box = document.getElementById('overlay').getBoundingClientRect();
          return [box.left + (t.ox + t.scale * (0.6 * xy[2*i] + 0.4 * xy[2*j])) / r,
                  box.top + (t.oy - t.scale * (0.6 * xy[2*i+1] + 0.4 * xy[2*j+1])) / r]; }""",
        index,
    )


def test_hover_and_click_on_a_spring_show_its_id_and_history(browser, served, results, artifacts):
    with fydik.open_result(results["fracture"]) as ds:
        force = float(ds["spring_force"].values[60, 31])
    assert force != 0
    with page_of(browser, served) as page:
        page.select_option("#color", "force")
        page.evaluate(
            "() => { const e = document.getElementById('slider'); e.value = 60; e.dispatchEvent(new Event('input')); }"
        )
        page.wait_for_function("fydik.color === 'force' && fydik.drawnFrame === 60 && 'spring_force' in fydik.values")
        x, y = _spring_on_screen(page, 31)  # a diagonal (0-6), broken at t = 1.5 s
        page.mouse.move(x, y)
        page.wait_for_function("!document.getElementById('tip').hidden")
        tip = page.inner_text("#tip").splitlines()
        assert tip[0] == "spring 0-6"  # its id, and the value of the quantity shown, at the frame shown
        shown = dict(line.split(" = ") for line in tip[1:])
        assert float(shown["spring force"].split()[0]) == pytest.approx(force, rel=1e-4)
        assert float(shown["spring damage"]) == 0
        page.mouse.click(x, y)
        page.wait_for_function("document.querySelector('#history-chart .u-wrap') !== null")
        assert page.inner_text("#history-title") == "spring 0-6"
        legend = page.inner_text("#history-chart")
        assert "force" in legend and "damage" in legend
        shown = page.evaluate("fydik.historyShown")
        assert shown == {"kind": "spring", "index": 31, "frames": 201}
        assert page.evaluate("document.querySelectorAll('#energy-chart .u-wrap, #residual-chart .u-wrap').length") == 2
        page.screenshot(path=str(artifacts / "lattice-history.png"))


def test_break_events_are_marked_on_the_time_line_and_broken_springs_dashed_or_hidden(browser, served, artifacts):
    with page_of(browser, served) as page:
        marks = page.evaluate("""() => { const c = document.getElementById('marks'), d = c.getContext('2d')
              .getImageData(0, 0, c.width, 1).data; let n = 0;
              for (let k = 0; k < d.length; k += 4) if (d[k] > 150 && d[k+1] < 80) n++;
              return n; }""")
        assert marks >= len(BROKEN)  # a red tick per break
        page.evaluate(
            "() => { const e = document.getElementById('slider'); e.value = 200; e.dispatchEvent(new Event('input')); }"
        )
        page.wait_for_function("fydik.drawnFrame === 200")
        x, y = _spring_on_screen(page, 31)
        shot = artifacts / "lattice-broken-dashed.png"
        page.screenshot(path=str(shot))
        dashed = canvas_pixels(page, artifacts, "broken-dashed")
        page.select_option("#broken", "hide")
        page.wait_for_function("fydik.broken === 'hide'")
        page.evaluate("() => fydik.drawn")  # drawn synchronously on change
        hidden = canvas_pixels(page, artifacts, "broken-hidden")
        assert (np.abs(dashed - hidden).sum(axis=2) > 60).sum() > 20  # the dashed springs went away


def test_follow_in_the_browser_shows_new_frames_while_the_run_goes_on(browser, results, tmp_path, artifacts):
    final, partial = tmp_path / "live.nc", tmp_path / "live.partial.nc"
    writer = PartialWriter(results["lattice"], partial, 10)
    with viewer("--follow", partial) as url, page_of(browser, url) as page:
        page.wait_for_function("fydik.meta.frames === 10 && fydik.drawnFrame === 9")
        assert "running" in page.inner_text("#status")
        writer.append(40)
        page.wait_for_function("fydik.meta.frames === 50 && fydik.drawnFrame === 49")  # followed to the newest
        page.screenshot(path=str(artifacts / "follow-running.png"))
        writer.finish(final)
        # (the status may say 'complete' of the partial file for a moment: the run marks it, then renames it)
        page.wait_for_function("s => document.getElementById('status').textContent === s", arg=f"{final} · complete")


def test_run_view_shows_the_running_simulation(browser, tmp_path, artifacts):
    scenario = SCENARIOS / "lattice.yaml"
    out = tmp_path / "long.nc"
    # long enough to be still running while looked at; stopped by Ctrl-C once seen
    proc = subprocess.Popen(
        fydik_cmd(
            "run",
            scenario,
            "-o",
            out,
            "--set",
            "solver.end_time=1e5",
            "--set",
            "output.every=200",
            "--view",
            "--no-browser",
            "-q",
        ),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        url = _first_line(proc)
        assert url.startswith("http://127.0.0.1:")
        with page_of(browser, url) as page:
            page.wait_for_function("fydik.meta.frames > 1 && fydik.live")
            first = page.evaluate("fydik.meta.frames")
            page.wait_for_function(f"fydik.meta.frames > {first} && fydik.drawnFrame === fydik.meta.frames - 1")
            assert "running" in page.inner_text("#status")
            page.screenshot(path=str(artifacts / "run-view.png"))
    finally:
        proc.send_signal(signal.SIGINT)
        code = proc.wait(timeout=HANG / 1000)
    err = proc.stderr.read()
    assert code == 130 and "Traceback" not in err, err
    assert "interrupted" in err
    with pytest.raises(OSError):  # the viewer stopped with the run
        urllib.request.urlopen(url, timeout=10)


def test_html_page_draws_offline(browser, results, tmp_path, artifacts):
    target = tmp_path / "offline.html"
    assert run_cli("view", results["fracture"], "--html", target).returncode == 0
    with page_of(browser, target.as_uri()) as page:
        page.evaluate(
            "() => { const e = document.getElementById('slider'); e.value = 120; e.dispatchEvent(new Event('input')); }"
        )
        page.wait_for_function("fydik.drawnFrame === 120")
        assert (
            coloured(canvas_pixels(page, artifacts, "html-frame120")).sum() > 200
            or page.evaluate("fydik.color") == "damage"
        )
        x, y = _spring_on_screen(page, 31)
        page.mouse.click(x, y)
        page.wait_for_function("document.querySelector('#history-chart .u-wrap') !== null")


# --- a collected sweep -----------------------------------------------------------------


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sweep")
    collected_oscillator_sweep(folder, metrics=True)
    return folder / "all.nc"


def test_sweep_case_by_swept_values_and_a_metric_overlay(browser, sweep, artifacts):
    with xr.open_dataset(sweep, decode_times=False) as ds:
        swept = [c for c in ds.coords if "fydik_path" in ds[c].attrs]
        assert "k" in swept
        wanted = int(np.flatnonzero((ds["k"].values == 200) & (ds[swept[1]].values == 1.5))[0])
        expected_force = ds["spring_force"].isel(case=wanted).values
    with viewer(sweep, "--case", "k=50," + f"{swept[1]}=0.5") as url, page_of(browser, url) as page:
        page.wait_for_function("document.querySelectorAll('#case-pickers select').length === 2")
        assert page.evaluate("fydik.case ?? null") is None
        page.select_option("#case-pickers select[data-coordinate='k']", "200")
        page.select_option(f"#case-pickers select[data-coordinate='{swept[1]}']", "1.5")
        page.wait_for_function(f"fydik.case === {wanted} && fydik.ready && fydik.drawn > 0")
        assert page.evaluate("fydik.meta.title").endswith(f"case {wanted} (k=200, {swept[1]}=1.5)")
        page.select_option("#metric", "peak")
        page.select_option("#against", "k")
        page.wait_for_function("document.querySelector('#metric-chart .u-wrap') !== null")
        page.screenshot(path=str(artifacts / "sweep.png"))
        x, y = _spring_on_screen(page, 0)
        page.mouse.click(x, y)
        page.wait_for_function("document.querySelector('#history-chart .u-wrap') !== null")
    assert np.isfinite(expected_force).all()


def test_view_sweep_errors(sweep):
    done = run_cli("view", sweep, "--case", "k=7", "--no-browser")
    assert done.returncode == 2 and "no such case" in done.stderr


def test_ctrl_c_stops_the_viewer_cleanly(results):
    with viewer(results["lattice"], "-q") as url:
        assert get(url + "api/meta")["title"] == "lattice"
    # (the context manager checked: exit code 130, no traceback)


# --- the mode shapes of a fydik modes file ---------------------------------------------


@pytest.fixture(scope="module")
def modes_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("modes") / "modes.nc"
    done = run_cli("modes", SCENARIOS / "cantilever_modes.yaml", "-k", "4", "-o", path)
    assert done.returncode == 0, done.stderr
    return path


def test_a_mode_is_animated_over_one_period_at_the_stated_amplitude(modes_file):
    from fydik_cli.view.modeshapes import AMPLITUDE, FRAMES, ModeSource

    source = ModeSource(modes_file)
    with xr.open_dataset(modes_file) as ds:
        x0, y0 = ds["node_x"].values, ds["node_y"].values
        size = max(np.ptp(x0), np.ptp(y0))
        for mode in (1, 3):
            shape = source.dataset(mode)
            t = shape["time"].values
            assert t.size == FRAMES and t[0] == 0
            period = 2 * np.pi / float(ds["angular_frequency"].sel(mode=mode))
            assert t[-1] + t[1] == pytest.approx(period, rel=1e-12)  # one cycle, the closing frame left out
            ux, uy = shape["x"].values - x0, shape["y"].values - y0
            moved = np.hypot(ux, uy).max(axis=1)
            assert moved[0] == 0 and moved.max() == pytest.approx(AMPLITUDE * size, rel=1e-12)
            # the frames are the mode's shape: proportional to mode_x, mode_y, by sin(2 pi t / T)
            quarter = FRAMES // 4
            phi = np.concatenate([ds["mode_x"].sel(mode=mode).values, ds["mode_y"].sel(mode=mode).values])
            u = np.concatenate([ux[quarter], uy[quarter]])
            assert np.allclose(u / np.abs(u).max(), phi / np.abs(phi).max(), atol=1e-12)
            # the colour is the elongation to first order: (length at a small amplitude - rest) / amplitude
            springs = ds["spring_points"].values
            i, j = springs[:, 0], springs[:, 1]
            eps = 1e-7
            dx, dy = x0[j] - x0[i], y0[j] - y0[i]
            dux, duy = ux[quarter][j] - ux[quarter][i], uy[quarter][j] - uy[quarter][i]
            length = [np.hypot(dx + s * dux, dy + s * duy) for s in (0.0, eps)]
            measured = (length[1] - length[0]) / eps
            assert np.allclose(shape["spring_elongation"].values[quarter], measured, atol=1e-6 * AMPLITUDE * size)


def test_view_serves_the_modes_as_cases(modes_file):
    with xr.open_dataset(modes_file) as ds:
        hertz = ds["frequency"].values
    with viewer(modes_file, "--case", "2", "-q") as url:
        meta = get(url + "api/meta?case=2")
        assert meta["title"] == f"natural mode 2: {hertz[1]:.6g} Hz"
        assert meta["default_color"] == "elongation" and meta["frames"] == 48
        assert meta["supports"] == {"fixed": [0, 1]}  # the clamp: the beam's first two points held
        summary = get(url + "api/sweep?case=2")
        assert summary["cases"] == [1, 2, 3, 4] and summary["swept"]["mode"]["values"] == [1, 2, 3, 4]
        assert summary["numbers"]["frequency"]["values"] == pytest.approx(hertz.tolist())
    done = run_cli("view", modes_file, "--case", "9", "--no-browser")
    assert done.returncode == 2 and "modes 1 to 4" in done.stderr and "Traceback" not in done.stderr


def test_the_page_animates_a_mode_and_its_picker_chooses_another(browser, modes_file, artifacts):
    with viewer(modes_file) as url, page_of(browser, url) as page:
        page.wait_for_function("document.querySelectorAll('#case-pickers select').length === 1")
        assert page.evaluate("fydik.meta.title").startswith("natural mode 1:")
        slide = "s => { const e = document.getElementById('slider'); e.value = s; e.dispatchEvent(new Event('input')) }"
        page.evaluate(slide, 12)
        page.wait_for_function("fydik.drawnFrame === 12")
        first = canvas_pixels(page, artifacts, "mode1-quarter")
        page.evaluate(slide, 36)
        page.wait_for_function("fydik.drawnFrame === 36")
        opposite = canvas_pixels(page, artifacts, "mode1-three-quarters")
        assert (np.abs(first - opposite).sum(axis=2) > 60).sum() > 200  # the shape swings to the other side
        page.select_option("#case-pickers select[data-coordinate='mode']", "3")
        page.wait_for_function("fydik.case === 3 && fydik.ready && fydik.drawn > 0")
        assert page.evaluate("fydik.meta.title").startswith("natural mode 3:")
        page.evaluate(slide, 12)
        page.wait_for_function("fydik.drawnFrame === 12")
        third = canvas_pixels(page, artifacts, "mode3-quarter")
        assert (np.abs(first - third).sum(axis=2) > 60).sum() > 200  # another shape
