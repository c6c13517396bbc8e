"""Seeded drone-deployment instances: grid, random geometric and real street graphs.

UE weights are synthetic densities: a small background plus Gaussian hotspots centred on street
points (so UEs gather along streets), optionally drawn as integer Poisson counts, and optionally
repeated over time slots with a daily profile shaped like the thesis's weekday curve (rising from
08:00 to a peak at 16:00, falling in the evening). Everything is reproducible from ``seed``.

``mobopt generate kdd --family grid --rows 10 --cols 10 --k 4 --beta 95 --seed 1 -o g.yaml``
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mobopt.core.errors import InstanceError
from mobopt.instances.schema import BUNDLED_DIR
from mobopt.instances.streets import StreetGraph, read_graphml

__all__ = [
    "grid_graph",
    "random_geometric_graph",
    "street_graph",
    "synthetic_ue",
    "synthetic_ue_slots",
    "daily_profile",
    "trap_graph",
    "drone_document",
]

STREETS = {"campolide": "campolide_lisbon.graphml", "piedmont": "piedmont_ca.graphml"}


def _rng(seed) -> np.random.Generator:
    return seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)


def grid_graph(rows: int, cols: int, spacing: float = 20.0):
    """A rows x cols lattice of street points ``spacing`` metres apart (ids 0 .. rows*cols-1)."""
    if rows < 1 or cols < 1:
        raise InstanceError("rows and cols must be >= 1", "rows")
    if spacing <= 0:
        raise InstanceError("spacing must be > 0", "spacing")
    n = rows * cols
    idx = np.arange(n).reshape(rows, cols)
    xy = np.column_stack([(idx % cols).ravel() * spacing, (idx // cols).ravel() * spacing]).astype(
        float
    )
    right = np.column_stack([idx[:, :-1].ravel(), idx[:, 1:].ravel()])
    down = np.column_stack([idx[:-1, :].ravel(), idx[1:, :].ravel()])
    e = np.vstack([right, down])
    return list(range(n)), xy, e, np.full(len(e), float(spacing))


def random_geometric_graph(n: int, side: float, radius: float, seed=None):
    """n points uniform in a side x side square, joined when closer than ``radius`` (Euclidean
    lengths); only the largest connected component is kept."""
    from scipy.sparse import coo_array
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    rng = _rng(seed)
    pts = rng.uniform(0, side, size=(n, 2))
    pairs = cKDTree(pts).query_pairs(radius, output_type="ndarray")
    lengths = np.linalg.norm(pts[pairs[:, 0]] - pts[pairs[:, 1]], axis=1)
    keep_len = lengths > 0
    pairs, lengths = pairs[keep_len], lengths[keep_len]
    adj = coo_array((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, labels = connected_components(adj, directed=False)
    big = np.argmax(np.bincount(labels))
    keep = np.flatnonzero(labels == big)
    remap = -np.ones(n, dtype=np.int64)
    remap[keep] = np.arange(len(keep))
    m = (remap[pairs[:, 0]] >= 0) & (remap[pairs[:, 1]] >= 0)
    e = np.column_stack([remap[pairs[m, 0]], remap[pairs[m, 1]]])
    return list(range(len(keep))), pts[keep], e, lengths[m]


def street_graph(name: str):
    """A bundled real street graph (``campolide`` or ``piedmont``): ids, xy (m), edges, lengths."""
    if name not in STREETS:
        raise InstanceError(
            f"unknown street graph {name!r}; bundled: {', '.join(STREETS)}", "graph"
        )
    ids, xy, edges, _ = read_graphml(BUNDLED_DIR / "streets" / STREETS[name], where="graph")
    g = StreetGraph.build(ids, xy, edges, np.zeros(len(ids)))
    return list(g.node_ids), g.xy, g.edges, g.lengths


def clip_street_graph(ids, xy, edges, lengths, width=None, height=None):
    """The street points inside a window centred on the graph's bounding box, and their streets.

    ``width`` / ``height`` in m (``None``: the graph's own extent). The streets between kept points
    are kept with their lengths; of the clipped graph only the largest connected component stays,
    so every kept point is reachable. Raises when the window keeps fewer than two points.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    xy = np.asarray(xy, dtype=float)
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    centre = (lo + hi) / 2
    half = np.array(
        [
            (hi[0] - lo[0]) / 2 if width is None else float(width) / 2,
            (hi[1] - lo[1]) / 2 if height is None else float(height) / 2,
        ]
    )
    inside = np.all(np.abs(xy - centre) <= half + 1e-9, axis=1)
    edges = np.asarray(edges, dtype=int).reshape(-1, 2)
    lengths = np.asarray(lengths, dtype=float)
    keep_e = inside[edges[:, 0]] & inside[edges[:, 1]]
    n = len(xy)
    e = edges[keep_e]
    adj = coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n))
    _, label = connected_components(adj, directed=False)
    sizes = np.bincount(label[inside], minlength=label.max() + 1)
    if sizes.max(initial=0) < 2:
        raise InstanceError(
            f"the {float(width or 0):g} x {float(height or 0):g} m window keeps fewer than two "
            "connected street points",
            "window_width",
        )
    keep = inside & (label == int(np.argmax(sizes)))
    new = -np.ones(n, dtype=int)
    new[keep] = np.arange(int(keep.sum()))
    ke = keep[edges[:, 0]] & keep[edges[:, 1]]
    out_ids = [ids[i] for i in np.flatnonzero(keep)]
    return out_ids, xy[keep], new[edges[ke]], lengths[ke]


