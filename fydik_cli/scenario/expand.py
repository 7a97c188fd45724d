"""Generators, supports and selections expanded into an ordinary scenario's data.

`expand(data, parameters, source)` rewrites the parsed YAML data (after --set overrides
and parameters, before `Scenario.model_validate`): generated points, springs and
rotational springs are appended after the user's own, supports are written into the
points' `fixed`/`prescribed`, loads on selections and line loads along beams become one
load per point, and a one-point selection (`beam1.end`, `{near: [x, y]}`) used where a
point id belongs is replaced by the id. What reaches the Scenario model is an ordinary
scenario (`fydik expand` prints it: expanded.py). `expand_with_tables` does the same with
the points of table files visible to supports and selections.
"""

from __future__ import annotations

import re
import typing
from dataclasses import dataclass
from functools import cache
from typing import Optional

from pydantic import TypeAdapter, ValidationError

from ..errors import Problem
from .base import STATE_VARIABLES, mass_problem
from .builders import MAX_POINTS, BuildError, Built, build
from .builders.lattices import LAW, STIFFNESS_FIELD, main_stiffness
from .laws import Law
from .metrics import POINT_METRICS
from .models import Load
from .problems import Validated, pydantic_problems
from .selections import PointIndex, Selector, one_point, plain_number, some_points
from .structures import GENERATOR_TYPES, Continuum, Support
from .tables import Tables, id_strings
from .timefunctions import TimeFunction
from .words import did_you_mean, listing

ELEMENT_LISTS = ("points", "springs", "rotational_springs")
"""The lists that generators add to."""
LOAD_ON_SELECTION = ("points", "total_force", "beam", "line_load")
"""Keys of a load that expansion turns into one load per point."""


def needs_expansion(data: dict) -> bool:
    """Whether the data has anything `expand` rewrites: generators, supports, loads on
    selections or along beams, or a selection where one point belongs."""
    if "generators" in data or "supports" in data:
        return True
    loads, metrics = data.get("loads"), data.get("metrics")
    return (
        isinstance(loads, list)
        and any(
            isinstance(load, dict)
            and (any(key in load for key in LOAD_ON_SELECTION) or isinstance(load.get("point"), (dict, list)))
            for load in loads
        )
    ) or (
        isinstance(metrics, list)
        and any(isinstance(m, dict) and isinstance(m.get("at"), (dict, list)) for m in metrics)
    )


def expand(data: dict, parameters: dict[str, float], source=None) -> tuple[dict, list[Problem]]:
    """Expand generators, supports and selections into an ordinary scenario's data.

    Returns the new data (the input is not modified) and the problems found, each with its
    path into the YAML; with problems the data is not to be used. Data without generators,
    supports or loads on selections is returned as it is. The user's points, springs,
    rotational springs and loads keep their places (so that later problems point at the
    right lines); generated ones follow them. An entry that nothing changed is the same
    object in the result (expand_with_tables relies on both)."""
    if not isinstance(data, dict) or not needs_expansion(data):
        return data, []
    context = {"parameters": parameters}
    lists, problems = _lists(data)
    generators, found = _generators(data, context)
    raw_supports, supports, more = _supports(data, context)
    problems += found + more
    if problems:
        return data, problems
    problems = _duplicate_names(generators)
    if problems:
        return data, problems
    built, problems = _build_all(generators)
    if problems:
        return data, problems
    selector, user_point_at, problems = _index(lists, generators, built, parameters, source)
    if problems:
        return data, problems
    problems = _apply_supports(lists["points"], user_point_at, built, raw_supports, supports, selector)
    problems += _expand_loads(lists["loads"], generators, built, selector, context)
    problems += _point_references(lists, selector, context)
    if problems:
        return data, problems
    return _assembled(data, lists, built), []


def _problems_of(exc: ValidationError, raw, prefix: tuple, model: Validated) -> list[Problem]:
    return [Problem(prefix + p.path, p.message) for p in pydantic_problems(exc, raw, model)]


def _list_of(data: dict, key: str, message: str, problems: list[Problem]) -> list:
    """data[key] as a list (absent or null: empty); not a list: a problem, and empty."""
    value = data.get(key, [])
    if value is None:
        return []
    if not isinstance(value, list):
        problems.append(Problem((key,), message))
        return []
    return list(value)


