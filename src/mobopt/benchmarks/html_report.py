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

import csv
import html
import io
import os
import re
from collections.abc import Sequence
from pathlib import Path

from mobopt.core.errors import InstanceError
from mobopt.core.html import CSS, SCRIPT, html_image, html_table, markdown_to_html

__all__ = ["render_html", "write_html_report", "markdown_to_html"]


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
    return f"<h2>{html.escape(title)}{note}</h2>" + html_table(header, body, None)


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
    figs = "".join(
        html_image(p.name, p.stem.replace("_", " ").replace("-", " "), d) for p in others
    )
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
