"""Adaptive embedded Runge–Kutta (Dormand–Prince 5(4)): error-controlled steps, FSAL.

Each trial step of size h from (t, y) computes the stages k_1 … k_s; with FSAL the last
stage is evaluated at the new state y_new = y + h sum b_i k_i, and k_s serves as the next
step's k_1. The local error estimate is h sum (b_i - b^_i) k_i, measured in the RMS norm

    err = sqrt( mean over free state variables of (est_q / (atol + rtol max(|y_q|, |y_new_q|)))^2 )

over the positions and velocities that are not prescribed (prescribed ones are imposed,
not integrated; the energy integrals are passive and not controlled). A step with
err <= 1 is accepted; the next step is h * min(FAC_MAX, max(FAC_MIN, SAFETY err^(-1/5)))
(no growth right after a rejection), capped at the nominal step. A rejected step (or one
whose stages are not finite, or meet a degenerate spring) is retried with a smaller h and
commits nothing: the accumulated spring angles are committed only on acceptance, from the
FSAL evaluation at y_new.

Output times: the frames are at t = k * every * step; the integrator steps onto them
exactly (a step that would pass one is shortened to end on it), so every frame is an
accepted state, not an interpolant. The shortening does not shrink the next step.

`control` carries the controller between calls: see the C_* indices.
"""

from __future__ import annotations

import math

import numpy as np

from .codes import CONTACTS_FULL, DEGENERATE_SPRING, ENERGY_GROWTH, EVENTS_FULL, NON_FINITE, OK, STEP_TOO_SMALL
from .contact import refresh
from .guard import guard_tick
from .history import commit, events_full
from .jit import kernel
from .rhs import evaluate, measure
from .stepper import all_finite

SAFETY, FAC_MIN, FAC_MAX = 0.9, 0.2, 10.0
MIN_STEP_FRACTION = 1e-12  # of the nominal step: below it the run fails (STEP_TOO_SMALL)
C_STEP, C_ACCEPTED, C_REJECTED, C_TIME, C_STARTED, C_ERROR = range(6)
N_CONTROL = 6


@kernel
def adaptive_advance(
    sc,
    a,
    b,
    e,
    c,
    state,
    committed,
    work,
    stages,
    control,
    guard,
    error_weight,
    first_step,
    n_steps,
    step,
    end_time,
    total_steps,
    every,
    rtol,
    atol,
    frames,
):
    """Integrate from the time of nominal step `first_step` to that of first_step + n_steps,
    recording a frame at every `every`-th nominal step time and at the end of the run (into
    `frames`, scene.FrameRecord, from frame 0 on).

    e = b - b^ (error weights); the tableau must be FSAL. Returns (status, nominal steps
    covered, frames recorded, element index); accepted/rejected counts, the proposed step
    and the time reached are in `control`.
    """
    angles, fx, fy, trial = work
    n_stages = b.size
    size = state.size
    free = 0.0
    for q in range(error_weight.size):
        free += error_weight[q]
    free = max(free, 1.0)
    recorded = np.int64(0)  # not Literal[int](0): one specialisation of measure
    covered = 0
    t = min(first_step * step, end_time)
    control[C_TIME] = t
    if n_steps == 0:
        return OK, 0, 0, -1
    if control[C_STARTED] == 0.0:
        if sc.contact_radius.size > 0 and refresh(sc, state) != OK:
            return CONTACTS_FULL, 0, 0, -1
        status = evaluate(sc, t, state, stages[0], committed, angles, fx, fy)
        commit(sc, committed, angles, t)
        if status != OK:
            return DEGENERATE_SPRING, 0, 0, status - 1
        control[C_STARTED] = 1.0
    h = control[C_STEP]
    floor = MIN_STEP_FRACTION * step
    rejected = False
    last = n_stages - 1
    for j in range(1, n_steps + 1):
        index = first_step + j
        if not (index % every == 0 or index == total_steps or j == n_steps):
            continue
        target = min(index * step, end_time)
        while t < target:
            remaining = target - t
            clipped = h >= remaining
            hh = remaining if clipped else h
            if sc.contact_radius.size > 0 and refresh(sc, state) != OK:  # between attempts
                control[C_STEP] = h
                return CONTACTS_FULL, covered, recorded, -1
            status = OK
            for s in range(1, n_stages):
                for q in range(size):
                    trial[q] = state[q]
                for r in range(s):
                    if a[s, r] != 0.0:
                        coef = hh * a[s, r]
                        stage = stages[r]
                        for q in range(size):
                            trial[q] += coef * stage[q]
                status = max(status, evaluate(sc, t + c[s] * hh, trial, stages[s], committed, angles, fx, fy))
            # trial is now y_new (FSAL: the last row of a is b), imposed at t + hh
            total = 0.0
            for q in range(error_weight.size):
                if error_weight[q] != 0.0:
                    estimate = 0.0
                    for r in range(n_stages):
                        if e[r] != 0.0:
                            estimate += e[r] * stages[r][q]
                    scale = atol + rtol * max(abs(state[q]), abs(trial[q]))
                    ratio = hh * estimate / scale
                    total += ratio * ratio
            err = math.sqrt(total / free)
            control[C_ERROR] = err
            if status == OK and err <= 1.0:
                for q in range(size):
                    state[q] = trial[q]
                    stages[0][q] = stages[last][q]
                t = target if clipped else t + hh
                commit(sc, committed, angles, t)  # history of y_new, from the FSAL evaluation
                control[C_TIME] = t
                control[C_ACCEPTED] += 1.0
                fac = FAC_MAX if err == 0.0 else min(FAC_MAX, max(FAC_MIN, SAFETY * err**-0.2))
                if rejected:
                    fac = min(fac, 1.0)
                proposal = hh * fac
                if clipped and not rejected:
                    proposal = max(proposal, h)
                h = min(proposal, step)
                rejected = False
                if not all_finite(state):
                    control[C_STEP] = h
                    return NON_FINITE, covered, recorded, -1
                if guard_tick(sc, state, guard, 1) != OK:
                    control[C_STEP] = h
                    return ENERGY_GROWTH, covered, recorded, -1
            else:
                control[C_REJECTED] += 1.0
                if status != OK or not math.isfinite(err):
                    fac = FAC_MIN
                else:
                    fac = max(FAC_MIN, SAFETY * err**-0.2)
                h = hh * fac
                rejected = True
                if h < floor:
                    control[C_STEP] = h
                    if status != OK:
                        return DEGENERATE_SPRING, covered, recorded, status - 1
                    return STEP_TOO_SMALL, covered, recorded, -1
        covered = j
        if index % every == 0 or index == total_steps:
            measure(sc, t, state, committed, angles, fx, fy, frames, recorded)
            recorded += 1
            if events_full(sc) and j < n_steps:  # the runner drains the events (at a frame time)
                control[C_STEP] = h
                return EVENTS_FULL, covered, recorded, -1
    control[C_STEP] = h
    return OK, n_steps, recorded, -1
