"""Structure generators (fydik_cli/scenario/generators.py): what each one builds, that it is the
model its docstring says (counts, stiffnesses, masses, the cantilever and the ring of
scenarios/), that its elastic constants are the ones derived (a lattice block pulled slowly),
selections, supports and loads on selections, reproducible random lattices, and that
`fydik expand` writes a file that loads to the same scenario.

Reference values are derived in the docstrings and in docs/generators.md, never copied from
fydik's output.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import fydik_cli as fydik
from fydik_cli.cli import app
from fydik_cli.errors import ScenarioError
from fydik_cli.scenario import generators
from fydik_cli.scenario.generators import expanded_data, to_yaml

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"
SOLVER = "solver: {step: 0.01, end_time: 0.1}\n"


def load(body: str, overrides=()):
    return fydik.load_text("name: t\n" + body + ("" if "solver:" in body else SOLVER), list(overrides))


def problems(body: str) -> list[str]:
    with pytest.raises(ScenarioError) as info:
        load(body)
    return [str(p) for p in info.value.problems]


def by_id(items) -> dict:
    return {item.id: item for item in items}


def k_of(law) -> float:
    return law.k


BEAM = (
    "generators:\n  - {type: beam, name: b, start: [0, 0], end: [2, 0], segments: 8, EA: 1.0e4, EI: 50, "
    "mass_per_length: 3, point_mass: 0.5, supports: {start: SUPPORT_START, end: SUPPORT_END}}\n"
)


def beam(start="free", end="free"):
    return load(BEAM.replace("SUPPORT_START", start).replace("SUPPORT_END", end))


# --- linear statics of a loaded scenario (a plain numpy reference) --------------------------


def stiffness_matrix(loaded):
    """The tangent stiffness at the initial state of a scenario whose laws are all linear:
    a spring k adds k g gᵀ with g = ∂l/∂u; a rotational spring kr adds kr g gᵀ with
    g = ∂(angle(j→k) − angle(i→j))/∂u, the angle of a vector d turning by (d × du) / |d|²."""
    sc, topo = loaded.scenario, loaded.topology
    n = len(sc.points)
    K = np.zeros((2 * n, 2 * n))
    xy = np.array([[p.x, p.y] for p in sc.points])
    law = lambda ref: sc.functions[ref] if isinstance(ref, str) else ref  # noqa: E731
    for (i, j), spring in zip(topo.spring_points, sc.springs):
        d = xy[j] - xy[i]
        e = d / np.hypot(*d)
        g = np.zeros(2 * n)
        g[2 * i : 2 * i + 2], g[2 * j : 2 * j + 2] = -e, e
        K += law(spring.function).k * np.outer(g, g)

    def turn(a, b):
        d = xy[b] - xy[a]
        g = np.zeros(2 * n)
        g[2 * b : 2 * b + 2] = [-d[1] / (d @ d), d[0] / (d @ d)]
        g[2 * a : 2 * a + 2] = [d[1] / (d @ d), -d[0] / (d @ d)]
        return g

    for joint, rot in zip(topo.joints, sc.rotational_springs):
        g = turn(joint.j, joint.k) - turn(joint.i, joint.j)
        K += law(rot.function).k * np.outer(g, g)
    free = np.ones(2 * n, dtype=bool)
    for i, p in enumerate(sc.points):
        free[2 * i] = "x" not in p.fixed
        free[2 * i + 1] = "y" not in p.fixed
    return K, free


def static_displacement(loaded) -> np.ndarray:
    """u of K u = F for the scenario's loads (at full value), as (n, 2)."""
    K, free = stiffness_matrix(loaded)
    index = loaded.topology.point_index
    F = np.zeros(K.shape[0])
    for load_ in loaded.scenario.loads:
        F[2 * index[load_.point]] += load_.force[0]
        F[2 * index[load_.point] + 1] += load_.force[1]
    u = np.zeros_like(F)
    u[free] = np.linalg.solve(K[np.ix_(free, free)], F[free])
    return u.reshape(-1, 2)


def exact_frame(nodes: dict, members: list, clamped: list, loads: dict) -> dict:
    """Nodal displacements (ux, uy, rotation) of a continuum Euler–Bernoulli frame with axial
    deformation: the exact 6×6 element matrices (direct stiffness method), one per member."""
    names = list(nodes)
    ix = {name: i for i, name in enumerate(names)}
    K = np.zeros((3 * len(names), 3 * len(names)))
    for a, b, EA, EI in members:
        d = np.subtract(nodes[b], nodes[a])
        L = float(np.hypot(*d))
        c, s = d / L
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
        T[:3, :3] = T[3:, 3:] = [[c, s, 0], [-s, c, 0], [0, 0, 1]]
        dofs = [3 * ix[a] + q for q in range(3)] + [3 * ix[b] + q for q in range(3)]
        K[np.ix_(dofs, dofs)] += T.T @ k @ T
    free = np.ones(len(K), dtype=bool)
    for name in clamped:
        free[3 * ix[name] : 3 * ix[name] + 3] = False
    F = np.zeros(len(K))
    for name, (fx, fy) in loads.items():
        F[3 * ix[name]] += fx
        F[3 * ix[name] + 1] += fy
    u = np.zeros(len(K))
    u[free] = np.linalg.solve(K[np.ix_(free, free)], F[free])
    return {name: u[3 * i : 3 * i + 3] for name, i in ix.items()}


# --- beams, polylines, arcs, rings --------------------------------------------------------


def test_beam_counts_stiffnesses_and_masses():
    loaded = beam()
    sc = loaded.scenario
    N, L, EA, EI, mu, extra = 8, 2.0, 1.0e4, 50.0, 3.0, 0.5
    l = L / N
    assert [p.id for p in sc.points] == [f"b.{k}" for k in range(N + 1)]
    assert [s.id for s in sc.springs] == [f"b.s{k}" for k in range(N)]
    assert [r.id for r in sc.rotational_springs] == [f"b.r{k}" for k in range(1, N)]
    assert [p.x for p in sc.points] == pytest.approx(np.linspace(0, L, N + 1), abs=1e-15)
    assert all(k_of(s.function) == pytest.approx(EA / l, rel=1e-15) for s in sc.springs)
    assert all(k_of(r.function) == pytest.approx(EI / l, rel=1e-15) for r in sc.rotational_springs)
    masses = [p.mass for p in sc.points]
    assert masses[0] == masses[-1] == pytest.approx(mu * l / 2 + extra)
    assert masses[1:-1] == pytest.approx([mu * l + extra] * (N - 1))
    assert sum(masses) == pytest.approx(mu * L + extra * (N + 1), rel=1e-14)
    assert not any(p.fixed for p in sc.points)


@pytest.mark.parametrize(
    "kind, fixed", [("pinned", ["x", "y"]), ("roller_x", ["y"]), ("roller_y", ["x"]), ("free", [])]
)
def test_beam_end_supports(kind, fixed):
    sc = beam(kind, "free").scenario
    assert sc.points[0].fixed == fixed and sc.points[0].id == "b.0"
    assert len(sc.points) == 9 and len(sc.rotational_springs) == 7  # no clamp joint


