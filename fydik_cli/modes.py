"""Linearised analyses of a scenario (`fydik modes`): natural modes and linear buckling.

Both linearise the engine's conservative forces about a state (tangent.py: supports and
prescribed variables eliminated, the free dofs only):

- natural modes: K φ = ω² M φ, K the tangent stiffness, M the (diagonal) masses; the shapes
  mass-normalised (φᵀ M φ = 1), the effective modal masses (φᵀ M r)² of a unit rigid motion
  r in x and in y. With M diagonal the problem is the standard one of M^-1/2 K M^-1/2:
  dense `scipy.linalg.eigh` up to DENSE_LIMIT free dofs, sparse shift-invert `eigsh` above.
- buckling: the scenario's loads (and gravity) at time T, and its prescribed displacements
  then, P; the linear pre-buckling solution K0 u = P about the initial state, its element
  forces dF = k_t e·(u_j − u_i) and moments dM = k_r ∇φ·u, their geometric stiffness K_G
  (tangent.assemble with the slopes 0), and K0 φ = −λ K_G φ: the load factors λ at which
  the loads times λ make K0 + λ K_G singular, the smallest positive first.

An unsupported structure has rigid-body modes: ω ≈ 0 (round-off), reported as such.
A state that is not stable (a compressed structure past its buckling load) has ω² < 0:
its `angular_frequency` is then −sqrt(−ω²) (the negative sign marks it; the magnitude is
the rate of exponential growth).
"""

from __future__ import annotations

import math
import os
import tempfile
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from . import __version__
from .compile import CompiledScene
from .engine.laws import time_value
from .errors import AnalysisError, OutputError
from .output import SUPPORT_FLAGS, support_flags
from .tangent import (
    assemble,
    element_response,
    free_dofs,
    mass_diagonal,
    rotation_derivatives,
    rotations,
)

DENSE_LIMIT = 200
"""Free dofs up to which the eigenproblem is solved dense: measured on the benchmark lattice
for 10 modes, dense eigh and shift-invert eigsh take equally long (~3 ms) at 180–260 free
dofs; below, dense is up to 2x faster, above, sparse wins fast (40x40: 0.1 s against 10 s)."""
DEFAULT_COUNT = 10
"""Modes computed when no count is given (all of them in a smaller scene)."""
RIGID = 1e-9
"""|ω²| below RIGID times the largest diagonal stiffness per mass: a rigid-body mode."""


@dataclass
class Analysis:
    """What `fydik modes` computed: the eigenvalues and shapes, and what the file records."""

    kind: str
    """"modes" or "buckling"."""
    eigenvalues: np.ndarray
    """ω² (rad²/s²) of each mode, or the load factor λ of each buckling mode, ascending."""
    shapes: np.ndarray
    """(mode, 2n): x of every point, then y (0 at eliminated dofs)."""
    effective_mass: np.ndarray
    """(mode, 2) in x and y (kg; NaN for buckling)."""
    rigid: np.ndarray
    """(mode,) bool: a rigid-body mode (ω² ≈ 0)."""
    time: float
    free: int
    solver: str
    point_ids: list[str]
    x: np.ndarray
    y: np.ndarray
    notes: list[str] = field(default_factory=list)
    springs: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=np.int64))
    """(spring, 2): the points of each spring, by index (to draw the shapes)."""
    support: np.ndarray | None = None
    """(point,): how each point is held, as a result's `point_support` (output.SUPPORT_FLAGS)."""

    @property
    def angular_frequency(self) -> np.ndarray:
        return np.sign(self.eigenvalues) * np.sqrt(np.abs(self.eigenvalues))


