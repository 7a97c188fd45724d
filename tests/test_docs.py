"""The documentation's links: every relative link in README.md and docs/*.md points at a file
that exists in the repository (and at a heading that exists, where it names one), and no link
or quoted path leads outside the repository (a reader of a clone has only the clone)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

FENCE = re.compile(r"^\s*(```|~~~)")
CODE_SPAN = re.compile(r"`([^`\n]+)`")
INLINE_LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\[\]]*\])*\]\(\s*<?([^)\s>]*)>?(?:\s+\"[^\"]*\")?\s*\)")
REFERENCE_USE = re.compile(r"\]\[([^\]]*)\]")
REFERENCE_DEFINITION = re.compile(r"^ {0,3}\[([^\]]+)\]:\s*<?(\S+?)>?(?:\s+\"[^\"]*\")?\s*$")
SCHEME = re.compile(r"^[a-zA-Z][a-zA-Z0-9+.-]*:")


def prose_lines(text: str) -> list[tuple[int, str]]:
    """(line number, line) of the text outside fenced code blocks."""
    lines, fenced = [], False
    for number, line in enumerate(text.splitlines(), 1):
        if FENCE.match(line):
            fenced = not fenced
            continue
        if not fenced:
            lines.append((number, line))
    return lines


def slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = re.sub(r"[`*_]|\[([^\]]*)\]\([^)]*\)", lambda m: m.group(1) or "", heading.strip().lower())
    return re.sub(r"[^\w\- ]", "", text).replace(" ", "-")


def anchors(path: Path) -> set[str]:
    """The anchors of the headings of a Markdown file (repeated headings get -1, -2, …)."""
    seen: dict[str, int] = {}
    found = set()
    for _, line in prose_lines(path.read_text(encoding="utf-8")):
        match = re.match(r"^#{1,6}\s+(.*?)\s*#*\s*$", line)
        if not match:
            continue
        base = slug(match.group(1))
        count = seen.get(base, 0)
        seen[base] = count + 1
        found.add(base if count == 0 else f"{base}-{count}")
    return found


def links(text: str) -> list[tuple[int, str]]:
    """(line, target) of the inline links and images, and of the reference definitions in use,
    outside code blocks and code spans."""
    found, definitions, used = [], {}, set()
    for number, line in prose_lines(text):
        bare = CODE_SPAN.sub("", line)
        found += [(number, target) for target in INLINE_LINK.findall(bare)]
        used.update(label.lower() for label in REFERENCE_USE.findall(bare))
        definition = REFERENCE_DEFINITION.match(bare)
        if definition:
            definitions[definition.group(1).lower()] = (number, definition.group(2))
    found += [definitions[label] for label in sorted(used) if label in definitions]
    return found


def problems(path: Path, root: Path = ROOT) -> list[str]:
    """What is wrong with the links and quoted relative paths of one Markdown file."""
    text = path.read_text(encoding="utf-8")
    where = path.relative_to(root)
    found = []
    for number, target in links(text):
        if not target or SCHEME.match(target):
            continue  # a URL (https:, mailto:) is not a file of the repository
        file_part, _, fragment = target.partition("#")
        if file_part.startswith("/"):
            found.append(f"{where}:{number}: link {target!r} is an absolute path (use a path relative to the file)")
            continue
        linked = (path.parent / file_part).resolve() if file_part else path
        if not linked.is_relative_to(root):
            found.append(f"{where}:{number}: link {target!r} leads outside the repository")
        elif not linked.exists():
            found.append(f"{where}:{number}: link {target!r}: no such file {linked.relative_to(root)}")
        elif fragment and linked.suffix == ".md" and fragment not in anchors(linked):
            found.append(f"{where}:{number}: link {target!r}: {linked.relative_to(root)} has no heading #{fragment}")
    for number, line in prose_lines(text):  # a path quoted as `../x` in the prose must stay inside too
        for quoted in CODE_SPAN.findall(line):
            if quoted.startswith("../") and not (path.parent / quoted.split()[0]).resolve().is_relative_to(root):
                found.append(f"{where}:{number}: {quoted!r} is a path outside the repository")
    return found


@pytest.mark.parametrize("path", DOCUMENTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_point_at_files_of_the_repository(path):
    assert problems(path) == []


def test_the_readme_links_the_model():
    assert "docs/model.md" in [target for _, target in links((ROOT / "README.md").read_text(encoding="utf-8"))]


def test_the_checker_finds_each_kind_of_bad_link(tmp_path):
    """The checker itself, on a small repository of two files."""
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "other.md").write_text("# Other\n\n## The angle\n\n## Energy\n## Energy\n", encoding="utf-8")
    page = tmp_path / "docs" / "page.md"
    page.write_text(
        "# Page\n"
        "[fine](other.md) [anchor](other.md#the-angle) [second](other.md#energy-1) [here](#page)\n"
        "![picture](missing.png) [gone](nowhere.md) [outside](../../elsewhere/MODEL.md)\n"
        "[absolute](/etc/passwd) [no heading](other.md#nothing) [web](https://example.org/x)\n"
        "The semantics are in `../../shared/design/MODEL.md`. [ref][r] `[not](a-link.md)`\n"
        "```\n[in code](also-missing.md)\n```\n"
        "[r]: ref-missing.md\n",
        encoding="utf-8",
    )
    found = "\n".join(problems(page, root=tmp_path))
    for bad in (
        "missing.png",
        "nowhere.md",
        "'../../elsewhere/MODEL.md' leads outside",
        "is an absolute path",
        "has no heading #nothing",
        "'../../shared/design/MODEL.md' is a path outside",
        "ref-missing.md",
    ):
        assert bad in found, bad
    for fine in ("'other.md'", "#the-angle", "#energy-1", "#page", "example.org", "a-link.md", "also-missing.md"):
        assert fine not in found, fine
    assert len(found.splitlines()) == 7
