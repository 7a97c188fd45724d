"""From YAML text to a validated Scenario: parse, apply --set overrides, resolve
parameters, validate, check cross-references; every problem carries its YAML line."""

from __future__ import annotations

import os
import stat
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path

import yaml
from pydantic import ValidationError

from ..errors import InitialStateError, Problem, ScenarioError
from .expand import expand_with_tables
from .models import Scenario
from .overrides import apply_override, apply_overrides  # noqa: F401 (apply_override: still importable from here)
from .parameters import resolve_parameters
from .paths import parse_path  # noqa: F401 (still importable from here)
from .problems import pydantic_problems, with_lines
from .stages import StartState, read_start
from .tables import read_tables
from .topology import Topology, resolve
from .words import did_you_mean  # noqa: F401 (still importable from here)
from .yamlsource import MAX_BYTES, Source, parse


@dataclass(frozen=True)
class LoadedScenario:
    """A scenario that passed every check, with what it was made from."""

    scenario: Scenario
    topology: Topology
    parameters: dict[str, float]
    text: str
    overrides: tuple[str, ...] = ()
    path: Path | None = None
    start: StartState | None = None
    """The state `initial_state` names, read from its file (scenario/stages.py); None without."""


def load_file(path: str | Path, overrides: list[str] | tuple[str, ...] = ()) -> LoadedScenario:
    path = Path(path)
    text = read_scenario(path)
    loaded = _load(parse(text), overrides, path.parent)
    return replace(loaded, text=text, overrides=tuple(overrides), path=path)


def read_scenario(path: Path) -> str:
    """The UTF-8 text of a scenario file. Only a regular file is read (a FIFO would block,
    /dev/zero never end), and only if it has at most MAX_BYTES, before any parsing."""

    def refuse(why: str) -> ScenarioError:
        return ScenarioError([Problem((), f"cannot read {path}: {why}")])

    too_large = refuse(
        f"the file has more than {MAX_BYTES // 2**20} MB, the most a scenario file may have: put "
        "large lists of points and springs in tables (- {table: FILE}, docs/tables.md)"
    )
    try:  # opened without blocking (a FIFO with no writer), then looked at
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise refuse(exc.strerror or str(exc)) from None
    except ValueError as exc:  # a NUL in the path
        raise refuse(str(exc)) from None
    info = os.fstat(fd)
    if not stat.S_ISREG(info.st_mode) or info.st_size > MAX_BYTES:
        os.close(fd)
        if stat.S_ISREG(info.st_mode):
            raise too_large
        raise refuse(f"it is {_file_kind(info.st_mode)}, not a regular file")
    with os.fdopen(fd, "rb") as handle:
        try:
            raw = handle.read(MAX_BYTES + 1)
        except OSError as exc:
            raise refuse(exc.strerror or str(exc)) from None
    if len(raw) > MAX_BYTES:  # it grew since
        raise too_large
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise ScenarioError([Problem((), f"the file is not UTF-8 text (byte {exc.start})", line)]) from None


def _file_kind(mode: int) -> str:
    return (
        "a folder"
        if stat.S_ISDIR(mode)
        else "a FIFO"
        if stat.S_ISFIFO(mode)
        else "a device"
        if stat.S_ISCHR(mode) or stat.S_ISBLK(mode)
        else "a socket"
        if stat.S_ISSOCK(mode)
        else "not a file"
    )


def load_text(
    text: str, overrides: list[str] | tuple[str, ...] = (), folder: str | Path | None = None
) -> LoadedScenario:
    """`folder`: where the tables' relative paths start (default: the working directory).
    A mapping instead of text is loaded as by `load_data`."""
    if isinstance(text, Mapping):
        return load_data(text, overrides, folder)
    if not isinstance(text, str):
        raise TypeError(f"load_text takes YAML text (or a mapping, as load_data), not {type(text).__name__}")
    return _load(parse(text), overrides, Path(folder) if folder is not None else None)


def load_data(
    data: Mapping, overrides: list[str] | tuple[str, ...] = (), folder: str | Path | None = None
) -> LoadedScenario:
    """A scenario given as data (a dict of lists, numbers and text, as YAML would give it),
    checked exactly as a file is: the same errors, with paths but no line numbers. Tuples
    count as lists and numpy numbers and arrays as numbers and lists; `data` is not changed.
    The scenario's `text` (kept in the output file) is the data written as YAML."""
    problems: list[Problem] = []
    plain = _plain(data, (), problems)
    if problems:
        raise ScenarioError(problems)
    text = yaml.safe_dump(plain, sort_keys=False, allow_unicode=True)
    return _load(Source(plain, {}, text), overrides, Path(folder) if folder is not None else None)


def _plain(value, path: tuple, problems: list[Problem]):
    """A copy of `value` in the types YAML gives (dict, list, str, int, float, bool, None)."""
    if value is None or type(value) in (bool, int, float, str):
        return value
    if type(value).__module__ == "numpy":  # numpy scalars and arrays (np.float64 is a float subclass)
        return _plain(value.tolist(), path, problems) if hasattr(value, "tolist") else value
    for kind in (bool, int, float, str):  # subclasses (enums, ...) as their plain type
        if isinstance(value, kind):
            return kind(value)
    if isinstance(value, Mapping):
        out = {}
        for key, item in value.items():
            if not isinstance(key, (str, int, float, bool)):
                problems.append(Problem(path, f"a key must be text or a number, got {key!r}"))
                continue
            out[key] = _plain(item, path + (key,), problems)
        return out
    if isinstance(value, (list, tuple)):
        return [_plain(item, path + (n,), problems) for n, item in enumerate(value)]
    problems.append(
        Problem(
            path, f"must be a number, text, true/false, null, a list or a mapping, got {type(value).__name__} {value!r}"
        )
    )
    return None


