"""pydantic's validation errors as `Problem`s: at their path into the YAML data, in the
words of a scenario file, with the line each path came from.

pydantic locates an error inside a union by the name of the member it tried (the
discriminator tag, 'law-inline' or 'linear', or the member's type, 'bool'); those names
are not keys of the data. They are read from the schema of the model validated
(`union_labels`), so a new law or union member needs no list updated here.
"""

from __future__ import annotations

from functools import cache

from pydantic import BaseModel, TypeAdapter, ValidationError
from pydantic_core import SchemaValidator

from ..errors import Problem
from .base import StrictModel
from .words import did_you_mean
from .yamlsource import Source

Validated = type[BaseModel] | TypeAdapter
"""What was validated: a model, or a TypeAdapter of a type (a law, a time function)."""


def pydantic_problems(exc: ValidationError, data, model: Validated | None = None) -> list[Problem]:
    """One Problem per error of `exc`, at its path into `data` (the validated YAML data), in
    the words of a scenario file; a union's errors are those of the member meant. `model`
    is what was validated (its union members are told from keys by their names); without
    it, a union member is told from a key by its place in the location only."""
    labels = union_labels(model) if model is not None else frozenset()
    problems = []
    for error in _meant_branches(exc.errors(include_url=False), data, labels):
        path = _walk(error["loc"], data, error["type"], labels)[0]
        problems.append(Problem(path, _message(error, path, data)))
    return _dedupe(problems)


def _message(error: dict, path: tuple, data) -> str:
    kind, msg = error["type"], error["msg"]
    if kind == "extra_forbidden":
        return f"unknown key '{path[-1]}'{_suggestion(path, data)}" if path else "unknown key"
    if kind == "missing":
        return f"missing required key '{error['loc'][-1]}'"
    if kind == "value_error":
        return msg.removeprefix("Value error, ")
    if kind == "union_tag_invalid":
        ctx = error.get("ctx", {})
        return f"unknown type '{ctx.get('tag')}' (expected one of {ctx.get('expected_tags')})"
    if kind == "union_tag_not_found":
        return "missing required key 'type' (one of the law or function types)"
    if kind == "literal_error":
        return f"{msg[0].lower()}{msg[1:]}, got {error.get('input')!r}"
    if kind == "union_type":
        return f"{msg}, got {error['input']!r}"
    if kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal") and "input" in error:
        return f"{msg[0].lower()}{msg[1:]}, got {error['input']!r}"
    msg = msg[0].lower() + msg[1:] if msg else msg
    if (
        "input" in error
        and not isinstance(error["input"], (dict, list))
        and kind.endswith("_type")
        and "value" not in error.get("ctx", {})
    ):  # fydik's own type errors quote the value already
        msg += f", got {error['input']!r}"
    return msg


@cache
def union_labels(model: Validated) -> frozenset[str]:
    """The names pydantic gives the members of the unions that `model` validates: the tags
    of discriminated unions ('law-inline', 'linear', 'gravity-vector', …) and the names of
    the members of the other unions ('Checkpoint', 'bool'), as they appear in an error's
    location. (A schema's serialisation parts are skipped: they validate nothing.)"""
    core = model.__pydantic_core_schema__ if isinstance(model, type) else model.core_schema
    definitions = core.get("definitions", []) if core.get("type") == "definitions" else []
    labels: set[str] = set()
    pending = [core]
    while pending:
        node = pending.pop()
        if isinstance(node, (list, tuple)):
            pending.extend(node)
            continue
        if not isinstance(node, dict):
            continue
        if node.get("type") == "tagged-union":
            labels.update(map(str, node["choices"]))
        elif node.get("type") == "union":
            for choice in node["choices"]:
                if isinstance(choice, tuple):  # (schema, label)
                    labels.add(choice[1])
                else:  # named as pydantic-core names the member's validator
                    labels.add(
                        SchemaValidator({"type": "definitions", "schema": choice, "definitions": definitions}).title
                    )
        pending.extend(value for key, value in node.items() if key != "serialization")
    return frozenset(labels)


def _walk(loc: tuple, data, kind: str, labels: frozenset) -> tuple[tuple, int | None]:
    """Map a pydantic location to a path into the YAML data, dropping the names of union
    members; and the index in `loc` of the first such name."""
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
        elif isinstance(part, str) and (
            part in labels or n < len(loc) - 1 or kind.endswith("_type") or not isinstance(node, dict)
        ):  # a type error's last part: a member
            first_tag = n if first_tag is None else first_tag  # a member of a union, not a key of the data
        else:
            path.append(part)  # a missing key: name it
            node = None
    return tuple(path), first_tag


def _meant_branches(errors: list[dict], data, labels: frozenset) -> list[dict]:
    """The errors of each union (pydantic tries every member and reports the errors of all)
    cut to those of the member the input was meant for. A member that refused the input's
    type outright (`true`/`false` where a mapping was given) is dropped when another member
    got further; if every member refused it, one error says what the value may be."""
    placed = [(error, _walk(error["loc"], data, error["type"], labels)[1]) for error in errors]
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
        refused = {
            name
            for name, found in members.items()
            if all(len(e["loc"]) == tag + 1 and e["type"].endswith("_type") for e in found)
        }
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
    return {
        "bool_type": "true/false",
        "int_type": "an integer",
        "float_type": "a number",
        "string_type": "text",
        "list_type": "a list",
    }.get(kind, error["msg"].removeprefix("Input should be "))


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
    found, pending = [], [StrictModel]
    while pending:
        model = pending.pop()
        for sub in model.__subclasses__():
            found.append(frozenset(field.alias or name for name, field in sub.model_fields.items()))
            pending.append(sub)
    return found


def _dedupe(problems: list[Problem]) -> list[Problem]:
    seen, result = set(), []
    for problem in problems:
        key = (problem.path, problem.message)
        if key not in seen:
            seen.add(key)
            result.append(problem)
    return result


def with_lines(problems: list[Problem], source: Source) -> list[Problem]:
    """The problems with the YAML line of each path (a key only --set brought in has none:
    the message says so instead)."""
    result = []
    for p in problems:
        if p.line is None and p.path and p.path[0] in source.created:
            result.append(Problem(p.path, f"{p.message} (set by --set)"))
        else:
            result.append(Problem(p.path, p.message, p.line if p.line is not None else source.line_of(p.path)))
    return result
