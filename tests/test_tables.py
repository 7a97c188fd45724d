"""Points, springs and rotational springs from table files (CSV, .npz, netCDF).

The same lattice written as YAML lists and as tables must compile to the same arrays and
run to the same result, bit for bit; every bad table gives one line naming the table item,
the file, the row and the column; table points are points like any other (loads, YAML
springs, supports refer to them by id).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

import fydik_cli as fydik
from fydik_cli.cli import app
from fydik_cli.compile import compile_scene
from fydik_cli.errors import ScenarioError
from fydik_cli.scenario import load_text
from fydik_cli.scenario.loader import load_parsed
from fydik_cli.scenario.yamlsource import parse

NX, NY = 6, 5
HEAD = """name: lattice
functions:
  axis: {type: linear, k: 100.0}
  diagonal: {type: polynomial, coefficients: [0, 50.0, 0, 400.0]}
  bending: {type: linear, k: 10.0}
damping: {c: 0.05}
gravity: [0, -0.5]
solver: {method: rk4, step: 1.0e-3, end_time: 0.05}
output: {every: 10}
"""


def lattice(nx: int = NX, ny: int = NY) -> dict[str, dict[str, list]]:
    """Columns of a small lattice with a bit of everything: fixed and rolling points, initial
    velocities, given and default rest lengths, ids, laws by name, rest angles, correct_angle."""
    pid = [[iy * nx + ix for ix in range(nx)] for iy in range(ny)]
    points = {"id": [], "x": [], "y": [], "mass": [], "vx": [], "vy": [], "fixed": []}
    for iy in range(ny):
        for ix in range(nx):
            points["id"].append(pid[iy][ix])
            points["x"].append(ix * 1.0 + 0.01 * iy * iy)
            points["y"].append(iy * 1.0)
            points["mass"].append(1.0 + 0.1 * ix)
            points["vx"].append(0.02 * ix if iy == ny - 1 else 0.0)
            points["vy"].append(0.1 if iy == ny - 1 else 0.0)
            points["fixed"].append("x y" if iy == 0 else ("x" if ix == 0 else ""))
    springs = {"id": [], "point1": [], "point2": [], "rest_length": [], "function": []}
    for kind, (dx0, dy0, dx1, dy1), law in (
        ("h", (0, 0, 1, 0), "axis"),
        ("v", (0, 0, 0, 1), "axis"),
        ("d", (0, 0, 1, 1), "diagonal"),
        ("e", (1, 0, 0, 1), "diagonal"),
    ):
        for iy in range(ny - (dy0 or dy1)):
            for ix in range(nx - max(dx0, dx1)):
                springs["id"].append(f"{kind}{pid[iy][ix]}")
                springs["point1"].append(pid[iy + dy0][ix + dx0])
                springs["point2"].append(pid[iy + dy1][ix + dx1])
                springs["rest_length"].append(1.001 if (ix + iy) % 3 == 0 and kind in "hv" else None)
                springs["function"].append(law)
    rotational = {"spring1": [], "spring2": [], "rest_angle": [], "correct_angle": []}
    for iy in range(ny):
        for ix in range(nx - 2):
            rotational["spring1"].append(f"h{pid[iy][ix]}")
            rotational["spring2"].append(f"h{pid[iy][ix + 1]}")
            rotational["rest_angle"].append(0.01 if ix == 1 else (2 * np.pi if ix == 2 else None))
            rotational["correct_angle"].append(ix == 2)
    for iy in range(ny - 2):
        for ix in range(nx):
            rotational["spring1"].append(f"v{pid[iy][ix]}")
            rotational["spring2"].append(f"v{pid[iy + 1][ix]}")
            rotational["rest_angle"].append(None)
            rotational["correct_angle"].append(False)
    return {"points": points, "springs": springs, "rotational": rotational}


def as_yaml_lists(columns) -> str:
    data = yaml.safe_load(HEAD)
    p = columns["points"]
    data["points"] = [
        {
            "id": p["id"][n],
            "x": p["x"][n],
            "y": p["y"][n],
            "mass": p["mass"][n],
            "velocity": [p["vx"][n], p["vy"][n]],
            "fixed": p["fixed"][n].split(),
        }
        for n in range(len(p["id"]))
    ]
    s = columns["springs"]
    data["springs"] = [
        {
            "id": s["id"][n],
            "points": [s["point1"][n], s["point2"][n]],
            "function": s["function"][n],
            **({"rest_length": s["rest_length"][n]} if s["rest_length"][n] is not None else {}),
        }
        for n in range(len(s["id"]))
    ]
    r = columns["rotational"]
    data["rotational_springs"] = [
        {
            "springs": [r["spring1"][n], r["spring2"][n]],
            "function": "bending",
            "correct_angle": r["correct_angle"][n],
            **({"rest_angle": r["rest_angle"][n]} if r["rest_angle"][n] is not None else {}),
        }
        for n in range(len(r["spring1"]))
    ]
    return yaml.safe_dump(data, sort_keys=False)


def write_csv(path: Path, columns: dict[str, list]) -> None:
    def text(value):
        if value is None:
            return ""
        if isinstance(value, bool):
            return "true" if value else "false"
        return repr(value) if isinstance(value, float) else str(value)

    rows = [",".join(columns)] + [",".join(text(v) for v in row) for row in zip(*columns.values())]
    path.write_text("\n".join(rows) + "\n")


def _array(values: list, name: str):
    if name in ("rest_length", "rest_angle"):
        return np.array([np.nan if v is None else v for v in values])
    return np.array(values)


def write_npz(path: Path, columns: dict[str, list]) -> None:
    np.savez(path, **{name: _array(values, name) for name, values in columns.items()})


def write_netcdf(path: Path, columns: dict[str, list]) -> None:
    import netCDF4

    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("row", len(next(iter(columns.values()))))
        for name, values in columns.items():
            values = _array(values, name)
            if values.dtype.kind == "U":
                var = ds.createVariable(name, str, ("row",))
                var[:] = values.astype(object)
            elif values.dtype == bool:
                ds.createVariable(name, "i1", ("row",))[:] = values.astype(np.int8)
            elif name in ("rest_length", "rest_angle"):  # missing values: the default
                var = ds.createVariable(name, "f8", ("row",), fill_value=-1.0e30)
                var[:] = np.ma.masked_invalid(values)
            else:
                ds.createVariable(name, values.dtype, ("row",))[:] = values


WRITERS = {"csv": write_csv, "npz": write_npz, "nc": write_netcdf}
TABLES_YAML = """points:
  - {{table: points.{ext}}}
