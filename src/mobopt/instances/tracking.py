r"""Sink tracking with a topology-preserving map and a robust EKF (thesis ch. 3): the instance.

A field of sensors (a grid, a uniform random layout, or explicit positions) hears a mobile sink
through the receiving-probability model :math:`C(d)` (:mod:`mobopt.physics.sensing`); the nodes
know only their hop counts to a few anchors, from which a topology-preserving map is built
(:mod:`mobopt.physics.tpm`). The sink moves by one of three seeded motion models; a filter tracks
it in the physical field or in the map and predicts it ``horizon`` samples ahead.

This module holds the data (:class:`TrackingInstance`), the motion models (the truth), the YAML
reader and writer, a generator, and the independent evaluator :func:`evaluate_tracking`, which
regenerates the truth from the instance alone and recomputes every error from the estimates a
method hands back.

Instance YAML (``docs/contract.md``, ``tracking``)::

    problem: tracking
    seed: 1                                  # seeds the layout and the random motion
    field: {width: 30, height: 30}           # m
    nodes: {layout: grid, rows: 25, cols: 22}    # or {layout: random, count: 550}
                                             # or [{id: 0, x: 1.0, y: 2.0}, ...]
    radio_range: 1.5                         # m: unit-disk radio graph for the hop counts
    anchors: {count: 5, rule: ens}           # or a list of node ids
    sensing: {d0: 1.5, a: 0.75, eta: 0.05, xi: 10, noise: 0.1}
    motion: {model: random, duration: 100, speed: [0.5, 1.5], segment: [5, 15]}
            # cv: start, velocity; ca: start, velocity, acceleration (all m, m/s, m/s^2)
    dt: 1.0                                  # s between samples
    filter: rekf                             # rekf | rekf-thesis | ekf (what simulate runs)
    epsilon: 0.1                             # K = epsilon I (0 = the EKF)
    domain: physical                         # or tpm
    horizon: 1                               # prediction m samples ahead (>= 1)
    weights: {N: 0.1, Q: 1.0, R: 1.0}        # N, Q, R as multiples of I
    gamma: 0.7                               # uncertainty gain (documents the IQC; see docs)
    state_model: cv                          # cv (4 states) or ca (6 states) in the filter
    integrator: discrete                     # discrete (information form) or continuous (solve_ivp)
    p_guard: {mode: cap, limit: 100}         # what to do when P escapes: cap | reset | none
    tpm_scale: links                         # raw (the thesis) | links | a number
    back_map_k: 3                            # nearest nodes of the back-map
    physical_measurement: distance           # distance (the thesis) or probability
    reacquire: true                          # restart the position when the track is lost (mobopt)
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
from mobopt.instances.schema import Fields

__all__ = [
    "PROBLEM_ID",
    "FILTERS",
    "DOMAINS",
    "MOTIONS",
    "TrackingInstance",
    "Truth",
    "motion_truth",
    "constant_acceleration_position",
    "read_tracking",
    "write_tracking",
    "generate_tracking",
    "summarize_tracking",
    "evaluate_tracking",
    "layout_positions",
]

PROBLEM_ID = "tracking"
FILTERS = ("rekf", "rekf-thesis", "ekf")
DOMAINS = ("physical", "tpm")
MOTIONS = ("cv", "ca", "random")
INTEGRATORS = ("discrete", "continuous")
GUARDS = ("cap", "reset", "none")
STATE_MODELS = ("cv", "ca")
MEASUREMENTS = ("distance", "probability")
#: Fine steps per sample used to integrate the random-direction motion (boundary turns included).
RANDOM_SUBSTEPS = 20
#: Largest number of samples of one run (memory and time of the evaluator stay small).
MAX_SAMPLES = 100_000


@dataclass(frozen=True)
class Truth:
    """The sink's true motion sampled every ``dt``: ``t`` (K+1,), ``pos`` (K+1, 2), ``vel``
    (K+1, 2) and, for the random motion, the segment starts ``turns`` (sample times in s)."""

    t: np.ndarray
    pos: np.ndarray
    vel: np.ndarray
    turns: tuple[float, ...] = ()


def constant_acceleration_position(t, start, velocity, acceleration) -> np.ndarray:
    r""":math:`p(t) = p_0 + v_0 t + \tfrac12 a t^2` for times ``t`` (K,), as (K, 2)."""
    t = np.asarray(t, dtype=float)[:, None]
    return (
        np.asarray(start, float)[None]
        + np.asarray(velocity, float)[None] * t
        + 0.5 * np.asarray(acceleration, float)[None] * t * t
    )


def _random_motion(
    spec: Mapping[str, Any], width: float, height: float, dt: float, samples: int, seed: int
) -> Truth:
    """Random direction with sharp turns at the boundary (the thesis's Motion 3).

    Segments of a uniform random duration in ``segment``; on each a uniform random heading and a
    uniform random speed in ``speed`` (with ``varying``, the speed moves linearly from one random
    speed to another over the segment). A sink that reaches the field's edge is reflected (a
    sharp turn). Integrated in :data:`RANDOM_SUBSTEPS` steps per sample, seeded by ``seed``.
    """
    rng = np.random.default_rng([int(seed), 7])
    vmin, vmax = spec["speed"]
    smin, smax = spec["segment"]
    h = dt / RANDOM_SUBSTEPS
    p = np.array(spec["start"], dtype=float)
    pos = np.empty((samples + 1, 2))
    vel = np.empty((samples + 1, 2))
    turns = []
    t_end_seg = -1.0
    t = 0.0
    heading = 0.0
    s0 = s1 = 0.0
    seg_start = seg_len = 0.0

    def new_segment(now):
        nonlocal heading, s0, s1, seg_start, seg_len, t_end_seg
        heading = float(rng.uniform(0.0, 2.0 * math.pi))
        s0 = float(rng.uniform(vmin, vmax))
        s1 = float(rng.uniform(vmin, vmax)) if spec["varying"] else s0
        seg_len = float(rng.uniform(smin, smax))
        seg_start = now
        t_end_seg = now + seg_len
        turns.append(round(now, 9))

    new_segment(0.0)
    direction = np.array([math.cos(heading), math.sin(heading)])

    def speed_at(now):
        frac = min(max((now - seg_start) / seg_len, 0.0), 1.0) if seg_len > 0 else 0.0
        return s0 + (s1 - s0) * frac

    for k in range(samples + 1):
        pos[k] = p
        vel[k] = speed_at(t) * direction
        if k == samples:
            break
        for _ in range(RANDOM_SUBSTEPS):
            if t >= t_end_seg - 1e-12:
                new_segment(t)
                direction = np.array([math.cos(heading), math.sin(heading)])
            v = speed_at(t + 0.5 * h)
            p = p + v * h * direction
            for axis, hi in ((0, width), (1, height)):
                if p[axis] < 0.0:
                    p[axis] = -p[axis]
                    direction[axis] = -direction[axis]
                elif p[axis] > hi:
                    p[axis] = 2.0 * hi - p[axis]
                    direction[axis] = -direction[axis]
            p = np.clip(p, 0.0, [width, height])
            t += h
    times = np.arange(samples + 1) * dt
    return Truth(times, pos, vel, tuple(turns))


def motion_truth(
    spec: Mapping[str, Any], width: float, height: float, dt: float, seed: int
) -> Truth:
    """The truth of one motion spec (see the module docstring), sampled every ``dt``."""
    samples = int(round(spec["duration"] / dt))
    t = np.arange(samples + 1) * dt
    model = spec["model"]
    if model == "cv":
        v = np.asarray(spec["velocity"], float)
        pos = np.asarray(spec["start"], float)[None] + v[None] * t[:, None]
        return Truth(t, pos, np.repeat(v[None], len(t), axis=0))
    if model == "ca":
        a = np.asarray(spec["acceleration"], float)
        pos = constant_acceleration_position(t, spec["start"], spec["velocity"], a)
        vel = np.asarray(spec["velocity"], float)[None] + a[None] * t[:, None]
        return Truth(t, pos, vel)
    return _random_motion(spec, width, height, dt, samples, seed)


def layout_positions(
    layout: Mapping[str, Any], width: float, height: float, seed: int
) -> np.ndarray:
    """Node positions (n, 2) of a ``grid`` (rows x cols, corners included) or ``random`` layout."""
    if layout["layout"] == "grid":
        xs = np.linspace(0.0, width, layout["cols"])
        ys = np.linspace(0.0, height, layout["rows"])
        gx, gy = np.meshgrid(xs, ys)
        return np.column_stack([gx.ravel(), gy.ravel()])
    rng = np.random.default_rng([int(layout.get("seed", seed)), 3])
    return rng.uniform([0.0, 0.0], [width, height], size=(layout["count"], 2))


@dataclass(frozen=True, eq=False)
class TrackingInstance:
    """One tracking instance (validated on construction; see the module docstring for the keys).

    ``xy`` (n, 2) are the node positions (m) and ``node_ids`` their ids; ``layout`` is the
    layout spec the positions came from (``None`` for explicit positions). ``anchor_ids`` are
    the given anchors (``None``: chosen by ``anchor_rule`` among ``anchor_count``).
    """

    width: float
    height: float
    xy: np.ndarray
    node_ids: tuple
    layout: Mapping[str, Any] | None
    radio_range: float
    anchor_ids: tuple | None
    anchor_count: int
    anchor_rule: str
    d0: float
    a: float
    eta: float
    xi: float
    noise: float
    motion: Mapping[str, Any]
    dt: float = 1.0
    filter: str = "rekf"
    epsilon: float = 0.1
    domain: str = "physical"
    horizon: int = 1
    weight_n: float = 0.1
    weight_q: float = 1.0
    weight_r: float = 1.0
    gamma: float = 0.7
    state_model: str = "cv"
    integrator: str = "discrete"
    p_guard: str = "cap"
    p_limit: float = 100.0
    tpm_scale: Any = "links"
    back_map_k: int = 3
    physical_measurement: str = "distance"
    reacquire: bool = True
    name: str = "unnamed"
    seed: int = 0
    problem: str = field(default=PROBLEM_ID, init=False)

    def __post_init__(self):
        checks = (
            ("field.width", self.width),
            ("field.height", self.height),
            ("radio_range", self.radio_range),
            ("sensing.d0", self.d0),
            ("sensing.a", self.a),
            ("dt", self.dt),
            ("weights.N", self.weight_n),
            ("weights.Q", self.weight_q),
            ("weights.R", self.weight_r),
            ("p_guard.limit", self.p_limit),
        )
        for key, val in checks:
            if not (isinstance(val, (int, float)) and math.isfinite(val) and val > 0):
                raise InstanceError(f"must be a positive finite number, got {val!r}", key)
        if not self.a < self.d0:
            raise InstanceError(
                f"the break point a = {self.a:g} must be below the sensing range d0 = {self.d0:g} "
                "(0 < a < d0)",
                "sensing.a",
            )
        for key, val in (
            ("epsilon", self.epsilon),
            ("sensing.eta", self.eta),
            ("sensing.xi", self.xi),
            ("sensing.noise", self.noise),
            ("gamma", self.gamma),
        ):
            if not (isinstance(val, (int, float)) and math.isfinite(val) and val >= 0):
                raise InstanceError(f"must be a finite number >= 0, got {val!r}", key)
        if not isinstance(self.horizon, int) or self.horizon < 1:
            raise InstanceError(
                f"must be an integer >= 1 (samples ahead), got {self.horizon!r}", "horizon"
            )
        for key, val, allowed in (
            ("filter", self.filter, FILTERS),
            ("domain", self.domain, DOMAINS),
            ("state_model", self.state_model, STATE_MODELS),
            ("integrator", self.integrator, INTEGRATORS),
            ("p_guard.mode", self.p_guard, GUARDS),
            ("physical_measurement", self.physical_measurement, MEASUREMENTS),
        ):
            if val not in allowed:
                raise InstanceError(f"must be one of {', '.join(allowed)}; got {val!r}", key)
        if not (
            self.tpm_scale in ("raw", "links")
            or (
                isinstance(self.tpm_scale, (int, float))
                and math.isfinite(self.tpm_scale)
                and self.tpm_scale > 0
            )
        ):
            raise InstanceError(
                f"must be raw, links or a positive number; got {self.tpm_scale!r}", "tpm_scale"
            )
        n = len(self.xy)
        if n < 3:
            raise InstanceError(f"at least 3 nodes are needed, got {n}", "nodes")
        if not isinstance(self.back_map_k, int) or not 1 <= self.back_map_k <= n:
            raise InstanceError(
                f"must be an integer in 1..{n}, got {self.back_map_k!r}", "back_map_k"
            )
        xy = np.asarray(self.xy)
        if not np.all(np.isfinite(xy)):
            raise InstanceError("node positions must be finite", "nodes")
        if (
            np.any(xy < -1e-9)
            or np.any(xy[:, 0] > self.width + 1e-9)
            or np.any(xy[:, 1] > self.height + 1e-9)
        ):
            raise InstanceError(
                f"every node must lie in the field [0, {self.width:g}] x [0, {self.height:g}]",
                "nodes",
            )
        samples = self.motion["duration"] / self.dt
        if not 1 <= samples <= MAX_SAMPLES:
            raise InstanceError(
                f"duration / dt = {samples:g} samples; must be in 1..{MAX_SAMPLES:,}",
                "motion.duration",
            )
        start = self.motion["start"]
        if not (0 <= start[0] <= self.width and 0 <= start[1] <= self.height):
            raise InstanceError(f"the start {list(start)} is outside the field", "motion.start")
        if self.horizon >= int(round(samples)):
            raise InstanceError(
                f"horizon {self.horizon} leaves no sample to predict in a run of "
                f"{int(round(samples))} samples",
                "horizon",
            )
        count = len(self.anchor_ids) if self.anchor_ids is not None else self.anchor_count
        if count < 3:
            raise InstanceError(f"a topology map needs at least 3 anchors, got {count}", "anchors")
        if count > n:
            raise InstanceError(f"{count} anchors but only {n} nodes", "anchors")
        if self.anchor_ids is not None:
            index = {nid: i for i, nid in enumerate(self.node_ids)}
            missing = [a for a in self.anchor_ids if a not in index]
            if missing:
                raise InstanceError(f"unknown node id {missing[0]!r}", "anchors")
            if len(set(self.anchor_ids)) != len(self.anchor_ids):
                raise InstanceError("an anchor is listed twice", "anchors")
        self._check_connected()

    def _check_connected(self) -> None:
        from mobopt.physics.tpm import connected

        ncomp, labels = connected(self.graph)
        if ncomp == 1:
            return
        sizes = np.bincount(labels)
        anchors = self.anchors
        comps = sorted({int(labels[a]) for a in anchors})
        if len(comps) > 1:
            msg = (
                f"the anchors lie in {len(comps)} different connected parts of the radio graph "
                f"(radio_range {self.radio_range:g} m): hop counts between them are infinite"
            )
        else:
            lost = int(len(labels) - sizes[comps[0]])
            first = self.node_ids[int(np.flatnonzero(labels != comps[0])[0])]
            msg = (
                f"{lost} node(s) (first: {first!r}) cannot reach the anchors over radio links of "
                f"{self.radio_range:g} m: raise radio_range or move them"
            )
        raise InstanceError(msg, "anchors")

    # -- derived data ----------------------------------------------------------------------------
    @property
    def n(self) -> int:
        return len(self.xy)

    @cached_property
    def graph(self):
        """The unit-disk radio graph (scipy sparse)."""
        from mobopt.physics.tpm import radio_graph

        return radio_graph(self.xy, self.radio_range)

    @cached_property
    def anchors(self) -> np.ndarray:
        """Anchor node indices: the given ids, or the ENS-style choice (start: the node nearest
        to the field's lower-left corner, a position-free rule would start anywhere)."""
        if self.anchor_ids is not None:
            index = {nid: i for i, nid in enumerate(self.node_ids)}
            return np.array([index[a] for a in self.anchor_ids], dtype=np.int64)
        from mobopt.physics.tpm import connected, ens_anchors

        _, labels = connected(self.graph)
        big = int(np.argmax(np.bincount(labels)))
        start = int(np.flatnonzero(labels == big)[0])
        try:
            return ens_anchors(self.graph, self.anchor_count, start=start)
        except ValueError as exc:
            raise InstanceError(str(exc), "anchors") from None

    @cached_property
    def tpm(self):
        """The topology-preserving map (:class:`mobopt.physics.tpm.TopologyMap`)."""
        from mobopt.physics.tpm import build_tpm

        try:
            return build_tpm(
                self.xy, self.radio_range, self.anchors, scale=self.tpm_scale, graph=self.graph
            )
        except ValueError as exc:
            raise InstanceError(str(exc), "anchors") from None

    def truth(self, seed: int | None = None) -> Truth:
        """The sink's true motion (the random motion draws from ``seed``, default the instance's)."""
        return motion_truth(
            self.motion,
            self.width,
            self.height,
            self.dt,
            self.motion.get("seed", self.seed) if seed is None else seed,
        )

    @cached_property
    def default_truth(self) -> Truth:
        return self.truth()

    def truth_tpm(self, truth: Truth) -> np.ndarray:
        """The sink's TC at every sample (eq. 8, neighbours = nodes within d0)."""
        return np.array([self.tpm.sink_tc(p, self.d0)[0] for p in truth.pos])


# --- the evaluator --------------------------------------------------------------------------------
def _points(sol: Mapping[str, Any], key: str, rows: int, violations: list) -> np.ndarray | None:
    raw = sol.get(key)
    if raw is None:
        violations.append(f"{key} is missing")
        return None
    try:
        arr = np.asarray(raw, dtype=float)
    except (TypeError, ValueError):
        violations.append(f"{key} is not a list of [x, y] points")
        return None
    if arr.shape != (rows, 2):
        violations.append(f"{key} has shape {arr.shape}, expected ({rows}, 2)")
        return None
    if not np.all(np.isfinite(arr)):
        violations.append(f"{key} has a non-finite entry (the filter diverged)")
        return None
    return arr


def required_nodes(tree, centres, radii) -> np.ndarray:
    """Definition 1: nodes inside the circle of radius = prediction error around each prediction
    (at least 1: the nearest node when the circle is empty)."""
    counts = np.array([len(tree.query_ball_point(c, r)) for c, r in zip(centres, radii)], dtype=int)
    return np.maximum(counts, 1)


def evaluate_tracking(inst: TrackingInstance, solution: Mapping[str, Any]) -> Evaluation:
    """Recompute the errors of a tracking solution from the instance alone.

    ``solution``: ``domain``, ``estimates`` (K+1 physical points, m), ``predictions`` (K+1-m
    physical points: the prediction made at sample k for sample k+m), and for the TPM domain
    ``estimates_tpm`` and ``predictions_tpm`` (map points), which must back-map to the physical
    ones. The truth is regenerated from the instance (seeded motion), and for the TPM domain the
    sink's map position from eq. 8. Objective: mean estimation error in metres (minimise).
    """
    violations: list[str] = []
    domain = solution.get("domain", inst.domain)
    if domain not in DOMAINS:
        return Evaluation(False, None, (f"unknown domain {domain!r}",))
    seed = solution.get("motion_seed")
    truth = inst.truth(None if seed is None else int(seed))
    rows = len(truth.t)
    m = inst.horizon if solution.get("horizon") is None else int(solution["horizon"])
    if not 1 <= m < rows:
        return Evaluation(False, None, (f"horizon {m} out of range",))
    est = _points(solution, "estimates", rows, violations)
    pred = _points(solution, "predictions", rows - m, violations)
    if est is None or pred is None:
        return Evaluation(False, None, tuple(violations))
    metrics: dict[str, Any] = {}
    tree = inst.tpm.tree_xy
    if domain == "tpm":
        est_t = _points(solution, "estimates_tpm", rows, violations)
        pred_t = _points(solution, "predictions_tpm", rows - m, violations)
        if est_t is None or pred_t is None:
            return Evaluation(False, None, tuple(violations))
        k = int(solution.get("back_map_k", inst.back_map_k))
        for key, mapped, given in (
            ("estimates", inst.tpm.back_map(est_t, k), est),
            ("predictions", inst.tpm.back_map(pred_t, k), pred),
        ):
            worst = float(np.max(np.hypot(*(mapped - given).T)))
            if worst > 1e-6:
                violations.append(
                    f"{key} differ from the back-map of {key}_tpm by up to {worst:.3g} m"
                )
        truth_t = inst.truth_tpm(truth)
        err_t = np.hypot(*(pred_t - truth_t[m:]).T)
        metrics["estimation_error_tpm_mean"] = float(np.mean(np.hypot(*(est_t - truth_t).T)))
        metrics["prediction_error_tpm_mean"] = float(np.mean(err_t))
        req = required_nodes(inst.tpm.tree_tc, pred_t, err_t)
    err = np.hypot(*(est - truth.pos).T)
    perr = np.hypot(*(pred - truth.pos[m:]).T)
    if domain == "physical":
        req = required_nodes(tree, pred, perr)
    metrics.update(
        {
            "estimation_error_mean": float(err.mean()),
            "estimation_error_max": float(err.max()),
            "estimation_error_steady": float(err[min(5, rows - 1) :].mean()),
            "prediction_error_mean": float(perr.mean()),
            "prediction_error_max": float(perr.max()),
            "required_nodes_mean": float(req.mean()),
            "nodes_for_full_detection": int(req.max()),
            "samples": rows,
        }
    )
    return Evaluation(not violations, float(err.mean()), tuple(violations), metrics)


# --- YAML -------------------------------------------------------------------------------------------
def _pair(f: Fields, key: str, default=None, *, positive=False) -> tuple[float, float] | None:
    raw = f.raw(key, default) if default is not None else f.raw(key)
    if not isinstance(raw, (list, tuple)) or len(raw) != 2:
        raise f.error(key, f"expected a pair [x, y], got {raw!r}")
    out = []
    for i, v in enumerate(raw):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise f.error(key, f"entry {i} is not a finite number: {v!r}")
        if positive and v < 0:
            raise f.error(key, f"entry {i} must be >= 0, got {v!r}")
        out.append(float(v))
    return out[0], out[1]


def _read_motion(f: Fields, width: float, height: float) -> dict:
    mf = f.sub("motion")
    model = mf.req("model", str, choices=MOTIONS)
    spec: dict[str, Any] = {
        "model": model,
        "duration": mf.req("duration", float, min=0, min_exclusive=True),
    }
    spec["start"] = _pair(mf, "start", [width / 2.0, height / 2.0] if model == "random" else None)
    if model in ("cv", "ca"):
        spec["velocity"] = _pair(mf, "velocity")
    if model == "ca":
        spec["acceleration"] = _pair(mf, "acceleration")
    if model == "random":
        spec["speed"] = _pair(mf, "speed", [0.5, 1.5], positive=True)
        spec["segment"] = _pair(mf, "segment", [5.0, 15.0], positive=True)
        if not spec["speed"][0] <= spec["speed"][1]:
            raise mf.error("speed", "expected [min, max] with min <= max")
        if not 0 < spec["segment"][0] <= spec["segment"][1]:
            raise mf.error("segment", "expected [min, max] seconds with 0 < min <= max")
        spec["varying"] = mf.opt("varying", bool, False)
        s = mf.opt("seed", int, None, min=0)
        if s is not None:
            spec["seed"] = s
    mf.done()
    return spec


#: Bytes per node besides the radio graph's pairs (positions, hop counts to the anchors, the
#: topology map, the filter's per-sample arrays), rounded up from 0.4 KB measured at 90,000 nodes.
BYTES_PER_NODE = 2048.0


def _check_size(count: int, width: float, height: float, radio, field: str) -> None:
    """Refuse a node layout whose radio graph cannot fit, before any position is drawn (a
    uniform layout's expected pairs within the radio range)."""
    from mobopt.core.limits import check_memory
    from mobopt.instances.cluster_protocol import BYTES_PER_PAIR

    try:
        r = float(radio)
        share = min(math.pi * r * r / (float(width) * float(height)), 1.0)
    except (TypeError, ValueError, ZeroDivisionError, OverflowError):
        return  # the field checks name the bad number
    if not math.isfinite(share):
        share = 1.0
    pairs = count * (count - 1) / 2 * share
    check_memory(
        BYTES_PER_PAIR * pairs + BYTES_PER_NODE * count,
        f"{count:,} nodes with ~{pairs:.3g} radio links",
        field,
    )


def read_tracking(f: Fields, *, name: str, base_dir: Path) -> TrackingInstance:
    seed = f.opt("seed", int, 0, min=0)
    ff = f.sub("field")
    width = ff.req("width", float, min=0, min_exclusive=True)
    height = ff.req("height", float, min=0, min_exclusive=True)
    ff.done()
    raw_nodes = f.raw("nodes")
    layout = None
    if isinstance(raw_nodes, Mapping):
        nf = f.sub("nodes")
        kind = nf.req("layout", str, choices=("grid", "random"))
        if kind == "grid":
            layout = {
                "layout": "grid",
                "rows": nf.req("rows", int, min=2),
                "cols": nf.req("cols", int, min=2),
            }
        else:
            layout = {"layout": "random", "count": nf.req("count", int, min=3)}
            s = nf.opt("seed", int, None, min=0)
            if s is not None:
                layout["seed"] = s
        nf.done()
        count = layout["rows"] * layout["cols"] if kind == "grid" else layout["count"]
        if count > 5_000_000:
            raise nf.error(None, f"{count:,} nodes; at most 5,000,000")
        _check_size(count, width, height, f.raw("radio_range"), "nodes")
        xy = layout_positions(layout, width, height, seed)
        ids = tuple(range(len(xy)))
    else:
        items = f.items("nodes")
        pts, ids_l = [], []
        for k, it in enumerate(items):
            nid = it.req("id")
            if isinstance(nid, bool) or not isinstance(nid, (int, str)):
                raise f.error(f"nodes[{k}].id", f"expected an integer or a string, got {nid!r}")
            ids_l.append(nid)
            pts.append((it.req("x", float), it.req("y", float)))
            it.done()
        if len(set(ids_l)) != len(ids_l):
            raise f.error("nodes", "a node id is used twice")
        xy = np.asarray(pts, dtype=float).reshape(-1, 2)
        ids = tuple(ids_l)
    radio = f.req("radio_range", float, min=0, min_exclusive=True)
    raw_anchors = f.raw("anchors", {"count": 5, "rule": "ens"})
    if isinstance(raw_anchors, (list, tuple)):
        for k, a in enumerate(raw_anchors):
            if isinstance(a, bool) or not isinstance(a, (int, str)):
                raise f.error(f"anchors[{k}]", f"expected a node id (integer or string), got {a!r}")
        anchor_ids, anchor_count, rule = tuple(raw_anchors), len(raw_anchors), "given"
    else:
        af = f.sub("anchors")
        anchor_count = af.opt("count", int, 5, min=1)
        rule = af.opt("rule", str, "ens", choices=("ens",))
        af.done()
        anchor_ids = None
    sf = f.sub("sensing")
    d0 = sf.req("d0", float, min=0, min_exclusive=True)
    a = sf.req("a", float, min=0, min_exclusive=True)
    eta = sf.opt("eta", float, 0.05, min=0)
    xi = sf.opt("xi", float, 10.0, min=0)
    noise = sf.opt("noise", float, 0.1, min=0)
    sf.done()
    motion = _read_motion(f, width, height)
    weights = f.sub("weights", {})
    wn = weights.opt("N", float, 0.1, min=0, min_exclusive=True)
    wq = weights.opt("Q", float, 1.0, min=0, min_exclusive=True)
    wr = weights.opt("R", float, 1.0, min=0, min_exclusive=True)
    weights.done()
    guard = f.sub("p_guard", {})
    mode = guard.opt("mode", str, "cap", choices=GUARDS)
    limit = guard.opt("limit", float, 100.0, min=0, min_exclusive=True)
    guard.done()
    scale = f.raw("tpm_scale", "links")
    if isinstance(scale, str) and scale not in ("raw", "links"):
        raise f.error("tpm_scale", f"must be raw, links or a positive number; got {scale!r}")
    return TrackingInstance(
        width=width,
        height=height,
        xy=xy,
        node_ids=ids,
        layout=layout,
        radio_range=radio,
        anchor_ids=anchor_ids,
        anchor_count=anchor_count,
        anchor_rule=rule,
        d0=d0,
        a=a,
        eta=eta,
        xi=xi,
        noise=noise,
        motion=motion,
        dt=f.opt("dt", float, 1.0, min=0, min_exclusive=True),
        filter=f.opt("filter", str, "rekf", choices=FILTERS),
        epsilon=f.opt("epsilon", float, 0.1),
        domain=f.opt("domain", str, "physical", choices=DOMAINS),
        horizon=f.opt("horizon", int, 1),
        weight_n=wn,
        weight_q=wq,
        weight_r=wr,
        gamma=f.opt("gamma", float, 0.7),
        state_model=f.opt("state_model", str, "cv", choices=STATE_MODELS),
        integrator=f.opt("integrator", str, "discrete", choices=INTEGRATORS),
        p_guard=mode,
        p_limit=limit,
        tpm_scale=scale,
        back_map_k=f.opt("back_map_k", int, 3),
        physical_measurement=f.opt("physical_measurement", str, "distance", choices=MEASUREMENTS),
        reacquire=f.opt("reacquire", bool, True),
        name=name,
        seed=seed,
    )


def write_tracking(inst: TrackingInstance) -> dict:
    doc: dict[str, Any] = {"seed": inst.seed, "field": {"width": inst.width, "height": inst.height}}
    if inst.layout is not None:
        doc["nodes"] = dict(inst.layout)
    else:
        doc["nodes"] = [
            {"id": i, "x": float(x), "y": float(y)} for i, (x, y) in zip(inst.node_ids, inst.xy)
        ]
    doc["radio_range"] = inst.radio_range
    doc["anchors"] = (
        list(inst.anchor_ids)
        if inst.anchor_ids is not None
        else {"count": inst.anchor_count, "rule": inst.anchor_rule}
    )
    doc["sensing"] = {
        "d0": inst.d0,
        "a": inst.a,
        "eta": inst.eta,
        "xi": inst.xi,
        "noise": inst.noise,
    }
    motion = {k: (list(v) if isinstance(v, tuple) else v) for k, v in inst.motion.items()}
    doc["motion"] = motion
    doc.update(
        {
            "dt": inst.dt,
            "filter": inst.filter,
            "epsilon": inst.epsilon,
            "domain": inst.domain,
            "horizon": inst.horizon,
            "weights": {"N": inst.weight_n, "Q": inst.weight_q, "R": inst.weight_r},
            "gamma": inst.gamma,
            "state_model": inst.state_model,
            "integrator": inst.integrator,
            "p_guard": {"mode": inst.p_guard, "limit": inst.p_limit},
            "tpm_scale": inst.tpm_scale,
            "back_map_k": inst.back_map_k,
            "physical_measurement": inst.physical_measurement,
            "reacquire": inst.reacquire,
        }
    )
    return doc


def summarize_tracking(inst: TrackingInstance) -> str:
    m = inst.motion
    return (
        f"field {inst.width:g} x {inst.height:g} m, {inst.n} nodes"
        f" ({inst.layout['layout'] if inst.layout else 'explicit'}), radio range {inst.radio_range:g} m, "
        f"{len(inst.anchors)} anchors ({inst.anchor_rule})\n"
        f"sensing d0 = {inst.d0:g} m, a = {inst.a:g} m, eta = {inst.eta:g}, xi = {inst.xi:g}, noise std = {inst.noise:g}\n"
        f"motion {m['model']} for {m['duration']:g} s, dt = {inst.dt:g} s; filter {inst.filter} "
        f"(epsilon = {inst.epsilon:g}, {inst.integrator}, {inst.state_model}) in the {inst.domain} domain, "
        f"prediction {inst.horizon} sample(s) ahead"
    )


def generate_tracking(
    seed: int = 0,
    *,
    layout: str = "grid",
    rows: int = 25,
    cols: int = 22,
    count: int = 550,
    width: float = 30.0,
    height: float = 30.0,
    radio_range: float = 1.5,
    anchors: int = 5,
    d0: float = 1.5,
    a: float = 0.75,
    motion: str = "random",
    duration: float = 100.0,
    epsilon: float = 0.1,
    domain: str = "physical",
    horizon: int = 1,
    name: str | None = None,
) -> dict:
    """A tracking instance document (the thesis's 550-node setting by default); ``seed`` seeds the
    random layout and the random motion."""
    grid = layout == "grid"
    _check_size(
        rows * cols if grid else count, width, height, radio_range, "rows" if grid else "count"
    )
    nodes: dict[str, Any] = (
        {"layout": "grid", "rows": rows, "cols": cols}
        if layout == "grid"
        else {"layout": "random", "count": count}
    )
    if motion == "cv":
        mot: dict[str, Any] = {
            "model": "cv",
            "start": [1.0, 1.0],
            "velocity": [0.4, 0.45],
            "duration": duration,
        }
    elif motion == "ca":
        mot = {
            "model": "ca",
            "start": [1.0, 1.0],
            "velocity": [1.2, 0.48],
            "acceleration": [-0.04, 0.0],
            "duration": duration,
        }
    else:
        mot = {"model": "random", "duration": duration, "speed": [0.5, 1.5], "segment": [5.0, 15.0]}
    return {
        "problem": PROBLEM_ID,
        "name": name or f"tracking-{layout}-{motion}-s{seed}",
        "seed": seed,
        "field": {"width": width, "height": height},
        "nodes": nodes,
        "radio_range": radio_range,
        "anchors": {"count": anchors, "rule": "ens"},
        "sensing": {"d0": d0, "a": a, "eta": 0.05, "xi": 10.0, "noise": 0.1},
        "motion": mot,
        "dt": 1.0,
        "filter": "rekf",
        "epsilon": epsilon,
        "domain": domain,
        "horizon": horizon,
    }