def linearisation_state(compiled: CompiledScene, time: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """(state, committed rotations) of the scenario's initial state, its prescribed positions
    imposed at `time` as the engine imposes them (engine/rhs.impose: base + f(t), or the
    base where a support holds it; a prescribed velocity leaves the position as it is)."""
    sc = compiled.scene
    n = compiled.n_points
    state = compiled.initial_state.copy()
    position = np.flatnonzero(~sc.presc_velocity)
    values = _time_values(sc, sc.presc_tf[position], time)
    state[sc.presc_axis[position] * n + sc.presc_point[position]] = sc.presc_base[position] + values
    return state, compiled.initial_angles.copy()


def _time_values(sc, functions: np.ndarray, time: float) -> np.ndarray:
    """f(time) of each time function index in `functions` (−1: none, 0)."""
    values = np.zeros(sc.tf_kind.size + 1)  # the last: no time function
    for t in np.unique(functions[functions >= 0]):
        values[t] = time_value(sc.tf_kind[t], sc.tf_pool, sc.tf_start[t], time)[0]
    return values[functions]


def state_from_result(
    compiled: CompiledScene, path: Path, time: float
) -> tuple[np.ndarray, np.ndarray, float, list[str]]:
    """(state, committed rotations, the frame's time, notes) of the frame of a result file
    nearest `time`: the positions it wrote, the rotations from its `rotation` (or, if it did
    not write them, the branch nearest the initial angles). The file must be of this scene;
    a scene with history laws is refused (the file does not hold their whole history)."""
    import xarray as xr

    sc = compiled.scene
    n = compiled.n_points
    if compiled.features.get("history_laws"):
        raise AnalysisError(
            "--from: the scenario has laws with history (brittle, softening, plastic), whose "
            "state a result file does not hold whole: linearise about the initial state instead"
        )
    try:
        ds = xr.open_dataset(path, decode_times=False)
    except (OSError, ValueError) as exc:
        raise AnalysisError(f"--from {path}: cannot read it as a result file ({exc})") from None
    with ds:
        missing = [name for name in ("x", "y", "point_id", "time") if name not in ds]
        if missing:
            raise AnalysisError(
                f"--from {path}: the file has no {', '.join(missing)} (write output.variables: [position])"
            )
        if [str(v) for v in ds.point_id.values] != list(compiled.point_ids):
            raise AnalysisError(f"--from {path}: its points are not this scenario's")
        times = ds.time.values
        if times.size == 0:
            raise AnalysisError(f"--from {path}: the file has no frame")
        spacing = float(np.diff(times).max()) if times.size > 1 else 0.0
        if time < times[0] - 0.5 * spacing - 1e-12 or time > times[-1] + 0.5 * spacing + 1e-12:
            raise AnalysisError(
                f"--from {path}: --time {time:g} s is outside its frames ({times[0]:g} to {times[-1]:g} s)"
            )
        f = int(np.abs(times - time).argmin())
        state = compiled.initial_state.copy()
        state[:n], state[n : 2 * n] = ds.x.values[f], ds.y.values[f]
        notes = [f"linearised about the frame at t = {times[f]:g} s of {path}"]
        if sc.rot_i.size and "rotation" in ds:
            committed = ds.rotation.values[f] + sc.rot_rest
        else:
            committed = compiled.initial_angles.copy()
            if sc.rot_i.size:
                committed = rotations(sc, state[:n], state[n : 2 * n], committed)
                notes.append("the file has no rotation: each bend taken on the branch nearest its initial angle")
    return state, np.asarray(committed, dtype=float), float(times[f]), notes


def natural_modes(compiled: CompiledScene, count: int | None = None, solver: str = "auto", about=None) -> Analysis:
    """The `count` lowest natural modes (None: DEFAULT_COUNT, or all) about the initial state,
    or about `about` = state_from_result(...)."""
    sc = compiled.scene
    if about is None:
        state, committed = linearisation_state(compiled)
        time, notes = 0.0, []
    else:
        state, committed, time, notes = about
    free, count = _free(compiled, count)
    K = _stiffness(compiled, state, committed)[0][free][:, free]
    scaling = 1.0 / np.sqrt(mass_diagonal(sc)[free])
    reduced = sp.diags(scaling) @ K @ sp.diags(scaling)
    reduced = (0.5 * (reduced + reduced.T)).tocsc()
    solver = _choose(solver, free.size, count)
    if solver == "dense":
        values, vectors = scipy.linalg.eigh(reduced.toarray(), subset_by_index=[0, count - 1])
    else:
        top = abs(reduced.diagonal()).max() or 1.0
        values, vectors = spla.eigsh(reduced, k=count, sigma=-1e-10 * top, which="LM")
        order = np.argsort(values)
        values, vectors = values[order], vectors[:, order]
    phi = vectors * scaling[:, None]  # φᵀ M φ = ψᵀ ψ = 1
    n = compiled.n_points
    shapes = np.zeros((count, 2 * n))
    shapes[:, free] = phi.T
    mass = mass_diagonal(sc)
    participation = np.stack([shapes[:, :n] @ mass[:n], shapes[:, n:] @ mass[n:]], axis=1)
    scale = abs(reduced.diagonal()).max() if free.size else 1.0
    rigid = np.abs(values) <= RIGID * scale
    notes = list(notes)
    if rigid.any():
        notes.append(
            f"{int(rigid.sum())} rigid-body mode(s) (frequency ~0): the supports leave the structure free to move"
        )
    unstable = int(np.sum((values < 0) & ~rigid))
    if unstable:
        notes.append(
            f"{unstable} unstable mode(s) (omega^2 < 0): the state is past a stability limit"
            + (
                "; the sparse solver finds the modes nearest zero, --solver dense all of them"
                if solver == "sparse"
                else ""
            )
        )
    return Analysis(
        "modes",
        values,
        _signs(shapes),
        participation**2,
        rigid,
        time,
        int(free.size),
        solver,
        compiled.point_ids,
        state[:n].copy(),
        state[n : 2 * n].copy(),
        notes,
        _springs(compiled),
        support_flags(compiled),
    )


EXACT_FREQUENCY_DOFS = 20_000
"""`highest_frequency` answers up to this many free dofs (Lanczos on the sparse tangent:
~0.1 s at 2e4 dofs; above, the Gershgorin bound of the stable-step estimate stands alone)."""


def highest_frequency(compiled: CompiledScene) -> float | None:
    """The exact highest natural frequency (rad/s) about the initial state: the square root
    of the largest eigenvalue of M^-1/2 K M^-1/2 on the free dofs (dense up to DENSE_LIMIT
    free dofs, else Lanczos, eigsh's largest algebraic); None above EXACT_FREQUENCY_DOFS
    free dofs, where the tangent is not finite or leaves a force out (pressure loads,
    contact), or where Lanczos does not converge."""
    free = free_dofs(compiled.scene)
    if free.size == 0 or free.size > EXACT_FREQUENCY_DOFS or compiled.features.get("pressures"):
        return None  # (pressure loads: their follower stiffness is not in the tangent)
    state, committed = linearisation_state(compiled)
    try:
        K = _stiffness(compiled, state, committed)[0][free][:, free]
    except AnalysisError:
        return None
    # K and M each divided by its largest entry first: a stiffness of 1e300 on a mass of 1e-300
    # (valid input) has ω = 1e300 but ω² beyond the floats
    masses = mass_diagonal(compiled.scene)[free]
    k_scale, m_scale = float(abs(K).max()) or 1.0, float(masses.max())
    scaling = 1.0 / np.sqrt(masses / m_scale)
    reduced = sp.diags(scaling) @ (K / k_scale) @ sp.diags(scaling)
    reduced = (0.5 * (reduced + reduced.T)).tocsc()
    if free.size <= DENSE_LIMIT:
        largest = float(scipy.linalg.eigvalsh(reduced.toarray())[-1])
    else:
        try:
            largest = float(spla.eigsh(reduced, k=1, which="LA", tol=1e-10, return_eigenvectors=False)[0])
        except spla.ArpackNoConvergence:
            return None
    return math.sqrt(max(largest, 0.0)) * math.sqrt(k_scale) / math.sqrt(m_scale)


def buckling_modes(
    compiled: CompiledScene, count: int | None = None, time: float | None = None, solver: str = "auto"
) -> Analysis:
    """The `count` smallest positive critical load factors of the loads at `time` (default
    the end time), and their buckling shapes (largest displacement component 1)."""
    sc = compiled.scene
    n = compiled.n_points
    time = compiled.end_time if time is None else float(time)
    state, committed = linearisation_state(compiled)
    free, count = _free(compiled, count)
    x, y = state[:n], state[n : 2 * n]
    K_all, (_, k_t, _, k_r) = _stiffness(compiled, state, committed)
    load = _loads(compiled, time)
    displacement = _prescribed_displacements(compiled, state, time)
    if not np.any(load[free]) and not np.any(displacement):
        raise AnalysisError(f"nothing loads the structure at t = {time:g} s: no load, gravity or prescribed motion")
    K0 = K_all[free][:, free].tocsc()
    right = load[free] - K_all[free] @ displacement
    factor, negative = symmetric_factor(K0)
    u_free = np.full(free.size, np.nan) if factor is None else factor.solve(right)
    if not np.all(np.isfinite(u_free)) or np.linalg.norm(K0 @ u_free - right) > 1e-6 * np.linalg.norm(right):
        raise AnalysisError(
            "the structure is a mechanism under its supports (its stiffness is singular): "
            "it has no linear pre-buckling state to buckle from"
        )
    if negative:
        raise AnalysisError(NOT_STABLE + f" (its stiffness has {negative} negative eigenvalue(s))")
    u = displacement.copy()
    u[free] = u_free
    d_force = _spring_increments(sc, x, y, u, k_t)
    d_moment = _moment_increments(sc, x, y, u, k_r)
    zero_s, zero_r = np.zeros(sc.spring_i.size), np.zeros(sc.rot_i.size)
    K_G = assemble(sc, x, y, d_force, zero_s, d_moment, zero_r)[free][:, free]
    A = (-0.5 * (K_G + K_G.T)).tocsc()
    B = (0.5 * (K0 + K0.T)).tocsc()
    solver = _choose(solver, free.size, count)
    # −K_G φ = μ K0 φ, μ = 1/λ: the largest μ are the smallest positive λ
    try:
        if solver == "dense":
            mu, vectors = scipy.linalg.eigh(A.toarray(), B.toarray())
        else:
            mu, vectors = spla.eigsh(A, k=count, M=B, which="LA")
    except (np.linalg.LinAlgError, scipy.linalg.LinAlgError, RuntimeError):
        raise AnalysisError(NOT_STABLE) from None
    scale = np.abs(mu).max() if mu.size else 0.0
    positive = np.flatnonzero(mu > 1e-12 * scale)
    chosen = positive[np.argsort(-mu[positive])][:count]
    if chosen.size == 0:
        raise AnalysisError(f"the loads at t = {time:g} s buckle the structure at no positive load factor")
    factors = 1.0 / mu[chosen]
    shapes = np.zeros((chosen.size, 2 * n))
    shapes[:, free] = vectors[:, chosen].T
    shapes /= np.abs(shapes).max(axis=1, keepdims=True)
    notes = []
    if chosen.size < count:
        notes.append(f"only {chosen.size} positive load factor(s) of the {count} asked for")
    return Analysis(
        "buckling",
        factors,
        _signs(shapes),
        np.full((chosen.size, 2), np.nan),
        np.zeros(chosen.size, dtype=bool),
        time,
        int(free.size),
        solver,
        compiled.point_ids,
        x.copy(),
        y.copy(),
        notes,
        _springs(compiled),
        support_flags(compiled),
    )


def _springs(compiled: CompiledScene) -> np.ndarray:
    return np.stack([compiled.scene.spring_i, compiled.scene.spring_j], axis=1).astype(np.int64)


NOT_STABLE = (
    "the structure's stiffness is not positive definite under its supports (a pre-stress past "
    "buckling, or a mechanism): linear buckling needs a stable initial state"
)


def symmetric_factor(K0):
    """(the LU factors of the symmetric K0, or None if singular; the number of its negative
    eigenvalues, or None if unknown). Factored without off-diagonal pivots (SuperLU's
    symmetric mode), U's diagonal is D of K0 = L D Lᵀ, whose signs are K0's inertia
    (Sylvester); if SuperLU pivoted after all, the inertia is not known."""
    try:
        with np.errstate(all="ignore"):
            factor = spla.splu(K0, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True})
    except RuntimeError:  # exactly singular
        return None, None
    negative = int(np.sum(factor.U.diagonal() < 0)) if np.array_equal(factor.perm_r, factor.perm_c) else None
    return factor, negative


