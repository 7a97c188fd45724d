"""The package's import structure (issue 19): no module uses a private name of another, and
the modules import each other without a cycle, function-level imports included (a cycle
hidden in a function is still a cycle). Read from the source with `ast`, so nothing is
imported; the checkers are tested on small packages of their own."""

from __future__ import annotations

import ast
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "fydik_cli"


@dataclass
class Module:
    name: str
    path: Path
    is_package: bool
    imports: dict[str, int] = field(default_factory=dict)
    """Module imported -> the first line that imports it."""


def modules(package: Path) -> dict[str, Module]:
    """Every module of the package below `package`, by dotted name."""
    found = {}
    for path in sorted(package.rglob("*.py")):
        parts = list(path.relative_to(package.parent).with_suffix("").parts)
        is_package = parts[-1] == "__init__"
        if is_package:
            parts = parts[:-1]
        found[".".join(parts)] = Module(".".join(parts), path, is_package)
    return found


def _base(module: Module, node: ast.ImportFrom) -> str:
    """The module a `from ... import` names, as an absolute dotted name."""
    if not node.level:
        return node.module or ""
    package = module.name.split(".") if module.is_package else module.name.split(".")[:-1]
    base = package[: len(package) - node.level + 1]
    return ".".join(base + ([node.module] if node.module else []))


def _ancestors(name: str) -> list[str]:
    parts = name.split(".")
    return [".".join(parts[:k]) for k in range(1, len(parts))]


def import_graph(package: Path) -> dict[str, Module]:
    """The modules with what each imports of the package, at any depth of the code. `from
    a import b` imports the module a.b if there is one, else a. Importing a.b from outside
    the package a also runs a's __init__: that counts as importing a (from inside a, a is
    already being imported, so it does not)."""
    found = modules(package)
    root = package.name
    for module in found.values():
        for node in ast.walk(ast.parse(module.path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom):
                base = _base(module, node)
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in found else base for a in node.names]
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                continue
            for target in targets:
                if target.split(".")[0] != root or target not in found:
                    continue
                inside = set(_ancestors(module.name)) | ({module.name} if module.is_package else set())
                for imported in [*_ancestors(target), target]:
                    if imported not in inside and imported != module.name:
                        module.imports.setdefault(imported, node.lineno)
    return found


