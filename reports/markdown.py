"""`Document` -> Markdown (the report's twin for a terminal or a repository browser):
the same sections, tables and images (relative links) as the HTML page."""
from __future__ import annotations

from reports.doc import Bullets, Cell, Document, Heading, Image, Para, Section, Table


def _text(c) -> str:
    text = c.text if isinstance(c, Cell) else str(c)
    if isinstance(c, Cell) and c.cls in ("fail", "missing", "unstable"):
        text = f"**{text}**"
    return text.replace("|", "\\|").replace("\n", " ")


def block(b) -> str:
    if isinstance(b, Heading):
        return "#" * b.level + " " + b.text
    if isinstance(b, Para):
        if b.cls == "note":
            return f"*{b.text}*"
        if b.cls in ("missing", "error"):
            return f"> **{b.text}**"
        return b.text
    if isinstance(b, Table):
        lines = ["| " + " | ".join(_text(h) for h in b.header) + " |",
                 "|" + "---|" * len(b.header)]
        lines += ["| " + " | ".join(_text(c) for c in row) + " |" for row in b.rows]
        if b.caption:
            lines += ["", f"*{b.caption}*"]
        return "\n".join(lines)
    if isinstance(b, Image):
        out = f"![{b.alt}]({b.src})"
        return out + (f"\n\n*{b.caption}*" if b.caption else "")
    if isinstance(b, Bullets):
        return "\n".join(f"- {i}" for i in b.items)
    raise TypeError(f"unknown block {type(b).__name__}")


def section(s: Section) -> str:
    return "\n\n".join([f'<a id="{s.id}"></a>', f"## {s.title}"] + [block(b) for b in s.blocks])


def render(doc: Document) -> str:
    parts = [f"# {doc.title}"] + [block(b) for b in doc.intro]
    parts.append("Contents: " + ", ".join(f"[{s.title}](#{s.id})" for s in doc.sections))
    parts += [section(s) for s in doc.sections]
    return "\n\n".join(parts) + "\n"
