"""A slow, obvious reference implementation of the FyDiK2D right-hand side.

Written from /work/shared/design/MODEL.md, not from the engine: plain Python loops over
the elements, numpy's arctan2 for angles, laws evaluated by their defining formulas and
energies integrated by quadrature (exact for the laws concerned). It reads the compiled
arrays (`CompiledScene.scene`, layout documented in fydik_cli/engine/scene.py and
fydik_cli/engine/codes.py) only to know *what* the model contains, so that its results
can be compared with the numba engine element by element.

Also here: a generator of random networks (scenario dicts) shared by the oracle and the
law tests.
"""

from __future__ import annotations

import math

import numpy as np

from fydik_cli.engine import codes

TWO_PI = 2.0 * np.pi


# --- laws --------------------------------------------------------------------------------


def _unpack_law(kind, pool, start):
    """The parameters of one law, decoded from the flat pool (codes.py docstring)."""
    start = int(start)
    if kind == codes.LINEAR:
        return {"k": pool[start]}
    if kind == codes.ASYMMETRIC_LINEAR:
        return {"k_tension": pool[start], "k_compression": pool[start + 1]}
    if kind == codes.POLYNOMIAL:
        n = int(pool[start])
        return {"coefficients": list(pool[start + 1 : start + 1 + n])}
    if kind == codes.TABLE:
        n = int(pool[start])
        return {
            "x": np.array(pool[start + 2 : start + 2 + n]),
            "y": np.array(pool[start + 2 + n : start + 2 + 2 * n]),
            "constant": pool[start + 1] != 0.0,
        }
    if kind in (codes.TENSION_ONLY, codes.COMPRESSION_ONLY):
        return {"k": pool[start], "gap": pool[start + 1]}
    if kind in (codes.BRITTLE, codes.SOFTENING, codes.PLASTIC):
        return {"k": pool[start]}  # the elastic stiffness (the rest is engine/history.py's)
    raise ValueError(f"unknown law kind {kind}")


def _table(p, x):
    xs, ys = p["x"], p["y"]
    if xs[0] <= x <= xs[-1] or p["constant"]:
        return float(np.interp(x, xs, ys))  # np.interp holds the end values outside
    if x < xs[0]:
        return float(ys[0] + (ys[1] - ys[0]) / (xs[1] - xs[0]) * (x - xs[0]))
    return float(ys[-1] + (ys[-1] - ys[-2]) / (xs[-1] - xs[-2]) * (x - xs[-1]))


def law(kind, pool, start, x):
    """F(x) of a law (or M(x)), from its defining formula."""
    p = _unpack_law(kind, pool, start)
    if kind == codes.LINEAR:
        return p["k"] * x
    if kind == codes.ASYMMETRIC_LINEAR:
        return (p["k_tension"] if x > 0 else p["k_compression"]) * x
    if kind == codes.POLYNOMIAL:
        return sum(c * x**m for m, c in enumerate(p["coefficients"]))
    return _table(p, x)


def law_slope(kind, pool, start, x):
    """The stiffness the stable-step estimate uses at x (MODEL.md): dF/dx of a smooth law,
    the stiffest branch of a law with branches (a step may cross the kink or close the gap;
    damage and plasticity only soften), at a table's knot the steeper of its two segments."""
    p = _unpack_law(kind, pool, start)
    if kind == codes.ASYMMETRIC_LINEAR:
        return max(p["k_tension"], p["k_compression"])
    if kind == codes.POLYNOMIAL:
        return sum(m * c * x ** (m - 1) for m, c in enumerate(p["coefficients"]) if m > 0)
    if kind == codes.TABLE:
        xs, ys = p["x"], p["y"]
        slopes = list(np.diff(ys) / np.diff(xs))
        outside = [0.0, 0.0] if p["constant"] else [slopes[0], slopes[-1]]
        pieces = [outside[0], *slopes, outside[1]]  # piece m lies between knots m - 1 and m
        touching = [m for m in range(len(pieces)) if (m == 0 or xs[m - 1] <= x) and (m == len(xs) or x <= xs[m])]
        return max(pieces[m] for m in touching)
    return p["k"]  # linear, tension_only, compression_only, brittle, softening, plastic


_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(16)  # exact for degree <= 31


