"""The models of `generators:` and `supports:` and of point selections: structures written
as a few numbers, and the ways a scenario chooses points.

What each generator builds (its ids, selections and formulas) is in its docstring and in
docs/generators.md; the building itself is in builders/, the rewriting of a scenario's
data into an ordinary one in expand.py.

Selections: `<name>` (every point of the generator but the clamps' ghost points),
`<name>.start`, `<name>.end` (chains), `<name>.v<i>` (polyline vertices), `<name>.<node>`
and `<name>.<member>` (frames), `<name>.bottom|top|left|right` and the corners
`<name>.bottom_left|bottom_right|top_left|top_right` (lattices). Anywhere a selection is
taken: a point id, a selection name, a list of them, `{region: {x: [a, b], y: [c, d]}}`
(every point in the closed box; x or y may be left out) or `{near: [x, y]}` (the nearest
point), optionally restricted to one generator with `of: <name>`.
"""

from __future__ import annotations

import math
import re
import typing
from typing import Annotated, Literal, Optional, Union

from pydantic import (
    AfterValidator,
    Field,
    PlainValidator,
    RootModel,
    StrictInt,
    StrictStr,
    TypeAdapter,
    ValidationError,
    ValidationInfo,
    WithJsonSchema,
    model_validator,
)
from pydantic_core import PydanticCustomError

from ..errors import format_path
from .base import NUM_SCHEMA, NonNegative, Num, Pair, Positive, StateVariable, StrictModel, TypeName
from .laws import LawRef
from .timefunctions import TimeFunction

MAX_COUNT = 1_000_000
"""Largest segment or cell count of one generator."""

SupportKind = Literal["free", "pinned", "clamped", "roller_x", "roller_y"]
"""free: nothing held; pinned: x and y held; roller_x: rolls along x (y held); roller_y:
rolls along y (x held); clamped: x and y held and the rotation too (a clamp joint)."""
SUPPORT_FIXES = {"free": [], "pinned": ["x", "y"], "clamped": ["x", "y"], "roller_x": ["y"], "roller_y": ["x"]}


# --- field types -----------------------------------------------------------------------


def _count(value: float) -> int:
    if value != math.floor(value) or value < 1:
        raise PydanticCustomError("count", "must be a whole number >= 1, got {value}", {"value": f"{value:g}"})
    if value > MAX_COUNT:
        raise PydanticCustomError(
            "count", "must be at most {limit}, got {value}", {"limit": f"{MAX_COUNT:,}", "value": f"{value:g}"}
        )
    return int(value)


Count = Annotated[Num, AfterValidator(_count), TypeName("whole number")]
"""A whole number >= 1 (segments, cells), or an expression that evaluates to one."""


def _at_least_3(value: int) -> int:
    if value < 3:
        raise PydanticCustomError("count", "a ring needs at least 3 segments, got {value}", {"value": value})
    return value


def _at_most_half(value: float) -> float:
    if value > 0.5:
        raise PydanticCustomError(
            "jitter", "must be <= 0.5 (points stay in their own grid cell), got {value}", {"value": f"{value:g}"}
        )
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


_PAIR_SCHEMA = {"type": "array", "items": NUM_SCHEMA, "minItems": 2, "maxItems": 2}
SegmentCounts = Annotated[
    Union[int, list[int]],
    PlainValidator(_counts),
    WithJsonSchema({"anyOf": [NUM_SCHEMA, {"type": "array", "items": NUM_SCHEMA}]}),
    TypeName("whole number or list of whole number"),
]
"""One count for every segment, or one per segment."""


def _identifier(value: str) -> str:
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_\-]*", value):
        raise PydanticCustomError(
            "name",
            "'{value}' must be letters, digits, _ and - (no dots or spaces; the generated ids are '<name>.<k>')",
            {"value": value},
        )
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
        raise PydanticCustomError(
            "selection",
            "must be a point id, a selection name, a list of them, {{region: ...}} or {{near: [x, y]}}, got {value}",
            {"value": repr(value)},
        )
    if isinstance(value, (str, int)):
        return str(value)
    if isinstance(value, list):
        if not value:
            raise PydanticCustomError("selection", "an empty list selects no point", {})
        bad = [v for v in value if isinstance(v, bool) or not isinstance(v, (str, int))]
        if bad:
            raise PydanticCustomError(
                "selection", "a list of point ids or selection names, got {value}", {"value": repr(bad[0])}
            )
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
            raise PydanticCustomError(
                "selection", "{where}{msg}", {"where": f"{where}: " if where else "", "msg": msg}
            ) from None
    raise PydanticCustomError(
        "selection",
        "must be a point id, a selection name, a list of them, {{region: ...}} or {{near: [x, y]}}, got {value}",
        {"value": repr(value)},
    )


_SELECTION_SCHEMA = {
    "description": "A point id or a selection name (beam1.end, block.top, frame1.A), a list of them, "
    "{region: {x: [a, b], y: [c, d]}} or {near: [x, y]} (optionally with of: <generator>).",
    "anyOf": [
        {"type": "string"},
        {"type": "integer"},
        {"type": "array", "items": {"anyOf": [{"type": "string"}, {"type": "integer"}]}, "minItems": 1},
        {
            "type": "object",
            "additionalProperties": False,
            "properties": {
                "region": {
                    "type": "object",
                    "additionalProperties": False,
                    "properties": {"x": _PAIR_SCHEMA, "y": _PAIR_SCHEMA},
                },
                "near": _PAIR_SCHEMA,
                "of": {"type": "string"},
            },
        },
    ],
}
Selection = Annotated[
    Union[str, list[str], SelectionQuery],
    PlainValidator(_selection),
    WithJsonSchema(_SELECTION_SCHEMA),
    TypeName("selection"),
]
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


class GeneratorModel(StrictModel):
    """What every generator has: its kind and its name."""

    type: str
    name: Name
    """Unique name; the prefix of the generated ids and selections."""
    contact_radius: Optional[Positive] = None
    """Contact radius (m) of the generated points' discs (their `radius`); default
    `contact.radius` (docs/contact.md)."""


class Section(GeneratorModel):
    """A generator of beams: the section properties of its members."""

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


class Beam(Section):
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


class Polyline(Section):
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


class Arc(Section):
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


class Ring(Section):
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


class Frame(GeneratorModel):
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
    seed: StrictInt = Field(0, ge=0)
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


class Continuum(GeneratorModel):
    """A generator of a block of material: its springs stand for a plane-stress continuum."""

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


class Lattice(Continuum):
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


class RandomLattice(Continuum):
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
    seed: StrictInt = Field(0, ge=0)
    """Seed of the points: the same seed gives the same lattice."""


class Generator(
    RootModel[Annotated[Union[Beam, Polyline, Arc, Ring, Frame, Lattice, RandomLattice], Field(discriminator="type")]]
):
    """A structure written as a few numbers, expanded into points, springs and rotational
    springs before validation: beam, polyline, arc, ring, frame, lattice, random_lattice
    (docs/generators.md)."""


GENERATOR_TYPES: dict[str, type[GeneratorModel]] = {
    typing.get_args(model.model_fields["type"].annotation)[0]: model
    for model in typing.get_args(Generator.model_fields["root"].annotation)
}
"""Each generator model by its `type`, in the order of the `Generator` union."""
