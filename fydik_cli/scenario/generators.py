"""Structure generators: `generators:` entries that expand into ordinary points, springs and
rotational springs before the scenario's cross-references are checked; named point
selections; the `supports:` section; loads on selections.

`expand(data, parameters, source)` rewrites the parsed YAML data (after --set overrides
and parameters, before `Scenario.model_validate`): generated points, springs and
rotational springs are appended after the user's own, supports are written into the
points' `fixed`/`prescribed`, loads on selections and line loads along beams become one
load per point, and a one-point selection (`beam1.end`, `{near: [x, y]}`) used where a
point id belongs is replaced by the id. What reaches the Scenario model is an ordinary
scenario (`fydik expand` prints it).

Ids. Chains (beam, polyline, arc, ring): points `<name>.<k>`, springs `<name>.s<k>` (point k
to k+1), rotational springs `<name>.r<k>` (at point k). Frames: node points `<name>.<node>`,
member points `<name>.<member>.<k>` (member: its `name`, default `m<i>`), member springs
`<name>.<member>.s<k>`, rotational springs `<name>.<member>.r<k>` inside members and
`<name>.<node>.r<q>` across a rigid node. Clamps: ghost point `<...>.clamp`, its spring
`<...>.clamp.s`, its rotational springs `<...>.clamp.r<q>`. Lattices: points
`<name>.<i>.<j>` (column i, row j), springs `<name>.s<k>`. Random lattices: points
`<name>.<k>`, springs `<name>.s<k>`.

Selections: `<name>` (every point of the generator but the clamps' ghost points),
`<name>.start`, `<name>.end` (chains), `<name>.v<i>` (polyline vertices), `<name>.<node>`
and `<name>.<member>` (frames), `<name>.bottom|top|left|right` and the corners
`<name>.bottom_left|bottom_right|top_left|top_right` (lattices). Anywhere a selection is
taken: a point id, a selection name, a list of them, `{region: {x: [a, b], y: [c, d]}}`
(every point in the closed box; x or y may be left out) or `{near: [x, y]}` (the nearest
point), optionally restricted to one generator with `of: <name>`.

The formulas (section properties, clamps, rigid joints, lattice constants) are in the
docstrings of the models below and in docs/generators.md.
"""
from __future__ import annotations

import math
import re
import typing
from dataclasses import dataclass, field
from typing import Annotated, Literal, Optional, Union

import numpy as np
from pydantic import (AfterValidator, Field, PlainValidator, RootModel, StrictInt, StrictStr, TypeAdapter,
                      ValidationError, ValidationInfo, WithJsonSchema, model_validator)
from pydantic_core import PydanticCustomError

from ..errors import Problem, format_path
from ..expressions import ExpressionError, evaluate
from .base import NonNegative, Num, Pair, Positive, StrictModel, mass_problem
from .laws import Law, LawRef
from .timefunctions import TimeFunction

MAX_COUNT = 1_000_000
"""Largest segment or cell count of one generator."""
MAX_POINTS = 2_000_000
"""Largest number of points all generators of a scenario may create."""
LIMIT_FIELDS = ("tension_limit", "compression_limit", "limit", "strength", "tension_strength",
                "compression_strength", "yield_force")
"""Fields of a spring law that `strength_scatter` multiplies (those the law has)."""
STIFFNESS_FIELD = "k"
"""The field of a lattice's `function` that the lattice sets from young_modulus."""
ISOTROPIC_NU = 1.0 / 3.0
NU_TOLERANCE = 0.005
"""poisson_ratio is accepted within this of 1/3 (0.33 and 0.333 mean 1/3)."""

StateVariable = Literal["x", "y", "vx", "vy"]
SupportKind = Literal["free", "pinned", "clamped", "roller_x", "roller_y"]
"""free: nothing held; pinned: x and y held; roller_x: rolls along x (y held); roller_y:
rolls along y (x held); clamped: x and y held and the rotation too (a clamp joint)."""
_SUPPORT_FIXES = {"free": [], "pinned": ["x", "y"], "clamped": ["x", "y"], "roller_x": ["y"], "roller_y": ["x"]}


# --- field types -----------------------------------------------------------------------

def _count(value: float) -> int:
    if value != math.floor(value) or value < 1:
        raise PydanticCustomError("count", "must be a whole number >= 1, got {value}", {"value": f"{value:g}"})
    if value > MAX_COUNT:
        raise PydanticCustomError("count", "must be at most {limit}, got {value}",
                                  {"limit": f"{MAX_COUNT:,}", "value": f"{value:g}"})
    return int(value)


Count = Annotated[Num, AfterValidator(_count)]
"""A whole number >= 1 (segments, cells), or an expression that evaluates to one."""


def _at_least_3(value: int) -> int:
    if value < 3:
        raise PydanticCustomError("count", "a ring needs at least 3 segments, got {value}", {"value": value})
    return value


def _at_most_half(value: float) -> float:
    if value > 0.5:
        raise PydanticCustomError("jitter", "must be <= 0.5 (points stay in their own grid cell), got {value}",
                                  {"value": f"{value:g}"})
    return value


def _counts(value: object, info: ValidationInfo) -> int | list[int]:
    adapter = TypeAdapter(Count)
    items = value if isinstance(value, list) else [value]
    counts = []
    for item in items:
        try:
            counts.append(adapter.validate_python(item, context=info.context))
        except ValidationError as exc:
            error = exc.errors(include_url=False)[0]
            where = f"segments[{len(counts)}]: " if isinstance(value, list) else ""
            raise PydanticCustomError("count", "{where}{msg}", {"where": where, "msg": error["msg"]}) from None
    return counts if isinstance(value, list) else counts[0]


_NUM_SCHEMA = {"anyOf": [{"type": "number"}, {"type": "string", "description": "expression over parameters"}]}
_PAIR_SCHEMA = {"type": "array", "items": _NUM_SCHEMA, "minItems": 2, "maxItems": 2}
SegmentCounts = Annotated[Union[int, list[int]], PlainValidator(_counts),
                          WithJsonSchema({"anyOf": [_NUM_SCHEMA, {"type": "array", "items": _NUM_SCHEMA}]})]
"""One count for every segment, or one per segment."""


def _identifier(value: str) -> str:
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_\-]*", value):
        raise PydanticCustomError("name", "'{value}' must be letters, digits, _ and - (no dots or spaces; "
                                  "the generated ids are '<name>.<k>')", {"value": value})
    return value


Name = Annotated[StrictStr, AfterValidator(_identifier)]
"""A name (letters, digits, _ and -) that becomes the prefix of generated ids."""


class Region(StrictModel):
    """A closed box; a side left out is unbounded."""

    x: Optional[Pair] = None
    """[x_min, x_max] (m)."""
    y: Optional[Pair] = None
    """[y_min, y_max] (m)."""


class SelectionQuery(StrictModel):
    """A selection by geometry: the points in a box, or the point nearest a position."""

    region: Optional[Region] = None
    """Every point in the closed box {x: [a, b], y: [c, d]} (a tolerance of 1e-9 of the bounds)."""
    near: Optional[Pair] = None
    """The point nearest [x, y] (m)."""
    of: Optional[StrictStr] = None
    """Only the points of this generator; default: every point of the scenario."""

    @model_validator(mode="after")
    def _one(self):
        if (self.region is None) == (self.near is None):
            raise ValueError("give exactly one of 'region' or 'near'")
        return self


def _selection(value: object, info: ValidationInfo):
    if isinstance(value, bool):
        raise PydanticCustomError("selection", "must be a point id, a selection name, a list of them, "
                                  "{{region: ...}} or {{near: [x, y]}}, got {value}", {"value": repr(value)})
    if isinstance(value, (str, int)):
        return str(value)
    if isinstance(value, list):
        if not value:
            raise PydanticCustomError("selection", "an empty list selects no point", {})
        bad = [v for v in value if isinstance(v, bool) or not isinstance(v, (str, int))]
        if bad:
            raise PydanticCustomError("selection", "a list of point ids or selection names, got {value}",
                                      {"value": repr(bad[0])})
        return [str(v) for v in value]
    if isinstance(value, dict):
        try:
            return SelectionQuery.model_validate(value, context=info.context)
        except ValidationError as exc:
            error = exc.errors(include_url=False)[0]
            where = format_path(tuple(error["loc"]))
            msg = error["msg"].removeprefix("Value error, ")
            msg = msg[:1].lower() + msg[1:]
            if error["type"] == "extra_forbidden":
                msg = f"unknown key '{error['loc'][-1]}' (region, near, of)"
            elif error["type"] == "missing":
                msg = f"missing required key '{error['loc'][-1]}'"
            raise PydanticCustomError("selection", "{where}{msg}",
                                      {"where": f"{where}: " if where else "", "msg": msg}) from None
    raise PydanticCustomError("selection", "must be a point id, a selection name, a list of them, "
                              "{{region: ...}} or {{near: [x, y]}}, got {value}", {"value": repr(value)})


_SELECTION_SCHEMA = {
    "description": "A point id or a selection name (beam1.end, block.top, frame1.A), a list of them, "
                   "{region: {x: [a, b], y: [c, d]}} or {near: [x, y]} (optionally with of: <generator>).",
    "anyOf": [
        {"type": "string"}, {"type": "integer"},
        {"type": "array", "items": {"anyOf": [{"type": "string"}, {"type": "integer"}]}, "minItems": 1},
        {"type": "object", "additionalProperties": False,
         "properties": {"region": {"type": "object", "additionalProperties": False,
                                   "properties": {"x": _PAIR_SCHEMA, "y": _PAIR_SCHEMA}},
                        "near": _PAIR_SCHEMA, "of": {"type": "string"}}},
    ]}
Selection = Annotated[Union[str, list[str], SelectionQuery], PlainValidator(_selection),
                      WithJsonSchema(_SELECTION_SCHEMA)]
"""Points chosen by id, selection name, list, region or nearness (see the module docstring)."""


class Support(StrictModel):
    """Supports of a selection: state variables held or driven, exactly as a point's own
    `fixed` and `prescribed` (which they are added to)."""

    at: Selection
    """The supported points: a point id, a selection (beam1.start, block.bottom, frame1.A), a
    list, {region: {x: [a, b], y: [c, d]}} or {near: [x, y]}."""
    fixed: list[StateVariable] = []
    """State variables held at their initial value (as a point's `fixed`)."""
    prescribed: dict[StateVariable, TimeFunction] = {}
    """State variables driven in time (as a point's `prescribed`: x, y the displacement u(t)
    from the initial position; vx, vy the velocity)."""

    @model_validator(mode="after")
    def _something(self):
        if not self.fixed and not self.prescribed:
            raise ValueError("give 'fixed' or 'prescribed' (or both)")
        return self


class EndSupports(StrictModel):
    """How the two ends of a beam, polyline or arc are held."""

    start: SupportKind = "free"
    """free, pinned (x, y held), roller_x (rolls along x: y held), roller_y (x held) or
    clamped (x, y and the rotation held: a ghost point and a clamp joint of 2 EI / l)."""
    end: SupportKind = "free"
    """As start, for the last point."""


