"""Fuzzed input (issue 7, "Input that tries everything"; issue 13, "The property that must
hold"): property-based tests that mutate valid scenarios and check that every input ends in
either a valid `LoadedScenario` or one `ScenarioError` whose problems each carry a message
(and, for valid YAML, a place in the document): never another exception, never a hang,
bounded memory and CPU time.

The classes: mutated data and text, anchors and aliases, deep nesting, bytes that are not
UTF-8, random documents; numbers written as text (big integers, dates, base-60, hexadecimal
and octal, leading zeros, inf/nan, YAML 1.1 booleans) in number and text places, where the
value read must also be the one the docs (docs/input.md) give it; keys that are not text;
`--set` values (nesting, aliases, bytes that are not UTF-8, escapes, big integers, the same
numbers as text); special files (FIFOs, devices, folders, huge files, symlinks to them).
Most go through the loader in process; a sample goes through `fydik validate` end to end.

Inputs are counted; the total is printed at the end of the module (test_zz_inputs_counted)
and must reach MIN_INPUTS in the default run. The `slow` variants run SLOW times as many
examples (more than 10,000 inputs): they only run when selected with `-m slow` (or
FYDIK_FUZZ_SLOW=1; `.ci/run` runs them weekly), so the default run stays short. No test
bounds wall time: CPU time is bounded per input (MAX_CPU_PER_INPUT), and hypothesis
deadlines are off.
"""

from __future__ import annotations

import copy
import math
import os
import re
import resource
import signal
import subprocess
import sys
import time
import tracemalloc
from collections import Counter
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fydik_cli.errors import ScenarioError
from fydik_cli.scenario import LoadedScenario, load_file, load_text

ROOT = Path(__file__).resolve().parents[1]
MIN_INPUTS = 2_000
COUNTS: Counter = Counter()
"""Inputs tried, by test (the default run must reach MIN_INPUTS in total)."""

SMALL = """\
name: small
parameters: {k: 10, m: 2 * k / 20}
functions:
  lin: {type: linear, k: k}
points:
  - {id: a, x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {id: b, x: 1, y: 0, mass: m}
  - {id: c, x: 1, y: 1, mass: m}
springs:
  - {id: ab, points: [a, b], function: lin}
  - {id: bc, points: [b, c], function: {type: linear, k: 5}}
rotational_springs:
  - {id: j, springs: [ab, bc], function: lin}
loads:
  - {point: c, force: [0, -1], time: {type: ramp, duration: 0.1}}
solver: {method: rk4, step: 0.001, end_time: 0.01}
output: {every: 1}
"""
GENERATED = """\
name: generated
parameters: {E: 1.0e6, a: 0.1}
functions:
  crack: {type: softening, k: 1.0, limit: 1.0e-3, fracture_energy: 0.5}
  glass: {type: brittle, k: 100, tension_limit: 0.01, compression_strength: 5}
  cable: {type: tension_only, k: 50, gap: 0.001}
generators:
  - {type: beam, name: b1, start: [0, 1], end: [0.4, 1], segments: 4, EA: 1000, EI: 10, mass_per_length: 1,
     supports: {start: clamped}}
  - type: lattice
    name: blk
    origin: [0, 0]
    size: [0.4, 0.3]
    spacing: a
    young_modulus: E
    density: 100
    thickness: 0.01
    notches: [{x: [0.19, 0.21], y: [0, 0.1]}]
    function: crack
    strength_scatter: {distribution: weibull, modulus: 6, seed: 2}
springs:
  - {points: [b1.end, blk.top_right], function: cable}
rotational_springs:
  - {points: [b1.2, b1.3, b1.4], function: {type: plastic, k: 10, yield_force: 0.1, hardening: 1}}
supports:
  - {at: blk.bottom, fixed: [x, y]}
  - {at: {near: [0.2, 0.3], of: blk}, prescribed: {vy: {type: ramp, duration: 0.01, amplitude: 0.1}}}
loads:
  - {points: b1, total_force: [0, -1]}
solver: {method: rk4, step: 1.0e-4, end_time: 0.002}
output: {every: 5}
"""
BASES = {
    "oscillator": (ROOT / "scenarios" / "oscillator.yaml").read_text(),
    "cantilever": (ROOT / "scenarios" / "cantilever.yaml").read_text(),
    "small": SMALL,
    "generated": GENERATED,
}
BASE_DATA = {name: yaml.safe_load(text) for name, text in BASES.items()}

MAX_CPU_PER_INPUT = 10.0
"""CPU seconds one input may take in process (the largest here take ~0.5 s): a bound on the
work that a busy machine does not change, unlike hypothesis' wall-clock deadline."""

FUZZ = settings(
    deadline=None,
    database=None,
    print_blob=True,
    suppress_health_check=[
        HealthCheck.too_slow,
        HealthCheck.data_too_large,
        HealthCheck.filter_too_much,
        HealthCheck.large_base_example,
    ],
)


# --- the property ----------------------------------------------------------------------


def _is_yaml(text: str) -> bool:
    """Valid, non-empty YAML (an empty document has nothing to point at)."""
    try:
        return yaml.safe_load(text) is not None
    except Exception:  # noqa: BLE001 - anything the plain loader refuses (or runs out of stack on)
        return False


