"""One self-contained HTML page of the atlas: every chapter's table and its figures.

A row with a curve (a sweep over ``x``) gets a figure: mobopt's values as a line, the thesis's
printed values as markers at their ``x`` (a single printed value, for a parameter the thesis leaves
open, as a horizontal line). Figures are PNGs embedded in the page; matplotlib is imported only
here.
"""

from __future__ import annotations

import base64
import html
import io
import os
from collections.abc import Mapping, Sequence
from typing import Any

from mobopt.core.files import write_text
from mobopt.reproduce.atlas import Chapter, RowResult, Series

__all__ = ["write_atlas_html", "row_figure_png"]

_COLOURS = {
    "reproduced": "#1a7f37",
    "shape": "#0969da",
    "erratum": "#8250df",
    "unstated": "#9a6700",
    "differs": "#cf222e",
    "not-run": "#6e7781",
}

_CSS = """
body{font-family:system-ui,sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#1f2328}
table{border-collapse:collapse;font-size:.85em;margin:1em 0}
td,th{border:1px solid #d0d7de;padding:.3em .5em;vertical-align:top;text-align:left}
th{background:#f6f8fa}.v{font-weight:600;color:#fff;border-radius:3px;padding:0 .4em}
figure{display:inline-block;margin:.5em}figcaption{font-size:.8em;max-width:420px}
"""


def row_figure_png(r: RowResult) -> bytes | None:
    """The figure of a row with a curve, as PNG bytes (``None`` for rows without one)."""
    if not r.series or not isinstance(r.row.measure, Series):
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    xs = [x for x, _ in r.series]
    ys = [y for _, y in r.series]
    fig, ax = plt.subplots(figsize=(4.2, 3.0), dpi=100)
    ax.plot(xs, ys, "o-", color="#0969da", label="mobopt")
    t = r.row.thesis
    if isinstance(t, Mapping):
        ax.plot(list(t), list(t.values()), "s", color="#cf222e", ms=8, label="thesis")
    elif isinstance(t, (int, float)):
        ax.axhline(float(t), color="#cf222e", ls="--", label=f"thesis {t:g}")
    ax.set_xlabel(r.row.figure or r.row.measure.x)
    ax.set_ylabel(r.row.measure.col + (f" ({r.row.unit})" if r.row.unit else ""))
    ax.set_title(r.row.id, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    return buf.getvalue()


def _cell(v: Any) -> str:
    return html.escape("–" if v is None or v == "" else str(v))


def _chapter_html(
    ch: Chapter, results: Sequence[RowResult], info: Mapping[str, Any], links_from=None
) -> str:
    from mobopt.reproduce.run import _fmt, _mobopt_text

    out = [
        f"<h2 id='{ch.key}'>{html.escape(ch.title)}</h2>",
        f"<p>Thesis setting: {html.escape(ch.setting)}</p>",
        f"<p>{info.get('done', 0)} of {info.get('tasks', 0)} tasks done; "
        f"{'quick run (fewer seeds; verdicts indicative only)' if info.get('quick') else 'full run'}"
        ".</p>",
        "<table><tr><th>row</th><th>claim</th><th>where</th><th>thesis</th><th>mobopt</th>"
        "<th>runs</th><th>setting</th><th>tolerance</th><th>ratio</th><th>verdict</th>"
        "<th>note</th></tr>",
    ]
    figs = []
    for r in results:
        d = r.as_dict()
        colour = _COLOURS[d["verdict"]]
        verdict = f"<span class='v' style='background:{colour}'>{d['verdict']}</span>"
        if d["link"]:
            link = d["link"]
            if links_from is not None:  # a row's link is relative to its chapter folder
                base, page_dir = links_from
                link = os.path.relpath(os.path.normpath(base / ch.key / link), page_dir)
            verdict += f" <a href='{html.escape(link)}'>page</a>"
        out.append(
            "<tr>"
            + "".join(
                f"<td>{x}</td>"
                for x in (
                    _cell(d["id"]),
                    _cell(d["claim"]),
                    _cell(d["where"]),
                    _cell(d["thesis"]),
                    _cell(_mobopt_text(r)),
                    _cell(r.n or None),
                    _cell(d["setting"]),
                    _cell(d["tolerance"]),
                    _cell(_fmt(r.ratio) if r.ratio is not None else None),
                    verdict,
                    _cell(d["note"]),
                )
            )
            + "</tr>"
        )
        png = row_figure_png(r)
        if png:
            b64 = base64.b64encode(png).decode()
            figs.append(
                f"<figure><img src='data:image/png;base64,{b64}' alt='{html.escape(r.row.id)}'>"
                f"<figcaption>{html.escape(r.row.claim)} ({html.escape(r.row.where)}): "
                f"{d['verdict']}</figcaption></figure>"
            )
    out.append("</table>")
    out.extend(figs)
    return "\n".join(out)


def write_atlas_html(
    done: Sequence[tuple[Chapter, Sequence[RowResult], Mapping[str, Any]]],
    path,
    *,
    quick: bool = False,
    base=None,
) -> None:
    """Write the page for the chapters in ``done`` (chapter, judged rows, run info); ``base`` is
    the folder holding the chapter folders (rows' links are relative to those)."""
    from pathlib import Path

    links_from = (Path(base).resolve(), Path(path).resolve().parent) if base is not None else None
    toc = " · ".join(f"<a href='#{ch.key}'>{html.escape(ch.key)}</a>" for ch, _, _ in done)
    body = "\n".join(_chapter_html(ch, res, info, links_from) for ch, res, info in done)
    legend = " ".join(
        f"<span class='v' style='background:{c}'>{k}</span>" for k, c in _COLOURS.items()
    )
    page = (
        "<!doctype html><html><head><meta charset='utf-8'><title>mobopt reproduction atlas"
        f"</title><style>{_CSS}</style></head><body><h1>mobopt reproduction atlas"
        f"{' (quick)' if quick else ''}</h1><p>The thesis's printed numbers beside mobopt's, "
        "computed in this run. Thesis values are drawn as markers on mobopt's curves.</p>"
        f"<p>{legend}</p><p>{toc}</p>{body}</body></html>"
    )
    write_text(path, page, "--html")
