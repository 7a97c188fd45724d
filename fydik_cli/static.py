"""Static equilibrium of the compiled scene at one time: Newton–Raphson on the tangent
stiffness (tangent.py) with a backtracking line search, from a starting state (the
previous step's equilibrium, the new time's prescriptions imposed).

The unbalanced force R(x) = F(x) on the free dofs is the engine's own force evaluation
(engine/rhs.evaluate, velocities zero: neither damping nor anything else that moves
enters), so an equilibrium here is one of the forces a dynamic run integrates. K = −dF/dx
on the free dofs; a Newton step solves K Δx = R (scipy's sparse direct solver) and is
shortened by halving until the Euclidean norm of R decreases (Armijo's sufficient
decrease) or the energy along it is near its least (`_line_search`): far from an
equilibrium, where the full step overshoots, the line search keeps the iteration
descending. Where K is singular or its step finds no decrease, the tangent
is shifted (`SHIFTS`, Levenberg–Marquardt) until a step does.

Converged when max |R| over the free dofs <= tolerance × the force scale: the largest
applied force (loads and gravity) or internal force (every other force on any dof,
supports' included), whichever is larger, now or at an earlier converged step (a floor of
1e-300 for a scene with no force).
Laws with history are evaluated from their committed history throughout (as the engine
does between commits); the caller commits once the step has converged.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import scipy.sparse.linalg as spla

from .modes import symmetric_factor
from .tangent import assemble, element_response, free_dofs, rotations, stiffness

TINY = 1e-300
SHIFTS = (0.0, 1e-8, 1e-6, 1e-4, 1e-2, 1.0)
"""The tangent K, then K + s d I (d the largest diagonal entry of K) for each s in turn,
when K is singular or its step does not lower the unbalance (a string loaded across while
straight has no transverse stiffness): a Levenberg–Marquardt shift, which turns the step
towards the forces' direction and shortens it until one lowers the unbalance."""
LINE_SEARCH_HALVINGS = 30
SUFFICIENT_DECREASE = 1e-4
SLOPE_DECREASE = 0.5
RELAXATION_STEPS = 20_000
"""Dynamic relaxation's budget of force evaluations, when Newton finds no step."""


@dataclass
class Outcome:
    """How a step's iteration ended: `converged`, the Newton `iterations` taken, the largest
    unbalanced force `residual` (N) against the force `scale` it was measured by, `dof` the
    free dof (engine layout) that carries it, and `reason` when it did not converge."""

    converged: bool
    iterations: int
    residual: float
    scale: float
    dof: int
    reason: str = ""