def synthetic_ue(
    xy: np.ndarray,
    *,
    seed=None,
    hotspots: int = 5,
    total: float = 350.0,
    spread: float = 60.0,
    background: float = 0.1,
    counts: bool = False,
) -> np.ndarray:
    """UE weight per street point: background + Gaussian hotspots centred on random street points.

    The weights are scaled to sum to ``total`` (the thesis's weekday peak hour has about 350 UEs:
    70 Momo users scaled by 5); with ``counts`` they are drawn as Poisson counts of that mean.
    """
    rng = _rng(seed)
    n = len(xy)
    centres = xy[rng.choice(n, size=min(hotspots, n), replace=False)]
    amps = rng.uniform(0.5, 1.5, size=len(centres))
    dens = np.full(n, background, dtype=float)
    for c, a in zip(centres, amps):
        d2 = ((xy - c) ** 2).sum(axis=1)
        dens += a * np.exp(-d2 / (2 * spread**2))
    dens *= total / dens.sum()
    if counts:
        return rng.poisson(dens).astype(float)
    return np.round(dens, 6)


def synthetic_ue_slots(
    xy: np.ndarray,
    slots: int,
    *,
    seed=None,
    start_hour: float = 8.0,
    hotspots: int = 5,
    total: float = 350.0,
    spread: float = 60.0,
    background: float = 0.1,
    counts: bool = False,
) -> np.ndarray:
    """UE weights per street point and hourly slot, shape (n, slots).

    Each hotspot has its own busy hour (drawn between 10:00 and 20:00) and follows a bell of 3 h
    around it, so the crowd moves over the day; the total per slot follows :func:`daily_profile`
    and peaks at ``total``. With ``counts`` the weights are Poisson counts.
    """
    rng = _rng(seed)
    n = len(xy)
    centres = xy[rng.choice(n, size=min(hotspots, n), replace=False)]
    amps = rng.uniform(0.5, 1.5, size=len(centres))
    peaks = rng.uniform(10.0, 20.0, size=len(centres))
    hours = (start_hour + np.arange(slots)) % 24
    shapes = np.stack(
        [a * np.exp(-((xy - c) ** 2).sum(axis=1) / (2 * spread**2)) for c, a in zip(centres, amps)]
    )
    activity = np.exp(-(((hours[None, :] - peaks[:, None]) / 3.0) ** 2))  # hotspots x slots
    dens = background + shapes.T @ activity  # n x slots
    level = daily_profile(slots, start_hour)
    dens *= (total * level / level.max()) / dens.sum(axis=0)
    if counts:
        return rng.poisson(dens).astype(float)
    return np.round(dens, 6)


def daily_profile(slots: int, start_hour: float = 8.0) -> np.ndarray:
    """Relative UE level per hourly slot from ``start_hour``: a weekday-like curve peaking at 16:00."""
    hours = (start_hour + np.arange(slots)) % 24
    return 0.15 + 0.85 * np.exp(-(((hours - 16.0) / 4.0) ** 2))


def trap_graph(gadgets: int = 1, heavy: float = 10.0, light: float = 9.9, spacing: float = 50.0):
    """Gadgets B - A - C on a line (A heavy, B and C light; gadgets 4 spacings apart).

    With coverage radius < spacing and spacing <= beta < 2 spacing, greedy takes every A and then
    nothing fits, while the optimum takes every B and C: ratio heavy / (2 light).
    """
    ids, xy, edges, lengths, ue = [], [], [], [], []
    for g in range(gadgets):
        base = 4 * g * spacing
        for j, (tag, w) in enumerate((("B", light), ("A", heavy), ("C", light))):
            ids.append(f"{tag}{g}" if gadgets > 1 else tag)
            xy.append((base + j * spacing, 0.0))
            ue.append(w)
        i = 3 * g
        edges += [(i, i + 1), (i + 1, i + 2)]
        lengths += [spacing, spacing]
        if g:
            edges.append((i - 1, i))
            lengths.append(2 * spacing)
    return ids, np.array(xy), np.array(edges), np.array(lengths, dtype=float), np.array(ue)


