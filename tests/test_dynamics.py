"""Dynamics: the time integration against exact solutions, observed orders, energy.

Every reference here is independent of fydik's own output: a closed-form solution,
the textbook stability polynomial of a method, an energy that must be conserved, or a
much finer run of the same model (for observed orders). Tolerances follow from the
error order of the method and are justified where they are set.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import fydik_cli as fydik

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"
ORDERS = {"euler": 1, "modified_euler": 2, "heun": 2, "rk4": 4}
# Textbook stability polynomials R(z) (y' = lambda y gives y_{n+1} = R(lambda h) y_n):
# the truncated exponential series, to the order of the method (explicit midpoint and
# Heun share theirs).
STABILITY = {
    "euler": lambda z: 1 + z,
    "modified_euler": lambda z: 1 + z + z**2 / 2,
    "heun": lambda z: 1 + z + z**2 / 2,
    "rk4": lambda z: 1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24,
}


def simulate(source: str | Path, overrides=()):
    loaded = (
        fydik.load_file(source, list(overrides))
        if isinstance(source, Path)
        else fydik.load_text(source, list(overrides))
    )
    return fydik.simulate(loaded)


def log2_slope(steps, errors) -> float:
    """Least-squares slope of log2(error) against log2(h): the observed order."""
    return float(np.polyfit(np.log2(steps), np.log2(errors), 1)[0])


# --- the linear oscillator: exact solution --------------------------------------------

OSCILLATOR = SCENARIOS / "oscillator.yaml"  # m = 1, k = 4 pi^2 (omega = 2 pi), L = 1, A = 0.1
OMEGA, L0, AMPLITUDE, PERIOD = 2 * math.pi, 1.0, 0.1, 1.0


def test_oscillator_rk4_against_the_exact_solution():
    """x(t) = L + A cos(omega t). RK4's error on an oscillator is a phase lag: per step
    omega h - arg R(i omega h) = (omega h)^5 / 120 + O((omega h)^7), so after time t the
    lag is delta(t) = omega t (omega h)^4 / 120; its amplitude error, (omega h)^6 / 144 per
    step, is smaller by a factor omega h. The position error is then at most A delta(t)."""
    h = PERIOD / 100  # omega h = 0.063
    ds = simulate(OSCILLATOR, [f"solver.step={h!r}", "output.every=1"])
    t = ds.time.values
    u, v = ds.x.values[:, 1] - L0, ds.vx.values[:, 1]
    assert t[-1] == pytest.approx(5 * PERIOD)
    lag_predicted = OMEGA * t * (OMEGA * h) ** 4 / 120
    position_error = np.abs(u - AMPLITUDE * np.cos(OMEGA * t))
    velocity_error = np.abs(v + AMPLITUDE * OMEGA * np.sin(OMEGA * t))
    # the next terms of the lag are smaller by (omega h)^2 = 4e-3 and the amplitude
    # error by omega h = 0.06: 10 % covers both
    assert np.all(position_error <= 1.1 * AMPLITUDE * lag_predicted + 1e-14)
    assert np.all(velocity_error <= 1.1 * AMPLITUDE * OMEGA * lag_predicted + 1e-13)
    # and the error is RK4's own, not smaller: the measured lag is the predicted one
    lag = np.unwrap(OMEGA * t - np.arctan2(-v / OMEGA, u))
    assert lag[-1] == pytest.approx(lag_predicted[-1], rel=0.02)
    amplitude = np.hypot(u, v / OMEGA)
    assert np.abs(amplitude - AMPLITUDE).max() <= 1.1 * AMPLITUDE * t[-1] / h * (OMEGA * h) ** 6 / 144 + 1e-14


@pytest.mark.parametrize("method", ORDERS)
def test_oscillator_follows_the_method_stability_polynomial(method):
    """On a linear system an explicit RK method is exactly u_n = A Re(R(i omega h)^n):
    the engine must reproduce it to round-off (~n eps relative), which checks the weights
    and stage coefficients (b, a) as a whole, not just the order. (The stage times c do
    not act on this autonomous system; the time-dependent chain below checks them.)"""
    h = PERIOD / 100
    ds = simulate(OSCILLATOR, [f"solver.method={method}", f"solver.step={h!r}", "output.every=1"])
    n = np.arange(ds.time.size)
    assert np.allclose(ds.time.values, n * h, rtol=0, atol=1e-12)
    growth = STABILITY[method](1j * OMEGA * h) ** n
    u = ds.x.values[:, 1] - L0
    v = ds.vx.values[:, 1]
    scale = AMPLITUDE * np.abs(growth)  # Euler's amplitude grows (|R| > 1): compare relatively
    # 500 steps of round-off on x ~ 1 give ~1e-13; 1e-11 leaves room and is still 4e5
    # times below the smallest method error here (RK4's ~4e-6 A).
    assert np.all(np.abs(u - AMPLITUDE * growth.real) <= 1e-11 * np.maximum(scale, AMPLITUDE))
    assert np.all(np.abs(v - (-OMEGA * AMPLITUDE * growth.imag)) <= 1e-10 * OMEGA * np.maximum(scale, AMPLITUDE))


# --- a nonlinear chain: observed order of every method --------------------------------

# Four points; polynomial (cubic) springs and rotational springs, large rotations,
# gravity, linear + cubic isotropic damping (smooth in v), a harmonic load, a support
# whose x is prescribed harmonically, and a point whose vy is prescribed: every term of
# the right-hand side, and all of them smooth in t and the state, so each method should
# show its full order. (|v|-terms, ramps and tables are only piecewise smooth and would
# cap the order; they are left out on purpose.)
CHAIN = """
name: chain
parameters: {k: 400.0, k3: 1.0e6, kr: 2.0, kr3: 20.0, m: 0.1}
functions:
  axial: {type: polynomial, coefficients: [0, k, 0, k3]}
  bending: {type: polynomial, coefficients: [0, kr, 0, kr3]}
