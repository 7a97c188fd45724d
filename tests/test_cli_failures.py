"""cli.py's one failure handler: every command runs inside it, it is the one place that turns
a FydikError into its message and exit code, and an output that cannot be written is an
error message, not a traceback."""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

import typer

from fydik_cli import cli

ROOT = Path(__file__).resolve().parents[1]


def test_every_command_runs_inside_the_failure_handler():
    group = typer.main.get_command(cli.app)
    assert group.commands
    for name, command in group.commands.items():
        assert isinstance(command, cli.HandledCommand), name


def _raises_of_exit(tree: ast.AST) -> list[str]:
    """The functions of cli.py that raise typer.Exit."""
    found = []
    for function in ast.walk(tree):
        if isinstance(function, ast.FunctionDef):
            for node in ast.walk(function):
                if isinstance(node, ast.Raise) and node.exc is not None and "typer.Exit" in ast.unparse(node.exc):
                    found.append(function.name)
    return found


def test_only_the_handler_turns_errors_into_exit_codes():
    tree = ast.parse((ROOT / "fydik_cli" / "cli.py").read_text())
    # the handler; --version (exit 0); a sweep that ran but left cases unfinished (exit 1 after its summary);
    # the viewer's server stopped by Ctrl-C (exit 130, silent with -q: a server's normal end, not an error)
    handled = ["_failures", "_version", "sweep", "_serve"]
    assert sorted(_raises_of_exit(tree)) == sorted(handled)
    caught = [ast.unparse(node.type) for node in ast.walk(tree) if isinstance(node, ast.ExceptHandler)]
    assert caught.count("FydikError") == 1


def _fydik(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "fydik_cli", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )


def test_schema_to_a_path_that_cannot_be_written_is_an_error_not_a_traceback(tmp_path):
    result = _fydik("schema", "-o", "nodir/x.json", cwd=tmp_path)
    assert result.returncode == 1
    assert result.stderr == "error: cannot write nodir/x.json: No such file or directory\n"
