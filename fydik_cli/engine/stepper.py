"""The compiled time loop: explicit Runge–Kutta steps given by a tableau, frames recorded
in place, no Python call per step or stage."""

from __future__ import annotations

import numpy as np
from numba import njit

from .codes import CONTACTS_FULL, DEGENERATE_SPRING, EVENTS_FULL, NON_FINITE, OK
from .contact import refresh
from .history import commit, events_full
from .jit import inlined, internal, kernel
from .rhs import evaluate, impose, measure

evaluate_here = inlined(evaluate.py_func)
"""rhs.evaluate inlined into the explicit loop (its one call site there): a call passes the
Scene's ~60 arrays by value, a few hundred ns: most of a step of a scene of a few points."""


@inlined
def advance(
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
    """Take up to n_steps steps from global step `first_step`; record a frame after every
    `every`-th step and after the last step of the run, into `frames` (scene.FrameRecord)
    from frame `first_frame` on.

    `work` = (angles, fx, fy, stage_state). Returns (status, steps taken, frames recorded,
    element index). parallel.advance_parallel is a copy with the parallel right-hand side
    (why: there): change both.
    """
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
        for s in range(n_stages):  # one call site: the right-hand side is inlined here once
            if s > 0:
                combine(state, stages, a[s], h, stage_state)
            at = state if s == 0 else stage_state
            status = max(status, evaluate_here(sc, t + c[s] * h, at, stages[s], committed, angles, fx, fy))
            if s == 0:
                commit(sc, committed, angles, t)  # the accepted state's history: commit once per step
        if status != OK:
            return DEGENERATE_SPRING, m, frame - first_frame, status - 1
        combine(state, stages, b, h, state)
        finite, frame = conclude_step(
            sc, state, committed, angles, fx, fy, t + h, index + 1, total_steps, every, frames, frame
        )
        if not finite:
            return NON_FINITE, m + 1, frame - first_frame, -1
        if events_full(sc):
            return EVENTS_FULL, m + 1, frame - first_frame, -1
    return OK, n_steps, frame - first_frame, -1


@inlined
def conclude_step(sc, state, committed, angles, fx, fy, t, done, total_steps, every, frames, frame):
    """After a step to time t (`done` steps in all): impose the prescribed values, check
    the state is finite, and record frame `frame` when one is due. Returns (finite, the
    next frame)."""
    impose(sc, t, state)
    if not all_finite(state):
        return False, frame
    if done % every == 0 or done == total_steps:
        measure(sc, t, state, committed, angles, fx, fy, frames, frame)
        frame += 1
    return True, frame


@internal
def combine(state, stages, weights, h, out):
    """out = state + h · Σ weights[r] · stages[r] (out may be state), summed left to right."""
    combine_range(state, stages, weights, h, out, 0, state.size)


@njit(cache=True, error_model="numpy", inline="always")
def combine_range(state, stages, weights, h, out, lo, hi):
    """`combine` for entries lo … hi−1 (the parallel engine's threads take a range each):
    one pass for up to four non-zero weights (RK4's final update reads five arrays once
    instead of making four passes), a further pass per weight beyond."""
    count = 0
    r0 = r1 = r2 = r3 = 0
    for r in range(weights.size):
        if weights[r] != 0.0:
            if count == 0:
                r0 = r
            elif count == 1:
                r1 = r
            elif count == 2:
                r2 = r
            elif count == 3:
                r3 = r
            count += 1
    if count == 0:
        for q in range(lo, hi):
            out[q] = state[q]
        return
    k0, c0 = stages[r0], h * weights[r0]
    if count == 1:
        for q in range(lo, hi):
            out[q] = state[q] + c0 * k0[q]
        return
    k1, c1 = stages[r1], h * weights[r1]
    if count == 2:
        for q in range(lo, hi):
            out[q] = state[q] + c0 * k0[q] + c1 * k1[q]
        return
    k2, c2 = stages[r2], h * weights[r2]
    if count == 3:
        for q in range(lo, hi):
            out[q] = state[q] + c0 * k0[q] + c1 * k1[q] + c2 * k2[q]
        return
    k3, c3 = stages[r3], h * weights[r3]
    for q in range(lo, hi):
        out[q] = state[q] + c0 * k0[q] + c1 * k1[q] + c2 * k2[q] + c3 * k3[q]
    for r in range(r3 + 1, weights.size):
        if weights[r] != 0.0:
            coef, k = h * weights[r], stages[r]
            for q in range(lo, hi):
                out[q] += coef * k[q]


EXPONENT = np.int64(0x7FF0000000000000)


@internal
def all_finite(values):
    """No inf or NaN: tested on the exponent bits, an integer OR that vectorises
    (a floating-point sum or isfinite test in a loop does not)."""
    bits = values.view(np.int64)
    bad = np.int64(0)
    for q in range(bits.size):
        bad |= np.int64((bits[q] & EXPONENT) == EXPONENT)
    return bad == 0


@kernel
def settle(sc, t, state, deriv, committed, work):
    """Commit the history of the final state (no step follows it to do so)."""
    angles, fx, fy, _ = work
    status = evaluate(sc, t, state, deriv, committed, angles, fx, fy)
    commit(sc, committed, angles, t)
    return status


def allocate_work(n_state: int, n_points: int, n_rotational: int, n_stages: int):
    """Workspace for `advance`: angles, fx, fy, stage_state; and the stage derivatives."""
    work = (np.zeros(n_rotational), np.zeros(n_points), np.zeros(n_points), np.zeros(n_state))
    return work, np.zeros((n_stages, n_state))
