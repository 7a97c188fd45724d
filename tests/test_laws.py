"""Unit tests, one law and one element at a time (MODEL.md; STYLE.md "Tests we expect").

- every force law: hand values (pools built per engine/codes.py and through compile_scene),
  E(0) = 0 and F = dE/dx by finite differences, including both table extrapolations;
- time functions: hand values, f' and f'' against finite differences;
- a spring: forces sum to zero, lie along the spring, tension pulls the points together;
- a rotational spring: forces sum to zero with zero total moment, couples M/l
  perpendicular to the springs, a positive M turns the springs back toward the rest angle;
- all 8 orientations of a bend agree (default rest angle, and explicit rest angle with
  correct_angle), and the correct-angle rule rounds to the nearest whole turn;
- F = −grad E for a whole random structure.
"""

from __future__ import annotations

import itertools
import math
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

sys.path.insert(0, str(Path(__file__).parent))
import naive  # noqa: E402

from fydik_cli.compile import compile_scene  # noqa: E402
from fydik_cli.engine import codes  # noqa: E402
from fydik_cli.engine.laws import law_energy, law_value, time_value  # noqa: E402
from fydik_cli.engine.rhs import evaluate, measure  # noqa: E402
from fydik_cli.engine.scene import new_frames  # noqa: E402
from fydik_cli.scenario import load_text  # noqa: E402

TWO_PI = 2.0 * math.pi
SOLVER = {"method": "rk4", "step": 1.0e-4, "end_time": 0.01}


# --- helpers ----------------------------------------------------------------------------------


def compile_data(data):
    data = {"name": "unit", "solver": SOLVER, **data}
    return compile_scene(load_text(yaml.safe_dump(data, sort_keys=False)))


def pooled(kind, params, junk=3):
    """(kind, pool, start) with the parameters behind `junk` unrelated numbers, so that a
    law that ignores its offset fails."""
    pool = np.array([7.5] * junk + [float(v) for v in params])
    return kind, pool, junk


LINEAR = pooled(codes.LINEAR, [3.0])
ASYMMETRIC = pooled(codes.ASYMMETRIC_LINEAR, [2.0, 5.0])
POLYNOMIAL = pooled(codes.POLYNOMIAL, [4, 1.0, 2.0, 0.0, 4.0])  # 1 + 2x + 4x³
TABLE_X, TABLE_Y = [-1.0, 0.0, 2.0], [-2.0, 0.0, 3.0]
TABLE_LINEAR = pooled(codes.TABLE, [3, 0.0, *TABLE_X, *TABLE_Y])
TABLE_CONSTANT = pooled(codes.TABLE, [3, 1.0, *TABLE_X, *TABLE_Y])
# a table whose range does not contain 0 and that does not pass through the origin
TABLE_OFFSET_LINEAR = pooled(codes.TABLE, [3, 0.0, 1.0, 2.0, 4.0, 1.0, 3.0, 2.0])
TABLE_OFFSET_CONSTANT = pooled(codes.TABLE, [3, 1.0, 1.0, 2.0, 4.0, 1.0, 3.0, 2.0])
TABLE_TWO = pooled(codes.TABLE, [2, 1.0, -0.5, 0.5, -1.0, 2.0])

ALL_LAWS = {
    "linear": (LINEAR, [0.0]),
    "asymmetric": (ASYMMETRIC, [0.0]),
    "polynomial": (POLYNOMIAL, []),
    "table_linear": (TABLE_LINEAR, TABLE_X),
    "table_constant": (TABLE_CONSTANT, TABLE_X),
    "table_offset_linear": (TABLE_OFFSET_LINEAR, [1.0, 2.0, 4.0]),
    "table_offset_constant": (TABLE_OFFSET_CONSTANT, [1.0, 2.0, 4.0]),
    "table_two_points": (TABLE_TWO, [-0.5, 0.5]),
}


def forces(compiled, state=None, t=0.0, committed=None):
    """Resultant force on each point (m·a from evaluate), n×2."""
    sc = compiled.scene
    n = compiled.n_points
    state = (compiled.initial_state if state is None else state).copy()
    committed = (compiled.initial_angles if committed is None else committed).copy()
    deriv = np.zeros_like(state)
    status = evaluate(sc, t, state, deriv, committed, np.zeros(sc.rot_i.size), np.zeros(n), np.zeros(n))
    assert status == codes.OK
    return np.c_[deriv[2 * n : 3 * n], deriv[3 * n : 4 * n]] * sc.mass[:, None]