def test_beam_clamped_at_both_ends():
    """A clamp: a fixed ghost point one segment beyond the end, a spring EA / l to it and a
    clamp joint 2 EI / l; the end point itself is fixed too."""
    sc = beam("clamped", "clamped").scenario
    points, springs, rots = by_id(sc.points), by_id(sc.springs), by_id(sc.rotational_springs)
    assert len(sc.points) == 11 and len(sc.springs) == 10 and len(sc.rotational_springs) == 9
    assert (points["b.start.clamp"].x, points["b.end.clamp"].x) == pytest.approx((-0.25, 2.25))
    for pid in ("b.start.clamp", "b.0", "b.8", "b.end.clamp"):
        assert points[pid].fixed == ["x", "y"]
    assert springs["b.start.clamp.s"].points == ["b.start.clamp", "b.0"]
    assert springs["b.end.clamp.s"].points == ["b.8", "b.end.clamp"]
    assert rots["b.start.clamp.r0"].springs == ["b.start.clamp.s", "b.s0"]
    assert rots["b.end.clamp.r0"].springs == ["b.s7", "b.end.clamp.s"]
    assert k_of(rots["b.start.clamp.r0"].function) == pytest.approx(2 * 50 / 0.25)
    # the ghosts are in no selection, not even a region around them
    loads = load(
        BEAM.replace("SUPPORT_START", "clamped").replace("SUPPORT_END", "clamped")
        + "loads: [{points: {region: {x: [-1, 3]}}, force: [0, 1]}]\n"
    ).scenario.loads
    assert [ld.point for ld in loads] == [f"b.{k}" for k in range(9)]


CANTILEVER = """\
name: cantilever
description: cantilever of 10 segments with a ramped tip load; compare with P L^3 / (3 EI)
parameters: {N: 10, L: 1.0, EI: 100.0, EA: 1.0e5, mu: 1.0, P: 1.0, c: 30.0}
damping: {c: c}
generators:
  - {type: beam, name: beam, start: [0, 0], end: [L, 0], segments: N, EA: EA, EI: EI, mass_per_length: mu,
     supports: {start: clamped}}
loads:
  - {point: beam.end, force: [0.0, -P], time: {type: ramp, duration: 0.2}}
solver: {method: rk4, step: 1.0e-4, end_time: 1.5}
output: {path: cantilever.nc, every: 50}
"""


def test_generated_cantilever_is_scenarios_cantilever():
    """Point by point, spring by spring: the same positions, supports, free masses, springs
    (in the same order, between the same points) and laws as scenarios/cantilever.yaml.
    Only the masses of the two fixed points differ (the generator gives the support half a
    segment and the ghost the same; the file gives both m), and they never move."""
    ours, theirs = fydik.load_text(CANTILEVER), fydik.load_file(SCENARIOS / "cantilever.yaml")
    a, b = ours.scenario, theirs.scenario
    law = lambda sc, ref: sc.functions[ref] if isinstance(ref, str) else ref  # noqa: E731
    assert len(a.points) == len(b.points) == 12
    for p, q in zip(a.points, b.points):
        assert (p.x, p.y, p.fixed, p.velocity) == (q.x, q.y, q.fixed, q.velocity)
        if not p.fixed:
            assert p.mass == q.mass
    assert ours.topology.spring_points == theirs.topology.spring_points
    assert [law(a, s.function) for s in a.springs] == [law(b, s.function) for s in b.springs]
    assert [(j.spring1, j.spring2, j.i, j.j, j.k) for j in ours.topology.joints] == [
        (j.spring1, j.spring2, j.i, j.j, j.k) for j in theirs.topology.joints
    ]
    assert [law(a, r.function) for r in a.rotational_springs] == [law(b, r.function) for r in b.rotational_springs]
    assert [(r.rest_angle, r.correct_angle) for r in a.rotational_springs] == [
        (r.rest_angle, r.correct_angle) for r in b.rotational_springs
    ]
    assert [(ld.point, ld.force) for ld in a.loads] == [("beam.10", [0.0, -1.0])]


def test_generated_cantilever_behaves_like_scenarios_cantilever():
    ds_a = fydik.simulate(fydik.load_text(CANTILEVER))
    ds_b = fydik.simulate(fydik.load_file(SCENARIOS / "cantilever.yaml"))
    tip_a = ds_a.y.values[:, list(ds_a.point_id.values).index("beam.10")]
    tip_b = ds_b.y.values[:, list(ds_b.point_id.values).index("p10")]
    assert np.abs(tip_a - tip_b).max() < 1e-12
    assert tip_a[-1] == pytest.approx(-3.350e-3, rel=1e-3)  # P L^3 / (3 EI) (1 + 1 / (2 N^2)), the file's figure


def test_polyline_joints_and_masses():
    """Parts of 1 m in 2 segments and of 2 m in 2 segments: the joint at the vertex joins
    l1 = 0.5 and l2 = 1, kr = 2 EI / (l1 + l2), and the vertex carries μ (l1 + l2) / 2."""
    sc = load(
        "generators:\n  - {type: polyline, name: p, vertices: [[0, 0], [1, 0], [1, 2]], segments: [2, 2], "
        "EA: 1.0e4, EI: 30, mass_per_length: 2}\n"
    ).scenario
    assert len(sc.points) == 5 and len(sc.springs) == 4 and len(sc.rotational_springs) == 3
    rots = by_id(sc.rotational_springs)
    assert k_of(rots["p.r1"].function) == pytest.approx(30 / 0.5)
    assert k_of(rots["p.r2"].function) == pytest.approx(2 * 30 / 1.5)
    assert k_of(rots["p.r3"].function) == pytest.approx(30 / 1.0)
    assert [s.function.k for s in sc.springs] == pytest.approx([2e4, 2e4, 1e4, 1e4])
    assert sc.points[2].mass == pytest.approx(2 * 0.75)
    assert sum(p.mass for p in sc.points) == pytest.approx(2 * 3.0)
    loaded = load(
        "generators:\n  - {type: polyline, name: p, vertices: [[0, 0], [1, 0], [1, 2]], segments: 3, "
        "EA: 1, EI: 1, mass_per_length: 1}\nloads: [{point: p.v1, force: [1, 0]}]\n"
    )
    assert loaded.scenario.loads[0].point == "p.3"
    assert problems(
        "generators:\n  - {type: polyline, name: p, vertices: [[0, 0], [1, 0], [1, 2]], "
        "segments: [1, 2, 3], EA: 1, EI: 1, mass_per_length: 1}\n"
    ) == ["generators[0].segments (line 3): 3 counts for 2 straight parts: give one count, or one per part"]


def test_arc_points_and_chords():
    sc = load(
        "generators:\n  - {type: arc, name: a, centre: [1, 2], radius: 3, start_angle: 0, end_angle: pi / 2, "
        "segments: 6, EA: 100, EI: 2, mass_per_length: 1}\n"
    ).scenario
    xy = np.array([[p.x, p.y] for p in sc.points])
    assert np.hypot(xy[:, 0] - 1, xy[:, 1] - 2) == pytest.approx(3, rel=1e-15)
    chord = 2 * 3 * math.sin(math.pi / 24)
    assert np.hypot(*np.diff(xy, axis=0).T) == pytest.approx(chord, rel=1e-14)
    assert [s.function.k for s in sc.springs] == pytest.approx([100 / chord] * 6)
    assert all(r.rest_angle is None for r in sc.rotational_springs)  # the initial shape is the rest shape
    assert sum(p.mass for p in sc.points) == pytest.approx(6 * chord)


