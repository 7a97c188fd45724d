"""Arc-length continuation (`solver: {method: static, control: arc_length}`,
fydik_cli/continuation.py) against equilibrium paths known independently of it: the
shallow two-bar (von Mises) truss in closed form, through both its limit points, run as
users run it (the command line, the file read with xarray); the shallow arch's path under
load control against the same arch's equilibria under displacement control; and the bad
options refused with their place in the YAML.

Every equilibrium is converged to solver.tolerance = 1e-9 of the force scale (the largest
applied or internal force on any dof so far): the unbalance on each free dof is at most
that, which is what the tolerances below are made of.
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import fydik_cli as fydik

sys.path.insert(0, str(Path(__file__).parent))
from test_verification import simulate  # noqa: E402

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"
TOLERANCE = 1e-9

# --- the von Mises truss -------------------------------------------------------------------

A, H, K, P = 1.0, 0.2, 1000.0, 5.0
"""scenarios/static_snap_through.yaml's half span, rise, bar stiffness and load at λ = 1."""
L0 = math.hypot(A, H)


def truss_load(y):
    """The apex's vertical equilibrium at height y: two linear bars of axial force
    k (l − l0), l = sqrt(a² + y²), pull it with 2 k (l − l0) y / l down; the load P(y)
    balances it: P(y) = 2 k y (l0 / l − 1) (down positive)."""
    return 2 * K * y * (L0 / np.hypot(A, y) - 1)


def truss_limit():
    """(y*, P_max): dP/dy = 2 k (l0 a² / l³ − 1) = 0 at l* = (l0 a²)^(1/3)."""
    length = (L0 * A * A) ** (1 / 3)
    y = math.sqrt(length**2 - A * A)
    return y, float(truss_load(y))


def run_cli(scenario: Path, out: Path, *overrides: str) -> subprocess.CompletedProcess:
    sets = [arg for o in overrides for arg in ("--set", o)]
    return subprocess.run(
        [sys.executable, "-m", "fydik_cli", "run", str(scenario), "-o", str(out), *sets],
        capture_output=True,
        text=True,
    )


@pytest.fixture(scope="module")
def truss(tmp_path_factory):
    out = tmp_path_factory.mktemp("truss") / "truss.nc"
    done = run_cli(SCENARIOS / "static_snap_through.yaml", out)
    assert done.returncode == 0, done.stderr
    return xr.load_dataset(out, decode_times=False)


def test_the_truss_path_is_the_closed_form_through_both_limit_points(truss):
    """Every frame (apex height y, load factor λ) on P(y) = λ P: the unbalance on the apex's
    y is exactly λ P − P(y), at most 1e-9 of the force scale, which is at most the larger of
    the load and the largest internal force on a dof (a support carries a bar's force, the
    apex two bars' vertical parts). The path passes the limit point y*, the flat bars (y = 0,
    λ = 0), the second limit point −y* and rises again on the inverted branch beyond λ = 1;
    the apex never moves sideways (symmetric)."""
    apex = list(truss.point_id.values).index("apex")
    y, lam = truss.y.values[:, apex], truss.load_factor.values
    scale = max(float(np.abs(lam).max()) * P, 2 * float(np.abs(truss.spring_force.values).max()))
    assert np.abs(lam * P - truss_load(y)).max() <= TOLERANCE * scale
    y_star, _ = truss_limit()
    assert y.max() == pytest.approx(H) and y.min() < -y_star and lam[-1] > 1
    assert np.all(np.diff(y) < 0)  # along the path, never back
    assert np.any((y > 0) & (lam < 0)) is np.False_ and np.any((y < 0) & (y > -y_star) & (lam < 0))
    assert np.all(truss.x.values[:, apex] == 0.0)