def measured(compiled, state, committed=None):
    """(rotations, moments, energies) from measure()."""
    sc = compiled.scene
    committed = compiled.initial_angles if committed is None else committed
    frames = new_frames(1, moment=sc.rot_i.size, rotation=sc.rot_i.size, energy=len(codes.ENERGIES))
    measure(sc, 0.0, state, committed.copy(), np.zeros(sc.rot_i.size), np.zeros(0), np.zeros(0), frames, 0)
    return frames.rotation[0], frames.moment[0], frames.energy[0]


def state_with(compiled, xy):
    n = compiled.n_points
    state = compiled.initial_state.copy()
    state[0:n], state[n : 2 * n] = xy[:, 0], xy[:, 1]
    return state


def cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def relative_turn(pi, pj, pk):
    """Signed turn (−π, π] from direction i→j to direction j→k, by arctan2."""
    u, w = pj - pi, pk - pj
    return float(np.arctan2(cross(u, w), u @ w))


def wrap(a):
    return math.pi - (math.pi - a) % TWO_PI


# --- laws: hand values --------------------------------------------------------------------------


@pytest.mark.parametrize(
    "law, x, force, energy",
    [
        (LINEAR, 0.5, 1.5, 0.375),
        (LINEAR, -2.0, -6.0, 6.0),
        (ASYMMETRIC, 0.3, 0.6, 0.09),
        (ASYMMETRIC, -0.3, -1.5, 0.225),
        (ASYMMETRIC, 0.0, 0.0, 0.0),
        (POLYNOMIAL, 0.5, 2.5, 0.8125),  # F = 1 + 1 + 0.5; E = x + x² + x⁴
        (POLYNOMIAL, -1.0, -5.0, 1.0),
        (POLYNOMIAL, 0.0, 1.0, 0.0),  # prestress: a force at zero elongation
        (TABLE_LINEAR, 1.0, 1.5, 0.75),
        (TABLE_LINEAR, -0.5, -1.0, 0.25),
        (TABLE_LINEAR, 2.0, 3.0, 3.0),
        (TABLE_LINEAR, 3.0, 4.5, 6.75),  # continues the last segment (slope 1.5)
        (TABLE_LINEAR, -2.0, -4.0, 4.0),  # continues the first segment (slope 2)
        (TABLE_CONSTANT, 3.0, 3.0, 6.0),  # holds 3 beyond x = 2: 3 + 3·1
        (TABLE_CONSTANT, -2.0, -2.0, 3.0),  # holds −2 below x = −1: 1 + 2·1
        (TABLE_CONSTANT, 0.5, 0.75, 0.1875),
        # x = [1, 2, 4], y = [1, 3, 2]: linear extrapolation gives F(0) = −1, F(x) = 2x − 1 below 2
        (TABLE_OFFSET_LINEAR, 0.0, -1.0, 0.0),
        (TABLE_OFFSET_LINEAR, 1.5, 2.0, 0.75),  # ∫0^1.5 (2u − 1) du = 2.25 − 1.5
        (TABLE_OFFSET_LINEAR, 5.0, 1.5, 2.0 + 5.0 + 1.75),  # [0,2]: 2; [2,4]: 5; [4,5]: 2 − 0.25
        (TABLE_OFFSET_CONSTANT, 0.0, 1.0, 0.0),
        (TABLE_OFFSET_CONSTANT, -1.0, 1.0, -1.0),
        (TABLE_OFFSET_CONSTANT, 3.0, 2.5, 1.0 + 2.0 + 2.75),  # [0,1]: 1; [1,2]: 2; [2,3]: 2.75
        (TABLE_TWO, 0.25, 1.25, 0.21875),  # F = 0.5 + 3u: 0.5·0.25 + 1.5·0.25²
        (TABLE_TWO, 1.0, 2.0, 0.625 + 1.0),  # [0, 0.5]: 0.625; then held at 2
    ],
    ids=lambda v: None,
)
def test_law_hand_values(law, x, force, energy):
    kind, pool, start = law
    assert law_value(kind, pool, start, x) == pytest.approx(force, rel=1e-14, abs=1e-15)
    assert law_energy(kind, pool, start, x) == pytest.approx(energy, rel=1e-14, abs=1e-15)


def test_table_two_points_hand_energy():
    """The compact hand value above, spelled out: F = 0.5 + 3u on [−0.5, 0.5]."""
    kind, pool, start = TABLE_TWO
    assert law_value(kind, pool, start, 0.0) == pytest.approx(0.5)
    assert law_energy(kind, pool, start, 0.25) == pytest.approx(0.5 * 0.25 + 1.5 * 0.25**2)
    assert law_energy(kind, pool, start, 1.0) == pytest.approx(0.5 * 0.5 + 1.5 * 0.25 + 2.0 * 0.5)


