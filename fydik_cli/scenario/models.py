"""The scenario: what a user declares in YAML, validated field by field.

Cross-references (unknown ids, duplicates, geometry) are checked afterwards in
topology.py, so that every problem of a file is reported at once.
"""

from __future__ import annotations

from typing import Annotated, Literal, Optional, Union

from pydantic import (
    AfterValidator,
    ConfigDict,
    Discriminator,
    Field,
    StrictBool,
    StrictInt,
    StrictStr,
    Tag,
    model_validator,
)
from pydantic_core import PydanticCustomError

from .. import solvers, variables
from .base import Id, Mass, NonNegative, Num, Pair, Positive, StateVariable, StrictModel
from .contact import Contact, Wall
from .laws import Law, LawRef
from .metrics import Metric
from .pressures import Fluid, Gas, Pressure
from .structures import Generator, Selection, Support
from .sweeps import Sweep
from .timefunctions import TimeFunction

METHODS = tuple(solvers.METHODS)  # one entry there is a method here
VARIABLES = variables.groups()  # the output variable groups, from the variable table


def _distinct_groups(groups: list[str]) -> list[str]:
    """Each group at most once (a file has one variable of a name), and at least one: an
    empty list would silently mean the default, all of them."""
    if not groups:
        raise ValueError("give at least one variable group, or leave out 'variables' to write all of them")
    twice = [g for g in dict.fromkeys(groups) if groups.count(g) > 1]
    if twice:
        where = "; ".join(f"'{g}' at items {', '.join(str(n) for n, h in enumerate(groups) if h == g)}" for g in twice)
        raise ValueError(f"each variable group is written once: {where}")
    return groups


VariableGroups = Annotated[
    list[Literal[VARIABLES]],
    AfterValidator(_distinct_groups),
    Field(json_schema_extra={"uniqueItems": True, "minItems": 1}),
]


class Damping(StrictModel):
    """Viscous damping F = −c·m·v·(1 + c2·|v| + c3·|v|²)."""

    c: NonNegative = 0.0
    """Linear coefficient (1/s)."""
    c2: NonNegative = 0.0
    """Quadratic coefficient (s/m)."""
    c3: NonNegative = 0.0
    """Cubic coefficient (s²/m²)."""
    mode: Literal["isotropic", "per_component"] = "isotropic"
    """'isotropic': |v| is the speed; 'per_component': the law is applied to vx and vy
    separately (as the original FyDiK program does). Identical when c2 = c3 = 0."""


class Point(StrictModel):
    """A mass point: the only carrier of mass; state x, y, vx, vy."""

    id: Id
    """Unique name of the point (text or integer), used by springs and loads."""
    x: Num
    """Initial x (m)."""
    y: Num
    """Initial y (m)."""
    mass: Mass
    """Mass (kg), > 0 (and at least 2.2e-308, the least normal float)."""
    velocity: Pair = [0.0, 0.0]
    """Initial velocity [vx, vy] (m/s)."""
    damping: Optional[Damping] = None
    """Damping of this point; default: the scenario's `damping`, else none."""
    radius: Optional[Positive] = None
    """Contact radius (m) of the point's disc; default `contact.radius` (docs/contact.md)."""
    fixed: list[StateVariable] = []
    """State variables held at their initial value. Fixing x also holds vx = 0."""
    prescribed: dict[StateVariable, TimeFunction] = {}
    """State variables driven in time: for x and y the displacement u(t) from the initial
    position (x = x0 + u(t), vx = u'(t)); for vx and vy the velocity itself (vx = f(t))."""


class Spring(StrictModel):
    """A translational spring between two points; force F(dl), dl = length − rest_length."""

    id: Optional[Id] = None
    """Name for rotational springs to refer to; default '<point1>-<point2>'."""
    points: Annotated[list[Id], Field(min_length=2, max_length=2)]
    """The two point ids; the spring's angle is that of the vector point1 → point2."""
    function: LawRef
    """Force law F(dl) in N of dl in m: a name from `functions` or inline."""
    rest_length: Optional[Positive] = None
    """Rest length (m); default: the initial distance of the points."""


