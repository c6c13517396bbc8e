"""HTML pieces shared by the pages mobopt writes (``mobopt report`` and ``mobopt compare --html``).

The inline styles, the small script that sorts a table when its header is clicked, a pipe table
as HTML, and the subset of Markdown that the benchmark summaries use (headings, paragraphs,
bullet lists, pipe tables, images, links, ``code``, *emphasis* and **strong**). Images are
embedded as ``data:`` URIs, so a page needs no network and no other file.
"""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path

__all__ = ["CSS", "SCRIPT", "data_uri", "html_image", "html_table", "markdown_to_html"]

CSS = """
body{font-family:system-ui,-apple-system,'Segoe UI',Roboto,sans-serif;margin:2em auto;max-width:1200px;
padding:0 1em;color:#222;line-height:1.45}
h1{font-size:1.6em;border-bottom:2px solid #ddd;padding-bottom:.2em}h2{margin-top:1.6em;border-bottom:1px solid #eee}
table{border-collapse:collapse;margin:.6em 0 1.2em;font-size:.86em;display:block;overflow-x:auto}
th,td{border:1px solid #ccc;padding:3px 7px;white-space:nowrap}th{background:#f3f3f3;cursor:pointer;user-select:none}
th.asc::after{content:' \\25B2'}th.desc::after{content:' \\25BC'}tr:nth-child(even) td{background:#fafafa}
td.num{text-align:right;font-variant-numeric:tabular-nums}code{background:#f4f4f4;padding:0 3px;border-radius:3px}
figure{margin:1em 0}figure img{max-width:100%;border:1px solid #eee}figcaption{color:#555;font-size:.9em}
.missing{color:#a00}footer{margin-top:3em;color:#777;font-size:.85em}
"""

SCRIPT = """
document.querySelectorAll('table.sortable').forEach(function(t){
  t.querySelectorAll('th').forEach(function(th,i){th.addEventListener('click',function(){
    var body=t.tBodies[0],rows=Array.prototype.slice.call(body.rows),asc=!th.classList.contains('asc');
    t.querySelectorAll('th').forEach(function(h){h.classList.remove('asc','desc')});
    th.classList.add(asc?'asc':'desc');
    function key(r){var s=(r.cells[i]?r.cells[i].textContent:'').trim(),n=parseFloat(s.replace(/[%,\\s]/g,''));
      return isNaN(n)?s.toLowerCase():n}
    rows.sort(function(a,b){var x=key(a),y=key(b);if(typeof x!==typeof y){x=String(x);y=String(y)}
      return (x<y?-1:x>y?1:0)*(asc?1:-1)});
    rows.forEach(function(r){body.appendChild(r)});});});});
"""

_NUM = re.compile(r"^[-+]?(\d[\d,]*\.?\d*|\.\d+)(e[-+]?\d+)?\s*(%|x|s|MB)?$", re.I)


def _inline(text: str, base: Path) -> str:
    """Escape, then code spans, images, links, strong and emphasis."""
    parts = re.split(r"(`[^`]*`)", text)
    out = []
    for part in parts:
        if part.startswith("`") and part.endswith("`") and len(part) >= 2:
            out.append(f"<code>{html.escape(part[1:-1])}</code>")
            continue
        s = html.escape(part, quote=False)
        s = re.sub(
            r"!\[([^\]]*)\]\(([^)\s]+)\)", lambda m: html_image(m.group(2), m.group(1), base), s
        )
        s = re.sub(r"\[([^\]]+)\]\(([^)\s]+)\)", lambda m: _link(m.group(1), m.group(2)), s)
        s = re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", s)
        s = re.sub(r"(?<![*\w])\*([^*\s][^*]*)\*(?![*\w])", r"<em>\1</em>", s)
        out.append(s)
    return "".join(out)


def _link(text: str, target: str) -> str:
    if re.match(r"^[a-z]+://", target):  # an outside address stays plain text: the page is offline
        return f"{text} ({html.escape(target)})"
    return f'<span title="{html.escape(target)} in the results folder">{text}</span>'


