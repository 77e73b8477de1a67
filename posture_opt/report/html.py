"""Render a :class:`~posture_opt.report.doc.Document` as one self-contained HTML page.

Figures are embedded as base64 PNG data URIs read from the report folder (with a link to the
SVG beside), so the page reads offline with nothing else; the CSS is inline.
"""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path

from .doc import Bullets, Document, Figure, Heading, Para, Table

CSS = """
body { font-family: -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; color: #222; margin: 0;
       background: #fafafa; line-height: 1.45; }
main { max-width: 1100px; margin: 0 auto; padding: 1.5em 2em 4em; background: #fff; }
h1 { font-size: 1.6em; border-bottom: 2px solid #444; padding-bottom: .2em; }
h2 { font-size: 1.25em; margin-top: 1.8em; border-bottom: 1px solid #ccc; padding-bottom: .15em; }
h3 { font-size: 1.05em; margin-top: 1.4em; }
table { border-collapse: collapse; margin: .6em 0 1.2em; font-size: .86em; }
caption { caption-side: top; text-align: left; font-style: italic; padding-bottom: .3em; color: #444; }
th, td { border: 1px solid #d0d0d0; padding: .25em .55em; }
th { background: #f0f0f0; font-weight: 600; }
td.r, th.r { text-align: right; font-variant-numeric: tabular-nums; }
td.l, th.l { text-align: left; }
tbody tr:nth-child(even) { background: #f8f8f8; }
figure { margin: 1em 0 1.6em; }
figure img { max-width: 100%; height: auto; border: 1px solid #e4e4e4; }
figcaption { font-size: .88em; color: #444; margin-top: .3em; }
code { background: #f2f2f2; padding: 0 .25em; border-radius: 3px; font-size: .92em; }
"""

_CODE = re.compile(r"`([^`]+)`")
_BOLD = re.compile(r"\*\*([^*]+)\*\*")
_LINK = re.compile(r"\[([^\]]+)\]\(([^)\s]+)\)")


def inline(text: str) -> str:
    """Escape, then translate `code`, **bold** and [text](href) (.md hrefs, with or without #anchor, -> .html)."""
    codes: list[str] = []

    def keep_code(m):
        codes.append(html.escape(m.group(1)))
        return f"\x00{len(codes) - 1}\x00"

    s = _CODE.sub(keep_code, str(text))
    s = html.escape(s, quote=False)
    s = _BOLD.sub(r"<strong>\1</strong>", s)

    def link(m):
        href = re.sub(r"\.md(#|$)", r".html\1", m.group(2))
        return f'<a href="{html.escape(href)}">{m.group(1)}</a>'

    s = _LINK.sub(link, s)
    return re.sub("\x00(\\d+)\x00", lambda m: f"<code>{codes[int(m.group(1))]}</code>", s)


def _slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")


def render_table(t: Table) -> str:
    idattr = f' id="{html.escape(t.key)}"' if t.key else ""
    out = [f"<table{idattr}>"]
    if t.caption:
        out.append(f"<caption>{inline(t.caption)}</caption>")
    out.append("<thead><tr>" + "".join(f'<th class="{t.align(i)}">{inline(h)}</th>'
                                        for i, h in enumerate(t.headers)) + "</tr></thead><tbody>")
    for row in t.rows:
        out.append("<tr>" + "".join(f'<td class="{t.align(i)}">{inline(c)}</td>' for i, c in enumerate(row)) + "</tr>")
    out.append("</tbody></table>")
    return "\n".join(out)


def render_figure(f: Figure, base_dir: Path) -> str:
    raster = Path(base_dir) / f"{f.stem}.{f.ext}"
    data = base64.b64encode(raster.read_bytes()).decode("ascii")
    alt = html.escape(f.alt or f.caption)
    svg = f' (<a href="{html.escape(f.stem)}.svg">SVG</a>)' if f.svg else ""
    return (f'<figure><img alt="{alt}" src="data:image/{f.ext};base64,{data}">'
            f'<figcaption>{inline(f.caption)}{svg}</figcaption></figure>')


def render(doc: Document, base_dir) -> str:
    body = [f"<h1>{inline(doc.title)}</h1>"]
    for b in doc.blocks:
        if isinstance(b, Heading):
            level = min(6, max(2, b.level))
            body.append(f'<h{level} id="{b.anchor or _slug(b.text)}">{inline(b.text)}</h{level}>')
        elif isinstance(b, Para):
            body.append(f"<p>{inline(b.text)}</p>")
        elif isinstance(b, Bullets):
            body.append("<ul>" + "".join(f"<li>{inline(i)}</li>" for i in b.items) + "</ul>")
        elif isinstance(b, Table):
            body.append(render_table(b))
        elif isinstance(b, Figure):
            body.append(render_figure(b, base_dir))
        else:  # pragma: no cover - a programming error
            raise TypeError(f"unknown block {b!r}")
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"><title>{html.escape(doc.title)}"
            f"</title><style>{CSS}</style></head>\n<body><main>\n" + "\n".join(body) + "\n</main></body></html>\n")
