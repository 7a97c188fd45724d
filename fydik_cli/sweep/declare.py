"""Declare a sweep: from the file's `sweep:` section or the command line, to the list of
cases (each a mapping path → value) and to the `--set` overrides that make each case.

Random samples use only `Generator(PCG64(seed)).random()` (uniform doubles, whose
stream numpy keeps stable) and transform them here, so a seed gives the same cases on
every machine; Latin hypercube strata are permutations drawn the same way.
"""

from __future__ import annotations

import csv
import itertools
import json
import math
import re
from pathlib import Path
from statistics import NormalDist

import numpy as np
from pydantic import ValidationError

from ..errors import Problem, ScenarioError, SweepError
from ..scenario.paths import normal_path
from ..scenario.sweeps import Arange, Linspace, Logspace, RandomSamples, Sweep

MAX_CASES = 1_000_000
"""More cases than this is almost surely a mistake in the declaration (and a folder of
that many files is unwieldy): split the sweep."""


def expand(sweep: Sweep) -> list[dict[str, object]]:
    """All cases of a sweep, in order: the Cartesian product of the grid axes, the zip
    block, the random block and the explicit cases (the last varies fastest)."""
    factors: list[list[dict]] = []
    for path, values in sweep.grid.items():
        factors.append([{normal_path(path): v} for v in axis_values(values)])
    if sweep.zip:
        columns = {normal_path(p): v for p, v in sweep.zip.items()}
        length = len(next(iter(columns.values())))
        factors.append([{p: v[i] for p, v in columns.items()} for i in range(length)])
    if sweep.random is not None:
        factors.append(sample(sweep.random))
    if sweep.cases:
        factors.append([{normal_path(p): v for p, v in case.items()} for case in sweep.cases])
    count = math.prod(len(f) for f in factors)
    if count > MAX_CASES:
        sizes = " x ".join(str(len(f)) for f in factors)
        raise SweepError(
            f"the sweep has {count:,} cases ({sizes}); more than {MAX_CASES:,} is not supported: "
            "split it into several sweeps"
        )
    return [{k: v for part in combination for k, v in part.items()} for combination in itertools.product(*factors)]


def axis_values(values) -> list:
    """The values of one axis: an explicit list, or a range expanded."""
    if isinstance(values, list):
        return list(values)
    if isinstance(values, Linspace):
        return [_tidy(v) for v in np.linspace(values.start, values.stop, values.num)]
    if isinstance(values, Logspace):
        return [_tidy(v) for v in np.geomspace(values.start, values.stop, values.num)]
    if isinstance(values, Arange):
        if all(isinstance(v, int) for v in (values.start, values.stop, values.step)):
            return list(range(values.start, values.stop, values.step))
        count = math.ceil((values.stop - values.start) / values.step - 1e-9)
        return [_tidy(values.start + i * values.step) for i in range(count)]
    raise TypeError(f"not a sweep axis: {values!r}")


def _tidy(value) -> float:
    """Drop the round-off of a range (0.30000000000000004 -> 0.3): 15 significant digits."""
    return float(f"{float(value):.15g}")


def sample(block: RandomSamples) -> list[dict[str, object]]:
    """The random cases: `samples` draws of every listed value."""
    rng = np.random.Generator(np.random.PCG64(block.seed))
    n, paths = block.samples, [normal_path(p) for p in block.values]
    u = rng.random((n, len(paths)))
    if block.method == "latin_hypercube":
        strata = np.argsort(rng.random((len(paths), n)), axis=1, kind="stable")
        u = (strata.T + u) / n
    columns = []
    for j, dist in enumerate(block.values.values()):
        p = np.clip(u[:, j], 1e-16, 1 - 1e-16)
        if dist.type == "uniform":
            column = dist.low + p * (dist.high - dist.low)
        elif dist.type == "loguniform":
            column = np.exp(math.log(dist.low) + p * (math.log(dist.high) - math.log(dist.low)))
        else:
            normal = NormalDist(dist.mean, dist.std)
            column = np.array([normal.inv_cdf(float(q)) for q in p])
        columns.append([float(v) for v in column])
    return [{path: columns[j][i] for j, path in enumerate(paths)} for i in range(n)]


