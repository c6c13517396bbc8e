"""Target selection end to end through the command line."""

import json

import pytest

from mobopt.cli import main
from mobopt.instances.schema import BUNDLED_DIR


@pytest.mark.unit
@pytest.mark.parametrize(
    "edit,field",
    [
        (
            ("arrival: {mean: 35.0, std: 20.0}", "arrival: {mean: 35.0, std: -20.0}"),
            "candidates[0].arrival.std",
        ),
        (("alpha: 0.99", "alpha: 1.5"), "alpha"),
        (("beta: 1.0", "beta: 1.0\nbogus_key: 3"), "bogus_key"),
    ],
)
def test_bad_input_exits_2_naming_the_field_and_writes_nothing(tmp_path, capsys, edit, field):
    text = (BUNDLED_DIR / "target-selection-small.yaml").read_text()
    old, new = edit
    assert old in text
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace(old, new, 1))
    out = tmp_path / "r.json"
    code = main(["solve", str(bad), "--json", str(out)])
    err = capsys.readouterr().err
    assert code == 2
    assert f"field '{field}'" in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert not out.exists()


@pytest.mark.solver
def test_generate_solve_simulate_plot_export(tmp_path, capsys):
    inst = tmp_path / "g.yaml"
    assert (
        main(["generate", "target-selection", "--seed", "5", "--stops", "20", "-o", str(inst)]) == 0
    )
    res = tmp_path / "r.json"
    assert main(["compare", str(inst), "--json", str(res)]) == 0
    data = json.loads(res.read_text())
    assert [d["method"] for d in data] == ["exact", "greedy", "umdpc", "stash", "stash-bus"]
    for d in data:
        if d["solution"] is not None:
            assert set(d["solution"]) == {"selected", "probability"}
            assert 0.0 <= d["solution"]["probability"] <= 1.0
    sim = tmp_path / "sim.json"
    assert (
        main(
            [
                "simulate",
                str(inst),
                "--result",
                str(res),
                "--trials",
                "2000",
                "--seed",
                "3",
                "--json",
                str(sim),
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "RSD sim" in out
    report = json.loads(sim.read_text())
    assert "text" not in report and report["trials"] == 2000
    png = tmp_path / "p.png"
    assert main(["plot", str(inst), "--result", str(res), "-o", str(png)]) == 0
    assert png.stat().st_size > 10_000
    lp = tmp_path / "m.lp"
    assert main(["export", str(inst), "--lp", str(lp)]) == 0
    assert "reliability" in lp.read_text()
    assert main(["show", str(inst), "--formulation"]) == 0
    assert "(reliability)" in capsys.readouterr().out