def test_laws_through_compile_scene():
    """The compiler encodes each law type (named, inline, with parameter expressions) into
    the pool in the documented layout; the engine then gives the hand values."""
    data = {
        "parameters": {"EA": 6.0, "l": 2.0},
        "functions": {"axial": {"type": "linear", "k": "EA / l"}},
        "points": [{"id": m, "x": float(m), "y": 0.1 * m * m, "mass": 1.0} for m in range(5)],
        "springs": [
            {"points": [0, 1], "function": "axial"},
            {"points": [1, 2], "function": {"type": "asymmetric_linear", "k_tension": 2, "k_compression": 5}},
            {"points": [2, 3], "function": {"type": "polynomial", "coefficients": [1, 2, 0, 4]}},
            {"points": [3, 4], "function": {"type": "table", "x": TABLE_X, "y": TABLE_Y, "extrapolate": "constant"}},
        ],
        "rotational_springs": [{"points": [0, 1, 2], "function": {"type": "table", "x": TABLE_X, "y": TABLE_Y}}],
    }
    sc = compile_data(data).scene
    cases = [(0, 0.5, 1.5), (1, -0.3, -1.5), (2, 0.5, 2.5), (3, 3.0, 3.0)]
    for s, x, expected in cases:
        assert law_value(sc.spring_law[s], sc.law_pool, sc.spring_start[s], x) == pytest.approx(expected)
    assert law_value(sc.rot_law[0], sc.law_pool, sc.rot_start[0], 3.0) == pytest.approx(4.5)
    assert law_energy(sc.rot_law[0], sc.law_pool, sc.rot_start[0], -2.0) == pytest.approx(4.0)
    assert list(sc.spring_law) == [codes.LINEAR, codes.ASYMMETRIC_LINEAR, codes.POLYNOMIAL, codes.TABLE]


# --- laws: energy is the integral of the force ---------------------------------------------------


@pytest.mark.parametrize("name", list(ALL_LAWS))
def test_energy_is_integral_of_force(name):
    """E(0) = 0 and dE/dx = F at many x inside and beyond the tables (central differences).

    Tolerance: h = 1e-6; the laws are piecewise linear or a cubic, so the truncation error
    h²/6·|F''| ≤ 1e-11, and round-off is ~eps·|E|/h ≲ 1e-9 for |E| < 10. Points within
    10h of a kink are skipped (there the difference quotient straddles two pieces)."""
    (kind, pool, start), kinks = ALL_LAWS[name]
    assert law_energy(kind, pool, start, 0.0) == 0.0
    h = 1e-6
    checked = 0
    for x in np.linspace(-3.1, 5.3, 157):
        if min((abs(x - k) for k in kinks), default=1.0) < 10 * h:
            continue
        slope = (law_energy(kind, pool, start, x + h) - law_energy(kind, pool, start, x - h)) / (2 * h)
        assert slope == pytest.approx(law_value(kind, pool, start, x), rel=1e-7, abs=1e-7), x
        # and the engine's closed form agrees with the reference's quadrature
        assert law_energy(kind, pool, start, x) == pytest.approx(
            naive.law_energy(kind, pool, start, x), rel=1e-12, abs=1e-12
        )
        checked += 1
    assert checked > 150


@pytest.mark.parametrize("seed", range(6))
def test_energy_of_random_laws(seed):
    """The same for random laws of every type (the generator of the oracle networks)."""
    rng = np.random.default_rng(seed)
    for _ in range(10):
        data = compile_data(
            {
                "points": [{"id": "a", "x": 0, "y": 0, "mass": 1}, {"id": "b", "x": 1, "y": 0, "mass": 1}],
                "springs": [{"points": ["a", "b"], "function": naive.random_law(rng, 100.0, 0.02)}],
            }
        )
        sc = data.scene
        kind, pool, start = sc.spring_law[0], sc.law_pool, sc.spring_start[0]
        kinks = [0.0] + (list(pool[start + 2 : start + 2 + int(pool[start])]) if kind == codes.TABLE else [])
        h = 1e-9  # x ~ 0.02, F ~ 2, E ~ 0.04: round-off eps·E/h ~ 1e-8
        for x in rng.uniform(-0.05, 0.05, 20):
            if min(abs(x - k) for k in kinks) < 10 * h:
                continue
            slope = (law_energy(kind, pool, start, x + h) - law_energy(kind, pool, start, x - h)) / (2 * h)
            assert slope == pytest.approx(law_value(kind, pool, start, x), rel=1e-5, abs=1e-5)
            assert law_value(kind, pool, start, x) == pytest.approx(
                naive.law(kind, pool, start, x), rel=1e-12, abs=1e-12
            )


# --- time functions ---------------------------------------------------------------------------

