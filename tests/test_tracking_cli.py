"""Sink tracking from the command line: solve, simulate, plot, generate, and bad input (exit 2
naming the field)."""

import json

import pytest
import yaml

from mobopt import api
from mobopt.cli import main
from mobopt.instances.schema import BUNDLED_DIR, read_yaml


@pytest.mark.solver
def test_solve_and_exact(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["solve", "tracking-small", "--json", "r.json"]) == 0
    res = json.loads((tmp_path / "r.json").read_text())
    assert res["method"] == "rekf" and res["status"] == "feasible" and res["verified"]
    assert res["bound"] is None and 0 < res["objective"] < 0.2
    assert len(res["solution"]["estimates"]) == 41
    assert main(["solve", "tracking-small", "--method", "exact", "--json", "e.json"]) == 0
    ex = json.loads((tmp_path / "e.json").read_text())
    assert ex["method"] == "exact" and ex["bound"] == 0.0 and ex["status"] == "feasible"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["e.json", "r.json"]


@pytest.mark.solver
def test_simulate_reports_both_domains(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["simulate", "tracking-small", "--trials", "2", "--json", "s.json"]) == 0
    out = capsys.readouterr().out
    assert "mean prediction error" in out and "coverage" in out
    rep = json.loads((tmp_path / "s.json").read_text())
    s = rep["summary"]
    for key in ("estimation_error", "prediction_error", "required_nodes", "full_detection_nodes"):
        assert set(s[key]) == {"physical", "tpm"}
    det = s["detection_probability"]
    assert det["physical"] == sorted(det["physical"]) and det["physical"][-1] == 1.0
    assert rep["trials"] == 2 and "text" not in rep


@pytest.mark.solver
def test_plot_and_generate(tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    monkeypatch.chdir(tmp_path)
    assert main(["plot", "tracking-small", "-o", "t.png"]) == 0
    assert (tmp_path / "t.png").stat().st_size > 10_000
    assert (
        main(
            [
                "generate",
                "tracking",
                "--seed",
                "3",
                "--rows",
                "10",
                "--cols",
                "10",
                "--width",
                "12",
                "--height",
                "12",
                "--duration",
                "20",
                "-o",
                "g.yaml",
            ]
        )
        == 0
    )
    inst = api.load(tmp_path / "g.yaml")
    assert inst.n == 100 and inst.motion["model"] == "random" and len(inst.anchors) == 5


@pytest.mark.unit
@pytest.mark.parametrize(
    "change,field",
    [
        ({"epsilon": -1.0}, "epsilon"),
        ({"sensing": {"d0": 1.0, "a": 1.0}}, "sensing.a"),
        ({"horizon": 0}, "horizon"),
        ({"radio_range": 0.6}, "anchors"),
    ],
)
def test_bad_input_exits_2_naming_the_field(change, field, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    doc = read_yaml(BUNDLED_DIR / "tracking-small.yaml")
    doc.update(change)
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump(doc))
    assert main(["solve", "bad.yaml"]) == 2
    err = capsys.readouterr().err
    assert f"field '{field}'" in err and "Traceback" not in err
