"""Binary companion files (.npz) of drone instances: round trip, thresholds, bad arrays."""

import io
import zipfile

import numpy as np
import pytest
import yaml

from mobopt.cli import main
from mobopt.instances.binary import BINARY_THRESHOLD, npz_bytes
from mobopt.problems import dump_instance, generate, instance_to_dict, load_instance


def same_instance(a, b):
    ga, gb = a.graph, b.graph
    assert ga.node_ids == gb.node_ids
    for name in ("xy", "edges", "lengths", "ue"):
        x, y = getattr(ga, name), getattr(gb, name)
        assert x.shape == y.shape and x.dtype == y.dtype and np.array_equal(x, y), name
    da, db = instance_to_dict(a), instance_to_dict(b)
    da.pop("street_graph"), db.pop("street_graph")
    assert da == db


def grid_doc(rows=6, cols=7, slots=1):
    return generate("kdd", seed=3, family="grid", rows=rows, cols=cols, k=3, slots=slots)


@pytest.mark.unit
@pytest.mark.parametrize("slots", [1, 3])
def test_yaml_and_npz_round_trip_to_the_same_instance(tmp_path, slots):
    doc = grid_doc(slots=slots)
    assert dump_instance(doc, tmp_path / "plain.yaml", binary="yaml") == [
        str(tmp_path / "plain.yaml")
    ]
    written = dump_instance(doc, tmp_path / "bin.yaml", binary="npz")
    assert written == [str(tmp_path / "bin.yaml"), str(tmp_path / "bin.npz")]
    text = (tmp_path / "bin.yaml").read_text()
    assert yaml.safe_load(text)["street_graph"] == {"npz": "bin.npz"}
    plain, binary = load_instance(tmp_path / "plain.yaml"), load_instance(tmp_path / "bin.yaml")
    same_instance(plain, binary)
    # the npz-backed instance writes its reference back, and the same again
    again = instance_to_dict(binary)
    assert again["street_graph"] == {"npz": "bin.npz"}
    dump_instance(binary, tmp_path / "bin2.yaml")
    same_instance(plain, load_instance(tmp_path / "bin2.yaml"))


@pytest.mark.unit
def test_string_ids_and_auto_threshold(tmp_path):
    doc = {
        "problem": "kdd",
        "name": "s",
        "k": 1,
        "beta": 5.0,
        "coverage_radius": 10.0,
        "street_graph": {
            "nodes": [{"id": f"n{i}", "x": float(i), "y": 0.0, "ue": 1.0} for i in range(4)],
            "edges": [{"u": f"n{i}", "v": f"n{i + 1}", "length": 1.5} for i in range(3)],
        },
    }
    assert len(dump_instance(doc, tmp_path / "auto.yaml")) == 1  # small: auto stays YAML
    dump_instance(doc, tmp_path / "s.yaml", binary="npz")
    same_instance(load_instance(tmp_path / "auto.yaml"), load_instance(tmp_path / "s.yaml"))
    mixed = {
        **doc,
        "street_graph": {
            **doc["street_graph"],
            "nodes": [*doc["street_graph"]["nodes"][:3], {"id": 3, "x": 3.0, "y": 0.0}],
        },
    }
    mixed["street_graph"]["edges"] = [{"u": "n0", "v": 3, "length": 1.0}]
    with pytest.raises(Exception, match="cannot be stored in an npz"):
        dump_instance(mixed, tmp_path / "m.yaml", binary="npz")


@pytest.mark.unit
def test_large_generated_graph_goes_to_npz(tmp_path):
    side = int(np.ceil(np.sqrt(BINARY_THRESHOLD)))
    doc = generate("kdd", seed=1, family="grid", rows=side, cols=side, k=5)
    assert set(doc["street_graph"]) == {"arrays"}
    assert (
        main(
            [
                "generate",
                "kdd",
                "--family",
                "grid",
                "--rows",
                str(side),
                "--cols",
                str(side),
                "--k",
                "5",
                "--seed",
                "1",
                "-o",
                str(tmp_path / "big.yaml"),
            ]
        )
        == 0
    )
    assert (tmp_path / "big.npz").is_file()
    assert (
        main(
            [
                "generate",
                "kdd",
                "--family",
                "grid",
                "--rows",
                "8",
                "--cols",
                "8",
                "--k",
                "2",
                "--seed",
                "1",
                "--format",
                "npz",
                "-o",
                str(tmp_path / "small.yaml"),
            ]
        )
        == 0
    )
    assert (tmp_path / "small.npz").is_file()
    assert (
        main(
            [
                "generate",
                "kdd",
                "--family",
                "grid",
                "--rows",
                "8",
                "--cols",
                "8",
                "--k",
                "2",
                "--seed",
                "1",
                "--format",
                "yaml",
                "-o",
                str(tmp_path / "plain.yaml"),
            ]
        )
        == 0
    )
    assert not (tmp_path / "plain.npz").exists()
    same_instance(load_instance(tmp_path / "small.yaml"), load_instance(tmp_path / "plain.yaml"))
    big = load_instance(tmp_path / "big.yaml")
    assert big.graph.n == side * side


def _arrays(tmp_path):
    dump_instance(grid_doc(), tmp_path / "g.yaml", binary="npz")
    with np.load(tmp_path / "g.npz", allow_pickle=False) as z:
        return {k: z[k] for k in z.files if k not in ("format", "version")}


def _bad(arrays, name, value):
    out = dict(arrays)
    if value is None:
        out.pop(name)
    else:
        out[name] = value
    return out


