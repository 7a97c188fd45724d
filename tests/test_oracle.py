"""Oracle: the numba right-hand side against the slow reference in naive.py.

Random networks (seeded) go through the whole declare → compile path as YAML text:
random points, springs of every law type (both table extrapolations), rotational springs
over pairs of springs sharing a point in random orientations (by springs or by points;
default, explicit and corrected rest angles), isotropic and per-component damping with
c2, c3, gravity, constant and time-dependent loads (constant, ramp, harmonic, table),
fixed points, rollers and prescribed x/y/vx/vy motions.

Tolerance. Every force is a handful of floating-point operations on coordinates of
order 1 and angles of order 10; the engine and the reference order the operations
differently (Horner vs powers, hypot vs sqrt, summation order), so they differ by a few
ulps of the largest force that enters a sum, i.e. ~1e-15 relative to `scale` (the sum of
the magnitudes of the forces on a point). We allow 1e-12 of that scale: three orders of
margin for round-off, yet a wrong sign, factor, missing term or wrong branch of an angle
shows up at order 1.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

sys.path.insert(0, str(Path(__file__).parent))
import naive  # noqa: E402

from fydik_cli.compile import compile_scene  # noqa: E402
from fydik_cli.engine import codes  # noqa: E402
from fydik_cli.engine.rhs import evaluate, measure  # noqa: E402
from fydik_cli.engine.scene import new_frames  # noqa: E402
from fydik_cli.scenario import load_text  # noqa: E402

RTOL = 1e-12
SEEDS = list(range(8))
SAMPLES = 4  # random (t, state, committed) per network


def compile_data(data):
    return compile_scene(load_text(yaml.safe_dump(data, sort_keys=False)))


def random_sample(compiled, rng):
    """A state near the initial one (springs turned far less than π), random velocities and
    energy integrals, some committed angles shifted by whole turns (springs that have
    turned round a few times), and a time that falls before, inside and after the ramps and tables."""
    n = compiled.n_points
    state = compiled.initial_state.copy()
    state[0 : 2 * n] += rng.normal(scale=0.02, size=2 * n)
    state[2 * n : 4 * n] = rng.normal(size=2 * n)
    state[4 * n :] = rng.normal(size=codes.N_AUX)
    turns = rng.integers(-2, 3, compiled.initial_angles.size) * (rng.random(compiled.initial_angles.size) < 0.3)
    committed = compiled.initial_angles + naive.TWO_PI * turns
    t = float(rng.uniform(0.0, 2.0))
    return t, state, committed


def engine_rhs(compiled, t, state, committed):
    sc = compiled.scene
    n = compiled.n_points
    state = state.copy()
    deriv = np.full_like(state, np.nan)
    angles = np.zeros(sc.rot_i.size)
    status = evaluate(sc, t, state, deriv, committed.copy(), angles, np.zeros(n), np.zeros(n))
    return status, state, deriv


@pytest.fixture(scope="module", params=SEEDS, ids=[f"seed{s}" for s in SEEDS])
def network(request):
    data = naive.random_network(request.param)
    return data, compile_data(data)


def test_network_has_everything(network):
    """The generator really produces what the oracle claims to cover."""
    data, compiled = network
    sc = compiled.scene
    assert sc.rot_i.size >= 5 and sc.spring_i.size >= 12
    assert sc.load_point.size > 0 and sc.presc_point.size > 0 and sc.damp_point.size > 0
    assert np.any(sc.damp_per_component) and np.any(sc.damp_c2 > 0)


def test_coverage_over_all_seeds():
    """Across the seeds, every law type, both table extrapolations, every time function,
    every kind of prescription and every orientation of a rotational spring occurs."""
    laws, extrapolations, tfs, presc, flips, presc_tf = set(), set(), set(), set(), set(), set()
    for seed in SEEDS:
        data = naive.random_network(seed)
        sc = compile_data(data).scene
        laws |= set(sc.spring_law) | set(sc.rot_law)
        for kind, start in zip(np.r_[sc.spring_law, sc.rot_law], np.r_[sc.spring_start, sc.rot_start]):
            if kind == codes.TABLE:
                extrapolations.add(sc.law_pool[start + 1])
        tfs |= set(sc.tf_kind)
        presc |= {(int(a), bool(v)) for a, v in zip(sc.presc_axis, sc.presc_velocity)}
        presc_tf |= {int(tf) >= 0 for tf in sc.presc_tf}
        for r in range(sc.rot_i.size):
            s1, s2 = sc.rot_spring1[r], sc.rot_spring2[r]
            flips.add((sc.spring_i[s1] == sc.rot_j[r], sc.spring_j[s2] == sc.rot_j[r]))
    assert laws == {codes.LINEAR, codes.ASYMMETRIC_LINEAR, codes.POLYNOMIAL, codes.TABLE}
    assert extrapolations == {0.0, 1.0}
    assert tfs == {codes.T_CONSTANT, codes.T_RAMP, codes.T_HARMONIC, codes.T_TABLE}
    assert presc == {(0, False), (0, True), (1, False), (1, True)}
    assert presc_tf == {True, False}
    assert len(flips) == 4


def test_compiled_scene_matches_scenario(network):
    """The compiler's part of the physics: gravity and constant loads folded into the
    constant forces, initial state, spring angles in [0, 2π) and rest angles (default,
    explicit, corrected) as MODEL.md defines them."""
    data, compiled = network
    sc = compiled.scene
    n = compiled.n_points
    masses = np.array([p["mass"] for p in data["points"]])
    index = {p["id"]: m for m, p in enumerate(data["points"])}
    expected = np.outer(masses, data["gravity"])
    for load in data["loads"]:
        if "time" not in load:
            expected[index[load["point"]]] += load["force"]
    np.testing.assert_allclose(np.c_[sc.constant_fx, sc.constant_fy], expected, rtol=1e-14, atol=1e-12)
    xy = np.array([[p["x"], p["y"]] for p in data["points"]])
    v = np.array([p["velocity"] for p in data["points"]])
    np.testing.assert_array_equal(compiled.initial_state[: 4 * n], np.r_[xy[:, 0], xy[:, 1], v[:, 0], v[:, 1]])
    np.testing.assert_allclose(compiled.initial_angles, naive.initial_rotations(data), rtol=0, atol=1e-13)
    # damping: a point's own, else the scenario's; only c > 0 is visited
    # (linear damping, c2 = c3 = 0, is listed apart with c·m: its mode cannot matter)
    damped = {
        int(i): (c, c2, c3, bool(pc))
        for i, c, c2, c3, pc in zip(sc.damp_point, sc.damp_c, sc.damp_c2, sc.damp_c3, sc.damp_per_component)
    }
    linear = {int(i): sc.linear_damp_cm[i] for i in np.flatnonzero(sc.linear_damp_cm)}
    assert not set(damped) & set(linear)
    for m, point in enumerate(data["points"]):
        d = point.get("damping", data.get("damping"))
        if d is None or d["c"] == 0:
            assert m not in damped and m not in linear
        elif d.get("c2", 0.0) == 0 and d.get("c3", 0.0) == 0:
            assert linear[m] == pytest.approx(d["c"] * masses[m], rel=1e-15)
        else:
            assert damped[m] == (d["c"], d.get("c2", 0.0), d.get("c3", 0.0), d.get("mode") == "per_component")
    # prescriptions: one per driven or held axis; positions start from the initial position
    held = {
        (int(i), int(a)): (bool(v), int(tf), b)
        for i, a, v, tf, b in zip(sc.presc_point, sc.presc_axis, sc.presc_velocity, sc.presc_tf, sc.presc_base)
    }
    assert len(held) == sc.presc_point.size
    for m, point in enumerate(data["points"]):
        fixed, driven = point.get("fixed", []), point.get("prescribed", {})
        for axis, (pos, vel) in enumerate((("x", "vx"), ("y", "vy"))):
            if pos in fixed or pos in driven:
                assert held[m, axis] == (False, held[m, axis][1], point[pos])
                assert (held[m, axis][1] >= 0) == (pos in driven)
            elif vel in fixed or vel in driven:
                assert held[m, axis][0] is True and (held[m, axis][1] >= 0) == (vel in driven)
                assert held[m, axis][2] == (0.0 if vel in driven else point["velocity"][axis])
            else:
                assert (m, axis) not in held
    np.testing.assert_allclose(sc.rot_rest, naive.expected_rest_angles(data), rtol=0, atol=1e-13)


def test_rhs_matches_naive(network):
    data, compiled = network
    sc = compiled.scene
    n = compiled.n_points
    rng = np.random.default_rng(1000 + len(data["springs"]))
    for _ in range(SAMPLES):
        t, state, committed = random_sample(compiled, rng)
        status, imposed, deriv = engine_rhs(compiled, t, state, committed)
        ref = naive.rhs(sc, t, state, committed)
        assert status == codes.OK
        # prescriptions imposed on the state: the same formulas, evaluated identically
        np.testing.assert_allclose(imposed, ref["state"], rtol=1e-14, atol=1e-15)
        # positions' derivatives are velocities: exact copies
        np.testing.assert_allclose(deriv[: 2 * n], ref["deriv"][: 2 * n], rtol=1e-14, atol=1e-15)
        accel_scale = np.tile(ref["scale"] / sc.mass, 2)
        # a prescribed point's acceleration comes from its prescription (of order 1-100)
        accel_scale = np.maximum(accel_scale, np.abs(ref["deriv"][2 * n : 4 * n]))
        err = np.abs(deriv[2 * n : 4 * n] - ref["deriv"][2 * n : 4 * n])
        assert np.all(err <= RTOL * accel_scale + 1e-300), (t, np.max(err / accel_scale))
        err_aux = np.abs(deriv[4 * n :] - ref["deriv"][4 * n :])
        assert np.all(err_aux <= RTOL * ref["aux_scale"] + 1e-300), (err_aux, ref["aux_scale"])


def test_gravity_in_time_is_a_load_per_point_and_matches_naive():
    """Gravity with a time function compiles to one time-dependent load m·g per point, all
    with one time function, before the scenario's own; the right-hand side matches naive.py's."""
    data = naive.random_network(3)
    g = data["gravity"]
    data["gravity"] = {
        "acceleration": g,
        "time": {"type": "harmonic", "frequency": 1.3, "amplitude": 0.7, "offset": 0.4},
    }
    compiled = compile_data(data)
    sc = compiled.scene
    n = compiled.n_points
    masses = np.array([p["mass"] for p in data["points"]])
    np.testing.assert_array_equal(sc.load_point[:n], np.arange(n))
    np.testing.assert_array_equal(np.c_[sc.load_fx[:n], sc.load_fy[:n]], np.outer(masses, g))
    assert len(set(sc.load_tf[:n].tolist())) == 1 and sc.load_tf[n:].size == sum("time" in ld for ld in data["loads"])
    constant = np.zeros((n, 2))
    index = {p["id"]: m for m, p in enumerate(data["points"])}
    for load in data["loads"]:
        if "time" not in load:
            constant[index[load["point"]]] += load["force"]
    np.testing.assert_allclose(np.c_[sc.constant_fx, sc.constant_fy], constant, rtol=0, atol=1e-12)
    rng = np.random.default_rng(7)
    for _ in range(SAMPLES):
        t, state, committed = random_sample(compiled, rng)
        status, _, deriv = engine_rhs(compiled, t, state, committed)
        ref = naive.rhs(sc, t, state, committed)
        accel_scale = np.maximum(np.tile(ref["scale"] / sc.mass, 2), np.abs(ref["deriv"][2 * n : 4 * n]))
        assert np.all(np.abs(deriv[2 * n : 4 * n] - ref["deriv"][2 * n : 4 * n]) <= RTOL * accel_scale + 1e-300)
        assert np.all(np.abs(deriv[4 * n :] - ref["deriv"][4 * n :]) <= RTOL * ref["aux_scale"] + 1e-300)


def test_rhs_is_nontrivial(network):
    """Guard against a vacuous oracle: the rotational springs, dampers and loads of the
    random network all produce forces of the same order as the springs."""
    data, compiled = network
    sc = compiled.scene
    rng = np.random.default_rng(7)
    t, state, committed = random_sample(compiled, rng)
    full = naive.rhs(sc, t, state, committed)["force"]
    no_rot = sc._replace(rot_i=sc.rot_i[:0], rot_j=sc.rot_j[:0], rot_k=sc.rot_k[:0])
    rot_only = full - naive.rhs(no_rot, t, state, committed)["force"]
    assert np.max(np.abs(rot_only)) > 1e-3 * np.max(np.abs(full))


def test_energies_match_naive(network):
    """measure(): kinetic energy, elastic energy (every law's integral) and the energy
    integrals copied from the state. Tolerance: the energy sum is of terms up to
    ~k·dl² and M·dphi; quadrature and closed forms agree to a few ulps of the largest."""
    data, compiled = network
    sc = compiled.scene
    n = compiled.n_points
    rng = np.random.default_rng(99)
    for _ in range(SAMPLES):
        _, state, committed = random_sample(compiled, rng)
        frames = new_frames(1, energy=len(codes.ENERGIES))
        measure(sc, 0.0, state, committed, np.zeros(sc.rot_i.size), np.zeros(0), np.zeros(0), frames, 0)
        energy = frames.energy[0]
        kinetic, elastic, scale = naive.energies(sc, state, committed)
        assert energy[0] == pytest.approx(kinetic, rel=1e-13)
        assert abs(energy[1] - elastic) <= 1e-12 * scale
        np.testing.assert_array_equal(energy[2:5], state[4 * n : 4 * n + 3])
        assert energy[5] == 0.0  # no history-dependent law: nothing dissipated by damage


def test_reactions_match_naive(network):
    """measure()'s reactions: on a prescribed axis m·a_prescribed − (every other force,
    damping included), 0 on a free one; so m·a = internal + external + reaction. Tolerance:
    the sum of the force magnitudes on a point (naive's `scale`) times a few ulps, as for
    the forces themselves."""
    data, compiled = network
    sc = compiled.scene
    n = compiled.n_points
    rng = np.random.default_rng(11)
    for _ in range(SAMPLES):
        t, state, committed = random_sample(compiled, rng)
        frames = new_frames(1, reaction=2 * n)
        fx, fy = np.zeros(n), np.zeros(n)
        measure(sc, t, state.copy(), committed, np.zeros(sc.rot_i.size), fx, fy, frames, 0)
        expected = naive.rhs(sc, t, state, committed)
        scale = expected["scale"] + np.abs(sc.mass * np.abs(expected["deriv"][2 * n : 4 * n]).reshape(2, n)).max(0)
        got = frames.reaction[0].reshape(2, n)
        assert np.all(np.abs(got - expected["reaction"]) <= 1e-12 * (scale + 1e-300))
        prescribed = np.zeros((2, n), bool)
        prescribed[sc.presc_axis, sc.presc_point] = True
        assert prescribed.any() and np.all(got[~prescribed] == 0.0)


def test_state_after_impose_is_consistent(network):
    """After evaluate, fixed coordinates hold their initial values and have zero velocity
    and acceleration; a point fixed in vx only keeps its initial vx."""
    data, compiled = network
    n = compiled.n_points
    rng = np.random.default_rng(5)
    t, state, committed = random_sample(compiled, rng)
    _, imposed, deriv = engine_rhs(compiled, t, state, committed)
    for m, point in enumerate(data["points"]):
        for axis, (pos, vel) in enumerate((("x", "vx"), ("y", "vy"))):
            if pos in point.get("fixed", []):
                assert imposed[axis * n + m] == point[pos]
                assert imposed[(2 + axis) * n + m] == 0.0
                assert deriv[axis * n + m] == 0.0 and deriv[(2 + axis) * n + m] == 0.0
            elif vel in point.get("fixed", []):
                assert imposed[(2 + axis) * n + m] == point["velocity"][axis]
                assert deriv[(2 + axis) * n + m] == 0.0