def law_energy(kind, pool, start, x):
    """E(x) = integral of the law from 0 to x, by quadrature.

    Piecewise-linear laws: the trapezoid rule over every kink between 0 and x (exact).
    Polynomials: 16-point Gauss-Legendre (exact up to degree 31; the format allows 15).
    """
    if x == 0.0:
        return 0.0
    a, b = min(0.0, x), max(0.0, x)
    sign = 1.0 if x > 0 else -1.0
    if kind == codes.POLYNOMIAL:
        nodes = 0.5 * (b - a) * _GAUSS_X + 0.5 * (a + b)
        return sign * 0.5 * (b - a) * sum(w * law(kind, pool, start, u) for w, u in zip(_GAUSS_W, nodes))
    kinks = [a, b, 0.0]
    if kind == codes.TABLE:
        kinks += list(_unpack_law(kind, pool, start)["x"])
    breaks = sorted(u for u in set(kinks) if a <= u <= b)
    values = [law(kind, pool, start, u) for u in breaks]
    total = sum(0.5 * (values[m] + values[m + 1]) * (breaks[m + 1] - breaks[m]) for m in range(len(breaks) - 1))
    return sign * total


# --- time functions ------------------------------------------------------------------------


def time_function(kind, pool, start, t):
    """(f, f', f'') of a time function at t, from its defining formula."""
    if kind == codes.NO_TIME_FUNCTION:
        return 0.0, 0.0, 0.0
    start = int(start)
    if kind == codes.T_CONSTANT:
        return pool[start], 0.0, 0.0
    if kind == codes.T_RAMP:
        begin, duration, amplitude = pool[start : start + 3]
        if t < begin:
            return 0.0, 0.0, 0.0
        if t > begin + duration:
            return amplitude, 0.0, 0.0
        return amplitude * (t - begin) / duration, amplitude / duration, 0.0
    if kind == codes.T_HARMONIC:
        omega, amplitude, phase, offset = pool[start : start + 4]
        arg = omega * t + phase
        return (offset + amplitude * np.sin(arg), amplitude * omega * np.cos(arg), -amplitude * omega**2 * np.sin(arg))
    if kind == codes.T_TABLE:
        n = int(pool[start])
        ts, vs = np.array(pool[start + 1 : start + 1 + n]), np.array(pool[start + 1 + n : start + 1 + 2 * n])
        value = float(np.interp(t, ts, vs))
        if t < ts[0] or t > ts[-1]:
            return value, 0.0, 0.0
        m = min(max(int(np.searchsorted(ts, t, side="right")) - 1, 0), n - 2)
        return value, (vs[m + 1] - vs[m]) / (ts[m + 1] - ts[m]), 0.0
    raise ValueError(f"unknown time function kind {kind}")


def _tf(sc, index, t):
    if index < 0:
        return 0.0, 0.0, 0.0
    return time_function(sc.tf_kind[index], sc.tf_pool, sc.tf_start[index], t)


# --- angles --------------------------------------------------------------------------------


def limited_angle(dx, dy):
    """Direction angle of (dx, dy) in [0, 2π)."""
    theta = float(np.arctan2(dy, dx))
    return theta + TWO_PI if theta < 0 else theta


def wrap_change(d):
    """An angle change wrapped into (−π, π]."""
    return np.pi - (np.pi - d) % TWO_PI


def accumulated_angle(previous, dx, dy):
    """MODEL.md: take the direction angle in [0, 2π), the change since the previous
    update (whose limited angle is `previous` mod 2π), wrap the change into (−π, π] and
    add it to the previous accumulated angle."""
    return previous + wrap_change(limited_angle(dx, dy) - previous % TWO_PI)


