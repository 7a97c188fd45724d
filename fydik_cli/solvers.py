"""The time-integration methods, as data: explicit Runge–Kutta tableaus that check
themselves, and the one stepper that is not a tableau (velocity Verlet).

Adding an explicit method is one entry in METHODS: the scenario's `solver.method`, the
accuracy study, the stable-step estimate and the runner all read it from there. A tableau
checks its shapes, that it is explicit, that its rows sum to c, and every order condition
up to its stated order (the rooted trees of Butcher's theory: 1, 1, 2, 4, 9 conditions of
orders 1 … 5); an embedded pair checks its error weights the same way.

Each method carries what the others need of it: `loop`, the name of the class that runs
it (in fydik_cli/loops.py, which finds it by that name: which compiled loop, its
arguments, what it carries between calls); `dynamic`, whether it integrates the motion
(the static analysis does not: the accuracy study leaves it out);
`adaptive`, whether its step is error-controlled; `amplification_excess` and
`imaginary_limit`, its stability function on the damped oscillator (stability.py). Nothing
outside this module asks what kind a method is. A method of a new kind is a spec here, a
kernel in engine/ and a loop in loops.py. `kind` names the three:
  "explicit"  fixed step, tableau (engine/stepper.py: `advance`; loops.ExplicitLoop)
  "adaptive"  embedded pair with error control (engine/adaptive.py; loops.AdaptiveLoop)
  "verlet"    velocity Verlet (engine/verlet.py; loops.VerletLoop)
  "static"    equilibria along the load path (static.py, Newton on tangent.py; loops.StaticLoop)

Data and numpy only: the scenario layer imports it, so it names its loop rather than
import it (loops.py reaches the engine).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from functools import cache, cached_property

import numpy as np


@cache
def rooted_trees(order: int) -> tuple:
    """All rooted trees with `order` nodes; a tree is the sorted tuple of its subtrees."""
    if order == 1:
        return ((),)

    def graft(tree):  # every tree obtained by adding one leaf to some node of `tree`
        yield tuple(sorted(tree + ((),)))
        for index, child in enumerate(tree):
            for grown in graft(child):
                yield tuple(sorted(tree[:index] + (grown,) + tree[index + 1 :]))

    return tuple(sorted({grown for tree in rooted_trees(order - 1) for grown in graft(tree)}))


def _density(tree) -> int:
    """gamma(t) = |t| * product of the children's densities."""

    def size(t):
        return 1 + sum(size(c) for c in t)

    value = size(tree)
    for child in tree:
        value *= _density(child)
    return value


def _stage_weights(a: np.ndarray, tree) -> np.ndarray:
    """The elementary-weight vector of a tree at the stages: prod over children of A @ Phi(child)."""
    phi = np.ones(a.shape[0])
    for child in tree:
        phi = phi * (a @ _stage_weights(a, child))
    return phi


def order_defects(a: np.ndarray, b: np.ndarray, order: int) -> list[tuple[int, float]]:
    """(tree order, b . Phi(t) - 1/gamma(t)) for every rooted tree up to `order`."""
    return [
        (p, float(b @ _stage_weights(a, tree) - 1.0 / _density(tree)))
        for p in range(1, order + 1)
        for tree in rooted_trees(p)
    ]


