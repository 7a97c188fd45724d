"""Compile: a validated scenario → structure-of-arrays for the engine.

The only place where dtypes are chosen and defaults are filled in: ids become indices,
laws and time functions become codes with parameters in flat pools, the rest angles of
rotational springs get their orientation offsets and the correct-angle rule.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .engine import codes
from .engine.scene import Scene
from .scenario import LoadedScenario, timeline
from .scenario.models import Gravity, Scenario
from .scenario.pressures import chain_points, chosen_springs, enclosed_area, fluid_gravity

INT = np.int64
INDEX = np.uint32
"""Point indices of the hot loops: unsigned, so numba skips negative-index wraparound (~10 %),
and 32-bit, so that the element loops read less memory (~5 % at 10^5 points; a scene
of 2^32 points or more gets 64-bit indices)."""
FLOAT = np.float64
TWO_PI = 2.0 * math.pi


@dataclass
class CompiledScene:
    """Everything the engine needs, plus the names and settings the output needs."""

    scene: Scene
    initial_state: np.ndarray
    initial_angles: np.ndarray
    """Accumulated rotation phi of each rotational spring at t = 0 (the history it starts from)."""
    point_ids: list[str]
    spring_ids: list[str]
    rotational_ids: list[str]
    method: str
    step: float
    end_time: float
    total_steps: int
    every: int
    features: dict[str, object] = field(default_factory=dict)
    rtol: float = 1.0e-6
    """dopri5's tolerances (unused by the fixed-step methods)."""
    atol: float = 1.0e-9
    tolerance: float = 1.0e-9
    """static: the relative unbalance of an equilibrium; max_iterations its Newton iterations per step."""
    max_iterations: int = 50
    control: str = "time"
    """static: 'time' (each step's time) or 'arc_length' (solver.arc_length, continuation.py)."""
    arc_length: object = None
    load_force: np.ndarray | None = None
    """(points, 2): the force vectors of the scenario's loads summed per point, a time-dependent
    load at its nominal force (f = 1), gravity left out: what the output records of loads
    (the engine's own arrays fold gravity and constant loads together)."""

    @property
    def n_points(self) -> int:
        return self.scene.mass.size

    @property
    def n_frames(self) -> int:
        return frame_count(self.total_steps, self.every)


def frame_count(total_steps: int, every: int) -> int:
    """Frames written: the initial state, every `every` steps, and the end."""
    return 1 + total_steps // every + (1 if total_steps % every else 0)


def schedule(solver, output) -> tuple[int, int]:
    """(steps of the run, steps between frames) of a scenario's solver and output settings
    (scenario/timeline.py: at most 2^53 steps, validated)."""
    total_steps = timeline.total_steps(solver)
    return total_steps, timeline.frame_every(solver, output, total_steps)


class _Pool:
    """A growing float64 parameter pool; `add` returns the offset of what it stored."""

    def __init__(self):
        self.values: list[float] = []

    def add(self, numbers) -> int:
        start = len(self.values)
        self.values.extend(float(v) for v in numbers)
        return start

    def array(self) -> np.ndarray:
        return np.array(self.values or [0.0], dtype=FLOAT)


def _encode_law(law, pool: _Pool) -> tuple[int, int]:
    """(engine code, pool offset) of a law model (scenario/laws.py names both)."""
    return codes.LAW_CODES[law.type], pool.add(law.pool_values())


def _encode_time(fn, pool: _Pool) -> tuple[int, int]:
    """(engine code, pool offset) of a time function model (scenario/timefunctions.py)."""
    return codes.TIME_FUNCTION_CODES[fn.type], pool.add(fn.pool_values())


def rotation_angles(x, y, spring_i, spring_j, rotational) -> np.ndarray:
    """The rotation phi of each rotational spring in the geometry (x, y), as MODEL.md defines
    it: spring angles in [0, 2π), + π when a spring is declared towards i or from k."""
    spring_angle = np.mod(np.arctan2(y[spring_j] - y[spring_i], x[spring_j] - x[spring_i]), TWO_PI)
    return (spring_angle[rotational.spring2] + math.pi * rotational.flip2) - (
        spring_angle[rotational.spring1] + math.pi * rotational.flip1
    )