springs:
  - {{table: springs.{ext}}}
rotational_springs:
  - {{table: bending.{ext}, function: bending}}
"""


def write_tables(folder: Path, ext: str, columns=None) -> Path:
    columns = columns or lattice()
    writer = WRITERS[ext]
    for name, table in (
        ("points", columns["points"]),
        ("springs", columns["springs"]),
        ("bending", columns["rotational"]),
    ):
        writer(folder / f"{name}.{ext}", table)
    path = folder / "lattice.yaml"
    path.write_text(HEAD + TABLES_YAML.format(ext=ext))
    return path


def same_compiled(a, b) -> None:
    for name in a.scene._fields:
        x, y = np.asarray(getattr(a.scene, name)), np.asarray(getattr(b.scene, name))
        assert x.dtype == y.dtype and x.shape == y.shape and np.array_equal(x, y), name
    assert np.array_equal(a.initial_state, b.initial_state)
    assert np.array_equal(a.initial_angles, b.initial_angles)
    assert list(a.point_ids) == list(b.point_ids)
    assert list(a.spring_ids) == list(b.spring_ids)
    assert list(a.rotational_ids) == list(b.rotational_ids)
    assert a.features == b.features


@pytest.fixture(scope="module")
def from_yaml():
    return compile_scene(load_text(as_yaml_lists(lattice())))


@pytest.mark.parametrize("ext", ["csv", "npz", "nc"])
def test_tables_compile_to_the_arrays_of_yaml_lists(ext, tmp_path, from_yaml):
    compiled = compile_scene(fydik.load_file(write_tables(tmp_path, ext)))
    same_compiled(from_yaml, compiled)
    assert compiled.features["nonlinear_laws"] and compiled.features["supports"]


def test_tables_run_like_yaml_lists(tmp_path):
    a = fydik.simulate(load_text(as_yaml_lists(lattice())))
    b = fydik.simulate(fydik.load_file(write_tables(tmp_path, "csv")))
    for name in ("x", "y", "vx", "vy", "spring_force", "moment", "kinetic_energy", "elastic_energy"):
        assert np.array_equal(a[name].values, b[name].values), name
    assert list(a.point_id.values) == list(b.point_id.values)
    assert np.abs(b.y.values[-1] - b.y.values[0]).max() > 1e-4  # it moved


def test_rotational_springs_by_points_and_default_ids(tmp_path):
    """By three points instead of two springs, with default ids: the same joints."""
    columns = lattice()
    s, r = columns["springs"], columns["rotational"]
    ends = {sid: (a, b) for sid, a, b in zip(s["id"], s["point1"], s["point2"])}
    columns["rotational"] = {
        "point_i": [ends[a][0] for a in r["spring1"]],
        "point_j": [ends[a][1] for a in r["spring1"]],
        "point_k": [ends[b][1] for b in r["spring2"]],
        "rest_angle": r["rest_angle"],
        "correct_angle": r["correct_angle"],
    }
    del s["id"]
    by_points = compile_scene(fydik.load_file(write_tables(tmp_path, "csv", columns)))
    by_springs = compile_scene(load_text(as_yaml_lists(lattice())))
    for name in ("rot_i", "rot_j", "rot_k", "rot_spring1", "rot_spring2", "rot_rest", "spring_i", "spring_j"):
        assert np.array_equal(getattr(by_points.scene, name), getattr(by_springs.scene, name)), name
    assert by_points.spring_ids[:2] == ["0-1", "1-2"]
    assert by_points.rotational_ids[:2] == ["r0", "r1"] and len(by_points.rotational_ids) == len(r["spring1"])


def test_mixed_yaml_and_table_points_loads_and_springs(tmp_path):
    write_csv(
        tmp_path / "pts.csv",
        {
            "id": ["a", "b", "c"],
            "x": [1.0, 2.0, 3.0],
            "y": [0.0, 0.0, 0.0],
            "mass": [1.0, 2.0, 3.0],
            "fixed_y": ["true", "false", "0"],
        },
    )
    write_csv(tmp_path / "spr.csv", {"point1": ["wall", "a", "b"], "point2": ["a", "b", "c"]})
    text = """name: mixed
