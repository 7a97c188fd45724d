"""`--set PATH=VALUE`: how an override changes the parsed YAML (the path grammar is in
paths.py: 'points[c].velocity[1]').

An override changes what the file writes, or adds a key the format knows (a default the
file leaves out, such as `solver.method` or `points[c].velocity`). It never declares a new
parameter or a new named function: a name nothing refers to changes nothing, so a
misspelt `parameters.p` for `P` would silently run the file unchanged. (A value given by
--set may itself be an expression over the declared parameters, and a law may be given
inline, so there is nothing a new name could do that the override cannot say directly.)
"""

from __future__ import annotations

import typing
from functools import cache

from pydantic import BaseModel

from ..errors import Problem, ScenarioError
from .models import Scenario
from .paths import parse_path
from .words import did_you_mean, listing
from .yamlsource import parse_value

DECLARATIONS = {"parameters": "parameter", "functions": "function"}
"""Top-level mappings whose keys declare names: --set changes them but adds none."""


def apply_overrides(data: dict, overrides, values: int = 0) -> list[Problem]:
    """Apply each 'path=value' to the parsed YAML `data` in place, in order. Values are
    YAML, read as the file is and under the same limits, which all of them share with the
    file (`values` of them spent)."""
    problems: list[Problem] = []
    for item in overrides:
        found, values = apply_override(data, item, values)
        problems += found
    return problems


def apply_override(data: dict, item: str, values: int = 0) -> tuple[list[Problem], int]:
    """Apply one 'path=value' to the parsed YAML `data` (in place): the problems, if any,
    and the values spent in all. The value is read as a YAML document under the limits of
    the file, which it shares with the file and the earlier overrides (`values` spent)."""
    where = ("--set",)
    if "=" not in item:
        return [Problem(where, f"{_shown(item)} is not of the form path=value")], values
    path_text, value_text = item.split("=", 1)
    shown = path_text.strip()
    try:
        parts = parse_path(shown)
    except ValueError as exc:
        return [Problem(where, f"bad override {_shown(item)}: {exc}")], values
    try:
        value, values = parse_value(value_text, values) if value_text.strip() else ("", values)
    except ScenarioError as exc:
        return [
            Problem(where, f"bad override {_shown(item)}: {_value_problem(p, shown)}") for p in exc.problems
        ], values
    try:
        node, key = _walk(data, parts)
    except _PathError as exc:
        return [Problem(where, f"'{shown}': {exc}")], values
    node[key] = value
    return [], values


def _shown(item: str, limit: int = 80) -> str:
    """An override as quoted in a message (a long one shortened)."""
    return f"'{item}'" if len(item) <= limit else f"'{item[:limit]}…' ({len(item):,} characters)"


def _value_problem(problem: Problem, path: str) -> str:
    """A problem of a --set value, placed at the overridden path."""
    message = problem.message.removeprefix("YAML syntax error: ").removeprefix("YAML error: ")
    if problem.message.startswith("YAML syntax error"):
        message = f"the value is not valid YAML ({message})"
    if not problem.path:
        return message
    within = "".join(f"[{part}]" if isinstance(part, int) else f".{part}" for part in problem.path)
    return f"{path}{within}: {message}"


class _PathError(Exception):
    pass


