"""Invalid input, as a user meets it: one line per problem naming its place, exit code 2,
no traceback, no output file.

Each `tests/bad_scenarios/*.yaml` fixture carries, as `# expect:` comments at its top, the
exact problem lines `fydik` must print for it (line numbers count those comments too).
The lines printed must be exactly these: one per problem, nothing else.

Cases whose current message is wrong or poor are listed in XFAIL with what is wrong;
they are strict, so fixing the message turns them into failures until the entry is removed.
"""

from __future__ import annotations

import os
import re
import resource
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from fydik_cli.cli import app
from fydik_cli.expressions import ExpressionError, evaluate, names_in
from fydik_cli.scenario import parse_path

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = Path(__file__).resolve().parent / "bad_scenarios"
HEADER = "is not a valid scenario:"

XFAIL: dict[str, str] = {}
"""Fixtures whose message is known to be poor (strict xfails): none at present."""
MUST_FINISH_WITHIN = {"billion_laughs": 5.0, "expression_power_tower": 5.0}
"""CPU seconds of the whole `fydik` process, start-up included (a bound on the work, which a
busy machine does not change); these always run as subprocesses (they could hang an
in-process run). Unbounded, they would take minutes."""
SUBPROCESS_TIMEOUT = 120.0
"""Wall seconds: only a hang (or a machine far busier than any) reaches them."""
CPU_LIMIT = 60
"""CPU seconds after which the kernel stops a `fydik` child (RLIMIT_CPU): runaway work fails
the test instead of running on."""

runner = CliRunner()


def _fixture_names() -> list[str]:
    return sorted(p.stem for p in FIXTURES.glob("*.yaml"))


def _params():
    return [
        pytest.param(name, id=name, marks=[pytest.mark.xfail(strict=True, reason=XFAIL[name])] if name in XFAIL else [])
        for name in _fixture_names()
    ]


def expected_lines(path: Path) -> list[str]:
    """The `# expect:` lines at the top of a fixture (which may itself not be UTF-8)."""
    lines = []
    for line in path.read_bytes().decode("utf-8", "replace").splitlines():
        if not line.startswith("#"):
            break
        if line.startswith("# expect: "):
            lines.append(line.removeprefix("# expect: "))
    return lines


def problem_lines(stderr: str) -> list[str]:
    """The lines after the 'error: X is not a valid scenario:' header, unindented."""
    lines = stderr.splitlines()
    starts = [n for n, line in enumerate(lines) if line.startswith("error: ") and line.endswith(HEADER)]
    assert len(starts) == 1, f"expected one 'error: … {HEADER}' header in stderr:\n{stderr}"
    return [line.removeprefix("  ") for line in lines[starts[0] + 1 :]]


MEMORY_LIMIT = 3 * 2**30
"""Bytes of address space of a `fydik` child (RLIMIT_AS): unbounded memory fails the test
(a MemoryError) instead of taking the machine's."""


def _limit_cpu():
    resource.setrlimit(resource.RLIMIT_CPU, (CPU_LIMIT, CPU_LIMIT))
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))


def cpu_of_child(command: list, **kwargs) -> tuple[subprocess.CompletedProcess, float]:
    """Run `command` (CPU time and memory limited, a wall timeout as hang guard); the CPU
    seconds it used (children's rusage: what the machine's load does not change)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    try:
        done = subprocess.run(command, capture_output=True, preexec_fn=_limit_cpu, **kwargs)
    except subprocess.TimeoutExpired:
        pytest.fail(f"{' '.join(map(str, command))} did not finish within {kwargs.get('timeout')} s (a hang?)")
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode == -signal.SIGXCPU:
        pytest.fail(f"{' '.join(map(str, command))} used more than {CPU_LIMIT} s of CPU time")
    return done, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def run_cli(args: list, cwd: Path, timeout: float = SUBPROCESS_TIMEOUT) -> tuple[int, str, str, float]:
    """`fydik ARGS` in a process: exit code, stdout, stderr and the CPU seconds it used."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))
    done, cpu = cpu_of_child(
        [sys.executable, "-m", "fydik_cli", *args], cwd=cwd, env=env, text=True, errors="replace", timeout=timeout
    )
    return done.returncode, done.stdout, done.stderr, cpu


def validate_in_process(args: list[str]) -> tuple[int, str, str]:
    result = runner.invoke(app, args)
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        import traceback

        trace = "".join(traceback.format_exception(result.exception))
        return result.exit_code, result.stdout, result.stderr + "\nTraceback (in process):\n" + trace
    return result.exit_code, result.stdout, result.stderr


def assert_rejected(code: int, stdout: str, stderr: str, expected: list[str]):
    assert "Traceback" not in stderr and "Traceback" not in stdout, stderr
    assert code == 2, f"exit code {code}, stderr:\n{stderr}"
    got = problem_lines(stderr)
    missing = [line for line in expected if line not in got]
    assert not missing, "missing lines:\n  " + "\n  ".join(missing) + "\nstderr:\n" + stderr
    assert sorted(got) == sorted(expected), "one line per problem and nothing else:\n" + stderr


def assert_no_output(folder: Path):
    assert not (folder / "out.nc").exists()
    assert not (folder / "out.partial.nc").exists()
    assert not list(folder.rglob("*.nc")), list(folder.rglob("*.nc"))


# --- the fixtures ----------------------------------------------------------------------


def test_every_fixture_has_expectations():
    names = _fixture_names()
    assert len(names) >= 40
    for name in names:
        assert expected_lines(FIXTURES / f"{name}.yaml"), f"{name}.yaml has no '# expect:' line"
    assert set(XFAIL) <= set(names) and set(MUST_FINISH_WITHIN) <= set(names)


def test_every_expected_line_names_a_place_and_a_line():
    lineless = {"empty_file"}  # nothing to point at
    for name in _fixture_names():
        for line in expected_lines(FIXTURES / f"{name}.yaml"):
            if name not in lineless:
                assert re.match(r"^\S+ \(line \d+\): \S", line), f"{name}: {line}"


