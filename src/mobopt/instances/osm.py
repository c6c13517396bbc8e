"""Street graphs from OpenStreetMap, and UE weights from a point file snapped to them.

:func:`read_osm` reads an OSM XML extract (``.osm``, ``.osm.bz2``, ``.xml``) with osmnx, which
keeps the ways with a ``highway`` tag, simplifies the graph to intersections and dead ends (edge
``length`` = great-circle length along the way, m) and keeps the largest connected component. An
optional ``bbox`` (west, south, east, north in degrees) cuts the graph first (the largest
component of what is left is kept). Nodes are projected to metres (UTM zone of the graph's
centre), node ids are the OSM ids. ``read_place`` does the same for a place name downloaded
through osmnx (internet needed).

:func:`read_points` reads a CSV of points (``lon``, ``lat`` in degrees, and an optional ``count``
or ``weight`` column, default 1 per row); :func:`snap_weights` adds each point's weight to the
nearest street node (Euclidean, in the projected metres).

OSM data are © OpenStreetMap contributors, under the Open Database License (ODbL) 1.0: an
instance derived from them stays under the ODbL and must credit OpenStreetMap.

The bundled extract ``west-oakland`` (``instances/data/osm/``, see its README) is found by name.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from mobopt.core.errors import InputError

__all__ = [
    "OSM_DIR",
    "ODBL_CREDIT",
    "OsmGraph",
    "read_osm",
    "read_place",
    "read_points",
    "snap_weights",
]

OSM_DIR = Path(__file__).resolve().parent / "data" / "osm"
ODBL_CREDIT = "© OpenStreetMap contributors (ODbL 1.0)"


class OsmGraph:
    """A projected street graph: ``ids`` (OSM ids), ``xy`` (m), ``edges`` (m, 2) node indices,
    ``lengths`` (m), ``lonlat`` of the nodes and ``crs`` (the projected CRS, for the points)."""

    def __init__(self, ids, xy, edges, lengths, lonlat, crs, source):
        self.ids, self.xy, self.edges, self.lengths = ids, xy, edges, lengths
        self.lonlat, self.crs, self.source = lonlat, crs, source


def _osmnx(field: str):
    try:
        import osmnx
    except ImportError:
        raise InputError(
            "reading OpenStreetMap data needs osmnx (pip install 'mobopt[geo]')", field
        ) from None
    return osmnx


def resolve_osm(path: str, field: str = "osm") -> Path:
    """A path, or the name of a bundled extract (``west-oakland``)."""
    p = Path(path).expanduser()
    if p.is_file():
        return p
    for cand in (OSM_DIR / f"{path}.osm.bz2", OSM_DIR / f"{path}.osm", OSM_DIR / str(path)):
        if cand.is_file():
            return cand
    bundled = sorted(q.name.split(".")[0] for q in OSM_DIR.glob("*.osm*"))
    raise InputError(
        f"OSM file not found: {path} (bundled extracts: {', '.join(bundled) or 'none'})", field
    )


def _check_bbox(bbox, field: str = "bbox") -> tuple[float, float, float, float]:
    try:
        w, s, e, n = (float(v) for v in bbox)
    except (TypeError, ValueError):
        raise InputError(
            f"expected [west, south, east, north] in degrees, got {bbox!r}", field
        ) from None
    if not all(math.isfinite(v) for v in (w, s, e, n)):
        raise InputError("bbox values must be finite", field)
    if not (-180 <= w < e <= 180 and -90 <= s < n <= 90):
        raise InputError(
            f"need -180 <= west < east <= 180 and -90 <= south < north <= 90, got {list(bbox)}",
            field,
        )
    return w, s, e, n


def _from_graph(ox, g, bbox, source: str, field: str) -> OsmGraph:
    if bbox is not None:
        w, s, e, n = _check_bbox(bbox)
        try:
            g = ox.truncate.truncate_graph_bbox(g, (w, s, e, n))
        except ValueError:  # osmnx refuses an empty result
            g = g.subgraph([]).copy()
        if len(g) == 0:
            raise InputError(f"no street node of {source} lies inside {list(bbox)}", "bbox")
        g = ox.truncate.largest_component(g)
    if len(g) < 2:
        raise InputError(f"{source} holds fewer than two street nodes", field)
    lonlat = {v: (float(d["x"]), float(d["y"])) for v, d in g.nodes(data=True)}
    gp = ox.projection.project_graph(g)
    ids = list(gp.nodes())
    index = {v: i for i, v in enumerate(ids)}
    xy = np.array([[float(gp.nodes[v]["x"]), float(gp.nodes[v]["y"])] for v in ids])
    best: dict[tuple[int, int], float] = {}
    for u, v, d in gp.edges(data=True):
        a, b = sorted((index[u], index[v]))
        ln = float(d.get("length", 0.0))
        if a == b or not (ln > 0 and math.isfinite(ln)):
            continue
        if ln < best.get((a, b), math.inf):
            best[(a, b)] = ln
    if not best:
        raise InputError(f"{source} has no street of positive length", field)
    keys = sorted(best)
    edges = np.array(keys, dtype=np.int64).reshape(-1, 2)
    lengths = np.array([best[k] for k in keys])
    ll = np.array([lonlat[v] for v in ids])
    return OsmGraph(
        [int(v) if isinstance(v, (int, np.integer)) else v for v in ids],
        xy,
        edges,
        lengths,
        ll,
        gp.graph.get("crs"),
        source,
    )


def read_osm(path: str, *, bbox=None, field: str = "osm") -> OsmGraph:
    """Read an OSM XML extract (plain or bz2) into a projected, simplified street graph."""
    p = resolve_osm(path, field)
    if p.suffix.lower() == ".pbf":
        raise InputError(
            f"{p.name}: PBF is not read here; convert it to OSM XML first "
            "(osmium cat FILE.osm.pbf -o FILE.osm)",
            field,
        )
    ox = _osmnx(field)
    try:
        g = ox.graph_from_xml(p, simplify=True, retain_all=False)
    except InputError:
        raise
    except Exception as exc:  # XML errors, or no highway in the file
        raise InputError(
            f"{p.name} is not a usable OSM XML street extract ({exc.__class__.__name__}: {exc})",
            field,
        ) from None
    return _from_graph(ox, g, bbox, p.name, field)


def read_place(place: str, *, bbox=None, network: str = "drive") -> OsmGraph:  # pragma: no cover
    """Download the street graph of a place through osmnx (needs internet)."""
    ox = _osmnx("place")
    try:
        g = ox.graph_from_place(place, network_type=network, simplify=True, retain_all=False)
    except Exception as exc:
        raise InputError(
            f"osmnx could not fetch {place!r}: {exc.__class__.__name__}: {exc}", "place"
        ) from None
    return _from_graph(ox, g, bbox, place, "place")


_WEIGHT_COLUMNS = ("count", "weight", "ue")


def read_points(path: str, field: str = "ue_file") -> tuple[np.ndarray, np.ndarray]:
    """Points of a CSV file: (lon/lat array (k, 2), weights (k,)). Columns ``lon`` and ``lat``
    (or ``longitude``, ``latitude``), optionally one of ``count`` / ``weight`` / ``ue`` (>= 0)."""
    p = Path(path).expanduser()
    try:
        fh = open(p, newline="", encoding="utf-8-sig")
    except OSError as exc:
        raise InputError(f"cannot read {path}: {exc.strerror or exc}", field) from None
    with fh:
        reader = csv.DictReader(fh)
        cols = {c.strip().lower(): c for c in (reader.fieldnames or []) if c}
        lon = cols.get("lon") or cols.get("longitude")
        lat = cols.get("lat") or cols.get("latitude")
        if lon is None or lat is None:
            raise InputError(
                f"{p.name}: needs columns lon and lat (found: {', '.join(cols) or 'none'})", field
            )
        wcol = next((cols[c] for c in _WEIGHT_COLUMNS if c in cols), None)
        pts, ws = [], []
        for row_no, row in enumerate(reader, start=2):
            try:
                x, y = float(row[lon]), float(row[lat])
                w = 1.0 if wcol is None else float(row[wcol])
            except (TypeError, ValueError):
                raise InputError(
                    f"{p.name} line {row_no}: lon, lat{' and ' + wcol if wcol else ''} must be numbers",
                    field,
                ) from None
            if not (-180 <= x <= 180 and -90 <= y <= 90):
                raise InputError(f"{p.name} line {row_no}: ({x}, {y}) is not a lon/lat", field)
            if not (w >= 0 and math.isfinite(w)):
                raise InputError(
                    f"{p.name} line {row_no}: {wcol} must be a finite number >= 0", field
                )
            pts.append((x, y))
            ws.append(w)
    if not pts:
        raise InputError(f"{p.name} holds no points", field)
    return np.array(pts, dtype=float), np.array(ws, dtype=float)


def snap_weights(graph: OsmGraph, lonlat: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Each point's weight added to its nearest street node (projected metres); (n,) array."""
    from pyproj import Transformer
    from scipy.spatial import cKDTree

    t = Transformer.from_crs("EPSG:4326", graph.crs, always_xy=True)
    px, py = t.transform(lonlat[:, 0], lonlat[:, 1])
    _, nearest = cKDTree(graph.xy).query(np.column_stack([px, py]))
    ue = np.zeros(len(graph.ids))
    np.add.at(ue, nearest, weights)
    return ue