def _walk(data: dict, parts: list):
    """The container and key (or index) that the path's last part addresses."""
    node = data
    here = ""  # the path walked so far, as the user would write it
    for n, part in enumerate(parts):
        last = n == len(parts) - 1
        written = None
        if isinstance(part, tuple):
            written = f"{here}[{part[1]}]"
            part = _by_id(node, part[1], here)
        if isinstance(part, int):
            if not isinstance(node, list):
                raise _PathError(f"[{part}] addresses a list item, but {_describe(node, here)}")
            if not -len(node) <= part < len(node):
                span = f"0 … {len(node) - 1}" if node else "none"
                raise _PathError(
                    f"index {part} is out of range: {here} has {len(node)} "
                    f"item{'' if len(node) == 1 else 's'} (indices {span})"
                )
            label = written or f"{here}[{part}]"
        else:
            if isinstance(node, list) and any(isinstance(item, dict) for item in node):
                raise _PathError(
                    f"{here} is a list: address its items by id or index, e.g. {_item_example(node, here)}.{part}"
                )
            if not isinstance(node, dict):
                raise _PathError(
                    f"{_describe(node, here)}, not a mapping: it has no key '{part}'"
                    + (f" (address its items by index, {here}[0])" if isinstance(node, list) and node else "")
                )
            if part not in node:
                if n == 1 and parts[0] in DECLARATIONS:
                    kind = DECLARATIONS[parts[0]]
                    if not node:
                        raise _PathError(
                            f"the scenario declares no {kind}s; --set changes those a scenario declares and adds none"
                        )
                    raise _PathError(
                        f"the scenario declares no {kind} '{part}'{did_you_mean(part, node)}; --set "
                        f"changes the {kind}s it declares ({listing(node)}) and adds none"
                    )
                if not last:
                    default = _default_list(part)
                    if default and isinstance(parts[n + 1], str):
                        label = f"{here}.{part}" if here else part
                        raise _PathError(
                            f"{label} is a list (default {default}), not a mapping: it has no key "
                            f"'{parts[n + 1]}' (address its items by index, {label}[0])"
                        )
                    node[part] = {} if isinstance(parts[n + 1], str) else default
            label = f"{here}.{part}" if here else part
        if last:
            return node, part
        node = node[part]
        here = label
    raise AssertionError("unreachable: parse_path returns at least one part")


def _by_id(node, ref: str, here: str) -> int:
    """The index of the list item whose `id` (else `name`) is `ref`."""
    if not isinstance(node, list):
        raise _PathError(f"[{ref}] selects a list item by id, but {_describe(node, here)}")
    for key in ("id", "name"):
        names = [str(item[key]) if isinstance(item, dict) and key in item else None for item in node]
        if ref in names:
            return names.index(ref)
    known = [
        str(item.get("id", item.get("name")))
        for item in node
        if isinstance(item, dict) and ("id" in item or "name" in item)
    ]
    kinds = {
        "id" if "id" in item else "name" for item in node if isinstance(item, dict) and ("id" in item or "name" in item)
    }
    if not known:
        hint = (
            f"its items have no id or name: address them by index, {here}[0] … {here}[{len(node) - 1}]"
            if node
            else "it is empty"
        )
        raise _PathError(f"no item of {here} has the id '{ref}' ({hint})")
    raise _PathError(
        f"no item of {here} has the id or name '{ref}'{did_you_mean(ref, known)} "
        f"({' and '.join(sorted(kinds, reverse=True))}s: {listing(known)})"
    )


def _describe(node, here: str) -> str:
    if isinstance(node, dict):
        keys = f" (keys: {listing(node)})" if node else ""
        return f"{here} is a mapping{keys}"
    if isinstance(node, list):
        return f"{here} is a list of {len(node)} item{'' if len(node) == 1 else 's'}"
    if node is None:
        return f"{here} is null"
    kind = "text" if isinstance(node, str) else "true/false" if isinstance(node, bool) else "a number"
    return f"{here} is {kind} ({node!r})"


def _item_example(node: list, here: str) -> str:
    for item in node:
        if isinstance(item, dict):
            for key in ("id", "name"):
                if key in item:
                    return f"{here}[{item[key]}]"
    return f"{here}[0]"


def _default_list(key: str) -> list:
    """The default of a list-valued field called `key` (e.g. velocity: [0, 0]), so that
    --set can address one element of a list the file leaves at its default."""
    for model in _models():
        field = model.model_fields.get(key)
        if field is not None and isinstance(field.default, list):
            return list(field.default)
    return []


@cache
def _models() -> list[type[BaseModel]]:
    """Every model of the format: Scenario and the models its fields hold, depth first."""
    found: list[type[BaseModel]] = []
    pending: list = [Scenario]
    while pending:
        kind = pending.pop()
        if isinstance(kind, type) and issubclass(kind, BaseModel):
            if kind not in found:
                found.append(kind)
                pending.extend(reversed([field.annotation for field in kind.model_fields.values()]))
        else:
            pending.extend(reversed(typing.get_args(kind)))
    return found
