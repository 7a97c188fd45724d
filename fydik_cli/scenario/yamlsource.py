"""YAML loading that remembers where every value came from (line numbers for messages).

Safe and bounded by construction: the text is read as a stream of parser events (libyaml's
when PyYAML has it, about ten times faster than its Python parser) and built here, without
recursion, into plain values only (no Python objects). Everything that could grow without
bound is counted as it is built: nesting depth, values, and the values that aliases add, so
a "billion laughs" fails after a bounded amount of work. The same builder reads the file and
every `--set` value (`parse_value`), under the same limits.

Scalars follow one set of rules (docs/scenario-format.md, "How values are read"): YAML 1.1
spellings whose meaning differs between readers are errors rather than silent surprises:
dates (`2001-12-14` would otherwise become 1975 as an expression), base-60 numbers (`1:30`),
integers with a leading zero (`010`: octal 8 in YAML 1.1, 10 in YAML 1.2) and the booleans
`yes/no/on/off` (text in YAML 1.2). Mapping keys are names: a key is the text written
(`true:` is the key 'true'). Text may hold only characters that YAML allows in a file, also
when written as an escape (no NUL, no lone surrogate).
"""

from __future__ import annotations

import gc
import re
from dataclasses import dataclass, field

import yaml
from yaml import events

from ..errors import Problem, ScenarioError

MAX_BYTES = 8 * 2**20
"""Size of a scenario file (and of a --set value): about 70,000 points and as many springs
written inline, loaded in ~6 s (docs/scenario-format.md, "Limits"); large scenes belong in
tables (docs/tables.md), which load 10^6 points in seconds."""
MAX_NODES = 2_000_000
"""Values in a document, those that aliases add included (memory grows with them, and with
the errors that wrong ones make)."""
MAX_DEPTH = 200
MAX_ALIAS_EXPANSION = 1_000_000
"""Values that aliases may add to those written in the file (building more takes seconds)."""
MAX_INT_DIGITS = 1000
"""Digits of an integer (a float holds at most 309; Python's int/str conversion stops at 4300)."""
MAX_PROBLEMS = 100
"""Problems reported from one document before the rest are summarised in one line."""

_EVENTS = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


@dataclass
class Source:
    """Parsed YAML data plus the line (1-based) of each path that appears in it.

    A path is only recorded where its line differs from its parent's (a flow mapping
    on one line records one entry, not one per value); `line_of` walks up to the nearest
    recorded prefix. Top-level keys are always recorded."""

    data: object
    lines: dict[tuple, int] = field(default_factory=dict)
    text: str = ""
    created: set = field(default_factory=set)
    """Top-level keys that only --set overrides brought in (they have no line)."""
    values: int = 0
    """Values built (those that aliases add included): what --set values may still add."""

    def line_of(self, path: tuple) -> int | None:
        """Line of the deepest prefix of `path` that the file contains."""
        path = tuple(path)
        while path:
            if path in self.lines:
                return self.lines[path]
            path = path[:-1]
        return self.lines.get(())


def parse(text: str) -> Source:
    """Parse YAML text; raise ScenarioError with the line of each problem."""
    _check_size(text, "the file")
    _check_characters(text, "the file")
    builder = _Builder()
    data = builder.run(text)
    if builder.documents == 0:
        raise ScenarioError([Problem((), "the file is empty")])
    return Source(data=data, lines=builder.lines, text=text, values=builder.values)


def parse_value(text: str, spent: int = 0) -> tuple[object, int]:
    """A --set value, read as a YAML document under the limits of a file, `spent` values of
    which are already built (by the file and earlier --set values): the value and the values
    spent with it. Raises ScenarioError whose problems have no line (they are about the
    command line, not the file)."""
    try:
        _check_size(text, "the value")
        _check_characters(text, "the value")
        builder = _Builder(spent=spent)
        value = builder.run(text)
    except ScenarioError as exc:
        raise ScenarioError([Problem(p.path, p.message) for p in exc.problems]) from None
    return value, builder.values