def test_ring_is_scenarios_ring():
    """ring.yaml: N = 12, R = 1, EA = 1e3, EI = 1, m = 0.1 per point, every rest angle 2π/N
    with correct_angle; the same ring from a generator with mass_per_length m / l."""
    ours = load(
        "parameters: {N: 12, R: 1.0, l: 2 * R * sin(pi / N)}\ngenerators:\n  - {type: ring, name: ring, "
        "centre: [0, 0], radius: R, segments: N, EA: 1.0e3, EI: 1.0, mass_per_length: 0.1 / l}\n"
    )
    theirs = fydik.load_file(SCENARIOS / "ring.yaml")
    a, b = ours.scenario, theirs.scenario
    assert np.array([(p.x, p.y) for p in a.points]) == pytest.approx(
        np.array([(p.x, p.y) for p in b.points]), abs=1e-15
    )
    assert [p.mass for p in a.points] == pytest.approx([0.1] * 12, rel=1e-14)
    assert ours.topology.spring_points == theirs.topology.spring_points
    assert [s.function.k for s in a.springs] == pytest.approx([b.functions["axial"].k] * 12, rel=1e-14)
    assert [(j.i, j.j, j.k) for j in ours.topology.joints] == [(j.i, j.j, j.k) for j in theirs.topology.joints]
    assert [r.correct_angle for r in a.rotational_springs] == [r.correct_angle for r in b.rotational_springs]
    assert [r.rest_angle for r in a.rotational_springs] == pytest.approx(
        [r.rest_angle for r in b.rotational_springs], rel=1e-15
    )
    assert [r.function.k for r in a.rotational_springs] == pytest.approx([b.functions["bending"].k] * 12)


# --- frames --------------------------------------------------------------------------------

FRAME = SCENARIOS / "frame.yaml"


def test_frame_counts_masses_and_joints():
    loaded = fydik.load_file(FRAME, ["parameters.N=4"])
    sc = loaded.scenario
    points, rots = by_id(sc.points), by_id(sc.rotational_springs)
    l_col, l_beam = 1.0 / 4, 1.5 / 4
    # 4 nodes + 3 x 3 member points + 2 ghosts; 12 + 2 springs; 9 + 2 corners + 2 clamps
    assert (len(sc.points), len(sc.springs), len(sc.rotational_springs)) == (15, 14, 13)
    assert points["frame.B"].mass == pytest.approx((l_col + l_beam) / 2)
    assert points["frame.A"].mass == pytest.approx(l_col / 2) and points["frame.A"].fixed == ["x", "y"]
    assert points["frame.A.clamp"].fixed == ["x", "y"]
    # the ghost of a one-member node lies one segment beyond it, opposite the member
    assert (points["frame.A.clamp"].x, points["frame.A.clamp"].y) == pytest.approx((0.0, -l_col))
    free = sum(p.mass for p in sc.points if not p.id.endswith(".clamp"))
    assert free == pytest.approx(1.0 + 1.5 + 1.0)
    # corners: the two half segments in series, (2EI/l_c)(2EI/l_b)/(2EI/l_c + 2EI/l_b)
    k_c, k_b = 2 * 100 / l_col, 2 * 100 / l_beam
    assert rots["frame.B.r0"].function.k == pytest.approx(k_c * k_b / (k_c + k_b))
    assert rots["frame.B.r0"].springs == ["frame.left.s3", "frame.beam.s0"]
    assert rots["frame.A.clamp.r0"].function.k == pytest.approx(k_c)
    assert rots["frame.left.r1"].function.k == pytest.approx(100 / l_col)


def test_frame_node_joints_are_the_star_mesh_of_the_half_segments():
    """Three members at a rigid node: each pair (i, j) gets k_i k_j / Σ k, k_i = 2 EI_i / l_i.
    Turning member 1 alone by θ then costs the moment (k_1 − k_1² / Σ k) θ: the same as
    member 1's half segment in series with the other two in parallel (the node free to turn)."""
    sc = load(
        "generators:\n  - type: frame\n    name: t\n    nodes: {O: [0, 0], A: [-1, 0], B: [1, 0], C: [0, -2]}\n"
        "    members: [{from: A, to: O, EI: 10}, {from: O, to: B, EI: 20}, {from: C, to: O, EI: 40}]\n"
        "    segments: 2\n    EA: 1.0e4\n    mass_per_length: 1\n"
    ).scenario
    node = [r for r in sc.rotational_springs if r.id.startswith("t.O.")]
    k = [2 * 10 / 0.5, 2 * 20 / 0.5, 2 * 40 / 1.0]
    total = sum(k)
    assert sorted(r.function.k for r in node) == pytest.approx(
        sorted([k[0] * k[1] / total, k[0] * k[2] / total, k[1] * k[2] / total])
    )
    moment = sum(r.function.k for r in node if "t.m0.s1" in r.springs)
    assert moment == pytest.approx(1 / (1 / k[0] + 1 / (k[1] + k[2])))


def test_frame_hinges_and_collinear_members():
    base = (
        "generators:\n  - {type: frame, name: f, nodes: {A: [0, 0], B: [1, 0], C: [2, 0]}, "
        "members: [{from: A, to: B}, {from: B, to: C}], segments: 4, EA: 1.0e4, EI: 7, mass_per_length: 2"
        "JOINTS}\n"
    )
    rigid = load(base.replace("JOINTS", "")).scenario
    hinged = load(base.replace("JOINTS", ", joints: hinged")).scenario
    one = load(base.replace("JOINTS", ", hinges: [B]")).scenario
    assert len(rigid.rotational_springs) - len(hinged.rotational_springs) == 1
    assert len(one.rotational_springs) == len(hinged.rotational_springs)
    # two collinear members joined rigidly are one beam of 8 segments
    beam_ = load(
        "generators:\n  - {type: beam, name: b, start: [0, 0], end: [2, 0], segments: 8, EA: 1.0e4, EI: 7, "
        "mass_per_length: 2}\n"
    ).scenario
    assert sorted(p.x for p in rigid.points) == pytest.approx([p.x for p in beam_.points], abs=1e-15)
    assert sorted(p.mass for p in rigid.points) == pytest.approx(sorted(p.mass for p in beam_.points))
    assert sorted(r.function.k for r in rigid.rotational_springs) == pytest.approx(
        sorted(r.function.k for r in beam_.rotational_springs)
    )


def test_frame_sway_engine_against_the_discrete_statics():
    """The damped run settles where the chain's linear statics K u = F says. The transient is
    down by exp(−c t / 2) = 3e-7. Geometric nonlinearity: the overturning moment puts axial
    forces ±F h / b in the columns, which change their lateral stiffness by about
    ∓(F h / b) h² / (10 EI) = ∓7e-4 each: B and C move 2.2e-5 off the linear value, in
    opposite directions (first order in F), and the mean sway by O(F²) only (measured 4e-7,
    and 1.5e-8 at F / 10). Tolerances: 1e-4 for each node, 1e-5 for the mean."""
    loaded = fydik.load_file(FRAME, ["parameters.N=8"])
    ds = fydik.simulate(loaded)
    ids = list(ds.point_id.values)
    u = static_displacement(loaded)
    index = loaded.topology.point_index
    moved = {
        node: ds.x.values[-1, ids.index(node)] - ds.x.values[0, ids.index(node)] for node in ("frame.B", "frame.C")
    }
    for node, x in moved.items():
        assert x == pytest.approx(u[index[node], 0], rel=1e-4)
    assert sum(moved.values()) == pytest.approx(u[index["frame.B"], 0] + u[index["frame.C"], 0], rel=1e-5)


