"""Force/moment laws and time functions for one element: small scalar kernels, inlined.

Each law has a branch in `law_value` (F), `law_energy` (its integral) and `law_slope`
(dF/dx for the stable-step estimate), a plain law one in `law_tangent` too (its exact
dF/dx, for the tangent stiffness); the laws with history are evaluated by
engine/history.py, but have their `law_slope` here. Each time function has a branch in
`time_value`. A code without a branch gives NaN, which a run reports as a non-finite
state (tests/test_law_slope.py catches a law without an example first). How to add a
law: docs/architecture.md.
"""

from __future__ import annotations

import math

import numpy as np

from .codes import (
    ASYMMETRIC_LINEAR,
    BRITTLE,
    COMPRESSION_ONLY,
    LINEAR,
    NO_TIME_FUNCTION,
    OP_ACOS,
    OP_ADD,
    OP_ASIN,
    OP_ATAN,
    OP_ATAN2,
    OP_CONSTANT,
    OP_COS,
    OP_DIV,
    OP_EXP,
    OP_LOG,
    OP_MAX,
    OP_MIN,
    OP_MUL,
    OP_NEG,
    OP_POW,
    OP_SIN,
    OP_SQRT,
    OP_SUB,
    OP_T,
    OP_TAN,
    PLASTIC,
    POLYNOMIAL,
    SOFTENING,
    T_CONSTANT,
    T_EXPRESSION,
    T_HARMONIC,
    T_RAMP,
    T_TABLE,
    TABLE,
    TENSION_ONLY,
)
from .jit import inlined, internal, kernel


@kernel
def law_value(kind, pool, start, x):
    """F(x) (or M(x)) of one law."""
    if kind == LINEAR:
        return pool[start] * x
    if kind == ASYMMETRIC_LINEAR:
        return (pool[start] if x > 0.0 else pool[start + 1]) * x
    if kind == POLYNOMIAL:
        n = int(pool[start])
        value = 0.0
        for m in range(n - 1, -1, -1):  # Horner
            value = value * x + pool[start + 1 + m]
        return value
    if kind == TENSION_ONLY:
        return pool[start] * (x - pool[start + 1]) if x > pool[start + 1] else 0.0
    if kind == COMPRESSION_ONLY:
        return pool[start] * (x + pool[start + 1]) if x < -pool[start + 1] else 0.0
    if kind == TABLE:
        return _table_value(pool, start, x)
    return math.nan


@kernel
def law_energy(kind, pool, start, x):
    """Stored energy: the integral of the law from 0 to x."""
    if kind == LINEAR:
        return 0.5 * pool[start] * x * x
    if kind == ASYMMETRIC_LINEAR:
        return 0.5 * (pool[start] if x > 0.0 else pool[start + 1]) * x * x
    if kind == POLYNOMIAL:
        n = int(pool[start])
        value = 0.0
        for m in range(n - 1, -1, -1):
            value = value * x + pool[start + 1 + m] / (m + 1)
        return value * x
    if kind == TENSION_ONLY:
        d = max(0.0, x - pool[start + 1])
        return 0.5 * pool[start] * d * d
    if kind == COMPRESSION_ONLY:
        d = min(0.0, x + pool[start + 1])
        return 0.5 * pool[start] * d * d
    if kind == TABLE:
        return _table_antiderivative(pool, start, x) - _table_antiderivative(pool, start, 0.0)
    return math.nan


@inlined
def law_slope(kind, pool, start, x):
    """dF/dx of one law at x as the stable-step estimate needs it: the stiffest slope that a
    step from x may meet, so that the frequency bound holds over the step.

    - linear, tension_only, compression_only, brittle, softening, plastic: k (the stiffest
      branch: a step may cross the kink or close the gap; damage and plasticity only soften);
    - asymmetric_linear: the larger of k_tension and k_compression;
    - polynomial: F'(x) = sum of m·c_m·x^(m−1);
    - table: the larger of the segment slopes meeting at x (one inside a segment, both at a
      knot; beyond the ends the end segment's, or 0 where the end values are held).

    The same numbers as the numpy formulas stability.py had before (x^0, x^1, x^2 as 1, x,
    x·x; NaN propagates as np.maximum propagates it), except that x^3 and higher powers are
    libm's pow, which may differ from numpy's SIMD pow by an ulp."""
    if kind == LINEAR or kind == TENSION_ONLY or kind == COMPRESSION_ONLY:
        return pool[start]
    if kind == BRITTLE or kind == SOFTENING or kind == PLASTIC:
        return pool[start]
    if kind == ASYMMETRIC_LINEAR:
        return _maximum(pool[start], pool[start + 1])
    if kind == POLYNOMIAL:
        n = int(pool[start])
        slope = 0.0
        for m in range(1, n):
            if m == 1:
                power = 1.0
            elif m == 2:
                power = x
            elif m == 3:
                power = x * x
            else:
                power = x ** float(m - 1)
            slope += m * pool[start + 1 + m] * power
        return slope
    if kind == TABLE:
        return _table_slope(pool, start, x)
    return math.nan