def _check_error(exc: ScenarioError, text: str | None, lineless_ok=lambda problem: False) -> None:
    assert exc.problems, "a ScenarioError without problems"
    for problem in exc.problems:
        assert isinstance(problem.message, str) and problem.message.strip(), problem
        assert isinstance(problem.path, tuple), problem
        assert all(type(part) in (str, int) for part in problem.path), problem  # keys are text, not True or 1.5
        assert problem.line is None or (isinstance(problem.line, int) and problem.line >= 1), problem
        str(problem)  # printable
    lineless = [p for p in exc.problems if p.line is None and not lineless_ok(p)]
    if lineless and text is not None and text.strip() and len(text) < 200_000 and _is_yaml(text):
        # valid YAML: every problem points into the document (its line)
        assert not lineless, f"no line for {lineless[0]} in:\n{text[:2000]}"


def _from_set(problem) -> bool:
    """A problem of a --set value: about the command line, so without a line of the file."""
    return problem.path[:1] == ("--set",) or problem.message.endswith("(set by --set)")


def check_text(text: str, counter: str, overrides=()) -> LoadedScenario | ScenarioError:
    """The property, in process: a LoadedScenario or one clean ScenarioError (returned),
    within MAX_CPU_PER_INPUT."""
    COUNTS[counter] += 1
    started = time.process_time()
    try:
        loaded = load_text(text, list(overrides))
    except ScenarioError as exc:
        cpu = time.process_time() - started
        assert cpu < MAX_CPU_PER_INPUT, f"{cpu:.1f} s of CPU time for:\n{text[:2000]}"
        _check_error(exc, text, lineless_ok=_from_set)
        return exc
    cpu = time.process_time() - started
    assert cpu < MAX_CPU_PER_INPUT, f"{cpu:.1f} s of CPU time for:\n{text[:2000]}"
    assert isinstance(loaded, LoadedScenario)
    return loaded


def check_bytes(raw: bytes, tmp: Path, counter: str) -> None:
    COUNTS[counter] += 1
    path = tmp / "fuzz.yaml"
    path.write_bytes(raw)
    try:
        loaded = load_file(path)
    except ScenarioError as exc:
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError:
            text = None
        _check_error(exc, text)
        return
    assert isinstance(loaded, LoadedScenario)


# --- strategies ------------------------------------------------------------------------

EXTREME = [
    1e308,
    -1e308,
    1.7976931348623157e308,
    5e-324,
    -0.0,
    0.0,
    float("nan"),
    float("inf"),
    float("-inf"),
    10**400,
    -(10**400),
    2**63,
    -(2**63) - 1,
    10**19,
    0,
    -1,
    1,
    True,
    False,
    None,
    "",
    " ",
    "nan",
    ".nan",
    ".inf",
    "-.inf",
    "1e309",
    "1e308 * 10",
    "10**10**10",
    "0/0",
    "1/0",
    "sqrt(-1)",
    "log(0)",
    "x",
    "k k",
    "((((",
    "__import__('os')",
    "()",
    "[]",
    "{}",
    "~",
    "2024-01-01",
    "0x1F",
    "0o17",
    "1_000",
    "+12",
    "é",
    "\u0000",
    "\ud7ff",
    "a" * 300,
]


def scalars() -> st.SearchStrategy:
    return st.one_of(
        st.sampled_from(EXTREME),
        st.integers(min_value=-(10**30), max_value=10**30),
        st.floats(allow_nan=True, allow_infinity=True),
        st.text(max_size=12),
        st.booleans(),
        st.none(),
    )


def values() -> st.SearchStrategy:
    return st.recursive(
        scalars(),
        lambda inner: st.one_of(
            st.lists(inner, max_size=4),
            st.dictionaries(
                st.one_of(st.text(max_size=8), st.sampled_from(["id", "type", "k", "x", "points"])), inner, max_size=4
            ),
        ),
        max_leaves=8,
    )


def _paths(node, path=()):
    """Every path into a plain YAML structure (the root excluded)."""
    if isinstance(node, dict):
        for key, value in node.items():
            yield path + (key,)
            yield from _paths(value, path + (key,))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield path + (i,)
            yield from _paths(value, path + (i,))


def _get(node, path):
    for part in path:
        node = node[part]
    return node


ID_TEXT = st.one_of(
    st.text(max_size=20),
    st.sampled_from(
        ["a", "b", "mass", "anchor", "p10", "s0", "ab", "nope", "", " a", "a b", "-", "[x]", "null", "1", "é"]
    ),
)


@st.composite
def mutated(draw, base_names=tuple(BASES)):
    """A base scenario with 1–6 structural mutations applied to its data."""
    name = draw(st.sampled_from(base_names))
    data = copy.deepcopy(BASE_DATA[name])
    for _ in range(draw(st.integers(1, 6))):
        paths = list(_paths(data))
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent = _get(data, path[:-1])
        key = path[-1]
        kind = draw(
            st.sampled_from(
                ["drop", "retype", "extreme", "id", "duplicate", "reference", "cycle", "add_key", "huge_list"]
            )
        )
        if kind == "drop":
            del parent[key]
        elif kind == "retype":
            parent[key] = draw(values())
        elif kind == "extreme":
            parent[key] = draw(st.sampled_from(EXTREME))
        elif kind == "id":
            entries = [p for p in paths if p[-1] == "id"] or [path]
            where = draw(st.sampled_from(entries))
            _get(data, where[:-1])[where[-1]] = draw(ID_TEXT)
        elif kind == "duplicate":
            lists = [p for p in paths if isinstance(_get(data, p), list) and _get(data, p)]
            if lists:
                where = _get(data, draw(st.sampled_from(lists)))
                where.append(copy.deepcopy(draw(st.sampled_from(where))))
        elif kind == "reference":
            refs = [
                p
                for p in paths
                if len(p) >= 2
                and p[-2] in ("points", "springs")
                and isinstance(p[-1], int)
                and isinstance(_get(data, p), str)
            ] + [p for p in paths if p[-1] in ("point", "function") and isinstance(_get(data, p), str)]
            if refs:
                where = draw(st.sampled_from(refs))
                _get(data, where[:-1])[where[-1]] = draw(ID_TEXT)
        elif kind == "cycle":
            params = data.get("parameters")
            if isinstance(params, dict) and len(params) >= 1:
                names = list(params)
                a = draw(st.sampled_from(names))
                b = draw(st.sampled_from(names))
                params[a] = f"{b} + 1"
                params[b] = draw(st.sampled_from([f"{a} * 2", f"{a}", f"{a} + {b}", "1"]))
        elif kind == "add_key":
            if isinstance(parent, dict):
                parent[draw(st.one_of(st.text(max_size=10), st.sampled_from(["id", "type", "extra", "points"])))] = (
                    draw(values())
                )
        elif kind == "huge_list":
            parent[key] = [draw(scalars())] * draw(st.integers(0, 2000))
    return name, data