def _lists(data: dict) -> tuple[dict[str, list], list[Problem]]:
    """Copies of the lists that expansion reads and appends to."""
    problems: list[Problem] = []
    lists = {
        key: _list_of(data, key, "must be a list", problems)
        for key in ("points", "springs", "rotational_springs", "loads", "metrics")
    }
    return lists, problems


def _generators(data: dict, context: dict) -> tuple[list[tuple], list[Problem]]:
    """(model, springs' law) of each generator entry (None where it is invalid)."""
    problems: list[Problem] = []
    raw = _list_of(data, "generators", "must be a list of generators (each with a type and a name)", problems)
    validated = []
    for n, entry in enumerate(raw):
        result, found = _validate_generator(entry, n, data, context)
        problems.extend(found)
        validated.append(result)
    return validated, problems


def _supports(data: dict, context: dict) -> tuple[list, list[Optional[Support]], list[Problem]]:
    """The raw `supports` entries and their models (None where one is invalid)."""
    problems: list[Problem] = []
    raw = _list_of(data, "supports", "must be a list of supports ({at: <selection>, fixed: [...]})", problems)
    supports = []
    for k, entry in enumerate(raw):
        try:
            supports.append(Support.model_validate(entry, context=context))
        except ValidationError as exc:
            problems.extend(_problems_of(exc, entry, ("supports", k), Support))
            supports.append(None)
    return raw, supports, problems


@cache
def _law_models() -> dict[str, type]:
    """Each law model by its `type` (read from the Law union)."""
    union = typing.get_args(Law)[0]
    return {typing.get_args(cls.model_fields["type"].annotation)[0]: cls for cls in typing.get_args(union)}


def _validate_generator(entry, n: int, data: dict, context: dict) -> tuple[object, list[Problem]]:
    where = ("generators", n)
    if not isinstance(entry, dict):
        return None, [Problem(where, "a generator is a mapping with a 'type' and a 'name'")]
    kind = entry.get("type")
    expected = ", ".join(f"'{t}'" for t in GENERATOR_TYPES)
    if kind is None:
        return None, [Problem(where, f"missing required key 'type' (one of {expected})")]
    if not isinstance(kind, str) or kind not in GENERATOR_TYPES:
        return None, [Problem(where + ("type",), f"unknown type {kind!r} (expected one of {expected})")]
    model = GENERATOR_TYPES[kind]
    raw_function = entry.get("function") if issubclass(model, Continuum) else None
    body = {key: value for key, value in entry.items() if not (key == "function" and raw_function is not None)}
    try:
        gen = model.model_validate(body, context=context)
    except ValidationError as exc:
        return None, _problems_of(exc, body, where, model)
    if raw_function is None:
        return (gen, None), []
    law_raw, problem = _lattice_law(raw_function, gen, data, where)
    if problem is not None:
        return None, [problem]
    try:
        law = LAW.validate_python(law_raw, context=context)
    except ValidationError as exc:
        return None, _problems_of(exc, law_raw, where + ("function",), LAW)
    return (gen, law), []


def _lattice_law(raw_function, gen, data: dict, where: tuple) -> tuple[object, Optional[Problem]]:
    """The law a lattice's `function` names or writes, with the main springs' stiffness k
    (each spring gets its own after the build)."""
    law_raw = raw_function
    if isinstance(raw_function, str):
        functions = data.get("functions") if isinstance(data.get("functions"), dict) else {}
        if raw_function not in functions:
            known = ", ".join(functions) or "none defined"
            return None, Problem(where + ("function",), f"unknown function '{raw_function}' (functions: {known})")
        law_raw = functions[raw_function]
    if isinstance(law_raw, dict):
        law_raw = dict(law_raw)
        kind_of_law = law_raw.get("type")
        cls = _law_models().get(kind_of_law) if isinstance(kind_of_law, str) else None
        if cls is not None and STIFFNESS_FIELD not in cls.model_fields:
            return None, Problem(
                where + ("function",),
                "the springs take their stiffness k from young_modulus: "
                "give a law that has one (such as linear, brittle, "
                f"softening or plastic), not '{law_raw['type']}'",
            )
        if cls is not None:
            law_raw[STIFFNESS_FIELD] = main_stiffness(gen)
    return law_raw, None


def _duplicate_names(generators: list[tuple]) -> list[Problem]:
    names: dict[str, int] = {}
    problems = []
    for n, (gen, _) in enumerate(generators):
        if gen.name in names:
            problems.append(
                Problem(
                    ("generators", n, "name"),
                    f"duplicate generator name '{gen.name}' (first at generators[{names[gen.name]}])",
                )
            )
        names.setdefault(gen.name, n)
    return problems