# --- generators ------------------------------------------------------------------------

class _Generator(StrictModel):
    type: str
    name: Name
    """Unique name; the prefix of the generated ids and selections."""


class _Section(_Generator):
    EA: Positive
    """Axial stiffness E·A (N): springs k = EA / l."""
    EI: NonNegative
    """Bending stiffness E·I (N·m²): joints kr = EI / l (see the formulas); 0: no rotational springs."""
    mass_per_length: NonNegative
    """Mass per length μ (kg/m), lumped: each point carries half of each segment next to it."""
    point_mass: NonNegative = 0.0
    """Extra mass added to every generated point (kg)."""

    @model_validator(mode="after")
    def _has_mass(self):
        if self.mass_per_length == 0 and self.point_mass == 0:
            raise ValueError("the points need a mass: give mass_per_length > 0 or point_mass > 0")
        return self


class Beam(_Section):
    """A straight beam from `start` to `end` in `segments` equal segments (N + 1 points).

    Segment l = L / N: springs k = EA / l, interior joints kr = EI / l, masses μ l (μ l / 2 at
    the ends) + point_mass. A clamped end adds a fixed ghost point one segment beyond it,
    joined by a spring (EA / l) and a clamp joint kr = 2 EI / l (the half segment next to the
    wall): with the half mass at a free end this chain converges to Euler–Bernoulli at
    second order in N (docs/verification.md); it is scenarios/cantilever.yaml exactly.
    """

    type: Literal["beam"]
    start: Pair
    """First point [x, y] (m)."""
    end: Pair
    """Last point [x, y] (m)."""
    segments: Count
    """Number of segments N (>= 1)."""
    supports: EndSupports = EndSupports()
    """Supports of the two ends: {start: clamped, end: free}."""


class Polyline(_Section):
    """A beam through `vertices`, each straight part in `segments` equal segments.

    As a beam; at a joint between segments of lengths l1 and l2, kr = 2 EI / (l1 + l2) (the
    two half segments in series), rest angle = the initial kink.
    """

    type: Literal["polyline"]
    vertices: Annotated[list[Pair], Field(min_length=2)]
    """Points [x, y] (m) the beam passes through, in order."""
    segments: SegmentCounts
    """Segments of every straight part, or a list with one count per part."""
    supports: EndSupports = EndSupports()
    """Supports of the first and last vertex."""


class Arc(_Section):
    """A circular arc of `segments` equal chords from start_angle to end_angle.

    Points at centre + radius·(cos θ, sin θ); chord l = 2 R sin(Δθ / 2N): k = EA / l,
    kr = EI / l, rest angles = the initial ones (the arc is stress free).
    """

    type: Literal["arc"]
    centre: Pair
    """Centre [x, y] (m)."""
    radius: Positive
    """Radius (m)."""
    start_angle: Num
    """Angle of the first point (rad, from +x, counter-clockwise)."""
    end_angle: Num
    """Angle of the last point (rad); below start_angle the arc runs clockwise; less than a turn away."""
    segments: Count
    """Number of chords N."""
    supports: EndSupports = EndSupports()
    """Supports of the first and last point."""


class Ring(_Section):
    """A closed ring of `segments` equal chords (N points, N springs, N rotational springs).

    As scenarios/ring.yaml: chord l = 2 R sin(π / N), k = EA / l, kr = EI / l, every rest
    angle 2π / N (the natural curvature) with correct_angle, so the closing joint, which
    measures the extra whole turn of the loop, stays at rest.
    """

    type: Literal["ring"]
    centre: Pair
    """Centre [x, y] (m)."""
    radius: Positive
    """Radius (m)."""
    segments: Annotated[Count, AfterValidator(_at_least_3)]
    """Number of chords N (>= 3)."""
    start_angle: Num = 0.0
    """Angle of point 0 (rad); the points go counter-clockwise."""


class Member(StrictModel):
    """A straight member of a frame between two nodes."""

    from_: StrictStr = Field(alias="from")
    """Start node (a key of `nodes`)."""
    to: StrictStr
    """End node."""
    name: Optional[Name] = None
    """Name in the ids ('<frame>.<member>.<k>'); default 'm<index>'."""
    segments: Optional[Count] = None
    """Segments; default the frame's `segments`."""
    EA: Optional[Positive] = None
    """Axial stiffness (N); default the frame's."""
    EI: Optional[NonNegative] = None
    """Bending stiffness (N·m²); default the frame's."""
    mass_per_length: Optional[NonNegative] = None
    """Mass per length (kg/m); default the frame's."""


class Frame(_Generator):
    """Beams (members) joined at shared named nodes.

    Each member is a beam (k = EA / l, kr = EI / l inside it, lumped masses). At a rigid
    node the member ends are joined pairwise by rotational springs: with k_i = 2 EI_i / l_i
    the stiffness of the half segment of member i next to the node, the pair (i, j) gets
    kr = k_i k_j / Σ k (the exact elimination of the node's rotation, a star–mesh
    transform; for two members the two half segments in series, kr = EI / l for a straight
    continuation). A hinged node has none. A clamped node gets a fixed ghost point (in the
    widest gap between its members) and a clamp joint k_i to each member.
    """

    type: Literal["frame"]
    nodes: Annotated[dict[Name, Pair], Field(min_length=2)]
    """Named nodes {A: [x, y], …} (m)."""
    members: Annotated[list[Member], Field(min_length=1)]
    """Members [{from: A, to: B, segments, EA, EI, mass_per_length}, …]."""
    segments: Optional[Count] = None
    """Default segments of a member."""
    EA: Optional[Positive] = None
    """Default axial stiffness of a member (N)."""
    EI: Optional[NonNegative] = None
    """Default bending stiffness of a member (N·m²)."""
    mass_per_length: Optional[NonNegative] = None
    """Default mass per length of a member (kg/m)."""
    point_mass: NonNegative = 0.0
    """Extra mass added to every generated point (kg)."""
    joints: Literal["rigid", "hinged"] = "rigid"
    """rigid: rotational springs across every node between its members; hinged: none."""
    hinges: list[StrictStr] = []
    """Nodes that are hinged even though `joints` is rigid."""
    supports: dict[StrictStr, SupportKind] = {}
    """Supports of nodes: {A: clamped, D: pinned}."""


class Notch(StrictModel):
    """A rectangle cut out of a lattice: every cell that overlaps it is removed (a slit of
    zero width removes the cells it passes through)."""

    x: Pair
    """[x_min, x_max] (m)."""
    y: Pair
    """[y_min, y_max] (m)."""

    @model_validator(mode="after")
    def _ordered(self):
        for axis, (a, b) in (("x", self.x), ("y", self.y)):
            if b < a:
                raise ValueError(f"{axis}: [{a:g}, {b:g}] must be [min, max]")
        return self


class Hole(StrictModel):
    """A circular hole in a lattice: the cells whose centroid is inside it are removed."""

    centre: Pair
    """Centre [x, y] (m)."""
    radius: Positive
    """Radius (m)."""


class StrengthScatter(StrictModel):
    """A random factor of mean 1 on the limit fields of each spring's law (those it has of
    tension_limit, compression_limit, limit, strength, tension_strength,
    compression_strength, yield_force; a softening law's fracture_energy by the factor
    squared, so that its whole curve scales).

    weibull: W / Γ(1 + 1/m), W Weibull of modulus m; normal: 1 + cov·N(0, 1), drawn again
    where ≤ 0; uniform: uniform on [1 − √3 cov, 1 + √3 cov].
    """

    distribution: Literal["weibull", "normal", "uniform"]
    """The distribution of the factor."""
    modulus: Optional[Positive] = None
    """Weibull modulus m (weibull only)."""
    cov: Optional[Positive] = None
    """Coefficient of variation (normal and uniform; uniform needs cov < 1/√3)."""
    seed: StrictInt = 0
    """Seed: the same seed gives the same factors."""

    @model_validator(mode="after")
    def _parameters(self):
        if self.distribution == "weibull":
            if self.modulus is None or self.cov is not None:
                raise ValueError("weibull takes 'modulus' (and no cov)")
        else:
            if self.cov is None or self.modulus is not None:
                raise ValueError(f"{self.distribution} takes 'cov' (and no modulus)")
            if self.distribution == "uniform" and not math.sqrt(3) * self.cov < 1:
                raise ValueError(f"uniform: cov {self.cov:g} must be below 1/√3 = 0.577 (factors stay > 0)")
        return self


class _Continuum(_Generator):
    origin: Pair = [0.0, 0.0]
    """Lower left corner [x, y] of the block (m)."""
    size: Annotated[list[Positive], Field(min_length=2, max_length=2)]
    """[Lx, Ly] (m)."""
    young_modulus: Positive
    """Young's modulus E (Pa) of the plane-stress material the springs stand for."""
    poisson_ratio: Optional[Num] = None
    """Only 1/3 is possible (see above); give it to state it, leave it out otherwise."""
    density: Positive
    """Density ρ (kg/m³): a cell of area A gives ρ·t·A to its corners in equal shares."""
    thickness: Positive = 1.0
    """Thickness t (m)."""
    notches: list[Notch] = []
    """Rectangles (or slits) cut out."""
    holes: list[Hole] = []
    """Circular holes."""
    function: Optional[LawRef] = None
    """Law of every spring instead of the linear one (a name from `functions` or inline); its
    stiffness k is set per spring from young_modulus (given or not)."""
    strength_scatter: Optional[StrengthScatter] = None
    """Random factors on the limit fields of the springs' law, one per spring."""


class Lattice(_Continuum):
    """A regular block of springs standing for an isotropic plane-stress material.

    Strain energy of a central-force lattice: C_ijkl = (1 / A t) Σ k L² n_i n_j n_k n_l over
    the bonds of one cell (area A). square (side a, springs on the sides and both
    diagonals): C11 = (k_s + k_d) / t, C12 = C66 = k_d / t; isotropic only if
    C66 = (C11 − C12) / 2, i.e. k_s = 2 k_d, which gives ν = C12 / C11 = 1/3 and
    E = C11 − C12² / C11 = 8 k_d / (3 t): k_d = 3 E t / 8, k_s = 3 E t / 4. triangular
    (equilateral, side a, rows a√3/2 apart): C11 = 3√3 k / (4t), C12 = C66 = √3 k / (4t):
    ν = 1/3, E = 2 k / (√3 t): k = √3 E t / 2. Central forces obey the Cauchy relation
    C12 = C66, so no other ν is possible (plane strain would give 1/4).
    Each cell adds its share to its edges (square: k_s / 2 per side, k_d per diagonal;
    triangle: k / 2 per side), so a side on the block's boundary has half the stiffness of
    an interior one, and every cell stores exactly the continuum's energy for any uniform
    strain: a block is exact under uniform stress, with no boundary layer.
    """

    type: Literal["lattice"]
    spacing: Optional[Positive] = None
    """Cell side a (m); size must hold a whole number of cells (triangular: of columns;
    its rows are rounded)."""
    cells: Optional[Annotated[list[Count], Field(min_length=2, max_length=2)]] = None
    """Alternatively [nx, ny]: cells along x and y (square: the cells must come out square;
    triangular: ny rows of triangles, the height is ny·a√3/2)."""
    pattern: Literal["square", "triangular"] = "square"
    """square (with both diagonals) or triangular (equilateral)."""

    @model_validator(mode="after")
    def _spacing_or_cells(self):
        if (self.spacing is None) == (self.cells is None):
            raise ValueError("give exactly one of 'spacing' (the cell side) or 'cells' ([nx, ny])")
        return self