def dump(data) -> str:
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True, width=10**6)


@st.composite
def text_mutated(draw):
    """A base scenario's text, with its lines deleted, duplicated (duplicate keys), re-indented
    or with random characters spliced in."""
    text = BASES[draw(st.sampled_from(list(BASES)))]
    lines = text.splitlines()
    for _ in range(draw(st.integers(1, 4))):
        if not lines:
            break
        i = draw(st.integers(0, len(lines) - 1))
        kind = draw(st.sampled_from(["delete", "duplicate", "indent", "dedent", "splice", "truncate"]))
        if kind == "delete":
            del lines[i]
        elif kind == "duplicate":
            lines.insert(i, lines[i])
        elif kind == "indent":
            lines[i] = " " * draw(st.integers(1, 5)) + lines[i]
        elif kind == "dedent":
            lines[i] = lines[i].lstrip()
        elif kind == "splice":
            j = draw(st.integers(0, len(lines[i])))
            junk = draw(
                st.one_of(
                    st.text(max_size=6),
                    st.sampled_from(
                        [
                            "&a ",
                            "*a",
                            "*nope",
                            "!!python/name:os.system ",
                            "!tag ",
                            "<<: ",
                            "{",
                            "]",
                            ": ",
                            "- ",
                            "\t",
                            "? ",
                            "%YAML 1.1\n",
                            "---\n",
                            "...\n",
                            "|",
                            ">",
                            "'",
                            '"',
                            "#",
                            "\ufeff",
                            "\x00",
                            "\x85",
                        ]
                    ),
                )
            )
            lines[i] = lines[i][:j] + junk + lines[i][j:]
        elif kind == "truncate":
            lines = lines[:i]
    return "\n".join(lines) + "\n"


@st.composite
def alias_documents(draw):
    """Anchors and aliases: merges, aliased points and springs, self-reference and
    exponential "billion laughs" expansions of random width and depth."""
    kind = draw(st.sampled_from(["bomb", "merge", "alias_values", "self", "undefined", "bomb_in_field"]))
    if kind in ("bomb", "bomb_in_field"):
        width, depth = draw(st.integers(2, 12)), draw(st.integers(2, 12))
        rows = [f"a0: &a0 [{', '.join(['lol'] * width)}]"]
        rows += [f"a{n}: &a{n} [{', '.join([f'*a{n - 1}'] * width)}]" for n in range(1, depth)]
        if kind == "bomb":
            return "name: t\n" + "\n".join(rows) + "\n"
        field = draw(st.sampled_from(["description", "parameters", "points", "solver"]))
        return (
            "name: t\n"
            + "\n".join(rows)
            + f"\n{field}: *a{depth - 1}\n"
            + "solver: {step: 0.01, end_time: 0.1}\n" * (field != "solver")
        )
    if kind == "merge":
        extra = draw(st.sampled_from(["", "x: 1", "id: a", "mass: -1", "<<: *p", "fixed: [x, x]"]))
        return (
            ("name: t\nbase: &p {x: 0, y: 0, mass: 1}\n" if draw(st.booleans()) else "name: t\n")
            + "points:\n  - &first {id: a, <<: *p, fixed: [x, y]}\n"
            f"  - {{id: b, <<: *p{', ' + extra if extra else ''}}}\n"
            "  - *first\n"
            * draw(st.integers(0, 1))
            + "springs:\n  - {points: [a, b], function: {type: linear, k: 1}}\n"
            "solver: {step: 0.01, end_time: 0.1}\n"
        )
    if kind == "alias_values":
        return (
            "name: t\nparameters: {k: &k 10, m: *k}\n"
            "points:\n  - &pt {id: a, x: 0, y: 0, mass: *k, fixed: &fx [x, y]}\n  - *pt\n"
            "  - {id: b, x: 1, y: 0, mass: 1, fixed: *fx}\n"
            "springs:\n  - &s {points: [a, b], function: {type: linear, k: *k}}\n  - *s\n"
            "solver: &sv {step: 0.01, end_time: 0.1}\noutput: *sv\n"
        )
    if kind == "self":
        return draw(
            st.sampled_from(
                [
                    "name: t\npoints: &a [*a]\n",
                    "name: t\nx: &a {y: *a}\n",
                    "&a [*a, *a]\n",
                    "name: t\np: &a\n  q: &b [*a, *b]\n",
                ]
            )
        )
    return "name: t\npoints: [*missing]\n"


