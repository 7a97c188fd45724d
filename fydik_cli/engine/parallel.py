"""The right-hand side on several cores (opt-in: compile_scene(..., threads=N)).

Race-free accumulation without atomics: every element list is cut into as many
contiguous parts as there are force buffers; part c adds its forces into buffer c
(the same loops as the serial engine, rhs.py), and a pass over the points sums the
buffers in a fixed order. A run is reproducible for a given number of parts and agrees
with the serial engine to round-off.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .codes import CONTACTS_FULL, DEGENERATE_SPRING, ENERGY_GROWTH, EVENTS_FULL, NON_FINITE, OK
from .contact import add_contact_forces, refresh
from .guard import G_COUNTER, G_INTERVAL, guard_tick
from .history import commit, events_full
from .pressure import add_pressure_forces
from .rhs import (
    accelerations,
    add_bend_forces,
    add_history_bend_forces,
    add_history_spring_forces,
    add_linear_bend_forces,
    add_linear_spring_forces,
    add_point_forces,
    add_spring_forces,
    energy_rates,
    impose,
    part,
    prescribed_derivatives,
)
from .stepper import combine_range, conclude_step


@njit(cache=True, error_model="numpy", parallel=True)
def evaluate_parallel(sc, t, state, deriv, committed, angles, fx, fy):
    """As rhs.evaluate, with the scene's force buffers sc.buffer_x, sc.buffer_y (parts × n).

    Thread c adds the forces of its part of every element list into buffer c and clears
    its part of fx, fy; the listed point forces (loads, nonlinear damping) go into fx;
    then thread c sums the buffers into its part of the points and computes their
    derivatives. Only the impose and the few listed and prescribed points are serial."""
    n = sc.mass.size
    buffer_x, buffer_y = sc.buffer_x, sc.buffer_y
    x, y = state[0:n], state[n : 2 * n]
    impose(sc, t, state)
    parts = buffer_x.shape[0]
    status = np.zeros(parts, dtype=np.int64)
    dissipated = np.zeros(parts)
    for c in prange(parts):
        bx, by = buffer_x[c], buffer_y[c]
        for i in range(n):
            bx[i] = 0.0
            by[i] = 0.0
        lo, hi = part(n, c, parts)
        for i in range(lo, hi):
            fx[i] = 0.0
            fy[i] = 0.0
        status[c] = max(
            add_linear_spring_forces(sc, x, y, bx, by, c, parts),
            add_spring_forces(sc, x, y, bx, by, c, parts),
            add_history_spring_forces(sc, x, y, bx, by, c, parts),
        )
        add_linear_bend_forces(sc, x, y, committed, angles, bx, by, c, parts)
        add_bend_forces(sc, x, y, committed, angles, bx, by, c, parts)
        add_history_bend_forces(sc, x, y, committed, angles, bx, by, c, parts)
    load_power, dissipation = add_point_forces(sc, t, state, fx, fy)
    load_power += add_pressure_forces(sc, t, state, fx, fy)
    if sc.contact_radius.size > 0:  # (serial: the pairs' scatter would race)
        dissipation += add_contact_forces(sc, state, fx, fy)
    for c in prange(parts):
        lo, hi = part(n, c, parts)
        for i in range(lo, hi):
            sx, sy = fx[i], fy[i]
            for b in range(parts):
                sx += buffer_x[b, i]
                sy += buffer_y[b, i]
            fx[i] = sx
            fy[i] = sy
        dissipated[c] = accelerations(sc, state, deriv, fx, fy, lo, hi)
    for c in range(parts):
        dissipation += dissipated[c]
    support_power = prescribed_derivatives(sc, t, state, deriv, fx, fy)
    energy_rates(sc, deriv, load_power, dissipation, support_power)
    worst = OK
    for c in range(parts):
        worst = max(worst, status[c])
    return worst


@njit(cache=True, error_model="numpy", parallel=True)
def combine_parallel(state, stages, weights, h, out, parts):
    """stepper.combine with the state cut into `parts` ranges, one per thread."""
    size = state.size
    for c in prange(parts):
        lo, hi = part(size, c, parts)
        combine_range(state, stages, weights, h, out, lo, hi)


# The two loops below are copies of stepper.advance and guard.guarded_advance with the
# parallel right-hand side: `evaluate` -> `evaluate_parallel`, `combine(...)` ->
# `combine_parallel(..., sc.buffer_x.shape[0])`, `advance` -> `advance_parallel`. One loop
# taking the right-hand side as an argument would be a first-class function, which numba
# neither caches nor inlines; a flag choosing between the two would compile the parallel
# region (seconds of cold start) into every serial run. And the serial loops run with
# `_nrt=False` (jit.py), which the parallel region's thread launch cannot. So the copies
# stay, and tests/test_parallel.py checks that each one matches its serial original,
# statement for statement except these substitutions, and that they compute the same bit
# for bit on a scene whose forces both engines sum in the same order.


@njit(cache=True, error_model="numpy")  # not `kernel`: a caller's _nrt=False reaches its callees
def advance_parallel(
    sc,
    a,
    b,
    c,
    state,
    committed,
    work,
    stages,
    first_step,
    n_steps,
    step,
    end_time,
    total_steps,
    every,
    frames,
    first_frame,
):
    """stepper.advance with the parallel right-hand side (numba compiles a parallel
    region only where it is asked for, so the serial engine does not pay its compile
    time); the same arguments and results."""
    angles, fx, fy, stage_state = work
    n_stages = b.size
    frame = np.int64(first_frame)  # int64 whatever the caller passes: one specialisation of conclude_step
    for m in range(n_steps):
        index = first_step + m
        t = min(index * step, end_time)
        h = min((index + 1) * step, end_time) - t
        if sc.contact_radius.size > 0 and refresh(sc, state) != OK:  # between steps: one pair set per step
            return CONTACTS_FULL, m, frame - first_frame, -1
        status = OK
        for s in range(n_stages):
            if s > 0:
                combine_parallel(state, stages, a[s], h, stage_state, sc.buffer_x.shape[0])
            at = state if s == 0 else stage_state
            status = max(status, evaluate_parallel(sc, t + c[s] * h, at, stages[s], committed, angles, fx, fy))
            if s == 0:
                commit(sc, committed, angles, t)  # the accepted state's history: commit once per step
        if status != OK:
            return DEGENERATE_SPRING, m, frame - first_frame, status - 1
        combine_parallel(state, stages, b, h, state, sc.buffer_x.shape[0])
        finite, frame = conclude_step(
            sc, state, committed, angles, fx, fy, t + h, index + 1, total_steps, every, frames, frame
        )
        if not finite:
            return NON_FINITE, m + 1, frame - first_frame, -1
        if events_full(sc):
            return EVENTS_FULL, m + 1, frame - first_frame, -1
    return OK, n_steps, frame - first_frame, -1


@njit(cache=True, error_model="numpy")
def guarded_advance_parallel(
    sc, a, b, c, state, committed, work, stages, guard, first_step, n_steps, step, end_time, total_steps, every, frames
):
    """guard.guarded_advance over advance_parallel (the blow-up check between chunks)."""
    taken = 0
    recorded = 0
    while taken < n_steps:
        chunk = min(n_steps - taken, max(1, int(guard[G_INTERVAL] - guard[G_COUNTER])))
        status, done, count, element = advance_parallel(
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