def _bend(sc, r, x, y, committed):
    """(phi_ijk, its rest angle) of rotational spring r, from the model's definition.

    phi_ijk = angle(j→k) − angle(i→j) from the two springs' direction angles (limited to
    [0, 2π), + π for a spring declared the other way round). That is phi modulo 2π; the
    accumulated value is the one nearest the committed rotation of the last accepted
    state (MODEL.md's accumulation, which assumes less than π of change per update)."""
    i, j, k = int(sc.rot_i[r]), int(sc.rot_j[r]), int(sc.rot_k[r])
    s1, s2 = int(sc.rot_spring1[r]), int(sc.rot_spring2[r])
    a1, b1 = int(sc.spring_i[s1]), int(sc.spring_j[s1])
    a2, b2 = int(sc.spring_i[s2]), int(sc.spring_j[s2])
    assert {a1, b1} == {i, j} and {a2, b2} == {j, k}, "rotational spring does not join its springs"
    flip1, flip2 = a1 == j, b2 == j  # declared j->i, or k->j: seen from the other end, angle + π
    phi1 = limited_angle(x[b1] - x[a1], y[b1] - y[a1]) + np.pi * flip1
    phi2 = limited_angle(x[b2] - x[a2], y[b2] - y[a2]) + np.pi * flip2
    phi = committed[r] + wrap_change(phi2 - phi1 - committed[r])
    return phi, sc.rot_rest[r]


# --- the right-hand side ---------------------------------------------------------------------


def impose(sc, t, state):
    """A copy of state with the prescribed values at t (MODEL.md step 4)."""
    s = np.array(state, dtype=float)
    n = len(sc.mass)
    for p in range(len(sc.presc_point)):
        f, f1, _ = _tf(sc, int(sc.presc_tf[p]), t)
        i, axis = int(sc.presc_point[p]), int(sc.presc_axis[p])
        pos, vel = axis * n + i, (2 + axis) * n + i
        if sc.presc_velocity[p]:
            s[vel] = sc.presc_base[p] + f  # prescribed velocity itself
        else:
            s[pos] = sc.presc_base[p] + f  # x = x0 + u(t)
            s[vel] = f1  # vx = u'(t)
    return s