CONSTANT = pooled(codes.T_CONSTANT, [2.5])
RAMP = pooled(codes.T_RAMP, [0.5, 2.0, 3.0])  # start 0.5, duration 2, amplitude 3
HARMONIC = pooled(codes.T_HARMONIC, [4.0, 0.5, 0.3, 1.0])  # omega, amplitude, phase, offset
TIME_TABLE = pooled(codes.T_TABLE, [3, 0.0, 1.0, 3.0, 1.0, -1.0, 3.0])


@pytest.mark.parametrize(
    "tf, t, value, rate",
    [
        (CONSTANT, 1.7, 2.5, 0.0),
        (RAMP, 0.2, 0.0, 0.0),
        (RAMP, 1.5, 1.5, 1.5),
        (RAMP, 3.0, 3.0, 0.0),
        (HARMONIC, 0.7, 1.0 + 0.5 * math.sin(3.1), 2.0 * math.cos(3.1)),
        (TIME_TABLE, -1.0, 1.0, 0.0),
        (TIME_TABLE, 0.5, 0.0, -2.0),
        (TIME_TABLE, 2.0, 1.0, 2.0),
        (TIME_TABLE, 5.0, 3.0, 0.0),
    ],
    ids=lambda v: None,
)
def test_time_function_hand_values(tf, t, value, rate):
    f, f1, _ = time_value(*tf, t)
    assert f == pytest.approx(value, rel=1e-14, abs=1e-15)
    assert f1 == pytest.approx(rate, rel=1e-14, abs=1e-15)


def test_no_time_function_is_zero():
    assert time_value(codes.NO_TIME_FUNCTION, np.zeros(1), 0, 1.3) == (0.0, 0.0, 0.0)


@pytest.mark.parametrize(
    "tf, kinks",
    [(CONSTANT, []), (RAMP, [0.5, 2.5]), (HARMONIC, []), (TIME_TABLE, [0.0, 1.0, 3.0])],
    ids=["constant", "ramp", "harmonic", "table"],
)
def test_time_derivatives_by_finite_differences(tf, kinks):
    """f' and f'' against central differences of f and f' (h = 1e-5: truncation
    h²·|f'''|/6 ≤ 1e-9 for the harmonic, round-off eps·|f|/h ~ 1e-10)."""
    h = 1e-5
    for t in np.linspace(-0.7, 4.1, 97):
        if min((abs(t - k) for k in kinks), default=1.0) < 10 * h:
            continue
        f, f1, f2 = time_value(*tf, t)
        assert naive.time_function(*tf, t) == pytest.approx((f, f1, f2), rel=1e-12, abs=1e-12)
        fp, fm = time_value(*tf, t + h), time_value(*tf, t - h)
        assert (fp[0] - fm[0]) / (2 * h) == pytest.approx(f1, rel=1e-7, abs=1e-7)
        assert (fp[1] - fm[1]) / (2 * h) == pytest.approx(f2, rel=1e-7, abs=1e-7)


def test_time_functions_through_compile_scene():
    """Frequency in Hz becomes ω = 2πf; ramp, table and constant keep their numbers."""
    data = {
        "points": [{"id": "a", "x": 0, "y": 0, "mass": 1.0}],
        "loads": [
            {
                "point": "a",
                "force": [1, 0],
                "time": {"type": "harmonic", "frequency": 2.0, "amplitude": 3.0, "phase": 0.4, "offset": -1.0},
            },
            {"point": "a", "force": [0, 1], "time": {"type": "ramp", "duration": 0.5, "start": 0.1}},
            {"point": "a", "force": [1, 1], "time": {"type": "table", "times": [0, 1], "values": [2, 4]}},
            {"point": "a", "force": [1, 1], "time": {"type": "constant", "value": -0.5}},
        ],
    }
    sc = compile_data(data).scene
    t = 0.3
    got = [time_value(sc.tf_kind[q], sc.tf_pool, sc.tf_start[q], t)[0] for q in range(4)]
    assert got == pytest.approx([-1.0 + 3.0 * math.sin(TWO_PI * 2.0 * t + 0.4), 0.4, 2.6, -0.5], rel=1e-14)
    # and the loads act with those factors: F = sum of force · f(t)
    f = forces(compile_data(data), t=t)[0]
    assert f == pytest.approx([got[0] + got[2] + got[3], got[1] + got[2] + got[3]], rel=1e-13)


# --- translational spring --------------------------------------------------------------------------


