"""Jupyter display: instances, results and comparisons as HTML tables, formulations as Markdown math."""

import re

import pytest

from mobopt import api
from mobopt.core.display import rst_to_markdown
from mobopt.core.results import Result, Results, Status, Stop


def _result(method="greedy", objective=9.5, bound=10.0):
    return Result(
        "kdd",
        "tiny",
        method,
        Status.FEASIBLE,
        Stop.COMPLETED,
        objective,
        bound,
        {"sites": [1, 2]},
        0.01,
        verified=True,
        metrics={"served_ratio": 0.5},
        message="a <b>message</b>",
    )


@pytest.mark.unit
def test_result_and_results_show_as_html_tables():
    r = _result()
    page = r._repr_html_()
    assert (
        page.startswith("<table") and "<caption" in page and "greedy" in page and "5.26 %" in page
    )
    assert "&lt;b&gt;message&lt;/b&gt;" in page and "<b>" not in page  # escaped
    rows = Results([_result("exact", 10.0, 10.0), r])
    table = rows._repr_html_()
    assert table.count("<tr>") == 3 and "exact" in table and "greedy" in table
    assert isinstance(rows, list) and rows[1] is r  # still a plain list otherwise


@pytest.mark.unit
def test_instances_show_as_html_tables():
    drones = api.load("kdd-campolide")
    page = drones._repr_html_()
    assert "<table" in page and "kdd-campolide" in page and "street points" in page
    assert "coverage" not in drones.__dict__  # showing it computes no derived data
    for name in ("atsp-tiny6", "l1-tiny-dct"):
        page = api.load(name)._repr_html_()
        assert page.startswith("<table") and name.split("-")[-1] in page


@pytest.mark.unit
def test_compare_returns_a_displayable_list():
    out = api.compare(api.load("kdd-greedy-trap"), ["greedy", "random"])
    assert isinstance(out, Results) and "greedy" in out._repr_html_()


@pytest.mark.unit
def test_formulation_renders_as_markdown_math_and_str_stays_text():
    inst = api.load("kdd-campolide")
    f = api.formulation_display(inst)
    assert str(f) == api.formulation(inst) and isinstance(api.formulation(inst), str)
    md = f._repr_markdown_()
    assert "$$" in md and ".. math::" not in md and ":math:" not in md
    assert re.search(r"\$[^$\n]+\$", md)  # inline math
    assert "**Notes**" in md


@pytest.mark.unit
def test_rst_to_markdown_blocks_roles_and_references():
    text = (
        "Intro :math:`x_i` and :func:`~mobopt.a.b` and ``code``.\n\n.. math::\n\n   a = b\n   c = d\n\n"
        "After.\n\nNotes\n-----\nSee [1]_.\n\n.. [1] A paper."
    )
    md = rst_to_markdown(text)
    assert "$x_i$" in md and "`mobopt.a.b`" in md and "`code`" in md
    assert "$$\na = b\nc = d\n$$" in md and "**Notes**" in md and "[1] A paper." in md