damping: {c: 0.5, c3: 2.0}
points:
  - {id: a, x: 0.0, y: 0.0, mass: m, fixed: [y], prescribed: {x: {type: harmonic, frequency: 2.0, amplitude: 0.02}}}
  - {id: b, x: 0.2, y: 0.0, mass: m, velocity: [0.0, 0.5]}
  - {id: c, x: 0.4, y: 0.05, mass: m}
  - {id: d, x: 0.55, y: 0.2, mass: m, prescribed: {vy: {type: harmonic, frequency: 1.5, amplitude: 0.1, phase: 0.3}}}
springs:
  - {points: [a, b], function: axial}
  - {points: [b, c], function: axial}
  - {points: [c, d], function: axial}
rotational_springs:
  - {points: [a, b, c], function: bending}
  - {points: [b, c, d], function: bending, rest_angle: 0.5}
loads:
  - {point: c, force: [0.3, -0.2], time: {type: harmonic, frequency: 3.0, phase: 1.0}}
gravity: [0, -9.81]
solver: {method: rk4, step: 1.0e-3, end_time: 1.0}
"""
FRAMES = "output.dt=0.05"  # the same frame times for every step tried below
# Undamped and unforced: only a fixed support, so kinetic + elastic is conserved.
CONSERVATIVE = [
    "damping=null",
    "gravity=[0, 0]",
    "loads=[]",
    "points[a].prescribed={}",
    "points[a].fixed=[x, y]",
    "points[d].prescribed={}",
    "points[d].velocity=[-0.3, 0.2]",
]
# Base steps: the coarsest step of each method's refinement h, h/2, h/4, chosen in its
# asymptotic range (successive error ratios within ~10 % of 2^p).
BASE_STEP = {"euler": 2e-4, "modified_euler": 1e-3, "heun": 1e-3, "rk4": 5e-3}


def trajectory(ds) -> np.ndarray:
    """Positions and velocities of every frame (frames at the same times for every h)."""
    return np.concatenate([ds[name].values for name in ("x", "y", "vx", "vy")], axis=1)


@pytest.fixture(scope="module")
def chain_reference():
    # RK4 at h = 2.5e-5, 50 times below the finest RK4 step tested (1.25e-3): its error
    # is 50^-4 ~ 2e-7 times that step's, far below every error measured.
    ds = simulate(CHAIN, ["solver.step=2.5e-5", FRAMES])
    return ds.time.values, trajectory(ds)


def test_the_chain_is_nonlinear():
    """The order test below is meant for a nonlinear scene: the cubic terms must be a
    sizeable part of the forces (k3 dl^2 / k and kr3 phi^2 / kr)."""
    ds = simulate(CHAIN, ["solver.step=2.5e-4", "output.every=4"])
    assert (1.0e6 * ds.spring_elongation.values**2 / 400.0).max() > 0.1
    assert (20.0 * ds.rotation.values**2 / 2.0).max() > 0.1
    assert np.abs(ds.rotation.values).max() > 0.1  # and the rotations are not small


@pytest.mark.parametrize("method", ORDERS)
def test_observed_order_on_a_nonlinear_chain(method, chain_reference):
    ref_time, ref = chain_reference
    steps = [BASE_STEP[method] / 2**i for i in range(3)]
    errors = []
    for h in steps:
        run = simulate(CHAIN, [f"solver.method={method}", f"solver.step={h!r}", FRAMES])
        assert np.allclose(run.time.values, ref_time, atol=1e-12)
        errors.append(np.abs(trajectory(run) - ref).max())
    order = log2_slope(steps, errors)
    # +-0.3: in the asymptotic range the error is C h^p (1 + O(h)); over these steps the
    # O(h) correction moves the fitted slope by ~0.1 at most (measured 1.10, 2.02, 2.02,
    # 3.96), while a method of the wrong order, or stages at the wrong times (which drop
    # RK4 to order 1 here), is off by >= 1.
    assert abs(order - ORDERS[method]) < 0.3, (method, errors, order)


# --- energy --------------------------------------------------------------------------

# Steps for the energy tests: as BASE_STEP, but Euler's 10 times smaller. Undamped,
# Euler's energy grows like exp(omega^2 h t) (|R(i omega h)|^2 = 1 + (omega h)^2 per
# step); with the chain's fastest omega ~ 120 rad/s (k + 3 k3 dl^2 ~ 700 N/m on 0.1 kg)
# the growth is linear in h only for h well below 1 / (omega^2 t) ~ 7e-5.
ENERGY_STEP = {**BASE_STEP, "euler": 2e-5}


def energy_drift(ds) -> float:
    total = ds.kinetic_energy.values + ds.elastic_energy.values
    return float(np.abs(total - total[0]).max())


def balance_residual(ds) -> np.ndarray:
    """kinetic + elastic - (load work + support work - dissipation) minus its t = 0 value."""
    stored = ds.kinetic_energy.values + ds.elastic_energy.values
    supplied = ds.load_work.values + ds.support_work.values - ds.damping_dissipation.values
    residual = stored - supplied
    return residual - residual[0]


# Why the invariants may converge faster than the trajectory: an order-p method changes
# an invariant by O(h^p) at most, but its leading error is largely a phase error along
# the motion, which leaves the energy alone. On the linear oscillator this is exact:
# |R(i y)|^2 = 1 + y^2 (Euler), 1 + y^4/4 (midpoint, Heun), 1 - y^6/72 (RK4), i.e.
# energy errors of order 1, 3, 3, 5. On the chain below we measure 1.0, 3.0, 3.0, 5.0 for
# both the undamped energy and the full balance. So we assert the guaranteed order p (a
# bug dropping a stage or misplacing a stage time costs at least one order), and that
# the rate stays below p + 1.5, i.e. that the error measured is the method's own and not
# zero or noise.


@pytest.mark.parametrize("method", ORDERS)
def test_undamped_energy_is_conserved_to_the_method_order(method):
    """Kinetic + elastic of the conservative chain (nonlinear laws, large rotations) stays
    constant up to O(h^p): halving h divides the drift by at least ~2^p (RK4: >= 2^4)."""
    steps = [ENERGY_STEP[method] / 2**i for i in range(3)]
    runs = [
        simulate(CHAIN, CONSERVATIVE + [f"solver.method={method}", f"solver.step={h!r}", "output.every=5"])
        for h in steps
    ]
    energy = float(runs[0].kinetic_energy[0] + runs[0].elastic_energy[0])
    assert energy > 0.01  # the chain really moves (initial kinetic energy 0.02 J)
    assert np.all(runs[0].load_work.values == 0) and np.all(runs[0].support_work.values == 0)
    assert np.all(runs[0].damping_dissipation.values == 0)
    drift = [energy_drift(ds) for ds in runs]
    order = log2_slope(steps, drift)
    assert ORDERS[method] - 0.3 < order < ORDERS[method] + 1.5, (method, drift, order)
    assert drift[-1] < 0.02 * energy  # and it is small at the finest step


@pytest.mark.parametrize("method", ORDERS)
def test_energy_balance_with_damping_loads_and_prescribed_motion(method):
    """The full chain: gravity and a harmonic load do work, a harmonically driven support
    (x prescribed) and a point with prescribed vy do work, damping (linear + cubic)
    dissipates. kinetic + elastic - (load work + support work - dissipation) stays at its
    initial value up to O(h^p): the work integrals are integrated with the motion by the
    same method, so their error has the method's order too."""
    steps = [ENERGY_STEP[method] / 2**i for i in range(3)]
    runs = [simulate(CHAIN, [f"solver.method={method}", f"solver.step={h!r}", "output.every=5"]) for h in steps]
    ds = runs[0]
    # every term is active and of a size that matters
    scale = float(np.abs(ds.kinetic_energy).max())
    for name in ("load_work", "support_work", "damping_dissipation"):
        assert np.abs(ds[name].values).max() > 0.05 * scale, name
    residual = [float(np.abs(balance_residual(r)).max()) for r in runs]
    order = log2_slope(steps, residual)
    assert ORDERS[method] - 0.3 < order < ORDERS[method] + 1.5, (method, residual, order)
    assert residual[-1] < 0.02 * scale


