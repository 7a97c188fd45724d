"""The branch-free atan2 of the linear rotational springs (engine/atan2.py) agrees with
libm's: within 2 ulp over the whole plane (Cephes' atan is accurate to about 1 ulp, and
the range reduction adds at most one rounding), exact on the axes and diagonals."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from fydik_cli.engine.atan2 import atan2


@njit(cache=False, error_model="numpy")  # as the engine compiles it
def _angles(y, x, out):
    for q in range(y.size):
        out[q] = atan2(y[q], x[q])


def _ulps(y, x):
    out = np.empty_like(y)
    _angles(y, x, out)
    reference = np.arctan2(y, x)
    return np.abs(out - reference) / np.spacing(np.abs(reference)), out, reference


def test_within_two_ulp_over_the_plane():
    rng = np.random.default_rng(7)
    size = 400_000
    y = rng.normal(size=size) * 10.0 ** rng.uniform(-12, 12, size)
    x = rng.normal(size=size) * 10.0 ** rng.uniform(-12, 12, size)
    ulps, _, _ = _ulps(y, x)
    assert ulps.max() <= 2.0
    assert np.mean(ulps > 1.0) < 0.01  # nearly always within one ulp


def test_near_the_branch_points_of_the_reduction():
    """Ratios next to tan(3π/8) and 0.66, where the reduction switches, and small bends."""
    ratio = np.concatenate(
        [
            2.41421356237309504880 * (1 + np.linspace(-1e-9, 1e-9, 2001)),
            0.66 * (1 + np.linspace(-1e-9, 1e-9, 2001)),
            np.geomspace(1e-300, 1e-1, 2000),
        ]
    )
    for sx, sy in ((1, 1), (-1, 1), (1, -1), (-1, -1)):
        ulps, _, _ = _ulps(sy * ratio, sx * np.ones_like(ratio))
        assert ulps.max() <= 2.0


def test_axes_and_diagonals_exactly():
    y = np.array([0.0, 1.0, 0.0, -1.0, 1.0, 1.0, -1.0, -1.0, 0.0])
    x = np.array([1.0, 0.0, -1.0, 0.0, 1.0, -1.0, 1.0, -1.0, 2.5])
    _, out, reference = _ulps(y, x)
    np.testing.assert_array_equal(out, reference)
    assert out[2] == math.pi and out[4] == math.pi / 4