class RandomLattice(_Continuum):
    """Random points in a block, joined by the edges of their Delaunay triangulation.

    Points: the block's boundary at about `spacing`, the boundaries of wide notches and of
    holes, then either a Poisson-disk sample of minimum distance `spacing` (random
    sequential adsorption of 10 A / spacing² uniform candidates) or a jittered triangular grid.
    Triangles (scipy.spatial.Delaunay) that overlap a notch or have their centroid in a
    hole are removed. Each triangle T adds k = E t A_T / L_e² to each of its edges e and
    ρ t A_T / 3 to each of its corners. This is exact for every uniform strain when the
    triangles are equilateral (it is the triangular lattice's k = √3 E t / 2) and exact for
    a uniform dilation in any triangle; for the distorted triangles of a random mesh E and
    ν deviate by a few per cent (the network is central-force: ν ≈ 1/3).
    """

    type: Literal["random_lattice"]
    spacing: Positive
    """Minimum distance (poisson_disk) or grid spacing (jittered_grid) of the points (m)."""
    method: Literal["poisson_disk", "jittered_grid"] = "poisson_disk"
    """How the interior points are drawn: poisson_disk, or jittered_grid (a triangular grid of
    side about `spacing`, each point moved at random; jitter 0 is the triangular lattice)."""
    jitter: Annotated[NonNegative, AfterValidator(_at_most_half)] = 0.3
    """jittered_grid: each point moves by up to ± jitter·spacing/2 in x and y (<= 0.5)."""
    seed: StrictInt = 0
    """Seed of the points: the same seed gives the same lattice."""


_GENERATOR_TYPES = {"beam": Beam, "polyline": Polyline, "arc": Arc, "ring": Ring, "frame": Frame,
                    "lattice": Lattice, "random_lattice": RandomLattice}


class Generator(RootModel[Annotated[Union[Beam, Polyline, Arc, Ring, Frame, Lattice, RandomLattice],
                                    Field(discriminator="type")]]):
    """A structure written as a few numbers, expanded into points, springs and rotational
    springs before validation: beam, polyline, arc, ring, frame, lattice, random_lattice
    (docs/generators.md)."""


# --- what a generator builds -----------------------------------------------------------

class _GenError(Exception):
    def __init__(self, where: tuple, message: str):
        super().__init__(message)
        self.where, self.message = where, message


@dataclass
class _Built:
    points: list[dict] = field(default_factory=list)
    springs: list[dict] = field(default_factory=list)
    rotational: list[dict] = field(default_factory=list)
    selections: dict[str, list[str]] = field(default_factory=dict)
    ghosts: set[str] = field(default_factory=set)
    lines: dict[str, list[tuple[str, str, float]]] = field(default_factory=dict)
    """The segments (point, point, initial length) of each beam-like line a line_load can act
    along: chains, rings, frames and their members."""

    def point(self, pid: str, x: float, y: float, mass: float, fixed=()) -> str:
        entry = {"id": pid, "x": float(x), "y": float(y), "mass": float(mass)}
        if fixed:
            entry["fixed"] = list(fixed)
        self.points.append(entry)
        return pid

    def spring(self, sid: str, a: str, b: str, law: dict) -> str:
        self.springs.append({"id": sid, "points": [a, b], "function": law})
        return sid

    def rotational_spring(self, rid: str, s1: str, s2: str, kr: float, **extra) -> None:
        self.rotational.append({"id": rid, "springs": [s1, s2], "function": _linear(kr), **extra})

    def fix(self, pid: str, variables) -> None:
        for entry in self.points:
            if entry["id"] == pid:
                fixed = entry.setdefault("fixed", [])
                fixed.extend(v for v in variables if v not in fixed)
                if not fixed:
                    del entry["fixed"]
                return


def _linear(k: float) -> dict:
    return {"type": "linear", "k": float(k)}


def _series(k1: float, k2: float) -> float:
    return k1 * k2 / (k1 + k2) if k1 > 0 and k2 > 0 else 0.0


# --- chains: beam, polyline, arc ---------------------------------------------------------

def _chain(b: _Built, name: str, coords: list[tuple[float, float]], lengths: list[float], gen,
           supports) -> list[str]:
    """Points, springs and joints of an open chain through `coords` (segment lengths given:
    the nominal ones, so that a straight beam is exact to the last bit)."""
    n = len(coords) - 1
    EA, EI, mu = gen.EA, gen.EI, gen.mass_per_length
    ids = [f"{name}.{k}" for k in range(n + 1)]
    masses = [mu * ((lengths[k - 1] if k > 0 else 0.0) + (lengths[k] if k < n else 0.0)) / 2 + gen.point_mass
              for k in range(n + 1)]
    kinds = (supports.start, supports.end)
    if "clamped" in kinds and EI == 0:
        raise _GenError(("supports",), "a clamped end needs EI > 0 (it holds the rotation through a joint)")
    ghost_start = ghost_end = None
    if kinds[0] == "clamped":
        (x0, y0), (x1, y1) = coords[0], coords[1]
        ghost_start = b.point(f"{name}.start.clamp", x0 - (x1 - x0), y0 - (y1 - y0), masses[0], ["x", "y"])
    for k in range(n + 1):
        b.point(ids[k], *coords[k], masses[k])
    if kinds[1] == "clamped":
        (x0, y0), (x1, y1) = coords[-2], coords[-1]
        ghost_end = b.point(f"{name}.end.clamp", x1 + (x1 - x0), y1 + (y1 - y0), masses[-1], ["x", "y"])
    springs = []
    if ghost_start is not None:
        b.spring(f"{name}.start.clamp.s", ghost_start, ids[0], _linear(EA / lengths[0]))
    for k in range(n):
        springs.append(b.spring(f"{name}.s{k}", ids[k], ids[k + 1], _linear(EA / lengths[k])))
    if ghost_end is not None:
        b.spring(f"{name}.end.clamp.s", ids[-1], ghost_end, _linear(EA / lengths[-1]))
    if EI > 0:
        if ghost_start is not None:
            b.rotational_spring(f"{name}.start.clamp.r0", f"{name}.start.clamp.s", springs[0],
                                2 * EI / lengths[0])
        for k in range(1, n):
            l1, l2 = lengths[k - 1], lengths[k]
            kr = EI / l1 if l1 == l2 else _series(2 * EI / l1, 2 * EI / l2)
            b.rotational_spring(f"{name}.r{k}", springs[k - 1], springs[k], kr)
        if ghost_end is not None:
            b.rotational_spring(f"{name}.end.clamp.r0", springs[-1], f"{name}.end.clamp.s", 2 * EI / lengths[-1])
    for where, kind, pid in (("start", kinds[0], ids[0]), ("end", kinds[1], ids[-1])):
        b.fix(pid, _SUPPORT_FIXES[kind])
    b.ghosts.update(g for g in (ghost_start, ghost_end) if g is not None)
    b.selections[name] = list(ids)
    b.selections[f"{name}.start"] = [ids[0]]
    b.selections[f"{name}.end"] = [ids[-1]]
    b.lines[name] = [(ids[k], ids[k + 1], lengths[k]) for k in range(n)]
    return ids


def _straight(start, end, n) -> tuple[list[tuple[float, float]], float]:
    dx, dy = (end[0] - start[0]) / n, (end[1] - start[1]) / n
    return [(start[0] + k * dx, start[1] + k * dy) for k in range(n + 1)], math.hypot(end[0] - start[0],
                                                                                      end[1] - start[1]) / n


def _build_beam(gen: Beam) -> _Built:
    if gen.start == gen.end:
        raise _GenError(("end",), "start and end coincide: a beam needs a length")
    coords, l = _straight(gen.start, gen.end, gen.segments)
    b = _Built()
    _chain(b, gen.name, coords, [l] * gen.segments, gen, gen.supports)
    return b


def _build_polyline(gen: Polyline) -> _Built:
    parts = len(gen.vertices) - 1
    counts = gen.segments if isinstance(gen.segments, list) else [gen.segments] * parts
    if len(counts) != parts:
        raise _GenError(("segments",), f"{len(counts)} counts for {parts} straight parts: give one count, "
                                       f"or one per part")
    coords, lengths, vertex_index = [tuple(gen.vertices[0])], [], [0]
    for i in range(parts):
        a, c = gen.vertices[i], gen.vertices[i + 1]
        if a == c:
            raise _GenError(("vertices", i + 1), f"vertex {i + 1} coincides with vertex {i}")
        part, l = _straight(a, c, counts[i])
        coords.extend(part[1:])
        lengths.extend([l] * counts[i])
        vertex_index.append(len(coords) - 1)
    if sum(counts) > MAX_COUNT:
        raise _GenError(("segments",), f"{sum(counts):,} segments in all, more than {MAX_COUNT:,}")
    b = _Built()
    ids = _chain(b, gen.name, coords, lengths, gen, gen.supports)
    for v, k in enumerate(vertex_index):
        b.selections[f"{gen.name}.v{v}"] = [ids[k]]
    return b


def _build_arc(gen: Arc) -> _Built:
    sweep = gen.end_angle - gen.start_angle
    if sweep == 0:
        raise _GenError(("end_angle",), "end_angle equals start_angle: the arc has no length")
    if abs(sweep) >= 2 * math.pi:
        raise _GenError(("end_angle",), f"the arc spans {abs(sweep):g} rad, a whole turn or more: "
                                        "use a ring for a closed loop")
    n, (cx, cy), r = gen.segments, gen.centre, gen.radius
    angles = [gen.start_angle + sweep * k / n for k in range(n + 1)]
    coords = [(cx + r * math.cos(t), cy + r * math.sin(t)) for t in angles]
    chord = 2 * r * abs(math.sin(sweep / (2 * n)))
    b = _Built()
    _chain(b, gen.name, coords, [chord] * n, gen, gen.supports)
    return b


def _build_ring(gen: Ring) -> _Built:
    n, (cx, cy), r = gen.segments, gen.centre, gen.radius
    l = 2 * r * math.sin(math.pi / n)
    mass = gen.mass_per_length * l + gen.point_mass
    b = _Built()
    ids = [b.point(f"{gen.name}.{k}", cx + r * math.cos(gen.start_angle + 2 * math.pi * k / n),
                   cy + r * math.sin(gen.start_angle + 2 * math.pi * k / n), mass) for k in range(n)]
    springs = [b.spring(f"{gen.name}.s{k}", ids[k], ids[(k + 1) % n], _linear(gen.EA / l)) for k in range(n)]
    if gen.EI > 0:
        for k in list(range(1, n)) + [0]:
            b.rotational_spring(f"{gen.name}.r{k}", springs[k - 1], springs[k], gen.EI / l,
                                rest_angle=2 * math.pi / n, correct_angle=True)
    b.selections[gen.name] = list(ids)
    b.lines[gen.name] = [(ids[k], ids[(k + 1) % n], l) for k in range(n)]
    return b