@inlined
def law_tangent(kind, pool, start, x):
    """dF/dx of a plain law (no history) at x, exactly: the derivative of the branch that
    `law_value` evaluates at x (at a kink or a knot, the side law_value takes there). The
    tangent stiffness (fydik_cli/tangent.py) needs this, not law_slope's stiffest branch:
    a slack tension-only spring has tangent 0. NaN for a law with history."""
    if kind == LINEAR:
        return pool[start]
    if kind == ASYMMETRIC_LINEAR:
        return pool[start] if x > 0.0 else pool[start + 1]
    if kind == POLYNOMIAL:
        return law_slope(kind, pool, start, x)  # (its slope is its derivative)
    if kind == TENSION_ONLY:
        return pool[start] if x > pool[start + 1] else 0.0
    if kind == COMPRESSION_ONLY:
        return pool[start] if x < -pool[start + 1] else 0.0
    if kind == TABLE:
        n = int(pool[start])
        xs, ys = start + 2, start + 2 + n
        if pool[start + 1] != 0.0 and (x <= pool[xs] or x >= pool[xs + n - 1]):
            return 0.0
        seg = segment(pool, xs, n, x)
        return (pool[ys + seg + 1] - pool[ys + seg]) / (pool[xs + seg + 1] - pool[xs + seg])
    return math.nan


@kernel
def element_tangents(kinds, starts, pool, x, values, tangents):
    """law_value and law_tangent of each plain-law element e at x[e] (NaN for a law with history)."""
    for e in range(x.size):
        values[e] = law_value(kinds[e], pool, starts[e], x[e])
        tangents[e] = law_tangent(kinds[e], pool, starts[e], x[e])


def element_slopes(kinds: np.ndarray, starts: np.ndarray, pool: np.ndarray, x: np.ndarray) -> np.ndarray:
    """law_slope of each element e at x[e] (the stiffnesses of the stable-step estimate).
    Linear laws only (most scenes): their k, read without the kernel, so that such a
    scene compiles no kernel for its estimate (the cold start stays as it was)."""
    kinds = np.ascontiguousarray(kinds, dtype=np.int64)
    starts = np.ascontiguousarray(starts, dtype=np.int64)
    if np.all(kinds == LINEAR):
        return pool[starts].astype(np.float64)
    slopes = np.empty(kinds.size)
    _element_slopes(kinds, starts, pool, np.ascontiguousarray(x, dtype=np.float64), slopes)
    return slopes


@kernel
def _element_slopes(kinds, starts, pool, x, slopes):
    for e in range(x.size):
        slopes[e] = law_slope(kinds[e], pool, starts[e], x[e])


@inlined
def _maximum(a, b):
    """np.maximum of two floats: NaN if either is."""
    return a if a >= b or a != a else b


@inlined
def _table_slope(pool, start, x):
    n = int(pool[start])
    constant = pool[start + 1] != 0.0
    xs, ys = start + 2, start + 2 + n
    # right: how many knots are <= x; left: how many are < x (NaN: beyond the last knot)
    right = n
    if x == x:
        low, high = 0, n
        while low < high:
            middle = (low + high) // 2
            if pool[xs + middle] <= x:
                low = middle + 1
            else:
                high = middle
        right = low
    left = right - 1 if right > 0 and pool[xs + right - 1] == x else right
    return _maximum(_segment_slope(pool, xs, ys, n, constant, right), _segment_slope(pool, xs, ys, n, constant, left))


@inlined
def _segment_slope(pool, xs, ys, n, constant, p):
    """The slope of the table between its knots p − 1 and p; p = 0 or n: beyond an end."""
    if p == 0 or p == n:
        if constant:
            return 0.0
        p = 1 if p == 0 else n - 1
    return (pool[ys + p] - pool[ys + p - 1]) / (pool[xs + p] - pool[xs + p - 1])


