"""The methods beyond the paper: velocity Verlet and the adaptive Dormand–Prince 5(4).

Every reference is independent of the engine: the exact linear map of a method on the
oscillator (from its formulas, not from a run), the order conditions of Butcher's theory,
a much finer RK4 run of the nonlinear chain for observed orders (the same chain and
reference as tests/test_dynamics.py), and invariants (energy, rest angles of a spinning
ring). Tolerances are justified where they are set.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

import fydik_cli as fydik
from fydik_cli.compile import compile_scene
from fydik_cli.runner import Frames, _Integrator
from fydik_cli.solvers import METHODS, Tableau, order_defects, rooted_trees
from fydik_cli.stability import verlet_matrix

sys.path.insert(0, str(Path(__file__).parent))
from test_dynamics import (  # noqa: E402
    AMPLITUDE,
    CHAIN,
    CONSERVATIVE,
    FRAMES,
    L0,
    OMEGA,
    OSCILLATOR,
    PERIOD,
    balance_residual,
    energy_drift,
    log2_slope,
    ring_text,
    simulate,
    trajectory,
)

LOOSE = ["solver.rtol=1e6", "solver.atol=1e6"]  # dopri5 never rejects: a fixed-step 5th-order method


def run(text_or_path, overrides=()):
    """Run and return (RunResult, dataset)."""
    import tempfile

    import xarray as xr

    loaded = (
        fydik.load_file(text_or_path, list(overrides))
        if isinstance(text_or_path, Path)
        else fydik.load_text(text_or_path, list(overrides))
    )
    with tempfile.TemporaryDirectory() as folder:
        result = fydik.run(loaded, Path(folder) / "out.nc")
        return result, xr.load_dataset(result.path, decode_times=False)


# --- the tableaus check themselves ---------------------------------------------------


def test_rooted_trees_are_counted_right():
    """1, 1, 2, 4, 9, 20 rooted trees of orders 1 … 6 (OEIS A000081): one order condition each."""
    assert [len(rooted_trees(p)) for p in range(1, 7)] == [1, 1, 2, 4, 9, 20]


@pytest.mark.parametrize("name", [n for n, m in METHODS.items() if isinstance(m, Tableau)])
def test_every_tableau_has_exactly_its_order(name):
    """All conditions up to the stated order hold to round-off; some condition of the next
    order fails (so the stated order is the true one, not an understatement)."""
    m = METHODS[name]
    assert max(abs(d) for _, d in order_defects(m.a, m.b, m.order)) < 1e-14
    assert max(abs(d) for _, d in order_defects(m.a, m.b, m.order + 1)) > 1e-6
    if m.b_error is not None:
        assert max(abs(d) for _, d in order_defects(m.a, m.b_error, m.error_order)) < 1e-14
        assert max(abs(d) for _, d in order_defects(m.a, m.b_error, m.error_order + 1)) > 1e-6


def test_dormand_prince_is_fsal_and_its_error_weights_sum_to_zero():
    m = METHODS["dopri5"]
    assert m.fsal and m.kind == "adaptive" and m.evaluations_per_step == 6
    np.testing.assert_array_equal(m.a[-1], m.b)
    assert abs(m.error_weights.sum()) < 1e-15  # b and b^ both sum to 1


def test_a_broken_tableau_is_refused():
    m = METHODS["dopri5"]
    a = m.a.copy()
    a[3, 1] += 1e-3
    a[3, 0] -= 1e-3  # row sums (c) still right: only the order conditions can tell
    with pytest.raises(ValueError, match="order condition"):
        Tableau("broken", 5, a, m.b, m.c, "", b_error=m.b_error, error_order=4, fsal=True)
    with pytest.raises(ValueError, match="not of order 5"):
        Tableau("wrong-order", 5, METHODS["rk4"].a, METHODS["rk4"].b, METHODS["rk4"].c, "")


# --- velocity Verlet ----------------------------------------------------------------


def test_verlet_on_the_oscillator_is_its_exact_linear_map():
    """Velocity Verlet on u'' = -omega^2 u is u_{n+1} = M u_n with
    M = [[1 - y^2/2, h], [-omega^2 h (1 - y^2/4), 1 - y^2/2]], y = omega h; the engine must
    reproduce M^n to round-off (500 steps: ~1e-13; 1e-11 leaves room and is 1e6 below
    the method's error here)."""
    h = PERIOD / 100
    y = OMEGA * h
    ds = simulate(OSCILLATOR, ["solver.method=verlet", f"solver.step={h!r}", "output.every=1"])
    step = np.array([[1 - y * y / 2, h], [-(OMEGA**2) * h * (1 - y * y / 4), 1 - y * y / 2]])
    expected = [np.array([AMPLITUDE, 0.0])]
    for _ in range(ds.time.size - 1):
        expected.append(step @ expected[-1])
    expected = np.array(expected)
    np.testing.assert_allclose(ds.x.values[:, 1] - L0, expected[:, 0], rtol=0, atol=1e-11 * AMPLITUDE)
    np.testing.assert_allclose(ds.vx.values[:, 1], expected[:, 1], rtol=0, atol=1e-11 * AMPLITUDE * OMEGA)


def test_damped_verlet_is_the_documented_scheme():
    """With damping the engine's Verlet evaluates the new acceleration at the predicted
    velocity v* = v + h a: on u'' = -omega^2 u - c u' it is exactly the linear map of
    (u, v, a) that stability.verlet_matrix writes down from engine/verlet.py's docstring.
    (This pins the damping treatment, and with it the stability estimate built on it.)"""
    h, c = PERIOD / 50, 0.8
    ds = simulate(
        OSCILLATOR, ["solver.method=verlet", f"solver.step={h!r}", "output.every=1", f"points[mass].damping={{c: {c}}}"]
    )
    step = verlet_matrix(h, OMEGA, c)
    expected = [np.array([AMPLITUDE, 0.0, -(OMEGA**2) * AMPLITUDE])]
    for _ in range(ds.time.size - 1):
        expected.append(step @ expected[-1])
    expected = np.array(expected)
    np.testing.assert_allclose(ds.x.values[:, 1] - L0, expected[:, 0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(ds.vx.values[:, 1], expected[:, 1], rtol=0, atol=1e-11)


def test_verlet_energy_error_stays_bounded_over_many_periods():
    """Symplectic: on the oscillator Verlet conserves a modified energy, so the true
    energy only oscillates, by at most (omega h)^2 / 4 relative (from the invariant
    v^2 + omega^2 (1 - y^2/4) u^2 of M), and does not drift: the worst error of the last
    tenth of 200 periods is no larger than that of the first tenth."""
    h = PERIOD / 30
    y = OMEGA * h
    ds = simulate(OSCILLATOR, ["solver.method=verlet", f"solver.step={h!r}", "solver.end_time=200", "output.every=1"])
    energy = ds.kinetic_energy.values + ds.elastic_energy.values
    error = np.abs(energy / energy[0] - 1)
    assert error.max() <= y * y / 4 * 1.001
    tenth = error.size // 10
    assert error[-tenth:].max() <= 1.01 * error[:tenth].max()
    # the contrast that makes this a test: RK4 at the same step drifts, losing y^6/72 of
    # its energy per step (|R(iy)|^2 = 1 - y^6/72 + ...), so its error grows tenfold from
    # a tenth of the run to the end
    rk4 = simulate(OSCILLATOR, [f"solver.step={h!r}", "solver.end_time=200", "output.every=30"])
    rk4_error = np.abs((rk4.kinetic_energy.values + rk4.elastic_energy.values) / energy[0] - 1)
    assert rk4_error[-1] > 9 * rk4_error[rk4_error.size // 10]
    assert rk4_error[-1] == pytest.approx(1 - (1 - y**6 / 72 + y**8 / 576) ** 6000, rel=0.01)


@pytest.fixture(scope="module")
def chain_references():
    """RK4 at h = 2.5e-5 (as in test_dynamics): its error, ~1e-12, is far below every
    error measured here (>= 1e-9)."""
    full = simulate(CHAIN, ["solver.step=2.5e-5", FRAMES])
    conservative = simulate(CHAIN, CONSERVATIVE + ["solver.step=2.5e-5", FRAMES])
    return {
        "damped": (full.time.values, trajectory(full)),
        "undamped": (conservative.time.values, trajectory(conservative)),
    }


def observed_order(method, base, reference, overrides):
    ref_time, ref = reference
    steps = [base / 2**i for i in range(3)]
    errors = []
    for h in steps:
        ds = simulate(CHAIN, list(overrides) + [f"solver.method={method}", f"solver.step={h!r}", FRAMES])
        assert np.allclose(ds.time.values, ref_time, atol=1e-12)
        errors.append(np.abs(trajectory(ds) - ref).max())
    return log2_slope(steps, errors), errors


@pytest.mark.parametrize("variant", ["undamped", "damped"])
def test_verlet_is_of_order_2_with_and_without_damping(variant, chain_references):
    """The nonlinear chain of test_dynamics: undamped (fixed support only) and with
    everything (linear + cubic damping, gravity, a harmonic load, prescribed x and vy).
    Measured slopes 2.00-2.02 over h = 1e-3 … 2.5e-4 for both; +-0.15 allows the O(h)
    correction, while the naive damping treatment (the half-step velocity v_half in the
    damping force, an O(h) error in a) would drop the damped variant to order 1."""
    overrides = CONSERVATIVE if variant == "undamped" else []
    order, errors = observed_order("verlet", 1e-3, chain_references[variant], overrides)
    assert abs(order - 2) < 0.15, (errors, order)


def test_verlet_energy_balance_closes_to_order_2():
    """Damping, loads and prescribed motion: the work integrals (trapezoidal in the
    powers of the two evaluations) close the balance to O(h^2) like the motion. Measured
    slope ~2 (invariants may converge faster, as in test_dynamics: allow up to 3.5)."""
    steps = [1e-3 / 2**i for i in range(3)]
    residual = [
        float(
            np.abs(
                balance_residual(simulate(CHAIN, ["solver.method=verlet", f"solver.step={h!r}", "output.every=5"]))
            ).max()
        )
        for h in steps
    ]
    order = log2_slope(steps, residual)
    assert 1.7 < order < 3.5, (residual, order)


def test_verlet_undamped_chain_energy_is_bounded():
    """No secular drift on the nonlinear conservative chain either: the drift over the
    second half of the run is no larger than over the first (up to 10 %)."""
    ds = simulate(
        CHAIN, CONSERVATIVE + ["solver.method=verlet", "solver.step=1e-3", "solver.end_time=4", "output.every=5"]
    )
    total = ds.kinetic_energy.values + ds.elastic_energy.values
    half = total.size // 2
    first, second = np.abs(total[:half] - total[0]).max(), np.abs(total[half:] - total[0]).max()
    assert second <= 1.1 * first
    assert energy_drift(ds) < 1e-3 * total[0]


@pytest.mark.parametrize("method", ["verlet", "dopri5"])
def test_spinning_ring_commits_history_once_per_accepted_step(method):
    """Three turns of a spinning ring (every bend's accumulated angle sweeps past 2 pi
    repeatedly): the bends stay at their rest angles to round-off. A history committed
    from a trial stage or a rejected step would show as a spurious whole turn (2 pi);
    dopri5 starts at a step the error control must reject several times."""
    text = ring_text(12, "forward", omega=2 * math.pi)
    overrides = [f"solver.method={method}"]
    if method == "dopri5":
        overrides += ["solver.step=0.05", "output.every=1", "solver.rtol=1e-8", "solver.atol=1e-10"]
    result, ds = run(text, overrides)
    assert np.abs(ds.rotation.values).max() < 1e-6
    if method == "dopri5":
        assert result.rejected > 0 and result.accepted > ds.time.size


# --- Dormand–Prince 5(4) ------------------------------------------------------------


def test_dopri5_at_a_fixed_step_is_of_order_5(chain_references):
    """With tolerances so loose that no step is rejected, every step is the nominal one:
    the propagated 5th-order solution must converge at order 5 (measured 4.98-5.01 over
    h = 2.5e-3 … 6.25e-4; errors 1e-6 … 1e-9, well above the reference's)."""
    order, errors = observed_order("dopri5", 2.5e-3, chain_references["damped"], LOOSE)
    assert abs(order - 5) < 0.3, (errors, order)


def test_dopri5_error_is_proportional_to_the_tolerance(chain_references):
    """Error per step ~ tol makes the global error ∝ tol (Hairer–Nørsett–Wanner I, II.4):
    measured slope 0.95 of log(error) on log(tol) over tol = 1e-6 … 1e-9, and the step
    count grows like tol^(-1/5) (a 5(4) pair: h ~ tol^(1/5)), measured -0.19."""
    ref_time, ref = chain_references["damped"]
    tolerances = [1e-6, 1e-7, 1e-8, 1e-9]
    errors, accepted = [], []
    for tol in tolerances:
        result, ds = run(
            CHAIN, ["solver.method=dopri5", "solver.step=1e-2", FRAMES, f"solver.rtol={tol}", f"solver.atol={tol}"]
        )
        assert np.allclose(ds.time.values, ref_time, atol=1e-12)
        errors.append(np.abs(trajectory(ds) - ref).max())
        accepted.append(result.accepted)
        assert errors[-1] < 100 * tol  # measured 42-61 tol: error accumulates over the run
    slope = np.polyfit(np.log10(tolerances), np.log10(errors), 1)[0]
    assert 0.8 < slope < 1.1, (errors, slope)
    step_slope = np.polyfit(np.log10(tolerances), np.log10(accepted), 1)[0]
    assert -0.25 < step_slope < -0.15, (accepted, step_slope)


def test_dopri5_frames_are_at_the_output_times_and_counts_are_recorded():
    """Frames at t = k * every * step exactly (the integrator steps onto them), the last at
    end_time; accepted and rejected counts in the result and in the file."""
    result, ds = run(OSCILLATOR, ["solver.method=dopri5", "solver.step=0.03", "output.every=3", "solver.end_time=2.0"])
    expected = np.minimum(np.arange(ds.time.size) * 0.09, 2.0)
    np.testing.assert_array_equal(ds.time.values, expected)
    assert ds.attrs["solver_accepted_steps"] == result.accepted > 0
    assert ds.attrs["solver_rejected_steps"] == result.rejected
    u = ds.x.values[:, 1] - L0
    assert np.abs(u - AMPLITUDE * np.cos(OMEGA * ds.time.values)).max() < 1e-5


@pytest.mark.parametrize("method", ["verlet", "dopri5", "rk4"])
def test_results_do_not_depend_on_how_the_runner_splits_the_run(method):
    """The runner calls the kernels in blocks sized by wall time; the steps taken must
    not depend on them: one call for the whole run, or one per frame interval, give
    bitwise the same state."""
    loaded = fydik.load_text(
        CHAIN, [f"solver.method={method}", "solver.step=2e-3", "output.every=5", "solver.end_time=0.5"]
    )
    compiled = compile_scene(loaded)
    states = []
    for block in (compiled.total_steps, compiled.every):
        integrator = _Integrator(compiled)
        frames = Frames(compiled, ["position"], compiled.n_frames + 1)
        step = 0
        while step < compiled.total_steps:
            status, taken, _, _ = integrator.advance(step, min(block, compiled.total_steps - step), frames)
            assert status == 0
            step += taken
        states.append(integrator.state.copy())
    np.testing.assert_array_equal(states[0], states[1])


def test_dopri5_energy_balance_follows_the_tolerance():
    """The energy integrals are not error-controlled, but they are integrated with the
    motion by the same 5th-order steps: the balance closes far below the work involved."""
    result, ds = run(
        CHAIN, ["solver.method=dopri5", "solver.step=1e-2", "output.every=5", "solver.rtol=1e-9", "solver.atol=1e-9"]
    )
    scale = float(np.abs(ds.kinetic_energy).max())
    assert np.abs(balance_residual(ds)).max() < 1e-6 * scale


def test_every_list_of_methods_is_solvers_methods_and_each_spec_says_how_it_runs():
    """One entry in solvers.METHODS is a method everywhere: the scenario's `solver.method`,
    the accuracy study's default and fixed-step lists; each spec names its loop and its
    stability function, so nothing else asks what kind it is."""
    from fydik_cli import accuracy, loops, solvers
    from fydik_cli.scenario import models

    assert models.METHODS == tuple(solvers.METHODS)
    integrators = [m for m, spec in solvers.METHODS.items() if spec.dynamic]
    assert accuracy.INTEGRATORS == tuple(integrators) and "static" not in integrators
    assert accuracy.DEFAULT_METHODS == tuple(sorted(integrators, key=lambda m: solvers.METHODS[m].adaptive))
    assert accuracy.FIXED_METHODS == tuple(m for m in integrators if not solvers.METHODS[m].adaptive)
    for name, spec in solvers.METHODS.items():
        assert issubclass(loops.of(spec), loops.Loop) and loops.of(spec) is not loops.Loop, name
        assert spec.amplification_excess(0.0, 1.0, 0.0) == pytest.approx(0.0, abs=1e-12), name  # h = 0: |R| = 1
    assert {loops.of(spec) for spec in solvers.METHODS.values()} == {
        loops.ExplicitLoop,
        loops.AdaptiveLoop,
        loops.VerletLoop,
        loops.StaticLoop,
    }
