"""The output variables, as data: one table feeds the scenario's variable groups
(`output.variables`), the frame record the kernels fill (frames.py), the netCDF writer
(output.py) and every output-size estimate (`frame_bytes`).

Each variable is read from one field of the frame record (engine/scene.FRAME_FIELDS); a
field holds its variables side by side, in the table's order, each as wide as its
dimension (one column for a variable along time only). A new variable is an entry here
and what `engine/rhs.measure` writes into its field (a new field: one more name in
FRAME_FIELDS). Pure data: the scenario layer imports it, so it imports nothing of the
engine or the output.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Variable:
    """One variable of a result file: (time, dim) or (time,)."""

    name: str
    group: str
    """The `output.variables` group that writes it."""
    dim: str | None
    """Its dimension besides time: point, spring or rotational_spring; None: one value per frame."""
    units: str
    long_name: str
    field: str
    """The field of the frame record (engine/scene.FRAME_FIELDS) it is read from."""
    requires: str | None = None
    """The size (`sizes`) that must be non-zero for a file to hold it: a kind of element the
    scene lacks has no dimension, a kind without history-dependent laws no history
    variables. None: always written."""
    stored_at_precision: bool = True
    """Stored as output.precision (float64 or float32), in chunks, compressed as asked;
    False: float64, unchunked (the energies: one number per frame)."""

    def width(self, sizes: dict[str, int]) -> int:
        """Its values per frame."""
        return sizes[self.dim] if self.dim is not None else 1

    def present(self, sizes: dict[str, int]) -> bool:
        return self.requires is None or sizes[self.requires] > 0

    def attributes(self, mesh: bool) -> dict[str, str]:
        """Its netCDF attributes, in the order the file has them: CF units and long_name,
        then UGRID's mesh and location (`mesh`: the file has the spring network) and the
        labels of its points."""
        attributes = {"units": self.units, "long_name": self.long_name}
        if mesh and self.dim in LOCATIONS:
            attributes.update({"mesh": "network", "location": LOCATIONS[self.dim]})
        if self.dim == "point":
            attributes["coordinates"] = "point_id"
        return attributes


LOCATIONS = {"point": "node", "spring": "edge"}
"""Where on the UGRID network (the points are its nodes, the springs its edges) a variable
along each dimension lives."""


def _point(name, group, units, long_name):
    return Variable(name, group, "point", units, long_name, "state")


def _spring(name, units, long_name, field=None, group=None, requires="spring"):
    return Variable(name, group or name, "spring", units, long_name, field or name, requires)


def _rotational(name, units, long_name, field=None, group=None, requires="rotational_spring"):
    return Variable(name, group or name, "rotational_spring", units, long_name, field or name, requires)


def _energy(name, long_name):
    return Variable(name, "energy", None, "J", long_name, "energy", stored_at_precision=False)


TABLE: tuple[Variable, ...] = (
    _point("x", "position", "m", "x coordinate of mass point"),
    _point("y", "position", "m", "y coordinate of mass point"),
    _point("vx", "velocity", "m s-1", "x velocity of mass point"),
    _point("vy", "velocity", "m s-1", "y velocity of mass point"),
    _spring("spring_force", "N", "axial force of translational spring (tension positive)"),
    _spring("spring_elongation", "m", "elongation of translational spring (length - rest length)"),
    _rotational("moment", "N m", "moment of rotational spring"),
    _rotational("rotation", "rad", "rotation of rotational spring from its rest angle"),
    _energy("kinetic_energy", "kinetic energy"),
    _energy("elastic_energy", "elastic energy stored in springs, rotational springs and contacts"),
    _energy("damping_dissipation", "energy dissipated by viscous damping since t = 0"),
    _energy("load_work", "work done by loads and gravity since t = 0"),
    _energy("support_work", "work done by supports and prescribed motions since t = 0"),
    _energy("material_dissipation", "energy dissipated by damage, fracture and plasticity since t = 0"),
    # per-element history of history-dependent laws (engine/history.py)
    _spring(
        "spring_damage",
        "1",
        "damage of translational spring (loss of secant stiffness; 1 = broken)",
        "history",
        "damage",
        "spring_history",
    ),
    _spring(
        "spring_plastic_elongation",
        "m",
        "plastic elongation of translational spring",
        "history",
        "damage",
        "spring_history",
    ),
    _spring(
        "spring_accumulated_plastic_elongation",
        "m",
        "accumulated plastic elongation of translational spring (the sum of |plastic flow|: drives hardening)",
        "history",
        "damage",
        "spring_history",
    ),
    _rotational(
        "rotational_damage", "1", "damage of rotational spring (1 = broken)", "history", "damage", "rotational_history"
    ),
    _rotational(
        "rotational_plastic_rotation",
        "rad",
        "plastic rotation of rotational spring",
        "history",
        "damage",
        "rotational_history",
    ),
    _rotational(
        "rotational_accumulated_plastic_rotation",
        "rad",
        "accumulated plastic rotation of rotational spring (the sum of |plastic flow|: drives hardening)",
        "history",
        "damage",
        "rotational_history",
    ),
    # the supports' forces (engine/rhs.reactions): zero on an axis nothing prescribes
    Variable(
        "reaction_x",
        "reaction",
        "point",
        "N",
        "x force of the supports and prescribed motions on mass point",
        "reaction",
    ),
    Variable(
        "reaction_y",
        "reaction",
        "point",
        "N",
        "y force of the supports and prescribed motions on mass point",
        "reaction",
    ),
    # the static analysis (loops.StaticLoop): one of each per frame, in static runs only
    Variable(
        "static_iterations",
        "static",
        None,
        "1",
        "Newton iterations of the static step (0: the initial state)",
        "static",
        "static",
        stored_at_precision=False,
    ),
    Variable(
        "unstable_modes",
        "static",
        None,
        "1",
        "negative eigenvalues of the tangent stiffness on the free dofs at the equilibrium (-1: not known)",
        "static",
        "static",
        stored_at_precision=False,
    ),
    Variable(
        "load_factor",
        "static",
        None,
        "1",
        "load factor of the arc-length continuation: the loads at t = 0 plus it times their change to the end time",
        "static",
        "arc_length",
        stored_at_precision=False,
    ),
    # contact (engine/contact.py): in scenes with `contact` only
    Variable(
        "contact_count",
        "contact",
        None,
        "1",
        "number of overlapping contacts (disc pairs and disc-wall)",
        "contact",
        "contact",
        stored_at_precision=False,
    ),
)
"""Every output variable. The order is the files' order within a group, and each field's layout."""


def groups() -> tuple[str, ...]:
    """The variable groups, in the order of their first variable."""
    return tuple(dict.fromkeys(v.group for v in TABLE))


def in_groups(chosen) -> list[Variable]:
    """The variables of the chosen groups: group by group as chosen, each group's in the table's order."""
    return [v for group in chosen for v in TABLE if v.group == group]


def by_name() -> dict[str, Variable]:
    return {v.name: v for v in TABLE}


def sizes(
    points: int,
    springs: int,
    rotational_springs: int,
    spring_history: int | None = None,
    rotational_history: int | None = None,
    static: bool = False,
    arc_length: bool = False,
    contact: bool = False,
) -> dict[str, int]:
    """The sizes the table refers to. The elements with history-dependent laws default to
    all of them (as a plan that knows no laws counts them: an upper bound); `static`: a
    static analysis (its per-frame counts), `arc_length`: by continuation (its load factor);
    `contact`: a scene with contact (its count)."""
    return {
        "static": int(static),
        "arc_length": int(arc_length),
        "contact": int(contact),
        "point": points,
        "spring": springs,
        "rotational_spring": rotational_springs,
        "spring_history": springs if spring_history is None else spring_history,
        "rotational_history": rotational_springs if rotational_history is None else rotational_history,
    }


def layout(sizes: dict[str, int]) -> dict[str, tuple[str, int, int]]:
    """Variable name -> (field, first column, column after the last) in the frame record."""
    columns, used = {}, {}
    for v in TABLE:
        start = used.get(v.field, 0)
        used[v.field] = start + v.width(sizes)
        columns[v.name] = (v.field, start, used[v.field])
    return columns


def field_widths(sizes: dict[str, int], chosen) -> dict[str, int]:
    """The width of each field of the frame record a run with the chosen groups fills: all
    of a field's columns when any variable read from it is written, else none."""
    widths = {}
    for v in TABLE:
        widths[v.field] = widths.get(v.field, 0) + v.width(sizes)
    wanted = {v.field for v in TABLE if v.group in chosen and v.present(sizes)}
    return {name: width if name in wanted else 0 for name, width in widths.items()}


def frame_bytes(sizes: dict[str, int], chosen=None, precision: str = "float64") -> int:
    """Bytes one frame adds to a result file, uncompressed: its time and the variables of
    the chosen groups (None: all) that the file holds, at their stored precision. The one
    output-size estimate (`fydik validate`, a sweep's plan, the disk-space notice)."""
    chosen = groups() if chosen is None else chosen
    itemsize = 4 if precision == "float32" else 8
    return 8 + sum(
        v.width(sizes) * (itemsize if v.stored_at_precision else 8) for v in in_groups(chosen) if v.present(sizes)
    )


def size_text(nbytes: float) -> str:
    """A size estimate as people read it (decimal units, no decimals): '12 kB'."""
    for unit in ("B", "kB", "MB", "GB"):
        if nbytes < 1000:
            return f"{nbytes:.0f} {unit}"
        nbytes /= 1000
    return f"{nbytes:.0f} TB"
