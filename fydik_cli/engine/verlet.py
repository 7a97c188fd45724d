"""Velocity Verlet: one force evaluation per step, symplectic when undamped.

One step from (x_n, v_n) with a_n known (kick, drift, kick):

    v_half  = v_n + h/2 a_n
    x_{n+1} = x_n + h v_half
    a_{n+1} = a(t_{n+1}, x_{n+1}, v*)      v* = v_half + h/2 a_n = v_n + h a_n
    v_{n+1} = v_half + h/2 a_{n+1}

Damping. The acceleration depends on the velocity through damping only. v* is the
half-step velocity extrapolated to t + h; it differs from v_{n+1} by O(h^2), which enters
v_{n+1} multiplied by h/2: a local error O(h^3), so the method stays of order 2 with any
(smooth) damping law, explicit, and at one evaluation per step. Without damping v* is
never used and this is exactly the symplectic velocity Verlet. (The next step reuses
a_{n+1}, evaluated at v* rather than v_{n+1}: again O(h^2) in a, O(h^3) in the step.)

Prescribed values: `evaluate` imposes them on the evaluated state at t_{n+1} (so the new
positions of prescribed points are exact and their accelerations are the prescribed
ones), and the new state is imposed once more after the final kick. Energy integrals
(dissipation, work of loads and supports) use the trapezoidal rule on the powers at the
two evaluations, which is also of order 2.

History: the evaluation at x_{n+1} is the first (and only) one at the accepted state, so
the accumulated spring angles are committed right after it, once per step.
"""

from __future__ import annotations

import numpy as np

from .codes import CONTACTS_FULL, DEGENERATE_SPRING, ENERGY_GROWTH, EVENTS_FULL, NON_FINITE, OK
from .contact import refresh
from .guard import guard_tick
from .history import commit, events_full
from .jit import kernel
from .rhs import evaluate
from .stepper import conclude_step


@kernel
def verlet_advance(
    sc, state, committed, work, stages, guard, first_step, n_steps, step, end_time, total_steps, every, frames
):
    """Take up to n_steps Verlet steps from global step `first_step`; frames as `advance`
    (from frame 0 of `frames`).

    `stages[0]` carries the last evaluation (a_n and the powers) from step to step and from
    call to call; it is computed here at t = 0 when first_step == 0. Returns (status,
    steps taken, frames recorded, element index).
    """
    angles, fx, fy, trial = work
    deriv = stages[0]
    n = sc.mass.size
    size = state.size
    frame = np.int64(0)  # not Literal[int](0): one specialisation of conclude_step
    if first_step == 0 and n_steps > 0:
        if sc.contact_radius.size > 0 and refresh(sc, state) != OK:
            return CONTACTS_FULL, 0, 0, -1
        status = evaluate(sc, 0.0, state, deriv, committed, angles, fx, fy)
        commit(sc, committed, angles, 0.0)
        if status != OK:
            return DEGENERATE_SPRING, 0, 0, status - 1
    for m in range(n_steps):
        index = first_step + m
        t = min(index * step, end_time)
        h = min((index + 1) * step, end_time) - t
        half = 0.5 * h
        if sc.contact_radius.size > 0 and refresh(sc, state) != OK:  # between steps
            return CONTACTS_FULL, m, frame, -1
        for q in range(2 * n):
            v_half = state[2 * n + q] + half * deriv[2 * n + q]
            state[2 * n + q] = v_half
            trial[q] = state[q] + h * v_half
            trial[2 * n + q] = v_half + half * deriv[2 * n + q]
        for q in range(4 * n, size):
            trial[q] = deriv[q]  # the powers at t_n, kept for the trapezoidal rule
        status = evaluate(sc, t + h, trial, deriv, committed, angles, fx, fy)
        commit(sc, committed, angles, t + h)  # the accepted positions' history: commit once per step
        if status != OK:
            return DEGENERATE_SPRING, m, frame, status - 1
        for q in range(2 * n):
            state[q] = trial[q]
            state[2 * n + q] += half * deriv[2 * n + q]
        for q in range(4 * n, size):
            state[q] += half * (trial[q] + deriv[q])
        finite, frame = conclude_step(
            sc, state, committed, angles, fx, fy, t + h, index + 1, total_steps, every, frames, frame
        )
        if not finite:
            return NON_FINITE, m + 1, frame, -1
        if guard_tick(sc, state, guard, 1) != OK:
            return ENERGY_GROWTH, m + 1, frame, -1
        if events_full(sc):
            return EVENTS_FULL, m + 1, frame, -1
    return OK, n_steps, frame, -1