def test_the_truss_limit_load_is_the_closed_form_maximum(truss):
    """The largest λ P of the near branch is the closed-form P_max, within the sampling: the
    frames bracket y* and P_max − P(y) <= |P''| (y − y*)² / 2 (to third order) for the
    frame nearest y*; the tangent has one negative eigenvalue (the apex's stiffness) between
    the two limit points and none outside them."""
    apex = list(truss.point_id.values).index("apex")
    y, lam = truss.y.values[:, apex], truss.load_factor.values
    y_star, p_max = truss_limit()
    nearest = float(np.abs(y - y_star).min())
    curvature = abs(float(truss_load(y_star + 1e-4) - 2 * truss_load(y_star) + truss_load(y_star - 1e-4))) / 1e-8
    largest = float(lam[y > 0].max()) * P  # on the near branch (the far one rises without bound)
    assert largest <= p_max + TOLERANCE * 2 * K
    assert p_max - largest <= 1.01 * curvature * nearest**2 / 2
    assert p_max == pytest.approx(3.019, abs=1e-3) and y_star == pytest.approx(0.1147, abs=1e-4)  # the comment's
    unstable = truss.unstable_modes.values
    assert np.all(unstable[np.abs(y) < y_star - nearest / 2] == 1)
    assert np.all(unstable[np.abs(y) > y_star + nearest / 2] == 0)
    assert 0 < int((unstable == 1).sum()) < y.size - 1


def test_the_truss_supports_carry_the_load_factors_load(truss):
    """The reactions are of the loads at λ (not of the load the time function gives at the
    frame's time): Σ reaction_y = λ P at every frame, to the unbalance summed over the
    two free dofs; the held apex-free truss has no horizontal resultant."""
    lam = truss.load_factor.values
    scale = max(float(np.abs(lam).max()) * P, 2 * float(np.abs(truss.spring_force.values).max()))
    assert truss.reaction_y.values.sum(axis=1) == pytest.approx(lam * P, abs=2 * TOLERANCE * scale)
    assert np.abs(truss.reaction_x.values.sum(axis=1)).max() <= 2 * TOLERANCE * scale


def test_load_control_stops_at_the_truss_limit_point(tmp_path):
    """The same truss under control: time (the load ramped to 5 N, above P_max = 3.02 N, in
    steps of 0.25 N) has no equilibrium near the limit point: the run stops there with a
    clear message unless relaxation lands on the inverted branch; either way none of its
    frames lies beyond the limit load on the near branch."""
    out = tmp_path / "truss.nc"
    done = run_cli(
        SCENARIOS / "static_snap_through.yaml",
        out,
        "solver.control=time",
        "solver.arc_length=null",
        "solver.step=0.05",
        "solver.end_time=1",
    )
    path = out if done.returncode == 0 else tmp_path / "truss.partial.nc"
    ds = xr.load_dataset(path, decode_times=False)
    apex = list(ds.point_id.values).index("apex")
    y_star, p_max = truss_limit()
    near = ds.y.values[:, apex] > y_star
    assert np.all(5.0 * ds.time.values[near] <= p_max)
    assert "load_factor" not in ds and "unstable_modes" in ds  # no load factor under control: time


# --- the shallow arch: load control through its limit points ---------------------------------

ARCH_LOAD = 10.0
"""The crown load (N) at λ = 1, above the arch's limit load 6.344 N."""


def arch_text(path: str) -> str:
    """scenarios/static_arch.yaml with a crown load instead of the prescribed crown motion:
    its supports are the arch's pinned ends, then `path` (YAML lines) decides the rest."""
    text = (SCENARIOS / "static_arch.yaml").read_text()
    kept = [line for line in text.splitlines() if not line.startswith(("supports:", "  - {at: arch.10", "solver:"))]
    return "\n".join(kept) + "\n" + path


def test_the_arch_under_load_is_its_displacement_controlled_path():
    """The arch under a crown load, arc-length through its limit load, its unstable branch
    and back: each frame is the equilibrium the displacement-controlled static analysis
    (static_arch.yaml's drive) finds with the crown held at the same place, its crown
    force −reaction_y = λ P. The two differ by the unbalances of the two solutions (each
    free dof's <= 1e-9 of the scale, the largest internal force ~1e2 N here, summed over the
    40 dofs): 1e-5 N."""
    loaded = arch_text(
        f"loads:\n  - {{point: arch.10, force: [0, {-ARCH_LOAD}], time: {{type: ramp, duration: T}}}}\n"
        "solver: {method: static, control: arc_length, step: T / 60, end_time: T}\n"
    )
    path = simulate(loaded)
    crown = list(path.point_id.values).index("arch.10")
    travel = path.y.values[:, crown] - path.y.values[0, crown]
    lam = path.load_factor.values
    near = travel > -0.05  # the crown less than h down: the near branch
    assert 6.2 < float(lam[near].max()) * ARCH_LOAD <= 6.3443  # the limit load 6.344 N, sampled
    assert lam.min() < 0 and lam[-1] > 0  # through the snap and onto the far branch
    table = (
        f"supports:\n  - {{at: arch.10, prescribed: {{y: {{type: table, times: {list(range(travel.size))}, "
        f"values: {[float(v) for v in travel]}}}}}}}\n"
        f"solver: {{method: static, step: 1, end_time: {travel.size - 1}}}\n"
    )
    held = simulate(arch_text(table))
    assert held.y.values[:, crown] == pytest.approx(path.y.values[:, crown], abs=1e-15)
    assert -held.reaction_y.values[:, crown] == pytest.approx(lam * ARCH_LOAD, abs=1e-5)
    assert held.x.values == pytest.approx(path.x.values, abs=1e-8)