def start_rotations(start, spring_i, spring_j, rotational, rest: np.ndarray) -> np.ndarray:
    """The accumulated rotations of a staged start: the angle of the frame's geometry (exact
    but for whole turns), in the turn nearest to this scenario's rest angle plus the file's
    rotation from its rest angle (exact when the rest angles are the stages' same, as the
    file holds no rest angle; docs/stages.md)."""
    if start.rotation is None:
        return np.zeros(0)
    angle = rotation_angles(start.x, start.y, spring_i, spring_j, rotational)
    return angle + TWO_PI * np.round((rest + start.rotation - angle) / TWO_PI)


def start_history(start, scene: Scene) -> None:
    """The element history of a staged start, into the scene's history arrays (committed and
    trial alike): an element of damage 1 is broken (and out of the live list, as the kernels
    drop it); a softening element's largest elongation is the one its damage implies; a
    plastic element's plastic and accumulated plastic deformation are the file's. Whether
    an element's history was growing is not in a file: it starts as not growing (so a yield
    that goes on is recorded again as a yield event at the stage's first step)."""
    for history, index, slot, read, kinds, starts in (
        (scene.spring_history, scene.hist_spring, 0, start.spring_history, scene.spring_law, scene.spring_start),
        (scene.rot_history, scene.hist_rot, 1, start.rotational_history, scene.rot_law, scene.rot_start),
    ):
        if not history.shape[0]:
            continue
        live, dead = [], []
        for q, element in enumerate(index[0]):
            kind, at = int(kinds[element]), int(starts[element])
            slots = history[q, 0]
            d, p, accumulated = (float(v) for v in read[:, element])
            if d >= 1.0:
                slots[:] = 0.0
                slots[3] = 1.0
                slots[0] = (
                    broken_limit(scene.law_pool, at)
                    if kind == codes.BRITTLE
                    else largest_elongation(scene.law_pool, at, 1.0)
                )
                dead.append(q)
                continue
            if kind == codes.SOFTENING and d > 0.0:
                slots[0] = largest_elongation(scene.law_pool, at, d)
            elif kind == codes.PLASTIC:
                slots[0], slots[1] = p, accumulated
            live.append(q)
            history[q, 1] = slots
        for q in dead:
            history[q, 1] = history[q, 0]
        index[1] = np.array(live + dead, dtype=index.dtype)
        scene.hist_counts[slot] = len(live)


def broken_limit(pool: np.ndarray, start: int) -> float:
    """The limit a broken brittle element broke at, which only its dissipated energy k·l²/2
    uses: a result file does not say which side it broke on, so the tension limit, or the
    compression limit when tension is unlimited."""
    tension = float(pool[start + 1])
    return tension if math.isfinite(tension) else float(pool[start + 2])


def largest_elongation(pool: np.ndarray, start: int, damage: float) -> float:
    """The largest driving elongation kappa of a softening law that gives this damage:
    d = 1 − F_env(kappa)/(k·kappa), F_env linear to zero at u_f, or exponential
    (engine/history.py); solved exactly for the linear envelope, by Newton's method (on
    log, monotone) for the exponential one. Damage 1: the end of the envelope."""
    k, limit, shape, width = (float(v) for v in pool[start : start + 4])
    strength = k * limit
    if shape == 0.0:  # (1 − d)·k·kappa = S·(u_f − kappa)/(u_f − limit)
        slope = strength / (width - limit)
        return slope * width / ((1.0 - damage) * k + slope) if damage < 1.0 else width
    if damage >= 1.0:
        return limit - width * math.log(codes.EXHAUSTED)
    # (1 − d)·k·kappa = S·exp(−(kappa − limit)/w): g(kappa) = log((1 − d)·k·kappa/S) + (kappa − limit)/w = 0
    kappa = limit
    for _ in range(100):
        g = math.log((1.0 - damage) * k * kappa / strength) + (kappa - limit) / width
        step = g / (1.0 / kappa + 1.0 / width)
        kappa = max(kappa - step, 0.5 * kappa)
        if abs(step) <= 1e-16 * kappa:
            break
    return kappa


