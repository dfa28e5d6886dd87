"""The report as data: a title, then sections of blocks (headings, paragraphs, tables,
images, lists). `reports.html` and `reports.markdown` render the same document, so the
two files always say the same thing.

Table cells are plain strings or `Cell` (text with a class: pass, fail, missing,
unstable, na), so both renderers can mark verdicts (colour in HTML, words in both).
"""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Cell:
    text: str
    cls: str = ""


@dataclass(frozen=True)
class Heading:
    level: int  # 2 (a section) .. 4
    text: str
    id: str = ""


@dataclass(frozen=True)
class Para:
    text: str
    cls: str = ""  # "note", "missing", "error"


@dataclass(frozen=True)
class Table:
    header: tuple[str, ...]
    rows: tuple[tuple, ...]  # cells: str | Cell
    caption: str = ""
    cls: str = ""


@dataclass(frozen=True)
class Image:
    src: str  # relative to the report file
    alt: str
    caption: str = ""


@dataclass(frozen=True)
class Bullets:
    items: tuple[str, ...]


@dataclass
class Section:
    id: str
    title: str
    blocks: list = field(default_factory=list)

    def add(self, *blocks) -> "Section":
        self.blocks.extend(b for b in blocks if b is not None)
        return self


@dataclass
class Document:
    title: str
    intro: list = field(default_factory=list)
    sections: list[Section] = field(default_factory=list)


def verdict(passed) -> Cell:
    """pass / FAIL / '-' (no tolerance) for a metric's `passed` value."""
    if passed is True:
        return Cell("pass", "pass")
    if passed is False:
        return Cell("FAIL", "fail")
    return Cell("-", "na")


def missing(text: str = "missing") -> Cell:
    return Cell(text, "missing")


def fmt(v, digits: int = 4) -> str:
    """A number as a table cell: '' for None, 4 significant digits, ints as they are."""
    if v is None:
        return ""
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if v != v:
            return "nan"
        return f"{v:.{digits}g}"
    return str(v)