def test_arc_length_steps_grow_where_newton_converges_fast():
    """The step rule: an increment that took I iterations is followed by one of arc
    length sqrt(I_d / I) times it, at most twice it and at most max_length. The linear
    bar needs 0 or 1 corrections: each increment is twice the last until max_length."""
    text = (
        "name: bar\npoints:\n  - {id: wall, x: 0, y: 0, mass: 1, fixed: [x, y]}\n"
        "  - {id: end, x: 1, y: 0, mass: 1, fixed: [y]}\n"
        "springs:\n  - {id: bar, points: [wall, end], function: {type: linear, k: 100}}\n"
        "loads:\n  - {point: end, force: [2, 0], time: {type: ramp, duration: 1}}\n"
        "solver: {method: static, control: arc_length, step: 1, end_time: 6, "
        "arc_length: {length: 0.001, max_length: 0.01}}\noutput: {every: 1}\n"
    )
    ds = simulate(text)
    moved = np.diff(ds.x.values[:, 1])
    assert moved == pytest.approx([0.001, 0.002, 0.004, 0.008, 0.01, 0.01], rel=1e-9)
    assert ds.load_factor.values == pytest.approx((ds.x.values[:, 1] - 1) * 100 / 2, abs=1e-12)


# --- bad options ------------------------------------------------------------------------------

BAR = """name: bar
points:
  - {id: wall, x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {id: end, x: 1, y: 0, mass: 1, fixed: [y]}
springs:
  - {id: bar, points: [wall, end], function: {type: linear, k: 100}}
loads:
  - {point: end, force: [2, 0], time: {type: ramp, duration: 1}}
solver: {method: static, control: arc_length, step: 1, end_time: 4}
"""


@pytest.mark.parametrize(
    "change, expected",
    [
        (
            ("method: static, control", "method: rk4, control"),
            "solver (line 9): control: arc_length is a static analysis: give method: static (not rk4)",
        ),
        (
            ("control: arc_length,", "arc_length: {iterations: 3},"),
            "solver (line 9): arc_length sets the increments of control: arc_length: give control: arc_length too",
        ),
        (("end_time: 4}", "end_time: 4, arc_length: {iterations: 0}}"), "solver.arc_length.iterations (line 9)"),
        (("control: arc_length", "control: arclength"), "solver.control (line 9): input should be 'time' or"),
        (
            ("fixed: [y]}", "fixed: [y], prescribed: {x: {type: ramp, duration: 1, amplitude: 0.1}}}"),
            "solver.control (line 9): arc_length follows the loads, its load factor found with the displacements: "
            "no motion can be prescribed (1 point(s) have one, the first 'end')",
        ),
        (("time: {type: ramp, duration: 1}", "time: {type: constant}"), "solver.control: arc_length scales"),
    ],
    ids=["not-static", "options-without-control", "iterations", "unknown-control", "prescribed", "no-load-change"],
)
def test_bad_arc_length_options_are_refused_with_their_place(tmp_path, change, expected):
    scenario = tmp_path / "bar.yaml"
    scenario.write_text(BAR.replace(*change))
    out = tmp_path / "bar.nc"
    done = run_cli(scenario, out)
    assert done.returncode == 2, done.stderr
    assert expected in done.stderr
    assert "Traceback" not in done.stderr and not out.exists() and not (tmp_path / "bar.partial.nc").exists()


