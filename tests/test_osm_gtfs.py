"""Street graphs from OpenStreetMap and bus networks from GTFS, against the raw files.

The OSM oracle builds the street graph straight from the XML (every segment of every highway
way, great-circle length) with no osmnx, and checks that every graph distance between the
generated instance's nodes is the same. The GTFS checks are worked by hand from the bundled feed
(its stop_times.txt and frequencies.txt are quoted in the comments).
"""

import bz2
import csv
import itertools
import math
import shutil
import xml.etree.ElementTree as ET
import zipfile

import networkx as nx
import numpy as np
import pytest
import yaml

from mobopt import api
from mobopt.cli import main
from mobopt.core.errors import InputError
from mobopt.core.results import Status

pytest.importorskip("osmnx")

from mobopt.instances import gtfs, osm  # noqa: E402

pytestmark = pytest.mark.solver

EXTRACT = osm.OSM_DIR / "west-oakland.osm.bz2"
FEED = gtfs.GTFS_DIR / "sample-feed.zip"


def _haversine(lon1, lat1, lon2, lat2, r=6_371_009.0):
    p1, p2 = math.radians(lat1), math.radians(lat2)
    dphi, dl = p2 - p1, math.radians(lon2 - lon1)
    a = math.sin(dphi / 2) ** 2 + math.cos(p1) * math.cos(p2) * math.sin(dl / 2) ** 2
    return 2 * r * math.asin(math.sqrt(min(1.0, a)))


def _raw_graph():
    root = ET.fromstring(bz2.decompress(EXTRACT.read_bytes()))
    at = {int(n.get("id")): (float(n.get("lon")), float(n.get("lat"))) for n in root.iter("node")}
    g = nx.Graph()
    for way in root.iter("way"):
        tags = {t.get("k"): t.get("v") for t in way.iter("tag")}
        if "highway" not in tags:
            continue
        refs = [int(nd.get("ref")) for nd in way.iter("nd")]
        for a, b in itertools.pairwise(refs):
            if a != b and a in at and b in at:
                d = _haversine(*at[a], *at[b])
                if not g.has_edge(a, b) or g[a][b]["w"] > d:
                    g.add_edge(a, b, w=d)
    return g.subgraph(max(nx.connected_components(g), key=len)).copy(), at


def _doc_graph(doc):
    sg = doc["street_graph"]
    g = nx.Graph()
    g.add_nodes_from(n["id"] for n in sg["nodes"])
    for e in sg["edges"]:
        g.add_edge(e["u"], e["v"], w=e["length"])
    return g


def _generate(tmp_path, *args, name="out.yaml"):
    out = tmp_path / name
    assert main(["generate", *args, "-o", str(out)]) == 0
    return out, yaml.safe_load(out.read_text())


# ------------------------------------------------------------------------------------------ OSM
def test_osm_distances_match_the_raw_xml(tmp_path):
    _, doc = _generate(tmp_path, "kdd", "--family", "osm", "--osm", "west-oakland", "--k", "3")
    mine = _doc_graph(doc)
    raw, _ = _raw_graph()
    assert set(mine) <= set(raw) and nx.is_connected(mine)
    d_mine = dict(nx.all_pairs_dijkstra_path_length(mine, weight="w"))
    for u in mine:
        d_raw = nx.single_source_dijkstra_path_length(raw, u, weight="w")
        for v in mine:
            assert d_mine[u][v] == pytest.approx(d_raw[v], rel=1e-6, abs=1e-3), (u, v)
    # every intersection of the raw graph (degree != 2) is a node of the simplified graph
    assert {v for v in raw if raw.degree(v) != 2} <= set(mine)


def test_osm_coordinates_are_projected_metres(tmp_path):
    _, doc = _generate(tmp_path, "sdd", "--family", "osm", "--osm", str(EXTRACT))
    raw, at = _raw_graph()
    nodes = {n["id"]: (n["x"], n["y"]) for n in doc["street_graph"]["nodes"]}
    ids = sorted(nodes)
    for a, b in itertools.combinations(ids[:12], 2):
        planar = math.dist(nodes[a], nodes[b])
        # UTM is on the ellipsoid, the great circle on a sphere: up to 0.3 % apart here
        assert planar == pytest.approx(_haversine(*at[a], *at[b]), rel=4e-3, abs=0.05)
    assert "OpenStreetMap" in doc["description"] and "ODbL" in doc["description"]


