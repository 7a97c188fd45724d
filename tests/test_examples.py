"""Every example in scenarios/ validates, runs, writes a readable file, and shows its physics.

Each file is run once (module fixture, into pytest's tmp_path) exactly as shipped; the
physics checks compare it with the analytic result its comments quote. A few checks run
a variant through the same override mechanism as `fydik run --set`.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import fydik_cli as fydik

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"
FILES = sorted(SCENARIOS.glob("*.yaml"))
EXPECTED = {
    "oscillator",
    "pendulum",
    "cantilever",
    "column",
    "ring",
    "lattice",
    "frame",
    "shallow_arch",
    "double_pendulum",
    "simply_supported",
    "base_excitation",
    "static_cantilever",
    "static_arch",
    "pressure_ring",
    "gas_cell",
    "static_snap_through",
    "contact_collision",
    "dam_wall",
}
SCHEMA_LINE = "# yaml-language-server: $schema=../schemas/scenario.schema.json"
# "small": steps x (points + springs + rotational springs) per example; about 1e6
# element-steps take a fraction of a second on one core, so 5e6 keeps every example
# well under ~5 s.
WORK_BUDGET = 5e6


def elliptic_k(k: float) -> float:
    """Complete elliptic integral of the first kind, K(k) = pi / (2 AGM(1, sqrt(1 - k^2)))."""
    a, b = 1.0, math.sqrt(1.0 - k * k)
    while abs(a - b) > 1e-15 * a:
        a, b = (a + b) / 2, math.sqrt(a * b)
    return math.pi / (2 * a)


def elliptic_e(k: float) -> float:
    """Complete elliptic integral of the second kind (quadrature of a smooth periodic
    integrand: the trapezoidal rule converges spectrally)."""
    phi = np.linspace(0.0, math.pi / 2, 4001)
    f = np.sqrt(1.0 - (k * np.sin(phi)) ** 2)
    return float(np.sum((f[1:] + f[:-1]) / 2) * (phi[1] - phi[0]))


def simulate(name: str, overrides=()):
    return fydik.simulate(fydik.load_file(SCENARIOS / f"{name}.yaml", list(overrides)))


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """Each example run once as shipped: name -> (RunResult, dataset)."""
    folder = tmp_path_factory.mktemp("examples")
    out = {}
    for path in FILES:
        loaded = fydik.load_file(path)
        result = fydik.run(loaded, folder / f"{path.stem}.nc")
        out[path.stem] = (result, xr.load_dataset(result.path, decode_times=False))
    return out


def test_the_examples_are_all_there():
    assert EXPECTED <= {p.stem for p in FILES}


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_example_header_and_settings(path):
    text = path.read_text(encoding="utf-8")
    lines = text.splitlines()
    assert lines[0] == SCHEMA_LINE
    assert (path.parent / "../schemas/scenario.schema.json").resolve().is_file()
    # a comment block explaining the physics follows the schema line
    comments = [line for line in lines[1:40] if line.startswith("#")]
    assert len(comments) >= 8
    assert any("look at" in line.lower() for line in lines if line.startswith("#"))
    loaded = fydik.load_file(path)
    scenario = loaded.scenario
    assert scenario.name == path.stem
    assert scenario.output.path == f"{path.stem}.nc"
    assert scenario.output.every is not None or scenario.output.dt is not None
    topo = loaded.topology
    steps = math.ceil(scenario.solver.end_time / scenario.solver.step - 1e-9)
    elements = len(topo.point_ids) + len(topo.spring_ids) + len(topo.rotational_ids)
    assert steps * elements < WORK_BUDGET


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_example_runs_and_writes_finite_output(path, results):
    result, ds = results[path.stem]
    assert result.path.is_file() and result.path.name == f"{path.stem}.nc"
    assert ds.attrs["fydik_status"] == "complete"
    assert result.frames == ds.time.size == result.compiled.n_frames
    assert ds.time.values[0] == 0 and ds.time.values[-1] == pytest.approx(ds.attrs["solver_end_time"])
    assert ds.time.size < 5000  # small files
    for name in (
        "x",
        "y",
        "vx",
        "vy",
        "kinetic_energy",
        "elastic_energy",
        "damping_dissipation",
        "load_work",
        "support_work",
    ):
        assert np.all(np.isfinite(ds[name].values)), name
    for name in ("spring_force", "spring_elongation", "moment", "rotation"):
        if name in ds:
            assert np.all(np.isfinite(ds[name].values)), name
    # the opened file agrees with the in-memory API
    assert ds.x.shape == (ds.time.size, len(result.compiled.point_ids))


# --- the physics of each example -----------------------------------------------------


def test_oscillator_follows_the_cosine(results):
    _, ds = results["oscillator"]
    omega, L, A = 2 * math.pi, 1.0, 0.1
    t = ds.time.values
    x = ds.x.values[:, 1]
    # comments: RK4 phase error n (omega h)^5 / 120 ~ 4e-11 m after 5000 steps; 1e-9 m
    # leaves room and is still 1e-8 of the amplitude
    assert np.abs(x - (L + A * np.cos(omega * t))).max() < 1e-9
    energy = ds.kinetic_energy.values + ds.elastic_energy.values
    assert energy == pytest.approx(0.5 * 4 * math.pi**2 * A**2, rel=1e-9)


def test_pendulum_period_is_the_elliptic_integral_one(results):
    _, ds = results["pendulum"]
    L, g, theta0 = 1.0, 9.81, 2 * math.pi / 3
    t, x, vx = ds.time.values, ds.x.values[:, 1], ds.vx.values[:, 1]
    # times of upward crossings of x = 0 (the bottom of the swing), refined by one
    # Newton step from the nearer frame: at the bottom x'' = 0, so the error is
    # x''' dt^3 / (6 v) ~ 1e-6 s for frames 0.01 s apart
    crossings = []
    for i in np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0)):
        j = i if abs(x[i]) < abs(x[i + 1]) else i + 1
        crossings.append(t[j] - x[j] / vx[j])
    assert len(crossings) >= 2
    period = crossings[1] - crossings[0]
    exact = 4 * math.sqrt(L / g) * elliptic_k(math.sin(theta0 / 2))
    small_angle = 2 * math.pi * math.sqrt(L / g)
    assert exact / small_angle == pytest.approx(1.3729, abs=1e-4)  # the figure in the comments
    # The rod is a spring: its stretch, at most m g (3 - 2 cos theta0) / k_rod = 4e-5 L at
    # the bottom, lengthens the period by a few 1e-5 (it falls as 1 / k_rod); RK4's error
    # at omega h = 6e-4 is far below that.
    assert period == pytest.approx(exact, rel=5e-5)
    # undamped: kinetic + elastic - work of gravity is constant (RK4 error)
    balance = ds.kinetic_energy.values + ds.elastic_energy.values - ds.load_work.values
    # (the drift is a small multiple of RK4's O((omega h)^4) per swing; 1e-6 of m g L
    # (9.81 J) is generous)
    assert np.abs(balance - balance[0]).max() < 1e-6 * 9.81


def cantilever_chain_deflection(P, EI, l, N):
    """Tip deflection of the chain of N segments: joints EI / l, the clamp joint 2 EI / l
    (docs/verification.md: the clamp model that converges at second order in N).
    Joint x_j = j l carries the moment P (L − x_j) and lifts the tip by P (L − x_j)² / k_j:
    delta = P l³ / EI · (N² / 2 + (N − 1) N (2N − 1) / 6)."""
    return P * l**3 / EI * (N**2 / 2 + (N - 1) * N * (2 * N - 1) / 6)


def test_cantilever_tip_goes_down_to_the_static_deflection(results):
    _, ds = results["cantilever"]
    P, EI, L, N = 1.0, 100.0, 1.0, 10
    tip = ds.y.values[:, -1]
    assert tip[-1] < 0 and np.all(tip <= 1e-12)  # the tip only goes down
    chain = cantilever_chain_deflection(P, EI, L / N, N)
    beam = P * L**3 / (3 * EI)
    assert chain / beam == pytest.approx(1 + 1 / (2 * N**2))
    # settled (damping): the tip is static to the printed digits and at rest
    assert float(ds.kinetic_energy[-1]) < 1e-12 * P * chain
    # P L^2 / EI = 0.01: geometric nonlinearity and axial stretch change the linear result
    # by O((delta / L)^2) ~ 1e-5 relative; 1e-4 leaves room for both
    assert -tip[-1] == pytest.approx(chain, rel=1e-4)
    # and the beam theory value is approached as the comments say (N = 10: 0.5 % above)
    assert -tip[-1] / beam == pytest.approx(1.005, abs=1e-3)


def test_simply_supported_beam_settles_at_its_line_load_and_self_weight_deflection(results):
    """The line load and the ramped self weight together: w = q + mu g on a pinned-roller
    beam, the chain's 5 w L^4 / (384 EI) (1 + 0.8 / N^2) (derived in tests/test_generators.py);
    w L^4 / EI = 2.4e-2: geometric nonlinearity is O((delta / L)^2) ~ 1e-5 relative."""
    _, ds = results["simply_supported"]
    L, N, EI, w = 2.0, 10, 2000.0, 10.0 + 2.0 * 9.81
    chain = 5 * w * L**4 / (384 * EI) * (1 + 0.8 / N**2)
    mid = list(ds.point_id.values).index("beam.5")
    drop = ds.y.values[0, mid] - ds.y.values[:, mid]
    assert drop[-1] == pytest.approx(chain, rel=1e-4)
    assert drop.max() < 1.01 * chain  # ramped: no dynamic overshoot (sudden loads would nearly double it)
    # the mid-span metric ({near: [L/2, 0]}) is at beam.5, and follows the mesh: beam.10 at N = 20
    assert fydik.load_file(SCENARIOS / "simply_supported.yaml").scenario.metrics[0].at == "beam.5"
    assert fydik.load_file(SCENARIOS / "simply_supported.yaml", ["parameters.N=20"]).scenario.metrics[0].at == "beam.10"


def test_cantilever_large_load_deflects_less_than_linear():
    """At P L^2 / EI = 1 the deflection is large: the load's lever arm shortens as the tip
    moves inward, so the tip drops less than the linear formula says and moves toward the clamp."""
    ds = simulate("cantilever", ["parameters.P=100"])
    P, EI, l, N = 100.0, 100.0, 0.1, 10
    linear = cantilever_chain_deflection(P, EI, l, N)
    tip_y, tip_x = ds.y.values[-1, -1], ds.x.values[-1, -1]
    assert 0.5 * linear < -tip_y < 0.95 * linear
    assert tip_x < 1.0 - 0.01


def test_static_cantilever_is_the_chains_large_deflection_equilibrium(results):
    """The numbers its comments quote: the tip at the full load P L^2 / EI = 1 is the
    discrete chain's equilibrium (its joint moment balance solved by Newton in
    tests/test_verification.py), to the convergence criterion (unbalance <= 1e-9 of the
    largest force ~ P N = 1e3 N, least stiffness ~ EI / L^3 = 100 N/m: 1e-8 m)."""
    sys.path.insert(0, str(Path(__file__).parent))
    from test_verification import chain_tip_equilibrium

    _, ds = results["static_cantilever"]
    chain_x, chain_y = chain_tip_equilibrium(10, 1.0, "half_segment_joint", 1.0e5, EI=100.0)
    assert (ds.x.values[-1, -1], ds.y.values[-1, -1]) == pytest.approx((chain_x, chain_y), abs=1e-8)
    assert (round(ds.y.values[-1, -1], 5), round(ds.x.values[-1, -1], 5)) == (-0.30333, 0.94350)
    assert np.all(ds.kinetic_energy.values == 0)
    assert np.all(np.diff(ds.y.values[:, -1]) < 0)  # the tip goes down at every load step


def test_static_arch_traces_the_symmetric_path_past_the_limit_point(results):
    """The numbers its comments quote. The path is sampled every 0.0048 h of the crown's
    displacement: the limit load (where dP/dd = 0) is then within P'' (0.0048 h)^2 ~ 1e-4 N
    of the sampled maximum, and each crossing within one sample."""
    _, ds = results["static_arch"]
    h = 0.05
    crown = list(ds.point_id.values).index("arch.10")
    d = -(ds.y.values[:, crown] - ds.y.values[0, crown]) / h
    P = -ds.reaction_y.values[:, crown]
    before = d < 1.0
    peak = int(np.argmax(np.where(before, P, -np.inf)))
    assert P[peak] == pytest.approx(6.344, abs=1e-3) and d[peak] == pytest.approx(0.57, abs=0.01)
    assert P[peak] == pytest.approx(6.35, rel=2e-3)  # the dynamic shallow_arch.yaml's
    y = ds.y.values[:, :21]
    assert np.abs(y - y[:, ::-1]).max() < 1e-9  # symmetric throughout
    crossings = d[1:-1][np.diff(np.sign(P[1:])) != 0]
    assert crossings == pytest.approx([1.32, 1.88], abs=0.006)
    unstable = ds.unstable_modes.values
    assert np.all(unstable[d < 0.585] == 0) and np.all(unstable[(d > 0.6) & (d < 1.68)] == 1)
    assert np.all(unstable[d > 1.695] == 0)


def chain_euler_load(EI, L, N):
    """Buckling load of a pinned chain of N rigid links with joint springs EI / l."""
    l = L / N
    return 4 * EI / l**2 * math.sin(math.pi / (2 * N)) ** 2


def test_column_above_the_euler_load_buckles(results):
    _, ds = results["column"]
    EI, L, N, w0 = 100.0, 1.0, 10, 1.0e-3
    P = 1.2 * math.pi**2 * EI / L**2
    mid = ds.x.values[:, N // 2]
    assert mid[0] == pytest.approx(w0)
    assert np.abs(mid).max() > 100 * w0  # far beyond the imperfection
    assert float(ds.kinetic_energy[-1]) < 1e-12  # settled (damping)
    # Settled on the elastica: K(k) = (pi / 2) sqrt(P / P_cr), w_max = L k / K(k), with
    # P_cr the chain's own Euler load. The chain is not the continuum (O((pi / 2N)^2) ~ 2 %
    # in curvature terms) and is slightly compressed (P / EA = 1e-3), so 3 %.
    ratio = P / chain_euler_load(EI, L, N)
    k = bisect(lambda k: elliptic_k(k) - math.pi / 2 * math.sqrt(ratio), 0.0, 0.999)
    assert mid[-1] == pytest.approx(L * k / elliptic_k(k), rel=0.03)
    # the top comes down to the elastica's chord L (2 E(k) / K(k) - 1)
    top = ds.y.values[-1, -1]
    assert top == pytest.approx(L * (2 * elliptic_e(k) / elliptic_k(k) - 1), rel=0.03)
    # the moment at midspan balances the load's lever arm: M = P w (statics, exact)
    moment = ds.moment.values[-1, N // 2 - 1]
    assert abs(moment) == pytest.approx(P * abs(mid[-1]), rel=1e-6)


def test_column_below_the_euler_load_only_amplifies_the_imperfection():
    """At P = 0.5 P_cr the crooked column settles at the linear amplification. With the
    chain's mode w_j = w0 sin(pi j / N) exact, and the links shortened by the axial strain
    eps = P / EA (which stiffens the joints' rotation per lateral offset by 1 / (1 - eps),
    both for the load and for the stress-free initial shape):

        w = w0 (1 - eps) / (1 - (P / P_cr,chain) (1 - eps))

    Left out: geometric nonlinearity O((w / L)^2) ~ 1e-5."""
    ds = simulate("column", ["parameters.load_factor=0.5", "solver.end_time=1.5"])
    EI, EA, L, N, w0 = 100.0, 1.2e6, 1.0, 10, 1.0e-3
    P = 0.5 * math.pi**2 * EI / L**2
    eps = P / EA
    expected = w0 * (1 - eps) / (1 - P / chain_euler_load(EI, L, N) * (1 - eps))
    mid = ds.x.values[:, N // 2]
    assert float(ds.kinetic_energy[-1]) < 1e-15
    assert mid[-1] == pytest.approx(expected, rel=1e-4)
    # the whole shape is the sine mode, scaled
    shape = ds.x.values[-1] / ds.x.values[0, N // 2]
    assert shape == pytest.approx(np.sin(np.pi * np.arange(N + 1) / N) * mid[-1] / w0, abs=1e-6)


def bisect(f, a, b, tol=1e-14):
    fa = f(a)
    while b - a > tol:
        c = (a + b) / 2
        if (f(c) > 0) == (fa > 0):
            a, fa = c, f(c)
        else:
            b = c
    return (a + b) / 2


def turning_number(x, y):
    """Total turning of the closed polygon through the points, in whole turns
    (a circle: 1; a figure eight: 0)."""
    dx, dy = np.roll(x, -1, axis=-1) - x, np.roll(y, -1, axis=-1) - y
    heading = np.arctan2(dy, dx)
    turn = np.roll(heading, -1, axis=-1) - heading
    turn = (turn + np.pi) % (2 * np.pi) - np.pi
    return turn.sum(axis=-1) / (2 * np.pi)


def test_contact_collision_exchanges_the_velocities(results):
    _, ds = results["contact_collision"]
    vx = ds.vx.values
    # the comments: an elastic impact of equal discs; the kink of the law at touch and
    # release makes rk4's error there O(h^2) per step: ~1e-6 of the speed at h = T/222
    assert vx[-1, 0] == pytest.approx(-1.0, abs=1e-4) and vx[-1, 1] == pytest.approx(1.0, abs=1e-4)
    assert np.max(np.abs(vx[:, 0] + vx[:, 1])) < 1e-14
    assert ds.contact_count.values.max() == 1 and ds.contact_count.values[-1] == 0
    energy = ds.kinetic_energy.values + ds.elastic_energy.values
    assert np.max(np.abs(energy - 1.0)) < 1e-4


def test_ring_stays_at_rest(results):
    _, ds = results["ring"]
    x, y = ds.x.values, ds.y.values
    assert np.hypot(x - x[0], y - y[0]).max() < 1e-10  # R = 1 m
    assert np.abs(ds.moment.values).max() < 1e-10
    assert turning_number(x[-1], y[-1]) == pytest.approx(1.0)


def test_ring_without_correct_angle_becomes_a_figure_eight():
    """As the comments say: with j9's rest angle left at +30 deg (while p9 measures -330
    deg) the ring twists through itself and, damped, settles as a figure eight (turning
    number 0)."""
    ds = simulate("ring", ["rotational_springs[8].correct_angle=false"])
    assert ds.rotational_spring_id.values[8] == "j9"
    x, y = ds.x.values, ds.y.values
    assert turning_number(x[0], y[0]) == pytest.approx(1.0)
    assert turning_number(x[-1], y[-1]) == pytest.approx(0.0, abs=1e-9)
    assert float(ds.kinetic_energy[-1]) < 1e-2 * float(ds.elastic_energy[0])  # has settled


def test_pressure_ring_settles_at_the_exact_tension_of_the_inflated_ring(results):
    """T = p R' cos(pi/N), R' = k l0 / (2 k sin(pi/N) - p cos(pi/N)) (the file's comments)."""
    _, ds = results["pressure_ring"]
    N, R, EA, p = 12, 1.0, 50.0, 2.0
    s, c = math.sin(math.pi / N), math.cos(math.pi / N)
    l0 = 2 * R * s
    k = EA / l0
    deformed = k * l0 / (2 * k * s - p * c)
    assert np.allclose(ds.spring_force.values[-1], p * deformed * c, rtol=1e-9)
    assert np.allclose(np.hypot(ds.x.values[-1], ds.y.values[-1]), deformed, rtol=1e-9)


def test_gas_cell_piston_force_follows_p_a_gamma(results):
    """Sum of the piston's reactions = m (a0 + a1) - (p w - T_left - T_right), p = p0 (A0/A)^1.4."""
    _, ds = results["gas_cell"]
    ids, springs = list(ds.point_id.values), list(ds.spring_id.values)
    top = [ids.index("t0"), ids.index("t1")]
    height = ds.y.values[:, top[0]]
    pressure = (1.0 / height) ** 1.4
    sides = ds.spring_force.values[:, [springs.index("left"), springs.index("right")]].sum(axis=1)
    accel = -0.25 * math.pi**2 * np.cos(math.pi * ds.time.values)
    expected = 2 * accel - (2.0 * pressure - sides)
    assert np.allclose(ds.reaction_y.values[:, top].sum(axis=1), expected, rtol=1e-12, atol=1e-12)
    assert pressure[-1] == pytest.approx(2**1.4)


def test_dam_wall_clamp_carries_the_waters_horizontal_force(results):
    """The horizontal force of water on any wall shape is that on its vertical projection,
    rho g h^2 / 2 (the consistent nodal loads integrate p dy exactly along each straight
    spring); settled (damped near critically for 2 s: the motion is ~1e-13 m/s), the clamp
    carries all of it. The balance load_work = kinetic + elastic + damping dissipation closes
    to RK4's truncation error: 1.2e-6 of the water's work at this step, 1.4e-8 at half of it
    (measured), so 1e-5 leaves a margin and a missing term (which would not shrink) shows."""
    _, ds = results["dam_wall"]
    force = 1000.0 * 9.81 * 1.0**2 / 2
    assert ds.reaction_x.values[-1].sum() == pytest.approx(-force, rel=1e-12)
    assert np.abs(ds.vx.values[-1]).max() < 1e-9
    assert ds.x.values[-1, -1] > 0.1  # the wall leans away from the water (+x)
    balance = ds.kinetic_energy.values + ds.elastic_energy.values + ds.damping_dissipation.values - ds.load_work.values
    assert np.abs(balance - balance[0]).max() < 1e-5 * ds.load_work.values[-1]


def test_lattice_energy_symmetry_and_decay(results):
    _, ds = results["lattice"]
    nx, ny, c, m, v0 = 5, 4, 0.01, 1.0, 0.1
    kick = nx * m * v0**2 / 2
    energy = ds.kinetic_energy.values + ds.elastic_energy.values
    assert energy[0] == pytest.approx(kick)
    # balance: RK4 changes an invariant by at most ~(omega h)^4 / 120 per radian of the
    # fastest motion; omega_max ~ 30 rad/s, h = 1e-3, 20 s: ~1e-5 at worst, and far less
    # since the fast modes carry little energy. 1e-6 of the kick still exposes any
    # missing term (dissipation alone is ~20 % of the kick by the end).
    assert np.abs(energy + ds.damping_dissipation.values - kick).max() < 1e-6 * kick
    # Mass-proportional damping removes 2 c * kinetic; averaged over many periods the
    # kinetic energy is half the total, so the total decays as exp(-c t). Over 20 s
    # (tens of periods of the lowest mode) the averaging error is well below 1 %.
    assert energy[-1] / kick == pytest.approx(math.exp(-c * ds.time.values[-1]), rel=0.01)
    # mirror symmetry about x = 2 (round-off only breaks it)
    x = ds.x.values.reshape(-1, ny, nx)
    y = ds.y.values.reshape(-1, ny, nx)
    assert np.abs(x + x[:, :, ::-1] - (nx - 1)).max() < 1e-10
    assert np.abs(y - y[:, :, ::-1]).max() < 1e-10
    # the bottom row is fixed, the top row moved
    assert np.all(x[:, 0, :] == np.arange(nx)) and np.all(y[:, 0, :] == 0)
    assert np.abs(y[:, -1, :] - (ny - 1)).max() > 0.005


def portal_frame_sway(h, b, EI, EA, F):
    """Sway of the continuum portal frame (Euler–Bernoulli members with axial stretch,
    clamped feet, rigid corners) under F/2 at each corner: the direct stiffness method with
    the exact 6x6 element matrix of each member (one element per member is exact)."""
    nodes = [(0.0, 0.0), (0.0, h), (b, h), (b, 0.0)]
    K = np.zeros((12, 12))
    for a, c in ((0, 1), (1, 2), (3, 2)):
        dx, dy = np.subtract(nodes[c], nodes[a])
        L = math.hypot(dx, dy)
        cs, sn = dx / L, dy / L
        k = np.array(
            [
                [EA / L, 0, 0, -EA / L, 0, 0],
                [0, 12 * EI / L**3, 6 * EI / L**2, 0, -12 * EI / L**3, 6 * EI / L**2],
                [0, 6 * EI / L**2, 4 * EI / L, 0, -6 * EI / L**2, 2 * EI / L],
                [-EA / L, 0, 0, EA / L, 0, 0],
                [0, -12 * EI / L**3, -6 * EI / L**2, 0, 12 * EI / L**3, -6 * EI / L**2],
                [0, 6 * EI / L**2, 2 * EI / L, 0, -6 * EI / L**2, 4 * EI / L],
            ]
        )
        T = np.zeros((6, 6))
        T[:3, :3] = T[3:, 3:] = [[cs, sn, 0], [-sn, cs, 0], [0, 0, 1]]
        dofs = [3 * a, 3 * a + 1, 3 * a + 2, 3 * c, 3 * c + 1, 3 * c + 2]
        K[np.ix_(dofs, dofs)] += T.T @ k @ T
    free = [3, 4, 5, 6, 7, 8]  # B and C; A and D are clamped
    load = np.zeros(12)
    load[3] = load[6] = F / 2
    u = np.linalg.solve(K[np.ix_(free, free)], load[free])
    return (u[0] + u[3]) / 2


def frame_sway(ds):
    ids = list(ds.point_id.values)
    b, c = ids.index("frame.B"), ids.index("frame.C")
    return float((ds.x.values[-1, b] - ds.x.values[0, b] + ds.x.values[-1, c] - ds.x.values[0, c]) / 2)


def test_frame_sways_as_the_portal_frame_formula_says(results):
    """The comments' figures: slope-deflection K = 24 EI / h^3 (1 + 6 rho) / (4 + 6 rho) =
    1500 N/m; the continuum frame with the columns' axial stretch sways 0.21 % more; the
    chain converges to it at second order in N from the soft side. Checked: the settled
    sway against the continuum at N = 16 (as shipped) and N = 8, the observed order
    log2(e8 / e16) = 2 within 0.05 (the next term is O(N^-4), 1/64 of the error at N = 8, and
    what the run adds, transient 3e-7 and geometric nonlinearity O(F^2) ~ 4e-7 of the sway,
    is below 1e-4 of e16), and the moments of the clamp and corner joints against
    slope-deflection's 0.3 F h and 0.2 F h (1 %: they sit half a segment from the nodes)."""
    _, ds = results["frame"]
    h, b, EI, EA, F = 1.0, 1.5, 100.0, 1.0e5, 1.0
    rho = (EI / b) / (EI / h)
    K = 24 * EI / h**3 * (1 + 6 * rho) / (4 + 6 * rho)
    assert K == pytest.approx(1500.0)
    exact = portal_frame_sway(h, b, EI, EA, F)
    assert exact * K / F == pytest.approx(1.0021, abs=1e-4)  # the axial stretch, as the comments say
    assert float(ds.kinetic_energy[-1]) < 1e-15  # settled
    sway16 = frame_sway(ds)
    assert sway16 == pytest.approx(0.6729e-3, abs=1e-7)  # the figure in the comments
    e16 = sway16 / exact - 1
    e8 = frame_sway(simulate("frame", ["parameters.N=8"])) / exact - 1
    assert 0 < e16 < e8 and e16 == pytest.approx(0.0072, abs=5e-4)
    assert math.log2(e8 / e16) == pytest.approx(2.0, abs=0.05)
    moments = dict(zip(ds.rotational_spring_id.values, ds.moment.values[-1]))
    for joint in ("frame.A.clamp.r0", "frame.D.clamp.r0"):
        assert abs(moments[joint]) == pytest.approx(0.3 * F * h, rel=0.01)
    for joint in ("frame.B.r0", "frame.C.r0"):
        assert abs(moments[joint]) == pytest.approx(0.2 * F * h, rel=0.01)


def test_table_lattice_is_the_lattice(results):
    """table_lattice.yaml reads the points, springs and rotational springs of lattice.yaml
    from CSV tables: the same elements in the same order, so the same run to the last bit."""
    _, ds = results["table_lattice"]
    _, reference = results["lattice"]
    for name in ("x", "y", "vx", "vy", "spring_force", "moment", "kinetic_energy", "elastic_energy"):
        assert np.array_equal(ds[name].values, reference[name].values), name
    assert list(ds.point_id.values) == list(reference.point_id.values)


def test_shallow_arch_snaps_through(results):
    """Displacement control at the crown traces the whole path: a limit point, a branch of
    negative load (the arch pulls the crown: what a load-controlled arch jumps across), and
    the stiffening inverted arch (numbers as the file's comments quote)."""
    import sys

    sys.path.insert(0, str(SCENARIOS.parent / "scripts"))
    from plot_arch import crown_path

    _, ds = results["shallow_arch"]
    u, load, _ = crown_path(ds)
    h = 0.05
    before = u < h
    limit = int(np.argmax(np.where(before, load, -np.inf)))
    assert load[limit] == pytest.approx(6.35, rel=0.02) and u[limit] / h == pytest.approx(0.58, abs=0.03)
    assert load.min() < -1.5  # the unstable branch: negative stiffness and negative load
    assert u[np.argmin(load)] / h == pytest.approx(1.69, abs=0.05)
    assert load[-1] > 2 * load[limit]  # inverted and stretched: stiffening