def drone_document(problem: str, ids, xy, edges, lengths, ue, **keys: Any) -> dict:
    """An instance document with the graph inline (ue: (n,) or (n, T)).

    From :data:`mobopt.instances.binary.BINARY_THRESHOLD` street points on (and ids all integers
    or all strings) the graph is given as arrays instead, ``street_graph: {arrays: {...}}``, with
    the same rounding; :func:`mobopt.problems.dump_instance` writes them to an ``.npz`` file.
    """
    from mobopt.instances.binary import BINARY_THRESHOLD

    ue = np.asarray(ue, dtype=float)
    if len(ids) >= BINARY_THRESHOLD:
        graph = _graph_arrays(ids, xy, edges, lengths, ue)
        if graph is not None:
            doc = {"problem": problem}
            doc.update({k: v for k, v in keys.items() if v is not None})
            doc["street_graph"] = {"arrays": graph}
            return doc
    nodes = []
    for i, nid in enumerate(ids):
        w = ue[i]
        nodes.append(
            {
                "id": nid if isinstance(nid, (int, str)) else int(nid),
                "x": round(float(xy[i][0]), 3),
                "y": round(float(xy[i][1]), 3),
                "ue": float(w) if ue.ndim == 1 else [float(v) for v in w],
            }
        )
    e = [
        {"u": ids[int(a)], "v": ids[int(b)], "length": round(float(ln), 4)}
        for (a, b), ln in zip(edges, lengths)
    ]
    doc = {"problem": problem}
    doc.update({k: v for k, v in keys.items() if v is not None})
    doc["street_graph"] = {"nodes": nodes, "edges": e}
    return doc


def _graph_arrays(ids, xy, edges, lengths, ue) -> dict | None:
    """The ``arrays`` form of :func:`drone_document` (None for ids of mixed kinds)."""
    if all(isinstance(i, (int, np.integer)) and not isinstance(i, bool) for i in ids):
        id_arr = np.asarray(ids, dtype=np.int64)
    elif all(isinstance(i, str) for i in ids):
        id_arr = np.asarray(ids, dtype=str)
    else:
        return None
    return {
        "node_ids": id_arr,
        "xy": np.round(np.asarray(xy, dtype=float).reshape(-1, 2), 3),
        "edges": np.asarray(edges, dtype=np.int64).reshape(-1, 2),
        "lengths": np.round(np.asarray(lengths, dtype=float), 4),
        "ue": ue,
    }


def _corner_nodes(xy: np.ndarray, ids) -> list:
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    out = []
    for cx, cy in ((lo[0], lo[1]), (hi[0], lo[1]), (lo[0], hi[1]), (hi[0], hi[1])):
        j = int(np.argmin((xy[:, 0] - cx) ** 2 + (xy[:, 1] - cy) ** 2))
        if ids[j] not in out:
            out.append(ids[j])
    return out