def rhs(sc, t, state, committed):
    """The derivative of the state at time t, per MODEL.md.

    Returns a dict: `state` (with the prescriptions imposed), `deriv` (same layout;
    last three: dissipation rate, load power, support power), `force` (n×2 resultants),
    `scale` (per point: the sum of the magnitudes of every force that acts on it, the
    natural yardstick for round-off), `aux_scale` (the same for the three rates) and
    `reaction` (2×n: the supports' force on each point, x then y; 0 on a free axis).
    """
    n = len(sc.mass)
    s = impose(sc, t, state)
    x, y, vx, vy = s[0:n], s[n : 2 * n], s[2 * n : 3 * n], s[3 * n : 4 * n]
    force = np.zeros((n, 2))
    scale = np.zeros(n)

    def add(i, f):
        force[i] += f
        scale[i] += math.hypot(*f)

    # 1. loads (gravity and constant loads are folded into constant_fx/fy by the compiler)
    load_power = load_scale = 0.0
    for i in range(n):
        f = np.array([sc.constant_fx[i], sc.constant_fy[i]])
        add(i, f)
        load_power += f @ [vx[i], vy[i]]
        load_scale += abs(f[0] * vx[i]) + abs(f[1] * vy[i])
    for q in range(len(sc.load_point)):
        factor = _tf(sc, int(sc.load_tf[q]), t)[0]
        i = int(sc.load_point[q])
        f = factor * np.array([sc.load_fx[q], sc.load_fy[q]])
        add(i, f)
        load_power += f @ [vx[i], vy[i]]
        load_scale += abs(f[0] * vx[i]) + abs(f[1] * vy[i])

    # damping: F = -c m v (1 + c2|v| + c3|v|^2), isotropic or per component; the
    # compiler lists linear damping (c2 = c3 = 0) apart, with c·m
    dissipation = dissipation_scale = 0.0
    damped = [(int(i), sc.linear_damp_cm[i] / sc.mass[i], 0.0, 0.0, False) for i in np.flatnonzero(sc.linear_damp_cm)]
    damped += [
        (int(i), c, c2, c3, bool(pc))
        for i, c, c2, c3, pc in zip(sc.damp_point, sc.damp_c, sc.damp_c2, sc.damp_c3, sc.damp_per_component)
    ]
    for i, c, c2, c3, per_component in damped:
        m = sc.mass[i]
        v = np.array([vx[i], vy[i]])
        if per_component:
            f = np.array([-c * m * u * (1 + c2 * abs(u) + c3 * u**2) for u in v])
        else:
            speed = np.linalg.norm(v)
            f = -c * m * v * (1 + c2 * speed + c3 * speed**2)
        add(i, f)
        dissipation -= f @ v
        dissipation_scale += abs(f @ v)

    # 2.-3. translational springs: positive F (tension) pulls point 1 toward point 2
    for s_ in range(len(sc.spring_i)):
        i, j = int(sc.spring_i[s_]), int(sc.spring_j[s_])
        length = np.hypot(x[j] - x[i], y[j] - y[i])
        unit = np.array([x[j] - x[i], y[j] - y[i]]) / length
        f = law(sc.spring_law[s_], sc.law_pool, sc.spring_start[s_], length - sc.spring_rest[s_])
        add(i, f * unit)
        add(j, -f * unit)

    # rotational springs: two couples perpendicular to the springs
    for r in range(len(sc.rot_i)):
        i, j, k = int(sc.rot_i[r]), int(sc.rot_j[r]), int(sc.rot_k[r])
        phi, rest = _bend(sc, r, x, y, committed)
        moment = law(sc.rot_law[r], sc.law_pool, sc.rot_start[r], phi - rest)
        l1 = np.hypot(x[j] - x[i], y[j] - y[i])
        l2 = np.hypot(x[k] - x[j], y[k] - y[j])
        c1, s1 = (x[j] - x[i]) / l1, (y[j] - y[i]) / l1
        c2, s2 = (x[k] - x[j]) / l2, (y[k] - y[j]) / l2
        fi = moment / l1 * np.array([s1, -c1])
        fk = moment / l2 * np.array([s2, -c2])
        add(i, fi)
        add(k, fk)
        add(j, -(fi + fk))

    # 4. accelerations; prescribed variables follow their prescription
    deriv = np.zeros_like(s)
    deriv[0:n], deriv[n : 2 * n] = vx, vy
    deriv[2 * n : 3 * n] = force[:, 0] / sc.mass
    deriv[3 * n : 4 * n] = force[:, 1] / sc.mass
    support_power = support_scale = 0.0
    reaction_field = np.zeros((2, n))
    for p in range(len(sc.presc_point)):
        f, f1, f2 = _tf(sc, int(sc.presc_tf[p]), t)
        i, axis = int(sc.presc_point[p]), int(sc.presc_axis[p])
        if sc.presc_velocity[p]:
            velocity, accel = sc.presc_base[p] + f, f1
        else:
            velocity, accel = f1, f2
            deriv[axis * n + i] = f1
        deriv[(2 + axis) * n + i] = accel
        # the support supplies whatever force makes m·a come out: m·a − (applied force)
        reaction = sc.mass[i] * accel - force[i, axis]
        reaction_field[axis, i] = reaction
        support_power += reaction * velocity
        support_scale += (abs(sc.mass[i] * accel) + scale[i]) * abs(velocity)
    deriv[4 * n + codes.AUX_DISSIPATED] = dissipation
    deriv[4 * n + codes.AUX_LOAD_WORK] = load_power
    deriv[4 * n + codes.AUX_SUPPORT_WORK] = support_power
    aux_scale = np.array([dissipation_scale, load_scale, support_scale])
    return {
        "state": s,
        "deriv": deriv,
        "force": force,
        "scale": scale,
        "aux_scale": aux_scale,
        "reaction": reaction_field,
    }


def energies(sc, state, committed):
    """(kinetic, elastic, sum of |element energies|) of a state: ½mv² and the integrals
    of every law (the last is a yardstick for round-off)."""
    n = len(sc.mass)
    x, y, vx, vy = state[0:n], state[n : 2 * n], state[2 * n : 3 * n], state[3 * n : 4 * n]
    kinetic = sum(0.5 * sc.mass[i] * (vx[i] ** 2 + vy[i] ** 2) for i in range(n))
    terms = []
    for s_ in range(len(sc.spring_i)):
        i, j = int(sc.spring_i[s_]), int(sc.spring_j[s_])
        dl = np.hypot(x[j] - x[i], y[j] - y[i]) - sc.spring_rest[s_]
        terms.append(law_energy(sc.spring_law[s_], sc.law_pool, sc.spring_start[s_], dl))
    for r in range(len(sc.rot_i)):
        phi, rest = _bend(sc, r, x, y, committed)
        terms.append(law_energy(sc.rot_law[r], sc.law_pool, sc.rot_start[r], phi - rest))
    return kinetic, sum(terms), sum(abs(e) for e in terms)


