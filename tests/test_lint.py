"""The habits that keep the layers (issue 19): the import contracts in pyproject.toml
([tool.importlinter], checked by import-linter) and ruff ([tool.ruff]), run as the suite runs,
each by the tool users run, in its own process, failing with the tool's report."""

from __future__ import annotations

import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "fydik_cli"


def _tool(name: str) -> str:
    found = shutil.which(name, path=str(Path(sys.executable).parent)) or shutil.which(name)
    if found is None:
        pytest.fail(f"{name} is not installed: it is in the test extra (pip install -e '.[test]')")
    return found


def _run(*argv: str) -> subprocess.CompletedProcess:
    # a hang guard only: each tool takes seconds
    return subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, timeout=600)


def _contracts() -> dict[str, dict]:
    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["importlinter"]
    return {contract["name"]: contract for contract in config["contracts"]}


def test_import_contracts_are_kept():
    done = _run(_tool("lint-imports"), "--no-cache")
    assert done.returncode == 0, done.stdout + done.stderr
    assert "BROKEN" not in done.stdout and done.stdout.count("KEPT") == len(_contracts()), done.stdout


def test_every_module_of_the_package_is_placed_in_the_contracts():
    """The contracts that mean "everything else" list the modules: a new module must be
    placed (or the engine could import it unnoticed)."""
    names = {p.stem for p in PACKAGE.glob("*.py") if p.stem not in ("__init__", "__main__")}
    names |= {p.name for p in PACKAGE.iterdir() if (p / "__init__.py").is_file()}
    engine = _contracts()["The engine imports nothing of the package"]
    assert set(engine["forbidden_modules"]) == {f"fydik_cli.{n}" for n in names - {"engine"}}
    typer = _contracts()["Only the command line uses typer, and nothing imports the command line"]
    assert set(typer["source_modules"]) == {f"fydik_cli.{n}" for n in names - {"cli"}}


def test_ruff_finds_nothing():
    done = _run(_tool("ruff"), "check", "--no-cache", ".")
    assert done.returncode == 0, done.stdout + done.stderr


def test_ruff_format_is_applied():
    done = _run(_tool("ruff"), "format", "--check", "--no-cache", ".")
    assert done.returncode == 0, "run: ruff format .\n" + done.stdout + done.stderr