def _check_size(text: str, what: str) -> None:
    if len(text) > MAX_BYTES:
        raise ScenarioError(
            [
                Problem(
                    (),
                    f"{what} has {len(text):,} characters, more than the "
                    f"{MAX_BYTES // 2**20} MB a scenario may have: put large lists of "
                    "points and springs in tables (- {table: FILE}, docs/tables.md)",
                )
            ]
        )


# --- characters --------------------------------------------------------------------------

_NOT_ALLOWED = re.compile("[^\x09\x0a\x0d\x20-\x7e\x85\xa0-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")
"""What YAML does not allow in a document (the same set as PyYAML's reader)."""


def _check_characters(text: str, what: str) -> None:
    bad = _NOT_ALLOWED.search(text)
    if bad is None:
        return
    if what == "the file":  # decoded from UTF-8: the characters YAML refuses
        line = text.count("\n", 0, bad.start()) + 1
        raise ScenarioError(
            [
                Problem(
                    (),
                    f"YAML error: unacceptable character #x{ord(bad.group()):04x}: special characters are not allowed",
                    line,
                )
            ]
        )
    code = ord(bad.group())
    why = "" if 0xDC80 <= code <= 0xDCFF else ", which YAML text may not contain"
    raise ScenarioError([Problem((), f"{what} contains {_character(code)}{why}")])


def _character(code: int) -> str:
    if 0xDC80 <= code <= 0xDCFF:  # how Python passes on command-line bytes that are not UTF-8
        return f"the byte 0x{code - 0xDC00:02x}, which is not UTF-8"
    what = (
        "a lone surrogate, not a character"
        if 0xD800 <= code <= 0xDFFF
        else "NUL"
        if code == 0
        else "a control character"
        if code < 0xA0
        else "not a character"
    )
    return f"U+{code:04X} ({what})"


def _character_problem(text: str) -> str | None:
    """Why `text` (a value after its escapes) cannot be used, if it cannot."""
    bad = _NOT_ALLOWED.search(text)
    if bad is None:
        return None
    return f"contains {_character(ord(bad.group()))}, which YAML text may not contain, not even as an escape"


# --- scalars -------------------------------------------------------------------------------

_TAG = "tag:yaml.org,2002:"
_NULL_TEXT = {"~", "null", "Null", "NULL", ""}
_TRUE, _FALSE = {"true", "True", "TRUE"}, {"false", "False", "FALSE"}
_YAML11_BOOL = {
    "yes": True,
    "Yes": True,
    "YES": True,
    "on": True,
    "On": True,
    "ON": True,
    "no": False,
    "No": False,
    "NO": False,
    "off": False,
    "Off": False,
    "OFF": False,
}
_INT = re.compile(r"[-+]?(?:0b[0-1_]+|0[0-7_]+|0|[1-9][0-9_]*|0x[0-9a-fA-F_]+|[1-9][0-9_]*(?::[0-5]?[0-9])+)")
_FLOAT = re.compile(
    r"[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+][0-9]+)?|\.[0-9][0-9_]*(?:[eE][-+][0-9]+)?"
    r"|[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+\.[0-9_]*|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN)"
)
_TIMESTAMP = re.compile(
    r"[0-9]{4}-[0-9]{2}-[0-9]{2}|[0-9]{4}-[0-9]{1,2}-[0-9]{1,2}(?:[Tt]|[ \t]+)[0-9]{1,2}"
    r":[0-9]{2}:[0-9]{2}(?:\.[0-9]*)?(?:[ \t]*(?:Z|[-+][0-9]{1,2}(?::[0-9]{2})?))?"
)
_LEADING_ZERO = re.compile(r"[-+]?0[0-9_]+")
_SIMPLE = re.compile(r"[A-Za-z_][A-Za-z0-9_ .,/()*+-]*|[1-9][0-9]{0,15}|-?[0-9]{1,15}\.[0-9]{1,15}")
"""Plain text that needs no further look (names, short numbers): the fast path of `_plain`."""


class _Bad(Exception):
    """A scalar that cannot be read (the message says why and how to write it)."""


def _shown(text: str, limit: int = 40) -> str:
    return repr(text if len(text) <= limit else text[:limit] + "…")