def pressure_arrays(sc: Scenario, topo, time_function) -> dict[str, np.ndarray]:
    """The Scene's pressure fields (engine/scene.py) of the scenario's pressure loads, in order;
    `time_function` registers a time function and returns its index."""
    ends, values, tfs = [], [], []
    for pressure in sc.pressures:
        chosen = chosen_springs(pressure.springs, topo.spring_ids)
        ends.extend(chosen)
        values.extend([pressure.p if pressure.side == "left" else -pressure.p] * len(chosen))
        tf = codes.NO_TIME_FUNCTION if pressure.time is None else time_function(pressure.time)
        tfs.extend([tf] * len(chosen))
    springs = np.array(ends, dtype=INT)
    x, y = np.asarray(topo.points.x, dtype=FLOAT), np.asarray(topo.points.y, dtype=FLOAT)
    gas_point, gas_start, gas_param = [], [0], []
    for gas in sc.gas:
        points = chain_points(chosen_springs(gas.springs, topo.spring_ids), topo.springs.i, topo.springs.j)
        area = enclosed_area(points, x, y)
        gas_point.extend(points)
        gas_start.append(len(gas_point))
        gas_param.append([gas.p0, abs(area), gas.gamma, 1.0 if area > 0 else -1.0])
    wetted, fluid_param = [], []
    for fluid in sc.fluid:
        chosen = chosen_springs(fluid.springs, topo.spring_ids)
        weight = fluid.density * fluid_gravity(sc, fluid) * (1.0 if fluid.side == "left" else -1.0)
        wetted.extend(chosen)
        fluid_param.extend([[weight, fluid.level]] * len(chosen))
    wetted = np.array(wetted, dtype=INT)
    return {
        "pressure_point": np.stack([topo.springs.i[springs], topo.springs.j[springs]]).astype(INT),
        "pressure_p": np.array(values, dtype=FLOAT),
        "pressure_tf": np.array(tfs, dtype=INT),
        "gas_point": np.array(gas_point, dtype=INT),
        "gas_start": np.array(gas_start, dtype=INT),
        "gas_param": np.array(gas_param, dtype=FLOAT).reshape(-1, 4),
        "fluid_point": np.stack([topo.springs.i[wetted], topo.springs.j[wetted]]).astype(INT),
        "fluid_param": np.array(fluid_param, dtype=FLOAT).reshape(-1, 2),
    }


