"""Rich display in Jupyter: HTML tables for instances and results, Markdown with math for
formulations.

Only the standard library is used; the objects call these functions from their ``_repr_html_``
/ ``_repr_markdown_`` methods, so nothing here runs outside a notebook (or a test).
"""

from __future__ import annotations

import dataclasses
import html
import math
import re
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

__all__ = [
    "html_table",
    "result_rows_html",
    "result_html",
    "instance_html",
    "instance_repr_html",
    "rst_to_markdown",
    "fmt",
]

_STYLE = (
    "border-collapse:collapse;font-family:inherit;font-size:0.95em",
    "border:1px solid #ccc;padding:2px 8px;text-align:left",
    "border:1px solid #ccc;padding:2px 8px;text-align:right",
)


def fmt(value: Any, digits: int = 6) -> str:
    """A short human form of a value (numbers to ``digits`` significant digits)."""
    if value is None:
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if hasattr(value, "value") and isinstance(value.value, str):  # an Enum
        return str(value.value)
    if isinstance(value, float):
        if not math.isfinite(value):
            return str(value)
        return f"{value:.{digits}g}"
    if isinstance(value, int):
        return f"{value:,}" if abs(value) >= 10_000 else str(value)
    shape = getattr(value, "shape", None)
    if shape is not None and not isinstance(value, (str, bytes)):
        kind = getattr(getattr(value, "dtype", None), "name", type(value).__name__)
        return f"{type(value).__name__} {' x '.join(map(str, shape))} ({kind})"
    if isinstance(value, (list, tuple)):
        if len(value) > 8:
            return f"{len(value)} items: " + ", ".join(fmt(v, digits) for v in value[:5]) + ", ..."
        return ", ".join(fmt(v, digits) for v in value) if value else "(none)"
    if isinstance(value, Mapping):
        items = list(value.items())
        text = ", ".join(f"{k} = {fmt(v, digits)}" for k, v in items[:6])
        return text + (", ..." if len(items) > 6 else "") if items else "(none)"
    text = str(value)
    return text if len(text) <= 120 else text[:117] + "..."


def html_table(
    rows: Sequence[Sequence[Any]],
    headers: Sequence[str] | None = None,
    *,
    caption: str | None = None,
    numeric: Sequence[bool] | None = None,
) -> str:
    """An HTML table of already formatted cells (escaped here)."""
    table, cell, num = _STYLE
    out = [f'<table class="mobopt" style="{table}">']
    if caption:
        out.append(
            f'<caption style="text-align:left;font-weight:bold">{html.escape(caption)}</caption>'
        )
    if headers:
        out.append(
            "<thead><tr>"
            + "".join(f'<th style="{cell}">{html.escape(str(h))}</th>' for h in headers)
            + "</tr></thead>"
        )
    out.append("<tbody>")
    for row in rows:
        tds = []
        for j, v in enumerate(row):
            style = num if numeric and j < len(numeric) and numeric[j] else cell
            tds.append(f'<td style="{style}">{html.escape(str(v))}</td>')
        out.append("<tr>" + "".join(tds) + "</tr>")
    out.append("</tbody></table>")
    return "".join(out)


RESULT_COLUMNS = ("method", "status", "stop", "objective", "bound", "gap", "verified", "runtime_s")


def _result_cells(r: Any) -> list[str]:
    gap = r.gap
    return [
        str(r.method),
        fmt(r.status),
        fmt(r.stop),
        fmt(r.objective),
        fmt(r.bound),
        "–" if gap is None else f"{100 * gap:.3g} %",
        fmt(r.verified),
        f"{r.runtime_s:.3g}",
    ]


def result_rows_html(results: Iterable[Any], *, caption: str | None = None) -> str:
    """One row per result (method, status, objective, bound, gap, verified, seconds)."""
    results = list(results)
    if caption is None and results:
        caption = f"{results[0].problem} / {results[0].instance}: {len(results)} result(s)"
    return html_table(
        [_result_cells(r) for r in results],
        RESULT_COLUMNS,
        caption=caption,
        numeric=(False, False, False, True, True, True, False, True),
    )


