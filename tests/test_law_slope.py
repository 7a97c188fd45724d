"""engine/laws.law_slope, the stiffness the stable-step estimate uses, for every law: against
the plain oracle (tests/naive.py) and against a central finite difference of the law.

The difference (F(x + h) − F(x − h)) / 2h differs from F'(x) by at most h²/6 · max|F'''|
(Taylor, where F is smooth over the stencil) plus the rounding of the two F values, a few
ulps of the law's scale S each, divided by 2h: the tolerance is exactly those two terms.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from pydantic import TypeAdapter

sys.path.insert(0, str(Path(__file__).parent))
import naive  # noqa: E402

from fydik_cli.engine import codes  # noqa: E402
from fydik_cli.engine.history import response  # noqa: E402
from fydik_cli.engine.laws import law_slope, law_value  # noqa: E402
from fydik_cli.scenario.laws import Law, law_tags  # noqa: E402
from fydik_cli.stability import law_slopes  # noqa: E402

H = 1e-5
EPS = np.finfo(float).eps
ULPS = 16  # rounding of one law evaluation, in ulps of S: Horner over ≤ 6 coefficients, a table's 3 operations
GRID = np.linspace(-2.0, 2.0, 161)


def encoded(law: dict) -> tuple[int, np.ndarray]:
    """(code, pool) of a law, as the compiler encodes it: through its model."""
    model = TypeAdapter(Law).validate_python(law)
    return codes.LAW_CODES[model.type], np.array(model.pool_values(), dtype=float)


def force(kind: int, pool: np.ndarray, x: float) -> float:
    """F(x) as the engine computes it (a law with history: from a fresh history)."""
    if kind >= codes.HISTORY:
        return response(kind, pool, 0, x, 0.0, 0.0)[0]
    return law_value(kind, pool, 0, x)


def states(intervals) -> np.ndarray:
    """The grid, every interval's ends (kinks, knots, gaps, limits) and 0."""
    ends = [end for interval in intervals for end in interval]
    return np.unique(np.concatenate([GRID, ends, [0.0]]))


def test_every_law_has_an_example():
    assert {law["type"] for law, _, _ in naive.LAW_EXAMPLES} == law_tags()


@pytest.mark.parametrize(
    "law, intervals, third", naive.LAW_EXAMPLES, ids=[law["type"] for law, _, _ in naive.LAW_EXAMPLES]
)
def test_law_slope_matches_the_oracle_and_a_finite_difference(law, intervals, third):
    kind, pool = encoded(law)
    xs = states(intervals)
    engine = np.array([law_slope(kind, pool, 0, x) for x in xs])
    oracle = np.array([naive.law_slope(kind, pool, 0, x) for x in xs])
    np.testing.assert_allclose(engine, oracle, rtol=1e-13, atol=1e-13)

    scale = max(abs(force(kind, pool, x)) for x in xs) + 2.0 * max(abs(engine))  # |F| and |F'|·|x| on [-2, 2]
    checked = 0
    for lo, hi in intervals:
        for x in np.linspace(lo + 2 * H, hi - 2 * H, 41):
            up, down = x + H, x - H
            difference = (force(kind, pool, up) - force(kind, pool, down)) / (up - down)
            slope = law_slope(kind, pool, 0, x)
            tolerance = third * H * H / 6.0 + ULPS * EPS * scale / H + 4 * EPS * abs(slope)
            assert abs(difference - slope) <= tolerance, (law, x, difference, slope)
            checked += 1
    assert checked >= 41


def test_stability_law_slopes_is_the_engine_law_slope_per_element():
    """The stable-step estimate's vector of slopes: element by element the engine's law_slope."""
    pools, kinds, starts, offset = [], [], [], 0
    for law, _, _ in naive.LAW_EXAMPLES:
        kind, pool = encoded(law)
        kinds.append(kind)
        starts.append(offset)
        pools.append(pool)
        offset += pool.size
    pool = np.concatenate(pools)
    rng = np.random.default_rng(3)
    for _ in range(5):
        x = rng.uniform(-2.0, 2.0, len(kinds))
        slopes = law_slopes(np.array(kinds), np.array(starts), pool, x)
        expected = [law_slope(kind, pool, start, value) for kind, start, value in zip(kinds, starts, x)]
        np.testing.assert_array_equal(slopes, expected)
    linear = np.flatnonzero(np.array(kinds) == codes.LINEAR)  # linear laws only: read without the kernel
    x = rng.uniform(-2.0, 2.0, linear.size)
    np.testing.assert_array_equal(
        law_slopes(np.array(kinds)[linear], np.array(starts)[linear], pool, x),
        [law_slope(kinds[e], pool, starts[e], 0.0) for e in linear],
    )
