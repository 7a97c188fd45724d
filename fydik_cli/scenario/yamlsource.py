"""YAML loading that remembers where every value came from (line numbers for messages).

Safe by construction: only plain YAML types are built (no Python objects); duplicate
keys are errors; alias expansion is bounded, so a "billion laughs" file fails fast.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import yaml

from ..errors import Problem, ScenarioError

MAX_NODES = 5_000_000
MAX_DEPTH = 200
MAX_ALIAS_EXPANSION = 1_000_000
"""Values that aliases may add to those written in the file (building more takes seconds)."""


@dataclass
class Source:
    """Parsed YAML data plus the line (1-based) of each path that appears in it."""

    data: object
    lines: dict[tuple, int] = field(default_factory=dict)
    text: str = ""
    created: set = field(default_factory=set)
    """Top-level keys that only --set overrides brought in (they have no line)."""

    def line_of(self, path: tuple) -> int | None:
        """Line of the deepest prefix of `path` that the file contains."""
        path = tuple(path)
        while path:
            if path in self.lines:
                return self.lines[path]
            path = path[:-1]
        return self.lines.get(())


def parse(text: str) -> Source:
    """Parse YAML text; raise ScenarioError with the line of a syntax error."""
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.reader.ReaderError as exc:
        line = text[: exc.position].count("\n") + 1
        character = exc.character if isinstance(exc.character, str) else chr(exc.character)
        raise ScenarioError([Problem((), f"YAML error: unacceptable character #x{ord(character):04x}: "
                                         f"{exc.reason}", line)]) from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        context = exc.context if exc.context and not exc.context.startswith("while ") else None
        reason = ", ".join(filter(None, [context, exc.problem])) or "invalid YAML"
        raise ScenarioError([Problem((), f"YAML syntax error: {reason}", line)]) from None
    except yaml.YAMLError as exc:
        raise ScenarioError([Problem((), f"YAML error: {str(exc).splitlines()[0]}")]) from None
    except RecursionError:
        raise ScenarioError([Problem((), f"nested deeper than {MAX_DEPTH} levels")]) from None
    source = Source(data=None, text=text)
    if node is None:
        raise ScenarioError([Problem((), "the file is empty")])
    _check_expansion(node)
    builder = _Builder(source)
    try:
        source.data = builder.build(node, ())
    except yaml.MarkedYAMLError as exc:  # e.g. a merge key (<<) whose value is not a mapping
        mark = exc.problem_mark or exc.context_mark
        reason = exc.problem or "invalid YAML"
        raise ScenarioError([Problem((), f"YAML error: {reason}", mark.line + 1 if mark else None)]) from None
    return source


_STANDARD_TAGS = {f"tag:yaml.org,2002:{name}" for name in
                  ("str", "int", "float", "bool", "null", "map", "seq", "timestamp", "binary", "merge", "value")}


def _shown_tag(tag: str) -> str:
    return "!!" + tag.removeprefix("tag:yaml.org,2002:") if tag.startswith("tag:yaml.org,2002:") else tag


def _check_expansion(root: yaml.Node) -> None:
    """Refuse self-containing aliases and documents that expand beyond MAX_NODES values,
    before building anything: sizes are counted once per node, so this is fast."""
    sizes: dict[int, int] = {}
    on_path: set[int] = set()

    def size(node: yaml.Node, path: tuple, depth: int) -> int:
        key = id(node)
        if key in on_path:
            raise ScenarioError([Problem(path, "recursive alias (a value that contains itself)",
                                         node.start_mark.line + 1)])
        if key in sizes:
            return sizes[key]
        if depth > MAX_DEPTH:
            raise ScenarioError([Problem(path, f"nested deeper than {MAX_DEPTH} levels", node.start_mark.line + 1)])
        on_path.add(key)
        total = 1
        if isinstance(node, yaml.MappingNode):
            for key_node, value_node in node.value:
                name = key_node.value if isinstance(key_node, yaml.ScalarNode) else "?"
                total += size(key_node, path, depth + 1) + size(value_node, path + (name,), depth + 1)
        elif isinstance(node, yaml.SequenceNode):
            for i, item in enumerate(node.value):
                total += size(item, path + (i,), depth + 1)
        on_path.discard(key)
        if total > MAX_NODES:
            raise ScenarioError([Problem(path, f"the document expands to more than {MAX_NODES:,} values "
                                               "(recursive or exponential aliases?)", node.start_mark.line + 1)])
        sizes[key] = total
        return total

    total = size(root, (), 0)
    if total - len(sizes) > MAX_ALIAS_EXPANSION:
        raise ScenarioError([Problem((), f"aliases expand the document to {total:,} values, more than "
                                         f"{MAX_ALIAS_EXPANSION:,} beyond those written in the file "
                                         "(exponential aliases?)", root.start_mark.line + 1)])


class _Builder:
    def __init__(self, source: Source):
        self.source = source
        self.count = 0
        self.constructor = yaml.SafeLoader("")

    def build(self, node: yaml.Node, path: tuple, depth: int = 0):
        self.count += 1
        if self.count > MAX_NODES:
            raise ScenarioError([Problem(path, f"the document expands to more than {MAX_NODES:,} values "
                                               "(recursive or exponential aliases?)", node.start_mark.line + 1)])
        if depth > MAX_DEPTH:
            raise ScenarioError([Problem(path, f"nested deeper than {MAX_DEPTH} levels", node.start_mark.line + 1)])
        if len(self.source.lines) < MAX_NODES:
            self.source.lines.setdefault(path, node.start_mark.line + 1)
        if node.tag not in _STANDARD_TAGS:
            raise ScenarioError([Problem(path, f"unsupported YAML tag '{_shown_tag(node.tag)}'",
                                         node.start_mark.line + 1)])
        if isinstance(node, yaml.MappingNode):
            explicit = set()
            for key_node, _ in node.value:  # duplicates among the keys written here (merged ones may be overridden)
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self._scalar(key_node, path)
                if isinstance(key, (dict, list)) or key is None:
                    raise ScenarioError([Problem(path, "mapping keys must be plain names",
                                                 key_node.start_mark.line + 1)])
                if key in explicit:
                    raise ScenarioError([Problem(path + (key,), f"duplicate key '{key}'",
                                                 key_node.start_mark.line + 1)])
                explicit.add(key)
            self.constructor.flatten_mapping(node)
            result = {}
            for key_node, value_node in node.value:
                key = self._scalar(key_node, path)
                self.source.lines[path + (key,)] = key_node.start_mark.line + 1
                result[key] = self.build(value_node, path + (key,), depth + 1)
            return result
        if isinstance(node, yaml.SequenceNode):
            return [self.build(item, path + (i,), depth + 1) for i, item in enumerate(node.value)]
        return self._scalar(node, path)

    def _scalar(self, node: yaml.Node, path: tuple):
        if not isinstance(node, yaml.ScalarNode):
            return self.build(node, path)
        if node.tag not in _STANDARD_TAGS:
            raise ScenarioError([Problem(path, f"unsupported YAML tag '{_shown_tag(node.tag)}'",
                                         node.start_mark.line + 1)])
        try:
            value = self.constructor.construct_object(node, deep=True)
        except yaml.YAMLError as exc:
            reason = getattr(exc, "problem", None) or str(exc).splitlines()[0]
            raise ScenarioError([Problem(path, f"YAML error: {reason}", node.start_mark.line + 1)]) from None
        if isinstance(value, (bytes, bytearray)):
            raise ScenarioError([Problem(path, "binary values are not allowed", node.start_mark.line + 1)])
        if not isinstance(value, (str, int, float, bool, type(None))):
            value = str(value)  # dates and timestamps: keep the text
        return value