@internal
def segment(pool, first, n, x):
    """Index s of the segment [v[s], v[s+1]) of the n increasing values pool[first:first+n]
    that holds x (clamped to 0 … n−2). A plain binary search on the pool: slicing and
    np.searchsorted would cost more than the whole law (array views are reference counted)."""
    low, high = 0, n - 1
    while high - low > 1:
        middle = (low + high) // 2
        if pool[first + middle] <= x:
            low = middle
        else:
            high = middle
    return low


@kernel
def _table_value(pool, start, x):
    n = int(pool[start])
    constant = pool[start + 1] != 0.0
    xs, ys = start + 2, start + 2 + n  # offsets of the x and y columns
    if constant:
        if x <= pool[xs]:
            return pool[ys]
        if x >= pool[xs + n - 1]:
            return pool[ys + n - 1]
    seg = segment(pool, xs, n, x)
    slope = (pool[ys + seg + 1] - pool[ys + seg]) / (pool[xs + seg + 1] - pool[xs + seg])
    return pool[ys + seg] + slope * (x - pool[xs + seg])


@kernel
def _table_antiderivative(pool, start, x):
    """G(x) = integral of the table from its first x to x (negative to the left of it)."""
    n = int(pool[start])
    constant = pool[start + 1] != 0.0
    xs, ys = start + 2, start + 2 + n
    if x <= pool[xs]:
        d = x - pool[xs]
        if constant:
            return pool[ys] * d
        slope = (pool[ys + 1] - pool[ys]) / (pool[xs + 1] - pool[xs])
        return pool[ys] * d + 0.5 * slope * d * d
    total = 0.0
    for seg in range(n - 1):
        a, b = pool[xs + seg], pool[xs + seg + 1]
        if x <= a:
            break
        d = min(x, b) - a
        slope = (pool[ys + seg + 1] - pool[ys + seg]) / (b - a)
        total += pool[ys + seg] * d + 0.5 * slope * d * d
    last = pool[xs + n - 1]
    if x > last:
        d = x - last
        if constant:
            total += pool[ys + n - 1] * d
        else:
            slope = (pool[ys + n - 1] - pool[ys + n - 2]) / (last - pool[xs + n - 2])
            total += pool[ys + n - 1] * d + 0.5 * slope * d * d
    return total


@kernel
def time_value(kind, pool, start, t):
    """(f, f', f'') of a time function at t; kind NO_TIME_FUNCTION is f = 0."""
    if kind == NO_TIME_FUNCTION:
        return 0.0, 0.0, 0.0
    if kind == T_CONSTANT:
        return pool[start], 0.0, 0.0
    if kind == T_RAMP:
        begin, duration, amplitude = pool[start], pool[start + 1], pool[start + 2]
        if t <= begin:
            return 0.0, 0.0, 0.0
        if t >= begin + duration:
            return amplitude, 0.0, 0.0
        return amplitude * (t - begin) / duration, amplitude / duration, 0.0
    if kind == T_HARMONIC:
        omega, amplitude, phase, offset = pool[start], pool[start + 1], pool[start + 2], pool[start + 3]
        s, c = math.sin(omega * t + phase), math.cos(omega * t + phase)
        return offset + amplitude * s, amplitude * omega * c, -amplitude * omega * omega * s
    if kind == T_TABLE:  # piecewise linear, end values held
        n = int(pool[start])
        ts, vs = start + 1, start + 1 + n  # offsets of the time and value columns
        if t <= pool[ts]:
            return pool[vs], 0.0, 0.0
        if t >= pool[ts + n - 1]:
            return pool[vs + n - 1], 0.0, 0.0
        seg = segment(pool, ts, n, t)
        slope = (pool[vs + seg + 1] - pool[vs + seg]) / (pool[ts + seg + 1] - pool[ts + seg])
        return pool[vs + seg] + slope * (t - pool[ts + seg]), slope, 0.0
    if kind == T_EXPRESSION:
        return expression_value(pool, start, t)
    return math.nan, math.nan, math.nan


