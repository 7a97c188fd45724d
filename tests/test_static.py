"""The static analysis (`solver: {method: static}`, fydik_cli/static.py) against references
independent of the engine: the discrete hanging chain solved by shooting on its two
support forces, the discrete cantilever chain's own equilibrium (test_verification's
Newton solution of the joint moment balance) and the elastica it converges to, and the
statics of the whole structure (the supports carry the loads and weights). Tolerances are
argued from the convergence criterion where they are set.

Every equilibrium is converged to `solver.tolerance` = 1e-9 of the largest force F (the
default): an unbalance r <= 1e-9 F moves a point by at most r / k_min, k_min the least
stiffness of the structure about the equilibrium.
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from scipy.optimize import fsolve

import fydik_cli as fydik

sys.path.insert(0, str(Path(__file__).parent))
from test_verification import (  # noqa: E402
    chain_tip_equilibrium,
    elastica_text,
    elastica_tip,
    observed_order,
    point_index,
    simulate,
)

TOLERANCE = 1e-9


# --- the hanging chain ---------------------------------------------------------------

N_LINKS, SPAN, SAG0, K, MASS, G = 8, 1.0, 0.3, 200.0, 0.05, 9.81


def hanging_chain_text(method: str = "static") -> str:
    """N links of linear springs between two held points, starting on a sine arc (the rest
    lengths are the arc's link lengths), under gravity."""
    lines = ["name: hanging_chain", "points:"]
    for i in range(N_LINKS + 1):
        x, y = SPAN * i / N_LINKS, -SAG0 * math.sin(math.pi * i / N_LINKS)
        fixed = ", fixed: [x, y]" if i in (0, N_LINKS) else ""
        lines.append(f"  - {{id: p{i}, x: {x!r}, y: {y!r}, mass: {MASS}{fixed}}}")
    lines.append("springs:")
    for i in range(N_LINKS):
        lines.append(f"  - {{id: s{i}, points: [p{i}, p{i + 1}], function: {{type: linear, k: {K}}}}}")
    lines.append(f"gravity: [0, {-G}]")
    lines.append(f"solver: {{method: {method}, step: 0.5, end_time: 1}}")
    lines.append("output: {every: 1}")
    return "\n".join(lines) + "\n"


def hanging_chain_reference():
    """The discrete chain's equilibrium, independent of the engine: link i carries the
    tension vector (H, v_i), v_(i+1) = v_i + m g (each interior point's weight), and so
    the length l0_i + |T_i| / k; shooting on the left support's force (H, v_0) until the
    last point lands on the right support. Returns (x, y, tensions)."""
    i = np.arange(N_LINKS + 1)
    x0, y0 = SPAN * i / N_LINKS, -SAG0 * np.sin(np.pi * i / N_LINKS)
    rest = np.hypot(np.diff(x0), np.diff(y0))

    def shape(unknowns):
        h, v0 = unknowns
        v = v0 + MASS * G * np.arange(N_LINKS)
        tension = np.hypot(h, v)
        length = rest + tension / K
        x = np.concatenate([[0.0], np.cumsum(length * h / tension)])
        y = np.concatenate([[0.0], np.cumsum(length * v / tension)])
        return x, y, tension

    def miss(unknowns):
        x, y, _ = shape(unknowns)
        return [x[-1] - SPAN, y[-1]]

    weight = MASS * G * (N_LINKS - 1)
    solution, info, ok, message = fsolve(miss, [weight, -weight / 2], xtol=1e-14, full_output=True)
    assert ok == 1, message
    return shape(solution)


def test_hanging_chain_is_the_discrete_catenary():
    ds = simulate(hanging_chain_text())
    x, y, tension = hanging_chain_reference()
    # every link's tension from statics; k_min about the equilibrium is at least the
    # chain's transverse stiffness ~ H / l ~ 1 N/m here, and F ~ 1 N: 1e-9 m, with margin 10
    assert ds.x.values[-1] == pytest.approx(x, abs=1e-8)
    assert ds.y.values[-1] == pytest.approx(y, abs=1e-8)
    assert ds.spring_force.values[-1] == pytest.approx(tension, abs=1e-8 * K)
    assert np.all(ds.vx.values == 0) and np.all(ds.vy.values == 0)
    assert np.all(ds.kinetic_energy.values == 0) and np.all(ds.damping_dissipation.values == 0)


def test_supports_carry_the_weights_at_every_frame():
    """Σ reactions + Σ weights = 0 at every frame after the first (the initial state is not
    an equilibrium), to the convergence criterion: the unbalance on each free dof is at
    most 1e-9 F, and the sum over the 2 (N - 1) free dofs at most that many times it."""
    ds = simulate(hanging_chain_text())
    scale = float(np.abs(ds.spring_force.values[1:]).max())
    bound = 2 * (N_LINKS - 1) * TOLERANCE * scale
    weights = MASS * G * (N_LINKS + 1)
    assert np.abs(ds.reaction_x.values[1:].sum(axis=1)).max() <= bound
    assert np.abs(ds.reaction_y.values[1:].sum(axis=1) - weights).max() <= bound


# --- the large-deflection cantilever --------------------------------------------------

STATIC = ["solver.method=static", "solver.step=0.1", "solver.end_time=1", "output.every=1"]
"""The elastica scene's load ramps over 1 s: ten load steps to the full load."""


def static_cantilever(N: int, alpha: float):
    return simulate(elastica_text(N), [f"parameters.load_parameter={alpha}", *STATIC])


@pytest.mark.parametrize("alpha", [1.0, 2.0, 5.0])
def test_cantilever_is_the_discrete_chains_equilibrium(alpha):
    """Against the chain's joint moment balance solved by Newton in test_verification: the
    unbalance is <= 1e-9 of the largest force (the couples M / l ~ alpha N) and k_min ~
    EI / L^3 = 1 (N/m), so the tip is within ~1e-9 alpha N; 1e-7 leaves margin."""
    N = 8
    ds = static_cantilever(N, alpha)
    tip = point_index(ds, f"p{N}")
    chain_x, chain_y = chain_tip_equilibrium(N, alpha, "half_segment_joint", 1000.0)
    assert (ds.x.values[-1, tip], ds.y.values[-1, tip]) == pytest.approx((chain_x, chain_y), abs=1e-7)
    # and the load is carried: Σ reaction_y = P at the full load
    assert float(ds.reaction_y.values[-1].sum()) == pytest.approx(alpha, rel=1e-7)


@pytest.mark.parametrize("alpha", [1.0, 2.0, 5.0])
def test_cantilever_converges_to_the_elastica_at_second_order(alpha):
    """Bisshopp & Drucker's elastica (Quart. Appl. Math. 3 (1945) 272; tabulated by
    Mattiasson 1981: for P L^2 / EI = 1, 0.30172 L down and 0.05643 L in), recomputed
    by test_verification's shooting for the extensible links (EA = 1000) that the chain
    converges to: the tip's relative errors at N = 4, 8, 16 fall at second order (the
    clamp's half-segment joint; within 0.15 of 2, as test_verification's dynamic version)."""
    vertical, horizontal, _ = elastica_tip(alpha, 1000.0)
    sizes = [4, 8, 16]
    errors = []
    for N in sizes:
        ds = static_cantilever(N, alpha)
        tip = point_index(ds, f"p{N}")
        errors.append((-ds.y.values[-1, tip] / vertical - 1, (1 - ds.x.values[-1, tip]) / horizontal - 1))
    errors = np.array(errors)
    for column in range(2):
        assert observed_order(1 / np.array(sizes), errors[:, column]) == pytest.approx(2.0, abs=0.15), errors


# --- a step without an equilibrium ------------------------------------------------------

PLASTIC_BAR = """
name: plastic_bar
points:
  - {id: wall, x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {id: end, x: 1, y: 0, mass: 1, fixed: [y]}
springs:
  - {id: bar, points: [wall, end], function: {type: plastic, k: 100, yield_force: 1}}
loads:
  - {point: end, force: [2, 0], time: {type: ramp, duration: 1}}
solver: {method: static, step: 0.1, end_time: 1}
output: {every: 1}
"""


def test_a_load_beyond_the_limit_stops_the_run_with_the_step_and_the_unbalance(tmp_path):
    """A perfectly plastic bar carries at most its yield force 1 N: under load control the
    sixth step (t = 0.6 s, 1.2 N) has no equilibrium. Exit 1,
    the message names the time, the unbalance and the point, and the five frames before it
    (and the initial state) are in the partial file."""
    scenario = tmp_path / "bar.yaml"
    scenario.write_text(PLASTIC_BAR)
    out = tmp_path / "bar.nc"
    done = subprocess.run(
        [sys.executable, "-m", "fydik_cli", "run", str(scenario), "-o", str(out)], capture_output=True, text=True
    )
    assert done.returncode == 1, done.stderr
    assert "no equilibrium at t = 0.6 s (step 6 of 10)" in done.stderr
    assert "on x of point 'end'" in done.stderr
    assert "largest unbalanced force is 0.2 N" in done.stderr
    assert "Traceback" not in done.stderr and not out.exists()
    partial = xr.load_dataset(tmp_path / "bar.partial.nc", decode_times=False)
    assert partial.time.values == pytest.approx([0.0, 0.1, 0.2, 0.3, 0.4, 0.5])
    # below the yield force the bar is elastic: x = 1 + P / k, to the criterion's unbalance
    # 1e-9 x 1 N over k = 100 N/m: 1e-11 m (twice that: the scale is at most 2 N)
    assert partial.x.values[:, 1] == pytest.approx(1 + 2 * partial.time.values / 100, abs=2e-11)


# --- the per-frame counts: iterations and unstable modes ------------------------------


def column_text(N: int = 10, EI: float = 1.0, EA: float = 1.0e4, L: float = 1.0) -> str:
    """A perfect pinned column: N links (EA / l), joints EI / l, pinned at p0, on a roller at
    pN, under an axial end load ramped to 1.3 times the chain's critical load (the
    rigid-link chain's 4 EI / l^2 sin^2(pi / 2N); the links' shortening changes it by
    ~P / EA ~ 1e-3), sampled at 0.5, 0.9, 1.1 and 1.3 of it."""
    l = L / N
    critical = 4 * EI / l**2 * math.sin(math.pi / (2 * N)) ** 2
    lines = ["name: column", "points:"]
    for i in range(N + 1):
        fixed = ", fixed: [x, y]" if i == 0 else (", fixed: [y]" if i == N else "")
        lines.append(f"  - {{id: p{i}, x: {i * l!r}, y: 0.0, mass: 1.0{fixed}}}")
    lines.append("springs:")
    lines += [
        f"  - {{id: s{i}, points: [p{i}, p{i + 1}], function: {{type: linear, k: {EA / l!r}}}}}" for i in range(N)
    ]
    lines.append("rotational_springs:")
    lines += [f"  - {{springs: [s{i}, s{i + 1}], function: {{type: linear, k: {EI / l!r}}}}}" for i in range(N - 1)]
    lines.append("loads:")
    fractions = [0.0, 0.5, 0.9, 1.1, 1.3]
    table = f"{{type: table, times: [0, 1, 2, 3, 4], values: {[f / 1.3 for f in fractions]}}}"
    lines.append(f"  - {{point: p{N}, force: [{-1.3 * critical!r}, 0.0], time: {table}}}")
    lines.append("solver: {method: static, step: 1.0, end_time: 4.0}")
    lines.append("output: {every: 1}")
    return "\n".join(lines) + "\n"


def test_unstable_modes_count_the_tangents_negative_eigenvalues_along_the_path():
    """The perfect column stays straight (nothing breaks its symmetry), a stable
    equilibrium below the critical load and an unstable one, with one negative eigenvalue
    (the first buckling mode), above it; the second mode's load is ~4 times the first."""
    ds = simulate(column_text())
    assert list(ds.unstable_modes.values) == [0, 0, 0, 1, 1]
    assert np.abs(ds.y.values).max() < 1e-12  # straight
    iterations = ds.static_iterations.values
    assert iterations[0] == 0 and np.all((iterations[1:] >= 1) & (iterations[1:] <= 50))


def test_the_static_group_is_written_by_static_runs_only():
    dynamic = simulate(hanging_chain_text("rk4").replace("step: 0.5", "step: 0.01"))
    assert "static_iterations" not in dynamic and "unstable_modes" not in dynamic
    assert "static_iterations" in simulate(hanging_chain_text())


# --- history along the path ---------------------------------------------------------------

HARDENING_BAR = """
name: hardening_bar
points:
  - {id: wall, x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {id: end, x: 1, y: 0, mass: 1, fixed: [y]}
springs:
  - {id: bar, points: [wall, end], function: {type: plastic, k: 100, yield_force: 1, hardening: 20}}
loads:
  - {point: end, force: [2, 0], time: {type: table, times: [0, 1, 2], values: [0, 1, 0]}}
solver: {method: static, step: 0.1, end_time: 2}
output: {every: 1}
"""


def test_plasticity_follows_the_load_path_and_converges_quadratically():
    """A bar with linear hardening (k = 100, F_y = 1, H = 20) loaded to 2 N and unloaded:
    loading, u = P / k below F_y and P / k + (P - F_y) / H above it (the plastic
    elongation alpha = (P - F_y) / H); unloading from 2 N is elastic from the plastic
    elongation 0.05 m, which remains at zero load; the dissipated work is
    F_y alpha + H alpha^2 / 2. Committed once per step, the history follows the path;
    the consistent tangent k H / (k + H) makes each plastic step converge in a few
    iterations (the unloading tangent k needs ~115 to 1e-9). Unbalance <= 1e-9 x 2 N over
    a stiffness >= k H / (k + H) = 16.7 N/m: 1.2e-10 m."""
    ds = simulate(HARDENING_BAR)
    t = ds.time.values
    load = 2 * np.where(t <= 1, t, 2 - t)
    alpha = np.maximum(0.0, (np.maximum.accumulate(load) - 1) / 20)
    expected = 1 + load / 100 + alpha
    assert ds.x.values[:, 1] == pytest.approx(expected, abs=1e-9)
    assert ds.spring_plastic_elongation.values[-1, 0] == pytest.approx(0.05, abs=1e-9)
    a = 0.05
    assert ds.material_dissipation.values[-1] == pytest.approx(1 * a + 20 * a**2 / 2, rel=1e-8)
    assert ds.static_iterations.values.max() <= 4


def test_load_work_is_the_elastic_energy_of_a_linear_bar():
    """The work of the loads is integrated over each step by the trapezoidal rule, exact
    when the force is linear in the displacement over the step: for a linear bar
    (k = 100 N/m) under a ramped end load, load work = elastic energy = k u^2 / 2 at every
    frame, and the held wall does no work. (For a nonlinear path the balance holds only to
    O(step^2): docs/analyses.md; not tested here, as it is not exact.) Displacements within
    1e-9 x 2 N / k = 2e-11 m: energies within P x 2e-11 = 4e-11 J."""
    ds = simulate(PLASTIC_BAR.replace("yield_force: 1", "yield_force: 100").replace("end_time: 1", "end_time: 0.5"))
    u = ds.x.values[:, 1] - 1
    assert ds.elastic_energy.values == pytest.approx(100 * u**2 / 2, abs=1e-10)
    assert ds.load_work.values == pytest.approx(ds.elastic_energy.values, abs=1e-10)
    assert np.all(ds.support_work.values == 0)


def test_a_static_run_stopped_and_resumed_is_the_uninterrupted_one_bit_for_bit(tmp_path):
    """The hardening bar stopped after step 7 (plastic by then) and resumed from its
    checkpoint: the same file as a run without a stop (the state, the committed history
    and the force scale of the path are what a static run carries)."""
    from test_checkpoint import _same, _stop_after

    from fydik_cli import checkpoint as ck
    from fydik_cli.errors import Interrupted

    loaded = fydik.load_text(HARDENING_BAR)
    reference = fydik.run(loaded, tmp_path / "reference.nc").path
    target = tmp_path / "bar.nc"
    settings = ck.settings(loaded.scenario.output, target, "1")
    with pytest.raises(Interrupted):
        fydik.run(loaded, target, progress=_stop_after(7), checkpoint=settings)
    assert "static_peak" in ck.read(settings.path).arrays
    fydik.run(loaded, target, checkpoint=settings, resume=True)
    _same(target, reference)


def test_dynamic_relaxation_finds_the_catenary_from_the_straight_chain():
    """The fallback where Newton finds no step, on its own: from the chain pulled straight
    between its supports (no transverse stiffness at all: a singular tangent), kinetic
    damping reaches the discrete catenary of the shooting reference, to the criterion's
    1e-8 m (as the Newton run above)."""
    from fydik_cli.compile import compile_scene
    from fydik_cli.runner import _Integrator
    from fydik_cli.static import Equilibrium

    compiled = compile_scene(fydik.load_text(hanging_chain_text()))
    integrator = _Integrator(compiled)
    state, n = integrator.state, compiled.n_points
    x, y, _ = hanging_chain_reference()
    state[n : 2 * n] = np.linspace(0.0, 0.0, n)  # straight: every point on the line of the supports
    solver = Equilibrium(compiled, TOLERANCE, 50)
    outcome = solver.relax(0.5, state, integrator.committed, integrator.work)
    assert outcome.converged, outcome
    assert state[:n] == pytest.approx(x, abs=1e-8) and state[n : 2 * n] == pytest.approx(y, abs=1e-8)


# --- what the command line says -------------------------------------------------------------


def test_validate_describes_a_static_run_and_run_warns_of_no_step(tmp_path):
    """The stable-step estimate does not apply: `fydik validate` says so and names the
    load steps and the criterion; `fydik run` prints no step warning even for a step far
    above any explicit method's limit (k = 1e6 N/m on 1 kg: omega = 1e3 rad/s, step 0.1 s)."""
    scenario = tmp_path / "bar.yaml"
    scenario.write_text(PLASTIC_BAR.replace("k: 100, yield_force: 1", "k: 1.0e6, yield_force: 1.0e6"))
    fydik_cli = [sys.executable, "-m", "fydik_cli"]
    validate = subprocess.run([*fydik_cli, "validate", str(scenario)], capture_output=True, text=True)
    assert validate.returncode == 0, validate.stderr
    assert "10 load steps, each an equilibrium by Newton–Raphson" in validate.stdout
    assert "stability: no time step limit (static equilibria, no dynamics)" in validate.stdout
    done = subprocess.run(
        [*fydik_cli, "run", str(scenario), "-o", str(tmp_path / "bar.nc")], capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    assert "stable" not in done.stderr + done.stdout and "warning" not in (done.stderr + done.stdout).lower()


def test_the_accuracy_study_refuses_the_static_method(tmp_path):
    scenario = tmp_path / "bar.yaml"
    scenario.write_text(PLASTIC_BAR)
    done = subprocess.run(
        [sys.executable, "-m", "fydik_cli", "accuracy", str(scenario), "--methods", "rk4,static"],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2 and "unknown method static" in done.stderr + done.stdout
