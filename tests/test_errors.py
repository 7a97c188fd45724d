"""One error hierarchy: every error fydik reports to a user is a FydikError defined in
fydik_cli/errors.py, with its exit code as a class attribute, listed in that module's table,
its fields set by its constructor (no module patches an attribute onto a caught exception)."""

from __future__ import annotations

import ast
import importlib
import re
from pathlib import Path

import pytest

from fydik_cli import errors
from fydik_cli.errors import FydikError

PACKAGE = Path(__file__).resolve().parents[1] / "fydik_cli"

INTERNAL = {
    "fydik_cli.scenario.tables._Unreadable": "raised and caught inside tables.py, reported as a Problem",
    "fydik_cli.scenario.builders.built.BuildError": "raised by the generator builders, caught by scenario/expand.py "
    "and reported as a Problem with its place in the generator",
    "fydik_cli.scenario.overrides._PathError": "raised and caught inside overrides.py, reported as a Problem",
    "fydik_cli.scenario.yamlsource._Bad": "raised and caught inside yamlsource.py, reported as a Problem",
    "fydik_cli.expressions.ExpressionError": "a ValueError of the expression evaluator; the scenario loader "
    "turns it into a Problem with its place in the YAML",
    "fydik_cli.output.PartialMismatch": "a ValueError of output.verify_partial; resume.py turns it into a "
    "CheckpointError",
    "fydik_cli.view.source.SourceError": "the viewer's reader: caught by view/source.py and view/server.py (the "
    "page asks again); it reaches no user as an exit",
    "fydik_cli.runner.SignalInterrupt": "a KeyboardInterrupt raised by the SIGTERM handler: the mechanism of a "
    "stop, which the runner and the CLI turn into Interrupted / Stopped",
}
"""Exception classes defined outside errors.py: none reaches a user."""


def _modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        yield ".".join(parts[:-1] if parts[-1] == "__init__" else parts), path


def _exception_classes():
    """(dotted name, class) of every class defined in the package that derives from BaseException."""
    found = []
    for name, path in _modules():
        tree = ast.parse(path.read_text())
        classes = [node.name for node in ast.walk(tree) if isinstance(node, ast.ClassDef) and node.bases]
        if not classes:
            continue
        module = importlib.import_module(name)
        for cls_name in classes:
            cls = getattr(module, cls_name, None)
            if isinstance(cls, type) and issubclass(cls, BaseException) and cls.__module__ == name:
                found.append((f"{name}.{cls_name}", cls))
    return found


def test_every_exception_class_is_in_errors_or_argued_internal():
    found = dict(_exception_classes())
    outside = {name for name, cls in found.items() if cls.__module__ != "fydik_cli.errors"}
    assert outside == set(INTERNAL)
    for name in outside:
        assert not issubclass(found[name], FydikError), name


def _table() -> dict[str, str]:
    """The class → exit code table of errors.py's docstring."""
    rows = {}
    for line in errors.__doc__.splitlines():
        match = re.match(r"^    (\w+)\s{2,}(.+?)\s{2,}\S", line)
        if match and match[1] != "class":
            rows[match[1]] = match[2]
    return rows


def test_every_error_class_is_in_the_table_with_its_exit_code():
    classes = {name: cls for name, cls in vars(errors).items() if isinstance(cls, type) and issubclass(cls, FydikError)}
    table = _table()
    assert set(table) == set(classes)
    for name, cls in classes.items():
        assert "exit_code" in cls.__dict__ or cls.__mro__[1].exit_code == cls.exit_code, name
        assert isinstance(cls.exit_code, int), name
        assert re.match(r"\d+", table[name])[0] == str(cls.exit_code), (name, table[name], cls.exit_code)


@pytest.mark.parametrize(
    "module, name",
    [
        ("fydik_cli.plot", "PlotError"),
        ("fydik_cli.accuracy", "AccuracyError"),
        ("fydik_cli.runner", "Interrupted"),
        ("fydik_cli.runner", "RunError"),
        ("fydik_cli.runfiles", "PathError"),
        ("fydik_cli.runfiles", "Busy"),
        ("fydik_cli.sweep.lock", "FolderBusy"),
        ("fydik_cli.sweep.snapshot", "PlanChanged"),
        ("fydik_cli.sweep.collect", "UnreadableCase"),
    ],
)
def test_the_old_import_places_still_give_the_classes(module, name):
    assert getattr(importlib.import_module(module), name) is getattr(errors, name)


def test_stopped_exit_codes():
    assert errors.Stopped("x").exit_code == 130 and errors.Stopped("x", 15).exit_code == 143
    assert errors.Interrupted(Path("a.partial.nc"), 1.0, signum=15).exit_code == 143
    assert errors.PlotError("x").exit_code == 2 and errors.PlotError("x", exit_code=1).exit_code == 1


def test_no_module_patches_fields_onto_a_caught_exception():
    patched = []
    for name, path in _modules():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ExceptHandler) and node.name:
                for inner in ast.walk(node):
                    targets = (
                        inner.targets
                        if isinstance(inner, ast.Assign)
                        else [inner.target]
                        if isinstance(inner, (ast.AugAssign, ast.AnnAssign))
                        else []
                    )
                    for target in targets:
                        for leaf in ast.walk(target):
                            if (
                                isinstance(leaf, ast.Attribute)
                                and isinstance(leaf.value, ast.Name)
                                and leaf.value.id == node.name
                            ):
                                patched.append(f"{name}:{leaf.lineno}: {ast.unparse(target)}")
                    if (
                        isinstance(inner, ast.Call)
                        and ast.unparse(inner.func) == "setattr"
                        and inner.args
                        and isinstance(inner.args[0], ast.Name)
                        and inner.args[0].id == node.name
                    ):
                        patched.append(f"{name}:{inner.lineno}: setattr")
    assert patched == []
