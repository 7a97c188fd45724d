"""Mesh objectivity of scenarios/studies/three_point_bending.yaml: the same beam on lattices of
cell a = 10, 5 and 2.5 mm (the step scaled with a): peak load, deflection at the peak and
energy dissipated at the end. Prints a markdown table.

    python scripts/mesh_objectivity.py [--cells 0.01 0.005 0.0025]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import fydik_cli as fydik

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))
from plot_three_point_bending import load_deflection  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=float, nargs="+", default=[0.01, 0.005, 0.0025])
    args = parser.parse_args()
    print(
        "| cell a (mm) | points | springs | steps | peak load (kN) | deflection at peak (µm) | "
        "load at 294 µm (kN) | dissipated (J) | energy residual (J) | wall (s) |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for a in args.cells:
        step = 1.25e-6 * a / 0.005
        overrides = [f"parameters.a={a}", f"solver.step={step}", f"output.every={max(1, round(400 * 0.005 / a))}"]
        loaded = fydik.load_file(ROOT / "scenarios" / "studies" / "three_point_bending.yaml", overrides)
        with tempfile.TemporaryDirectory() as folder:
            started = time.perf_counter()
            result = fydik.run(loaded, Path(folder) / "tpb.nc")
            wall = time.perf_counter() - started
            ds = fydik.open_result(result.path)
            deflection, load, _ = load_deflection(ds)
            peak = int(np.argmax(load))
            residual = (
                ds.kinetic_energy
                + ds.elastic_energy
                + ds.damping_dissipation
                + ds.material_dissipation
                - ds.load_work
                - ds.support_work
            ).values
            print(
                f"| {a * 1e3:g} | {ds.point.size:,} | {ds.spring.size:,} | {result.steps:,} | "
                f"{load[peak] / 1e3:.3f} | {deflection[peak] * 1e6:.1f} | {load[-1] / 1e3:.3f} | "
                f"{float(ds.material_dissipation.values[-1]):.4f} | {residual[-1] - residual[0]:.1e} | {wall:.0f} |",
                flush=True,
            )
            ds.close()


if __name__ == "__main__":
    main()
