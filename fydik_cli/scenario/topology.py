"""Cross-references of a validated scenario: ids → indices, checked all at once.

Every problem is collected (not just the first) with its path into the YAML, so a
user fixes a file in one pass. Elements written in the YAML are checked one by one, the
rows of tables (tables.py) column by column with numpy, so that 10^6 rows take about a
second. The resulting Topology holds every element as numpy columns in declaration order
(YAML elements and table rows alike): it is what `compile.py` builds on.
"""

from __future__ import annotations

import hashlib
import math
from bisect import bisect_right
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import Problem
from ..expressions import CONSTANTS, FUNCTIONS
from . import timeline
from .base import STATE_VARIABLES
from .metrics import metric_problems
from .models import PointsFromTable, RotationalSpringsFromTable, Scenario, SpringsFromTable
from .pressures import pressure_problems
from .tables import PointState, TableFile, Tables, factorize, id_strings, row_problem


@dataclass(frozen=True)
class RotationalJoint:
    """A rotational spring resolved to its springs and points: i–j and j–k, j the centre."""

    spring1: int
    spring2: int
    i: int
    j: int
    k: int
    flip1: bool
    """Spring 1 is declared j → i, so angle(i→j) = its angle + π."""
    flip2: bool
    """Spring 2 is declared k → j, so angle(j→k) = its angle + π."""


@dataclass(frozen=True, eq=False)
class PointColumns(PointState):
    """Every point of the scenario, in declaration order."""

    damping: np.ndarray
    """(n, 4): c, c2, c3 and 1 for per-component damping: the point's own, else the scenario's."""
    prescribed: dict[int, dict]
    """The points with prescribed motions: index -> {state variable: time function}."""
    radius: np.ndarray
    """Contact radius of each point given in the YAML or by its generator (NaN: none given)."""


@dataclass(frozen=True, eq=False)
class SpringColumns:
    """Every translational spring, in declaration order."""

    i: np.ndarray
    j: np.ndarray
    """Indices of point1 and point2 (int64; -1 where a point is unknown)."""
    rest_length: np.ndarray
    """NaN where it is the initial distance."""
    law: np.ndarray
    """Index into `laws` of each spring's law."""
    laws: list
    """Law names (entries of `functions`) and inline laws."""


@dataclass(frozen=True, eq=False)
class RotationalColumns:
    """Every rotational spring, in declaration order: springs i–j and j–k, j the centre."""

    spring1: np.ndarray
    spring2: np.ndarray
    i: np.ndarray
    j: np.ndarray
    k: np.ndarray
    flip1: np.ndarray
    """Spring 1 is declared j → i, so angle(i→j) = its angle + π."""
    flip2: np.ndarray
    """Spring 2 is declared k → j, so angle(j→k) = its angle + π."""
    rest_angle: np.ndarray
    """NaN where it is the initial angle."""
    correct_angle: np.ndarray
    law: np.ndarray
    laws: list


class Names(Sequence):
    """Element ids, made into text when first used: the default ids of 10^6 table rows
    ('<point1>-<point2>', 'r<index>') take a second to write, which a validation that never
    shows them need not spend. Behaves as a list of str (len, index, iterate, ==)."""

    def __init__(self):
        self._pieces: list[tuple] = []
        self._size = 0
        self._built: list[str] | None = None

    def extend(self, names: list[str]) -> None:
        self._pieces.append(("list", names))
        self._size += len(names)

    def pairs(self, point_names: np.ndarray, first: np.ndarray, second: np.ndarray, given: list[str] | None) -> None:
        """'<point1>-<point2>' from the points' ids (an object array), where `given` is ''."""
        self._pieces.append(("pairs", point_names, first, second, given))
        self._size += first.size

    def numbered(self, start: int, stop: int, given: list[str] | None) -> None:
        """'r<index>' for index in [start, stop), where `given` is ''."""
        self._pieces.append(("numbered", start, stop, given))
        self._size += stop - start

    def _list(self) -> list[str]:
        if self._built is None:
            built: list[str] = []
            for piece in self._pieces:
                if piece[0] == "list":
                    built.extend(piece[1])
                elif piece[0] == "pairs":
                    _, names, first, second, given = piece
                    pairs = zip(names[first].tolist(), names[second].tolist())
                    built.extend(f"{a}-{b}" for a, b in pairs) if given is None else built.extend(
                        g or f"{a}-{b}" for g, (a, b) in zip(given, pairs)
                    )
                else:
                    _, start, stop, given = piece
                    built.extend(f"r{m}" for m in range(start, stop)) if given is None else built.extend(
                        g or f"r{m}" for m, g in zip(range(start, stop), given)
                    )
            self._built, self._pieces = built, []
        return self._built

    def __len__(self) -> int:
        return self._size

    def __getitem__(self, index):
        return self._list()[index]

    def __iter__(self):
        return iter(self._list())

    def __eq__(self, other) -> bool:
        return isinstance(other, Sequence) and not isinstance(other, str) and self._list() == list(other)

    def __array__(self, dtype=None, copy=None):
        return np.array(self._list(), dtype=object if dtype is None else dtype)

    def __repr__(self) -> str:
        return f"Names({self._list()!r})" if self._size <= 20 else f"Names(<{self._size:,} ids>)"


