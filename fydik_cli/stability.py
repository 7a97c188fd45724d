"""The stable-step estimate: the highest natural frequency of the scene, bounded from
above, times each method's stability limit.

Frequency bound. The motion near a state obeys M x'' + C x' + K x = 0 with K the
linearised stiffness (the Hessian of the elastic energy). Every eigenvalue omega^2 of
M^-1/2 K M^-1/2 lies in a Gershgorin disc, so

    omega_max^2 <= max over free DOFs a of  K~_aa + sum_{b != a} |K~_ab|,   K~ = M^-1/2 K M^-1/2,

summed element by element (which can only enlarge the bound), over the degrees of freedom
that are not prescribed. A spring contributes k_t n n^T + (F/l)(I - n n^T) (tangent
stiffness k_t = F'(dl) along it, the geometric stiffness of its force F across it); a
rotational spring k_r g g^T + M H (g, H: gradient and Hessian of its rotation). Laws are
linearised at the initial state (asymmetric laws: the stiffer branch). The bound is exact
for a single spring and within a factor ~1.7 in omega^2 (1.3 in omega) for chains and
lattices; it is computed matrix-free with numpy from each element's own 4x4 or 6x6
matrix, in O(elements) and bounded memory.

Method limits. Damping is mass-proportional per point (F = -c m v), so a mode of frequency
omega with rate c has eigenvalues lambda = -c/2 +- sqrt(c^2/4 - omega^2): the step is stable
while the method's amplification factor has modulus <= 1 for both. Undamped, that is the
method's interval on the imaginary axis, |lambda h| <= y_max:
  rk4 2*sqrt(2), verlet 2, dopri5 ~3.31;
  euler, modified_euler, heun 0: |R(iy)| = sqrt(1 + y^2) resp. sqrt(1 + y^4/4) > 1 for every
  y > 0, so an undamped oscillation grows at every step size.
With damping c > 0 every method has a limit, found numerically along the ray of lambda
(euler: h <= c/omega^2; midpoint and Heun: h ~ (4c/omega^4)^(1/3) for light damping; heavy
damping adds the real-axis bound h <= 2/c for euler). Since the true spectrum lies
anywhere in [0, omega_max] and the damping rates of the points in [c_min, c_max] (rates
linearised at the initial velocities), the estimate is the least limit over a grid of
omega in [0, omega_max] and both c_min and c_max.

Any finite positive masses, stiffnesses and rates give their bound: the Gershgorin sums
and the method limits are taken in units of powers of two (exact, so the same numbers as
unscaled, but nothing overflows or underflows on the way); only an element stiffness or a rate that is itself beyond the
floats at the initial state gives "no step is stable".

Pressure loads (docs/loads.md) add their load stiffness at the initial state
(`add_pressure_stiffness`): ~p against k = EA / l, it matters for soft membranes and gas cells.

Contact (engine/contact.py): contacts come and go, so the bound assumes each disc in one
contact at a time, with the lightest disc, at the law's slope at the expected overlap
(`contact.expected_overlap`, default a tenth of the smallest radius: a Hertz or table law
stiffens with the overlap, and a faster impact overlaps more); exact for two discs. The
contacts' damping and friction rates are not counted.

Everything here is at the initial state: stiffening laws, large rotations or growing
tension raise the frequencies later, so keep a margin.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from decimal import ROUND_CEILING, ROUND_FLOOR, Decimal
from functools import cache

import numpy as np

from .compile import CompiledScene
from .engine.codes import TABLE as TABLE_CODE
from .solvers import METHODS, verlet_matrix  # noqa: F401 - verlet_matrix: a public name here too

TOLERANCE = 1e-12  # |amplification| may exceed 1 by round-off
NEGLIGIBLE_RATE = 1e-250
"""A damping rate below this fraction of the highest frequency is taken as no damping (its
stable steps, ~1e-250 of the period for euler, would underflow the search)."""
BEYOND_FLOATS = (
    "the stiffness or the damping at the initial state overflows the floats (beyond ~1e308: "
    "a huge stiffness, force or velocity, or a spring or arm of (nearly) zero length)"
)


def rounded(value: float, toward: str, digits: int = 3) -> float:
    """`value` to `digits` significant digits, rounded "down" or "up" on its exact decimal
    expansion: a largest stable step printed rounded down is still stable as typed (0.28284
    is 0.282, where 0.283 would not be), a frequency bound rounded up still bounds."""
    if not math.isfinite(value) or value == 0.0:
        return value
    exact = Decimal(value)  # the float's exact value, not its shortest repr
    quantum = Decimal(1).scaleb(exact.adjusted() - digits + 1)
    return float(exact.quantize(quantum, rounding=ROUND_FLOOR if toward == "down" else ROUND_CEILING))


def bound_text(value: float, toward: str, digits: int = 3) -> str:
    """A bound as printed everywhere (validate, the run's warning, the blow-up advice): to
    `digits` significant digits rounded toward safety, "down" for a largest step, "up" for
    a highest frequency; the digits shown are exactly the rounded ones."""
    return f"{rounded(value, toward, digits):.{digits}g}"


@dataclass(frozen=True)
class StableStep:
    """The predicted largest stable step of one method on one scene."""

    method: str
    step: float
    """Largest stable step (s); 0: never stable (undamped oscillations grow at any step);
    inf: no limit (nothing oscillates and nothing is damped)."""
    omega_max: float
    """Upper bound on the highest natural frequency (rad/s) at the initial state."""
    damping: tuple[float, float]
    """Least and largest damping rate c (1/s) over the free points."""
    adaptive: bool = False
    contact: bool = False
    """The contact law's stiffness sets omega_max (the structure alone is slower)."""

    @property
    def never(self) -> bool:
        """Undamped oscillations grow at every step (euler, modified_euler, heun)."""
        return self.step == 0.0 and not self.beyond_floats

    @property
    def beyond_floats(self) -> bool:
        """An element's stiffness or a damping rate overflowed at the initial state (or
        omega does, stiffness over mass beyond ~1e616): no step is stable."""
        return not (math.isfinite(self.omega_max) and math.isfinite(self.damping[1]))

    def suggestion(self) -> float:
        """A step to try: the estimate, rounded down to two significant digits."""
        if not math.isfinite(self.step) or self.step <= 0:
            return self.step
        return rounded(self.step, "down", 2)

    def step_text(self, at_least: float = 0.0) -> str:
        """The estimate as printed: rounded down, so that the printed step is stable too;
        with more digits where needed to stay at least `at_least` (a step that is within
        the estimate is not printed as above it)."""
        digits = 3
        while digits < 17 and rounded(self.step, "down", digits) < at_least:
            digits += 1
        return bound_text(self.step, "down", digits)

    def frequency(self) -> str:
        if self.omega_max == 0.0:
            return "nothing elastic oscillates: the limit is from damping alone"
        if self.contact:
            return (
                f"highest frequency <= {bound_text(self.omega_max, 'up', 4)} rad/s: that of the contact law "
                "at its expected overlap"
            )
        return f"highest frequency <= {bound_text(self.omega_max, 'up', 4)} rad/s at the initial state"

    def describe(self) -> str:
        """One line for `fydik validate`."""
        bound = (
            self.frequency()
            if self.omega_max == 0.0
            else f"highest frequency <= {bound_text(self.omega_max, 'up', 4)} rad/s (Gershgorin, initial state)"
        )
        c_min, c_max = self.damping
        damping = (
            "undamped"
            if c_max == 0
            else (f"damping c = {c_min:.3g} 1/s" if c_min == c_max else f"damping c = {c_min:.3g} … {c_max:.3g} 1/s")
        )
        if self.beyond_floats:
            return f"no step is stable: {BEYOND_FLOATS}"
        if self.never:
            return (
                f"{self.method} is never stable for an undamped oscillation (|R(i omega h)| > 1 at every "
                f"step; some free point is undamped); {bound}; use rk4 or verlet, or damp every point"
            )
        if not math.isfinite(self.step):
            return f"no stability limit ({bound}, {damping})"
        what = "stability will cap the adaptive step near" if self.adaptive else "stable step h <="
        return f"{what} {self.step_text()} s for {self.method} ({bound}, {damping})"


# --- the methods --------------------------------------------------------------------


@cache
def imaginary_limit(method: str) -> float:
    """y_max: the method is stable for lambda h on [-i y_max, i y_max] (0: nowhere but 0)."""
    return METHODS[method].imaginary_limit


def amplification_excess(method: str, h: np.ndarray, omega: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Spectral radius - 1 of one step of `method` on x'' = -omega^2 x - c x' (arrays
    broadcast): the method's own stability function (solvers.py)."""
    return METHODS[method].amplification_excess(h, omega, c)


def method_limit(method: str, omega_max: float, c_min: float, c_max: float, samples: int = 33) -> float:
    """Largest h stable for every frequency in [0, omega_max] and damping c in {c_min, c_max}
    (0 when the frequency or a rate is infinite: beyond the float range)."""
    if omega_max == 0.0 and c_max == 0.0:
        return math.inf
    if not (math.isfinite(omega_max) and math.isfinite(c_max)):
        return 0.0
    limits = []
    if omega_max > 0 and c_min <= NEGLIGIBLE_RATE * omega_max:
        limits.append(imaginary_limit(method) / omega_max)
    omegas = omega_max * np.linspace(0.0, 1.0, samples)
    rates = np.array(sorted({c for c in (c_min, c_max) if c > NEGLIGIBLE_RATE * omega_max}))
    if rates.size:
        w, c = (a.ravel() for a in np.meshgrid(omegas, rates))
        limits.append(_first_unstable(method, w, c).min())
    return float(min(limits))


def _first_unstable(method: str, omega: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Per (omega, c > 0): the least h at which the step is unstable (scan, then bisection).

    The answer depends on h omega and h c only, so each pair is divided by a power of two
    near the larger of the two and h scaled back: no h^2 overflows, no rate^2 underflows,
    for any finite omega and c. Exact for the Runge–Kutta methods (the same numbers as
    unscaled); verlet's eigenvalues, of a similar matrix, move by round-off (~1e-16)."""
    scale = np.ldexp(1.0, np.frexp(np.maximum(omega, c))[1] - 1)  # 2^e <= max(omega, c) < 2^(e+1)
    omega, c = omega / scale, c / scale
    bound = np.maximum(omega, c)
    lowest = 1e-4 * np.minimum(1.0 / bound, c / bound**2)
    highest = 1e2 / bound
    fraction = np.linspace(0.0, 1.0, 600)[None, :]
    h = lowest[:, None] * (highest / lowest)[:, None] ** fraction  # log-spaced per pair
    unstable = amplification_excess(method, h, omega[:, None], c[:, None]) > TOLERANCE
    first = np.where(unstable.any(axis=1), unstable.argmax(axis=1), -1)
    result = np.full(omega.shape, math.inf)
    found = first > 0
    lo = h[found, first[found] - 1]
    hi = h[found, first[found]]
    w, cc = omega[found], c[found]
    for _ in range(60):
        mid = np.sqrt(lo * hi)
        bad = amplification_excess(method, mid, w, cc) > TOLERANCE
        hi = np.where(bad, mid, hi)
        lo = np.where(bad, lo, mid)
    result[found] = lo
    result[first == 0] = lowest[first == 0]
    return result / scale


# --- the scene ----------------------------------------------------------------------


def free_dofs(compiled: CompiledScene) -> np.ndarray:
    """(n, 2) booleans: the x and y motion of each point is free (not prescribed)."""
    sc = compiled.scene
    free = np.ones((compiled.n_points, 2), dtype=bool)
    free[sc.presc_point, sc.presc_axis] = False
    return free


def imposed_initial_state(compiled: CompiledScene) -> np.ndarray:
    """The initial state with its prescriptions imposed. Through `evaluate` (which imposes
    them first), not the small `impose`: every run compiles `evaluate` anyway, while
    `impose` is inlined into the kernels, so compiling it alone costs ~2 s of a cold start."""
    from .engine.rhs import evaluate

    state = compiled.initial_state.copy()
    n = compiled.n_points
    with np.errstate(all="ignore"):  # only the imposed state is wanted, not the derivatives
        evaluate(
            compiled.scene,
            0.0,
            state,
            np.zeros(state.size),
            compiled.initial_angles.copy(),
            np.zeros(compiled.initial_angles.size),
            np.zeros(n),
            np.zeros(n),
        )
    return state


def law_slopes(kinds: np.ndarray, starts: np.ndarray, pool: np.ndarray, x: np.ndarray) -> np.ndarray:
    """dF/dx of each element's law at x, as engine/laws.law_slope defines it: the stiffest
    slope a step from x may meet (asymmetric laws: the stiffer branch; tables: the steeper
    of the segments meeting at x)."""
    from .engine.laws import element_slopes  # numba: imported when first needed, as rhs below

    return element_slopes(kinds, starts, pool, x)


CHUNK = 1 << 15  # elements per batch of element matrices (bounded memory at 10^5+ points)


class _GershgorinRows:
    """Row sums K~_aa + sum_{b != a} |K~_ab| of K~ = M^-1/2 K M^-1/2 per DOF, accumulated over
    batches of element matrices.

    Held in units of powers of two (masses over the least mass, stiffnesses over the
    largest entry so far, rescaled when a larger one comes): exact, so the bound is the
    same number as summed unscaled, but no product overflows or underflows for any finite
    positive masses and stiffnesses (1e-300 kg on a spring of 1e300 N/m has omega = 1e300)."""

    def __init__(self, mass: np.ndarray, free: np.ndarray):
        self.free = free
        self.rows = np.zeros((mass.size, 2))
        least = float(mass.min()) if mass.size else 1.0
        self.mass_exponent = (math.frexp(least)[1] - 1) // 2 * 2  # 4^k <= the least mass
        self.inv_root = 1.0 / np.sqrt(np.ldexp(mass, -self.mass_exponent))  # <= 1
        self.exponent = None  # the rows are in units of 2^exponent
        self.unbounded = False

    def add(self, points: np.ndarray, matrices: np.ndarray) -> None:
        """points (E, P): the element's points; matrices (E, 2P, 2P): its stiffness over
        (x, y) of each point in turn; only free columns b count."""
        if not self._units(float(np.abs(matrices).max(initial=0.0))):
            return
        matrices = np.ldexp(matrices, -self.exponent)
        dof_point = np.repeat(points, 2, axis=1)  # (E, 2P)
        dof_axis = np.tile([0, 1], points.shape[1])[None, :].repeat(points.shape[0], axis=0)
        inv_root = self.inv_root[dof_point]
        scaled = matrices * inv_root[:, :, None] * inv_root[:, None, :]
        column_free = self.free[dof_point, dof_axis]
        diagonal = np.einsum("eaa->ea", scaled)
        off = np.abs(scaled) * column_free[:, None, :]
        value = diagonal + off.sum(axis=2) - np.abs(diagonal) * column_free
        flat = self.rows.reshape(-1)
        flat += np.bincount((2 * dof_point + dof_axis).ravel(), weights=value.ravel(), minlength=flat.size)

    def _units(self, largest: float) -> bool:
        """Make 2^exponent at least `largest` (rescaling the rows); False if there is nothing
        to add (0) or it overflowed (then the bound is infinite)."""
        if not math.isfinite(largest):  # inf or NaN: a force or stiffness overflowed
            self.unbounded = True
            return False
        if largest == 0.0:
            return False
        exponent = math.frexp(largest)[1]
        if self.exponent is None or exponent > self.exponent:
            if self.exponent is not None:
                self.rows = np.ldexp(self.rows, self.exponent - exponent)
            self.exponent = exponent
        return True

    def add_rank_one(self, points: np.ndarray, vector: np.ndarray, scale: float) -> None:
        """The stiffness scale · v v^T over (x, y) of `points` in turn (a gas cell's, dense over
        its points), its row sums computed without the matrix: row a gets
        scale (u_a² + |u_a| (Σ_free |u_b| − |u_a| [a free])), u = M^-1/2 v."""
        if not self._units(abs(scale) * float(np.abs(vector).max(initial=0.0)) ** 2):
            return
        dof_point, dof_axis = np.repeat(points, 2), np.tile([0, 1], points.size)
        u = np.abs(vector) * self.inv_root[dof_point]
        free = self.free[dof_point, dof_axis]
        total = float(u[free].sum())
        value = np.ldexp(abs(scale) * (u * u + u * (total - u * free)), -self.exponent)
        flat = self.rows.reshape(-1)
        np.add.at(flat, 2 * dof_point + dof_axis, value)

    def omega(self) -> float:
        """sqrt of the largest row over the free DOFs (rad/s); inf beyond the float range."""
        if self.unbounded:
            return math.inf
        values = self.rows[self.free]
        top = float(values.max()) if values.size else 0.0
        if not top > 0.0 or self.exponent is None:
            return 0.0
        exponent = self.exponent - self.mass_exponent  # omega^2 = top 2^exponent
        try:
            return math.ldexp(math.sqrt(math.ldexp(top, exponent % 2)), exponent // 2)
        except OverflowError:
            return math.inf


def _angle_hessian(ux, uy):
    """Hessian of atan2(uy, ux) with respect to u: (E, 2, 2)."""
    l4 = (ux * ux + uy * uy) ** 2
    h = np.empty(ux.shape + (2, 2))
    h[:, 0, 0] = 2 * ux * uy / l4
    h[:, 1, 1] = -h[:, 0, 0]
    h[:, 0, 1] = h[:, 1, 0] = (uy * uy - ux * ux) / l4
    return h


def highest_frequency(compiled: CompiledScene) -> float:
    """Gershgorin upper bound on the highest natural frequency (rad/s) at the initial state."""
    from .engine.rhs import measure
    from .frames import Frames

    sc = compiled.scene
    n = compiled.n_points
    state = imposed_initial_state(compiled)
    x, y = state[:n], state[n : 2 * n]
    frames = Frames(compiled, ("spring_force", "spring_elongation", "moment", "rotation"), 1).record
    unused = np.zeros(0)  # reactions' workspace: none asked for
    measure(
        sc,
        0.0,
        state,
        compiled.initial_angles.copy(),
        np.zeros(compiled.initial_angles.size),
        unused,
        unused,
        frames,
        0,
    )
    force, elongation = frames.spring_force[0], frames.spring_elongation[0]
    moment, rotation = frames.moment[0], frames.rotation[0]
    rows = _GershgorinRows(sc.mass, free_dofs(compiled))

    # springs: B = k_t n n^T + (F / l) (I - n n^T); element matrix [[B, -B], [-B, B]]
    kt_all = law_slopes(sc.spring_law, sc.spring_start, sc.law_pool, elongation)
    for lo in range(0, sc.spring_i.size, CHUNK):
        i, j = sc.spring_i[lo : lo + CHUNK], sc.spring_j[lo : lo + CHUNK]
        dx, dy = x[j] - x[i], y[j] - y[i]
        length = np.hypot(dx, dy)
        length = np.where(length > 0, length, 1.0)
        nn = np.stack([dx / length, dy / length], axis=1)
        g = force[lo : lo + CHUNK] / length
        outer = nn[:, :, None] * nn[:, None, :]
        b = kt_all[lo : lo + CHUNK, None, None] * outer + g[:, None, None] * (np.eye(2) - outer)
        k = np.block([[b, -b], [-b, b]])
        rows.add(np.stack([i, j], axis=1), k)

    # rotational springs: k_r g g^T + M H, g and H the gradient and Hessian of
    # phi = angle(w) - angle(u) over (i, j, k), u = j - i, w = k - j
    kr_all = law_slopes(sc.rot_law, sc.rot_start, sc.law_pool, rotation)
    for lo in range(0, sc.rot_i.size, CHUNK):
        ri, rj, rk = sc.rot_i[lo : lo + CHUNK], sc.rot_j[lo : lo + CHUNK], sc.rot_k[lo : lo + CHUNK]
        ux, uy, wx, wy = x[rj] - x[ri], y[rj] - y[ri], x[rk] - x[rj], y[rk] - y[rj]
        lu2 = np.maximum(ux * ux + uy * uy, 1e-300)
        lw2 = np.maximum(wx * wx + wy * wy, 1e-300)
        du = np.stack([-uy / lu2, ux / lu2], axis=1)  # gradient of angle(u) with respect to u
        dw = np.stack([-wy / lw2, wx / lw2], axis=1)
        grad = np.concatenate([du, -du - dw, dw], axis=1)  # d phi / d(p_i, p_j, p_k)
        hu, hw = _angle_hessian(ux, uy), _angle_hessian(wx, wy)
        zero = np.zeros_like(hu)
        hessian = np.block([[-hu, hu, zero], [hu, -hu + hw, -hw], [zero, -hw, hw]])
        k = (
            kr_all[lo : lo + CHUNK, None, None] * grad[:, :, None] * grad[:, None, :]
            + moment[lo : lo + CHUNK, None, None] * hessian
        )
        rows.add(np.stack([ri, rj, rk], axis=1), k)

    add_pressure_stiffness(rows, sc, x, y)
    if sc.contact_radius.size:
        _add_contact_rows(sc, rows)
    return rows.omega()


def add_pressure_stiffness(rows: _GershgorinRows, sc, x: np.ndarray, y: np.ndarray) -> None:
    """The load stiffness −∂F/∂x of the pressure loads at the initial state (docs/loads.md):
    a pressure p on a spring has the entries ±p/2 (F = p (dy, −dx) / 2 on each point); a
    fluid the same with its consistent shares of the depth, plus the change of the depth
    with y (rho g per unit of y); a gas cell p ∂²A (±p/2 between neighbours) and the rank-one
    (gamma p / A) ∇A ∇A^T of its pressure changing with its area. Of the order of p against
    the springs' k = EA / l: it matters for a soft membrane (p l / EA not small)."""
    turn = np.array([[0.0, 1.0, 0.0, -1.0], [-1.0, 0.0, 1.0, 0.0], [0.0, 1.0, 0.0, -1.0], [-1.0, 0.0, 1.0, 0.0]])
    if sc.pressure_p.size:
        half = np.abs(sc.pressure_p) / 2
        rows.add(sc.pressure_point.T, half[:, None, None] * turn)
    if sc.fluid_param.shape[0]:
        i, j = sc.fluid_point
        weight, level = np.abs(sc.fluid_param[:, 0]), sc.fluid_param[:, 1]
        depth = np.maximum(level[:, None] - np.stack([y[i], y[j]], axis=1), 0.0)
        length = np.hypot(x[j] - x[i], y[j] - y[i])
        # the largest share of a depth (1/2 of the sum of both) plus rho g l (the depth's change)
        scale = weight * (depth.sum(axis=1) / 2 + length)
        rows.add(sc.fluid_point.T, scale[:, None, None] * np.abs(turn + np.eye(4)))
    for c in range(sc.gas_param.shape[0]):
        p0, area0, gamma, sense = sc.gas_param[c]
        points = sc.gas_point[sc.gas_start[c] : sc.gas_start[c + 1]]
        after, before = np.roll(points, -1), np.roll(points, 1)
        gradient = 0.5 * sense * np.stack([y[after] - y[before], x[before] - x[after]], axis=1).ravel()
        rows.add(np.stack([points, after], axis=1), p0 / 2 * np.abs(turn))
        rows.add_rank_one(points, gradient, gamma * p0 / area0)


def structure_frequency(compiled: CompiledScene) -> float:
    """highest_frequency of the scene without its contacts."""
    sc = compiled.scene
    return highest_frequency(replace(compiled, scene=sc._replace(contact_radius=np.zeros(0))))


def contact_stiffness(sc) -> float:
    """dF/dδ of the contact law at the expected overlap (contact.expected_overlap)."""
    from .engine import contact as cc

    law, overlap = sc.contact_law, sc.contact_law[cc.CL_OVERLAP]
    kind = law[cc.CL_KIND]
    if kind == cc.K_LINEAR:
        return float(law[cc.CL_K])
    if kind == cc.K_HERTZ:
        return float(1.5 * law[cc.CL_K] * math.sqrt(overlap))
    start = np.array([int(law[cc.CL_TABLE])])
    return float(law_slopes(np.array([TABLE_CODE]), start, sc.law_pool, np.array([overlap]))[0])


def _add_contact_rows(sc, rows: _GershgorinRows) -> None:
    """The contacts' share of the bound: each disc in one contact at a time, at the
    expected overlap, with the lightest disc (or a wall): k_c/m_i + k_c/sqrt(m_i m_lightest)
    on both of its rows (a pair of equal discs: k_c/m*, its exact frequency squared). A
    disc pressed by several neighbours at once (a packing) is stiffer: keep a margin."""
    discs = np.flatnonzero(sc.contact_radius > 0)
    k_c = abs(contact_stiffness(sc))
    lightest = float(sc.mass[discs].min())
    share = k_c * (1.0 + np.sqrt(sc.mass[discs] / lightest))
    matrices = share[:, None, None] * np.eye(2)[None, :, :]
    rows.add(discs[:, None], matrices)


def damping_rates(compiled: CompiledScene) -> tuple[float, float]:
    """Least and largest linearised damping rate (1/s) over the points with a free DOF."""
    sc = compiled.scene
    n = compiled.n_points
    state = imposed_initial_state(compiled)
    rate = np.zeros(n)
    p = sc.damp_point
    speed = np.hypot(state[2 * n + p], state[3 * n + p])
    vmax = np.maximum(np.abs(state[2 * n + p]), np.abs(state[3 * n + p]))
    v = np.where(sc.damp_per_component, vmax, speed)
    rate[p] = sc.damp_c * (1 + 2 * sc.damp_c2 * v + 3 * sc.damp_c3 * v * v)
    linear = np.flatnonzero(sc.linear_damp_cm)  # F = -c m v with c m stored per point
    rate[linear] = sc.linear_damp_cm[linear] / sc.mass[linear]
    moving = free_dofs(compiled).any(axis=1)
    if not moving.any():
        return 0.0, 0.0
    return float(rate[moving].min()), float(rate[moving].max())


def estimate(compiled: CompiledScene, method: str | None = None) -> StableStep:
    """The stable-step estimate of `method` (default: the scene's) on the compiled scene."""
    method = method or compiled.method
    with np.errstate(all="ignore"):  # overflow is handled: an unbounded frequency or rate gives step 0
        omega = highest_frequency(compiled)
        c_min, c_max = damping_rates(compiled)
        step = method_limit(method, omega, c_min, c_max)
        contact = bool(compiled.scene.contact_radius.size) and structure_frequency(compiled) < omega
    return StableStep(method, step, omega, (c_min, c_max), adaptive=METHODS[method].adaptive, contact=contact)


def step_warning(compiled: CompiledScene, predicted: StableStep) -> str | None:
    """The warning `fydik run` prints before starting, or None."""
    if predicted.adaptive or compiled.step <= predicted.step:
        return None
    if predicted.beyond_floats:
        return f"{BEYOND_FLOATS}: no step is stable, the run will probably fail at once"
    if predicted.never:
        return (
            f"solver.method {compiled.method} is never stable for an undamped oscillation: its energy grows "
            f"at every step; use rk4 or verlet, or damp every point"
        )
    return (
        f"solver.step = {compiled.step:g} s exceeds the estimated stable step {predicted.step_text()} s of "
        f"{compiled.method} ({predicted.frequency()}): the run will probably blow up; "
        f"try solver.step={predicted.suggestion():g}"
    )


def elastic_scale(compiled: CompiledScene) -> float:
    """A scene energy scale (J): the elastic energy at a uniform strain of 1 (springs) and a
    rotation of 1 rad (rotational springs), from the initial stiffnesses."""
    sc = compiled.scene
    kt = law_slopes(sc.spring_law, sc.spring_start, sc.law_pool, np.zeros(sc.spring_i.size))
    kr = law_slopes(sc.rot_law, sc.rot_start, sc.law_pool, np.zeros(sc.rot_i.size))
    return float(0.5 * (np.abs(kt) @ sc.spring_rest**2 + np.abs(kr).sum()))