@st.composite
def deep_documents(draw):
    depth = draw(st.one_of(st.integers(150, 260), st.integers(900, 3000), st.integers(4_000, 6_000)))
    field = draw(st.sampled_from(["description", "points", "parameters", "solver", "output"]))
    style = draw(st.sampled_from(["flow_list", "flow_map", "block_map", "block_list", "mixed"]))
    if style == "flow_list":
        value = "[" * depth + "1" + "]" * depth
    elif style == "flow_map":
        value = "{a: " * depth + "1" + "}" * depth
    elif style == "mixed":
        value = "[{a: " * (depth // 2) + "1" + "}]" * (depth // 2)
    else:
        depth = min(depth, 1000)  # block nesting: the text grows with depth squared
        rows = [("  " * n) + ("a:" if style == "block_map" else "-") for n in range(depth)]
        return f"name: t\n{field}:\n" + "\n".join("  " + row for row in rows) + " 1\n"
    return f"name: t\n{field}: {value}\nsolver: {{step: 0.01, end_time: 0.1}}\n"


@st.composite
def raw_bytes(draw):
    """A base scenario's bytes with invalid UTF-8 and other encodings spliced in."""
    raw = BASES[draw(st.sampled_from(list(BASES)))].encode()
    for _ in range(draw(st.integers(1, 3))):
        i = draw(st.integers(0, len(raw)))
        junk = draw(
            st.one_of(
                st.binary(min_size=1, max_size=6),
                st.sampled_from(
                    [
                        b"\xff",
                        b"\xfe\xff",
                        b"\xef\xbb\xbf",
                        b"\xc3",
                        b"\xed\xa0\x80",
                        b"\x00",
                        b"\x80\x80",
                        b"\xf4\x90\x80\x80",
                        b"\xe9t\xe9",
                        "é".encode("utf-16"),
                    ]
                ),
            )
        )
        raw = raw[:i] + junk + raw[i:]
    if draw(st.booleans()):
        raw = draw(st.sampled_from(["utf-16", "utf-32", "latin-1", "utf-8"])) and BASES["small"].replace(
            "name: small", "name: sm\u00e9all"
        ).encode(draw(st.sampled_from(["utf-16", "utf-32", "latin-1", "utf-8-sig"])))
    return raw


# --- numbers as text, keys, --set values, special files (issue 13) ------------------------

SPELLINGS = [
    "0",
    "-0",
    "+12",
    "1_000",
    "1__0",
    "_1",
    "1_",
    "0x1F",
    "-0x1f",
    "0x_",
    "0b101",
    "0b_",
    "0o17",
    "0o_",
    "010",
    "-007",
    "08",
    "0_",
    "00",
    "1.5",
    "1.",
    ".5",
    "-.5",
    "1.0e-4",
    "1.5e+3",
    "1e5",
    "1.0e5",
    "1E5",
    "1.e5",
    "1.0e+999",
    ".inf",
    "-.inf",
    "+.inf",
    ".Inf",
    "-.INF",
    ".nan",
    ".NaN",
    ".NAN",
    "inf",
    "nan",
    "NaN",
    "Infinity",
    "1:30",
    "-1:30",
    "1:30:15",
    "190:20:30.15",
    "0:30",
    "1:70",
    "2001-12-14",
    "2001-1-4 1:02:03",
    "2001-12-14t21:59:43.10-05:00",
    "2001-12-14 21:59:43.10 -5",
    "2001-12-14 21:59:43",
    "20011214",
    "2001-13-45",
    "yes",
    "Yes",
    "YES",
    "no",
    "No",
    "NO",
    "on",
    "On",
    "ON",
    "off",
    "Off",
    "OFF",
    "y",
    "n",
    "Y",
    "N",
    "true",
    "True",
    "TRUE",
    "false",
    "False",
    "tRUE",
    "~",
    "null",
    "Null",
    "NULL",
    "",
    "=",
    "<<",
    "--1",
    "+-1",
    "1e",
    "0x1F.5",
    "1,5",
    "١٢",
    "１２",
    "0.0000001",
    "-0.0",
    "4" * 309,
    "9" * 400,
    "1" * 1000,
    "1" * 1001,
    "7" * 5000,
    "0x" + "f" * 1200,
    "-" + "3" * 4300,
    "1" * 4301,
]
"""Scalars as written (unquoted): every kind the YAML 1.1 and 1.2 readers disagree on, and
the edges of the limits (docs/input.md, "How values are read")."""

_DATE = re.compile(
    r"[0-9]{4}-[0-9]{2}-[0-9]{2}|[0-9]{4}-[0-9]{1,2}-[0-9]{1,2}(?:[Tt]|[ \t]+)[0-9]{1,2}:[0-9]{2}"
    r":[0-9]{2}(?:\.[0-9]*)?(?:[ \t]*(?:Z|[-+][0-9]{1,2}(?::[0-9]{2})?))?"
)


def meaning(text: str) -> tuple:
    """What docs/input.md says a plain scalar is, written independently of the loader:
    ('refused',), ('number', value) or ('other',) (text, an expression, a boolean, null)."""
    plain = text.replace("_", "")
    if (
        _DATE.fullmatch(text)
        or text.lower() in ("yes", "no", "on", "off")
        and text in (text.lower(), text.upper(), text.capitalize())
    ):
        return ("refused",)
    if re.fullmatch(r"[-+]?[1-9][0-9_]*(:[0-5]?[0-9])+(\.[0-9_]*)?", text) or re.fullmatch(
        r"[-+]?[0-9][0-9_]*(:[0-5]?[0-9])+\.[0-9_]*", text
    ):
        return ("refused",)  # base 60
    if re.fullmatch(r"[-+]?0[0-9_]+", text):
        return ("refused",)  # a leading zero
    if re.fullmatch(r"[-+]?(0|[1-9][0-9_]*)", text):
        digits = len(plain.lstrip("+-"))
        return ("refused",) if digits > 1000 else ("number", int(plain))
    if re.fullmatch(r"[-+]?0x[0-9a-fA-F_]+|[-+]?0b[01_]+", text):
        body = plain.lstrip("+-")
        if len(body) == 2 or len(body) > 4002:
            return ("refused",)
        value = int(body[2:], 16 if body[1] == "x" else 2)
        return ("refused",) if value.bit_length() > 3320 else ("number", -value if plain[0] == "-" else value)
    if re.fullmatch(r"[-+]?[0-9][0-9_]*\.[0-9_]*([eE][-+][0-9]+)?|\.[0-9][0-9_]*([eE][-+][0-9]+)?", text):
        return ("number", float(plain))
    return ("other",)


NUMBER_SLOT = "force: [{value}, -1]"  # loads[0].force[0]: any finite number is valid there
TEXT_SLOTS = {
    "name": "name: {value}",
    "description": "description: {value}",
    "id": "- {{id: {value}, x: 2, y: 0, mass: 1}}",
    "method": "solver: {{method: {value}, step: 0.001, end_time: 0.01}}",
}
NUMBERED = SMALL.replace("force: [0, -1]", NUMBER_SLOT)


@st.composite
def numbers_as_text(draw):
    """A base scenario with one scalar spelt as in SPELLINGS, in a number or a text place:
    (text, place, spelling, line)."""
    value = draw(
        st.one_of(
            st.sampled_from(SPELLINGS),
            st.builds(lambda d: "1" * d, st.integers(300, 1200)),
            st.builds(lambda a, b: f"{a}:{b:02d}", st.integers(1, 999), st.integers(0, 59)),
            st.builds(
                lambda y, m, d: f"{y:04d}-{m:02d}-{d:02d}", st.integers(0, 9999), st.integers(0, 99), st.integers(0, 99)
            ),
        )
    )
    place = draw(st.sampled_from(["number", *TEXT_SLOTS]))
    if place == "number":
        text = NUMBERED.replace("{value}", value)
        line = next(n for n, row in enumerate(text.splitlines(), 1) if "force:" in row)
    else:
        lines = SMALL.splitlines()
        row = TEXT_SLOTS[place].format(value=value)
        if place == "id":
            at = lines.index("springs:")
            lines.insert(at, "  " + row)
            line = at + 1
        else:
            key = row.split(":")[0]
            at = next((n for n, r in enumerate(lines) if r.startswith(key + ":")), None)
            if at is None:
                lines.insert(1, row)
                at = 1
            else:
                lines[at] = row
            line = at + 1
        text = "\n".join(lines) + "\n"
    return text, place, value, line


KEYS = [
    "true",
    "false",
    "yes",
    "no",
    "on",
    "1",
    "-1",
    "1.5",
    "0x1F",
    "010",
    ".inf",
    ".nan",
    "2001-12-14",
    "1:30",
    "~",
    "null",
    "''",
    '""',
    "'true'",
    '"1"',
    "[a]",
    "{a: 1}",
    "[]",
    "!!int 3",
    "!!str x",
    "!!bool true",
    "!!python/name:os.system x",
    "!foo x",
    "<<",
    "=",
    "name",
    "points",
    "x",
    '"\\0"',
    '"\\x07"',
    "'a b'",
    "é",
]


@st.composite
def keys_not_text(draw):
    """A key from KEYS written at the top level, in a point's mapping, in parameters or in a
    block mapping: (text, line of the key)."""
    key = draw(st.sampled_from(KEYS))
    value = draw(st.sampled_from(["4", "x", "[1, 2]", "{a: 1}", "~"]))
    lines = SMALL.splitlines()
    where = draw(st.sampled_from(["top", "point", "parameters", "block"]))
    if where == "top":  # before a top-level key (or at the end), where a key can go
        at = draw(st.sampled_from([n for n, row in enumerate(lines) if not row.startswith(" ")] + [len(lines)]))
        lines.insert(at, f"{key}: {value}")
    elif where == "point":
        at = lines.index("points:") + 2
        lines[at] = lines[at].replace("mass: m}", f"mass: m, {key}: {value}}}")
    elif where == "parameters":
        at = 1
        lines[at] = lines[at].replace("}", f", {key}: {value}}}")
    else:
        at = lines.index("functions:") + 1
        lines.insert(at, f"  {key}: {value}")
    return "\n".join(lines) + "\n", at + 1


SET_PATHS = [
    "loads[0].force[0]",
    "points[b].mass",
    "points[1].x",
    "name",
    "description",
    "solver.step",
    "solver",
    "parameters.k",
    "parameters.new",
    "points[c].velocity[1]",
    "springs[ab].function",
    "output",
    "functions.lin.k",
    "points[zz].x",
    "points[9].x",
    "nosuch.key",
    "points",
    "springs[0].points[1]",
]


def _bomb(width: int, depth: int) -> str:
    return (
        "["
        + ", ".join(
            [f"&a0 [{', '.join(['lol'] * width)}]"]
            + [f"&a{n} [{', '.join([f'*a{n - 1}'] * width)}]" for n in range(1, depth)]
        )
        + "]"
    )


@st.composite
def set_values(draw):
    """One to three --set items: paths of SMALL and others, values of every class (nesting,
    alias bombs, bytes that are not UTF-8 as Python passes them on, escapes, numbers as text)."""
    items = []
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.one_of(st.sampled_from(SET_PATHS), st.text(max_size=12)))
        value = draw(
            st.one_of(
                st.sampled_from(SPELLINGS),
                st.builds(lambda n, m: "[" * n + "]" * m, st.integers(150, 20_000), st.integers(0, 20_000)),
                st.builds(lambda n: "{a: " * n + "1" + "}" * n, st.integers(150, 3000)),
                st.builds(_bomb, st.integers(2, 12), st.integers(2, 12)),
                st.builds(lambda b: "t" + os.fsdecode(b), st.binary(min_size=1, max_size=4)),  # argv bytes
                st.sampled_from(
                    [
                        '"\\0"',
                        '"a\\x07"',
                        '"\\ud800"',
                        '"\\U0010FFFF"',
                        "'é'",
                        '"\\e[1m"',
                        "&a x",
                        "*a",
                        "[*a]",
                        "!!python/name:os.system x",
                        "!!binary aGk=",
                        "[1",
                        "{",
                        "- a",
                        "a: b: c",
                        "|\n  block",
                        "---\n1\n---\n2",
                        "# just a comment",
                        " ",
                        "1 # comment",
                    ]
                ),
                values().map(dump),
            )
        )
        items.append(f"{path}={value}")
    return items