@dataclass(frozen=True)
class Tableau:
    """Butcher tableau (a, b, c) of an explicit Runge–Kutta method of the given order;
    with `b_error` (the embedded weights b^ of order `error_order`) an adaptive pair."""

    name: str
    order: int
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    description: str
    b_error: np.ndarray | None = None
    error_order: int = 0
    fsal: bool = False
    """First same as last: the last stage is evaluated at the new state (a[-1] = b, c[-1] = 1)
    and serves as the next step's first stage."""

    def __post_init__(self):
        a, b, c = self.a, self.b, self.c
        s = b.size
        if a.shape != (s, s) or c.shape != (s,):
            raise ValueError(f"{self.name}: tableau shapes do not match")
        if np.any(np.triu(a) != 0):
            raise ValueError(f"{self.name}: not explicit (a must be strictly lower triangular)")
        if not np.isclose(b.sum(), 1.0):
            raise ValueError(f"{self.name}: weights b must sum to 1")
        if not np.allclose(a.sum(axis=1), c):
            raise ValueError(f"{self.name}: row sums of a must equal c")
        for weights, order, what in ((b, self.order, "b"), (self.b_error, self.error_order, "b_error")):
            if weights is None:
                continue
            if weights.shape != (s,):
                raise ValueError(f"{self.name}: {what} has the wrong length")
            bad = [(p, d) for p, d in order_defects(a, weights, order) if abs(d) > 1e-12]
            if bad:
                raise ValueError(
                    f"{self.name}: {what} misses an order condition of order {bad[0][0]} "
                    f"(defect {bad[0][1]:.3g}): not of order {order}"
                )
        if self.fsal and not (np.allclose(a[-1], b) and np.isclose(c[-1], 1.0)):
            raise ValueError(f"{self.name}: FSAL needs a[-1] == b and c[-1] == 1")

    @property
    def stages(self) -> int:
        return self.b.size

    @property
    def kind(self) -> str:
        return "adaptive" if self.b_error is not None else "explicit"

    @property
    def dynamic(self) -> bool:
        """It integrates the motion in time (the static analysis does not)."""
        return True

    @property
    def adaptive(self) -> bool:
        """Error-controlled steps (an embedded pair): solver.step is the largest step, the
        tolerances set the others."""
        return self.b_error is not None

    @property
    def loop(self) -> str:
        return "AdaptiveLoop" if self.adaptive else "ExplicitLoop"

    @property
    def evaluations_per_step(self) -> int:
        """Force evaluations per (accepted) step: FSAL saves one."""
        return self.stages - 1 if self.fsal else self.stages

    @property
    def error_weights(self) -> np.ndarray:
        """e = b - b^: the local error estimate is h * sum_i e_i k_i."""
        return self.b - self.b_error

    def stability_polynomial(self) -> np.ndarray:
        """Coefficients (ascending) of R(z) = 1 + sum_k (b . A^(k-1) 1) z^k: y' = lambda y
        gives y_{n+1} = R(lambda h) y_n."""
        coefficients = [1.0]
        v = np.ones(self.stages)
        for _ in range(self.stages):
            coefficients.append(float(self.b @ v))
            v = self.a @ v
        return np.array(coefficients)

    @cached_property
    def imaginary_limit(self) -> float:
        """y_max: stable for lambda h on [-i y_max, i y_max] (0: nowhere but 0), from
        |R(iy)|^2 - 1 as a polynomial in y (round-off coefficients zeroed)."""
        gamma = self.stability_polynomial()
        real = np.zeros(gamma.size)
        imag = np.zeros(gamma.size)
        for k, g in enumerate(gamma):  # (i y)^k = i^k y^k
            (real if k % 2 == 0 else imag)[k] = g * (-1) ** (k // 2)
        excess = np.polynomial.polynomial.polyadd(
            np.polynomial.polynomial.polymul(real, real), np.polynomial.polynomial.polymul(imag, imag)
        )
        excess[0] -= 1.0
        excess[np.abs(excess) < 1e-12] = 0.0
        nonzero = np.flatnonzero(excess)
        if nonzero.size == 0 or excess[nonzero[0]] > 0:
            return 0.0
        roots = np.polynomial.polynomial.polyroots(excess)
        positive = sorted(r.real for r in roots if abs(r.imag) < 1e-9 and r.real > 1e-9)
        return positive[0] if positive else math.inf

    def amplification_excess(self, h: np.ndarray, omega: np.ndarray, c: np.ndarray) -> np.ndarray:
        """|R(h lambda)| - 1 at the eigenvalues lambda of x'' = -omega^2 x - c x' (arrays broadcast)."""
        h, omega, c = np.broadcast_arrays(np.asarray(h, float), np.asarray(omega, float), np.asarray(c, float))
        gamma = self.stability_polynomial()
        root = np.sqrt(c.astype(complex) ** 2 / 4 - omega**2)
        worst = np.full(h.shape, -np.inf)
        for lam in (-c / 2 + root, -c / 2 - root):
            z = h * lam
            r_minus_1 = np.zeros(z.shape, complex)
            for g in gamma[:0:-1]:  # Horner on R(z) - 1 = z (g1 + z (g2 + ...)), no cancellation
                r_minus_1 = (r_minus_1 + g) * z
            excess = 2 * r_minus_1.real + np.abs(r_minus_1) ** 2  # |R|^2 - 1
            worst = np.maximum(worst, excess / (1 + np.sqrt(np.maximum(1 + excess, 0.0))))  # |R| - 1
        return worst


@dataclass(frozen=True)
class Verlet:
    """Velocity Verlet (kick–drift–kick), one force evaluation per step.

    Undamped it is symplectic and time-reversible: the energy error stays bounded (no
    drift) over any number of steps, and its stability limit is h < 2/omega. With
    velocity-dependent damping the new acceleration is evaluated at the new position and
    a predicted velocity v* = v_n + h a_n (the half-step velocity extrapolated to t + h),
    which keeps the method explicit, one evaluation per step and of order 2 (see
    engine/verlet.py)."""

    name: str = "verlet"
    order: int = 2
    description: str = "velocity Verlet (order 2, symplectic when undamped)"
    kind: str = "verlet"
    adaptive: bool = False
    stages: int = 1
    evaluations_per_step: int = 1
    imaginary_limit: float = 2.0
    """Undamped, stable for h omega <= 2."""
    loop: str = "VerletLoop"
    dynamic: bool = True

    def amplification_excess(self, h: np.ndarray, omega: np.ndarray, c: np.ndarray) -> np.ndarray:
        """Spectral radius - 1 of one step on x'' = -omega^2 x - c x' (arrays broadcast)."""
        h, omega, c = np.broadcast_arrays(np.asarray(h, float), np.asarray(omega, float), np.asarray(c, float))
        return np.abs(np.linalg.eigvals(verlet_matrix(h, omega, c))).max(axis=-1) - 1.0


@dataclass(frozen=True)
class Static:
    """Static analysis (fydik_cli/static.py): each step is an equilibrium under the loads
    and prescriptions of its time, by Newton–Raphson on the tangent stiffness from the
    previous step's equilibrium. Nothing oscillates, so no step is unstable: its
    amplification excess is 0 at every step (the stable-step estimate is then unbounded and
    warns of nothing), and it is no time integration (`dynamic`: the accuracy study leaves
    it out)."""

    name: str = "static"
    order: int = 0
    description: str = "static equilibria along the load path (Newton–Raphson with a line search)"
    kind: str = "static"
    adaptive: bool = False
    stages: int = 1
    evaluations_per_step: int = 1
    imaginary_limit: float = math.inf
    loop: str = "StaticLoop"
    dynamic: bool = False

    def amplification_excess(self, h: np.ndarray, omega: np.ndarray, c: np.ndarray) -> np.ndarray:
        """0 everywhere: an equilibrium has no motion to amplify."""
        return np.zeros(np.broadcast(np.asarray(h), np.asarray(omega), np.asarray(c)).shape)


def verlet_matrix(h, omega, c) -> np.ndarray:
    """One step of engine/verlet.py on x'' = -omega^2 x - c x' as a linear map of
    (x, v, a), a the carried acceleration (the predicted velocity v* = v + h a enters the
    damping force); arrays broadcast, the matrices are on the last two axes."""
    h, omega, c = np.broadcast_arrays(np.asarray(h, float), np.asarray(omega, float), np.asarray(c, float))
    w2 = omega**2
    m = np.zeros(h.shape + (3, 3))
    a_row = np.stack([-w2, -w2 * h - c, -w2 * h * h / 2 - c * h], axis=-1)
    m[..., 0, :] = np.stack([np.ones_like(h), h, h * h / 2], axis=-1)
    m[..., 2, :] = a_row
    m[..., 1, :] = np.stack([np.zeros_like(h), np.ones_like(h), h / 2], axis=-1) + (h / 2)[..., None] * a_row
    return m


def _tableau(name, order, a, b, description, **embedded):
    a = np.array(a, dtype=float)
    if "b_error" in embedded:
        embedded["b_error"] = np.array(embedded["b_error"], dtype=float)
    return Tableau(name, order, a, np.array(b, dtype=float), a.sum(axis=1), description, **embedded)


def _dormand_prince() -> Tableau:
    """Dormand & Prince (1980), RK5(4)7M: the 5th-order solution is propagated (local
    extrapolation); the 4th-order one only estimates the error. Exact rationals."""
    F = Fraction
    a = [[0] * 7 for _ in range(7)]
    a[1][:1] = [F(1, 5)]
    a[2][:2] = [F(3, 40), F(9, 40)]
    a[3][:3] = [F(44, 45), F(-56, 15), F(32, 9)]
    a[4][:4] = [F(19372, 6561), F(-25360, 2187), F(64448, 6561), F(-212, 729)]
    a[5][:5] = [F(9017, 3168), F(-355, 33), F(46732, 5247), F(49, 176), F(-5103, 18656)]
    b = [F(35, 384), 0, F(500, 1113), F(125, 192), F(-2187, 6784), F(11, 84), 0]
    a[6] = list(b)
    b_error = [F(5179, 57600), 0, F(7571, 16695), F(393, 640), F(-92097, 339200), F(187, 2100), F(1, 40)]
    as_float = np.vectorize(float)
    return _tableau(
        "dopri5",
        5,
        as_float(np.array(a, dtype=object)),
        as_float(np.array(b, dtype=object)),
        "Dormand–Prince 5(4), adaptive step with error control",
        b_error=b_error,
        error_order=4,
        fsal=True,
    )


METHODS: dict[str, object] = {
    t.name: t
    for t in (
        _tableau("euler", 1, [[0.0]], [1.0], "explicit Euler (order 1): never stable for an undamped oscillator"),
        _tableau("modified_euler", 2, [[0, 0], [0.5, 0]], [0, 1], "explicit midpoint rule (order 2)"),
        _tableau("heun", 2, [[0, 0], [1, 0]], [0.5, 0.5], "Heun's explicit trapezoidal rule (order 2)"),
        _tableau(
            "rk4",
            4,
            [[0, 0, 0, 0], [0.5, 0, 0, 0], [0, 0.5, 0, 0], [0, 0, 1, 0]],
            [1 / 6, 1 / 3, 1 / 3, 1 / 6],
            "classical Runge–Kutta (order 4)",
        ),
        Verlet(),
        _dormand_prince(),
        Static(),
    )
}
"""Every method by name: a Tableau (explicit or adaptive), the Verlet stepper, or the static analysis."""