def _build_all(generators: list[tuple]) -> tuple[list[Built], list[Problem]]:
    """What each generator builds; every generated mass must be one, and all generators
    together may make at most MAX_POINTS points."""
    built: list[Built] = []
    problems: list[Problem] = []
    total = 0
    for n, (gen, law) in enumerate(generators):
        try:
            b = build(gen, law)
        except BuildError as exc:
            problems.append(Problem(("generators", n) + exc.where, exc.message))
            continue
        light = next(
            (
                (p["id"], why)
                for p in sorted(b.points, key=lambda p: p["id"] in b.ghosts)  # ghosts last
                if (why := mass_problem(p["mass"])) is not None
            ),
            None,
        )
        if light is not None:
            problems.append(Problem(("generators", n), f"the mass of point '{light[0]}' {light[1]}"))
            continue
        if gen.contact_radius is not None:  # the generator's contact radius on its points
            for p in b.points:
                if p["id"] not in b.ghosts:
                    p["radius"] = gen.contact_radius
        total += len(b.points)
        if total > MAX_POINTS:
            problems.append(Problem(("generators", n), f"the generators create more than {MAX_POINTS:,} points"))
            break
        built.append(b)
    return built, problems


def _user_ids(lists: dict[str, list], parameters: dict, points: PointIndex) -> tuple[dict, dict, dict]:
    """The ids of the user's points (added to `points`), springs and rotational springs,
    each -> its first index in its list."""
    user_point_at: dict[str, int] = {}
    for i, entry in enumerate(lists["points"]):
        if isinstance(entry, dict) and isinstance(entry.get("id"), (str, int)) and not isinstance(entry["id"], bool):
            pid = str(entry["id"])
            user_point_at.setdefault(pid, i)
            points.add(pid, plain_number(entry.get("x"), parameters), plain_number(entry.get("y"), parameters), None)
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
    return user_point_at, user_springs, user_rotational


def _index(
    lists: dict[str, list], generators: list[tuple], built: list[Built], parameters: dict, source
) -> tuple[Selector, dict[str, int], list[Problem]]:
    """Every point, user's and generated, for the selections; generated ids must not be
    the user's, nor selection names the user's point ids. Also the user's point ids ->
    their index in `points`."""

    def line(path) -> str:
        number = source.line_of(path) if source is not None else None
        return f" (line {number})" if number is not None else ""

    points = PointIndex()
    user_point_at, user_springs, user_rotational = _user_ids(lists, parameters, points)
    selections: dict[str, list[str]] = {}
    problems = []
    for n, ((gen, _), b) in enumerate(zip(generators, built)):
        clashes = []
        for table, kind, ids in (
            (user_point_at, "points", [p["id"] for p in b.points]),
            (user_springs, "springs", [s["id"] for s in b.springs]),
            (user_rotational, "rotational_springs", [r["id"] for r in b.rotational]),
            (user_point_at, "points", list(b.selections)),
        ):
            for gid in ids:
                if gid in table:
                    clashes.append(f"'{gid}' of {kind}[{table[gid]}]{line((kind, table[gid]))}")
        if clashes:
            shown = "; ".join(clashes[:3]) + (f"; and {len(clashes) - 3} more" if len(clashes) > 3 else "")
            problems.append(
                Problem(
                    ("generators", n, "name"), f"generated id{'s' if len(clashes) > 1 else ''} already taken: {shown}"
                )
            )
        for p in b.points:
            points.add(p["id"], p["x"], p["y"], gen.name)
        points.ghosts |= b.ghosts
        selections.update(b.selections)
    return Selector(points, selections, [gen.name for gen, _ in generators]), user_point_at, problems


def _apply_supports(
    user_points: list,
    user_point_at: dict[str, int],
    built: list[Built],
    raw_supports: list,
    supports: list[Support],
    selector: Selector,
) -> list[Problem]:
    """Each support written into its points' `fixed` and `prescribed` (a user's point is
    copied before it is changed, so that an unchanged one stays the same object)."""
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

    problems = []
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
    return problems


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


