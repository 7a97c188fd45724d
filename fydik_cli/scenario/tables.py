"""Points, springs and rotational springs read from table files (CSV, .npz, netCDF).

An item `{table: FILE, ...}` in `points`, `springs` or `rotational_springs` stands for one
element per row of FILE (docs/tables.md). The rows stay numpy columns all the way to the
engine, never one pydantic object per row: this module reads a file and checks what one
table can check on its own (columns known and present, numbers finite, mass > 0, ...),
vectorised; ids and references across the scenario are checked in topology.py.

Every problem is one line: the YAML path of the table item, then the file, the first bad
row and column, and how many more rows share the problem. Rows count from 1 at the first
data row (the line after a CSV's header; index 0 of the arrays of .npz and .nc files).
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

import numpy as np

from ..errors import Problem
from .base import LEAST_MASS, STATE_VARIABLES, SUBNORMAL_MASS

FLOAT, ID, TEXT, BOOL = "number", "id", "text", "true/false"
ACCEPTED_KINDS = {FLOAT: "fiuUS", ID: "fiuUS", TEXT: "US", BOOL: "bfiuUS"}
"""The numpy dtype kinds each kind of column takes (numbers: floating point or integers;
ids: integers, whole floating-point numbers or text; true/false: bool, 0 / 1 or text; text
in a number column is parsed, as a CSV's always is). Every other kind is an error naming
the file and the column: complex numbers (their imaginary part would be dropped), dates
and times (datetime64 would count days), records, Python objects."""
TAKES = {
    FLOAT: "numbers (floating point or integers)",
    ID: "ids (integers or text)",
    TEXT: "text",
    BOOL: "true/false values (bool, 0 / 1 or text)",
}
DTYPE_KINDS = {
    "b": "true/false values",
    "i": "integers",
    "u": "unsigned integers",
    "f": "floating-point numbers",
    "c": "complex numbers",
    "M": "dates and times",
    "m": "time differences",
    "U": "text",
    "S": "bytes",
    "O": "Python objects",
    "V": "records",
}
INT64_MAX = np.iinfo(np.int64).max
EXAMPLES = 3
"""Rows quoted besides the first when many rows share a problem."""
FORMATS = {".csv": "csv", ".npz": "npz", ".nc": "netcdf", ".nc4": "netcdf"}
_TRUE, _FALSE = ("true", "1", "yes"), ("false", "0", "no")


@dataclass(frozen=True)
class Column:
    name: str
    kind: str
    required: bool = False


COLUMNS = {
    "points": (
        Column("id", ID, True),
        Column("x", FLOAT, True),
        Column("y", FLOAT, True),
        Column("mass", FLOAT, True),
        Column("vx", FLOAT),
        Column("vy", FLOAT),
        Column("fixed", TEXT),
        Column("fixed_x", BOOL),
        Column("fixed_y", BOOL),
        Column("fixed_vx", BOOL),
        Column("fixed_vy", BOOL),
    ),
    "springs": (
        Column("point1", ID, True),
        Column("point2", ID, True),
        Column("id", ID),
        Column("rest_length", FLOAT),
        Column("function", TEXT),
    ),
    "rotational_springs": (
        Column("point_i", ID),
        Column("point_j", ID),
        Column("point_k", ID),
        Column("spring1", ID),
        Column("spring2", ID),
        Column("id", ID),
        Column("rest_angle", FLOAT),
        Column("function", TEXT),
        Column("correct_angle", BOOL),
    ),
}
"""The columns of each kind of table; a table's other columns are errors (a typo is never ignored)."""
ELEMENT = {"points": "point", "springs": "spring", "rotational_springs": "rotational spring"}
NAN_IS_DEFAULT = ("rest_length", "rest_angle")
"""Columns where NaN (as well as an empty field or a missing netCDF value) means: the default."""
ROTATIONAL_BY_POINTS, ROTATIONAL_BY_SPRINGS = ("point_i", "point_j", "point_k"), ("spring1", "spring2")


# --- what a table holds ------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class TableFile:
    """A table file as a scenario names it, and how a message names one of its rows."""

    file: str
    """The file as the scenario names it."""
    first_line: Optional[int]
    """File line of row 1 (a CSV without comment or blank lines between its rows), else None."""

    def where(self, row: int) -> str:
        """'points.csv row 5,001 (line 5,002)' for the 0-based row `row`."""
        line = f" (line {self.first_line + row:,})" if self.first_line is not None else ""
        return f"{self.file} row {row + 1:,}{line}"


@dataclass(frozen=True, eq=False)
class PointState:
    """The initial state of points, one entry per point: what a points table gives, and what
    the topology holds for every point of the scenario (topology.PointColumns)."""

    x: np.ndarray
    y: np.ndarray
    mass: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    fixed: np.ndarray
    """(n, 4) bool: x, y, vx, vy held at their initial values."""


@dataclass(frozen=True, eq=False)
class PointTable(PointState, TableFile):
    """The points of one table item, one entry per row."""

    ids: np.ndarray
    """int64 (a column of integers) or str."""

    def __len__(self) -> int:
        return self.x.size


@dataclass(frozen=True, eq=False)
class SpringTable(TableFile):
    """The springs of one table item."""

    point1: np.ndarray
    point2: np.ndarray
    ids: Optional[np.ndarray]
    """Given ids ('' where the row leaves it to the default '<point1>-<point2>'), or None."""
    rest_length: np.ndarray
    """NaN where the row leaves it to the initial distance."""
    function: Optional[np.ndarray]
    """Law names ('' where the row leaves it to the item's `function`), or None."""

    def __len__(self) -> int:
        return self.rest_length.size


@dataclass(frozen=True, eq=False)
class RotationalTable(TableFile):
    """The rotational springs of one table item: by three points or by two springs."""

    points: Optional[tuple[np.ndarray, np.ndarray, np.ndarray]]
    springs: Optional[tuple[np.ndarray, np.ndarray]]
    ids: Optional[np.ndarray]
    rest_angle: np.ndarray
    """NaN where the row leaves it to the initial angle."""
    function: Optional[np.ndarray]
    correct_angle: Optional[np.ndarray]
    """int8: 1 / 0, or -1 where the row leaves it to the item's `correct_angle`."""

    def __len__(self) -> int:
        return self.rest_angle.size


@dataclass(frozen=True)
class Tables:
    """The tables of a scenario by kind, each by the index of its item in the YAML list."""

    points: dict[int, PointTable] = field(default_factory=dict)
    springs: dict[int, SpringTable] = field(default_factory=dict)
    rotational_springs: dict[int, RotationalTable] = field(default_factory=dict)
    prescribed: dict[tuple[int, int], dict] = field(default_factory=dict)
    """Prescribed motions that `supports` give table points: (item, row) -> {variable: time function}."""

    def __bool__(self) -> bool:
        return bool(self.points or self.springs or self.rotational_springs)


def id_strings(ids: np.ndarray) -> list[str]:
    """The ids as the scenario's ids are: text ('12' for the integer 12)."""
    if ids.dtype.kind in "iu":
        return list(map(str, ids.tolist()))
    return ids.tolist()


def is_table_item(entry) -> bool:
    return isinstance(entry, dict) and "table" in entry


# --- problems ----------------------------------------------------------------------------


def _value(value) -> str:
    if isinstance(value, (float, np.floating)):
        return f"{float(value):g}"
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return repr(str(value))


def row_problem(path: tuple, table: TableFile, rows, column: str, message: str, values=None) -> Problem:
    """One line for every row of `rows` (a bool mask or 0-based indices) that has the same
    problem: the first row, its value, and how many more there are."""
    rows = np.asarray(rows)
    if rows.dtype == bool:
        rows = np.flatnonzero(rows)
    first = int(rows[0])
    got = f", got {_value(values[first])}" if values is not None else ""
    text = f"{table.where(first)}, column {column}: {message}{got}"
    if rows.size > 1:
        more = ", ".join(f"{int(r) + 1:,}" for r in rows[1 : 1 + EXAMPLES])
        etc = ", …" if rows.size > 1 + EXAMPLES else ""
        text += f" (and {rows.size - 1:,} more row{'s' if rows.size > 2 else ''}: {more}{etc})"
    return Problem(path, text)


class _Report:
    def __init__(self, path: tuple, table: TableFile):
        self.path, self.table, self.problems = path, table, []

    def file(self, message: str) -> None:
        self.problems.append(Problem(self.path, f"{self.table.file}: {message}"))

    def rows(self, rows, column: str, message: str, values=None) -> None:
        rows = np.asarray(rows)
        if rows.size and (rows.dtype != bool or rows.any()):
            self.problems.append(row_problem(self.path, self.table, rows, column, message, values))


# --- reading -----------------------------------------------------------------------------


class _Unreadable(Exception):
    """A file or column that cannot be read at all; the message says why."""


@dataclass
class _Raw:
    columns: dict[str, np.ndarray]
    """Column name -> values (numbers or str; masked where a netCDF value is missing)."""
    first_line: Optional[int] = None


def read_tables(data: dict, folder: Optional[Path]) -> tuple[Tables, list[Problem]]:
    """Read every table item of the parsed scenario data. Paths are relative to `folder`
    (the scenario file's folder; None: the working directory)."""
    tables, problems = Tables(), []
    for key in COLUMNS:
        entries = data.get(key)
        if not isinstance(entries, list):
            continue
        for n, entry in enumerate(entries):
            if not is_table_item(entry) or not isinstance(entry["table"], str):
                continue  # not a table, or its `table` is invalid: the model says so
            table, found = read_table(key, entry["table"], folder, (key, n))
            problems.extend(found)
            if table is not None:
                getattr(tables, key)[n] = table
    return tables, problems


def read_table(key: str, name: str, folder: Optional[Path], path: tuple) -> tuple[Optional[TableFile], list[Problem]]:
    """Read and check one table of kind `key` ('points', 'springs', 'rotational_springs')."""
    file = Path(name).expanduser()
    if not file.is_absolute():
        file = (folder if folder is not None else Path.cwd()) / file
    fmt = FORMATS.get(file.suffix.lower())
    if fmt is None:
        return None, [
            Problem(
                path + ("table",),
                f"unknown table format '{file.suffix or name}': give a .csv, .npz or .nc (netCDF) file",
            )
        ]
    spec = {c.name: c for c in COLUMNS[key]}
    try:
        if not file.is_file():
            why = "it is a folder" if file.is_dir() else "not a regular file" if file.exists() else "no such file"
            raise _Unreadable(f"cannot read {file}: {why}")
        raw = {"csv": _read_csv, "npz": _read_npz, "netcdf": _read_netcdf}[fmt](file, spec)
    except _Unreadable as exc:
        return None, [Problem(path + ("table",), f"{name}: {exc}")]
    except OSError as exc:
        return None, [Problem(path + ("table",), f"{name}: cannot read {file}: {exc.strerror or exc}")]
    base = TableFile(name, raw.first_line)
    problems = _column_problems(key, raw.columns, spec, base, path)
    if problems:
        return None, problems
    report = _Report(path, base)
    columns = {column: _convert(values, spec[column], report) for column, values in raw.columns.items()}
    if report.problems:
        return None, report.problems
    table = {"points": _points, "springs": _springs, "rotational_springs": _rotational}[key](base, columns, report)
    if not report.problems and len(table) == 0:
        report.file(
            f"the table has no rows: a table item stands for one {ELEMENT[key]} per row (to declare none, "
            "leave the item out)"
        )
    return (table if not report.problems else None), report.problems


def _column_problems(key: str, columns: dict, spec: dict, table: TableFile, path: tuple) -> list[Problem]:
    required = ", ".join(c.name for c in spec.values() if c.required) or "point_i, point_j, point_k or spring1, spring2"
    if not columns:
        return [Problem(path, f"{table.file}: the file holds no columns (required: {required})")]
    problems = []
    names = ", ".join(spec)
    for name in columns:
        if name not in spec:
            problems.append(Problem(path, f"{table.file}: unknown column '{name}' (columns of {key} tables: {names})"))
    for column in spec.values():
        if column.required and column.name not in columns:
            problems.append(
                Problem(
                    path,
                    f"{table.file}: missing column '{column.name}' "
                    f"(required: {', '.join(c.name for c in spec.values() if c.required)})",
                )
            )
    if key == "rotational_springs":
        by_points = [c for c in ROTATIONAL_BY_POINTS if c in columns]
        by_springs = [c for c in ROTATIONAL_BY_SPRINGS if c in columns]
        if by_points and by_springs:
            problems.append(
                Problem(path, f"{table.file}: give the columns point_i, point_j, point_k or spring1, spring2, not both")
            )
        elif by_springs and len(by_springs) < 2:
            problems.append(
                Problem(
                    path,
                    f"{table.file}: missing column "
                    f"'{next(c for c in ROTATIONAL_BY_SPRINGS if c not in columns)}' "
                    "(a rotational spring by springs needs spring1, spring2)",
                )
            )
        elif by_points and len(by_points) < 3:
            missing = [c for c in ROTATIONAL_BY_POINTS if c not in columns]
            problems.append(
                Problem(
                    path,
                    f"{table.file}: missing column '{missing[0]}' "
                    "(a rotational spring by points needs point_i, point_j, point_k)",
                )
            )
        elif not by_points and not by_springs:
            problems.append(
                Problem(
                    path,
                    f"{table.file}: missing columns: give point_i, point_j, point_k "
                    "(three point ids) or spring1, spring2 (two spring ids)",
                )
            )
    known = {name: values for name, values in columns.items() if name in spec}
    for name, values in known.items():
        if np.ndim(values) != 1:
            problems.append(
                Problem(path, f"{table.file}: column '{name}' must be one-dimensional, got shape {np.shape(values)}")
            )
    for name, values in known.items():
        dtype = np.asarray(np.ma.getdata(values)).dtype
        kind = spec[name].kind
        if dtype.kind not in ACCEPTED_KINDS[kind]:
            detail = f"fields {', '.join(dtype.names)}" if dtype.names else str(dtype)
            holds = DTYPE_KINDS.get(dtype.kind, "values")
            problems.append(
                Problem(path, f"{table.file}: column '{name}' holds {holds} ({detail}); it takes {TAKES[kind]}")
            )
    sizes = {name: np.shape(values)[0] for name, values in known.items() if np.ndim(values) == 1}
    if len(set(sizes.values())) > 1:
        short, long = min(sizes, key=sizes.get), max(sizes, key=sizes.get)
        problems.append(
            Problem(
                path,
                f"{table.file}: the columns differ in length: '{short}' has "
                f"{sizes[short]:,} rows, '{long}' has {sizes[long]:,}",
            )
        )
    return problems


def _loadtxt(file: Path, skip: int, usecols, dtype):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "input contained no data": a table of no rows
        return np.loadtxt(
            file,
            delimiter=",",
            skiprows=skip,
            usecols=usecols,
            dtype=dtype,
            ndmin=1,
            quotechar='"',
            comments="#",
            encoding="utf-8",
        )


def _read_csv(file: Path, spec: dict) -> _Raw:
    """A header row of column names, then one row per element; '#' starts a comment.
    Numbers and integer ids are parsed by numpy in one pass; text columns one pass each."""
    line, header = 0, None
    with open(file, "rb") as handle:
        for raw in handle:  # the header: the first line that is not blank or a comment
            line += 1
            text = raw.removeprefix(b"\xef\xbb\xbf").strip() if line == 1 else raw.strip()
            if text and not text.startswith(b"#"):
                header = text
                break
        lines_after, last = 0, b"\n"
        while chunk := handle.read(1 << 24):  # the lines after it, to tell rows from file lines
            lines_after += chunk.count(b"\n")
            last = chunk[-1:]
        lines_after += last != b"\n"
    if header is None:
        raise _Unreadable("the file is empty: a CSV table needs a header row of column names")
    try:
        names = [name.strip().strip('"').strip() for name in header.decode("utf-8").split(",")]
    except UnicodeDecodeError:
        raise _Unreadable(f"line {line}: the file is not UTF-8 text") from None
    if "" in names:
        raise _Unreadable(f"line {line} (the header): column {names.index('') + 1} has no name")
    duplicate = next((name for k, name in enumerate(names) if name in names[:k]), None)
    if duplicate is not None:
        raise _Unreadable(f"line {line} (the header): column '{duplicate}' appears twice")
    known = [(k, name) for k, name in enumerate(names) if name in spec]
    numeric = [(k, name) for k, name in known if spec[name].kind in (FLOAT, ID)]
    columns: dict[str, np.ndarray] = {name: np.zeros(0) for name in names if name not in spec}  # unknown: reported

    def dtype(name):
        return "f8" if spec[name].kind == FLOAT else "i8"

    try:
        try:
            if numeric:
                table = _loadtxt(file, line, [k for k, _ in numeric], [(name, dtype(name)) for _, name in numeric])
                columns.update({name: table[name] for _, name in numeric})
        except ValueError as exc:
            if "could not convert" not in str(exc):
                raise
            for k, name in numeric:  # which column: a text id, or a bad number reported by row below
                try:
                    columns[name] = _loadtxt(file, line, k, dtype(name))
                except ValueError as inner:
                    if "could not convert" not in str(inner):
                        raise
                    columns[name] = _loadtxt(file, line, k, str)
        for k, name in known:
            if name not in columns:
                columns[name] = _loadtxt(file, line, k, str)
    except UnicodeDecodeError:
        raise _Unreadable("the file is not UTF-8 text") from None
    except ValueError as exc:
        raise _Unreadable(_field_count(file, line, len(names)) or str(exc)) from None
    rows = {values.size for name, values in columns.items() if name in spec}
    count = rows.pop() if len(rows) == 1 else None
    return _Raw(columns, line + 1 if count is not None and count == lines_after else None)


def _field_count(file: Path, header_line: int, expected: int) -> Optional[str]:
    """The first row whose number of fields differs from the header's (a slow scan, for the message)."""
    import csv

    row = 0
    with open(file, encoding="utf-8", newline="") as handle:
        for number, text in enumerate(handle, start=1):
            if number <= header_line or not text.strip() or text.lstrip().startswith("#"):
                continue
            row += 1
            fields = next(csv.reader([text.split("#", 1)[0]]), [])
            if len(fields) != expected:
                return f"row {row:,} (line {number:,}) has {len(fields)} fields, the header has {expected}"
    return None


def _read_npz(file: Path, spec: dict) -> _Raw:
    import zipfile

    try:
        archive = np.load(file, allow_pickle=False)
    except (ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise _Unreadable(f"not a numpy .npz archive ({exc})") from None
    if not isinstance(archive, np.lib.npyio.NpzFile):
        raise _Unreadable("a single .npy array, not an .npz archive of named columns (np.savez)")
    columns = {}
    with archive:
        for name in archive.files:
            try:
                columns[name] = archive[name]
            except ValueError:
                raise _Unreadable(
                    f"column '{name}' holds Python objects; store text as a string array "
                    "(e.g. np.array(ids, dtype=str))"
                ) from None
    return _Raw(columns)


def _read_netcdf(file: Path, spec: dict) -> _Raw:
    import netCDF4

    try:
        try:
            ds = netCDF4.Dataset(file, "r", auto_complex=True)  # complex numbers as such, not as records
        except TypeError:  # netCDF4 < 1.7: complex variables read as records (refused as well)
            ds = netCDF4.Dataset(file, "r")
    except OSError as exc:
        raise _Unreadable(f"not a netCDF file ({exc})") from None
    columns, dims = {}, {}
    with ds:
        for name, var in ds.variables.items():
            if var.dimensions == (name,) and name not in spec:
                continue  # a coordinate variable
            if name not in spec:
                columns[name] = np.zeros(0)  # reported as unknown; its values are never read
                continue
            if isinstance(var.datatype, netCDF4.VLType) and var.dtype is not str:
                raise _Unreadable(
                    f"column '{name}' is a variable-length netCDF variable (a vlen of "
                    f"{np.dtype(var.dtype)}): a column holds one value per row"
                )
            values = var[:]
            if var.dtype == "S1" and values.ndim == 2:  # text as a character array
                values = netCDF4.chartostring(values)
            elif var.dtype is str or getattr(getattr(values, "dtype", None), "kind", None) == "O":
                try:
                    values = np.asarray(values, dtype=str)
                except (TypeError, ValueError):
                    raise _Unreadable(f"column '{name}' holds values that are neither numbers nor text") from None
            columns[name] = values
            dims[name] = var.dimensions[0] if var.dimensions else None
    used = {dim for name, dim in dims.items() if name in spec}
    if len(used) > 1:
        raise _Unreadable(
            f"the variables lie along different dimensions ({', '.join(sorted(map(str, used)))}); "
            "a table's columns share one"
        )
    return _Raw(columns)


# --- columns -------------------------------------------------------------------------------


def _text(values: np.ndarray) -> np.ndarray:
    if values.dtype.kind == "S":  # bytes that are not UTF-8 become lone surrogates: refused by _bad_text
        values = np.strings.decode(values, "utf-8", "surrogateescape")
    return np.strings.strip(values.astype(str))


def _bad_text(text: np.ndarray) -> np.ndarray:
    """Rows holding a character that YAML text may not hold either (docs/input.md): a lone
    surrogate (also what bytes that are not UTF-8 decode to), NUL or another control
    character but tab and line breaks. Such an id cannot be written to netCDF (UTF-8)."""
    if text.size == 0 or text.dtype.itemsize == 0:
        return np.zeros(text.size, dtype=bool)
    codes = np.ascontiguousarray(text).view(np.uint32).reshape(text.size, -1)
    length = codes.shape[1] - np.argmax(codes[:, ::-1] != 0, axis=1)  # numpy pads with NUL: a NUL inside counts
    length[~(codes != 0).any(axis=1)] = 0
    inside = np.arange(codes.shape[1])[None, :] < length[:, None]
    control = (codes < 0x20) & ~np.isin(codes, (0x09, 0x0A, 0x0D)) | (
        (codes >= 0x7F) & (codes <= 0x9F) & (codes != 0x85)
    )
    bad = (codes >= 0xD800) & (codes <= 0xDFFF) | (codes == 0xFFFE) | (codes == 0xFFFF) | control
    return (bad & inside).any(axis=1)


def factorize(values: np.ndarray) -> tuple[list[str], np.ndarray]:
    """(distinct values, code of each row) of a text column that has few distinct values."""
    codes = np.full(values.size, -1, dtype=np.int64)
    uniques: list[str] = []
    left = np.arange(values.size)
    while left.size:
        if len(uniques) >= 32:  # many: sort instead
            rest, inverse = np.unique(values[left], return_inverse=True)
            codes[left] = inverse.ravel() + len(uniques)
            uniques.extend(rest.tolist())
            break
        value = values[left[0]]
        same = values[left] == value
        codes[left[same]] = len(uniques)
        uniques.append(str(value))
        left = left[~same]
    return uniques, codes


def _convert(values, column: Column, report: _Report):
    """A raw column -> (values, blank mask or None). Blank: an empty CSV field or a missing netCDF value."""
    blank = np.ma.getmaskarray(values) if np.ma.isMaskedArray(values) else None
    values = np.ma.getdata(values)
    kind, name = column.kind, column.name
    if values.dtype.kind in "USO":
        text = _text(values)
        empty = text == ""
        blank = empty if blank is None else blank | empty
        if kind in (TEXT, ID):
            report.rows(
                _bad_text(text),
                name,
                "holds a character text may not hold (a lone surrogate or bytes that "
                "are not UTF-8, NUL or another control character)",
            )
            return text, (blank if blank.any() else None)
        if values.size == 0:
            return np.zeros(0, dtype=bool if kind == BOOL else np.float64), None
        if kind == BOOL:
            lowered = np.strings.lower(text)
            true, false = np.isin(lowered, _TRUE), np.isin(lowered, _FALSE)
            report.rows(~(true | false | blank), name, "must be true or false (or 1 / 0)", text)
            return true, (blank if blank.any() else None)
        numbers = np.full(values.size, np.nan)
        given = ~blank
        try:
            numbers[given] = text[given].astype(np.float64)
        except ValueError:  # find the rows (slowly: only when some are wrong)
            bad = np.zeros(values.size, dtype=bool)
            for row in np.flatnonzero(given):
                try:
                    numbers[row] = float(text[row])
                except ValueError:
                    bad[row] = True
            report.rows(bad, name, "must be a number", text)
        return numbers, (blank if blank.any() else None)
    if blank is not None and not blank.any():
        blank = None
    # numbers, true/false and ids (text columns hold text: ACCEPTED_KINDS saw to that)
    if kind == FLOAT:
        return values.astype(np.float64), blank
    if kind == BOOL:
        if values.dtype.kind != "b":
            report.rows(~np.isin(values, (0, 1)), name, "must be true or false (or 1 / 0)", values)
        return values.astype(bool), blank
    # ids: integers as they are, whole floating-point numbers as integers, unsigned integers
    # beyond int64 as text (as a CSV and the YAML read them: wrapped, they would turn negative)
    if values.dtype.kind == "f":
        whole = np.isfinite(values) & (np.floor(values) == values) & (np.abs(values) < 2.0**63)
        report.rows(~whole if blank is None else ~whole & ~blank, name, "an id must be an integer or text", values)
        return np.where(whole, values, 0).astype(np.int64), blank
    if values.dtype.kind == "u" and values.size and int(values.max()) > INT64_MAX:
        return values.astype(str), blank
    return values.astype(np.int64), blank


def _number(
    report: _Report, columns: dict, name: str, size: int, default: float = np.nan, required: bool = False
) -> np.ndarray:
    """A column of numbers: finite where given; `default` where blank or absent."""
    if name not in columns:
        return np.full(size, default)
    values, blank = columns[name]
    if name in NAN_IS_DEFAULT:
        blank = np.isnan(values) if blank is None else blank | np.isnan(values)
    if required and blank is not None:
        report.rows(blank, name, "is empty")
    bad = ~np.isfinite(values) if blank is None else ~np.isfinite(values) & ~blank
    report.rows(bad, name, "must be a finite number", values)
    return values if blank is None else np.where(blank, default, values)


def _required(report: _Report, columns: dict, name: str) -> np.ndarray:
    values, blank = columns[name]
    if blank is not None:
        report.rows(blank, name, "is empty")
    return values


def _optional_ids(columns: dict, name: str) -> Optional[np.ndarray]:
    if name not in columns:
        return None
    values, blank = columns[name]
    if blank is None:
        return values
    text = values.astype(str) if values.dtype.kind in "iu" else values
    return np.where(blank, "", text)


def _points(base: TableFile, columns: dict, report: _Report) -> PointTable:
    ids = _required(report, columns, "id")
    size = ids.size
    x, y, mass = (_number(report, columns, name, size, required=True) for name in ("x", "y", "mass"))
    report.rows(np.isfinite(mass) & ~(mass > 0), "mass", "must be > 0", mass)
    report.rows((mass > 0) & (mass < LEAST_MASS), "mass", SUBNORMAL_MASS, mass)
    vx = _number(report, columns, "vx", size, 0.0)
    vy = _number(report, columns, "vy", size, 0.0)
    fixed = np.zeros((size, 4), dtype=bool)
    if "fixed" in columns:
        text, _ = columns["fixed"]
        uniques, codes = factorize(text)
        for code, value in enumerate(uniques):
            words = [w for w in re.split(r"[\s,;|\[\]]+", value) if w]
            unknown = [w for w in words if w not in STATE_VARIABLES]
            if unknown:
                report.rows(
                    codes == code, "fixed", f"unknown state variable '{unknown[0]}' (x, y, vx, vy, separated by spaces)"
                )
                continue
            for word in words:
                fixed[codes == code, STATE_VARIABLES.index(word)] = True
    for axis, var in enumerate(STATE_VARIABLES):
        if f"fixed_{var}" in columns:
            values, blank = columns[f"fixed_{var}"]
            fixed[:, axis] |= values if blank is None else values & ~blank
    return PointTable(
        file=base.file, first_line=base.first_line, ids=ids, x=x, y=y, mass=mass, vx=vx, vy=vy, fixed=fixed
    )


def _springs(base: TableFile, columns: dict, report: _Report) -> SpringTable:
    point1, point2 = _required(report, columns, "point1"), _required(report, columns, "point2")
    rest = _number(report, columns, "rest_length", point1.size)
    report.rows(np.isfinite(rest) & ~(rest > 0), "rest_length", "must be > 0", rest)
    function = _optional_ids(columns, "function")
    return SpringTable(base.file, base.first_line, point1, point2, _optional_ids(columns, "id"), rest, function)


def _rotational(base: TableFile, columns: dict, report: _Report) -> RotationalTable:
    points = springs = None
    if "point_i" in columns:
        points = tuple(_required(report, columns, name) for name in ROTATIONAL_BY_POINTS)
        size = points[0].size
    else:
        springs = tuple(_required(report, columns, name) for name in ROTATIONAL_BY_SPRINGS)
        size = springs[0].size
    rest = _number(report, columns, "rest_angle", size)
    correct = None
    if "correct_angle" in columns:
        values, blank = columns["correct_angle"]
        correct = values.astype(np.int8) if blank is None else np.where(blank, -1, values).astype(np.int8)
    return RotationalTable(
        base.file,
        base.first_line,
        points,
        springs,
        _optional_ids(columns, "id"),
        rest,
        _optional_ids(columns, "function"),
        correct,
    )
