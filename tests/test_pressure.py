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


# --- gas cells ----------------------------------------------------------------------------

PISTON = """
name: piston
parameters: {w: 2.0, h: 1.0, p0: 1.0, gamma: 1.4, stroke: 0.5}
functions:
  wall: {type: linear, k: 1.0}
points:
  - {id: b0, x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {id: b1, x: w, y: 0, mass: 1, fixed: [x, y]}
  - {id: t1, x: w, y: h, mass: 1, fixed: [x], prescribed: {y: "-stroke * (1 - cos(pi * t)) / 2"}}
  - {id: t0, x: 0, y: h, mass: 1, fixed: [x], prescribed: {y: "-stroke * (1 - cos(pi * t)) / 2"}}
springs:
  - {id: bottom, points: [b0, b1], function: wall}
  - {id: right, points: [b1, t1], function: wall}
  - {id: top, points: [t1, t0], function: wall}
  - {id: left, points: [t0, b0], function: wall}
gas:
  - {springs: [bottom, right, top, left], p0: p0, gamma: gamma}
solver: {step: 0.01, end_time: 1.0}
output: {every: 5}
"""


@pytest.mark.parametrize("order", [["bottom", "right", "top", "left"], ["left", "top", "right", "bottom"]])
def test_a_piston_compresses_the_gas_as_p_v_gamma(order):
    """The piston (the top points, prescribed smoothly from rest to rest) squeezes the cell: the
    force it needs is the gas's p w, p = p0 (A0 / A)^gamma with A = w (h + u), less the side
    springs' pull (their tensions T pull the top down), plus the points' m a; in either sense
    round the cell."""
    ds = simulate(PISTON.replace("[bottom, right, top, left]", f"[{', '.join(order)}]"))
    ids = list(ds.point_id.values)
    top = [ids.index("t0"), ids.index("t1")]
    height = ds.y.values[:, top[0]]
    assert height[-1] == pytest.approx(0.5)
    pressure = 1.0 * (1.0 / height) ** 1.4
    springs = list(ds.spring_id.values)
    sides = ds.spring_force.values[:, springs.index("left")] + ds.spring_force.values[:, springs.index("right")]
    accel = -0.5 * math.pi**2 / 2 * np.cos(math.pi * ds.time.values)
    expected = 2 * accel - (pressure * 2.0 - sides)
    assert np.allclose(ds.reaction_y.values[:, top].sum(axis=1), expected, rtol=1e-12, atol=1e-12)
    assert pressure[-1] * 2.0 > 5.0 > np.abs(sides).max()  # p = 2^1.4 p0 at the end: the gas dominates
    # the supports' work is what the gas and the springs stored: the balance closes
    residual = ds.kinetic_energy.values + ds.elastic_energy.values - ds.load_work.values - ds.support_work.values
    assert np.abs(residual - residual[0]).max() < 1e-8 * np.abs(ds.load_work.values).max()  # rk4, h = 0.01
    gas_work = 1.0 * 2.0**1.4 * ((2.0 * height) ** -0.4 - 2.0**-0.4) / 0.4  # -∫ p dA from A0 = 2
    assert np.allclose(ds.load_work.values, -gas_work, rtol=1e-6, atol=1e-12)


def gas_ring(p0: float, gamma: float, damping: float, end_time: float) -> str:
    return f"""
name: balloon
parameters: {{N: 10, R: 1.0, EA: 20.0}}
generators:
  - {{type: ring, name: cell, centre: [0, 0], radius: R, segments: N, EA: EA, EI: 0, mass_per_length: 1}}
gas:
  - {{springs: cell, p0: {p0}, gamma: {gamma}}}
damping: {{c: {damping}}}
solver: {{step: 0.005, end_time: {end_time}}}
output: {{every: 10}}
"""


def test_a_gas_cell_settles_where_its_pressure_balances_the_ring():
    """T = p R' cos(pi/N) with p = p0 (A0/A)^gamma, A = N R'^2 sin(2 pi/N) / 2 the N-gon's area:
    solved for R' by bisection, against the settled run."""
    N, R, EA, p0, gamma = 10, 1.0, 20.0, 1.0, 1.4
    s, c = math.sin(math.pi / N), math.cos(math.pi / N)
    l0, area = 2 * R * s, 0.5 * N * R * R * math.sin(2 * math.pi / N)
    k = EA / l0

    def unbalance(r):
        p = p0 * (area / (0.5 * N * r * r * math.sin(2 * math.pi / N))) ** gamma
        return k * (2 * r * s - l0) - p * r * c

    lo, hi = R, 2 * R
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if unbalance(mid) > 0 else (mid, hi)
    ds = simulate(gas_ring(p0, gamma, 2.0, 40.0))
    radius = np.hypot(ds.x.values[-1], ds.y.values[-1])
    assert lo > 1.01 * R
    assert np.allclose(radius, lo, rtol=1e-9)
    assert np.allclose(ds.spring_force.values[-1], k * (2 * lo * s - l0), rtol=1e-8)