def _expand_loads(
    loads: list, generators: list[tuple], built: list[Built], selector: Selector, context: dict
) -> list[Problem]:
    """Loads on selections and along lines as one load per point (the first in the load's
    place, the others after every load), and a one-point selection as its point id."""
    lines = {name: segments for b in built for name, segments in b.lines.items()}
    kinds = {gen.name: gen.type for gen, _ in generators}
    problems: list[Problem] = []
    extra_loads = []
    for n, entry in enumerate(list(loads)):
        if not isinstance(entry, dict):
            continue
        if any(key in entry for key in LOAD_ON_SELECTION):
            expanded = _point_loads(entry, n, lines, kinds, selector, context, problems)
            if expanded:
                loads[n] = expanded[0]
                extra_loads.extend(expanded[1:])
        elif "point" in entry:
            pid, problem = one_point(entry["point"], selector, ("loads", n, "point"), context)
            if problem:
                problems.append(problem)
            elif pid != entry["point"]:
                loads[n] = {**entry, "point": pid}
    loads.extend(extra_loads)
    return problems


def _point_loads(
    entry: dict, n: int, lines: dict, kinds: dict, selector: Selector, context: dict, problems: list[Problem]
) -> list[dict]:
    """The point loads of a load on a selection or along a line ([] with a problem)."""
    try:
        load = Load.model_validate(entry, context=context)
    except ValidationError as exc:
        problems.extend(_problems_of(exc, entry, ("loads", n), Load))
        return []
    if load.beam is not None:
        shares, problem = _tributary(load.beam, lines, kinds, ("loads", n, "beam"))
        if problem:
            problems.append(problem)
            return []
        (qx, qy), ids = load.line_load, list(shares)
        forces = [[qx * shares[pid], qy * shares[pid]] for pid in ids]
    else:
        try:
            ids = selector.select(load.points)
        except ValueError as exc:
            problems.append(Problem(("loads", n, "points"), str(exc)))
            return []
        if load.total_force is not None:
            force = [load.total_force[0] / len(ids), load.total_force[1] / len(ids)]
        else:
            force = entry["force"]
        forces = [list(force) for _ in ids]
    rest = {key: value for key, value in entry.items() if key not in ("force", *LOAD_ON_SELECTION)}
    return [{"point": pid, "force": force, **rest} for pid, force in zip(ids, forces)]


def _tributary(name: str, lines: dict, kinds: dict, path: tuple) -> tuple[dict[str, float], Optional[Problem]]:
    """Each point's tributary length along a line: half of each segment next to it."""
    if name not in lines:
        if name in kinds:
            return {}, Problem(
                path,
                f"'{name}' is a {kinds[name]}: a line_load acts along a beam, polyline, "
                "arc, ring or frame (or a frame member)",
            )
        known = listing(lines) if lines else "none: the scenario has no beam, polyline, arc, ring or frame"
        return {}, Problem(
            path, f"unknown beam '{name}'{did_you_mean(name, lines)} (lines that take a line_load: {known})"
        )
    shares: dict[str, float] = {}
    for first, second, length in lines[name]:
        for pid in (first, second):
            shares[pid] = shares.get(pid, 0.0) + length / 2
    return shares, None


def _point_references(lists: dict[str, list], selector: Selector, context: dict) -> list[Problem]:
    """One-point selections where a point id belongs (a spring's or rotational spring's
    points, a point metric's `at`) replaced by the id."""
    problems = []
    for key in ("springs", "rotational_springs"):
        for n, entry in enumerate(lists[key]):
            if isinstance(entry, dict) and isinstance(entry.get("points"), list):
                refs = list(entry["points"])
                for m, ref in enumerate(refs):
                    if isinstance(ref, str):
                        pid, problem = one_point(ref, selector, (key, n, "points", m), context)
                        if problem:
                            problems.append(problem)
                        refs[m] = pid
                if refs != entry["points"]:
                    lists[key][n] = {**entry, "points": refs}
    for n, entry in enumerate(lists["metrics"]):
        variable = entry.get("variable") if isinstance(entry, dict) else None
        if isinstance(variable, str) and variable in POINT_METRICS and "at" in entry:
            resolve = some_points if entry.get("sum") is True else one_point  # a sum takes many points
            pid, problem = resolve(entry["at"], selector, ("metrics", n, "at"), context)
            if problem:
                problems.append(problem)
            elif pid != entry["at"]:
                lists["metrics"][n] = {**entry, "at": pid}
    return problems


