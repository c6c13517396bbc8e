"""HiGHS's log (``--log FILE``) and the live incumbent / bound / gap of an exact solve."""

from __future__ import annotations

import io

import pytest

from mobopt import api
from mobopt.cli import main
from mobopt.problems import load_instance
from mobopt.solvers.highs import watching


def _run(capsys, argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.solver
def test_log_file_keeps_highs_log_of_every_method(tmp_path, capsys):
    log = tmp_path / "solve.log"
    code, _, err = _run(capsys, ["solve", "cover-scp41-gamma90", "--log", log])
    assert code == 0, err
    text = log.read_text()
    assert "==== mobopt: method exact (1/1)" in text and "MIP has" in text
    # compare appends: one header per method, HiGHS's lines under the exact ones
    code, _, err = _run(
        capsys, ["compare", "atsp-br17", "--methods", "exact,mtz,fgm", "--log", log]
    )
    assert code == 0, err
    text = log.read_text()
    for i, name in enumerate(("exact", "mtz", "fgm")):
        assert f"==== mobopt: method {name} ({i + 1}/3)" in text
    mtz_part = text.split("method mtz")[1].split("method fgm")[0]
    assert "MIP has" in mtz_part  # the Pyomo path logs too
    assert text.count("==== mobopt: method exact") == 2


@pytest.mark.unit
def test_bad_log_path_is_refused_before_any_method(tmp_path, capsys):
    (tmp_path / "afile").write_text("x")
    code, _, err = _run(capsys, ["compare", "atsp-br17", "--log", tmp_path / "afile" / "x.log"])
    assert code == 2 and "--log" in err and "[1/" not in err


@pytest.mark.solver
def test_progress_reports_valid_incumbents_and_bounds():
    """While a MIP runs, the progress callback sees HiGHS's incumbent and bound: every bound is a
    valid lower bound (set cover minimises), every incumbent at least the final objective."""
    inst = load_instance("cover-scpa1")
    seen: list[dict] = []
    log = io.StringIO()
    with watching(log=log, progress=seen.append, every=0.0):
        r = api.solve(inst, "exact", time_limit=1.5)
    assert r.objective is not None and r.bound is not None
    with_both = [p for p in seen if p["incumbent"] is not None and p["bound"] is not None]
    assert with_both, "no progress with an incumbent and a bound"
    for p in with_both:
        assert p["bound"] <= p["incumbent"] + 1e-6
        assert p["bound"] <= r.objective + 1e-6 and p["incumbent"] >= r.objective - 1e-6
        assert p["gap"] is None or p["gap"] >= -1e-9
    assert "MIP has" in log.getvalue()
    # outside the block nothing is attached any more
    seen.clear()
    api.solve(inst, "exact", time_limit=0.3)
    assert seen == []
