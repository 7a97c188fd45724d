"""fydik modes: natural modes and linear buckling, against solutions derived here.

- the cantilever chain's eigenvalues against an independent numpy eigen-solution of its
  lateral and axial matrices, written out from the chain's mechanics (1e-9 relative:
  the eigensolver's round-off is ~eps times the spread of the spectrum, 1e-11 here);
- the 1D chain's dispersion relation, fixed-fixed and free-free (exact: to round-off);
- the cantilever's frequencies converging to Euler–Bernoulli's at second order in N (the
  clamp joint and the tip point each stand for half a segment: scenarios/verification/
  cantilever_modes.yaml), the observed order checked;
- the pinned and the cantilever column's buckling loads: the discrete chain's exact value
  (derived below) to round-off, and the continuum limits π² and π²/4 at second order;
- the command line through its real process: the table, the file, the errors (exit 2).
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from fydik_cli.compile import compile_scene
from fydik_cli.modes import buckling_modes, natural_modes
from fydik_cli.scenario import load_text

EPS = np.finfo(float).eps
EULER_BERNOULLI = [1.8751040687119611, 4.6940911329741745, 7.8547574382376126]  # roots of cos x cosh x = −1


def compiled(data: dict):
    return compile_scene(load_text(yaml.safe_dump(data, sort_keys=False)))


def cantilever(N: int, EI: float = 1.0, EA: float = 1000.0, mu: float = 1.0, L: float = 1.0, load=None) -> dict:
    """A cantilever of N links along x: 'clamp' at −l and p0 fixed, joints j0 (2 EI / l, the
    half segment at the wall) … j(N−1) (EI / l), masses mu l, the tip's half of that."""
    l, m = L / N, mu * L / N
    points = [{"id": "clamp", "x": -l, "y": 0.0, "mass": m, "fixed": ["x", "y"]}]
    points += [{"id": f"p{j}", "x": j * l, "y": 0.0, "mass": m} for j in range(N + 1)]
    points[1]["fixed"] = ["x", "y"]
    points[-1]["mass"] = m / 2
    ids = [p["id"] for p in points]
    springs = [{"id": f"s{j}", "points": [ids[j], ids[j + 1]], "function": "axial"} for j in range(N + 1)]
    joints = [
        {"id": f"j{j}", "springs": [f"s{j}", f"s{j + 1}"], "function": "clamp" if j == 0 else "bending"}
        for j in range(N)
    ]
    data = {
        "name": "cantilever",
        "functions": {
            "axial": {"type": "linear", "k": EA / l},
            "bending": {"type": "linear", "k": EI / l},
            "clamp": {"type": "linear", "k": 2 * EI / l},
        },
        "points": points,
        "springs": springs,
        "rotational_springs": joints,
        "solver": {"method": "rk4", "step": 1e-4, "end_time": 1.0},
    }
    if load is not None:
        data["loads"] = [{"point": f"p{N}", "force": list(load)}]
    return data


def pinned_column(N: int, EI: float = 1.0, EA: float = 1.0e4, L: float = 1.0, P: float = 1.0) -> dict:
    """N links along x, p0 on a pin, pN on a roller (y fixed) under the axial dead load P."""
    l = L / N
    points = [{"id": f"p{j}", "x": j * l, "y": 0.0, "mass": 1.0 / N} for j in range(N + 1)]
    points[0]["fixed"] = ["x", "y"]
    points[-1]["fixed"] = ["y"]
    springs = [{"id": f"s{j}", "points": [f"p{j}", f"p{j + 1}"], "function": "axial"} for j in range(N)]
    joints = [{"id": f"j{j}", "springs": [f"s{j - 1}", f"s{j}"], "function": "bending"} for j in range(1, N)]
    return {
        "name": "pinned_column",
        "functions": {"axial": {"type": "linear", "k": EA / l}, "bending": {"type": "linear", "k": EI / l}},
        "points": points,
        "springs": springs,
        "rotational_springs": joints,
        "loads": [{"point": f"p{N}", "force": [-P, 0.0], "time": {"type": "ramp", "duration": 1.0}}],
        "solver": {"method": "rk4", "step": 1e-4, "end_time": 2.0},
    }