class RotationalSpring(StrictModel):
    """A rotational (bending) spring joining two springs that share a point."""

    id: Optional[Id] = None
    """Name in the output; default 'r<index>'."""
    springs: Optional[Annotated[list[Id], Field(min_length=2, max_length=2)]] = None
    """The two spring ids (they must share exactly one point)."""
    points: Optional[Annotated[list[Id], Field(min_length=3, max_length=3)]] = None
    """Alternatively three point ids i, j, k (springs i–j and j–k must exist)."""
    function: LawRef
    """Moment law M(dphi) in N·m of dphi in rad: a name from `functions` or inline."""
    rest_angle: Optional[Num] = None
    """Rest angle phi0 (rad) of phi = angle(j→k) − angle(i→j); default: the initial angle."""
    correct_angle: StrictBool = False
    """Shift rest_angle by the whole turns that bring it nearest to the initial angle
    (needed for closed loops and for rest angles given in another branch)."""

    @model_validator(mode="after")
    def _springs_or_points(self):
        if (self.springs is None) == (self.points is None):
            raise ValueError("give exactly one of 'springs' (two spring ids) or 'points' (three point ids)")
        return self


class PointsFromTable(StrictModel):
    """Points read from a table file, one per row (docs/tables.md): columns `id, x, y, mass`
    (required), `vx, vy` (default 0), `fixed` (the state variables held, e.g. "x y") or the
    true/false columns `fixed_x, fixed_y, fixed_vx, fixed_vy`. The ids join those of the
    other points; loads, supports and springs refer to them as to any point."""

    table: StrictStr
    """The file: .csv (a header row of column names, then one row per point), .npz (one array
    per column, np.savez) or .nc (one netCDF variable per column along one dimension). A
    relative path is relative to the scenario file's folder."""
    damping: Optional[Damping] = None
    """Damping of these points; default: the scenario's `damping`, else none."""


class SpringsFromTable(StrictModel):
    """Springs read from a table file, one per row (docs/tables.md): columns `point1, point2`
    (point ids, required), `id` (default '<point1>-<point2>'), `rest_length` (default: the
    initial distance) and `function` (a name from `functions`); an empty field takes the default."""

    table: StrictStr
    """The file (.csv, .npz or .nc, as for points), relative to the scenario file's folder."""
    function: Optional[LawRef] = None
    """Force law of the rows whose `function` column is empty or absent: a name from `functions`
    or inline. Required unless every row names its law."""


class RotationalSpringsFromTable(StrictModel):
    """Rotational springs read from a table file, one per row (docs/tables.md): columns
    `point_i, point_j, point_k` (three point ids) or `spring1, spring2` (two spring ids), and
    optionally `id` (default 'r<index>'), `rest_angle` (default: the initial angle), `function`
    and `correct_angle` (true/false); an empty field takes the default."""

    table: StrictStr
    """The file (.csv, .npz or .nc, as for points), relative to the scenario file's folder."""
    function: Optional[LawRef] = None
    """Moment law of the rows whose `function` column is empty or absent: a name from
    `functions` or inline. Required unless every row names its law."""
    correct_angle: StrictBool = False
    """`correct_angle` of the rows whose `correct_angle` column is empty or absent."""


def _element_or_table(value) -> str:
    if isinstance(value, dict):
        return "table-file" if "table" in value else "yaml-element"
    return (
        "table-file"
        if isinstance(value, (PointsFromTable, SpringsFromTable, RotationalSpringsFromTable))
        else "yaml-element"
    )


def _or_table(element, table):
    """A list item: one element written out, or a table of them ({table: FILE, ...})."""
    return Annotated[
        Union[Annotated[element, Tag("yaml-element")], Annotated[table, Tag("table-file")]],
        Discriminator(_element_or_table),
    ]