def initial_rotations(data):
    """phi_ijk of each rotational spring at t = 0, as MODEL.md defines it: the springs'
    direction angles in [0, 2π) (+ π seen from the other end), angle(j→k) − angle(i→j)."""
    return np.array([_initial_and_rest(data, rot)[0] for rot in data.get("rotational_springs", [])])


def expected_rest_angles(data):
    """Rest angle of each rotational spring (default, explicit or corrected)."""
    return np.array([_initial_and_rest(data, rot)[1] for rot in data.get("rotational_springs", [])])


def _initial_and_rest(data, rot):
    """(initial phi_ijk, rest angle phi0) of one rotational spring of a scenario dict, from MODEL.md.

    At the first update every spring's accumulated angle is its direction angle in
    [0, 2π) (seen from its second point: + π); phi_ijk = angle(j→k) − angle(i→j). The
    default rest angle is that initial phi_ijk; with correct_angle, a given rest angle
    is moved by the whole turns nearest to the initial phi_ijk when they differ by more than π.
    """
    xy = {p["id"]: (p["x"], p["y"]) for p in data["points"]}
    springs = {s.get("id", f"{s['points'][0]}-{s['points'][1]}"): tuple(s["points"]) for s in data["springs"]}
    by_points = {}
    for sid, pts in springs.items():
        by_points.setdefault(frozenset(pts), sid)
    if "springs" in rot:
        (a1, b1), (a2, b2) = springs[rot["springs"][0]], springs[rot["springs"][1]]
        (j,) = {a1, b1} & {a2, b2}
    else:
        pi_, j, pk = rot["points"]
        a1, b1 = springs[by_points[frozenset((pi_, j))]]
        a2, b2 = springs[by_points[frozenset((j, pk))]]

    def angle_from(a, b, start):
        (xa, ya), (xb, yb) = xy[a], xy[b]
        theta = limited_angle(xb - xa, yb - ya)
        return theta if a == start else theta + np.pi

    i = a1 if b1 == j else b1
    initial = angle_from(a2, b2, j) - angle_from(a1, b1, i)
    rest = rot.get("rest_angle")
    if rest is None:
        rest = initial
    elif rot.get("correct_angle", False) and abs(initial - rest) > np.pi:
        rest = rest + TWO_PI * np.round((initial - rest) / TWO_PI)
    return initial, rest


# --- one example of every law ---------------------------------------------------------------

LAW_EXAMPLES = [
    # (law, intervals of x in [-2, 2] on which F is smooth and law_slope is its dF/dx, bound on |F'''| there)
    ({"type": "linear", "k": 3.0}, [(-2.0, 2.0)], 0.0),
    ({"type": "asymmetric_linear", "k_tension": 2.5, "k_compression": 0.7}, [(0.0, 2.0)], 0.0),
    ({"type": "asymmetric_linear", "k_tension": 0.0, "k_compression": 1.5}, [(-2.0, 0.0)], 0.0),
    (
        {"type": "polynomial", "coefficients": [0.3, -1.2, 0.8, 2.0, -0.5, 0.25]},
        [(-2.0, 2.0)],
        6 * 2.0 + 24 * 0.5 * 2.0 + 60 * 0.25 * 4.0,
    ),  # the sum of m(m-1)(m-2)|c_m| 2^(m-3)
    (
        {"type": "table", "x": [-1.5, -0.4, 0.3, 1.1], "y": [-2.0, -0.5, 0.2, 1.9]},
        [(-2.0, -1.5), (-1.5, -0.4), (-0.4, 0.3), (0.3, 1.1), (1.1, 2.0)],
        0.0,
    ),
    (
        {"type": "table", "x": [-1.0, 0.5, 1.2], "y": [1.0, -0.5, 2.0], "extrapolate": "constant"},
        [(-2.0, -1.0), (-1.0, 0.5), (0.5, 1.2), (1.2, 2.0)],
        0.0,
    ),
    ({"type": "tension_only", "k": 4.0, "gap": 0.3}, [(0.3, 2.0)], 0.0),
    ({"type": "compression_only", "k": 5.0, "gap": 0.2}, [(-2.0, -0.2)], 0.0),
    ({"type": "brittle", "k": 3.0, "tension_limit": 1.0, "compression_limit": 0.8}, [(-0.8, 1.0)], 0.0),
    ({"type": "softening", "k": 2.0, "limit": 0.5, "fracture_energy": 1.0}, [(-2.0, 0.5)], 0.0),
    ({"type": "plastic", "k": 3.0, "yield_force": 1.5, "hardening": 0.5}, [(-0.5, 0.5)], 0.0),
]
"""Every law type, for tests/test_law_slope.py (a new law adds its example here). The
intervals of a law with history are its elastic range from a fresh history."""