BAD = [
    ("edges", lambda a: a["edges"][:, :1], "street_graph.npz.edges", "expected (m, 2)"),
    ("edges", lambda a: a["edges"].astype(float), "street_graph.npz.edges", "integer"),
    (
        "edges",
        lambda a: np.vstack([a["edges"], [[0, 10_000]]]),
        "street_graph.npz.edges",
        "outside",
    ),
    ("lengths", lambda a: -a["lengths"], "street_graph.npz.lengths", "must be > 0"),
    ("lengths", lambda a: a["lengths"][:-1], "street_graph.npz.lengths", "shape"),
    ("xy", lambda a: a["xy"].ravel(), "street_graph.npz.xy", "shape"),
    (
        "xy",
        lambda a: np.where(np.arange(a["xy"].size).reshape(a["xy"].shape) == 3, np.nan, a["xy"]),
        "street_graph.npz.xy",
        "not finite",
    ),
    ("ue", lambda a: -a["ue"] - 1, "street_graph.npz.ue", "negative"),
    ("ue", lambda a: a["ue"][:-2], "street_graph.npz.ue", "shape"),
    ("node_ids", lambda a: np.zeros_like(a["node_ids"]), "street_graph.npz.node_ids", "duplicate"),
    (
        "node_ids",
        lambda a: a["node_ids"].astype(float),
        "street_graph.npz.node_ids",
        "integers or strings",
    ),
    ("ue", lambda a: None, "street_graph.npz.ue", "missing"),
]


@pytest.mark.unit
@pytest.mark.parametrize("name, change, field, text", BAD, ids=[f"{b[0]}-{b[3]}" for b in BAD])
def test_bad_array_exits_2_naming_the_field(tmp_path, capsys, name, change, field, text):
    arrays = _arrays(tmp_path)
    buf = io.BytesIO()
    bad = _bad(arrays, name, change(arrays))
    np.savez(buf, format=np.array("mobopt-street-graph"), version=np.array(1), **bad)
    (tmp_path / "g.npz").write_bytes(buf.getvalue())
    out = tmp_path / "r.json"
    assert main(["solve", str(tmp_path / "g.yaml"), "--method", "greedy", "--json", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert f"field '{field}'" in err and text in err and "g.npz" in err and "g.yaml" in err, err
    assert len(err.splitlines()) == 1 and not out.exists()


@pytest.mark.unit
def test_corrupt_missing_or_foreign_npz_exits_2(tmp_path, capsys):
    dump_instance(grid_doc(), tmp_path / "g.yaml", binary="npz")
    data = (tmp_path / "g.npz").read_bytes()
    cases = {
        "truncated": data[: len(data) // 2],
        "not a zip": b"hello, this is not an npz file",
        "foreign": _foreign_npz(),
        "pickled": _pickled_npz(),
    }
    for label, content in cases.items():
        (tmp_path / "g.npz").write_bytes(content)
        assert main(["show", str(tmp_path / "g.yaml")]) == 2, label
        err = capsys.readouterr().err
        assert "field 'street_graph.npz" in err and "g.npz" in err, (label, err)
    (tmp_path / "g.npz").unlink()
    assert main(["show", str(tmp_path / "g.yaml")]) == 2
    assert "npz file not found" in capsys.readouterr().err


def _foreign_npz():
    buf = io.BytesIO()
    np.savez(buf, a=np.arange(3))
    return buf.getvalue()


def _pickled_npz():
    buf = io.BytesIO()
    arrays = {
        "node_ids": np.array([object()], dtype=object),
        "xy": np.zeros((1, 2)),
        "edges": np.zeros((0, 2), dtype=np.int64),
        "lengths": np.zeros(0),
        "ue": np.zeros(1),
    }
    np.savez(buf, format=np.array("mobopt-street-graph"), version=np.array(1), **arrays)
    return buf.getvalue()


@pytest.mark.unit
def test_write_is_all_or_nothing(tmp_path):
    (tmp_path / "g.npz").mkdir()  # the companion name is taken by a folder: nothing is written
    with pytest.raises(Exception):
        dump_instance(grid_doc(), tmp_path / "g.yaml", binary="npz")
    assert not (tmp_path / "g.yaml").exists()
    assert zipfile.is_zipfile(io.BytesIO(npz_bytes(_arrays(tmp_path / "g.npz"))))


@pytest.mark.unit
def test_in_memory_arrays_write_either_way(tmp_path, monkeypatch):
    from mobopt.instances import binary
    from mobopt.problems import instance_from_dict

    monkeypatch.setattr(binary, "BINARY_THRESHOLD", 30)
    doc = grid_doc()  # 42 street points: above the lowered threshold, so the graph comes as arrays
    assert set(doc["street_graph"]) == {"arrays"}
    direct = instance_from_dict(doc)
    assert dump_instance(doc, tmp_path / "inline.yaml", binary="yaml") == [
        str(tmp_path / "inline.yaml")
    ]
    assert "nodes" in yaml.safe_load((tmp_path / "inline.yaml").read_text())["street_graph"]
    assert len(dump_instance(doc, tmp_path / "auto.yaml")) == 2
    for name in ("inline.yaml", "auto.yaml"):
        same_instance(direct, load_instance(tmp_path / name))
    bad = {
        **doc,
        "street_graph": {"arrays": {**doc["street_graph"]["arrays"], "extra": np.zeros(3)}},
    }
    with pytest.raises(Exception, match="street_graph.arrays.extra"):
        instance_from_dict(bad)