def _stiffness(compiled: CompiledScene, state: np.ndarray, committed: np.ndarray):
    """(K, the elements' (F, k_t, M, k_r)) at the state, every number finite or an error
    naming the first element (or point) that is not."""
    sc = compiled.scene
    if sc.contact_radius.size:
        raise AnalysisError(
            "the scenario has `contact`, which the linearised analyses have no tangent for: "
            "leave `contact` and `walls` out for `fydik modes`"
        )
    n = compiled.n_points
    x, y = state[:n], state[n : 2 * n]
    bad = np.flatnonzero(~np.isfinite(state[: 2 * n]))
    if bad.size:
        raise AnalysisError(f"point {compiled.point_ids[bad[0] % n]} has a non-finite position in the state")
    response = element_response(sc, x, y, committed)
    force, k_t, moment, k_r = response
    for values, ids, what in (
        (force + k_t, compiled.spring_ids, "spring"),
        (moment + k_r, compiled.rotational_ids, "rotational spring"),
    ):
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            raise AnalysisError(
                f"{what} {ids[bad[0]]}: its law has no finite force or tangent here (a law without a "
                "law_tangent branch in engine/laws.py, or a degenerate element)"
            )
    K = assemble(sc, x, y, force, k_t, moment, k_r)
    if not np.all(np.isfinite(K.data)):
        raise AnalysisError("the stiffness is not finite: an element has no length (two of its points coincide)")
    return K, response