@st.composite
def set_number(draw):
    """A spelling of SPELLINGS given to loads[0].force[0] by --set."""
    return draw(st.sampled_from(SPELLINGS))


# --- the tests (default run; `slow` variants below) --------------------------------------

N_MUTATED, N_TEXT, N_ALIAS, N_DEEP, N_BYTES, N_RANDOM = 700, 500, 150, 25, 300, 400
SLOW = 10


def _mutated_test(n):
    @settings(FUZZ, max_examples=n)
    @given(mutated())
    def test(case):
        name, data = case
        check_text(dump(data), "mutated")

    return test


def _text_test(n):
    @settings(FUZZ, max_examples=n)
    @given(text_mutated())
    def test(text):
        check_text(text, "text")

    return test


def _alias_test(n):
    @settings(FUZZ, max_examples=n)
    @given(alias_documents())
    def test(text):
        check_text(text, "alias")

    return test


def _deep_test(n):
    @settings(FUZZ, max_examples=n)
    @given(deep_documents())
    def test(text):
        check_text(text, "deep")

    return test


def _bytes_test(n):
    @settings(FUZZ, max_examples=n)
    @given(raw_bytes())
    def test(raw):
        import tempfile

        with tempfile.TemporaryDirectory() as folder:
            check_bytes(raw, Path(folder), "bytes")

    return test