@pytest.mark.parametrize("dl", [0.03, -0.02])
def test_spring_forces(dl):
    """Equal and opposite forces along the spring, magnitude F(dl); tension (dl > 0) pulls
    point 1 toward point 2, compression pushes it away."""
    k = 250.0
    p1, p2 = np.array([0.2, -0.1]), np.array([0.5, 0.3])
    data = {
        "points": [
            {"id": "a", "x": float(p1[0]), "y": float(p1[1]), "mass": 0.7},
            {"id": "b", "x": float(p2[0]), "y": float(p2[1]), "mass": 2.3},
        ],
        "springs": [{"points": ["a", "b"], "function": {"type": "linear", "k": k}}],
    }
    compiled = compile_data(data)
    unit = (p2 - p1) / np.linalg.norm(p2 - p1)
    moved = np.array([p1, p2 + dl * unit])
    f = forces(compiled, state_with(compiled, moved))
    assert np.abs(f.sum(axis=0)).max() <= 1e-12 * k * abs(dl)
    assert f[0] == pytest.approx(k * dl * unit, rel=1e-12)
    assert cross(f[0], unit) == pytest.approx(0.0, abs=1e-12 * k * abs(dl))
    assert np.sign(f[0] @ (p2 - p1)) == np.sign(dl)


def test_spring_rest_length():
    """An explicit rest length: force = k·(l − rest_length) already in the initial state."""
    data = {
        "points": [{"id": "a", "x": 0, "y": 0, "mass": 1.0}, {"id": "b", "x": 0.3, "y": 0.4, "mass": 1.0}],
        "springs": [{"points": ["a", "b"], "function": {"type": "linear", "k": 10.0}, "rest_length": 0.4}],
    }
    f = forces(compile_data(data))
    assert f[0] == pytest.approx(10.0 * 0.1 * np.array([0.6, 0.8]), rel=1e-12)


# --- rotational spring ------------------------------------------------------------------------------

BEND = np.array([[0.0, 0.0], [1.0, 0.2], [1.8, 0.9]])  # i, j, k: a bend of about 0.52 rad
HAIRPIN = np.array([[0.0, 0.0], [1.0, 0.0], [0.1, 0.03]])  # turn π − 0.033: deformations cross ±π


def bend_data(xy, springs, rot_springs, rot_law, rest_angle=None, correct_angle=None, k_axial=0.0):
    """Three points i, j, k; springs as point-index pairs (declared order); a rotational
    spring referring to them in the order given. Axial stiffness 0 isolates the moment."""
    rot = {"springs": [f"s{m}" for m in rot_springs], "function": rot_law}
    if rest_angle is not None:
        rot["rest_angle"] = float(rest_angle)
    if correct_angle is not None:
        rot["correct_angle"] = correct_angle
    return {
        "points": [{"id": f"p{m}", "x": float(x), "y": float(y), "mass": 1.0 + 0.5 * m} for m, (x, y) in enumerate(xy)],
        "springs": [
            {"id": f"s{m}", "points": [f"p{a}", f"p{b}"], "function": {"type": "linear", "k": k_axial}}
            for m, (a, b) in enumerate(springs)
        ],
        "rotational_springs": [rot],
    }


def orientations():
    """The 8 ways to declare one bend i–j–k: each spring's point order, and their order."""
    for flip1, flip2, swap in itertools.product((False, True), repeat=3):
        s_ij = (1, 0) if flip1 else (0, 1)
        s_jk = (2, 1) if flip2 else (1, 2)
        yield (flip1, flip2, swap), [s_ij, s_jk], ([1, 0] if swap else [0, 1])


def deformations(xy, rng, count, size):
    for _ in range(count):
        yield xy + rng.normal(scale=size, size=xy.shape)


