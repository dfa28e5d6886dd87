"""`Document` -> one self-contained HTML page (inline CSS, images by relative path),
readable offline and in headless Chromium. Its one script runs after the page has
loaded: it marks an image that did not load with a visible note and writes
``data-images="loaded/total"`` on the body (the headless-Chromium test reads it)."""
from __future__ import annotations

from html import escape

from reports.doc import Bullets, Cell, Document, Heading, Image, Para, Section, Table

CSS = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1200px; color: #222; line-height: 1.4; }
h1 { border-bottom: 2px solid #246; }
h2 { border-bottom: 1px solid #aaa; margin-top: 2.2em; }
table { border-collapse: collapse; margin: 0.6em 0 1.2em; font-size: 0.88em; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.5em; text-align: left; vertical-align: top; }
th { background: #eef2f6; }
td.pass { background: #dff3df; }
td.fail { background: #f8d7d7; font-weight: bold; }
td.missing, td.unstable { background: #fff0c2; font-weight: bold; }
td.na { color: #888; }
p.note { color: #555; font-size: 0.92em; }
p.missing { background: #fff0c2; padding: 0.3em 0.6em; }
p.error { background: #f8d7d7; padding: 0.3em 0.6em; }
figure { margin: 0.8em 0 1.6em; }
figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.9em; color: #444; }
caption { caption-side: bottom; font-size: 0.85em; color: #555; text-align: left; }
nav ul { columns: 2; }
"""

CHECK_IMAGES = """<script>
window.addEventListener("load", function () {
  var imgs = document.images, bad = 0;
  for (var i = 0; i < imgs.length; i++) {
    if (!(imgs[i].complete && imgs[i].naturalWidth > 0)) {
      bad++;
      var p = document.createElement("p");
      p.className = "error";
      p.textContent = "image did not load: " + imgs[i].getAttribute("src");
      imgs[i].parentNode.insertBefore(p, imgs[i]);
    }
  }
  document.body.setAttribute("data-images", (imgs.length - bad) + "/" + imgs.length);
});
</script>"""


def _cell(c, tag: str = "td") -> str:
    if isinstance(c, Cell):
        cls = f' class="{escape(c.cls)}"' if c.cls else ""
        return f"<{tag}{cls}>{escape(c.text)}</{tag}>"
    return f"<{tag}>{escape(str(c))}</{tag}>"


def block(b) -> str:
    if isinstance(b, Heading):
        ident = f' id="{escape(b.id)}"' if b.id else ""
        return f"<h{b.level}{ident}>{escape(b.text)}</h{b.level}>"
    if isinstance(b, Para):
        cls = f' class="{escape(b.cls)}"' if b.cls else ""
        return f"<p{cls}>{escape(b.text)}</p>"
    if isinstance(b, Table):
        cls = f' class="{escape(b.cls)}"' if b.cls else ""
        head = "".join(_cell(h, "th") for h in b.header)
        rows = "\n".join("<tr>" + "".join(_cell(c) for c in row) + "</tr>" for row in b.rows)
        cap = f"<caption>{escape(b.caption)}</caption>" if b.caption else ""
        return f"<table{cls}>{cap}<thead><tr>{head}</tr></thead><tbody>\n{rows}\n</tbody></table>"
    if isinstance(b, Image):
        cap = f"<figcaption>{escape(b.caption)}</figcaption>" if b.caption else ""
        return f'<figure><img src="{escape(b.src)}" alt="{escape(b.alt)}">{cap}</figure>'
    if isinstance(b, Bullets):
        return "<ul>" + "".join(f"<li>{escape(i)}</li>" for i in b.items) + "</ul>"
    raise TypeError(f"unknown block {type(b).__name__}")


def section(s: Section) -> str:
    body = "\n".join(block(b) for b in s.blocks)
    return f'<section id="{escape(s.id)}">\n<h2>{escape(s.title)}</h2>\n{body}\n</section>'


def render(doc: Document) -> str:
    nav = "".join(f'<li><a href="#{escape(s.id)}">{escape(s.title)}</a></li>' for s in doc.sections)
    intro = "\n".join(block(b) for b in doc.intro)
    body = "\n".join(section(s) for s in doc.sections)
    return (f'<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
            f"<title>{escape(doc.title)}</title>\n<style>{CSS}</style>\n</head>\n<body>\n"
            f"<h1>{escape(doc.title)}</h1>\n{intro}\n<nav><ul>{nav}</ul></nav>\n{body}\n{CHECK_IMAGES}\n"
            f"</body>\n</html>\n")
