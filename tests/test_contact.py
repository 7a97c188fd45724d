"""Contact (engine/contact.py, docs/contact.md) against exact references.

The references are closed forms of the contact's own equations of motion: two equal discs
meeting head on are one oscillator of the overlap δ with the reduced mass m* = m/2,

    m* δ'' + c δ' + F(δ) = 0,  δ(0) = 0, δ'(0) = v0 (the approach speed),

for as long as δ > 0. Linear F = k δ, c = 0: a half period, T = π sqrt(m*/k), the speeds
exchanged. With c = 2ζ sqrt(m* k): T = π / (ω sqrt(1 − ζ²)) and the exit speed is
exp(−ζπ / sqrt(1 − ζ²)) v0 = e v0 for ζ of `restitution_damping_ratio(e)`. Hertz F = k δ^1.5:
energy gives δ_max = (5 m* v0² / (4 k))^(2/5) and T = 2 (δ_max / v0) ∫₀¹ du / sqrt(1 − u^2.5)
= (4/5) B(2/5, 1/2) δ_max / v0 = 2.9432 δ_max / v0.

Tolerances: the contact force has a kink at δ = 0 (its slope jumps from 0 to k), which a
step straddles at touch and at release; there an explicit method of order p makes a local
error O(h²) instead of O(h^(p+1)) (a jump in the second derivative of the motion), so the
speeds and durations are first/second order in h whatever the method. The tests use
h ≈ T/2000 and bounds a few times the error that order predicts; momentum is conserved to
round-off by construction (every pair force is added to one point and subtracted from the other).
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
from fydik_cli.scenario.contact import restitution_damping_ratio

ROOT = Path(__file__).resolve().parent.parent


def collision(law: str, method: str = "rk4", step: float = 1e-5, extra: str = "", end: float = 0.06) -> str:
    return f"""
name: collision
points:
  - {{id: a, x: -0.1005, y: 0.0, mass: 1.0, velocity: [0.5, 0.0]}}
  - {{id: b, x: 0.1005, y: 0.0, mass: 1.0, velocity: [-0.5, 0.0]}}
contact:
  law: {law}
  radius: 0.1
  {extra}
solver: {{method: {method}, step: {step}, end_time: {end}}}
output: {{every: 1}}
"""


def run(text: str):
    return fydik.simulate(fydik.load_text(text))


def contact_interval(ds) -> tuple[float, float]:
    """First and last time of overlap, each interpolated linearly in the gap between frames."""
    t = ds.time.values
    gap = (ds.x.values[:, 1] - ds.x.values[:, 0]) - 0.2
    inside = np.flatnonzero(gap < 0)
    a, b = inside[0], inside[-1]

    def cross(k):  # between frames k and k + 1
        return t[k] + (t[k + 1] - t[k]) * gap[k] / (gap[k] - gap[k + 1])

    return cross(a - 1), cross(b)


def test_linear_head_on_collision_duration_exchange_and_momentum():
    ds = run(collision("{type: linear, k: 1.0e4}"))
    m_star, k, v0 = 0.5, 1.0e4, 1.0
    start, end = contact_interval(ds)
    assert end - start == pytest.approx(math.pi * math.sqrt(m_star / k), rel=2e-4)
    vx = ds.vx.values
    assert vx[-1, 0] == pytest.approx(-0.5, abs=2e-4) and vx[-1, 1] == pytest.approx(0.5, abs=2e-4)
    momentum = vx[:, 0] + vx[:, 1]
    assert np.max(np.abs(momentum)) < 1e-14  # to round-off
    assert ds.contact_count.values.max() == 1 and ds.contact_count.values[-1] == 0
    energy = ds.kinetic_energy.values + ds.elastic_energy.values
    assert np.max(np.abs(energy - energy[0])) < 1e-6 * energy[0]  # rk4 between the kinks; O(h^2) across them
    assert v0 * math.sqrt(m_star / k) == pytest.approx(-np.min(ds.x.values[:, 1] - ds.x.values[:, 0] - 0.2), rel=1e-3)


@pytest.mark.parametrize("e", [0.5, 0.9])
def test_restitution_gives_the_exit_speed_ratio(e):
    ds = run(collision("{type: linear, k: 1.0e4}", extra=f"restitution: {e}"))
    vx = ds.vx.values
    assert (vx[-1, 1] - vx[-1, 0]) / (vx[0, 0] - vx[0, 1]) == pytest.approx(e, rel=5e-4)
    zeta = restitution_damping_ratio(e)
    start, end = contact_interval(ds)
    assert end - start == pytest.approx(math.pi * math.sqrt(0.5 / 1e4) / math.sqrt(1 - zeta**2), rel=5e-4)
    # the balance closes: what the damping took is what the motion lost
    total = ds.kinetic_energy.values + ds.elastic_energy.values + ds.damping_dissipation.values
    assert np.max(np.abs(total - total[0])) < 1e-5 * total[0]
    assert ds.damping_dissipation.values[-1] == pytest.approx(0.25 * (1 - e * e), rel=1e-3)


def test_hertz_impact_time():
    k = 1.0e5
    ds = run(collision(f"{{type: hertz, k: {k}}}"))
    m_star, v0 = 0.5, 1.0
    delta_max = (5 * m_star * v0**2 / (4 * k)) ** 0.4
    beta = math.gamma(0.4) * math.gamma(0.5) / math.gamma(0.9)  # B(2/5, 1/2)
    assert 0.8 * beta == pytest.approx(2.9432, abs=1e-4)
    start, end = contact_interval(ds)
    assert end - start == pytest.approx(0.8 * beta * delta_max / v0, rel=5e-4)
    vx = ds.vx.values
    assert vx[-1, 1] == pytest.approx(0.5, abs=2e-4)


@pytest.mark.parametrize("method", ["verlet", "dopri5", "heun"])
def test_every_method_sees_the_contact(method):
    ds = run(collision("{type: linear, k: 1.0e4}", method=method))
    vx = ds.vx.values
    assert vx[-1, 1] == pytest.approx(0.5, abs=2e-3)
    assert np.max(np.abs(vx[:, 0] + vx[:, 1])) < 1e-13


def incline(mu: float, theta: float, end: float = 0.5) -> tuple[str, dict]:
    """A disc resting on a wall inclined at theta, at its static overlap, friction mu."""
    g, m, r, k, viscosity = 9.81, 1.0, 0.05, 1.0e6, 1.0e4
    nx, ny = -math.sin(theta), math.cos(theta)
    overlap = m * g * math.cos(theta) / k
    x, y = nx * (r - overlap), ny * (r - overlap)
    text = f"""