def _free(compiled: CompiledScene, count: int | None) -> tuple[np.ndarray, int]:
    """The free dofs, and how many modes: `count`, or (None) DEFAULT_COUNT or all there are."""
    if compiled.features.get("pressures"):
        raise AnalysisError(
            "the scenario has pressure loads: their follower stiffness is not in the tangent, so "
            "modes would leave it out; remove `pressures` for the modes of the structure alone"
        )
    free = free_dofs(compiled.scene)
    if free.size == 0:
        raise AnalysisError("the structure has no free degree of freedom: every point's x and y is prescribed")
    if count is None:
        return free, min(DEFAULT_COUNT, free.size)
    if count < 1:
        raise AnalysisError(f"--count must be at least 1 (got {count})")
    if count > free.size:
        raise AnalysisError(f"--count {count} asks for more modes than the {free.size} free degrees of freedom")
    return free, count


def _choose(solver: str, size: int, count: int) -> str:
    """dense or sparse: as asked, or by the size (auto); dense where eigsh cannot (it finds
    at most size − 1 eigenpairs)."""
    if solver == "auto":
        solver = "dense" if size <= DENSE_LIMIT else "sparse"
    return "dense" if count >= size - 1 else solver


def _signs(shapes: np.ndarray) -> np.ndarray:
    """Each shape with its largest component positive (an eigenvector's sign is arbitrary)."""
    if shapes.size == 0:
        return shapes
    largest = shapes[np.arange(shapes.shape[0]), np.abs(shapes).argmax(axis=1)]
    return shapes * np.where(largest < 0, -1.0, 1.0)[:, None]


