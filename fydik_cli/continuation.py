"""Arc-length continuation of a static analysis (`solver.control: arc_length`): the
equilibrium path of proportional loads followed through its limit points, where load
control has no equilibrium to step to (a snap-through).

The loads are the scenario's at t = 0 plus the load factor λ times their change up to the
end time: F_ext(λ) = F(0) + λ q, q = F(end_time) − F(0) (the loads and gravity with their
time functions at those two times), so that λ = 1 is the scenario's end load. The
unbalance R(u, λ) = F_int(u) + F(0) + λ q on the free dofs (the engine's forces at rest,
static.Equilibrium.forces at t = 0, plus λ q). Each increment adds an arc length Δs to
the path (Crisfield's cylindrical arc length, 1981): ‖Δu‖ = Δs, Δu the free dofs'
displacement over the increment; λ is the extra unknown that constraint determines.

- Predictor: δu_t = K⁻¹ q on the tangent K = −∂R/∂u at the last equilibrium, Δλ = ±Δs /
  ‖δu_t‖, the sign that of Δu_prev · δu_t (the last increment's direction: the path goes
  on the way it came; the first increment loads, +). The sign of det K would turn the path
  back at a bifurcation as well as at a limit point; the direction does not.
- Corrector: Newton on (u, λ) under the constraint: δu = δu_r + δλ δu_t, δu_r = K⁻¹ R,
  δλ the root of ‖Δu + δu‖² = Δs² that keeps Δu + δu nearest the direction of Δu
  (Crisfield's choice: the larger (Δu + δu) · Δu); converged as static.py measures it.
- Step size: the next Δs = Δs · min(2, sqrt(I_d / max(I, 1))), I the iterations the
  increment took, I_d = `arc_length.iterations` (Crisfield's rule), at most
  `max_length`. An increment that does not converge (the iterations run out, the
  constraint has no real root, the forces degenerate) is retried from the last
  equilibrium with half the arc length, at most CUTS times.
"""

from __future__ import annotations

import math

import numpy as np

from .static import Equilibrium, Outcome, consistent_stiffness, linear_solve

CUTS = 10
"""Halvings of an increment's arc length before the path is given up (1/1024 of it)."""
GROWTH = 2.0
"""The most an arc length grows from one increment to the next."""
MAX_RATIO = 10.0
"""The default largest arc length, in first increments."""
A_LENGTH, A_LOAD_FACTOR, A_FIRST = 0, 1, 2
"""The carried numbers (`numbers`): the next arc length (0: not started), λ, the first arc length."""


