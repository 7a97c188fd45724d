"""fydik_cli/tangent.py: the tangent stiffness against a central difference of the engine's
own forces (engine.rhs.evaluate), and engine/laws.law_tangent against the laws' formulas.

A central difference D(h) = (F(x + h) − F(x − h)) / 2h of a smooth force differs from its
derivative by h²/6 · F''' (Taylor) plus the rounding of the two evaluations, ~ulps of the
largest force F_max divided by 2h. Here the forces are smooth in the positions near the
state (every element sits inside one branch of its law, more than 100 h from a kink), so
the tolerance is those two terms, with F''' bounded by the scene's scale: a stiffness k
over lengths ~l varies by k / l per unit of length, and its second derivative by k / l².
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from pydantic import TypeAdapter

sys.path.insert(0, str(Path(__file__).parent))
import naive  # noqa: E402

from fydik_cli.compile import compile_scene  # noqa: E402
from fydik_cli.engine import codes  # noqa: E402
from fydik_cli.engine.history import S0  # noqa: E402
from fydik_cli.engine.laws import element_tangents  # noqa: E402
from fydik_cli.engine.rhs import evaluate  # noqa: E402
from fydik_cli.scenario import load_text  # noqa: E402
from fydik_cli.scenario.laws import Law  # noqa: E402
from fydik_cli.tangent import free_dofs, mass_diagonal, stiffness  # noqa: E402

EPS = np.finfo(float).eps
H = 1e-6

POSITIONS = [(0.0, 0.0), (0.9, 0.15), (1.7, -0.2), (2.6, 0.3), (3.4, 0.05), (4.1, 0.6)]
# (points, law, target elongation) of each spring: the rest length is the length minus it
SPRINGS = [
    ((0, 1), {"type": "linear", "k": 100.0}, 0.05),
    ((1, 2), {"type": "asymmetric_linear", "k_tension": 80.0, "k_compression": 30.0}, -0.04),
    ((2, 3), {"type": "polynomial", "coefficients": [0.0, 50.0, 10.0, 400.0]}, 0.03),
    ((3, 4), {"type": "table", "x": [-0.1, 0.0, 0.1], "y": [-5.0, 0.0, 8.0]}, 0.06),
    ((4, 5), {"type": "table", "x": [-0.1, 0.0, 0.1], "y": [-5.0, 0.0, 8.0], "extrapolate": "constant"}, 0.2),
    ((0, 2), {"type": "tension_only", "k": 60.0, "gap": 0.01}, 0.05),
    ((1, 3), {"type": "tension_only", "k": 60.0, "gap": 0.01}, -0.02),  # slack
    ((2, 4), {"type": "compression_only", "k": 70.0, "gap": 0.01}, -0.04),
    ((3, 5), {"type": "brittle", "k": 90.0, "tension_limit": 1.0}, 0.02),
    ((0, 3), {"type": "plastic", "k": 100.0, "yield_force": 50.0}, 0.03),
    ((1, 4), {"type": "softening", "k": 100.0, "limit": 0.01, "fracture_energy": 2.0}, 0.03),
]
HISTORY = {9: 0.01, 10: 0.05}  # committed s0 of the history springs: plastic x_p, softening kappa
# (springs, law, target rotation): the rest angle is the angle minus it
BENDS = [
    ((0, 1), {"type": "linear", "k": 20.0}, 0.1),
    ((1, 2), {"type": "asymmetric_linear", "k_tension": 15.0, "k_compression": 5.0}, 0.08),
    ((2, 3), {"type": "polynomial", "coefficients": [0.0, 10.0, 0.0, 30.0]}, -0.12),
    ((3, 4), {"type": "table", "x": [-0.5, 0.0, 0.5], "y": [-4.0, 0.0, 3.0]}, -0.2),
    ((5, 7), {"type": "compression_only", "k": 12.0, "gap": 0.01}, -0.15),  # at point 2: 0-2, 2-4
    ((6, 8), {"type": "plastic", "k": 25.0, "yield_force": 10.0}, 0.05),  # at point 3: 1-3, 3-5
]


def scene_text(supports: bool = False) -> str:
    points = [{"id": f"p{m}", "x": x, "y": y, "mass": 0.5 + 0.1 * m} for m, (x, y) in enumerate(POSITIONS)]
    if supports:
        points[0]["fixed"] = ["x", "y"]
        points[4]["fixed"] = ["y"]
        points[5]["prescribed"] = {"vx": {"type": "constant", "value": 0.1}}
    xy = np.array(POSITIONS)
    springs = []
    for m, ((a, b), law, target) in enumerate(SPRINGS):
        length = float(np.hypot(*(xy[b] - xy[a])))
        springs.append({"id": f"s{m}", "points": [f"p{a}", f"p{b}"], "function": law, "rest_length": length - target})
    rotational = []
    for m, ((s1, s2), law, target) in enumerate(BENDS):
        (i, j), (j2, k) = SPRINGS[s1][0], SPRINGS[s2][0]
        assert j == j2
        u, w = xy[j] - xy[i], xy[k] - xy[j]
        phi = float(np.arctan2(u[0] * w[1] - u[1] * w[0], u @ w))
        rotational.append(
            {
                "id": f"r{m}",
                "springs": [f"s{s1}", f"s{s2}"],
                "function": law,
                "rest_angle": phi - target,
                "correct_angle": True,
            }
        )
    data = {
        "name": "tangent",
        "points": points,
        "springs": springs,
        "rotational_springs": rotational,
        "loads": [{"point": "p5", "force": [0.3, -0.7]}],
        "gravity": [0.0, -9.81],
        "solver": {"method": "rk4", "step": 1e-4, "end_time": 1e-3},
    }
    return yaml.safe_dump(data, sort_keys=False)


def compiled_scene(supports: bool = False):
    compiled = compile_scene(load_text(scene_text(supports)))
    sc = compiled.scene
    for q, s in enumerate(sc.hist_spring[0]):
        sc.spring_history[q, 0, S0] = HISTORY.get(int(s), 0.0)
    return compiled


def forces(compiled, state) -> np.ndarray:
    """The engine's resultant forces (fx, fy) on every point at `state`."""
    sc = compiled.scene
    n = compiled.n_points
    state = state.copy()
    deriv = np.zeros_like(state)
    fx, fy = np.zeros(n), np.zeros(n)
    angles = np.zeros(sc.rot_i.size)
    assert evaluate(sc, 0.0, state, deriv, compiled.initial_angles.copy(), angles, fx, fy) == codes.OK
    return np.concatenate([fx, fy])