def _random_test(n):
    @settings(FUZZ, max_examples=n)
    @given(
        st.one_of(
            st.text(max_size=200),
            st.builds(lambda d: dump(d), values()),
            st.builds(
                lambda d: dump({"name": "t", "points": d, "solver": {"step": 0.1, "end_time": 1}}),
                st.lists(
                    st.dictionaries(
                        st.sampled_from(["id", "x", "y", "mass", "fixed", "velocity"]), scalars(), max_size=6
                    ),
                    max_size=5,
                ),
            ),
        )
    )
    def test(text):
        check_text(text, "random")

    return test


def _numbers_test(n):
    @settings(FUZZ, max_examples=n)
    @given(numbers_as_text())
    def test(case):
        """Numbers as text: the property, and the value docs/input.md gives each spelling (a
        spelling it refuses is refused at its line, a number is read as that number)."""
        text, place, spelling, line = case
        result = check_text(text, "numbers")
        kind = meaning(spelling)
        if kind[0] == "refused":
            assert isinstance(result, ScenarioError), f"{spelling!r} in {place} was accepted"
            assert any(p.line == line for p in result.problems), (spelling, result.problems)
        elif kind[0] == "number" and place == "number":
            try:
                expected = float(kind[1])
            except OverflowError:
                expected = math.inf
            if math.isfinite(expected):
                assert isinstance(result, LoadedScenario), (spelling, result)
                assert result.scenario.loads[0].force[0] == expected, spelling
            else:
                assert isinstance(result, ScenarioError), spelling
                assert any(p.path == ("loads", 0, "force", 0) and p.line == line for p in result.problems), (
                    result.problems
                )

    return test


def _keys_test(n):
    @settings(FUZZ, max_examples=n)
    @given(keys_not_text())
    def test(case):
        """Keys that YAML 1.1 reads as booleans, numbers, null, lists, or tags: a key is its
        text, and a problem it makes is at its line (`true: 4` was reported at [1])."""
        text, line = case
        result = check_text(text, "keys")
        if isinstance(result, ScenarioError):  # (a key written twice is reported at its second place)
            assert any(p.line == line or p.message.startswith("duplicate key") for p in result.problems), (
                line,
                result.problems,
                text,
            )

    return test


def _set_test(n):
    @settings(FUZZ, max_examples=n)
    @given(set_values())
    def test(overrides):
        """--set values read as the file is and under its limits: the property, in process."""
        check_text(SMALL, "set", overrides)

    return test


def _set_number_test(n):
    @settings(FUZZ, max_examples=n)
    @given(set_number())
    def test(spelling):
        """A number as text given by --set means what it means in the file."""
        result = check_text(SMALL, "set", [f"loads[0].force[0]={spelling}"])
        kind = meaning(spelling)
        if kind[0] == "refused":
            assert isinstance(result, ScenarioError) and result.problems[0].path == ("--set",), (spelling, result)
        elif kind[0] == "number":
            try:
                expected = float(kind[1])
            except OverflowError:
                expected = math.inf
            if math.isfinite(expected):
                assert isinstance(result, LoadedScenario) and result.scenario.loads[0].force[0] == expected, spelling
            else:
                assert isinstance(result, ScenarioError), spelling

    return test


