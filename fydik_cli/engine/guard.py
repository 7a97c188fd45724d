"""Blow-up detection inside the compiled loops: a cheap energy check every few steps.

Energy can enter the structure only from its initial state and through the work of loads
and supports (both integrated with the motion); damping only removes it. So, up to the
integration error,

    kinetic <= kinetic + elastic <= E0 + load_work + support_work <= |E0| + max over time |W|

with E0 the stored (kinetic + elastic) energy at t = 0 and |W| = |load_work| +
|support_work|. An unstable step makes the energy of the unstable modes grow
exponentially, about half of it kinetic, while the loads supply at most a slowly growing
amount; the run stops (status ENERGY_GROWTH) as soon as

    kinetic > factor * (|E0| + max over time |W|) + floor

Prescribed velocity components are left out of the kinetic energy: they are imposed, so
they cannot grow unstably, and a prescribed motion may start with a jump of velocity that
the support work does not see. Why kinetic only: it costs one pass over the points (no element is visited), so the check
can run every few steps and stop a blow-up long before it overflows; the criterion is only
more lenient than one on the stored energy. The dissipated energy is left out of the
allowance on purpose: it can only lower what is available (so leaving it out never raises a
false alarm), and near the stability limit its integral is the least accurate term (a
quadrature of v^2 at omega h ~ 3). A damped unstable mode is still caught: its kinetic
energy grows too.

The guard array (float64) holds the settings and the running values, so that block
boundaries of the runner never change when the check happens.
"""

from __future__ import annotations

import numpy as np

from .codes import AUX_LOAD_WORK, AUX_SUPPORT_WORK, ENERGY_GROWTH, OK
from .jit import internal, kernel
from .stepper import advance

G_E0, G_SUPPLIED, G_FACTOR, G_FLOOR, G_INTERVAL, G_COUNTER, G_KINETIC, G_LIMIT = range(8)
N_GUARD = 8


def new_guard(initial_energy: float, factor: float, floor: float, interval: int) -> np.ndarray:
    guard = np.zeros(N_GUARD)
    guard[G_E0], guard[G_FACTOR], guard[G_FLOOR], guard[G_INTERVAL] = initial_energy, factor, floor, interval
    return guard


def energy_exceeded(sc, state, guard):
    """True if the kinetic energy exceeds the allowance (or is not finite)."""
    return kinetic_exceeded(sc.mass, sc.presc_point, sc.presc_axis, state, guard)


@kernel
def kinetic_exceeded(mass, presc_point, presc_axis, state, guard):
    """energy_exceeded on the three scene arrays it reads: a kernel that takes the whole
    Scene pays ~0.5 s of cold compile for its ~60 arguments alone."""
    n = mass.size
    kinetic = 0.0
    for i in range(n):
        kinetic += mass[i] * (state[2 * n + i] ** 2 + state[3 * n + i] ** 2)
    for p in range(presc_point.size):  # imposed velocities cannot blow up (and may jump)
        i = presc_point[p]
        kinetic -= mass[i] * state[(2 + presc_axis[p]) * n + i] ** 2
    kinetic *= 0.5
    supplied = abs(state[4 * n + AUX_LOAD_WORK]) + abs(state[4 * n + AUX_SUPPORT_WORK])
    if supplied > guard[G_SUPPLIED]:
        guard[G_SUPPLIED] = supplied
    limit = guard[G_FACTOR] * (abs(guard[G_E0]) + guard[G_SUPPLIED]) + guard[G_FLOOR]
    guard[G_KINETIC] = kinetic
    guard[G_LIMIT] = limit
    return not kinetic <= limit


@internal
def guard_tick(sc, state, guard, steps):
    """Count `steps` accepted steps; check the energy when the interval is full."""
    guard[G_COUNTER] += steps
    if guard[G_COUNTER] >= guard[G_INTERVAL]:
        guard[G_COUNTER] = 0.0
        if kinetic_exceeded(sc.mass, sc.presc_point, sc.presc_axis, state, guard):
            return ENERGY_GROWTH
    return OK


@kernel
def guarded_advance(
    sc, a, b, c, state, committed, work, stages, guard, first_step, n_steps, step, end_time, total_steps, every, frames
):
    """`advance` (the explicit Runge–Kutta loop) in chunks that end where the energy check
    is due; the same arguments (frames from frame 0 of `frames`) and results, plus the
    guard array. parallel.guarded_advance_parallel is a copy over the parallel loop (why:
    there): change both."""
    taken = 0
    recorded = 0
    while taken < n_steps:
        chunk = min(n_steps - taken, max(1, int(guard[G_INTERVAL] - guard[G_COUNTER])))
        status, done, count, element = advance(
            sc,
            a,
            b,
            c,
            state,
            committed,
            work,
            stages,
            first_step + taken,
            chunk,
            step,
            end_time,
            total_steps,
            every,
            frames,
            recorded,
        )
        taken += done
        recorded += count
        if status != OK:
            return status, taken, recorded, element
        if guard_tick(sc, state, guard, chunk) != OK:
            return ENERGY_GROWTH, taken, recorded, -1
    return OK, taken, recorded, -1
