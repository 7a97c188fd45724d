"""Point selections resolved to point ids: by name ('beam1.end', 'block.top'), list,
region or nearness, over the points of the scenario being expanded (the user's and the
generated ones); the grammar of a selection is in structures.py."""

from __future__ import annotations

import math
from typing import Optional

from pydantic import TypeAdapter, ValidationError

from ..errors import Problem
from ..expressions import ExpressionError, evaluate
from .structures import Selection, SelectionQuery
from .words import listing

SELECTION = TypeAdapter(Selection)


class PointIndex:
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


def plain_number(value, parameters) -> Optional[float]:
    """A coordinate as written (a number or an expression over `parameters`), or None where
    it is not one (the validation of the point says why)."""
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


class Selector:
    """Resolves selections over a PointIndex and the generators' named selections."""

    def __init__(self, points: PointIndex, selections: dict[str, list[str]], generator_names: list[str]):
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
        pool = [
            n
            for n in range(len(pts.ids))
            if pts.ids[n] not in pts.ghosts
            and pts.xy[n][0] is not None
            and pts.xy[n][1] is not None
            and (query.of is None or pts.owner[n] == query.of)
        ]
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


def some_points(ref, selector: Selector, path: tuple, context: dict) -> tuple[object, Optional[Problem]]:
    """The point ids of a selection (a point id, a name, a list, a region or {near: ...}),
    as a list; the selection as it is with a problem where it selects none or is invalid."""
    try:
        selection = SELECTION.validate_python(ref, context=context)
        ids = selector.select(selection)
    except ValidationError as exc:
        return ref, Problem(path, exc.errors(include_url=False)[0]["msg"])
    except ValueError as exc:
        return ref, Problem(path, str(exc))
    if not ids:
        return ref, Problem(path, "the selection holds no point")
    return ids, None


def one_point(ref, selector: Selector, path: tuple, context: dict) -> tuple[object, Optional[Problem]]:
    """A point id as it is, or the point of a selection that selects exactly one point."""
    hint = {"loads": " (a load takes a selection as `points:`)", "metrics": " (or sum them: `sum: true`)"}.get(
        path[0], ""
    )
    if isinstance(ref, (str, int)) and not isinstance(ref, bool):
        name = str(ref)
        if name in selector.points.index or name not in selector.selections:
            return ref, None  # a point id, or an unknown one (the topology reports it)
        ids, what = selector.selections[name], f"'{name}' selects {{count}} points"
    elif isinstance(ref, (dict, list)):
        try:
            selection = SELECTION.validate_python(ref, context=context)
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
    shown = listing(ids, 5, count=False)
    return ref, Problem(path, f"{what.format(count=len(ids))} ({shown}); one point belongs here{hint}")
