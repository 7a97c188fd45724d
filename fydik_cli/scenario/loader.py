"""From YAML text to a validated Scenario: parse, apply --set overrides, resolve
parameters, validate, check cross-references; every problem carries its YAML line."""
from __future__ import annotations

import math
from collections.abc import Mapping
import os
import stat
from dataclasses import dataclass, replace
from functools import cache
from pathlib import Path

import yaml
from pydantic import ValidationError

from ..errors import Problem, ScenarioError
from ..expressions import ExpressionError, evaluate, names_in
from .models import Scenario
from .overrides import apply_override, did_you_mean, parse_path  # noqa: F401 (parse_path: also imported from here)
from .topology import Topology, resolve
from .yamlsource import MAX_BYTES, Source, parse


@dataclass(frozen=True)
class LoadedScenario:
    """A scenario that passed every check, with what it was made from."""

    scenario: Scenario
    topology: Topology
    parameters: dict[str, float]
    text: str
    overrides: tuple[str, ...] = ()
    path: Path | None = None


def load_file(path: str | Path, overrides: list[str] | tuple[str, ...] = ()) -> LoadedScenario:
    path = Path(path)
    text = read_scenario(path)
    loaded = _load(parse(text), overrides, path.parent)
    return LoadedScenario(loaded.scenario, loaded.topology, loaded.parameters, text, tuple(overrides), path)


def read_scenario(path: Path) -> str:
    """The UTF-8 text of a scenario file. Only a regular file is read (a FIFO would block,
    /dev/zero never end), and only if it has at most MAX_BYTES, before any parsing."""
    def refuse(why: str) -> ScenarioError:
        return ScenarioError([Problem((), f"cannot read {path}: {why}")])

    too_large = refuse(f"the file has more than {MAX_BYTES // 2**20} MB, the most a scenario file may have: put "
                       "large lists of points and springs in tables (- {table: FILE}, docs/tables.md)")
    try:  # opened without blocking (a FIFO with no writer), then looked at
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise refuse(exc.strerror or str(exc)) from None
    except ValueError as exc:  # a NUL in the path
        raise refuse(str(exc)) from None
    info = os.fstat(fd)
    if not stat.S_ISREG(info.st_mode) or info.st_size > MAX_BYTES:
        os.close(fd)
        if stat.S_ISREG(info.st_mode):
            raise too_large
        raise refuse(f"it is {_file_kind(info.st_mode)}, not a regular file")
    with os.fdopen(fd, "rb") as handle:
        try:
            raw = handle.read(MAX_BYTES + 1)
        except OSError as exc:
            raise refuse(exc.strerror or str(exc)) from None
    if len(raw) > MAX_BYTES:  # it grew since
        raise too_large
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise ScenarioError([Problem((), f"the file is not UTF-8 text (byte {exc.start})", line)]) from None


def _file_kind(mode: int) -> str:
    return "a folder" if stat.S_ISDIR(mode) else "a FIFO" if stat.S_ISFIFO(mode) else \
        "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode) else "a socket" if stat.S_ISSOCK(mode) else "not a file"


def load_text(text: str, overrides: list[str] | tuple[str, ...] = (),
              folder: str | Path | None = None) -> LoadedScenario:
    """`folder`: where the tables' relative paths start (default: the working directory).
    A mapping instead of text is loaded as by `load_data`."""
    if isinstance(text, Mapping):
        return load_data(text, overrides, folder)
    if not isinstance(text, str):
        raise TypeError(f"load_text takes YAML text (or a mapping, as load_data), not {type(text).__name__}")
    return _load(parse(text), overrides, Path(folder) if folder is not None else None)