PointItem = _or_table(Point, PointsFromTable)
SpringItem = _or_table(Spring, SpringsFromTable)
RotationalSpringItem = _or_table(RotationalSpring, RotationalSpringsFromTable)


class Load(StrictModel):
    """A force on a point (or on each point of a selection, or along a beam), optionally scaled
    by a function of time."""

    point: Optional[Selection] = None
    """The loaded point: its id, or a selection of exactly one point: a one-point selection
    name ('beam1.end'), {near: [x, y]} (the nearest point, found after --set overrides, so it
    follows a changed mesh) or a region or list that holds one point."""
    points: Optional[Selection] = None
    """Alternatively a selection of points: a list of ids, a selection name ('block.top'),
    {region: {x: [a, b], y: [c, d]}} or {near: [x, y]}; each gets `force`, or an equal share
    of `total_force` (the loader writes one load per point)."""
    # beam and line_load are expanded into point loads before the scenario is validated, so
    # they are always None here: left out of the dump, they leave case ids and checkpoint
    # hashes as they were
    beam: Optional[StrictStr] = Field(default=None, exclude=True)
    """Alternatively the name of a beam, polyline, arc or ring generator, a frame (all its
    members) or one frame member ('frame1.m0'), which carries `line_load`."""
    force: Optional[Pair] = None
    """Force [Fx, Fy] (N) on the point (on each point of `points`)."""
    total_force: Optional[Pair] = None
    """With `points`: the force [Fx, Fy] (N) divided equally among the selected points, whatever
    their spacing and supports included (a point on a support passes its share to the
    support). For a load per length along a beam, use `beam` and `line_load`."""
    line_load: Optional[Pair] = Field(default=None, exclude=True)
    """With `beam`: a distributed load [qx, qy] (N/m) per length of the initial segments, of
    fixed direction, lumped by tributary length: each point gets q times half of each segment
    next to it (half a segment at the ends, supports included; q L in all)."""
    time: Optional[TimeFunction] = None
    """Time factor f(t) multiplying the force; default: constant 1."""

    @model_validator(mode="after")
    def _point_and_force(self):
        if sum(where is not None for where in (self.point, self.points, self.beam)) != 1:
            raise ValueError(
                "give exactly one of 'point' (a point id), 'points' (a selection) or 'beam' (with a line_load)"
            )
        if sum(force is not None for force in (self.force, self.total_force, self.line_load)) != 1:
            raise ValueError("give exactly one of 'force', 'total_force' or 'line_load'")
        if self.total_force is not None and self.points is None:
            raise ValueError(
                "total_force is shared by the points of a selection: give 'points', or 'force' for one point"
            )
        if (self.line_load is None) != (self.beam is None):
            raise ValueError(
                "a line_load (N/m) acts along a 'beam': give 'beam' (a beam, polyline, arc, ring or frame)"
                if self.beam is None
                else "a 'beam' carries a line_load [qx, qy] (N/m): give line_load, not force"
            )
        return self


class Gravity(StrictModel):
    """Gravity that changes in time: g(t) = acceleration · f(t), on every point (m·g(t)).
    Its work is in `load_work`, as the loads' (with g changing in time there is no potential
    energy that would balance it)."""

    acceleration: Pair
    """Gravitational acceleration [gx, gy] (m/s²) where f = 1."""
    time: Optional[TimeFunction] = None
    """Time factor f(t), as a load's `time`; default: constant 1. A ramp from 0 brings a
    structure into its self-weight state without the dynamic overshoot of gravity switched on
    at once (which doubles the static deflection at first)."""


def _vector_or_gravity(value) -> str:
    return "gravity-with-time" if isinstance(value, (dict, Gravity)) else "gravity-vector"


