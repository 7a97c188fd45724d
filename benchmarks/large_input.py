"""Large inputs: the benchmark lattice (lattice_scenario.py) as table files, loaded and compiled.

Writes the nx × ny lattice (points, the h/v "axis" and d/e "diagonal" springs, the rotational
springs along rows and columns: the scene of lattice_scenario.py, in the same order) as CSV,
.npz and netCDF tables beside a short YAML, and as one YAML file of lists for comparison;
then, one subprocess per case, times `fydik.load_file` (parse, read the tables, validate,
check the cross-references) and `compile_scene`, and reads the peak RSS. Prints a markdown table.

    python benchmarks/large_input.py                      # 316×316 (tables and YAML), 1000×1000 (tables)
    python benchmarks/large_input.py --sizes 100 --yaml-up-to 100
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HEADER = """name: lattice-{nx}x{ny}
functions:
  axis: {{type: linear, k: 100.0}}
  diagonal: {{type: linear, k: 50.0}}
  bending: {{type: linear, k: 10.0}}
damping: {{c: 0.01}}
points:
  - {{table: points.{ext}}}
springs:
  - {{table: springs_axis.{ext}, function: axis}}
  - {{table: springs_diagonal.{ext}, function: diagonal}}
rotational_springs:
  - {{table: bending.{ext}, function: bending}}