def load_data(data: Mapping, overrides: list[str] | tuple[str, ...] = (),
              folder: str | Path | None = None) -> LoadedScenario:
    """A scenario given as data (a dict of lists, numbers and text, as YAML would give it),
    checked exactly as a file is: the same errors, with paths but no line numbers. Tuples
    count as lists and numpy numbers and arrays as numbers and lists; `data` is not changed.
    The scenario's `text` (kept in the output file) is the data written as YAML."""
    problems: list[Problem] = []
    plain = _plain(data, (), problems)
    if problems:
        raise ScenarioError(problems)
    text = yaml.safe_dump(plain, sort_keys=False, allow_unicode=True)
    return _load(Source(plain, {}, text), overrides, Path(folder) if folder is not None else None)


def _plain(value, path: tuple, problems: list[Problem]):
    """A copy of `value` in the types YAML gives (dict, list, str, int, float, bool, None)."""
    if value is None or type(value) in (bool, int, float, str):
        return value
    if type(value).__module__ == "numpy":  # numpy scalars and arrays (np.float64 is a float subclass)
        return _plain(value.tolist(), path, problems) if hasattr(value, "tolist") else value
    for kind in (bool, int, float, str):  # subclasses (enums, ...) as their plain type
        if isinstance(value, kind):
            return kind(value)
    if isinstance(value, Mapping):
        out = {}
        for key, item in value.items():
            if not isinstance(key, (str, int, float, bool)):
                problems.append(Problem(path, f"a key must be text or a number, got {key!r}"))
                continue
            out[key] = _plain(item, path + (key,), problems)
        return out
    if isinstance(value, (list, tuple)):
        return [_plain(item, path + (n,), problems) for n, item in enumerate(value)]
    problems.append(Problem(path, f"must be a number, text, true/false, null, a list or a mapping, "
                                  f"got {type(value).__name__} {value!r}"))
    return None


def load_parsed(source: Source, overrides: list[str] | tuple[str, ...] = (),
                path: str | Path | None = None) -> LoadedScenario:
    """As `load_text`, from YAML parsed once by `yamlsource.parse` and loaded many times
    with different overrides (the cases of a sweep); `source` itself is left unchanged."""
    folder = Path(path).parent if path is not None else None
    loaded = _load(Source(_copy_data(source.data), source.lines, source.text, values=source.values), overrides,
                   folder)
    return replace(loaded, path=Path(path)) if path is not None else loaded


def _copy_data(value):
    """A copy of parsed YAML (yamlsource builds plain dicts, lists and immutable scalars, a
    new object for every node): what copy.deepcopy gives for it, in a quarter of the time."""
    if isinstance(value, dict):
        return {key: _copy_data(item) for key, item in value.items()}
    if isinstance(value, list):
        return [_copy_data(item) for item in value]
    return value


def _load(source: Source, overrides: list[str] | tuple[str, ...], folder: Path | None = None) -> LoadedScenario:
    text = source.text
    if not isinstance(source.data, dict):
        raise ScenarioError([Problem((), "the scenario must be a mapping of keys (name, points, solver, …)",
                                     source.lines.get(()))])
    data = source.data
    written = set(data)
    problems = apply_overrides(data, overrides, source.values)
    if problems:
        raise ScenarioError(problems)
    source.created = set(data) - written
    parameters, problems = resolve_parameters(data.get("parameters"))
    if problems:
        raise ScenarioError(_with_lines(problems, source))
    from .tables import expand_with_tables, read_tables  # points, springs, rotational springs from files

    tables, table_problems = read_tables(data, folder)
    data, problems = expand_with_tables(data, parameters, source, tables)  # generators, supports, selections
    if problems:
        raise ScenarioError(_with_lines(problems + table_problems, source))
    if source.values > CHUNKED_FROM_VALUES:
        problems = _chunked_problems(data, parameters, source)
        if problems:
            raise ScenarioError(_with_lines(problems + table_problems, source))
    try:
        scenario = Scenario.model_validate(data, context={"parameters": parameters})
    except ValidationError as exc:
        raise ScenarioError(_with_lines(_validation_problems(exc, data, source) + table_problems, source)) from None
    if table_problems:
        raise ScenarioError(_with_lines(table_problems, source))
    topology, problems = resolve(scenario, tables)
    if problems:
        raise ScenarioError(_with_lines(problems, source))
    return LoadedScenario(scenario, topology, parameters, text, tuple(overrides))


