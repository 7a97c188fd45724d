"""What a run will cost before it starts: force evaluations, and the wall time they take.

The time is a model, not a measurement (measuring would mean compiling and running the
stepper): nanoseconds per force evaluation, calibrated with benchmarks/lattice.py's direct
calls of the RK4 loop on one thread of the shared 2-core x86-64 VM of benchmarks/RESULTS.md
(2 points: ~500 ns an evaluation; the 10×10 lattice, 100 points, 342 springs and 160
rotational springs: ~8 µs; the 32×32 lattice: 50–110 µs, by the load of the machine). It
is meant for orders of magnitude: to say that a run of 10^14 steps takes years, not hours.
"""

from __future__ import annotations

from .compile import CompiledScene
from .engine import codes
from .solvers import METHODS

NS_PER_EVALUATION = 500.0
"""The fixed cost of one evaluation and its share of the step (impose, combine, checks)."""
NS_PER_POINT = 4.0
NS_PER_LINEAR_SPRING, NS_PER_SPRING = 10.0, 30.0
"""Linear springs have their own loop; other laws pay a dispatch (2–4x, engine/rhs.py)."""
NS_PER_LINEAR_ROTATIONAL, NS_PER_ROTATIONAL = 25.0, 50.0
LONG_RUN_SECONDS = 86400.0
"""Runs predicted to take longer than a day get a warning from `validate` and `run`."""


def force_evaluations(compiled: CompiledScene) -> int:
    """Force evaluations of the run (dopri5: at least, for its accepted steps at the largest step)."""
    return compiled.total_steps * METHODS[compiled.method].evaluations_per_step


def seconds_per_evaluation(compiled: CompiledScene) -> float:
    sc = compiled.scene
    springs, rotational = sc.spring_law.size, sc.rot_law.size
    linear_springs = int((sc.spring_law == codes.LINEAR).sum())
    linear_rotational = int((sc.rot_law == codes.LINEAR).sum())
    ns = (
        NS_PER_EVALUATION
        + NS_PER_POINT * compiled.n_points
        + NS_PER_LINEAR_SPRING * linear_springs
        + NS_PER_SPRING * (springs - linear_springs)
        + NS_PER_LINEAR_ROTATIONAL * linear_rotational
        + NS_PER_ROTATIONAL * (rotational - linear_rotational)
    )
    return ns * 1e-9


def predicted_seconds(compiled: CompiledScene) -> float:
    """Wall time of the run's force evaluations on one thread (the model above)."""
    return force_evaluations(compiled) * seconds_per_evaluation(compiled)


def duration(seconds: float) -> str:
    """'3.2 hours', '7.3 years': the unit that makes the number readable."""
    for unit, length in (("years", 365.25 * 86400), ("days", 86400), ("hours", 3600), ("minutes", 60)):
        if seconds >= length:
            return f"{seconds / length:,.2g} {unit}"
    return f"{seconds:.2g} s"


def long_run_warning(compiled: CompiledScene) -> str | None:
    """The warning `validate` and `run` give a run predicted to take more than a day, or None."""
    seconds = predicted_seconds(compiled)
    if seconds < LONG_RUN_SECONDS:
        return None
    at_least = "at least " if METHODS[compiled.method].adaptive else ""
    return (
        f"end_time / step = {compiled.total_steps:.3g} steps ({at_least}{force_evaluations(compiled):.3g} force "
        f"evaluations of about {seconds_per_evaluation(compiled) * 1e6:.2g} µs each): the run would take "
        f"{at_least}about {duration(seconds)} on one thread; check solver.step ({compiled.step:g} s) and "
        f"solver.end_time ({compiled.end_time:g} s)"
    )