name: incline
points:
  - {{id: disc, x: {x!r}, y: {y!r}, mass: {m}}}
gravity: [0.0, {-g}]
contact:
  law: {{type: linear, k: {k}}}
  radius: {r}
  damping: 200.0
walls:
  - {{point: [0.0, 0.0], normal: [{nx!r}, {ny!r}], friction: {{mu: {mu}, viscosity: {viscosity}}}}}
solver: {{method: rk4, step: 1.0e-5, end_time: {end}}}
output: {{every: 100}}
"""
    return text, {"g": g, "m": m, "viscosity": viscosity, "down": (math.cos(theta), math.sin(theta))}


def down_slope_speed(ds, setting) -> np.ndarray:
    cx, cy = setting["down"]
    return -(ds.vx.values[:, 0] * cx + ds.vy.values[:, 0] * cy)


def test_disc_on_an_incline_below_the_friction_angle_creeps_only():
    theta, mu = math.radians(20), 0.5  # tan 20° = 0.364 < mu
    text, setting = incline(mu, theta)
    ds = run(text)
    speed = down_slope_speed(ds, setting)
    creep = setting["m"] * setting["g"] * math.sin(theta) / setting["viscosity"]  # F_t / c_t
    assert speed[-1] == pytest.approx(creep, rel=1e-3)
    assert ds.contact_count.values.min() == 1


def test_disc_on_an_incline_above_the_friction_angle_slides():
    theta, mu = math.radians(30), 0.2  # tan 30° = 0.577 > mu
    text, setting = incline(mu, theta)
    ds = run(text)
    t, speed = ds.time.values, down_slope_speed(ds, setting)
    late = t > 0.1  # past the regularisation's onset (μ N / c_t of speed)
    accel = np.polyfit(t[late], speed[late], 1)[0]
    assert accel == pytest.approx(setting["g"] * (math.sin(theta) - mu * math.cos(theta)), rel=1e-6)
    # friction power goes into the dissipated integral: the balance closes
    total = ds.kinetic_energy.values + ds.elastic_energy.values + ds.damping_dissipation.values - ds.load_work.values
    assert np.max(np.abs(total - total[0])) < 1e-6 * ds.load_work.values[-1]


def test_points_joined_by_a_spring_do_not_touch_until_it_breaks():
    text = """
