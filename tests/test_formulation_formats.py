"""Formulations as text, Markdown and LaTeX; the compare page typesets them with bundled KaTeX."""

from __future__ import annotations

import re

import pytest

from mobopt import api
from mobopt.cli import main
from mobopt.core.display import formulation_only

pytestmark = pytest.mark.unit


@pytest.fixture(scope="module")
def form():
    return api.formulation_display(api.load("atsp-ftv33"))


def test_only_the_model_is_kept(form):
    text = str(form)
    assert "Parameters\n----------" not in text and "Returns\n-------" not in text
    assert "References" in text and "Dantzig" in text
    doc = "Model.\n\nParameters\n----------\nx : int\n    a value\n\nNotes\n-----\nkept\n"
    assert formulation_only(doc) == "Model.\n\nNotes\n-----\nkept"


def test_markdown_and_latex(form):
    md = form.markdown()
    assert ".. math::" not in md and ":math:" not in md and md.count("$$") % 2 == 0
    assert "$$" in md and "### `mobopt.models.atsp.build_atsp_dfj`" in md
    tex = form.latex()
    assert ":math:" not in tex and ".. math::" not in tex
    assert tex.count("\\[") == tex.count("\\]") > 0
    assert tex.count("\\begin{aligned}") == tex.count("\\end{aligned}") > 0
    # every unescaped brace is matched (the escaped text braces are \{ \})
    depth = 0
    for c in re.sub(r"\\[{}]", "", tex):
        depth += (c == "{") - (c == "}")
        assert depth >= 0
    assert depth == 0
    assert "\\_" in tex  # identifiers in text are escaped (build\_atsp\_dfj)


def test_cli_show_formats(capsys):
    assert main(["show", "atsp-tiny6", "--formulation", "--latex"]) == 0
    assert "\\begin{aligned}" in capsys.readouterr().out
    assert main(["show", "atsp-tiny6", "--markdown"]) == 0
    assert "$$" in capsys.readouterr().out


def test_compare_page_typesets_with_bundled_katex():
    from mobopt.compare_page import formulation_html
    from mobopt.core.typeset import KATEX_DIR, katex_head

    head = katex_head()
    assert "renderMathInElement" in head and "url(fonts/" not in head
    assert head.count("data:font/woff2;base64,") == len(list((KATEX_DIR / "fonts").glob("*.woff2")))
    assert (KATEX_DIR / "LICENSE").read_text().startswith("The MIT License")
    body = formulation_html(api.formulation_display(api.load("atsp-tiny6")).parts)
    assert '<div class="math display">\\[' in body and '<span class="math">\\(' in body
    assert "<pre" not in body
