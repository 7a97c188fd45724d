"""How each kind of method runs: which compiled loop, how its arguments are assembled, what
it carries from call to call, where its blocks may end, its time and its step counts. A
method spec (solvers.py) names its loop class (`spec.loop`, found by `of`); the runner's integrator holds
what every method has (the state, the accumulated angles, the workspace, the stages, the
blow-up guard) and asks its method's loop for the rest. Engine modules are imported when a
loop runs.

Every loop's `advance(first_step, n_steps, frames)` returns (status, steps taken, frames
recorded, element), as engine/stepper.advance, the frames recorded from frame 0 of
`frames` (engine/scene.FrameRecord).
"""

from __future__ import annotations

import numpy as np


class Loop:
    """What is the same for every kind; `run` is the integrator (runner's)."""

    def __init__(self, run):
        self.run = run

    def advance(self, first_step: int, n_steps: int, frames):
        raise NotImplementedError

    def carried(self) -> dict[str, np.ndarray]:
        """What the loop carries from one call to the next besides the state, the angles
        and the guard (a checkpoint saves it): by name, as the checkpoint stores it."""
        return {}

    def time(self, step: int) -> float:
        """Simulated time reached after `step` nominal steps."""
        return min(step * self.run.compiled.step, self.run.compiled.end_time)

    def counts(self) -> tuple[int | None, int | None]:
        """(accepted, rejected) steps of an error-controlled method; None for the others."""
        return None, None

    def block(self, step: int, n_steps: int) -> int:
        """The steps of the next call, from those that fit the frame buffer."""
        return n_steps


class ExplicitLoop(Loop):
    """A fixed-step tableau (engine/stepper.advance, in chunks between the energy checks:
    engine/guard.guarded_advance; engine/parallel.py for a scene compiled for threads).
    Every stage is recomputed before use: nothing carries over."""

    def advance(self, first_step, n_steps, frames):
        run, c, m = self.run, self.run.compiled, self.run.method
        if c.scene.buffer_x.shape[0] > 1:  # compiled for threads: the parallel engine
            from .engine.parallel import guarded_advance_parallel as loop
        else:
            from .engine.guard import guarded_advance as loop

        return loop(
            c.scene,
            m.a,
            m.b,
            m.c,
            run.state,
            run.committed,
            run.work,
            run.stages,
            run.guard,
            first_step,
            n_steps,
            c.step,
            c.end_time,
            c.total_steps,
            c.every,
            frames,
        )


class VerletLoop(Loop):
    """Velocity Verlet (engine/verlet.py): stages[0] carries a_n and the powers."""

    def advance(self, first_step, n_steps, frames):
        from .engine.verlet import verlet_advance

        run, c = self.run, self.run.compiled
        return verlet_advance(
            c.scene,
            run.state,
            run.committed,
            run.work,
            run.stages,
            run.guard,
            first_step,
            n_steps,
            c.step,
            c.end_time,
            c.total_steps,
            c.every,
            frames,
        )

    def carried(self):
        return {"stages": self.run.stages[0]}


class AdaptiveLoop(Loop):
    """An embedded pair with error control (engine/adaptive.py): its controller (`control`:
    the proposed step, the counts, the time reached) and its FSAL stage carry over; the
    error is measured over the positions and velocities that are not prescribed; blocks end
    on frame times, so that where the runner splits the run never changes the steps taken."""

    def __init__(self, run):
        from .engine.adaptive import C_STEP, N_CONTROL

        super().__init__(run)
        compiled = run.compiled
        sc, n = compiled.scene, compiled.n_points
        self.control = np.zeros(N_CONTROL)
        self.control[C_STEP] = compiled.step
        self.error_weight = np.ones(4 * n)
        for i, axis, velocity in zip(sc.presc_point, sc.presc_axis, sc.presc_velocity):
            self.error_weight[(2 + axis) * n + i] = 0.0
            if not velocity:
                self.error_weight[axis * n + i] = 0.0

    def advance(self, first_step, n_steps, frames):
        from .engine.adaptive import adaptive_advance

        run, c, m = self.run, self.run.compiled, self.run.method
        return adaptive_advance(
            c.scene,
            m.a,
            m.b,
            m.error_weights,
            m.c,
            run.state,
            run.committed,
            run.work,
            run.stages,
            self.control,
            run.guard,
            self.error_weight,
            first_step,
            n_steps,
            c.step,
            c.end_time,
            c.total_steps,
            c.every,
            c.rtol,
            c.atol,
            frames,
        )

    def carried(self):
        return {"stages": self.run.stages[0], "control": self.control}

    def time(self, step):
        from .engine.adaptive import C_TIME

        return float(self.control[C_TIME])

    def counts(self):
        from .engine.adaptive import C_ACCEPTED, C_REJECTED

        return int(self.control[C_ACCEPTED]), int(self.control[C_REJECTED])

    def block(self, step, n_steps):
        c = self.run.compiled
        if step + n_steps < c.total_steps:
            n_steps = max(c.every, n_steps - (step + n_steps) % c.every)
            n_steps = min(n_steps, c.total_steps - step)
        return n_steps


def of(spec) -> type[Loop]:
    """The loop class a method spec (solvers.py) names."""
    loop = globals().get(spec.loop)
    if not (isinstance(loop, type) and issubclass(loop, Loop)):
        raise ValueError(f"method {spec.name}: no loop class {spec.loop!r} in loops.py")
    return loop