def test_an_arc_length_run_stopped_and_resumed_is_the_uninterrupted_one_bit_for_bit(tmp_path):
    """The continuation carries its arc length, load factor and last increment in the
    checkpoint: the truss stopped after increment 12 (past the limit point) and resumed
    writes the same file as a run without a stop."""
    from test_checkpoint import _same, _stop_after

    from fydik_cli import checkpoint as ck
    from fydik_cli.errors import Interrupted

    loaded = fydik.load_file(SCENARIOS / "static_snap_through.yaml")
    reference = fydik.run(loaded, tmp_path / "reference.nc").path
    target = tmp_path / "truss.nc"
    settings = ck.settings(loaded.scenario.output, target, "1")
    with pytest.raises(Interrupted):
        fydik.run(loaded, target, progress=_stop_after(12), checkpoint=settings)
    assert "arc_length" in ck.read(settings.path).arrays
    fydik.run(loaded, target, checkpoint=settings, resume=True)
    _same(target, reference)


# --- the post-buckled pinned column -----------------------------------------------------------


def bowed_column_text(N: int, ratios: list[float], EI: float = 1.0, EA: float = 1.0e6, L: float = 1.0) -> str:
    """A pinned–pinned column of N links (springs EA / l, rest length l) and N − 1 joints
    (rotational springs EI / l, rest angle 0: straight), pinned at p0 and on a roller at pN,
    under an axial end load of the given multiples of the chain's critical load
    4 EI / l² sin²(π / 2N), one a load step. It starts bowed (link angles of half a sine
    with the elastica's end slope at the first load), so that Newton finds the buckled
    equilibrium, not the straight one (an equilibrium too, unstable)."""
    l = L / N
    critical = 4 * EI / l**2 * math.sin(math.pi / (2 * N)) ** 2
    theta = start_angles(N, ratios[0])
    xs = np.concatenate([[0.0], np.cumsum(l * np.cos(theta))])
    ys = np.concatenate([[0.0], np.cumsum(l * np.sin(theta))])
    ys[N] = 0.0  # on the roller's line (the sum is 0 to round-off: the angles are antisymmetric)
    lines = ["name: bowed_column", "points:"]
    for i in range(N + 1):
        fixed = ", fixed: [x, y]" if i == 0 else (", fixed: [y]" if i == N else "")
        lines.append(f"  - {{id: p{i}, x: {float(xs[i])!r}, y: {float(ys[i])!r}, mass: 1.0{fixed}}}")
    lines.append("springs:")
    lines += [
        f"  - {{id: s{i}, points: [p{i}, p{i + 1}], rest_length: {l!r}, function: {{type: linear, k: {EA / l!r}}}}}"
        for i in range(N)
    ]
    lines.append("rotational_springs:")
    lines += [
        f"  - {{springs: [s{i}, s{i + 1}], rest_angle: 0.0, correct_angle: true, "
        f"function: {{type: linear, k: {EI / l!r}}}}}"
        for i in range(N - 1)
    ]
    top = max(ratios)
    times = list(range(len(ratios) + 1))
    values = [ratios[0] / top] + [r / top for r in ratios]
    lines.append("loads:")
    lines.append(
        f"  - {{point: p{N}, force: [{-top * critical!r}, 0.0], "
        f"time: {{type: table, times: {times}, values: {values}}}}}"
    )
    lines.append(f"solver: {{method: static, step: 1.0, end_time: {len(ratios)}}}")
    lines.append("output: {every: 1, variables: [position, spring_force, moment, static]}")
    return "\n".join(lines) + "\n"


def elastica_deflection(ratio: float) -> float:
    """The inextensible pinned elastica's midspan deflection over its length at P / P_E =
    ratio: P / P_E = (2 K(p) / π)² and δ / L = p / K(p), p = sin(α / 2), α the end slope
    (Timoshenko & Gere, Theory of Elastic Stability, § 2.7); K the complete elliptic
    integral of the first kind (scipy's ellipk takes m = p²)."""
    from scipy.optimize import brentq
    from scipy.special import ellipk

    p = brentq(lambda p: (2 * ellipk(p * p) / math.pi) ** 2 - ratio, 1e-12, 1 - 1e-12, xtol=1e-15)
    return p / float(ellipk(p * p))


def start_angles(N: int, ratio: float) -> np.ndarray:
    """Link angles of a half sine with the elastica's end slope α at P / P_E = ratio
    (p = sin(α / 2) = (π / 2) K(p)⁻¹ ... from δ / L = p / K(p) and K(p) = (π / 2) √ratio)."""
    p = elastica_deflection(ratio) * math.pi / 2 * math.sqrt(ratio)
    return 2 * math.asin(p) * np.cos(np.pi * (np.arange(N) + 0.5) / N)