def test_frame_chain_converges_to_the_continuum_frame_at_second_order():
    """The chain's linear statics against the exact Euler–Bernoulli frame (with EA): the
    error falls by 4 for each halving of the segments (clamps 2EI/l and corner joints of
    the half segments in series are both second-order models)."""
    h, b, EI, EA, F = 1.0, 1.5, 100.0, 1.0e5, 1.0
    exact = exact_frame(
        {"A": (0, 0), "B": (0, h), "C": (b, h), "D": (b, 0)},
        [("A", "B", EA, EI), ("B", "C", EA, EI), ("D", "C", EA, EI)],
        ["A", "D"],
        {"B": (F / 2, 0), "C": (F / 2, 0)},
    )
    sway = (exact["B"][0] + exact["C"][0]) / 2
    rho = (EI / b) / (EI / h)
    assert sway * 24 * EI / h**3 * (1 + 6 * rho) / (4 + 6 * rho) / F == pytest.approx(1.0021, abs=1e-4)
    errors = []
    for N in (4, 8, 16):
        loaded = fydik.load_file(FRAME, [f"parameters.N={N}"])
        u = static_displacement(loaded)
        index = loaded.topology.point_index
        errors.append((u[index["frame.B"], 0] + u[index["frame.C"], 0]) / 2 / sway - 1)
    assert all(e > 0 for e in errors)  # the chain is softer
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert orders == pytest.approx([2.0, 2.0], abs=0.05)


# --- lattices -------------------------------------------------------------------------------


def lattice(pattern="square", extra="", size="[1.0, 0.5]", spacing=0.25):
    return load(
        f"generators:\n  - {{type: lattice, name: L, pattern: {pattern}, size: {size}, spacing: {spacing}, "
        f"young_modulus: 8.0, density: 3.0, thickness: 0.5{extra}}}\n"
    )


def test_square_lattice_counts_stiffnesses_and_masses():
    """nx = 4, ny = 2 cells of a = 0.25: (nx+1)(ny+1) points, nx(ny+1) + ny(nx+1) sides and
    2 nx ny diagonals. k_side = 3Et/4 = 3 inside, half on the boundary; k_diag = 3Et/8 = 1.5."""
    sc = lattice().scenario
    nx, ny = 4, 2
    assert len(sc.points) == (nx + 1) * (ny + 1)
    assert len(sc.springs) == nx * (ny + 1) + ny * (nx + 1) + 2 * nx * ny
    assert sc.points[0].id == "L.0.0" and sc.points[-1].id == "L.4.2"
    xy = {p.id: (p.x, p.y) for p in sc.points}
    ks = {"boundary side": set(), "interior side": set(), "diagonal": set()}
    for s in sc.springs:
        (x1, y1), (x2, y2) = xy[s.points[0]], xy[s.points[1]]
        if x1 != x2 and y1 != y2:
            ks["diagonal"].add(round(s.function.k, 12))
        elif (y1 == y2 and y1 in (0.0, 0.5)) or (x1 == x2 and x1 in (0.0, 1.0)):
            ks["boundary side"].add(round(s.function.k, 12))
        else:
            ks["interior side"].add(round(s.function.k, 12))
    assert ks == {"boundary side": {1.5}, "interior side": {3.0}, "diagonal": {1.5}}
    assert sum(p.mass for p in sc.points) == pytest.approx(3.0 * 0.5 * 1.0 * 0.5)
    assert by_id(sc.points)["L.0.0"].mass == pytest.approx(3.0 * 0.5 * 0.25**2 / 4)


def test_triangular_lattice_counts_stiffnesses_and_masses():
    """size [1, 0.5], a = 0.25: 4 triangles along x, rows h = a√3/2 = 0.2165 apart, round(0.5 /
    h) = 2 rows; even rows 5 points, odd rows 4; 7 + 7 triangles; k = √3 E t / 2 inside."""
    sc = lattice("triangular").scenario
    h = 0.25 * math.sqrt(3) / 2
    assert len(sc.points) == 5 + 4 + 5
    assert sorted({round(p.y, 12) for p in sc.points}) == pytest.approx([0, h, 2 * h])
    k = math.sqrt(3) * 8.0 * 0.5 / 2
    assert {round(s.function.k / k, 12) for s in sc.springs} == {0.5, 1.0}
    triangles = 2 * (4 + 3)
    assert len(sc.springs) == (3 * triangles + (4 + 4 + 2 * 2)) // 2  # interior edges shared by two
    area = triangles * math.sqrt(3) / 4 * 0.25**2
    assert sum(p.mass for p in sc.points) == pytest.approx(3.0 * 0.5 * area)


def test_lattice_selections():
    loaded = lattice(extra=", origin: [1, 2]")
    sc = loaded.scenario
    ids = {p.id for p in sc.points}
    sel = lambda spec: (  # noqa: E731
        fydik.load_text(
            "name: t\ngenerators:\n  - {type: lattice, name: L, origin: [1, 2], size: [1.0, 0.5], spacing: 0.25, "
            "young_modulus: 8, density: 3}\n"
            f"loads: [{{points: {spec}, force: [0, 1]}}]\n" + SOLVER
        ).scenario.loads
    )
    assert [ld.point for ld in sel("L.bottom")] == [f"L.{i}.0" for i in range(5)]
    assert [ld.point for ld in sel("L.top")] == [f"L.{i}.2" for i in range(5)]
    assert [ld.point for ld in sel("L.left")] == ["L.0.0", "L.0.1", "L.0.2"]
    assert [ld.point for ld in sel("L.right")] == ["L.4.0", "L.4.1", "L.4.2"]
    assert [ld.point for ld in sel("L.top_right")] == ["L.4.2"]
    assert [ld.point for ld in sel("{region: {x: [1.2, 1.55], y: [2.2, 2.3]}}")] == ["L.1.1", "L.2.1"]
    assert [ld.point for ld in sel("{region: {y: [2.5, 2.5]}}")] == [f"L.{i}.2" for i in range(5)]
    assert [ld.point for ld in sel("{near: [1.3, 2.1]}")] == ["L.1.0"]
    assert [ld.point for ld in sel("[L.bottom_left, L.4.0, L.bottom_left]")] == ["L.0.0", "L.4.0"]
    assert len(sel("L")) == len(ids) == 15


def test_notch_and_hole_remove_cells_and_points():
    """A 1 x 1 block of 10 x 10 cells. A notch x 0..0.3, y 0.45..0.55 overlaps the cells of
    rows 4 and 5 in columns 0-2 (6 cells) and so removes the points left in no cell: those
    of row 5 at x = 0, 0.1, 0.2. A hole of radius 0.17 at (0.7, 0.5) removes the cells whose
    centroid is within 0.17: the 4 around its centre (0.071 away) and the 8 next to them
    (0.158 away), and with them the 5 points inside (the centre and its 4 neighbours)."""
    full = lattice(size="[1.0, 1.0]", spacing=0.1).scenario
    notched = lattice(size="[1.0, 1.0]", spacing=0.1, extra=", notches: [{x: [0.0, 0.3], y: [0.45, 0.55]}]").scenario
    removed = {p.id for p in full.points} - {p.id for p in notched.points}
    assert removed == {"L.0.5", "L.1.5", "L.2.5"}
    assert sum(p.mass for p in notched.points) == pytest.approx(3.0 * 0.5 * (1.0 - 6 * 0.01))
    holed = lattice(size="[1.0, 1.0]", spacing=0.1, extra=", holes: [{centre: [0.7, 0.5], radius: 0.17}]").scenario
    centroids = [(0.05 + 0.1 * i, 0.05 + 0.1 * j) for i in range(10) for j in range(10)]
    inside = sum(math.hypot(x - 0.7, y - 0.5) < 0.17 for x, y in centroids)
    assert inside == 12
    assert sum(p.mass for p in holed.points) == pytest.approx(3.0 * 0.5 * (1.0 - inside * 0.01))
    assert {p.id for p in full.points} - {p.id for p in holed.points} == {"L.7.5", "L.6.5", "L.8.5", "L.7.4", "L.7.6"}
    # a notch narrower than a cell still cuts: a slit of zero width through the cells of column 3
    slit = lattice(size="[1.0, 1.0]", spacing=0.1, extra=", notches: [{x: [0.35, 0.35], y: [0.0, 0.2]}]").scenario
    assert sum(p.mass for p in slit.points) == pytest.approx(3.0 * 0.5 * (1.0 - 2 * 0.01))