def test_python_tags_are_never_constructed(tmp_path, monkeypatch):
    marker = tmp_path / "pwned"
    monkeypatch.chdir(tmp_path)
    for tagged in (
        f"!!python/object/apply:os.system ['touch {marker}']",
        f"!!python/object/new:os.system ['touch {marker}']",
        "!!python/name:os.system ''",
        f"!!python/object/apply:subprocess.call [[touch, '{marker}']]",
    ):
        path = tmp_path / "tagged.yaml"
        path.write_text(
            f"name: t\ndescription: {tagged}\npoints:\n  - {{id: a, x: 0, y: 0, mass: 1}}\n"
            "solver: {step: 0.01, end_time: 0.1}\n"
        )
        code, stdout, stderr = validate_in_process(["validate", str(path)])
        assert code == 2 and "Traceback" not in stderr, stderr
        assert problem_lines(stderr)[0].startswith("description (line 2): "), stderr
    assert not marker.exists()


@pytest.mark.parametrize("name", _params())
def test_run_rejects(name, tmp_path):
    fixture = FIXTURES / f"{name}.yaml"
    code, stdout, stderr, cpu = run_cli(["run", str(fixture), "-o", str(tmp_path / "out.nc")], tmp_path)
    assert_rejected(code, stdout, stderr, expected_lines(fixture))
    assert cpu < MUST_FINISH_WITHIN.get(name, CPU_LIMIT), f"{cpu:.1f} s of CPU time"
    assert_no_output(tmp_path)


@pytest.mark.parametrize("name", _params())
def test_validate_rejects(name, tmp_path, monkeypatch):
    fixture = FIXTURES / f"{name}.yaml"
    if name in MUST_FINISH_WITHIN:
        code, stdout, stderr, cpu = run_cli(["validate", str(fixture)], tmp_path)
        assert cpu < MUST_FINISH_WITHIN[name], f"{cpu:.1f} s of CPU time"
    else:
        monkeypatch.chdir(tmp_path)
        code, stdout, stderr = validate_in_process(["validate", str(fixture)])
    assert_rejected(code, stdout, stderr, expected_lines(fixture))
    assert_no_output(tmp_path)


# --- files that cannot carry a header ---------------------------------------------------


@pytest.mark.parametrize(
    "content, expected",
    [
        pytest.param(b"", "<scenario>: the file is empty", id="zero-bytes"),
        pytest.param(b"  \n\n", "<scenario>: the file is empty", id="blank-lines"),
        pytest.param(
            b"- name: t\n- points: []\n",
            "<scenario> (line 1): the scenario must be a mapping of keys (name, points, solver, \u2026)",
            id="top-level-list",
        ),
        pytest.param(
            b"just a string\n",
            "<scenario> (line 1): the scenario must be a mapping of keys (name, points, solver, \u2026)",
            id="top-level-scalar",
        ),
        pytest.param(b"\xff\xfename: t\n", "<scenario> (line 1): the file is not UTF-8 text (byte 0)", id="utf16-bom"),
    ],
)
def test_headerless_files(content, expected, tmp_path, monkeypatch):
    path = tmp_path / "bad.yaml"
    path.write_bytes(content)
    monkeypatch.chdir(tmp_path)
    assert_rejected(*validate_in_process(["validate", str(path)]), [expected])
    assert_rejected(*run_cli(["run", str(path), "-o", str(tmp_path / "out.nc")], tmp_path)[:3], [expected])
    assert_no_output(tmp_path)


def test_missing_file_and_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, stdout, stderr = validate_in_process(["validate", str(tmp_path / "nope.yaml")])
    assert code == 2 and "Traceback" not in stderr
    assert f"<scenario>: cannot read {tmp_path / 'nope.yaml'}: No such file or directory" in problem_lines(stderr)
    code, stdout, stderr = validate_in_process(["validate", str(tmp_path)])
    assert code == 2 and "Traceback" not in stderr
    assert [line for line in problem_lines(stderr) if line.startswith(f"<scenario>: cannot read {tmp_path}")]


# --- files that are not files ------------------------------------------------------------


def special_files(folder: Path) -> dict[str, tuple[Path, str]]:
    """Paths that are no scenario file (each behind a symlink too), and the reason fydik gives."""
    (folder / "a_folder").mkdir()
    os.mkfifo(folder / "fifo.yaml")
    with open(folder / "huge.yaml", "wb") as handle:  # 200 MB, sparse: costs no disk
        handle.truncate(200 * 2**20)
    (folder / "loop1.yaml").symlink_to(folder / "loop2.yaml")
    (folder / "loop2.yaml").symlink_to(folder / "loop1.yaml")
    too_large = (
        "the file has more than 8 MB, the most a scenario file may have: put large lists of points and "
        "springs in tables (- {table: FILE}, docs/tables.md)"
    )
    cases = {
        "folder": (folder / "a_folder", "it is a folder, not a regular file"),
        "fifo": (folder / "fifo.yaml", "it is a FIFO, not a regular file"),
        "dev-zero": (Path("/dev/zero"), "it is a device, not a regular file"),
        "huge": (folder / "huge.yaml", too_large),
        "dangling": (folder / "gone.yaml", "No such file or directory"),
        "loop": (folder / "loop1.yaml", "Too many levels of symbolic links"),
    }
    for name, (target, why) in list(cases.items()):
        if name not in ("dangling", "loop"):
            link = folder / f"link_to_{name}.yaml"
            link.symlink_to(target)
            cases[f"link-to-{name}"] = (link, why)
    return cases


class hang_guard:
    """Turns a blocked call (an open() or read() that never returns) into a test failure."""

    def __init__(self, seconds: int = 60):
        self.seconds = seconds

    def __enter__(self):
        def fail(signum, frame):
            raise TimeoutError(f"blocked for {self.seconds} s")

        self.previous = signal.signal(signal.SIGALRM, fail)
        signal.alarm(self.seconds)

    def __exit__(self, *exc_info):
        signal.alarm(0)
        signal.signal(signal.SIGALRM, self.previous)


SPECIAL = [
    "folder",
    "fifo",
    "dev-zero",
    "huge",
    "dangling",
    "loop",
    "link-to-folder",
    "link-to-fifo",
    "link-to-dev-zero",
    "link-to-huge",
]


