"""Fuzzed input (issue 7, "Input that tries everything"): property-based tests that mutate
valid scenarios and check that every input ends in either a valid `LoadedScenario` or one
`ScenarioError` whose problems each carry a message (and, for valid YAML, a place in the
document): never another exception, never a hang, bounded memory.

Inputs are counted; the total is printed at the end of the module (test_zz_inputs_counted)
and must reach MIN_INPUTS in the default run. The `slow` variants run many more examples:
they only run when selected with `-m slow` (or FYDIK_FUZZ_SLOW=1), so the default run
stays short.
"""
from __future__ import annotations

import copy
import math
import os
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

FUZZ = settings(deadline=2000, database=None, print_blob=True,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                       HealthCheck.filter_too_much, HealthCheck.large_base_example])


# --- the property ----------------------------------------------------------------------

def _is_yaml(text: str) -> bool:
    """Valid, non-empty YAML (an empty document has nothing to point at)."""
    try:
        return yaml.safe_load(text) is not None
    except Exception:  # noqa: BLE001 - anything the plain loader refuses (or runs out of stack on)
        return False


def _check_error(exc: ScenarioError, text: str | None) -> None:
    assert exc.problems, "a ScenarioError without problems"
    for problem in exc.problems:
        assert isinstance(problem.message, str) and problem.message.strip(), problem
        assert isinstance(problem.path, tuple), problem
        assert problem.line is None or (isinstance(problem.line, int) and problem.line >= 1), problem
        str(problem)  # printable
    lineless = [p for p in exc.problems if p.line is None]
    if lineless and text is not None and text.strip() and len(text) < 200_000 and _is_yaml(text):
        # valid YAML: every problem points into the document (its line)
        assert not lineless, f"no line for {lineless[0]} in:\n{text[:2000]}"


def check_text(text: str, counter: str) -> LoadedScenario | None:
    """The property, in process: a LoadedScenario or one clean ScenarioError."""
    COUNTS[counter] += 1
    try:
        loaded = load_text(text)
    except ScenarioError as exc:
        _check_error(exc, text)
        return None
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

EXTREME = [1e308, -1e308, 1.7976931348623157e308, 5e-324, -0.0, 0.0, float("nan"), float("inf"),
           float("-inf"), 10**400, -(10**400), 2**63, -(2**63) - 1, 10**19, 0, -1, 1, True, False, None,
           "", " ", "nan", ".nan", ".inf", "-.inf", "1e309", "1e308 * 10", "10**10**10", "0/0", "1/0",
           "sqrt(-1)", "log(0)", "x", "k k", "((((", "__import__('os')", "()", "[]", "{}", "~",
           "2024-01-01", "0x1F", "0o17", "1_000", "+12", "é", "\u0000", "\ud7ff", "a" * 300]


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
    return st.recursive(scalars(), lambda inner: st.one_of(
        st.lists(inner, max_size=4),
        st.dictionaries(st.one_of(st.text(max_size=8), st.sampled_from(["id", "type", "k", "x", "points"])),
                        inner, max_size=4)), max_leaves=8)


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