def test_lattice_rejects_what_it_cannot_be():
    assert problems(
        "generators:\n  - {type: lattice, name: L, size: [1.0, 0.55], spacing: 0.1, young_modulus: 1, density: 1}\n"
    ) == [
        "generators[0].spacing (line 3): size 0.55 along y is 5.5 cells of 0.1, not a "
        "whole number: adjust size or spacing, or give cells: [nx, ny]"
    ]
    assert problems(
        "generators:\n  - {type: lattice, name: L, size: [1.0, 0.5], cells: [10, 4], young_modulus: 1, density: 1}\n"
    ) == [
        "generators[0].cells (line 3): cells of 0.1 x 0.125: a square lattice needs "
        "square cells (size[0] / cells[0] = size[1] / cells[1]); rectangular cells "
        "are anisotropic"
    ]
    for nu in ("1/3", 0.333, 0.33):
        lattice(extra=f", poisson_ratio: {nu}")
    (line,) = problems(
        "generators:\n  - {type: lattice, name: L, size: [1, 1], spacing: 0.5, young_modulus: 1, "
        "density: 1, poisson_ratio: 0.25}\n"
    )
    assert "0.25 is not possible" in line and "poisson_ratio = 1/3" in line


LATTICE_TEST = """\
name: block
parameters: {E: 1.0, eps: 1.0e-4, H: HEIGHT}
damping: {c: 2.0}
generators:
  - {type: lattice, name: block, pattern: PATTERN, size: [1.0, 1.0], spacing: 0.1, young_modulus: E,
     poisson_ratio: 1/3, density: 1.0}
supports:
  - {at: block.bottom, fixed: [y]}
  - {at: {near: [0.5, 0.0]}, fixed: [x]}
  - {at: block.top, prescribed: {y: {type: ramp, duration: 10.0, amplitude: H * eps}}}
solver: {method: rk4, step: 0.02, end_time: 20.0}
output: {every: 1000}
"""


