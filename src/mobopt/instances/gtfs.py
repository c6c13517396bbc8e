"""Bus networks from a GTFS feed: target bus-stop selection (ch. 7) and the bus-mounted sink (ch. 5).

:func:`read_feed` reads a GTFS feed (a ``.zip`` or a folder of ``.txt`` files) with the standard
library's ``csv``: ``stops.txt``, ``routes.txt``, ``trips.txt`` and ``stop_times.txt`` are
required, ``frequencies.txt``, ``shapes.txt``, ``calendar.txt`` and ``calendar_dates.txt`` are
used when present. A missing file or column, a trip naming an unknown route, a stop time naming
an unknown trip or stop, or a time that is not ``H:MM:SS`` (hours may pass 24) is bad input
(:class:`~mobopt.core.errors.InputError` naming the file, the line and the column).

Coordinates: longitude/latitude become metres on a local tangent plane (equirectangular about
the south-west corner of what is kept; under 0.1 % error over a few km), x east, y north.

:func:`target_selection_document` turns the timetable around an event time into candidates: for
every stop and every route serving it, the next scheduled arrival after the event (trips of
``frequencies.txt`` expanded over their windows) gives the arrival mean; its dwell
(departure - arrival) the mean stop duration (a feed's zero dwell takes a seeded value in
``stop_mean``); the standard deviations are seeded in ``arrival_std`` and ``stop_std`` as in the
thesis generator. Sensors are scattered over the stops' box and the costs and hops come from
:func:`mobopt.instances.target_selection.stop_costs`. :func:`cluster_protocol_document` makes a
route's shape (or, without ``shapes.txt``, its stops in order on its longest trip) the sink's
trajectory through a seeded sensor field.
"""

from __future__ import annotations

import csv
import io
import math
import re
import zipfile
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mobopt.core.errors import InputError

__all__ = [
    "Feed",
    "GTFS_DIR",
    "read_feed",
    "parse_time",
    "target_selection_document",
    "cluster_protocol_document",
]

GTFS_DIR = Path(__file__).resolve().parent / "data" / "gtfs"

_REQUIRED = {
    "stops.txt": ("stop_id", "stop_lat", "stop_lon"),
    "routes.txt": ("route_id",),
    "trips.txt": ("route_id", "service_id", "trip_id"),
    "stop_times.txt": ("trip_id", "arrival_time", "departure_time", "stop_id", "stop_sequence"),
}
_OPTIONAL = {
    "frequencies.txt": ("trip_id", "start_time", "end_time", "headway_secs"),
    "shapes.txt": ("shape_id", "shape_pt_lat", "shape_pt_lon", "shape_pt_sequence"),
    "calendar.txt": (
        "service_id",
        "monday",
        "tuesday",
        "wednesday",
        "thursday",
        "friday",
        "saturday",
        "sunday",
        "start_date",
        "end_date",
    ),
    "calendar_dates.txt": ("service_id", "date", "exception_type"),
}
_TIME = re.compile(r"^\s*(\d+):([0-5]\d):([0-5]\d)\s*$")


def parse_time(text: str, where: str = "time") -> int:
    """``H:MM:SS`` (hours may pass 24, as GTFS allows) in seconds after midnight."""
    m = _TIME.match(str(text))
    if not m:
        raise InputError(f"bad time {text!r} (expected H:MM:SS)", where)
    h, mi, s = (int(g) for g in m.groups())
    return 3600 * h + 60 * mi + s


def _clock(text, where: str) -> int:
    """An option time: ``H:MM`` or ``H:MM:SS``."""
    t = str(text).strip()
    if re.match(r"^\d+:[0-5]\d$", t):
        t += ":00"
    return parse_time(t, where)