def test_the_elements_sit_in_the_branches_the_test_means():
    """The scene is what the test claims: each element in its branch, far from a kink."""
    compiled = compiled_scene()
    sc = compiled.scene
    state = compiled.initial_state
    n = compiled.n_points
    x, y = state[:n], state[n : 2 * n]
    elongation = np.hypot(x[sc.spring_j] - x[sc.spring_i], y[sc.spring_j] - y[sc.spring_i]) - sc.spring_rest
    np.testing.assert_allclose(elongation, [target for _, _, target in SPRINGS], atol=1e-12)
    np.testing.assert_allclose(sc.rot_rest, compiled.initial_angles - [t for _, _, t in BENDS], atol=1e-12)


def test_tangent_stiffness_is_minus_the_jacobian_of_the_engine_forces():
    compiled = compiled_scene()
    sc = compiled.scene
    n = compiled.n_points
    state = compiled.initial_state.copy()
    K = stiffness(sc, state, compiled.initial_angles).toarray()
    jacobian = np.empty((2 * n, 2 * n))
    for d in range(2 * n):
        up, down = state.copy(), state.copy()
        up[d] += H
        down[d] -= H
        jacobian[:, d] = (forces(compiled, up) - forces(compiled, down)) / (2 * H)
    scale = np.abs(K).max()
    shortest = 0.5  # the shortest spring is ~0.8 m; the bends' arms likewise
    f_max = np.abs(forces(compiled, state)).max() + scale * 1.0  # resultants, and k·l of the elements
    tolerance = scale / shortest**2 * H * H + 64 * EPS * f_max / H
    error = np.abs(-jacobian - K).max()
    assert error <= tolerance, (error, tolerance)
    assert tolerance < 1e-6 * scale  # the check is sharp: a wrong term of a block would show
    np.testing.assert_allclose(K, K.T, rtol=0, atol=1e-12 * scale)  # conservative forces