# --- frames ----------------------------------------------------------------------------------

def _build_frame(gen: Frame) -> _Built:
    nodes = gen.nodes
    b = _Built()
    name = gen.name
    members = []
    seen_pairs: dict[frozenset, int] = {}
    member_names: set[str] = set()
    for i, m in enumerate(gen.members):
        for key, node in (("from", m.from_), ("to", m.to)):
            if node not in nodes:
                raise _GenError(("members", i, key), f"unknown node '{node}' (nodes: {', '.join(nodes)})")
        if m.from_ == m.to:
            raise _GenError(("members", i), f"a member joins two different nodes, not '{m.from_}' twice")
        pair = frozenset((m.from_, m.to))
        if pair in seen_pairs:
            raise _GenError(("members", i), f"members[{seen_pairs[pair]}] already joins '{m.from_}' and '{m.to}'")
        seen_pairs[pair] = i
        props = {}
        for key in ("segments", "EA", "EI", "mass_per_length"):
            value = getattr(m, key)
            props[key] = value if value is not None else getattr(gen, key)
            if props[key] is None:
                raise _GenError(("members", i), f"missing '{key}': give it here or for the whole frame")
        mname = m.name or f"m{i}"
        if mname in nodes or mname in member_names:
            raise _GenError(("members", i, "name"), f"member name '{mname}' is taken (by a node or a member)")
        member_names.add(mname)
        if props["mass_per_length"] == 0 and gen.point_mass == 0:
            raise _GenError(("members", i), "the points need a mass: give mass_per_length > 0 or point_mass > 0")
        members.append((mname, m.from_, m.to, props))
    for node in gen.hinges:
        if node not in nodes:
            raise _GenError(("hinges",), f"unknown node '{node}' (nodes: {', '.join(nodes)})")
    for node in gen.supports:
        if node not in nodes:
            raise _GenError(("supports", node), f"unknown node '{node}' (nodes: {', '.join(nodes)})")
    if sum(p["segments"] for *_, p in members) > MAX_COUNT:
        raise _GenError(("members",), f"more than {MAX_COUNT:,} segments in all")

    node_mass = {node: gen.point_mass for node in nodes}
    ends: dict[str, list[tuple[str, float, float, tuple[float, float], float]]] = {node: [] for node in nodes}
    node_points = {node: f"{name}.{node}" for node in nodes}
    plans = []
    for mname, a, c, props in members:
        n = props["segments"]
        coords, l = _straight(nodes[a], nodes[c], n)
        if l == 0:
            raise _GenError(("nodes", c), f"nodes '{a}' and '{c}' coincide")
        mu = props["mass_per_length"]
        node_mass[a] += mu * l / 2
        node_mass[c] += mu * l / 2
        plans.append((mname, a, c, props, coords, l))
    for node, (x, y) in nodes.items():
        if not any(a == node or c == node for _, a, c, *_ in plans):
            raise _GenError(("nodes", node), f"node '{node}' is not joined by any member")
        b.point(node_points[node], x, y, node_mass[node], _SUPPORT_FIXES[gen.supports.get(node, "free")])
    for mname, a, c, props, coords, l in plans:
        n, EA, EI, mu = props["segments"], props["EA"], props["EI"], props["mass_per_length"]
        ids = [node_points[a]] + [f"{name}.{mname}.{k}" for k in range(1, n)] + [node_points[c]]
        for k in range(1, n):
            b.point(ids[k], *coords[k], mu * l + gen.point_mass)
        springs = [b.spring(f"{name}.{mname}.s{k}", ids[k], ids[k + 1], _linear(EA / l)) for k in range(n)]
        if EI > 0:
            for k in range(1, n):
                b.rotational_spring(f"{name}.{mname}.r{k}", springs[k - 1], springs[k], EI / l)
        direction = ((coords[1][0] - coords[0][0]) / l, (coords[1][1] - coords[0][1]) / l)
        ends[a].append((springs[0], 2 * EI / l, EA / l, direction, l))
        ends[c].append((springs[-1], 2 * EI / l, EA / l, (-direction[0], -direction[1]), l))
        b.selections[f"{name}.{mname}"] = list(ids)
        b.lines[f"{name}.{mname}"] = [(ids[k], ids[k + 1], l) for k in range(n)]
    for node in nodes:
        here = ends[node]
        if gen.supports.get(node) == "clamped":
            if not any(k > 0 for _, k, *_ in here):
                raise _GenError(("supports", node), f"a clamped node needs a member with EI > 0 at '{node}'")
            angles = sorted(math.atan2(d[1], d[0]) for *_, d, _ in here)
            gaps = [((angles[(q + 1) % len(angles)] - angles[q]) % (2 * math.pi)) or 2 * math.pi
                    for q in range(len(angles))]
            q = max(range(len(gaps)), key=gaps.__getitem__)
            bisector = angles[q] + gaps[q] / 2
            length = min(l for *_, l in here)
            x, y = nodes[node]
            ghost = b.point(f"{name}.{node}.clamp", x + length * math.cos(bisector), y + length * math.sin(bisector),
                            node_mass[node], ["x", "y"])
            b.ghosts.add(ghost)
            ghost_spring = b.spring(f"{name}.{node}.clamp.s", ghost, node_points[node],
                                    _linear(max(ka for _, _, ka, _, _ in here)))
            for q, (spring, k, *_rest) in enumerate(here):
                if k > 0:
                    b.rotational_spring(f"{name}.{node}.clamp.r{q}", ghost_spring, spring, k)
        elif gen.joints == "rigid" and node not in gen.hinges and len(here) >= 2:
            total = sum(k for _, k, *_ in here)
            q = 0
            for i in range(len(here)):
                for j in range(i + 1, len(here)):
                    ki, kj = here[i][1], here[j][1]
                    if ki > 0 and kj > 0:
                        b.rotational_spring(f"{name}.{node}.r{q}", here[i][0], here[j][0], ki * kj / total)
                        q += 1
        b.selections[f"{name}.{node}"] = [node_points[node]]
    b.selections[name] = [p["id"] for p in b.points if p["id"] not in b.ghosts]
    b.lines[name] = [segment for member, *_ in members for segment in b.lines[f"{name}.{member}"]]
    return b


# --- lattices ----------------------------------------------------------------------------------

def _check_nu(gen, lattice: str) -> None:
    if gen.poisson_ratio is not None and abs(gen.poisson_ratio - ISOTROPIC_NU) > NU_TOLERANCE:
        raise _GenError(("poisson_ratio",), f"{gen.poisson_ratio:g} is not possible: {lattice} is isotropic only "
                                            "with poisson_ratio = 1/3 (plane stress; central-force springs obey the "
                                            "Cauchy relation C12 = C66); give 1/3 or leave poisson_ratio out")


