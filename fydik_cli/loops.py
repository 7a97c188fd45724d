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


class StaticLoop(Loop):
    """The static analysis (static.py): each step the equilibrium at its time, from the
    previous one, by Newton–Raphson; the history committed once per converged step
    (engine/stepper.settle), frames recorded through engine/rhs.measure as the compiled
    loops record them, velocities zero, with the step's Newton iterations and the tangent's
    negative eigenvalues (the `static` group: frame 0's are filled by the zero-step call the
    runner makes before the run, which the runner's measurement of frame 0 leaves alone).
    The work of the loads and the supports is integrated along the path of equilibria by
    the trapezoidal rule (exact for forces linear in the step; otherwise an O(h²)
    approximation: docs/analyses.md).

    A step that does not converge leaves the state at the last equilibrium and ends the
    call there with what it recorded (the runner writes those frames); the next call
    raises errors.NoEquilibrium, so the partial file holds every frame before it."""

    def __init__(self, run):
        from .continuation import Continuation
        from .static import Equilibrium

        super().__init__(run)
        c = run.compiled
        if c.control == "arc_length":
            self.solver = Continuation(c, c.tolerance, c.max_iterations)
            if self.solver.no_load():
                from .errors import Problem, ScenarioError

                raise ScenarioError(
                    [
                        Problem(
                            ("solver", "control"),
                            "arc_length scales the change of the loads from t = 0 to end_time, and no load or "
                            "gravity on a free point changes over it: nothing to follow",
                        )
                    ]
                )
        else:
            self.solver = Equilibrium(c, c.tolerance, c.max_iterations)
        self.failure = None

    def carried(self):
        if self.run.compiled.control == "arc_length":
            return {
                "static_peak": self.solver.peak,
                "arc_length": self.solver.numbers,
                "arc_previous": self.solver.previous,
            }
        return {"static_peak": self.solver.peak}

    def _load_factor(self) -> float:
        """λ of the continuation (the column the file holds under control: arc_length only)."""
        return self.solver.load_factor if self.run.compiled.control == "arc_length" else 0.0

    def _work_forces(self, t):
        """(applied forces, every force) at the current state and time t: what the trapezoidal
        work integrals take at each end of a step."""
        run = self.run
        total, _ = self.solver.forces(t, run.state, run.committed, run.work)
        return self.solver.applied(t, run.state.copy()), total

    def advance(self, first_step, n_steps, frames):
        from .engine.codes import AUX_LOAD_WORK, AUX_SUPPORT_WORK, EVENTS_FULL, OK
        from .engine.history import events_full
        from .engine.rhs import measure
        from .engine.stepper import settle

        if self.failure is not None:
            raise self.failure
        run, c = self.run, self.run.compiled
        sc, n, state = c.scene, c.n_points, run.state
        held = np.setdiff1d(np.arange(2 * n), self.solver.free)
        angles, fx, fy, _ = run.work
        recorded = 0
        if n_steps == 0:
            if first_step == 0 and frames.static.shape[1]:  # the call before the run: frame 0's counts
                frames.static[0, 0], frames.static[0, 1] = 0, self.solver.unstable_modes(state, run.committed)
                frames.static[0, 2] = self._load_factor()
            return OK, 0, 0, -1
        applied, total = self._work_forces(self.time(first_step))
        for m in range(n_steps):
            done = first_step + m + 1
            t = self.time(done)
            start = state.copy()
            outcome = self.solver.solve(t, state, run.committed, run.work)
            if not outcome.converged:
                state[...] = start
                self.failure = self._no_equilibrium(done, t, outcome)
                return OK, m, recorded, -1
            settle(sc, t, state, run.stages[0], run.committed, run.work)
            new_applied, new_total = self._work_forces(t)
            moved = state[: 2 * n] - start[: 2 * n]
            state[4 * n + AUX_LOAD_WORK] += 0.5 * float((applied + new_applied) @ moved)
            state[4 * n + AUX_SUPPORT_WORK] -= 0.5 * float((total[held] + new_total[held]) @ moved[held])
            applied, total = new_applied, new_total
            if done % c.every == 0 or done == c.total_steps:
                measure(sc, t, state, run.committed, angles, fx, fy, frames, recorded)
                state[2 * n : 4 * n] = 0.0  # measure imposed the prescriptions' rates
                if c.control == "arc_length" and frames.reaction.shape[1]:  # the loads at λ, not at the time
                    frames.reaction[recorded, held] = -new_total[held]
                if frames.static.shape[1]:
                    frames.static[recorded, 0] = outcome.iterations
                    frames.static[recorded, 1] = self.solver.unstable_modes(state, run.committed)
                    frames.static[recorded, 2] = self._load_factor()
                recorded += 1
            if events_full(sc):
                return EVENTS_FULL, m + 1, recorded, -1
        return OK, n_steps, recorded, -1

    def _no_equilibrium(self, step, t, outcome):
        from .errors import NoEquilibrium

        c = self.run.compiled
        point, axis = c.point_ids[outcome.dof % c.n_points], "xy"[outcome.dof // c.n_points]
        return NoEquilibrium(
            f"static analysis: no equilibrium at t = {t:g} s (step {step} of {c.total_steps}): {outcome.reason}; "
            f"the largest unbalanced force is {outcome.residual:.3g} N, on {axis} of point '{point}', after "
            f"{outcome.iterations} Newton iterations (converged means <= {c.tolerance:g} x {outcome.scale:.3g} N); "
            "the frames before it are kept. Take smaller load steps (solver.step), or, past a limit point of "
            "the load (where the structure carries no more), prescribe the displacement instead of the load"
        )


def of(spec) -> type[Loop]:
    """The loop class a method spec (solvers.py) names."""
    loop = globals().get(spec.loop)
    if not (isinstance(loop, type) and issubclass(loop, Loop)):
        raise ValueError(f"method {spec.name}: no loop class {spec.loop!r} in loops.py")
    return loop
