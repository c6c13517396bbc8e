"""One self-contained HTML page for one instance and several methods: ``mobopt compare INSTANCE --html OUT.html``.

The page holds, in this order: the comparison table (the columns of the ``compare`` text table,
sortable by a click on a header), the lines under it (best verified objective, best proven bound,
failed or refuted runs), the instance summary (what ``mobopt show`` prints), the formulation of
the problem's exact model when it has one (its docstring, the math blocks kept as LaTeX source
in preformatted blocks), and the picture of the solutions drawn by the problem's ``plot``,
embedded as a ``data:`` URI. When matplotlib is missing, the problem has no plot or drawing
fails, the page says so where the picture would be. The styles and the sorting script are those
of :mod:`mobopt.core.html` (shared with ``mobopt report``), inline: the page needs no network and no other file.
"""

from __future__ import annotations

import base64
import html
import os
import re
import tempfile
from collections.abc import Mapping, Sequence
from typing import Any

from mobopt.api import COMPARISON_HEADER, comparison_rows
from mobopt.api import format_value as _fmt
from mobopt.core.html import CSS, SCRIPT, html_table

__all__ = ["comparison_rows", "render_compare_html", "draw_png", "formulation_html"]

HEADER = COMPARISON_HEADER

_EXTRA_CSS = """
pre{background:#f7f7f7;border:1px solid #e4e4e4;padding:.6em .8em;overflow-x:auto;font-size:.85em}
pre.math{background:#fbfbf4}.note{color:#555;font-style:italic}section{margin-bottom:1.6em}
"""


def draw_png(inst, results: Sequence[Any]) -> tuple[bytes | None, str | None]:
    """The problem's picture of ``inst`` and ``results`` as PNG bytes, or ``(None, why not)``."""
    from mobopt.problems import get_problem, plot

    if get_problem(inst.problem).plot is None:
        return None, f"no picture: problem {inst.problem!r} has no plot"
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return None, "no picture: matplotlib is not installed (pip install 'mobopt[plot]')"
    fd, tmp = tempfile.mkstemp(prefix="mobopt-compare-", suffix=".png")
    os.close(fd)
    try:
        plot(inst, list(results), tmp)
        with open(tmp, "rb") as fh:
            return fh.read(), None
    except Exception as exc:  # a picture must never cost the table
        return None, f"no picture: drawing failed ({exc.__class__.__name__}: {exc})"
    finally:
        try:
            os.unlink(tmp)
        except OSError:
            pass


