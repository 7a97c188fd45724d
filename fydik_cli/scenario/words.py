"""How messages name things: a long list shortened, a misspelt name's close matches.

Shared by every check that writes a `Problem` (overrides, validation, expansion), so
that all of them phrase a list of names and a suggestion the same way."""

from __future__ import annotations

import difflib

SHOWN = 8
"""Names a message lists before it shortens the list."""


def did_you_mean(word: str, candidates) -> str:
    """' (did you mean 'P'?)' for the candidates closest to `word` (ignoring case), or ''."""
    by_lower: dict[str, list[str]] = {}
    for candidate in map(str, candidates):
        by_lower.setdefault(candidate.lower(), []).append(candidate)
    close = difflib.get_close_matches(str(word).lower(), list(by_lower), n=3, cutoff=0.6)
    names = [name for lower in close for name in by_lower[lower] if name != word][:3]
    if not names:
        return ""
    return " (did you mean " + " or ".join(f"'{name}'" for name in names) + "?)"


def listing(names, limit: int = SHOWN, count: bool = True) -> str:
    """'a, b, c' or 'a, b, c, … (12 in all)' (without the count: 'a, b, c, …')."""
    names = [str(name) for name in names]
    if len(names) <= limit:
        return ", ".join(names)
    return ", ".join(names[:limit]) + (f", … ({len(names)} in all)" if count else ", …")