@pytest.mark.parametrize("geometry", [BEND, HAIRPIN], ids=["bend", "hairpin"])
def test_rotational_spring_balance_and_couples(geometry):
    """Forces sum to zero, total moment (about j and about the origin) is zero; the force on
    i is M/l_ij perpendicular to i–j, the one on k is M/l_jk perpendicular to j–k, and the
    moment M = k·dphi with dphi the change of the turn i→j→k, measured here by arctan2."""
    k = 7.0
    compiled = compile_data(bend_data(geometry, [(0, 1), (1, 2)], [0, 1], {"type": "linear", "k": k}))
    rng = np.random.default_rng(1)
    for xy in deformations(geometry, rng, 20, 0.05):
        f = forces(compiled, state_with(compiled, xy))
        dphi = wrap(relative_turn(*xy) - relative_turn(*geometry))
        moment = k * dphi
        l1, l2 = np.linalg.norm(xy[1] - xy[0]), np.linalg.norm(xy[2] - xy[1])
        scale = abs(moment) * (1 / l1 + 1 / l2)
        assert np.abs(f.sum(axis=0)).max() <= 1e-12 * scale
        moment_about_j = sum(cross(xy[m] - xy[1], f[m]) for m in range(3))
        moment_about_origin = sum(cross(xy[m], f[m]) for m in range(3))
        assert abs(moment_about_j) <= 1e-12 * abs(moment) and abs(moment_about_origin) <= 1e-12 * scale
        assert np.linalg.norm(f[0]) == pytest.approx(abs(moment) / l1, rel=1e-10)
        assert np.linalg.norm(f[2]) == pytest.approx(abs(moment) / l2, rel=1e-10)
        assert f[0] @ (xy[1] - xy[0]) == pytest.approx(0.0, abs=1e-12 * scale)
        assert f[2] @ (xy[2] - xy[1]) == pytest.approx(0.0, abs=1e-12 * scale)
        # MODEL.md's formula: point i gets (M/l_ij)·(s1, −c1), point k (M/l_jk)·(s2, −c2)
        (c1, s1), (c2, s2) = (xy[1] - xy[0]) / l1, (xy[2] - xy[1]) / l2
        assert f[0] == pytest.approx(moment / l1 * np.array([s1, -c1]), rel=1e-10, abs=1e-12 * scale)
        assert f[2] == pytest.approx(moment / l2 * np.array([s2, -c2]), rel=1e-10, abs=1e-12 * scale)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_positive_moment_turns_back_toward_rest(sign):
    """Turn j→k by ±0.1 about j: dphi = ±0.1, M = k·dphi has that sign; the couple at k
    turns j→k back (moment about j opposite to dphi), the one at i turns i→j the other way
    (which also reduces dphi); a small step along the forces reduces |dphi|."""
    k = 3.0
    compiled = compile_data(bend_data(BEND, [(0, 1), (1, 2)], [0, 1], {"type": "linear", "k": k}))
    xy = BEND.copy()
    angle = sign * 0.1
    rotation = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    xy[2] = xy[1] + rotation @ (xy[2] - xy[1])
    rot, moment, _ = measured(compiled, state_with(compiled, xy))
    assert rot[0] == pytest.approx(angle, rel=1e-12)
    assert moment[0] == pytest.approx(k * angle, rel=1e-12)
    f = forces(compiled, state_with(compiled, xy))
    assert np.sign(cross(xy[2] - xy[1], f[2])) == -np.sign(angle)
    assert np.sign(cross(xy[0] - xy[1], f[0])) == np.sign(angle)
    dphi = relative_turn(*xy) - relative_turn(*BEND)
    for m in (0, 2):  # each couple alone reduces the rotation
        step = xy.copy()
        step[m] += 1e-4 * f[m]
        assert abs(relative_turn(*step) - relative_turn(*BEND)) < abs(dphi)


@pytest.mark.parametrize(
    "law",
    [
        {"type": "linear", "k": 5.0},
        {"type": "polynomial", "coefficients": [0, 5, 0, 40]},
        {"type": "table", "x": [-0.2, 0, 0.2], "y": [-2, 0, 2], "extrapolate": "constant"},
    ],
    ids=["linear", "odd_polynomial", "odd_table"],
)
@pytest.mark.parametrize("geometry", [BEND, HAIRPIN], ids=["bend", "hairpin"])
def test_eight_orientations_default_rest(law, geometry):
    """All 8 declarations of the same bend give the same forces when rest_angle is left at
    its default (for a law that is odd, M(−x) = −M(x): swapping the springs reverses the
    sense of dphi). Also equal to the hand formula M = M(dphi) with dphi from arctan2.
    The hairpin's deformations carry the turn across ±π, where only accumulated angles
    keep dphi continuous."""
    rng = np.random.default_rng(2)
    states = list(deformations(geometry, rng, 6, 0.04))
    states.append(geometry + [[0, 0], [0, 0], [0, -0.07]])  # the hairpin folds past π
    results = {}
    for key, springs, order in orientations():
        compiled = compile_data(bend_data(geometry, springs, order, law, k_axial=30.0))
        results[key] = [forces(compiled, state_with(compiled, xy)) for xy in states]
    reference = results[(False, False, False)]
    scale = max(np.abs(f).max() for f in reference)
    for key, result in results.items():
        for got, want in zip(result, reference):
            assert np.abs(got - want).max() <= 1e-12 * scale, key
    # against the hand formula (axial forces included: k_axial·dl along each spring)
    kind, pool, start = compiled.scene.rot_law[0], compiled.scene.law_pool, compiled.scene.rot_start[0]
    for xy, got in zip(states, reference):
        assert (
            np.abs(got - hand_bend_forces(geometry, xy, lambda x: naive.law(kind, pool, start, x), 30.0)).max()
            <= 1e-12 * scale
        )
    if geometry is HAIRPIN:  # the deformations did cross ±π
        assert len({np.sign(relative_turn(*xy)) for xy in states}) == 2


