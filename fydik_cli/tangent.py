"""The tangent stiffness K = −dF/dx of the engine's conservative forces at a state, and the
mass matrix: what a linearised analysis (modes.py: natural modes, linear buckling) needs.

Degrees of freedom in the engine's layout: x of point i is dof i, y of point i is dof n + i.
K is assembled sparse (COO → CSR, one vectorised pass per kind of element):

- a translational spring (unit vector e from point 1 to point 2, length l, force F, slope
  k_t = dF/d(dl)): the 2x2 block k_t e eᵀ + (F / l)(I − e eᵀ), with the signs of a bar
  (+ on the diagonal blocks, − between its points): material plus geometric stiffness;
- a rotational spring (rotation φ of its points i, j, k, moment M, slope k_r = dM/dφ):
  k_r ∇φ ∇φᵀ + M ∇²φ over its 6 dofs, the Hessian of φ = angle(j→k) − angle(i→j) exact.

Loads and gravity are dead (they keep their direction) and damping is not conservative:
neither adds stiffness; a pre-stress enters through the element forces F and M of the state.

Laws: a plain law contributes its exact derivative at the state (engine/laws.law_tangent:
the branch the law evaluates there, so a slack tension-only spring contributes only its
geometric term, which is zero as its force is). A law with history is linearised about
its committed history, as the engine evaluates it: brittle its k (a broken element
contributes nothing, force and stiffness), plastic its elastic k with the force k (x − x_p)
(the unloading stiffness: a yielding element is stiffer here than on its loading path),
softening its damaged secant (unloading towards the origin; a crack in compression closes
at full k). Not a consistent tangent of the softening or hardening branch: an honest
linearisation of a state that unloads, which is what a vibration about it does.

Supports and prescribed state variables are eliminated: a point's axis is a free dof
unless a prescription holds its position or its velocity (a prescribed velocity moves the
point by the prescription, not by the forces).
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp

from .engine import codes
from .engine.history import BROKEN, S0
from .engine.laws import element_tangents
from .engine.scene import Scene

TWO_PI = 2.0 * math.pi


def free_dofs(sc: Scene) -> np.ndarray:
    """The dofs (engine layout) that no prescription holds, in increasing order."""
    n = sc.mass.size
    held = np.zeros(2 * n, dtype=bool)
    held[sc.presc_axis * n + sc.presc_point] = True
    return np.flatnonzero(~held)


def mass_diagonal(sc: Scene) -> np.ndarray:
    """The (lumped, diagonal) mass matrix of all 2n dofs: m_i for x_i and y_i."""
    return np.concatenate([sc.mass, sc.mass])


def rotations(sc: Scene, x: np.ndarray, y: np.ndarray, committed: np.ndarray) -> np.ndarray:
    """The accumulated rotation φ of each rotational spring at positions x, y: the branch of
    atan2 nearest the committed value (engine/rhs.bend)."""
    i, j, k = sc.rot_i, sc.rot_j, sc.rot_k
    ux, uy = x[j] - x[i], y[j] - y[i]
    wx, wy = x[k] - x[j], y[k] - y[j]
    relative = np.arctan2(ux * wy - uy * wx, ux * wx + uy * wy)
    change = relative - committed
    return committed + change - TWO_PI * np.rint(change / TWO_PI)


def element_response(sc: Scene, x: np.ndarray, y: np.ndarray, committed: np.ndarray):
    """(F, k_t) of every spring and (M, k_r) of every rotational spring at positions x, y
    (module docstring: how laws with history are linearised)."""
    elongation = np.hypot(x[sc.spring_j] - x[sc.spring_i], y[sc.spring_j] - y[sc.spring_i]) - sc.spring_rest
    rotation = rotations(sc, x, y, committed) - sc.rot_rest
    force, k_t = _responses(sc, sc.spring_law, sc.spring_start, elongation, sc.hist_spring[0], sc.spring_history)
    moment, k_r = _responses(sc, sc.rot_law, sc.rot_start, rotation, sc.hist_rot[0], sc.rot_history)
    return force, k_t, moment, k_r


def _responses(sc: Scene, kinds, starts, x, history_elements, history):
    values, tangents = np.empty(x.size), np.empty(x.size)
    element_tangents(kinds, starts, sc.law_pool, np.ascontiguousarray(x, dtype=np.float64), values, tangents)
    if history_elements.size:
        e = history_elements
        kind, start, u = kinds[e], starts[e], x[e]
        pool = sc.law_pool
        k = pool[start]
        s0 = history[:, 0, S0]
        value, tangent = k * u, k.copy()  # brittle (unbroken), softening undamaged
        plastic = kind == codes.PLASTIC
        value[plastic] = k[plastic] * (u[plastic] - s0[plastic])
        soft = kind == codes.SOFTENING
        if np.any(soft):
            start_s = start[soft]
            limit, shape, width, symmetric = (pool[start_s + m] for m in (1, 2, 3, 4))
            kappa = s0[soft]
            strength = k[soft] * limit
            with np.errstate(divide="ignore", invalid="ignore"):
                envelope = np.where(
                    shape == 0.0,
                    np.maximum(0.0, strength * (width - kappa) / (width - limit)),
                    strength * np.exp(-(kappa - limit) / width),
                )
                secant = np.where(kappa > limit, envelope / kappa, k[soft])
            secant = np.where((u[soft] >= 0.0) | (symmetric != 0.0), secant, k[soft])
            value[soft], tangent[soft] = secant * u[soft], secant
        broken = history[:, 0, BROKEN] != 0.0
        value[broken] = tangent[broken] = 0.0
        values[e], tangents[e] = value, tangent
    return values, tangents


def stiffness(sc: Scene, state: np.ndarray, committed: np.ndarray) -> sp.csr_matrix:
    """The tangent stiffness K (2n x 2n, all dofs) at `state` (x, y in the engine's layout;
    prescriptions already imposed), `committed`: the accumulated rotations it continues."""
    n = sc.mass.size
    x, y = state[:n], state[n : 2 * n]
    force, k_t, moment, k_r = element_response(sc, x, y, committed)
    return assemble(sc, x, y, force, k_t, moment, k_r)


def assemble(sc: Scene, x, y, force, k_t, moment, k_r) -> sp.csr_matrix:
    """K of the elements' forces and slopes at positions x, y (the geometry's own part: the
    slopes 0 and the forces of a pre-buckling solution give the geometric stiffness)."""
    n = sc.mass.size
    rows, cols, vals = [], [], []
    if sc.spring_i.size:
        i, j = sc.spring_i, sc.spring_j
        dx, dy = x[j] - x[i], y[j] - y[i]
        length = np.hypot(dx, dy)
        e = np.stack([dx / length, dy / length], axis=1)  # (ns, 2)
        outer = e[:, :, None] * e[:, None, :]
        block = k_t[:, None, None] * outer + (force / length)[:, None, None] * (np.eye(2) - outer)
        dofs = np.stack([i, n + i, j, n + j], axis=1)  # (ns, 4): x_i, y_i, x_j, y_j
        local = np.block([[block, -block], [-block, block]])  # (ns, 4, 4)
        _add(rows, cols, vals, dofs, local)
    if sc.rot_i.size:
        i, j, k = sc.rot_i, sc.rot_j, sc.rot_k
        grad, hess = rotation_derivatives(x, y, i, j, k)
        local = k_r[:, None, None] * grad[:, :, None] * grad[:, None, :] + moment[:, None, None] * hess
        dofs = np.stack([i, n + i, j, n + j, k, n + k], axis=1)
        _add(rows, cols, vals, dofs, local)
    if not rows:
        return sp.csr_matrix((2 * n, 2 * n))
    matrix = sp.coo_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(2 * n, 2 * n)
    ).tocsr()
    matrix.sum_duplicates()
    return matrix


def _add(rows, cols, vals, dofs, local):
    size = dofs.shape[1]
    rows.append(np.repeat(dofs, size, axis=1).ravel())
    cols.append(np.tile(dofs, (1, size)).ravel())
    vals.append(local.ravel())


def rotation_derivatives(x, y, i, j, k):
    """∇φ (r, 6) and ∇²φ (r, 6, 6) of φ = angle(w) − angle(u), u = j − i, w = k − j, over
    (x_i, y_i, x_j, y_j, x_k, y_k). angle(v) has gradient (−v_y, v_x)/|v|² and Hessian
    [[2 v_x v_y, v_y² − v_x²], [v_y² − v_x², −2 v_x v_y]] / |v|⁴; u = A q, w = B q."""
    ux, uy = x[j] - x[i], y[j] - y[i]
    wx, wy = x[k] - x[j], y[k] - y[j]

    def angle_derivatives(vx, vy):
        r2 = vx * vx + vy * vy
        g = np.stack([-vy, vx], axis=1) / r2[:, None]
        off = (vy * vy - vx * vx) / (r2 * r2)
        diag = 2.0 * vx * vy / (r2 * r2)
        h = np.stack([np.stack([diag, off], axis=1), np.stack([off, -diag], axis=1)], axis=1)
        return g, h

    gu, hu = angle_derivatives(ux, uy)
    gw, hw = angle_derivatives(wx, wy)
    # ∇φ = Bᵀ g_w − Aᵀ g_u with A = [−I, I, 0], B = [0, −I, I]
    grad = np.concatenate([gu, -gu - gw, gw], axis=1)
    hess = np.zeros((ux.size, 6, 6))
    # Bᵀ H_w B − Aᵀ H_u A
    for a, sa in ((0, -1.0), (1, 1.0)):  # blocks of A: point i (−I), point j (+I)
        for b, sb in ((0, -1.0), (1, 1.0)):
            hess[:, 2 * a : 2 * a + 2, 2 * b : 2 * b + 2] -= sa * sb * hu
    for a, sa in ((1, -1.0), (2, 1.0)):  # blocks of B: point j (−I), point k (+I)
        for b, sb in ((1, -1.0), (2, 1.0)):
            hess[:, 2 * a : 2 * a + 2, 2 * b : 2 * b + 2] += sa * sb * hw
    return grad, hess