# --- random networks -------------------------------------------------------------------


def random_law(rng, scale, x_range):
    """A random law dict of every type; `scale` ~ force per unit x, x_range ~ the x's seen."""
    kind = rng.choice(["linear", "asymmetric_linear", "polynomial", "table", "table"])
    if kind == "linear":
        return {"type": "linear", "k": float(scale * rng.uniform(0.2, 2.0))}
    if kind == "asymmetric_linear":
        return {
            "type": "asymmetric_linear",
            "k_tension": float(scale * rng.uniform(0.0, 2.0)),
            "k_compression": float(scale * rng.uniform(0.0, 2.0)),
        }
    if kind == "polynomial":
        m = int(rng.integers(1, 6))
        return {
            "type": "polynomial",
            "coefficients": [float(scale * x_range * rng.normal() / x_range**q) for q in range(m)],
        }
    m = int(rng.integers(2, 6))
    xs = np.sort(rng.uniform(-x_range, x_range, m))
    xs += np.arange(m) * 1e-3 * x_range  # strictly increasing
    ys = scale * xs * rng.uniform(0.2, 2.0, m) + scale * x_range * 0.1 * rng.normal(size=m)
    return {
        "type": "table",
        "x": [float(v) for v in xs],
        "y": [float(v) for v in ys],
        "extrapolate": str(rng.choice(["linear", "constant"])),
    }


def random_time_function(rng):
    kind = rng.choice(["constant", "ramp", "harmonic", "table"])
    if kind == "constant":
        return {"type": "constant", "value": float(rng.normal())}
    if kind == "ramp":
        return {
            "type": "ramp",
            "duration": float(rng.uniform(0.1, 0.8)),
            "start": float(rng.uniform(0, 0.5)),
            "amplitude": float(rng.normal()),
        }
    if kind == "harmonic":
        return {
            "type": "harmonic",
            "frequency": float(rng.uniform(0.2, 3.0)),
            "amplitude": float(rng.normal()),
            "phase": float(rng.uniform(-3, 3)),
            "offset": float(rng.normal() * 0.1),
        }
    m = int(rng.integers(2, 6))
    times = np.cumsum(rng.uniform(0.05, 0.5, m)) - 0.1
    return {"type": "table", "times": [float(v) for v in times], "values": [float(v) for v in rng.normal(size=m)]}