def _assembled(data: dict, lists: dict[str, list], built: list[Built]) -> dict:
    """The expanded data: every key in its place, the generated elements after the user's,
    the element lists that only generators make where `generators` was."""
    new_lists = {
        "points": lists["points"] + [p for b in built for p in b.points],
        "springs": lists["springs"] + [s for b in built for s in b.springs],
        "rotational_springs": lists["rotational_springs"] + [r for b in built for r in b.rotational],
        "loads": lists["loads"],
        "metrics": lists["metrics"],
    }
    out: dict = {}
    for key, value in data.items():
        if key in ("generators", "supports"):
            for missing in ELEMENT_LISTS:
                if missing not in data and missing not in out and new_lists[missing]:
                    out[missing] = new_lists[missing]
            continue
        out[key] = new_lists[key] if key in new_lists and isinstance(value, (list, type(None))) else value
    for missing in ELEMENT_LISTS:
        if missing not in out and new_lists[missing]:
            out[missing] = new_lists[missing]
    return out


# --- generators, supports and selections over table points ---------------------------------


@dataclass(frozen=True)
class _Owner:
    """Where the stubs of one points table stand in the temporary list of points."""

    item: int
    table: object
    start: int
    stop: int


def expand_with_tables(data: dict, parameters: dict, source, tables: Tables) -> tuple[dict, list[Problem]]:
    """`expand` with the table points visible to supports and selections.

    The expansion works on the YAML data, so the table points join it for the time being as
    minimal entries {id, x, y, fixed} after the user's points (only when there is something to
    expand: generators, supports or loads on selections); afterwards they are taken out again
    and what the supports added to them (fixed, prescribed) goes back to the tables."""
    points = data.get("points")
    if not tables.points or not isinstance(points, list) or not needs_expansion(data):
        return expand(data, parameters, source)
    stubs, owners = _stubs(tables)
    user = len(points)
    expanded, problems = expand({**data, "points": points + stubs}, parameters, source)
    if problems:
        return data, [_table_point_names(p, user, owners) for p in problems]
    out_points = expanded["points"]
    added = out_points[user : user + len(stubs)]
    if len(added) != len(stubs) or (
        stubs and (added[0].get("id") != stubs[0]["id"] or added[-1].get("id") != stubs[-1]["id"])
    ):
        raise RuntimeError("expand no longer keeps the user's points first and in order")
    _supports_into_tables(tables, owners, added, stubs, parameters)
    return {**expanded, "points": out_points[:user] + out_points[user + len(stubs) :]}, []


def _stubs(tables: Tables) -> tuple[list[dict], list[_Owner]]:
    """A minimal entry {id, x, y, fixed} for each table point, and where each table's are."""
    stubs, owners = [], []
    for n, table in tables.points.items():
        xs, ys, held = table.x.tolist(), table.y.tolist(), table.fixed
        for row, pid in enumerate(id_strings(table.ids)):
            stub = {"id": pid, "x": xs[row], "y": ys[row]}
            if held[row].any():
                stub["fixed"] = [v for v, on in zip(STATE_VARIABLES, held[row]) if on]
            stubs.append(stub)
        owners.append(_Owner(n, table, len(stubs) - len(table), len(stubs)))
    return stubs, owners


def _supports_into_tables(
    tables: Tables, owners: list[_Owner], added: list[dict], stubs: list[dict], parameters: dict
) -> None:
    """What the supports wrote into the stubs (fixed, prescribed), back into the tables."""
    adapter = None
    for owner in owners:
        for row in range(owner.stop - owner.start):
            entry = added[owner.start + row]
            if entry is stubs[owner.start + row]:
                continue  # untouched
            for var in entry.get("fixed", []):
                owner.table.fixed[row, STATE_VARIABLES.index(var)] = True
            if entry.get("prescribed"):
                adapter = adapter or TypeAdapter(dict[str, TimeFunction])
                tables.prescribed[(owner.item, row)] = adapter.validate_python(
                    entry["prescribed"], context={"parameters": parameters}
                )


def _table_point_names(problem: Problem, user: int, owners: list[_Owner]) -> Problem:
    """A problem of the expansion that names a table point by its place in the temporary list."""

    def name(match):
        index = int(match.group(1))
        for owner in owners:
            if owner.start <= index - user < owner.stop:
                return f"points[{owner.item}] ({owner.table.where(index - user - owner.start)})"
        return match.group(0)

    return Problem(problem.path, re.sub(r"points\[(\d+)\](?: \(line \d+\))?", name, problem.message), problem.line)
