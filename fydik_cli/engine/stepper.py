"""The compiled time loop: explicit Runge–Kutta steps given by a tableau, frames recorded
in place, no Python call per step or stage."""

from __future__ import annotations

import numpy as np
from numba import njit

from .codes import DEGENERATE_SPRING, EVENTS_FULL, NON_FINITE, OK
from .history import commit, events_full
from .jit import inlined, internal, kernel
from .rhs import evaluate, impose, measure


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
    frame_time,
    frame_state,
    frame_spring_force,
    frame_spring_elongation,
    frame_moment,
    frame_rotation,
    frame_history,
    frame_energy,
):
    """Take up to n_steps steps from global step `first_step`; record a frame after every
    `every`-th step and after the last step of the run.

    `work` = (angles, fx, fy, stage_state). Frame arrays with a zero second dimension are
    not recorded. Returns (status, steps taken, frames recorded, element index).
    """
    angles, fx, fy, stage_state = work
    n_stages = b.size
    frames = np.int64(0)  # not Literal[int](0): one specialisation of conclude_step
    for m in range(n_steps):
        index = first_step + m
        t = min(index * step, end_time)
        h = min((index + 1) * step, end_time) - t
        status = evaluate(sc, t, state, stages[0], committed, angles, fx, fy)
        commit(sc, committed, angles, t)  # the accepted state's history: commit once per step
        for s in range(1, n_stages):
            combine(state, stages, a[s], h, stage_state)
            status = max(status, evaluate(sc, t + c[s] * h, stage_state, stages[s], committed, angles, fx, fy))
        if status != OK:
            return DEGENERATE_SPRING, m, frames, status - 1
        combine(state, stages, b, h, state)
        finite, frames = conclude_step(
            sc,
            state,
            committed,
            angles,
            t + h,
            index + 1,
            total_steps,
            every,
            frames,
            frame_time,
            frame_state,
            frame_spring_force,
            frame_spring_elongation,
            frame_moment,
            frame_rotation,
            frame_history,
            frame_energy,
        )
        if not finite:
            return NON_FINITE, m + 1, frames, -1
        if events_full(sc):
            return EVENTS_FULL, m + 1, frames, -1
    return OK, n_steps, frames, -1


@inlined
def conclude_step(
    sc,
    state,
    committed,
    angles,
    t,
    done,
    total_steps,
    every,
    frames,
    frame_time,
    frame_state,
    frame_spring_force,
    frame_spring_elongation,
    frame_moment,
    frame_rotation,
    frame_history,
    frame_energy,
):
    """After a step to time t (`done` steps in all): impose the prescribed values, check
    the state is finite, and record a frame when one is due. Returns (finite, frames)."""
    impose(sc, t, state)
    if not all_finite(state):
        return False, frames
    if done % every == 0 or done == total_steps:
        frame_time[frames] = t
        record(
            sc,
            state,
            committed,
            angles,
            frames,
            frame_state,
            frame_spring_force,
            frame_spring_elongation,
            frame_moment,
            frame_rotation,
            frame_history,
            frame_energy,
        )
        frames += 1
    return True, frames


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


@inlined
def record(
    sc,
    state,
    committed,
    angles,
    f,
    frame_state,
    frame_spring_force,
    frame_spring_elongation,
    frame_moment,
    frame_rotation,
    frame_history,
    frame_energy,
):
    """Store frame f: the state (points only) and what `measure` computes."""
    n4 = frame_state.shape[1]
    for q in range(n4):
        frame_state[f, q] = state[q]
    measure(
        sc,
        state,
        committed,
        angles,
        frame_spring_force[f],
        frame_spring_elongation[f],
        frame_moment[f],
        frame_rotation[f],
        frame_history[f],
        frame_energy[f],
    )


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
