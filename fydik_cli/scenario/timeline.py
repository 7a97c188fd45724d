"""The run's step and frame counts from `solver` and `output`: one definition for the
validation (topology.py refuses what the engine cannot take) and for compile.py (the
integers the engine runs on).

The engine numbers steps with int64 and times them as step_number * step in float64, so
a run has at most MAX_STEPS = 2^53 steps: beyond it the step number is no longer exact as
a float and consecutive step times coincide (a step below half the float resolution of
the end time advances nothing). No run comes near it: 10^15 steps of the smallest scene
take years, and `fydik validate` and `run` warn long before (fydik_cli/cost.py).
"""

from __future__ import annotations

import math
from typing import Optional

MAX_STEPS = 2**53
DEFAULT_FRAMES = 1000


def step_ratio(solver) -> float:
    """end_time / step as a float (inf when it overflows)."""
    return solver.end_time / solver.step


def total_steps(solver) -> int:
    """Steps of the run; the last is shortened to land on end_time. Call only for a solver
    that `problems` accepts."""
    return max(1, math.ceil(step_ratio(solver) - 1e-9))


def frame_every(solver, output, steps: int) -> int:
    """Steps between frames: output.every, output.dt / step, or about DEFAULT_FRAMES frames;
    at most `steps` (a longer interval writes the same frames: the first and the last)."""
    if output.every is not None:
        every = output.every
    elif output.dt is not None:
        ratio = output.dt / solver.step
        every = max(1, round(ratio)) if ratio <= steps else steps
    else:
        every = max(1, math.ceil(steps / DEFAULT_FRAMES))
    return min(every, steps)


def problems(solver, output) -> list[tuple[tuple, str]]:
    """(YAML path, message) for each count the engine cannot run."""
    found: list[tuple[tuple, str]] = []
    ratio = step_ratio(solver)
    if solver.step > solver.end_time:
        found.append((("solver", "step"), f"step {solver.step:g} is larger than end_time {solver.end_time:g}"))
    elif not ratio <= MAX_STEPS:
        found.append(
            (
                ("solver", "step"),
                f"end_time / step = {ratio:.3g} steps, more than 2^53 = {MAX_STEPS:.2g}: "
                "beyond it the steps' times cannot be told apart in float64 (and no run "
                "could take them: 10^15 steps take years); raise solver.step or lower "
                "solver.end_time",
            )
        )
    if output.dt is not None:
        dt_ratio = output.dt / solver.step
        whole = _nearest_whole(dt_ratio)
        if whole is not None and (abs(dt_ratio - whole) > 1e-9 * max(1.0, dt_ratio) or whole < 1):
            lower = max(1, math.floor(dt_ratio)) * solver.step
            found.append(
                (
                    ("output", "dt"),
                    f"{output.dt:g} is not a whole multiple of solver.step {solver.step:g} "
                    f"(try {lower:g} or {lower + solver.step:g})",
                )
            )
    return found


def _nearest_whole(ratio: float) -> Optional[int]:
    """round(ratio), or None beyond the floats (an interval longer than any run: one frame
    at the start and one at the end)."""
    return round(ratio) if math.isfinite(ratio) else None
