"""The `metrics:` section: summary numbers of a run, one per case of a sweep.

Each metric reduces one variable of the written frames (so `output.every` sets how
finely extremes are seen) to one number, at the end of every run (fydik_cli.measure):
`fydik run` prints them and stores them in its file as scalar variables; a sweep also
keeps them in its manifest and in the collected dataset, so thousands of cases can be
compared without opening their time histories. Cross-references (ids, written variables)
are checked with the topology.
"""

from __future__ import annotations

from typing import Literal, Optional

from pydantic import StrictBool, StrictStr, model_validator

from ..errors import Problem
from .base import Num, StrictModel
from .structures import Selection

POINT_METRICS = {
    "x": "position",
    "y": "position",
    "displacement": "position",
    "displacement_x": "position",
    "displacement_y": "position",
    "vx": "velocity",
    "vy": "velocity",
    "speed": "velocity",
    "reaction_x": "reaction",
    "reaction_y": "reaction",
}
SPRING_METRICS = {"spring_force": "spring_force", "spring_elongation": "spring_elongation", "spring_damage": "damage"}
ROTATIONAL_METRICS = {"moment": "moment", "rotation": "rotation"}
GLOBAL_METRICS = {
    "kinetic_energy": "energy",
    "elastic_energy": "energy",
    "total_energy": "energy",
    "damping_dissipation": "energy",
    "load_work": "energy",
    "support_work": "energy",
    "material_dissipation": "energy",
}
GROUP_OF = {**POINT_METRICS, **SPRING_METRICS, **ROTATIONAL_METRICS, **GLOBAL_METRICS}
"""Metric variable -> the output.variables group it is computed from."""

MetricVariable = Literal[tuple(GROUP_OF)]
Reduction = Literal[
    "final",
    "initial",
    "mean",
    "max",
    "min",
    "max_abs",
    "time_of_max",
    "time_of_min",
    "time_of_max_abs",
    "first_time_above",
    "first_time_below",
]
NEEDS_ELEMENT = ("final", "initial", "mean")
"""Reductions that need `at` for a point or element variable (the others take the
extreme over all elements when `at` is omitted)."""
RESERVED = {
    "case",
    "case_id",
    "case_index",
    "status",
    "error",
    "wall_time",
    "compute_time",
    "steps",
    "time",
    "x",
    "y",
    "vx",
    "vy",
    "spring_force",
    "spring_elongation",
    "moment",
    "rotation",
    "kinetic_energy",
    "elastic_energy",
    "damping_dissipation",
    "load_work",
    "support_work",
    "material_dissipation",
    "spring_damage",
    "node_x",
    "node_y",
    "mass",
    "rest_length",
    "spring_points",
    "rotational_spring_points",
    "network",
    "point_id",
    "spring_id",
    "rotational_spring_id",
    "spring_plastic_elongation",
    "spring_accumulated_plastic_elongation",
    "rotational_damage",
    "rotational_plastic_rotation",
    "rotational_accumulated_plastic_rotation",
    "event_time",
    "event_kind",
    "event_element_type",
    "event_element",
    "point",
    "spring",
    "rotational_spring",
    "two",
    "three",
    "event",
    "point_support",
    "load_fx",
    "load_fy",
    "reaction_x",
    "reaction_y",
}
"""Names of the variables and dimensions of a run's file and of the collected dataset: a
metric is a variable of both (named as the metric), so it cannot take one of these."""


