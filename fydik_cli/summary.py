"""The summary that `fydik validate` prints: counts, features, and the size of a run."""

from __future__ import annotations

import math

from .compile import CompiledScene
from .cost import long_run_warning
from .frames import scene_sizes
from .scenario import LoadedScenario
from .solvers import METHODS
from .stability import bound_text, estimate, method_limit
from .variables import frame_bytes, size_text


def describe(loaded: LoadedScenario, compiled: CompiledScene) -> list[str]:
    sc = loaded.scenario
    method = METHODS[compiled.method]
    used = [name.replace("_", " ") for name, on in compiled.features.items() if on] or ["none"]
    variables = sc.output.variables or ["all"]
    frames = compiled.n_frames
    size = frames * frame_bytes(scene_sizes(compiled), sc.output.variables, sc.output.precision)
    predicted = estimate(compiled)
    if method.adaptive:
        cost = (
            f"adaptive steps of at most {compiled.step:g} s (rtol {compiled.rtol:g}, atol {compiled.atol:g}), "
            f"{method.evaluations_per_step} force evaluations per accepted step; frames every "
            f"{compiled.every * compiled.step:g} s"
        )
    else:
        evaluations = compiled.total_steps * method.evaluations_per_step
        cost = f"{compiled.total_steps:,} steps, {evaluations:,} force evaluations"
    stable = f"stability: {predicted.describe()}"
    if not method.dynamic:
        steps = "arc-length increments" if compiled.control == "arc_length" else "load steps"
        cost = (
            f"{compiled.total_steps:,} {steps}, each an equilibrium by Newton–Raphson (unbalance <= "
            f"{compiled.tolerance:g} of the largest force, at most {compiled.max_iterations} iterations)"
        )
        stable = "stability: no time step limit (static equilibria, no dynamics)"
    elif not predicted.adaptive and compiled.step > predicted.step:
        stable += f" -- the step {compiled.step:g} s EXCEEDS it"
    elif not predicted.adaptive and math.isfinite(predicted.step):
        stable += f"; the step is {compiled.step / predicted.step:.2g} of it"
    return [
        f"name: {sc.name}",
        f"points: {compiled.n_points}, springs: {len(compiled.spring_ids)}, "
        f"rotational springs: {len(compiled.rotational_ids)}, loads: {len(sc.loads)}",
        f"features: {', '.join(used)}",
        f"solver: {compiled.method} ({method.description}), step {compiled.step:g} s, "
        f"end time {compiled.end_time:g} s: {cost}",
        stable,
        *([] if not method.dynamic else [exact_frequency(compiled, predicted)]),
        f"output: {sc.output.path or sc.name + '.nc'}, {frames:,} frames (every {compiled.every} steps), "
        f"variables: {', '.join(variables)}, about {size_text(size)} uncompressed",
    ]


def exact_frequency(compiled: CompiledScene, predicted) -> str:
    """The line beside the stable-step estimate: the exact highest natural frequency where
    the scene is small enough (modes.highest_frequency), against the estimate's bound."""
    from .modes import EXACT_FREQUENCY_DOFS, highest_frequency

    exact = highest_frequency(compiled)
    if exact is None:
        return (
            f"highest natural frequency: not computed exactly (more than {EXACT_FREQUENCY_DOFS:,} free degrees "
            "of freedom, a tangent that is not finite, or pressure loads or contact, which the tangent leaves "
            "out): the estimate's bound stands"
        )
    ratio = f", {predicted.omega_max / exact:.3g} times it" if exact > 0 and math.isfinite(predicted.omega_max) else ""
    step = ""
    if not predicted.adaptive and exact > 0:  # the exact stable step at the initial state, from the exact frequency
        limit = method_limit(predicted.method, exact, *predicted.damping)
        if 0 < limit < math.inf:
            step = f"; so the stable step is h <= {bound_text(limit, 'down', 6)} s for {predicted.method} exactly"
    return (
        f"highest natural frequency: {exact:.9g} rad/s exactly, about the initial state (the estimate bounds it by "
        f"{predicted.omega_max:.6g} rad/s{ratio}){step}"
    )


def warnings(compiled: CompiledScene) -> list[str]:
    """What `fydik validate` warns about besides the summary (as `fydik run` does before it starts)."""
    return [text for text in (long_run_warning(compiled),) if text is not None]
