"""Safe arithmetic over named parameters: parsed with `ast`, never evaluated as Python.

Allowed: numbers, parameter names, + - * / ** (and unary -/+), parentheses, the
constants pi and e, and the functions sqrt, sin, cos, tan, asin, acos, atan, atan2,
exp, log, abs, min, max.
"""

from __future__ import annotations

import ast
import functools
import math
from collections.abc import Mapping

CONSTANTS = {"pi": math.pi, "e": math.e}
FUNCTIONS = {
    "sqrt": math.sqrt,
    "sin": math.sin,
    "cos": math.cos,
    "tan": math.tan,
    "asin": math.asin,
    "acos": math.acos,
    "atan": math.atan,
    "atan2": math.atan2,
    "exp": math.exp,
    "log": math.log,
    "abs": abs,
    "min": min,
    "max": max,
}
_BINARY = {
    ast.Add: lambda a, b: a + b,
    ast.Sub: lambda a, b: a - b,
    ast.Mult: lambda a, b: a * b,
    ast.Div: lambda a, b: a / b,
    ast.Pow: lambda a, b: a**b,
}
_UNARY = {ast.USub: lambda a: -a, ast.UAdd: lambda a: a}
MAX_LENGTH = 1000
MAX_DEPTH = 100
MAX_EXPONENT = 1e4


class ExpressionError(ValueError):
    """The text is not a valid expression, or names something unknown."""


def names_in(text: str) -> set[str]:
    """The parameter names an expression refers to (functions and constants excluded).

    Checks the syntax first, so a forbidden construct is reported as such, not as a name."""
    return set(_names(text))


@functools.lru_cache(maxsize=4096)
def _names(text: str) -> frozenset[str]:
    return frozenset(
        n.id
        for n in ast.walk(_checked(text))
        if isinstance(n, ast.Name) and n.id not in CONSTANTS and n.id not in FUNCTIONS
    )


@functools.lru_cache(maxsize=4096)
def _checked(text: str) -> ast.Expression:
    """The parsed and checked tree of an expression, kept: a sweep evaluates the same few
    expressions of its file with the parameters of every case (read only by _eval)."""
    tree = _parse(text)
    _check(tree.body)
    return tree


def evaluate(text: str, parameters: Mapping[str, float]) -> float:
    """Value of `text` with `parameters` bound; raises ExpressionError with the reason.

    All arithmetic is in floats, so no expression can build huge exact integers."""
    try:
        tree = _checked(text)
        value = _eval(tree.body, parameters)
    except ExpressionError:
        raise
    except RecursionError:
        raise ExpressionError("expression nested too deeply") from None
    except ZeroDivisionError:
        raise ExpressionError(f"division by zero in '{text}'") from None
    except OverflowError:
        raise ExpressionError(f"cannot evaluate '{text}': result too large") from None
    except (ValueError, TypeError) as exc:
        raise ExpressionError(f"cannot evaluate '{text}': {exc}") from None
    if not math.isfinite(value):
        raise ExpressionError(f"'{text}' evaluates to {value}, not a finite number")
    return value


def _parse(text: str) -> ast.Expression:
    if len(text) > MAX_LENGTH:
        raise ExpressionError(f"expression longer than {MAX_LENGTH} characters")
    try:
        return ast.parse(text.strip(), mode="eval")
    except SyntaxError:
        raise ExpressionError(f"'{text}' is not a valid expression") from None
    except (RecursionError, MemoryError):
        raise ExpressionError("expression nested too deeply") from None


def _forbidden(node: ast.AST) -> ExpressionError:
    return ExpressionError(
        f"forbidden syntax '{ast.unparse(node)}' (allowed: numbers, names, + - * / **, "
        "parentheses and the functions " + ", ".join(FUNCTIONS) + ")"
    )


def _check(node: ast.AST, depth: int = 0) -> None:
    """Reject everything but numbers, names, the arithmetic operators and allowed calls."""
    if depth > MAX_DEPTH:
        raise ExpressionError("expression nested too deeply")
    if isinstance(node, ast.Constant):
        if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
            raise ExpressionError(f"only numbers are allowed, not {node.value!r}")
    elif isinstance(node, ast.Name):
        pass
    elif isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        _check(node.left, depth + 1)
        _check(node.right, depth + 1)
    elif isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
        _check(node.operand, depth + 1)
    elif isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and not node.keywords:
        if node.func.id not in FUNCTIONS:
            raise ExpressionError(f"unknown function '{node.func.id}' (allowed: {', '.join(FUNCTIONS)})")
        for arg in node.args:
            if isinstance(arg, ast.Starred):
                raise _forbidden(arg)
            _check(arg, depth + 1)
    else:
        raise _forbidden(node)


