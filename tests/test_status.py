"""The table of kernel status codes (fydik_cli/status.py) against the engine: every code a
kernel returns has its row, every row is a code the engine defines and a kernel returns, and
every fact a message template names is one the runner computes."""

from __future__ import annotations

import ast
import string
from pathlib import Path

from fydik_cli.engine import codes
from fydik_cli.runner import FailureFacts
from fydik_cli.status import LARGEST_FORCE, STATUSES, WHERE, WHERE_ADAPTIVE, is_failure

ENGINE = Path(__file__).resolve().parents[1] / "fydik_cli" / "engine"


def _returned_codes() -> set[str]:
    """The names from engine/codes.py that a kernel returns as its status: `return NAME` or
    `return NAME, ...` in any engine module, NAME imported from .codes."""
    found = set()
    for path in ENGINE.glob("*.py"):
        tree = ast.parse(path.read_text())
        imported = {
            alias.asname or alias.name
            for node in ast.walk(tree)
            if isinstance(node, ast.ImportFrom) and node.module == "codes"
            for alias in node.names
        }
        for node in ast.walk(tree):
            if isinstance(node, ast.Return) and node.value is not None:
                first = node.value.elts[0] if isinstance(node.value, ast.Tuple) and node.value.elts else node.value
                if isinstance(first, ast.Name) and first.id in imported:
                    found.add(first.id)
    return found


def test_every_returned_status_code_has_its_row_and_every_row_is_returned():
    returned = _returned_codes()
    assert {"OK", "NON_FINITE", "ENERGY_GROWTH"} <= returned  # the scan finds the kernels' returns
    assert returned == {status.name for status in STATUSES.values()}


def test_each_row_is_the_code_of_its_name():
    for code, status in STATUSES.items():
        assert getattr(codes, status.name) == code, status.name
    assert len(set(STATUSES)) == len(STATUSES)


def test_failures_have_a_message_and_the_others_do_not_stop_the_run():
    assert not is_failure(codes.OK) and not is_failure(codes.EVENTS_FULL)
    for status in STATUSES.values():
        if status.failure:
            assert status.message, status.name


def _fields(template: str) -> set[str]:
    return {field.split(".")[0].split("[")[0] for _, field, _, _ in string.Formatter().parse(template) if field}


def test_every_fact_a_template_names_is_one_the_runner_computes():
    facts = {name for name, value in vars(FailureFacts).items() if isinstance(value, property)}
    for status in STATUSES.values():
        if status.failure:
            named = _fields(status.message) | _fields(status.advice)
            assert named <= facts, (status.name, named - facts)
    assert _fields(WHERE) == {"time", "step"}
    assert _fields(WHERE_ADAPTIVE) == {"time", "accepted", "rejected"}
    assert _fields(LARGEST_FORCE) == {"spring", "force"}


def test_a_template_is_filled_from_the_facts_it_names_only():
    asked = []

    class Facts:
        def __getitem__(self, name):
            asked.append(name)
            return {
                "where": "t = 1 s (step 10)",
                "largest_force": "",
                "step_advice": "lower solver.step",
                "rtol": 1e-6,
                "atol": 1e-9,
                "step_floor": 1e-15,
            }[name]

    text = STATUSES[codes.STEP_TOO_SMALL].text(Facts())
    assert text == (
        "dopri5 could not meet rtol = 1e-06, atol = 1e-09 at t = 1 s (step 10): the step fell below "
        "1e-15 s; loosen solver.rtol/atol, or look for a singular event (points meeting, a law with a "
        "jump)"
    )
    assert set(asked) == {"rtol", "atol", "where", "step_floor"}  # no force evaluation for this code
