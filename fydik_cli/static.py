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
supports' included), whichever is larger (a floor of 1e-300 for a scene with no force).
Laws with history are evaluated from their committed history throughout (as the engine
does between commits); the caller commits once the step has converged.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import scipy.sparse.linalg as spla

from .tangent import free_dofs, stiffness

TINY = 1e-300
SHIFTS = (0.0, 1e-8, 1e-6, 1e-4, 1e-2, 1.0)
"""The tangent K, then K + s d I (d the largest diagonal entry of K) for each s in turn,
when K is singular or its step does not lower the unbalance (a string loaded across while
straight has no transverse stiffness): a Levenberg–Marquardt shift, which turns the step
towards the forces' direction and shortens it until one lowers the unbalance."""
LINE_SEARCH_HALVINGS = 30
SUFFICIENT_DECREASE = 1e-4
SLOPE_DECREASE = 0.5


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
        applied = self.applied(t, state.copy())
        return max(float(np.abs(applied).max(initial=0.0)), float(np.abs(total - applied).max(initial=0.0)), TINY)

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
            worst = int(np.argmax(np.abs(residual))) if residual.size else 0
            largest = float(np.abs(residual[worst])) if residual.size else 0.0
            if largest <= self.tolerance * scale:
                return Outcome(True, iterations, largest, scale, int(free[worst]) if free.size else -1)
            if iterations >= self.max_iterations:
                return Outcome(
                    False,
                    iterations,
                    largest,
                    scale,
                    int(free[worst]),
                    f"not converged in {self.max_iterations} iterations (solver.max_iterations)",
                )
            k = stiffness(self.compiled.scene, state[: 2 * n], committed)[free][:, free].tocsc()
            iterations += 1
            norm = float(np.linalg.norm(residual))
            for shift in SHIFTS:
                step = _solve(k, residual, shift)
                if step is not None and self._line_search(t, state, committed, work, step, norm):
                    break
            else:
                total, status = self.forces(t, state, committed, work)
                return Outcome(
                    False,
                    iterations,
                    largest,
                    scale,
                    int(free[worst]),
                    "no Newton step, even on a shifted tangent, lowers the unbalance (past a limit point "
                    "of the load, a mechanism, or too large a step)",
                )
            total, status = self.forces(t, state, committed, work)

    def _line_search(self, t, state, committed, work, step, norm) -> bool:
        """Move the state along `step`, halving it until the step is acceptable: the
        unbalance's norm falls below (1 − 1e-4 α) `norm` (Armijo), or the work of the
        unbalance along the step, s(α) = Δx · R(x + α Δx), is at most half its value at
        α = 0 in magnitude (the energy along the step is near its least: Crisfield's line
        search). The second lets a full Newton step through that leaves a large force in a
        stiff direction it barely moves (an axial spring ~1e4 times stiffer than the
        bending: the norm alone halved those steps, 11 iterations a step instead of 4).
        True when it moved the state, False (the state as it was) when no halving is."""
        n, free = self.n, self.free
        start = state[: 2 * n].copy()
        total, _ = self.forces(t, state, committed, work)
        slope = abs(float(step @ total[free]))
        alpha = 1.0
        for _ in range(LINE_SEARCH_HALVINGS):
            state[: 2 * n] = start
            state[free] += alpha * step
            total, status = self.forces(t, state, committed, work)
            trial = total[free]
            if status == 0 and np.all(np.isfinite(trial)):
                if np.linalg.norm(trial) <= (1.0 - SUFFICIENT_DECREASE * alpha) * norm:
                    return True
                if abs(float(step @ trial)) <= SLOPE_DECREASE * slope:
                    return True
            alpha *= 0.5
        state[: 2 * n] = start
        return False

    def unstable_modes(self, state: np.ndarray, committed: np.ndarray) -> int:
        """The number of negative eigenvalues of the tangent on the free dofs at `state`
        (Sylvester's inertia of K = L D Lᵀ: the signs of D, from SuperLU's symmetric mode,
        as `fydik modes --buckling` counts them); -1 where it is not known (K singular, or
        SuperLU pivoted off the diagonal after all)."""
        n = self.n
        k = stiffness(self.compiled.scene, state[: 2 * n], committed)[self.free][:, self.free].tocsc()
        if k.shape[0] == 0:
            return 0
        try:
            with np.errstate(all="ignore"), warnings.catch_warnings():
                warnings.simplefilter("ignore")
                factor = spla.splu(
                    k, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True}
                )
        except RuntimeError:  # exactly singular
            return -1
        if not np.array_equal(factor.perm_r, factor.perm_c):
            return -1
        return int(np.sum(factor.U.diagonal() < 0))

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


def _solve(k, residual: np.ndarray, shift: float) -> np.ndarray | None:
    """(K + shift · max diag(K) · I)⁻¹ R, or None where that is singular (or not finite)."""
    import scipy.sparse as sp

    if shift:
        diagonal = float(np.abs(k.diagonal()).max(initial=0.0)) or 1.0
        k = (k + shift * diagonal * sp.identity(k.shape[0], format="csc")).tocsc()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            step = spla.spsolve(k, residual)
        except RuntimeError:  # an exactly singular factor
            return None
    return step if np.all(np.isfinite(step)) else None