class ArcLength(StrictModel):
    """The arc-length continuation of a static analysis (`solver.control: arc_length`,
    docs/analyses.md): each step one increment of Crisfield's cylindrical arc length, the
    norm of the free degrees of freedom's displacement over the increment."""

    length: Optional[Positive] = None
    """The first increment's arc length (m); default: the displacement the first load step
    (solver.step / solver.end_time of the load factor) makes along the initial tangent."""
    iterations: StrictInt = Field(default=4, ge=1)
    """The Newton iterations an increment aims at: the next arc length is this one times
    sqrt(iterations / iterations taken), at most twice it and at most max_length."""
    max_length: Optional[Positive] = None
    """The largest arc length of an increment (m); default: 10 times the first."""


class Solver(StrictModel):
    """Time integration: an explicit method with a fixed step, or the adaptive dopri5."""

    method: Literal[METHODS] = "rk4"
    """euler (order 1), modified_euler (explicit midpoint, 2), heun (explicit trapezoid, 2),
    rk4 (4), verlet (velocity Verlet, 2, one force evaluation per step, symplectic when
    undamped), dopri5 (Dormand–Prince 5(4), adaptive step controlled by rtol and atol),
    static (no dynamics: at every step the equilibrium under that time's loads and
    prescribed motions, reached from the previous step's by Newton–Raphson;
    docs/analyses.md)."""
    step: Positive
    """Time step h (s). For dopri5 the initial and the largest step; the frames are still at
    multiples of it (output.every steps of h), which dopri5 steps onto exactly."""
    end_time: Positive
    """Simulated time (s); the last step is shortened to land on it exactly."""
    rtol: Positive = 1.0e-6
    """dopri5 only: relative tolerance of the local error of positions and velocities."""
    atol: Positive = 1.0e-9
    """dopri5 only: absolute tolerance of the local error (m for positions, m/s for velocities)."""
    tolerance: Positive = 1.0e-9
    """static only: an equilibrium is reached when the largest unbalanced force on a free
    degree of freedom is at most tolerance times the largest applied or internal force."""
    max_iterations: StrictInt = Field(default=50, ge=1)
    """static only: Newton iterations allowed per step; a step that has not converged by
    then stops the run (the frames so far are kept)."""
    control: Literal["time", "arc_length"] = "time"
    """static only: 'time' solves each step's equilibrium under the loads and prescribed
    motions at its time (load or displacement control, as the time functions say);
    'arc_length' follows the equilibrium path of proportional loads through its limit
    points (snap-through): the loads are those at t = 0 plus the load factor λ times their
    change up to end_time, λ found with the displacements (each step an increment of
    `arc_length`; the file's time counts the increments and `load_factor` holds λ).
    Prescribed motions are refused there (hold points with `fixed`)."""
    arc_length: Optional[ArcLength] = None
    """control: arc_length only: its increments (default: `{}`, the defaults of each key)."""
    threads: StrictInt = Field(default=1, ge=1, le=1024)
    """Threads for the force evaluation (the opt-in parallel engine) of the explicit
    Runge–Kutta methods; verlet and dopri5 run on one thread. Worth it from about 10^5
    points (the gain is bounded by the memory bandwidth: benchmarks/RESULTS.md)."""

    @model_validator(mode="after")
    def _control_of_a_static_analysis(self):
        if self.control == "arc_length" and self.method != "static":
            raise ValueError(f"control: arc_length is a static analysis: give method: static (not {self.method})")
        if self.arc_length is not None and self.control != "arc_length":
            raise ValueError("arc_length sets the increments of control: arc_length: give control: arc_length too")
        return self


class Checkpoint(StrictModel):
    """When `fydik run` saves its complete state, so that `fydik run --resume` can continue an
    interrupted run (docs/checkpoints.md). Saved between blocks of steps, atomically."""

    every_steps: Optional[StrictInt] = Field(default=None, ge=1)
    """Save every N steps (at the end of the block that reaches them); default: not by steps."""
    every_seconds: Optional[Positive] = 30.0
    """Save every T seconds of wall time; null: not by time. With both, whichever comes first."""
    path: Optional[StrictStr] = None
    """Checkpoint file; default '<output stem>.checkpoint.nc' beside the output file."""