def hand_bend_forces(rest_xy, xy, moment_law, k_axial, rest_turn=None):
    """Forces of a bend i–j–k straight from MODEL.md: axial springs k·dl, and the couples of
    M(dphi), dphi the change of the turn i→j→k from its rest value (no crossing of a whole turn)."""
    f = np.zeros((3, 2))
    for a, b in ((0, 1), (1, 2)):
        d = xy[b] - xy[a]
        length = np.linalg.norm(d)
        pull = k_axial * (length - np.linalg.norm(rest_xy[b] - rest_xy[a])) * d / length
        f[a] += pull
        f[b] -= pull
    rest = relative_turn(*rest_xy) if rest_turn is None else rest_turn
    moment = moment_law(wrap(relative_turn(*xy) - rest))
    u, w = xy[1] - xy[0], xy[2] - xy[1]
    fi = moment / (u @ u) * np.array([u[1], -u[0]])
    fk = moment / (w @ w) * np.array([w[1], -w[0]])
    f[0] += fi
    f[2] += fk
    f[1] -= fi + fk
    return f


def test_swapping_springs_mirrors_the_law():
    """Swapping the two springs reverses the sense of dphi (phi_kji = −phi_ijk), so an
    asymmetric law with k_tension, k_compression exchanged gives the same forces."""
    rng = np.random.default_rng(3)
    states = list(deformations(BEND, rng, 6, 0.05))
    a = compile_data(
        bend_data(BEND, [(0, 1), (1, 2)], [0, 1], {"type": "asymmetric_linear", "k_tension": 2.0, "k_compression": 9.0})
    )
    b = compile_data(
        bend_data(BEND, [(0, 1), (1, 2)], [1, 0], {"type": "asymmetric_linear", "k_tension": 9.0, "k_compression": 2.0})
    )
    c = compile_data(
        bend_data(BEND, [(0, 1), (1, 2)], [1, 0], {"type": "asymmetric_linear", "k_tension": 2.0, "k_compression": 9.0})
    )
    differ = 0
    for xy in states:
        fa, fb, fc = (forces(m, state_with(m, xy)) for m in (a, b, c))
        assert np.abs(fa - fb).max() <= 1e-12 * np.abs(fa).max()
        differ += np.abs(fa - fc).max() > 1e-3 * np.abs(fa).max()
    assert differ == len(states)


@pytest.mark.parametrize("geometry", [BEND, HAIRPIN], ids=["bend", "hairpin"])
def test_eight_orientations_explicit_rest_corrected(geometry):
    """An explicit rest angle θr (for the springs in the order i–j, j–k; −θr for the
    swapped order, since phi_kji = −phi_ijk), given in a random branch (± whole turns)
    with correct_angle: true: all 8 declarations agree, with each other and with the hand
    formula M = k·(turn − θr). Without correct_angle some declarations land a whole turn off."""
    k = 4.0
    law = {"type": "linear", "k": k}
    theta_r = relative_turn(*geometry) + 0.35  # a bend with a pre-moment
    rng = np.random.default_rng(4)
    states = list(deformations(geometry, rng, 5, 0.04))
    want = [hand_bend_forces(geometry, xy, lambda x: k * x, 0.0, rest_turn=theta_r) for xy in states]
    scale = max(np.abs(f).max() for f in want)
    off_by_turns = 0
    for (_flip1, _flip2, swap), springs, order in orientations():
        given = -theta_r if swap else theta_r
        for turns in (-2, 0, 1):
            compiled = compile_data(bend_data(geometry, springs, order, law, given + TWO_PI * turns, True))
            for xy, w in zip(states, want):
                assert np.abs(forces(compiled, state_with(compiled, xy)) - w).max() <= 1e-12 * scale
        plain = compile_data(bend_data(geometry, springs, order, law, given, False))
        corrected = compile_data(bend_data(geometry, springs, order, law, given, True))
        r_plain = measured(plain, plain.initial_state)[0][0]
        r_corr = measured(corrected, corrected.initial_state)[0][0]
        assert r_corr == pytest.approx(-0.35 if not swap else 0.35, rel=1e-12)
        turns_off = (r_plain - r_corr) / TWO_PI
        assert turns_off == pytest.approx(round(turns_off), abs=1e-12)
        off_by_turns += round(turns_off) != 0
    assert off_by_turns > 0  # the correction is needed for some declarations