# --- cases as overrides ------------------------------------------------------------


def override(path: str, value) -> str:
    """The `--set` text that gives `path` exactly `value` (floats round-trip bit for bit)."""
    return f"{path}={yaml_scalar(value)}"


def yaml_scalar(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        text = repr(value)
        mantissa, e, exponent = text.partition("e")
        if e and "." not in mantissa:  # YAML 1.1 reads '1e-05' as text; '1.0e-05' is a float
            text = f"{mantissa}.0e{exponent}"
        return text
    return json.dumps(str(value))  # a double-quoted YAML string


def show(values: dict[str, object]) -> str:
    """'parameters.EI=100, solver.method=rk4' for messages and tables."""
    return ", ".join(f"{path}={_short(v)}" for path, v in values.items())


def _short(value) -> str:
    return f"{value:.6g}" if isinstance(value, float) else str(value).lower() if isinstance(value, bool) else str(value)


# --- the command line ------------------------------------------------------------------

_CALL = re.compile(r"^\s*([a-z_]+)\s*\((.*)\)\s*$")


def from_options(
    grid=(),
    zips=(),
    samples_of=(),
    samples: int | None = None,
    seed: int | None = None,
    method: str | None = None,
    cases_file: str | Path | None = None,
) -> Sweep | None:
    """The sweep declared by `fydik sweep` options (None if none is given):

    --grid PATH=1,2,3 | PATH=linspace(a,b,n) | logspace(a,b,n) | arange(a,b,step)
    --zip PATH=1,2,3 (several, of one length), --sample PATH=uniform(a,b) | loguniform(a,b) |
    normal(mean,std) with --samples N --seed S [--sampling latin_hypercube], --cases FILE.csv
    (a header of paths, a row per case).
    """
    data: dict = {}
    problems: list[Problem] = []
    for option, items, parse in (
        ("--grid", grid, _values),
        ("--zip", zips, _values),
        ("--sample", samples_of, _distribution),
    ):
        for item in items:
            path, sep, text = item.partition("=")
            if not sep or not path.strip():
                problems.append(Problem((option,), f"'{item}' is not of the form PATH=VALUES"))
                continue
            try:
                value = parse(text)
            except ValueError as exc:
                problems.append(Problem((option,), f"'{item}': {exc}"))
                continue
            block = {"--grid": "grid", "--zip": "zip", "--sample": "random"}[option]
            target = (
                data.setdefault(block, {})
                if block != "random"
                else data.setdefault("random", {"values": {}}).setdefault("values", {})
            )
            target[path.strip()] = value
    if "random" in data:
        data["random"].update(
            {k: v for k, v in (("samples", samples), ("seed", seed), ("method", method)) if v is not None}
        )
        for key, flag in (("samples", "--samples"), ("seed", "--seed")):
            if key not in data["random"]:
                problems.append(Problem(("--sample",), f"random samples need {flag}"))
    elif samples is not None or seed is not None or method is not None:
        problems.append(Problem(("--samples",), "--samples, --seed and --sampling go with --sample PATH=DISTRIBUTION"))
    if cases_file is not None:
        try:
            data["cases"] = read_cases(cases_file)
        except (OSError, ValueError) as exc:
            problems.append(Problem(("--cases",), f"{cases_file}: {exc}"))
    if problems:
        raise ScenarioError(problems)
    if not data:
        return None
    try:
        return Sweep.model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(
            [
                Problem(("sweep (options)", *[p for p in e["loc"] if not _is_tag(p)]), e["msg"])
                for e in exc.errors(include_url=False)
            ]
        ) from None


def _is_tag(part) -> bool:
    return isinstance(part, str) and (
        part in ("list", "range", "linspace", "logspace", "arange", "uniform", "loguniform", "normal")
        or part.startswith(("function-", "tagged"))
    )


def _values(text: str):
    call = _CALL.match(text)
    if call:
        name, args = call.group(1), [_token(a) for a in call.group(2).split(",")]
        keys = {
            "linspace": ("start", "stop", "num"),
            "logspace": ("start", "stop", "num"),
            "arange": ("start", "stop", "step"),
        }.get(name)
        if keys is None:
            raise ValueError(f"unknown range '{name}' (linspace, logspace, arange)")
        if len(args) != 3:
            raise ValueError(f"{name} takes 3 numbers ({', '.join(keys)}), got {len(args)}")
        return {"type": name, **dict(zip(keys, args))}
    values = [_token(t) for t in text.split(",")]
    if values == [""]:
        raise ValueError("no values")
    return values


def _distribution(text: str):
    call = _CALL.match(text)
    keys = {"uniform": ("low", "high"), "loguniform": ("low", "high"), "normal": ("mean", "std")}
    if not call or call.group(1) not in keys:
        raise ValueError("expected uniform(low,high), loguniform(low,high) or normal(mean,std)")
    args = [_token(a) for a in call.group(2).split(",")]
    if len(args) != 2:
        raise ValueError(f"{call.group(1)} takes 2 numbers, got {len(args)}")
    return {"type": call.group(1), **dict(zip(keys[call.group(1)], args))}


def _token(text: str):
    """A scalar as typed on a command line or in a CSV cell."""
    text = text.strip()
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    if text.lower() in ("true", "false"):
        return text.lower() == "true"
    if len(text) >= 2 and text[0] == text[-1] and text[0] in "'\"":
        return text[1:-1]
    return text


MAX_CASES_BYTES = 256 << 20


def read_cases(path: str | Path) -> list[dict]:
    """Explicit cases from a CSV file: the header names the paths, each row is a case.
    Only a regular file is read (a FIFO would block, a device never end), of at most
    MAX_CASES_BYTES."""
    import io
    import os
    import stat

    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    mode = os.fstat(fd).st_mode
    if not stat.S_ISREG(mode):
        os.close(fd)
        kind = "a folder" if stat.S_ISDIR(mode) else "a FIFO" if stat.S_ISFIFO(mode) else "a device or socket"
        raise ValueError(f"it is {kind}, not a regular file")
    with os.fdopen(fd, "rb") as handle:
        raw = handle.read(MAX_CASES_BYTES + 1)
    if len(raw) > MAX_CASES_BYTES:
        raise ValueError(
            f"the file has more than {MAX_CASES_BYTES // 2**20} MB, the most a cases file may have: "
            "split the sweep into several (--shard, or several files)"
        )
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"the file is not UTF-8 text (byte {exc.start})") from None
    rows = list(csv.reader(io.StringIO(text, newline="")))
    rows = [row for row in rows if any(cell.strip() for cell in row)]
    if not rows:
        raise ValueError("the file is empty (expected a header of paths and a row per case)")
    header = [cell.strip() for cell in rows[0]]
    _check_header(header)
    cases = []
    for n, row in enumerate(rows[1:], 2):
        if len(row) != len(header):
            raise ValueError(f"line {n} has {len(row)} values but the header has {len(header)}")
        cases.append({path: _token(cell) for path, cell in zip(header, row)})
    if not cases:
        raise ValueError("no cases below the header")
    return cases


def _check_header(header: list[str]):
    """Every column names a path, once (a repeated path would silently take the last column)."""
    seen: dict[str, int] = {}
    for column, path in enumerate(header, 1):
        if not path:
            raise ValueError(f"column {column} of the header is empty (each column names a path)")
        try:
            key = normal_path(path)
        except ValueError:
            key = path  # not a path: the sweep reports it with its place
        if key in seen:
            same = "" if path == header[seen[key] - 1] else f" ('{header[seen[key] - 1]}')"
            raise ValueError(f"the header names '{path}' twice (columns {seen[key]}{same} and {column})")
        seen[key] = column