def test_osm_bbox_keeps_a_connected_part_inside(tmp_path):
    box = [-122.303, 37.806, -122.296, 37.812]
    _, doc = _generate(
        tmp_path, "mindd", "--family", "osm", "--osm", "west-oakland", "--bbox", str(box)
    )
    _, at = _raw_graph()
    ids = [n["id"] for n in doc["street_graph"]["nodes"]]
    assert 0 < len(ids) < 47 and nx.is_connected(_doc_graph(doc))
    for i in ids:
        lon, lat = at[i]
        assert box[0] <= lon <= box[2] and box[1] <= lat <= box[3]


def test_ue_points_snap_to_the_nearest_node(tmp_path):
    raw, at = _raw_graph()
    rng = np.random.default_rng(5)
    pts = np.column_stack([rng.uniform(-122.306, -122.292, 40), rng.uniform(37.806, 37.817, 40)])
    counts = rng.integers(0, 6, 40)
    path = tmp_path / "ue.csv"
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["lat", "lon", "count"])
        for (lon, lat), c in zip(pts, counts):
            w.writerow([lat, lon, int(c)])
    out, doc = _generate(
        tmp_path, "kdd", "--family", "osm", "--osm", "west-oakland", "--ue-file", str(path)
    )
    ue = {n["id"]: n["ue"] for n in doc["street_graph"]["nodes"]}
    expect = dict.fromkeys(ue, 0.0)
    for (lon, lat), c in zip(pts, counts):  # nearest by great-circle distance on lon/lat
        near = min(ue, key=lambda i: _haversine(lon, lat, *at[i]))
        expect[near] += float(c)
    assert ue == pytest.approx(expect)
    inst = api.load(out)
    a, b = api.solve(inst, solver="highs"), api.solve(inst, solver="scip", reduction="none")
    assert a.status == b.status == Status.OPTIMAL and a.objective == b.objective
    assert a.verified and b.verified