@dataclass
class Feed:
    """The parts of a GTFS feed mobopt uses (ids kept as the feed spells them)."""

    name: str
    stops: dict[str, dict[str, Any]]  # id -> {name, lat, lon, location_type}
    routes: dict[str, dict[str, Any]]  # id -> {short, long, type}
    trips: dict[str, dict[str, Any]]  # id -> {route, service, shape, direction}
    times: dict[str, list[tuple[int, int | None, int | None, str]]]  # trip -> (seq, arr, dep, stop)
    frequencies: dict[str, list[tuple[int, int, int]]] = field(default_factory=dict)
    shapes: dict[str, list[tuple[float, float]]] = field(default_factory=dict)  # (lat, lon)
    calendar: dict[str, dict[str, Any]] = field(default_factory=dict)
    calendar_dates: dict[str, dict[str, int]] = field(default_factory=dict)

    def route_label(self, rid: str) -> str:
        r = self.routes[rid]
        return r.get("short") or r.get("long") or rid

    def active(self, service: str, date: str | None) -> bool:
        """Whether ``service`` runs on ``date`` (YYYYMMDD); every service runs without a date."""
        if date is None:
            return True
        exc = self.calendar_dates.get(service, {}).get(date)
        if exc is not None:
            return exc == 1
        cal = self.calendar.get(service)
        if cal is None:
            return False
        import datetime as dt

        day = dt.date(int(date[:4]), int(date[4:6]), int(date[6:]))
        wd = ("monday", "tuesday", "wednesday", "thursday", "friday", "saturday", "sunday")
        return cal["start"] <= date <= cal["end"] and cal[wd[day.weekday()]]


class _Files:
    def __init__(self, path: Path):
        self.path = path
        self.zip = None
        if path.is_dir():
            self.names = {p.name for p in path.iterdir() if p.is_file()}
        else:
            try:
                self.zip = zipfile.ZipFile(path)
            except (zipfile.BadZipFile, OSError) as exc:
                raise InputError(f"{path.name} is not a GTFS zip file ({exc})", "gtfs") from None
            names = {}
            for n in self.zip.namelist():  # feeds zipped with a top folder are common
                names.setdefault(n.rsplit("/", 1)[-1], n)
            self.members = names
            self.names = set(names)

    def rows(self, name: str, columns, required: bool):
        if name not in self.names:
            if required:
                raise InputError(f"the feed has no {name}", f"gtfs {name}")
            return None
        if self.zip is not None:
            raw = self.zip.read(self.members[name])
        else:
            raw = (self.path / name).read_bytes()
        text = raw.decode("utf-8-sig", errors="replace")
        reader = csv.DictReader(io.StringIO(text))
        header = [c.strip() for c in (reader.fieldnames or [])]
        reader.fieldnames = header
        missing = [c for c in columns if c not in header]
        if missing:
            raise InputError(f"{name} lacks the column {missing[0]}", f"gtfs {name}")
        return [
            ({k: (v or "").strip() for k, v in row.items() if k}, i)
            for i, row in enumerate(reader, 2)
        ]


def resolve_feed(path: str) -> Path:
    p = Path(path).expanduser()
    if p.exists():
        return p
    for cand in (GTFS_DIR / f"{path}.zip", GTFS_DIR / str(path)):
        if cand.exists():
            return cand
    bundled = sorted(q.stem for q in GTFS_DIR.glob("*.zip"))
    raise InputError(
        f"GTFS feed not found: {path} (bundled feeds: {', '.join(bundled) or 'none'})", "gtfs"
    )


def _num(row, key, name, line, lo=None, hi=None) -> float:
    try:
        v = float(row[key])
    except (TypeError, ValueError):
        raise InputError(
            f"{name} line {line}: {key} must be a number, got {row.get(key)!r}", f"gtfs {name}"
        ) from None
    if not math.isfinite(v) or (lo is not None and v < lo) or (hi is not None and v > hi):
        raise InputError(f"{name} line {line}: {key} = {v} is out of range", f"gtfs {name}")
    return v


