"""History-dependent laws: brittle fracture, softening damage, plasticity, one-sided springs.

The references are the laws' own closed forms (engine/history.py, scenario/laws.py): the
work done on an element along any path equals what it stores plus what it dissipated,
a brittle spring breaks at its limit and releases k·l²/2, a softening bar dissipates its
fracture energy, a plastic spring its plastic work. Quadratures of the work are first
order where the force jumps or kinks, so their tolerances are a few steps' worth of
F·du, stated at each assertion.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import fydik_cli as fydik
from fydik_cli.compile import compile_scene
from fydik_cli.engine import codes
from fydik_cli.engine.history import dissipated_energy, response, stored_energy
from fydik_cli.engine.parallel import advance_parallel
from fydik_cli.engine.scene import new_frames
from fydik_cli.engine.stepper import advance, allocate_work
from fydik_cli.runner import run
from fydik_cli.scenario import load_text
from fydik_cli.solvers import METHODS


def law_pool(text: str):
    """(kind, pool, start) of the single spring's law in a one-spring scenario."""
    loaded = load_text(two_points(text, "{type: ramp, start: 0, duration: 1, amplitude: 0}"))
    sc = compile_scene(loaded).scene
    return int(sc.spring_law[0]), sc.law_pool, int(sc.spring_start[0])


def two_points(law: str, motion: str, step: float = 1e-3, end: float = 1.0, method: str = "rk4", every: int = 1) -> str:
    """A spring a–b of length 1 along x with point b driven by x(t) = 1 + u(t); both points
    prescribed, so the support does all the work: ∫F du."""
    return f"""
name: bar
points:
  - {{id: a, x: 0, y: 0, mass: 1, fixed: [x, y]}}
  - {{id: b, x: 1, y: 0, mass: 1, fixed: [y], prescribed: {{x: {motion}}}}}
springs:
  - {{points: [a, b], function: {law}}}
solver: {{method: {method}, step: {step}, end_time: {end}}}
output: {{every: {every}}}
"""


def walk(kind, pool, start, path):
    """Drive one element along the elongations `path`, committing at every point; returns
    the forces, the trapezoidal work ∫F dx, and the final (stored, dissipated) energies."""
    s0 = s1 = 0.0
    broken = 0.0
    forces = []
    for x in path:
        if broken:
            forces.append(0.0)
            continue
        f, s0, s1, _, broken = response(kind, pool, start, x, s0, s1)
        forces.append(f)
    forces = np.array(forces)
    work = float(np.sum(0.5 * (forces[1:] + forces[:-1]) * np.diff(path)))
    return (
        forces,
        work,
        stored_energy(kind, pool, start, path[-1], s0, s1, broken),
        dissipated_energy(kind, pool, start, s0, s1, broken),
    )


LAWS = {
    "brittle": "{type: brittle, k: 1000, tension_limit: 0.01, compression_strength: 20}",
    "softening_linear": "{type: softening, k: 1000, limit: 0.01, fracture_energy: 0.2}",
    "softening_exponential": "{type: softening, k: 1000, strength: 10, fracture_energy: 0.2, softening: exponential}",
    "softening_symmetric": "{type: softening, k: 1000, limit: 0.01, fracture_energy: 0.2, symmetric: true}",
    "plastic": "{type: plastic, k: 1000, yield_force: 5, hardening: 200}",
    "perfectly_plastic": "{type: plastic, k: 1000, yield_force: 5}",
}


@pytest.mark.parametrize("name", LAWS)
def test_work_along_any_path_is_stored_plus_dissipated(name):
    """Loading, unloading into compression, reloading past the peak and back: the work
    done on the element equals its stored energy plus the energy it dissipated (the
    trapezoidal rule on increments dx = 1e-6: a jump of the force (a break) costs up to
    F·dx/2 = 1e-5 J with F <= 20 N, a kink only O(k dx²))."""
    kind, pool, start = law_pool(LAWS[name])
    legs = [0.0, 0.015, -0.012, 0.03, 0.0, 0.06, 0.02]
    path = np.concatenate([np.linspace(a, b, int(abs(b - a) / 1e-6) + 1)[1:] for a, b in zip(legs, legs[1:])])
    path = np.concatenate([[0.0], path])
    _, work, stored, dissipated = walk(kind, pool, start, path)
    assert dissipated > 0.0
    assert work == pytest.approx(stored + dissipated, abs=1e-5)


