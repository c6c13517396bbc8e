r"""Minimum-threat navigation (thesis ch. 4 §4.7): data, YAML, generator and the evaluator.

A Dubins aircraft of minimum turning radius :math:`R_{min}` flies inside a closed convex region
:math:`M` from a start point :math:`p_0` (with heading :math:`\alpha_0`, or a free heading) to a
destination :math:`F`. Agent :math:`i` at :math:`P_i` threatens every point at distance
:math:`d < R_i` with :math:`f_i(d) = 1 - d/R_i` (``threat: linear``; 0 beyond). The objective is
lexicographic: first the path's maximum threat
:math:`\theta = \max_{i,t} f_i(|p(t) - P_i|)`, then its length.

Instance YAML::

    problem: min-threat
    region: {rectangle: [0, 0, 200, 60]}     # [x_min, y_min, x_max, y_max]; or {circle: [x, y, r]}
                                             # or {polygon: [[x, y], ...]} (convex)
    start: {x: 180, y: 30, heading: 3.14159} # heading in rad; omit it for a free heading
    destination: {x: 20, y: 30}
    turn_radius: 3.0                         # or speed: 1.5 with max_turn_rate: 0.5 (R = v / u)
    agents: [{x: 100, y: 27, radius: 40}]    # optional id; radius > turn_radius
    threat: linear

Solution: ``{"threat": theta, "length": L, "path": [pieces]}`` with the pieces of
:mod:`mobopt.geometry.paths` (lines and arcs). :func:`evaluate_min_threat` judges it from the
instance alone: the path must start at :math:`p_0` (with the heading :math:`\alpha_0` when one is
given), end at :math:`F`, be smooth (headings equal at every junction), turn on arcs of radius
:math:`\ge R_{min}`, and stay in :math:`M`. Its threat is exact: the minimum distance from each
agent to each piece is in closed form (point–segment, point–arc), and :math:`f_i` is decreasing,
so :math:`\theta = \max_{i,k} f_i(\min_{x \in \text{piece } k} |x - P_i|)`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from mobopt.core.errors import InstanceError
from mobopt.core.results import Evaluation
from mobopt.geometry.arcs import Arc
from mobopt.geometry.distances import point_arc_distances as _pad
from mobopt.geometry.distances import point_segment_distances as _psd
from mobopt.geometry.paths import is_smooth, path_from_json, path_length
from mobopt.geometry.primitives import EPS, Pose, angle_diff
from mobopt.geometry.regions import ConvexRegion, convexity_defect
from mobopt.geometry.tangents import pose_circles
from mobopt.instances.schema import Fields

__all__ = [
    "PROBLEM_ID",
    "THREATS",
    "MinThreatInstance",
    "threat_at",
    "piece_threats",
    "evaluate_min_threat",
    "read_min_threat",
    "write_min_threat",
    "summarize_min_threat",
    "generate_min_threat",
    "region_from_spec",
]

PROBLEM_ID = "min-threat"
THREATS = ("linear",)


def region_from_spec(spec: Mapping[str, Any], where: str = "region") -> ConvexRegion:
    """A :class:`ConvexRegion` from ``{rectangle: [...]}``, ``{circle: [...]}`` or ``{polygon: [...]}``
    (InstanceError naming the field otherwise)."""
    if not isinstance(spec, Mapping) or len(spec) != 1:
        raise InstanceError(
            "give exactly one of rectangle: [x_min, y_min, x_max, y_max], "
            "circle: [x, y, r] or polygon: [[x, y], ...]",
            where,
        )
    ((kind, value),) = spec.items()
    name = f"{where}.{kind}"

    def nums(v, count=None):
        if not isinstance(v, (list, tuple)) or (count is not None and len(v) != count):
            raise InstanceError(f"expected a list of {count} numbers, got {v!r}", name)
        out = []
        for x in v:
            if (
                isinstance(x, bool)
                or not isinstance(x, (int, float))
                or not math.isfinite(float(x))
            ):
                raise InstanceError(f"expected finite numbers, got {x!r}", name)
            out.append(float(x))
        return out

    try:
        if kind == "rectangle":
            return ConvexRegion.rectangle(*nums(value, 4))
        if kind == "circle":
            return ConvexRegion.circle(*nums(value, 3))
        if kind == "polygon":
            if not isinstance(value, (list, tuple)):
                raise InstanceError(f"expected a list of [x, y] points, got {value!r}", name)
            pts = [nums(p, 2) for p in value]
            why = convexity_defect(pts)
            if why is not None:
                raise InstanceError(f"the region must be convex: {why}", name)
            return ConvexRegion.polygon(pts)
    except ValueError as exc:
        if isinstance(exc, InstanceError):
            raise
        raise InstanceError(str(exc), name) from None
    raise InstanceError(f"unknown region kind {kind!r}; use rectangle, circle or polygon", where)


def region_to_spec(region: ConvexRegion, original: Mapping[str, Any] | None = None) -> dict:
    if region.kind == "circle":
        return {"circle": [region.center[0], region.center[1], region.radius]}
    if region.kind == "rectangle":
        x0, y0, x1, y1 = region.bounds
        return {"rectangle": [x0, y0, x1, y1]}
    return {"polygon": [[float(x), float(y)] for x, y in region.vertices]}


@dataclass(frozen=True)
class MinThreatInstance:
    """One minimum-threat instance (validated in ``__post_init__``).

    Attributes
    ----------
    region : ConvexRegion
    start : (float, float)
    heading : float or None
        Initial heading :math:`\\alpha_0` (rad); None = free.
    destination : (float, float)
    turn_radius : float
        :math:`R_{min}`.
    agents : tuple of (x, y, radius)
    agent_ids : tuple
    threat : str
        ``"linear"``: :math:`f_i(d) = \\max(0, 1 - d/R_i)`.
    """

    region: ConvexRegion
    start: tuple
    heading: float | None
    destination: tuple
    turn_radius: float
    agents: tuple
    agent_ids: tuple = ()
    threat: str = "linear"
    name: str = "unnamed"
    seed: int | None = None
    description: str = ""
    problem: str = field(default=PROBLEM_ID, init=False)

    def __post_init__(self):
        if not self.agent_ids:
            object.__setattr__(self, "agent_ids", tuple(range(len(self.agents))))
        if len(self.agent_ids) != len(self.agents):
            raise InstanceError("one id per agent", "agents")
        if len(set(self.agent_ids)) != len(self.agent_ids):
            raise InstanceError("agent ids must be unique", "agents")
        if self.threat not in THREATS:
            raise InstanceError(
                f"must be one of {', '.join(THREATS)}; got {self.threat!r}", "threat"
            )
        if not (math.isfinite(self.turn_radius) and self.turn_radius > 0):
            raise InstanceError(f"must be > 0, got {self.turn_radius!r}", "turn_radius")
        tol = 1e3 * EPS * self.scale
        for key, p in (("start", self.start), ("destination", self.destination)):
            if not bool(self.region.contains([p], tol)[0]):
                raise InstanceError(f"({p[0]:g}, {p[1]:g}) lies outside the region", key)
        if (
            math.hypot(self.start[0] - self.destination[0], self.start[1] - self.destination[1])
            <= tol
        ):
            raise InstanceError("the destination coincides with the start", "destination")
        for i, (_x, _y, r) in enumerate(self.agents):
            if not r > self.turn_radius:
                raise InstanceError(
                    f"the threat radius {r:g} must exceed the turn radius {self.turn_radius:g} "
                    "(Assumption 1 of Theorem 1: R_i > R_min)",
                    f"agents[{i}].radius",
                )

    # -- derived ---------------------------------------------------------------------------------
    @cached_property
    def positions(self) -> np.ndarray:
        a = np.array([(x, y) for x, y, _ in self.agents], dtype=float).reshape(-1, 2)
        a.setflags(write=False)
        return a

    @cached_property
    def radii(self) -> np.ndarray:
        a = np.array([r for _, _, r in self.agents], dtype=float).reshape(-1)
        a.setflags(write=False)
        return a

    @property
    def n(self) -> int:
        return len(self.agents)

    @cached_property
    def scale(self) -> float:
        vals = [
            self.region.scale,
            abs(self.start[0]),
            abs(self.start[1]),
            abs(self.destination[0]),
            abs(self.destination[1]),
            self.turn_radius,
        ]
        if self.agents:
            vals += [float(np.abs(self.positions).max()), float(self.radii.max())]
        return max([1.0] + vals)

    @property
    def identical_radii(self) -> bool:
        return self.n == 0 or bool(np.all(self.radii == self.radii[0]))

    def start_circles(self):
        """The two initial turning circles ``[((x, y), s), ...]`` (empty for a free heading)."""
        if self.heading is None:
            return []
        return list(
            pose_circles(Pose(self.start[0], self.start[1], self.heading), self.turn_radius)
        )


# --- threat ---------------------------------------------------------------------------------------
def threat_at(inst: MinThreatInstance, points) -> np.ndarray:
    r"""The threat field :math:`T(x) = \max_i \max(0, 1 - |x - P_i|/R_i)` at each point."""
    P = np.asarray(points, dtype=float).reshape(-1, 2)
    if inst.n == 0:
        return np.zeros(len(P))
    out = np.zeros(len(P))
    step = max(1, 2_000_000 // max(1, inst.n))
    for k in range(0, len(P), step):
        Q = P[k : k + step]
        d = np.hypot(
            Q[:, None, 0] - inst.positions[None, :, 0], Q[:, None, 1] - inst.positions[None, :, 1]
        )
        out[k : k + step] = np.maximum(0.0, 1.0 - d / inst.radii[None, :]).max(axis=1)
    return out


def piece_threats(inst: MinThreatInstance, pieces) -> np.ndarray:
    r"""``(pieces, agents)`` array of :math:`f_i(\operatorname{dist}(P_i, \text{piece}))`: the exact
    maximum threat of agent ``i`` on each piece (closed-form point–segment and point–arc
    distances; :math:`f_i` decreases with the distance)."""
    if inst.n == 0 or not pieces:
        return np.zeros((len(pieces), inst.n))
    P = inst.positions
    rows = []
    for pc in pieces:
        if isinstance(pc, Arc):
            d = _pad(
                P,
                np.asarray(pc.center)[None],
                np.full(len(P), pc.radius),
                np.full(len(P), pc.start_angle),
                np.full(len(P), pc.sweep),
            )
        else:
            d = _psd(P, np.asarray(pc.start)[None], np.asarray(pc.end)[None])
        f = 1.0 - np.asarray(d) / inst.radii
        rows.append(np.where(f > 1e-12, f, 0.0))  # tangent to a full disk: threat exactly 0
    return np.array(rows)


def evaluate_min_threat(inst: MinThreatInstance, solution: Mapping[str, Any]) -> Evaluation:
    """Independent judge of ``{"threat": θ, "length": L, "path": [pieces]}`` (see the module
    docstring). The objective is the recomputed maximum threat; ``length`` is a metric."""
    if not isinstance(solution, Mapping) or "path" not in solution:
        return Evaluation(False, None, ("solution has no 'path'",))
    try:
        pieces = path_from_json(solution["path"])
    except ValueError as exc:
        return Evaluation(False, None, (f"path: {exc}",))
    pieces = [p for p in pieces if p.length > 0]
    if not pieces:
        return Evaluation(False, None, ("the path is empty",))
    scale = inst.scale
    ptol = 1e-6 * scale
    v: list[str] = []
    s, f = pieces[0].start_point, pieces[-1].end_point
    if math.hypot(s[0] - inst.start[0], s[1] - inst.start[1]) > ptol:
        v.append(
            f"the path starts at ({s[0]:.6g}, {s[1]:.6g}), not at the start ({inst.start[0]:g}, {inst.start[1]:g})"
        )
    if math.hypot(f[0] - inst.destination[0], f[1] - inst.destination[1]) > ptol:
        v.append(
            f"the path ends at ({f[0]:.6g}, {f[1]:.6g}), not at the destination "
            f"({inst.destination[0]:g}, {inst.destination[1]:g})"
        )
    if inst.heading is not None and angle_diff(pieces[0].start_heading, inst.heading) > 1e-6:
        v.append(
            f"the initial heading {pieces[0].start_heading:.6g} differs from alpha0 = {inst.heading:.6g}"
        )
    if not is_smooth(pieces, tol=ptol, angle_tol=1e-6):
        v.append("the path is not smooth (a heading or position jumps at a junction)")
    arcs = [p for p in pieces if isinstance(p, Arc)]
    tight = [p.radius for p in arcs if p.radius < inst.turn_radius * (1 - 1e-9)]
    if tight:
        v.append(
            f"an arc of radius {min(tight):.6g} < turn radius {inst.turn_radius:g} (curvature bound)"
        )
    reg = inst.region
    for k, p in enumerate(pieces):
        if isinstance(p, Arc):
            ok = reg.arcs_inside([p.center], [p.radius], [p.start_angle], [p.sweep], ptol)[0]
        else:
            ok = reg.segments_inside([p.start], [p.end], ptol)[0]
        if not ok:
            v.append(f"piece {k} leaves the region")
            break
    length = path_length(pieces)
    th = piece_threats(inst, pieces)
    theta = float(th.max()) if th.size else 0.0
    claimed_len = solution.get("length")
    if isinstance(claimed_len, (int, float)) and not isinstance(claimed_len, bool):
        if not math.isclose(float(claimed_len), length, rel_tol=1e-6, abs_tol=1e-6):
            v.append(f"claimed length {claimed_len:.9g} differs from the path's {length:.9g}")
    metrics: dict[str, Any] = {"length": length, "pieces": len(pieces), "threat": theta}
    if th.size:
        k, i = np.unravel_index(int(np.argmax(th)), th.shape)
        metrics["binding_agent"] = inst.agent_ids[int(i)] if theta > 0 else None
    metrics["min_arc_radius"] = min((p.radius for p in arcs), default=None)
    return Evaluation(not v, theta, tuple(v), metrics)


# --- YAML -----------------------------------------------------------------------------------------
def _point(f: Fields, key: str, *, heading: bool = False):
    g = f.sub(key)
    x = g.req("x", float)
    y = g.req("y", float)
    h = g.opt("heading", float, None) if heading else None
    g.done()
    return (x, y), h


#: Largest coordinate or length (m) accepted: the geometry multiplies two of them, and 1e9 m
#: keeps every product (and Qhull's) far from overflow.
MAX_LENGTH = 1e9


def _too_large(value, path: str) -> str | None:
    """The dotted path of the first number in ``value`` beyond :data:`MAX_LENGTH` in size."""
    if isinstance(value, bool):
        return None
    if isinstance(value, (int, float)):
        return path if not abs(value) <= MAX_LENGTH else None
    if isinstance(value, Mapping):
        items = value.items()
    elif isinstance(value, (list, tuple)):
        items = enumerate(value)
    else:
        return None
    for k, v in items:
        bad = _too_large(v, f"{path}.{k}" if isinstance(k, str) else f"{path}[{k}]")
        if bad:
            return bad
    return None


def read_min_threat(f: Fields, *, name: str, base_dir: Path) -> MinThreatInstance:
    for key in ("region", "start", "destination", "turn_radius", "agents"):
        bad = _too_large(f.raw(key, None), key) if f.has(key) else None
        if bad:
            raise f.error(bad, f"coordinates and lengths must be at most {MAX_LENGTH:g} m in size")
    region = region_from_spec(f.raw("region"), f._name("region"))
    start, heading = _point(f, "start", heading=True)
    dest, _ = _point(f, "destination")
    if f.has("turn_radius"):
        for k in ("speed", "max_turn_rate"):
            if f.has(k):
                raise f.error(k, "give either turn_radius or speed with max_turn_rate, not both")
        turn = f.req("turn_radius", float, min=0, min_exclusive=True)
    elif f.has("speed") or f.has("max_turn_rate"):
        v = f.req("speed", float, min=0, min_exclusive=True)
        u = f.req("max_turn_rate", float, min=0, min_exclusive=True)
        turn = v / u
        if not (math.isfinite(turn) and turn <= MAX_LENGTH):
            raise f.error(
                "speed",
                f"speed / max_turn_rate = {turn:g} m is not a usable turning radius (at most "
                f"{MAX_LENGTH:g} m)",
            )
    else:
        raise f.error("turn_radius", "required key is missing (or give speed and max_turn_rate)")
    agents, ids = [], []
    for i, a in enumerate(f.items("agents", [])):
        x = a.req("x", float)
        y = a.req("y", float)
        r = a.req("radius", float, min=0, min_exclusive=True)
        aid = a.opt("id", None, i)
        if isinstance(aid, bool) or not isinstance(aid, (int, str)):
            raise a.error("id", f"expected an integer or a string, got {aid!r}")
        a.done()
        agents.append((x, y, r))
        ids.append(aid)
    if len(set(ids)) != len(ids):
        dup = next(x for x in ids if ids.count(x) > 1)
        raise f.error("agents", f"agent id {dup!r} appears twice")
    threat = f.opt("threat", str, "linear", choices=THREATS)
    seed = f.data.get("seed")
    desc = f.data.get("description") or ""
    return MinThreatInstance(
        region,
        start,
        heading,
        dest,
        turn,
        tuple(agents),
        tuple(ids),
        threat,
        name=name,
        seed=seed if isinstance(seed, int) else None,
        description=str(desc),
    )


def write_min_threat(inst: MinThreatInstance) -> dict:
    doc: dict[str, Any] = {}
    if inst.seed is not None:
        doc["seed"] = inst.seed
    if inst.description:
        doc["description"] = inst.description
    start = {"x": inst.start[0], "y": inst.start[1]}
    if inst.heading is not None:
        start["heading"] = inst.heading
    agents = []
    for aid, (x, y, r) in zip(inst.agent_ids, inst.agents):
        agents.append({"id": aid, "x": x, "y": y, "radius": r})
    doc.update(
        {
            "region": region_to_spec(inst.region),
            "start": start,
            "destination": {"x": inst.destination[0], "y": inst.destination[1]},
            "turn_radius": inst.turn_radius,
            "agents": agents,
            "threat": inst.threat,
        }
    )
    return doc


def summarize_min_threat(inst: MinThreatInstance) -> str:
    x0, y0, x1, y1 = inst.region.bounds
    head = "free heading" if inst.heading is None else f"heading {inst.heading:.4g} rad"
    radii = (
        "no agents"
        if inst.n == 0
        else (
            f"{inst.n} agents, radius {inst.radii[0]:g}"
            if inst.identical_radii
            else f"{inst.n} agents, radii {inst.radii.min():g}..{inst.radii.max():g}"
        )
    )
    return (
        f"region: {inst.region.kind} [{x0:g}, {y0:g}] x [{x1:g}, {y1:g}]; start ({inst.start[0]:g}, "
        f"{inst.start[1]:g}), {head}; destination ({inst.destination[0]:g}, {inst.destination[1]:g})\n"
        f"turn radius {inst.turn_radius:g} m; {radii}; threat {inst.threat} (f = 1 - d/R)"
    )


# --- generator ------------------------------------------------------------------------------------
def generate_min_threat(
    seed: int = 0,
    *,
    agents: int = 10,
    width: float = 200.0,
    height: float = 60.0,
    radius: float = 12.0,
    radius_spread: float = 0.0,
    turn_radius: float = 3.0,
    free_heading: bool = False,
    name: str | None = None,
) -> dict:
    """A random corridor: ``agents`` agents uniform in the middle 70 % of a ``width x height``
    rectangle (radii ``radius * (1 + U(-spread, spread))``), the start on the right at mid height
    flying west (heading pi, or free), the destination on the left. Agents are kept out of the
    disks of radius ``R_i + 2 turn_radius`` around the start and ``R_i`` around the destination
    (re-drawn), so no instance starts or ends inside a threat disk."""
    from mobopt.core.limits import check_memory

    for key, v in (("width", width), ("height", height), ("radius", radius)):
        if not (math.isfinite(v) and v <= MAX_LENGTH):
            raise InstanceError(f"must be at most {MAX_LENGTH:g} m, got {v:g}", key)
    if not width > 6 * turn_radius:
        raise InstanceError(
            f"a {width:g} m corridor leaves no room to turn (width must exceed 6 turn_radius = "
            f"{6 * turn_radius:g} m)",
            "width",
        )
    check_memory(1000.0 * agents, f"{agents:,} agents", "agents")  # the document, then the model
    rng = np.random.default_rng(seed)
    sx, sy = width - max(0.08 * width, 3 * turn_radius), height / 2
    fx, fy = min(0.08 * width, width / 3), height / 2
    out = []
    for i in range(agents):
        for _ in range(1000):
            r = (
                radius * (1.0 + rng.uniform(-radius_spread, radius_spread))
                if radius_spread
                else radius
            )
            r = max(r, 1.05 * turn_radius)
            x = rng.uniform(0.15 * width, 0.85 * width)
            y = rng.uniform(0.0, height)
            if math.hypot(x - sx, y - sy) > r + 2 * turn_radius and math.hypot(x - fx, y - fy) > r:
                break
        out.append(
            {
                "id": i,
                "x": round(float(x), 3),
                "y": round(float(y), 3),
                "radius": round(float(r), 3),
            }
        )
    start = {"x": sx, "y": sy}
    if not free_heading:
        start["heading"] = math.pi
    return {
        "problem": PROBLEM_ID,
        "name": name or f"min-threat-n{agents}-s{seed}",
        "seed": seed,
        "region": {"rectangle": [0.0, 0.0, width, height]},
        "start": start,
        "destination": {"x": fx, "y": fy},
        "turn_radius": turn_radius,
        "agents": out,
        "threat": "linear",
    }
