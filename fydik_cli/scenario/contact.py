"""Contact: the points' discs pushing apart when they overlap, and rigid walls.

The format of the top-level `contact` and `walls` keys (docs/contact.md): the force law of
the overlap δ = r_i + r_j − d (m) of two discs (or δ = r − distance to a wall), the normal
damping (a coefficient or a target restitution), a regularised Coulomb friction. The
engine evaluates them in engine/contact.py; compile.py stores them there.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal, Optional, Union

from pydantic import Discriminator, Field, model_validator

from .base import NonNegative, Num, Pair, Positive, StrictModel
from .laws import Table


class LinearContact(StrictModel):
    """F = k·δ (energy k·δ²/2)."""

    type: Literal["linear"]
    k: Positive
    """Contact stiffness (N/m)."""


class HertzContact(StrictModel):
    """F = k·δ^1.5 (energy k·δ^2.5/2.5): two elastic spheres (Hertz), k = (4/3)·E*·sqrt(R*)."""

    type: Literal["hertz"]
    k: Positive
    """Hertz stiffness (N/m^1.5)."""


ContactLaw = Annotated[Union[LinearContact, HertzContact, Table], Discriminator("type")]
"""The contact force law of the overlap δ (m), in N; a `table` law is read on δ > 0 only."""


class Friction(StrictModel):
    """Regularised Coulomb friction: F_t = −min(μ·F_n, c_t·|v_t|)·sign(v_t), v_t the sliding
    velocity (m/s), F_n the normal force (N). Below the Coulomb limit a contact creeps at
    v_t = F_t / c_t instead of sticking (no tangential spring, no history)."""

    mu: NonNegative
    """Coefficient of friction μ (1)."""
    viscosity: Positive
    """c_t (N·s/m): the slope of the regularisation; a larger value creeps slower below the
    limit (at F_t / c_t) but is stiffer for the step (it acts as a damper of rate c_t / m)."""


class Contact(StrictModel):
    """Contact of the points' discs with each other and with the `walls`."""

    law: ContactLaw
    """The normal force of the overlap δ (m): `{type: linear, k}`, `{type: hertz, k}` or a `table` of δ."""
    radius: Optional[Positive] = None
    """Radius (m) of every point that gives none of its own (a point's `radius`, a generator's
    `contact_radius`); points without any radius take no part in contact."""
    damping: Optional[NonNegative] = None
    """Normal damping F = −c·dδ/dt with this c (N·s/m); or give `restitution`."""
    restitution: Optional[Annotated[Num, Field(json_schema_extra={"exclusiveMinimum": 0, "maximum": 1})]] = None
    """Target coefficient of restitution e in (0, 1] of a head-on impact (linear law only):
    c = 2ζ·sqrt(m*·k) per pair, ζ = −ln e / sqrt(π² + ln² e), m* the pair's reduced mass."""
    friction: Optional[Friction] = None
    """Friction between discs; default none."""
    skin: Optional[Positive] = None
    """Neighbour-list skin (m): pairs nearer than r_i + r_j + skin are listed, and the list is
    rebuilt once a point has moved more than skin/2; default half the largest radius."""
    expected_overlap: Optional[Positive] = None
    """The overlap (m) at which the stable-step estimate takes the law's stiffness (hertz and
    table laws stiffen with δ); default a tenth of the smallest radius."""
    pairs: Literal["all"] = "all"
    """Which discs touch: `all` (points joined by an intact spring or rotational spring
    never do; once that spring breaks they do)."""

    @model_validator(mode="after")
    def _damping_or_restitution(self):
        if self.damping is not None and self.restitution is not None:
            raise ValueError("give 'damping' (a coefficient) or 'restitution', not both")
        if self.restitution is not None:
            if not 0.0 < self.restitution <= 1.0:
                raise ValueError(f"restitution must be in (0, 1], got {self.restitution:g}")
            if self.law.type != "linear":
                raise ValueError(
                    "restitution is converted exactly for the linear law only: give 'damping' "
                    f"(a coefficient in N·s/m) for a {self.law.type} law"
                )
        return self


class Wall(StrictModel):
    """A rigid half-plane: the points' discs are pushed out of the side its normal points away from."""

    point: Pair
    """A point [x, y] (m) of the wall's surface."""
    normal: Pair
    """Its outward normal [nx, ny] (any length but zero): the free side."""
    friction: Optional[Friction] = None
    """Friction of the discs on this wall; default none."""

    @model_validator(mode="after")
    def _normal(self):
        if not math.hypot(*self.normal) > 0.0:
            raise ValueError("the normal must not be [0, 0]")
        return self


def restitution_damping_ratio(e: float) -> float:
    """ζ of the linear spring–dashpot whose head-on impact has restitution e (exact)."""
    log = math.log(e)
    return -log / math.sqrt(math.pi**2 + log**2)