def test_brittle_force_and_break():
    kind, pool, start = law_pool(LAWS["brittle"])
    assert response(kind, pool, start, 0.009, 0.0, 0.0)[0] == pytest.approx(9.0)
    assert response(kind, pool, start, 0.0101, 0.0, 0.0)[4] == 1.0  # beyond the tension limit
    assert response(kind, pool, start, -0.0199, 0.0, 0.0)[0] == pytest.approx(-19.9)  # strength 20 N: limit 0.02
    assert response(kind, pool, start, -0.0201, 0.0, 0.0)[4] == 1.0
    assert dissipated_energy(kind, pool, start, 0.01, 0.0, 1.0) == pytest.approx(0.05)  # k l²/2


def test_softening_envelope_and_secant_unloading():
    kind, pool, start = law_pool(LAWS["softening_linear"])
    u_f = 2 * 0.2 / (1000 * 0.01)  # G = F_p u_f / 2
    # on the envelope: F falls linearly from 10 N at the peak to 0 at u_f
    kappa = 0.02
    force, s0, *_ = response(kind, pool, start, kappa, 0.0, 0.0)
    assert force == pytest.approx(10 * (u_f - kappa) / (u_f - 0.01))
    # unloading from kappa goes along the secant through the origin, the damage stays
    f_half, s0_after, _, active, _ = response(kind, pool, start, kappa / 2, s0, 0.0)
    assert f_half == pytest.approx(force / 2) and s0_after == s0 and active == 0.0
    # compression after damage: the crack closes, full stiffness
    assert response(kind, pool, start, -0.001, s0, 0.0)[0] == pytest.approx(-1.0)
    # the whole curve: fracture energy
    assert response(kind, pool, start, u_f * 1.0001, s0, 0.0)[4] == 1.0
    assert dissipated_energy(kind, pool, start, u_f * 1.0001, 0.0, 1.0) == pytest.approx(0.2)


def test_tension_and_compression_only_with_gap():
    kind, pool, start = law_pool("{type: tension_only, k: 100, gap: 0.01}")
    from fydik_cli.engine.laws import law_energy, law_value

    assert law_value(kind, pool, start, 0.005) == 0.0
    assert law_value(kind, pool, start, 0.03) == pytest.approx(2.0)
    assert law_value(kind, pool, start, -0.5) == 0.0
    assert law_energy(kind, pool, start, 0.03) == pytest.approx(0.5 * 100 * 0.02**2)
    kind, pool, start = law_pool("{type: compression_only, k: 100, gap: 0.01}")
    assert law_value(kind, pool, start, -0.005) == 0.0
    assert law_value(kind, pool, start, -0.03) == pytest.approx(-2.0)
    assert law_value(kind, pool, start, 0.5) == 0.0
    assert law_energy(kind, pool, start, -0.03) == pytest.approx(0.5 * 100 * 0.02**2)


# --- through the engine -------------------------------------------------------------

SMOOTH = "{{type: harmonic, frequency: {f}, amplitude: {a}, phase: -1.5707963267948966, offset: {a}}}"
"""u(t) = a (1 − cos 2π f t): starts at rest (no velocity jump at t = 0)."""


def smooth_pull(amplitude: float, end: float = 1.0) -> str:
    return SMOOTH.format(f=0.5 / end, a=amplitude / 2)  # from 0 to `amplitude` over the run


@pytest.mark.parametrize("method", ["euler", "heun", "rk4", "verlet", "dopri5"])
def test_a_brittle_spring_breaks_exactly_at_its_limit_and_releases_its_energy(method):
    h = 1e-3
    ds = fydik.simulate(load_text(two_points(LAWS["brittle"], smooth_pull(0.02), step=h, method=method)))
    u = ds.x.values[:, 1] - 1.0
    t = ds.time.values
    # the event is at the first accepted state past the limit, for every method
    first = int(np.argmax(u > 0.01))
    assert ds.event_kind.values.tolist() == [2]  # one break
    assert ds.event_time.values[0] == pytest.approx(t[first], abs=1e-12)
    # force k·u up to the limit, 0 after; damage 0 then 1
    force = ds.spring_force.values[:, 0]
    np.testing.assert_allclose(force[:first], 1000 * u[:first], rtol=1e-12, atol=1e-12)
    assert np.all(force[first:] == 0.0)
    assert np.all(ds.spring_damage.values[first:, 0] == 1.0) and np.all(ds.spring_damage.values[:first, 0] == 0.0)
    # released: k l²/2 = 0.05 J exactly; the support did that work up to one step of F·du
    # (the force drops somewhere within the step that crosses the limit)
    assert ds.material_dissipation.values[-1] == pytest.approx(0.05, rel=1e-12)
    step_work = 10.0 * (u[first] - u[first - 1])
    assert abs(ds.support_work.values[-1] - 0.05) <= step_work
    assert ds.elastic_energy.values[-1] == 0.0