def _loads(compiled: CompiledScene, time: float) -> np.ndarray:
    """The external forces at `time` (loads and gravity), all 2n dofs."""
    sc = compiled.scene
    n = compiled.n_points
    force = np.concatenate([sc.constant_fx, sc.constant_fy]).astype(float)
    if sc.load_point.size:
        f = _time_values(sc, sc.load_tf, time)
        np.add.at(force, sc.load_point, sc.load_fx * f)
        np.add.at(force, n + sc.load_point, sc.load_fy * f)
    return force


def _prescribed_displacements(compiled: CompiledScene, state: np.ndarray, time: float) -> np.ndarray:
    """Displacements of the prescribed positions from `state` to their values at `time`
    (all 2n dofs; a prescribed velocity holds its dof where it is)."""
    sc = compiled.scene
    n = compiled.n_points
    u = np.zeros(2 * n)
    moving = np.flatnonzero((sc.presc_tf >= 0) & ~sc.presc_velocity)
    dof = sc.presc_axis[moving] * n + sc.presc_point[moving]
    u[dof] = sc.presc_base[moving] + _time_values(sc, sc.presc_tf[moving], time) - state[dof]
    return u


def _spring_increments(sc, x, y, u, k_t) -> np.ndarray:
    n = x.size
    i, j = sc.spring_i, sc.spring_j
    dx, dy = x[j] - x[i], y[j] - y[i]
    length = np.hypot(dx, dy)
    return k_t * ((u[j] - u[i]) * dx + (u[n + j] - u[n + i]) * dy) / length


