"""Pressure loads on springs (docs/loads.md): follower forces that turn with the springs.

A pressure p on a spring i → j of vector d = (dx, dy) is the force p·l along the normal
(dy, −dx)/l (d turned clockwise), p·(dy, −dx)/2 on each of the two points: no square root.
A gas cell (a closed chain of points) has p = p0 (A0 / A)^gamma and pushes with p ∂A/∂x.
A liquid presses with rho g (level − y) on the wetted part of its springs.
Their power Σ F·v is returned to the load-power sum, so the energy balance closes.
"""

from __future__ import annotations

from numba import njit

from .laws import time_value


@njit(cache=True, error_model="numpy", inline="always")
def add_pressure_forces(sc, t, state, fx, fy):
    """Add the pressure loads to fx, fy (after the prescriptions are imposed); returns their power."""
    power = 0.0
    count = sc.pressure_p.size
    if count == 0 and sc.gas_param.shape[0] == 0 and sc.fluid_param.shape[0] == 0:
        return power
    n = sc.mass.size
    x, y, vx, vy = state[0:n], state[n : 2 * n], state[2 * n : 3 * n], state[3 * n : 4 * n]
    ends, values, tfs = sc.pressure_point, sc.pressure_p, sc.pressure_tf
    for q in range(count):
        i, j = ends[0, q], ends[1, q]
        p = values[q]
        tf = tfs[q]
        if tf >= 0:
            p *= time_value(sc.tf_kind[tf], sc.tf_pool, sc.tf_start[tf], t)[0]
        hx, hy = 0.5 * p * (y[j] - y[i]), -0.5 * p * (x[j] - x[i])
        fx[i] += hx
        fy[i] += hy
        fx[j] += hx
        fy[j] += hy
        power += hx * (vx[i] + vx[j]) + hy * (vy[i] + vy[j])
    for c in range(sc.gas_param.shape[0]):
        power += add_gas_forces(sc, c, x, y, vx, vy, fx, fy)
    for q in range(sc.fluid_param.shape[0]):
        power += add_fluid_forces(sc, q, x, y, vx, vy, fx, fy)
    return power


@njit(cache=True, error_model="numpy", inline="always")
def wetted_shares(qi, qj):
    """(∫ q N_i, ∫ q N_j) over s in [0, 1] of the pressure q(s) = qi (1 − s) + qj s where it is
    positive (N_i = 1 − s, N_j = s): the consistent loads per length of a linearly varying
    pressure, exact on a partly wetted spring (wetted from the wet end to s0 = qi / (qi − qj))."""
    if qi >= 0.0 and qj >= 0.0:
        return qi / 3.0 + qj / 6.0, qi / 6.0 + qj / 3.0
    if qi > 0.0:
        s0 = qi / (qi - qj)
        return qi * s0 * (0.5 - s0 / 6.0), qi * s0 * s0 / 6.0
    if qj > 0.0:
        s0 = qj / (qj - qi)
        return qj * s0 * s0 / 6.0, qj * s0 * (0.5 - s0 / 6.0)
    return 0.0, 0.0


@njit(cache=True, error_model="numpy", inline="always")
def add_fluid_forces(sc, q, x, y, vx, vy, fx, fy):
    """Hydrostatic pressure rho g (level − y) on spring q of the fluid lists: each point gets
    l n times its share (`wetted_shares`), l n = (dy, −dx); returns the power."""
    i, j = sc.fluid_point[0, q], sc.fluid_point[1, q]
    weight, level = sc.fluid_param[q, 0], sc.fluid_param[q, 1]  # rho g, signed by the side
    depth_i, depth_j = level - y[i], level - y[j]
    if depth_i <= 0.0 and depth_j <= 0.0:
        return 0.0
    share_i, share_j = wetted_shares(depth_i, depth_j)
    nx, ny = weight * (y[j] - y[i]), -weight * (x[j] - x[i])
    fx[i] += nx * share_i
    fy[i] += ny * share_i
    fx[j] += nx * share_j
    fy[j] += ny * share_j
    return nx * (share_i * vx[i] + share_j * vx[j]) + ny * (share_i * vy[i] + share_j * vy[j])


@njit(cache=True, error_model="numpy", inline="always")
def add_gas_forces(sc, c, x, y, vx, vy, fx, fy):
    """Gas cell c: the enclosed area A by the shoelace formula over its points (in order round
    the cell, `sense` = ±1 making A0 > 0), p = p0 (A0 / A)^gamma, and the force p ∂A/∂x on
    each point; returns its power p dA/dt. A collapsed cell (A <= 0) has an infinite or
    undefined pressure: the state becomes non-finite and the run stops saying so."""
    points = sc.gas_point
    lo, hi = sc.gas_start[c], sc.gas_start[c + 1]
    p0, area0, gamma, sense = sc.gas_param[c, 0], sc.gas_param[c, 1], sc.gas_param[c, 2], sc.gas_param[c, 3]
    twice = 0.0
    for q in range(lo, hi):
        i, j = points[q], points[q + 1 if q + 1 < hi else lo]
        twice += x[i] * y[j] - x[j] * y[i]
    area = 0.5 * sense * twice
    half_p = 0.5 * sense * p0 * (area0 / area) ** gamma
    power = 0.0
    for q in range(lo, hi):
        before, i, after = points[q - 1 if q > lo else hi - 1], points[q], points[q + 1 if q + 1 < hi else lo]
        gx, gy = half_p * (y[after] - y[before]), half_p * (x[before] - x[after])
        fx[i] += gx
        fy[i] += gy
        power += gx * vx[i] + gy * vy[i]
    return power