def _plain(text: str):
    """A plain (unquoted, untagged) scalar: YAML 1.1 recognition, unambiguous values only."""
    if _SIMPLE.fullmatch(text):
        if text[0] in "-0123456789":
            return float(text) if "." in text else int(text)
        if text in _TRUE or text in _FALSE:
            return text in _TRUE
        if text in _YAML11_BOOL:
            raise _Bad(_yaml11_bool(text))
        return None if text in ("null", "Null", "NULL") else text
    first = text[:1]
    if text in _NULL_TEXT:
        return None
    if first in "-+0123456789.":
        if _FLOAT.fullmatch(text):
            return _float(text)
        if _INT.fullmatch(text):
            return _int(text)
        if _TIMESTAMP.fullmatch(text):
            raise _Bad(
                f"{_shown(text)} is a date (a YAML timestamp), not a number: fydik reads no dates; "
                f"quote it if it is text"
            )
        if _LEADING_ZERO.fullmatch(text):  # 08, 09: decimal in YAML 1.2, text in YAML 1.1
            raise _Bad(_leading_zero(text))
    if text in _YAML11_BOOL:
        raise _Bad(_yaml11_bool(text))
    return text


def _yaml11_bool(text: str) -> str:
    return (
        f"{_shown(text)} is {str(_YAML11_BOOL[text]).lower()} in YAML 1.1 but text in YAML 1.2: "
        f"write {str(_YAML11_BOOL[text]).lower()}, or quote it if it is text"
    )


def _leading_zero(text: str) -> str:
    digits = text.lstrip("+-").replace("_", "")
    short = 0 < len(digits) <= 20
    octal = f" (octal {int(digits, 8)} in YAML 1.1)" if short and re.fullmatch("[0-7]+", digits) else ""
    without = f" ({int(digits)})" if short else ""
    return (
        f"{_shown(text)} is an integer with a leading zero{octal}: write it without the zero{without}, "
        "or quote it if it is text"
    )


def _sexagesimal(text: str) -> str:
    value = ""
    if len(text) <= 30:  # the value YAML 1.1 gives it, where it is short enough to show
        number = 0.0 if "." in text else 0
        for part in text.lstrip("+-").replace("_", "").split(":"):
            number = number * 60 + (float(part or 0) if "." in part else int(part))
        value = f" ({-number if text.startswith('-') else number:g})"
    return f"{_shown(text)} is a base-60 number in YAML 1.1{value}: write the number itself, or quote it if it is text"


def _int(text: str) -> int:
    if ":" in text:
        raise _Bad(_sexagesimal(text))
    sign = -1 if text.startswith("-") else 1
    written = text.lstrip("+-")
    body = written.replace("_", "")
    base = 16 if body.startswith("0x") else 2 if body.startswith("0b") else 10
    if base == 10 and len(written) > 1 and written.startswith("0"):
        raise _Bad(_leading_zero(text))
    digits = body[2:] if base != 10 else body
    if not digits:
        raise _Bad(f"{_shown(text)} is not a number")
    if len(digits) > MAX_INT_DIGITS * (1 if base == 10 else 4):  # a hex digit is 1.2 decimal digits, 4 bits
        raise _Bad(f"an integer of {len(digits):,} digits is too long (at most {MAX_INT_DIGITS:,} digits)")
    value = sign * int(digits, base)
    if value.bit_length() > MAX_INT_DIGITS * 3.32:
        raise _Bad(f"{_shown(text)} is an integer too long (more than {MAX_INT_DIGITS:,} decimal digits)")
    return value


def _float(text: str) -> float:
    if ":" in text:
        raise _Bad(_sexagesimal(text))
    body = text.replace("_", "")
    lower = body.lower()
    if lower.endswith(".inf"):
        return float("-inf") if lower.startswith("-") else float("inf")
    if lower == ".nan":
        return float("nan")
    try:
        return float(body)
    except ValueError:
        raise _Bad(f"{_shown(text)} is not a number") from None