def _moment_increments(sc, x, y, u, k_r) -> np.ndarray:
    if sc.rot_i.size == 0:
        return np.zeros(0)
    n = x.size
    i, j, k = sc.rot_i, sc.rot_j, sc.rot_k
    grad, _ = rotation_derivatives(x, y, i, j, k)
    local = np.stack([u[i], u[n + i], u[j], u[n + j], u[k], u[n + k]], axis=1)
    return k_r * np.einsum("rd,rd->r", grad, local)


# --- the file and the table ----------------------------------------------------------------


def dataset(analysis: Analysis, source: str):
    """The analysis as an xarray Dataset (the points as result files name them)."""
    import xarray as xr

    n = len(analysis.point_ids)
    count = analysis.eigenvalues.size
    modes = np.arange(1, count + 1)
    if analysis.kind == "modes":
        what = "natural mode"
        # (no units attribute: the shapes are in kg^-1/2, a power that udunits cannot write)
        shape_attrs = {
            "long_name": "{} displacement of the natural mode, mass-normalised (phi^T M phi = 1), in kg^-1/2"
        }
    else:
        what = "buckling mode"
        shape_attrs = {"units": "1", "long_name": "{} displacement of the buckling mode (largest component 1)"}
    variables = {
        "point_id": (("point",), np.array(analysis.point_ids, dtype=object), {"long_name": "mass point id"}),
        "node_x": (
            ("point",),
            analysis.x,
            {"units": "m", "long_name": "x coordinate of the mass point (linearised about)"},
        ),
        "node_y": (
            ("point",),
            analysis.y,
            {"units": "m", "long_name": "y coordinate of the mass point (linearised about)"},
        ),
        "mode_x": (
            ("mode", "point"),
            analysis.shapes[:, :n],
            {**shape_attrs, "long_name": shape_attrs["long_name"].format("x")},
        ),
        "mode_y": (
            ("mode", "point"),
            analysis.shapes[:, n:],
            {**shape_attrs, "long_name": shape_attrs["long_name"].format("y")},
        ),
    }
    if analysis.springs.size:
        variables["spring_points"] = (
            ("spring", "two"),
            analysis.springs,
            {"long_name": "indices (0-based) along point of the two points of each spring"},
        )
    if analysis.support is not None:
        variables["point_support"] = (
            ("point",),
            analysis.support,
            {
                "long_name": "how the mass point is supported (0: free)",
                "flag_masks": np.array(list(SUPPORT_FLAGS), "i1"),
                "flag_meanings": " ".join(SUPPORT_FLAGS.values()),
            },
        )
    if analysis.kind == "modes":
        omega = analysis.angular_frequency
        variables |= {
            "angular_frequency": (
                ("mode",),
                omega,
                {"units": "rad s-1", "long_name": "angular frequency omega (negative: an unstable mode, omega^2 < 0)"},
            ),
            "frequency": (("mode",), omega / (2 * math.pi), {"units": "Hz", "long_name": "frequency omega / (2 pi)"}),
            "effective_mass_x": (
                ("mode",),
                analysis.effective_mass[:, 0],
                {"units": "kg", "long_name": "effective modal mass in x, (phi^T M r_x)^2"},
            ),
            "effective_mass_y": (
                ("mode",),
                analysis.effective_mass[:, 1],
                {"units": "kg", "long_name": "effective modal mass in y, (phi^T M r_y)^2"},
            ),
            "rigid_body": (
                ("mode",),
                analysis.rigid.astype(np.int8),
                {
                    "long_name": "1: a rigid-body mode (frequency ~0)",
                    "flag_values": np.array([0, 1], dtype=np.int8),
                    "flag_meanings": "elastic rigid_body",
                },
            ),
        }
    else:
        variables["load_factor"] = (
            ("mode",),
            analysis.eigenvalues,
            {"units": "1", "long_name": "critical load factor lambda of the loads at the analysis time"},
        )
    ds = xr.Dataset(
        {name: xr.Variable(dims, values, attrs) for name, (dims, values, attrs) in variables.items()},
        coords={"mode": ("mode", modes, {"long_name": f"{what} number, lowest first"})},
    )
    ds.attrs = {
        "title": f"fydik modes: {'natural modes' if analysis.kind == 'modes' else 'linear buckling'}",
        "history": f"{datetime.now(UTC).isoformat(timespec='seconds')} fydik modes {source}",
        "fydik_version": __version__,
        "source": source,
        "analysis": analysis.kind,
        "analysis_time": analysis.time,
        "free_dofs": analysis.free,
        "eigen_solver": analysis.solver,
        "Conventions": "CF-1.11",
    }
    return ds