ID_TEXT = st.one_of(st.text(max_size=20), st.sampled_from(["a", "b", "mass", "anchor", "p10", "s0", "ab", "nope",
                                                             "", " a", "a b", "-", "[x]", "null", "1", "é"]))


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
        kind = draw(st.sampled_from(["drop", "retype", "extreme", "id", "duplicate", "reference",
                                     "cycle", "add_key", "huge_list"]))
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
            refs = [p for p in paths if len(p) >= 2 and p[-2] in ("points", "springs") and isinstance(p[-1], int)
                    and isinstance(_get(data, p), str)] + \
                   [p for p in paths if p[-1] in ("point", "function") and isinstance(_get(data, p), str)]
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
                parent[draw(st.one_of(st.text(max_size=10), st.sampled_from(["id", "type", "extra", "points"])))] = \
                    draw(values())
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
            junk = draw(st.one_of(st.text(max_size=6), st.sampled_from(
                ["&a ", "*a", "*nope", "!!python/name:os.system ", "!tag ", "<<: ", "{", "]", ": ", "- ", "\t",
                 "? ", "%YAML 1.1\n", "---\n", "...\n", "|", ">", "'", '"', "#", "\ufeff", "\x00", "\x85"])))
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
        rows = [f'a0: &a0 [{", ".join(["lol"] * width)}]']
        rows += [f"a{n}: &a{n} [{', '.join([f'*a{n - 1}'] * width)}]" for n in range(1, depth)]
        if kind == "bomb":
            return "name: t\n" + "\n".join(rows) + "\n"
        field = draw(st.sampled_from(["description", "parameters", "points", "solver"]))
        return "name: t\n" + "\n".join(rows) + f"\n{field}: *a{depth - 1}\n" + \
            "solver: {step: 0.01, end_time: 0.1}\n" * (field != "solver")
    if kind == "merge":
        extra = draw(st.sampled_from(["", "x: 1", "id: a", "mass: -1", "<<: *p", "fixed: [x, x]"]))
        return ("name: t\nbase: &p {x: 0, y: 0, mass: 1}\n" if draw(st.booleans()) else "name: t\n") + \
            "points:\n  - &first {id: a, <<: *p, fixed: [x, y]}\n" \
            f"  - {{id: b, <<: *p{', ' + extra if extra else ''}}}\n" \
            "  - *first\n" * draw(st.integers(0, 1)) + \
            "springs:\n  - {points: [a, b], function: {type: linear, k: 1}}\n" \
            "solver: {step: 0.01, end_time: 0.1}\n"
    if kind == "alias_values":
        return "name: t\nparameters: {k: &k 10, m: *k}\n" \
               "points:\n  - &pt {id: a, x: 0, y: 0, mass: *k, fixed: &fx [x, y]}\n  - *pt\n" \
               "  - {id: b, x: 1, y: 0, mass: 1, fixed: *fx}\n" \
               "springs:\n  - &s {points: [a, b], function: {type: linear, k: *k}}\n  - *s\n" \
               "solver: &sv {step: 0.01, end_time: 0.1}\noutput: *sv\n"
    if kind == "self":
        return draw(st.sampled_from(["name: t\npoints: &a [*a]\n", "name: t\nx: &a {y: *a}\n",
                                     "&a [*a, *a]\n", "name: t\np: &a\n  q: &b [*a, *b]\n"]))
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
        junk = draw(st.one_of(st.binary(min_size=1, max_size=6), st.sampled_from(
            [b"\xff", b"\xfe\xff", b"\xef\xbb\xbf", b"\xc3", b"\xed\xa0\x80", b"\x00", b"\x80\x80",
             b"\xf4\x90\x80\x80", b"\xe9t\xe9", "é".encode("utf-16")])))
        raw = raw[:i] + junk + raw[i:]
    if draw(st.booleans()):
        raw = draw(st.sampled_from(["utf-16", "utf-32", "latin-1", "utf-8"])) and \
              BASES["small"].replace("name: small", "name: sm\u00e9all").encode(
                  draw(st.sampled_from(["utf-16", "utf-32", "latin-1", "utf-8-sig"])))
    return raw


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
    @settings(FUZZ, max_examples=n, deadline=3000)  # PyYAML needs ~1 s to run out of stack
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
    @given(st.one_of(st.text(max_size=200),
                     st.builds(lambda d: dump(d), values()),
                     st.builds(lambda d: dump({"name": "t", "points": d, "solver": {"step": 0.1, "end_time": 1}}),
                               st.lists(st.dictionaries(st.sampled_from(["id", "x", "y", "mass", "fixed", "velocity"]),
                                                        scalars(), max_size=6), max_size=5))))
    def test(text):
        check_text(text, "random")
    return test


test_mutated_scenarios = _mutated_test(N_MUTATED)
test_mutated_text = _text_test(N_TEXT)
test_anchors_and_aliases = _alias_test(N_ALIAS)
test_deep_nesting = _deep_test(N_DEEP)
test_non_utf8_bytes = _bytes_test(N_BYTES)
test_random_documents = _random_test(N_RANDOM)


def test_alias_bomb_memory_is_bounded():
    """The largest expansion allowed, and one just beyond it: bounded memory and time."""
    for width, depth in [(10, 6), (12, 6), (10, 9)]:
        rows = [f'a0: &a0 [{", ".join(["lol"] * width)}]']
        rows += [f"a{n}: &a{n} [{', '.join([f'*a{n - 1}'] * width)}]" for n in range(1, depth)]
        tracemalloc.start()
        start = time.perf_counter()
        try:
            check_text("name: t\n" + "\n".join(rows) + "\n", "alias")
            peak = tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()
        assert peak < 1024 * 2**20 and time.perf_counter() - start < 20, (width, depth, peak)