def _tagged(tag: str, text: str):
    """A scalar with an explicit standard tag (!!int 5): the same rules as written plainly."""
    name = tag.removeprefix(_TAG)
    if name == "str":
        return text
    if name == "null":
        return None
    if name == "bool":
        if text in _TRUE or text in _FALSE:
            return text in _TRUE
        raise _Bad(_yaml11_bool(text) if text in _YAML11_BOOL else f"{_shown(text)} is not true or false")
    if name == "int":
        if not _INT.fullmatch(text):
            raise _Bad(f"{_shown(text)} is not an integer")
        return _int(text)
    if name == "float":
        if _FLOAT.fullmatch(text):
            return _float(text)
        if _INT.fullmatch(text):
            return float(_int(text))
        raise _Bad(f"{_shown(text)} is not a number")
    if name == "timestamp":
        raise _Bad("dates (!!timestamp) are not values fydik reads")
    if name == "binary":
        raise _Bad("binary values are not allowed")
    raise _Bad(f"unsupported YAML tag '{_shown_tag(tag)}'")


def _shown_tag(tag: str) -> str:
    return "!!" + tag.removeprefix(_TAG) if tag.startswith(_TAG) else tag


# --- the builder -----------------------------------------------------------------------------

_MERGE = object()
"""The pending key of a mapping whose next value is a merge (<<)."""


class _Frame:
    """A mapping or sequence being built; `line` is the line `Source.line_of` gives its path
    (a mapping value's is the line of its key)."""

    __slots__ = (
        "value",
        "path",
        "line",
        "key",
        "key_line",
        "explicit",
        "merges",
        "anchor",
        "start",
        "height",
        "entries_from",
    )

    def __init__(self, value, path, line, anchor, start, entries_from):
        self.value, self.path, self.line, self.anchor, self.start = value, path, line, anchor, start
        self.key = None  # a mapping's pending key (None: the next scalar is a key)
        self.key_line = line
        self.explicit: set | None = set() if isinstance(value, dict) else None
        self.merges: list | None = None
        self.height = 0
        self.entries_from = entries_from


@dataclass
class _Anchor:
    value: object
    size: int
    height: int
    entries: list  # (path relative to the anchored value, line)
    text: str | None  # a scalar's text (for an alias used as a key)
    line: int


