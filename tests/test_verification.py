"""Verification: fydik against analytic and published references, with observed orders.

Each case has a scenario file in scenarios/verification/ whose comments derive the
reference. The tests run it (and, for the beams, the same scene at other numbers of
segments N, built by the functions below; a test checks that the shipped file is the
builder's scene at its N) and compare with

- a closed-form solution (damped oscillator, 1D chain dispersion, buckling loads of the
  discrete chains),
- a reference computed here with numpy from first principles (the complete elliptic
  integral by the arithmetic-geometric mean, the elastica by shooting, the discrete
  chain's eigenvalues and its nonlinear equilibrium by Newton's method), itself checked
  against published values where they exist,

and assert the observed order of the error in h or in N. Nothing is copied from fydik's
output. Two errors are kept apart throughout: the engine against the *discrete* model it
integrates (must agree to the time integrator's or the relaxation's accuracy), and the
discrete model against the *continuum* (the discretisation error, whose order in N
depends on how the clamped end and the tip mass are modelled; docs/verification.md).

Slow refinements (one more halving of N or h) are marked `slow`.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

import fydik_cli as fydik

VERIFICATION = Path(__file__).resolve().parent.parent / "scenarios" / "verification"
SCHEMA_LINE = "# yaml-language-server: $schema=../../schemas/scenario.schema.json"


def simulate(source: str | Path, overrides=()):
    loaded = (
        fydik.load_file(source, list(overrides))
        if isinstance(source, Path)
        else fydik.load_text(source, list(overrides))
    )
    return fydik.simulate(loaded)


def observed_order(sizes, errors) -> float:
    """Least-squares slope of log|error| against log(size) (size = h, or 1/N): the order p
    of error ~ C size^p."""
    return float(np.polyfit(np.log(sizes), np.log(np.abs(errors)), 1)[0])


def point_index(ds, point_id: str) -> int:
    return list(ds.point_id.values).index(point_id)


def spring_index(ds, spring_id: str) -> int:
    return list(ds.spring_id.values).index(spring_id)


def number(value: float) -> str:
    """A float as YAML/expression text (repr of a Python float, never numpy's repr)."""
    return repr(float(value))


# =====================================================================================
# References
# =====================================================================================


def elliptic_k(k: float) -> float:
    """Complete elliptic integral of the first kind K(k) = pi / (2 AGM(1, sqrt(1 - k^2)))."""
    a, b = 1.0, math.sqrt(1.0 - k * k)
    while abs(a - b) > 1e-15 * a:
        a, b = (a + b) / 2, math.sqrt(a * b)
    return math.pi / (2 * a)


def gauss_legendre(a: float, b: float, n: int = 64):
    x, w = np.polynomial.legendre.leggauss(n)
    return (b - a) / 2 * x + (a + b) / 2, (b - a) / 2 * w


def beam_roots(count: int) -> list[float]:
    """beta_n L of the clamped-free Euler-Bernoulli beam: roots of cos x cosh x + 1 = 0,
    by bisection (one root in each interval ((n - 1/2) pi - 1/2, (n - 1/2) pi + 1/2))."""

    def f(x):
        return math.cos(x) * math.cosh(x) + 1.0

    roots = []
    for n in range(1, count + 1):
        a, b = (n - 0.5) * math.pi - 0.5, (n - 0.5) * math.pi + 0.5
        for _ in range(200):
            c = (a + b) / 2
            a, b = (c, b) if (f(c) > 0) == (f(a) > 0) else (a, c)
        roots.append((a + b) / 2)
    return roots


def elastica_tip(load_parameter: float, axial_stiffness: float = math.inf, steps: int = 2000):
    """Tip of a cantilever (length 1, EI = 1, clamped horizontally at the origin) under a
    downward dead load P = load_parameter at its tip: the extensible elastica

        phi' = M / EI,  M = P (x_tip - x),  x' = (1 + eps) cos phi,  y' = -(1 + eps) sin phi,
        eps = P sin(phi) / EA (the axial tension over EA),

    in the reference arclength s in [0, 1], phi the angle below the horizontal. Shooting on
    the clamp curvature kappa0 = phi'(0) (secant method) until the tip is moment free,
    phi'(1) = 0; classical RK4 in s (error ~ steps^-4, ~1e-15 at 2000 steps).
    Returns (vertical deflection, horizontal displacement, tip angle), all over L."""
    alpha, inv_ea = load_parameter, 0.0 if math.isinf(axial_stiffness) else 1.0 / axial_stiffness

    def rhs(u):
        phi, kappa = u[0], u[1]
        stretch = 1.0 + alpha * math.sin(phi) * inv_ea
        return np.array([kappa, -alpha * stretch * math.cos(phi), stretch * math.cos(phi), -stretch * math.sin(phi)])

    def shoot(kappa0):
        u, h = np.array([0.0, kappa0, 0.0, 0.0]), 1.0 / steps
        for _ in range(steps):
            k1 = rhs(u)
            k2 = rhs(u + h / 2 * k1)
            k3 = rhs(u + h / 2 * k2)
            k4 = rhs(u + h * k3)
            u = u + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        return u

    a, b = 0.5 * alpha, alpha  # kappa0 = P x_tip / EI lies between these for P L^2 / EI <= ~6
    fa, fb = shoot(a)[1], shoot(b)[1]
    for _ in range(50):
        a, fa, b = b, fb, b - fb * (b - a) / (fb - fa)
        fb = shoot(b)[1]
        if abs(fb) < 1e-14:
            break
    phi, _, x, y = shoot(b)
    return -y, 1.0 - x, phi


# --- the discrete chain: rigid links of length l = L / N, joint springs, point masses ---

# How the clamped end of a cantilever is modelled (docs/verification.md). In all three the
# beam points are p0 ... pN at x = j l, a fixed point 'clamp' at x = -l gives the clamp
# its direction, the joints j1 ... j(N-1) at p1 ... p(N-1) have k = EI / l.
CLAMPS = {
    # j0 at p0 (between the links clamp-p0 and p0-p1) with k = EI / l: the joint stands for
    # a whole segment [-l/2, l/2], half of it beyond the clamp. What scenarios/cantilever.yaml does.
    "full_joint": ["parameters.clamp_factor=1"],
    # j0 with k = 2 EI / l = EI / (l/2): it stands for the half segment [0, l/2] inside the beam.
    "half_segment_joint": [],  # the verification files' default (clamp_factor: 2)
    # p1 fixed as well: the first link is part of the support, j0 does nothing, the first
    # flexible joint is j1 (standing for [l/2, 3l/2]); the beam is short by half a segment.
    "first_link_fixed": ["parameters.clamp_factor=1", "points[p1].fixed=[x, y]"],
}
CLAMP_FACTOR = {"full_joint": 1.0, "half_segment_joint": 2.0, "first_link_fixed": 1.0}
# The tip point carries the mass of the half segment next to it (m/2, the verification
# files' default), or a whole segment's mass m (what scenarios/cantilever.yaml does).
TIP_MASSES = {"half": [], "full": ["parameters.tip_mass=m"]}
TIP_MASS_FACTOR = {"half": 0.5, "full": 1.0}


def chain_matrices(
    N: int,
    support: str,
    clamp: str = "half_segment_joint",
    tip_mass: str = "half",
    EI: float = 1.0,
    L: float = 1.0,
    mu: float = 1.0,
):
    """Linearised lateral stiffness K (from the joints), geometric matrix G (per unit axial
    compression P in every link) and lumped mass M of the chain about its straight state,
    over the lateral displacements of the free points; returns K, G, M and the free points.

    A joint at point j with stiffness k and bend b_j = (u_{j+1} - 2 u_j + u_{j-1}) / l stores
    k b_j^2 / 2; a link of length l under compression P lets the load do P (du)^2 / (2 l).
    support 'pinned': points 0 ... N, u_0 = u_N = 0, joints 1 ... N-1.
    support 'cantilever': points -1 (the clamp point), 0 ... N, u_-1 = u_0 = 0 (and u_1 = 0
    for 'first_link_fixed'), joints 0 ... N-1 (joint 0: CLAMP_FACTOR * EI / l)."""
    l = L / N
    kr, m = EI / l, mu * l
    if support == "pinned":
        points, fixed = list(range(N + 1)), {0, N}
        joints = {j: kr for j in range(1, N)}
        masses = {j: m for j in points}
    else:
        points, fixed = list(range(-1, N + 1)), {-1, 0} | ({1} if clamp == "first_link_fixed" else set())
        joints = {j: kr for j in range(N)}
        joints[0] = CLAMP_FACTOR[clamp] * kr
        masses = {j: m for j in points}
        masses[N] = TIP_MASS_FACTOR[tip_mass] * m
    free = [p for p in points if p not in fixed]
    column = {p: i for i, p in enumerate(free)}
    bend = np.zeros((len(joints), len(free)))
    for row, j in enumerate(joints):
        for p, coefficient in ((j - 1, 1.0), (j, -2.0), (j + 1, 1.0)):
            if p in column:
                bend[row, column[p]] += coefficient / l
    stiffness = np.array(list(joints.values()))
    K = bend.T @ (stiffness[:, None] * bend)
    difference = np.zeros((len(points) - 1, len(free)))
    for row, (a, b) in enumerate(zip(points[:-1], points[1:])):
        if b in column:
            difference[row, column[b]] += 1.0
        if a in column:
            difference[row, column[a]] -= 1.0
    G = difference.T @ difference / l
    M = np.diag([masses[p] for p in free])
    return K, G, M, free


def generalized_eigen(A: np.ndarray, B: np.ndarray):
    """A v = lambda B v for symmetric A and positive definite B: ascending lambda, and the
    eigenvectors normalised to v^T B v = 1."""
    C = np.linalg.cholesky(B)
    Ci = np.linalg.inv(C)
    values, vectors = np.linalg.eigh(Ci @ A @ Ci.T)
    return values, Ci.T @ vectors


def chain_critical_load_closed_form(
    N: int, support: str, clamp: str = "half_segment_joint", EI: float = 1.0, L: float = 1.0
) -> float:
    """Critical loads of the chains (derivations in the scenario files). In the link angles
    the chain's stability matrix is (EI / l) tridiag(-1, 2, -1) with end rows fixed by the
    supports; its eigenvectors are sines, and P_cr = (4 EI / l^2) sin^2(theta):
      pinned: theta = pi / (2 N);  cantilever, full_joint: pi / (2 (2N + 1));
      half_segment_joint: pi / (4 N) (the half of a pinned chain of 2N links);
      first_link_fixed: pi / (2 (2N - 1)) (full_joint with N - 1 links)."""
    l = L / N
    theta = (
        {"pinned": math.pi / (2 * N)}
        if support == "pinned"
        else {
            "full_joint": math.pi / (2 * (2 * N + 1)),
            "half_segment_joint": math.pi / (4 * N),
            "first_link_fixed": math.pi / (2 * (2 * N - 1)),
        }
    )
    key = "pinned" if support == "pinned" else clamp
    return 4 * EI / l**2 * math.sin(theta[key]) ** 2


def chain_tip_equilibrium(N: int, load_parameter: float, clamp: str, EA: float, EI: float = 1.0, L: float = 1.0):
    """Exact static equilibrium of the discrete cantilever chain under a downward tip load
    P = load_parameter EI / L^2 (Newton's method, numerical Jacobian, load continuation).

    Unknowns: the angles th_i of the free links below the horizontal (link i from p(i-1) to
    pi; the clamp link has th_0 = 0, and th_1 = 0 for 'first_link_fixed'). Link i has the
    tension P sin(th_i) (the tip load's component along it) and so the length
    l (1 + P sin(th_i) / EA). Joint j (stiffness k_j) balances the tip load's moment about
    its point: k_j (th_{j+1} - th_j) = P (x_N - x_j). Returns the tip (x, y)."""
    l = L / N
    first = 2 if clamp == "first_link_fixed" else 1
    joints = list(range(first - 1, N))
    k = np.array([CLAMP_FACTOR[clamp] * EI / l if j == 0 else EI / l for j in joints])

    def shape(free, P):
        th = np.zeros(N + 1)
        th[first:] = free
        length = l * (1 + P * np.sin(th[1:]) / EA)
        x = np.concatenate([[0.0], np.cumsum(length * np.cos(th[1:]))])
        y = np.concatenate([[0.0], np.cumsum(-length * np.sin(th[1:]))])
        return th, x, y

    def residual(free, P):
        th, x, _ = shape(free, P)
        return np.array([k[r] * (th[j + 1] - th[j]) - P * (x[N] - x[j]) for r, j in enumerate(joints)])

    free = np.zeros(N + 1 - first)
    for P in np.linspace(0, load_parameter * EI / L**2, 6)[1:]:
        for _ in range(50):
            r = residual(free, P)
            J = np.empty((r.size, free.size))
            for c in range(free.size):
                d = free.copy()
                d[c] += 1e-7
                J[:, c] = (residual(d, P) - r) / 1e-7
            step = np.linalg.solve(J, -r)
            free = free + step
            if np.abs(step).max() < 1e-15:
                break
    _, x, y = shape(free, load_parameter * EI / L**2)
    return x[-1], y[-1]


# =====================================================================================
# Scenario builders (the beam files are these at their N)
# =====================================================================================


def beam_elements(
    N: int,
    support: str,
    *,
    rest_length: str | None = None,
    tip_velocity: str | None = None,
    probe_at: int | None = None,
    clamp_extra: str = ", fixed: [x, y]",
) -> str:
    """points, springs and rotational_springs of a beam of N segments along +x, x_j = j l.

    cantilever: 'clamp' at -l and p0 with clamp_extra (fixed by default), springs s0
    (clamp-p0) ... sN, joints j0 (function clamp_bending) ... j(N-1), tip pN of mass tip_mass.
    pinned: p0 fixed, pN on a roller (y fixed), springs s1 ... sN, joints j1 ... j(N-1).
    probe_at: a point 'anchor' below p<probe_at> and a spring 'probe' between them."""
    rest = f", rest_length: {rest_length}" if rest_length else ""
    points, springs, joints = [], [], []
    if support == "cantilever":
        points.append(f"  - {{id: clamp, x: -l, y: 0.0, mass: m{clamp_extra}}}")
        springs.append(f"  - {{id: s0, points: [clamp, p0], function: axial{rest}}}")
    for i in range(N + 1):
        extra, mass = "", "m"
        if i == 0:
            extra = clamp_extra if support == "cantilever" else ", fixed: [x, y]"
        if i == N:
            if support == "pinned":
                extra = ", fixed: [y]"
            else:
                mass = "tip_mass"
            if tip_velocity:
                extra += f", velocity: [0.0, {tip_velocity}]"
        points.append(f"  - {{id: p{i}, x: {i} * l, y: 0.0, mass: {mass}{extra}}}")
    for i in range(1, N + 1):
        springs.append(f"  - {{id: s{i}, points: [p{i - 1}, p{i}], function: axial{rest}}}")
    if support == "cantilever":
        joints.append("  - {id: j0, springs: [s0, s1], function: clamp_bending}")
    for i in range(1, N):
        joints.append(f"  - {{id: j{i}, springs: [s{i}, s{i + 1}], function: bending}}")
    if probe_at is not None:
        points.append(f"  - {{id: anchor, x: {probe_at} * l, y: -probe_length, mass: m, fixed: [x, y]}}")
        springs.append(
            f"  - {{id: probe, points: [anchor, p{probe_at}], function: probe, rest_length: probe_length + probe_push}}"
        )
    return "\n".join(["points:", *points, "springs:", *springs, "rotational_springs:", *joints]) + "\n"


# the parameters every beam file shares (EI = L = mu = 1: loads in EI / L^2, times in
# sqrt(mu L^4 / EI))
BEAM_PARAMETERS = """\
  N: {N}                    # segments (the lists below have the points p0 ... p{N})
  L: 1.0                  # length (m)
  l: L / N                # segment length (m)
  EI: 1.0                 # bending stiffness (N m^2)
  EA: 1000.0              # axial stiffness (N)
  mu: 1.0                 # mass per length (kg/m)
  m: mu * l               # mass of a point (kg)
"""
CANTILEVER_PARAMETERS = """\
  tip_mass: 0.5 * m       # the tip carries the half segment next to it (m: a whole segment)
  clamp_factor: 2         # j0 has clamp_factor * EI / l (2: it stands for half a segment)
"""
BEAM_FUNCTIONS = """\
functions:
  axial: {type: linear, k: EA / l}
  bending: {type: linear, k: EI / l}
  clamp_bending: {type: linear, k: clamp_factor * EI / l}
"""
# A Gershgorin bound on the highest frequency: the lateral stiffness of a point is at most
# 20 EI / l^3 (16 inside, 20 next to a 2 EI / l clamp joint), the axial one 4 EA / l
# (both per mass m; the half-mass tip has half the stiffness too); RK4 is stable up to
# omega h = 2.8 on the imaginary axis, and the step is 2.5 / omega_max.
OMEGA_MAX = "  omega_max: sqrt(max(20 * EI / (mu * l**4){probe}, 4 * EA / (mu * l**2)))\n"


def buckling_text(N: int, support: str) -> str:
    """A column along x under an axial dead load P at p<N>, with a probe spring pushing
    its tip (cantilever) or midspan (pinned) sideways (scenarios/verification/buckling_*.yaml)."""
    pinned = support == "pinned"
    name = "buckling_pinned" if pinned else "buckling_cantilever"
    critical = (
        "4 * EI / l**2 * sin(pi / (2 * N))**2   # the chain's critical load (N)"
        if pinned
        else "4 * EI / l**2 * sin(pi / (4 * N))**2   # the chain's critical load (N)"
    )
    probe_stiffness = (
        "192 * EI / L**3   # 4 x the column's own lateral stiffness there"
        if pinned
        else "12 * EI / L**3    # 4 x the column's own lateral stiffness there"
    )
    omega_low = "18.0" if pinned else "5.3"
    head = (
        f"name: {name}\n"
        f"description: {'pinned-pinned' if pinned else 'cantilever'} column under an axial load, "
        "probed sideways; buckles where the probe force vanishes\n"
        "parameters:\n"
        + BEAM_PARAMETERS.format(N=N)
        + ("" if pinned else CANTILEVER_PARAMETERS)
        + f"  P: {critical}\n"
        + f"  k_probe: {probe_stiffness}\n"
        + "  probe_length: L / 2     # the probe spring's length (m)\n"
        + "  probe_push: 1.0e-5 * L  # how far the probe pushes: its rest length minus its length (m)\n"
        + f"  omega_low: {omega_low} * sqrt(EI / (mu * L**4))   # lowest frequency with the probe, near P_cr (rad/s)\n"
        + "  c: 1.9 * omega_low      # damping: nearly critical for the lowest mode (1/s)\n"
        + OMEGA_MAX.format(probe=" + k_probe / m")
        + BEAM_FUNCTIONS.replace(
            "  clamp_bending: {type: linear, k: clamp_factor * EI / l}\n",
            "" if pinned else "  clamp_bending: {type: linear, k: clamp_factor * EI / l}\n",
        )
        + "  probe: {type: linear, k: k_probe}\n"
        + "damping: {c: c}\n"
    )
    body = beam_elements(N, support, rest_length="l * (1 + P / EA)", probe_at=N // 2 if pinned else N)
    tail = (
        f"loads:\n  - {{point: p{N}, force: [-P, 0.0]}}\n"
        "solver: {method: rk4, step: 2.5 / omega_max, end_time: 60 / c}\n"
        f"output: {{path: {name}.nc, every: 20}}\n"
    )
    return head + body + tail


def modes_text(N: int) -> str:
    """The free cantilever, struck at its tip (scenarios/verification/cantilever_modes.yaml)."""
    return (
        "name: cantilever_modes\n"
        "description: cantilever struck at its tip; its free vibration against beta_n L = 1.8751, 4.6941, 7.8548\n"
        "parameters:\n"
        + BEAM_PARAMETERS.format(N=N)
        + CANTILEVER_PARAMETERS
        + "  v0: 1.0e-4 * sqrt(EI / (mu * L**2))   # the tip's initial velocity (m/s): a linear vibration\n"
        + "  T1: 2 * pi / (1.8751**2 * sqrt(EI / (mu * L**4)))   # first period of the beam (s)\n"
        + OMEGA_MAX.format(probe="")
        + BEAM_FUNCTIONS
        + beam_elements(N, "cantilever", tip_velocity="v0")
        + "solver: {method: rk4, step: 2.5 / omega_max, end_time: 3 * T1}\n"
        + "output: {path: cantilever_modes.nc, every: 1, variables: [position, velocity, energy]}\n"
    )


def elastica_text(N: int) -> str:
    """The cantilever under a large tip load, relaxed by damping (cantilever_elastica.yaml)."""
    return (
        "name: cantilever_elastica\n"
        "description: large deflection of a cantilever under a tip load, by damped dynamic relaxation\n"
        "parameters:\n"
        + BEAM_PARAMETERS.format(N=N)
        + CANTILEVER_PARAMETERS
        + "  load_parameter: 2.0     # P L^2 / EI\n"
        + "  P: load_parameter * EI / L**2   # tip load (N), downward\n"
        + "  c: 5.0 * sqrt(EI / (mu * L**4))   # damping (1/s): below 2 omega_1 of every chain here\n"
        + OMEGA_MAX.format(probe="")
        + BEAM_FUNCTIONS
        + "damping: {c: c}\n"
        + beam_elements(N, "cantilever")
        + f"loads:\n  - {{point: p{N}, force: [0.0, -P], time: {{type: ramp, duration: 1.0}}}}\n"
        + "solver: {method: rk4, step: 2.5 / omega_max, end_time: 14.0}\n"
        + "output: {path: cantilever_elastica.nc, every: 50}\n"
    )


def energy_text(N: int = 6) -> str:
    """Nonlinear, damped, loaded, support-driven cantilever (energy_balance.yaml)."""
    clamp = ", fixed: [x], prescribed: {y: {type: harmonic, frequency: 1.1, amplitude: 0.05}}"
    return (
        "name: energy_balance\n"
        "description: a nonlinear, damped, loaded cantilever shaken at its clamp; the energy balance closes\n"
        "parameters:\n"
        + BEAM_PARAMETERS.format(N=N)
        + CANTILEVER_PARAMETERS
        + "  hardening: 10.0         # cubic term of the joints: M = k (phi + hardening phi^3)\n"
        + "  step_fraction: 0.5      # the step as a fraction of 2.5 / omega_max (the test refines it)\n"
        + OMEGA_MAX.format(probe="")
        + "functions:\n"
        + "  axial: {type: polynomial, coefficients: [0.0, EA / l, 0.0, 1.0e4 * EA / l**3]}\n"
        + "  bending: {type: polynomial, coefficients: [0.0, EI / l, 0.0, hardening * EI / l]}\n"
        + "  clamp_bending: {type: polynomial, coefficients: [0.0, clamp_factor * EI / l, 0.0, "
        "hardening * clamp_factor * EI / l]}\n"
        + "damping: {c: 0.5, c3: 2.0}\n"
        + "gravity: [0.0, -9.81]\n"
        + beam_elements(N, "cantilever", clamp_extra=clamp)
        + f"loads:\n  - {{point: p{N}, force: [0.0, 1.0], time: {{type: harmonic, frequency: 0.7, amplitude: 2.0}}}}\n"
        + "solver: {method: rk4, step: step_fraction * 2.5 / omega_max, end_time: 2.0}\n"
        + "output: {path: energy_balance.nc, every: 4, variables: [position, velocity, rotation, energy]}\n"
    )


def chain_text(n: int = 8) -> str:
    """n masses between two walls, longitudinal springs (chain_modes.yaml)."""
    ids = ["wall0"] + [f"m{j}" for j in range(1, n + 1)] + ["wall1"]
    points = ["  - {id: wall0, x: 0.0, y: 0.0, mass: m, fixed: [x, y]}"]
    for j in range(1, n + 1):
        kick = ", velocity: [v0, 0.0]" if j == 1 else ""
        points.append(f"  - {{id: m{j}, x: {j} * a, y: 0.0, mass: m{kick}}}")
    points.append(f"  - {{id: wall1, x: {n + 1} * a, y: 0.0, mass: m, fixed: [x, y]}}")
    springs = [f"  - {{points: [{ids[i]}, {ids[i + 1]}], function: spring, rest_length: a}}" for i in range(n + 1)]
    return (
        "name: chain_modes\n"
        "description: fixed-fixed chain of masses and springs; its normal modes against the dispersion relation\n"
        "parameters:\n"
        f"  n: {n}                    # moving masses (the lists below have m1 ... m{n})\n"
        "  a: 0.1                  # spacing = rest length of the springs (m)\n"
        "  m: 0.01                 # mass (kg)\n"
        "  k: 1.0                  # spring stiffness (N/m)\n"
        "  v0: 1.0e-3              # initial velocity of m1 (m/s): excites every mode\n"
        "  omega_max: 2 * sqrt(k / m)   # top of the dispersion band (rad/s)\n"
        "  omega_h: 0.4            # omega_max * h\n"
        "  steps: 800              # the run is steps * h: a whole number of steps\n"
        "functions:\n"
        "  spring: {type: linear, k: k}\n"
        "points:\n" + "\n".join(points) + "\nsprings:\n" + "\n".join(springs) + "\n"
        "solver: {method: rk4, step: omega_h / omega_max, end_time: steps * omega_h / omega_max}\n"
        "output: {path: chain_modes.nc, every: 1, variables: [position, velocity]}\n"
    )


BUILDERS = {
    "buckling_pinned": lambda N: buckling_text(N, "pinned"),
    "buckling_cantilever": lambda N: buckling_text(N, "cantilever"),
    "cantilever_modes": modes_text,
    "cantilever_elastica": elastica_text,
    "energy_balance": energy_text,
    "chain_modes": chain_text,
}
FILES = sorted(VERIFICATION.glob("*.yaml"))
EXPECTED_FILES = {"damped_oscillator", "pendulum_period", *BUILDERS}


# =====================================================================================
# The files
# =====================================================================================


def test_every_case_has_its_file():
    assert EXPECTED_FILES <= {p.stem for p in FILES}


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_file_header_and_validity(path):
    text = path.read_text(encoding="utf-8")
    lines = text.splitlines()
    assert lines[0] == SCHEMA_LINE
    assert (path.parent / "../../schemas/scenario.schema.json").resolve().is_file()
    # the derivation of the reference value is in the comments
    assert sum(line.startswith("#") for line in lines) >= 15
    assert any("look at" in line.lower() for line in lines if line.startswith("#"))
    loaded = fydik.load_file(path)
    assert loaded.scenario.name == path.stem
    assert loaded.scenario.output.path == f"{path.stem}.nc"


@pytest.mark.parametrize("name", sorted(BUILDERS))
def test_file_is_the_builders_scene(name):
    """The refinement tests build the same scene at other N: the file must be that scene
    (same data, comments aside) at the N it declares."""
    data = yaml.safe_load((VERIFICATION / f"{name}.yaml").read_text(encoding="utf-8"))
    size = data["parameters"]["n" if name == "chain_modes" else "N"]
    assert data == yaml.safe_load(BUILDERS[name](size))


# =====================================================================================
# 1. Spring-mass oscillator: exact solution, undamped and damped
# =====================================================================================

OSCILLATOR = VERIFICATION / "damped_oscillator.yaml"  # m = 1, k = 4 pi^2, A = 0.1, L = 1
ORDERS = {"euler": 1, "modified_euler": 2, "heun": 2, "rk4": 4}
# coarsest step of each method's refinement (h, h/2, h/4), as a fraction of the period:
# inside the asymptotic range (successive error ratios within ~10 % of 2^p)
OSCILLATOR_STEP = {"euler": 1 / 4000, "modified_euler": 1 / 400, "heun": 1 / 400, "rk4": 1 / 40}


def oscillator_exact(t, zeta, omega=2 * math.pi, amplitude=0.1):
    """x'' + 2 zeta omega x' + omega^2 x = 0, x(0) = A, x'(0) = 0 (underdamped): the
    displacement from the rest length and the velocity."""
    wd = omega * math.sqrt(1 - zeta**2)
    decay = np.exp(-zeta * omega * t)
    u = amplitude * decay * (np.cos(wd * t) + zeta * omega / wd * np.sin(wd * t))
    v = -amplitude * decay * omega**2 / wd * np.sin(wd * t)
    return u, v


@pytest.mark.parametrize("zeta", [0.0, 0.05])
@pytest.mark.parametrize("method", ORDERS)
def test_oscillator_converges_to_the_exact_solution_at_the_method_order(method, zeta):
    steps = [OSCILLATOR_STEP[method] / 2**i for i in range(3)]
    errors = []
    for h in steps:
        ds = simulate(
            OSCILLATOR,
            [
                f"parameters.zeta={zeta}",
                f"solver.method={method}",
                f"solver.step={h!r} * period",
                f"output.every={round(0.25 / h)}",
            ],
        )
        t = ds.time.values
        u, v = oscillator_exact(t, zeta)
        assert t[-1] == pytest.approx(3.0)
        error = np.abs(ds.x.values[:, 1] - 1.0 - u).max() + np.abs(ds.vx.values[:, 1] - v).max() / (2 * math.pi)
        errors.append(error)
    order = observed_order(steps, errors)
    # in the asymptotic range the error is C h^p (1 + O(h)): the fitted slope is within
    # ~0.1 of p; a wrong stage, weight or damping term costs at least one order (or leaves
    # an h-independent error, slope ~0)
    assert abs(order - ORDERS[method]) < 0.2, (errors, order)
    # and the error is small at the finest step (the exact solution is really approached;
    # euler's ~ A omega t omega h / 2 = 4e-3 A, the others' far below)
    assert errors[-1] < 1e-2 * 0.1
    if zeta > 0:  # the damping acted: the amplitude decayed by exp(-zeta omega t) ~ 0.39
        assert abs(ds.x.values[-1, 1] - 1.0) < 0.5 * 0.1


# =====================================================================================
# 2. Large-amplitude pendulum: the period by the complete elliptic integral
# =====================================================================================

PENDULUM = VERIFICATION / "pendulum_period.yaml"
THETA0, GRAVITY, LENGTH = 2 * math.pi / 3, 9.81, 1.0


def test_elliptic_integral_by_agm_matches_quadrature():
    """K(k) by the AGM against Gauss-Legendre quadrature of its definition (the integrand
    1 / sqrt(1 - k^2 sin^2 phi) is smooth for k < 1: the quadrature converges
    geometrically), and the classical values K(0) = pi/2, K(sin 45 deg) = 1.854075."""
    phi, w = gauss_legendre(0.0, math.pi / 2, 200)
    for k in (0.0, 0.3, math.sin(math.pi / 4), math.sin(THETA0 / 2), 0.99):
        quadrature = float(np.sum(w / np.sqrt(1 - (k * np.sin(phi)) ** 2)))
        assert elliptic_k(k) == pytest.approx(quadrature, rel=1e-12)
    assert elliptic_k(0.0) == pytest.approx(math.pi / 2, rel=1e-15)
    assert elliptic_k(math.sin(math.pi / 4)) == pytest.approx(1.854075, abs=1e-6)  # tables


def rod_compliance_coefficient(theta0: float = THETA0) -> float:
    """C in T = T_rigid (1 + C m g / (k L) + O(1/k^2)) for the bob on a spring of stiffness
    k, released from rest with the rod at its static length (comments of the file).

    Eliminating the fast stretch r - r0 = A / k (A = m r0 thdot^2 + m g cos th, the radial
    force) gives L_eff = m r0^2 thdot^2 / 2 + m g r0 cos th + A^2 / (2k). Its energy
    m r0^2 p^2 / 2 - m g r0 cos th + (2 m r0 p^2 A - A^2 / 2) / k is conserved; solving for
    p^2 = p0^2 + p1^2 / k and T = 4 int dth / p, with sin(th/2) = k sin(psi), gives
    T = 4 sqrt(r0 / g) [K + (1/k) int (-p1^2 / (2 p0^2)) dpsi / sqrt(1 - k^2 sin^2 psi)],
    and r0 = L - m g cos(theta0) / k. Gauss-Legendre in psi (the integrand is smooth)."""
    m, g, L = 1.0, GRAVITY, LENGTH
    kk = math.sin(theta0 / 2)
    psi, w = gauss_legendre(0.0, math.pi / 2, 100)
    theta = 2 * np.arcsin(kk * np.sin(psi))
    p0_squared = 2 * g / L * (np.cos(theta) - math.cos(theta0))
    radial = m * L * p0_squared + m * g * np.cos(theta)
    p1_squared = (
        (-((m * g * math.cos(theta0)) ** 2) / 2 - 2 * m * L * p0_squared * radial + radial**2 / 2) * 2 / (m * L**2)
    )
    correction = float(np.sum(w * (-p1_squared / (2 * p0_squared)) / np.sqrt(1 - (kk * np.sin(psi)) ** 2)))
    return -math.cos(theta0) / 2 + correction / elliptic_k(kk) * L / (m * g)


def pendulum_period(stiffness: float) -> float:
    """Measured period: time from the first to the third crossing of the bottom (x = 0),
    each refined by one Newton step from the nearer frame (error ~ omega^2 dt^3 / 3 in
    time, 1e-12 s here)."""
    ds = simulate(PENDULUM, [f"parameters.stiffness={stiffness}"])
    t, x, vx = ds.time.values, ds.x.values[:, 1], ds.vx.values[:, 1]
    crossings = []
    for i in np.flatnonzero(np.sign(x[:-1]) * np.sign(x[1:]) < 0):
        j = i if abs(x[i]) < abs(x[i + 1]) else i + 1
        crossings.append(t[j] - x[j] / vx[j])
    assert len(crossings) >= 3
    return crossings[2] - crossings[0]


def test_pendulum_period_converges_to_the_elliptic_integral_as_the_rod_stiffens():
    """The only error is the rod's compliance (RK4 at omega_rod h = 0.2 and the period's
    ~5000 steps per swing contribute < 1e-9): first order in 1/k with the coefficient C
    derived above, and second order once that term is taken off."""
    exact = 4 * math.sqrt(LENGTH / GRAVITY) * elliptic_k(math.sin(THETA0 / 2))
    assert exact / (2 * math.pi * math.sqrt(LENGTH / GRAVITY)) == pytest.approx(1.372880, abs=1e-6)
    coefficient = rod_compliance_coefficient()
    stiffness = [1e3, 1e4, 1e5]  # k L / (m g)
    errors = np.array([pendulum_period(s) / exact - 1 for s in stiffness])
    compliance = 1 / np.array(stiffness)
    # the rod's stretch lengthens the period (tension ~ m g (3 cos th - 2 cos th0) > 0 in
    # most of the swing), at first order in the compliance
    assert np.all(errors > 0)
    assert observed_order(compliance, errors) == pytest.approx(1.0, abs=0.02)
    assert errors / compliance == pytest.approx(coefficient, rel=5e-3)
    # with the first-order term removed the rest is O(1/k^2): falls by ~100 per decade
    rest = errors - coefficient * compliance
    assert observed_order(compliance[:2], rest[:2]) == pytest.approx(2.0, abs=0.2), rest
    assert abs(rest[-1]) < 1e-8


# =====================================================================================
# 3. Euler buckling: pinned-pinned and clamped-free columns
# =====================================================================================


def probe_stiffness_ratio(ds, N: int, support: str) -> float:
    """-T / y: the column's own lateral stiffness at the probed point (N/m), from the probe
    spring's tension T (it pushes: T < 0 while the column resists) and the point's y."""
    probed = N // 2 if support == "pinned" else N
    y = ds.y.values[-1, point_index(ds, f"p{probed}")]
    tension = ds.spring_force.values[-1, spring_index(ds, "probe")]
    # relaxed: at rest, to round-off (the run lasts 60 / c: the slowest decay exp(-c t / 2) ~ 1e-13)
    assert float(ds.kinetic_energy[-1]) < 1e-20
    return -tension / y


def simulated_critical_load(N: int, support: str, overrides=(), tolerance=1e-10) -> float:
    """The load where the column's lateral stiffness at the probe vanishes, by the secant
    method on P (each evaluation a damped relaxation to the static state). The stiffness is
    nearly linear in P near the root (the first mode dominates the compliance), so the
    secant converges in ~5 evaluations."""
    euler = math.pi**2 / (1 if support == "pinned" else 4)
    text = buckling_text(N, support)

    def stiffness(P):
        ds = simulate(text, [f"parameters.P={number(P)}", "output.every=100000000", *overrides])
        return probe_stiffness_ratio(ds, N, support)

    P0, P1 = 0.95 * euler, euler
    k0, k1 = stiffness(P0), stiffness(P1)
    for _ in range(12):
        P0, P1, k0 = P1, P1 - k1 * (P1 - P0) / (k1 - k0), k1
        k1 = stiffness(P1)
        if abs(P1 - P0) < tolerance * P1:
            return P1
    raise AssertionError("the secant iteration did not converge")


def test_chain_critical_loads_closed_form_equal_the_matrix_eigenvalues():
    """The closed forms (file comments) against the smallest eigenvalue of K v = P G v."""
    for N in (3, 4, 8, 16):
        K, G, _, _ = chain_matrices(N, "pinned")
        assert generalized_eigen(K, G)[0][0] == pytest.approx(chain_critical_load_closed_form(N, "pinned"), rel=1e-12)
        for clamp in CLAMPS:
            K, G, _, _ = chain_matrices(N, "cantilever", clamp)
            assert generalized_eigen(K, G)[0][0] == pytest.approx(
                chain_critical_load_closed_form(N, "cantilever", clamp), rel=1e-12
            )


@pytest.mark.parametrize("support", ["pinned", "cantilever"])
def test_buckling_file_at_the_chain_critical_load_carries_no_probe_force(support):
    """As shipped (N = 8, P = the chain's critical load) the column has lost its lateral
    stiffness: the probe meets no resistance (T = 0, y = probe_push). Away from it, T
    has opposite signs below and above."""
    path = VERIFICATION / f"buckling_{support}.yaml"
    ds = simulate(path)
    N, push = 8, 1e-5
    tension = ds.spring_force.values[-1, spring_index(ds, "probe")]
    probed = N // 2 if support == "pinned" else N
    # linear theory: T = -k_probe push k / (k_probe + k) with k the column's stiffness; at
    # the chain's P_cr, k = 0 up to the relaxation's residual and O(push^2) nonlinearity:
    # |T| / (k_probe push) < 1e-6 (a 1e-6 error in P_cr would give ~1e-6 here)
    k_probe = 192.0 if support == "pinned" else 12.0
    assert abs(tension) < 1e-6 * k_probe * push
    assert ds.y.values[-1, point_index(ds, f"p{probed}")] == pytest.approx(push, rel=1e-6)
    below = probe_stiffness_ratio(
        simulate(
            path,
            [
                "parameters.P=0.99 * 4 * EI / l**2 * sin(pi / (2 * N))**2"
                if support == "pinned"
                else "parameters.P=0.99 * 4 * EI / l**2 * sin(pi / (4 * N))**2"
            ],
        ),
        N,
        support,
    )
    assert below > 0


BUCKLING_CASES = [
    ("pinned", "pinned"),
    ("cantilever", "full_joint"),
    ("cantilever", "half_segment_joint"),
    ("cantilever", "first_link_fixed"),
]
# order of P_cr,chain - P_cr in N (closed forms expanded: pinned 1 - pi^2 / (12 N^2);
# full_joint (2N / (2N + 1))^2 ~ 1 - 1/N; half_segment_joint 1 - pi^2 / (48 N^2);
# first_link_fixed (2N / (2N - 1))^2 ~ 1 + 1/N)
BUCKLING_ORDER = {"pinned": 2, "full_joint": 1, "half_segment_joint": 2, "first_link_fixed": 1}


def buckling_convergence(support, clamp, sizes):
    euler = math.pi**2 / (1 if support == "pinned" else 4)
    overrides = [] if support == "pinned" else CLAMPS[clamp]
    errors = []
    for N in sizes:
        P = simulated_critical_load(N, support, overrides)
        exact_chain = chain_critical_load_closed_form(N, support, clamp)
        # the engine against its discrete model: the secant tolerance (1e-10) and the
        # relaxation's residual (~1e-10 in the stiffness) leave ~1e-9
        assert P == pytest.approx(exact_chain, rel=1e-8)
        errors.append(P / euler - 1)
    order = observed_order(1 / np.array(sizes), errors)
    # the chain's error is C N^-p (1 + O(1/N)): over N = 4 ... 16 the fitted slope is
    # within 0.15 of p (measured 0.93, 2.00, 2.00, 1.06); the wrong clamp model is off by 1
    assert order == pytest.approx(BUCKLING_ORDER["pinned" if support == "pinned" else clamp], abs=0.15), errors
    return errors


@pytest.mark.parametrize("support, clamp", BUCKLING_CASES, ids=[c for _, c in BUCKLING_CASES])
def test_buckling_load_converges_at_the_order_of_the_support_model(support, clamp):
    errors = buckling_convergence(support, clamp, [4, 8, 16])
    if clamp == "half_segment_joint":  # the leading term of the expansion, -pi^2 / (48 N^2)
        assert errors[-1] * 16**2 == pytest.approx(-(math.pi**2) / 48, rel=0.01)
    if support == "pinned":
        assert errors[-1] * 16**2 == pytest.approx(-(math.pi**2) / 12, rel=0.01)


@pytest.mark.slow
@pytest.mark.parametrize("support, clamp", BUCKLING_CASES, ids=[c for _, c in BUCKLING_CASES])
def test_buckling_load_converges_fine(support, clamp):
    buckling_convergence(support, clamp, [16, 32, 64])


# =====================================================================================
# 4. Natural frequencies of a cantilever
# =====================================================================================


def zero_crossings(t, q, qdot):
    """Times where q changes sign, each refined by a Newton step from the nearer frame."""
    out = []
    for i in np.flatnonzero(np.sign(q[:-1]) * np.sign(q[1:]) < 0):
        j = i if abs(q[i]) < abs(q[i + 1]) else i + 1
        out.append(t[j] - q[j] / qdot[j])
    return np.array(out)


def measured_frequencies(N: int, clamp: str, tip_mass: str, modes: int = 3):
    """Free vibration after a tip impulse, projected on the chain's modes phi_n (from its
    K and M with numpy, M-orthonormal): q_n(t) = phi_n^T M y(t) = a_n sin(omega_n t) if the
    engine's chain is the one analysed. omega_n = pi / (spacing of the zero crossings of
    q_n), by a least-squares line through the crossing times.
    Returns (measured, chain's exact, RK4 phase-error bound) for the first `modes` modes."""
    ds = simulate(modes_text(N), CLAMPS[clamp] + TIP_MASSES[tip_mass])
    K, _, M, free = chain_matrices(N, "cantilever", clamp, tip_mass)
    eigenvalues, vectors = generalized_eigen(K, M)
    columns = [point_index(ds, f"p{p}") for p in free]
    t = ds.time.values
    y, vy = ds.y.values[:, columns], ds.vy.values[:, columns]
    h = t[1] - t[0]
    measured = []
    for n in range(modes):
        weights = M @ vectors[:, n]
        crossings = zero_crossings(t, y @ weights, vy @ weights)
        assert crossings.size >= 3
        measured.append(math.pi / np.polyfit(np.arange(crossings.size), crossings, 1)[0])
    exact = np.sqrt(eigenvalues[:modes])
    # RK4's frequency error on a linear mode is -(omega h)^4 / 120 (relative; 1.2x for the
    # next term); the Newton refinement of a crossing errs by up to omega^2 (h/2)^3 / 3 in
    # time, (omega h)^3 / 24 in phase, which over >= 3 crossings (>= 2 pi rad) moves the
    # fitted frequency by at most (omega h)^3 / (12 pi); 1e-9 for the round-off
    bound = 1.2 * (exact * h) ** 4 / 120 + (exact * h) ** 3 / (12 * math.pi) + 1e-9
    return np.array(measured), exact, bound


# first-order variants keep an O(1/N) error from the clamp joint or the tip mass; only the
# 2 EI / l clamp joint with the half tip mass is second order in every mode (the full
# joint with the half tip mass has exactly the frequencies of the 2 EI / l joint with the
# full tip mass: a duality of the chain, see docs/verification.md)
MODE_CASES = [
    ("half_segment_joint", "half", 2),
    ("full_joint", "full", 1),
    ("half_segment_joint", "full", 1),
    ("full_joint", "half", 1),
]


def modes_convergence(clamp, tip_mass, order, sizes):
    continuum = np.array(beam_roots(3)) ** 2  # omega_n sqrt(mu L^4 / EI)
    errors = []
    for N in sizes:
        measured, exact, bound = measured_frequencies(N, clamp, tip_mass)
        # the engine against the chain's eigenvalues: within RK4's phase error
        assert np.all(np.abs(measured / exact - 1) < bound), (measured / exact - 1, bound)
        errors.append(measured / continuum - 1)
    errors = np.array(errors)
    for n in range(3):
        fitted = observed_order(1 / np.array(sizes), errors[:, n])
        # C N^-p (1 + O(1/N)), and the higher modes reach the asymptotic range later (N
        # segments resolve mode n with ~N / n segments per half wave): +-0.25 at N >= 8
        # (measured 0.90-1.15 and 1.89-1.99)
        assert fitted == pytest.approx(order, abs=0.25), (n + 1, errors[:, n])
    assert np.all(np.abs(errors[1:]) < np.abs(errors[:-1]))  # each refinement reduces each error
    return errors


@pytest.mark.parametrize("clamp, tip_mass, order", MODE_CASES, ids=[f"{c}-{m}" for c, m, _ in MODE_CASES])
def test_cantilever_frequencies_converge_to_euler_bernoulli(clamp, tip_mass, order):
    modes_convergence(clamp, tip_mass, order, [8, 16, 32])


@pytest.mark.slow
@pytest.mark.parametrize("clamp, tip_mass, order", MODE_CASES[:2], ids=[f"{c}-{m}" for c, m, _ in MODE_CASES[:2]])
def test_cantilever_frequencies_converge_fine(clamp, tip_mass, order):
    modes_convergence(clamp, tip_mass, order, [16, 32, 64])


def test_beam_roots_are_the_published_ones():
    """beta_n L of the clamped-free beam (e.g. Blevins, Formulas for natural frequency and
    mode shape, table 8-1): 1.87510407, 4.69409113, 7.85475744."""
    assert beam_roots(3) == pytest.approx([1.87510407, 4.69409113, 7.85475744], abs=1e-8)


# =====================================================================================
# 5. Large-deflection cantilever under a tip force (elastica)
# =====================================================================================

# Inextensible elastica, cantilever with a vertical tip load: (P L^2 / EI, vertical tip
# deflection / L, horizontal tip displacement / L, tip angle in rad), as tabulated by
# K. Mattiasson, "Numerical results from large deflection beam and frame problems analysed
# by means of elliptic integrals", Int. J. Numer. Meth. Engng 17 (1981) 145-153 (Table I),
# which tabulates Bisshopp & Drucker's elliptic-integral solution (Quart. Appl. Math. 3
# (1945) 272-275) to five digits.
PUBLISHED_ELASTICA = [
    (1.0, 0.30172, 0.05643, 0.46135),
    (2.0, 0.49346, 0.16064, 0.78175),
    (3.0, 0.60325, 0.25442, 0.98602),
    (4.0, 0.66996, 0.32894, 1.12124),
    (5.0, 0.71379, 0.38763, 1.21537),
]


def test_elastica_shooting_reproduces_the_published_table():
    for alpha, vertical, horizontal, angle in PUBLISHED_ELASTICA:
        v, u, phi = elastica_tip(alpha)
        # five decimals printed: half a unit of the last place
        assert v == pytest.approx(vertical, abs=5e-6)
        assert u == pytest.approx(horizontal, abs=5e-6)
        assert phi == pytest.approx(angle, abs=5e-6)
    # the shooting's own error: halving its step changes nothing at 1e-12
    assert elastica_tip(5.0, steps=1000)[0] == pytest.approx(elastica_tip(5.0)[0], abs=1e-12)


def elastica_convergence(alpha, clamp, sizes):
    EA = 1000.0
    vertical, horizontal, _ = elastica_tip(alpha, EA)
    errors = []
    for N in sizes:
        ds = simulate(elastica_text(N), [f"parameters.load_parameter={alpha}", *CLAMPS[clamp]])
        tip = point_index(ds, f"p{N}")
        x, y = ds.x.values[-1, tip], ds.y.values[-1, tip]
        assert float(ds.kinetic_energy[-1]) < 1e-20  # relaxed (every mode damped at least ~ exp(-2.5 t), 13 s)
        # the engine against the discrete chain's exact equilibrium (Newton): round-off
        # and the relaxation's residual, ~1e-13 L
        chain_x, chain_y = chain_tip_equilibrium(N, alpha, clamp, EA)
        assert (x, y) == pytest.approx((chain_x, chain_y), abs=1e-10)
        errors.append((-y / vertical - 1, (1 - x) / horizontal - 1))
    errors = np.array(errors)
    expected = 2 if clamp == "half_segment_joint" else 1
    for column in range(2):
        fitted = observed_order(1 / np.array(sizes), errors[:, column])
        # as for the buckling load: within 0.15 of the order (measured 0.93-1.05, 1.97-2.03)
        assert fitted == pytest.approx(expected, abs=0.15), errors
    return errors


ELASTICA_CASES = [(alpha, clamp) for alpha in (1.0, 2.0, 5.0) for clamp in CLAMPS]


@pytest.mark.parametrize("alpha, clamp", ELASTICA_CASES, ids=[f"PL2EI={a:g}-{c}" for a, c in ELASTICA_CASES])
def test_large_deflection_converges_to_the_elastica(alpha, clamp):
    errors = elastica_convergence(alpha, clamp, [4, 8, 16])
    if clamp == "half_segment_joint":
        # and the simulated chain is near the published (inextensible) value: within its
        # discretisation error, estimated from the last refinement (second order: the
        # N = 16 error is a third of the change from N = 8; 1.5x for the O(1/N) correction),
        # plus the extensibility's effect (strain P / EA <= 0.5 %), from the shooting
        v_published = next(row[1] for row in PUBLISHED_ELASTICA if row[0] == alpha)
        v_extensible = elastica_tip(alpha, 1000.0)[0]
        v8, v16 = (1 + errors[1:, 0]) * v_extensible
        discretisation = 1.5 * abs(v16 - v8) / 3
        assert abs(v16 - v_published) < discretisation + 1.5 * abs(v_extensible - v_published)


def test_extensible_elastica_tends_to_the_published_inextensible_one():
    """The axial strain P sin(phi) / EA shifts the tip at first order in 1 / EA."""
    inextensible = elastica_tip(2.0)[0]  # checked against the table above
    shifts = [elastica_tip(2.0, EA)[0] - inextensible for EA in (1e3, 1e4, 1e5)]
    assert observed_order([1e-3, 1e-4, 1e-5], shifts) == pytest.approx(1.0, abs=0.05)


@pytest.mark.slow
@pytest.mark.parametrize("alpha, clamp", [(5.0, c) for c in CLAMPS], ids=list(CLAMPS))
def test_large_deflection_converges_fine(alpha, clamp):
    elastica_convergence(alpha, clamp, [16, 32, 64])


# =====================================================================================
# 6. Normal modes of a 1D chain: the dispersion relation
# =====================================================================================


def rk4_growth(z):
    return 1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24


def chain_mode_frequencies(omega_h: float, n: int = 8):
    """Measured frequency of each mode q = 1 ... n of the fixed-fixed chain: the modal
    coordinate Q_q = sum_j sin(q j pi / (n + 1)) u_j and its rate, as the phase of
    Q - i Qdot / omega_q (which turns at exactly omega_q in the continuous system and by
    exactly arg R(i omega_q h) per step under RK4), fitted by a straight line in t."""
    ds = simulate(VERIFICATION / "chain_modes.yaml", [f"parameters.omega_h={omega_h}"])
    a, m, k = 0.1, 0.01, 1.0
    t = ds.time.values
    h = t[1] - t[0]
    assert np.allclose(np.diff(t), h, rtol=1e-9)  # whole steps only
    j = np.arange(1, n + 1)
    u = ds.x.values[:, 1 : n + 1] - a * j
    v = ds.vx.values[:, 1 : n + 1]
    measured, exact = [], []
    for q in range(1, n + 1):
        shape = np.sin(q * j * math.pi / (n + 1))
        omega = 2 * math.sqrt(k / m) * math.sin(q * math.pi / (2 * (n + 1)))  # q a = q pi / (n + 1)
        phase = np.unwrap(np.arctan2(-(v @ shape) / omega, u @ shape))
        measured.append(np.polyfit(t, phase, 1)[0])
        exact.append(omega)
    return np.array(measured), np.array(exact), h


def test_chain_modes_follow_the_dispersion_relation():
    """omega = 2 sqrt(k/m) sin(q a / 2) is exact for the discrete chain; the engine's
    frequencies differ from it only by RK4's phase error, exactly arg R(i omega h) / h
    (to round-off), which is -(omega h)^4 / 120 relative and falls at order 4 in h."""
    steps, errors = [], []
    for omega_h in (0.4, 0.2, 0.1):
        measured, exact, h = chain_mode_frequencies(omega_h)
        discrete = np.angle(rk4_growth(1j * exact * h)) / h
        # round-off over 800 steps of a phase ~ 300 rad: ~1e-13 relative
        assert measured == pytest.approx(discrete, rel=1e-10)
        # the leading term of the phase error; the next, +(omega h)^6 / 336, is smaller by
        # 0.36 (omega h)^2; 1e-10 for the round-off, as above
        leading = -((exact * h) ** 4) / 120
        assert np.all(np.abs(measured / exact - 1 - leading) < 0.4 * (exact * h) ** 2 * np.abs(leading) + 1e-10)
        steps.append(h)
        errors.append(measured / exact - 1)
    errors = np.array(errors)
    for q in range(errors.shape[1]):
        assert observed_order(steps, errors[:, q]) == pytest.approx(4.0, abs=0.1)


# =====================================================================================
# 7. Energy balance on a damped, loaded, nonlinear, support-driven scene
# =====================================================================================

ENERGY = VERIFICATION / "energy_balance.yaml"


def balance_residual(ds) -> np.ndarray:
    """kinetic + elastic + dissipated - load work - support work, minus its value at t = 0."""
    residual = (
        ds.kinetic_energy.values
        + ds.elastic_energy.values
        + ds.damping_dissipation.values
        - ds.load_work.values
        - ds.support_work.values
    )
    return residual - residual[0]


def test_energy_balance_scene_is_nonlinear_and_every_term_works():
    ds = simulate(ENERGY)
    scale = float(np.abs(ds.load_work.values).max())
    for name in ("kinetic_energy", "elastic_energy", "damping_dissipation", "support_work"):
        assert np.abs(ds[name].values).max() > 0.1 * scale, name
    assert ds.y.values[:, -1].min() < -0.5  # large deflection: the tip falls below half the length
    # the hardening term of the joints is a sizeable part of their moment: hardening phi^2
    assert 10.0 * np.abs(ds.rotation.values).max() ** 2 > 0.2


@pytest.mark.parametrize("method, order, base", [("rk4", 4, 0.25), ("heun", 2, 0.12)])
def test_energy_balance_closes_at_the_method_order(method, order, base):
    """The work integrals are integrated with the motion by the same method, so the balance
    closes to O(h^p); on smooth problems it is often better (measured 4.4-4.9 for RK4, 3.1
    for Heun, as in test_dynamics): assert at least p - 0.3 and at most p + 1.5."""
    fractions = [base / 2**i for i in range(3)]
    residuals = []
    for f in fractions:
        ds = simulate(
            ENERGY,
            [f"solver.method={method}", f"parameters.step_fraction={f}", f"output.every={int(round(4 * base / f))}"],
        )
        residuals.append(float(np.abs(balance_residual(ds)).max()))
    fitted = observed_order(fractions, residuals)
    assert order - 0.3 < fitted < order + 1.5, residuals
    assert residuals[-1] < 1e-5 * float(np.abs(ds.load_work.values).max())