def test_every_kind_of_term_matters():
    """The scene exercises what it claims: pre-stress (geometric terms) and a slack spring
    (no stiffness at all), so a tangent that dropped either would fail the test above."""
    compiled = compiled_scene()
    sc = compiled.scene
    from fydik_cli.tangent import element_response

    n = compiled.n_points
    state = compiled.initial_state
    force, k_t, moment, k_r = element_response(sc, state[:n], state[n : 2 * n], compiled.initial_angles)
    assert force[6] == 0.0 and k_t[6] == 0.0  # the slack tension-only spring
    assert k_t[4] == 0.0 and force[4] == 8.0  # beyond a constant-extrapolated table
    assert np.all(np.abs(force[[0, 1, 2, 3, 5, 7, 8, 9, 10]]) > 0.5)
    assert np.all(np.abs(moment) > 0.1)
    np.testing.assert_allclose(force[9], 100.0 * (0.03 - 0.01))  # plastic: k (x − x_p)
    secant = 100.0 * 0.01 * (2 * 2.0 / (100.0 * 0.01) - 0.05) / (2 * 2.0 / (100.0 * 0.01) - 0.01) / 0.05
    np.testing.assert_allclose([force[10], k_t[10]], [secant * 0.03, secant])  # softening's damaged secant


def test_supports_and_prescribed_velocities_are_eliminated():
    compiled = compiled_scene(supports=True)
    sc = compiled.scene
    n = compiled.n_points
    free = free_dofs(sc)
    held = {0, n + 0, n + 4, 5}  # p0 x and y, p4 y, p5 x (its velocity prescribed)
    assert set(range(2 * n)) - set(free.tolist()) == held
    np.testing.assert_array_equal(mass_diagonal(sc), np.concatenate([sc.mass, sc.mass]))


def encoded(law: dict):
    model = TypeAdapter(Law).validate_python(law)
    return codes.LAW_CODES[model.type], np.array(model.pool_values(), dtype=float)


def oracle(kind, pool, x):
    """The law's formula: tests/naive.py's, and the two gap laws (which it has not) plainly."""
    if kind == codes.TENSION_ONLY:
        return pool[0] * (x - pool[1]) if x > pool[1] else 0.0
    if kind == codes.COMPRESSION_ONLY:
        return pool[0] * (x + pool[1]) if x < -pool[1] else 0.0
    return naive.law(kind, pool, 0, x)


PLAIN = [example for example in naive.LAW_EXAMPLES if codes.LAW_CODES[example[0]["type"]] < codes.HISTORY]


@pytest.mark.parametrize("law, intervals, third", PLAIN, ids=[law["type"] for law, _, _ in PLAIN])
def test_law_tangent_is_the_derivative_of_the_law(law, intervals, third):
    """law_tangent of every plain law is dF/dx of the oracle's formula, by a central difference
    wherever the stencil does not cross a kink (the ends of the examples' intervals), also
    where law_slope is not the derivative (a slack spring, the other branch), and law_value
    is the oracle's value."""
    kind, pool = encoded(law)
    h = 1e-5
    kinks = np.array([end for interval in intervals for end in interval] + [0.0])
    xs = np.linspace(-2.0, 2.0, 401)
    xs = xs[np.abs(xs[:, None] - kinks[None, :]).min(axis=1) > 2 * h]
    values, tangents = np.empty(xs.size), np.empty(xs.size)
    element_tangents(np.full(xs.size, kind), np.zeros(xs.size, dtype=np.int64), pool, xs, values, tangents)
    expected = np.array([oracle(kind, pool, x) for x in xs])
    np.testing.assert_allclose(values, expected, rtol=1e-13, atol=1e-13)
    difference = np.array([(oracle(kind, pool, x + h) - oracle(kind, pool, x - h)) / (2 * h) for x in xs])
    scale = np.abs(expected).max() + 2.0 * np.abs(tangents).max()
    tolerance = third * h * h / 6.0 + 16 * EPS * scale / h + 4 * EPS * np.abs(tangents)
    assert np.all(np.abs(difference - tangents) <= tolerance)