class _Builder:
    """Events to plain values, counting everything it builds."""

    def __init__(self, spent: int = 0):
        self.lines: dict[tuple, int] = {}
        self.values = spent
        self.aliased = 0
        self.documents = 0
        self.anchors: dict[str, _Anchor | None] = {}  # None: still being built
        self.entries: list | None = None  # (path, line) of what anchored values hold, while one is open
        self.recording = 0
        self.merge_anchors: dict[int, _Anchor] = {}  # id of an alias's copy that a merge key takes -> its anchor
        self.problems: list[Problem] = []
        self.root = None

    def run(self, text: str):
        enabled = gc.isenabled()
        gc.disable()  # plain values make no cycles; collecting while millions are built is slow
        try:
            result = self._events(text)
        except yaml.MarkedYAMLError as exc:
            mark = exc.problem_mark or exc.context_mark
            context = exc.context if exc.context and not exc.context.startswith("while ") else None
            reason = ", ".join(filter(None, [context, exc.problem])) or "invalid YAML"
            message = (
                f"nested deeper than {MAX_DEPTH} levels"
                if "maximum nesting depth" in reason
                else f"YAML syntax error: {reason}"
            )  # libyaml's own limit (1000) on flow collections
            raise ScenarioError(
                [*self.problems, Problem((), message, mark.line + 1 if mark is not None else None)]
            ) from None
        except yaml.YAMLError as exc:
            raise ScenarioError([Problem((), f"YAML error: {str(exc).splitlines()[0]}")]) from None
        finally:
            if enabled:
                gc.enable()
        if self.problems:
            raise ScenarioError(self.problems)
        return result

    # the event loop: a stack of open collections, no recursion
    def _events(self, text: str):
        stack: list[_Frame] = []
        self.root = None
        for event in yaml.parse(text, Loader=_EVENTS):
            kind = type(event)
            if kind is events.ScalarEvent:
                if not self._plain_in_mapping(event, stack):
                    self._on_scalar(event, stack)
            elif kind is events.MappingStartEvent or kind is events.SequenceStartEvent:
                self._on_start(event, kind is events.MappingStartEvent, stack)
            elif kind is events.MappingEndEvent or kind is events.SequenceEndEvent:
                self._on_end(stack)
            elif kind is events.AliasEvent:
                self._on_alias(event, stack)
            elif kind is events.DocumentStartEvent:
                self.documents += 1
                if self.documents > 1:
                    raise self._fail(
                        (),
                        "YAML syntax error: expected a single document in the stream, but found another document",
                        event.start_mark.line + 1,
                    )
        return self.root

    def _plain_in_mapping(self, event, stack: list[_Frame]) -> bool:
        """The common case, kept short: a plain key or value of a mapping (False: not that case)."""
        top = stack[-1] if stack else None
        if (
            top is None
            or top.explicit is None
            or event.anchor is not None
            or event.style
            or not event.implicit[0]
            or self.values >= MAX_NODES
        ):
            return False
        text, line = event.value, event.start_mark.line + 1
        if top.key is None:  # a key
            if text in top.explicit or text == "<<" or text in _NULL_TEXT:
                return False
            top.explicit.add(text)
            top.key, top.key_line = text, line
            if line != top.line or not top.path:
                self._record(top.path + (text,), line, None)
            return True
        if top.key is _MERGE:
            return False
        try:
            top.value[top.key] = _plain(text)
        except _Bad as exc:
            self._problem(top.path + (top.key,), str(exc), line)
            top.value[top.key] = text
        top.key = None
        self.values += 1
        return True

    def _on_scalar(self, event, stack: list[_Frame]) -> None:
        line = event.start_mark.line + 1
        top = stack[-1] if stack else None
        if top is not None and top.explicit is not None and top.key is None:
            self._key(top, self._key_text(event, top, line), line)
            if event.anchor is not None:
                self._anchor_scalar(event.anchor, event.value, event.value, line)
            return
        value = self._scalar(event, top, line)
        self._count(1, top, line)
        if top is None:
            self.lines.setdefault((), line)
        if event.anchor is not None:
            self._anchor_scalar(event.anchor, value, event.value, line)
        self._attach(stack, value, line, height=0)

    def _on_start(self, event, mapping: bool, stack: list[_Frame]) -> None:
        line = event.start_mark.line + 1
        top = stack[-1] if stack else None
        if top is not None and top.explicit is not None and top.key is None:
            raise self._fail(top.path, "mapping keys must be plain names", line)
        self._check_tag(event.tag, "map" if mapping else "seq", top, line)
        path = self._child_path(top) if top is not None else ()
        if len(stack) >= MAX_DEPTH:
            raise self._fail(path[:4], f"nested deeper than {MAX_DEPTH} levels", line)
        self._count(1, top, line)
        if event.anchor is not None:
            self._open_anchor(event.anchor, line)
            self.recording += 1
            if self.entries is None:
                self.entries = []
        entries_from = len(self.entries) if self.entries is not None else 0
        own = self._line_of_child(top, line)
        self._record(path, own, top)
        stack.append(
            _Frame({} if mapping else [], path, self.lines.get(path, own), event.anchor, self.values, entries_from)
        )

    def _on_end(self, stack: list[_Frame]) -> None:
        frame = stack.pop()
        if frame.merges:
            self._merge(frame)
        if frame.anchor is not None:
            cut = len(frame.path)
            self.anchors[frame.anchor] = _Anchor(
                frame.value,
                self.values - frame.start + 1,
                frame.height,
                [(p[cut:], n) for p, n in self.entries[frame.entries_from :]],
                None,
                frame.line,
            )
            self.recording -= 1
            if not self.recording:
                self.entries = None
        self._attach(stack, frame.value, frame.line, frame.height + 1, placed=True)

    def _on_alias(self, event, stack: list[_Frame]) -> None:
        """An alias is a copy of its anchor's value, counted against the budget before it is made."""
        line = event.start_mark.line + 1
        top = stack[-1] if stack else None
        anchor = self._alias(event.anchor, top, line)
        if top is not None and top.explicit is not None and top.key is None:
            if anchor.text is None:
                raise self._fail(top.path, "mapping keys must be plain names", line)
            self._key(top, self._checked_key(anchor.text, top, line), line)
            return
        path = self._child_path(top) if top is not None else ()
        if len(stack) + anchor.height > MAX_DEPTH:
            raise self._fail(path[:4], f"nested deeper than {MAX_DEPTH} levels", line)
        self.aliased += anchor.size
        if self.aliased > MAX_ALIAS_EXPANSION:
            raise self._fail(
                path,
                f"aliases add more than {MAX_ALIAS_EXPANSION:,} values to those "
                "written in the file (exponential aliases?)",
                line,
            )
        self._count(anchor.size, top, line)
        self._record(path, self._line_of_child(top, line), top)
        for relative, number in anchor.entries:
            if relative:
                self._record(path + relative, number, None)
        value = _copy(anchor.value)
        if (
            isinstance(value, dict)
            and top is not None
            and (top.key is _MERGE or top.explicit is None and len(stack) > 1 and stack[-2].key is _MERGE)
        ):
            self.merge_anchors[id(value)] = anchor
        self._attach(stack, value, line, anchor.height, placed=True)

    # --- helpers of the loop ---
    def _fail(self, path, message, line) -> ScenarioError:
        return ScenarioError([*self.problems, Problem(tuple(path), message, line)])

    def _problem(self, path, message, line) -> None:
        if len(self.problems) < MAX_PROBLEMS:
            self.problems.append(Problem(tuple(path), message, line))
        elif len(self.problems) == MAX_PROBLEMS:
            self.problems.append(
                Problem((), f"more problems of the same kinds (only the first {MAX_PROBLEMS} are shown)", line)
            )

    def _count(self, n: int, top, line) -> None:
        self.values += n
        if self.values > MAX_NODES:
            why = "aliases expand the document to" if self.aliased else "the document has"
            raise self._fail(
                top.path if top is not None else (),
                f"{why} more than {MAX_NODES:,} values: put large lists of points and springs in "
                "tables (- {table: FILE}, docs/tables.md)",
                line,
            )

    def _child_path(self, top: _Frame) -> tuple:
        if top.explicit is None:
            return top.path + (len(top.value),)
        return top.path + (top.key,) if top.key is not _MERGE else top.path + ("<<",)

    @staticmethod
    def _line_of_child(top: _Frame | None, line: int) -> int:
        """The line of a value starting on `line`: a mapping value's is its key's."""
        return top.key_line if top is not None and top.explicit is not None else line

    def _record(self, path: tuple, line: int, parent: _Frame | None) -> None:
        if parent is None or line != parent.line or len(path) <= 1:
            self.lines.setdefault(path, line)
            if self.recording:
                self.entries.append((path, line))

    def _attach(self, stack: list[_Frame], value, line: int, height: int, placed: bool = False) -> None:
        """Put a finished value into the collection on top of the stack (or make it the root)."""
        if not stack:
            self.root = value
            return
        top = stack[-1]
        if height > top.height:
            top.height = height
        if top.explicit is None:
            if not placed:
                self._record(top.path + (len(top.value),), line, top)
            top.value.append(value)
        elif top.key is _MERGE:
            self._merge_value(top, value, line)
            top.key = None
        else:
            top.value[top.key] = value
            top.key = None

    def _key(self, top: _Frame, key, line: int) -> None:
        if key is _MERGE:
            top.key, top.key_line = _MERGE, line
            return
        if key in top.explicit:
            self._problem(top.path + (key,), f"duplicate key {_shown(key)}", line)
        top.explicit.add(key)
        top.key = key
        top.key_line = line
        self._record(top.path + (key,), line, top)

    def _key_text(self, event, top: _Frame, line: int):
        tag, text = event.tag, event.value
        if event.implicit[0]:
            if text == "<<":
                return _MERGE
            if text in _NULL_TEXT:
                raise self._fail(top.path, "mapping keys must be plain names", line)
        elif tag not in (None, "!", _TAG + "str"):
            if tag == _TAG + "merge":
                return _MERGE
            if not tag.startswith(_TAG) or tag.removeprefix(_TAG) not in ("int", "float", "bool", "null"):
                raise self._fail(top.path, f"unsupported YAML tag '{_shown_tag(tag)}'", line)
        return self._checked_key(text, top, line) if event.style == '"' else text

    def _checked_key(self, text: str, top: _Frame, line: int) -> str:
        why = _character_problem(text)
        if why is not None:
            self._problem(top.path, f"a key {why}", line)
        return text

    def _scalar(self, event, top: _Frame | None, line: int):
        tag, text = event.tag, event.value
        try:
            if event.implicit[0]:
                return _plain(text)
            if tag in (None, "!"):
                value = text
            elif tag.startswith(_TAG):
                value = _tagged(tag, text)
            else:
                raise _Bad(f"unsupported YAML tag '{_shown_tag(tag)}'")
        except _Bad as exc:
            self._problem(self._child_path(top) if top is not None else (), str(exc), line)
            return text
        if event.style == '"' and isinstance(value, str):  # only escapes make what the text could not hold
            why = _character_problem(value)
            if why is not None:
                self._problem(self._child_path(top) if top is not None else (), f"the text {why}", line)
        return value

    def _check_tag(self, tag, kind: str, top, line) -> None:
        if tag not in (None, "!", _TAG + kind):
            path = self._child_path(top) if top is not None else ()
            raise self._fail(path, f"unsupported YAML tag '{_shown_tag(tag)}'", line)

    def _open_anchor(self, name: str, line: int) -> None:
        if name in self.anchors:
            raise self._fail((), f"YAML syntax error: found duplicate anchor {_shown(name)}", line)
        self.anchors[name] = None

    def _anchor_scalar(self, name: str, value, text: str, line: int) -> None:
        self._open_anchor(name, line)
        self.anchors[name] = _Anchor(value, 1, 0, [], text, line)

    def _alias(self, name: str, top, line: int) -> _Anchor:
        if name not in self.anchors:
            raise self._fail((), f"YAML syntax error: found undefined alias {_shown(name)}", line)
        anchor = self.anchors[name]
        if anchor is None:
            path = self._child_path(top) if top is not None else ()
            raise self._fail(path, "recursive alias (a value that contains itself)", line)
        return anchor

    # --- merge keys (<<) ---
    def _merge_value(self, top: _Frame, value, line: int) -> None:
        """Keep the mappings of a merge key's value (a mapping or a list of them) for `_merge`."""
        sources = [value] if isinstance(value, dict) else value if isinstance(value, list) else None
        if sources is None or not all(isinstance(item, dict) for item in sources):
            found = value if sources is None else next(item for item in sources if not isinstance(item, dict))
            what = "sequence" if isinstance(found, list) else "scalar"
            expected = "a mapping or list of mappings" if sources is None else "a mapping"
            raise self._fail(top.path, f"YAML error: expected {expected} for merging, but found {what}", line)
        if top.merges is None:
            top.merges = []
        for source in sources:
            top.merges.append((source, self.merge_anchors.pop(id(source), None), line))

    def _merge(self, frame: _Frame) -> None:
        """Merged keys first (the first mapping that has a key wins), then the keys written;
        a merged key keeps the line where its value is written (or that of the <<)."""
        merged: dict = {}
        for source, anchor, line in frame.merges:
            taken = {key for key in source if key not in merged and key not in frame.explicit}
            entries = anchor.entries if anchor is not None else ()
            line = anchor.line if anchor is not None else line
            for key in taken:
                merged[key] = source[key]
                self._record(frame.path + (key,), line, None)
            for relative, number in entries:
                if relative and relative[0] in taken:
                    self.lines[frame.path + relative] = number
                    if self.recording:
                        self.entries.append((frame.path + relative, number))
        merged.update(frame.value)
        frame.value.clear()
        frame.value.update(merged)


def _copy(value):
    """A deep copy of plain YAML data (an alias is a copy: later changes touch one place)."""
    if type(value) is dict:
        return {k: _copy(v) if type(v) in _CONTAINERS else v for k, v in value.items()}
    if type(value) is list:
        return [_copy(v) if type(v) in _CONTAINERS else v for v in value]
    return value


_CONTAINERS = (dict, list)