def _eval(node: ast.AST, parameters: Mapping[str, float]) -> float:
    if isinstance(node, ast.Constant):
        return float(node.value)
    if isinstance(node, ast.Name):
        if node.id in parameters:
            return float(parameters[node.id])
        if node.id in CONSTANTS:
            return CONSTANTS[node.id]
        known = ", ".join(sorted(parameters)) or "none defined"
        raise ExpressionError(f"unknown name '{node.id}' (parameters: {known})")
    if isinstance(node, ast.BinOp):
        left, right = _eval(node.left, parameters), _eval(node.right, parameters)
        if isinstance(node.op, ast.Pow):
            if abs(right) > MAX_EXPONENT:
                raise ExpressionError(f"exponent too large in '{ast.unparse(node)}' (at most {MAX_EXPONENT:g})")
            if left == 0.0 and right < 0.0:
                raise ZeroDivisionError
            if left < 0.0 and right != math.floor(right):
                raise ExpressionError(f"'{ast.unparse(node)}' is not a real number")
            return math.pow(left, right)
        return _BINARY[type(node.op)](left, right)
    if isinstance(node, ast.UnaryOp):
        return _UNARY[type(node.op)](_eval(node.operand, parameters))
    return float(FUNCTIONS[node.func.id](*(_eval(a, parameters) for a in node.args)))


# --- functions of time, for the engine ------------------------------------------------------

OPERATIONS = (
    "constant",
    "t",
    "add",
    "sub",
    "mul",
    "div",
    "pow",
    "neg",
    "sqrt",
    "sin",
    "cos",
    "tan",
    "asin",
    "acos",
    "atan",
    "atan2",
    "exp",
    "log",
    "abs",
    "min",
    "max",
)
"""The operations of a postfix program (`program`), by their index: engine/codes.py numbers
them the same way (a test compares), engine/laws.expression_value runs them."""
_CODE = {name: float(i) for i, name in enumerate(OPERATIONS)}
_BINARY_NAMES = {ast.Add: "add", ast.Sub: "sub", ast.Mult: "mul", ast.Div: "div", ast.Pow: "pow"}
_ARITY = {name: 1 for name in FUNCTIONS} | {"atan2": 2, "min": -1, "max": -1}  # -1: two or more
TIME = "t"


def program(text: str, parameters: Mapping[str, float]) -> tuple[list[float], int]:
    """A function of time t as a postfix program: [operation, operand] pairs (flattened)
    and the stack depth it needs. Parameters are bound and every part without t is
    folded into one constant (evaluated as `evaluate` does, with its checks), so the
    engine runs only what depends on t. Raises ExpressionError with the reason."""
    if TIME in parameters:
        raise ExpressionError(f"'{TIME}' is the time in a function of time: rename the parameter '{TIME}'")
    tree = _checked(text)
    code: list[float] = []
    try:
        depth = _emit(tree.body, parameters, code, 0)
    except ExpressionError as exc:
        if str(exc).startswith("unknown name") and str(exc).endswith(")"):
            raise ExpressionError(f"{str(exc)[:-1]}; and {TIME}, the time)") from None
        raise
    return code, depth


def _has_time(node: ast.AST) -> bool:
    return any(isinstance(n, ast.Name) and n.id == TIME for n in ast.walk(node))


def _emit(node: ast.AST, parameters: Mapping[str, float], code: list[float], height: int) -> int:
    """Append the program of `node` to `code` (the stack `height` deep before it); returns
    the greatest height it reaches."""
    if not _has_time(node):
        code += [_CODE["constant"], evaluate(ast.unparse(node), parameters)]
        return height + 1
    if isinstance(node, ast.Name):  # t itself
        code += [_CODE["t"], 0.0]
        return height + 1
    if isinstance(node, ast.UnaryOp):
        top = _emit(node.operand, parameters, code, height)
        if isinstance(node.op, ast.USub):
            code += [_CODE["neg"], 0.0]
        return top
    if isinstance(node, ast.BinOp):
        top = _emit(node.left, parameters, code, height)
        top = max(top, _emit(node.right, parameters, code, height + 1))
        code += [_CODE[_BINARY_NAMES[type(node.op)]], 0.0]
        return top
    name, args = node.func.id, node.args  # a call (checked by _check)
    arity = _ARITY[name]
    if (arity == -1 and len(args) < 2) or (arity > 0 and len(args) != arity):
        wanted = "two or more arguments" if arity == -1 else f"{arity} argument" + ("s" if arity > 1 else "")
        raise ExpressionError(f"{name}() takes {wanted}, got {len(args)} in '{ast.unparse(node)}'")
    top = _emit(args[0], parameters, code, height)
    for k, arg in enumerate(args[1:]):
        top = max(top, _emit(arg, parameters, code, height + 1))
        if name in ("min", "max") or k == 0:
            code += [_CODE[name], 0.0]
    if len(args) == 1:
        code += [_CODE[name], 0.0]
    return top