def write(analysis: Analysis, path: Path, source: str) -> None:
    """Write the analysis to `path` (netCDF), whole or not at all (a temporary file renamed)."""
    path = Path(path)
    ds = dataset(analysis, source)
    try:
        handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent or ".")
        os.close(handle)
        try:
            ds.to_netcdf(temporary, engine="netcdf4")
            os.replace(temporary, path)
        except BaseException:
            Path(temporary).unlink(missing_ok=True)
            raise
    except OSError as exc:
        raise OutputError(path, exc.strerror or str(exc)) from None


def table(analysis: Analysis) -> tuple[list[str], list[list[str]]]:
    """(header, rows) of the printed table."""
    if analysis.kind == "modes":
        header = ["mode", "omega (rad/s)", "f (Hz)", "eff. mass x (kg)", "eff. mass y (kg)", ""]
        rows = [
            [
                str(m + 1),
                f"{w:.6g}",
                f"{w / (2 * math.pi):.6g}",
                f"{analysis.effective_mass[m, 0]:.4g}",
                f"{analysis.effective_mass[m, 1]:.4g}",
                "rigid body" if analysis.rigid[m] else ("unstable" if w < 0 else ""),
            ]
            for m, w in enumerate(analysis.angular_frequency)
        ]
    else:
        header = ["mode", "load factor", ""]
        rows = [[str(m + 1), f"{value:.8g}", ""] for m, value in enumerate(analysis.eigenvalues)]
    return header, rows