def compile_scene(loaded: LoadedScenario, threads: int | None = None) -> CompiledScene:
    """`threads` > 1 (default: solver.threads) gives the scene force buffers for the
    parallel engine (engine/parallel.py)."""
    if threads is None:
        threads = loaded.scenario.solver.threads
    sc: Scenario = loaded.scenario
    topo = loaded.topology
    points = topo.points  # every point, YAML and table rows alike, as columns
    n = points.mass.size
    index = topo.point_index

    mass, x0, y0 = (np.array(values, dtype=FLOAT) for values in (points.mass, points.x, points.y))
    vx0, vy0 = np.array(points.vx, dtype=FLOAT), np.array(points.vy, dtype=FLOAT)
    start = loaded.start  # a staged analysis: the earlier result's state (scenario/stages.py)
    if start is not None:  # the state and its prescriptions' bases; rest lengths and angles from the declared geometry
        x_start, y_start, vx0, vy0 = start.x, start.y, start.vx, start.vy
    else:
        x_start, y_start = x0, y0

    # time functions, shared by loads and prescriptions
    tf_pool, tf_kind, tf_start = _Pool(), [], []

    def time_function(fn) -> int:
        kind, start = _encode_time(fn, tf_pool)
        tf_kind.append(kind)
        tf_start.append(start)
        return len(tf_kind) - 1

    # loads: constant ones (and constant gravity) fold into one per-point force
    gravity = sc.gravity if isinstance(sc.gravity, Gravity) else Gravity(acceleration=sc.gravity)
    gx, gy = gravity.acceleration
    ramped = gravity.time is not None and bool(gx or gy)
    constant_fx, constant_fy = (np.zeros(n), np.zeros(n)) if ramped else (mass * gx, mass * gy)
    load_point, load_fx, load_fy, load_tf = [], [], [], []
    load_force = np.zeros((n, 2))
    for load in sc.loads:
        i = index[load.point]
        load_force[i] += load.force
        if load.time is None:
            constant_fx[i] += load.force[0]
            constant_fy[i] += load.force[1]
        else:
            load_point.append(i)
            load_fx.append(load.force[0])
            load_fy.append(load.force[1])
            load_tf.append(time_function(load.time))
    time_loads = len(load_point)
    loads = [
        np.array(load_point, dtype=INT),
        np.array(load_fx, dtype=FLOAT),
        np.array(load_fy, dtype=FLOAT),
        np.array(load_tf, dtype=INT),
    ]
    if ramped:  # gravity in time: a time-dependent load m·g on every point, all with one time function,
        # first (as constant gravity is added first, so that f = 1 gives the same sums). The engine
        # evaluates f(t) per load, as for any load: a kernel that evaluated it once for all would
        # change the machine code of every scene (measured ~2 % slower on the lattice), while
        # this costs only the scenes that have it (+16 % for a ramp, +45 % for a harmonic f on
        # the benchmark lattice, against once per evaluation)
        tf = time_function(gravity.time)
        for k, values in enumerate((np.arange(n), mass * gx, mass * gy, np.full(n, tf))):
            loads[k] = np.concatenate([values.astype(loads[k].dtype), loads[k]])

    pressure = pressure_arrays(sc, topo, time_function)

    # damping: linear damping (c2 = c3 = 0) as c·m per point, applied in the acceleration
    # pass; only the points with nonlinear damping are listed and visited
    c, c2, c3, per_component = points.damping.T  # the point's own damping, else the scenario's
    damped = c != 0
    linear_point = np.flatnonzero(damped & (c2 == 0) & (c3 == 0))
    damp_point = np.flatnonzero(damped & ((c2 != 0) | (c3 != 0)))
    linear_damp_cm = np.zeros(n if linear_point.size else 0)
    linear_damp_cm[linear_point] = c[linear_point] * mass[linear_point]
    damp = damp_point, c[damp_point], c2[damp_point], c3[damp_point], per_component[damp_point] != 0

    # prescribed state variables
    presc = [], [], [], [], []  # point, axis, velocity?, tf, base

    def prescribe(i, axis, velocity, tf, base):
        for column, value in zip(presc, (i, axis, velocity, tf, base)):
            column.append(value)

    initial_velocity = (vx0, vy0)
    initial_position = (x_start, y_start)
    for i, motion in points.prescribed.items():  # the few points with prescribed motions, in order
        fixed = {var for var, held in zip(("x", "y", "vx", "vy"), points.fixed[i]) if held}
        for axis, (pos, vel) in enumerate((("x", "vx"), ("y", "vy"))):
            if pos in motion:
                prescribe(i, axis, False, time_function(motion[pos]), initial_position[axis][i])
            elif pos in fixed:
                prescribe(i, axis, False, codes.NO_TIME_FUNCTION, initial_position[axis][i])
            elif vel in motion:
                prescribe(i, axis, True, time_function(motion[vel]), 0.0)
            elif vel in fixed:
                prescribe(i, axis, True, codes.NO_TIME_FUNCTION, initial_velocity[axis][i])
    # every other point: its fixed state variables, all at once; then all in (point, axis) order
    plain = np.ones(n, dtype=bool)
    plain[list(points.prescribed)] = False
    held = points.fixed & plain[:, None]
    pieces = [[np.array(column, dtype=dtype)] for column, dtype in zip(presc, (INT, INT, np.bool_, INT, FLOAT))]
    for axis in (0, 1):
        for velocity, chosen, base in (
            (False, held[:, axis], initial_position[axis]),
            (True, held[:, 2 + axis] & ~held[:, axis], initial_velocity[axis]),
        ):
            at = np.flatnonzero(chosen)
            for piece, values in zip(
                pieces,
                (
                    at,
                    np.full(at.size, axis),
                    np.full(at.size, velocity),
                    np.full(at.size, codes.NO_TIME_FUNCTION),
                    base[at],
                ),
            ):
                piece.append(values)
    presc = [np.concatenate(piece) for piece in pieces]
    order = np.lexsort((presc[1], presc[0]))
    presc = [column[order] for column in presc]

    # springs
    law_pool = _Pool()
    named_laws = {name: _encode_law(law, law_pool) for name, law in sc.functions.items()}

    def law(ref) -> tuple[int, int]:
        return named_laws[ref] if isinstance(ref, str) else _encode_law(ref, law_pool)

    springs, rotational = topo.springs, topo.rotational
    spring_i, spring_j = np.array(springs.i, dtype=INT), np.array(springs.j, dtype=INT)
    spring_laws = [law(ref) for ref in springs.laws]  # each name or inline law once, in order of use
    initial_length = np.hypot(x0[spring_j] - x0[spring_i], y0[spring_j] - y0[spring_i])
    spring_rest = np.where(np.isnan(springs.rest_length), initial_length, springs.rest_length).astype(FLOAT)

    # rotational springs: the initial rotation as MODEL.md defines it (spring angles in
    # [0, 2π), + π when a spring is declared towards i or from k), and the correct-angle rule
    initial_angles = rotation_angles(x0, y0, spring_i, spring_j, rotational)
    rot_rest = np.where(np.isnan(rotational.rest_angle), initial_angles, rotational.rest_angle)
    turn = rotational.correct_angle & (np.abs(initial_angles - rot_rest) > math.pi)
    rot_rest[turn] += TWO_PI * np.round((initial_angles[turn] - rot_rest[turn]) / TWO_PI)
    rot_laws = [law(ref) for ref in rotational.laws]

    def ints(values):
        return np.array(values, dtype=INT)

    def floats(values):
        return np.array(values, dtype=FLOAT)

    index_type = INDEX if n < 2**32 else np.uint64

    def indices(values):
        return np.array(values, dtype=index_type)

    spring_law = ints([k for k, _ in spring_laws])[springs.law]
    spring_start = ints([s for _, s in spring_laws])[springs.law]
    rot_law = ints([k for k, _ in rot_laws])[rotational.law]
    rot_start = ints([s for _, s in rot_laws])[rotational.law]
    contact = _contact_arrays(sc, points.radius, mass, spring_i, spring_j, spring_law, rotational, rot_law, law_pool)
    pool = law_pool.array()
    linear = np.flatnonzero(spring_law == codes.LINEAR)
    forced = (constant_fx != 0) | (constant_fy != 0)  # gravity or a constant load
    linear_rot = np.flatnonzero(rot_law == codes.LINEAR)
    hist_spring = np.flatnonzero(spring_law >= codes.HISTORY)
    hist_rot = np.flatnonzero(rot_law >= codes.HISTORY)
    n_history = hist_spring.size + hist_rot.size
    events = 4 * n_history + 1024 if n_history else 0
    scene = Scene(
        forced_point=np.flatnonzero(forced),
        forced_fx=constant_fx[forced],
        forced_fy=constant_fy[forced],
        track_energy=sc.output.variables is None or "energy" in sc.output.variables,
        mass=mass,
        inverse_mass=1.0 / mass,
        constant_fx=constant_fx.astype(FLOAT),
        constant_fy=constant_fy.astype(FLOAT),
        load_point=loads[0],
        load_fx=loads[1],
        load_fy=loads[2],
        load_tf=loads[3],
        tf_kind=ints(tf_kind),
        tf_start=ints(tf_start),
        tf_pool=tf_pool.array(),
        linear_damp_cm=floats(linear_damp_cm),
        damp_point=ints(damp[0]),
        damp_c=floats(damp[1]),
        damp_c2=floats(damp[2]),
        damp_c3=floats(damp[3]),
        damp_per_component=np.array(damp[4], dtype=np.bool_),
        presc_point=ints(presc[0]),
        presc_axis=ints(presc[1]),
        presc_velocity=np.array(presc[2], dtype=np.bool_),
        presc_tf=ints(presc[3]),
        presc_base=floats(presc[4]),
        spring_i=spring_i,
        spring_j=spring_j,
        spring_rest=spring_rest,
        degenerate_length2=float((codes.DEGENERATE_FRACTION * spring_rest.min()) ** 2) if spring_rest.size else 0.0,
        spring_law=spring_law,
        spring_start=spring_start,
        law_pool=pool,
        linear_spring=linear,
        linear_spring_i=indices(spring_i[linear]),
        linear_spring_j=indices(spring_j[linear]),
        linear_spring_k=pool[spring_start[linear]],
        linear_spring_rest=spring_rest[linear],
        nonlinear_spring=np.flatnonzero((spring_law != codes.LINEAR) & (spring_law < codes.HISTORY)),
        rot_i=ints(rotational.i),
        rot_j=ints(rotational.j),
        rot_k=ints(rotational.k),
        rot_spring1=ints(rotational.spring1),
        rot_spring2=ints(rotational.spring2),
        rot_rest=floats(rot_rest),
        rot_law=rot_law,
        rot_start=rot_start,
        linear_rot=linear_rot,
        linear_rot_k=pool[rot_start[linear_rot]],
        linear_rot_i=indices(rotational.i[linear_rot]),
        linear_rot_j=indices(rotational.j[linear_rot]),
        linear_rot_k_point=indices(rotational.k[linear_rot]),
        linear_rot_rest=floats(rot_rest)[linear_rot],
        nonlinear_rot=np.flatnonzero((rot_law != codes.LINEAR) & (rot_law < codes.HISTORY)),
        rot_scratch=np.zeros((3, linear_rot.size)),
        hist_spring=np.stack([hist_spring, np.arange(hist_spring.size)]).astype(INT),
        hist_rot=np.stack([hist_rot, np.arange(hist_rot.size)]).astype(INT),
        spring_history=np.zeros((hist_spring.size, 2, codes.N_SLOTS)),
        rot_history=np.zeros((hist_rot.size, 2, codes.N_SLOTS)),
        hist_counts=ints([hist_spring.size, hist_rot.size, 0]),
        events=np.zeros((events, 4)),
        **pressure,
        **contact,
        buffer_x=np.zeros((threads, n) if threads > 1 else (1, 0)),
        buffer_y=np.zeros((threads, n) if threads > 1 else (1, 0)),
    )

    state = np.concatenate([x_start, y_start, vx0, vy0, np.zeros(codes.N_AUX)])
    start_angles = initial_angles
    if start is not None:
        start_angles = start_rotations(start, spring_i, spring_j, rotational, rot_rest)
        start_history(start, scene)
    solver = sc.solver
    total_steps, every = schedule(solver, sc.output)
    features = {
        "damping": bool(damp[0].size or linear_point.size),
        "nonlinear_damping": bool(damp[0].size),
        "time_dependent_loads": bool(time_loads),
        "prescribed_motion": bool(np.any(presc[3] >= 0)),
        "supports": bool(len(presc[0])),
        "gravity": bool(gx or gy) and not ramped,
        "time_dependent_gravity": ramped,
        "rotational_springs": bool(rotational.i.size),
        "nonlinear_laws": bool(np.any(spring_law != codes.LINEAR) or np.any(rot_law != codes.LINEAR)),
        "history_laws": bool(n_history),
        "pressures": bool(pressure["pressure_p"].size or pressure["gas_param"].size or pressure["fluid_param"].size),
        "contact": sc.contact is not None,
    }
    return CompiledScene(
        scene,
        state,
        floats(start_angles),
        topo.point_ids,
        topo.spring_ids,
        topo.rotational_ids,
        solver.method,
        solver.step,
        solver.end_time,
        total_steps,
        every,
        features,
        rtol=solver.rtol,
        atol=solver.atol,
        tolerance=solver.tolerance,
        max_iterations=solver.max_iterations,
        control=solver.control,
        arc_length=solver.arc_length,
        load_force=load_force,
    )