def chain(n: int, walls: bool, k: float = 3.0, m: float = 0.2, a: float = 0.1) -> dict:
    """n masses along x joined by springs k (y fixed: the motion is along x), between two
    walls or free at both ends."""
    points = [{"id": f"m{j}", "x": j * a, "y": 0.0, "mass": m, "fixed": ["y"]} for j in range(1, n + 1)]
    if walls:
        points = [
            {"id": "w0", "x": 0.0, "y": 0.0, "mass": m, "fixed": ["x", "y"]},
            *points,
            {"id": "w1", "x": (n + 1) * a, "y": 0.0, "mass": m, "fixed": ["x", "y"]},
        ]
    ids = [p["id"] for p in points]
    springs = [{"points": [ids[j], ids[j + 1]], "function": {"type": "linear", "k": k}} for j in range(len(ids) - 1)]
    return {
        "name": "chain",
        "points": points,
        "springs": springs,
        "solver": {"method": "rk4", "step": 1e-4, "end_time": 1.0},
    }


# --- natural modes -------------------------------------------------------------------------


def chain_matrices(N: int, EI: float, EA: float, mu: float, L: float):
    """The cantilever chain's stiffness and mass about its straight state, from its
    mechanics: laterally K = Bᵀ diag(k_j) B, B the joints' bends (u_{j+1} − 2 u_j + u_{j−1}) / l
    of the free points' lateral displacements u_1 … u_N (u_0 = u_clamp = 0); axially the
    springs EA / l in series from the fixed p0. The two decouple about the straight state."""
    l, m = L / N, mu * L / N
    B = np.zeros((N, N))  # joint j = 0 … N−1 at point j; column q: u_{q+1}
    for j in range(N):
        for offset, weight in ((1, 1.0), (0, -2.0), (-1, 1.0)):
            q = j + offset
            if 1 <= q <= N:
                B[j, q - 1] += weight / l
    k = np.full(N, EI / l)
    k[0] = 2 * EI / l
    lateral = B.T @ np.diag(k) @ B
    D = np.eye(N) - np.eye(N, k=-1)  # spring q joins u_{q−1} and u_q (u_0 = 0)
    axial = EA / l * D.T @ D
    masses = np.full(N, m)
    masses[-1] = m / 2
    return lateral, axial, masses


def generalised_eigenvalues(K, masses):
    scale = 1.0 / np.sqrt(masses)
    return np.linalg.eigvalsh(scale[:, None] * K * scale[None, :])


@pytest.mark.parametrize("solver", ["dense", "sparse"])
def test_cantilever_chain_eigenvalues_against_numpy(solver):
    N, EI, EA, mu, L = 8, 1.0, 1000.0, 1.0, 1.0
    lateral, axial, masses = chain_matrices(N, EI, EA, mu, L)
    expected = np.sort(
        np.concatenate([generalised_eigenvalues(lateral, masses), generalised_eigenvalues(axial, masses)])
    )
    count = 2 * N if solver == "dense" else 6
    analysis = natural_modes(compiled(cantilever(N, EI, EA, mu, L)), count, solver)
    assert analysis.solver == solver
    np.testing.assert_allclose(analysis.eigenvalues, expected[:count], rtol=1e-9)
    # mass-normalised, M-orthogonal shapes, zero at the supports
    sc = compile_scene(load_text(yaml.safe_dump(cantilever(N, EI, EA, mu, L))))
    mass = np.concatenate([sc.scene.mass, sc.scene.mass])
    gram = analysis.shapes @ (mass[:, None] * analysis.shapes.T)
    np.testing.assert_allclose(gram, np.eye(count), atol=1e-10)
    n = N + 2
    assert np.all(analysis.shapes[:, [0, 1, n, n + 1]] == 0.0)
    if solver == "dense":  # all modes: the effective masses sum to the free mass in each direction
        free_mass = mass[2 : N + 2].sum()
        np.testing.assert_allclose(analysis.effective_mass.sum(axis=0), [free_mass, free_mass], rtol=1e-12)