N_NUMBERS, N_KEYS, N_SET, N_SET_NUMBERS = 500, 250, 250, 120

test_numbers_as_text = _numbers_test(N_NUMBERS)
test_keys_not_text = _keys_test(N_KEYS)
test_set_values = _set_test(N_SET)
test_set_numbers = _set_number_test(N_SET_NUMBERS)
test_mutated_scenarios = _mutated_test(N_MUTATED)
test_mutated_text = _text_test(N_TEXT)
test_anchors_and_aliases = _alias_test(N_ALIAS)
test_deep_nesting = _deep_test(N_DEEP)
test_non_utf8_bytes = _bytes_test(N_BYTES)
test_random_documents = _random_test(N_RANDOM)


def test_alias_bomb_memory_is_bounded():
    """The largest expansion allowed, and one just beyond it: bounded memory and CPU time, in
    the file and in a --set value."""
    for width, depth in [(10, 6), (12, 6), (10, 9)]:
        rows = [f"a0: &a0 [{', '.join(['lol'] * width)}]"]
        rows += [f"a{n}: &a{n} [{', '.join([f'*a{n - 1}'] * width)}]" for n in range(1, depth)]
        for text, overrides in [("name: t\n" + "\n".join(rows) + "\n", ()), (SMALL, [f"solver={_bomb(width, depth)}"])]:
            tracemalloc.start()
            start = time.process_time()
            try:
                check_text(text, "alias", overrides)
                peak = tracemalloc.get_traced_memory()[1]
            finally:
                tracemalloc.stop()
            assert peak < 1024 * 2**20 and time.process_time() - start < 20, (width, depth, peak)


def test_bases_are_valid():
    for name, text in BASES.items():
        assert isinstance(check_text(text, "bases"), LoadedScenario), name


# --- slow variants: SLOW times the examples, only when selected ----------------------------


def _slow_selected(config) -> bool:
    return (
        "slow" in (config.getoption("-m") or "")
        and "not slow" not in (config.getoption("-m") or "")
        or bool(os.environ.get("FYDIK_FUZZ_SLOW"))
    )


SLOW_VARIANTS = [
    pytest.param(_mutated_test, N_MUTATED, id="mutated"),
    pytest.param(_text_test, N_TEXT, id="text"),
    pytest.param(_alias_test, N_ALIAS, id="alias"),
    pytest.param(_deep_test, N_DEEP, id="deep"),
    pytest.param(_bytes_test, N_BYTES, id="bytes"),
    pytest.param(_random_test, N_RANDOM, id="random"),
    pytest.param(_numbers_test, N_NUMBERS, id="numbers"),
    pytest.param(_keys_test, N_KEYS, id="keys"),
    pytest.param(_set_test, N_SET, id="set"),
    pytest.param(_set_number_test, N_SET_NUMBERS, id="set-numbers"),
]


@pytest.mark.slow
@pytest.mark.parametrize("make, n", SLOW_VARIANTS)
def test_fuzz_slow(make, n, request):
    if not _slow_selected(request.config):
        pytest.skip("slow fuzzing: select with -m slow (or FYDIK_FUZZ_SLOW=1)")
    make(n * SLOW)()
    SLOW_RAN.add(request.node.callspec.id)


SLOW_RAN: set = set()
MIN_SLOW_INPUTS = 10_000


# --- special files ---------------------------------------------------------------------------


class _HangGuard:
    """A blocked open() or read() (a FIFO without a writer) becomes a failure, not a hang."""

    def __enter__(self):
        def fail(signum, frame):
            raise TimeoutError("blocked for 60 s")

        self.previous = signal.signal(signal.SIGALRM, fail)
        signal.alarm(60)

    def __exit__(self, *exc_info):
        signal.alarm(0)
        signal.signal(signal.SIGALRM, self.previous)


SPECIAL_KINDS = ["folder", "fifo", "dev-zero", "dev-null", "huge", "limit+1", "empty", "dangling", "loop", "socket"]


def _special(kind: str, folder: Path) -> Path:
    path = folder / f"{kind}.yaml"
    if kind == "folder":
        path.mkdir()
    elif kind == "fifo":
        os.mkfifo(path)
    elif kind in ("dev-zero", "dev-null"):
        return Path(f"/dev/{kind[4:]}")
    elif kind in ("huge", "limit+1"):
        from fydik_cli.scenario.yamlsource import MAX_BYTES

        with open(path, "wb") as handle:  # sparse
            handle.truncate(200 * 2**20 if kind == "huge" else MAX_BYTES + 1)
    elif kind == "empty":
        path.write_bytes(b"")
    elif kind == "dangling":
        path.symlink_to(folder / "gone")
    elif kind == "loop":
        path.symlink_to(folder / "loop.yaml")
    elif kind == "socket":
        import socket

        path = Path(f"/tmp/fydik-fuzz-{os.getpid()}-{folder.name[-8:]}.sock")  # AF_UNIX paths are short
        server = socket.socket(socket.AF_UNIX)
        server.bind(str(path))
        _SOCKETS.append((server, path))
    return path


_SOCKETS: list = []