def _overlap(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether the open interiors of two convex polygons intersect (a polygon of zero area,
    a slit, counts by its relative interior): no separating axis, touching separates."""
    axes = [np.array([1.0, 0.0]), np.array([0.0, 1.0])]
    for poly in (a, b):
        edges = np.roll(poly, -1, axis=0) - poly
        for ex, ey in edges:
            if ex or ey:
                axes.append(np.array([-ey, ex]))
    with np.errstate(over="ignore", invalid="ignore"):  # absurd coordinates (1e308) overflow: no crash
        for axis in axes:
            pa, pb = a @ axis, b @ axis
            scale = 1e-12 * max(1.0, float(np.abs(pa).max()), float(np.abs(pb).max()))
            if pa.max() <= pb.min() + scale or pb.max() <= pa.min() + scale:
                return False
    return True


def _rectangle(x: tuple, y: tuple) -> np.ndarray:
    return np.array([[x[0], y[0]], [x[1], y[0]], [x[1], y[1]], [x[0], y[1]]], dtype=float)


def _overlapping(polygons: np.ndarray, shape: np.ndarray) -> np.ndarray:
    """Which of the polygons (an array n × corners × 2) overlap the convex `shape`: a
    bounding-box test for all, the separating-axis test for those that pass it."""
    lo, hi = shape.min(axis=0), shape.max(axis=0)
    near = np.flatnonzero((polygons[:, :, 0].max(axis=1) > lo[0]) & (polygons[:, :, 0].min(axis=1) < hi[0])
                          & (polygons[:, :, 1].max(axis=1) > lo[1]) & (polygons[:, :, 1].min(axis=1) < hi[1]))
    hit = np.zeros(len(polygons), dtype=bool)
    hit[near] = [_overlap(polygons[c], shape) for c in near]
    return hit


def _remove_cells(gen, cells: list[tuple], corners: dict, block: np.ndarray) -> np.ndarray:
    """Active flag of each cell after the notches and holes; checks each removes something."""
    active = np.ones(len(cells), dtype=bool)
    polygons = np.array([[corners[c] for c in cell] for cell in cells], dtype=float)
    for n, notch in enumerate(gen.notches):
        shape = _rectangle(notch.x, notch.y)
        if not _overlap(shape, block):
            raise _GenError(("notches", n), f"the notch x {notch.x[0]:g}..{notch.x[1]:g}, y {notch.y[0]:g}.."
                                            f"{notch.y[1]:g} lies outside the block (x {block[0, 0]:g}.."
                                            f"{block[1, 0]:g}, y {block[0, 1]:g}..{block[2, 1]:g})")
        hit = _overlapping(polygons, shape)
        if not hit.any():
            raise _GenError(("notches", n), "the notch removes no cell (it lies on the lines between cells): "
                                            "widen it or move it off the grid lines")
        active &= ~hit
    centroids = polygons.mean(axis=1)
    for n, hole in enumerate(gen.holes):
        (cx, cy), r = hole.centre, hole.radius
        inside = np.hypot(centroids[:, 0] - cx, centroids[:, 1] - cy) < r
        if not inside.any():
            far = (cx + r < block[0, 0] or cx - r > block[1, 0] or cy + r < block[0, 1] or cy - r > block[2, 1])
            raise _GenError(("holes", n), "the hole lies outside the block" if far else
                            "the hole removes no cell (no cell centroid lies inside it): enlarge it")
        active &= ~inside
    if not active.any():
        raise _GenError(("notches",), "the notches and holes remove every cell")
    return active


def _check_cells(count: float) -> None:
    """A spacing so small that the block would have more cells along a side than allowed
    (or infinitely many: a spacing of 5e-324) is an error before anything is rounded."""
    if not count <= MAX_COUNT:
        shown = f"{count:.3g}" if math.isfinite(count) else "infinitely many"
        raise _GenError(("spacing",), f"{shown} cells along a side: at most {MAX_COUNT:,}")


def _lattice_grid(gen: Lattice) -> tuple[float, int, int]:
    (Lx, Ly) = gen.size
    if gen.pattern == "square":
        if gen.spacing is not None:
            a = gen.spacing
            counts = []
            for axis, L in (("x", Lx), ("y", Ly)):
                c = L / a
                _check_cells(c)
                if abs(c - round(c)) > 1e-6 * max(1.0, c) or round(c) < 1:
                    raise _GenError(("spacing",), f"size {L:g} along {axis} is {c:g} cells of {a:g}, not a whole "
                                                  "number: adjust size or spacing, or give cells: [nx, ny]")
                counts.append(int(round(c)))
            if max(counts) > MAX_COUNT:
                raise _GenError(("spacing",), f"{counts[0]:,} x {counts[1]:,} cells: at most {MAX_COUNT:,} along a side")
            return a, counts[0], counts[1]
        nx, ny = gen.cells
        a, ay = Lx / nx, Ly / ny
        if abs(a - ay) > 1e-9 * a:
            raise _GenError(("cells",), f"cells of {a:g} x {ay:g}: a square lattice needs square cells "
                                        "(size[0] / cells[0] = size[1] / cells[1]); rectangular cells are anisotropic")
        return a, nx, ny
    if gen.spacing is not None:
        a = gen.spacing
        c = Lx / a
        _check_cells(c)
        _check_cells(Ly / (a * math.sqrt(3) / 2))
        if abs(c - round(c)) > 1e-6 * max(1.0, c) or round(c) < 1:
            raise _GenError(("spacing",), f"size {Lx:g} along x is {c:g} triangles of side {a:g}, not a whole "
                                          "number: adjust size[0] or spacing, or give cells: [nx, ny]")
        nx = int(round(c))
        ny = max(1, int(round(Ly / (a * math.sqrt(3) / 2))))
    else:
        nx, ny = gen.cells
        a = Lx / nx
    if nx > MAX_COUNT or ny > MAX_COUNT:
        raise _GenError(("spacing",) if gen.spacing is not None else ("cells",),
                        f"{nx:,} x {ny:,} cells: at most {MAX_COUNT:,} along a side")
    if nx < 2 and ny > 1:
        raise _GenError(("spacing",) if gen.spacing is not None else ("cells",),
                        "a triangular lattice of more than one row needs at least 2 triangles along x")
    return a, nx, ny


def _build_lattice(gen: Lattice, law) -> _Built:
    _check_nu(gen, f"a {gen.pattern} central-force lattice")
    a, nx, ny = _lattice_grid(gen)
    if (nx + 1) * (ny + 1) > MAX_POINTS:
        raise _GenError(("size",), f"about {(nx + 1) * (ny + 1):,} points, more than {MAX_POINTS:,}")
    x0, y0 = gen.origin
    E, t, rho = gen.young_modulus, gen.thickness, gen.density
    corners: dict[tuple[int, int], tuple[float, float]] = {}
    cells: list[tuple] = []
    edges_of_cell = []
    if gen.pattern == "square":
        k_side, k_diag = 3 * E * t / 4, 3 * E * t / 8
        for j in range(ny + 1):
            for i in range(nx + 1):
                corners[(i, j)] = (x0 + i * a, y0 + j * a)
        for j in range(ny):
            for i in range(nx):
                c = ((i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1))
                cells.append(c)
                edges_of_cell.append([(c[0], c[1], k_side / 2), (c[3], c[2], k_side / 2), (c[0], c[3], k_side / 2),
                                      (c[1], c[2], k_side / 2), (c[0], c[2], k_diag), (c[1], c[3], k_diag)])
        height = ny * a
    else:
        k = math.sqrt(3) * E * t / 2
        h = a * math.sqrt(3) / 2
        for j in range(ny + 1):
            odd = j % 2
            for i in range(nx + 1 - odd):
                corners[(i, j)] = (x0 + (i + 0.5 * odd) * a, y0 + j * h)
        for j in range(ny):
            if j % 2 == 0:  # even row j (nx + 1 points) below odd row j + 1 (nx points)
                tris = [((i, j), (i + 1, j), (i, j + 1)) for i in range(nx)]
                tris += [((i, j + 1), (i + 1, j + 1), (i + 1, j)) for i in range(nx - 1)]
            else:  # odd row j below even row j + 1
                tris = [((i, j), (i + 1, j), (i + 1, j + 1)) for i in range(nx - 1)]
                tris += [((i, j + 1), (i + 1, j + 1), (i, j)) for i in range(nx)]
            tris.sort(key=lambda tri: sum(corners[c][0] for c in tri))
            for tri in tris:
                cells.append(tri)
                edges_of_cell.append([(tri[0], tri[1], k / 2), (tri[1], tri[2], k / 2), (tri[2], tri[0], k / 2)])
        height = ny * h
    block = _rectangle((x0, x0 + nx * a), (y0, y0 + height))
    active = _remove_cells(gen, cells, corners, block)
    stiffness: dict[frozenset, list] = {}
    mass: dict[tuple, float] = {}
    for cell, edges, on in zip(cells, edges_of_cell, active):
        if not on:
            continue
        poly = np.array([corners[c] for c in cell])
        area = 0.5 * abs(float(np.dot(poly[:, 0], np.roll(poly[:, 1], -1)) - np.dot(poly[:, 1], np.roll(poly[:, 0], -1))))
        for c in cell:
            mass[c] = mass.get(c, 0.0) + rho * t * area / len(cell)
        for p, q, kk in edges:
            key = frozenset((p, q))
            if key in stiffness:
                stiffness[key][2] += kk
            else:
                stiffness[key] = [p, q, kk]
    b = _Built()
    name = gen.name
    pid = {c: f"{name}.{c[0]}.{c[1]}" for c in corners}
    kept = sorted(mass, key=lambda c: (c[1], c[0]))
    for c in kept:
        b.point(pid[c], *corners[c], mass[c])
    pairs = [(pid[p], pid[q], kk) for p, q, kk in stiffness.values()]
    _lattice_springs(b, gen, name, pairs, law)
    rows = {}
    for c in kept:
        rows.setdefault(c[1], []).append(c)
    xs = [corners[c][0] for c in kept]
    tol = 1e-9 * max(1.0, abs(a) * (nx + 1))
    b.selections[name] = [pid[c] for c in kept]
    b.selections[f"{name}.bottom"] = [pid[c] for c in rows.get(0, [])]
    b.selections[f"{name}.top"] = [pid[c] for c in rows.get(ny, [])]
    left_edge = x0 + (0.5 * a if gen.pattern == "triangular" else 0.0)
    right_edge = x0 + nx * a - (0.5 * a if gen.pattern == "triangular" else 0.0)
    b.selections[f"{name}.left"] = [pid[c] for c, x in zip(kept, xs) if x <= left_edge + tol]
    b.selections[f"{name}.right"] = [pid[c] for c, x in zip(kept, xs) if x >= right_edge - tol]
    _corner_selections(b, name, [corners[c] for c in kept], [pid[c] for c in kept], block)
    return b


def _corner_selections(b: _Built, name: str, xy, ids, block: np.ndarray) -> None:
    if not ids:
        return
    xy = np.asarray(xy, dtype=float)
    for label, corner in (("bottom_left", block[0]), ("bottom_right", block[1]), ("top_right", block[2]),
                          ("top_left", block[3])):
        d = np.hypot(xy[:, 0] - corner[0], xy[:, 1] - corner[1])
        b.selections[f"{name}.{label}"] = [ids[int(np.argmin(d))]]


def _law_classes() -> dict[str, type]:
    union = typing.get_args(Law)[0]
    return {typing.get_args(cls.model_fields["type"].annotation)[0]: cls for cls in typing.get_args(union)}


def _lattice_springs(b: _Built, gen, name: str, pairs: list[tuple[str, str, float]], law) -> None:
    """Springs of a lattice: linear k, or the given law with its k set per spring and its
    limit fields scaled by the strength scatter."""
    factors = _scatter(gen.strength_scatter, len(pairs)) if gen.strength_scatter is not None else None
    base = law.model_dump(exclude_none=True) if law is not None else None
    if factors is not None:
        template = base if base is not None else {"type": "linear"}
        present = [f for f in LIMIT_FIELDS if template.get(f) is not None]
        if not present:
            raise _GenError(("strength_scatter",), f"the springs' law ('{template['type']}') has no limit field to "
                                                   f"scatter ({', '.join(LIMIT_FIELDS)}): give a function such as "
                                                   "brittle, softening or plastic")
    checked: set[float] = set()
    adapter = TypeAdapter(Law)
    for s, (p, q, k) in enumerate(pairs):
        if base is None:
            spring_law = _linear(k)
        else:
            spring_law = dict(base)
            spring_law[STIFFNESS_FIELD] = float(k)
            if k not in checked:
                checked.add(k)
                try:
                    adapter.validate_python(spring_law)
                except ValidationError as exc:
                    msg = exc.errors(include_url=False)[0]["msg"].removeprefix("Value error, ")
                    raise _GenError(("function",), f"with the stiffness k = {k:.6g} of spring '{name}.s{s}': {msg}")
            if factors is not None:
                f = float(factors[s])
                for key in LIMIT_FIELDS:
                    if spring_law.get(key) is not None:
                        spring_law[key] = spring_law[key] * f
                if spring_law.get("type") == "softening" and "fracture_energy" in spring_law:
                    spring_law["fracture_energy"] = spring_law["fracture_energy"] * f * f
        b.spring(f"{name}.s{s}", p, q, spring_law)


def _scatter(scatter: StrengthScatter, n: int) -> np.ndarray:
    rng = np.random.default_rng(scatter.seed)
    if scatter.distribution == "weibull":
        m = scatter.modulus
        return rng.weibull(m, n) / math.gamma(1 + 1 / m)
    if scatter.distribution == "uniform":
        w = math.sqrt(3) * scatter.cov
        return rng.uniform(1 - w, 1 + w, n)
    factors = 1 + scatter.cov * rng.standard_normal(n)
    for _ in range(1000):
        bad = factors <= 0
        if not bad.any():
            break
        factors[bad] = 1 + scatter.cov * rng.standard_normal(int(bad.sum()))
    return np.maximum(factors, 1e-12)


# --- random lattices ---------------------------------------------------------------------

def _subdivide(p, q, r) -> list[tuple[float, float]]:
    """Points from p to q (p included, q not) at a spacing of at most r."""
    length = math.hypot(q[0] - p[0], q[1] - p[1])
    n = max(1, math.ceil(length / r - 1e-9))
    return [(p[0] + (q[0] - p[0]) * k / n, p[1] + (q[1] - p[1]) * k / n) for k in range(n)]


def _build_random_lattice(gen: RandomLattice, law) -> _Built:
    from scipy.spatial import Delaunay, cKDTree

    _check_nu(gen, "a random central-force network")
    (x0, y0), (Lx, Ly), r = gen.origin, gen.size, gen.spacing
    estimate = Lx * Ly / (r * r) * 1.2
    if estimate > MAX_POINTS:
        raise _GenError(("spacing",), f"about {estimate:,.0f} points, more than {MAX_POINTS:,}")
    block = _rectangle((x0, x0 + Lx), (y0, y0 + Ly))
    notches = [_rectangle(n.x, n.y) for n in gen.notches]
    for n, shape in enumerate(notches):
        if not _overlap(shape, block):
            raise _GenError(("notches", n), f"the notch x {gen.notches[n].x[0]:g}..{gen.notches[n].x[1]:g}, "
                                            f"y {gen.notches[n].y[0]:g}..{gen.notches[n].y[1]:g} lies outside the "
                                            f"block (x {x0:g}..{x0 + Lx:g}, y {y0:g}..{y0 + Ly:g})")
    for n, hole in enumerate(gen.holes):
        (cx, cy), rad = hole.centre, hole.radius
        if cx + rad <= x0 or cx - rad >= x0 + Lx or cy + rad <= y0 or cy - rad >= y0 + Ly:
            raise _GenError(("holes", n), "the hole lies outside the block")

    def removed_array(xy: np.ndarray) -> np.ndarray:
        """Points in a (closed) notch or in a hole."""
        out = np.zeros(len(xy), dtype=bool)
        for notch in gen.notches:
            out |= (xy[:, 0] >= notch.x[0]) & (xy[:, 0] <= notch.x[1]) & (xy[:, 1] >= notch.y[0]) \
                & (xy[:, 1] <= notch.y[1])
        for h in gen.holes:
            out |= np.hypot(xy[:, 0] - h.centre[0], xy[:, 1] - h.centre[1]) < h.radius * (1 - 1e-9)
        return out

    def removed(x, y) -> bool:
        """A boundary point strictly inside a notch, or inside a hole."""
        if any(n.x[0] < x < n.x[1] and n.y[0] < y < n.y[1] for n in gen.notches):
            return True
        return any(math.hypot(x - h.centre[0], y - h.centre[1]) < h.radius * (1 - 1e-9) for h in gen.holes)

    def in_block(x, y) -> bool:
        return x0 <= x <= x0 + Lx and y0 <= y <= y0 + Ly

    # boundary points: block corners and notch corners first, then the edges
    seeds: list[tuple[float, float]] = []
    corners = [tuple(c) for c in block]
    edges = [(corners[q], corners[(q + 1) % 4]) for q in range(4)]
    wide = [n for n in gen.notches if n.x[1] - n.x[0] >= r and n.y[1] - n.y[0] >= r]
    for notch in wide:
        rect = [tuple(c) for c in _rectangle(notch.x, notch.y)]
        corners += [c for c in rect if in_block(*c)]
        for q in range(4):
            p, s = rect[q], rect[(q + 1) % 4]
            edges.append((p, s))
    candidates = list(corners)
    for p, s in edges:
        candidates += _subdivide(p, s, r)
    for hole in gen.holes:
        n = max(8, math.ceil(2 * math.pi * hole.radius / r))
        candidates += [(hole.centre[0] + hole.radius * math.cos(2 * math.pi * k / n),
                        hole.centre[1] + hole.radius * math.sin(2 * math.pi * k / n)) for k in range(n)]
    for x, y in candidates:
        if not in_block(x, y) or removed(x, y):
            continue
        if all(math.hypot(x - sx, y - sy) >= 0.5 * r for sx, sy in seeds):
            seeds.append((x, y))
    rng = np.random.default_rng(gen.seed)
    if gen.method == "poisson_disk":
        count = int(10 * Lx * Ly / (r * r)) + 10
        trial = np.column_stack([x0 + Lx * rng.random(count), y0 + Ly * rng.random(count)])
    else:
        nx, ny = max(1, round(Lx / r)), max(1, round(Ly / (r * math.sqrt(3) / 2)))
        ax, ay = Lx / nx, Ly / ny  # a triangular grid (rows shifted by half a spacing), jittered
        rows = [(x0 + (i + 0.5 * (j % 2)) * ax, y0 + j * ay) for j in range(1, ny) for i in range(nx + 1)]
        trial = np.array(rows, dtype=float).reshape(-1, 2)
        trial += rng.uniform(-gen.jitter / 2, gen.jitter / 2, trial.shape) * np.array([ax, ay])
    trial = trial.reshape(-1, 2)
    keep = ~removed_array(trial) & (trial[:, 0] > x0) & (trial[:, 0] < x0 + Lx) & (trial[:, 1] > y0) \
        & (trial[:, 1] < y0 + Ly)
    trial = trial[keep]
    seed_xy = np.array(seeds, dtype=float)
    minimum = r if gen.method == "poisson_disk" else 0.5 * r
    if len(trial):
        alive = np.ones(len(trial), dtype=bool)
        near_seed = cKDTree(seed_xy).query(trial, k=1)[0]
        alive &= near_seed >= minimum
        if gen.method == "poisson_disk":
            tree = cKDTree(trial)
            accepted = []
            for i in range(len(trial)):
                if alive[i]:
                    accepted.append(i)
                    alive[tree.query_ball_point(trial[i], minimum - 1e-12 * minimum)] = False
            trial = trial[accepted]
        else:
            trial = trial[alive]
    xy = np.vstack([seed_xy, trial]) if len(trial) else seed_xy
    tri = Delaunay(xy).simplices
    pa, pb, pc = xy[tri[:, 0]], xy[tri[:, 1]], xy[tri[:, 2]]
    area = 0.5 * np.abs((pb[:, 0] - pa[:, 0]) * (pc[:, 1] - pa[:, 1]) - (pb[:, 1] - pa[:, 1]) * (pc[:, 0] - pa[:, 0]))
    good = area > 1e-9 * r * r
    centroid = (pa + pb + pc) / 3
    for shape in notches:
        good &= ~_overlapping(xy[tri], shape)
    for hole in gen.holes:
        good &= np.hypot(centroid[:, 0] - hole.centre[0], centroid[:, 1] - hole.centre[1]) >= hole.radius
    tri, area = tri[good], area[good]
    if not len(tri):
        raise _GenError(("notches",), "the notches and holes remove every triangle")
    used = np.unique(tri.ravel())
    index = {int(p): n for n, p in enumerate(used)}
    name = gen.name
    ids = [f"{name}.{n}" for n in range(len(used))]
    E, t, rho = gen.young_modulus, gen.thickness, gen.density
    mass = np.zeros(len(xy))
    np.add.at(mass, tri.ravel(), np.repeat(rho * t * area / 3, 3))
    b = _Built()
    for n, p in enumerate(used):
        b.point(ids[n], xy[p, 0], xy[p, 1], mass[p])
    stiffness: dict[tuple[int, int], float] = {}
    for (i, j, k), A in zip(tri, area):
        for p, q in ((i, j), (j, k), (k, i)):
            key = (min(p, q), max(p, q))
            length2 = float(np.sum((xy[p] - xy[q]) ** 2))
            stiffness[key] = stiffness.get(key, 0.0) + E * t * A / length2
    pairs = [(ids[index[p]], ids[index[q]], kk) for (p, q), kk in sorted(stiffness.items())]
    _lattice_springs(b, gen, name, pairs, law)
    kept = xy[used]
    tol = 1e-9 * max(1.0, abs(x0) + Lx, abs(y0) + Ly)
    b.selections[name] = list(ids)
    b.selections[f"{name}.bottom"] = [ids[n] for n in range(len(used)) if kept[n, 1] <= y0 + tol]
    b.selections[f"{name}.top"] = [ids[n] for n in range(len(used)) if kept[n, 1] >= y0 + Ly - tol]
    b.selections[f"{name}.left"] = [ids[n] for n in range(len(used)) if kept[n, 0] <= x0 + tol]
    b.selections[f"{name}.right"] = [ids[n] for n in range(len(used)) if kept[n, 0] >= x0 + Lx - tol]
    _corner_selections(b, name, kept, ids, block)
    return b


_BUILDERS = {"beam": _build_beam, "polyline": _build_polyline, "arc": _build_arc, "ring": _build_ring,
             "frame": _build_frame}


# --- expansion -------------------------------------------------------------------------------

def _problems_of(exc: ValidationError, raw, prefix: tuple) -> list[Problem]:
    from .loader import pydantic_problems

    return [Problem(prefix + p.path, p.message) for p in pydantic_problems(exc, raw)]


def needs_expansion(data: dict) -> bool:
    """Whether the data has anything `expand` rewrites: generators, supports, loads on
    selections or along beams, or a selection where one point belongs."""
    if "generators" in data or "supports" in data:
        return True
    loads, metrics = data.get("loads"), data.get("metrics")
    return (isinstance(loads, list) and any(isinstance(load, dict) and (
        any(key in load for key in ("points", "total_force", "beam", "line_load"))
        or isinstance(load.get("point"), (dict, list))) for load in loads)) or \
        (isinstance(metrics, list) and any(isinstance(m, dict) and isinstance(m.get("at"), (dict, list))
                                           for m in metrics))


def _validate_generator(entry, n: int, data: dict, context: dict) -> tuple[object, list[Problem]]:
    where = ("generators", n)
    if not isinstance(entry, dict):
        return None, [Problem(where, "a generator is a mapping with a 'type' and a 'name'")]
    kind = entry.get("type")
    expected = ", ".join(f"'{t}'" for t in _GENERATOR_TYPES)
    if kind is None:
        return None, [Problem(where, f"missing required key 'type' (one of {expected})")]
    if not isinstance(kind, str) or kind not in _GENERATOR_TYPES:
        return None, [Problem(where + ("type",), f"unknown type {kind!r} (expected one of {expected})")]
    model = _GENERATOR_TYPES[kind]
    raw_function = entry.get("function") if issubclass(model, _Continuum) else None
    body = {key: value for key, value in entry.items() if not (key == "function" and raw_function is not None)}
    try:
        gen = model.model_validate(body, context=context)
    except ValidationError as exc:
        return None, _problems_of(exc, body, where)
    if raw_function is None:
        return (gen, None), []
    law_raw = raw_function
    if isinstance(raw_function, str):
        functions = data.get("functions") if isinstance(data.get("functions"), dict) else {}
        if raw_function not in functions:
            known = ", ".join(functions) or "none defined"
            return None, [Problem(where + ("function",), f"unknown function '{raw_function}' (functions: {known})")]
        law_raw = functions[raw_function]
    if isinstance(law_raw, dict):
        law_raw = dict(law_raw)
        kind_of_law = law_raw.get("type")
        cls = _law_classes().get(kind_of_law) if isinstance(kind_of_law, str) else None
        if cls is not None and STIFFNESS_FIELD not in cls.model_fields:
            return None, [Problem(where + ("function",), f"the springs take their stiffness k from young_modulus: "
                                                         "give a law that has one (such as linear, brittle, "
                                                         f"softening or plastic), not '{law_raw['type']}'")]
        if cls is not None:  # the main springs' k; each spring gets its own after the build
            law_raw[STIFFNESS_FIELD] = _main_stiffness(gen)
    try:
        law = TypeAdapter(Law).validate_python(law_raw, context=context)
    except ValidationError as exc:
        return None, _problems_of(exc, law_raw, where + ("function",))
    return (gen, law), []


def _main_stiffness(gen) -> float:
    """k of the interior springs of a lattice (the equilateral triangle's for a random one)."""
    E, t = gen.young_modulus, gen.thickness
    if isinstance(gen, Lattice) and gen.pattern == "square":
        return 3 * E * t / 4
    return math.sqrt(3) * E * t / 2


class _Points:
    """Every point of the expanded scenario: ids, positions, owners, for the selections."""

    def __init__(self):
        self.ids: list[str] = []
        self.xy: list[tuple[float, float]] = []
        self.owner: list[Optional[str]] = []
        self.index: dict[str, int] = {}
        self.ghosts: set[str] = set()

    def add(self, pid: str, x: Optional[float], y: Optional[float], owner: Optional[str]):
        self.index.setdefault(pid, len(self.ids))
        self.ids.append(pid)
        self.xy.append((x, y))
        self.owner.append(owner)


def _number(value, parameters) -> Optional[float]:
    if isinstance(value, bool):
        return None
    if isinstance(value, (int, float)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, str):
        try:
            return evaluate(value, parameters)
        except ExpressionError:
            return None
    return None


class _Selector:
    def __init__(self, points: _Points, selections: dict[str, list[str]], generator_names: list[str]):
        self.points, self.selections, self.names = points, selections, generator_names

    def select(self, selection, one: bool = False) -> list[str]:
        """The point ids of a validated selection; raises ValueError with the reason. `one`:
        for a place that takes one point, {near: ...} gives every point equally near (so
        that a tie is an error there, not an arbitrary choice)."""
        if isinstance(selection, str):
            return self._named(selection)
        if isinstance(selection, list):
            ids: list[str] = []
            for item in selection:
                ids.extend(pid for pid in self._named(item) if pid not in ids)
            return ids
        return self._query(selection, ties=one)

    def _named(self, name: str) -> list[str]:
        if name in self.selections:
            return list(self.selections[name])
        if name in self.points.index:
            return [name]
        prefix = name.split(".")[0]
        if prefix in self.names:
            own = [s for s in self.selections if s == prefix or s.startswith(prefix + ".")]
            raise ValueError(f"unknown point or selection '{name}' (selections of {prefix}: {', '.join(own)})")
        raise ValueError(f"unknown point or selection '{name}'")

    def _query(self, query: SelectionQuery, ties: bool = False) -> list[str]:
        pts = self.points
        if query.of is not None and query.of not in self.names:
            known = ", ".join(self.names) or "none"
            raise ValueError(f"of: unknown generator '{query.of}' (generators: {known})")
        pool = [n for n in range(len(pts.ids)) if pts.ids[n] not in pts.ghosts and pts.xy[n][0] is not None
                and pts.xy[n][1] is not None and (query.of is None or pts.owner[n] == query.of)]
        if query.near is not None:
            if not pool:
                raise ValueError("near: there is no point to choose from")
            x, y = query.near
            distance = {n: math.hypot(pts.xy[n][0] - x, pts.xy[n][1] - y) for n in pool}
            best = min(pool, key=distance.__getitem__)
            if not ties:
                return [pts.ids[best]]
            tolerance = 1e-9 * max(abs(x), abs(y), distance[best])
            return [pts.ids[n] for n in pool if distance[n] <= distance[best] + tolerance]
        box = query.region
        selected = []
        for n in pool:
            px, py = pts.xy[n]
            if _within(px, box.x) and _within(py, box.y):
                selected.append(pts.ids[n])
        if not selected:
            x = f"x {box.x[0]:g}..{box.x[1]:g}" if box.x else "any x"
            y = f"y {box.y[0]:g}..{box.y[1]:g}" if box.y else "any y"
            raise ValueError(f"the region ({x}, {y}) selects no point")
        return selected


def _within(value: float, bounds) -> bool:
    if bounds is None:
        return True
    lo, hi = bounds
    tol = 1e-9 * max(1.0, abs(lo), abs(hi))
    return lo - tol <= value <= hi + tol


def expand(data: dict, parameters: dict[str, float], source=None) -> tuple[dict, list[Problem]]:
    """Expand generators, supports and selections into an ordinary scenario's data.

    Returns the new data (the input is not modified) and the problems found, each with its
    path into the YAML; with problems the data is not to be used. Data without generators,
    supports or loads on selections is returned as it is. The user's points, springs,
    rotational springs and loads keep their places (so that later problems point at the
    right lines); generated ones follow them. An entry that nothing changed is the same
    object in the result (tables.expand_with_tables relies on both)."""
    if not isinstance(data, dict) or not needs_expansion(data):
        return data, []
    context = {"parameters": parameters}
    problems: list[Problem] = []

    def line(path) -> str:
        number = source.line_of(path) if source is not None else None
        return f" (line {number})" if number is not None else ""

    lists = {}
    for key in ("points", "springs", "rotational_springs", "loads", "metrics"):
        value = data.get(key, [])
        if value is None:
            value = []
        if not isinstance(value, list):
            problems.append(Problem((key,), "must be a list"))
            value = []
        lists[key] = list(value)
    raw_generators = data.get("generators", [])
    raw_generators = [] if raw_generators is None else raw_generators
    if not isinstance(raw_generators, list):
        problems.append(Problem(("generators",), "must be a list of generators (each with a type and a name)"))
        raw_generators = []
    validated = []
    for n, entry in enumerate(raw_generators):
        result, found = _validate_generator(entry, n, data, context)
        problems.extend(found)
        validated.append(result)
    raw_supports = data.get("supports", [])
    raw_supports = [] if raw_supports is None else raw_supports
    if not isinstance(raw_supports, list):
        problems.append(Problem(("supports",), "must be a list of supports ({at: <selection>, fixed: [...]})"))
        raw_supports = []
    supports = []
    for k, entry in enumerate(raw_supports):
        try:
            supports.append(Support.model_validate(entry, context=context))
        except ValidationError as exc:
            problems.extend(_problems_of(exc, entry, ("supports", k)))
            supports.append(None)
    if problems:
        return data, problems

    names: dict[str, int] = {}
    for n, (gen, _) in enumerate(validated):
        if gen.name in names:
            problems.append(Problem(("generators", n, "name"), f"duplicate generator name '{gen.name}' "
                                                               f"(first at generators[{names[gen.name]}])"))
        names.setdefault(gen.name, n)
    if problems:
        return data, problems

    built: list[_Built] = []
    total = 0
    for n, (gen, law) in enumerate(validated):
        try:
            if isinstance(gen, Lattice):
                b = _build_lattice(gen, law)
            elif isinstance(gen, RandomLattice):
                b = _build_random_lattice(gen, law)
            else:
                b = _BUILDERS[gen.type](gen)
        except _GenError as exc:
            problems.append(Problem(("generators", n) + exc.where, exc.message))
            continue
        light = next(((p["id"], why) for p in sorted(b.points, key=lambda p: p["id"] in b.ghosts)  # ghosts last
                      if (why := mass_problem(p["mass"])) is not None), None)
        if light is not None:
            problems.append(Problem(("generators", n), f"the mass of point '{light[0]}' {light[1]}"))
            continue
        total += len(b.points)
        if total > MAX_POINTS:
            problems.append(Problem(("generators", n), f"the generators create more than {MAX_POINTS:,} points"))
            break
        built.append(b)
    if problems:
        return data, problems

    # ids: generated against the user's, and selection names against point ids
    user_points = lists["points"]
    points = _Points()
    user_point_at: dict[str, int] = {}
    for i, entry in enumerate(user_points):
        if isinstance(entry, dict) and isinstance(entry.get("id"), (str, int)) and not isinstance(entry["id"], bool):
            pid = str(entry["id"])
            user_point_at.setdefault(pid, i)
            points.add(pid, _number(entry.get("x"), parameters), _number(entry.get("y"), parameters), None)
    user_springs = {}
    for i, entry in enumerate(lists["springs"]):
        if isinstance(entry, dict):
            sid = entry.get("id")
            if sid is None and isinstance(entry.get("points"), list) and len(entry["points"]) == 2:
                sid = f"{entry['points'][0]}-{entry['points'][1]}"
            if sid is not None:
                user_springs.setdefault(str(sid), i)
    user_rotational = {}
    for i, entry in enumerate(lists["rotational_springs"]):
        if isinstance(entry, dict):
            user_rotational.setdefault(str(entry["id"]) if entry.get("id") is not None else f"r{i}", i)
    selections: dict[str, list[str]] = {}
    for n, ((gen, _), b) in enumerate(zip(validated, built)):
        where = ("generators", n, "name")
        clashes = []
        for table, kind, ids in ((user_point_at, "points", [p["id"] for p in b.points]),
                                 (user_springs, "springs", [s["id"] for s in b.springs]),
                                 (user_rotational, "rotational_springs", [r["id"] for r in b.rotational]),
                                 (user_point_at, "points", list(b.selections))):
            for gid in ids:
                if gid in table:
                    clashes.append(f"'{gid}' of {kind}[{table[gid]}]{line((kind, table[gid]))}")
        if clashes:
            shown = "; ".join(clashes[:3]) + (f"; and {len(clashes) - 3} more" if len(clashes) > 3 else "")
            problems.append(Problem(where, f"generated id{'s' if len(clashes) > 1 else ''} already taken: {shown}"))
        for p in b.points:
            points.add(p["id"], p["x"], p["y"], gen.name)
        points.ghosts |= b.ghosts
        selections.update(b.selections)
    if problems:
        return data, problems
    selector = _Selector(points, selections, list(names))

    # supports: into the points' fixed and prescribed
    generated = {p["id"]: p for b in built for p in b.points}
    copied: dict[int, dict] = {}

    def point_entry(pid: str) -> Optional[dict]:
        if pid in generated:
            return generated[pid]
        i = user_point_at.get(pid)
        if i is None:
            return None
        if i not in copied:
            copied[i] = dict(user_points[i])
            user_points[i] = copied[i]
        return copied[i]

    for k, support in enumerate(supports):
        try:
            ids = selector.select(support.at)
        except ValueError as exc:
            problems.append(Problem(("supports", k, "at"), str(exc)))
            continue
        conflicts = []
        for pid in ids:
            entry = point_entry(pid)
            fixed, prescribed = entry.get("fixed", []), entry.get("prescribed", {})
            if not isinstance(fixed, list) or not isinstance(prescribed, dict):
                continue  # the point's own fields are invalid: its validation says so
            reason = _support_conflict(fixed, prescribed, support)
            if reason:
                conflicts.append(f"point '{pid}': {reason}")
                continue
            entry["fixed"] = fixed + [v for v in support.fixed if v not in fixed]
            if support.prescribed:
                raw = raw_supports[k]["prescribed"]
                entry["prescribed"] = {**prescribed, **{v: raw[v] for v in support.prescribed}}
        if conflicts:
            more = len(conflicts) - 1
            more = f" (and {more} more point{'s' if more > 1 else ''})" if more else ""
            problems.append(Problem(("supports", k), conflicts[0] + more))

    # loads on selections and along lines, and one-point selections where a point id belongs
    lines = {name: segments for b in built for name, segments in b.lines.items()}
    kinds = {gen.name: gen.type for gen, _ in validated}
    loads = lists["loads"]
    extra_loads = []
    from .models import Load

    for n, entry in enumerate(list(loads)):
        if not isinstance(entry, dict):
            continue
        if any(key in entry for key in ("points", "total_force", "beam", "line_load")):
            try:
                load = Load.model_validate(entry, context=context)
            except ValidationError as exc:
                problems.extend(_problems_of(exc, entry, ("loads", n)))
                continue
            if load.beam is not None:
                shares, problem = _tributary(load.beam, lines, kinds, ("loads", n, "beam"))
                if problem:
                    problems.append(problem)
                    continue
                (qx, qy), ids = load.line_load, list(shares)
                forces = [[qx * shares[pid], qy * shares[pid]] for pid in ids]
            else:
                try:
                    ids = selector.select(load.points)
                except ValueError as exc:
                    problems.append(Problem(("loads", n, "points"), str(exc)))
                    continue
                if load.total_force is not None:
                    force = [load.total_force[0] / len(ids), load.total_force[1] / len(ids)]
                else:
                    force = entry["force"]
                forces = [list(force) for _ in ids]
            rest = {key: value for key, value in entry.items()
                    if key not in ("points", "force", "total_force", "beam", "line_load")}
            expanded = [{"point": pid, "force": force, **rest} for pid, force in zip(ids, forces)]
            loads[n] = expanded[0]
            extra_loads.extend(expanded[1:])
        elif "point" in entry:
            pid, problem = _one_point(entry["point"], selector, ("loads", n, "point"), context)
            if problem:
                problems.append(problem)
            elif pid != entry["point"]:
                loads[n] = {**entry, "point": pid}
    loads.extend(extra_loads)
    for key in ("springs", "rotational_springs"):
        for n, entry in enumerate(lists[key]):
            if isinstance(entry, dict) and isinstance(entry.get("points"), list):
                refs = list(entry["points"])
                for m, ref in enumerate(refs):
                    if isinstance(ref, str):
                        pid, problem = _one_point(ref, selector, (key, n, "points", m), context)
                        if problem:
                            problems.append(problem)
                        refs[m] = pid
                if refs != entry["points"]:
                    lists[key][n] = {**entry, "points": refs}
    from .metrics import POINT_METRICS

    for n, entry in enumerate(lists["metrics"]):
        if isinstance(entry, dict) and entry.get("variable") in POINT_METRICS and "at" in entry:
            pid, problem = _one_point(entry["at"], selector, ("metrics", n, "at"), context)
            if problem:
                problems.append(problem)
            elif pid != entry["at"]:
                lists["metrics"][n] = {**entry, "at": pid}
    if problems:
        return data, problems

    new_lists = {
        "points": user_points + [p for b in built for p in b.points],
        "springs": lists["springs"] + [s for b in built for s in b.springs],
        "rotational_springs": lists["rotational_springs"] + [r for b in built for r in b.rotational],
        "loads": loads,
        "metrics": lists["metrics"],
    }
    out: dict = {}
    for key, value in data.items():
        if key in ("generators", "supports"):
            for missing in ("points", "springs", "rotational_springs"):
                if missing not in data and missing not in out and new_lists[missing]:
                    out[missing] = new_lists[missing]
            continue
        out[key] = new_lists[key] if key in new_lists and isinstance(value, (list, type(None))) else value
    for missing in ("points", "springs", "rotational_springs"):
        if missing not in out and new_lists[missing]:
            out[missing] = new_lists[missing]
    return out, []


def _one_point(ref, selector: "_Selector", path: tuple, context: dict) -> tuple[object, Optional[Problem]]:
    """A point id as it is, or the point of a selection that selects exactly one point."""
    hint = " (a load takes a selection as `points:`)" if path[0] == "loads" else ""
    if isinstance(ref, (str, int)) and not isinstance(ref, bool):
        name = str(ref)
        if name in selector.points.index or name not in selector.selections:
            return ref, None  # a point id, or an unknown one (the topology reports it)
        ids, what = selector.selections[name], f"'{name}' selects {{count}} points"
    elif isinstance(ref, (dict, list)):
        try:
            selection = TypeAdapter(Selection).validate_python(ref, context=context)
            ids = selector.select(selection, one=True)
        except ValidationError as exc:
            return ref, Problem(path, exc.errors(include_url=False)[0]["msg"])
        except ValueError as exc:
            return ref, Problem(path, str(exc))
        if isinstance(selection, list):
            what = "the list selects {count} points"
        elif selection.near is not None:
            what = f"{{count}} points are equally near [{selection.near[0]:g}, {selection.near[1]:g}]"
        else:
            what = "the region selects {count} points"
    else:
        return ref, None  # not an id: the model's validation says so
    if len(ids) == 1:
        return ids[0], None
    from .overrides import listing

    shown = listing(ids, 5, count=False)
    return ref, Problem(path, f"{what.format(count=len(ids))} ({shown}); one point belongs here{hint}")


def _tributary(name: str, lines: dict, kinds: dict, path: tuple) -> tuple[dict[str, float], Optional[Problem]]:
    """Each point's tributary length along a line: half of each segment next to it."""
    if name not in lines:
        from .overrides import did_you_mean, listing

        if name in kinds:
            return {}, Problem(path, f"'{name}' is a {kinds[name]}: a line_load acts along a beam, polyline, "
                                     "arc, ring or frame (or a frame member)")
        known = listing(lines) if lines else "none: the scenario has no beam, polyline, arc, ring or frame"
        return {}, Problem(path, f"unknown beam '{name}'{did_you_mean(name, lines)} (lines that take a "
                                 f"line_load: {known})")
    shares: dict[str, float] = {}
    for first, second, length in lines[name]:
        for pid in (first, second):
            shares[pid] = shares.get(pid, 0.0) + length / 2
    return shares, None


def _support_conflict(fixed: list, prescribed: dict, support: Support) -> str:
    for v in support.fixed:
        if v in prescribed:
            return f"'{v}' is already prescribed; it cannot also be fixed"
    for v in support.prescribed:
        if v in fixed:
            return f"'{v}' is already fixed; it cannot also be prescribed"
        if v in prescribed:
            return f"'{v}' is already prescribed"
    new_fixed, new_prescribed = set(support.fixed), set(support.prescribed)
    all_fixed, all_prescribed = set(fixed) | new_fixed, set(prescribed) | new_prescribed
    for pos, vel in (("x", "vx"), ("y", "vy")):
        if pos in all_prescribed and (vel in all_prescribed or vel in all_fixed):
            return f"prescribing {pos} also sets {vel}, which is {'fixed' if vel in all_fixed else 'prescribed'} too"
        if pos in all_fixed and vel in all_prescribed:
            if pos in new_fixed and vel not in new_prescribed:
                return f"fixing {pos} also holds {vel} at 0, but {vel} is already prescribed"
            return f"{pos} is fixed, so {vel} is 0; it cannot be prescribed"
    return ""


# --- fydik expand --------------------------------------------------------------------------

def expanded_data(text: str, overrides=()) -> dict:
    """The data of a scenario's YAML text with --set overrides applied and generators,
    supports and selections expanded (what `fydik expand` prints). The text must be a
    valid scenario (load it first to report its problems)."""
    from ..errors import ScenarioError
    from .loader import apply_overrides, resolve_parameters
    from .yamlsource import parse

    source = parse(text)
    data = source.data
    problems = apply_overrides(data, overrides, source.values)
    parameters, found = resolve_parameters(data.get("parameters"))
    data, more = expand(data, parameters, source)
    if problems or found or more:
        raise ScenarioError(problems + found + more)
    return data


class _Flow(dict):
    pass


class _FlowList(list):
    pass


def to_yaml(data: dict, header: str = "") -> str:
    """YAML of scenario data: top-level keys in block style, each list entry on one line."""
    import yaml

    class Dumper(yaml.SafeDumper):
        pass

    Dumper.add_representer(_Flow, lambda d, v: d.represent_mapping("tag:yaml.org,2002:map", v.items(),
                                                                   flow_style=True))
    Dumper.add_representer(_FlowList, lambda d, v: d.represent_sequence("tag:yaml.org,2002:seq", v,
                                                                        flow_style=True))

    def flow(value):
        if isinstance(value, dict):
            return _Flow({k: flow(v) for k, v in value.items()})
        if isinstance(value, list):
            return _FlowList(flow(v) for v in value)
        return value

    def block(value, depth):
        if isinstance(value, dict):
            return {k: (block(v, depth + 1) if depth < 1 else flow(v)) for k, v in value.items()}
        if isinstance(value, list):
            if all(not isinstance(v, (dict, list)) for v in value):
                return _FlowList(value)
            return [flow(v) for v in value]
        return value

    body = yaml.dump(block(data, 0), Dumper=Dumper, sort_keys=False, allow_unicode=True, width=1 << 20,
                     default_flow_style=False)
    return header + body


# --- reference tables for docs/generators.md -----------------------------------------------

def reference_markdown() -> str:
    """The key tables of the generator models, as in docs/scenario-format.md."""
    import inspect

    from pydantic_core import PydanticUndefined

    from ..reference import _type_name

    lines = []
    for model in (Beam, Polyline, Arc, Ring, Frame, Member, EndSupports, Lattice, RandomLattice, Notch, Hole,
                  StrengthScatter, Support, SelectionQuery, Region):
        lines.append(f"### {model.__name__}\n")
        lines.append(inspect.cleandoc(model.__doc__ or "") + "\n")
        lines.append("| key | type | default | meaning |")
        lines.append("|---|---|---|---|")
        for name, info in model.model_fields.items():
            description = info.description or ""
            if name == "type" and model in _GENERATOR_TYPES.values():
                kind, default = f"`{typing.get_args(info.annotation)[0]}`", "**required**"
                description = "The kind of generator."
            else:
                annotation = info.rebuild_annotation()
                text = repr(annotation)
                kind = _type_name(annotation)
                if "_count" in text or "_at_least_3" in text:
                    kind = "whole number" + (" or list of whole number" if "list" in text else "")
                elif kind == "list of number" and "MinLen(min_length=2)" in text and "MaxLen(max_length=2)" in text:
                    kind = "[number, number]"
                elif kind == "list of list of number":
                    kind = "list of [number, number]"
                elif model is Support and name == "at":
                    kind = "selection"
                if info.is_required():
                    default = "**required**"
                elif info.default is PydanticUndefined or info.default is None:
                    default = "–"
                elif isinstance(info.default, StrictModel):
                    default = "all defaults"
                else:
                    default = f"`{info.default!r}`".replace("'", "")
            description = description.replace("\n", " ").replace("|", "\\|")
            lines.append(f"| `{info.alias or name}` | {kind} | {default} | {description} |")
        lines.append("")
    return "\n".join(lines).rstrip() + "\n"