@pytest.mark.parametrize("shape", ["linear", "exponential"])
def test_a_softening_bar_dissipates_its_fracture_energy(shape):
    """Displacement control to 3 u_f: the work the support does equals G (0.2 J) up to the
    quadrature error at the two kinks (peak, full break): a few h·F·u' ~ 1e-4 J."""
    law = f"{{type: softening, k: 1000, limit: 0.01, fracture_energy: 0.2, softening: {shape}}}"
    u_f = 0.04
    end = 2.0
    pull = smooth_pull(3 * u_f if shape == "linear" else 12 * u_f, end)
    ds = fydik.simulate(load_text(two_points(law, pull, step=1e-3, end=end)))
    assert ds.event_kind.values.tolist() == [1, 2]  # damage starts (yield), then the break
    assert ds.material_dissipation.values[-1] == pytest.approx(0.2, rel=1e-5)
    assert ds.support_work.values[-1] == pytest.approx(0.2, abs=3e-4)
    # on the softening branch the force follows the envelope
    u = ds.x.values[:, 1] - 1.0
    force = ds.spring_force.values[:, 0]
    beyond = (u > 0.011) & (u < 0.99 * u_f) if shape == "linear" else (u > 0.011) & (u < 0.1)
    envelope = 10 * (u_f - u) / (u_f - 0.01) if shape == "linear" else 10 * np.exp(-(u - 0.01) / 0.015)
    np.testing.assert_allclose(force[beyond], envelope[beyond], rtol=1e-9)


def test_softening_unloads_and_reloads_along_the_damaged_secant():
    """Pull past the peak, back to 0, and out again: no dissipation while unloading or
    reloading below the damaged envelope; events yield, unload, yield (reloading reaches
    the envelope again), then the break."""
    law = "{type: softening, k: 1000, limit: 0.01, fracture_energy: 0.2}"
    table = "{type: table, times: [0, 1, 2, 3], values: [0, 0.02, 0.0, 0.05]}"
    ds = fydik.simulate(load_text(two_points(law, table, step=1e-3, end=3.0)))
    assert ds.event_kind.values.tolist() == [1, 3, 1, 2]
    t = ds.time.values
    u = ds.x.values[:, 1] - 1.0
    force = ds.spring_force.values[:, 0]
    unloading = (t > 1.001) & (t < 2.0)
    secant = force[np.argmin(abs(t - 1.0))] / 0.02
    np.testing.assert_allclose(force[unloading], secant * u[unloading], rtol=1e-9, atol=1e-12)
    dissipated = ds.material_dissipation.values
    assert np.ptp(dissipated[unloading]) == 0.0
    assert ds.spring_damage.values[np.argmin(abs(t - 1.5)), 0] == pytest.approx(1 - secant / 1000)


def test_plastic_spring_cycles_dissipate_their_plastic_work():
    """Two cycles of u = 2 u_y sin(πt) with hardening: yield and unload in turn (twice per
    cycle); the work of the support equals stored + F_y α + H α²/2. The motion is smooth,
    so RK4 integrates the support power to the kinks' error at yield, O(k (u' h)²) ~ 1e-7 J."""
    law = LAWS["plastic"]
    motion = "{type: harmonic, frequency: 0.5, amplitude: 0.01}"
    ds = fydik.simulate(load_text(two_points(law, motion, step=1e-3, end=4.0)))
    assert ds.event_kind.values.tolist() == [1, 3] * 4
    work = ds.support_work.values[-1]
    stored, dissipated = ds.elastic_energy.values[-1], ds.material_dissipation.values[-1]
    assert dissipated > 0.05
    assert work == pytest.approx(stored + dissipated, abs=1e-6)
    plastic = ds.spring_plastic_elongation.values[:, 0]
    u = ds.x.values[:, 1] - 1.0
    np.testing.assert_allclose(ds.spring_force.values[:, 0], 1000 * (u - plastic), rtol=1e-9, atol=1e-9)