# --- --set overrides ---------------------------------------------------------------

def apply_overrides(data: dict, overrides, values: int = 0) -> list[Problem]:
    """Apply each 'path=value' to the parsed YAML `data` in place, in order (overrides.py).
    Values are YAML, read as the file is and under the same limits, which all of them share
    with the file (`values` of them spent)."""
    problems: list[Problem] = []
    for item in overrides:
        found, values = apply_override(data, item, values)
        problems += found
    return problems


# --- parameters ----------------------------------------------------------------------

def resolve_parameters(raw) -> tuple[dict[str, float], list[Problem]]:
    """Evaluate parameters in dependency order (a parameter may use others)."""
    if raw is None:
        return {}, []
    if not isinstance(raw, dict):
        return {}, [Problem(("parameters",), "must be a mapping of names to numbers or expressions")]
    pending: dict[str, str] = {}
    values: dict[str, float] = {}
    problems: list[Problem] = []
    for name, value in raw.items():
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            problems.append(Problem(("parameters", name), "must be a number or an expression"))
        elif isinstance(value, str):
            pending[name] = value
        elif isinstance(value, int) and not _fits_float(value):
            problems.append(Problem(("parameters", name), "must be a finite number, got an integer too large "
                                                           f"for a float ({len(str(abs(value)))} digits)"))
        elif not math.isfinite(value):
            problems.append(Problem(("parameters", name), f"must be a finite number, not {float(value)}"))
        else:
            values[name] = float(value)
    for name, text in pending.items():
        try:
            unknown = names_in(text) - set(raw)
        except ExpressionError as exc:
            problems.append(Problem(("parameters", name), str(exc)))
            continue
        if unknown:
            problems.append(Problem(("parameters", name), f"unknown name '{sorted(unknown)[0]}' "
                                                           f"(parameters: {', '.join(raw)})"))
    if problems:
        return values, problems
    while pending:
        ready = [n for n, t in pending.items() if names_in(t) <= set(values)]
        if not ready:
            cycle = ", ".join(pending)
            return values, [Problem(("parameters", n), f"circular definition among: {cycle}") for n in pending]
        for name in ready:
            try:
                values[name] = evaluate(pending.pop(name), values)
            except ExpressionError as exc:
                problems.append(Problem(("parameters", name), str(exc)))
                values[name] = float("nan")
    return values, problems


def _fits_float(value: int) -> bool:
    try:
        float(value)
    except OverflowError:  # an integer beyond the float range
        return False
    return True


# --- error reporting ---------------------------------------------------------------

def pydantic_problems(exc: ValidationError, data) -> list[Problem]:
    """One Problem per error of `exc`, at its path into `data` (the validated YAML data), in
    the words of a scenario file; a union's errors are those of the member meant."""
    problems = []
    for error in _meant_branches(exc.errors(include_url=False), data):
        path = _walk(error["loc"], data, error["type"])[0]
        kind, msg = error["type"], error["msg"]
        if kind == "extra_forbidden":
            msg = f"unknown key '{path[-1]}'{_suggestion(path, data)}" if path else "unknown key"
        elif kind == "missing":
            missing = error["loc"][-1]
            msg = f"missing required key '{missing}'"
        elif kind == "value_error":
            msg = msg.removeprefix("Value error, ")
        elif kind == "union_tag_invalid":
            ctx = error.get("ctx", {})
            msg = f"unknown type '{ctx.get('tag')}' (expected one of {ctx.get('expected_tags')})"
        elif kind == "union_tag_not_found":
            msg = "missing required key 'type' (one of the law or function types)"
        elif kind == "literal_error":
            msg = f"{msg[0].lower()}{msg[1:]}, got {error.get('input')!r}"
        elif kind == "union_type":
            msg = f"{msg}, got {error['input']!r}"
        elif kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal") and "input" in error:
            msg = f"{msg[0].lower()}{msg[1:]}, got {error['input']!r}"
        else:
            msg = msg[0].lower() + msg[1:] if msg else msg
            if "input" in error and not isinstance(error["input"], (dict, list)) and kind.endswith("_type") \
                    and kind not in _OWN_TYPE_ERRORS:
                msg += f", got {error['input']!r}"
        problems.append(Problem(path, msg))
    return _dedupe(problems)