@pytest.mark.skipif(not hasattr(os, "mkfifo") or not Path("/dev/zero").exists(), reason="POSIX special files")
@pytest.mark.parametrize("kind", SPECIAL)
def test_special_files_are_refused_without_reading(kind, tmp_path, monkeypatch):
    """A FIFO blocked `fydik validate` forever and /dev/zero grew memory until a MemoryError:
    only a regular file of at most 8 MB is read, and its kind and size are looked at first."""
    path, why = special_files(tmp_path)[kind]
    monkeypatch.chdir(tmp_path)
    with hang_guard():
        assert_rejected(*validate_in_process(["validate", str(path)]), [f"<scenario>: cannot read {path}: {why}"])
    assert_no_output(tmp_path)


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="POSIX special files")
def test_special_files_through_the_command(tmp_path):
    """`fydik run` of a FIFO and of /dev/zero, as a user starts it: exit code 2 at once."""
    cases = special_files(tmp_path)
    for kind in ("link-to-fifo", "dev-zero"):
        path, why = cases[kind]
        code, stdout, stderr, cpu = run_cli(["run", str(path), "-o", str(tmp_path / "out.nc")], tmp_path)
        assert_rejected(code, stdout, stderr, [f"<scenario>: cannot read {path}: {why}"])
        assert cpu < 10, f"{kind}: {cpu:.1f} s of CPU time"
    assert_no_output(tmp_path)


def test_the_largest_file_is_read(tmp_path, monkeypatch):
    """A file of exactly the limit is read (a comment fills it), one byte more is refused."""
    from fydik_cli.scenario.yamlsource import MAX_BYTES

    body = VALID.encode()
    path = tmp_path / "full.yaml"
    path.write_bytes(body + b"#" * (MAX_BYTES - len(body) - 1) + b"\n")
    assert path.stat().st_size == MAX_BYTES
    monkeypatch.chdir(tmp_path)
    code, stdout, stderr = validate_in_process(["validate", str(path)])
    assert code == 0, stderr
    with open(path, "ab") as handle:
        handle.write(b"#")
    assert_rejected(
        *validate_in_process(["validate", str(path)]),
        [
            f"<scenario>: cannot read {path}: the file has more than 8 MB, the most a scenario file may "
            "have: put large lists of points and springs in tables (- {table: FILE}, docs/tables.md)"
        ],
    )


# --- the default output file is made from the name --------------------------------------


@pytest.mark.parametrize(
    "name, why", [("a/b", "it contains '/'"), ("' '", "it is empty"), ("x" * 250, "it is too long")]
)
def test_a_name_that_cannot_be_a_file_name(name, why, tmp_path):
    """Without -o, `run` writes '<name>.nc': a name with '/' wrote into a subfolder (or failed
    in the OS), one of 250 characters failed at the file system."""
    (tmp_path / "a").mkdir()
    path = tmp_path / "named.yaml"
    path.write_text(VALID.replace("name: t", f"name: {name}"))
    code, stdout, stderr, _ = run_cli(["run", str(path), "-q"], tmp_path)
    shown = repr(name.strip("'") if len(name) <= 40 else name[:40] + "\u2026")
    assert_rejected(
        code,
        stdout,
        stderr,
        [f"name: {shown} cannot be the name of the output file ({why}): give the file with -o FILE or output.path"],
    )
    assert_no_output(tmp_path)
    code, _, stderr, _ = run_cli(["run", str(path), "-q", "-o", str(tmp_path / "out.nc")], tmp_path)
    assert code == 0 and (tmp_path / "out.nc").exists(), stderr


def test_a_nul_in_the_name_without_output(tmp_path):
    """A NUL in the name (written "\\0"), and no -o: the default output name derives from it
    (a ValueError traceback, 'embedded null byte', before)."""
    path = tmp_path / "nul.yaml"
    path.write_text(VALID.replace("name: t", 'name: "t\\0"'))
    code, stdout, stderr, _ = run_cli(["run", str(path), "-q"], tmp_path)
    assert_rejected(
        code,
        stdout,
        stderr,
        ["name (line 1): the text contains U+0000 (NUL), which YAML text may not contain, not even as an escape"],
    )
    assert_no_output(tmp_path)


# --- --set overrides --------------------------------------------------------------------

VALID = """\
name: t
parameters: {k: 10}
points:
  - {id: a, x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {id: b, x: 1, y: 0, mass: 1}
springs:
  - {id: s, points: [a, b], function: {type: linear, k: k}}
solver: {step: 0.01, end_time: 0.1}
"""

