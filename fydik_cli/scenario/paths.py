"""The path grammar of `--set` and of swept values: 'points[c].velocity[1]'.

A path is keys joined by dots, with list items addressed by index (`points[0]`) or by
the item's `id` or `name` (`points[c]`, `generators[beam1]`). The overrides
(overrides.py) and the sweep declaration (sweeps.py) read paths with this one grammar.
"""

from __future__ import annotations

import re

_TOKEN = re.compile(r"\s*(?:\.?([A-Za-z_][\w]*)|\[([^\]]+)\])")

Part = str | int | tuple[str, str]
"""A key, a list index, or ('id', name): the item whose id (or name) is `name`."""


def parse_path(path: str) -> list[Part]:
    """'points[c].velocity[1]' -> ['points', ('id', 'c'), 'velocity', 1]."""
    parts: list = []
    pos = 0
    while pos < len(path):
        match = _TOKEN.match(path, pos)
        if not match or match.end() == pos:
            raise ValueError(f"cannot read '{path}' at character {pos + 1}")
        key, index = match.groups()
        if key is not None:
            parts.append(key)
        else:
            index = index.strip()
            parts.append(int(index) if re.fullmatch(r"-?\d+", index) else ("id", index.strip("'\"")))
        pos = match.end()
    if not parts or not isinstance(parts[0], str):
        raise ValueError(f"'{path}' must start with a key name")
    return parts


def normal_path(path: str) -> str:
    """One spelling of a path: 'points[ c ].velocity [1]' -> 'points[c].velocity[1]'."""
    text = ""
    for part in parse_path(path):
        if isinstance(part, tuple):
            text += f"['{part[1]}']" if re.fullmatch(r"-?\d+", part[1]) else f"[{part[1]}]"
        elif isinstance(part, int):
            text += f"[{part}]"
        else:
            text += f".{part}" if text else part
    return text
