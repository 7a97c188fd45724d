"""sweep.json: the planned sweep, frozen in its folder by the first driver that runs it.

It holds what the plan was made from (the scenario text, the `--set` overrides, the sweep
declaration, a digest of every table file) and every validated case (values, id, frames,
size, work). Later drivers (the other shards of a job array, resumes) compare what they
are given with it: the same inputs run the recorded cases without validating them again;
other inputs are a new plan, and a new plan whose cases differ is refused unless asked
for (`replan`), so that one folder never mixes two versions of a sweep. Written once,
atomically (a hard link claims the name, so of two shards starting together one wins);
replaced only by a replan.
"""

from __future__ import annotations

import difflib
import hashlib
import json
import os
from pathlib import Path

from ..errors import PlanChanged, SweepError
from .cases import Plan, PlannedCase, Template, file_digest, make_plan
from .declare import override

PLAN = "sweep.json"
FORMAT = "fydik-sweep-2"
FORMATS = ("fydik-sweep-1", FORMAT)
"""fydik-sweep-1 (before snapshots) lists the cases only: its folders are compared by case ids."""
MAX_DIFF_LINES = 8


def describe(plan: Plan) -> dict:
    """The snapshot of a plan (deterministic: every driver of one plan writes the same)."""
    text = plan.template.text
    return {
        "format": FORMAT,
        "name": plan.name,
        "scenario": plan.template.path,
        "overrides": list(plan.template.overrides),
        "paths": plan.paths,
        "sweep": plan.sweep.model_dump(mode="json", exclude_defaults=True),
        "sweep_from": plan.sweep_from,
        "text_sha256": hashlib.sha256(text.encode()).hexdigest(),
        "tables": plan.tables,
        "text": text,
        "cases": [
            {"index": c.index, "id": c.id, "parameters": c.values, "frames": c.frames, "bytes": c.bytes, "work": c.work}
            for c in plan.cases
        ],
    }


def read_snapshot(folder: Path) -> dict | None:
    """The folder's sweep.json (None if there is none); a file that is not one is an error
    naming it."""
    path = Path(folder) / PLAN
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        return None
    except OSError as exc:
        raise SweepError(f"cannot read {path}: {exc.strerror or exc}") from None
    try:
        data = json.loads(raw)
    except ValueError as exc:
        raise SweepError(
            f"{path} is not valid JSON ({exc}): the sweep's plan is damaged. Plan it again from "
            "the scenario with `fydik sweep ... --replan` (finished cases are kept)"
        ) from None
    problem = _snapshot_problem(data)
    if problem:
        raise SweepError(
            f"{path} is not a fydik sweep plan: {problem}. Plan it again from the scenario with "
            "`fydik sweep ... --replan` (finished cases are kept)"
        )
    return data


def _snapshot_problem(data) -> str | None:
    if not isinstance(data, dict):
        return f"expected an object, got {type(data).__name__}"
    if data.get("format") not in FORMATS:
        return f"'format' is {json.dumps(data.get('format'))}, not one of {', '.join(FORMATS)}"
    kinds = {"name": str, "paths": list, "cases": list, "overrides": list, "sweep": dict}
    if data["format"] == FORMAT:
        kinds.update({"text": str, "tables": dict, "sweep_from": str})
    for key, kind in kinds.items():
        if not isinstance(data.get(key), kind):
            return f"'{key}' is missing" if key not in data else f"'{key}' is not a {kind.__name__}"
    case_kinds = {"index": int, "id": str, "parameters": dict}
    if data["format"] == FORMAT:
        case_kinds.update({"frames": int, "bytes": int, "work": (int, float)})
    for n, case in enumerate(data["cases"]):
        if not isinstance(case, dict):
            return f"cases[{n}] is not an object"
        for key, kind in case_kinds.items():
            if not isinstance(case.get(key), kind) or isinstance(case.get(key), bool):
                return f"cases[{n}].{key} is missing" if key not in case else f"cases[{n}].{key} is not valid"
    return None


def save_snapshot(folder: Path, plan: Plan, replace: bool = False) -> bool:
    """Write the plan's snapshot: only if there is none (False if another driver's came
    first), or in place of the old one (`replace`)."""
    path = Path(folder) / PLAN
    text = _dumps(describe(plan))
    temporary = path.with_name(f".{PLAN}.{os.getpid()}.tmp")
    temporary.write_text(text, encoding="utf-8")
    try:
        if replace:
            os.replace(temporary, path)
            return True
        try:
            os.link(temporary, path)  # fails if the name exists: of two drivers, one claims it
        except FileExistsError:
            return False
        except OSError:  # no hard links on this file system: an exclusive create instead
            try:
                with open(path, "x", encoding="utf-8") as handle:
                    handle.write(text)
            except FileExistsError:
                return False
        return True
    finally:
        temporary.unlink(missing_ok=True)


def _dumps(description: dict) -> str:
    """Indented, but one line per case (a sweep of 10^5 cases stays a file one can page through)."""
    head = json.dumps({k: v for k, v in description.items() if k != "cases"}, indent=1, allow_nan=False)
    cases = ",\n  ".join(json.dumps(c, separators=(",", ":"), allow_nan=False) for c in description["cases"])
    return f'{head[:-2]},\n "cases": [\n  {cases}\n ]\n}}\n'


def same_cases(snapshot: dict, plan: Plan) -> bool:
    return [(c["index"], c["id"]) for c in snapshot["cases"]] == [(c.index, c.id) for c in plan.cases]