def test_energy_balance_of_a_cantilever_under_a_ramped_load():
    """The ramp's kinks (t = 0 and the end of the rise, 0.2 s) fall on step boundaries,
    so RK4 keeps its order across them; the damped, loaded cantilever's balance then closes
    to RK4's error: the motion is mostly the first mode (omega_1 h = 35 * 1e-4), so
    ~(omega_1 h)^4 = 1.5e-10 of the work; 1e-8 leaves room for the faster modes."""
    ds = simulate(SCENARIOS / "cantilever.yaml", ["solver.end_time=0.4", "output.every=20"])
    work = float(np.abs(ds.load_work.values).max())
    assert work > 0
    assert np.abs(balance_residual(ds)).max() < 1e-8 * work


# --- gravity that changes in time ----------------------------------------------------

GRAVITY_IN_TIME = "gravity={acceleration: [0, -9.81], time: {type: harmonic, frequency: 1.0, offset: 1.0}}"


def test_gravity_with_a_constant_time_function_is_plain_gravity_bit_for_bit():
    """A time-dependent gravity is a load m·g·f(t) on every point; with f = 1 it adds the
    same numbers in the same order as constant gravity (which the chain has)."""
    plain = simulate(CHAIN, ["output.every=10"])
    timed = simulate(
        CHAIN, ["output.every=10", "gravity={acceleration: [0, -9.81], time: {type: constant, value: 1.0}}"]
    )
    for name in ("x", "y", "vx", "vy", "load_work", "support_work", "damping_dissipation"):
        np.testing.assert_array_equal(timed[name].values, plain[name].values, err_msg=name)