name: bonded
points:
  - {id: a, x: 0.0, y: 0.0, mass: 1.0, velocity: [1.0, 0.0]}
  - {id: b, x: 0.25, y: 0.0, mass: 1.0, velocity: [-1.0, 0.0]}
springs:
  - {points: [a, b], function: {type: linear, k: 10.0}}
contact:
  law: {type: linear, k: 1.0e5}
  radius: 0.1
solver: {method: rk4, step: 1.0e-4, end_time: 0.06}
"""
    ds = run(text)  # the weak spring lets the discs pass into each other: no contact
    assert ds.contact_count.values.max() == 0
    assert np.min(ds.x.values[:, 1] - ds.x.values[:, 0]) < 0.15
    broken = text.replace("{type: linear, k: 10.0}", "{type: brittle, k: 10.0, compression_limit: 0.01}")
    ds = run(broken)  # the spring breaks 3 cm before the discs touch: they bounce apart
    assert ds.contact_count.values.max() == 1
    assert np.min(ds.x.values[:, 1] - ds.x.values[:, 0]) > 0.19
    assert ds.vx.values[-1, 1] > 0.9


def test_a_collision_through_the_command_line(tmp_path):
    out = tmp_path / "c.nc"
    done = subprocess.run(
        [sys.executable, "-m", "fydik_cli", "run", str(ROOT / "scenarios" / "contact_collision.yaml"), "-o", str(out)],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    with xr.open_dataset(out, decode_times=False) as ds:
        vx = ds.vx.values
        assert vx[-1, 0] == pytest.approx(-1.0, abs=1e-4) and vx[-1, 1] == pytest.approx(1.0, abs=1e-4)
        on = ds.time.values[ds.contact_count.values > 0]
        assert on[-1] - on[0] == pytest.approx(math.pi * math.sqrt(0.5 / 1.0e4), abs=2e-3)  # frames 1 ms apart


BAD = [
    ("contact: {law: {type: linear, k: 1.0}, radius: -0.1}", "contact.radius", "must be > 0"),
    ("contact: {law: {type: linear, k: 1.0}, radius: 0.1, restitution: 1.5}", "contact", "(0, 1]"),
    ("contact: {law: {type: linear, k: 1.0}}", "contact", "no point has a contact radius"),
    ("contact: {law: {type: hertz, k: 1.0}, radius: 0.1, restitution: 0.5}", "contact", "linear law only"),
    ("walls: [{point: [0, 0], normal: [0, 1]}]", "<scenario>", "walls push with the contact law"),
    (
        "contact: {law: {type: linear, k: 1.0}, radius: 0.1}\nwalls: [{point: [0, 0], normal: [0, 0]}]",
        "walls[0]",
        "must not be [0, 0]",
    ),
]


@pytest.mark.parametrize("extra, where, words", BAD)
def test_bad_contact_input_is_named_with_its_place(tmp_path, extra, where, words):
    path = tmp_path / "bad.yaml"
    path.write_text(
        "name: bad\npoints:\n  - {id: a, x: 0, y: 0, mass: 1}\nsolver: {step: 0.1, end_time: 1}\n" + extra + "\n"
    )
    done = subprocess.run([sys.executable, "-m", "fydik_cli", "validate", str(path)], capture_output=True, text=True)
    assert done.returncode == 2, done.stdout + done.stderr
    assert where in done.stderr and words in done.stderr and "line" in done.stderr, done.stderr
    assert "Traceback" not in done.stderr


@pytest.mark.parametrize(
    "law, slope", [("{type: linear, k: 1.0e4}", 1.0e4), ("{type: hertz, k: 1.0e6}", 1.5e6 * math.sqrt(0.01))]
)
def test_the_stable_step_estimate_counts_the_contact(law, slope):
    from fydik_cli.compile import compile_scene
    from fydik_cli.stability import estimate

    compiled = compile_scene(fydik.load_text(collision(law)))  # radius 0.1: expected overlap 0.01
    predicted = estimate(compiled)
    assert predicted.omega_max == pytest.approx(math.sqrt(slope / 0.5), rel=1e-12)  # exact for one pair
    assert predicted.step == pytest.approx(2 * math.sqrt(2) / predicted.omega_max, rel=1e-3)  # rk4


def test_a_contact_blow_up_names_the_contact_stiffness(tmp_path):
    path = tmp_path / "stiff.yaml"
    path.write_text(collision("{type: linear, k: 1.0e8}", step=1.0e-3, end=0.2))
    done = subprocess.run(
        [sys.executable, "-m", "fydik_cli", "run", str(path), "-o", str(tmp_path / "o.nc")],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 1
    assert "blew up" in done.stderr and "that of the contact law at its expected overlap" in done.stderr, done.stderr


def gas(skin=None) -> dict:
    """A gas of 120 discs of several radii in a box of four walls."""
    rng = np.random.default_rng(7)
    n = 120
    side = np.arange(n)
    xy = np.stack([(side % 12) * 0.08 + 0.05, (side // 12) * 0.08 + 0.05], axis=1) + rng.uniform(-0.005, 0.005, (n, 2))
    radius = rng.uniform(0.02, 0.038, n)
    velocity = rng.uniform(-1.0, 1.0, (n, 2))
    points = [
        {
            "id": f"p{i}",
            "x": float(xy[i, 0]),
            "y": float(xy[i, 1]),
            "mass": 0.01,
            "radius": float(radius[i]),
            "velocity": [float(velocity[i, 0]), float(velocity[i, 1])],
        }
        for i in range(n)
    ]
    walls = [
        {"point": [0.0, 0.0], "normal": [1.0, 0.0]},
        {"point": [0.0, 0.0], "normal": [0.0, 1.0]},
        {"point": [0.96, 0.0], "normal": [-1.0, 0.0]},
        {"point": [0.0, 0.8], "normal": [0.0, -1.0]},
    ]
    data = {
        "name": "gas",
        "points": points,
        "contact": {"law": {"type": "linear", "k": 2.0e3}},
        "walls": walls,
        "solver": {"method": "rk4", "step": 2.0e-4, "end_time": 0.4},
        "output": {"every": 100},
    }
    if skin is not None:
        data["contact"]["skin"] = skin
    return data


def test_the_neighbour_list_finds_every_overlap_of_a_brute_force_search(tmp_path):
    """At the end of the gas's run, the overlapping pairs the list holds are exactly those
    of an all-pairs search, the count is theirs plus the wall contacts, and the list was
    rebuilt far less often than every step."""
    from fydik_cli.engine.contact import N_BUILDS, N_PAIRS

    data = gas()
    radius = np.array([p["radius"] for p in data["points"]])
    walls, n = data["walls"], len(data["points"])
    result = fydik.run(fydik.load_data(data), tmp_path / "gas.nc")
    sc = result.compiled.scene
    with xr.open_dataset(result.path, decode_times=False) as ds:
        x, y, count = ds.x.values[-1], ds.y.values[-1], int(ds.contact_count.values[-1])
        assert ds.contact_count.values.max() > 5  # the gas collides
    d = np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :])
    overlap = radius[:, None] + radius[None, :] - d
    brute = {(i, j) for i in range(n) for j in range(i + 1, n) if overlap[i, j] > 0}
    listed = {(int(i), int(j)) for i, j in sc.contact_pairs[: sc.contact_counts[N_PAIRS]]}
    assert brute and brute == {p for p in listed if overlap[p] > 0}
    walls_touching = sum(
        int(r - ((px - w["point"][0]) * w["normal"][0] + (py - w["point"][1]) * w["normal"][1]) > 0)
        for px, py, r in zip(x, y, radius)
        for w in walls
    )
    assert count == len(brute) + walls_touching
    assert 1 < sc.contact_counts[N_BUILDS] < 2000 / 5  # rebuilt, but not at every step


def test_a_generator_gives_its_points_a_contact_radius():
    from fydik_cli.compile import compile_scene

    text = """