class Output(StrictModel):
    """What is written to the netCDF file, and how often."""

    path: Optional[StrictStr] = None
    """Output file; default '<name>.nc'. Relative paths are relative to the working directory."""
    every: Optional[StrictInt] = Field(default=None, ge=1)
    """Save a frame every N steps; default: about 1000 frames over the run."""
    dt: Optional[Positive] = None
    """Alternatively, save every dt seconds (a whole multiple of the step)."""
    variables: Optional[VariableGroups] = None
    """Variables to write (each group once); default all. The initial positions and connectivity are always written.
    'damage' writes the damage and plastic deformation of the elements with history-dependent
    laws (with the event list, always written when there are such elements); 'energy'
    includes the energy they dissipate; 'reaction' the force of the supports and prescribed
    motions on each point (reaction_x, reaction_y); 'static' (static analyses only) the Newton
    iterations of each frame's step, the tangent's negative eigenvalues there and the
    arc-length continuation's load factor (static_iterations, unstable_modes, load_factor)."""
    file: StrictBool = True
    """false: write no result file and keep only the metrics (printed by `fydik run`; a
    sweep keeps them in its manifest and `collect` gathers them): for big sweeps of small
    cases, where a file per case costs more than the integration. Nothing to resume."""
    precision: Literal["float64", "float32"] = "float64"
    """Floating-point type of the time histories in the file."""
    compression: StrictInt = Field(default=0, ge=0, le=9)
    """zlib level 1-9, 0 = none."""
    checkpoint: Union[Checkpoint, StrictBool] = Field(default=Checkpoint(), exclude=True)
    """Checkpoints of `fydik run` for `--resume`: `{every_steps: N, every_seconds: T, path: FILE}`
    (every_steps: default none; every_seconds: default 30, null for none; path: default
    '<output stem>.checkpoint.nc'), `true` for the defaults, `false` for none. Not part of the
    results: it is left out of the scenario's hash, so changing it never blocks a resume."""

    @model_validator(mode="after")
    def _every_or_dt(self):
        if self.every is not None and self.dt is not None:
            raise ValueError("give 'every' or 'dt', not both")
        return self


class InitialState(StrictModel):
    """Where a staged analysis starts (docs/stages.md): the state of an earlier result file
    instead of the declared positions and velocities. The topology must be the file's (the
    same points, springs and rotational springs, in order); rest lengths and rest angles
    stay this scenario's. The stage's time starts at 0."""

    from_: StrictStr = Field(alias="from")
    """The result file (.nc of `fydik run`); a relative path is relative to the scenario
    file's folder."""
    time: Union[Literal["last"], Num] = "last"
    """The frame to start from: 'last', or a time T (s) of the file that is a frame's time
    (to a millionth of the frame interval)."""


REQUIRED_UNLESS = {"points": "generators"}
"""Scenario keys that may be left out when another key is given (generators make points)."""


def _points_or_generators(schema: dict) -> None:
    """JSON Schema: each key of REQUIRED_UNLESS, or the key that stands in for it."""
    schema["anyOf"] = [{"required": [key]} for pair in REQUIRED_UNLESS.items() for key in pair]


def _some_points(points: list) -> list:
    if not points:
        raise PydanticCustomError(
            "no_points", "the scenario has no points: give `points` (at least one), or `generators` that make them", {}
        )
    return points


