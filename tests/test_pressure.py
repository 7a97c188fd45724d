"""Pressure loads (docs/loads.md): follower pressures on springs, against exact equilibria,
with the energy balance, and the refusals where they have no place."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest
import yaml

import fydik_cli as fydik


def simulate(text: str, overrides=()):
    return fydik.simulate(fydik.load_text(text, list(overrides)))


def ring(
    N: int, p: float, side: str = "left", extra: str = "", damping: float = 2.0, end_time: float = 30.0, EI: float = 0
) -> str:
    """A ring of N springs (EA 100, bending EI) under the pressure p, damped to rest."""
    return f"""
name: ring
parameters: {{N: {N}, R: 1.0, EA: 100.0, p: {p}}}
generators:
  - {{type: ring, name: ring1, centre: [0.3, -0.2], radius: R, segments: N, EA: EA, EI: {EI}, mass_per_length: 1}}
pressures:
  - {{springs: ring1, p: p, side: {side}{extra}}}
damping: {{c: {damping}}}
solver: {{step: 0.01, end_time: {end_time}}}
output: {{every: 100}}
"""


def exact_tension(N: int, p: float, R: float = 1.0, EA: float = 100.0) -> float:
    """T = p R' cos(pi/N) with R' the deformed circumradius: the chord l = 2 R' sin(pi/N) and
    k (l - l0) = T give R' = k l0 / (2 k sin(pi/N) - p cos(pi/N))."""
    s, c = math.sin(math.pi / N), math.cos(math.pi / N)
    l0 = 2.0 * R * s
    k = EA / l0
    deformed = k * l0 / (2.0 * k * s - p * c)
    return p * deformed * c


@pytest.mark.parametrize("N", [3, 8, 24])
def test_a_pressurised_ring_settles_to_its_exact_tension(N):
    ds = simulate(ring(N, 2.0))
    force = ds.spring_force.values[-1]
    expected = exact_tension(N, 2.0)
    assert expected > 0.1
    assert np.allclose(force, expected, rtol=1e-9, atol=0), (force, expected)
    x, y = ds.x.values[-1], ds.y.values[-1]
    radius = np.hypot(x - 0.3, y + 0.2)  # the centre stays: the pressure's resultant is zero
    assert np.allclose(radius, expected / (2.0 * math.cos(math.pi / N)), rtol=1e-9)


def test_the_other_side_compresses_the_ring():
    """side: right is p → −p: the ring shrinks, its springs in compression T = −p R' cos(pi/N)
    (with bending stiffness against buckling, p well below 3 EI / R³; the joints stay at their
    rest angles 2 pi / N as the ring shrinks, so they carry no moment and T is the same)."""
    ds = simulate(ring(8, 0.5, side="right", EI=1.0))
    assert np.allclose(ds.spring_force.values[-1], exact_tension(8, -0.5), rtol=1e-9)
    assert exact_tension(8, -0.5) < 0


def test_a_time_function_scales_the_pressure():
    ramped = simulate(ring(8, 2.0, extra=", time: {type: ramp, duration: 5, amplitude: 0.5}"))
    assert np.allclose(ramped.spring_force.values[-1], exact_tension(8, 1.0), rtol=1e-9)
    early = ramped.time.values <= 0.0
    assert np.allclose(ramped.spring_force.values[early], 0.0)  # f(0) = 0: nothing at first


def test_the_energy_balance_closes_for_a_pressurised_ring_in_free_vibration():
    """Pressure switched on at once, undamped: the ring vibrates about the inflated shape and
    the work of the pressure (in load_work) balances kinetic + elastic to the method's order."""
    residuals = []
    for step in (0.01, 0.005):
        ds = simulate(ring(6, 5.0, damping=0.0, end_time=4.0), [f"solver.step={step}", "output.every=1"])
        kinetic, elastic, work = ds.kinetic_energy.values, ds.elastic_energy.values, ds.load_work.values
        assert kinetic.max() > 0.1 * work.max() > 0  # it does vibrate, and the pressure works
        residuals.append(np.abs(kinetic + elastic - work).max() / work.max())
    assert residuals[-1] < 1e-7, residuals
    assert residuals[0] / residuals[1] > 2**3.5, residuals  # rk4: order 4


def fydik_cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "fydik_cli", *args], cwd=cwd, capture_output=True, text=True)


def test_a_pressure_on_an_unknown_spring_is_refused_with_its_place(tmp_path):
    text = ring(4, 1.0).replace("springs: ring1,", "springs: [ring1.s0, nowhere],")
    (tmp_path / "bad.yaml").write_text(text)
    done = fydik_cli("validate", "bad.yaml", cwd=tmp_path)
    assert done.returncode == 2
    assert "pressures[0].springs (line 7): unknown spring 'nowhere'" in done.stderr


def test_a_name_that_selects_no_spring_is_refused(tmp_path):
    (tmp_path / "bad.yaml").write_text(ring(4, 1.0).replace("springs: ring1,", "springs: ring2,"))
    done = fydik_cli("validate", "bad.yaml", cwd=tmp_path)
    assert done.returncode == 2
    assert "pressures[0].springs (line 7): 'ring2' is neither a spring id nor" in done.stderr


def test_static_and_modes_refuse_pressures(tmp_path):
    data = yaml.safe_load(ring(4, 1.0))
    data["solver"]["method"] = "static"
    (tmp_path / "static.yaml").write_text(yaml.safe_dump(data))
    done = fydik_cli("run", "static.yaml", cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert "solver.method" in done.stderr and "does not take pressure loads" in done.stderr
    (tmp_path / "ring.yaml").write_text(ring(4, 1.0))
    done = fydik_cli("modes", "ring.yaml", cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert "pressure loads" in done.stderr and "Traceback" not in done.stderr
