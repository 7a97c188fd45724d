"""Pictures: `fydik plot` and `fydik animate` on real runs and on a synthetic fracture file.

The examples are run once (module fixtures, shortened with overrides); the fracture
variables (spring_damage, rotational_damage, plastic elongation, material_dissipation and
the event list) are added to a copy of the lattice result with xarray, so the pictures
are checked against the variables' documented layout without running a fracture model.
Images are decoded and checked to be non-trivial: their size, more than a few distinct
colours, not one flat colour.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

import fydik_cli as fydik
from fydik_cli.cli import app

pytest.importorskip("matplotlib")
from conftest import collected_oscillator_sweep  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from PIL import Image  # noqa: E402

from fydik_cli.animate import animation_frames  # noqa: E402
from fydik_cli.plot import PlotError, default_color, energy_balance, history, one_case, supports  # noqa: E402

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"
runner = CliRunner()
BROKEN_SPRINGS = [12, 13, 31, 44]  # top row 15-16, 16-17; diagonals 0-6 and 2-6


def _run(name: str, path: Path, overrides=()) -> Path:
    return fydik.run(fydik.load_file(SCENARIOS / f"{name}.yaml", list(overrides)), path).path


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("pictures")
    out = {
        "oscillator": _run("oscillator", folder / "oscillator.nc"),
        "lattice": _run("lattice", folder / "lattice.nc", ["solver.end_time=4"]),  # 201 frames
        "short": _run("oscillator", folder / "short.nc", ["solver.end_time=0.05"]),  # 6 frames
        "positions": _run(
            "oscillator", folder / "positions.nc", ["solver.end_time=0.1", "output.variables=[position]"]
        ),
    }
    out["fracture"] = _with_fracture(out["lattice"], folder / "fracture.nc")
    out["folder"] = folder
    return out


def _with_fracture(source: Path, target: Path) -> Path:
    """The lattice result plus fracture variables: four springs break (damage ramps 0 -> 1)
    at t = 1, 1.5, 2, 2.5 s, one is half damaged, one rotational spring breaks at 2 s."""
    ds = xr.load_dataset(source, decode_times=False)
    t = ds.time.values
    nt, ns, nr = ds.sizes["time"], ds.sizes["spring"], ds.sizes["rotational_spring"]
    damage = np.zeros((nt, ns))
    event_times = []
    for k, spring in enumerate(BROKEN_SPRINGS):
        broken_at = 1.0 + 0.5 * k
        damage[:, spring] = np.clip((t - broken_at + 0.5) / 0.5, 0.0, 1.0)
        event_times.append(broken_at)
    damage[:, 5] = np.clip(t / 8, 0.0, 0.5)
    rotational = np.zeros((nt, nr))
    rotational[:, 9] = np.clip(t - 1.0, 0.0, 1.0)
    ds["spring_damage"] = (("time", "spring"), damage, {"units": "1"})
    ds["rotational_damage"] = (("time", "rotational_spring"), rotational, {"units": "1"})
    ds["spring_plastic_elongation"] = (("time", "spring"), 1e-3 * damage, {"units": "m"})
    ds["rotational_plastic_rotation"] = (("time", "rotational_spring"), 1e-3 * rotational, {"units": "rad"})
    ds["material_dissipation"] = (("time",), np.zeros(nt), {"units": "J"})
    ds["event_time"] = (("event",), np.array(event_times + [2.0, 0.5]), {"units": "s"})
    ds["event_kind"] = (
        ("event",),
        np.array([2] * len(BROKEN_SPRINGS) + [2, 1], "i1"),
        {"flag_values": np.array([1, 2, 3], "i1"), "flag_meanings": "yield break unload"},
    )
    ds["event_element_type"] = (("event",), np.array([0] * len(BROKEN_SPRINGS) + [1, 0], "i1"))
    ds["event_element"] = (("event",), np.array(BROKEN_SPRINGS + [9, 5], "i4"))
    ds.to_netcdf(target)
    return target


def invoke(*args):
    result = runner.invoke(app, [str(a) for a in args])
    assert "Traceback" not in result.output
    return result


def distinct_colours(pixels: np.ndarray) -> int:
    packed = pixels.reshape(-1, 3).astype(np.int32) @ np.array([1 << 16, 1 << 8, 1], dtype=np.int32)
    return len(np.unique(packed))


def image(path: Path) -> np.ndarray:
    """RGB pixels of a PNG, checked to be a real picture: size, many colours, not flat."""
    assert path.is_file() and path.stat().st_size > 5_000
    with Image.open(path) as im:
        pixels = np.asarray(im.convert("RGB"))
    assert pixels.shape[0] > 200 and pixels.shape[1] > 300
    assert distinct_colours(pixels) > 30
    assert pixels.std() > 10
    return pixels


# --- help and start-up ---------------------------------------------------------------


@pytest.mark.parametrize("command", ["plot", "animate"])
def test_help(command):
    result = invoke(command, "--help")
    assert result.exit_code == 0 and "Usage" in result.output
    for option in ("--color", "--broken", "--scale"):
        assert option in result.output


def test_help_does_not_import_matplotlib():
    """`fydik --help` stays fast: the pictures' imports (matplotlib, PIL, xarray) happen
    only when a picture is drawn, not for the top-level or the commands' help."""
    code = (
        "import sys, json\n"
        "from typer.testing import CliRunner\n"
        "from fydik_cli.cli import app\n"
        "for args in (['--help'], ['plot', '--help'], ['animate', '--help']):\n"
        "    assert CliRunner().invoke(app, args).exit_code == 0\n"
        "heavy = ('matplotlib', 'PIL', 'xarray', 'netCDF4', 'fydik_cli.plot', 'fydik_cli.animate')\n"
        "print(json.dumps(sorted(m for m in sys.modules if m.split('.')[0] in heavy or m in heavy)))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert json.loads(done.stdout) == []


# --- fydik plot ----------------------------------------------------------------------


def test_plot_default_is_first_and_last_frame_coloured_by_force(files, tmp_path):
    out = tmp_path / "lattice.png"
    result = invoke("plot", files["lattice"], "-o", out)
    assert result.exit_code == 0, result.output
    assert f"wrote {out}" in result.output
    pixels = image(out)
    assert pixels.shape[1] > pixels.shape[0]  # two panels side by side
    with fydik.open_result(files["lattice"]) as ds:
        assert default_color(ds) == "force"


def test_plot_default_output_is_beside_the_result(files):
    result = invoke("plot", files["short"])
    assert result.exit_code == 0, result.output
    image(files["short"].with_suffix(".png"))


@pytest.mark.parametrize("color", ["force", "elongation", "moment", "none"])
def test_plot_every_colouring(files, tmp_path, color):
    out = tmp_path / f"{color}.png"
    result = invoke("plot", files["lattice"], "-o", out, "--color", color, "--time", 1, "--scale", 20)
    assert result.exit_code == 0, result.output
    image(out)


def test_colourings_differ(files, tmp_path):
    pictures = {}
    for color in ("force", "none"):
        out = tmp_path / f"{color}.png"
        assert invoke("plot", files["lattice"], "-o", out, "-c", color, "-t", 1, "--dpi", 80).exit_code == 0
        pictures[color] = image(out)
    assert pictures["force"].shape != pictures["none"].shape or np.any(pictures["force"] != pictures["none"])


def test_plot_times_histories_and_energy_in_one_png(files, tmp_path):
    plain, full = tmp_path / "plain.png", tmp_path / "full.png"
    assert invoke("plot", files["oscillator"], "-o", plain).exit_code == 0
    result = invoke(
        "plot",
        files["oscillator"],
        "-o",
        full,
        "-t",
        0,
        "-t",
        0.25,
        "-t",
        0.5,
        "--history",
        "point:mass:x",
        "--history",
        "point:mass:displacement",
        "--history",
        "spring:spring:force",
        "--energy",
    )
    assert result.exit_code == 0, result.output
    assert image(full).shape[0] > image(plain).shape[0] * 1.5  # the history panels below


def test_plot_histories_only(files, tmp_path):
    out = tmp_path / "histories.png"
    result = invoke(
        "plot",
        files["lattice"],
        "-o",
        out,
        "--no-structure",
        "-H",
        "rotational:r3:moment",
        "-H",
        "rotational:r4:rotation",
        "-H",
        "point:19:vy",
    )
    assert result.exit_code == 0, result.output
    image(out)


def test_history_values(files):
    with fydik.open_result(files["oscillator"]) as ds:
        displacement, label = history(ds, "point:mass:displacement")
        x = ds.x.values[:, 1]
        np.testing.assert_allclose(displacement, np.abs(x - x[0]))
        assert label == "displacement (m)"
        force, label = history(ds, "spring:spring:force")
        np.testing.assert_array_equal(force, ds.spring_force.values[:, 0])
        assert label == "force (N)"
        curves, residual = energy_balance(ds)
        required = {"kinetic", "elastic", "damping dissipation", "work of loads", "work of supports"}
        assert required <= set(curves) <= required | {"material dissipation"}  # when the file has it
        assert residual[0] == 0 and np.abs(residual).max() < 1e-9  # undamped RK4: the balance closes


def test_supports_come_from_the_stored_scenario(files):
    with fydik.open_result(files["lattice"]) as ds:
        marked = supports(ds)
        assert list(marked) == ["fixed"] and list(marked["fixed"]) == [0, 1, 2, 3, 4]  # the bottom row
    with fydik.open_result(files["oscillator"]) as ds:
        marked = supports(ds)
        assert list(marked) == ["fixed"] and list(marked["fixed"]) == [0]


@pytest.mark.parametrize(
    "args, names",
    [
        (["--color", "damage"], ["spring_damage", "spring_force"]),  # names what is in the file
        (["--history", "spring:0-1:damage"], ["spring_damage"]),
        (["--history", "rotational:r0:plastic_rotation"], ["rotational_plastic_rotation"]),
        (["--events"], ["event_time"]),
        (["--history", "point:99:x"], ["'99'", "points: 0, 1, 2"]),
        (["--history", "point:19:speed"], ["speed", "displacement"]),
        (["--history", "node:19:x"], ["node"]),
        (["--history", "19:x"], ["KIND:ID:QUANTITY"]),
        (["--time", "99"], ["--time 99", "0 to 4"]),
        (["--scale", "0"], ["--scale"]),
    ],
)
def test_plot_errors_exit_2_naming_what_is_missing(files, tmp_path, args, names):
    result = invoke("plot", files["lattice"], "-o", tmp_path / "x.png", *args)
    assert result.exit_code == 2, result.output
    assert result.output.startswith("error: ")
    for name in names:
        assert name in result.output
    assert not (tmp_path / "x.png").exists()


def test_plot_errors_for_variables_left_out_of_the_file(files, tmp_path):
    """output.variables = [position]: no forces and no energies in the file."""
    for args, missing in (
        (["--color", "force"], "spring_force"),
        (["--energy"], "kinetic_energy"),
        (["-H", "point:mass:vx"], "'vx'"),
        (["-H", "spring:spring:elongation"], "spring_elongation"),
    ):
        result = invoke("plot", files["positions"], "-o", tmp_path / "x.png", *args)
        assert result.exit_code == 2, result.output
        assert missing in result.output and "x, y" in result.output
    # and without asking for them, it draws
    result = invoke("plot", files["positions"], "-o", tmp_path / "ok.png")
    assert result.exit_code == 0, result.output
    with fydik.open_result(files["positions"]) as ds:
        assert default_color(ds) == "none"


def test_plot_error_for_elements_the_structure_does_not_have(files, tmp_path):
    for args in (["--color", "moment"], ["-H", "rotational:j0:moment"]):
        result = invoke("plot", files["oscillator"], "-o", tmp_path / "x.png", *args)
        assert result.exit_code == 2, result.output
        assert "no rotational springs" in result.output


def test_plot_unreadable_files(tmp_path):
    result = invoke("plot", tmp_path / "missing.nc")
    assert result.exit_code == 2 and "no such file" in result.output
    bad = tmp_path / "bad.nc"
    bad.write_text("not netcdf")
    result = invoke("plot", bad)
    assert result.exit_code == 2 and "not a readable netCDF file" in result.output


# --- fracture variables --------------------------------------------------------------


def test_fracture_defaults_to_damage_and_marks_broken_springs(files, tmp_path):
    with fydik.open_result(files["fracture"]) as ds:
        assert default_color(ds) == "damage"
        curves, _ = energy_balance(ds)
        assert "material dissipation" in curves
    out = tmp_path / "fracture.png"
    result = invoke(
        "plot",
        files["fracture"],
        "-o",
        out,
        "--events",
        "-t",
        0,
        "-t",
        2,
        "-t",
        4,
        "-H",
        "spring:15-16:damage",
        "-H",
        "spring:15-16:plastic_elongation",
        "-H",
        "rotational:r9:damage",
        "--energy",
    )
    assert result.exit_code == 0, result.output
    image(out)


def test_broken_springs_hidden_and_marked_differ(files, tmp_path):
    pictures = {}
    for how in ("hide", "mark"):
        out = tmp_path / f"{how}.png"
        result = invoke("plot", files["fracture"], "-o", out, "-t", 4, "--broken", how, "--dpi", 100)
        assert result.exit_code == 0, result.output
        pictures[how] = image(out)
    hidden, marked = pictures["hide"], pictures["mark"]
    assert hidden.shape == marked.shape  # same layout, only the broken springs differ
    changed = np.any(hidden != marked, axis=2)
    assert 50 < changed.sum() < 0.05 * changed.size
    # before any spring breaks, both are the same picture
    for how in ("hide", "mark"):
        assert (
            invoke(
                "plot", files["fracture"], "-o", tmp_path / f"{how}0.png", "-t", 0, "--broken", how, "--dpi", 100
            ).exit_code
            == 0
        )
    early = [image(tmp_path / f"{how}0.png") for how in ("hide", "mark")]
    # (the legend names 'broken' only when marking: compare the panels, above the legend)
    height = min(e.shape[0] for e in early) - 60
    assert np.array_equal(early[0][:height], early[1][:height])


def test_fracture_with_force_colouring_still_marks_broken(files, tmp_path):
    out = tmp_path / "force.png"
    assert invoke("plot", files["fracture"], "-o", out, "-c", "force", "-t", 4).exit_code == 0
    image(out)


# --- fydik animate -------------------------------------------------------------------


def gif_frames(path: Path) -> tuple[int, tuple[int, int], np.ndarray]:
    with Image.open(path) as im:
        count, size = im.n_frames, im.size
        im.seek(count // 2)
        middle = np.asarray(im.convert("RGB"))
    return count, size, middle


def test_animate_gif_subsamples_to_the_frame_limit(files, tmp_path):
    out = tmp_path / "lattice.gif"
    result = invoke("animate", files["lattice"], "-o", out, "--frames", 7, "--fps", 10, "--scale", 20)
    assert result.exit_code == 0, result.output
    assert "frames" in result.output and f"wrote {out}: 7 frames" in result.output
    count, size, middle = gif_frames(out)
    assert count == 7
    assert size[0] > 300 and size[1] > 200
    assert distinct_colours(middle) > 10 and middle.std() > 10


def test_animate_all_frames_when_fewer_than_the_limit(files, tmp_path):
    out = tmp_path / "short.gif"
    result = invoke("animate", files["short"], "-o", out, "--frames", 50, "-q")
    assert result.exit_code == 0, result.output
    with fydik.open_result(files["short"]) as ds:
        assert gif_frames(out)[0] == ds.sizes["time"] == 6


def test_animate_fracture(files, tmp_path):
    out = tmp_path / "fracture.gif"
    result = invoke("animate", files["fracture"], "-o", out, "-n", 5, "--broken", "hide", "--events", "-q")
    assert result.exit_code == 0, result.output
    assert gif_frames(out)[0] == 5


def test_animate_mp4_needs_ffmpeg(files, tmp_path, monkeypatch):
    from matplotlib import animation

    monkeypatch.setattr(animation.writers, "is_available", lambda name: False)
    result = invoke("animate", files["short"], "-o", tmp_path / "movie.mp4")
    assert result.exit_code == 1 and "ffmpeg" in result.output
    assert not (tmp_path / "movie.mp4").exists()


def test_animate_mp4_with_ffmpeg(files, tmp_path):
    from matplotlib import animation

    if not animation.writers.is_available("ffmpeg"):
        pytest.skip("ffmpeg is not installed")
    out = tmp_path / "movie.mp4"
    result = invoke("animate", files["short"], "-o", out, "-q")
    assert result.exit_code == 0, result.output
    assert out.stat().st_size > 1000


@pytest.mark.parametrize(
    "args, names",
    [
        (["-o", "movie.avi"], [".gif or .mp4"]),
        (["--color", "damage"], ["spring_damage"]),
        (["--events"], ["event_time"]),
    ],
)
def test_animate_errors_exit_2(files, tmp_path, args, names):
    result = invoke("animate", files["lattice"], *[tmp_path / a if a.endswith(".avi") else a for a in args])
    assert result.exit_code == 2, result.output
    for name in names:
        assert name in result.output
    assert "frames ━" not in result.output  # failed before the progress bar started


def test_animation_frames():
    chosen = animation_frames(101, 7)
    assert list(chosen) == [0, 17, 33, 50, 67, 83, 100]
    for count in range(1, 60):
        for limit in range(1, 70):
            chosen = animation_frames(count, limit)
            assert len(chosen) == min(count, limit) and len(set(chosen)) == len(chosen)
            assert chosen[-1] == count - 1 and (limit == 1 or chosen[0] == 0)
            assert np.all(np.diff(chosen) > 0)
    with pytest.raises(PlotError):
        animation_frames(10, 0)


# --- the Python API ------------------------------------------------------------------


def test_python_api_returns_figures(files, tmp_path):
    with fydik.open_result(files["fracture"]) as ds:
        figures = [
            fydik.plot_structure(ds, [0.0, 2.0, 4.0], broken="hide"),
            fydik.plot_histories(ds, ["point:19:y"], energy=True),
            fydik.plot_result(ds, histories=["spring:15-16:damage"], events=True),
        ]
        for k, figure in enumerate(figures):
            assert isinstance(figure, Figure)
            figure.savefig(tmp_path / f"{k}.png")
            image(tmp_path / f"{k}.png")
        with pytest.raises(PlotError, match="nothing to draw"):
            fydik.plot_result(ds, structure=False)
        path = fydik.write_animation(ds, tmp_path / "api.gif", frames=3)
        assert gif_frames(path)[0] == 3


def test_decoded_cf_times_are_accepted(files, tmp_path):
    """A dataset opened with xarray's default CF decoding (datetimes since 1970) plots at the same times."""
    with xr.open_dataset(files["lattice"]) as ds:
        figure = fydik.plot_structure(ds, [2.0])
        assert figure.axes[0].get_title() == "t = 2 s"


# --- a collected sweep -----------------------------------------------------------------


@pytest.fixture(scope="module")
def collected(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sweep")
    return folder, collected_oscillator_sweep(folder, summaries=True)


def _fydik(*args) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "fydik_cli", *map(str, args)], capture_output=True, text=True)


@pytest.mark.parametrize("command", ["plot", "animate"])
def test_a_collected_sweep_needs_a_case_and_says_how_to_choose(collected, command):
    folder, _ = collected
    result = _fydik(command, folder / "all.nc", "-o", folder / f"none.{'png' if command == 'plot' else 'gif'}")
    assert result.returncode == 2 and "Traceback" not in result.stderr, result.stderr
    assert (
        f"{folder / 'all.nc'} is a collected sweep of 6 cases: choose one with --case: its index in the sweep "
        "(0, 1, 2, 3, 4, 5), its case_id, or its swept values (k, points_mass_velocity_0), e.g. --case 0 or "
        "--case k=50,points_mass_velocity_0=0.5" in result.stderr
    )
    assert not list(folder.glob("none.*"))


def test_plot_and_animate_one_case_of_a_sweep(collected, tmp_path):
    folder, plan = collected
    case = plan.cases[3]
    with fydik.open_result(folder / "all.nc") as ds, fydik.open_result(folder / "out" / f"{case.id}.nc") as own:
        before = dict(ds.attrs)
        for spec in (
            "3",
            case.id,
            "k=100,points_mass_velocity_0=1.5",
            "parameters.k=1e2,points_mass_velocity_0=1.5",
            " points[mass].velocity[0] = 1.5 , k = 100 ",
        ):
            chosen = one_case(ds, spec)
            assert int(chosen.case) == 3 and str(chosen.case_id.values) == case.id, spec
            np.testing.assert_array_equal(chosen.x.values, own.x.values)
        assert one_case(ds, "3").attrs["title"] == f"{before['title']}, case 3 (k=100, points_mass_velocity_0=1.5)"
        assert ds.attrs == before  # the sweep's own attributes left as they were (the viewer picks case after case)
    out = tmp_path / "three.png"
    result = _fydik(
        "plot", folder / "all.nc", "--case", "k=100,points_mass_velocity_0=1.5", "-o", out, "-H", "point:mass:x"
    )
    assert result.returncode == 0, result.stderr
    image(out)
    movie = tmp_path / "three.gif"
    result = _fydik("animate", folder / "all.nc", "--case", "3", "-o", movie, "-n", "4", "-q")
    assert result.returncode == 0, result.stderr
    with Image.open(movie) as gif:
        assert gif.n_frames == 4


@pytest.mark.parametrize(
    "spec, message",
    [
        (
            "k=100",
            r"--case k=100 matches 2 cases \(2, 3\): give more swept values, e.g. --case "
            r"k=100,points_mass_velocity_0=0.5",
        ),
        ("7", r"--case 7: no such case in .*all.nc; choose one with --case"),
        ("k=75", r"--case k=75: no such case"),
        ("m=1", r"--case m=1: 'm' is not a swept value of the sweep \(swept: k, points_mass_velocity_0\)"),
    ],
)
def test_a_case_that_is_not_one_case_of_the_sweep_is_an_error(collected, spec, message):
    folder, _ = collected
    result = _fydik("plot", folder / "all.nc", "--case", spec, "-o", folder / "bad.png")
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert __import__("re").search(message, result.stderr), result.stderr


def test_case_of_a_plain_result_or_a_summaries_file_is_an_error(collected, files):
    folder, _ = collected
    plain = _fydik("plot", files["short"], "--case", "1")
    assert plain.returncode == 2 and "is one run, not a collected sweep" in plain.stderr
    summaries = _fydik("plot", folder / "summaries.nc", "--case", "1", "-o", folder / "s.png")
    assert summaries.returncode == 2 and "holds the summaries of 6 cases only (no time histories)" in summaries.stderr