@pytest.mark.parametrize("method", ORDERS)
def test_energy_balance_closes_with_gravity_changing_in_time(method):
    """g(t) = g (1 + sin 2πt): its work ∫ m g(t)·v dt goes into load_work, integrated with the
    motion (there is no potential −m g·x to balance: with g changing, m g'(t)·x is work too),
    so the balance of the chain (every other term active as well) closes to O(h^p)."""
    steps = [ENERGY_STEP[method] / 2**i for i in range(3)]
    runs = [
        simulate(CHAIN, [f"solver.method={method}", f"solver.step={h!r}", "output.every=5", GRAVITY_IN_TIME])
        for h in steps
    ]
    constant = simulate(CHAIN, [f"solver.method={method}", f"solver.step={steps[0]!r}", "output.every=5"])
    scale = float(np.abs(runs[0].kinetic_energy).max())
    # the time function matters: the work differs from constant gravity's by a sizeable amount
    assert np.abs(runs[0].load_work.values - constant.load_work.values).max() > 0.05 * scale
    residual = [float(np.abs(balance_residual(r)).max()) for r in runs]
    order = log2_slope(steps, residual)
    assert ORDERS[method] - 0.3 < order < ORDERS[method] + 1.5, (method, residual, order)
    assert residual[-1] < 0.02 * scale