def _suggestion(path: tuple, data) -> str:
    """' (did you mean 'mass'?)' for an unknown key: the keys of the models that share the
    most keys with the mapping it is written in."""
    mapping = data
    for part in path[:-1]:
        try:
            mapping = mapping[part]
        except (KeyError, IndexError, TypeError):
            return ""
    if not isinstance(mapping, dict):
        return ""
    written = {key for key in mapping if key != path[-1]}
    scores = {keys: len(keys & written) for keys in _model_keys()}
    best = max(scores.values(), default=0)
    if best == 0:
        return ""
    known = set().union(*(keys for keys, score in scores.items() if score == best))
    return did_you_mean(path[-1], sorted(known))


@cache
def _model_keys() -> list[frozenset]:
    """The keys of every scenario model (StrictModel and its subclasses, recursively)."""
    from .base import StrictModel

    found, pending = [], [StrictModel]
    while pending:
        model = pending.pop()
        for sub in model.__subclasses__():
            found.append(frozenset(field.alias or name for name, field in sub.model_fields.items()))
            pending.append(sub)
    return found


MAX_VALIDATION_ERRORS = 1000
"""Problems from validation shown at most (then one line says how many there are)."""
CHUNKED_FROM_VALUES = 20_000
"""A document of more values is validated first in parts (`_chunked_problems`)."""
CHUNK_ITEMS = 5_000
SHOWN_ITEMS = 20


def _validation_problems(exc: ValidationError, data, source: Source) -> list[Problem]:
    count = exc.error_count()
    problems = pydantic_problems(exc, data)
    if count <= MAX_VALIDATION_ERRORS:
        return problems
    return problems[:MAX_VALIDATION_ERRORS] + [
        Problem((), f"{count:,} problems in all; the first {MAX_VALIDATION_ERRORS:,} are shown", source.lines.get(()))]


def _chunked_problems(data: dict, parameters: dict, source: Source) -> list[Problem]:
    """The problems of a large document, found without building all of them: pydantic
    reports every error of a list at once (10^6 wrong points: 10^6 errors and gigabytes), so
    each long top-level list is validated in parts of CHUNK_ITEMS items (the other lists cut
    to their first SHOWN_ITEMS), stopping at the first part with problems. [] if all are valid."""
    base = {key: value[:SHOWN_ITEMS] if isinstance(value, list) else value for key, value in data.items()}
    trials = [(None, 0, base)] + [(key, start, {**base, key: value[start:start + CHUNK_ITEMS]})
                                  for key, value in data.items() if isinstance(value, list) and len(value) > SHOWN_ITEMS
                                  for start in range(0, len(value), CHUNK_ITEMS)]
    for key, start, trial in trials:
        try:
            Scenario.model_validate(trial, context={"parameters": parameters})
        except ValidationError as exc:
            problems = [_shifted(p, key, start) for p in _validation_problems(exc, trial, source)]
            where = f"{key}[{start}:{start + CHUNK_ITEMS}]" if key is not None else \
                f"the first {SHOWN_ITEMS} items of each list"
            return problems + [Problem((), f"(a large scenario, checked in parts: only the problems in {where} "
                                           "are shown)", source.lines.get(()))]
    return []


def _shifted(problem: Problem, key, start: int) -> Problem:
    """A problem found in part of list `key` (starting at item `start`), at its place in the whole list."""
    path = problem.path
    if key is not None and len(path) > 1 and path[0] == key and isinstance(path[1], int):
        path = (key, path[1] + start, *path[2:])
    return Problem(path, problem.message, problem.line)