def read_feed(path: str) -> Feed:
    """Read and check a GTFS feed (zip or folder, or a bundled feed's name)."""
    p = resolve_feed(path)
    f = _Files(p)
    stops = {}
    for row, line in f.rows("stops.txt", _REQUIRED["stops.txt"], True):
        sid = row["stop_id"]
        if not sid:
            raise InputError(f"stops.txt line {line}: empty stop_id", "gtfs stops.txt")
        lt = row.get("location_type") or "0"
        if lt not in ("0", "1") and not (row.get("stop_lat") and row.get("stop_lon")):
            continue  # entrances, generic nodes and boarding areas may leave lat/lon empty
        stops[sid] = {
            "name": row.get("stop_name") or sid,
            "lat": _num(row, "stop_lat", "stops.txt", line, -90, 90),
            "lon": _num(row, "stop_lon", "stops.txt", line, -180, 180),
            "location_type": lt,
        }
    routes = {}
    for row, _line in f.rows("routes.txt", _REQUIRED["routes.txt"], True):
        routes[row["route_id"]] = {
            "short": row.get("route_short_name", ""),
            "long": row.get("route_long_name", ""),
            "type": row.get("route_type", ""),
        }
    trips = {}
    for row, line in f.rows("trips.txt", _REQUIRED["trips.txt"], True):
        if row["route_id"] not in routes:
            raise InputError(
                f"trips.txt line {line}: unknown route_id {row['route_id']!r}", "gtfs trips.txt"
            )
        trips[row["trip_id"]] = {
            "route": row["route_id"],
            "service": row["service_id"],
            "shape": row.get("shape_id") or None,
            "direction": row.get("direction_id") or "",
        }
    times: dict[str, list] = defaultdict(list)
    for row, line in f.rows("stop_times.txt", _REQUIRED["stop_times.txt"], True):
        where = "gtfs stop_times.txt"
        if row["trip_id"] not in trips:
            raise InputError(
                f"stop_times.txt line {line}: unknown trip_id {row['trip_id']!r}", where
            )
        if row["stop_id"] not in stops:
            raise InputError(
                f"stop_times.txt line {line}: unknown stop_id {row['stop_id']!r}", where
            )
        try:
            seq = int(row["stop_sequence"])
        except ValueError:
            raise InputError(
                f"stop_times.txt line {line}: stop_sequence must be an integer", where
            ) from None
        arr = (
            parse_time(row["arrival_time"], f"{where} line {line} arrival_time")
            if row["arrival_time"]
            else None
        )
        dep = (
            parse_time(row["departure_time"], f"{where} line {line} departure_time")
            if row["departure_time"]
            else None
        )
        if arr is None and dep is not None:
            arr = dep
        if dep is None and arr is not None:
            dep = arr
        if arr is not None and dep < arr:
            raise InputError(f"stop_times.txt line {line}: departure before arrival", where)
        times[row["trip_id"]].append((seq, arr, dep, row["stop_id"]))
    for tid in times:
        times[tid].sort()
    feed = Feed(p.name, stops, routes, trips, dict(times))
    rows = f.rows("frequencies.txt", _OPTIONAL["frequencies.txt"], False)
    for row, line in rows or ():
        where = "gtfs frequencies.txt"
        if row["trip_id"] not in trips:
            raise InputError(
                f"frequencies.txt line {line}: unknown trip_id {row['trip_id']!r}", where
            )
        a = parse_time(row["start_time"], f"{where} line {line} start_time")
        b = parse_time(row["end_time"], f"{where} line {line} end_time")
        h = _num(row, "headway_secs", "frequencies.txt", line, 1)
        feed.frequencies.setdefault(row["trip_id"], []).append((a, b, int(h)))
    rows = f.rows("shapes.txt", _OPTIONAL["shapes.txt"], False)
    pts: dict[str, list] = defaultdict(list)
    for row, line in rows or ():
        seq = _num(row, "shape_pt_sequence", "shapes.txt", line, 0)
        lat = _num(row, "shape_pt_lat", "shapes.txt", line, -90, 90)
        lon = _num(row, "shape_pt_lon", "shapes.txt", line, -180, 180)
        pts[row["shape_id"]].append((seq, lat, lon))
    feed.shapes = {k: [(a, b) for _, a, b in sorted(v)] for k, v in pts.items()}
    for t in trips.values():
        if t["shape"] and feed.shapes and t["shape"] not in feed.shapes:
            raise InputError(f"trips.txt: unknown shape_id {t['shape']!r}", "gtfs trips.txt")
    rows = f.rows("calendar.txt", _OPTIONAL["calendar.txt"], False)
    for row, _line in rows or ():
        feed.calendar[row["service_id"]] = {
            **{d: row[d] == "1" for d in _OPTIONAL["calendar.txt"][1:8]},
            "start": row["start_date"],
            "end": row["end_date"],
        }
    rows = f.rows("calendar_dates.txt", _OPTIONAL["calendar_dates.txt"], False)
    for row, _line in rows or ():
        feed.calendar_dates.setdefault(row["service_id"], {})[row["date"]] = int(
            row["exception_type"] or 0
        )
    if not feed.times:
        raise InputError("stop_times.txt holds no stop times", "gtfs stop_times.txt")
    return feed