name: chain
generators:
  - {type: beam, name: b, start: [0, 0], end: [1, 0], segments: 4, EA: 1.0e3, EI: 1.0, mass_per_length: 1.0,
     contact_radius: 0.05, supports: {start: clamped}}
points:
  - {id: free, x: 0.5, y: 1.0, mass: 1.0}
contact: {law: {type: linear, k: 1.0e3}}
solver: {step: 1.0e-3, end_time: 0.01}
"""
    compiled = compile_scene(fydik.load_text(text))
    radius = dict(zip(compiled.point_ids, compiled.scene.contact_radius))
    assert radius["free"] == 0.0  # no radius of its own and no contact.radius
    assert [radius[f"b.{k}"] for k in range(5)] == [0.05] * 5
    assert all(v == 0.0 for pid, v in radius.items() if pid not in {f"b.{k}" for k in range(5)} | {"free"})


def test_radii_without_contact_are_refused(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(
        "name: bad\npoints:\n  - {id: a, x: 0, y: 0, mass: 1, radius: 0.1}\nsolver: {step: 0.1, end_time: 1}\n"
    )
    done = subprocess.run([sys.executable, "-m", "fydik_cli", "validate", str(path)], capture_output=True, text=True)
    assert done.returncode == 2 and "point 'a' has a contact radius" in done.stderr, done.stderr


def test_the_forces_do_not_depend_on_when_the_list_was_built():
    """Two skins rebuild the list at different steps (and hold different pairs): the runs
    are the same bit for bit (the list is sorted, so the overlapping pairs are summed in
    one order)."""
    a = fydik.simulate(fydik.load_data(gas(skin=0.004)))
    b = fydik.simulate(fydik.load_data(gas(skin=0.03)))
    assert np.array_equal(a.x.values, b.x.values) and np.array_equal(a.vy.values, b.vy.values)


def pressed_pair(tangential: float, end: float) -> str:
    """Two discs pressed together along x by opposite loads F, pulled apart along y by ±T
    (large discs, so that the line of centres turns little as they slide: by s / 2r)."""
    r, k, force = 5.0, 1.0e6, 10.0
    overlap = force / k
    return f"""