def _inline(text: str) -> str:
    parts = re.split(r"(\$[^$\n]+\$|`[^`\n]+`)", text)
    out = []
    for part in parts:
        if len(part) >= 2 and part[0] == part[-1] == "$":
            out.append(f'<code class="math">{html.escape(part[1:-1])}</code>')
        elif len(part) >= 2 and part[0] == part[-1] == "`":
            out.append(f"<code>{html.escape(part[1:-1])}</code>")
        else:
            s = html.escape(part, quote=False)
            out.append(re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", s))
    return "".join(out)


def formulation_html(parts: Sequence[tuple[str, str]]) -> str:
    """The formulation docstrings (``(builder name, reStructuredText)`` pairs) as HTML: display
    math in ``<pre class="math">`` (LaTeX source), inline math and code in ``<code>``."""
    from mobopt.core.display import rst_to_markdown

    out = []
    for name, doc in parts:
        out.append(f"<h3><code>{html.escape(name)}</code></h3>")
        # an inline :math:`...` that runs over a line break: on one line, so that it converts too
        doc = re.sub(
            r":math:`([^`]*)`", lambda m: ":math:`" + " ".join(m.group(1).split()) + "`", doc
        )
        md = rst_to_markdown(doc)
        blocks = re.split(r"\n\s*\n", md)
        i = 0
        while i < len(blocks):
            b = blocks[i].strip()
            i += 1
            if not b:
                continue
            if b.startswith("$$"):
                body = [b]
                while not (b.endswith("$$") and len(b) > 2 and b != "$$") and i < len(blocks):
                    b = blocks[i].strip()
                    body.append(b)
                    i += 1
                text = "\n\n".join(body).strip()
                text = text[2:-2] if text.endswith("$$") else text[2:]
                out.append(f'<pre class="math">{html.escape(text.strip())}</pre>')
                continue
            lines = b.splitlines()
            if all(
                re.match(r"^\s*[-*]\s+", ln) or ln.startswith("  ") for ln in lines
            ) and re.match(r"^\s*[-*]\s+", lines[0]):
                items: list[str] = []
                for ln in lines:
                    if re.match(r"^\s*[-*]\s+", ln):
                        items.append(re.sub(r"^\s*[-*]\s+", "", ln))
                    else:
                        items[-1] += " " + ln.strip()
                out.append("<ul>" + "".join(f"<li>{_inline(t)}</li>" for t in items) + "</ul>")
            else:
                out.append(f"<p>{_inline(' '.join(ln.strip() for ln in lines))}</p>")
    return "\n".join(out)


def _facts_table(rows: Sequence[tuple[str, str]]) -> str:
    body = "".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>" for k, v in rows)
    return f'<table class="facts"><tbody>{body}</tbody></table>'


def render_compare_html(
    inst,
    results: Sequence[Any],
    *,
    picture: bytes | None = None,
    picture_note: str | None = None,
    run: Mapping[str, Any] | None = None,
    draw: bool = True,
) -> str:
    """The compare page of ``inst`` and ``results`` (see the module docstring) as one HTML string.

    ``picture``: PNG bytes already drawn (``compare --plot`` hands over its file); without it the
    picture is drawn here when ``draw`` is true, else ``picture_note`` (or a default) says why
    there is none. ``run`` adds facts about the run (time limit, seed, options) to the summary.
    """
    from mobopt.api import formulation_display
    from mobopt.core.errors import InstanceError
    from mobopt.problems import get_problem

    spec = get_problem(inst.problem)
    results = list(results)
    name = getattr(inst, "name", "") or "(unnamed)"
    title = f"mobopt compare: {inst.problem} / {name}"
    rows, notes = comparison_rows(results)

    parts = [
        f"<h1>{html.escape(title)}</h1>",
        f"<p>{len(results)} method{'s' if len(results) != 1 else ''} on one instance, "
        f"{'maximise' if spec.sense == 'max' else 'minimise'}; every objective is the independent "
        "evaluator's value (<code>verified</code>). <code>vs best</code> is the objective divided by the "
        "best verified objective.</p>",
    ]
    parts.append('<section id="comparison"><h2>Comparison</h2>')
    parts.append(html_table(list(HEADER), rows, None) if rows else '<p class="note">no results</p>')
    if notes:
        parts.append(
            '<ul class="notes">' + "".join(f"<li>{html.escape(n)}</li>" for n in notes) + "</ul>"
        )
    parts.append("</section>")

    facts = [
        ("problem", f"{spec.id}" + (f": {spec.description}" if spec.description else "")),
        ("instance", name),
        ("sense", "maximise" if spec.sense == "max" else "minimise"),
    ]
    for key, label in (
        ("time_limit", "time limit (s)"),
        ("seed", "seed"),
        ("options", "method options"),
    ):
        v = (run or {}).get(key)
        if v not in (None, {}, ""):
            facts.append(
                (
                    label,
                    ", ".join(f"{k}={val}" for k, val in v.items())
                    if isinstance(v, Mapping)
                    else _fmt(v),
                )
            )
    parts.append('<section id="instance"><h2>Instance</h2>' + _facts_table(facts))
    if spec.summary is not None:
        try:
            parts.append(f'<pre class="summary">{html.escape(str(spec.summary(inst)))}</pre>')
        except Exception as exc:  # pragma: no cover - a summary must never cost the page
            parts.append(
                f'<p class="note">no summary ({html.escape(exc.__class__.__name__)}: '
                f"{html.escape(str(exc))})</p>"
            )
    parts.append("</section>")

    parts.append('<section id="formulation"><h2>Formulation</h2>')
    try:
        form = formulation_display(inst)
    except InstanceError as exc:
        parts.append(f'<p class="note">no formulation: {html.escape(exc.message)}</p>')
    else:
        parts.append(
            "<p>The exact model mobopt solves for this instance (what <code>mobopt show "
            "--formulation</code> prints); display math is LaTeX source.</p>"
        )
        parts.append(formulation_html(form.parts))
    parts.append("</section>")

    parts.append('<section id="picture"><h2>Solutions</h2>')
    if picture is None and draw:
        picture, picture_note = draw_png(inst, results)
    if picture is not None:
        uri = "data:image/png;base64," + base64.b64encode(picture).decode("ascii")
        cap = f"{inst.problem} / {name}: the solutions of {', '.join(r.method for r in results)}"
        parts.append(
            f'<figure><img src="{uri}" alt="{html.escape(cap)}">'
            f"<figcaption>{html.escape(cap)}</figcaption></figure>"
        )
    else:
        parts.append(f'<p class="note missing">{html.escape(picture_note or "no picture")}</p>')
    parts.append("</section>")

    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>{html.escape(title)}</title><style>{CSS}{_EXTRA_CSS}</style></head><body>\n"
        + "\n".join(parts)
        + "\n<footer>Written by <code>mobopt compare --html</code>: one self-contained page (styles, script "
        "and picture inline). Click a column header to sort the table.</footer>\n"
        f"<script>{SCRIPT}</script></body></html>\n"
    )