SET_CASES = [
    (["points[zz].x=1"], ["--set: 'points[zz].x': no item of points has the id or name 'zz' (ids: a, b)"]),
    (["points[5].x=1"], ["--set: 'points[5].x': index 5 is out of range: points has 2 items (indices 0 … 1)"]),
    (
        ["points[b].velocity[2]=1"],
        ["--set: 'points[b].velocity[2]': index 2 is out of range: points[b].velocity has 2 items (indices 0 … 1)"],
    ),
    (["solver.step"], ["--set: 'solver.step' is not of the form path=value"]),
    (["solver..step=1"], ["--set: bad override 'solver..step=1': cannot read 'solver..step' at character 7"]),
    (["points[b.x=1"], ["--set: bad override 'points[b.x=1': cannot read 'points[b.x' at character 7"]),
    (["=1"], ["--set: bad override '=1': '' must start with a key name"]),
    (["[0].x=1"], ["--set: bad override '[0].x=1': '[0].x' must start with a key name"]),
    (["solver.step.x=1"], ["--set: 'solver.step.x': solver.step is a number (0.01), not a mapping: it has no key 'x'"]),
    (
        ["points[zz].x=1", "points[7].y=2"],
        [
            "--set: 'points[zz].x': no item of points has the id or name 'zz' (ids: a, b)",
            "--set: 'points[7].y': index 7 is out of range: points has 2 items (indices 0 … 1)",
        ],
    ),
    (["points[b].mass=0"], ["points[1].mass (line 5): must be > 0, got 0.0"]),
    (["points[b].masss=1"], ["points[1].masss (line 5): unknown key 'masss' (did you mean 'mass'?)"]),
    (["springs[s].points[1]=zz"], ["springs[0].points[1] (line 7): unknown point 'zz'"]),
    (
        ["solver.method=rk5"],
        [
            "solver.method (line 8): input should be 'euler', 'modified_euler', 'heun', "
            "'rk4', 'verlet', 'dopri5' or 'static', got 'rk5'"
        ],
    ),
    (["parameters.k=k"], ["parameters.k (line 2): circular definition among: k"]),
    (
        ["parameters.k=__import__('os')"],
        [
            "parameters.k (line 2): unknown function '__import__' (allowed: sqrt, "
            "sin, cos, tan, asin, acos, atan, atan2, exp, log, abs, min, max)"
        ],
    ),
    # a name the file does not declare is an error (it would change nothing), with a did-you-mean
    (
        ["parameters.K=1"],
        [
            "--set: 'parameters.K': the scenario declares no parameter 'K' (did you mean 'k'?); "
            "--set changes the parameters it declares (k) and adds none"
        ],
    ),
    (
        ["functions.soft.k=1"],
        [
            "--set: 'functions.soft.k': the scenario declares no functions; --set changes those a "
            "scenario declares and adds none"
        ],
    ),
    # list items are addressed by id or index, and the message says so
    (
        ["points.velocity[1]=0.2"],
        ["--set: 'points.velocity[1]': points is a list: address its items by id or index, e.g. points[a].velocity"],
    ),
    (
        ["points[A].x=1"],
        ["--set: 'points[A].x': no item of points has the id or name 'A' (did you mean 'a'?) (ids: a, b)"],
    ),
    (
        ["solver[0]=1"],
        ["--set: 'solver[0]': [0] addresses a list item, but solver is a mapping (keys: step, end_time)"],
    ),
    (
        ["solver[rk4].step=1"],
        ["--set: 'solver[rk4].step': [rk4] selects a list item by id, but solver is a mapping (keys: step, end_time)"],
    ),
    (
        ["points[b].velocity.x=1"],
        [
            "--set: 'points[b].velocity.x': points[b].velocity is a list (default [0.0, 0.0]), "
            "not a mapping: it has no key 'x' (address its items by index, "
            "points[b].velocity[0])"
        ],
    ),
    (
        ["points[a].fixed.x=1"],
        [
            "--set: 'points[a].fixed.x': points[a].fixed is a list of 2 items, not a "
            "mapping: it has no key 'x' (address its items by index, points[a].fixed[0])"
        ],
    ),
    # values are read as the file is, under its limits (issue 13: a traceback, a RecursionError, a hang before)
    (
        ["solver.step=" + "1" * 5000],
        [
            "--set: bad override 'solver.step=" + "1" * 68 + "\u2026' (5,012 characters): "
            "an integer of 5,000 digits is too long (at most 1,000 digits)"
        ],
    ),
    (
        ["solver.step=" + "[" * 5000],
        ["--set: bad override 'solver.step=" + "[" * 68 + "\u2026' (5,012 characters): nested deeper than 200 levels"],
    ),
    (
        ["solver.step=" + "[" * 300 + "]" * 300],
        [
            "--set: bad override 'solver.step=" + "[" * 68 + "\u2026' (612 "
            "characters): solver.step[0][0][0][0]: nested deeper than 200 levels"
        ],
    ),
    (
        ["points[b].mass=2001-12-14"],
        [
            "--set: bad override 'points[b].mass=2001-12-14': '2001-12-14' is a date (a YAML "
            "timestamp), not a number: fydik reads no dates; quote it if it is text"
        ],
    ),
    (
        ["points[b].x=1:30"],
        [
            "--set: bad override 'points[b].x=1:30': '1:30' is a base-60 number in YAML 1.1 (90): "
            "write the number itself, or quote it if it is text"
        ],
    ),
    (
        ["name=off"],
        [
            "--set: bad override 'name=off': 'off' is false in YAML 1.1 but text in YAML 1.2: write false, or "
            "quote it if it is text"
        ],
    ),
    (
        ['name="t\\0"'],
        [
            "--set: bad override 'name=\"t\\0\"': the text contains U+0000 (NUL), which YAML text may "
            "not contain, not even as an escape"
        ],
    ),
    (
        ["name=t\udcff"],
        ["--set: bad override 'name=t\\udcff': the value contains the byte 0xff, which is not UTF-8"],
    ),  # printed as Python prints what it cannot encode
    (
        ["solver={step: 1, step: 2}"],
        ["--set: bad override 'solver={step: 1, step: 2}': solver.step: duplicate key 'step'"],
    ),
    (
        [
            "solver="
            + "["
            + ", ".join(
                ["&a0 [" + ", ".join(["lol"] * 10) + "]"]
                + [f"&a{n} [" + ", ".join([f"*a{n - 1}"] * 10) + "]" for n in range(1, 9)]
            )
            + "]"
        ],
        [
            "--set: bad override 'solver=[&a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol, lol], &a1 [*a0, *a0, *\u2026' "  # noqa: E501
            "(511 characters): solver[5][7]: aliases add more than 1,000,000 values to those written in the file "
            "(exponential aliases?)"
        ],
    ),
]


def _set_params():
    def shown(overrides):
        text = " ".join(overrides)
        return text if len(text) <= 40 else f"{text[:40]}...({len(text)} characters)"

    return [pytest.param(o, e, id=shown(o)) for o, e in SET_CASES]


@pytest.fixture
def valid_file(tmp_path) -> Path:
    path = tmp_path / "valid.yaml"
    path.write_text(VALID)
    return path


def _set_args(overrides):
    return [arg for item in overrides for arg in ("--set", item)]


