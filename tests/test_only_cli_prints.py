"""Only cli.py prints or exits: every other module returns values, raises a FydikError (which
cli.py's one failure handler turns into a message and an exit code) or calls the `notice` /
`progress` callbacks it is given. A module that printed or exited on its own would bypass the
handler (no exit code of the table, text on stdout that `fydik expand` pipes as YAML) and
could not be used from Python or a notebook."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "fydik_cli"

ALLOWED = {
    "cli.py": "the command line: the only module that prints, shows progress and exits",
    "progress.py": "the progress bar of the Python API (`simulate(progress=True)`), drawn by rich in a terminal "
    "or by IPython's display in a notebook: the one display outside the CLI, and it prints nothing "
    "else",
}

CALLS = {
    "print",
    "exit",
    "quit",
    "sys.exit",
    "os._exit",
    "typer.Exit",
    "typer.echo",
    "typer.secho",
    "click.echo",
    "click.secho",
    "Console",
    "rich.console.Console",
    "rich.print",
    "display",
    "IPython.display.display",
    "pprint",
    "pprint.pprint",
    "breakpoint",
}
RAISED = {"SystemExit", "typer.Exit", "click.exceptions.Exit", "typer.Abort", "click.Abort"}
STREAMS = {"sys.stdout", "sys.stderr", "sys.__stdout__", "sys.__stderr__"}


def _offences(tree: ast.AST) -> list[str]:
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            name = ast.unparse(node.func)
            if name in CALLS:
                found.append(f"{node.lineno}: calls {name}")
        elif isinstance(node, ast.Raise) and node.exc is not None:
            raised = node.exc.func if isinstance(node.exc, ast.Call) else node.exc
            if ast.unparse(raised) in RAISED:
                found.append(f"{node.lineno}: raises {ast.unparse(raised)}")
        elif isinstance(node, ast.Attribute) and ast.unparse(node) in STREAMS:
            found.append(f"{node.lineno}: uses {ast.unparse(node)}")
        elif isinstance(node, ast.ImportFrom) and node.module in ("sys", "typer", "click", "rich.console"):
            names = {alias.name for alias in node.names}
            if names & {"stdout", "stderr", "exit", "echo", "secho", "Exit", "Console"}:
                found.append(f"{node.lineno}: imports {sorted(names)} from {node.module}")
    return found


def test_only_cli_prints_or_exits():
    offences = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        name = path.relative_to(PACKAGE).as_posix()
        if name not in ALLOWED:
            found = _offences(ast.parse(path.read_text()))
            if found:
                offences[name] = found
    assert offences == {}


def test_the_scan_finds_each_kind():
    source = (
        "import sys\nfrom rich.console import Console\nprint(1)\nsys.exit(2)\nraise SystemExit(3)\n"
        "raise typer.Exit(1)\nsys.stderr.write('x')\nConsole().print('y')\nprint('z', file=sys.stdout)\n"
    )
    lines = {int(line.split(":")[0]) for line in _offences(ast.parse(source))}
    assert lines == set(range(2, 10))  # every line but `import sys`
    assert _offences(ast.parse("import sys\nnotice('x')\nraise ValueError('y')\nsys.path.append('z')\n")) == []


def test_the_allowed_modules_exist():
    for name in ALLOWED:
        assert (PACKAGE / name).is_file(), name
