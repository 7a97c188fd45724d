"""The cases of a sweep: each made by `--set` overrides on the parsed file, validated,
and named by a hash of its normalised scenario.

The case id is the sha256 of the validated scenario's JSON (every expression already a
number, every default filled in), leaving out what does not change the result: the
output path, the `sweep:` section, the `metrics:`, the checkpoints, and the settings of
how a case runs (EXECUTION). So the same case declared twice, or in two spellings, or run
on another number of threads, has one id, and a changed model gives a new one.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InvalidCases, Problem, ScenarioError, SweepError
from ..scenario import LoadedScenario, load_file, parse_path
from ..scenario.models import PointsFromTable, RotationalSpringsFromTable, SpringsFromTable
from ..scenario.sweeps import EXECUTION, Sweep
from .declare import expand, override, show

ID_LENGTH = 16
"""Hex digits of the case id (64 bits: no collision in any sweep one could run)."""
_HASH_SALT = b"fydik-case-1\n"
_EXCLUDE = {"output": {"path"}, "sweep": True, "metrics": True}


def case_id(loaded: LoadedScenario) -> str:
    """Stable id of a validated scenario (hex)."""
    scenario = loaded.scenario
    dump = scenario.model_dump(mode="json", exclude=_EXCLUDE)
    for section, key in EXECUTION:  # their defaults, not their values: the ids of sweeps that never
        model = getattr(scenario, section)  # set them stay what they were before they were left out
        dump[section][key] = type(model).model_fields[key].default
    if _reads_tables(scenario):  # the table files' content is not in the text
        dump["structure"] = loaded.topology.digest()
    text = json.dumps(dump, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(_HASH_SALT + text.encode()).hexdigest()[:ID_LENGTH]


_TABLE_ITEMS = (PointsFromTable, SpringsFromTable, RotationalSpringsFromTable)


def _reads_tables(scenario) -> bool:
    return bool(table_files(scenario))


def table_files(scenario) -> set[str]:
    """The table files a scenario reads, as written in it."""
    return {
        item.table
        for items in (scenario.points, scenario.springs, scenario.rotational_springs)
        for item in items
        if isinstance(item, _TABLE_ITEMS)
    }


def file_digest(name: str, folder: Path | None) -> str | None:
    """sha256 of a table file (relative names from the scenario's folder), None if unreadable."""
    path = Path(name).expanduser()
    if not path.is_absolute() and folder is not None:
        path = folder / path
    digest = hashlib.sha256()
    try:
        with open(path, "rb") as handle:
            for block in iter(lambda: handle.read(1 << 20), b""):
                digest.update(block)
    except OSError:
        return None
    return digest.hexdigest()


@dataclass
class Template:
    """The scenario text and base overrides that every case starts from; parsed once per
    process (the parsed YAML is not pickled, so it is cheap to send to workers)."""

    text: str
    overrides: tuple[str, ...] = ()
    path: str | None = None
    _source: object = field(default=None, repr=False, compare=False)

    def load(self, case_overrides: tuple[str, ...] | list[str] = ()) -> LoadedScenario:
        from ..scenario.loader import load_parsed

        return load_parsed(self._parsed(), (*self.overrides, *case_overrides), path=self.path)

    def _parsed(self):
        if self._source is None:
            from ..scenario.yamlsource import Source, parse

            source = parse(self.text)
            data = (
                {k: v for k, v in source.data.items() if k != "sweep"} if isinstance(source.data, dict) else source.data
            )  # the sweep section is not part of a case
            self._source = Source(data, source.lines, source.text)
        return self._source

    def __getstate__(self):
        return {**self.__dict__, "_source": None}


@dataclass(frozen=True)
class PlannedCase:
    """One validated case: its place in the sweep, its values, id and cost."""

    index: int
    values: dict
    id: str
    overrides: tuple[str, ...]
    frames: int
    bytes: int
    work: float
    """Element-stage evaluations: steps × stages × (points + springs + rotational springs)."""

    def label(self) -> str:
        return show(self.values)


@dataclass
class Plan:
    """A validated sweep: the template, the swept paths and every case."""

    template: Template
    sweep: Sweep
    paths: list[str]
    cases: list[PlannedCase]
    name: str
    metrics: list = field(default_factory=list)
    """The scenario's metrics (the same for every case: they cannot be swept)."""
    sweep_from: str = "file"
    """Where the sweep was declared: 'file' (its `sweep:` section) or 'options' (the command line)."""
    tables: dict[str, str | None] = field(default_factory=dict)
    """Table file (as the scenario names it) -> sha256 of its content, for every table a case reads."""

    @property
    def total_bytes(self) -> int:
        return sum(c.bytes for c in self.cases)

    def shard(self, k: int, n: int) -> list[PlannedCase]:
        """The k-th of n deterministic shards (round robin over the case order, so shards
        differ by at most one case and each sees the whole range of every value)."""
        if not (n >= 1 and 0 <= k < n):
            raise SweepError(f"shard {k}/{n}: need 0 <= K < N (K counts from 0)")
        return self.cases[k::n]


def make_plan(
    scenario: str | Path,
    overrides: list[str] | tuple[str, ...] = (),
    sweep: Sweep | None = None,
    base: LoadedScenario | None = None,
) -> Plan:
    """Expand and validate every case (raise InvalidCases listing the bad ones: then
    nothing may run). `sweep` (from the command line) replaces the file's section; `base`
    is the file loaded with `overrides` already, if it was."""
    base = base if base is not None else load_file(scenario, list(overrides))
    sweep_from = "options" if sweep is not None else "file"
    sweep = sweep if sweep is not None else base.scenario.sweep
    if sweep is None:
        raise SweepError(
            f"{scenario} declares no sweep: add a `sweep:` section or give --grid, --zip, --sample or --cases"
        )
    unknown = [p for p in sweep.paths() if _is_new_parameter(p, base)]
    if unknown:
        known = ", ".join(base.scenario.parameters) or "none"
        raise ScenarioError(
            [
                Problem(
                    ("sweep",),
                    f"'{p}' is not a parameter of the scenario (parameters: {known}); "
                    "a new parameter would change nothing",
                )
                for p in unknown
            ]
        )
    values_list = expand(sweep)
    template = Template(base.text, tuple(overrides), str(scenario))
    cases: list[PlannedCase] = []
    invalid: list[tuple[int, dict, list[Problem]]] = []
    seen: dict[str, PlannedCase] = {}
    tables = table_files(base.scenario)
    for index, values in enumerate(values_list):
        case_overrides = tuple(override(p, v) for p, v in values.items())
        try:
            loaded = template.load(case_overrides)
        except ScenarioError as exc:
            invalid.append((index, values, exc.problems))
            continue
        cid = case_id(loaded)
        if cid in seen:
            first = seen[cid]
            invalid.append(
                (
                    index,
                    values,
                    [Problem((), f"the same scenario as case {first.index} ({first.label()}): every case must differ")],
                )
            )
            continue
        seen[cid] = case = planned_case(index, values, cid, case_overrides, loaded)
        cases.append(case)
        tables |= table_files(loaded.scenario)
    if invalid:
        raise InvalidCases(invalid, len(values_list))
    folder = Path(scenario).parent
    return Plan(
        template,
        sweep,
        list(values_list[0]),
        cases,
        base.scenario.name,
        list(base.scenario.metrics),
        sweep_from,
        {name: file_digest(name, folder) for name in sorted(tables)},
    )


def planned_case(index: int, values: dict, cid: str, overrides: tuple[str, ...], loaded: LoadedScenario) -> PlannedCase:
    """A case's frames, size and work from its validated scenario (counted, not compiled: the
    plan costs the same whatever the size of the scene's arrays)."""
    from ..compile import frame_count, schedule
    from ..solvers import METHODS
    from ..variables import frame_bytes, sizes

    sc, topology = loaded.scenario, loaded.topology
    counts = len(topology.point_ids), len(topology.spring_ids), len(topology.rotational_ids)
    total_steps, every = schedule(sc.solver, sc.output)
    frames = frame_count(total_steps, every)
    spec = METHODS.get(sc.solver.method)
    per_frame = frame_bytes(
        sizes(
            *counts,
            static=not spec.dynamic,
            arc_length=sc.solver.control == "arc_length",
            contact=sc.contact is not None,
        ),
        sc.output.variables,
        sc.output.precision,
    )
    stages = getattr(spec, "stages", 4)
    return PlannedCase(
        index, values, cid, overrides, frames, int(frames * per_frame), total_steps * stages * sum(counts)
    )


def _is_new_parameter(path: str, base: LoadedScenario) -> bool:
    parts = parse_path(path)
    return len(parts) == 2 and parts[0] == "parameters" and parts[1] not in base.scenario.parameters


def calibrate(plan: Plan, target_steps: int = 2000) -> float:
    """Element-stage evaluations per second on this machine: a short run of the most
    expensive case's scene (its first `target_steps` steps) in a temporary folder."""
    import tempfile

    from ..runner import run

    case = max(plan.cases, key=lambda c: c.work)
    loaded = plan.template.load(case.overrides)
    solver = loaded.scenario.solver
    steps = max(1, round(solver.end_time / solver.step))
    short = case.overrides
    if steps > target_steps:
        short = (*case.overrides, override("solver.end_time", solver.step * target_steps))
        loaded = plan.template.load(short)
    with tempfile.TemporaryDirectory(prefix="fydik-calibrate-") as folder:
        result = run(loaded, Path(folder) / "calibrate.nc")
    work = case.work * min(1.0, target_steps / steps)
    return work / max(result.wall_time, 1e-6)