def test_plastic_hinge_holds_its_yield_moment():
    """A rotational spring with a perfectly plastic law (M_y = 2 N·m) turned slowly past
    yield: the moment is k·phi up to M_y and then stays at M_y; the plastic rotation is
    phi − M_y/k."""
    text = """
name: hinge
points:
  - {id: i, x: -1, y: 0, mass: 1, fixed: [x, y]}
  - {id: j, x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {id: k, x: 1, y: 0, mass: 1, fixed: [x], prescribed: {y: HINGE_PULL}}
springs:
  - {points: [i, j], function: {type: linear, k: 1e6}}
  - {points: [j, k], function: {type: tension_only, k: 1e6}}
rotational_springs:
  - {points: [i, j, k], function: {type: plastic, k: 100, yield_force: 2}}
solver: {method: rk4, step: 1.0e-3, end_time: 1.0}
output: {every: 10}
"""
    ds = fydik.simulate(load_text(text.replace("HINGE_PULL", smooth_pull(0.2))))
    rotation, moment = ds.rotation.values[:, 0], ds.moment.values[:, 0]
    elastic = rotation < 0.02
    np.testing.assert_allclose(moment[elastic], 100 * rotation[elastic], rtol=1e-9, atol=1e-12)
    assert np.all(moment <= 2.0 + 1e-12)
    plastic = rotation > 0.021
    np.testing.assert_allclose(moment[plastic], 2.0, rtol=1e-12)
    np.testing.assert_allclose(ds.rotational_plastic_rotation.values[plastic, 0], rotation[plastic] - 0.02, rtol=1e-9)
    assert ds.event_kind.values.tolist() == [1] and ds.event_element_type.values.tolist() == [1]


def test_dynamic_break_under_a_sudden_load_at_the_predicted_time():
    """A mass on a brittle spring, loaded suddenly by 1.5 × its strength: x(t) = F/k (1 −
    cos ωt) until it breaks at cos ωt_b = 1 − k l/F. The event is within one step of t_b;
    afterwards the energy balance (with the released k l²/2) still closes to a step's F·dx."""
    text = """
name: snap
points:
  - {id: a, x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {id: b, x: 1, y: 0, mass: 2, fixed: [y]}
springs:
  - {points: [a, b], function: {type: brittle, k: 800, tension_strength: 4}}
loads:
  - {point: b, force: [6, 0]}
solver: {method: rk4, step: 1.0e-4, end_time: 0.2}
output: {every: 1}
"""
    ds = fydik.simulate(load_text(text))
    omega = math.sqrt(800 / 2)
    t_break = math.acos(1 - 800 * 0.005 / 6) / omega
    assert ds.event_time.values.tolist() == [pytest.approx(t_break, abs=1e-4)]
    residual = (ds.kinetic_energy + ds.elastic_energy + ds.material_dissipation - ds.load_work).values
    assert abs(residual[-1] - residual[0]) <= 4 * 1e-4 * 6 * 0.5  # one step of F·v, F = 4 N, v < 0.5 m/s


def lattice_text(nx=8, ny=4, law="{type: softening, k: 2000, limit: 0.002, fracture_energy: 0.01}", pull=0.05):
    points, springs = [], []
    for j in range(ny):
        for i in range(nx):
            extra = ""
            if i == 0:
                extra = ", fixed: [x, y]"
            elif i == nx - 1:
                extra = f", fixed: [y], prescribed: {{x: {{type: ramp, start: 0, duration: 0.5, amplitude: {pull}}}}}"
            points.append(
                f"  - {{id: p{i}_{j}, x: {0.1 * i}, y: {0.1 * j + 0.0003 * ((i * 7 + j * 3) % 5)}, mass: 0.01{extra}}}"
            )
    for j in range(ny):
        for i in range(nx):
            if i + 1 < nx:
                springs.append(f"  - {{points: [p{i}_{j}, p{i + 1}_{j}], function: weak}}")
            if j + 1 < ny:
                springs.append(f"  - {{points: [p{i}_{j}, p{i}_{j + 1}], function: stiff}}")
            if i + 1 < nx and j + 1 < ny:
                springs.append(f"  - {{points: [p{i}_{j}, p{i + 1}_{j + 1}], function: weak}}")
    return f"""
name: notched
functions:
  weak: {law}
  stiff: {{type: linear, k: 2000}}
points:
{chr(10).join(points)}
springs:
{chr(10).join(springs)}
damping: {{c: 20}}
solver: {{method: rk4, step: 2.0e-4, end_time: 0.6}}
output: {{every: 50}}
"""


