"""The bundled instance list: ``mobopt instances``, ``api.instances()``, did-you-mean."""

from __future__ import annotations

import json

import pytest

from mobopt import api
from mobopt.cli import main
from mobopt.core.errors import InstanceError
from mobopt.instances.schema import BUNDLED_DIR

pytestmark = pytest.mark.unit


def test_every_bundled_yaml_is_listed_with_its_problem():
    rows = api.instances()
    names = {r["name"] for r in rows}
    assert names == {p.stem for p in BUNDLED_DIR.glob("*.yaml")}
    for r in rows:
        assert r["problem"] and r["size"] and r["shows"]


@pytest.mark.parametrize(
    "name,size_part",
    [("svpp-thesis20", "n = 20"), ("atsp-br17", "n = 17"), ("kdd-campolide", "k = 16")],
)
def test_listed_size_matches_the_loaded_instance(name, size_part):
    row = next(r for r in api.instances() if r["name"] == name)
    assert size_part in row["size"]
    inst = api.load(name)
    assert inst.problem == row["problem"]
    if hasattr(inst, "n"):
        assert f"n = {inst.n}" in row["size"]


def test_filter_by_problem_and_alias():
    svpp = api.instances("svpp")
    assert svpp and {r["problem"] for r in svpp} == {"svpp"}
    assert api.instances("l1") == api.instances("l1-recovery")
    with pytest.raises(InstanceError, match="did you mean 'svpp'"):
        api.instances("svp")


def test_cli_instances_and_did_you_mean(tmp_path, capsys):
    out = tmp_path / "list.json"
    assert main(["instances", "atsp", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "atsp-ftv33" in text and "svpp" not in text
    assert {r["problem"] for r in json.loads(out.read_text())} == {"atsp"}
    assert main(["show", "kdd-campolid"]) == 2
    err = capsys.readouterr().err
    assert "did you mean 'kdd-campolide'" in err and len(err.strip().splitlines()) == 1
