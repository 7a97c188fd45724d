"""From YAML text to a validated Scenario: parse, apply --set overrides, resolve
parameters, validate, check cross-references; every problem carries its YAML line."""
from __future__ import annotations

import math
from collections.abc import Mapping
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
from .yamlsource import Source, parse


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
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ScenarioError([Problem((), f"cannot read {path}: {exc.strerror or exc}")]) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise ScenarioError([Problem((), f"the file is not UTF-8 text (byte {exc.start})", line)]) from None
    loaded = _load(parse(text), overrides, path.parent)
    return LoadedScenario(loaded.scenario, loaded.topology, loaded.parameters, text, tuple(overrides), path)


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
    loaded = _load(Source(_copy_data(source.data), source.lines, source.text), overrides, folder)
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
    problems = apply_overrides(data, overrides)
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
    try:
        scenario = Scenario.model_validate(data, context={"parameters": parameters})
    except ValidationError as exc:
        raise ScenarioError(_with_lines(pydantic_problems(exc, data) + table_problems, source)) from None
    if table_problems:
        raise ScenarioError(_with_lines(table_problems, source))
    topology, problems = resolve(scenario, tables)
    if problems:
        raise ScenarioError(_with_lines(problems, source))
    return LoadedScenario(scenario, topology, parameters, text, tuple(overrides))


# --- --set overrides ---------------------------------------------------------------

def apply_overrides(data: dict, overrides) -> list[Problem]:
    """Apply each 'path=value' to the parsed YAML `data` in place (overrides.py); the problems."""
    return [problem for item in overrides for problem in apply_override(data, item)]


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
    problems = []
    for error in exc.errors(include_url=False):
        path = _data_path(error["loc"], data)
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


def _data_path(loc: tuple, data) -> tuple:
    """Map a pydantic location to a path into the YAML data, dropping union tags."""
    path: list = []
    node = data
    for part in loc:
        if isinstance(node, dict) and part in node:
            node = node[part]
            path.append(part)
        elif isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node):
            node = node[part]
            path.append(part)
        elif isinstance(node, dict) and isinstance(part, str) and part not in ("[key]",) and not _is_tag(part):
            path.append(part)  # a missing or unknown key: name it
            node = None
    return tuple(path)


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