def test_broken_springs_leave_the_force_loops_and_the_balance_closes(tmp_path):
    """A damped lattice pulled apart: springs break, each break leaves the live list
    (they cost nothing afterwards), the event list has one break per broken spring, and
    the energy balance with the dissipated energy closes to the integration error."""
    loaded = load_text(lattice_text())
    result = run(loaded, tmp_path / "lattice.nc")
    ds = fydik.open_result(result.path)
    sc = result.compiled.scene
    breaks = int((ds.event_kind.values == 2).sum())
    assert breaks > 0
    assert sc.hist_counts[0] == sc.spring_history.shape[0] - breaks
    assert int((ds.spring_damage.values[-1] == 1.0).sum()) == breaks
    residual = (
        ds.kinetic_energy
        + ds.elastic_energy
        + ds.damping_dissipation
        + ds.material_dissipation
        - ds.load_work
        - ds.support_work
    ).values
    scale = float(ds.support_work.values.max())
    assert abs(residual[-1] - residual[0]) <= 0.02 * scale  # first-order error at each break, ~1 %


def test_parallel_engine_with_history_matches_serial():
    loaded = load_text(lattice_text())
    serial, parallel = compile_scene(loaded), compile_scene(loaded, threads=2)
    tableau = METHODS["rk4"]
    finals = []
    for compiled, fn in ((serial, advance), (parallel, advance_parallel)):
        state, committed = compiled.initial_state.copy(), compiled.initial_angles.copy()
        work, stages = allocate_work(state.size, compiled.n_points, committed.size, tableau.stages)
        frames = new_frames(2)
        h = compiled.step
        n = compiled.total_steps
        done = 0
        while done < n:  # the event buffer may stop a block early
            status, taken, _, _ = fn(
                compiled.scene,
                tableau.a,
                tableau.b,
                tableau.c,
                state,
                committed,
                work,
                stages,
                done,
                n - done,
                h,
                compiled.end_time,
                n,
                n,
                frames,
                0,
            )
            assert status in (codes.OK, codes.EVENTS_FULL)
            compiled.scene.hist_counts[2] = 0
            done += taken
        finals.append((state, compiled.scene))
    (s1, sc1), (s2, sc2) = finals
    np.testing.assert_allclose(s2, s1, rtol=0, atol=1e-9 * np.abs(s1).max())
    assert sc1.hist_counts.tolist() == sc2.hist_counts.tolist()
    np.testing.assert_allclose(sc2.spring_history, sc1.spring_history, rtol=1e-8, atol=1e-12)


def test_history_is_committed_only_at_accepted_states():
    """RK4's last stage of the step 0.48 → 0.49 is already past the limit (its trial force
    is 0), but the history changes only at the accepted state t = 0.49: the break is
    recorded there, not in the step before."""
    law = "{type: brittle, k: 1000, tension_limit: 0.01}"
    ramp = "{type: ramp, start: 0, duration: 1, amplitude: 0.0205}"
    ds = fydik.simulate(load_text(two_points(law, ramp, step=0.01, end=1.0)))
    # u = 0.0205 t: u > 0.01 first at t = 0.49 (0.010045); u(0.48) = 0.00984
    assert ds.event_time.values.tolist() == [pytest.approx(0.49)]


def test_run_summary_counts_broken_elements(tmp_path):
    from typer.testing import CliRunner

    from fydik_cli.cli import app

    scenario = tmp_path / "bar.yaml"
    scenario.write_text(two_points(LAWS["brittle"], smooth_pull(0.02)))
    result = CliRunner().invoke(app, ["run", str(scenario), "-o", str(tmp_path / "bar.nc")])
    assert result.exit_code == 0, result.output
    assert "history: 1 of 1 springs with history-dependent laws broken" in result.output
