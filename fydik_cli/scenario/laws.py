"""Force and moment laws: F(dl) of a spring's elongation, M(dphi) of a rotational spring's rotation.

Each law is a plain value model that names its engine code by its `type`
(engine/codes.LAW_CODES) and lists its parameters in the engine's pool order
(`pool_values`, the layout in engine/codes.py); the engine evaluates it (engine/laws.py:
force, energy, slope; engine/history.py for the laws with history). How to add a law:
docs/architecture.md. Units: for a translational spring F in N and dl in m; for a
rotational spring M in N·m and dphi in rad. Positive F is tension; positive M turns the
two springs back toward the rest angle.

History-dependent laws (brittle, softening, plastic) carry a state per element that is
committed once per accepted step, never inside the trial stages of a step or in a
rejected adaptive step (engine/history.py); the energy they dissipate is written as
`material_dissipation`, so that the energy balance still closes. docs/laws.md shows each
law's curve.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal, Optional, Union, get_args

from pydantic import Discriminator, Field, StrictBool, Tag, model_validator

from .base import NonNegative, Num, Positive, StrictModel


class LawModel(StrictModel):
    """What every force law has: a `type: Literal[...]` field (its YAML tag and, through
    engine/codes.LAW_CODES, its engine code) and its parameters in the engine's pool order."""

    def pool_values(self) -> list[float]:
        """The numbers the engine reads, in the order of the law's line in engine/codes.py."""
        raise NotImplementedError(f"{type(self).__name__} does not say how the engine stores it")


class Linear(LawModel):
    """F = k · dl (energy k·dl²/2)."""

    type: Literal["linear"]
    k: Num
    """Stiffness: N/m for springs, N·m/rad for rotational springs."""

    def pool_values(self) -> list[float]:
        return [self.k]


class AsymmetricLinear(LawModel):
    """F = k_tension · dl for dl > 0, k_compression · dl otherwise.

    k_compression = 0 is a cable (no force in compression); k_tension = 0 is a contact.
    """

    type: Literal["asymmetric_linear"]
    k_tension: NonNegative
    """Stiffness for dl > 0 (opening rotation for a rotational spring)."""
    k_compression: NonNegative
    """Stiffness for dl <= 0."""

    def pool_values(self) -> list[float]:
        return [self.k_tension, self.k_compression]


class Polynomial(LawModel):
    """F = c0 + c1·dl + c2·dl² + … (energy: the integral from 0 to dl)."""

    type: Literal["polynomial"]
    coefficients: Annotated[list[Num], Field(min_length=1, max_length=16)]
    """[c0, c1, c2, …]; c0 is a prestress force (the spring pulls even at dl = 0)."""

    def pool_values(self) -> list[float]:
        return [len(self.coefficients), *self.coefficients]


class Table(LawModel):
    """Piecewise-linear F(dl) through the points (x[i], y[i]); x strictly increasing."""

    type: Literal["table"]
    x: Annotated[list[Num], Field(min_length=2, max_length=100_000)]
    """Elongations (m) or rotations (rad), strictly increasing."""
    y: Annotated[list[Num], Field(min_length=2, max_length=100_000)]
    """Forces (N) or moments (N·m) at x."""
    extrapolate: Literal["linear", "constant"] = "linear"
    """Beyond the table: continue the end segments ('linear') or hold the end values ('constant')."""

    @model_validator(mode="after")
    def _check_table(self):
        if len(self.x) != len(self.y):
            raise ValueError(f"x has {len(self.x)} values but y has {len(self.y)}")
        if any(b <= a for a, b in zip(self.x, self.x[1:])):
            raise ValueError("x must be strictly increasing")
        return self

    def pool_values(self) -> list[float]:
        return [len(self.x), 1.0 if self.extrapolate == "constant" else 0.0, *self.x, *self.y]


class TensionOnly(LawModel):
    """F = k·(dl − gap) for dl > gap, else 0: a cable that is slack up to `gap`."""

    type: Literal["tension_only"]
    k: Positive
    """Stiffness once taut."""
    gap: NonNegative = 0.0
    """Slack: the elongation at which the cable becomes taut (m or rad)."""

    def pool_values(self) -> list[float]:
        return [self.k, self.gap]


class CompressionOnly(LawModel):
    """F = k·(dl + gap) for dl < −gap, else 0: a contact that closes after `gap`."""

    type: Literal["compression_only"]
    k: Positive
    """Stiffness once in contact."""
    gap: NonNegative = 0.0
    """Opening: the shortening at which contact begins (m or rad)."""

    def pool_values(self) -> list[float]:
        return [self.k, self.gap]


def _limit(elongation, force, k, what) -> float:
    if elongation is not None and force is not None:
        raise ValueError(f"give {what}_limit (an elongation) or {what}_strength (a force), not both")
    if elongation is not None:
        return float(elongation)
    if force is not None:
        return float(force) / k
    return math.inf