def dispersion(n: int, k: float, m: float, walls: bool) -> np.ndarray:
    """ω_p = 2 sqrt(k/m) sin(p π / (2 (n + 1))), p = 1 … n, between walls (u_0 = u_{n+1} = 0:
    the modes sin(p π j / (n + 1))); free at both ends the modes cos(p π (j − 1/2) / n),
    ω_p = 2 sqrt(k/m) sin(p π / (2 n)), p = 0 … n − 1 (p = 0: the rigid translation)."""
    p = np.arange(1, n + 1) if walls else np.arange(n)
    return 2.0 * np.sqrt(k / m) * np.sin(p * np.pi / (2 * (n + 1) if walls else 2 * n))


@pytest.mark.parametrize("walls", [True, False], ids=["fixed-fixed", "free-free"])
@pytest.mark.parametrize("solver", ["dense", "sparse"])
def test_chain_dispersion_relation_is_exact(walls, solver):
    n, k, m = 12, 3.0, 0.2
    count = n if solver == "dense" else n - 2
    analysis = natural_modes(compiled(chain(n, walls, k, m)), count, solver)
    expected = dispersion(n, k, m, walls)[:count]
    top = 4.0 * k / m  # the largest ω²: round-off of the eigensolver is ~eps of it
    np.testing.assert_allclose(analysis.eigenvalues, expected**2, rtol=0, atol=64 * EPS * top)
    assert analysis.rigid.tolist() == [not walls] + [False] * (count - 1)


def bending_frequencies(N: int, count: int = 3) -> np.ndarray:
    """The `count` lowest lateral (bending) frequencies of the cantilever chain (y-only shapes)."""
    analysis = natural_modes(compiled(cantilever(N)), count + 3)
    n = analysis.shapes.shape[1] // 2
    lateral = np.abs(analysis.shapes[:, :n]).max(axis=1) < 1e-8 * np.abs(analysis.shapes[:, n:]).max(axis=1)
    return analysis.angular_frequency[lateral][:count]


def test_cantilever_frequencies_converge_to_euler_bernoulli_at_second_order():
    """ω_n = (β_n L)² sqrt(EI / (μ L⁴)); the chain's error falls as N⁻² (expected order 2:
    the end corrections make the lumped chain a second-order discretisation)."""
    exact = np.array(EULER_BERNOULLI) ** 2  # EI = mu = L = 1
    sizes = [16, 32, 64]
    errors = np.array([bending_frequencies(N) / exact - 1.0 for N in sizes])
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all(np.abs(orders - 2.0) < 0.1), orders
    assert np.all(np.abs(errors[-1]) < 3e-3), errors[-1]


# --- buckling ------------------------------------------------------------------------------


@pytest.mark.parametrize("solver", ["dense", "sparse"])
def test_pinned_chain_buckling_load_is_the_discrete_column_s(solver):
    """The chain's lateral energy Σ k b_j² / 2 (b_j = (u_{j+1} − 2 u_j + u_{j−1}) / l, k = EI / l)
    against the load's −P Σ (u_j − u_{j−1})² / (2 l): the sines u_j = sin(q π j / N)
    diagonalise both (the second difference multiplies them by −4 sin²(q π / 2N)), so
    P_cr = (4 EI / l²) sin²(π / 2N): P L² / EI = 4 N² sin²(π / 2N) = 9.7886967… at N = 10."""
    N = 10
    reference = 4 * N**2 * math.sin(math.pi / (2 * N)) ** 2
    assert reference == pytest.approx(9.7886967, abs=1e-7)
    analysis = buckling_modes(compiled(pinned_column(N)), 3, solver=solver)
    assert analysis.solver == solver
    assert analysis.time == 2.0  # the end time: the ramp's full load P = 1
    expected = [4 * N**2 * math.sin(q * math.pi / (2 * N)) ** 2 for q in (1, 2, 3)]
    np.testing.assert_allclose(analysis.eigenvalues, expected, rtol=1e-9)
    half = buckling_modes(compiled(pinned_column(N)), 1, time=0.5)  # the ramp at half: twice the factor
    np.testing.assert_allclose(half.eigenvalues, 2 * reference, rtol=1e-9)
    shape = analysis.shapes[0, N + 1 :]  # y of p0 … pN: sin(π j / N)
    np.testing.assert_allclose(shape, np.sin(np.pi * np.arange(N + 1) / N), atol=1e-9)


