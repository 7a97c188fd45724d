"""Pressure loads on springs (docs/loads.md): follower forces that turn with the springs.

A pressure p on a spring i → j of vector d = (dx, dy) is the force p·l along the normal
(dy, −dx)/l (d turned clockwise), p·(dy, −dx)/2 on each of the two points: no square root.
Its power Σ F·v is returned to the load-power sum, so the energy balance closes.
"""

from __future__ import annotations

from numba import njit

from .laws import time_value


@njit(cache=True, error_model="numpy", inline="always")
def add_pressure_forces(sc, t, state, fx, fy):
    """Add the pressure loads to fx, fy (after the prescriptions are imposed); returns their power."""
    power = 0.0
    count = sc.pressure_p.size
    if count == 0:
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
    return power
