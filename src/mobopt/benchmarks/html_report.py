"""One self-contained HTML page for a results directory: ``mobopt report RUN_DIR -o report.html``.

The page is built from what :func:`mobopt.benchmarks.report.write_report` leaves in the folder:
``summary.md`` (its headings, text, tables and figure references) becomes HTML, every PNG it
refers to is embedded as a ``data:`` URI (the plots, and the pictures of the solutions the run
saved, see :mod:`mobopt.benchmarks.solution_pictures`), any other PNG of the folder is added under
"More pictures", and ``summary.csv`` is added as one more table. The CSS
and the small script that sorts a table when its header is clicked are inline: the page needs no
network and no other file, so it can be mailed or opened from anywhere.

``summary.md`` is rebuilt from ``results.csv`` first when it is missing (plots too, when
matplotlib is there). Only the Markdown that ``write_report`` writes is understood: headings,
paragraphs, bullet lists, pipe tables, images, links, ``code``, *emphasis* and **strong**.
"""

from __future__ import annotations

import base64
import csv
import html
import io
import os
import re
from collections.abc import Sequence
from pathlib import Path

from mobopt.core.errors import InstanceError

__all__ = ["render_html", "write_html_report", "markdown_to_html"]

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
        s = re.sub(r"!\[([^\]]*)\]\(([^)\s]+)\)", lambda m: _image(m.group(2), m.group(1), base), s)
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
    """``target`` (a link of the summary) names a file inside the run folder ``base``, symlinks
    resolved: nothing outside the folder is ever embedded in the page."""
    try:
        root = base.resolve()
        return (root / target).resolve().is_relative_to(root)
    except (OSError, ValueError, RuntimeError):
        return False


def _image(target: str, alt: str, base: Path) -> str:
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


def _table(header: list[str], rows: list[list[str]], base: Path | None) -> str:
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

    def flush():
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
            out.append(_table(header, rows, base))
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


def _csv_table(path: Path, title: str, limit: int = 2000) -> str:
    if not path.exists():
        return ""
    try:
        rows = list(csv.reader(io.StringIO(_read_text(path))))
    except csv.Error as exc:
        raise InstanceError(f"unreadable CSV ({exc})", None, str(path)) from None
    if not rows:
        return ""
    header, body = rows[0], rows[1 : limit + 1]
    note = f" (first {limit} of {len(rows) - 1} rows)" if len(rows) - 1 > limit else ""
    return f"<h2>{html.escape(title)}{note}</h2>" + _table(header, body, None)


def _read_text(path: Path) -> str:
    """A UTF-8 text file of the run folder, or bad input naming it."""
    if path.is_dir():
        raise InstanceError("is a directory, not a file", None, str(path))
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise InstanceError(f"unreadable ({exc.strerror or exc})", None, str(path)) from None
    if b"\0" in raw:
        raise InstanceError("a binary file, not text", None, str(path))
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InstanceError(
            f"not UTF-8 text (byte {exc.start}: {raw[exc.start : exc.start + 1]!r})",
            None,
            str(path),
        ) from None


def _check_results_csv(path: Path) -> None:
    """results.csv must be the runner's: its header, and at least one row."""
    from mobopt.benchmarks.report import FIELDS

    rows = list(csv.reader(io.StringIO(_read_text(path))))
    if not rows:
        raise InstanceError("empty: no header and no results", None, str(path))
    missing = [
        c for c in ("task_id", "problem", "instance", "method", "status") if c not in rows[0]
    ]
    if missing or not set(rows[0]) <= set(FIELDS):
        foreign = sorted(set(rows[0]) - set(FIELDS))
        what = f"missing the column(s) {', '.join(missing)}" if missing else ""
        what += ("; " if what else "") + (
            f"unknown column(s) {', '.join(foreign[:5])}" if foreign else ""
        )
        raise InstanceError(f"not a mobopt results file ({what})", "header", str(path))
    if len(rows) < 2:
        raise InstanceError("no result rows (only the header)", None, str(path))


def render_html(run_dir: str | os.PathLike, *, title: str | None = None) -> str:
    """The report page of ``run_dir`` as one HTML string (see the module docstring)."""
    d = Path(run_dir)
    if not d.is_dir():
        raise InstanceError("not a folder", "RUN_DIR", str(d))
    summary = d / "summary.md"
    if not os.path.lexists(summary):
        if not (d / "results.csv").exists():
            raise InstanceError(
                "no summary.md or results.csv here: not a results directory", "RUN_DIR", str(d)
            )
        _check_results_csv(d / "results.csv")  # before write_report writes into the folder
        from mobopt.benchmarks.report import write_report

        write_report(d)
    text = _read_text(summary)
    body = markdown_to_html(text, d)
    m = re.search(r"<h1>(.*?)</h1>", body)
    page_title = title or (re.sub(r"<[^>]+>", "", m.group(1)) if m else f"mobopt report: {d.name}")
    extra = _csv_table(d / "summary.csv", "All summary rows (summary.csv)")
    pictures = _solution_pictures(d, text)
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>{html.escape(page_title)}</title><style>{CSS}</style></head><body>\n"
        f"{body}\n{pictures}\n{extra}\n"
        "<footer>Written by <code>mobopt report</code>: one self-contained page (styles, script and "
        "figures inline). Click a column header to sort a table.</footer>\n"
        f"<script>{SCRIPT}</script></body></html>\n"
    )


def _solution_pictures(d: Path, summary_text: str) -> str:
    """PNG files of the folder that summary.md does not show (e.g. pictures of solutions)."""
    shown = set(re.findall(r"\]\(([^)\s]+\.png)\)", summary_text))
    others = sorted(p for p in d.glob("*.png") if p.name not in shown)
    if not others:
        return ""
    figs = "".join(_image(p.name, p.stem.replace("_", " ").replace("-", " "), d) for p in others)
    return f"<h2>More pictures</h2>{figs}"


def write_html_report(
    run_dir: str | os.PathLike, output: str | os.PathLike, *, title: str | None = None
) -> str:
    """Write the page of ``run_dir`` to ``output`` (atomically); returns the path written."""
    from mobopt.core.files import check_output, write_text

    check_output(output, "-o")
    write_text(output, render_html(run_dir, title=title), "-o")
    return str(output)


def main(
    argv: Sequence[str] | None = None,
) -> int:  # pragma: no cover - the CLI calls write_html_report
    import argparse

    p = argparse.ArgumentParser(prog="python -m mobopt.benchmarks.html_report")
    p.add_argument("directory")
    p.add_argument("-o", "--output", required=True)
    a = p.parse_args(argv)
    print(f"wrote {write_html_report(a.directory, a.output)}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