class Scenario(StrictModel):
    """A FyDiK2D model and how to run it."""

    model_config = ConfigDict(json_schema_extra=_points_or_generators)

    name: StrictStr
    """Short name; the default output file is '<name>.nc'."""
    description: StrictStr = ""
    """Free text, copied into the output file's `summary`."""
    parameters: dict[StrictStr, Num] = {}
    """Named scalars, usable in any numeric field; a parameter may use earlier ones."""
    functions: dict[StrictStr, Law] = {}
    """Named force and moment laws."""
    generators: list[Generator] = []
    """Structures written as a few numbers (beam, polyline, arc, ring, frame, lattice,
    random_lattice), each with a unique `name`: expanded into points '<name>.<k>', springs and
    rotational springs after those declared here, with named selections ('beam1.end',
    'block.top', 'frame1.A') usable wherever points are chosen (docs/generators.md; `fydik
    expand` prints the result)."""
    points: Annotated[list[PointItem], AfterValidator(_some_points)] = Field(default=[], validate_default=True)
    """The mass points: required (at least one) unless `generators` make them; an item
    `{table: FILE}` stands for the points of a table file, one per row (docs/tables.md)."""
    springs: list[SpringItem] = []
    """Translational springs between pairs of points; an item `{table: FILE, function: ...}`
    stands for the springs of a table file."""
    rotational_springs: list[RotationalSpringItem] = []
    """Rotational (bending) springs between pairs of springs that share a point; an item
    `{table: FILE, function: ...}` stands for those of a table file."""
    loads: list[Load] = []
    """Point forces, constant or scaled by a function of time."""
    pressures: list[Pressure] = []
    """Follower pressures on the sides of springs: {springs: [ids] or a generator's name, p: value,
    time: <time function>, side: left | right} (docs/loads.md)."""
    gas: list[Gas] = []
    """Gas cells: {springs: a closed chain, p0: initial pressure, gamma: exponent}, p A^gamma
    = const with A the enclosed area (docs/loads.md)."""
    fluid: list[Fluid] = []
    """Hydrostatic pressure of a liquid: {springs: ..., density: rho, level: y of the surface, g:
    default the gravity}, rho g (level − y) on the wetted part of each spring (docs/loads.md)."""
    supports: list[Support] = []
    """Supports of selected points: {at: <point id or selection>, fixed: [x, y], prescribed:
    {...}}, added to the points' own `fixed` and `prescribed`."""
    gravity: Annotated[
        Union[Annotated[Pair, Tag("gravity-vector")], Annotated[Gravity, Tag("gravity-with-time")]],
        Discriminator(_vector_or_gravity),
    ] = [0.0, 0.0]
    """Gravitational acceleration [gx, gy] (m/s²), acting on every point; or
    {acceleration: [gx, gy], time: <time function>} for gravity that changes in time."""
    damping: Optional[Damping] = None
    """Default damping of every point that does not give its own."""
    contact: Optional[Contact] = None
    """Contact of the points' discs (their `radius`) with each other and with the `walls`:
    the force law of the overlap, damping, friction (docs/contact.md); default none."""
    walls: list[Wall] = []
    """Rigid half-planes {point: [x, y], normal: [nx, ny], friction: …} that the discs
    cannot pass, with the `contact` law."""
    solver: Solver
    """Integration method, step and end time."""
    initial_state: Optional[InitialState] = None
    """Start from a state of an earlier result file: {from: FILE, time: last | T}
    (positions, velocities, accumulated rotations and element history; docs/stages.md)."""
    output: Output = Output()
    """What to write, where and how often."""
    metrics: list[Metric] = []
    """Summary numbers of a run (extremes, final values, crossing times), computed at its end:
    printed by `fydik run`, stored in the result file as scalar variables (and per case by
    `fydik sweep`)."""
    sweep: Optional[Sweep] = None
    """Cases that `fydik sweep` runs (grids, paired lists, ranges, random samples, explicit
    cases over any value addressed as by --set); `fydik run` runs the file as it is."""

    @model_validator(mode="after")
    def _walls_need_contact(self):
        if self.walls and self.contact is None:
            raise ValueError("walls push with the contact law: give `contact` (its law and the discs' radius)")
        return self