@dataclass(frozen=True, eq=False)
class Topology:
    point_ids: list[str]
    spring_ids: Names
    """Spring ids: a list of str (made into text when first used)."""
    rotational_ids: Names
    points: PointColumns
    springs: SpringColumns
    rotational: RotationalColumns
    point_index: dict[str, int] = field(default_factory=dict, repr=False)
    """Point id -> index."""

    def digest(self) -> str:
        """sha256 of the resolved structure (ids, coordinates, masses, supports, damping,
        connectivity, rest lengths and angles, which law each element has, by name or
        definition): what the
        scenario text alone does not show when points or springs come from table files."""
        h = hashlib.sha256()
        h.update("\n".join(map(str, self.point_ids)).encode())
        p, s, r = self.points, self.springs, self.rotational
        for values in (
            p.x,
            p.y,
            p.mass,
            p.vx,
            p.vy,
            p.fixed,
            p.damping,
            s.i,
            s.j,
            s.rest_length,
            s.law,
            r.spring1,
            r.spring2,
            r.rest_angle,
            r.correct_angle,
            r.law,
        ):
            array = np.ascontiguousarray(values)
            h.update(str(array.dtype).encode() + str(array.shape).encode())
            h.update(array.tobytes())
        h.update(repr(sorted((k, sorted(v)) for k, v in p.prescribed.items())).encode())
        for laws in (s.laws, r.laws):  # the slots above are numbers: what each slot names
            h.update(repr([law if isinstance(law, str) else law.model_dump_json() for law in laws]).encode())
        return h.hexdigest()

    @property
    def spring_points(self) -> list[tuple[int, int]]:
        return list(zip(self.springs.i.tolist(), self.springs.j.tolist()))

    @property
    def joints(self) -> list[RotationalJoint]:
        r = self.rotational
        return [
            RotationalJoint(*values)
            for values in zip(
                r.spring1.tolist(),
                r.spring2.tolist(),
                r.i.tolist(),
                r.j.tolist(),
                r.k.tolist(),
                r.flip1.tolist(),
                r.flip2.tolist(),
            )
        ]


class _Layout:
    """Where each element of one list comes from: a YAML item, or a row of a table item."""

    def __init__(self, key: str):
        self.key, self.starts, self.items, self.tables = key, [], [], []

    def add(self, item: int, start: int, table: TableFile | None = None) -> None:
        self.starts.append(start)
        self.items.append(item)
        self.tables.append(table)

    def describe(self, position: int) -> str:
        """'springs[4]', or 'points[3] (points.csv row 12)'."""
        k = bisect_right(self.starts, position) - 1
        text = f"{self.key}[{self.items[k]}]"
        table = self.tables[k]
        return text if table is None else f"{text} ({table.where(position - self.starts[k])})"


def _canonical_int(text: str) -> int | None:
    body = text[1:] if text.startswith("-") else text
    if body.isdigit() and body.isascii() and len(body) <= 18 and str(int(text)) == text:
        return int(text)  # fits an int64 lookup table; longer integer ids are looked up as text
    return None


class _Lookup:
    """Ids -> indices: a dict, and for integer ids a lookup table that numpy indexes."""

    def __init__(self, index: dict[str, int], int_keys: np.ndarray | None = None):
        self.index, self.int_keys, self.table, self.sorted = index, int_keys, None, None
        if int_keys is not None and int_keys.size:
            low, high = int(int_keys.min()), int(int_keys.max())
            if high - low <= 4 * int_keys.size + 1024:
                table = np.full(high - low + 1, -1, dtype=np.int64)
                table[(int_keys - low)[::-1]] = np.arange(int_keys.size)[::-1]  # the first of equal ids wins
                self.low, self.table = low, table
            else:
                self.order = np.argsort(int_keys, kind="stable")
                self.sorted = int_keys[self.order]

    def get(self, ref: str) -> int | None:
        return self.index.get(ref)

    def find(self, refs: np.ndarray) -> np.ndarray:
        """Index of each ref (int64), -1 where unknown."""
        if refs.dtype.kind in "iu" and self.int_keys is not None:
            refs = refs.astype(np.int64, copy=False)
            if self.table is not None:
                shifted = refs - self.low
                if not shifted.size or (shifted.min() >= 0 and shifted.max() < self.table.size):
                    return self.table[shifted]
                inside = (shifted >= 0) & (shifted < self.table.size)
                out = np.full(refs.size, -1, dtype=np.int64)
                out[inside] = self.table[shifted[inside]]
                return out
            if self.sorted is None:
                return np.full(refs.size, -1, dtype=np.int64)
            at = np.minimum(np.searchsorted(self.sorted, refs), self.sorted.size - 1)
            return np.where(self.sorted[at] == refs, self.order[at], -1)
        get = self.index.get
        names = id_strings(refs)
        return np.fromiter((get(name, -1) for name in names), dtype=np.int64, count=len(names))