def test_buckling_loads_converge_to_euler_s_at_second_order():
    """Pinned: π² EI / L², cantilever: π² EI / (4 L²); errors falling as N⁻² (the pinned
    chain's exactly −π²/(12 N²) to leading order)."""
    sizes = [8, 16, 32]
    pinned = np.array([buckling_modes(compiled(pinned_column(N)), 1).eigenvalues[0] for N in sizes])
    fixed = np.array([buckling_modes(compiled(cantilever(N, load=(-1.0, 0.0))), 1).eigenvalues[0] for N in sizes])
    for values, limit in ((pinned, math.pi**2), (fixed, math.pi**2 / 4)):
        errors = values / limit - 1.0
        orders = np.log2(errors[:-1] / errors[1:])
        assert np.all(np.abs(orders - 2.0) < 0.1), (limit, errors, orders)
    np.testing.assert_allclose(pinned / math.pi**2 - 1, [-(math.pi**2) / (12 * N**2) for N in sizes], rtol=0.05)


def test_cantilever_column_buckling_load_is_the_chain_s():
    """The cantilever chain (2 EI / l at the clamp joint): its critical load from its own
    matrices, lateral K = Bᵀ diag(k) B against the load's geometric matrix P Dᵀ D / l."""
    N = 10
    lateral, _, _ = chain_matrices(N, 1.0, 1000.0, 1.0, 1.0)
    l = 1.0 / N
    D = np.eye(N) - np.eye(N, k=-1)
    geometric = D.T @ D / l
    import scipy.linalg

    expected = scipy.linalg.eigh(lateral, geometric, eigvals_only=True)[:2]
    analysis = buckling_modes(compiled(cantilever(N, load=(-1.0, 0.0))), 2)
    np.testing.assert_allclose(analysis.eigenvalues, expected, rtol=1e-9)


# --- the command line ------------------------------------------------------------------------


def fydik(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "fydik_cli", *args], cwd=cwd, capture_output=True, text=True, timeout=600
    )


def test_modes_command_prints_the_table_and_writes_the_file(tmp_path):
    path = tmp_path / "cantilever.yaml"
    path.write_text(yaml.safe_dump(cantilever(8), sort_keys=False))
    result = fydik("modes", str(path), "-k", "4", "-o", "out.nc", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0].split()[:3] == ["mode", "omega", "(rad/s)"]
    expected = natural_modes(compiled(cantilever(8)), 4)
    printed = [float(line.split()[1]) for line in lines[1:5]]
    np.testing.assert_allclose(printed, expected.angular_frequency, rtol=1e-5)
    assert "wrote out.nc" in result.stderr
    with xr.open_dataset(tmp_path / "out.nc") as ds:
        assert ds.sizes == {"mode": 4, "point": 10, "spring": 9, "two": 2}  # spring_points: to draw the shapes
        np.testing.assert_allclose(ds.angular_frequency, expected.angular_frequency, rtol=1e-12)
        np.testing.assert_allclose(ds.frequency, expected.angular_frequency / (2 * np.pi), rtol=1e-12)
        assert ds.angular_frequency.units == "rad s-1" and ds.frequency.units == "Hz"
        assert ds.effective_mass_y.units == "kg"
        assert list(ds.point_id.values) == ["clamp"] + [f"p{j}" for j in range(9)]
        np.testing.assert_allclose(ds.node_x, np.arange(-1, 9) / 8)
        np.testing.assert_allclose(ds.mode_y, expected.shapes[:, 10:])
        assert ds.attrs["analysis"] == "modes"


