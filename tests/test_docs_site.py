"""The documentation site builds with warnings as errors (``mkdocs build --strict``), offline.

Slow (about 10 s of CPU: the API reference is read from the sources by mkdocstrings), so it runs
with ``python -m pytest -m slow tests/test_docs_site.py``; it needs the ``docs`` extra.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.slow


def test_site_builds_strict_and_offline(tmp_path):
    pytest.importorskip("mkdocs")
    pytest.importorskip("mkdocstrings")
    site = tmp_path / "site"
    run = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "-d", str(site)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert run.returncode == 0, run.stderr[-3000:]
    assert "WARNING" not in run.stderr
    pages = {p.relative_to(site).as_posix() for p in site.rglob("*.html")}
    for page in (
        "index.html",
        "contract.html",
        "problems/drones.html",
        "benchmarks/index.html",  # README.md becomes the folder index
        "reference/api.html",
        *(f"notebooks/{nb.stem}.html" for nb in (ROOT / "examples").glob("*.ipynb")),
    ):
        assert page in pages, page
    api = (site / "reference" / "api.html").read_text()
    assert "compare" in api and ":func:" not in api and ":class:" not in api
    assert (site / "assets" / "katex" / "LICENSE").exists()
    assert "arithmatex" in (site / "problems" / "cluster-radius.html").read_text()
    for page in pages:  # nothing is fetched from the network: scripts and styles are local
        text = (site / page).read_text()
        assert not re.search(r'<(?:script|link)[^>]+(?:src|href)="https?://', text), page