def data_uri(path: Path) -> str | None:
    try:
        raw = path.read_bytes()
    except OSError:
        return None
    mime = {
        ".png": "image/png",
        ".jpg": "image/jpeg",
        ".jpeg": "image/jpeg",
        ".svg": "image/svg+xml",
        ".gif": "image/gif",
    }.get(path.suffix.lower(), "application/octet-stream")
    return f"data:{mime};base64,{base64.b64encode(raw).decode('ascii')}"


def _inside(base: Path, target: str) -> bool:
    """``target`` (a link of the Markdown) names a file inside the folder ``base``, symlinks
    resolved: nothing outside the folder is ever embedded in a page."""
    try:
        root = base.resolve()
        return (root / target).resolve().is_relative_to(root)
    except (OSError, ValueError, RuntimeError):
        return False


def html_image(target: str, alt: str, base: Path) -> str:
    if not re.match(r"^[a-z]+://", target) and not _inside(base, target):
        return (
            f'<span class="missing">[figure {html.escape(target)} lies outside the results '
            "folder: not embedded]</span>"
        )
    uri = None if re.match(r"^[a-z]+://", target) else data_uri(base / target)
    if uri is None:
        return f'<span class="missing">[figure {html.escape(target)} not found]</span>'
    return f'<figure><img src="{uri}" alt="{alt}"><figcaption>{alt}</figcaption></figure>'


def _cells(line: str) -> list[str]:
    s = line.strip()
    if s.startswith("|"):
        s = s[1:]
    if s.endswith("|"):
        s = s[:-1]
    return [c.strip() for c in re.split(r"(?<!\\)\|", s)]


def html_table(header: list[str], rows: list[list[str]], base: Path | None) -> str:
    def cell(tag: str, text: str) -> str:
        inner = _inline(text, base) if base is not None else html.escape(text)
        cls = ' class="num"' if tag == "td" and _NUM.match(text.strip()) else ""
        return f"<{tag}{cls}>{inner}</{tag}>"

    head = "".join(cell("th", h) for h in header)
    body = "".join("<tr>" + "".join(cell("td", c) for c in r) + "</tr>" for r in rows)
    return f'<table class="sortable"><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>'


def markdown_to_html(text: str, base: Path) -> str:
    """The subset of Markdown that ``summary.md`` uses, as HTML (figures embedded from ``base``)."""
    lines = text.splitlines()
    out: list[str] = []
    para: list[str] = []
    i = 0

    def flush() -> None:
        if para:
            out.append(f"<p>{_inline(' '.join(para), base)}</p>")
            para.clear()

    while i < len(lines):
        line = lines[i]
        s = line.strip()
        if not s:
            flush()
            i += 1
            continue
        m = re.match(r"^(#{1,6})\s+(.*)$", s)
        if m:
            flush()
            level = len(m.group(1))
            out.append(f"<h{level}>{_inline(m.group(2), base)}</h{level}>")
            i += 1
            continue
        if (
            s.startswith("|")
            and i + 1 < len(lines)
            and re.match(r"^\|?\s*:?-{3,}", lines[i + 1].strip())
        ):
            flush()
            header = _cells(s)
            i += 2
            rows = []
            while i < len(lines) and lines[i].strip().startswith("|"):
                rows.append(_cells(lines[i]))
                i += 1
            out.append(html_table(header, rows, base))
            continue
        if re.match(r"^[-*]\s+", s):
            flush()
            items = []
            while i < len(lines) and lines[i].strip():
                cur = lines[i].strip()
                if re.match(r"^[-*]\s+", cur):
                    items.append(re.sub(r"^[-*]\s+", "", cur))
                elif items:
                    items[-1] += " " + cur
                i += 1
            out.append("<ul>" + "".join(f"<li>{_inline(t, base)}</li>" for t in items) + "</ul>")
            continue
        if re.match(r"^!\[[^\]]*\]\([^)]+\)$", s):
            flush()
            out.append(_inline(s, base))
            i += 1
            continue
        para.append(s)
        i += 1
    flush()
    return "\n".join(out)