# ------------------------------------------------------------------------------------ geometry
class _Plane:
    """Equirectangular metres about (lon0, lat0)."""

    R = 6_371_008.8

    def __init__(self, lon0: float, lat0: float, lat_mid: float):
        self.lon0, self.lat0 = lon0, lat0
        self.k = math.cos(math.radians(lat_mid))

    def xy(self, lon, lat) -> np.ndarray:
        lon, lat = np.asarray(lon, float), np.asarray(lat, float)
        return np.column_stack(
            [np.radians(lon - self.lon0) * self.R * self.k, np.radians(lat - self.lat0) * self.R]
        )

    @classmethod
    def around(cls, lonlat: np.ndarray, margin_m: float = 0.0) -> _Plane:
        lat_mid = float(np.mean(lonlat[:, 1]))
        k = math.cos(math.radians(lat_mid))
        dlat = math.degrees(margin_m / cls.R)
        dlon = dlat / max(k, 1e-6)
        return cls(float(lonlat[:, 0].min()) - dlon, float(lonlat[:, 1].min()) - dlat, lat_mid)


def _events(feed: Feed, tid: str):
    """(arrival, departure, stop) of every run of a trip (frequencies expanded), by run."""
    base = [(a, d, s) for _, a, d, s in feed.times.get(tid, []) if a is not None]
    if not base:
        return []
    windows = feed.frequencies.get(tid)
    if not windows:
        return [base]
    t0 = base[0][0]
    runs = []
    for start, end, h in windows:
        for t in range(start, end, h):
            runs.append([(a - t0 + t, d - t0 + t, s) for a, d, s in base])
    return runs


def _trips(feed: Feed, routes, date):
    chosen = []
    for tid, t in feed.trips.items():
        if routes and t["route"] not in routes:
            continue
        if not feed.active(t["service"], date):
            continue
        chosen.append(tid)
    return chosen


def _check_routes(feed: Feed, routes, where: str):
    if routes is None:
        return None
    routes = [str(r) for r in (routes if isinstance(routes, (list, tuple)) else [routes])]
    for r in routes:
        if r not in feed.routes:
            raise InputError(
                f"unknown route {r!r} (routes of the feed: {', '.join(sorted(feed.routes))})", where
            )
    return set(routes)


def _check_date(date) -> str | None:
    if date is None:
        return None
    d = str(date)
    if not re.match(r"^\d{8}$", d):
        raise InputError(f"expected YYYYMMDD, got {date!r}", "date")
    return d


def _route_path(feed: Feed, rid: str, trip_ids) -> tuple[list[tuple[float, float]], str]:
    """A route's trajectory as (lon, lat) points: its shape, else its longest trip's stops."""
    trips = [t for t in trip_ids if feed.trips[t]["route"] == rid and feed.times.get(t)]
    if not trips:
        trips = [t for t, v in feed.trips.items() if v["route"] == rid and feed.times.get(t)]
    if not trips:
        raise InputError(f"route {rid!r} has no trip with stop times", "route")
    longest = max(trips, key=lambda t: len(feed.times[t]))  # the first in feed order on ties
    shape = feed.trips[longest]["shape"]
    if shape and shape in feed.shapes and len(feed.shapes[shape]) >= 2:
        return [(lon, lat) for lat, lon in feed.shapes[shape]], f"shape {shape}"
    stops = [feed.stops[s] for _, _, _, s in feed.times[longest]]
    return [(s["lon"], s["lat"]) for s in stops], f"stops of trip {longest}"