class Equilibrium:
    """The Newton solver of one compiled scene; `solve` changes the state in place."""

    def __init__(self, compiled, tolerance: float, max_iterations: int):
        self.compiled, self.tolerance, self.max_iterations = compiled, tolerance, max_iterations
        sc = compiled.scene
        self.n = compiled.n_points
        self.free = free_dofs(sc)
        self.deriv = np.zeros(compiled.initial_state.size)
        self.applied_x, self.applied_y = np.zeros(self.n), np.zeros(self.n)
        self.peak = np.zeros(1)
        """[the largest force scale of a converged step so far] (`scale`; an array: a
        checkpoint carries it)."""

    def outcome(self, converged: bool, iterations: int, residual: np.ndarray, scale: float, reason: str = ""):
        """The Outcome at this residual (free dofs): its largest unbalance and where it is."""
        worst = int(np.argmax(np.abs(residual))) if residual.size else 0
        largest = float(np.abs(residual[worst])) if residual.size else 0.0
        return Outcome(converged, iterations, largest, scale, int(self.free[worst]) if self.free.size else -1, reason)

    def verdict(self, iterations: int, residual: np.ndarray, scale: float) -> Outcome | None:
        """How a Newton iteration ends at this residual (free dofs), if it ends: converged (the
        largest unbalance within tolerance of `scale`) or out of iterations; None: go on."""
        largest = float(np.abs(residual).max()) if residual.size else 0.0
        if largest <= self.tolerance * scale:
            self.peak[0] = scale
            return self.outcome(True, iterations, residual, scale)
        if iterations >= self.max_iterations:
            reason = f"not converged in {self.max_iterations} iterations (solver.max_iterations)"
            return self.outcome(False, iterations, residual, scale, reason)
        return None

    def forces(self, t: float, state: np.ndarray, committed: np.ndarray, work) -> tuple[np.ndarray, int]:
        """(every force on the 2n dofs at the state, the engine's status). Prescriptions imposed
        on `state` first, every velocity zero."""
        from .engine.rhs import evaluate

        n = self.n
        angles, fx, fy, _ = work
        state[2 * n : 4 * n] = 0.0
        status = evaluate(self.compiled.scene, t, state, self.deriv, committed, angles, fx, fy)
        state[2 * n : 4 * n] = 0.0  # a prescribed motion's rate: not a velocity of an equilibrium
        return np.concatenate([fx, fy]), int(status)

    def applied(self, t: float, state: np.ndarray) -> np.ndarray:
        """The loads and gravity on the 2n dofs at time t (the engine's point forces; damping
        is zero at rest)."""
        from .engine.rhs import point_forces

        point_forces(self.compiled.scene, t, state, self.applied_x, self.applied_y)
        return np.concatenate([self.applied_x, self.applied_y])

    def scale(self, t: float, state: np.ndarray, total: np.ndarray) -> float:
        """The force the unbalance is measured against: the largest applied or internal
        force now or at any converged step before (`peak`: a structure unloaded to zero
        carries nothing, and its unbalance is then the round-off of the forces it had)."""
        applied = self.applied(t, state.copy())
        now = max(float(np.abs(applied).max(initial=0.0)), float(np.abs(total - applied).max(initial=0.0)))
        return max(now, float(self.peak[0]), TINY)

    def solve(self, t: float, state: np.ndarray, committed: np.ndarray, work) -> Outcome:
        """Iterate from `state` to the equilibrium at time t (in place); the Outcome says how it ended."""
        free, n = self.free, self.n
        total, status = self.forces(t, state, committed, work)
        iterations = 0
        while True:
            residual = total[free]
            if status != 0 or not np.all(np.isfinite(residual)):
                return self._failed(
                    iterations, residual, total, t, state, "the forces became non-finite or an element degenerate"
                )
            scale = self.scale(t, state, total)
            verdict = self.verdict(iterations, residual, scale)
            if verdict is not None:
                return verdict
            k = consistent_stiffness(self.compiled.scene, state[: 2 * n], committed)[free][:, free].tocsc()
            iterations += 1
            for shift in SHIFTS:
                step = linear_solve(k, residual, shift)
                moved = None if step is None else self._line_search(t, state, committed, work, step, residual)
                if moved is not None:
                    total, status = moved
                    break
            else:
                start = state.copy()
                relaxed = self.relax(t, state, committed, work)
                if relaxed.converged:
                    relaxed.iterations += iterations
                    return relaxed
                state[...] = start
                return self.outcome(
                    False,
                    iterations,
                    residual,
                    scale,
                    "no Newton step, even on a shifted tangent, lowers the unbalance, nor did dynamic "
                    f"relaxation reach an equilibrium in {RELAXATION_STEPS:,} steps (past a limit point of the "
                    "load, a mechanism, or too large a step)",
                )

    def _line_search(self, t, state, committed, work, step, residual):
        """Move the state along `step`, halving it until the step is acceptable: the
        unbalance's norm falls below (1 − 1e-4 α) `norm` (Armijo), or the work of the
        unbalance along the step, s(α) = Δx · R(x + α Δx), is at most half its value at
        α = 0 in magnitude (the energy along the step is near its least: Crisfield's line
        search). The second lets a full Newton step through that leaves a large force in a
        stiff direction it barely moves (an axial spring ~1e4 times stiffer than the
        bending: the norm alone halved those steps, 11 iterations a step instead of 4).
        (the forces, the status) at the state it moved to, or None (the state as it was)
        when no halving is acceptable."""
        n, free = self.n, self.free
        start = state[: 2 * n].copy()
        norm = float(np.linalg.norm(residual))
        slope = abs(float(step @ residual))
        alpha = 1.0
        for _ in range(LINE_SEARCH_HALVINGS):
            state[: 2 * n] = start
            state[free] += alpha * step
            total, status = self.forces(t, state, committed, work)
            trial = total[free]
            if status == 0 and np.all(np.isfinite(trial)):
                if np.linalg.norm(trial) <= (1.0 - SUFFICIENT_DECREASE * alpha) * norm:
                    return total, status
                if abs(float(step @ trial)) <= SLOPE_DECREASE * slope:
                    return total, status
            alpha *= 0.5
        state[: 2 * n] = start
        return None

    def relax(self, t: float, state: np.ndarray, committed: np.ndarray, work, steps: int = RELAXATION_STEPS):
        """Dynamic relaxation with kinetic damping (Barnes), the fallback where Newton finds
        no step: x'' = R(x) / M with fictitious masses, the same for x and y of a point,
        twice the larger of its two rows' Σ_j |K_ij| (Gershgorin: the leapfrog at a unit
        step is stable below four times that, and the factor two and the sharing leave
        room for the elements to turn and stretch between resets), every velocity zeroed at
        each peak of the kinetic energy (the state stepped back there), the masses renewed
        from the tangent at each reset. Moves downhill in energy, so it finds a stable
        equilibrium where one is within reach (the new branch of a snap-through under load
        control). Changes the state in place; the Outcome counts its force evaluations as
        iterations."""
        free = self.free
        velocity = np.zeros(free.size)
        total, status = self.forces(t, state, committed, work)
        masses = self._relaxation_masses(state, committed)
        kinetic = 0.0
        for evaluation in range(1, steps + 1):
            residual = total[free]
            if status != 0 or not np.all(np.isfinite(residual)):
                break
            scale = self.scale(t, state, total)
            if residual.size == 0 or float(np.abs(residual).max()) <= self.tolerance * scale:
                self.peak[0] = scale
                return self.outcome(True, evaluation, residual, scale)
            with np.errstate(all="ignore"):
                velocity += residual / masses
                now = float(masses @ velocity**2)
            if not np.isfinite(now):
                break
            if now < kinetic:  # past the peak: back to where it was, at rest
                state[free] -= velocity - residual / masses
                velocity[:] = 0.0
                kinetic = 0.0
                masses = self._relaxation_masses(state, committed)
            else:
                kinetic = now
                state[free] += velocity
            total, status = self.forces(t, state, committed, work)
        finite = np.where(np.isfinite(total[free]), np.abs(total[free]), np.inf)
        worst = int(np.argmax(finite)) if finite.size else 0
        return Outcome(False, steps, float(finite[worst]) if finite.size else 0.0, TINY, int(free[worst]))

    def _relaxation_masses(self, state, committed) -> np.ndarray:
        """From tangent.py's stiffness (a yielding element's elastic k: never softer than the
        consistent tangent, so the step stays stable where that one vanishes)."""
        n = self.n
        rows = np.asarray(abs(stiffness(self.compiled.scene, state[: 2 * n], committed)).sum(axis=1)).ravel()
        per_point = 2.0 * np.maximum(rows[:n], rows[n:])  # as the elements turn, x and y trade stiffness
        masses = np.concatenate([per_point, per_point])[self.free]
        return np.maximum(masses, max(float(masses.max(initial=0.0)), TINY) * 1e-12)

    def unstable_modes(self, state: np.ndarray, committed: np.ndarray) -> int:
        """The number of negative eigenvalues of the tangent on the free dofs at `state`
        (Sylvester's inertia of K = L D Lᵀ: the signs of D, from SuperLU's symmetric mode,
        as `fydik modes --buckling` counts them); -1 where it is not known (K singular, or
        SuperLU pivoted off the diagonal after all)."""
        n = self.n
        k = consistent_stiffness(self.compiled.scene, state[: 2 * n], committed)[self.free][:, self.free].tocsc()
        if k.shape[0] == 0:
            return 0
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            _, negative = symmetric_factor(k)
        return -1 if negative is None else negative

    def _failed(self, iterations, residual, total, t, state, reason) -> Outcome:
        finite = np.where(np.isfinite(residual), np.abs(residual), np.inf)
        worst = int(np.argmax(finite)) if finite.size else 0
        return Outcome(
            False,
            iterations,
            float(finite[worst]) if finite.size else 0.0,
            TINY,
            int(self.free[worst]) if self.free.size else -1,
            reason,
        )


