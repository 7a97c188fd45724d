"""History-dependent laws (brittle, softening damage, plasticity) for one element, and
the commit of their history once per accepted step.

An element's history lives in four slots, the last accepted state's ("committed",
history[q, 0]) and the one implied by the current evaluation ("trial", history[q, 1]):

    [s0, s1, active, broken]
    brittle    s0 = the limit it broke at (elongation or rotation), s1 unused
    softening  s0 = kappa, the largest driving elongation reached, s1 unused
    plastic    s0 = plastic elongation, s1 = accumulated plastic elongation (alpha)
    active     1 while the history grows (damage growing, plastic flow)
    broken     1 once the element carries no force for good (then it is dropped
               from the force loops: it costs nothing afterwards)

Every evaluation, trial stages included, computes its force from the committed history
and the current elongation (the return mapping), so trial stages and rejected steps
never change the history; `commit` makes the evaluation at an accepted state the new
history and records the events (yield = history starts growing, unload = it stops,
break). The same rule for every method.

Energies (for the balance): the stored energy is what unloading would give back; the
dissipated energy is a function of the history alone (exact, independent of the step):
brittle k·l²/2 at the limit l it broke at; softening the work along the envelope up to
kappa minus what the damaged secant stores, ∫₀^κ F_env du − F_env(κ)·κ/2 (the fracture
energy once broken); plastic the plastic work F_y·α + H·α²/2.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .codes import BRITTLE, EXHAUSTED, N_SLOTS, PLASTIC, SOFTENING  # EXHAUSTED: what is left is released as dissipated
from .jit import internal, kernel

S0, S1, ACTIVE, BROKEN = range(N_SLOTS)
YIELD, BREAK, UNLOAD = 1, 2, 3
"""Event kinds (netCDF flag values)."""
SPRING_ELEMENT, ROTATIONAL_ELEMENT = 0, 1


@internal
def envelope(pool, start, kappa):
    """Softening envelope F_env(kappa) for kappa > limit: linear to zero at u_f, or exponential."""
    k, limit, shape, width = pool[start], pool[start + 1], pool[start + 2], pool[start + 3]
    strength = k * limit
    if shape == 0.0:
        return max(0.0, strength * (width - kappa) / (width - limit))
    return strength * math.exp(-(kappa - limit) / width)


@kernel
def response(kind, pool, start, x, s0, s1):
    """(force, s0, s1, active, broken) at elongation x from the committed history (s0, s1)."""
    k = pool[start]
    if kind == BRITTLE:
        if x > pool[start + 1]:
            return 0.0, pool[start + 1], 0.0, 0.0, 1.0
        if x < -pool[start + 2]:
            return 0.0, pool[start + 2], 0.0, 0.0, 1.0
        return k * x, 0.0, 0.0, 0.0, 0.0
    if kind == SOFTENING:
        limit, symmetric = pool[start + 1], pool[start + 4] != 0.0
        drive = abs(x) if symmetric else x
        kappa = max(s0, drive)
        if kappa <= limit:
            return k * x, kappa, 0.0, 0.0, 0.0
        remaining = envelope(pool, start, kappa)
        if remaining <= EXHAUSTED * k * limit:
            return 0.0, kappa, 0.0, 0.0, 1.0
        active = 1.0 if drive > s0 else 0.0
        if x >= 0.0 or symmetric:
            return remaining / kappa * x, kappa, 0.0, active, 0.0
        return k * x, kappa, 0.0, active, 0.0  # a crack closes: compression at full stiffness
    if kind == PLASTIC:  # return mapping with linear isotropic hardening H
        plastic, alpha = s0, s1
        force = k * (x - plastic)
        excess = abs(force) - (pool[start + 1] + pool[start + 2] * alpha)
        if excess > 0.0:
            flow = excess / (k + pool[start + 2])
            plastic += flow if force > 0.0 else -flow
            alpha += flow
            return k * (x - plastic), plastic, alpha, 1.0, 0.0
        return force, plastic, alpha, 0.0, 0.0
    return math.nan, s0, s1, 0.0, 0.0  # a code without a branch: reported as non-finite


@kernel
def stored_energy(kind, pool, start, x, s0, s1, broken):
    """Elastic energy the element gives back on unloading, in the history (s0, s1)."""
    if broken != 0.0:
        return 0.0
    k = pool[start]
    if kind == BRITTLE:
        return 0.5 * k * x * x
    if kind == SOFTENING:
        if s0 <= pool[start + 1] or (x < 0.0 and pool[start + 4] == 0.0):
            return 0.5 * k * x * x
        return 0.5 * envelope(pool, start, s0) / s0 * x * x
    if kind == PLASTIC:
        return 0.5 * k * (x - s0) * (x - s0)
    return math.nan


@kernel
def dissipated_energy(kind, pool, start, s0, s1, broken):
    """Energy dissipated by damage or plasticity in the history (s0, s1)."""
    k = pool[start]
    if kind == BRITTLE:
        return 0.5 * k * s0 * s0 if broken != 0.0 else 0.0
    if kind == SOFTENING:
        limit, shape, width = pool[start + 1], pool[start + 2], pool[start + 3]
        if s0 <= limit:
            return 0.0
        kappa = min(s0, width) if shape == 0.0 else s0
        strength = k * limit
        if shape == 0.0:  # ∫ of the linear branch from limit to kappa
            work = strength / (width - limit) * (width * (kappa - limit) - 0.5 * (kappa * kappa - limit * limit))
        else:
            work = strength * width * (1.0 - math.exp(-(kappa - limit) / width))
        work += 0.5 * strength * limit
        if broken != 0.0:
            return work
        return work - 0.5 * envelope(pool, start, kappa) * kappa
    if kind == PLASTIC:
        return pool[start + 1] * s1 + 0.5 * pool[start + 2] * s1 * s1
    return math.nan


@internal
def damage(kind, pool, start, s0, broken):
    """Loss of secant stiffness in [0, 1] (1 = broken; plasticity: 0)."""
    if broken != 0.0:
        return 1.0
    if kind == SOFTENING and s0 > pool[start + 1]:
        return 1.0 - envelope(pool, start, s0) / (pool[start] * s0)
    return 0.0


@internal
def commit_elements(history, index, counts, slot, element_type, t, events):
    """Make the trial history of the live elements the committed one; record events;
    drop broken elements from the live list index[1] (swap with the last live one)."""
    live = index[1]
    m = 0
    count = counts[slot]
    while m < count:
        q = live[m]
        committed, trial = history[q, 0], history[q, 1]
        kind = 0
        if trial[BROKEN] != 0.0:
            kind = BREAK
        elif trial[ACTIVE] != 0.0 and committed[ACTIVE] == 0.0:
            kind = YIELD
        elif trial[ACTIVE] == 0.0 and committed[ACTIVE] != 0.0:
            kind = UNLOAD
        for v in range(N_SLOTS):
            committed[v] = trial[v]
        if kind != 0:
            e = counts[2]
            if e < events.shape[0]:
                events[e, 0] = t
                events[e, 1] = kind
                events[e, 2] = element_type
                events[e, 3] = index[0, q]
            counts[2] = e + 1
        if kind == BREAK:
            count -= 1
            live[m] = live[count]
            live[count] = q
            continue
        m += 1
    counts[slot] = count


@internal
def commit(sc, committed, angles, t):
    """The evaluation just made is at an accepted state (time t): commit its accumulated
    rotations and element history."""
    for r in range(angles.size):  # (a loop: slice assignment may allocate a copy)
        committed[r] = angles[r]
    if sc.spring_history.shape[0] > 0:
        commit_elements(
            sc.spring_history, sc.hist_spring, sc.hist_counts, np.int64(0), np.int64(SPRING_ELEMENT), t, sc.events
        )
    if sc.rot_history.shape[0] > 0:
        commit_elements(
            sc.rot_history, sc.hist_rot, sc.hist_counts, np.int64(1), np.int64(ROTATIONAL_ELEMENT), t, sc.events
        )


@njit(cache=True, error_model="numpy", inline="always")
def events_full(sc):
    """True when the event buffer may not hold another commit's events: the runner drains it."""
    return sc.hist_counts[2] > sc.events.shape[0] - 2 * (sc.spring_history.shape[0] + sc.rot_history.shape[0])
