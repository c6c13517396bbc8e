"""The bundled instances, listed without loading them: name, problem, size and what each shows.

``mobopt instances [PROBLEM]`` and :func:`mobopt.api.instances` print this list. Each entry is
read from the instance file alone (its ``problem`` and ``description`` keys, and the lengths of
its data lists), so listing every bundled instance reads a few small YAML files and imports no
problem declaration, model or solver.
"""

from __future__ import annotations

import difflib
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mobopt.instances.schema import BUNDLED_DIR

__all__ = ["BundledInstance", "bundled_instances", "bundled_names", "suggest_bundled"]


@dataclass(frozen=True)
class BundledInstance:
    """One bundled instance: ``name`` (what ``mobopt solve NAME`` takes), ``problem`` id,
    ``size`` in words (``n = 20``, ``250 nodes``), ``shows`` (the first sentence of its
    description) and ``file`` (its path inside the installed package)."""

    name: str
    problem: str
    size: str
    shows: str
    file: str

    def as_dict(self) -> dict[str, str]:
        return {
            "name": self.name,
            "problem": self.problem,
            "size": self.size,
            "shows": self.shows,
            "file": self.file,
        }


def bundled_names() -> list[str]:
    """The names of every bundled instance (sorted), from the file names alone."""
    return sorted(p.stem for p in BUNDLED_DIR.glob("*.yaml"))


def suggest_bundled(name: str | os.PathLike) -> str | None:
    """The bundled instance name closest to ``name`` (a misspelling), or ``None``."""
    stem = Path(name).name
    stem = stem[:-5] if stem.endswith(".yaml") else stem
    hint = difflib.get_close_matches(stem, bundled_names(), n=1, cutoff=0.6)
    return hint[0] if hint else None


def _count_in_file(path: Path, what: str) -> int | None:
    """A size read from a bundled data file: a TSPLIB ``DIMENSION``, an OR-Library header's
    rows and columns, the ``<node`` elements of a GraphML street graph."""
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError:
        return None
    if what == "tsplib":
        m = re.search(r"DIMENSION\s*:?\s*(\d+)", text)
        return int(m.group(1)) if m else None
    if what == "graphml":
        return text.count("<node ")
    return None


def _size(doc: dict[str, Any], base: Path) -> str:
    parts: list[str] = []

    def count(key: str, label: str) -> None:
        v = doc.get(key)
        if isinstance(v, list):
            parts.append(label.format(len(v)))
        elif isinstance(v, bool):
            return
        elif isinstance(v, int):
            parts.append(label.format(v))
        elif isinstance(v, dict):
            if "rows" in v and "cols" in v:
                parts.append(label.format(f"{v['rows']} x {v['cols']}"))
            elif "count" in v:
                parts.append(label.format(v["count"]))

    count("sensors", "n = {}")
    count("matrix", "n = {}")
    if isinstance(doc.get("tsplib"), str):
        dim = _count_in_file(base / doc["tsplib"], "tsplib")
        if dim is not None:
            parts.append(f"n = {dim}")
    if isinstance(doc.get("orlib"), str):
        try:
            head = (base / doc["orlib"]).read_text(encoding="utf-8").split()[:2]
            parts.append(f"{int(head[0])} rows x {int(head[1])} columns")
        except (OSError, ValueError, IndexError):
            pass
    count("columns", "{} columns")
    count("candidates", "{} candidate stops")
    count("agents", "{} threat agents")
    count("nodes", "{} nodes")
    count("generate", "{} nodes")
    graph = doc.get("street_graph")
    if isinstance(graph, dict):
        if isinstance(graph.get("nodes"), list):
            parts.append(f"{len(graph['nodes'])} street points")
        elif isinstance(graph.get("file"), str):
            pts = _count_in_file(base / graph["file"], "graphml")
            parts.append(f"{pts} street points" if pts else Path(graph["file"]).stem)
    count("measurements", "M = {}")
    count("k", "k = {}")
    if isinstance(doc.get("gamma"), float):
        parts.append(f"gamma = {doc['gamma']:g}")
    return ", ".join(parts) if parts else "-"


def _shows(doc: dict[str, Any], path: Path) -> str:
    """The first sentence of the description (or of the file's leading comment), shortened."""
    text = " ".join(str(doc.get("description") or "").split())
    if not text:
        try:
            lines = path.read_text(encoding="utf-8").splitlines()
        except OSError:
            lines = []
        comment = []
        for line in lines:
            if not line.startswith("#"):
                break
            comment.append(line.lstrip("#").strip())
        text = " ".join(" ".join(comment).split())
    if not text:
        return "-"
    m = re.match(r"(.+?)\.\s+(?=[A-Z])", text)
    first = m.group(1) if m else text.rstrip(".")
    if len(first) > 120:
        first = first[:117].rsplit(" ", 1)[0] + " ..."
    return first


def bundled_instances(problem: str | None = None) -> list[BundledInstance]:
    """Every bundled instance (of ``problem``, an id, when given), sorted by problem then name."""
    from mobopt.instances.schema import read_yaml

    out = []
    for path in sorted(BUNDLED_DIR.glob("*.yaml")):
        doc = read_yaml(path)
        if not isinstance(doc, dict) or not isinstance(doc.get("problem"), str):
            continue
        if problem is not None and doc["problem"] != problem:
            continue
        out.append(
            BundledInstance(
                name=path.stem,
                problem=doc["problem"],
                size=_size(doc, path.parent),
                shows=_shows(doc, path),
                file=str(path),
            )
        )
    return sorted(out, key=lambda b: (b.problem, b.name))