solver: {{method: rk4, step: 1.0e-3, end_time: 1.0}}
output: {{every: 1000, variables: [position, velocity]}}
"""


def lattice_columns(nx: int, ny: int) -> dict[str, dict[str, np.ndarray]]:
    """The columns of each table, in the order of lattice_scenario.lattice_data."""
    pid = np.arange(nx * ny).reshape(ny, nx)  # pid[iy, ix] = iy * nx + ix
    iy, ix = np.divmod(pid.ravel(), nx)
    points = {
        "id": pid.ravel(),
        "x": ix.astype(float),
        "y": iy.astype(float),
        "mass": np.ones(nx * ny),
        "vy": np.where(iy == ny - 1, 0.1, 0.0),
        "fixed_x": iy == 0,
        "fixed_y": iy == 0,
    }
    pairs = {
        "h": (pid[:, :-1], pid[:, 1:]),
        "v": (pid[:-1, :], pid[1:, :]),
        "d": (pid[:-1, :-1], pid[1:, 1:]),
        "e": (pid[:-1, 1:], pid[1:, :-1]),
    }

    def springs(kinds):
        return {
            "point1": np.concatenate([pairs[k][0].ravel() for k in kinds]),
            "point2": np.concatenate([pairs[k][1].ravel() for k in kinds]),
        }

    bending = {
        "point_i": np.concatenate([pid[:, :-2].ravel(), pid[:-2, :].ravel()]),
        "point_j": np.concatenate([pid[:, 1:-1].ravel(), pid[1:-1, :].ravel()]),
        "point_k": np.concatenate([pid[:, 2:].ravel(), pid[2:, :].ravel()]),
    }
    return {"points": points, "springs_axis": springs("hv"), "springs_diagonal": springs("de"), "bending": bending}


def write_csv(path: Path, columns: dict[str, np.ndarray]) -> None:
    texts = []
    for values in columns.values():
        if values.dtype == bool:
            texts.append(np.where(values, "1", "0").tolist())
        elif values.dtype.kind == "f":
            texts.append([repr(v) for v in values.tolist()])
        else:
            texts.append(list(map(str, values.tolist())))
    with open(path, "w", encoding="utf-8") as handle:
        handle.write(",".join(columns) + "\n")
        handle.writelines(",".join(row) + "\n" for row in zip(*texts))


def write_netcdf(path: Path, columns: dict[str, np.ndarray]) -> None:
    import netCDF4

    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("row", next(iter(columns.values())).size)
        for name, values in columns.items():
            values = values.astype(np.int8) if values.dtype == bool else values
            ds.createVariable(name, values.dtype, ("row",))[:] = values


def write_tables(folder: Path, nx: int, ny: int, fmt: str) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    ext = {"csv": "csv", "npz": "npz", "netcdf": "nc"}[fmt]
    for name, columns in lattice_columns(nx, ny).items():
        file = folder / f"{name}.{ext}"
        if fmt == "csv":
            write_csv(file, columns)
        elif fmt == "npz":
            np.savez(file, **columns)
        else:
            write_netcdf(file, columns)
    scenario = folder / "lattice.yaml"
    scenario.write_text(HEADER.format(nx=nx, ny=ny, ext=ext))
    return scenario


def write_yaml(folder: Path, nx: int, ny: int) -> Path:
    """The same lattice as YAML lists, one flow mapping per element (lattice_scenario.py's data)."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from lattice_scenario import lattice_data

    data = lattice_data(nx, ny)
    data["output"] = {"every": 1000, "variables": ["position", "velocity"]}

    def flow(value):
        if isinstance(value, dict):
            return "{" + ", ".join(f"{k}: {flow(v)}" for k, v in value.items()) + "}"
        if isinstance(value, list):
            return "[" + ", ".join(flow(v) for v in value) + "]"
        return json.dumps(value) if isinstance(value, str) else repr(value)

    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "lattice.yaml"
    with open(path, "w", encoding="utf-8") as handle:
        for key, value in data.items():
            if isinstance(value, list):
                handle.write(f"{key}:\n")
                handle.writelines(f"  - {flow(item)}\n" for item in value)
            else:
                handle.write(f"{key}: {flow(value)}\n")
    return path


def measure(scenario: str) -> dict:
    """In this process: load (validate) and compile; times and peak RSS. `scenario`: a file,
    or 'data:<nx>' for the lattice as Python data validated without YAML (Scenario.model_validate
    and the cross-reference checks, as benchmarks/lattice.py builds it)."""
    import fydik_cli as fydik
    from fydik_cli.compile import compile_scene
    from fydik_cli.scenario.loader import LoadedScenario
    from fydik_cli.scenario.models import Scenario
    from fydik_cli.scenario.topology import resolve

    if scenario.startswith("data:"):
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        from lattice_scenario import lattice_data

        nx = int(scenario[5:])
        data = lattice_data(nx, nx)
        started = time.perf_counter()
        validated = Scenario.model_validate(data)
        topology, problems = resolve(validated)
        assert not problems, problems
        loaded = LoadedScenario(validated, topology, {}, "")
    else:
        from fydik_cli.errors import ScenarioError

        started = time.perf_counter()
        try:
            loaded = fydik.load_file(scenario)
        except ScenarioError as exc:  # e.g. a YAML file beyond the parser's limit of values
            return {
                "error": str(exc.problems[0]),
                "load": time.perf_counter() - started,
                "rss": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
            }
    loaded_at = time.perf_counter()
    rss_load = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    compiled = compile_scene(loaded)
    done = time.perf_counter()
    return {
        "load": loaded_at - started,
        "compile": done - loaded_at,
        "rss_load": rss_load,
        "rss": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "points": compiled.n_points,
        "springs": len(compiled.spring_ids),
        "rotational": len(compiled.rotational_ids),
    }


def _size(folder: Path) -> str:
    total = sum(f.stat().st_size for f in folder.iterdir() if f.is_file())
    return f"{total / 1e6:.1f} MB" if total >= 1e5 else f"{total / 1e3:.0f} kB"


def main() -> None:
    if sys.argv[1:2] == ["--one"]:
        print(json.dumps(measure(sys.argv[2])))
        return
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[316, 1000])
    parser.add_argument("--formats", nargs="+", default=["csv", "npz", "netcdf"])
    parser.add_argument("--yaml-up-to", type=int, default=316, help="also as YAML lists up to this size")
    args = parser.parse_args()
    import platform

    print(
        f"Python {platform.python_version()}, numpy {np.__version__}, {platform.machine()}; one fresh "
        "process per row (imports excluded); load = fydik.load_file (YAML, tables, validation, "
        "cross-references)\n"
    )
    print(
        "| lattice | points | springs | rot. springs | input | files | load + validate | compile | "
        "peak RSS (after load) |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for nx in args.sizes:
            cases = [(fmt, lambda f=fmt, n=nx: write_tables(Path(tmp) / f"{n}-{f}", n, n, f)) for fmt in args.formats]
            if nx <= args.yaml_up_to:
                cases.append(("YAML lists", lambda n=nx: write_yaml(Path(tmp) / f"{n}-yaml", n, n)))
                cases.append(("lists as Python data (no YAML)", lambda n=nx: f"data:{n}"))
            for label, write in cases:
                scenario = write()
                out = subprocess.run(
                    [sys.executable, __file__, "--one", str(scenario)], check=True, capture_output=True, text=True
                ).stdout
                r = json.loads(out.strip().splitlines()[-1])
                files = _size(scenario.parent) if isinstance(scenario, Path) else "–"
                if "error" in r:
                    print(
                        f"| {nx}×{nx} | | | | {label} | {files} | fails after {r['load']:.1f} s: "
                        f"{r['error']} | | {r['rss']:.0f} MiB |",
                        flush=True,
                    )
                    continue
                print(
                    f"| {nx}×{nx} | {r['points']:,} | {r['springs']:,} | {r['rotational']:,} | {label} | "
                    f"{files} | {r['load']:.2f} s | {r['compile']:.2f} s | "
                    f"{r['rss']:.0f} MiB ({r['rss_load']:.0f}) |",
                    flush=True,
                )


if __name__ == "__main__":
    main()