@pytest.mark.skipif(not hasattr(os, "mkfifo") or not Path("/dev/zero").exists(), reason="POSIX special files")
@pytest.mark.parametrize("links", [0, 1, 2])
@pytest.mark.parametrize("kind", SPECIAL_KINDS)
def test_special_files(kind, links, tmp_path):
    """Files that are no scenario, directly and behind one or two symlinks: a clean error,
    without blocking (a FIFO), without reading (/dev/zero, a 200 MB file)."""
    path = _special(kind, tmp_path)
    for n in range(links):
        link = tmp_path / f"link{n}.yaml"
        link.symlink_to(path)
        path = link
    COUNTS["special"] += 1
    started = time.process_time()
    try:
        with _HangGuard():
            with pytest.raises(ScenarioError) as info:
                load_file(path)
    finally:
        while _SOCKETS:
            server, socket_path = _SOCKETS.pop()
            server.close()
            socket_path.unlink(missing_ok=True)
    assert time.process_time() - started < 1.0
    (problem,) = info.value.problems
    assert (
        problem.path == ()
        and problem.message.startswith(f"cannot read {path}: ")
        or problem.message == "the file is empty"
    ), problem


# --- through the command line: exit code 2, no traceback ---------------------------------


def _cli_validate(path: Path, folder, overrides=()) -> subprocess.CompletedProcess:
    """`fydik validate` in a process, its CPU time and memory limited (a runaway fails the test,
    a hang meets the generous wall timeout); asserts the CPU time it used."""

    def limits():
        resource.setrlimit(resource.RLIMIT_CPU, (60, 60))
        resource.setrlimit(resource.RLIMIT_AS, (3 * 2**30, 3 * 2**30))

    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))
    args = [arg for item in overrides for arg in ("--set", os.fsencode(item))]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    done = subprocess.run(
        [sys.executable, "-m", "fydik_cli", "validate", str(path), *args],
        cwd=folder,
        env=env,
        capture_output=True,
        text=True,
        errors="replace",
        timeout=300,
        preexec_fn=limits,
    )
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime
    assert done.returncode != -signal.SIGXCPU and cpu < 30, f"{cpu:.1f} s of CPU time"
    return done


@settings(FUZZ, max_examples=8)
@given(
    st.one_of(
        mutated(), text_mutated(), alias_documents(), raw_bytes(), numbers_as_text(), keys_not_text(), set_values()
    )
)
def test_cli_validate_subprocess(case):
    import tempfile

    overrides = ()
    if isinstance(case, list):  # --set values, on the base scenario
        case, overrides = SMALL, case
    elif isinstance(case, tuple):  # mutated data (name, data), or a text with what it holds
        case = dump(case[1]) if isinstance(case[1], dict) else case[0]
    raw = case if isinstance(case, bytes) else case.encode("utf-8", "surrogatepass")
    COUNTS["cli"] += 1
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "fuzz.yaml"
        path.write_bytes(raw)
        done = _cli_validate(path, folder, overrides)
        assert "Traceback" not in done.stderr + done.stdout, done.stderr
        assert done.returncode in (0, 2), (done.returncode, done.stderr)
        if done.returncode == 2:
            assert "is not a valid scenario:" in done.stderr, done.stderr
        assert not list(Path(folder).glob("*.nc"))


def test_cli_validate_rejects_bomb_and_bytes(tmp_path):
    """Always at least one rejected input of each hard kind through the real CLI."""
    bomb = (
        "name: t\n"
        + "a0: &a0 ["
        + ", ".join(["lol"] * 10)
        + "]\n"
        + "".join(f"a{n}: &a{n} [{', '.join([f'*a{n - 1}'] * 10)}]\n" for n in range(1, 10))
    )
    os.mkfifo(tmp_path / "fifo.yaml")
    for name, raw, overrides in [
        ("bomb", bomb.encode(), ()),
        ("bytes", b"name: t\xff\n", ()),
        ("deep", ("name: t\npoints: " + "[" * 5000 + "]" * 5000 + "\n").encode(), ()),
        ("set-bomb", SMALL.encode(), [f"solver={_bomb(9, 10)}"]),
        ("set-deep", SMALL.encode(), ["solver=" + "[" * 50_000]),
        ("fifo", None, ()),
        ("date", SMALL.replace("mass: 1", "mass: 2001-12-14").encode(), ()),
    ]:
        COUNTS["cli"] += 1
        path = tmp_path / f"{name}.yaml"
        if raw is not None:
            path.write_bytes(raw)
        done = _cli_validate(path, tmp_path, overrides)
        assert done.returncode == 2 and "Traceback" not in done.stderr, (name, done.stderr)
        assert "is not a valid scenario:" in done.stderr, (name, done.stderr)


@pytest.mark.slow  # (also selected by -m slow, to report the slow run's count)
def test_zz_inputs_counted(request, record_property):
    """Report the inputs tried (last test of the module); the default run tries >= MIN_INPUTS,
    the slow variants >= MIN_SLOW_INPUTS."""
    total = sum(COUNTS.values())
    line = f"fuzz: {total} generated inputs tried ({', '.join(f'{k} {v}' for k, v in sorted(COUNTS.items()))})"
    record_property("fuzz_inputs", total)
    print(line)  # shown with -rA
    import warnings

    warnings.warn(line, UserWarning, stacklevel=1)  # shown in the warnings summary of every run
    fuzz_tests = {"mutated", "text", "alias", "deep", "bytes", "random", "numbers", "keys", "set", "special"}
    if fuzz_tests <= set(COUNTS):  # the whole module ran (not a -k selection)
        assert total >= MIN_INPUTS, line
    if len(SLOW_RAN) == len(SLOW_VARIANTS):  # every slow variant ran
        assert total >= MIN_SLOW_INPUTS, line
    assert math.isfinite(total)