def generate_drones(
    problem: str,
    *,
    seed=0,
    family: str = "grid",
    rows: int = 10,
    cols: int = 10,
    spacing: float = 20.0,
    n: int = 200,
    side: float = 500.0,
    link_radius: float = 60.0,
    graph: str = "campolide",
    window_width: float | None = None,
    window_height: float | None = None,
    k: int | None = 4,
    beta: Any = None,
    gamma: float = 0.9,
    coverage_radius: float | None = None,
    hotspots: int = 5,
    total_ue: float = 350.0,
    spread: float = 60.0,
    counts: bool = False,
    slots: int = 1,
    start_hour: float = 8.0,
    speed: float = 4.0,
    recharge: str = "corners",
    gadgets: int = 1,
    tries: int = 2000,
    name: str | None = None,
    osm: str | None = None,
    place: str | None = None,
    bbox=None,
    ue_file: str | None = None,
) -> dict:
    rng = np.random.default_rng(seed)
    if family == "trap-search":
        raise InstanceError(
            "family 'trap-search' runs a solver: use mobopt.solvers.drones.search_greedy_trap",
            "family",
        )
    if family == "trap":
        ids, xy, edges, lengths, ue = trap_graph(gadgets)
        keys = dict(
            name=name or f"{problem}-trap-{gadgets}", seed=seed, coverage_radius=10.0, beta=60.0
        )
        if problem in ("kdd", "ekdd"):
            keys["k"] = 2 * gadgets
        if problem == "mindd":
            keys["gamma"] = gamma
        return drone_document(problem, ids, xy, edges, lengths, ue, **keys)
    from mobopt.core.limits import check_memory

    if family in ("grid", "rgg", "random-geometric"):
        n_nodes = int(rows) * int(cols) if family == "grid" else int(n)
        # ~12 KiB per street point: measured peak of generating, loading and solving a 300 x 300 grid
        check_memory(
            12 * 1024 * float(n_nodes),
            f"a {family} street graph of {n_nodes:,} points",
            "rows" if family == "grid" else "n",
        )
    if family == "grid":
        ids, xy, edges, lengths = grid_graph(int(rows), int(cols), float(spacing))
    elif family in ("rgg", "random-geometric"):
        ids, xy, edges, lengths = random_geometric_graph(
            int(n), float(side), float(link_radius), rng
        )
    elif family == "street":
        ids, xy, edges, lengths = street_graph(graph)
        if window_width is not None or window_height is not None:
            ids, xy, edges, lengths = clip_street_graph(
                ids, xy, edges, lengths, window_width, window_height
            )
    elif family == "osm":
        from mobopt.instances import osm as osm_io

        if osm is None and place is None:
            raise InstanceError("family osm needs --osm FILE (or --place NAME)", "osm")
        og = osm_io.read_osm(osm, bbox=bbox) if osm else osm_io.read_place(place, bbox=bbox)
        ids, xy, edges, lengths = og.ids, og.xy, og.edges, og.lengths
    else:
        raise InstanceError(
            f"unknown family {family!r}; use grid, rgg, street, osm, trap or trap-search", "family"
        )
    for key, value in (("osm", osm), ("place", place), ("bbox", bbox), ("ue_file", ue_file)):
        if family != "osm" and value is not None:
            raise InstanceError(f"only family osm takes {key} (family is {family!r})", key)
    if ue_file is not None:
        points, weights = osm_io.read_points(ue_file)
        ue = osm_io.snap_weights(og, points, weights)
        if int(slots) > 1:
            ue = np.repeat(ue[:, None], int(slots), axis=1)
    elif int(slots) > 1:
        ue = synthetic_ue_slots(
            np.asarray(xy),
            int(slots),
            seed=rng,
            start_hour=float(start_hour),
            hotspots=int(hotspots),
            total=float(total_ue),
            spread=float(spread),
            counts=bool(counts),
        )
    else:
        ue = synthetic_ue(
            xy,
            seed=rng,
            hotspots=int(hotspots),
            total=float(total_ue),
            spread=float(spread),
            counts=bool(counts),
        )
    keys: dict[str, Any] = {
        "name": name or f"{problem}-{family}-s{seed}",
        "seed": int(seed) if seed is not None else None,
    }
    if family == "osm":
        source = osm or place
        keys["description"] = (
            f"street graph from OpenStreetMap ({source}; {len(ids)} nodes, {len(edges)} edges), "
            f"{osm_io.ODBL_CREDIT}; UE "
            + (f"points from {ue_file} snapped to the nearest node" if ue_file else "hotspots")
        )
    if coverage_radius is not None:
        keys["coverage_radius"] = float(coverage_radius)
    if problem != "sdd":
        if beta is None or beta == "gmax":
            from mobopt.physics.radio import RadioModel

            beta = (
                coverage_radius if coverage_radius is not None else round(RadioModel().g_max_m, 4)
            )
        keys["beta"] = float(beta)
    if problem in ("kdd", "ekdd"):
        keys["k"] = int(k)
    if problem == "mindd":
        keys["gamma"] = float(gamma)
    if problem == "ekdd":
        if recharge == "corners":
            keys["recharge_nodes"] = _corner_nodes(np.asarray(xy), ids)
        else:
            count = float(recharge)
            if not count.is_integer() or not 1 <= count <= len(ids):
                raise InstanceError(
                    f"recharge must be 'corners' or a whole number of poles from 1 to the "
                    f"{len(ids)} street points, got {recharge!r}",
                    "recharge",
                )
            keys["recharge_nodes"] = [
                ids[int(i)] for i in rng.choice(len(ids), size=int(count), replace=False)
            ]
        keys["speed"] = float(speed)
    return drone_document(problem, ids, xy, edges, lengths, ue, **keys)