def test_the_energy_balance_of_a_gas_cell_in_free_vibration():
    """Undamped: the gas's work ∫ p dA (in load_work) is −(its stored energy change), read off
    the area of each frame, and kinetic + elastic − load_work stays at 0."""
    ds = simulate(gas_ring(1.0, 1.4, 0.0, 3.0))
    x, y = ds.x.values, ds.y.values
    area = 0.5 * np.sum(x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y, axis=1)
    gas_work = 1.0 * area[0] ** 1.4 * (area**-0.4 - area[0] ** -0.4) / -0.4
    assert np.ptp(area) > 0.1 * area[0]  # it breathes
    assert np.allclose(ds.load_work.values, gas_work, rtol=1e-7, atol=1e-9 * gas_work.max())
    balance = ds.kinetic_energy.values + ds.elastic_energy.values - ds.load_work.values
    assert np.abs(balance).max() < 1e-7 * gas_work.max()


def test_a_gas_in_an_open_chain_is_refused(tmp_path):
    text = PISTON.replace("[bottom, right, top, left]", "[bottom, right, top]")
    (tmp_path / "open.yaml").write_text(text)
    done = fydik_cli("validate", "open.yaml", cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert "gas[0].springs (line 17): the chain does not close" in done.stderr
    (tmp_path / "gap.yaml").write_text(PISTON.replace("[bottom, right, top, left]", "[bottom, top, right, left]"))
    done = fydik_cli("validate", "gap.yaml", cwd=tmp_path)
    assert done.returncode == 2
    assert "gas[0].springs (line 17): the chain is open: spring 1 shares no point with spring 0" in done.stderr


# --- fluid --------------------------------------------------------------------------------


def wall(segments: int, level: float, extra: str = "", gravity: str = "[0, -9.81]") -> str:
    """A held vertical wall of height 1.5 m, bottom to top, with water on its left (x < 0)."""
    return f"""
name: dam
gravity: {gravity}
generators:
  - {{type: beam, name: wall, start: [0, 0], end: [0, 1.5], segments: {segments}, EA: 1.0e6, EI: 1.0e3,
     mass_per_length: 10}}
supports:
  - {{at: wall, fixed: [x, y]}}
fluid:
  - {{springs: wall, density: 1000, level: {level}{extra}}}
solver: {{step: 0.01, end_time: 0.02}}
output: {{every: 1}}
"""


@pytest.mark.parametrize("segments, level", [(4, 1.0), (7, 1.2), (3, 1.5), (5, 0.25)])
def test_a_held_wall_carries_the_hydrostatic_resultant_at_a_third_of_the_depth(segments, level):
    """The supports hold the consistent nodal loads: their resultant is rho g h² / 2 and it acts
    h / 3 above the bottom, exactly for any mesh (the partly wetted spring included: the nodal
    loads integrate the linear pressure exactly, its force and its moment). Gravity is in the
    reactions too (m g down): x only here."""
    ds = simulate(wall(segments, level))
    reaction = ds.reaction_x.values[-1]
    resultant = -reaction.sum()
    assert resultant == pytest.approx(1000 * 9.81 * level**2 / 2, rel=1e-12)
    assert float(-(reaction * ds.y.values[-1]).sum() / resultant) == pytest.approx(level / 3, rel=1e-12)
    dry = ds.y.values[-1] > level + 1.5 / segments + 1e-12  # points whose springs are both above the level
    assert np.all(reaction[dry] == 0.0)


def test_the_fluids_g_and_side():
    """g given instead of the gravity's; side: right with the wall drawn top to bottom is the
    same water on the left of x = 0, pushing towards +x."""
    given = simulate(wall(4, 1.0, ", g: 2.0", gravity="[0, 0]"))
    assert -given.reaction_x.values[-1].sum() == pytest.approx(1000 * 2.0 * 0.5, rel=1e-12)
    other = simulate(wall(4, 1.0, ", side: right"))
    assert -other.reaction_x.values[-1].sum() == pytest.approx(-1000 * 9.81 * 0.5, rel=1e-12)


def test_a_fluid_without_gravity_or_g_is_refused(tmp_path):
    (tmp_path / "dry.yaml").write_text(wall(4, 1.0, gravity="[0, 0]"))
    done = fydik_cli("validate", "dry.yaml", cwd=tmp_path)
    assert done.returncode == 2
    assert "fluid[0] (line 10): the scenario's gravity does not point down" in done.stderr


def test_the_energy_balance_closes_for_a_flexible_wall_under_water():
    """A cantilever wall (clamped at the bottom by the beam's supports) loaded suddenly by
    water up to 2/3 of its height, undamped: the fluid's work is in load_work."""
    text = (
        wall(6, 1.0)
        .replace("supports:\n  - {at: wall, fixed: [x, y]}\n", "")
        .replace("mass_per_length: 10}", "mass_per_length: 10, supports: {start: clamped}}")
    )
    text = text.replace("EA: 1.0e6, EI: 1.0e3", "EA: 1.0e6, EI: 2.0e3").replace("end_time: 0.02", "end_time: 0.5")
    residuals = []
    for step in (1e-4, 5e-5):
        ds = simulate(text, [f"solver.step={step}", "output.every=50", "gravity=[0, 0]", "fluid[0].g=9.81"])
        assert ds.x.values[:, -1].max() > 0.01  # the wall swings
        balance = ds.kinetic_energy.values + ds.elastic_energy.values - ds.load_work.values - ds.support_work.values
        residuals.append(np.abs(balance - balance[0]).max() / np.abs(ds.load_work.values).max())
    assert residuals[-1] < 1e-8, residuals


# --- the stable-step estimate -------------------------------------------------------------


def test_the_stable_step_estimate_bounds_a_soft_balloons_gas_stiffness():
    """A balloon of nearly slack membrane (EA tiny) is held by its gas alone: its highest
    frequency is the gas's, ω² of K = −p ∂²A + (gamma p / A) ∇A ∇A^T (computed here with numpy,
    dense). The estimate bounds it; without the gas term it would not (the springs' bound is
    far below it)."""
    from fydik_cli.compile import compile_scene
    from fydik_cli.stability import highest_frequency

    text = gas_ring(50.0, 1.4, 0.0, 1.0).replace("EA: 20.0", "EA: 1.0e-3")
    compiled = compile_scene(fydik.load_text(text))
    sc = compiled.scene
    n = compiled.n_points
    x, y = compiled.initial_state[:n], compiled.initial_state[n : 2 * n]
    after, before = np.roll(np.arange(n), -1), np.roll(np.arange(n), 1)
    gradient = 0.5 * np.stack([y[after] - y[before], x[before] - x[after]], axis=1).ravel()
    area = 0.5 * np.sum(x * y[after] - x[after] * y)
    hessian = np.zeros((2 * n, 2 * n))
    for k in range(n):  # A = ½ Σ (x_k y_k+1 − x_k+1 y_k)
        hessian[2 * k, 2 * after[k] + 1] += 0.5
        hessian[2 * after[k] + 1, 2 * k] += 0.5
        hessian[2 * k + 1, 2 * after[k]] -= 0.5
        hessian[2 * after[k], 2 * k + 1] -= 0.5
    stiffness = -50.0 * hessian + 1.4 * 50.0 / area * np.outer(gradient, gradient)
    inv_root = 1.0 / np.sqrt(np.repeat(sc.mass, 2))
    omega = math.sqrt(np.linalg.eigvalsh(inv_root[:, None] * stiffness * inv_root[None, :]).max())
    bound = highest_frequency(compiled)
    assert bound >= omega
    assert bound < 3 * omega  # and not wildly above
    without = highest_frequency(
        compile_scene(fydik.load_text(text.split("gas:")[0] + "solver:" + text.split("solver:")[1]))
    )
    assert without < 0.1 * omega


@pytest.mark.parametrize("overrides", [["solver.method=verlet"], ["solver.method=dopri5"], ["solver.threads=2"]])
def test_every_engine_sees_the_pressure_loads(overrides):
    """verlet, dopri5 and the parallel engine settle the pressurised ring (and a gas cell
    inside it) where rk4 does."""
    text = ring(8, 2.0) + "gas:\n  - {springs: ring1, p0: 0.5, gamma: 1.0}\n"
    reference = simulate(text)
    ds = simulate(text, overrides)
    assert np.allclose(ds.spring_force.values[-1], reference.spring_force.values[-1], rtol=1e-7)
    assert reference.spring_force.values[-1].min() > exact_tension(8, 2.0)  # the gas adds to the pressure