def load_parsed(
    source: Source, overrides: list[str] | tuple[str, ...] = (), path: str | Path | None = None
) -> LoadedScenario:
    """As `load_text`, from YAML parsed once by `yamlsource.parse` and loaded many times
    with different overrides (the cases of a sweep); `source` itself is left unchanged."""
    folder = Path(path).parent if path is not None else None
    loaded = _load(Source(_copy_data(source.data), source.lines, source.text, values=source.values), overrides, folder)
    return replace(loaded, path=Path(path)) if path is not None else loaded


def _copy_data(value):
    """A copy of parsed YAML (yamlsource builds plain dicts, lists and immutable scalars, a
    new object for every node): what copy.deepcopy gives for it, in a quarter of the time."""
    if isinstance(value, dict):
        return {key: _copy_data(item) for key, item in value.items()}
    if isinstance(value, list):
        return [_copy_data(item) for item in value]
    return value


def _load(source: Source, overrides: list[str] | tuple[str, ...], folder: Path | None = None) -> LoadedScenario:
    text = source.text
    if not isinstance(source.data, dict):
        raise ScenarioError(
            [Problem((), "the scenario must be a mapping of keys (name, points, solver, …)", source.lines.get(()))]
        )
    data = source.data
    written = set(data)
    problems = apply_overrides(data, overrides, source.values)
    if problems:
        raise ScenarioError(problems)
    source.created = set(data) - written
    parameters, problems = resolve_parameters(data.get("parameters"))
    if problems:
        raise ScenarioError(with_lines(problems, source))
    tables, table_problems = read_tables(data, folder)  # points, springs, rotational springs from files
    data, problems = expand_with_tables(data, parameters, source, tables)  # generators, supports, selections
    if problems:
        raise ScenarioError(with_lines(problems + table_problems, source))
    if source.values > CHUNKED_FROM_VALUES:
        problems = _chunked_problems(data, parameters, source)
        if problems:
            raise ScenarioError(with_lines(problems + table_problems, source))
    try:
        scenario = Scenario.model_validate(data, context={"parameters": parameters})
    except ValidationError as exc:
        raise ScenarioError(with_lines(_validation_problems(exc, data, source) + table_problems, source)) from None
    if table_problems:
        raise ScenarioError(with_lines(table_problems, source))
    topology, problems = resolve(scenario, tables)
    if problems:
        raise ScenarioError(with_lines(problems, source))
    try:
        start = read_start(scenario, topology, folder)
    except InitialStateError as exc:
        raise type(exc)(with_lines(exc.problems, source)) from None
    return LoadedScenario(scenario, topology, parameters, text, tuple(overrides), start=start)


MAX_VALIDATION_ERRORS = 1000
"""Problems from validation shown at most (then one line says how many there are)."""
CHUNKED_FROM_VALUES = 20_000
"""A document of more values is validated first in parts (`_chunked_problems`)."""
CHUNK_ITEMS = 5_000
SHOWN_ITEMS = 20


def _validation_problems(exc: ValidationError, data, source: Source) -> list[Problem]:
    count = exc.error_count()
    problems = pydantic_problems(exc, data, Scenario)
    if count <= MAX_VALIDATION_ERRORS:
        return problems
    return problems[:MAX_VALIDATION_ERRORS] + [
        Problem((), f"{count:,} problems in all; the first {MAX_VALIDATION_ERRORS:,} are shown", source.lines.get(()))
    ]


def _chunked_problems(data: dict, parameters: dict, source: Source) -> list[Problem]:
    """The problems of a large document, found without building all of them: pydantic
    reports every error of a list at once (10^6 wrong points: 10^6 errors and gigabytes), so
    each long top-level list is validated in parts of CHUNK_ITEMS items (the other lists cut
    to their first SHOWN_ITEMS), stopping at the first part with problems. [] if all are valid."""
    base = {key: value[:SHOWN_ITEMS] if isinstance(value, list) else value for key, value in data.items()}
    trials = [(None, 0, base)] + [
        (key, start, {**base, key: value[start : start + CHUNK_ITEMS]})
        for key, value in data.items()
        if isinstance(value, list) and len(value) > SHOWN_ITEMS
        for start in range(0, len(value), CHUNK_ITEMS)
    ]
    for key, start, trial in trials:
        try:
            Scenario.model_validate(trial, context={"parameters": parameters})
        except ValidationError as exc:
            problems = [_shifted(p, key, start) for p in _validation_problems(exc, trial, source)]
            where = (
                f"{key}[{start}:{start + CHUNK_ITEMS}]"
                if key is not None
                else f"the first {SHOWN_ITEMS} items of each list"
            )
            return problems + [
                Problem(
                    (),
                    f"(a large scenario, checked in parts: only the problems in {where} are shown)",
                    source.lines.get(()),
                )
            ]
    return []


def _shifted(problem: Problem, key, start: int) -> Problem:
    """A problem found in part of list `key` (starting at item `start`), at its place in the whole list."""
    path = problem.path
    if key is not None and len(path) > 1 and path[0] == key and isinstance(path[1], int):
        path = (key, path[1] + start, *path[2:])
    return Problem(path, problem.message, problem.line)
