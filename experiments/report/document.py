"""The report as a document: simple blocks written as Markdown and as HTML.

A report is a list of :class:`Block` (heading, paragraph, table, code,
image); :func:`to_markdown` and :func:`to_html` write the same list, so both
files always hold the same content.  Inline markup is ``**bold**`` and
```code```; table cells are plain text.
"""

from __future__ import annotations

import html
import re
from collections.abc import Sequence
from dataclasses import dataclass

__all__ = ["Block", "to_html", "to_markdown"]


@dataclass
class Block:
    """One block of a report.

    Parameters
    ----------
    kind : str
        ``"h"`` (heading), ``"p"`` (paragraph), ``"table"``, ``"code"`` (YAML)
        or ``"img"``.
    text : str
        The heading, paragraph or code text; an image's caption.
    level : int
        A heading's level (1 = title).
    header : sequence of str
        A table's column names; for an image, ``[relative path]``.
    rows : sequence of sequence of str
        A table's cells.
    align : str
        One of ``"l"`` / ``"r"`` per table column (default: all left).
    """

    kind: str
    text: str = ""
    level: int = 2
    header: Sequence[str] = ()
    rows: Sequence[Sequence[str]] = ()
    align: str = ""


# --------------------------------------------------------------------------- Markdown
def _md_inline(text: str) -> str:
    return text.replace("|", "\\|")


def _md_table(b: Block) -> str:
    align = b.align or "l" * len(b.header)
    lines = [
        "| " + " | ".join(_md_inline(h) for h in b.header) + " |",
        "|" + "|".join("---:" if a == "r" else ":---" for a in align) + "|",
    ]
    lines += ["| " + " | ".join(_md_inline(c) for c in r) + " |" for r in b.rows]
    return "\n".join(lines)


def _md_block(b: Block) -> str | None:
    if b.kind == "h":
        return f"{'#' * b.level} {b.text}"
    if b.kind == "p":
        return b.text
    if b.kind == "code":
        return f"```yaml\n{b.text.rstrip()}\n```"
    if b.kind == "img":
        return f"![{b.text}]({b.header[0]})"
    if b.kind == "table":
        return _md_table(b)
    return None


def to_markdown(blocks: Sequence[Block]) -> str:
    """Write ``blocks`` as Markdown (GitHub tables), blocks separated by blank lines.

    Parameters
    ----------
    blocks : sequence of Block
        The document.

    Returns
    -------
    str
        The Markdown text, ending in a newline.
    """
    out = [s for s in (_md_block(b) for b in blocks) if s is not None]
    return "\n\n".join(out) + "\n"


# --------------------------------------------------------------------------- HTML
def _html_inline(text: str) -> str:
    s = html.escape(text, quote=False)
    s = re.sub(r"\*\*(.+?)\*\*", r"<strong>\1</strong>", s)
    s = re.sub(r"\[([^\]]+)\]\(([^)\s]+)\)", r'<a href="\2">\1</a>', s)  # [text](link)
    return re.sub(r"`(.+?)`", r"<code>\1</code>", s)


_CSS = """
body { font-family: -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; margin: 2em auto;
       max-width: 1100px; padding: 0 1em; color: #222; line-height: 1.45; }
h1 { border-bottom: 2px solid #3182bd; padding-bottom: .2em; }
h2 { border-bottom: 1px solid #ddd; padding-bottom: .15em; margin-top: 2em; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 3px 8px; }
th { background: #f0f4f8; }
tr:nth-child(even) td { background: #fafafa; }
td.r, th.r { text-align: right; font-variant-numeric: tabular-nums; }
td.l, th.l { text-align: left; }
pre { background: #f6f8fa; padding: .8em; overflow-x: auto; border-radius: 4px; }
img { max-width: 100%; height: auto; border: 1px solid #eee; margin: .5em 0; }
figure { margin: 1em 0; }
figcaption { font-size: .85em; color: #555; }
"""


def _html_table(b: Block) -> str:
    align = b.align or "l" * len(b.header)
    head = "".join(f'<th class="{a}">{_html_inline(h)}</th>' for h, a in zip(b.header, align))
    rows = "\n".join(
        "<tr>"
        + "".join(f'<td class="{a}">{_html_inline(c)}</td>' for c, a in zip(r, align))
        + "</tr>"
        for r in b.rows
    )
    return f"<table>\n<thead><tr>{head}</tr></thead>\n<tbody>\n{rows}\n</tbody>\n</table>"


def _html_block(b: Block) -> str | None:
    if b.kind == "h":
        lvl = min(max(b.level, 1), 6)
        return f"<h{lvl}>{_html_inline(b.text)}</h{lvl}>"
    if b.kind == "p":
        return f"<p>{_html_inline(b.text)}</p>"
    if b.kind == "code":
        return f"<pre><code>{html.escape(b.text.rstrip())}</code></pre>"
    if b.kind == "img":
        src = html.escape(b.header[0], quote=True)
        alt = html.escape(b.text, quote=True)
        return (
            f'<figure><img src="{src}" alt="{alt}">'
            f"<figcaption>{html.escape(b.text)}</figcaption></figure>"
        )
    if b.kind == "table":
        return _html_table(b)
    return None


def to_html(blocks: Sequence[Block], title: str) -> str:
    """Write ``blocks`` as one self-contained HTML page (inline CSS, images linked).

    Parameters
    ----------
    blocks : sequence of Block
        The document.
    title : str
        The page's ``<title>``.

    Returns
    -------
    str
        The HTML text, ending in a newline.
    """
    body = [s for s in (_html_block(b) for b in blocks) if s is not None]
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f"<title>{html.escape(title)}</title>\n<style>{_CSS}</style>\n</head>\n<body>\n"
        + "\n".join(body)
        + "\n</body>\n</html>\n"
    )