def test_buckling_command(tmp_path):
    path = tmp_path / "column.yaml"
    path.write_text(yaml.safe_dump(pinned_column(10), sort_keys=False))
    result = fydik("modes", str(path), "--buckling", "-k", "2", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert float(result.stdout.splitlines()[1].split()[1]) == pytest.approx(9.7886967, rel=1e-7)
    with xr.open_dataset(tmp_path / "column_buckling.nc") as ds:
        np.testing.assert_allclose(ds.load_factor[0], 4 * 100 * math.sin(math.pi / 20) ** 2, rtol=1e-9)
        assert ds.attrs["analysis"] == "buckling" and ds.attrs["analysis_time"] == 2.0


def test_rigid_body_modes_are_reported_not_refused(tmp_path):
    path = tmp_path / "free.yaml"
    path.write_text(yaml.safe_dump(chain(4, walls=False), sort_keys=False))
    result = fydik("modes", str(path), "-k", "2", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "rigid" in result.stdout.splitlines()[1]
    assert "1 rigid-body" in result.stdout


@pytest.mark.parametrize(
    "change, args, message",
    [
        ("all fixed", ["-k", "1"], "no free degree of freedom"),
        (None, ["-k", "5"], "more modes than the 4 free degrees of freedom"),
        (None, ["-k", "0"], "at least 1"),
        (None, ["--time", "1"], "--time applies to --buckling or --from"),
        (None, ["--buckling", "-k", "1"], "nothing loads the structure"),
    ],
)
def test_bad_requests_exit_2_and_write_nothing(tmp_path, change, args, message):
    data = chain(4, walls=True)
    if change == "all fixed":
        for point in data["points"]:
            point["fixed"] = ["x", "y"]
    path = tmp_path / "chain.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    result = fydik("modes", str(path), *args, "-o", "out.nc", cwd=tmp_path)
    assert result.returncode == 2, (result.stdout, result.stderr)
    assert message in result.stderr and "Traceback" not in result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["chain.yaml"]


def test_a_mechanism_cannot_buckle(tmp_path):
    data = pinned_column(4)
    data["points"][0]["fixed"] = ["x"]  # p0 may slide sideways: the column turns about its roller
    path = tmp_path / "loose.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    result = fydik("modes", str(path), "--buckling", "-k", "1", cwd=tmp_path)
    assert result.returncode == 2, (result.stdout, result.stderr)
    assert "mechanism" in result.stderr


def test_an_invalid_scenario_is_reported_with_its_place(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump({**chain(3, True), "points": [{"id": "a", "x": 0, "y": 0, "mass": -1}]}))
    result = fydik("modes", str(path), cwd=tmp_path)
    assert result.returncode == 2 and "points[0].mass" in result.stderr, result.stderr


def test_a_prescribed_shortening_buckles_the_column_as_its_force_does():
    """The roller driven to x = L − δ instead of loaded: the linear pre-buckling state has the
    axial force EA δ / L in every link (the column is statically determinate), so the load
    factor of the shortening is P_cr L / (EA δ)."""
    N, EA, delta = 10, 1.0e4, 1.0e-4
    data = pinned_column(N, EA=EA)
    data.pop("loads")
    data["points"][-1]["prescribed"] = {"x": {"type": "ramp", "duration": 1.0, "amplitude": -delta}}
    analysis = buckling_modes(compiled(data), 1)
    critical = 4 * N**2 * math.sin(math.pi / (2 * N)) ** 2
    np.testing.assert_allclose(analysis.eigenvalues, critical / (EA * delta), rtol=1e-9)


def test_the_linearisation_state_imposes_prescriptions_as_the_engine_does():
    from fydik_cli.engine.rhs import evaluate
    from fydik_cli.modes import linearisation_state

    data = pinned_column(4)
    data["points"][-1]["prescribed"] = {"x": {"type": "harmonic", "frequency": 2.0, "amplitude": 0.01, "offset": 0.02}}
    data["points"][2]["prescribed"] = {"vy": {"type": "constant", "value": 0.5}}
    c = compiled(data)
    for t in (0.0, 0.3):
        state, committed = linearisation_state(c, t)
        engine = c.initial_state.copy()
        n = c.n_points
        angles = np.zeros_like(committed)
        evaluate(c.scene, t, engine, np.zeros_like(engine), committed, angles, np.zeros(n), np.zeros(n))
        np.testing.assert_array_equal(state[: 2 * n], engine[: 2 * n])
        assert state[n - 1] != c.initial_state[n - 1]  # the prescription moved it


def test_the_example_gives_the_numbers_its_comments_quote():
    """scenarios/cantilever_modes.yaml: the frequencies and load factors its comments quote."""
    from fydik_cli.scenario import load_file

    path = Path(__file__).resolve().parents[1] / "scenarios" / "cantilever_modes.yaml"
    example = compile_scene(load_file(path))
    omega = natural_modes(example, 4).angular_frequency
    np.testing.assert_allclose(omega, [3.5086, 21.8009, 49.6602, 60.3339], atol=5e-5)
    np.testing.assert_allclose(
        omega[[0, 1, 3]] / np.array(EULER_BERNOULLI) ** 2 - 1,
        [-2.1e-3, -1.06e-2, -2.2e-2],
        atol=5e-4,
    )
    np.testing.assert_allclose(buckling_modes(example, 2).eigenvalues, [1.9989721, 17.916879], rtol=1e-7)


def test_a_taut_string_of_beads_has_the_tension_s_lateral_frequencies():
    """Pre-stress through the state: n beads at spacing a between walls, the springs' rest
    length a0 < a, so every spring carries T = k (a − a0) in the straight initial state.
    Sideways (only the geometric stiffness T / a acts) ω_p² = 4 (T / (m a)) sin²(p π / 2(n + 1)),
    along the chain ω_p² = 4 (k / m) sin²(p π / 2(n + 1)): together, exactly."""
    n, k, m, a, a0 = 9, 3.0, 0.2, 0.1, 0.08
    data = chain(n, walls=True, k=k, m=m, a=a)
    for point in data["points"][1:-1]:
        point.pop("fixed")
    for spring in data["springs"]:
        spring["rest_length"] = a0
    analysis = natural_modes(compiled(data), 2 * n)
    s2 = np.sin(np.arange(1, n + 1) * np.pi / (2 * (n + 1))) ** 2
    tension = k * (a - a0)
    expected = np.sort(np.concatenate([4 * tension / (m * a) * s2, 4 * k / m * s2]))
    np.testing.assert_allclose(analysis.eigenvalues, expected, rtol=0, atol=64 * EPS * 4 * k / m)


def test_modes_about_a_frame_of_a_result_are_those_of_that_state(tmp_path):
    """--from: the modes about the deflected cantilever's last frame equal the modes of a
    scenario declared at that frame's positions with the same rest lengths and rest angles
    (so the same forces): the state, the rotations and the pre-stress all come from the file."""
    import fydik_cli as api
    from fydik_cli.modes import state_from_result

    N = 6
    data = cantilever(N, load=(0.0, -2.0))
    data["damping"] = {"c": 8.0}
    data["loads"][0]["time"] = {"type": "ramp", "duration": 0.5}
    data["solver"] = {"method": "rk4", "step": 2e-3, "end_time": 1.0}
    data["output"] = {"path": "deflected.nc", "every": 50}
    loaded = load_text(yaml.safe_dump(data, sort_keys=False))
    result = api.run(loaded, tmp_path / "deflected.nc")
    c = compile_scene(loaded)
    about = state_from_result(c, result.path, 1.0)
    assert about[2] == pytest.approx(1.0)
    analysis = natural_modes(c, 6, about=about)

    n = c.n_points
    state = about[0]
    assert abs(state[2 * n - 1]) > 0.1  # the tip has deflected: a state quite unlike the initial one
    declared = cantilever(N, load=(0.0, -2.0))
    for q, point in enumerate(declared["points"]):
        point["x"], point["y"] = float(state[q]), float(state[n + q])
    for s, spring in enumerate(declared["springs"]):
        spring["rest_length"] = float(c.scene.spring_rest[s])
    for r, joint in enumerate(declared["rotational_springs"]):
        joint["rest_angle"] = float(c.scene.rot_rest[r])
        joint["correct_angle"] = True
    direct = natural_modes(compiled(declared), 6)
    np.testing.assert_allclose(analysis.eigenvalues, direct.eigenvalues, rtol=1e-9)
    unloaded = natural_modes(c, 6)
    assert abs(analysis.eigenvalues[0] / unloaded.eigenvalues[0] - 1) > 1e-3  # the state matters

    done = fydik("modes", str(tmp_path / "s.yaml"), "--from", str(result.path), "--time", "1", cwd=tmp_path)
    assert done.returncode == 2 and "s.yaml" in done.stderr  # (no such scenario)
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(data, sort_keys=False))
    done = fydik("modes", "s.yaml", "--from", "deflected.nc", "--time", "1", "-k", "2", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "frame at t = 1 s of deflected.nc" in done.stdout
    assert float(done.stdout.splitlines()[1].split()[1]) == pytest.approx(np.sqrt(analysis.eigenvalues[0]), rel=1e-5)
    for args, message in (
        (["--from", "deflected.nc"], "--from goes with --time"),
        (["--from", "deflected.nc", "--time", "1", "--buckling"], "--from goes with --time"),
        (["--from", "deflected.nc", "--time", "7"], "outside its frames"),
        (["--from", "s.yaml", "--time", "1"], "cannot read it"),
    ):
        done = fydik("modes", "s.yaml", *args, cwd=tmp_path)
        assert done.returncode == 2 and message in done.stderr, (args, done.stderr)


def portal(N: int, h: float = 1.0, b: float = 1.5, EI: float = 1.0, EA: float = 1.0e7) -> dict:
    """A portal frame (the frame generator: clamped feet A, D, rigid corners B, C, N segments
    per member) under equal vertical loads 1 N at its corners."""
    members = [{"name": "left", "from": "A", "to": "B"}, {"name": "beam", "from": "B", "to": "C"}]
    members.append({"name": "right", "from": "D", "to": "C"})
    return {
        "name": "portal",
        "generators": [
            {
                "type": "frame",
                "name": "frame",
                "nodes": {"A": [0, 0], "B": [0, h], "C": [b, h], "D": [b, 0]},
                "members": members,
                "segments": N,
                "EA": EA,
                "EI": EI,
                "mass_per_length": 1.0,
                "joints": "rigid",
                "supports": {"A": "clamped", "D": "clamped"},
            }
        ],
        "loads": [{"points": ["frame.B", "frame.C"], "force": [0.0, -1.0]}],
        "solver": {"method": "rk4", "step": 1e-4, "end_time": 1.0},
    }


def test_portal_frame_sway_buckling_converges_to_slope_deflection():
    """Sway buckling of the clamped portal: each column (w = A (1 − cos k x) from its clamped
    foot, no shear at its top in sway) is held at its top by the beam bent in double curvature,
    6 EI_b / b, so kh solves tan(kh) = −kh (EI_c / h) / (6 EI_b / b): kh = 2.5704 for b = 1.5 h,
    P_cr = 6.6071 EI / h² per column. Members nearly inextensible (EA h² / EI = 1e7), so the
    chain converges to it at second order in N from below."""
    from scipy.optimize import brentq

    ratio = 1.0 / (6 * (1.0 / 1.5))
    kh = brentq(lambda x: math.tan(x) + ratio * x, math.pi / 2 + 1e-9, math.pi - 1e-9)
    assert kh == pytest.approx(2.5704, abs=1e-4)
    sizes = [8, 16, 32]
    analyses = [buckling_modes(compiled(portal(N)), 1) for N in sizes]
    errors = np.array([a.eigenvalues[0] / kh**2 - 1 for a in analyses])
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all(errors < 0) and np.all(np.abs(orders - 2.0) < 0.1), (errors, orders)
    last = analyses[-1]
    corners = [last.point_ids.index("frame.B"), last.point_ids.index("frame.C")]
    sway = last.shapes[0, corners]  # x of B and C: the corners move together, sideways
    assert sway[0] == pytest.approx(sway[1], rel=1e-3) and abs(sway[0]) > 0.5


@pytest.mark.parametrize("solver", ["dense", "sparse"])
def test_a_column_pre_stressed_past_buckling_is_refused(solver):
    """Links whose rest length is longer than their length by twice the Euler shortening
    P_cr l / EA carry 2 P_cr in the initial state: its stiffness has a negative eigenvalue
    (the first buckling mode), and linear buckling about it has no meaning."""
    from fydik_cli.errors import AnalysisError

    N, EA = 10, 1.0e4
    critical = 4 * N**2 * math.sin(math.pi / (2 * N)) ** 2
    data = pinned_column(N, EA=EA)
    for spring in data["springs"]:
        spring["rest_length"] = (1.0 / N) * (1 + 2 * critical / EA)
    with pytest.raises(AnalysisError, match="1 negative eigenvalue"):
        buckling_modes(compiled(data), 1, solver=solver)
    prestressed = natural_modes(compiled(data), 2)
    assert prestressed.eigenvalues[0] < 0 and prestressed.angular_frequency[0] < 0
    assert "1 unstable mode(s)" in prestressed.notes[0]  # unstable: ω² < 0, said


def test_a_law_without_a_tangent_or_a_non_finite_state_is_an_error_not_a_crash():
    from fydik_cli.errors import AnalysisError
    from fydik_cli.modes import linearisation_state

    c = compiled(cantilever(4))
    state, committed = linearisation_state(c)
    broken = state.copy()
    broken[3] = np.nan
    with pytest.raises(AnalysisError, match="point p2 has a non-finite position"):
        natural_modes(c, 2, about=(broken, committed, 0.0, []))
    c.scene.spring_law[2] = 9  # a code without a branch (as a new law without its law_tangent)
    with pytest.raises(AnalysisError, match="spring s2: its law has no finite force or tangent"):
        natural_modes(c, 2)


@pytest.mark.parametrize("buckling", [False, True], ids=["modes", "buckling"])
def test_the_files_are_cf_compliant(tmp_path, buckling):
    import json
    import shutil

    beside = Path(sys.executable).with_name("compliance-checker")  # the venv's, even if not activated
    checker = str(beside) if beside.exists() else shutil.which("compliance-checker")
    if checker is None:
        pytest.fail("compliance-checker is not installed (pip install -e '.[test]')")
    path = tmp_path / "column.yaml"
    path.write_text(yaml.safe_dump(pinned_column(6), sort_keys=False))
    done = fydik("modes", str(path), "-k", "2", "-o", "out.nc", *(["--buckling"] if buckling else []), cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    done = subprocess.run(
        [checker, "--test=cf:1.11", "--format=json", "--output=-", str(tmp_path / "out.nc")],
        capture_output=True,
        text=True,
    )
    report = json.loads(done.stdout)["cf:1.11"]
    findings = [
        message
        for level in ("high", "medium", "low")
        for check in report[f"{level}_priorities"]
        if check["value"][0] < check["value"][1]
        for message in check["msgs"]
    ]
    assert findings == []


def test_fydik_plot_draws_the_mode_shapes_of_a_modes_file(tmp_path):
    """`fydik plot modes.nc`: a PNG of the lowest shapes (one panel each, titled by frequency
    or load factor); the options of a time history are refused, naming them."""
    import matplotlib.image

    scenario = Path(__file__).resolve().parents[1] / "scenarios" / "cantilever_modes.yaml"
    for extra, name in (([], "modes"), (["--buckling"], "buckling")):
        target = tmp_path / f"{name}.nc"
        done = subprocess.run(
            [sys.executable, "-m", "fydik_cli", "modes", str(scenario), "-o", str(target), "-q", *extra],
            capture_output=True,
            text=True,
            timeout=600,
        )
        assert done.returncode == 0, done.stderr
        picture = tmp_path / f"{name}.png"
        done = subprocess.run(
            [sys.executable, "-m", "fydik_cli", "plot", str(target), "-o", str(picture)],
            capture_output=True,
            text=True,
            timeout=600,
        )
        assert done.returncode == 0 and f"wrote {picture}" in done.stderr, done.stderr
        image = matplotlib.image.imread(picture)
        assert image.shape[0] > 500 and image.shape[1] > 1000  # 2 x 3 panels
        assert (image[..., :3].std(axis=(0, 1)) > 0.01).all()  # something drawn, not a blank page
    refused = subprocess.run(
        [sys.executable, "-m", "fydik_cli", "plot", str(tmp_path / "modes.nc"), "--time", "1", "--energy"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert refused.returncode == 2 and "--time, --energy do not apply" in refused.stderr, refused.stderr
    assert "Traceback" not in refused.stderr