class _Pairs:
    """Which spring joins two points (the first declared), for rotational springs given by points."""

    def __init__(self, i: np.ndarray, j: np.ndarray, n_points: int):
        valid = np.flatnonzero((i >= 0) & (j >= 0) & (i != j))
        self.n = max(n_points, 1)
        keys = self._keys(i[valid], j[valid])
        self.keys, first = np.unique(keys, return_index=True)
        self.spring = valid[first]

    def _keys(self, a, b):
        return np.minimum(a, b) * self.n + np.maximum(a, b)

    def find(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        out = np.full(a.size, -1, dtype=np.int64)
        if not self.keys.size:
            return out
        valid = (a >= 0) & (b >= 0)
        keys = self._keys(a[valid], b[valid])
        at = np.minimum(np.searchsorted(self.keys, keys), self.keys.size - 1)
        out[valid] = np.where(self.keys[at] == keys, self.spring[at], -1)
        return out

    def get(self, a: int, b: int) -> int | None:
        found = int(self.find(np.array([a]), np.array([b]))[0])
        return found if found >= 0 else None


def _joints(s1: np.ndarray, s2: np.ndarray, si: np.ndarray, sj: np.ndarray):
    """Orient springs s1, s2 as i→j and j→k around their shared point j (vectorised `_joint`):
    (i, j, k, flip1, flip2, shared), shared = the number of points the two springs share."""
    a1, b1, a2, b2 = si[s1], sj[s1], si[s2], sj[s2]
    shared = (a1 == a2).astype(np.int64) + (a1 == b2) + (b1 == a2) + (b1 == b2)
    j = np.where((a1 == a2) | (a1 == b2), a1, b1)
    return a1 + b1 - j, j, a2 + b2 - j, a1 == j, b2 == j, shared


def _damping_row(d) -> list[float]:
    return [d.c, d.c2, d.c3, 1.0 if d.mode == "per_component" else 0.0]


class _Laws:
    """The laws of one kind of element: a slot per name and per inline law."""

    def __init__(self, functions: dict):
        self.functions, self.laws, self.names = functions, [], {}

    def slot(self, ref) -> int:
        if isinstance(ref, str):
            if ref not in self.names:
                self.names[ref] = len(self.laws)
                self.laws.append(ref)
            return self.names[ref]
        self.laws.append(ref)
        return len(self.laws) - 1

    def known(self) -> str:
        return ", ".join(self.functions) or "none defined"

    def of_table(self, path: tuple, table, default, out: np.ndarray, problems: list, what: str) -> None:
        """Each row's law: its `function` column, else the item's `function`."""
        fallback = (
            self.slot(default)
            if default is not None and (not isinstance(default, str) or default in self.functions)
            else None
        )
        if table.function is None:
            if default is None:
                problems.append(
                    Problem(
                        path,
                        f"{table.file}: no `function` column, so the item needs a "
                        f"`function:` (the {what} law: a name from `functions` or inline)",
                    )
                )
            out[:] = fallback if fallback is not None else 0
            return
        names, codes = factorize(table.function)
        for code, name in enumerate(names):
            rows = codes == code
            if name == "":
                if default is None:
                    problems.append(
                        row_problem(path, table, rows, "function", "is empty and the item gives no `function:`")
                    )
                out[rows] = fallback if fallback is not None else 0
            elif name not in self.functions:
                problems.append(
                    row_problem(path, table, rows, "function", f"unknown function '{name}' (functions: {self.known()})")
                )
                out[rows] = 0
            else:
                out[rows] = self.slot(name)


def _unknown_rows(problems, path, table, found, refs, column, kind) -> None:
    bad = found < 0
    if bad.any():
        ref = id_strings(refs[bad][:1])[0]
        problems.append(row_problem(path, table, bad, column, f"unknown {kind} '{ref}'"))


def _duplicates(ids: list[str], layout: _Layout, yaml_only: set, kind: str, path_of, problems) -> None:
    """Report duplicate ids that involve a table row (the YAML ones are reported one by one)."""
    first: dict[str, int] = {}
    rows_of: dict[int, list] = {}
    for position, eid in enumerate(ids):
        earlier = first.setdefault(eid, position)
        if earlier == position:
            continue
        k = bisect_right(layout.starts, position) - 1
        if layout.tables[k] is None:
            if bisect_right(layout.starts, earlier) - 1 in yaml_only:
                continue  # YAML and YAML: reported already
            problems.append(
                Problem(path_of(layout.items[k]), f"duplicate {kind} id '{eid}' (first at {layout.describe(earlier)})")
            )
        else:
            rows_of.setdefault(k, []).append((position - layout.starts[k], eid, earlier))
    for k, found in rows_of.items():
        row, eid, earlier = found[0]
        problems.append(
            row_problem(
                (layout.key, layout.items[k]),
                layout.tables[k],
                [r for r, _, _ in found],
                "id",
                f"duplicate {kind} id '{eid}' (first at {layout.describe(earlier)})",
            )
        )


def resolve(scenario: Scenario, tables: Tables | None = None) -> tuple[Topology, list[Problem]]:
    """Check the cross-references of `scenario` (whose table items were read into `tables`)."""
    return _Resolver(scenario, tables if tables is not None else Tables()).run()


class _Resolver:
    """One resolution: the problems found so far and what the element lists share (the
    points' ids, the springs' ends). The lists are resolved in their order in the format:
    points, springs, rotational springs, loads; then the counts and the metrics."""

    def __init__(self, scenario: Scenario, tables: Tables):
        self.scenario, self.tables = scenario, tables
        self.problems: list[Problem] = []

    def add(self, path, message: str) -> None:
        self.problems.append(Problem(tuple(path), message))

    def run(self) -> tuple[Topology, list[Problem]]:
        scenario = self.scenario
        for name in scenario.parameters:
            if not name.isidentifier():
                self.add(("parameters", name), f"'{name}' is not a valid parameter name (letters, digits, _)")
            elif name in CONSTANTS or name in FUNCTIONS:
                self.add(("parameters", name), f"'{name}' is a built-in name and cannot be a parameter")
        self.points, self.point_ids, self.lookup = _Points(scenario, self.tables, self).resolve()
        if scenario.solver.control == "arc_length" and self.points.prescribed:
            moving = [self.point_ids[i] for i in self.points.prescribed]
            self.add(
                ("solver", "control"),
                f"arc_length follows the loads, its load factor found with the displacements: no motion can be "
                f"prescribed ({len(moving)} point(s) have one, the first '{moving[0]}'); hold points with `fixed`, "
                "or drive them with control: time",
            )
        springs = _Springs(self).resolve()
        rotational = _RotationalSprings(self, springs).resolve()
        for n, load in enumerate(scenario.loads):
            self.point_ref(("loads", n, "point"), load.point)
        for path, message in timeline.problems(scenario.solver, scenario.output):  # counts the engine can run
            self.add(path, message)
        if scenario.metrics:
            self.problems.extend(metric_problems(scenario, self.lookup.index, springs.ids, rotational.ids))
        if scenario.pressures or scenario.gas or scenario.fluid:
            self.problems.extend(
                pressure_problems(scenario, springs.ids, springs.i, springs.j, self.points.x, self.points.y)
            )
        if scenario.contact is not None and scenario.contact.radius is None and not np.any(self.points.radius > 0):
            self.add(
                ("contact",),
                "no point has a contact radius: give contact.radius (every point's), or a `radius` "
                "on points or generators",
            )
        if scenario.contact is not None and scenario.solver.method == "static":
            self.add(
                ("contact",),
                "the static analysis (solver.method: static) has no contact tangent: leave `contact` "
                "out, or use a dynamic method",
            )
        if scenario.contact is None and np.any(self.points.radius > 0):
            where = int(np.argmax(self.points.radius > 0))
            self.add(
                ("points",),
                f"point '{self.point_ids[where]}' has a contact radius, but the scenario has no `contact` "
                "(its law): give one, or leave the radii out",
            )
        topology = Topology(
            self.point_ids,
            springs.ids,
            rotational.ids,
            self.points,
            springs.columns(),
            rotational.columns(),
            self.lookup.index,
        )
        return topology, self.problems

    def point_ref(self, path, ref) -> int | None:
        found = self.lookup.get(ref)
        if found is None:
            self.add(path, f"unknown point '{ref}'")
        return found

    def law_ref(self, path, ref) -> None:
        if isinstance(ref, str) and ref not in self.scenario.functions:
            known = ", ".join(self.scenario.functions) or "none defined"
            self.add(path, f"unknown function '{ref}' (functions: {known})")


def _sizes(items: list, tables: dict, table_kind: type) -> int:
    """How many elements a list declares: one per YAML item, one per row of a table item."""
    return sum(
        len(tables[n]) if n in tables else 0 if isinstance(item, table_kind) else 1 for n, item in enumerate(items)
    )


def _each_item(items: list, tables: dict, from_table: type, on_table, on_yaml) -> None:
    """Visit a list's items in order with the position of their first element:
    `on_table(n, item, table, position)` for a table item that was read (one element per
    row), `on_yaml(n, item, position)` for the others (one element each)."""
    position = 0
    for n, item in enumerate(items):
        if isinstance(item, from_table):
            table = tables.get(n)
            if table is not None:
                on_table(n, item, table, position)
                position += len(table)
        else:
            on_yaml(n, item, position)
            position += 1


class _Elements:
    """One list of spring-like elements (springs, rotational springs) being resolved: YAML
    items and table items in declaration order, each element's law slot, its id."""

    key: str
    """The list in the YAML: 'springs', 'rotational_springs'."""
    from_table: type
    """The model of an item that names a table file."""

    def __init__(self, resolver: _Resolver):
        self.r = resolver
        self.items = getattr(resolver.scenario, self.key)
        self.tables = getattr(resolver.tables, self.key)
        self.total = _sizes(self.items, self.tables, self.from_table)
        self.law = np.zeros(self.total, dtype=np.int64)
        self.laws = _Laws(resolver.scenario.functions)
        self.layout = _Layout(self.key)
        self.ids = Names()
        self.named = False  # some element gives its id (else all ids are the default ones)
        self.yaml_items: set[int] = set()

    def _each_item(self) -> None:
        _each_item(self.items, self.tables, self.from_table, self._table, self._yaml)

    def _table(self, n: int, item, table, position: int) -> None:
        raise NotImplementedError

    def _yaml(self, n: int, item, position: int) -> None:
        raise NotImplementedError


class _Springs(_Elements):
    """The translational springs: ends, rest lengths, laws and ids, in declaration order."""

    key, from_table = "springs", SpringsFromTable

    def __init__(self, resolver: _Resolver):
        super().__init__(resolver)
        self.i, self.j = np.full(self.total, -1, dtype=np.int64), np.full(self.total, -1, dtype=np.int64)
        self.rest = np.full(self.total, np.nan)
        self.index: dict[str, int] = {}
        self.point_names = None
        self._by_id: _Lookup | None = None
        self._pairs: _Pairs | None = None

    def resolve(self) -> _Springs:
        self._each_item()
        r = self.r
        if self.tables and _may_repeat(self.ids, self.named, r.lookup, self.i, self.j, len(r.point_ids)):
            _duplicates(
                list(self.ids), self.layout, self.yaml_items, "spring", lambda n: ("springs", n, "id"), r.problems
            )
        return self

    def _table(self, n: int, item: SpringsFromTable, table, position: int) -> None:
        r, problems, points = self.r, self.r.problems, self.r.points
        path, stop = ("springs", n), position + len(table)
        self.layout.add(n, position, table)
        a, b = r.lookup.find(table.point1), r.lookup.find(table.point2)
        _unknown_rows(problems, path, table, a, table.point1, "point1", "point")
        _unknown_rows(problems, path, table, b, table.point2, "point2", "point")
        known = (a >= 0) & (b >= 0)
        same = known & (a == b)
        if same.any():
            ref = id_strings(table.point1[same][:1])[0]
            problems.append(
                row_problem(path, table, same, "point2", f"a spring joins two different points, not '{ref}' twice")
            )
        coincide = known & ~same
        coincide[coincide] = (points.x[a[coincide]] == points.x[b[coincide]]) & (
            points.y[a[coincide]] == points.y[b[coincide]]
        )
        if coincide.any():
            first = int(np.flatnonzero(coincide)[0])
            problems.append(
                row_problem(
                    path,
                    table,
                    coincide,
                    "point2",
                    f"points '{r.point_ids[a[first]]}' and '{r.point_ids[b[first]]}' "
                    "coincide: a zero-length spring has no direction",
                )
            )
        self.i[position:stop], self.j[position:stop] = a, b
        self.rest[position:stop] = table.rest_length
        if isinstance(item.function, str):
            r.law_ref(path + ("function",), item.function)
        self.laws.of_table(path, table, item.function, self.law[position:stop], problems, "force")
        given = id_strings(table.ids) if table.ids is not None else None
        self.named = self.named or (given is not None and any(given))
        if known.all():  # '<point1>-<point2>' from the points' own ids, when first used
            if self.point_names is None:
                self.point_names = np.array(r.point_ids, dtype=object)
            self.ids.pairs(self.point_names, self.i[position:stop], self.j[position:stop], given)
        else:
            first, second = id_strings(table.point1), id_strings(table.point2)
            self.ids.extend([g or f"{p}-{q}" for g, p, q in zip(given or [""] * len(first), first, second)])

    def _yaml(self, n: int, spring, position: int) -> None:
        r, points = self.r, self.r.points
        self.layout.add(n, position)
        self.yaml_items.add(len(self.layout.items) - 1)
        a, b = spring.points
        sid = spring.id if spring.id is not None else f"{a}-{b}"
        if sid in self.index:
            hint = "" if spring.id is not None else " (the default id is '<point1>-<point2>'; give one an id)"
            r.add(
                ("springs", n, "id") if spring.id is not None else ("springs", n),
                f"duplicate spring id '{sid}' (first at {self.layout.describe(self.index[sid])}){hint}",
            )
        else:
            self.index[sid] = position
        self.ids.extend([sid])
        self.named = self.named or spring.id is not None
        i, j = r.point_ref(("springs", n, "points", 0), a), r.point_ref(("springs", n, "points", 1), b)
        r.law_ref(("springs", n, "function"), spring.function)
        self.law[position] = self.laws.slot(spring.function)
        if spring.rest_length is not None:
            self.rest[position] = spring.rest_length
        if i is not None and j is not None:
            if i == j:
                r.add(("springs", n, "points"), f"a spring joins two different points, not '{a}' twice")
            elif math.hypot(points.x[j] - points.x[i], points.y[j] - points.y[i]) == 0.0:
                r.add(
                    ("springs", n, "points"), f"points '{a}' and '{b}' coincide: a zero-length spring has no direction"
                )
        self.i[position] = i if i is not None else -1
        self.j[position] = j if j is not None else -1

    def by_id(self) -> _Lookup:
        """Spring ids -> indices (built when a rotational spring first names a spring)."""
        if self._by_id is None:
            self._by_id = _Lookup(self.index if not self.tables else dict(zip(self.ids, range(self.total))))
        return self._by_id

    def pairs(self) -> _Pairs:
        """The spring that joins two points (built when a rotational spring first names points)."""
        if self._pairs is None:
            self._pairs = _Pairs(self.i, self.j, len(self.r.point_ids))
        return self._pairs

    def columns(self) -> SpringColumns:
        return SpringColumns(self.i, self.j, self.rest, self.law, self.laws.laws)


class _RotationalSprings(_Elements):
    """The rotational springs: their two springs, oriented around the shared point."""

    key, from_table = "rotational_springs", RotationalSpringsFromTable

    def __init__(self, resolver: _Resolver, springs: _Springs):
        super().__init__(resolver)
        self.springs = springs
        total = self.total
        self.ends = {name: np.full(total, -1, dtype=np.int64) for name in ("spring1", "spring2", "i", "j", "k")}
        self.flips = np.zeros((2, total), dtype=bool)
        self.rest, self.correct = np.full(total, np.nan), np.zeros(total, dtype=bool)
        self.seen: dict[str, int] = {}

    def resolve(self) -> _RotationalSprings:
        self._each_item()
        if self.tables and self.named and len(set(self.ids)) < len(self.ids):
            _duplicates(
                self.ids,
                self.layout,
                self.yaml_items,
                "rotational spring",
                lambda n: ("rotational_springs", n, "id"),
                self.r.problems,
            )
        return self

    def _store(self, where, springs, joint) -> None:
        """Springs (s1, s2) and their orientation (i, j, k, flip1, flip2) at `where`."""
        self.ends["spring1"][where], self.ends["spring2"][where] = springs
        for name, values in zip(("i", "j", "k"), joint[:3]):
            self.ends[name][where] = values
        self.flips[0, where], self.flips[1, where] = joint[3], joint[4]

    def _table(self, n: int, item: RotationalSpringsFromTable, table, position: int) -> None:
        r, si, sj = self.r, self.springs.i, self.springs.j
        path, stop = ("rotational_springs", n), position + len(table)
        part = slice(position, stop)
        self.layout.add(n, position, table)
        s1, s2, ok = self._by_springs(path, table) if table.springs is not None else self._by_points(path, table)
        where = np.flatnonzero(ok)
        self._store(position + where, (s1[where], s2[where]), _joints(s1[where], s2[where], si, sj)[:5])
        self.rest[part] = table.rest_angle
        self.correct[part] = (
            item.correct_angle
            if table.correct_angle is None
            else np.where(table.correct_angle >= 0, table.correct_angle == 1, item.correct_angle)
        )
        if isinstance(item.function, str):
            r.law_ref(path + ("function",), item.function)
        self.laws.of_table(path, table, item.function, self.law[part], r.problems, "moment")
        given = id_strings(table.ids) if table.ids is not None else None
        self.named = self.named or (given is not None and any(given))
        self.ids.numbered(position, stop, given)

    def _by_springs(self, path: tuple, table) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rows that name two springs: (spring1, spring2, usable) of each row."""
        problems, si, sj = self.r.problems, self.springs.i, self.springs.j
        s1, s2 = (self.springs.by_id().find(refs) for refs in table.springs)
        _unknown_rows(problems, path, table, s1, table.springs[0], "spring1", "spring")
        _unknown_rows(problems, path, table, s2, table.springs[1], "spring2", "spring")
        ok = (s1 >= 0) & (s2 >= 0)
        if ok.any():
            rows = np.flatnonzero(ok)
            a, b = s1[rows], s2[rows]
            shared = _joints(a, b, si, sj)[5]
            resolved = (si[a] >= 0) & (sj[a] >= 0) & (si[b] >= 0) & (sj[b] >= 0)
            for bad, why in (
                (resolved & (a == b), "are the same spring"),
                (resolved & (a != b) & (shared == 2), "join the same two points"),
                (resolved & (a != b) & (shared == 0), "share no point"),
            ):
                if bad.any():
                    first = int(rows[bad][0])
                    names = id_strings(table.springs[0][first : first + 1]) + id_strings(
                        table.springs[1][first : first + 1]
                    )
                    problems.append(
                        row_problem(path, table, rows[bad], "spring2", f"springs '{names[0]}' and '{names[1]}' {why}")
                    )
            ok[rows[~(resolved & (a != b) & (shared == 1))]] = False
        return s1, s2, ok

    def _by_points(self, path: tuple, table) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rows that name three points: (spring1, spring2, usable) of each row."""
        r = self.r
        ends = [r.lookup.find(refs) for refs in table.points]
        for refs, found, column in zip(table.points, ends, ("point_i", "point_j", "point_k")):
            _unknown_rows(r.problems, path, table, found, refs, column, "point")
        pi, pj, pk = ends
        known = (pi >= 0) & (pj >= 0) & (pk >= 0)
        alike = known & ((pi == pj) | (pj == pk) | (pi == pk))
        if alike.any():
            r.problems.append(row_problem(path, table, alike, "point_k", "the three points must be different"))
        usable = known & ~alike
        s1, s2 = self.springs.pairs().find(pi, pj), self.springs.pairs().find(pj, pk)
        for found, (p, q) in ((s1, (pi, pj)), (s2, (pj, pk))):
            missing = usable & (found < 0)
            if missing.any():
                first = int(np.flatnonzero(missing)[0])
                r.problems.append(
                    row_problem(
                        path,
                        table,
                        missing,
                        "point_j",
                        f"no spring joins '{r.point_ids[p[first]]}' and '{r.point_ids[q[first]]}'",
                    )
                )
        return s1, s2, usable & (s1 >= 0) & (s2 >= 0)

    def _yaml(self, n: int, rot, position: int) -> None:
        r = self.r
        self.layout.add(n, position)
        self.yaml_items.add(len(self.layout.items) - 1)
        rid = rot.id if rot.id is not None else f"r{position}"
        if rid in self.seen:
            r.add(
                ("rotational_springs", n, "id"),
                f"duplicate rotational spring id '{rid}' (first at {self.layout.describe(self.seen[rid])})",
            )
        self.seen.setdefault(rid, position)
        self.ids.extend([rid])
        self.named = self.named or rot.id is not None
        r.law_ref(("rotational_springs", n, "function"), rot.function)
        self.law[position] = self.laws.slot(rot.function)
        if rot.rest_angle is not None:
            self.rest[position] = rot.rest_angle
        self.correct[position] = rot.correct_angle
        joint = self._yaml_by_springs(n, rot) if rot.springs is not None else self._yaml_by_points(n, rot)
        if joint is not None:
            self._store(position, (joint.spring1, joint.spring2), (joint.i, joint.j, joint.k, joint.flip1, joint.flip2))

    def _yaml_by_springs(self, n: int, rot) -> RotationalJoint | None:
        r, si, sj = self.r, self.springs.i, self.springs.j
        refs = []
        for m, sref in enumerate(rot.springs):
            found = self.springs.by_id().get(sref)
            if found is None:
                r.add(("rotational_springs", n, "springs", m), f"unknown spring '{sref}'")
            else:
                refs.append(found)
        if len(refs) < 2:
            return None
        joint = _joint(refs[0], refs[1], si, sj)
        if joint is None:
            s1, s2 = rot.springs
            shared = {si[refs[0]], sj[refs[0]]} & {si[refs[1]], sj[refs[1]]}
            why = (
                "are the same spring"
                if refs[0] == refs[1]
                else ("join the same two points" if len(shared) == 2 else "share no point")
            )
            if -1 not in shared:
                r.add(("rotational_springs", n, "springs"), f"springs '{s1}' and '{s2}' {why}")
        return joint

    def _yaml_by_points(self, n: int, rot) -> RotationalJoint | None:
        r = self.r
        idx = [r.point_ref(("rotational_springs", n, "points", m), ref) for m, ref in enumerate(rot.points)]
        if None in idx:
            return None
        i, j, k = idx
        if len({i, j, k}) < 3:
            r.add(("rotational_springs", n, "points"), "the three points must be different")
            return None
        found = []
        for a, b in ((i, j), (j, k)):
            s = self.springs.pairs().get(a, b)
            if s is None:
                r.add(("rotational_springs", n, "points"), f"no spring joins '{r.point_ids[a]}' and '{r.point_ids[b]}'")
            found.append(s)
        if None in found:
            return None
        return _joint(found[0], found[1], self.springs.i, self.springs.j)

    def columns(self) -> RotationalColumns:
        e = self.ends
        return RotationalColumns(
            e["spring1"],
            e["spring2"],
            e["i"],
            e["j"],
            e["k"],
            self.flips[0],
            self.flips[1],
            self.rest,
            self.correct,
            self.law,
            self.laws.laws,
        )


def _may_repeat(ids: Names, named: bool, lookup: _Lookup, i: np.ndarray, j: np.ndarray, n_points: int) -> bool:
    """Whether two springs may share an id. When every id is '<point1>-<point2>' of integer
    point ids, two ids are equal exactly when the ordered pairs of points are (no text needed)."""
    if not named and lookup.int_keys is not None:
        known = (i >= 0) & (j >= 0)
        keys = np.sort(i[known] * max(n_points, 1) + j[known])  # (np.unique hashes: several times slower)
        return bool(np.any(keys[1:] == keys[:-1]))
    return len(set(ids)) < len(ids)


class _Points:
    """The points: their columns, ids and id lookup; duplicate ids and conflicting motions
    reported."""

    def __init__(self, scenario: Scenario, tables: Tables, resolver: _Resolver):
        self.r, self.items, self.tables = resolver, scenario.points, tables
        total = self.total = _sizes(self.items, tables.points, PointsFromTable)
        self.x, self.y, self.mass, self.vx, self.vy = (np.zeros(total) for _ in range(5))
        self.fixed = np.zeros((total, 4), dtype=bool)
        self.damping = np.zeros((total, 4))
        self.radius = np.full(total, np.nan)
        if scenario.damping is not None:
            self.damping[:] = _damping_row(scenario.damping)
        self.ids: list[str] = []
        self.index: dict[str, int] = {}
        self.int_keys = np.zeros(total, dtype=np.int64)
        self.all_int = True
        self.layout = _Layout("points")
        self.yaml_at: list[int] = []
        self.yaml_points: list = []
        self.starts: dict[int, int] = {}

    def resolve(self) -> tuple[PointColumns, list[str], _Lookup]:
        _each_item(self.items, self.tables.points, PointsFromTable, self._table, self._yaml)
        prescribed = self._yaml_columns()
        for (n, row), motion in self.tables.prescribed.items():
            if n in self.starts:
                prescribed[self.starts[n] + row] = motion
        mass = self.mass
        if self.total and not math.isfinite(float(mass.max()) / float(mass.min())):
            self.r.problems.append(_mass_ratio_problem(mass, self.ids, self.layout))
        columns = PointColumns(
            self.x,
            self.y,
            mass,
            self.vx,
            self.vy,
            self.fixed,
            self.damping,
            dict(sorted(prescribed.items())),
            self.radius,
        )
        return columns, self.ids, _Lookup(self.index, self.int_keys if self.all_int and self.total else None)

    def _table(self, n: int, item: PointsFromTable, table, position: int) -> None:
        stop = position + len(table)
        part = slice(position, stop)
        self.layout.add(n, position, table)
        self.starts[n] = position
        for column, values in (
            (self.x, table.x),
            (self.y, table.y),
            (self.mass, table.mass),
            (self.vx, table.vx),
            (self.vy, table.vy),
        ):
            column[part] = values
        self.fixed[part] = table.fixed
        if item.damping is not None:
            self.damping[part] = _damping_row(item.damping)
        new = id_strings(table.ids)
        if table.ids.dtype.kind in "iu":
            self.int_keys[part] = table.ids
        else:
            self.all_int = False
        index = self.index
        fresh = dict(zip(new, range(position, stop)))
        if len(fresh) < len(new) or not fresh.keys().isdisjoint(index):
            rows, earlier = [], []
            for row, pid in enumerate(new):
                first = index.setdefault(pid, position + row)
                if first != position + row:
                    rows.append(row)
                    earlier.append(first)
            self.r.problems.append(
                row_problem(
                    ("points", n),
                    table,
                    rows,
                    "id",
                    f"duplicate point id '{new[rows[0]]}' (first at {self.layout.describe(earlier[0])})",
                )
            )
        else:
            index.update(fresh)
        self.ids.extend(new)

    def _yaml(self, n: int, point, position: int) -> None:
        add = self.r.add
        self.layout.add(n, position)
        if point.id in self.index:
            add(
                ("points", n, "id"),
                f"duplicate point id '{point.id}' (first at {self.layout.describe(self.index[point.id])})",
            )
        else:
            self.index[point.id] = position
        held = set(point.fixed)
        for var in point.prescribed:
            if var in held:
                add(("points", n, "prescribed", var), f"'{var}' is both fixed and prescribed")
        for pos, vel in (("x", "vx"), ("y", "vy")):
            if pos in point.prescribed and (vel in point.prescribed or vel in held):
                add(
                    ("points", n, "prescribed", pos),
                    f"prescribing {pos} also sets {vel}; do not fix or prescribe {vel} as well",
                )
            if pos in held and vel in point.prescribed:
                add(("points", n, "prescribed", vel), f"{pos} is fixed, so {vel} is 0; it cannot be prescribed")
        if self.all_int:
            key = _canonical_int(point.id)
            if key is None:
                self.all_int = False
            else:
                self.int_keys[position] = key
        self.ids.append(point.id)
        self.yaml_at.append(position)
        self.yaml_points.append(point)

    def _yaml_columns(self) -> dict[int, dict]:
        """The columns of the points written in the YAML, filled at once; their motions."""
        prescribed: dict[int, dict] = {}
        if not self.yaml_points:
            return prescribed
        points = self.yaml_points
        at = np.array(self.yaml_at, dtype=np.int64)
        for column, name in ((self.x, "x"), (self.y, "y"), (self.mass, "mass")):
            column[at] = [getattr(p, name) for p in points]
        self.vx[at] = [p.velocity[0] for p in points]
        self.vy[at] = [p.velocity[1] for p in points]
        for k, var in enumerate(STATE_VARIABLES):
            self.fixed[at, k] = [var in p.fixed for p in points]
        for where, point in zip(self.yaml_at, points):
            if point.damping is not None:
                self.damping[where] = _damping_row(point.damping)
            if point.radius is not None:
                self.radius[where] = point.radius
            if point.prescribed:
                prescribed[where] = dict(point.prescribed)
        return prescribed


def _mass_ratio_problem(mass: np.ndarray, ids: list[str], layout: _Layout) -> Problem:
    """The lightest point, when the heaviest is more than ~1.8e308 times heavier: a ratio
    beyond the floats, which no scene in any units has (it is a typo or a unit slip)."""
    light, heavy = int(np.argmin(mass)), int(np.argmax(mass))
    k = bisect_right(layout.starts, light) - 1
    table = layout.tables[k]
    path = ("points", layout.items[k]) + (("mass",) if table is None else ())
    where = "" if table is None else f"{table.where(light - layout.starts[k])}, column mass: "
    return Problem(
        path,
        f"{where}point '{ids[light]}' has mass {mass[light]:g} kg and point '{ids[heavy]}' "
        f"({layout.describe(heavy)}) {mass[heavy]:g} kg: their ratio is beyond the floats "
        f"(> 1.8e308); choose units in which the masses are ordinary numbers",
    )


def _joint(s1: int, s2: int, spring_i: np.ndarray, spring_j: np.ndarray) -> RotationalJoint | None:
    """Orient springs s1, s2 as i→j and j→k around their shared point j, or None."""
    if s1 == s2:
        return None
    a1, b1 = int(spring_i[s1]), int(spring_j[s1])
    a2, b2 = int(spring_i[s2]), int(spring_j[s2])
    shared = {a1, b1} & {a2, b2}
    if len(shared) != 1 or -1 in shared:
        return None
    (j,) = shared
    i = a1 if b1 == j else b1
    k = b2 if a2 == j else a2
    return RotationalJoint(s1, s2, i, j, k, flip1=(a1 == j), flip2=(b2 == j))