def test_ramped_gravity_settles_without_the_overshoot_of_sudden_gravity():
    """The cantilever (no tip load) under its own weight μ g: switched on at once, the tip
    overshoots to about twice the static deflection; ramped over 2 s (about 11 first-mode
    periods, T1 = 0.18 s) the overshoot of an undamped oscillator is at most
    2 / (ω1 T) = 3 % of the static value. Static: the chain's q L⁴/(8 EI) with q = μ g
    (within 1 % for N = 10)."""
    base = ["parameters.P=0", "parameters.c=0", "solver.end_time=2.5", "output.every=20"]
    static = 1.0 * 9.81 / (8 * 100.0)
    sudden = simulate(SCENARIOS / "cantilever.yaml", base + ["gravity=[0, -9.81]"])
    ramped = simulate(
        SCENARIOS / "cantilever.yaml", base + ["gravity={acceleration: [0, -9.81], time: {type: ramp, duration: 2.0}}"]
    )
    tip = list(sudden.point_id.values).index("p10")
    drop = lambda ds: -(ds.y.values[:, tip] - ds.y.values[0, tip])  # noqa: E731
    assert drop(sudden).max() == pytest.approx(2 * static, rel=0.05)
    assert drop(ramped).max() < 1.04 * static and drop(ramped).max() > 0.99 * static


# --- the ring: rest angles of a closed loop ------------------------------------------

RING = SCENARIOS / "ring.yaml"
RING_RADIUS = 1.0


def test_ring_with_correct_angle_stays_at_rest_to_round_off():
    ds = simulate(RING, ["parameters.c=0"])  # undamped: nothing may hide a residual force
    x, y = ds.x.values, ds.y.values
    displacement = np.hypot(x - x[0], y - y[0]).max()
    # round-off: moments of ~eps * EI/l and forces of ~eps * EA give displacements of
    # ~1e-16 m; 1e-10 R would already be a real (if tiny) residual force.
    assert displacement < 1e-10 * RING_RADIUS
    assert np.abs(ds.moment.values).max() < 1e-10


def test_ring_without_correct_angle_deforms():
    """The joint at p9, where the spring directions cross 0 / 2 pi, measures -330 deg
    against its rest angle of +30 deg: it carries a moment 2 pi EI / l and twists the
    ring out of shape (into a figure eight)."""
    ds = simulate(RING, ["rotational_springs[8].correct_angle=false", "parameters.c=0", "solver.end_time=2"])
    x, y = ds.x.values, ds.y.values
    rest_angle_error = ds.rotation.values[0]
    assert rest_angle_error[8] == pytest.approx(-2 * math.pi, abs=1e-12)
    assert np.abs(np.delete(rest_angle_error, 8)).max() < 1e-12
    assert np.hypot(x - x[0], y - y[0]).max() > 0.3 * RING_RADIUS