def cycles(graph: dict[str, Module]) -> list[tuple[list[str], list[str]]]:
    """The import cycles: each strongly connected set of two or more modules (sorted), with
    one cycle through it spelled out (a -> b -> a)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []

    def visit(start: str) -> None:  # Tarjan's algorithm, iterative
        work = [(start, iter(graph[start].imports))]
        index[start] = low[start] = len(index)
        stack.append(start)
        on_stack.add(start)
        while work:
            node, edges = work[-1]
            for target in edges:
                if target not in index:
                    index[target] = low[target] = len(index)
                    stack.append(target)
                    on_stack.add(target)
                    work.append((target, iter(graph[target].imports)))
                    break
                if target in on_stack:
                    low[node] = min(low[node], index[target])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    members = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        members.append(member)
                        if member == node:
                            break
                    if len(members) > 1:
                        found.append((_spelled(graph, set(members)), sorted(members)))

    for name in graph:
        if name not in index:
            visit(name)
    return found


def _spelled(graph: dict[str, Module], members: set[str]) -> list[str]:
    """One cycle through a strongly connected set: from its first member back to it."""
    start = min(members)
    paths = {start: [start]}
    pending = [start]
    while pending:
        node = pending.pop(0)
        for target in graph[node].imports:
            if target == start:
                return paths[node] + [start]
            if target in members and target not in paths:
                paths[target] = paths[node] + [target]
                pending.append(target)
    raise AssertionError("a strongly connected set has a cycle")


def private_uses(package: Path, allowed=()) -> list[str]:
    """Every use of another module's private name in the package below `package`: `from .x
    import _y`, and `x._y` where x is a module or a name imported from one (dunder names are
    not private); except the names in `allowed` ('fydik_cli.summary._size'), each a
    leftover that someone argued for."""
    found = modules(package)
    root = package.name
    uses = []
    for module in found.values():
        tree = ast.parse(module.path.read_text(encoding="utf-8"))
        where = module.path.relative_to(package.parent)
        imported: dict[str, str] = {}  # local name -> what it is, for the messages
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                base = _base(module, node)
                if base.split(".")[0] != root:
                    continue
                for alias in node.names:
                    if (
                        _private(alias.name)
                        and f"{base}.{alias.name}" not in found
                        and f"{base}.{alias.name}" not in allowed
                    ):
                        uses.append(f"{where}:{node.lineno}: from {base} import {alias.name}")
                    imported[alias.asname or alias.name] = f"{base}.{alias.name}"
            elif isinstance(node, ast.Import):
                for alias in node.names:
                    if alias.name.split(".")[0] == root:
                        imported[alias.asname or alias.name.split(".")[0]] = alias.asname and alias.name or root
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and _private(node.attr):
                owner = node.value
                while isinstance(owner, ast.Attribute):  # fydik_cli.scenario.loader._x
                    owner = owner.value
                if isinstance(owner, ast.Name) and owner.id in imported:
                    named = f"{_dotted(node.value, imported)}.{node.attr}"
                    if named not in allowed:
                        uses.append(f"{where}:{node.lineno}: {ast.unparse(node)} ({owner.id} is {imported[owner.id]})")
    return uses


def _dotted(node: ast.expr, imported: dict[str, str]) -> str:
    """The dotted name an attribute chain stands for: `a.b` with a = toy.x -> 'toy.x.b'."""
    if isinstance(node, ast.Name):
        return imported.get(node.id, node.id)
    return f"{_dotted(node.value, imported)}.{node.attr}"  # type: ignore[attr-defined]


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def layer_violations(graph: dict[str, Module], package: str, layers: list[list[str]]) -> list[str]:
    """The imports that go up in `package` ('fydik_cli.scenario'): a module of layer m
    importing one of a layer above m (modules of one layer may import each other; the cycle
    check keeps that one way). `layers`: lowest first, names relative to the package ('' is
    its __init__); each module of the package must be in one."""
    level = {".".join(filter(None, (package, name))): n for n, names in enumerate(layers) for name in names}
    problems = [
        f"{name}: in no layer"
        for name in graph
        if (name == package or name.startswith(package + ".")) and name not in level
    ]
    for name, module in graph.items():
        for target, line in module.imports.items():
            if name in level and target in level and level[target] > level[name]:
                problems.append(f"{name} (layer {level[name]}) imports {target} (layer {level[target]}) at line {line}")
    return problems


# --- the package ---------------------------------------------------------------------------

SCENARIO_LAYERS = [
    # base: the field types, the YAML reader, the words of messages, the solver's time grid
    ["base", "words", "yamlsource", "timeline"],
    # what a field can hold, and what does not need the models: laws, time functions, the
    # --set path grammar, parameters, pydantic errors as problems (union tags from the models)
    ["laws", "timefunctions", "paths", "parameters", "problems"],
    # the structures: generator, selection and support models
    ["structures", "selections"],
    ["sweeps", "contact"],
    ["metrics", "pressures", "models"],
    # what is done with a validated model: table files, the builders and the expansion,
    # cross-references, --set overrides (a list the file leaves at its default is the
    # models' default), `fydik expand`'s YAML
    [
        "tables",
        "stages",
        "builders",
        "builders.built",
        "builders.chains",
        "builders.frames",
        "builders.lattices",
        "builders.random_lattice",
        "expand",
        "topology",
        "overrides",
        "expanded",
    ],
    # the way in: the loader, the package, the key tables of the docs, and the old generators
    # module's names
    ["loader", "reference", "generators", ""],
]
"""The layers of fydik_cli.scenario, lowest first (names relative to the package; '' is
its __init__). A module imports from its own layer or below."""

OUTSIDE_SCOPE: set[str] = set()
"""Private names still used across modules: none (the output-size text is variables.size_text)."""


def test_no_module_uses_a_private_name_of_another():
    assert private_uses(PACKAGE, OUTSIDE_SCOPE) == []


def test_the_modules_import_each_other_without_a_cycle():
    found = cycles(import_graph(PACKAGE))
    assert found == [], "import cycles:\n" + "\n".join(
        f"{' -> '.join(cycle)} (tangled: {', '.join(members)})" for cycle, members in found
    )


def test_the_scenario_package_is_layered():
    assert layer_violations(import_graph(PACKAGE), "fydik_cli.scenario", SCENARIO_LAYERS) == []


def test_the_graph_sees_the_package():
    """The checkers read the package itself: its modules, and imports at every depth."""
    graph = import_graph(PACKAGE)
    assert {"fydik_cli.cli", "fydik_cli.engine.rhs", "fydik_cli.scenario.loader"} <= set(graph)
    assert "fydik_cli.scenario.models" in graph["fydik_cli.scenario.loader"].imports  # at the top
    assert "fydik_cli.runner" in graph["fydik_cli.cli"].imports  # inside a function
    assert "fydik_cli.scenario" in graph["fydik_cli.compile"].imports  # a package's __init__ runs


def test_every_generator_type_has_a_builder():
    from fydik_cli.scenario.builders import BUILDERS
    from fydik_cli.scenario.structures import GENERATOR_TYPES

    assert list(GENERATOR_TYPES) == list(BUILDERS) and GENERATOR_TYPES


def test_the_old_generators_module_still_offers_its_names():
    """fydik_cli.scenario.generators was split (issue 19); what it offered stays importable."""
    from fydik_cli.scenario import generators

    assert generators.__all__ and all(hasattr(generators, name) for name in generators.__all__)
    assert generators.reference_markdown().startswith("### Beam\n")


# --- the checkers ----------------------------------------------------------------------------


def _package(tmp_path: Path, files: dict[str, str]) -> Path:
    root = tmp_path / "toy"
    for name, text in {"__init__.py": "", **files}.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    return root


def test_the_cycle_checker_finds_a_cycle_hidden_in_a_function(tmp_path):
    root = _package(
        tmp_path,
        {
            "a.py": "from .b import thing\n",
            "b.py": "def thing():\n    from . import c\n    return c\n",
            "c.py": "import toy.a\n",
            "d.py": "from .a import thing\n",
            "sub/__init__.py": "from .inner import x\n",
            "sub/inner.py": "from .. import d\nx = 1\n",
            "e.py": "from .sub.inner import x\n",
        },
    )
    found = cycles(import_graph(root))
    assert found == [(["toy.a", "toy.b", "toy.c", "toy.a"], ["toy.a", "toy.b", "toy.c"])]
    assert "toy.sub" in import_graph(root)["toy.e"].imports  # importing toy.sub.inner runs toy/sub/__init__


def test_the_cycle_checker_counts_a_package_init_from_outside(tmp_path):
    root = _package(
        tmp_path,
        {
            "low/__init__.py": "from .top import run\n",
            "low/base.py": "X = 1\n",
            "low/top.py": "from ..user import use\nrun = use\n",
            "user.py": "def use():\n    from .low.base import X\n    return X\n",
        },
    )
    assert [cycle for cycle, _ in cycles(import_graph(root))] == [["toy.low", "toy.low.top", "toy.user", "toy.low"]]


def test_the_private_checker_finds_each_kind_of_use(tmp_path):
    root = _package(
        tmp_path,
        {
            "a.py": "_hidden = 1\nshown = 2\n\n\ndef _helper():\n    return _hidden\n",
            "b.py": "from .a import _hidden, shown\nfrom . import a\nimport toy.a as other\n\n\n"
            "def f():\n    from .a import _helper\n    return a._helper(), other._hidden, a.__name__, shown\n",
            "c.py": "from . import _private_module\nfrom .a import shown as _alias\n",
            "_private_module.py": "",
        },
    )
    found = "\n".join(private_uses(root))
    for use in (
        "toy/b.py:1: from toy.a import _hidden",
        "toy/b.py:7: from toy.a import _helper",
        "toy/b.py:8: a._helper (a is toy.a)",
        "toy/b.py:8: other._hidden (other is toy.a)",
    ):
        assert use in found, found
    assert "__name__" not in found and "c.py" not in found and len(private_uses(root)) == 4


def test_the_private_checker_leaves_the_allowed_names(tmp_path):
    root = _package(
        tmp_path,
        {
            "a.py": "_hidden = 1\n_other = 2\n",
            "b.py": "from .a import _hidden\nfrom . import a\nx = a._hidden, a._other\n",
        },
    )
    found = private_uses(root, {"toy.a._hidden"})
    assert found == ["toy/b.py:3: a._other (a is toy.a)"], found


def test_the_layer_checker_finds_an_import_that_goes_up(tmp_path):
    root = _package(
        tmp_path,
        {
            "low.py": "def f():\n    from .high import g\n    return g\n",
            "mid.py": "from .low import f\nfrom .peer import p\n",
            "peer.py": "p = 1\n",
            "high.py": "from .mid import f\ng = f\n",
            "stray.py": "",
        },
    )
    layers = [["low"], ["mid", "peer"], ["high", ""]]
    assert layer_violations(import_graph(root), "toy", layers) == [
        "toy.stray: in no layer",
        "toy.low (layer 0) imports toy.high (layer 2) at line 2",
    ]