def test_the_override_base_is_valid(valid_file, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, stdout, stderr = validate_in_process(["validate", str(valid_file)])
    assert code == 0, stderr
    code, stdout, stderr = validate_in_process(
        [
            "validate",
            str(valid_file),
            "--set",
            "solver.step=0.005",
            "--set",
            "points[b].x=2",
            "--set",
            "points[1].velocity=[0, 1]",
        ]
    )
    assert code == 0, stderr


def test_set_element_of_a_defaulted_list(valid_file, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, stdout, stderr = validate_in_process(["validate", str(valid_file), "--set", "points[b].velocity[1]=0.2"])
    assert code == 0, stderr


@pytest.mark.parametrize("overrides, expected", _set_params())
def test_bad_set(overrides, expected, valid_file, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert_rejected(*validate_in_process(["validate", str(valid_file), *_set_args(overrides)]), expected)
    assert_no_output(tmp_path)


@pytest.mark.parametrize(
    "overrides, expected",
    [SET_CASES[0], SET_CASES[4], SET_CASES[10], SET_CASES[16]],
    ids=["unknown-id", "bad-path", "bad-value", "undeclared-parameter"],
)
def test_bad_set_run(overrides, expected, valid_file, tmp_path):
    code, stdout, stderr, _ = run_cli(
        ["run", str(valid_file), "-o", str(tmp_path / "out.nc"), *_set_args(overrides)], tmp_path
    )
    assert_rejected(code, stdout, stderr, expected)
    assert_no_output(tmp_path)


def test_set_limits_through_the_command(valid_file, tmp_path):
    """A --set alias bomb ran for more than 90 s and thousands of brackets were a
    RecursionError traceback; bytes that are not UTF-8 on a command line reach Python as lone
    surrogates. As a user runs them: exit code 2, a bounded CPU time."""
    bomb = (
        "solver=["
        + ", ".join(
            ["&a0 [" + ", ".join(["lol"] * 9) + "]"]
            + [f"&a{n} [" + ", ".join([f"*a{n - 1}"] * 9) + "]" for n in range(1, 10)]
        )
        + "]"
    )
    for item in (bomb, "solver.step=" + "[" * 100_000, os.fsencode("name=t\udcff")):
        code, stdout, stderr, cpu = run_cli(["validate", str(valid_file), "--set", item], tmp_path)
        shown = os.fsdecode(item)[:40]
        assert code == 2 and "Traceback" not in stderr, (shown, stderr)
        (line,) = problem_lines(stderr)
        assert line.startswith("--set: bad override '"), line
        assert cpu < 10, f"{shown}: {cpu:.1f} s of CPU time"


def test_set_value_that_is_bad_yaml(valid_file, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, stdout, stderr = validate_in_process(["validate", str(valid_file), "--set", "solver.step=[1"])
    assert code == 2 and "Traceback" not in stderr
    lines = problem_lines(stderr)
    assert len(lines) == 1, stderr
    assert lines[0].startswith("--set: bad override 'solver.step=[1': ") and "<unicode string>" not in lines[0]


def test_set_adds_keys_the_format_knows_and_addresses_items_by_id_name_or_index(tmp_path):
    """Keys the file leaves at their default (solver.method, damping) may be set; list items
    are found by id, by name (generators, metrics) or by index; a declared parameter changes."""
    from fydik_cli import load_text

    text = VALID + (
        "generators:\n  - {type: beam, name: b1, start: [0, 1], end: [1, 1], segments: 2, EA: 10, "
        "EI: 1, mass_per_length: 1}\n"
    )
    loaded = load_text(
        text,
        [
            "solver.method=verlet",
            "damping.c=0.5",
            "points[b].velocity[1]=0.2",
            "generators[b1].segments=4",
            "generators[0].EI=2",
            "parameters.k=20",
        ],
    )
    sc = loaded.scenario
    assert sc.solver.method == "verlet" and sc.damping.c == 0.5 and sc.points[1].velocity == [0.0, 0.2]
    assert loaded.parameters == {"k": 20.0} and sc.springs[0].function.k == 20.0
    assert len([p for p in sc.points if p.id.startswith("b1.")]) == 5
    assert {r.function.k for r in sc.rotational_springs} == {2 / 0.25}


def test_set_unknown_new_key_names_no_file_line(valid_file, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, stdout, stderr = validate_in_process(["validate", str(valid_file), "--set", "nosuch.key=1"])
    assert code == 2
    (line,) = problem_lines(stderr)
    assert "unknown key 'nosuch'" in line and "--set" in line and "(line " not in line, line


# --- a union's errors are those of the member the input was meant for ------------------------


def test_union_errors_name_the_member_meant():
    """pydantic reports every member of a union (issue 13.21: `checkpoint: {every_steps: 0}`
    gave a second, spurious 'input should be a valid boolean'). Told apart by the data, the
    members that refused the input's type outright are dropped when another got further; when
    all refused it, one problem says what the value may be. For any union, not only checkpoint's."""
    from typing import Union

    from pydantic import BaseModel, ConfigDict, Field, StrictBool, StrictInt, ValidationError

    from fydik_cli.scenario.loader import pydantic_problems

    class Inner(BaseModel):
        model_config = ConfigDict(extra="forbid", strict=True)
        n: int = Field(default=1, ge=1)

    class Outer(BaseModel):
        model_config = ConfigDict(extra="forbid", strict=True)
        value: Union[Inner, StrictBool, list[StrictInt]] = True

    def problems(data):
        try:
            Outer.model_validate(data)
        except ValidationError as exc:
            return [str(p) for p in pydantic_problems(exc, data)]
        return []

    assert problems({"value": {"n": 0}}) == ["value.n: input should be greater than or equal to 1, got 0"]
    assert problems({"value": {"n": 2, "m": 1}}) == ["value.m: unknown key 'm'"]
    assert problems({"value": [1, "x"]}) == ["value[1]: input should be a valid integer, got 'x'"]
    assert problems({"value": 5}) == ["value: must be a mapping or true/false or a list, got 5"]
    assert problems({"value": {"n": 3}}) == problems({"value": False}) == []


# --- YAML merge keys are not duplicates -------------------------------------------------


def test_merge_key_override_is_not_a_duplicate(tmp_path, monkeypatch):
    path = tmp_path / "merge.yaml"
    path.write_text(
        textwrap.dedent("""\
        name: t
        points:
          - &base {id: a, x: 0, y: 0, mass: 1}
          - {<<: *base, id: b, x: 1}
        solver: {step: 0.01, end_time: 0.1}
        """)
    )
    monkeypatch.chdir(tmp_path)
    code, stdout, stderr = validate_in_process(["validate", str(path)])
    assert code == 0, stderr


# --- fydik_cli.expressions --------------------------------------------------------------


@pytest.mark.parametrize(
    "text, parameters, value",
    [
        ("1", {}, 1.0),
        ("2 * k + 1", {"k": 3.0}, 7.0),
        ("(1 + 2) * 3", {}, 9.0),
        ("-k", {"k": 2.0}, -2.0),
        ("+k", {"k": 2.0}, 2.0),
        ("2 ** 3", {}, 8.0),
        ("2 ** -1", {}, 0.5),
        ("EA / l", {"EA": 10.0, "l": 4.0}, 2.5),
        ("1e-3", {}, 1e-3),
        ("sqrt(16)", {}, 4.0),
        ("abs(-2)", {}, 2.0),
        ("min(3, 1, 2) + max(3, 1, 2)", {}, 4.0),
        ("atan2(1, 1) * 4", {}, 3.141592653589793),
        ("2 * pi", {}, 6.283185307179586),
        ("log(e)", {}, 1.0),
        ("exp(0) + sin(0) + cos(0) + tan(0) + asin(0) + acos(1) + atan(0)", {}, 2.0),
        ("  k  ", {"k": 5.0}, 5.0),
        ("10 ** 400 / 10 ** 399", {}, None),  # either 10 or 'too large', never a traceback
    ],
)
def test_expression_values(text, parameters, value):
    if value is None:
        try:
            assert evaluate(text, parameters) == pytest.approx(10.0)
        except ExpressionError:
            pass
        return
    result = evaluate(text, parameters)
    assert type(result) is float
    assert result == pytest.approx(value, rel=1e-15)


ALLOWED = (
    "(allowed: numbers, names, + - * / **, parentheses and the functions "
    "sqrt, sin, cos, tan, asin, acos, atan, atan2, exp, log, abs, min, max)"
)


@pytest.mark.parametrize(
    "text",
    [
        "__import__('os').system('true')",
        "math.pi",
        "k.real",
        "(1).__class__",
        "().__class__.__bases__",
        "lambda: 1",
        "(lambda: 1)()",
        "[i for i in (1, 2)]",
        "{i for i in (1, 2)}",
        "{i: i for i in (1, 2)}",
        "(i for i in (1, 2))",
        "max(i for i in (1, 2))",
        "k[0]",
        "[1, 2]",
        "(1, 2)",
        "{1: 2}",
        "k > 1",
        "k == 1",
        "k and 1",
        "not k",
        "k if k else 1",
        "sqrt(x=4)",
        "max(*k)",
        "k // 2",
        "k % 2",
        "k @ k",
        "k << 1",
        "k | 1",
        "~k",
        "f'{k}'",
        "sqrt(4)(1)",
    ],
)
def test_forbidden_syntax(text):
    with pytest.raises(ExpressionError, match=r"^forbidden syntax '.*' \(allowed: ") as info:
        evaluate(text, {"k": 2.0})
    assert str(info.value).endswith(ALLOWED)


@pytest.mark.parametrize(
    "text, message",
    [
        (
            "__import__('os')",
            "unknown function '__import__' (allowed: sqrt, sin, cos, tan, asin, acos, atan, atan2, "
            "exp, log, abs, min, max)",
        ),
        ("eval('1')", "unknown function 'eval' (allowed: "),
        ("open('x')", "unknown function 'open' (allowed: "),
        ("sum((1, 2))", "unknown function 'sum' (allowed: "),
        ("'abc'", "only numbers are allowed, not 'abc'"),
        ("True", "only numbers are allowed, not True"),
        ("None", "only numbers are allowed, not None"),
        ("1j", "only numbers are allowed, not 1j"),
        ("b'x'", "only numbers are allowed, not b'x'"),
        ("1 +", "'1 +' is not a valid expression"),
        ("", "'' is not a valid expression"),
        ("k; 1", "'k; 1' is not a valid expression"),
        ("import os", "'import os' is not a valid expression"),
        ("a := 1", "'a := 1' is not a valid expression"),
        ("+".join(["1"] * 501), "expression longer than 1000 characters"),
    ],
)
def test_rejected_expressions(text, message):
    with pytest.raises(ExpressionError) as info:
        evaluate(text, {"k": 2.0})
    assert str(info.value).startswith(message)


def test_import_is_never_executed(tmp_path):
    marker = tmp_path / "pwned"
    for text in (
        f"__import__('os').system('touch {marker}')",
        f"__import__('pathlib').Path('{marker}').touch()",
        f"open('{marker}', 'w')",
    ):
        for parameters in ({}, {"os": 1.0, "pathlib": 1.0}):
            with pytest.raises(ExpressionError):
                evaluate(text, parameters)
    assert not marker.exists()


def test_unknown_names():
    with pytest.raises(ExpressionError, match=r"^unknown name 'l' \(parameters: EA, k\)$"):
        evaluate("EA / l", {"EA": 1.0, "k": 2.0})
    with pytest.raises(ExpressionError, match=r"^unknown name 'q' \(parameters: none defined\)$"):
        evaluate("q", {})
    with pytest.raises(ExpressionError, match=r"^unknown function 'foo' \(allowed: "):
        evaluate("foo(1)", {})


def test_names_in():
    assert names_in("EA / l + sqrt(pi) * e") == {"EA", "l"}
    assert names_in("2 * 3") == set()
    with pytest.raises(ExpressionError):
        names_in("1 +")


@pytest.mark.parametrize(
    "text, message",
    [
        ("1 / 0", "division by zero in '1 / 0'"),
        ("1 / (k - k)", "division by zero in '1 / (k - k)'"),
        ("0 ** -1", "division by zero in '0 ** -1'"),
        ("sqrt(-1)", "cannot evaluate 'sqrt(-1)': math domain error"),
        ("log(0)", "cannot evaluate 'log(0)': math domain error"),
        ("max()", "cannot evaluate 'max()': "),
        ("sqrt(1, 2)", "cannot evaluate 'sqrt(1, 2)': "),
        ("(-8) ** 0.5", "'(-8) ** 0.5' is not a real number"),
        ("1e308 * 10", "'1e308 * 10' evaluates to inf, not a finite number"),
        ("1e308 * 10 - 1e308 * 10", "'1e308 * 10 - 1e308 * 10' evaluates to nan, not a finite number"),
    ],
)
def test_math_errors(text, message):
    with pytest.raises(ExpressionError) as info:
        evaluate(text, {"k": 2.0})
    assert str(info.value).startswith(message)


@pytest.mark.parametrize("text", ["2 ** 100000", "2 ** -100000", "k ** 1e5", "2 ** (2 ** 14)"])
def test_huge_exponent(text):
    start = time.process_time()  # CPU time: a busy machine does not change it
    with pytest.raises(ExpressionError, match="exponent too large"):
        evaluate(text, {"k": 2.0})
    assert time.process_time() - start < 1.0


def test_float_overflow_is_an_expression_error():
    with pytest.raises(ExpressionError, match=r"^cannot evaluate '10.0 \*\* 400'"):
        evaluate("10.0 ** 400", {})


def test_float_overflow_message():
    with pytest.raises(ExpressionError, match=r"^cannot evaluate '10.0 \*\* 400': result too large$"):
        evaluate("10.0 ** 400", {})


@pytest.mark.parametrize("text", ["2 ** 9999", "-(9 ** 9999)", "abs(7 ** 9000)"])
def test_integer_overflow_is_an_expression_error(text):
    with pytest.raises(ExpressionError, match=r"result too large"):
        evaluate(text, {})


def test_power_tower_fails_fast(tmp_path):
    code = (
        "from fydik_cli.expressions import evaluate, ExpressionError\n"
        "try:\n    evaluate('((2 ** 10000) ** 10000) ** 10000', {})\n"
        "except ExpressionError as exc:\n    print(exc)\n"
    )
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    done, cpu = cpu_of_child([sys.executable, "-c", code], env=env, text=True, timeout=SUBPROCESS_TIMEOUT)
    assert done.returncode == 0 and "result too large" in done.stdout, done.stderr
    assert cpu < 3.0, f"{cpu:.1f} s of CPU time, interpreter start-up included"


def test_deep_nesting_is_an_expression_error():
    with pytest.raises(ExpressionError, match="nested too deeply"):
        evaluate("-" * 999 + "1", {})


def test_parentheses_nesting_is_an_expression_error():
    with pytest.raises(ExpressionError):
        evaluate("(" * 300 + "1" + ")" * 300, {})


# --- fydik_cli.scenario.parse_path ------------------------------------------------------


@pytest.mark.parametrize(
    "text, parts",
    [
        ("solver.step", ["solver", "step"]),
        ("parameters.EI", ["parameters", "EI"]),
        ("points[0].x", ["points", 0, "x"]),
        ("points[-1].x", ["points", -1, "x"]),
        ("points[c].velocity[1]", ["points", ("id", "c"), "velocity", 1]),
        ("springs[s1-s2].points[0]", ["springs", ("id", "s1-s2"), "points", 0]),
        ("points['a b'].x", ["points", ("id", "a b"), "x"]),
        ('points["c"]', ["points", ("id", "c")]),
        ("points[ 3 ]", ["points", 3]),
        ("points[3.5]", ["points", ("id", "3.5")]),
        ("output", ["output"]),
    ],
)
def test_parse_path(text, parts):
    assert parse_path(text) == parts


@pytest.mark.parametrize(
    "text, message",
    [
        ("", "'' must start with a key name"),
        ("[0].x", "'[0].x' must start with a key name"),
        ("solver..step", "cannot read 'solver..step' at character 7"),
        ("solver.", "cannot read 'solver.' at character 7"),
        ("points[", "cannot read 'points[' at character 7"),
        ("points[]", "cannot read 'points[]' at character 7"),
        ("points[b.x", "cannot read 'points[b.x' at character 7"),
        ("1abc", "cannot read '1abc' at character 1"),
        ("sol-ver", "cannot read 'sol-ver' at character 4"),
        ("x]", "cannot read 'x]' at character 2"),
    ],
)
def test_parse_path_errors(text, message):
    with pytest.raises(ValueError) as info:
        parse_path(text)
    assert str(info.value) == message


# --- values beyond what the floats and the engine's integers hold (issue 13) ------------

LIMITS_BASE = """\
name: lim
points:
  - {id: wall, x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {id: mass, x: 1, y: 0, mass: 1, velocity: [0.1, 0]}
springs:
  - {points: [wall, mass], function: {type: linear, k: 100}}
solver: {method: rk4, step: 0.01, end_time: 1}
"""


def limits_rejected(folder: Path, text: str, expected: list[str], overrides=(), files=None):
    """`fydik validate` and `fydik run` (real processes) both refuse with exactly `expected`."""
    (folder / "s.yaml").write_text(text)
    for name, content in (files or {}).items():
        (folder / name).write_bytes(content) if isinstance(content, bytes) else (folder / name).write_text(content)
    sets = [arg for item in overrides for arg in ("--set", item)]
    for command in (["validate", "s.yaml", *sets], ["run", "s.yaml", "-o", "out.nc", *sets]):
        code, stdout, stderr, _ = run_cli(command, folder)
        assert_rejected(code, stdout, stderr, expected)
        assert_no_output(folder)


@pytest.mark.parametrize("value", ["1e-320", "5e-324", "2.2e-308"])
def test_a_subnormal_mass_is_refused(value, tmp_path):
    limits_rejected(
        tmp_path,
        LIMITS_BASE.replace("mass: 1, velocity", f"mass: {value}, velocity"),
        [
            f"points[1].mass (line 4): must be at least 2.2e-308 kg, the least normal float (below it "
            f"1/mass overflows: choose units in which the masses are ordinary numbers), got {float(value)!r}"
        ],
    )


def test_a_subnormal_mass_in_a_table_or_from_a_generator_is_refused(tmp_path):
    limits_rejected(
        tmp_path,
        LIMITS_BASE.replace("  - {id: mass, x: 1, y: 0, mass: 1, velocity: [0.1, 0]}", "  - {table: p.csv}"),
        [
            "points[1] (line 4): p.csv row 2 (line 3), column mass: must be at least 2.2e-308 kg, the least "
            "normal float (below it 1/mass overflows: choose units in which the masses are ordinary "
            "numbers), got 9.99989e-321"
        ],  # 1e-320 as a (subnormal) float
        files={"p.csv": "id,x,y,mass\nmass,1,0,1\nlight,2,0,1e-320\n"},
    )
    beam = (
        "name: b\ngenerators:\n  - {type: beam, name: b, start: [0, 0], end: [1, 0], segments: 4, EA: 1, "
        "EI: 1, mass_per_length: 1e-310, supports: {start: clamped}}\nsolver: {step: 0.01, end_time: 1}\n"
    )
    limits_rejected(
        tmp_path,
        beam,
        [
            "generators[0] (line 3): the mass of point 'b.0' must be at least 2.2e-308 kg, "
            "the least normal float (below it 1/mass overflows: choose units in which the "
            "masses are ordinary numbers), got 1.2500000000003e-311"
        ],
    )


def test_masses_whose_ratio_is_beyond_the_floats_are_refused(tmp_path):
    limits_rejected(
        tmp_path,
        LIMITS_BASE.replace("mass: 1, fixed", "mass: 1e10, fixed").replace(
            "mass: 1, velocity", "mass: 1e-300, velocity"
        ),
        [
            "points[1].mass (line 4): point 'mass' has mass 1e-300 kg and point 'wall' (points[0]) 1e+10 kg: "
            "their ratio is beyond the floats (> 1.8e308); choose units in which the masses are ordinary "
            "numbers"
        ],
    )


def test_extreme_but_normal_masses_and_stiffnesses_validate(tmp_path):
    """1e-300 kg on 1e300 N/m: omega = 1e300 rad/s, stable step ~2.8e-300 s, told as such."""
    (tmp_path / "s.yaml").write_text(
        LIMITS_BASE.replace("mass: 1, velocity", "mass: 1e-300, velocity")
        .replace("mass: 1, fixed", "mass: 1e-300, fixed")
        .replace("k: 100", "k: 1e300")
    )
    code, stdout, stderr, _ = run_cli(["validate", "s.yaml"], tmp_path)
    assert code == 0 and "Traceback" not in stderr and "warning" not in stderr.lower(), stderr
    found = re.search(r"stable step h <= (\S+) s for rk4 \(highest frequency <= (\S+) rad/s", stdout)
    assert found, stdout
    step, omega = map(float, found.groups())
    assert 2.81e-300 < step <= 2 * 2**0.5 / 1e300 and 1e300 <= omega <= 1.001e300  # printed toward safety


TOO_MANY_STEPS = (
    "solver.step (line 7): end_time / step = {ratio} steps, more than 2^53 = 9e+15: beyond it the "
    "steps' times cannot be told apart in float64 (and no run could take them: 10^15 steps take years); "
    "raise solver.step or lower solver.end_time"
)


@pytest.mark.parametrize(
    "solver, ratio",
    [
        ("{method: rk4, step: 0.01, end_time: 1.0e+300}", "1e+302"),
        ("{method: rk4, step: 1.0e-300, end_time: 1}", "1e+300"),
        ("{method: dopri5, step: 1.0e-300, end_time: 1}", "1e+300"),
        ("{method: verlet, step: 5.0e-324, end_time: 1.0e+300}", "inf"),
        ("{method: rk4, step: 1, end_time: 36028797018963968}", "3.6e+16"),  # 2^55
    ],
)
def test_more_steps_than_the_engine_counts_are_refused(solver, ratio, tmp_path):
    """Was valid for `validate` and a numba TypingError at run time."""
    limits_rejected(
        tmp_path,
        LIMITS_BASE.replace("{method: rk4, step: 0.01, end_time: 1}", solver),
        [TOO_MANY_STEPS.format(ratio=ratio)],
    )


@pytest.mark.parametrize("output", ["{every: 100000000000000000000000000}", "{dt: 1.0e+300}", "{dt: 1.0e+308}"])
def test_a_frame_interval_beyond_the_run_writes_the_first_and_last_frames(output, tmp_path):
    """output.every = 10^26 was a numba TypingError, dt = 1e308 an OverflowError."""
    import xarray as xr

    (tmp_path / "s.yaml").write_text(LIMITS_BASE + f"output: {output}\n")
    code, stdout, stderr, _ = run_cli(["run", "s.yaml", "-o", "out.nc", "-q"], tmp_path)
    assert code == 0 and "Traceback" not in stderr, stderr
    with xr.open_dataset(tmp_path / "out.nc", decode_times=False) as ds:
        assert ds["time"].values.tolist() == [0.0, 1.0]


def test_a_run_of_years_is_warned_about_by_validate_and_before_run(tmp_path):
    """10^14 steps are representable (so not an error) but absurd: the predicted time is
    told by `validate`, and by `run` before it starts (the run is then stopped here)."""
    (tmp_path / "s.yaml").write_text(LIMITS_BASE.replace("step: 0.01", "step: 1.0e-14"))
    code, stdout, stderr, _ = run_cli(["validate", "s.yaml"], tmp_path)
    assert code == 0, stderr
    warning = [line for line in stderr.splitlines() if line.startswith("warning: ")]
    assert len(warning) == 1 and warning[0].startswith(
        "warning: end_time / step = 1e+14 steps (4e+14 force evaluations of about "
    ), stderr
    assert re.search(
        r"the run would take about [\d.]+ years on one thread; check solver.step \(1e-14 s\) and "
        r"solver.end_time \(1 s\)$",
        warning[0],
    ), warning[0]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))
    process = subprocess.Popen(
        [sys.executable, "-m", "fydik_cli", "run", "s.yaml", "-o", "out.nc", "-q", "--checkpoint-every", "off"],
        cwd=tmp_path,
        env=env,
        stderr=subprocess.PIPE,
        text=True,
    )
    import threading

    deadline = threading.Timer(SUBPROCESS_TIMEOUT, process.kill)  # a real hang only
    deadline.start()
    try:
        first = process.stderr.readline()  # blocks until the warning (or the process ends)
    finally:
        deadline.cancel()
        process.kill()
        process.wait()
    assert first.startswith("warning: end_time / step = 1e+14 steps") and "years on one thread" in first, first
    code, stdout, stderr, _ = run_cli(["validate", "s.yaml", "--set", "solver.step=1e-6"], tmp_path)
    assert code == 0 and "warning" not in stderr, stderr  # 10^6 steps: seconds


def test_a_sweep_case_with_too_many_steps_is_refused_at_plan_time(tmp_path):
    (tmp_path / "s.yaml").write_text(LIMITS_BASE + "sweep:\n  grid:\n    solver.end_time: [1, 1.0e+300]\n")
    code, stdout, stderr, _ = run_cli(["sweep", "s.yaml", "--plan"], tmp_path)
    assert code == 2 and "Traceback" not in stderr, stderr
    assert "1 of 2 cases are invalid scenarios" in stderr
    assert f"    {TOO_MANY_STEPS.format(ratio='1e+302')}" in stderr.splitlines(), stderr