functions: {k: {type: linear, k: 10.0}}
points:
  - {id: wall, x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {table: pts.csv, damping: {c: 0.5}}
  - {id: tip, x: 4, y: 0, mass: 1, velocity: [0, 0.1]}
springs:
  - {table: spr.csv, function: k}
  - {points: [c, tip], function: k, id: last}
rotational_springs:
  - {points: [a, b, c], function: {type: linear, k: 1.0}}
loads:
  - {point: b, force: [0, -1]}
  - {point: c, force: [1, 0], time: {type: ramp, duration: 0.1}}
solver: {method: rk4, step: 1.0e-3, end_time: 0.01}
"""
    loaded = load_text(text, folder=tmp_path)
    compiled = compile_scene(loaded)
    sc = compiled.scene
    assert compiled.point_ids == ["wall", "a", "b", "c", "tip"]
    assert list(compiled.spring_ids) == ["wall-a", "a-b", "b-c", "last"]
    assert sc.mass.tolist() == [1.0, 1.0, 2.0, 3.0, 1.0]
    assert sc.constant_fy.tolist() == [0.0, 0.0, -1.0, 0.0, 0.0] and sc.load_point.tolist() == [3]
    assert sc.spring_i.tolist() == [0, 1, 2, 3] and sc.spring_j.tolist() == [1, 2, 3, 4]
    assert (sc.rot_i.tolist(), sc.rot_j.tolist(), sc.rot_k.tolist()) == ([1], [2], [3])
    assert sorted(zip(sc.presc_point.tolist(), sc.presc_axis.tolist())) == [(0, 0), (0, 1), (1, 1)]
    assert np.flatnonzero(sc.linear_damp_cm).tolist() == [1, 2, 3]
    assert fydik.simulate(loaded).time.size > 1


def test_supports_and_selections_reach_table_points(tmp_path):
    write_csv(tmp_path / "pts.csv", {"id": [0, 1, 2, 3], "x": [0.0, 1.0, 2.0, 3.0], "y": [0.0] * 4, "mass": [1.0] * 4})
    write_csv(tmp_path / "spr.csv", {"point1": [0, 1, 2], "point2": [1, 2, 3]})
    text = """name: supported
functions: {k: {type: linear, k: 10.0}}
points:
  - {table: pts.csv}
springs:
  - {table: spr.csv, function: k}
supports:
  - {at: 0, fixed: [x, y]}
  - {at: {near: [3.1, 0]}, prescribed: {y: {type: ramp, duration: 0.01, amplitude: 0.01}}}
loads:
  - {points: {region: {x: [0.5, 2.5]}}, total_force: [0, -2]}
solver: {method: rk4, step: 1.0e-3, end_time: 0.01}
"""
    sc = compile_scene(load_text(text, folder=tmp_path)).scene
    assert list(zip(sc.presc_point.tolist(), sc.presc_axis.tolist(), sc.presc_tf.tolist())) == [
        (0, 0, -1),
        (0, 1, -1),
        (3, 1, 0),
    ]
    assert sc.constant_fy.tolist() == [0.0, -1.0, -1.0, 0.0]


def test_load_file_resolves_tables_beside_the_scenario(tmp_path, monkeypatch):
    path = write_tables(tmp_path, "npz")
    monkeypatch.chdir(tmp_path.parent)
    assert compile_scene(fydik.load_file(path)).n_points == NX * NY
    case = load_parsed(parse(path.read_text()), ["solver.end_time=0.02"], path=path)  # a sweep case
    assert case.scenario.solver.end_time == 0.02 and case.topology.points.mass.size == NX * NY
    with pytest.raises(ScenarioError, match=r"points\[0\]\.table \(line \d+\): points\.npz: cannot read"):
        load_text(path.read_text())  # without a file: relative to the working directory


def test_changing_a_table_file_changes_the_run_identity(tmp_path):
    """A checkpoint (--resume) and a sweep case are identified by the scenario; with tables
    the text is unchanged when a file changes, so the identity includes the resolved
    structure: a resume after editing a table is refused, a sweep case rerun."""
    from fydik_cli.checkpoint import fingerprint
    from fydik_cli.sweep.cases import case_id

    path = write_tables(tmp_path, "npz")
    before = fydik.load_file(path)
    columns = lattice()
    columns["points"]["mass"] = [m * (1.5 if n == 3 else 1.0) for n, m in enumerate(columns["points"]["mass"])]
    write_tables(tmp_path, "npz", columns)
    after = fydik.load_file(path)
    assert before.text == after.text
    assert fingerprint(before)[0] != fingerprint(after)[0]
    assert case_id(before) != case_id(after)
    assert case_id(fydik.load_file(path)) == case_id(after)  # and stable while nothing changes


def test_renaming_a_tables_law_changes_the_run_identity(tmp_path):
    """A springs table's `function` column names laws; renamed consistently in every row
    (soft -> stiff) the slots stay the same numbers, so the identity must hold the names."""
    from fydik_cli.checkpoint import fingerprint
    from fydik_cli.sweep.cases import case_id

    (tmp_path / "points.csv").write_text("id,x,y,mass\n0,0,0,1\n1,1,0,1\n")
    text = """name: laws
functions: {soft: {type: linear, k: 1.0}, stiff: {type: linear, k: 100.0}}
points:
  - {table: points.csv}
springs:
  - {table: springs.csv}
solver: {method: rk4, step: 1.0e-3, end_time: 0.01}
"""
    (tmp_path / "scenario.yaml").write_text(text)
    identities = []
    for law in ("soft", "stiff"):
        (tmp_path / "springs.csv").write_text(f"point1,point2,function\n0,1,{law}\n")
        loaded = fydik.load_file(tmp_path / "scenario.yaml")
        identities.append((fingerprint(loaded)[0], case_id(loaded)))
    assert identities[0][0] != identities[1][0] and identities[0][1] != identities[1][1]


# --- bad tables ------------------------------------------------------------------------------

POINTS = "id,x,y,mass\n0,0,0,1\n1,1,0,1\n2,2,0,1\n"
SPRINGS = "point1,point2\n0,1\n1,2\n"
BAD_YAML = """name: bad
functions: {{k: {{type: linear, k: 1.0}}}}
points:
  - {{id: yaml, x: 9, y: 9, mass: 1}}
  - {{table: {points}}}
springs:
  - {{table: {springs}, function: k}}
{rest}solver: {{method: rk4, step: 1.0e-3, end_time: 0.01}}
"""


def problems(tmp_path, points=POINTS, springs=SPRINGS, rest="", files=None) -> list[str]:
    names = {"points": "points.csv", "springs": "springs.csv"}
    for name, content in (("points", points), ("springs", springs), *(files or {}).items()):
        if content is not None:
            (tmp_path / names.get(name, name)).write_text(content)
    text = BAD_YAML.format(points=names["points"], springs=names["springs"], rest=rest)
    with pytest.raises(ScenarioError) as info:
        load_text(text, folder=tmp_path)
    return [str(p) for p in info.value.problems]


def test_a_good_base(tmp_path):
    (tmp_path / "points.csv").write_text(POINTS)
    (tmp_path / "springs.csv").write_text(SPRINGS)
    assert load_text(BAD_YAML.format(points="points.csv", springs="springs.csv", rest=""), folder=tmp_path)


BAD = [
    (
        "mass",
        {"points": "id,x,y,mass\n0,0,0,1\n1,1,0,-1\n2,2,0,1\n"},
        ["points[1] (line 5): points.csv row 2 (line 3), column mass: must be > 0, got -1"],
    ),
    (
        "many rows",
        {"points": "id,x,y,mass\n" + "".join(f"{i},{i},0,{0 if i > 1 else 1}\n" for i in range(9))},
        [
            "points[1] (line 5): points.csv row 3 (line 4), column mass: must be > 0, got 0 "
            "(and 6 more rows: 4, 5, 6, …)"
        ],
    ),
    (
        "not a number",
        {"points": "id,x,y,mass\n0,0,0,1\n1,abc,0,1\n2,2,0,1\n"},
        ["points[1] (line 5): points.csv row 2 (line 3), column x: must be a number, got 'abc'"],
    ),
    (
        "not finite",
        {"points": "id,x,y,mass\n0,0,0,1\n1,1,nan,1\n2,2,0,1\n"},
        ["points[1] (line 5): points.csv row 2 (line 3), column y: must be a finite number, got nan"],
    ),
    (
        "empty",
        {"points": "id,x,y,mass\n0,0,0,1\n1,1,0,\n2,2,0,1\n"},
        ["points[1] (line 5): points.csv row 2 (line 3), column mass: is empty"],
    ),
    (
        "comment lines: rows, not lines",
        {"points": "# a comment\nid,x,y,mass\n0,0,0,1\n\n1,1,0,-1\n2,2,0,1\n"},
        ["points[1] (line 5): points.csv row 2, column mass: must be > 0, got -1"],
    ),
    (
        "unknown column",
        {"points": "id,x,y,mass,colour\n0,0,0,1,red\n1,1,0,1,red\n2,2,0,1,red\n"},
        [
            "points[1] (line 5): points.csv: unknown column 'colour' (columns of points tables: id, x, y, mass, vx, "
            "vy, fixed, fixed_x, fixed_y, fixed_vx, fixed_vy)"
        ],
    ),
    (
        "missing column",
        {"points": "id,x,y\n0,0,0\n1,1,0\n2,2,0\n"},
        ["points[1] (line 5): points.csv: missing column 'mass' (required: id, x, y, mass)"],
    ),
    (
        "field count",
        {"points": "id,x,y,mass\n0,0,0,1\n1,1,0\n2,2,0,1\n"},
        ["points[1].table (line 5): points.csv: row 2 (line 3) has 3 fields, the header has 4"],
    ),
    (
        "bad fixed",
        {"points": "id,x,y,mass,fixed\n0,0,0,1,x z\n1,1,0,1,\n2,2,0,1,x\n"},
        [
            "points[1] (line 5): points.csv row 1 (line 2), column fixed: unknown state variable 'z' "
            "(x, y, vx, vy, separated by spaces)"
        ],
    ),
    (
        "bad true/false",
        {"points": "id,x,y,mass,fixed_x\n0,0,0,1,maybe\n1,1,0,1,1\n2,2,0,1,0\n"},
        [
            "points[1] (line 5): points.csv row 1 (line 2), column fixed_x: must be true or false (or 1 / 0), "
            "got 'maybe'"
        ],
    ),
    (
        "duplicate in the table",
        {"points": "id,x,y,mass\n0,0,0,1\n1,1,0,1\n1,2,0,1\n", "springs": "point1,point2\n0,1\n"},
        [
            "points[1] (line 5): points.csv row 3 (line 4), column id: duplicate point id '1' "
            "(first at points[1] (points.csv row 2 (line 3)))"
        ],
    ),
    (
        "duplicate of a YAML point",
        {"points": "id,x,y,mass\n0,0,0,1\nyaml,1,0,1\n2,2,0,1\n", "springs": "point1,point2\n0,2\n"},
        ["points[1] (line 5): points.csv row 2 (line 3), column id: duplicate point id 'yaml' (first at points[0])"],
    ),
    (
        "unknown point",
        {"springs": "point1,point2\n0,1\n1,7\n"},
        ["springs[0] (line 7): springs.csv row 2 (line 3), column point2: unknown point '7'"],
    ),
    (
        "same point twice",
        {"springs": "point1,point2\n0,1\n1,1\n"},
        [
            "springs[0] (line 7): springs.csv row 2 (line 3), column point2: a spring joins two different points, "
            "not '1' twice"
        ],
    ),
    (
        "zero length",
        {"points": "id,x,y,mass\n0,0,0,1\n1,1,0,1\n2,1,0,1\n"},
        [
            "springs[0] (line 7): springs.csv row 2 (line 3), column point2: points '1' and '2' coincide: "
            "a zero-length spring has no direction"
        ],
    ),
    (
        "rest length",
        {"springs": "point1,point2,rest_length\n0,1,\n1,2,0\n"},
        ["springs[0] (line 7): springs.csv row 2 (line 3), column rest_length: must be > 0, got 0"],
    ),
    (
        "unknown function",
        {"springs": "point1,point2,function\n0,1,k\n1,2,kk\n"},
        ["springs[0] (line 7): springs.csv row 2 (line 3), column function: unknown function 'kk' (functions: k)"],
    ),
    (
        "duplicate spring",
        {"springs": "point1,point2\n0,1\n1,2\n0,1\n"},
        [
            "springs[0] (line 7): springs.csv row 3 (line 4), column id: duplicate spring id '0-1' "
            "(first at springs[0] (springs.csv row 1 (line 2)))"
        ],
    ),
    (
        "missing file",
        {"points": None},
        ["points[1].table (line 5): points.csv: cannot read {tmp}/points.csv: no such file"],
    ),
]


@pytest.mark.parametrize("case", BAD, ids=[c[0] for c in BAD])
def test_bad_table(case, tmp_path):
    _, files, expected = case
    if files.get("points", POINTS) is None:
        found = problems(tmp_path, points=None)
    else:
        found = problems(tmp_path, points=files.get("points", POINTS), springs=files.get("springs", SPRINGS))
    assert found == [line.format(tmp=tmp_path) for line in expected]


ROT = "rotational_springs:\n  - {{table: rot.csv{extra}}}\n"


@pytest.mark.parametrize(
    "table, extra, expected",
    [
        (
            "spring1,spring2\n0-1,1-2\n0-1,5-6\n",
            ", function: k",
            "rotational_springs[0] (line 9): rot.csv row 2 (line 3), column spring2: unknown spring '5-6'",
        ),
        (
            "spring1,spring2\n0-1,0-1\n",
            ", function: k",
            "rotational_springs[0] (line 9): rot.csv row 1 (line 2), column spring2: springs '0-1' and '0-1' "
            "are the same spring",
        ),
        (
            "point_i,point_j,point_k\n0,1,2\n2,0,1\n",
            ", function: k",
            "rotational_springs[0] (line 9): rot.csv row 2 (line 3), column point_j: no spring joins '2' and '0'",
        ),
        (
            "point_i,point_j,point_k\n0,1,1\n",
            ", function: k",
            "rotational_springs[0] (line 9): rot.csv row 1 (line 2), column point_k: the three points must be different",  # noqa: E501
        ),
        (
            "point_i,point_j,point_k\n0,1,2\n",
            "",
            "rotational_springs[0] (line 9): rot.csv: no `function` column, so the item needs a `function:` "
            "(the moment law: a name from `functions` or inline)",
        ),
        (
            "point_i,point_j,spring1\n0,1,2\n",
            ", function: k",
            "rotational_springs[0] (line 9): rot.csv: give the columns point_i, point_j, point_k or spring1, "
            "spring2, not both",
        ),
    ],
)
def test_bad_rotational_table(table, extra, expected, tmp_path):
    found = problems(tmp_path, rest=ROT.format(extra=extra), files={"rot.csv": table})
    assert found == [expected]


def test_unknown_format_and_bad_archive(tmp_path):
    text = BAD_YAML.format(points="points.xlsx", springs="springs.csv", rest="")
    (tmp_path / "springs.csv").write_text(SPRINGS)
    with pytest.raises(ScenarioError) as info:
        load_text(text, folder=tmp_path)
    assert [str(p) for p in info.value.problems] == [
        "points[1].table (line 5): unknown table format '.xlsx': give a .csv, .npz or .nc (netCDF) file"
    ]
    (tmp_path / "points.npz").write_text("not a zip")
    with pytest.raises(ScenarioError, match=r"points\[1\]\.table \(line 5\): points\.npz: not a numpy \.npz"):
        load_text(BAD_YAML.format(points="points.npz", springs="springs.csv", rest=""), folder=tmp_path)
    np.savez(tmp_path / "lengths.npz", id=np.arange(3), x=np.zeros(3), y=np.zeros(2), mass=np.ones(3))
    with pytest.raises(ScenarioError, match=r"the columns differ in length: 'y' has 2 rows, 'id' has 3"):
        load_text(BAD_YAML.format(points="lengths.npz", springs="springs.csv", rest=""), folder=tmp_path)


def test_bad_table_item_keys_are_model_errors(tmp_path):
    (tmp_path / "points.csv").write_text(POINTS)
    text = """name: bad
points:
  - {table: points.csv, colour: red}
  - {table: 5}
solver: {method: rk4, step: 1.0e-3, end_time: 0.01}
"""
    with pytest.raises(ScenarioError) as info:
        load_text(text, folder=tmp_path)
    assert [str(p) for p in info.value.problems] == [
        "points[0].colour (line 3): unknown key 'colour'",
        "points[1].table (line 4): input should be a valid string, got 5",
    ]


def test_cli_reports_a_bad_table_with_exit_code_2(tmp_path):
    (tmp_path / "points.csv").write_text("id,x,y,mass\n0,0,0,1\n1,1,0,-1\n2,2,0,1\n")
    (tmp_path / "springs.csv").write_text(SPRINGS)
    path = tmp_path / "bad.yaml"
    path.write_text(BAD_YAML.format(points="points.csv", springs="springs.csv", rest=""))
    result = CliRunner().invoke(app, ["validate", str(path)])
    assert result.exit_code == 2
    assert "points[1] (line 5): points.csv row 2 (line 3), column mass: must be > 0, got -1" in result.output
    assert "Traceback" not in result.output


def test_schema_documents_the_table_items():
    from fydik_cli.schema import scenario_schema

    schema = scenario_schema()
    assert {"PointsFromTable", "SpringsFromTable", "RotationalSpringsFromTable"} <= set(schema["$defs"])
    items = schema["properties"]["points"]["items"]["oneOf"]
    assert {"$ref": "#/$defs/PointsFromTable"} in items


def test_a_large_table_validates_quickly(tmp_path):
    """10^5 points and 2·10^5 springs: far below a second of CPU time on a laptop; the bound
    is generous (performance is measured in benchmarks/large_input.py)."""
    n = 100_000
    ids = np.arange(n)
    np.savez(tmp_path / "p.npz", id=ids, x=ids.astype(float), y=(ids % 7).astype(float), mass=np.ones(n))
    np.savez(tmp_path / "s.npz", point1=np.concatenate([ids[:-1], ids[:-2]]), point2=np.concatenate([ids[1:], ids[2:]]))
    np.savez(tmp_path / "r.npz", point_i=ids[:-2], point_j=ids[1:-1], point_k=ids[2:])
    text = """name: big
functions: {k: {type: linear, k: 1.0}}
points: [{table: p.npz}]
springs: [{table: s.npz, function: k}]
rotational_springs: [{table: r.npz, function: k}]
solver: {method: rk4, step: 1.0e-3, end_time: 0.01}
"""
    started = time.process_time()  # CPU time: a busy machine does not change it
    loaded = load_text(text, folder=tmp_path)
    assert time.process_time() - started < 30
    compiled = compile_scene(loaded)
    assert compiled.n_points == n and len(compiled.spring_ids) == 2 * n - 3 and len(compiled.rotational_ids) == n - 2


def test_text_ids_and_references_across_yaml_and_tables(tmp_path):
    """Text ids in an .npz; a rotational table that names a YAML spring and a table spring."""
    np.savez(
        tmp_path / "p.npz", id=np.array(["a", "b", "c"]), x=np.array([0.0, 1.0, 2.0]), y=np.zeros(3), mass=np.ones(3)
    )
    np.savez(tmp_path / "s.npz", point1=np.array(["b"]), point2=np.array(["c"]), id=np.array(["bc"]))
    write_csv(tmp_path / "r.csv", {"spring1": ["ab"], "spring2": ["bc"], "function": ["k"]})
    text = """name: text
functions: {k: {type: linear, k: 1.0}}
points: [{table: p.npz}]
springs:
  - {id: ab, points: [a, b], function: k}
  - {table: s.npz, function: k}
rotational_springs: [{table: r.csv}]
solver: {method: rk4, step: 1.0e-3, end_time: 0.01}
"""
    compiled = compile_scene(load_text(text, folder=tmp_path))
    assert compiled.point_ids == ["a", "b", "c"] and list(compiled.spring_ids) == ["ab", "bc"]
    sc = compiled.scene
    assert (sc.rot_i.tolist(), sc.rot_j.tolist(), sc.rot_k.tolist(), sc.rot_spring2.tolist()) == ([0], [1], [2], [1])


def test_object_arrays_and_netcdf_dimensions_are_explained(tmp_path):
    (tmp_path / "springs.csv").write_text(SPRINGS)
    np.savez(
        tmp_path / "obj.npz", id=np.array([0, "b", 2], dtype=object), x=np.zeros(3), y=np.zeros(3), mass=np.ones(3)
    )
    with pytest.raises(
        ScenarioError,
        match=r"points\[1\]\.table \(line 5\): obj\.npz: column 'id' holds "
        "Python objects; store text",
    ):
        load_text(BAD_YAML.format(points="obj.npz", springs="springs.csv", rest=""), folder=tmp_path)
    import netCDF4

    with netCDF4.Dataset(tmp_path / "two.nc", "w") as ds:
        ds.createDimension("a", 3)
        ds.createDimension("b", 3)
        for name, dim in (("id", "a"), ("x", "a"), ("y", "b"), ("mass", "b")):
            ds.createVariable(name, "f8", (dim,))[:] = np.arange(3.0) + (name == "mass")
    with pytest.raises(ScenarioError, match=r"the variables lie along different dimensions \(a, b\)"):
        load_text(BAD_YAML.format(points="two.nc", springs="springs.csv", rest=""), folder=tmp_path)


# --- column kinds, empty tables (issue 13) ----------------------------------------------------


def cli_process(args, cwd):
    import os
    import subprocess
    import sys

    root = Path(__file__).resolve().parents[1]
    env = dict(os.environ, PYTHONPATH=str(root))
    return subprocess.run(
        [sys.executable, "-m", "fydik_cli", *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=300
    )


def point_columns(**changed):
    columns = {"id": np.array([0, 1, 2]), "x": np.array([0.0, 1.0, 2.0]), "y": np.zeros(3), "mass": np.ones(3)}
    columns.update(changed)
    return columns


def write_columns(path: Path, columns: dict) -> None:
    """An .npz, or a netCDF file of one variable per column along 'row' (text as strings)."""
    if path.suffix == ".npz":
        np.savez(path, **columns)
        return
    import netCDF4

    with netCDF4.Dataset(path, "w", auto_complex=True) as ds:
        ds.createDimension("row", len(next(iter(columns.values()))))
        for name, values in columns.items():
            if values.dtype.kind in "US":
                ds.createVariable(name, str, ("row",))[:] = values.astype(str).astype(object)
            else:
                ds.createVariable(name, values.dtype, ("row",))[:] = values


WRONG_KINDS = [
    ("x", np.array([0, 1 + 2j, 2]), "complex numbers (complex128)", "numbers (floating point or integers)", "npz"),
    (
        "x",
        np.array(["2001-01-01", "2001-01-02", "2001-01-03"], dtype="datetime64[D]"),
        "dates and times (datetime64[D])",
        "numbers (floating point or integers)",
        "npz",
    ),
    (
        "mass",
        np.array([1, 2, 3], dtype="timedelta64[s]"),
        "time differences (timedelta64[s])",
        "numbers (floating point or integers)",
        "npz",
    ),
    (
        "y",
        np.zeros(3, dtype=[("a", "f8"), ("b", "f8")]),
        "records (fields a, b)",
        "numbers (floating point or integers)",
        "npz",
    ),
    ("x", np.array([True, False, True]), "true/false values (bool)", "numbers (floating point or integers)", "npz"),
    ("id", np.array([True, False, True]), "true/false values (bool)", "ids (integers or text)", "npz"),
    ("fixed", np.array([1, 0, 1]), "integers (int64)", "text", "npz"),
    ("fixed_x", np.array([0, 1j, 0]), "complex numbers (complex128)", "true/false values (bool, 0 / 1 or text)", "npz"),
    ("x", np.array([0, 1 + 2j, 2]), "complex numbers (complex128)", "numbers (floating point or integers)", "nc"),
]


@pytest.mark.parametrize(
    "column, values, holds, takes, ext", WRONG_KINDS, ids=[f"{c[0]}-{c[1].dtype}-{c[4]}" for c in WRONG_KINDS]
)
def test_a_column_of_the_wrong_kind_is_an_error_naming_file_and_column(column, values, holds, takes, ext, tmp_path):
    """Was: a complex x taken without its imaginary part (and a numpy warning), datetime64
    taken as days."""
    import warnings

    write_columns(tmp_path / f"p.{ext}", point_columns(**{column: values}))
    (tmp_path / "springs.csv").write_text(SPRINGS)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ScenarioError) as info:
            load_text(BAD_YAML.format(points=f"p.{ext}", springs="springs.csv", rest=""), folder=tmp_path)
    assert [str(p) for p in info.value.problems] == [
        f"points[1] (line 5): p.{ext}: column '{column}' holds {holds}; it takes {takes}"
    ]


def test_a_complex_column_through_the_cli_is_refused_without_a_warning(tmp_path):
    write_columns(tmp_path / "p.npz", point_columns(x=np.array([0, 1 + 2j, 2])))
    (tmp_path / "springs.csv").write_text(SPRINGS)
    (tmp_path / "s.yaml").write_text(BAD_YAML.format(points="p.npz", springs="springs.csv", rest=""))
    for command in (["validate", "s.yaml"], ["run", "s.yaml", "-o", "out.nc"]):
        done = cli_process(command, tmp_path)
        assert done.returncode == 2 and "Traceback" not in done.stderr and "Warning" not in done.stderr, done.stderr
        assert "p.npz: column 'x' holds complex numbers (complex128)" in done.stderr
    assert not list(tmp_path.glob("*.nc"))


@pytest.mark.parametrize("ext", ["npz", "nc"])
def test_every_accepted_kind_reads_to_its_value(ext, tmp_path):
    """Numbers from any integer or float type; ids from integers (uint64 beyond int64 as
    text, as a CSV reads them: wrapped, they were negative), whole floats, text; flags
    from bool, 0 / 1 or text; references to such ids resolve."""
    big = 2**63 + 5
    write_columns(
        tmp_path / f"p.{ext}",
        {
            "id": np.array([big, 1, 2], dtype=np.uint64),
            "x": np.array([0, 1, 2], dtype=np.int32),
            "y": np.array([0, 0.5, 1], dtype=np.float32),
            "mass": np.array([1, 2, 3], dtype=np.uint8),
            "fixed_x": np.array([1, 0, 0], dtype=np.int8),
            "fixed_y": np.array(["true", "no", "0"]),
        },
    )
    write_columns(
        tmp_path / f"s.{ext}",
        {"point1": np.array([big, 1], dtype=np.uint64), "point2": np.array([1, 2], dtype=np.uint64)},
    )
    text = BAD_YAML.format(points=f"p.{ext}", springs=f"s.{ext}", rest="")
    loaded = load_text(text, folder=tmp_path)
    assert list(loaded.topology.point_ids) == ["yaml", str(big), "1", "2"]
    points = loaded.topology.points
    assert points.x.tolist() == [9, 0, 1, 2] and points.y.tolist() == [9, 0, 0.5, 1]
    assert points.mass.tolist() == [1, 1, 2, 3]
    assert points.fixed[:, :2].tolist() == [[False, False], [True, True], [False, False], [False, False]]
    assert list(loaded.topology.spring_ids) == [f"{big}-1", "1-2"]
    assert loaded.topology.springs.i.tolist() == [1, 2] and loaded.topology.springs.j.tolist() == [2, 3]
    write_columns(tmp_path / f"p.{ext}", point_columns(id=np.array([0.0, 1.0, 2.0])))
    write_columns(tmp_path / f"s.{ext}", {"point1": np.array(["0", "1"]), "point2": np.array([b"1", b"2"])})
    assert list(load_text(text, folder=tmp_path).topology.point_ids) == ["yaml", "0", "1", "2"]


def test_a_variable_length_netcdf_column_is_an_error(tmp_path):
    import netCDF4

    with netCDF4.Dataset(tmp_path / "p.nc", "w") as ds:
        ds.createDimension("row", 2)
        vlen = ds.createVLType(np.float64, "ragged")
        x = ds.createVariable("x", vlen, ("row",))
        x[0], x[1] = np.array([0.0]), np.array([1.0, 2.0])
        for name in ("id", "y", "mass"):
            ds.createVariable(name, "f8", ("row",))[:] = [1.0, 2.0]
    (tmp_path / "s.yaml").write_text(BAD_YAML.format(points="p.nc", springs="springs.csv", rest=""))
    (tmp_path / "springs.csv").write_text("point1,point2\n1,2\n")
    done = cli_process(["validate", "s.yaml"], tmp_path)
    assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr
    assert done.stderr.splitlines()[1:] == [
        "  points[1].table (line 5): p.nc: column 'x' is a variable-length netCDF "
        "variable (a vlen of float64): a column holds one value per row"
    ]


def empty_tables(folder: Path) -> dict[str, str]:
    """A table of no rows in each format: a header-only CSV, zero-length arrays, a zero-length dimension."""
    (folder / "empty.csv").write_text("id,x,y,mass\n")
    write_columns(
        folder / "empty.npz", point_columns(id=np.zeros(0, int), x=np.zeros(0), y=np.zeros(0), mass=np.zeros(0))
    )
    write_columns(
        folder / "empty.nc", point_columns(id=np.zeros(0, int), x=np.zeros(0), y=np.zeros(0), mass=np.zeros(0))
    )
    return {"csv": "empty.csv", "npz": "empty.npz", "nc": "empty.nc"}


@pytest.mark.parametrize("ext", ["csv", "npz", "nc"])
def test_an_empty_points_table_is_an_error_alone_or_among_other_points(ext, tmp_path):
    """Was: a scene of 0 points that ran and exited 0. An empty table is an error even
    beside other points: it stands for elements, and none is a failed export or the wrong
    file (declaring none is leaving the item out)."""
    name = empty_tables(tmp_path)[ext]
    alone = f"name: e\npoints:\n  - {{table: {name}}}\nsolver: {{step: 0.01, end_time: 0.1}}\n"
    message = (
        f"{name}: the table has no rows: a table item stands for one point per row (to declare none, "
        "leave the item out)"
    )
    for text, line in (
        (alone, f"points[0] (line 3): {message}"),
        (BAD_YAML.format(points=name, springs="springs.csv", rest=""), f"points[1] (line 5): {message}"),
    ):
        (tmp_path / "springs.csv").write_text("point1,point2\nyaml,yaml2\n")
        (tmp_path / "s.yaml").write_text(text)
        for command in (["validate", "s.yaml"], ["run", "s.yaml", "-o", "out.nc"]):
            done = cli_process(command, tmp_path)
            assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr
            assert line in done.stderr.splitlines()[1:] or f"  {line}" in done.stderr.splitlines(), done.stderr
        assert not (tmp_path / "out.nc").exists()


def test_empty_spring_tables_and_files_without_columns_are_errors(tmp_path):
    (tmp_path / "points.csv").write_text(POINTS)
    (tmp_path / "springs.csv").write_text("point1,point2\n")
    np.savez(tmp_path / "nothing.npz")
    assert problems(tmp_path, springs="point1,point2\n") == [
        "springs[0] (line 7): springs.csv: the table has no rows: a table item stands for one spring per row "
        "(to declare none, leave the item out)"
    ]
    with pytest.raises(ScenarioError) as info:
        load_text(BAD_YAML.format(points="nothing.npz", springs="springs.csv", rest=""), folder=tmp_path)
    assert str(info.value.problems[0]) == (
        "points[1] (line 5): nothing.npz: the file holds no columns (required: id, x, y, mass)"
    )


@pytest.mark.parametrize(
    "ids",
    [["a\ud800", "b"], ["a\x00b", "b"], ["a\x07", "b"], [b"a\xff", b"b"]],
    ids=["surrogate", "nul", "control", "not_utf8"],
)
def test_table_ids_with_characters_text_may_not_hold_are_errors(tmp_path, ids):
    """A lone surrogate in an npz id column ran until the writer's UTF-8 encoding failed
    with a traceback (exit 0, no output); NUL and control characters are refused in YAML
    text too. Each is an error naming the file, the column and the row."""
    np.savez(tmp_path / "points.npz", id=np.array(ids), x=np.array([0.0, 1.0]), y=np.zeros(2), mass=np.ones(2))
    text = "name: t\npoints:\n  - {table: points.npz}\nsolver: {method: rk4, step: 0.01, end_time: 0.02}\n"
    with pytest.raises(ScenarioError) as info:
        load_text(text, folder=tmp_path)
    message = " ".join(str(p) for p in info.value.problems)
    assert "points.npz row 1, column id: holds a character text may not hold" in message