# ------------------------------------------------------------------------------ target selection
def target_selection_document(
    feed_path: str,
    *,
    seed=0,
    at="08:00:00",
    horizon: float = 3600.0,
    date=None,
    routes=None,
    bbox=None,
    sensors: int = 400,
    radius: float = 200.0,
    delta: float = 90.0,
    alpha: float = 0.997,
    beta: float = 1.0,
    packet_bits: float = 4000.0,
    arrival_std=(10.0, 60.0),
    stop_mean=(10.0, 40.0),
    stop_std=(3.0, 10.0),
    source=None,
    probability_model: str = "exact",
    include_sensors: bool = True,
    name: str | None = None,
) -> dict:
    """A target-selection instance document from a GTFS feed (see the module notes)."""
    from mobopt.instances.target_selection import stop_costs

    feed = read_feed(feed_path)
    rng = np.random.default_rng(seed)
    t_event = _clock(at, "at")
    date = _check_date(date)
    keep = _check_routes(feed, routes, "routes")
    box = None
    if bbox is not None:
        from mobopt.instances.osm import _check_bbox

        box = _check_bbox(bbox)
    trip_ids = _trips(feed, keep, date)
    # next arrival of every (stop, route) after the event; every arrival for the headways
    nxt: dict[tuple[str, str], tuple[int, int]] = {}
    starts: dict[tuple[str, str], list[int]] = defaultdict(list)  # (route, first stop) -> times
    for tid in sorted(trip_ids):
        rid = feed.trips[tid]["route"]
        for run in _events(feed, tid):
            starts[(rid, run[0][2])].append(run[0][1])
            for a, d, s in run:
                st = feed.stops[s]
                if box and not (box[0] <= st["lon"] <= box[2] and box[1] <= st["lat"] <= box[3]):
                    continue
                if t_event <= a <= t_event + horizon:
                    old = nxt.get((s, rid))
                    if old is None or a < old[0]:
                        nxt[(s, rid)] = (a, d)
    if not nxt:
        raise InputError(
            f"no bus of the chosen routes reaches a stop within {horizon:g} s after {at}"
            + (f" on {date}" if date else ""),
            "at",
        )
    keys = sorted(nxt, key=lambda k: (k[0], k[1]))
    multi = defaultdict(int)
    for s, _ in keys:
        multi[s] += 1
    lonlat = np.array([[feed.stops[s]["lon"], feed.stops[s]["lat"]] for s, _ in keys])
    plane = _Plane.around(lonlat, margin_m=radius)
    stop_xy = plane.xy(lonlat[:, 0], lonlat[:, 1])
    hi = stop_xy.max(axis=0) + radius
    pos = np.column_stack([rng.uniform(0, hi[0], sensors), rng.uniform(0, hi[1], sensors)])
    if source is None:
        source = int(np.argmin(np.hypot(pos[:, 0] - hi[0] / 2, pos[:, 1] - hi[1] / 2)))
    elif not 0 <= int(source) < sensors:
        raise InputError(f"source must be a sensor index below {sensors}", "source")
    reach = stop_costs(pos, radius, int(source), stop_xy, packet_bits)
    cands = []
    for (s, rid), xy, rc in zip(keys, stop_xy, reach):
        if rc is None:
            continue
        a, d = nxt[(s, rid)]
        dwell = float(d - a)
        cands.append(
            {
                "id": s if multi[s] == 1 else f"{s}@{rid}",
                "cost": float(f"{rc[1]:.6g}"),
                "hops": int(rc[0]),
                "line": rid,
                "arrival": {
                    "mean": float(a - t_event),
                    "std": round(float(rng.uniform(*arrival_std)), 3),
                },
                "stop": {
                    "mean": dwell if dwell > 0 else round(float(rng.uniform(*stop_mean)), 3),
                    "std": round(float(rng.uniform(*stop_std)), 3),
                },
                "x": round(float(xy[0]), 2),
                "y": round(float(xy[1]), 2),
            }
        )
    if not cands:
        raise InputError(
            "no stop is reachable from the source sensor; raise radius or sensors", "radius"
        )
    lines = []
    for rid in sorted({c["line"] for c in cands}):
        # headway: median gap between trips leaving the same first stop within the horizon
        gaps = []
        for (r, _), times in starts.items():
            if r == rid:
                t = sorted(set(times))
                t = [v for v in t if t_event - 1e-9 <= v <= t_event + horizon]
                gaps.extend(np.diff(t).tolist())
        gaps = np.asarray(gaps, dtype=float)
        path, _ = _route_path(feed, rid, trip_ids)
        pxy = plane.xy([p[0] for p in path], [p[1] for p in path])
        line = {"id": rid, "path": [[round(float(x), 2), round(float(y), 2)] for x, y in pxy]}
        if gaps.size:
            line["headway"] = float(np.median(gaps))
        lines.append(line)
    doc: dict[str, Any] = {
        "problem": "target-selection",
        "name": name or f"target-selection-gtfs-{Path(feed.name).stem}-s{seed}",
        "seed": int(seed) if seed is not None else None,
        "description": (
            f"GTFS feed {feed.name}: event at {at}"
            + (f" on {date}" if date else "")
            + f", next buses within {horizon:g} s at {len(cands)} stop/route pairs on "
            f"{len(lines)} routes; {sensors} seeded sensors of range {radius:g} m, source sensor "
            f"{int(source)}, {packet_bits:g}-bit packets"
        ),
        "delta": float(delta),
        "alpha": float(alpha),
        "beta": float(beta),
        "probability_model": probability_model,
        "candidates": cands,
        "lines": lines,
    }
    if include_sensors:
        doc["sensors"] = {
            "radius": float(radius),
            "source": int(source),
            "positions": [[round(float(a), 2), round(float(b), 2)] for a, b in pos],
        }
    return doc