@kernel
def expression_value(pool, start, t):
    """(f, f', f'') of an expression's postfix program (codes.py: T_EXPRESSION) at t, exact:
    every value on the stack is carried with its first and second derivatives in t (the
    rules of differentiation applied operation by operation, truncated Taylor arithmetic),
    so a prescribed displacement's velocity and acceleration are the expression's own."""
    n = int(pool[start])
    stack = start + 2 + 2 * n  # slot k: pool[stack + 3k : stack + 3k + 3] = (f, f', f'')
    top = stack - 3  # the slot on top (none yet)
    for q in range(n):
        op, operand = int(pool[start + 2 + 2 * q]), pool[start + 3 + 2 * q]
        if op == OP_CONSTANT or op == OP_T:
            top += 3
            pool[top], pool[top + 1], pool[top + 2] = (operand, 0.0, 0.0) if op == OP_CONSTANT else (t, 1.0, 0.0)
            continue
        u, u1, u2 = pool[top], pool[top + 1], pool[top + 2]
        if op >= OP_NEG and op != OP_ATAN2 and op != OP_MIN and op != OP_MAX:  # a function of one value
            if op == OP_NEG:
                f, d, dd = -u, -1.0, 0.0
            elif op == OP_SQRT:
                f = math.sqrt(u)
                d = 0.5 / f
                dd = -0.5 * d / u
            elif op == OP_SIN:
                f, d, dd = math.sin(u), math.cos(u), -math.sin(u)
            elif op == OP_COS:
                f, d, dd = math.cos(u), -math.sin(u), -math.cos(u)
            elif op == OP_TAN:
                f = math.tan(u)
                d = 1.0 + f * f
                dd = 2.0 * f * d
            elif op == OP_ASIN:
                f, d = math.asin(u), 1.0 / math.sqrt(1.0 - u * u)
                dd = u * d * d * d
            elif op == OP_ACOS:
                f, d = math.acos(u), -1.0 / math.sqrt(1.0 - u * u)
                dd = u * d * d * d
            elif op == OP_ATAN:
                f, d = math.atan(u), 1.0 / (1.0 + u * u)
                dd = -2.0 * u * d * d
            elif op == OP_EXP:
                f = math.exp(u)
                d, dd = f, f
            elif op == OP_LOG:
                f, d = math.log(u), 1.0 / u
                dd = -d * d
            else:  # OP_ABS
                f, d, dd = abs(u), (1.0 if u > 0.0 else -1.0 if u < 0.0 else 0.0), 0.0
            pool[top], pool[top + 1], pool[top + 2] = f, d * u1, dd * u1 * u1 + d * u2
            continue
        a, a1, a2 = pool[top - 3], pool[top - 2], pool[top - 1]  # the left operand; u is the right
        if op == OP_ADD:
            f, f1, f2 = a + u, a1 + u1, a2 + u2
        elif op == OP_SUB:
            f, f1, f2 = a - u, a1 - u1, a2 - u2
        elif op == OP_MUL:
            f, f1, f2 = a * u, a1 * u + a * u1, a2 * u + 2.0 * a1 * u1 + a * u2
        elif op == OP_DIV:
            f = a / u
            f1 = (a1 - f * u1) / u
            f2 = (a2 - 2.0 * f1 * u1 - f * u2) / u
        elif op == OP_POW:
            if u1 == 0.0 and u2 == 0.0:  # a constant exponent: the power rule (a < 0 allowed)
                f = a**u
                d = u * a ** (u - 1.0)
                dd = u * (u - 1.0) * a ** (u - 2.0)
                f1, f2 = d * a1, dd * a1 * a1 + d * a2
            else:  # a^u = exp(u log a), a > 0
                w, w1 = u * math.log(a), u1 * math.log(a) + u * a1 / a
                w2 = u2 * math.log(a) + 2.0 * u1 * a1 / a + u * (a2 / a - a1 * a1 / (a * a))
                f = math.exp(w)
                f1, f2 = f * w1, f * (w2 + w1 * w1)
        elif op == OP_ATAN2:  # atan2(a, u): a is y, u is x
            r = a * a + u * u
            num = u * a1 - a * u1
            f, f1 = math.atan2(a, u), num / r
            f2 = (u * a2 - a * u2) / r - num * (2.0 * a * a1 + 2.0 * u * u1) / (r * r)
        elif op == OP_MIN:
            f, f1, f2 = (a, a1, a2) if a <= u else (u, u1, u2)
        else:  # OP_MAX
            f, f1, f2 = (a, a1, a2) if a >= u else (u, u1, u2)
        top -= 3
        pool[top], pool[top + 1], pool[top + 2] = f, f1, f2
    return pool[top], pool[top + 1], pool[top + 2]