@pytest.mark.parametrize("pattern", ["square", "triangular"])
def test_lattice_block_under_uniaxial_tension_has_E_and_nu(pattern):
    """A 1 x 1 block (10 cells of a = 0.1 across; triangular: 12 rows, height 1.039) pulled
    by ε = 1e-4 at its top row, bottom row on rollers, free sides; ramped over 10 s (the
    lowest axial mode is ~3 rad/s), damped by c = 2 1/s and held for 10 s more.

    Under uniform strain every cell stores exactly the continuum's energy and a free side
    node carries no consistent load (derived in the docstring of Lattice), so the linear
    response is exact: E = F H / (A t ε) from the force through a horizontal cut (A the
    block's area: its mass / ρt), ν = −ε_xx / ε. What is left is geometric nonlinearity,
    O(ε) (measured: 0.3 ε and 0.6 ε in E, 0.2 ε in ν; halving ε halves it), and the
    transient, below 1e-6 by then; tolerances 3 ε and 1 ε."""
    loaded = fydik.load_text(LATTICE_TEST.replace("PATTERN", pattern).replace("HEIGHT", "1.0"))
    ys = np.array([p.y for p in loaded.scenario.points])
    H = float(ys.max() - ys.min())
    loaded = fydik.load_text(LATTICE_TEST.replace("PATTERN", pattern).replace("HEIGHT", repr(H)))
    sc, topo = loaded.scenario, loaded.topology
    ds = fydik.simulate(loaded)
    eps = 1.0e-4
    area = sum(p.mass for p in sc.points) / (1.0 * 1.0)
    x0, y0 = np.array([p.x for p in sc.points]), np.array([p.y for p in sc.points])
    x, y = ds.x.values[-1], ds.y.values[-1]
    i, j = np.array(topo.spring_points).T
    force = ds.spring_force.values[-1]
    cut = H / 2 + 1e-9
    crossing = (y0[i] < cut) != (y0[j] < cut)
    dy, length = y[j] - y[i], np.hypot(x[j] - x[i], y[j] - y[i])
    F = np.sum(force[crossing] * np.abs(dy[crossing]) / length[crossing])
    E = F * H / (area * 1.0 * eps)
    rows = sorted(set(np.round(y0, 9)))
    row = np.isclose(y0, rows[2 * (len(rows) // 4)])  # an even row: full width
    width0, width = np.ptp(x0[row]), np.ptp(x[row])
    nu = -(width / width0 - 1) / eps
    assert float(ds.kinetic_energy[-1]) < 1e-9 * F * H * eps  # settled: F H ε is twice the elastic energy
    assert E == pytest.approx(1.0, abs=3 * eps)
    assert nu == pytest.approx(1 / 3, abs=eps)


# --- random lattices ------------------------------------------------------------------------

RANDOM = (
    "generators:\n  - {type: random_lattice, name: R, size: [1.0, 0.6], spacing: 0.1, method: METHOD, "
    "seed: SEED, young_modulus: 2.0, density: 3.0, thickness: 0.5EXTRA}\n"
)


def random_lattice(seed=1, method="poisson_disk", extra=""):
    return load(RANDOM.replace("SEED", str(seed)).replace("METHOD", method).replace("EXTRA", extra)).scenario


@pytest.mark.parametrize("method", ["poisson_disk", "jittered_grid"])
def test_random_lattice_is_reproducible_with_its_seed(method):
    a, b, c = random_lattice(1, method), random_lattice(1, method), random_lattice(2, method)
    assert a == b
    assert [(p.x, p.y) for p in a.points] != [(p.x, p.y) for p in c.points]
    for sc in (a, c):
        xy = np.array([[p.x, p.y] for p in sc.points])
        assert xy[:, 0].min() == 0 and xy[:, 0].max() == 1.0 and xy[:, 1].min() == 0 and xy[:, 1].max() == 0.6
        # triangle thirds: the masses add up to ρ t A exactly (no notch or hole)
        assert sum(p.mass for p in sc.points) == pytest.approx(3.0 * 0.5 * 0.6, rel=1e-12)
        assert all(s.function.k > 0 for s in sc.springs)
        # a planar triangulation of V points, B on the hull: E = 3V - 3 - B edges
        hull = sum(1 for p in sc.points if p.x in (0.0, 1.0) or p.y in (0.0, 0.6))
        assert len(sc.springs) == 3 * len(sc.points) - 3 - hull
    if method == "poisson_disk":
        xy = np.array([[p.x, p.y] for p in a.points])
        interior = (xy[:, 0] > 0) & (xy[:, 0] < 1) & (xy[:, 1] > 0) & (xy[:, 1] < 0.6)
        d = np.hypot(*(xy[interior][:, None, :] - xy[None, :, :]).transpose(2, 0, 1))
        d[d == 0] = np.inf
        assert d.min() >= 0.1 * (1 - 1e-9)  # the Poisson-disk distance


def test_random_lattice_stiffness_rule_and_holes():
    """Equilateral triangles: the rule E t A_T / L² per triangle and edge gives each interior
    edge √3 E t / 2, the triangular lattice's. Checked on the jittered grid without jitter,
    whose interior triangles are nearly equilateral (the rows are rounded to fit)."""
    sc = random_lattice(1, "jittered_grid", ", jitter: 0.0")
    k = math.sqrt(3) * 2.0 * 0.5 / 2
    ks = np.array([s.function.k for s in sc.springs])
    assert np.median(ks) == pytest.approx(k, rel=0.05)
    holed = random_lattice(
        1, extra=", holes: [{centre: [0.5, 0.3], radius: 0.15}], notches: [{x: [0.0, 0.3], y: [0.28, 0.32]}]"
    )
    xy = np.array([[p.x, p.y] for p in holed.points])
    assert np.hypot(xy[:, 0] - 0.5, xy[:, 1] - 0.3).min() >= 0.15 * (1 - 1e-9)
    assert not np.any((xy[:, 0] < 0.3) & (np.abs(xy[:, 1] - 0.3) < 0.02))
    full = sum(p.mass for p in random_lattice(1).points)
    assert sum(p.mass for p in holed.points) < full - 3.0 * 0.5 * (0.9 * math.pi * 0.15**2 + 0.3 * 0.04)


def test_strength_scatter_multiplies_the_limits():
    """A brittle law on every spring: k set per spring from E, tension_limit times a factor of
    mean 1 (weibull: W / Γ(1 + 1/m)); the same seed gives the same factors, another seed others."""

    def springs(seed, distribution="weibull, modulus: 6"):
        return lattice(
            size="[2.0, 2.0]",
            spacing=0.1,
            extra=", function: {type: brittle, tension_limit: 1.0e-3}, "
            f"strength_scatter: {{distribution: {distribution}, seed: {seed}}}",
        ).scenario.springs

    a, b, c = springs(1), springs(1), springs(2)
    limits = np.array([s.function.tension_limit for s in a]) / 1.0e-3
    assert [s.function for s in a] == [s.function for s in b]
    assert [s.function.tension_limit for s in a] != [s.function.tension_limit for s in c]
    assert {s.function.type for s in a} == {"brittle"}
    assert {round(s.function.k, 12) for s in a} == {0.5 * 3 * 8 * 0.5 / 4, 3 * 8 * 0.5 / 4, 3 * 8 * 0.5 / 8}
    n = len(limits)
    assert limits.mean() == pytest.approx(1.0, abs=4 * 0.2 / math.sqrt(n))  # cov of Weibull m = 6 is ~0.19
    for distribution, cov in (("normal, cov: 0.1", 0.1), ("uniform, cov: 0.1", 0.1)):
        f = np.array([s.function.tension_limit for s in springs(3, distribution)]) / 1.0e-3
        assert f.mean() == pytest.approx(1.0, abs=4 * cov / math.sqrt(n))
        assert f.std() == pytest.approx(cov, rel=0.15)
    uniform = np.array([s.function.tension_limit for s in springs(3, "uniform, cov: 0.1")]) / 1.0e-3
    assert uniform.min() >= 1 - math.sqrt(3) * 0.1 and uniform.max() <= 1 + math.sqrt(3) * 0.1
    # a softening law scales its whole curve: fracture energy by the factor squared
    soft = lattice(
        extra=", function: {type: softening, strength: 1.0e-3, fracture_energy: 1.0e-6}, "
        "strength_scatter: {distribution: uniform, cov: 0.2, seed: 4}"
    ).scenario.springs
    f = np.array([s.function.strength for s in soft]) / 1.0e-3
    assert [s.function.fracture_energy for s in soft] == pytest.approx(list(1.0e-6 * f**2))
    (line,) = problems(
        "generators:\n  - {type: lattice, name: L, size: [1, 1], spacing: 0.5, young_modulus: 1, "
        "density: 1, strength_scatter: {distribution: weibull, modulus: 4}}\n"
    )
    assert line.startswith("generators[0].strength_scatter (line 3): the springs' law ('linear') has no limit field")


# --- selections, supports, loads -----------------------------------------------------------


def test_supports_and_loads_on_selections():
    loaded = load(
        BEAM.replace("SUPPORT_START", "free").replace("SUPPORT_END", "free")
        + """\
points:
  - {id: hub, x: 1.0, y: 1.0, mass: 2.0}
springs:
  - {points: [hub, b.end], function: {type: linear, k: 10}}
supports:
  - {at: b.start, fixed: [x, y]}
  - {at: {region: {x: [0.9, 1.6], y: [-0.1, 0.1]}, of: b}, fixed: [y]}
  - {at: hub, prescribed: {x: {type: ramp, duration: 0.05, amplitude: 0.01}}}
loads:
  - {points: b, total_force: [0.0, -9.0]}
  - {points: [b.3, b.4], force: [1.0, 0.0], time: {type: ramp, duration: 0.1}}
  - {point: b.end, force: [0, 1]}
metrics:
  - {name: tip, variable: y, at: b.end, reduce: final}
"""
    )
    sc = loaded.scenario
    points = by_id(sc.points)
    assert sc.points[0].id == "hub" and "x" in points["hub"].prescribed
    assert points["b.0"].fixed == ["x", "y"]
    assert [pid for pid, p in points.items() if p.fixed == ["y"]] == ["b.4", "b.5", "b.6"]
    assert sc.springs[0].points == ["hub", "b.8"]
    # 9 shares of the total force, 2 loads of `force`, 1 on the one-point selection b.end
    loads = [(ld.point, tuple(ld.force), ld.time is not None) for ld in sc.loads]
    assert loads[0] == ("b.0", (0.0, -1.0), False) and loads[1] == ("b.3", (1.0, 0.0), True)
    assert loads[2] == ("b.8", (0.0, 1.0), False)
    assert sorted(loads[3:]) == sorted(
        [(f"b.{k}", (0.0, -1.0), False) for k in range(1, 9)] + [("b.4", (1.0, 0.0), True)]
    )
    assert sum(ld.force[1] for ld in sc.loads if ld.time is None) == pytest.approx(-9.0 + 1.0)
    assert sc.metrics[0].at == "b.8"


def test_selection_errors_name_their_place():
    assert problems(
        BEAM.replace("SUPPORT_START", "free").replace("SUPPORT_END", "free")
        + "springs:\n  - {points: [b, b.start], function: {type: linear, k: 1}}\n"
    ) == ["springs[0].points[0] (line 5): 'b' selects 9 points (b.0, b.1, b.2, b.3, b.4, …); one point belongs here"]
    (line,) = problems("points: [{id: a, x: 0, y: 0, mass: 1}]\nsupports: [{at: {near: [0, 0], of: zz}, fixed: [x]}]\n")
    assert line == "supports[0].at (line 3): of: unknown generator 'zz' (generators: none)"
    (line,) = problems("points: [{id: a, x: 0, y: 0, mass: 1}]\nsupports: [{at: {region: {x: [0]}}, fixed: [x]}]\n")
    assert line.startswith("supports[0].at (line 3): region.x: list should have at least 2 items")


def test_supports_without_generators_use_region_selections():
    """`supports:` and loads on `points:` work on the user's own points too (no generator)."""
    sc = load(
        "parameters: {L: 2.0}\npoints:\n  - {id: a, x: 0, y: 0, mass: 1}\n  - {id: b, x: L, y: 0, mass: 1}\n"
        "  - {id: c, x: 1, y: 1, mass: 1}\nsupports: [{at: {region: {y: [0, 0]}}, fixed: [x, y]}]\n"
        "loads: [{points: {near: [0.9, 0.8]}, force: [0, -1]}]\n"
    ).scenario
    assert [p.fixed for p in sc.points] == [["x", "y"], ["x", "y"], []]
    assert sc.loads[0].point == "c"


# --- one-point selections: loads[].point and metrics[].at --------------------------------------

MIDSPAN = (
    "parameters: {N: 8, L: 2.0}\n"
    "generators:\n  - {type: beam, name: b, start: [0, 0], end: [L, 0], segments: N, EA: 1.0e4, EI: 50, "
    "mass_per_length: 3, supports: {start: pinned, end: roller_x}}\n"
)


@pytest.mark.parametrize("segments", [8, 12])
def test_one_point_selections_follow_the_mesh_after_overrides(segments):
    """{near: [L/2, 0]} is resolved after --set, so a metric and a load at mid-span stay at
    mid-span when N changes (an id such as b.4 would be mid-span only for N = 8)."""
    sc = load(
        MIDSPAN + "loads: [{point: {near: [L / 2, 0]}, force: [0, -1]}]\n"
        "metrics:\n  - {name: mid, variable: y, at: {near: [L / 2, 0], of: b}, reduce: min}\n"
        "  - {name: end, variable: x, at: {region: {x: [1.9, 2.1]}}, reduce: final}\n",
        [f"parameters.N={segments}"],
    ).scenario
    assert sc.loads[0].point == f"b.{segments // 2}"
    assert [m.at for m in sc.metrics] == [f"b.{segments // 2}", f"b.{segments}"]


def test_one_point_selections_on_points_without_generators():
    sc = load(
        "points:\n  - {id: a, x: 0, y: 0, mass: 1}\n  - {id: c, x: 1, y: 1, mass: 1}\n"
        "loads: [{point: {near: [0.9, 0.8]}, force: [0, -1]}]\n"
        "metrics: [{name: top, variable: y, at: [c], reduce: max}]\n"
    ).scenario
    assert sc.loads[0].point == "c" and sc.metrics[0].at == "c"


def test_a_one_point_selection_of_several_points_is_an_error_naming_them():
    """A tie (N odd: two points equally near mid-span) is an error, not an arbitrary choice."""
    odd = MIDSPAN.replace("N: 8", "N: 5")
    assert problems(
        odd + "loads: [{point: {near: [L / 2, 0]}, force: [0, -1]}]\n"
        "metrics: [{name: m, variable: y, at: {region: {x: [0.4, 1.1]}}, reduce: min}]\n"
    ) == [
        "loads[0].point (line 5): 2 points are equally near [1, 0] (b.2, b.3); one point belongs here "
        "(a load takes a selection as `points:`)",
        "metrics[0].at (line 6): the region selects 2 points (b.1, b.2); one point belongs here (or sum them: "
        "`sum: true`)",
    ]
    # where a selection of several points belongs, near still takes the first of a tie
    assert by_id(load(odd + "supports: [{at: {near: [L / 2, 0]}, fixed: [x]}]\n").scenario.points)["b.2"].fixed == ["x"]
    (line,) = problems(MIDSPAN + "metrics: [{name: s, variable: spring_force, at: {near: [0, 0]}, reduce: max}]\n")
    assert (
        line == "metrics[0] (line 5): 'spring_force' is measured at a spring: 'at' takes its id (a selection "
        "chooses points; with sum: true, a list of ids)"
    )


# --- line loads ----------------------------------------------------------------------------------


def line_loads(body: str, overrides=()) -> dict[str, tuple]:
    """Point id -> (Fx, Fy) summed over the scenario's loads."""
    out: dict[str, list] = {}
    for ld in load(body, overrides).scenario.loads:
        total = out.setdefault(ld.point, [0.0, 0.0])
        total[0] += ld.force[0]
        total[1] += ld.force[1]
    return {pid: tuple(f) for pid, f in out.items()}


def test_line_load_on_a_beam_is_lumped_by_tributary_length():
    """q = [1, -4] N/m on 8 segments of 0.25 m: q l / 2 at the ends (the supports too), q l
    inside, q L = [2, -8] N in all (binary fractions: the values are exact)."""
    forces = line_loads(
        BEAM.replace("SUPPORT_START", "pinned").replace("SUPPORT_END", "clamped")
        + "loads: [{beam: b, line_load: [1, -4], time: {type: ramp, duration: 0.1}}]\n"
    )
    assert forces == {f"b.{k}": ((0.125, -0.5) if k in (0, 8) else (0.25, -1.0)) for k in range(9)}
    sc = load(
        BEAM.replace("SUPPORT_START", "free").replace("SUPPORT_END", "free")
        + "loads: [{beam: b, line_load: [0, -4], time: {type: ramp, duration: 0.1}}]\n"
    ).scenario
    assert all(ld.time is not None for ld in sc.loads) and len(sc.loads) == 9


def test_line_load_on_polylines_arcs_rings_and_frames():
    """Each point gets q times half of each segment next to it (the segments' initial lengths)."""
    forces = line_loads(
        "generators:\n  - {type: polyline, name: p, vertices: [[0, 0], [1, 0], [1, 2]], "
        "segments: [2, 2], EA: 10, EI: 1, mass_per_length: 1}\n"
        "loads: [{beam: p, line_load: [0, -2]}]\n"
    )
    assert forces == {"p.0": (0, -0.5), "p.1": (0, -1.0), "p.2": (0, -1.5), "p.3": (0, -2.0), "p.4": (0, -1.0)}
    chord = 2 * math.sin(math.pi / 16)  # a quarter circle in 4 chords
    forces = line_loads(
        "generators:\n  - {type: arc, name: a, centre: [0, 0], radius: 1, start_angle: 0, "
        "end_angle: pi / 2, segments: 4, EA: 10, EI: 1, mass_per_length: 1}\n"
        "  - {type: ring, name: r, centre: [5, 0], radius: 1, segments: 6, EA: 10, EI: 1, "
        "mass_per_length: 1}\n"
        "loads: [{beam: a, line_load: [0, -1]}, {beam: r, line_load: [3, 0]}]\n"
    )
    assert [forces[f"a.{k}"][1] for k in range(5)] == pytest.approx([-chord / 2, -chord, -chord, -chord, -chord / 2])
    assert np.allclose([forces[f"r.{k}"] for k in range(6)], [(3.0, 0.0)] * 6, rtol=1e-15)  # chords of 1 m
    frame = (
        "generators:\n  - {type: frame, name: f, nodes: {A: [0, 0], B: [0, 2], C: [1, 2]}, "
        "members: [{from: A, to: B, segments: 2}, {from: B, to: C, segments: 2, name: beam}], "
        "EA: 10, EI: 1, mass_per_length: 1}\nloads: [{beam: BEAM, line_load: [0, -4]}]\n"
    )
    assert line_loads(frame.replace("BEAM", "f.beam")) == {"f.B": (0, -1.0), "f.beam.1": (0, -2.0), "f.C": (0, -1.0)}
    whole = line_loads(frame.replace("BEAM", "f"))
    assert whole["f.B"] == (0, -3.0) and sum(f[1] for f in whole.values()) == -12.0


def test_line_load_errors_name_their_place():
    lattice_ = "generators:\n  - {type: lattice, name: blk, size: [1, 1], spacing: 0.5, young_modulus: 1, density: 1}\n"
    beam_ = BEAM.replace("SUPPORT_START", "free").replace("SUPPORT_END", "free")
    assert problems(lattice_ + "loads: [{beam: blk, line_load: [0, -1]}]\n") == [
        "loads[0].beam (line 4): 'blk' is a lattice: a line_load acts along a beam, polyline, arc, ring or frame "
        "(or a frame member)"
    ]
    assert problems(beam_ + "loads: [{beam: B, line_load: [0, -1]}]\n") == [
        "loads[0].beam (line 4): unknown beam 'B' (did you mean 'b'?) (lines that take a line_load: b)"
    ]
    assert problems(beam_ + "loads: [{beam: b, force: [0, -1]}, {point: b.0, line_load: [0, 1]}]\n") == [
        "loads[0] (line 4): a 'beam' carries a line_load [qx, qy] (N/m): give line_load, not force",
        "loads[1] (line 4): a line_load (N/m) acts along a 'beam': give 'beam' (a beam, polyline, arc, ring or frame)",
    ]


def test_simply_supported_beam_under_a_line_load_settles_at_5qL4_over_384EI():
    """A pinned–roller beam under q: the damped run settles at the chain's linear statics, and
    the chain's mid-span deflection is 5 q L⁴/(384 EI) · (1 + 0.8/N²) exactly.

    Why (1 + 0.8/N²): the lumped loads (q l inside, q l/2 at the supports) give the nodal
    bending moments of the uniform load exactly, M_k = q x_k (L − x_k)/2 (statically
    determinate), so each joint (kr = EI/l) kinks by θ_k = M_k l / EI, the curvature M/EI
    sampled at the nodes times l. The mid-span deflection Σ θ_k G(x_k) (G the influence of a
    kink, piecewise linear) is the trapezoid rule of ∫ G M/EI dx, whose integrand is cubic on
    each half: its error is exactly (l²/12)[f']_0^{L/2} per half, q L² l²/(96 EI) in all,
    i.e. 0.8/N² of 5 q L⁴/(384 EI): second order in 1/N, 1.25 % at N = 8.
    The run: c = 2 ω₁ (ω₁ = π² √(EI/μL⁴)) damps the first mode critically and every other at
    exp(−c t/2): at t = 3 s the transient is below 1e-9 of the deflection. Geometric
    nonlinearity (w/L = 1.3e-4; the roller lets the axis shorten freely) is O((w/L)²):
    measured 6e-8 (7e-10 at q/10). Tolerances: 1e-6 for the run, round-off for the two
    discrete formulas."""
    N, L, EI, mu, q = 8, 1.0, 1.0, 1.0, -0.01
    c = 2 * math.pi**2 * math.sqrt(EI / (mu * L**4))
    loaded = fydik.load_text(
        f"name: ss\ngenerators:\n  - {{type: beam, name: b, start: [0, 0], end: [{L}, 0], segments: {N}, EA: 100, "
        f"EI: {EI}, mass_per_length: {mu}, supports: {{start: pinned, end: roller_x}}}}\n"
        f"loads: [{{beam: b, line_load: [0, {q}]}}]\ndamping: {{c: {c!r}}}\n"
        "solver: {method: rk4, step: 1.0e-3, end_time: 3.0}\noutput: {every: 100, variables: [position]}\n"
    )
    static = static_displacement(loaded)[loaded.topology.point_index[f"b.{N // 2}"], 1]
    continuum = 5 * q * L**4 / (384 * EI)
    assert static == pytest.approx(continuum * (1 + 0.8 / N**2), rel=1e-12)
    ds = fydik.simulate(loaded)
    mid = list(ds.point_id.values).index(f"b.{N // 2}")
    settled = ds.y.values[-1, mid] - ds.y.values[0, mid]
    assert settled == pytest.approx(static, rel=1e-6)
    assert abs(settled - ds.y.values[-2, mid] + ds.y.values[0, mid]) < 1e-9 * abs(static)  # at rest


def test_files_without_generators_are_left_as_they_are():
    data = {"name": "t", "points": [{"id": "a", "x": 0, "y": 0, "mass": 1}], "loads": [{"point": "a", "force": [1, 0]}]}
    out, found = generators.expand(data, {}, None)
    assert out is data and found == []


# --- fydik expand ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text, overrides",
    [
        ((SCENARIOS / "frame.yaml").read_text(encoding="utf-8"), ["parameters.N=3"]),
        (CANTILEVER, []),
        (LATTICE_TEST.replace("PATTERN", "triangular").replace("HEIGHT", "1.0"), ["generators[0].spacing=0.25"]),
        (
            "name: r\n"
            + RANDOM.replace("SEED", "5").replace("METHOD", "poisson_disk").replace("EXTRA", "")
            + "supports: [{at: R.bottom, fixed: [x, y]}]\nloads: [{points: R.top, total_force: [0, 1]}]\n"
            + SOLVER,
            [],
        ),
    ],
    ids=["frame", "cantilever", "lattice", "random_lattice"],
)
def test_expanded_yaml_loads_to_the_same_scenario(text, overrides):
    original = fydik.load_text(text, overrides)
    expanded = to_yaml(expanded_data(text, overrides))
    assert "generators" not in expanded and "supports:" not in expanded
    again = fydik.load_text(expanded)
    assert again.scenario == original.scenario
    for name in ("point_ids", "spring_ids", "rotational_ids", "spring_points", "joints"):
        assert getattr(again.topology, name) == getattr(original.topology, name), name


def test_fydik_expand_command(tmp_path):
    runner = CliRunner()
    result = runner.invoke(app, ["expand", str(SCENARIOS / "frame.yaml"), "--set", "parameters.N=2"])
    assert result.exit_code == 0, result.output
    assert result.stdout.startswith("# Expanded by `fydik expand ")
    assert "- {id: frame.A, x: 0.0, y: 0.0, mass: 0.25, fixed: [x, y]}" in result.stdout
    out = tmp_path / "frame-expanded.yaml"
    result = runner.invoke(app, ["expand", str(SCENARIOS / "frame.yaml"), "-o", str(out)])
    assert result.exit_code == 0 and out.is_file()
    assert fydik.load_file(out).scenario == fydik.load_file(SCENARIOS / "frame.yaml").scenario
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: t\ngenerators: [{type: beam, name: b}]\n" + SOLVER)
    result = runner.invoke(app, ["expand", str(bad)])
    assert result.exit_code == 2 and "generators[0].start (line 2): missing required key 'start'" in result.output


# --- documentation -------------------------------------------------------------------------------


def test_docs_reference_tables_are_current():
    text = (ROOT / "docs" / "generators.md").read_text(encoding="utf-8")
    begin, end = "<!-- reference: begin -->\n", "<!-- reference: end -->"
    assert begin in text and end in text
    committed = text.split(begin, 1)[1].split(end, 1)[0]
    assert committed == generators.reference_markdown(), (
        "regenerate the tables of docs/generators.md with "
        "`python -c 'from fydik_cli.scenario.generators import reference_markdown as r; print(r(), end=\"\")'`"
    )


def test_schema_documents_the_new_keys():
    from fydik_cli.schema import scenario_schema

    schema = scenario_schema()
    assert {"generators", "supports"} <= set(schema["properties"])
    assert {"points", "total_force"} <= set(schema["$defs"]["Load"]["properties"])
    assert schema["anyOf"] == [{"required": ["points"]}, {"required": ["generators"]}]
    for kind in ("Beam", "Polyline", "Arc", "Ring", "Frame", "Lattice", "RandomLattice"):
        assert schema["$defs"][kind]["description"]
    assert {"beam", "line_load"} <= set(schema["$defs"]["Load"]["properties"])
    assert "points" not in schema.get("required", [])


def test_reference_does_not_mark_points_required_when_generators_make_them():
    """docs/scenario-format.md is generated from the models: `points` may be left out."""
    from fydik_cli.reference import markdown

    (row,) = [line for line in markdown().splitlines() if line.startswith("| `points` | list of Point")]
    assert row.split(" | ")[2] == "**required** unless `generators`"
    assert [p.id for p in load(BEAM.replace("SUPPORT_START", "free").replace("SUPPORT_END", "free")).scenario.points][
        :2
    ] == ["b.0", "b.1"]
