"""`--set PATH=VALUE`: the path grammar and how an override changes the parsed YAML.

A path is keys joined by dots, with list items addressed by index (`points[0]`) or by
the item's `id` or `name` (`points[c]`, `generators[beam1]`): 'points[c].velocity[1]'.
An override changes what the file writes, or adds a key the format knows (a default the
file leaves out, such as `solver.method` or `points[c].velocity`). It never declares a new
parameter or a new named function: a name nothing refers to changes nothing, so a
misspelt `parameters.p` for `P` would silently run the file unchanged. (A value given by
--set may itself be an expression over the declared parameters, and a law may be given
inline, so there is nothing a new name could do that the override cannot say directly.)
"""
from __future__ import annotations

import difflib
import re

from ..errors import Problem, ScenarioError
from .yamlsource import parse_value

_TOKEN = re.compile(r"\s*(?:\.?([A-Za-z_][\w]*)|\[([^\]]+)\])")
DECLARATIONS = {"parameters": "parameter", "functions": "function"}
"""Top-level mappings whose keys declare names: --set changes them but adds none."""
_SHOWN = 8


def parse_path(path: str) -> list[str | int | tuple[str, str]]:
    """'points[c].velocity[1]' -> ['points', ('id', 'c'), 'velocity', 1]."""
    parts: list = []
    pos = 0
    while pos < len(path):
        match = _TOKEN.match(path, pos)
        if not match or match.end() == pos:
            raise ValueError(f"cannot read '{path}' at character {pos + 1}")
        key, index = match.groups()
        if key is not None:
            parts.append(key)
        else:
            index = index.strip()
            parts.append(int(index) if re.fullmatch(r"-?\d+", index) else ("id", index.strip("'\"")))
        pos = match.end()
    if not parts or not isinstance(parts[0], str):
        raise ValueError(f"'{path}' must start with a key name")
    return parts


def did_you_mean(word: str, candidates) -> str:
    """' (did you mean 'P'?)' for the candidates closest to `word` (ignoring case), or ''."""
    by_lower: dict[str, list[str]] = {}
    for candidate in map(str, candidates):
        by_lower.setdefault(candidate.lower(), []).append(candidate)
    close = difflib.get_close_matches(str(word).lower(), list(by_lower), n=3, cutoff=0.6)
    names = [name for lower in close for name in by_lower[lower] if name != word][:3]
    if not names:
        return ""
    return " (did you mean " + " or ".join(f"'{name}'" for name in names) + "?)"


def listing(names, limit: int = _SHOWN, count: bool = True) -> str:
    """'a, b, c' or 'a, b, c, … (12 in all)' (without the count: 'a, b, c, …')."""
    names = [str(name) for name in names]
    if len(names) <= limit:
        return ", ".join(names)
    return ", ".join(names[:limit]) + (f", … ({len(names)} in all)" if count else ", …")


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
        return [Problem(where, f"bad override {_shown(item)}: {_value_problem(p, shown)}")
                for p in exc.problems], values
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
                raise _PathError(f"index {part} is out of range: {here} has {len(node)} "
                                 f"item{'' if len(node) == 1 else 's'} (indices {span})")
            label = written or f"{here}[{part}]"
        else:
            if isinstance(node, list) and any(isinstance(item, dict) for item in node):
                raise _PathError(f"{here} is a list: address its items by id or index, "
                                 f"e.g. {_item_example(node, here)}.{part}")
            if not isinstance(node, dict):
                raise _PathError(f"{_describe(node, here)}, not a mapping: it has no key '{part}'"
                                 + (f" (address its items by index, {here}[0])" if isinstance(node, list) and node
                                    else ""))
            if part not in node:
                if n == 1 and parts[0] in DECLARATIONS:
                    kind = DECLARATIONS[parts[0]]
                    if not node:
                        raise _PathError(f"the scenario declares no {kind}s; --set changes those a scenario declares "
                                         "and adds none")
                    raise _PathError(f"the scenario declares no {kind} '{part}'{did_you_mean(part, node)}; --set "
                                     f"changes the {kind}s it declares ({listing(node)}) and adds none")
                if not last:
                    default = _default_list(part)
                    if default and isinstance(parts[n + 1], str):
                        label = f"{here}.{part}" if here else part
                        raise _PathError(f"{label} is a list (default {default}), not a mapping: it has no key "
                                         f"'{parts[n + 1]}' (address its items by index, {label}[0])")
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
    known = [str(item.get("id", item.get("name"))) for item in node
             if isinstance(item, dict) and ("id" in item or "name" in item)]
    kinds = {"id" if "id" in item else "name" for item in node if isinstance(item, dict) and
             ("id" in item or "name" in item)}
    if not known:
        hint = f"its items have no id or name: address them by index, {here}[0] … {here}[{len(node) - 1}]" \
            if node else "it is empty"
        raise _PathError(f"no item of {here} has the id '{ref}' ({hint})")
    raise _PathError(f"no item of {here} has the id or name '{ref}'{did_you_mean(ref, known)} "
                     f"({' and '.join(sorted(kinds, reverse=True))}s: {listing(known)})")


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
    from pydantic import BaseModel

    from . import laws, models, timefunctions

    for module in (models, laws, timefunctions):
        for model in vars(module).values():
            if isinstance(model, type) and issubclass(model, BaseModel) and key in model.model_fields:
                default = model.model_fields[key].default
                if isinstance(default, list):
                    return list(default)
    return []