def result_html(r: Any) -> str:
    """One result: its summary row, then the solution size, the message and the metrics."""
    rows = [[k, v] for k, v in zip(RESULT_COLUMNS, _result_cells(r))]
    rows += [
        ["problem / instance", f"{r.problem} / {r.instance}"],
        ["solver", f"{r.solver} {r.solver_version}".strip()],
    ]
    if r.solution is not None:
        rows.append(["solution", fmt(dict(r.solution))])
    if r.message:
        rows.append(["message", fmt(r.message)])
    for k, v in list(dict(r.metrics).items())[:20]:
        rows.append([f"metrics.{k}", fmt(v)])
    return html_table(rows, ("field", "value"), caption=f"Result of {r.method} on {r.instance}")


def instance_html(
    inst: Any, extra: Mapping[str, Any] | None = None, *, caption: str | None = None
) -> str:
    """An instance's fields (arrays by shape, long lists shortened), then ``extra`` facts
    (``inst`` None: the facts alone)."""
    rows = []
    if dataclasses.is_dataclass(inst):
        for f in dataclasses.fields(inst):
            if f.name.startswith("_") or not f.repr:
                continue
            v = getattr(inst, f.name, None)
            if v is None or (isinstance(v, (str, Mapping, tuple, list)) and not v):
                continue
            rows.append([f.name, fmt(v)])
    for k, v in (extra or {}).items():
        rows.append([k, fmt(v)])
    if caption is None:
        name = getattr(inst, "name", "")
        caption = f"{getattr(inst, 'problem', type(inst).__name__)} instance {name}".strip()
    return html_table(rows, ("field", "value"), caption=caption)


def instance_repr_html(self: Any) -> str:
    """``_repr_html_`` for an instance dataclass (assign it in the class body)."""
    return instance_html(self)


# ------------------------------------------------------------------ docstrings as Markdown
_ROLE = re.compile(r":(?:math):`([^`]*)`")
_REF = re.compile(r":(?:func|class|meth|attr|mod|data|obj):`~?([^`]*)`")


def rst_to_markdown(text: str) -> str:
    r"""The reStructuredText of mobopt's formulation docstrings as Markdown for Jupyter:
    ``.. math::`` blocks become ``$$ ... $$`` display math, ``:math:`x``` becomes ``$x$``,
    cross-references become code, ``Notes`` / ``References`` headings become bold lines."""
    lines = text.splitlines()
    out: list[str] = []
    i = 0
    while i < len(lines):
        line = lines[i]
        m = re.match(r"^(\s*)\.\. math::\s*(.*)$", line)
        if m:
            indent = len(m.group(1))
            body = [m.group(2)] if m.group(2).strip() else []
            i += 1
            while i < len(lines) and (
                not lines[i].strip() or len(lines[i]) - len(lines[i].lstrip()) > indent
            ):
                body.append(lines[i].strip())
                i += 1
            math_text = "\n".join(b for b in body if b).strip()
            out += ["", "$$", math_text, "$$", ""]
            continue
        if (
            i + 1 < len(lines)
            and line.strip()
            and re.fullmatch(r"-{3,}|={3,}", lines[i + 1].strip())
            and len(lines[i + 1].strip()) >= len(line.strip())
        ):
            out += ["", f"**{line.strip()}**", ""]
            i += 2
            continue
        line = _ROLE.sub(lambda mm: f"${mm.group(1).strip()}$", line)
        line = _REF.sub(lambda mm: f"`{mm.group(1)}`", line)
        line = re.sub(r"``([^`]+)``", r"`\1`", line)
        line = re.sub(r"^\.\. \[(\w+)\]", r"[\1]", line)
        out.append(line)
        i += 1
    return re.sub(r"\n{3,}", "\n\n", "\n".join(out)).strip() + "\n"