@pytest.mark.parametrize(
    "difference, expected",
    [
        (TWO_PI - 0.1, -0.1),  # just short of a whole turn: round, do not truncate
        (0.9 * math.pi, 0.9 * math.pi),  # within π: left alone
        (-0.9 * math.pi, -0.9 * math.pi),
        (1.1 * math.pi, 1.1 * math.pi - TWO_PI),
        (-(2 * TWO_PI + 0.5), -0.5),
        (3 * TWO_PI + 0.2, 0.2),
    ],
)
def test_correct_angle_rounds_to_nearest_turn(difference, expected):
    """MODEL.md: with correct_angle, a rest angle further than π from the initial phi_ijk
    moves by the whole turns that bring it closest (rounded, not truncated as in Java)."""
    initial = relative_turn(*BEND)  # declared i→j, j→k: phi_ijk = the turn itself
    compiled = compile_data(
        bend_data(
            BEND,
            [(0, 1), (1, 2)],
            [0, 1],
            {"type": "linear", "k": 1.0},
            rest_angle=initial - difference,
            correct_angle=True,
        )
    )
    rotation = measured(compiled, compiled.initial_state)[0][0]
    assert rotation == pytest.approx(expected, abs=1e-12)


def test_rotation_accumulates_over_turns():
    """A bend that has turned round once (committed rotation + 2π) carries its turn into
    dphi: the rotation grows by exactly 2π, and the moment with it."""
    compiled = compile_data(bend_data(BEND, [(0, 1), (1, 2)], [0, 1], {"type": "linear", "k": 2.0}))
    state = compiled.initial_state
    base = measured(compiled, state)[0][0]
    committed = compiled.initial_angles + np.array([TWO_PI])
    turned, moment, _ = measured(compiled, state, committed)
    assert base == pytest.approx(0.0, abs=1e-15)
    assert turned[0] == pytest.approx(TWO_PI, rel=1e-14)
    assert moment[0] == pytest.approx(2.0 * TWO_PI, rel=1e-14)


# --- the whole structure: F = −grad E ---------------------------------------------------------


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("part", ["all", "rotational_only"])
def test_forces_are_minus_energy_gradient(seed, part):
    """Elastic forces of a random network (every law type, rotational springs in random
    orientations and rest angles) equal −∂E/∂x of measure()'s elastic energy.

    Central differences with h = 1e-7 on coordinates of order 1: truncation h²·|E'''| and
    round-off eps·Σ|E|/h are both ≲ 1e-8 of the largest force here (observed ~1e-9);
    we allow 1e-7.
    'rotational_only' zeroes the axial laws so the couples are checked on their own."""
    data = naive.random_network(seed, loads=False, damping=False, supports=False)
    if part == "rotational_only":
        for spring in data["springs"]:
            spring["function"] = {"type": "linear", "k": 0.0}
    compiled = compile_data({k: v for k, v in data.items() if k not in ("name", "solver")})
    n = compiled.n_points
    rng = np.random.default_rng(seed)
    state = compiled.initial_state.copy()
    state[: 2 * n] += rng.normal(scale=0.01, size=2 * n)
    state[2 * n :] = 0.0
    committed = compiled.initial_angles.copy()
    f = forces(compiled, state, committed=committed)
    h = 1e-7
    gradient = np.zeros(2 * n)
    for m in range(2 * n):
        plus, minus = state.copy(), state.copy()
        plus[m] += h
        minus[m] -= h
        gradient[m] = (measured(compiled, plus, committed)[2][1] - measured(compiled, minus, committed)[2][1]) / (2 * h)
    flat = np.r_[f[:, 0], f[:, 1]]
    assert np.abs(flat).max() > 0.1
    assert np.abs(flat + gradient).max() <= 1e-7 * np.abs(flat).max()


# --- degenerate geometry: the kernel reports, it does not raise ---------------------------------


def _collapse_last_spring(with_rotational):
    data = bend_data(BEND, [(0, 1), (1, 2)], [0, 1], {"type": "linear", "k": 1.0}, k_axial=1.0)
    if not with_rotational:
        data["rotational_springs"] = []
    compiled = compile_data(data)
    xy = BEND.copy()
    xy[2] = xy[1]  # spring s1 (points 1, 2) has zero length
    sc, n = compiled.scene, compiled.n_points
    state = state_with(compiled, xy)
    deriv = np.zeros_like(state)
    return evaluate(
        sc, 0.0, state, deriv, compiled.initial_angles.copy(), np.zeros(sc.rot_i.size), np.zeros(n), np.zeros(n)
    )


def test_zero_length_spring_is_reported():
    """evaluate's contract: OK, or 1 + the index of a zero-length spring."""
    assert _collapse_last_spring(with_rotational=False) == 1 + 1


def test_zero_length_spring_of_a_rotational_spring_is_reported():
    """The kernels use numba's numpy error model: the moment's division gives inf, not an
    exception, and the spring loop reports the collapsed spring."""
    assert _collapse_last_spring(with_rotational=True) == 1 + 1