def _walk(loc: tuple, data, kind: str) -> tuple[tuple, int | None]:
    """Map a pydantic location to a path into the YAML data, dropping union tags (the names
    pydantic gives the members of a union); and the index in `loc` of the first tag."""
    path: list = []
    first_tag = None
    node = data
    for n, part in enumerate(loc):
        if isinstance(node, dict) and part in node:
            node = node[part]
            path.append(part)
        elif isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node):
            node = node[part]
            path.append(part)
        elif part == "[key]":
            continue
        elif isinstance(part, str) and (_is_tag(part) or n < len(loc) - 1 or kind.endswith("_type")
                                        or not isinstance(node, dict)):  # a type error's last part: a member
            first_tag = n if first_tag is None else first_tag  # a member of a union, not a key of the data
        else:
            path.append(part)  # a missing key: name it
            node = None
    return tuple(path), first_tag


def _meant_branches(errors: list[dict], data) -> list[dict]:
    """The errors of each union (pydantic tries every member and reports the errors of all)
    cut to those of the member the input was meant for. A member that refused the input's
    type outright (`true`/`false` where a mapping was given) is dropped when another member
    got further; if every member refused it, one error says what the value may be."""
    placed = [(error, _walk(error["loc"], data, error["type"])[1]) for error in errors]
    branches: dict[tuple, dict] = {}
    for error, tag in placed:
        if tag is not None:
            branches.setdefault(error["loc"][:tag], {}).setdefault(error["loc"][tag], []).append(error)
    result, merged = [], set()
    for error, tag in placed:
        members = branches.get(error["loc"][:tag]) if tag is not None else None
        if not members or len(members) < 2:
            result.append(error)
            continue
        union = error["loc"][:tag]
        refused = {name for name, found in members.items()
                   if all(len(e["loc"]) == tag + 1 and e["type"].endswith("_type") for e in found)}
        if len(refused) < len(members):
            if error["loc"][tag] not in refused:
                result.append(error)
        elif union not in merged:
            merged.add(union)
            wanted = " or ".join(dict.fromkeys(_expected(found[0]) for found in members.values()))
            result.append({"loc": union, "type": "union_type", "msg": f"must be {wanted}", "input": error.get("input")})
    return result


def _expected(error: dict) -> str:
    """What a type error asks for, in the words of YAML."""
    kind = error["type"]
    if kind in ("model_type", "dict_type", "model_attributes_type"):
        return "a mapping"
    return {"bool_type": "true/false", "int_type": "an integer", "float_type": "a number", "string_type": "text",
            "list_type": "a list"}.get(kind, error["msg"].removeprefix("Input should be "))


_UNION_TAGS = {"law-name", "law-inline", "linear", "asymmetric_linear", "polynomial", "table",
               "tension_only", "compression_only", "brittle", "softening", "plastic",
               "constant", "ramp", "harmonic", "linspace", "logspace", "arange", "uniform", "loguniform",
               "normal", "bool", "list", "range", "yaml-element", "table-file", "gravity-vector",
               "gravity-with-time"}
_OWN_TYPE_ERRORS = {"number_type", "id_type", "scalar_type", "values_type"}  # their messages already quote the input


def _is_tag(part: str) -> bool:
    return part in _UNION_TAGS or part.startswith(("list[", "function-", "str", "float", "int",
                                                   "tagged-union["))


def _dedupe(problems: list[Problem]) -> list[Problem]:
    seen, result = set(), []
    for problem in problems:
        key = (problem.path, problem.message)
        if key not in seen:
            seen.add(key)
            result.append(problem)
    return result


def _with_lines(problems: list[Problem], source: Source) -> list[Problem]:
    result = []
    for p in problems:
        if p.line is None and p.path and p.path[0] in source.created:
            result.append(Problem(p.path, f"{p.message} (set by --set)"))
        else:
            result.append(Problem(p.path, p.message, p.line if p.line is not None else source.line_of(p.path)))
    return result
