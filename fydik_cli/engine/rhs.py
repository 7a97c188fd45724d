"""The right-hand side ("update" of MODEL.md) and the per-frame measurements.

State layout: x[0:n], y[n:2n], vx[2n:3n], vy[3n:4n], then N_AUX energy integrals
(dissipated by damping, work of loads, work of supports), integrated with the motion
so that the energy balance closes to the method's own order.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .atan2 import atan2
from .codes import AUX_DISSIPATED, AUX_LOAD_WORK, AUX_SUPPORT_WORK, HISTORY, OK, PLASTIC
from .contact import add_contact_forces, contact_measure, refresh
from .history import ACTIVE, BROKEN, S0, S1, damage, dissipated_energy, response, stored_energy
from .jit import inlined, internal, kernel
from .laws import law_energy, law_value, time_value
from .pressure import add_pressure_forces

TWO_PI = 2.0 * math.pi
INV_TWO_PI = 1.0 / TWO_PI


@njit(cache=True, error_model="numpy", inline="always")
def wrap(angle):
    """Angle wrapped into [−π, π] (to the nearest whole turn; the halfway case cannot occur
    for a step that turns a bend by less than π)."""
    return angle - TWO_PI * np.rint(angle * INV_TWO_PI)


@njit(cache=True, error_model="numpy", inline="always")
def impose(sc, t, state):
    """Overwrite prescribed state variables with their values at time t."""
    n = sc.mass.size
    points, axes, velocity, tfs, base = sc.presc_point, sc.presc_axis, sc.presc_velocity, sc.presc_tf, sc.presc_base
    for p in range(points.size):
        tf = tfs[p]
        i, axis = points[p], axes[p]
        if tf < 0:  # held at a constant value (a support): no time function to evaluate
            if velocity[p]:
                state[(2 + axis) * n + i] = base[p]
            else:
                state[axis * n + i] = base[p]
                state[(2 + axis) * n + i] = 0.0
            continue
        f, f1, _ = time_value(sc.tf_kind[tf], sc.tf_pool, sc.tf_start[tf], t)
        if velocity[p]:
            state[(2 + axis) * n + i] = base[p] + f
        else:
            state[axis * n + i] = base[p] + f
            state[(2 + axis) * n + i] = f1


@njit(cache=True, error_model="numpy", inline="always")
def bend(x, y, i, j, k, committed):
    """Vectors u = i→j, w = j→k and the accumulated rotation phi = angle(w) − angle(u).

    atan2(u × w, u · w) gives phi modulo 2π; the committed value (the accepted state's)
    picks the branch: phi = committed + the wrapped change since. This is MODEL.md's
    accumulated spring angles, tracked per bend: it only assumes the bend (not each
    spring) turns by less than π per step, and needs one atan2 per rotational spring."""
    ux, uy = x[j] - x[i], y[j] - y[i]
    wx, wy = x[k] - x[j], y[k] - y[j]
    relative = math.atan2(ux * wy - uy * wx, ux * wx + uy * wy)
    return committed + wrap(relative - committed), ux, uy, wx, wy


@njit(cache=True, error_model="numpy", inline="always")
def add_damping(sc, vx, vy, fx, fy):
    """F = −c m v (1 + c2 |v| + c3 |v|²), isotropic or per component; returns the dissipated power."""
    dissipation = 0.0
    for d in range(sc.damp_point.size):
        i = sc.damp_point[d]
        u, v = vx[i], vy[i]
        cm = sc.damp_c[d] * sc.mass[i]
        c2, c3 = sc.damp_c2[d], sc.damp_c3[d]
        if sc.damp_per_component[d]:
            gx = cm * (1.0 + c2 * abs(u) + c3 * u * u)
            gy = cm * (1.0 + c2 * abs(v) + c3 * v * v)
        else:
            speed = math.sqrt(u * u + v * v)
            gx = gy = cm * (1.0 + c2 * speed + c3 * speed * speed)
        fx[i] -= gx * u
        fy[i] -= gy * v
        dissipation += gx * u * u + gy * v * v
    return dissipation


# The element loops. Linear springs and bends have their own loops over contiguous
# copies of their data (compile.py): a law dispatch in the loop costs 2–4x their time.
# Each loop does part c of `parts` of its list (the serial engine: part 0 of 1), so the
# parallel engine runs the same code on its chunks.


@njit(cache=True, error_model="numpy", inline="always")
def part(count, c, parts):
    """Range of the c-th of `parts` contiguous parts of `count` items."""
    return count * c // parts, count * (c + 1) // parts


@njit(cache=True, error_model="numpy", inline="always")
def add_pair(i, j, gx, gy, fx, fy):
    """A spring's force (gx, gy) on point i and its reaction on point j."""
    fx[i] += gx
    fy[i] += gy
    fx[j] -= gx
    fy[j] -= gy


@njit(cache=True, error_model="numpy", inline="always")
def add_linear_spring_forces(sc, x, y, fx, fy, c=0, parts=1):
    """F = k (l − l0) along each linear spring; returns OK or 1 + a degenerate spring
    (codes.py: shorter than sqrt(degenerate_length2), tested on the squared length)."""
    status = OK
    si, sj, k, rest = sc.linear_spring_i, sc.linear_spring_j, sc.linear_spring_k, sc.linear_spring_rest
    limit2 = sc.degenerate_length2
    lo, hi = part(si.size, c, parts)
    for q in range(lo, hi):
        i, j = si[q], sj[q]
        dx, dy = x[j] - x[i], y[j] - y[i]
        length2 = dx * dx + dy * dy
        if length2 <= limit2:  # (not NaN: a non-finite state is reported as such after the step)
            status = 1 + sc.linear_spring[q]
        length = math.sqrt(length2)
        f = k[q] * (length - rest[q]) / length
        add_pair(i, j, f * dx, f * dy, fx, fy)
    return status


@njit(cache=True, error_model="numpy", inline="always")
def degenerate(length2, limit2, force):
    """A spring of a nonlinear or history law is degenerate when its squared length is at
    most limit2 and it carries a force (a slack cable may pass through any length), or when
    it has no length at all (codes.py). A NaN length is not: the state is non-finite, and
    reported as such after the step."""
    return length2 <= 0.0 or (length2 <= limit2 and force != 0.0)


@njit(cache=True, error_model="numpy", inline="always")
def add_spring_forces(sc, x, y, fx, fy, c=0, parts=1):
    """Springs with any other law."""
    status = OK
    lo, hi = part(sc.nonlinear_spring.size, c, parts)
    for q in range(lo, hi):
        s = sc.nonlinear_spring[q]
        i, j = sc.spring_i[s], sc.spring_j[s]
        dx, dy = x[j] - x[i], y[j] - y[i]
        length2 = dx * dx + dy * dy
        length = math.sqrt(length2)
        force = law_value(sc.spring_law[s], sc.law_pool, sc.spring_start[s], length - sc.spring_rest[s])
        if degenerate(length2, sc.degenerate_length2, force):
            status = 1 + s
        f = force / length
        add_pair(i, j, f * dx, f * dy, fx, fy)
    return status


@njit(cache=True, error_model="numpy", inline="always")
def add_couples(i, j, k, moment, ux, uy, wx, wy, fx, fy):
    """The moment as two couples M/l perpendicular to the springs i–j and j–k."""
    a = moment / (ux * ux + uy * uy)
    b = moment / (wx * wx + wy * wy)
    fx[i] += a * uy
    fy[i] -= a * ux
    fx[k] += b * wy
    fy[k] -= b * wx
    fx[j] -= a * uy + b * wy
    fy[j] += a * ux + b * wx


@njit(cache=True, error_model="numpy", inline="always")
def add_linear_bend_forces(sc, x, y, committed, angles, fx, fy, c=0, parts=1):
    """M = k (phi − phi0) for each linear rotational spring, in three passes so that the
    angles (the costly part) are computed by a loop that vectorises: gather the cross and
    dot products, then the angles and moments (atan2.py; no gather, no scatter), then
    scatter the couples. sc.rot_scratch (3, n_linear_rot) holds what passes between them."""
    ri, rj, rk = sc.linear_rot_i, sc.linear_rot_j, sc.linear_rot_k_point
    stiffness, rest, index = sc.linear_rot_k, sc.linear_rot_rest, sc.linear_rot
    first, second, last = sc.rot_scratch[0], sc.rot_scratch[1], sc.rot_scratch[2]
    lo, hi = part(index.size, c, parts)
    for q in range(lo, hi):
        i, j, k = ri[q], rj[q], rk[q]
        ux, uy = x[j] - x[i], y[j] - y[i]
        wx, wy = x[k] - x[j], y[k] - y[j]
        first[q] = ux * wy - uy * wx
        second[q] = ux * wx + uy * wy
        last[q] = committed[index[q]]
    for q in range(lo, hi):
        # phi = the committed rotation + the change since, wrapped (as `bend`)
        previous = last[q]
        phi = previous + wrap(atan2(first[q], second[q]) - previous)
        first[q] = phi
        second[q] = stiffness[q] * (phi - rest[q])
    for q in range(lo, hi):
        i, j, k = ri[q], rj[q], rk[q]
        angles[index[q]] = first[q]
        ux, uy = x[j] - x[i], y[j] - y[i]
        wx, wy = x[k] - x[j], y[k] - y[j]
        add_couples(i, j, k, second[q], ux, uy, wx, wy, fx, fy)


@njit(cache=True, error_model="numpy", inline="always")
def add_bend_forces(sc, x, y, committed, angles, fx, fy, c=0, parts=1):
    """Rotational springs with any other law."""
    lo, hi = part(sc.nonlinear_rot.size, c, parts)
    for q in range(lo, hi):
        r = sc.nonlinear_rot[q]
        i, j, k = sc.rot_i[r], sc.rot_j[r], sc.rot_k[r]
        phi, ux, uy, wx, wy = bend(x, y, i, j, k, committed[r])
        angles[r] = phi
        moment = law_value(sc.rot_law[r], sc.law_pool, sc.rot_start[r], phi - sc.rot_rest[r])
        add_couples(i, j, k, moment, ux, uy, wx, wy, fx, fy)


@njit(cache=True, error_model="numpy", inline="always")
def add_history_spring_forces(sc, x, y, fx, fy, c=0, parts=1):
    """Live springs with a history-dependent law: force from the committed history, the
    history this state implies into the trial slots (committed only at accepted states)."""
    status = OK
    index, history = sc.hist_spring, sc.spring_history
    lo, hi = part(sc.hist_counts[0], c, parts)
    for m in range(lo, hi):
        q = index[1, m]
        s = index[0, q]
        i, j = sc.spring_i[s], sc.spring_j[s]
        dx, dy = x[j] - x[i], y[j] - y[i]
        length2 = dx * dx + dy * dy
        length = math.sqrt(length2)
        force, s0, s1, active, broken = response(
            sc.spring_law[s],
            sc.law_pool,
            sc.spring_start[s],
            length - sc.spring_rest[s],
            history[q, 0, S0],
            history[q, 0, S1],
        )
        if degenerate(length2, sc.degenerate_length2, force):
            status = 1 + s
        history[q, 1, S0], history[q, 1, S1], history[q, 1, ACTIVE], history[q, 1, BROKEN] = s0, s1, active, broken
        f = force / length
        add_pair(i, j, f * dx, f * dy, fx, fy)
    return status


@njit(cache=True, error_model="numpy", inline="always")
def add_history_bend_forces(sc, x, y, committed, angles, fx, fy, c=0, parts=1):
    """Live rotational springs with a history-dependent law (plastic hinges, brittle joints)."""
    index, history = sc.hist_rot, sc.rot_history
    lo, hi = part(sc.hist_counts[1], c, parts)
    for m in range(lo, hi):
        q = index[1, m]
        r = index[0, q]
        i, j, k = sc.rot_i[r], sc.rot_j[r], sc.rot_k[r]
        phi, ux, uy, wx, wy = bend(x, y, i, j, k, committed[r])
        angles[r] = phi
        moment, s0, s1, active, broken = response(
            sc.rot_law[r], sc.law_pool, sc.rot_start[r], phi - sc.rot_rest[r], history[q, 0, S0], history[q, 0, S1]
        )
        history[q, 1, S0], history[q, 1, S1], history[q, 1, ACTIVE], history[q, 1, BROKEN] = s0, s1, active, broken
        add_couples(i, j, k, moment, ux, uy, wx, wy, fx, fy)


@kernel
def evaluate(sc, t, state, deriv, committed, angles, fx, fy):
    """deriv = f(t, state). Imposes prescriptions on `state` first.

    `committed` holds the accumulated rotations of the last accepted state; `angles`
    receives the current ones (the stepper commits them once per accepted step);
    `fx`, `fy` are workspace. Returns OK or 1 + index of a degenerate spring (codes.py).
    """
    status, load_power, dissipation = forces(sc, t, state, committed, angles, fx, fy)
    point_derivatives(sc, t, state, deriv, fx, fy, load_power, dissipation)
    return status


@njit(cache=True, error_model="numpy", inline="always")
def forces(sc, t, state, committed, angles, fx, fy):
    """fx, fy = every force on the points but linear damping (applied with the
    accelerations), after imposing the prescriptions; returns (status as `evaluate`'s,
    load power, power dissipated by nonlinear damping)."""
    n = sc.mass.size
    x, y = state[0:n], state[n : 2 * n]
    load_power, dissipation = point_forces(sc, t, state, fx, fy)
    load_power += add_pressure_forces(sc, t, state, fx, fy)
    if sc.contact_radius.size > 0:
        dissipation += add_contact_forces(sc, state, fx, fy)
    status = add_linear_spring_forces(sc, x, y, fx, fy)
    status = max(status, add_spring_forces(sc, x, y, fx, fy))
    status = max(status, add_history_spring_forces(sc, x, y, fx, fy))
    add_linear_bend_forces(sc, x, y, committed, angles, fx, fy)
    add_bend_forces(sc, x, y, committed, angles, fx, fy)
    add_history_bend_forces(sc, x, y, committed, angles, fx, fy)
    return status, load_power, dissipation


@internal
def reactions(sc, t, state, committed, angles, fx, fy, reaction):
    """reaction = the forces the supports and prescribed motions exert on the points
    (x of every point, then y): on a prescribed axis what its prescribed acceleration
    needs beyond every other force, m a - (F - c m v), as `prescribed_derivatives`
    integrates its work; 0 on a free axis. `angles`, `fx`, `fy` are workspace (the
    loops measure after they commit)."""
    forces(sc, t, state, committed, angles, fx, fy)
    n = sc.mass.size
    for q in range(2 * n):
        reaction[q] = 0.0
    cm = sc.linear_damp_cm
    for p in range(sc.presc_point.size):
        tf = sc.presc_tf[p]
        i, axis = sc.presc_point[p], sc.presc_axis[p]
        applied = (fx[i] if axis == 0 else fy[i]) - (cm[i] * state[(2 + axis) * n + i] if cm.size else 0.0)
        accel = 0.0
        if tf >= 0:
            _, f1, f2 = time_value(sc.tf_kind[tf], sc.tf_pool, sc.tf_start[tf], t)
            accel = f1 if sc.presc_velocity[p] else f2
        reaction[axis * n + i] = sc.mass[i] * accel - applied


@njit(cache=True, error_model="numpy", inline="always")
def point_forces(sc, t, state, fx, fy):
    """Impose prescriptions, then fx, fy = loads, gravity and nonlinear damping (linear
    damping is applied with the accelerations); returns the load power and the power
    dissipated by nonlinear damping."""
    n = sc.mass.size
    impose(sc, t, state)
    for i in range(n):
        fx[i] = 0.0
        fy[i] = 0.0
    return add_point_forces(sc, t, state, fx, fy)


@njit(cache=True, error_model="numpy", inline="always")
def add_point_forces(sc, t, state, fx, fy):
    """Add the forces that act on listed points (gravity and constant loads where they are
    non-zero, time-dependent loads, nonlinear damping); returns (load power, dissipated power)."""
    n = sc.mass.size
    vx, vy = state[2 * n : 3 * n], state[3 * n : 4 * n]
    load_power = 0.0
    forced, cfx, cfy = sc.forced_point, sc.forced_fx, sc.forced_fy
    for q in range(forced.size):
        i = forced[q]
        fx[i] += cfx[q]
        fy[i] += cfy[q]
        load_power += cfx[q] * vx[i] + cfy[q] * vy[i]  # always: the blow-up guard needs it
    for q in range(sc.load_point.size):
        tf = sc.load_tf[q]
        f, _, _ = time_value(sc.tf_kind[tf], sc.tf_pool, sc.tf_start[tf], t)
        i = sc.load_point[q]
        lx, ly = sc.load_fx[q] * f, sc.load_fy[q] * f
        fx[i] += lx
        fy[i] += ly
        load_power += lx * vx[i] + ly * vy[i]
    return load_power, add_damping(sc, vx, vy, fx, fy)


@njit(cache=True, error_model="numpy", inline="always")
def point_derivatives(sc, t, state, deriv, fx, fy, load_power, dissipation):
    """deriv from the resultants: velocities, accelerations, the prescribed derivatives
    and the energy rates."""
    dissipation += accelerations(sc, state, deriv, fx, fy, 0, sc.mass.size)
    support_power = prescribed_derivatives(sc, t, state, deriv, fx, fy)
    energy_rates(sc, deriv, load_power, dissipation, support_power)


@njit(cache=True, error_model="numpy", inline="always")
def accelerations(sc, state, deriv, fx, fy, lo, hi):
    """deriv of points lo … hi−1: velocities and accelerations, with linear damping
    F = −c m v applied here (it needs no pass of its own). Returns the power of linear
    damping when energies are written (a serial sum that costs as much as the damping;
    the work of loads and supports is always integrated: the blow-up guard needs it)."""
    n = sc.mass.size
    vx, vy = state[2 * n : 3 * n], state[3 * n : 4 * n]
    cm, inverse_mass = sc.linear_damp_cm, sc.inverse_mass
    dissipation = 0.0
    if cm.size == 0:
        for i in range(lo, hi):
            deriv[i] = vx[i]
            deriv[n + i] = vy[i]
            deriv[2 * n + i] = fx[i] * inverse_mass[i]
            deriv[3 * n + i] = fy[i] * inverse_mass[i]
        return dissipation
    for i in range(lo, hi):
        u, v = vx[i], vy[i]
        deriv[i] = u
        deriv[n + i] = v
        deriv[2 * n + i] = (fx[i] - cm[i] * u) * inverse_mass[i]
        deriv[3 * n + i] = (fy[i] - cm[i] * v) * inverse_mass[i]
    if sc.track_energy:
        for i in range(lo, hi):
            dissipation += cm[i] * (vx[i] * vx[i] + vy[i] * vy[i])
    return dissipation


@njit(cache=True, error_model="numpy", inline="always")
def prescribed_derivatives(sc, t, state, deriv, fx, fy):
    """The derivatives of prescribed state variables (after `accelerations`); returns the
    power of the supports."""
    n = sc.mass.size
    cm = sc.linear_damp_cm
    support_power = 0.0
    for p in range(sc.presc_point.size):
        tf = sc.presc_tf[p]
        i, axis = sc.presc_point[p], sc.presc_axis[p]
        reaction = (fx[i] if axis == 0 else fy[i]) - (cm[i] * state[(2 + axis) * n + i] if cm.size else 0.0)
        if tf < 0:  # held: no acceleration; a held velocity does work against the reaction
            deriv[(2 + axis) * n + i] = 0.0
            if sc.presc_velocity[p]:
                support_power -= reaction * sc.presc_base[p]
            else:
                deriv[axis * n + i] = 0.0
            continue
        f, f1, f2 = time_value(sc.tf_kind[tf], sc.tf_pool, sc.tf_start[tf], t)
        if sc.presc_velocity[p]:
            velocity, accel = sc.presc_base[p] + f, f1
        else:
            velocity, accel = f1, f2
            deriv[axis * n + i] = f1
        deriv[(2 + axis) * n + i] = accel
        support_power += (sc.mass[i] * accel - reaction) * velocity
    return support_power


@njit(cache=True, error_model="numpy", inline="always")
def energy_rates(sc, deriv, load_power, dissipation, support_power):
    n = sc.mass.size
    deriv[4 * n + AUX_DISSIPATED] = dissipation
    deriv[4 * n + AUX_LOAD_WORK] = load_power
    deriv[4 * n + AUX_SUPPORT_WORK] = support_power


@inlined
def measure(sc, t, state, committed, angles, fx, fy, frames, f):
    """Frame f of `frames` (scene.FrameRecord): the time t, the points' state, the
    reactions (`reactions`: `angles`, `fx` and `fy` are its workspace) and what
    `measure_state` computes of the state.

    Inlined (by numba) into the loops that record, so that the record (a tuple of arrays)
    never reaches the function with the measuring loops: there it doubles their time
    (LLVM then reloads the Scene's fields in the inner loops; measured on the 100x100
    lattice, as a kernel of its own too, which LLVM merges with `measure_state`).
    """
    if sc.contact_radius.size > 0:  # (a measured state is an accepted one: between steps)
        refresh(sc, state)
    frames.time[f] = t
    points = frames.state[f]
    for q in range(points.size):
        points[q] = state[q]
    if frames.reaction.shape[1] > 0:
        reactions(sc, t, state, committed, angles, fx, fy, frames.reaction[f])
    measure_state(
        sc,
        state,
        committed,
        angles,
        frames.spring_force[f],
        frames.spring_elongation[f],
        frames.moment[f],
        frames.rotation[f],
        frames.history[f],
        frames.energy[f],
        frames.contact[f],
    )


@internal
def measure_state(
    sc, state, committed, angles, spring_force, spring_elongation, moment, rotation, history, energy, contact
):
    """Element forces, elongations, moments, rotations, history, energies and the contact
    count of a state.

    Arrays of length zero are skipped (unrequested output); `history` gets per spring
    damage and plastic elongation, then per rotational spring damage and plastic rotation
    (4 blocks); `energy` gets [kinetic, elastic, dissipated, load work, support work,
    dissipated by damage and plasticity]. History-dependent laws are evaluated from the
    committed history, as the forces are.
    """
    n = sc.mass.size
    ns, nr = sc.spring_i.size, sc.rot_i.size
    x, y = state[0:n], state[n : 2 * n]
    want_energy = energy.size > 0
    want_history = history.size > 0
    want_springs = want_energy or want_history or spring_force.size > 0 or spring_elongation.size > 0
    want_rot = want_energy or want_history or moment.size > 0 or rotation.size > 0
    elastic = 0.0
    material = 0.0
    if want_springs:
        for s in range(ns):
            i, j = sc.spring_i[s], sc.spring_j[s]
            elongation = math.hypot(x[j] - x[i], y[j] - y[i]) - sc.spring_rest[s]
            if spring_elongation.size > 0:
                spring_elongation[s] = elongation
            law = sc.spring_law[s]
            if law >= HISTORY:
                continue
            if spring_force.size > 0:
                spring_force[s] = law_value(law, sc.law_pool, sc.spring_start[s], elongation)
            if want_energy:
                elastic += law_energy(law, sc.law_pool, sc.spring_start[s], elongation)
        for q in range(sc.spring_history.shape[0]):
            s = sc.hist_spring[0, q]
            i, j = sc.spring_i[s], sc.spring_j[s]
            elongation = math.hypot(x[j] - x[i], y[j] - y[i]) - sc.spring_rest[s]
            value, e, d = history_measure(
                sc.spring_law[s],
                sc.law_pool,
                sc.spring_start[s],
                elongation,
                sc.spring_history[q, 0],
                history,
                s,
                ns,
                want_energy,
            )
            if spring_force.size > 0:
                spring_force[s] = value
            elastic += e
            material += d
    if want_rot:
        for r in range(nr):
            phi = bend(x, y, sc.rot_i[r], sc.rot_j[r], sc.rot_k[r], committed[r])[0] - sc.rot_rest[r]
            if rotation.size > 0:
                rotation[r] = phi
            law = sc.rot_law[r]
            if law >= HISTORY:
                continue
            if moment.size > 0:
                moment[r] = law_value(law, sc.law_pool, sc.rot_start[r], phi)
            if want_energy:
                elastic += law_energy(law, sc.law_pool, sc.rot_start[r], phi)
        for q in range(sc.rot_history.shape[0]):
            r = sc.hist_rot[0, q]
            phi = bend(x, y, sc.rot_i[r], sc.rot_j[r], sc.rot_k[r], committed[r])[0] - sc.rot_rest[r]
            value, e, d = history_measure(
                sc.rot_law[r],
                sc.law_pool,
                sc.rot_start[r],
                phi,
                sc.rot_history[q, 0],
                history,
                3 * ns + r,
                nr,
                want_energy,
            )
            if moment.size > 0:
                moment[r] = value
            elastic += e
            material += d
    if sc.contact_radius.size > 0 and (want_energy or contact.size > 0):
        count, stored = contact_measure(sc, state)
        elastic += stored
        if contact.size > 0:
            contact[0] = count
    if want_energy:
        kinetic = 0.0
        for i in range(n):
            kinetic += 0.5 * sc.mass[i] * (state[2 * n + i] ** 2 + state[3 * n + i] ** 2)
        energy[0] = kinetic
        energy[1] = elastic
        energy[2] = state[4 * n + AUX_DISSIPATED]
        energy[3] = state[4 * n + AUX_LOAD_WORK]
        energy[4] = state[4 * n + AUX_SUPPORT_WORK]
        energy[5] = material


@internal
def history_measure(kind, pool, start, x, committed, history, column, stride, want_energy):
    """One history element in `measure`: (force, stored, dissipated) at x, and its damage,
    plastic deformation and accumulated plastic deformation into history[column],
    history[column + stride] and history[column + 2·stride]."""
    if committed[BROKEN] != 0.0:
        force, s0, s1, broken = 0.0, committed[S0], committed[S1], 1.0
    else:
        force, s0, s1, _, broken = response(kind, pool, start, x, committed[S0], committed[S1])
    if history.size > 0:
        history[column] = damage(kind, pool, start, s0, broken)
        history[column + stride] = s0 if kind == PLASTIC else 0.0
        history[column + 2 * stride] = s1 if kind == PLASTIC else 0.0
    if not want_energy:
        return force, 0.0, 0.0
    return (
        force,
        stored_energy(kind, pool, start, x, s0, s1, broken),
        dissipated_energy(kind, pool, start, s0, s1, broken),
    )