# ------------------------------------------------------------------------------ cluster protocol
def cluster_protocol_document(
    feed_path: str,
    *,
    seed=0,
    route=None,
    count: int = 250,
    layout: str = "uniform",
    margin: float | None = None,
    ms_range: float = 30.0,
    alpha: float = 0.4,
    R0: float = 30.0,
    name: str | None = None,
) -> dict:
    """A cluster-protocol instance document whose bus route is a GTFS route (see module notes).

    The field is the route's bounding box grown by ``margin`` (default ``ms_range``) on every
    side; ``count`` sensors of ``layout`` are seeded over it."""
    from mobopt.instances.cluster_protocol import generate_layout

    feed = read_feed(feed_path)
    if route is None:
        with_trips = sorted({t["route"] for tid, t in feed.trips.items() if feed.times.get(tid)})
        if not with_trips:
            raise InputError("no route of the feed has stop times", "route")
        route = with_trips[0]
    route = str(route)
    if route not in feed.routes:
        raise InputError(
            f"unknown route {route!r} (routes of the feed: {', '.join(sorted(feed.routes))})",
            "route",
        )
    path, how = _route_path(feed, route, list(feed.trips))
    ll = np.array(path, dtype=float)
    m = float(ms_range if margin is None else margin)
    plane = _Plane.around(ll, margin_m=m)
    xy = plane.xy(ll[:, 0], ll[:, 1])
    keep = np.ones(len(xy), dtype=bool)
    keep[1:] = np.any(np.abs(np.diff(xy, axis=0)) > 1e-9, axis=1)  # repeated points
    xy = xy[keep]
    if len(xy) < 2 or float(np.hypot(*np.diff(xy, axis=0).T).sum()) <= 0:
        raise InputError(f"route {route!r} has a trajectory of zero length", "route")
    width, height = (float(v) for v in xy.max(axis=0) + m)
    nodes = generate_layout(int(count), layout, width, height, seed)
    return {
        "problem": "cluster-protocol",
        "name": name or f"cluster-protocol-gtfs-{Path(feed.name).stem}-{route}-s{seed}",
        "description": (
            f"GTFS feed {feed.name}, route {route} ({feed.route_label(route)}): the bus follows "
            f"its {how} ({len(xy)} points); {count} {layout} sensors in the "
            f"{width:.0f} x {height:.0f} m field around it"
        ),
        "field": {"width": round(width, 3), "height": round(height, 3)},
        "nodes": [
            {"id": i, "x": round(float(x), 6), "y": round(float(y), 6)}
            for i, (x, y) in enumerate(nodes)
        ],
        "route": [[round(float(x), 3), round(float(y), 3)] for x, y in xy],
        "ms_range": float(ms_range),
        "protocol": {"alpha": float(alpha), "R0": float(R0)},
    }