def linear_solve(k, residual: np.ndarray, shift: float) -> np.ndarray | None:
    """(K + shift · max diag(K) · I)⁻¹ R, or None where that is singular (or not finite).
    K is symmetric: SuperLU's symmetric mode with a minimum-degree ordering of K + Kᵀ
    (diagonal pivots preferred, off-diagonal ones where needed), 2.3 times faster than
    spsolve's COLAMD on the 100 x 100 lattice's tangent (CPU 0.33 s against 0.76 s)."""
    import scipy.sparse as sp

    if shift:
        diagonal = float(np.abs(k.diagonal()).max(initial=0.0)) or 1.0
        k = (k + shift * diagonal * sp.identity(k.shape[0], format="csc")).tocsc()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            step = spla.splu(k, permc_spec="MMD_AT_PLUS_A", options={"SymmetricMode": True}).solve(residual)
        except RuntimeError:  # an exactly singular factor
            return None
    return step if np.all(np.isfinite(step)) else None


def consistent_stiffness(sc, positions: np.ndarray, committed: np.ndarray):
    """tangent.stiffness with the elements of history-dependent laws linearised as the
    engine evaluates them between commits (the return mapping from the committed history,
    engine/history.response): their force is that response and their slope its central
    difference, so a yielding element contributes k H / (k + H) and a softening one its
    falling envelope — the consistent tangent that keeps Newton quadratic on those branches
    (tangent.py's unloading stiffness, right for a vibration, makes it crawl there: a
    contraction of k / (k + H) an iteration, ~115 iterations to 1e-9 for H = k / 5)."""
    n = sc.mass.size
    x, y = positions[:n], positions[n : 2 * n]
    force, k_t, moment, k_r = element_response(sc, x, y, committed)
    if sc.hist_spring[0].size:
        elongation = np.hypot(x[sc.spring_j] - x[sc.spring_i], y[sc.spring_j] - y[sc.spring_i]) - sc.spring_rest
        _history_responses(
            sc,
            sc.spring_law,
            sc.spring_start,
            elongation,
            sc.hist_spring[0],
            sc.spring_history,
            force,
            k_t,
            sc.spring_rest,
        )
    if sc.hist_rot[0].size:
        rotation = rotations(sc, x, y, committed) - sc.rot_rest
        _history_responses(sc, sc.rot_law, sc.rot_start, rotation, sc.hist_rot[0], sc.rot_history, moment, k_r, None)
    return assemble(sc, x, y, force, k_t, moment, k_r)


def _history_responses(sc, kinds, starts, u, elements, history, values, slopes, lengths) -> None:
    """The engine's response and its central-difference slope for each live history element
    (in place in `values`, `slopes`); a broken one keeps tangent.py's zeros."""
    from .engine.history import BROKEN, S0, S1, response

    pool = sc.law_pool
    for q, e in enumerate(elements):
        if history[q, 0, BROKEN] != 0.0:
            continue
        kind, start, s0, s1 = int(kinds[e]), int(starts[e]), history[q, 0, S0], history[q, 0, S1]
        reference = 1e-3 * (lengths[e] if lengths is not None else 1.0)
        delta = 1e-7 * max(abs(u[e]), reference)
        values[e] = response(kind, pool, start, u[e], s0, s1)[0]
        above = response(kind, pool, start, u[e] + delta, s0, s1)[0]
        below = response(kind, pool, start, u[e] - delta, s0, s1)[0]
        slopes[e] = (above - below) / (2.0 * delta)
