"""What each kernel status code means to a user: its message and its fix-it advice.

The kernels return integer codes (engine/codes.py) and compose no text: the engine
imports nothing above it. This table, one entry per code as diffrax keeps its `RESULTS`,
says what happened and where, as a template that the runner fills in with the facts of the
failure, and what to change. The facts a template may name (runner.FailureFacts computes
each only when a template asks for it):

    where           't = 0.25 s (step 250)', or for dopri5 the accepted and rejected steps
    largest_force   "; the largest force is in spring 's3' (1.2e+04 N)", or '' (no spring, none finite)
    step_advice     what to change about the step or the method (`step_advice` below)
    spring, rest_length, length, limit, fraction
                    the collapsed spring: its id, its rest length, its length at the start of
                    the step, the length below which it counts as collapsed and that length
                    as a fraction of the shortest rest length
    kinetic, factor, energy_limit
                    the blow-up guard: the kinetic energy, the factor over the energy put in,
                    the limit it passed
    rtol, atol, step_floor
                    dopri5's tolerances and the smallest step it may take

tests/test_status.py checks that every code the kernels return has its entry and that
every fact a template names is one the runner provides.
"""

from __future__ import annotations

from dataclasses import dataclass

from .engine import codes
from .stability import BEYOND_FLOATS


@dataclass(frozen=True)
class Status:
    """One kernel status code: its name in engine/codes.py, whether it stops the run, and
    (for a failure) the message and the advice, as str.format templates of named facts."""

    name: str
    failure: bool
    message: str = ""
    """What happened and where."""
    advice: str = ""
    """What to change."""

    def text(self, facts) -> str:
        """The message and the advice, joined by '; ', with the facts filled in (`facts`:
        any object with `__getitem__`; only the names the templates use are asked for)."""
        return "; ".join(part.format_map(facts) for part in (self.message, self.advice) if part)


STATUSES: dict[int, Status] = {
    codes.OK: Status("OK", failure=False),
    codes.NON_FINITE: Status(
        "NON_FINITE",
        failure=True,
        message="the state became non-finite at {where}{largest_force}",
        advice="{step_advice}",
    ),
    codes.DEGENERATE_SPRING: Status(
        "DEGENERATE_SPRING",
        failure=True,
        message="spring '{spring}' collapsed at {where}: in an evaluation of this step it was shorter than "
        "{limit:.3g} m, {fraction:g} of the shortest rest length in the scene (its own is {rest_length:.3g} "
        "m; at the start of the step it was {length:.3g} m long): its two points nearly coincide and its "
        "direction is lost in round-off",
        advice="the structure has collapsed there (a load beyond what it carries, a step far too large, or a point "
        "driven onto another)",
    ),
    codes.ENERGY_GROWTH: Status(
        "ENERGY_GROWTH",
        failure=True,
        message="the run blew up at {where}: its kinetic energy, {kinetic:.3g} J, is more than {factor:g} times all "
        "the energy the initial state, the loads and the supports put in (limit {energy_limit:.3g} J)"
        "{largest_force}",
        advice="{step_advice}",
    ),
    codes.STEP_TOO_SMALL: Status(
        "STEP_TOO_SMALL",
        failure=True,
        message="dopri5 could not meet rtol = {rtol:g}, atol = {atol:g} at {where}: the step fell below "
        "{step_floor:.3g} s",
        advice="loosen solver.rtol/atol, or look for a singular event (points meeting, a law with a jump)",
    ),
    codes.EVENTS_FULL: Status(
        "EVENTS_FULL",
        failure=False,
        message="the event buffer is full: the block stopped early for the runner to move the events to the file",
    ),
    codes.CONTACTS_FULL: Status(
        "CONTACTS_FULL",
        failure=True,
        message="at {where} more pairs of discs were within the contact neighbour list's reach than it holds "
        "(8 per disc): the discs overlap far more than a contact law allows",
        advice="stiffen contact.law (or lower the speeds), or give smaller radii or a smaller contact.skin",
    ),
}
"""Every kernel status code, by its value."""

WHERE = "t = {time:g} s (step {step})"
WHERE_ADAPTIVE = "t = {time:g} s (after {accepted} accepted and {rejected} rejected steps)"
LARGEST_FORCE = "; the largest force is in spring '{spring}' ({force:.3g} N)"


def is_failure(code: int) -> bool:
    """The code stops the run (OK and EVENTS_FULL do not)."""
    return STATUSES[code].failure


def step_advice(method: str, step: float, predicted, rtol: float, atol: float) -> str:
    """What to change when a run blew up or went non-finite, from the stable-step estimate
    `predicted` (stability.StableStep) of `method` with the step `step`."""
    if predicted.adaptive:
        return (
            f"dopri5 keeps its error within rtol/atol only for accepted steps: tighten solver.rtol "
            f"(now {rtol:g}) and solver.atol (now {atol:g}), or lower solver.step"
        )
    if predicted.beyond_floats:
        return f"no step is stable: {BEYOND_FLOATS}; check the masses, stiffnesses and damping"
    if predicted.never:
        return (
            f"{method} is never stable for an undamped oscillation (its energy grows at every step): "
            "use solver.method=rk4 or verlet, or damp every point"
        )
    if step > predicted.step:
        return (
            f"the step h = {step:g} is above the stable step of {method} estimated at {predicted.step_text()} s "
            f"({predicted.frequency()}): try solver.step={predicted.suggestion():g}"
        )
    return (
        f"the step h = {step:g} is within the stable step of {method} estimated at the initial state "
        f"({predicted.step_text(at_least=step)} s), so the structure has probably stiffened since (large "
        f"deformation, a stiffening law, growing tension): try a smaller solver.step, e.g. {step / 4:g}"
    )