name: pressed
points:
  - {{id: a, x: {-(r - overlap / 2)!r}, y: 0.0, mass: 1.0}}
  - {{id: b, x: {r - overlap / 2!r}, y: 0.0, mass: 1.0}}
loads:
  - {{point: a, force: [{force}, {-tangential}]}}
  - {{point: b, force: [{-force}, {tangential}]}}
contact:
  law: {{type: linear, k: {k}}}
  radius: {r}
  damping: 300.0
  friction: {{mu: 0.5, viscosity: 1.0e4}}
solver: {{method: rk4, step: 1.0e-5, end_time: {end}}}
output: {{every: 100}}
"""


def test_friction_between_discs_holds_below_the_limit_and_slides_above():
    ds = run(pressed_pair(1.0, 0.2))  # T = 1 N < mu F = 5 N: creep at the tangential load / c_t
    dx, dy = (ds.x.values[-1, 1] - ds.x.values[-1, 0]), (ds.y.values[-1, 1] - ds.y.values[-1, 0])
    nx, ny = dx / math.hypot(dx, dy), dy / math.hypot(dx, dy)
    load_along_t = 10.0 * ny + 1.0 * nx  # b's load (-F, T) on t = (-n_y, n_x): the creep turns n a little
    slip = (ds.vx.values[-1, 1] - ds.vx.values[-1, 0]) * -ny + (ds.vy.values[-1, 1] - ds.vy.values[-1, 0]) * nx
    assert slip == pytest.approx(load_along_t / 1.0e4, rel=1e-6)
    assert slip == pytest.approx(1.0e-4, rel=5e-3)
    ds = run(pressed_pair(6.0, 0.05))  # T = 6 N > 5 N: each disc accelerates at (T - mu F) / m
    t, vy = ds.time.values, ds.vy.values[:, 1]
    late = t > 0.01
    # the line of centres turns by s/2r (s the slip, 2.5 mm at the end): F s / 2r adds up to 0.25 % to the drive
    assert np.polyfit(t[late], vy[late], 1)[0] == pytest.approx(1.0, rel=3e-3)
    assert np.max(np.abs(ds.vy.values[:, 0] + ds.vy.values[:, 1])) < 1e-12  # momentum


def test_static_analysis_and_modes_refuse_contact(tmp_path):
    static = tmp_path / "static.yaml"
    static.write_text(collision("{type: linear, k: 1.0e4}", method="static"))
    done = subprocess.run([sys.executable, "-m", "fydik_cli", "validate", str(static)], capture_output=True, text=True)
    assert done.returncode == 2 and "has no contact tangent" in done.stderr and "line" in done.stderr, done.stderr
    dynamic = tmp_path / "dynamic.yaml"
    dynamic.write_text(collision("{type: linear, k: 1.0e4}"))
    done = subprocess.run([sys.executable, "-m", "fydik_cli", "modes", str(dynamic)], capture_output=True, text=True)
    assert done.returncode == 2 and "no tangent" in done.stderr and "Traceback" not in done.stderr, done.stderr