@pytest.mark.parametrize(
    "args,field",
    [
        (["--osm", "nowhere.osm"], "osm"),
        (["--osm", "west-oakland", "--bbox", "[1, 2, 3]"], "bbox"),
        (["--osm", "west-oakland", "--bbox", "[0, 0, 1, 1]"], "bbox"),
        ([], "osm"),
        (["--osm", "BADXML"], "osm"),
        (["--osm", "west-oakland", "--ue-file", "BADCSV"], "ue_file"),
    ],
)
def test_bad_osm_input_is_exit_2(tmp_path, capsys, args, field):
    (tmp_path / "bad.osm").write_text("<osm><node id='1' lat='x'/></osm")
    (tmp_path / "bad.csv").write_text("lon,lat,count\n-122.3,37.81,many\n")
    args = [
        str(tmp_path / "bad.osm")
        if a == "BADXML"
        else str(tmp_path / "bad.csv")
        if a == "BADCSV"
        else a
        for a in args
    ]
    out = tmp_path / "x.yaml"
    assert main(["generate", "kdd", "--family", "osm", *args, "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"field '{field}'" in err
    assert not out.exists()


def test_osm_options_need_family_osm(capsys, tmp_path):
    assert main(["generate", "kdd", "--bbox", "[0,0,1,1]", "-o", str(tmp_path / "x.yaml")]) == 2
    assert "only family osm" in capsys.readouterr().err


# ----------------------------------------------------------------------------------------- GTFS
def test_bundled_feed_reads():
    f = gtfs.read_feed("sample-feed")
    assert len(f.stops) == 10 and set(f.routes) == {"AB", "BFC", "STBA", "CITY", "AAMV"}
    assert f.times["CITY1"][0] == (0, 6 * 3600, 6 * 3600, "STAGECOACH")
    assert (8 * 3600, 9 * 3600 + 59 * 60 + 59, 600) in f.frequencies["CITY1"]
    assert not f.active("WE", "20240610") and f.active("WE", "20240608")  # a Monday, a Saturday
    assert not f.active("FULLW", "20070604")  # calendar_dates removes it


def test_target_selection_from_gtfs_worked_by_hand(tmp_path):
    out, doc = _generate(
        tmp_path,
        "target-selection",
        "--family",
        "gtfs",
        "--gtfs",
        "sample-feed",
        "--routes",
        "[CITY]",
        "--at",
        "08:00",
    )
    cands = {c["id"]: c for c in doc["candidates"]}
    assert set(cands) <= {"STAGECOACH", "NANAA", "NADAV", "DADAN", "EMSI"} and cands
    # DADAN: CITY2 (template EMSI 6:28, DADAN 6:35-6:37) runs every 600 s from 8:00, so a bus is
    # at DADAN 8:07-8:09; CITY1 (STAGECOACH 6:00, DADAN 6:19) only at 8:19; the 7:30 run of CITY2
    # passed DADAN at 7:37. Arrival 420 s after 08:00, dwell 120 s.
    hand = {"DADAN": (420.0, 120.0), "EMSI": (0.0, 120.0), "NADAV": (720.0, 120.0)}
    hand["NANAA"] = (300.0, 120.0)  # CITY1 8:00 run: NANAA 8:05-8:07
    for sid, (arr, dwell) in hand.items():
        if sid in cands:
            assert cands[sid]["arrival"]["mean"] == arr, sid
            assert cands[sid]["stop"]["mean"] == dwell, sid
    # STAGECOACH: CITY1 leaves 8:00:00 with no dwell in the feed: the seeded stop_mean range
    if "STAGECOACH" in cands:
        assert cands["STAGECOACH"]["arrival"]["mean"] == 0.0
        assert 10.0 <= cands["STAGECOACH"]["stop"]["mean"] <= 40.0
    (line,) = doc["lines"]
    assert line["id"] == "CITY" and line["headway"] == 600.0 and len(line["path"]) == 5
    inst = api.load(out)
    a, b = api.solve(inst, solver="highs"), api.solve(inst, solver="scip")
    assert a.status == Status.OPTIMAL and a.verified and b.verified
    assert a.objective == pytest.approx(b.objective)


def _write_feed(folder, **replace):
    with zipfile.ZipFile(FEED) as z:
        for name in z.namelist():
            (folder / name).write_bytes(z.read(name))
    for name, text in replace.items():
        path = folder / f"{name}.txt"
        if text is None:
            path.unlink()
        else:
            path.write_text(text)
    return folder


def test_cluster_protocol_follows_the_stops_without_shapes(tmp_path):
    _, doc = _generate(
        tmp_path,
        "cluster-protocol",
        "--family",
        "gtfs",
        "--gtfs",
        str(FEED),
        "--route",
        "CITY",
        "--count",
        "120",
        "--ms-range",
        "80",
    )
    f = gtfs.read_feed(str(FEED))
    stops = [f.stops[s] for s in ("STAGECOACH", "NANAA", "NADAV", "DADAN", "EMSI")]
    route = np.array(doc["route"])
    assert len(route) == 5
    for (a, b), (p, q) in zip(itertools.pairwise(stops), itertools.pairwise(route)):
        assert math.dist(p, q) == pytest.approx(
            _haversine(a["lon"], a["lat"], b["lon"], b["lat"]), rel=2e-3
        )
    assert route.min() == pytest.approx(80.0)  # the field's margin is ms_range
    assert doc["field"]["width"] == pytest.approx(route[:, 0].max() + 80.0)


def test_cluster_protocol_follows_the_shape(tmp_path):
    shape = "shape_id,shape_pt_lat,shape_pt_lon,shape_pt_sequence\n" + "\n".join(
        f"S1,{36.905 + 0.001 * k},{-116.770 + 0.0005 * (k % 3)},{k}" for k in range(8)
    )
    folder = _write_feed(tmp_path, shapes=shape)
    text = (
        (folder / "trips.txt")
        .read_text()
        .replace("CITY,FULLW,CITY1,,0,,", "CITY,FULLW,CITY1,,0,,S1")
    )
    (folder / "trips.txt").write_text(text)
    inst_doc = gtfs.cluster_protocol_document(str(folder), route="CITY", count=50)
    route = np.array(inst_doc["route"])
    assert len(route) == 8 and "shape S1" in inst_doc["description"]
    steps = np.hypot(*np.diff(route, axis=0).T)
    for k, step in enumerate(steps):
        lat1, lon1 = 36.905 + 0.001 * k, -116.770 + 0.0005 * (k % 3)
        lat2, lon2 = 36.905 + 0.001 * (k + 1), -116.770 + 0.0005 * ((k + 1) % 3)
        assert step == pytest.approx(_haversine(lon1, lat1, lon2, lat2), rel=2e-3)
    from mobopt.problems import instance_from_dict

    r = api.solve(instance_from_dict(inst_doc), solver="scip")
    assert r.verified and r.status == Status.OPTIMAL


BAD_FEEDS = [
    ({"stop_times": None}, "no stop_times.txt"),
    ({"stops": "stop_id,stop_name,stop_lat\nA,a,36.9\n"}, "lacks the column stop_lon"),
    (
        {
            "stop_times": "trip_id,arrival_time,departure_time,stop_id,stop_sequence\nCITY1,8:00:00,8:00:00,NOPE,1\n"
        },
        "unknown stop_id 'NOPE'",
    ),
    (
        {
            "stop_times": "trip_id,arrival_time,departure_time,stop_id,stop_sequence\nCITY1,8:61:00,8:62:00,EMSI,1\n"
        },
        "bad time '8:61:00'",
    ),
    (
        {
            "stop_times": "trip_id,arrival_time,departure_time,stop_id,stop_sequence\nGHOST,8:00:00,8:00:00,EMSI,1\n"
        },
        "unknown trip_id 'GHOST'",
    ),
    ({"trips": "route_id,service_id,trip_id\nNOWHERE,FULLW,CITY1\n"}, "unknown route_id 'NOWHERE'"),
]


@pytest.mark.parametrize("replace,words", BAD_FEEDS)
def test_bad_feed_is_exit_2_naming_the_file(tmp_path, capsys, replace, words):
    folder = tmp_path / "feed"
    folder.mkdir()
    _write_feed(folder, **replace)
    zpath = tmp_path / "feed.zip"
    shutil.make_archive(str(zpath)[:-4], "zip", folder)
    out = tmp_path / "x.yaml"
    argv = [
        "generate",
        "target-selection",
        "--family",
        "gtfs",
        "--gtfs",
        str(zpath),
        "-o",
        str(out),
    ]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and words in err and "gtfs" in err
    assert not out.exists()


def test_bad_gtfs_options_are_exit_2(tmp_path, capsys):
    out = str(tmp_path / "x.yaml")
    base = ["generate", "cluster-protocol", "--family", "gtfs", "--gtfs", "sample-feed"]
    assert main([*base, "--route", "NOPE", "-o", out]) == 2
    assert "unknown route 'NOPE'" in capsys.readouterr().err
    assert main(["generate", "target-selection", "--family", "gtfs", "-o", out]) == 2
    assert "--gtfs" in capsys.readouterr().err
    (tmp_path / "nz.zip").write_text("not a zip")
    assert (
        main(
            [
                "generate",
                "target-selection",
                "--family",
                "gtfs",
                "--gtfs",
                str(tmp_path / "nz.zip"),
                "-o",
                out,
            ]
        )
        == 2
    )
    assert "not a GTFS zip" in capsys.readouterr().err
    assert main(["generate", "target-selection", "--gtfs", "sample-feed", "-o", out]) == 2
    assert "only family gtfs" in capsys.readouterr().err
    with pytest.raises(InputError, match="H:MM:SS"):
        gtfs.parse_time("25:5:00")
    assert gtfs.parse_time("25:05:00") == 25 * 3600 + 300


def test_gtfs_date_and_bbox_filter_the_trips(tmp_path, capsys):
    # AAMV runs on the WE service (Saturday and Sunday): AAMV1 leaves BEATTY_AIRPORT at 8:00
    base = ["generate", "target-selection", "--family", "gtfs", "--gtfs", "sample-feed"]
    base += ["--routes", "[AAMV]", "--at", "07:30", "--bbox", "[-116.8, 36.85, -116.77, 36.88]"]
    out = tmp_path / "ts.yaml"
    assert main([*base, "--date", "20240610", "-o", str(out)]) == 2  # a Monday
    assert "no bus" in capsys.readouterr().err and not out.exists()
    assert main([*base, "--date", "20240608", "-o", str(out)]) == 0  # a Saturday
    (cand,) = yaml.safe_load(out.read_text())["candidates"]
    assert cand["id"] == "BEATTY_AIRPORT" and cand["arrival"]["mean"] == 1800.0