def test_bases_are_valid():
    for name, text in BASES.items():
        assert isinstance(check_text(text, "bases"), LoadedScenario), name


# --- slow variants: SLOW times the examples, only when selected ----------------------------

def _slow_selected(config) -> bool:
    return "slow" in (config.getoption("-m") or "") and "not slow" not in (config.getoption("-m") or "") \
        or bool(os.environ.get("FYDIK_FUZZ_SLOW"))


@pytest.mark.slow
@pytest.mark.parametrize("make, n", [
    pytest.param(_mutated_test, N_MUTATED, id="mutated"), pytest.param(_text_test, N_TEXT, id="text"),
    pytest.param(_alias_test, N_ALIAS, id="alias"), pytest.param(_deep_test, N_DEEP, id="deep"),
    pytest.param(_bytes_test, N_BYTES, id="bytes"), pytest.param(_random_test, N_RANDOM, id="random")])
def test_fuzz_slow(make, n, request):
    if not _slow_selected(request.config):
        pytest.skip("slow fuzzing: select with -m slow (or FYDIK_FUZZ_SLOW=1)")
    make(n * SLOW)()


# --- through the command line: exit code 2, no traceback ---------------------------------

@settings(FUZZ, max_examples=6, deadline=None)
@given(st.one_of(mutated(), text_mutated(), alias_documents(), raw_bytes()))
def test_cli_validate_subprocess(case):
    import tempfile

    if isinstance(case, tuple):
        case = dump(case[1])
    raw = case if isinstance(case, bytes) else case.encode("utf-8", "surrogatepass")
    COUNTS["cli"] += 1
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "fuzz.yaml"
        path.write_bytes(raw)
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))
        start = time.perf_counter()
        done = subprocess.run([sys.executable, "-m", "fydik_cli", "validate", str(path)], cwd=folder, env=env,
                              capture_output=True, text=True, errors="replace", timeout=60)
        assert "Traceback" not in done.stderr + done.stdout, done.stderr
        assert done.returncode in (0, 2), (done.returncode, done.stderr)
        if done.returncode == 2:
            assert "is not a valid scenario:" in done.stderr, done.stderr
        assert time.perf_counter() - start < 30


def test_cli_validate_rejects_bomb_and_bytes(tmp_path):
    """Always at least one rejected input of each hard kind through the real CLI."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))
    bomb = "name: t\n" + "a0: &a0 [" + ", ".join(["lol"] * 10) + "]\n" + \
        "".join(f"a{n}: &a{n} [{', '.join([f'*a{n - 1}'] * 10)}]\n" for n in range(1, 10))
    for name, raw in [("bomb", bomb.encode()), ("bytes", b"name: t\xff\n"),
                      ("deep", ("name: t\npoints: " + "[" * 5000 + "]" * 5000 + "\n").encode())]:
        COUNTS["cli"] += 1
        path = tmp_path / f"{name}.yaml"
        path.write_bytes(raw)
        start = time.perf_counter()
        done = subprocess.run([sys.executable, "-m", "fydik_cli", "validate", str(path)], cwd=tmp_path, env=env,
                              capture_output=True, text=True, errors="replace", timeout=60)
        assert done.returncode == 2 and "Traceback" not in done.stderr, (name, done.stderr)
        assert "is not a valid scenario:" in done.stderr and time.perf_counter() - start < 10, (name, done.stderr)


def test_zz_inputs_counted(request, record_property):
    """Report the inputs tried (last test of the module); the default run tries >= MIN_INPUTS."""
    total = sum(COUNTS.values())
    line = f"fuzz: {total} generated inputs tried ({', '.join(f'{k} {v}' for k, v in sorted(COUNTS.items()))})"
    record_property("fuzz_inputs", total)
    print(line)  # shown with -rA
    import warnings

    warnings.warn(line, UserWarning, stacklevel=1)  # shown in the warnings summary of every run
    fuzz_tests = {"mutated", "text", "alias", "deep", "bytes", "random"}
    if fuzz_tests <= set(COUNTS):  # the whole module ran (not a -k selection)
        assert total >= MIN_INPUTS, line
    assert math.isfinite(total)
