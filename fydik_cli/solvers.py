"""The time-integration methods, as data: explicit Runge–Kutta tableaus that check
themselves, and the one stepper that is not a tableau (velocity Verlet).

Adding an explicit method is one entry in METHODS. A tableau checks its shapes, that it is
explicit, that its rows sum to c, and every order condition up to its stated order (the
rooted trees of Butcher's theory: 1, 1, 2, 4, 9 conditions of orders 1 … 5); an embedded
pair checks its error weights the same way.

`kind` tells the runner which compiled loop runs a method:
  "explicit"  fixed step, tableau (engine/stepper.py: `advance`)
  "adaptive"  embedded pair with error control (engine/adaptive.py)
  "verlet"    velocity Verlet (engine/verlet.py)
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from functools import cache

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
    stages: int = 1
    evaluations_per_step: int = 1
    imaginary_limit: float = 2.0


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
    )
}
"""Every method by name: a Tableau (explicit or adaptive) or the Verlet stepper."""