CONTACT_PAIRS_PER_DISC = 8
"""Capacity of the contact neighbour list, pairs per disc (a packing of equal discs has
about 3 per disc in reach; more means discs overlapping far beyond any contact law)."""


def _contact_arrays(sc: Scenario, radius, mass, spring_i, spring_j, spring_law, rotational, rot_law, law_pool) -> dict:
    """The contact fields of the Scene (engine/contact.py), of size 0 without contact."""
    from .engine import contact as cc
    from .scenario.contact import restitution_damping_ratio

    n = mass.size
    contact = sc.contact
    if contact is None:
        return {
            "contact_radius": np.zeros(0),
            "contact_law": np.zeros(cc.N_LAW),
            "contact_pairs": np.zeros((0, 2), dtype=INT),
            "contact_counts": np.zeros(cc.N_COUNTS, dtype=INT),
            "contact_reference": np.zeros((2, 0)),
            "contact_cells": np.zeros(0, dtype=INT),
            "contact_bonds": np.zeros(1, dtype=INT),
            "walls": np.zeros((0, cc.N_WALL)),
        }
    r = np.where(np.isnan(radius), contact.radius or 0.0, radius).astype(FLOAT)
    r_max = float(r.max())
    skin = contact.skin if contact.skin is not None else 0.5 * r_max
    discs = int(np.count_nonzero(r > 0))
    buckets = 1 << max(4, int(2 * discs - 1).bit_length())
    law = np.zeros(cc.N_LAW)
    kind = contact.law.type
    law[cc.CL_KIND] = {"linear": cc.K_LINEAR, "hertz": cc.K_HERTZ, "table": cc.K_TABLE}[kind]
    if kind == "table":
        law[cc.CL_TABLE] = law_pool.add(contact.law.pool_values())
    else:
        law[cc.CL_K] = contact.law.k
    law[cc.CL_DAMPING] = contact.damping or 0.0
    if contact.restitution is not None:
        law[cc.CL_ZETA2K] = 2.0 * restitution_damping_ratio(contact.restitution) * math.sqrt(contact.law.k)
    if contact.friction is not None:
        law[cc.CL_MU], law[cc.CL_VISCOSITY] = contact.friction.mu, contact.friction.viscosity
    law[cc.CL_SKIN], law[cc.CL_CELL], law[cc.CL_BUCKETS] = skin, 2.0 * r_max + skin, buckets
    law[cc.CL_OVERLAP] = contact.expected_overlap or 0.1 * float(r[r > 0].min())
    # the elements joining points: springs (i, j) and rotational springs (each pair of i, j, k)
    history_spring = np.cumsum(spring_law >= codes.HISTORY) - 1
    history_rot = np.cumsum(rot_law >= codes.HISTORY) - 1
    kinds = [np.where(spring_law >= codes.HISTORY, cc.BOND_SPRING, cc.BOND_NEVER_BREAKS)]
    which = [np.where(spring_law >= codes.HISTORY, history_spring, 0)]
    ri, rj, rk = (np.asarray(v, dtype=INT) for v in (rotational.i, rotational.j, rotational.k))
    rot_kind = np.where(rot_law >= codes.HISTORY, cc.BOND_ROTATIONAL, cc.BOND_NEVER_BREAKS)
    rot_which = np.where(rot_law >= codes.HISTORY, history_rot, 0)
    a = np.concatenate([spring_i, ri, rj, ri]).astype(INT)
    b = np.concatenate([spring_j, rj, rk, rk]).astype(INT)
    kind_of = np.concatenate(kinds + [rot_kind] * 3).astype(INT)
    index_of = np.concatenate(which + [rot_which] * 3).astype(INT)
    first, second = np.concatenate([a, b]), np.concatenate([b, a])  # both directions
    kind_of, index_of = np.concatenate([kind_of, kind_of]), np.concatenate([index_of, index_of])
    order = np.argsort(first, kind="stable")
    offsets = np.zeros(n + 1, dtype=INT)
    np.cumsum(np.bincount(first, minlength=n), out=offsets[1:])
    entries = np.stack([second[order], kind_of[order], index_of[order]], axis=1).ravel()
    walls = np.zeros((len(sc.walls), cc.N_WALL))
    for w, wall in enumerate(sc.walls):
        normal = np.array(wall.normal, dtype=FLOAT) / math.hypot(*wall.normal)
        walls[w, [cc.W_X, cc.W_Y]] = wall.point
        walls[w, [cc.W_NX, cc.W_NY]] = normal
        if wall.friction is not None:
            walls[w, [cc.W_MU, cc.W_VISCOSITY]] = wall.friction.mu, wall.friction.viscosity
    return {
        "contact_radius": r,
        "contact_law": law,
        "contact_pairs": np.zeros((CONTACT_PAIRS_PER_DISC * discs + 64, 2), dtype=INT),
        "contact_counts": np.zeros(cc.N_COUNTS, dtype=INT),
        "contact_reference": np.zeros((2, n)),
        "contact_cells": np.full(buckets + 3 * n, -1, dtype=INT),
        "contact_bonds": np.concatenate([offsets, entries]).astype(INT),
        "walls": walls,
    }