def chain_post_buckled(N: int, ratio: float, EI: float = 1.0, EA: float = 1.0e6, L: float = 1.0):
    """The discrete column's own buckled equilibrium, independent of the engine: the end
    load P = ratio × the chain's critical load, its link angles θ_i the unknowns. The roller
    carries no lateral force (moments about p0), so each link carries (−P, 0): it is
    shortened by P cos θ_i l / EA, and the part beyond joint j turns it by −P y_j, which its
    rotational spring balances: (EI / l)(θ_(j+1) − θ_j) = −P y_j; with y_N = 0 that is N
    equations. Returns the points' (x, y)."""
    from scipy.optimize import fsolve

    l = L / N
    load = ratio * 4 * EI / l**2 * math.sin(math.pi / (2 * N)) ** 2

    def shape(theta):
        lengths = l - load * np.cos(theta) * l / EA
        return (
            np.concatenate([[0.0], np.cumsum(lengths * np.cos(theta))]),
            np.concatenate([[0.0], np.cumsum(lengths * np.sin(theta))]),
        )

    def unbalance(theta):
        _, y = shape(theta)
        return np.concatenate([EI / l * np.diff(theta) + load * y[1:N], [y[N] / l]])

    theta = fsolve(unbalance, start_angles(N, ratio), xtol=1e-14, full_output=True)[0]
    assert np.abs(unbalance(theta)).max() < 1e-12 * load  # solved (to round-off)
    x, y = shape(theta)
    assert y.max() > 0.01 * L  # and buckled: the straight column (θ = 0) solves it too
    return x, y


RATIOS = [1.5, 1.3, 1.1, 1.02]
"""P / P_cr of the column: each a run of one load step from the elastica's bow at that load
(Newton from the 1.3 P_cr equilibrium does not reach the 1.1 one in a single step of the
load: it is drawn to the straight, unstable equilibrium)."""


def test_the_post_buckled_column_is_the_discrete_chains_equilibrium():
    """The column of N = 10 above its critical load, against the chain's own buckled
    equilibrium: every point within 1e-7 L at each load. The unbalance is <= 1e-9 of the
    force scale (the load and the links' forces, ~ 1.5 P_cr ~ 15 N) and the least
    stiffness of the buckled column is its first mode's ~ 2 (P − P_cr) / L... ~ 0.4 N/m
    at 1.02 P_cr (a point moves r / k_min): 1.5e-8 × 15 / 0.4 ~ 4e-8 L; and every state is
    stable (no negative eigenvalue: the buckled branch, not the straight one)."""
    N = 10
    mid = []
    for ratio in RATIOS:
        ds = simulate(bowed_column_text(N, [ratio]))
        x, y = chain_post_buckled(N, ratio)
        assert ds.x.values[-1] == pytest.approx(x, abs=1e-7), ratio
        assert ds.y.values[-1] == pytest.approx(y, abs=1e-7), ratio
        assert int(ds.unstable_modes.values[-1]) == 0, ratio
        mid.append(float(ds.y.values[-1, N // 2]))
    assert np.all(np.diff(mid) < 0) and mid[-1] > 0.05  # buckled at each load, less as P falls


def test_the_post_buckled_column_converges_to_the_elastica():
    """The midspan deflection of the chain of N = 8, 16, 32 links at P = 1.3 P_cr(N)
    against the elastica's p / K(p) at P / P_E = 1.3: the chain's error falls at second
    order in 1 / N (its joints are a midpoint rule of the curvature; the links' shortening
    P / EA ~ 1e-5 is below the N = 32 error ~ 1e-3). The load ratio is the chain's own
    critical load's, as Timoshenko's relation is to P_E, so the comparison is of the
    post-buckling shape alone."""
    sizes = [8, 16, 32]
    errors = []
    for N in sizes:
        ds = simulate(bowed_column_text(N, [1.3]))
        errors.append(float(ds.y.values[-1, N // 2]) / elastica_deflection(1.3) - 1)
    order = float(np.polyfit(np.log(1 / np.array(sizes)), np.log(np.abs(errors)), 1)[0])
    assert order == pytest.approx(2.0, abs=0.15), errors
    assert abs(errors[-1]) < 2e-3