class Metric(StrictModel):
    """One summary number of a run: `reduce` applied to `variable` (at `at`) over the frames.

    Point variables: x, y (m), displacement (distance from the initial position, m),
    displacement_x, displacement_y (m), vx, vy, speed (m/s), reaction_x, reaction_y (the
    force of the supports and prescribed motions on the point, N). Spring variables: spring_force
    (N), spring_elongation (m), spring_damage (history-dependent laws; 1 = broken);
    rotational springs: moment (N·m), rotation (rad). Global: kinetic_energy,
    elastic_energy, total_energy (kinetic + elastic), damping_dissipation,
    material_dissipation (damage and plasticity), load_work, support_work (J). A metric
    that has no value (a threshold never crossed) is empty: null in the manifest, NaN in
    the collected dataset.
    """

    name: StrictStr
    """Name of the metric (letters, digits, _): of its scalar variable in the result file,
    in a sweep's manifest and in the collected dataset."""
    variable: MetricVariable
    """What to measure (see above); its output.variables group must be written."""
    at: Optional[Selection] = None
    """Id of the point, spring or rotational spring (by the kind of `variable`); for a point
    variable also a selection of exactly one point: a one-point selection name ('beam1.end'),
    {near: [x, y]} (the nearest point, found after --set overrides, so that 'mid-span' stays
    mid-span when the mesh changes) or a region or list that holds one point. Omitted: the
    extreme over all of them (not for final, initial and mean). Not for global variables."""
    reduce: Reduction
    """final, initial, mean (over frames), max, min, max_abs (largest |value|), time_of_max,
    time_of_min, time_of_max_abs (s), first_time_above, first_time_below (first frame time
    at which the value is above/below `threshold`, s)."""
    threshold: Optional[Num] = None
    """The level for first_time_above and first_time_below."""
    sum: StrictBool = False
    """Reduce the sum of `variable` over the elements, frame by frame: over the points of
    `at` (for a point variable any selection: a support's points, a region), a list of
    spring or rotational spring ids, or all of them when `at` is omitted. The resultant of
    reaction_y over a support's points is the support's vertical reaction."""

    @model_validator(mode="after")
    def _consistent(self):
        if not self.name.isidentifier():
            raise ValueError(f"metric name '{self.name}' must be letters, digits and _ (not starting with a digit)")
        if self.name in RESERVED:
            raise ValueError(
                f"metric name '{self.name}' is the name of a variable or dimension of the result files; choose another"
            )
        crossing = self.reduce.startswith("first_time")
        if crossing and self.threshold is None:
            raise ValueError(f"reduce '{self.reduce}' needs a threshold")
        if not crossing and self.threshold is not None:
            raise ValueError(f"threshold is only for first_time_above and first_time_below, not '{self.reduce}'")
        if self.variable in GLOBAL_METRICS and self.at is not None:
            raise ValueError(f"'{self.variable}' is a global quantity: leave out 'at'")
        if self.variable in GLOBAL_METRICS and self.sum:
            raise ValueError(f"'{self.variable}' is a global quantity: there is nothing to sum")
        many = self.sum and isinstance(self.at, list) and all(isinstance(a, str) for a in self.at)
        if self.at is not None and not isinstance(self.at, str) and not many:  # selections: resolved by the loader
            kind = "spring" if self.variable in SPRING_METRICS else "rotational spring"
            raise ValueError(
                f"'{self.variable}' is measured at a {kind}: 'at' takes its id (a selection chooses points;"
                " with sum: true, a list of ids)"
            )
        if self.variable not in GLOBAL_METRICS and self.at is None and self.reduce in NEEDS_ELEMENT and not self.sum:
            raise ValueError(f"reduce '{self.reduce}' of '{self.variable}' needs 'at' (which element)")
        return self

    def elements(self) -> Optional[list[str]]:
        """The ids `at` names (one, or a sum's list); None: all (or a global variable)."""
        if self.at is None:
            return None
        return list(self.at) if isinstance(self.at, list) else [self.at]


def metric_problems(scenario, point_ids, spring_ids, rotational_ids) -> list[Problem]:
    """Cross-references of the metrics: unique names, known ids, written variables."""
    problems = []
    written = set(scenario.output.variables) if scenario.output.variables is not None else None
    seen: dict[str, int] = {}
    kinds = (
        (POINT_METRICS, set(point_ids), "point"),
        (SPRING_METRICS, set(spring_ids), "spring"),
        (ROTATIONAL_METRICS, set(rotational_ids), "rotational spring"),
    )
    for n, metric in enumerate(scenario.metrics):
        if metric.name in seen:
            problems.append(
                Problem(
                    ("metrics", n, "name"),
                    f"duplicate metric name '{metric.name}' (first at metrics[{seen[metric.name]}])",
                )
            )
        seen.setdefault(metric.name, n)
        for table, ids, kind in kinds:
            if metric.variable in table:
                unknown = [a for a in metric.elements() or () if a not in ids]
                if unknown:
                    problems.append(Problem(("metrics", n, "at"), f"unknown {kind} '{unknown[0]}'"))
                elif metric.at is None and not ids:
                    problems.append(Problem(("metrics", n, "variable"), f"the scenario has no {kind}s"))
        group = GROUP_OF[metric.variable]
        if written is not None and group not in written:
            problems.append(
                Problem(("metrics", n, "variable"), f"'{metric.variable}' needs '{group}' in output.variables")
            )
    return problems