def random_network(seed, n_points=10, extra_springs=8, n_rot=10, loads=True, damping=True, supports=True):
    """A random scenario dict: points, springs (random orientation and laws), rotational
    springs over random pairs of springs that share a point (random order of the springs,
    given by springs or by points, default or explicit rest angles), damping, gravity,
    loads and prescribed motions."""
    rng = np.random.default_rng(seed)
    pts = []
    while len(pts) < n_points:  # points at least 0.15 apart in a unit box
        cand = rng.uniform(0, 1, 2)
        if all(np.hypot(*(cand - q)) > 0.15 for q in pts):
            pts.append(cand)
    ids = [f"p{m}" for m in range(n_points)]
    points = [
        {
            "id": ids[m],
            "x": float(p[0]),
            "y": float(p[1]),
            "mass": float(rng.uniform(0.2, 3.0)),
            "velocity": [float(v) for v in rng.normal(size=2)],
        }
        for m, p in enumerate(pts)
    ]
    pairs = set()
    for m in range(1, n_points):  # a random spanning tree, then extra edges
        pairs.add(frozenset((m, int(rng.integers(0, m)))))
    while len(pairs) < n_points - 1 + extra_springs:
        a, b = rng.choice(n_points, 2, replace=False)
        pairs.add(frozenset((int(a), int(b))))
    parameters = {"EA": 2.0e4, "L": 0.5, "k_axial": "EA / L"}
    functions = {"axial": {"type": "linear", "k": "k_axial"}, "soft": random_law(rng, 1e3, 0.02)}
    springs = []
    for m, pair in enumerate(sorted(pairs, key=sorted)):
        a, b = sorted(pair)
        if rng.random() < 0.5:
            a, b = b, a
        spring = {"id": f"s{m}", "points": [ids[a], ids[b]]}
        choice = rng.random()
        spring["function"] = (
            "axial"
            if choice < 0.15
            else "soft"
            if choice < 0.3
            else random_law(rng, float(rng.uniform(1e2, 1e4)), 0.02)
        )
        if rng.random() < 0.3:
            spring["rest_length"] = float(np.hypot(*(pts[a] - pts[b])) * rng.uniform(0.95, 1.05))
        springs.append(spring)
    # rotational springs over pairs of springs with exactly one shared point
    candidates = [
        (p, q)
        for p in range(len(springs))
        for q in range(p + 1, len(springs))
        if len(set(springs[p]["points"]) & set(springs[q]["points"])) == 1
    ]
    chosen = rng.choice(len(candidates), min(n_rot, len(candidates)), replace=False) if candidates else []
    rotational = []
    for c in chosen:
        p, q = candidates[int(c)]
        if rng.random() < 0.5:
            p, q = q, p
        rot = {"function": random_law(rng, float(rng.uniform(1.0, 50.0)), 0.3)}
        if rng.random() < 0.3:  # by points i, j, k
            (j,) = set(springs[p]["points"]) & set(springs[q]["points"])
            i = next(v for v in springs[p]["points"] if v != j)
            k = next(v for v in springs[q]["points"] if v != j)
            rot["points"] = [i, j, k]
        else:
            rot["springs"] = [springs[p]["id"], springs[q]["id"]]
        choice = rng.random()
        if choice < 0.35:
            rot["rest_angle"] = float(rng.uniform(-7.0, 7.0))
            rot["correct_angle"] = True
        elif choice < 0.5:
            rot["rest_angle"] = float(rng.uniform(-1.0, 1.0))
        rotational.append(rot)
    data = {
        "name": f"random-{seed}",
        "parameters": parameters,
        "functions": functions,
        "points": points,
        "springs": springs,
        "rotational_springs": rotational,
        "solver": {"method": "rk4", "step": 1.0e-4, "end_time": 0.01},
    }
    if loads:
        data["gravity"] = [float(v) for v in rng.normal(size=2) * 5]
        data["loads"] = []
        for _ in range(6):
            load = {"point": ids[int(rng.integers(n_points))], "force": [float(v) for v in rng.normal(size=2) * 20]}
            if rng.random() < 0.7:
                load["time"] = random_time_function(rng)
            data["loads"].append(load)
    if damping:
        data["damping"] = {"c": 0.3}
        # every kind at least once: per component, isotropic, switched off, the default
        kinds = rng.permutation([m % 4 for m in range(n_points)])
        for point, kind in zip(points, kinds):
            c, c2, c3 = (float(v) for v in rng.uniform(0, 1, 3) * [2, 1, 1])
            if kind == 0:
                point["damping"] = {"c": c, "c2": c2, "c3": c3, "mode": "per_component"}
            elif kind == 1:
                point["damping"] = {"c": c, "c2": c2, "c3": c3}
            elif kind == 2:
                point["damping"] = {"c": 0.0}
    if supports:
        options = [
            {"fixed": ["x", "y"]},
            {"fixed": ["x"]},
            {"fixed": ["vy"]},
            {"fixed": ["vx", "vy"]},
            {"prescribed": {"x": None}},
            {"prescribed": {"y": None}},
            {"prescribed": {"vx": None}},
            {"prescribed": {"x": None, "vy": None}},
            {"prescribed": {"vy": None}, "fixed": ["x"]},
        ]
        for m in rng.choice(n_points, 5, replace=False):
            option = options[int(rng.integers(len(options)))]
            point = points[int(m)]
            if "fixed" in option:
                point["fixed"] = list(option["fixed"])
            if "prescribed" in option:
                point["prescribed"] = {var: random_time_function(rng) for var in option["prescribed"]}
    return data