class Brittle(LawModel):
    """F = k·dl up to a limit, then F = 0 for good (the element breaks).

    Limits in tension and in compression, each as an elongation (`*_limit`) or a force
    (`*_strength` = k·limit); a side without one is unlimited. Breaking dissipates the
    energy k·limit²/2 stored at the limit.
    """

    type: Literal["brittle"]
    k: Positive
    """Stiffness before the break."""
    tension_limit: Optional[Positive] = None
    """Elongation (m; rad for rotational springs) at which it breaks in tension."""
    tension_strength: Optional[Positive] = None
    """Alternatively the force (N; N·m) at which it breaks in tension."""
    compression_limit: Optional[Positive] = None
    """Shortening (positive, m or rad) at which it breaks in compression; default unlimited."""
    compression_strength: Optional[Positive] = None
    """Alternatively the compressive force (positive) at which it breaks."""

    @model_validator(mode="after")
    def _check_limits(self):
        tension = _limit(self.tension_limit, self.tension_strength, self.k, "tension")
        compression = _limit(self.compression_limit, self.compression_strength, self.k, "compression")
        if math.isinf(tension) and math.isinf(compression):
            raise ValueError(
                "give a limit in tension or in compression (tension_limit, tension_strength, "
                "compression_limit or compression_strength); without one the law is linear"
            )
        return self

    @property
    def tension_elongation(self) -> float:
        return _limit(self.tension_limit, self.tension_strength, self.k, "tension")

    @property
    def compression_elongation(self) -> float:
        return _limit(self.compression_limit, self.compression_strength, self.k, "compression")

    def pool_values(self) -> list[float]:
        return [self.k, self.tension_elongation, self.compression_elongation]  # inf: unlimited


class Softening(LawModel):
    """Quasi-brittle damage: F = k·dl up to the peak, then softening along an envelope.

    Damage is driven by the largest elongation reached, kappa (irreversible): past the
    peak (dl_p = limit, F_p = k·dl_p) the element unloads and reloads along the damaged
    secant F = F_env(kappa)/kappa · dl. Envelopes, with G the fracture energy (the area
    under the whole curve, J):

    - linear: F_env = F_p·(u_f − kappa)/(u_f − dl_p), zero from u_f = 2G/F_p on;
    - exponential: F_env = F_p·exp(−(kappa − dl_p)/u_c), u_c = (G − F_p·dl_p/2)/F_p
      (broken once F_env < 10⁻⁶·F_p).

    Damage grows in tension only (compression stays elastic with the undamaged k: a crack
    closes) unless `symmetric`, where |dl| drives it. Fully damaged, the element breaks
    and carries no force at all. Dissipated so far: ∫₀^κ F_env − F_env(κ)·κ/2 (G once broken).
    """

    type: Literal["softening"]
    k: Positive
    """Initial stiffness."""
    limit: Optional[Positive] = None
    """Elongation at the peak force (m; rad for rotational springs)."""
    strength: Optional[Positive] = None
    """Alternatively the peak force (N; N·m) = k·limit."""
    fracture_energy: Positive
    """Energy to break the element completely (J): the area under its force–elongation
    curve; must exceed the elastic energy at the peak, k·limit²/2 (no snap-back)."""
    softening: Literal["linear", "exponential"] = "linear"
    """Shape of the softening branch."""
    symmetric: StrictBool = False
    """Damage driven by |dl| (e.g. a rotational spring); default: by tension only."""

    @model_validator(mode="after")
    def _check(self):
        if (self.limit is None) == (self.strength is None):
            raise ValueError("give exactly one of limit (the elongation at the peak) or strength (the peak force)")
        peak = self.peak_elongation
        elastic = 0.5 * self.k * peak * peak
        if not self.fracture_energy > elastic:
            raise ValueError(
                f"fracture_energy ({self.fracture_energy:g} J) must exceed the elastic energy at "
                f"the peak, k·limit²/2 = {elastic:.6g} J (otherwise the softening branch snaps back)"
            )
        return self

    @property
    def peak_elongation(self) -> float:
        return float(self.limit) if self.limit is not None else float(self.strength) / self.k

    def pool_values(self) -> list[float]:
        limit = self.peak_elongation
        if self.softening == "linear":
            shape, width = 0.0, 2.0 * self.fracture_energy / (self.k * limit)  # u_f: G = k·limit·u_f/2
        else:
            shape, width = 1.0, (self.fracture_energy - 0.5 * self.k * limit * limit) / (self.k * limit)  # u_c
        return [self.k, limit, shape, width, 1.0 if self.symmetric else 0.0]


class Plastic(LawModel):
    """Elastic–plastic with linear isotropic hardening (a plastic hinge for rotational springs).

    F = k·(dl − dl_p); the plastic elongation dl_p grows when |F| would exceed
    F_y + H·alpha (alpha: accumulated plastic elongation), so that the elastic–plastic
    tangent is k·H/(k + H); H = 0 is perfectly plastic. Dissipated: F_y·alpha + H·alpha²/2.
    """

    type: Literal["plastic"]
    k: Positive
    """Elastic stiffness."""
    yield_force: Positive
    """Yield force F_y (N; a yield moment in N·m for rotational springs)."""
    hardening: NonNegative = 0.0
    """Plastic modulus H (N/m; N·m/rad): the yield force grows by H per unit of plastic elongation."""

    def pool_values(self) -> list[float]:
        return [self.k, self.yield_force, self.hardening]


LAWS: tuple[type[LawModel], ...] = (
    Linear,
    AsymmetricLinear,
    Polynomial,
    Table,
    TensionOnly,
    CompressionOnly,
    Brittle,
    Softening,
    Plastic,
)
"""Every force law, in the order of the reference and the schema: the one list of laws."""


def law_tags() -> set[str]:
    """The YAML `type` of every law (the tags pydantic names in its union errors)."""
    return {get_args(model.model_fields["type"].annotation)[0] for model in LAWS}


HISTORY_TYPES = ("brittle", "softening", "plastic")
"""The laws with history (engine codes from codes.HISTORY on: tests/test_stages.py checks)."""

Law = Annotated[Union[LAWS], Field(discriminator="type")]
"""A force or moment law, chosen by its `type`."""


def _name_or_inline(value) -> str:
    return "law-name" if isinstance(value, (str, int)) else "law-inline"


LawRef = Annotated[
    Union[Annotated[str, Tag("law-name")], Annotated[Law, Tag("law-inline")]], Discriminator(_name_or_inline)
]
"""The name of an entry in `functions`, or a law written inline."""