def differences(snapshot: dict, text: str, overrides, sweep: dict | None, tables: dict) -> list[str]:
    """What differs between the snapshot and these inputs (the scenario text, the --set
    overrides, the sweep from options or None for the file's, the table digests), one line
    each; empty if nothing does."""
    found = []
    if "text" in snapshot and snapshot["text"] != text:
        found.append("the scenario file changed:\n" + _diff(snapshot["text"], text))
    if list(overrides) != snapshot["overrides"]:
        found.append(f"the --set overrides changed: {_shown(snapshot['overrides'])} -> {_shown(overrides)}")
    before = snapshot.get("sweep_from", "options" if "text" not in snapshot else "file")
    if sweep is not None and (before != "options" or sweep != snapshot["sweep"]):
        found.append(
            "the sweep options changed"
            if before == "options"
            else "the sweep is now given by options; it was the file's sweep: section"
        )
    elif sweep is None and before == "options":
        found.append(
            "the sweep was given by options (--grid, --zip, --sample, --cases); now it is the file's sweep: section"
        )
    for name, digest in snapshot.get("tables", {}).items():
        now = tables.get(name)
        if now != digest:
            found.append(f"the table {name} " + ("is unreadable or gone" if now is None else "changed"))
    return found


def plan_differences(snapshot: dict, plan: Plan) -> list[str]:
    """As `differences`, between a snapshot and the inputs of a plan."""
    sweep = plan.sweep.model_dump(mode="json", exclude_defaults=True) if plan.sweep_from == "options" else None
    return differences(snapshot, plan.template.text, plan.template.overrides, sweep, plan.tables)


def input_differences(snapshot: dict, scenario: Path, text: str, overrides, sweep: dict | None) -> list[str]:
    """As `differences`, the tables read again from their files now."""
    if "text" not in snapshot:
        return ["the folder was planned by a fydik that kept no snapshot"]
    tables = {name: file_digest(name, Path(scenario).parent) for name in snapshot["tables"]}
    return differences(snapshot, text, overrides, sweep, tables)


def _diff(old: str, new: str) -> str:
    lines = [
        line
        for line in difflib.unified_diff(old.splitlines(), new.splitlines(), "planned", "now", n=0, lineterm="")
        if not line.startswith(("---", "+++"))
    ]
    shown = [f"      {line}" for line in lines[:MAX_DIFF_LINES]]
    if len(lines) > MAX_DIFF_LINES:
        shown.append(f"      ... ({len(lines) - MAX_DIFF_LINES} more diff lines)")
    return "\n".join(shown)


def _shown(overrides) -> str:
    return "[" + ", ".join(f"'{o}'" for o in overrides) + "]" if overrides else "none"


def refusal(folder: Path, snapshot: dict, plan: Plan, doing: str = "running this one") -> PlanChanged:
    """The error of a plan whose cases differ from the folder's: what changed, how many cases."""
    changed = plan_differences(snapshot, plan)
    before = {c["id"] for c in snapshot["cases"]}
    now = {c.id for c in plan.cases}
    lines = [
        f"the sweep in {folder} was planned from other inputs; {doing} into it would mix two versions "
        "of the sweep in one folder:"
    ]
    if not changed and before == now:
        changed = ["the cases are in another order"]
    elif not changed:
        changed = [
            "no input differs that the plan records, but the cases do: this fydik identifies cases "
            "differently from the one that planned the sweep (another version)"
        ]
    lines += [f"  - {what}" for what in changed]
    lines.append(
        f"  so {len(before - now):,} of the {len(before):,} planned cases are not in the new plan, "
        f"which has {len(now - before):,} cases that were not planned"
    )
    lines.append(
        "run with --replan to plan the sweep anew as it is now (finished cases that are still in the "
        "new plan are kept), or restore the inputs, or give another folder (-o)"
    )
    return PlanChanged("\n".join(lines))


def plan_in(folder: Path, scenario: str | Path, overrides, sweep, base) -> tuple[Plan, list[str]]:
    """The plan to run into `folder`: the folder's own when these are the inputs it was made
    from (its cases not validated again), else the plan of these inputs (every case
    validated); and what differs from the folder's plan (empty when nothing does, or when
    the folder has none). `base`: the scenario loaded with `overrides`."""
    snapshot = read_snapshot(folder) if Path(folder).is_dir() else None
    if snapshot is None:
        return make_plan(scenario, overrides, sweep, base), []
    declared = sweep.model_dump(mode="json", exclude_defaults=True) if sweep is not None else None
    changed = input_differences(snapshot, scenario, base.text, overrides, declared)
    if not changed:
        return plan_from_snapshot(snapshot, scenario, base), []
    return make_plan(scenario, overrides, sweep, base), changed


def plan_from_snapshot(snapshot: dict, scenario: str | Path, base=None) -> Plan:
    """The snapshot's plan, its cases as recorded (not validated again); tables are read
    relative to `scenario`, the file the snapshot was compared with; `base`, if given, is
    the snapshot's scenario loaded (for its metrics)."""
    from ..scenario.sweeps import Sweep

    template = Template(snapshot["text"], tuple(snapshot["overrides"]), str(scenario))
    if base is None:
        base = template.load(())  # once, for the metrics: it was valid when the plan was made
    cases = [
        PlannedCase(
            c["index"],
            c["parameters"],
            c["id"],
            tuple(override(p, v) for p, v in c["parameters"].items()),
            c["frames"],
            c["bytes"],
            c["work"],
        )
        for c in snapshot["cases"]
    ]
    return Plan(
        template,
        Sweep.model_validate(snapshot["sweep"]),
        list(snapshot["paths"]),
        cases,
        snapshot["name"],
        list(base.scenario.metrics),
        snapshot["sweep_from"],
        dict(snapshot["tables"]),
    )
