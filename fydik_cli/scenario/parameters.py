"""The `parameters:` section: named scalars, each a number or an expression over the
others, evaluated in dependency order before anything else is validated (every numeric
field may use them)."""

from __future__ import annotations

import math

from ..errors import Problem
from ..expressions import ExpressionError, evaluate, names_in


def resolve_parameters(raw) -> tuple[dict[str, float], list[Problem]]:
    """Evaluate parameters in dependency order (a parameter may use others)."""
    if raw is None:
        return {}, []
    if not isinstance(raw, dict):
        return {}, [Problem(("parameters",), "must be a mapping of names to numbers or expressions")]
    values, pending, problems = _numbers(raw)
    problems += _unknown_names(raw, pending)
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


def _numbers(raw: dict) -> tuple[dict[str, float], dict[str, str], list[Problem]]:
    """The parameters given as numbers, those given as expressions, and what is neither."""
    values: dict[str, float] = {}
    pending: dict[str, str] = {}
    problems: list[Problem] = []
    for name, value in raw.items():
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            problems.append(Problem(("parameters", name), "must be a number or an expression"))
        elif isinstance(value, str):
            pending[name] = value
        elif isinstance(value, int) and not _fits_float(value):
            problems.append(
                Problem(
                    ("parameters", name),
                    f"must be a finite number, got an integer too large for a float ({len(str(abs(value)))} digits)",
                )
            )
        elif not math.isfinite(value):
            problems.append(Problem(("parameters", name), f"must be a finite number, not {float(value)}"))
        else:
            values[name] = float(value)
    return values, pending, problems


def _unknown_names(raw: dict, pending: dict[str, str]) -> list[Problem]:
    """Expressions that cannot be read, or that use a name no parameter has."""
    problems = []
    for name, text in pending.items():
        try:
            unknown = names_in(text) - set(raw)
        except ExpressionError as exc:
            problems.append(Problem(("parameters", name), str(exc)))
            continue
        if unknown:
            problems.append(
                Problem(("parameters", name), f"unknown name '{sorted(unknown)[0]}' (parameters: {', '.join(raw)})")
            )
    return problems


def _fits_float(value: int) -> bool:
    try:
        float(value)
    except OverflowError:  # an integer beyond the float range
        return False
    return True