class Continuation(Equilibrium):
    """static.Equilibrium with the loads F(0) + λ q: `solve` takes one arc-length increment
    (whatever the time it is given: the time counts the increments) and leaves λ in
    `load_factor`. Prescriptions are constant (the scenario refuses prescribed motions)."""

    def __init__(self, compiled, tolerance: float, max_iterations: int):
        super().__init__(compiled, tolerance, max_iterations)
        settings = compiled.arc_length
        self.target = settings.iterations if settings is not None else 4
        self.length = settings.length if settings is not None else None
        self.max_length = settings.max_length if settings is not None else None
        start = compiled.initial_state.copy()
        self.base = super().applied(0.0, start)
        self.reference = super().applied(compiled.end_time, start) - self.base
        self.numbers = np.zeros(3)
        """[the next arc length, λ, the first arc length] (an array: a checkpoint carries it)."""
        self.previous = np.zeros(self.free.size)
        """The last increment's displacement Δu of the free dofs (its direction sets the next's)."""

    @property
    def load_factor(self) -> float:
        return float(self.numbers[A_LOAD_FACTOR])

    def no_load(self) -> bool:
        """Nothing the load factor scales acts on a free dof: no path to follow."""
        return not np.any(self.reference[self.free])

    def forces(self, t, state, committed, work):
        total, status = super().forces(0.0, state, committed, work)
        return total + self.numbers[A_LOAD_FACTOR] * self.reference, status

    def applied(self, t, state):
        return self.base + self.numbers[A_LOAD_FACTOR] * self.reference

    def solve(self, t, state, committed, work) -> Outcome:
        """One increment from the equilibrium in `state` (in place); halved where it fails."""
        n, free = self.n, self.free
        start = state[: 2 * n].copy()
        load_factor = self.load_factor
        stiffness = consistent_stiffness(self.compiled.scene, state[: 2 * n], committed)[free][:, free].tocsc()
        tangent = _tangent_solve(stiffness, self.reference[free])
        if tangent is None:
            return self._failed(0, np.zeros(free.size), None, t, state, "the tangent stiffness is singular")
        length = self.numbers[A_LENGTH]
        if length == 0.0:  # the first increment
            first = self.length or self.compiled.step / self.compiled.end_time * float(np.linalg.norm(tangent))
            self.numbers[A_FIRST] = length = first
        outcome = None
        for _ in range(CUTS + 1):
            outcome = self._increment(state, committed, work, stiffness, tangent, length)
            if outcome.converged:
                self.numbers[A_LENGTH] = self._next_length(length, outcome.iterations)
                return outcome
            state[: 2 * n] = start
            self.numbers[A_LOAD_FACTOR] = load_factor
            length *= 0.5
        outcome.reason = (
            f"{outcome.reason}, and on each of {CUTS} halvings of the arc length (down to {length * 2:.3g} m)"
        )
        return outcome

    def _next_length(self, length: float, iterations: int) -> float:
        grown = length * min(GROWTH, math.sqrt(self.target / max(iterations, 1)))
        largest = self.max_length or MAX_RATIO * self.numbers[A_FIRST]
        return min(grown, largest)

    def _increment(self, state, committed, work, stiffness, tangent, length) -> Outcome:
        """Predictor and corrector of one increment of arc length `length` (module docstring)."""
        n, free = self.n, self.free
        origin = state[free].copy()
        direction = 1.0 if not np.any(self.previous) else math.copysign(1.0, float(self.previous @ tangent))
        moved = direction * length / float(np.linalg.norm(tangent)) * tangent
        self.numbers[A_LOAD_FACTOR] += direction * length / float(np.linalg.norm(tangent))
        state[free] = origin + moved
        iterations = 0
        while True:
            total, status = self.forces(0.0, state, committed, work)
            residual = total[free]
            if status != 0 or not np.all(np.isfinite(residual)):
                return self._failed(iterations, residual, total, 0.0, state, "the forces became non-finite")
            scale = self.scale(0.0, state, total)
            verdict = self.verdict(iterations, residual, scale)
            if verdict is not None:
                if verdict.converged:
                    self.previous[:] = moved
                return verdict
            iterations += 1
            stiffness = consistent_stiffness(self.compiled.scene, state[: 2 * n], committed)[free][:, free].tocsc()
            correction = linear_solve(stiffness, residual, 0.0)
            tangent = _tangent_solve(stiffness, self.reference[free])
            if correction is None or tangent is None:
                return self.outcome(False, iterations, residual, scale, "the tangent stiffness is singular")
            change = _constrained_change(moved, correction, tangent, length)
            if change is None:
                return self.outcome(False, iterations, residual, scale, "the arc-length constraint has no real root")
            moved = moved + correction + change * tangent
            self.numbers[A_LOAD_FACTOR] += change
            state[free] = origin + moved


def _tangent_solve(stiffness, reference):
    """K⁻¹ q, on K shifted by 1e-12 of its largest diagonal entry where K is exactly singular
    (a limit point hit exactly)."""
    solved = linear_solve(stiffness, reference, 0.0)
    return solved if solved is not None else linear_solve(stiffness, reference, 1e-12)


def _constrained_change(moved, correction, tangent, length) -> float | None:
    """δλ with ‖moved + correction + δλ tangent‖ = length: of the two roots, the one whose
    new displacement points most nearly the way `moved` does; None where there is no real root."""
    base = moved + correction
    a = float(tangent @ tangent)
    b = 2.0 * float(tangent @ base)
    c = float(base @ base) - length * length
    discriminant = b * b - 4.0 * a * c
    if a == 0.0 or discriminant < 0.0:
        return None
    root = math.sqrt(discriminant)
    candidates = ((-b + root) / (2.0 * a), (-b - root) / (2.0 * a))
    return max(candidates, key=lambda change: float((base + change * tangent) @ moved))
