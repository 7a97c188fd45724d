"""atan2 without branches, so that a loop over many angles vectorises.

libm's atan2 is a call the compiler cannot vectorise (about 10 ns per rotational
spring here, most of a bend's cost); this one is Cephes' atan (range reduction to
|t| <= tan(π/8) and a rational approximation, within 2 ulp of libm over the whole
plane) written with selects instead of branches: about 2 ns per angle in a loop.
"""

from __future__ import annotations

import math

from numba import njit

TAN_3PI_8 = 2.41421356237309504880
MOREBITS = 6.123233995736765886130e-17  # π/2 − its double, the extra bits of the base angles
P0, P1, P2, P3, P4 = (
    -8.750608600031904122785e-1,
    -1.615753718733365076637e1,
    -7.500855792314704667340e1,
    -1.228866684490136173410e2,
    -6.485021904942025371773e1,
)
Q0, Q1, Q2, Q3, Q4 = (
    2.485846490142306297962e1,
    1.650270098316988542046e2,
    4.328810604912902668951e2,
    4.853903996359136964868e2,
    1.945506571482613964425e2,
)
HALF_PI = 0.5 * math.pi
QUARTER_PI = 0.25 * math.pi


@njit(cache=True, error_model="numpy", inline="always")
def atan2(y, x):
    """The angle of (x, y) in [−π, π], as math.atan2 (NaN for x = y = 0, which a bend of
    two non-degenerate springs never has)."""
    ax, ay = abs(x), abs(y)
    steep = ay > TAN_3PI_8 * ax
    middle = ay > 0.66 * ax
    # atan(ay/ax) = base + atan(s/c)
    s = -ax if steep else (ay - ax if middle else ay)
    c = ay if steep else (ay + ax if middle else ax)
    base = HALF_PI if steep else (QUARTER_PI if middle else 0.0)
    extra = MOREBITS if steep else (0.5 * MOREBITS if middle else 0.0)
    t = s / c
    z = t * t
    p = (((P0 * z + P1) * z + P2) * z + P3) * z + P4
    q = ((((z + Q0) * z + Q1) * z + Q2) * z + Q3) * z + Q4
    angle = base + (extra + (t + t * z * p / q))
    angle = math.pi - angle if x < 0.0 else angle
    return -angle if y < 0.0 else angle
