"""The fracture studies of scenarios/studies/, run on a coarser lattice (cell 10 mm instead
of 5, the step scaled with it: ~8x cheaper) through the same --set overrides a user has.

What each asserts is what the study's comments promise: a peak and a softening branch
with the crack from the notch tip (three-point bending), cracks from the hole's sides and a
plate broken in two (plate with a hole), and in both the energy balance with the
dissipated energy closing.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import fydik_cli as fydik

ROOT = Path(__file__).resolve().parents[1]
STUDIES = ROOT / "scenarios" / "studies"
sys.path.insert(0, str(ROOT / "scripts"))
from plot_three_point_bending import load_deflection  # noqa: E402


def residual(ds) -> float:
    r = (
        ds.kinetic_energy
        + ds.elastic_energy
        + ds.damping_dissipation
        + ds.material_dissipation
        - ds.load_work
        - ds.support_work
    ).values
    return float(r[-1] - r[0])


@pytest.mark.parametrize("path", sorted(STUDIES.glob("*.yaml")), ids=lambda p: p.stem)
def test_study_files_validate(path):
    loaded = fydik.load_file(path)
    assert loaded.scenario.name == path.stem and loaded.scenario.output.path == f"{path.stem}.nc"
    assert path.read_text().splitlines()[0] == "# yaml-language-server: $schema=../../schemas/scenario.schema.json"


def test_three_point_bending_peaks_softens_and_cracks_from_the_notch():
    ds = fydik.simulate(
        fydik.load_file(
            STUDIES / "three_point_bending.yaml", ["parameters.a=0.01", "solver.step=2.5e-6", "output.every=200"]
        )
    )
    deflection, load, _ = load_deflection(ds)
    peak = int(np.argmax(load))
    assert 0 < peak < load.size - 5
    assert 1.5e3 < load[peak] < 4e3  # 2.58 kN measured at this cell size (2.22 kN at 5 mm)
    assert load[-1] < 0.3 * load[peak]  # the softening branch
    # the first spring to be damaged is at the notch tip (x = L/2, y = a0 = 0.03)
    first = int(ds.event_element.values[0])
    i, j = ds.spring_points.values[first]
    mid = 0.5 * (ds.node_x.values[i] + ds.node_x.values[j]), 0.5 * (ds.node_y.values[i] + ds.node_y.values[j])
    assert abs(mid[0] - 0.22) <= 0.015 and abs(mid[1] - 0.03) <= 0.015
    # damage dissipates energy, and the balance closes to the integration error: no spring
    # breaks suddenly (softening), so RK4's error is that of a smooth problem (4e-9 J measured)
    dissipated = float(ds.material_dissipation.values[-1])
    assert 0.15 < dissipated < 0.35 + 1e-9  # at most G_f t (D − a0), the whole ligament
    assert abs(residual(ds)) < 1e-6 * float(ds.support_work.values[-1])


def test_plate_with_hole_cracks_from_the_sides_of_the_hole():
    ds = fydik.simulate(
        fydik.load_file(
            STUDIES / "plate_with_hole.yaml", ["parameters.a=0.01", "solver.step=2.5e-7", "output.every=200"]
        )
    )
    kinds = ds.event_kind.values
    assert np.all(kinds == 2) and kinds.size > 20
    ends = ds.spring_points.values[ds.event_element.values[:2]]
    x = 0.5 * (ds.node_x.values[ends[:, 0]] + ds.node_x.values[ends[:, 1]])
    y = 0.5 * (ds.node_y.values[ends[:, 0]] + ds.node_y.values[ends[:, 1]])
    # beside the hole (centre 0.1, 0.1, radius 0.02), within a cell and a half
    assert np.all(np.abs(np.abs(x - 0.1) - 0.02) <= 0.015) and np.all(np.abs(y - 0.1) <= 0.015)
    # broken in two: the elastic energy is released, the supports stop doing work
    elastic = ds.elastic_energy.values
    assert elastic[-1] < 0.2 * elastic.max()
    work = ds.support_work.values
    assert work[-1] - work[-10] < 0.02 * work[-1]
    # sudden breaks make the energy balance first order in the step near each break; at
    # h = a/c/8 (c: the wave speed) the error is well under 1 % of the work (0.02 % measured
    # at the study's 5 mm)
    assert abs(residual(ds)) < 0.01 * work[-1]