def ring_text(n: int, variant: str, omega: float = 0.0, correct_angle: bool = True) -> str:
    """A ring of n points spinning rigidly at omega (rad/s) about its centre.

    variants: 'forward' (springs i -> i+1, joints [s_{i-1}, s_i], rest 2 pi / n);
    'reversed' (springs i+1 -> i); 'alternating' (every other spring reversed);
    'clockwise' (joints walk the loop the other way: points [i+1, i, i-1], rest -2 pi / n).
    The springs' rest lengths are shortened so that their tension supplies the centripetal
    force m omega^2 R: the spinning ring is an exact relative equilibrium.
    """
    R, m, EA, EI = 1.0, 0.1, 1.0e3, 1.0
    chord = 2 * R * math.sin(math.pi / n)
    k = EA / chord
    tension = m * omega**2 * R / (2 * math.sin(math.pi / n))
    rest = chord - tension / k
    lines = [
        f"name: ring_{variant}",
        "functions:",
        f"  axial: {{type: linear, k: {k!r}}}",
        f"  bending: {{type: linear, k: {EI / chord!r}}}",
        "points:",
    ]
    for i in range(n):
        a = 2 * math.pi * i / n
        lines.append(
            f"  - {{id: p{i}, x: {R * math.cos(a)!r}, y: {R * math.sin(a)!r}, mass: {m},"
            f" velocity: [{-omega * R * math.sin(a)!r}, {omega * R * math.cos(a)!r}]}}"
        )
    lines.append("springs:")
    for i in range(n):
        a, b = i, (i + 1) % n
        if variant == "reversed" or (variant == "alternating" and i % 2):
            a, b = b, a
        lines.append(f"  - {{id: s{i}, points: [p{a}, p{b}], function: axial, rest_length: {rest!r}}}")
    lines.append("rotational_springs:")
    flag = "true" if correct_angle else "false"
    for i in range(n):
        if variant == "clockwise":
            spec, rest_angle = f"points: [p{(i + 1) % n}, p{i}, p{(i - 1) % n}]", -2 * math.pi / n
        else:
            spec, rest_angle = f"springs: [s{(i - 1) % n}, s{i}]", 2 * math.pi / n
        lines.append(f"  - {{{spec}, function: bending, rest_angle: {rest_angle!r}, correct_angle: {flag}}}")
    lines.append("solver: {method: rk4, step: 1.0e-3, end_time: 3.0}")
    lines.append("output: {every: 10}")
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("variant", ["forward", "reversed", "alternating", "clockwise"])
def test_ring_at_rest_in_every_orientation(variant):
    """The same bends declared with the springs' points in either order and the joints
    walked either way differ by multiples of 2 pi; correct_angle must absorb them all."""
    ds = simulate(ring_text(12, variant))
    x, y = ds.x.values, ds.y.values
    assert np.hypot(x - x[0], y - y[0]).max() < 1e-10 * RING_RADIUS
    assert np.abs(ds.rotation.values).max() < 1e-12


@pytest.mark.parametrize("variant", ["forward", "alternating", "clockwise"])
def test_spinning_ring_keeps_its_shape_through_many_turns(variant):
    """A ring spinning at omega = 2 pi rad/s for 3 turns: every spring's direction sweeps
    through 0 / 2 pi three times, so its accumulated angle must grow past 6 pi without a
    jump. The bends stay at their rest angles (to round-off: a lost or spurious whole turn
    would show as a rotation of 2 pi), and the motion is the exact rigid rotation
    x = R cos(theta_i + omega t) up to RK4's error, which must fall as h^4."""
    omega = 2 * math.pi
    errors = []
    for h in (1e-3, 5e-4):
        ds = simulate(ring_text(12, variant, omega=omega), [f"solver.step={h!r}"])
        assert np.abs(ds.rotation.values).max() < 1e-10
        assert np.abs(ds.moment.values).max() < 1e-10
        t = ds.time.values[:, None]
        theta = 2 * math.pi * np.arange(12) / 12
        x_exact, y_exact = np.cos(theta + omega * t), np.sin(theta + omega * t)
        errors.append(np.hypot(ds.x.values - x_exact, ds.y.values - y_exact).max())
    # the error is RK4's (falls by 2^4 +- 0.3 in log2), and small: the stiff axial springs
    # (omega_axial h ~ 0.3) make its constant large, ~1e-7 R at h = 1e-3
    assert abs(math.log2(errors[0] / errors[1]) - 4) < 0.3, errors
    assert errors[0] < 1e-6 * RING_RADIUS
