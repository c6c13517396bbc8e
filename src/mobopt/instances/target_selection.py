r"""Target bus-stop selection for urgent-message delivery (thesis ch. 7, I-UMDPC).

A source cluster head sends an urgent message (UM) to a subset :math:`T` of candidate bus-stop
nodes ("B nodes"); a bus that is at a target when the message is there picks it up. Candidate
:math:`i` has a delivery cost :math:`c_i` (J), a hop count :math:`h_i`, a bus arrival time
:math:`X_i` and a stop duration :math:`Y_i` (independent random variables, seconds after the
event). The message reaches stop :math:`i` at :math:`\tau_i = 3\beta h_i` (Quote, Reply and UM
each travel the path) and must be picked up by the deadline :math:`\Delta`. The bus at stop
:math:`i` leaves at :math:`Z_i = X_i + Y_i`.

This module holds the data layer: the validated instance, the per-stop delivery probability under
both probability models, the independent evaluator, a Monte-Carlo delivery simulator (plain numpy)
and the generator of the thesis's simulated setting.

Probability models
------------------
``exact`` (default)
    :math:`P_i = \Pr(X_i \le \Delta,\ Z_i \ge \tau_i)` for :math:`\tau_i \le \Delta` (pick-up at
    :math:`\max(X_i, \tau_i)` no later than :math:`\Delta`, bus still there when the UM arrives);
    :math:`P_i = 0` when :math:`\tau_i > \Delta`. For Gaussian :math:`X, Y` the pair
    :math:`(X, Z)` is bivariate normal with :math:`\operatorname{cov}(X, Z) = \sigma_X^2`, so
    :math:`P_i = \Phi_2(h, -k; -\rho)` with :math:`h = (\Delta-\mu_X)/\sigma_X`,
    :math:`k = (\tau-\mu_Z)/\sigma_Z`, :math:`\rho = \sigma_X/\sigma_Z`, and the failure
    probability :math:`1-P_i = \bar\Phi(h) + \Phi_2(h, k; \rho)` is computed directly (no
    cancellation when :math:`P_i \approx 1`). Other distributions use
    :math:`P_i = \int_0^{F_X(\Delta)} \bar F_Y(\tau - F_X^{-1}(u))\,du` by adaptive quadrature.
``thesis`` (eqs. P1, P2, P of the thesis)
    :math:`P_i = F_X(\tau)(1-F_Z(\tau)) + F_X(\Delta)(1-F_X(\tau))`. Erratum: both products
    treat dependent events as independent (:math:`X \le Z` always, and
    :math:`\{X\le\Delta\} \supseteq \{X \le \tau\}`). Subtracting the exact value term by term,
    the thesis formula exceeds it by :math:`F_X(\tau)\bar F_X(\Delta)` in the second term and,
    for :math:`Y \ge 0`, by :math:`F_Z(\tau)\bar F_X(\tau)` in the first; for Gaussian
    :math:`(X, Z)` (positively correlated) the first product is never below the joint
    probability either. The thesis model is therefore optimistic and selects too few targets.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Any

import numpy as np
from scipy import stats

from mobopt.core.errors import InstanceError
from mobopt.core.results import Evaluation
from mobopt.instances.schema import Fields
from mobopt.physics.delivery import (
    FAMILIES,
    Distribution,
    bvn_cdf,
    gaussian_delivery,
    general_delivery,
)

__all__ = [
    "PROBLEM_ID",
    "Distribution",
    "Candidate",
    "BusLine",
    "SensorField",
    "TargetSelectionInstance",
    "bvn_cdf",
    "gaussian_delivery",
    "delivery_probability",
    "requirement",
    "coverage_weights",
    "set_probability",
    "evaluate_target_selection",
    "simulate_delivery",
    "radio_energy",
    "generate_target_selection",
    "FEASIBILITY_RTOL",
]

PROBLEM_ID = "target-selection"
PROBABILITY_MODELS = ("exact", "thesis")
ON_INFEASIBLE = ("none", "select-all", "select-eligible")
#: relative tolerance on the log-reliability requirement W (evaluator, brute force and solvers)
FEASIBILITY_RTOL = 1e-9


# --------------------------------------------------------------------------------------------
# data classes
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Candidate:
    """One candidate target stop (B node)."""

    id: Any
    cost: float
    hops: int
    arrival: Distribution
    stop: Distribution
    line: Any = None
    x: float | None = None
    y: float | None = None

    def to_dict(self) -> dict:
        out: dict[str, Any] = {"id": self.id, "cost": self.cost, "hops": self.hops}
        if self.line is not None:
            out["line"] = self.line
        out["arrival"] = self.arrival.to_dict()
        out["stop"] = self.stop.to_dict()
        if self.x is not None:
            out["x"] = self.x
            out["y"] = self.y
        return out


@dataclass(frozen=True)
class BusLine:
    """A bus line (metadata for plots and the generator): headway in s, route as a polyline."""

    id: Any
    headway: float | None = None
    path: tuple[tuple[float, float], ...] = ()

    def to_dict(self) -> dict:
        out: dict[str, Any] = {"id": self.id}
        if self.headway is not None:
            out["headway"] = self.headway
        if self.path:
            out["path"] = [list(p) for p in self.path]
        return out


@dataclass(frozen=True, eq=False)
class SensorField:
    """Sensor positions (m), the unit-disk radio range and the source node (index), for plots."""

    positions: np.ndarray
    radius: float
    source: int

    def to_dict(self) -> dict:
        return {
            "radius": self.radius,
            "source": self.source,
            "positions": [[float(a), float(b)] for a, b in self.positions],
        }


@dataclass(frozen=True, eq=False)
class TargetSelectionInstance:
    r"""Validated target-selection instance.

    Attributes
    ----------
    candidates : tuple of Candidate
    delta : float
        Allowed latency :math:`\Delta` (s).
    alpha : float
        Required delivery probability, in (0, 1).
    beta : float
        Time per hop :math:`\beta` (s); :math:`\tau_i = 3\beta h_i`.
    probability_model : {"exact", "thesis"}
    on_infeasible : {"none", "select-all", "select-eligible"}
        What the exact method returns when :math:`\alpha` cannot be reached (always with status
        ``infeasible``): no selection (default), every candidate (the thesis's policy), or every
        candidate that meets the deadline.
    """

    candidates: tuple[Candidate, ...]
    delta: float
    alpha: float
    beta: float
    probability_model: str = "exact"
    on_infeasible: str = "none"
    lines: tuple[BusLine, ...] = ()
    sensors: SensorField | None = None
    name: str = "unnamed"
    problem: str = field(default=PROBLEM_ID, init=False)

    def __post_init__(self):
        if not self.candidates:
            raise InstanceError("at least one candidate is needed", "candidates")
        if not (0.0 < self.alpha < 1.0):
            raise InstanceError(f"must be in (0, 1), got {self.alpha!r}", "alpha")
        if self.delta < 0:
            raise InstanceError(f"must be >= 0, got {self.delta!r}", "delta")
        if self.beta < 0:
            raise InstanceError(f"must be >= 0, got {self.beta!r}", "beta")
        if self.probability_model not in PROBABILITY_MODELS:
            raise InstanceError(
                f"must be one of {', '.join(PROBABILITY_MODELS)}", "probability_model"
            )
        if self.on_infeasible not in ON_INFEASIBLE:
            raise InstanceError(f"must be one of {', '.join(ON_INFEASIBLE)}", "on_infeasible")
        seen = set()
        for i, c in enumerate(self.candidates):
            if c.id in seen:
                raise InstanceError(f"duplicate candidate id {c.id!r}", f"candidates[{i}].id")
            seen.add(c.id)

    # ---- derived data (cached) -------------------------------------------------------------
    @property
    def n(self) -> int:
        return len(self.candidates)

    @cached_property
    def ids(self) -> list:
        return [c.id for c in self.candidates]

    @cached_property
    def index(self) -> dict:
        return {c.id: i for i, c in enumerate(self.candidates)}

    @cached_property
    def costs(self) -> np.ndarray:
        return np.array([c.cost for c in self.candidates], dtype=float)

    @cached_property
    def hops(self) -> np.ndarray:
        return np.array([c.hops for c in self.candidates], dtype=int)

    @cached_property
    def tau(self) -> np.ndarray:
        r"""UM arrival time at each stop, :math:`\tau_i = 3\beta h_i` (s)."""
        return 3.0 * self.beta * self.hops.astype(float)

    @cached_property
    def eligible(self) -> np.ndarray:
        r"""The "β constraint": stops the UM reaches by the deadline (:math:`\tau_i \le \Delta`)."""
        return self.tau <= self.delta

    @cached_property
    def requirement(self) -> float:
        r""":math:`W = -\ln(1-\alpha)`."""
        return requirement(self.alpha)

    def success(
        self, model: str | None = None, *, ignore_stop: bool = False
    ) -> tuple[np.ndarray, np.ndarray]:
        """Per-stop delivery probability and its complement ``(p, q)`` under ``model``."""
        key = (model or self.probability_model, bool(ignore_stop))
        cache = self.__dict__.setdefault("_success_cache", {})
        if key not in cache:
            cache[key] = delivery_probability(self, key[0], ignore_stop=key[1])
        return cache[key]

    def weights(self, model: str | None = None, *, ignore_stop: bool = False) -> np.ndarray:
        r"""Capped coverage weights :math:`\min(w_i, W)`, :math:`w_i = -\ln(1-P_i)` (finite)."""
        _, q = self.success(model, ignore_stop=ignore_stop)
        return coverage_weights(q, self.requirement)

    def with_model(self, model: str) -> TargetSelectionInstance:
        """The same instance under another probability model."""
        return replace(self, probability_model=model)


# --------------------------------------------------------------------------------------------
# probabilities
# --------------------------------------------------------------------------------------------


def requirement(alpha: float) -> float:
    r""":math:`W = -\ln(1-\alpha)` for :math:`\alpha \in (0, 1)` (always finite)."""
    return float(-math.log1p(-alpha))


def coverage_weights(q: np.ndarray, W: float) -> np.ndarray:
    r"""Weights :math:`\min(-\ln q_i, W)` from failure probabilities :math:`q_i = 1-P_i`.

    Capping at :math:`W` is exact for the cover constraint: a selection with any
    :math:`w_i \ge W` satisfies both :math:`\sum w_i x_i \ge W` and its capped version, and below
    the cap nothing changes. So :math:`P_i = 1` (:math:`w_i = \infty`) becomes the finite weight
    :math:`W`: that stop alone meets the requirement, and no inf or NaN reaches a model or a file.
    """
    q = np.asarray(q, dtype=float)
    w = np.full(q.shape, W, dtype=float)
    pos = q > 0
    w[pos] = np.minimum(-np.log(q[pos]), W)
    return np.maximum(w, 0.0)


def delivery_probability(
    inst: TargetSelectionInstance, model: str = "exact", *, ignore_stop: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    r"""Per-stop delivery probability :math:`P_i` and failure probability :math:`1-P_i`.

    Parameters
    ----------
    inst : TargetSelectionInstance
    model : {"exact", "thesis"}
    ignore_stop : bool
        Treat every stop duration as 0 (the UMDPC baseline).

    Returns
    -------
    p, q : numpy.ndarray
        Both in [0, 1], finite, ``p + q = 1`` up to rounding; ``p = 0`` where
        :math:`\tau_i > \Delta`.
    """
    cands = inst.candidates
    zero = Distribution(0.0, 0.0)
    stops = [zero if ignore_stop else c.stop for c in cands]
    p, q = np.zeros(inst.n), np.ones(inst.n)
    gauss = np.array([c.arrival.gaussian and s.gaussian for c, s in zip(cands, stops)], bool)
    if gauss.any():
        idx = np.flatnonzero(gauss)
        pg, qg = gaussian_delivery(
            [cands[i].arrival.mean for i in idx],
            [cands[i].arrival.std for i in idx],
            [stops[i].mean for i in idx],
            [stops[i].std for i in idx],
            inst.tau[idx],
            inst.delta,
            model,
        )
        p[idx], q[idx] = pg, qg
    for i in np.flatnonzero(~gauss):
        p[i], q[i] = general_delivery(
            cands[i].arrival, stops[i], float(inst.tau[i]), inst.delta, model
        )
    return p, q


def set_probability(q: np.ndarray, members) -> tuple[float, float]:
    r"""``(1 - prod q_i, prod q_i)`` over ``members`` (indices), in log space; finite always."""
    qs = np.asarray(q, float)[np.asarray(list(members), dtype=int)]
    if qs.size == 0:
        return 0.0, 1.0
    if np.any(qs <= 0):
        return 1.0, 0.0
    logq = float(np.sum(np.log(qs)))
    return float(-math.expm1(logq)) + 0.0, float(math.exp(logq))  # + 0.0: no negative zero


# --------------------------------------------------------------------------------------------
# evaluator
# --------------------------------------------------------------------------------------------


def selection_indices(inst: TargetSelectionInstance, selected) -> tuple[list[int], list[str]]:
    """Indices of the selected ids, and the problems found (unknown or repeated ids)."""
    idx, problems, seen = [], [], set()
    for s in selected or []:
        if s not in inst.index:
            alt = str(s)
            match = [c for c in inst.ids if str(c) == alt]
            if len(match) == 1:
                s = match[0]
            else:
                problems.append(f"unknown stop id {s!r}")
                continue
        if s in seen:
            problems.append(f"stop {s!r} selected twice")
            continue
        seen.add(s)
        idx.append(inst.index[s])
    return idx, problems


def selection_metrics(inst: TargetSelectionInstance, idx: Sequence[int]) -> dict[str, Any]:
    """Probabilities of a selection under both models, and its size and cost (all finite)."""
    p_exact, q_exact = set_probability(inst.success("exact")[1], idx)
    p_thesis, q_thesis = set_probability(inst.success("thesis")[1], idx)
    p_model = p_exact if inst.probability_model == "exact" else p_thesis
    pe = inst.success("exact")[0]
    return {
        "probability_model": inst.probability_model,
        "probability_model_value": p_model,
        "probability_exact": p_exact,
        "probability_thesis": p_thesis,
        "failure_probability_exact": q_exact,
        "failure_probability_thesis": q_thesis,
        "meets_alpha_exact": bool(p_exact >= inst.alpha or _meets(inst, idx, "exact")),
        "alpha": inst.alpha,
        "selected_count": len(idx),
        "expected_pickups_exact": float(np.sum(pe[list(idx)])) if len(idx) else 0.0,
        "cost": float(np.sum(inst.costs[list(idx)])) if len(idx) else 0.0,
    }


def _meets(inst: TargetSelectionInstance, idx: Sequence[int], model: str) -> bool:
    W = inst.requirement
    w = inst.weights(model)
    return bool(np.sum(w[list(idx)]) >= W * (1.0 - FEASIBILITY_RTOL)) if len(idx) else False


def best_achievable(inst: TargetSelectionInstance, model: str | None = None) -> float:
    """Delivery probability of selecting every eligible stop (the most any selection reaches)."""
    _, q = inst.success(model)
    return set_probability(q, np.flatnonzero(inst.eligible))[0]


def evaluate_target_selection(
    inst: TargetSelectionInstance, solution: Mapping[str, Any]
) -> Evaluation:
    r"""Independent judge of a selection: cost, deadline, reliability, reported probability.

    Feasible when every id exists once, every selected stop meets the deadline
    (:math:`\tau_i \le \Delta`) and :math:`\sum_{i\in T}\min(w_i, W) \ge W(1-10^{-9})` under the
    instance's probability model (equivalently :math:`1-\prod_{i\in T}(1-P_i) \ge \alpha`).
    The objective is :math:`\sum_{i\in T} c_i`. A ``probability`` in the solution must equal the
    exact-model probability of the set.
    """
    selected = solution.get("selected") if isinstance(solution, Mapping) else None
    if selected is None:
        return Evaluation(False, None, ("solution has no 'selected' list",))
    idx, violations = selection_indices(inst, selected)
    late = [inst.ids[i] for i in idx if not inst.eligible[i]]
    if late:
        violations.append(f"stops reached after the deadline (3*beta*hops > delta): {late[:5]}")
    metrics = selection_metrics(inst, idx)
    if not _meets(inst, idx, inst.probability_model):
        violations.append(
            f"delivery probability {metrics['probability_model_value']:.9g} ({inst.probability_model} model) "
            f"< alpha {inst.alpha:g}"
        )
    claimed = solution.get("probability")
    if claimed is not None:
        try:
            ok = math.isclose(
                float(claimed), metrics["probability_exact"], rel_tol=1e-9, abs_tol=1e-12
            )
        except (TypeError, ValueError):
            ok = False
        if not ok:
            violations.append(
                f"reported probability {claimed!r} != exact-model {metrics['probability_exact']!r}"
            )
    return Evaluation(not violations, metrics["cost"], tuple(violations), metrics)


# --------------------------------------------------------------------------------------------
# Monte-Carlo simulator
# --------------------------------------------------------------------------------------------


def simulate_delivery(
    inst: TargetSelectionInstance,
    selected,
    *,
    trials: int = 10000,
    seed=0,
    confidence: float = 0.99,
    chunk: int = 20000,
) -> dict[str, Any]:
    r"""Monte-Carlo delivery of one selection: draw :math:`X_i, Y_i` for every target, per trial.

    A trial delivers the UM when some target :math:`i` has :math:`\tau_i \le \Delta`,
    :math:`X_i \le \Delta` and :math:`X_i + Y_i \ge \tau_i`. Stops are independent (the model's
    assumption). RSD is the share of trials with a delivery (Wilson interval); RPU the share of
    (trial, target) pairs with a pick-up (normal interval on the per-trial pick-up ratio).

    Returns
    -------
    dict
        ``rsd, rsd_ci, rpu, rpu_ci, trials, targets, confidence`` plus the model predictions
        ``predicted_rsd_exact``, ``predicted_rsd_thesis``, ``predicted_rpu_exact`` and whether each
        lies in its interval.
    """
    if trials < 1:
        raise InstanceError("must be >= 1", "trials")
    if not (0 < confidence < 1):
        raise InstanceError("must be in (0, 1)", "confidence")
    idx, bad = selection_indices(inst, selected)
    if bad:
        raise InstanceError("; ".join(bad), "solution.selected")
    rng = np.random.default_rng(seed)
    z = float(stats.norm.ppf(0.5 + confidence / 2))
    m = len(idx)
    delivered = 0
    ratio_sum = ratio_sq = 0.0
    pickups = np.zeros(m)
    left = trials
    tau = inst.tau[idx]
    while left > 0:
        b = min(chunk, left)
        left -= b
        if m == 0:
            continue
        ok = np.empty((b, m), bool)
        for j, i in enumerate(idx):
            c = inst.candidates[i]
            xs = c.arrival.sample(rng, b)
            ys = c.stop.sample(rng, b)
            ok[:, j] = (tau[j] <= inst.delta) & (xs <= inst.delta) & (xs + ys >= tau[j])
        delivered += int(ok.any(axis=1).sum())
        cnt = ok.sum(axis=1) / m
        ratio_sum += float(cnt.sum())
        ratio_sq += float((cnt * cnt).sum())
        pickups += ok.sum(axis=0)
    rsd = delivered / trials
    ci = stats.binomtest(int(delivered), int(trials)).proportion_ci(
        confidence_level=confidence, method="wilson"
    )
    rsd_ci = (float(ci.low), float(ci.high))
    rpu = ratio_sum / trials if m else 0.0
    var = max(ratio_sq / trials - rpu * rpu, 0.0) if m else 0.0
    half = z * math.sqrt(var / trials) if trials > 1 else 1.0
    # a zero-variance sample (all trials alike) still has binomial uncertainty per pair
    half = max(half, z * math.sqrt(max(rpu * (1 - rpu), 0.25 / trials) / max(trials * m, 1)))
    rpu_ci = (max(0.0, rpu - half), min(1.0, rpu + half))
    met = selection_metrics(inst, idx)
    pe = inst.success("exact")[0]
    pred_rpu = float(np.mean(pe[idx])) if m else 0.0

    def inside(v, ci):
        return bool(ci[0] <= v <= ci[1])

    return {
        "trials": int(trials),
        "seed": seed,
        "confidence": confidence,
        "targets": [inst.ids[i] for i in idx],
        "rsd": rsd,
        "rsd_ci": list(rsd_ci),
        "rpu": rpu,
        "rpu_ci": list(rpu_ci),
        "pickups_per_target": {
            str(inst.ids[i]): float(pickups[j] / trials) for j, i in enumerate(idx)
        },
        "predicted_rsd_exact": met["probability_exact"],
        "predicted_rsd_thesis": met["probability_thesis"],
        "predicted_rpu_exact": pred_rpu,
        "exact_in_ci": inside(met["probability_exact"], rsd_ci),
        "thesis_in_ci": inside(met["probability_thesis"], rsd_ci),
        "rpu_exact_in_ci": inside(pred_rpu, rpu_ci),
        "alpha": inst.alpha,
        "cost": met["cost"],
    }


# --------------------------------------------------------------------------------------------
# YAML
# --------------------------------------------------------------------------------------------

_CANDIDATE_KEYS = ("id", "cost", "hops", "line", "arrival", "stop", "x", "y")
_DISTRIBUTION_KEYS = ("dist", "mean", "std")


def _read_distribution(f: Fields) -> Distribution:
    f.done(_DISTRIBUTION_KEYS)  # a typo is reported as such, before any "missing key"
    family = f.opt("dist", str, "normal", choices=FAMILIES)
    mean = f.req("mean", float)
    std = f.req("std", float, min=0.0)
    f.done()
    if family in ("lognormal", "gamma") and std > 0 and mean <= 0:
        raise f.error("mean", f"must be > 0 for a {family} distribution, got {mean!r}")
    return Distribution(mean, std, family)


def _read_id(f: Fields, key: str):
    value = f.raw(key)
    if isinstance(value, bool) or not isinstance(value, (int, str)):
        raise f.error(key, f"expected an integer or a string, got {value!r}")
    return value


def read_target_selection(f: Fields, *, name: str, base_dir=None) -> TargetSelectionInstance:
    delta = f.req("delta", float, min=0.0)
    alpha = f.req("alpha", float, min=0.0, max=1.0, min_exclusive=True, max_exclusive=True)
    beta = f.req("beta", float, min=0.0)
    model = f.opt("probability_model", str, "exact", choices=PROBABILITY_MODELS)
    policy = f.opt("on_infeasible", str, "none", choices=ON_INFEASIBLE)
    cands = []
    items = f.items("candidates")
    if not items:
        raise f.error("candidates", "at least one candidate is needed")
    seen = set()
    for cf in items:
        cf.done(_CANDIDATE_KEYS)
        cid = _read_id(cf, "id")
        if cid in seen:
            raise cf.error("id", f"duplicate candidate id {cid!r}")
        seen.add(cid)
        cost = cf.req("cost", float, min=0.0)
        hops = cf.req("hops", int, min=0)
        line = cf.opt("line", None, None)
        if line is not None and (isinstance(line, bool) or not isinstance(line, (int, str))):
            raise cf.error("line", f"expected an integer or a string, got {line!r}")
        arrival = _read_distribution(cf.sub("arrival"))
        stop = _read_distribution(cf.sub("stop"))
        x = cf.opt("x", float, None)
        y = cf.opt("y", float, None)
        if (x is None) != (y is None):
            raise cf.error("y" if y is None else "x", "give both x and y, or neither")
        cf.done()
        cands.append(Candidate(cid, cost, hops, arrival, stop, line, x, y))
    lines = []
    for lf in f.items("lines", []):
        lid = _read_id(lf, "id")
        headway = lf.opt("headway", float, None, min=0.0, min_exclusive=True)
        path = lf.opt("path", list, [])
        try:
            pts = tuple((float(a), float(b)) for a, b in path)
        except (TypeError, ValueError):
            raise lf.error("path", "expected a list of [x, y] pairs") from None
        lf.done()
        lines.append(BusLine(lid, headway, pts))
    sensors = None
    if f.has("sensors") and f.data.get("sensors") is not None:
        sf = f.sub("sensors")
        raw = sf.req("positions", list)
        try:
            pos = np.array([[float(a), float(b)] for a, b in raw], dtype=float).reshape(-1, 2)
        except (TypeError, ValueError):
            raise sf.error("positions", "expected a list of [x, y] pairs") from None
        radius = sf.req("radius", float, min=0.0, min_exclusive=True)
        source = sf.req("source", int, min=0)
        if source >= len(pos):
            raise sf.error("source", f"must index a sensor (0..{len(pos) - 1}), got {source}")
        sf.done()
        sensors = SensorField(pos, radius, source)
    else:
        f.raw("sensors", None)
    return TargetSelectionInstance(
        tuple(cands), delta, alpha, beta, model, policy, tuple(lines), sensors, name
    )


def write_target_selection(inst: TargetSelectionInstance) -> dict:
    doc: dict[str, Any] = {
        "delta": inst.delta,
        "alpha": inst.alpha,
        "beta": inst.beta,
        "probability_model": inst.probability_model,
    }
    if inst.on_infeasible != "none":
        doc["on_infeasible"] = inst.on_infeasible
    doc["candidates"] = [c.to_dict() for c in inst.candidates]
    if inst.lines:
        doc["lines"] = [ln.to_dict() for ln in inst.lines]
    if inst.sensors is not None:
        doc["sensors"] = inst.sensors.to_dict()
    return doc


def summarize_target_selection(inst: TargetSelectionInstance) -> str:
    pe, _ = inst.success("exact")
    pt, _ = inst.success("thesis")
    W = inst.requirement
    elig = inst.eligible
    lines = [
        f"candidates: {inst.n}  eligible (3*beta*hops <= delta): {int(elig.sum())}  "
        f"lines: {len({c.line for c in inst.candidates})}",
        f"delta = {inst.delta:g} s  alpha = {inst.alpha:g}  beta = {inst.beta:g} s/hop  "
        f"W = -ln(1-alpha) = {W:.6g}  probability model: {inst.probability_model}",
        f"best achievable probability (all eligible): exact {best_achievable(inst, 'exact'):.9g}, "
        f"thesis {best_achievable(inst, 'thesis'):.9g}",
    ]
    order = np.argsort(-pe, kind="stable")[:12]
    lines.append(
        f"{'id':>8} {'line':>6} {'cost':>10} {'hops':>4} {'tau':>6} {'P exact':>10} {'P thesis':>10}"
    )
    for i in order:
        c = inst.candidates[i]
        lines.append(
            f"{str(c.id):>8} {str(c.line):>6} {c.cost:>10.4g} {c.hops:>4d} {inst.tau[i]:>6.1f} "
            f"{pe[i]:>10.6f} {pt[i]:>10.6f}"
        )
    if inst.n > len(order):
        lines.append(f"... ({inst.n - len(order)} more, sorted by exact probability)")
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------
# generator: the thesis's simulated setting
# --------------------------------------------------------------------------------------------

E_ELEC = 50e-9  # J/bit
E_FS = 10e-12  # J/bit/m^2
E_MP = 0.0013e-12  # J/bit/m^4
D0 = 87.0  # m


def radio_energy(bits: float, d) -> np.ndarray:
    r"""First-order radio model: :math:`E_t(l, d) = l(E_{elec} + E_{fs} d^2)` for
    :math:`d \le d_0`, :math:`l(E_{elec} + E_{mp} d^4)` beyond (J).

    :math:`E_{elec}` = 50 nJ/bit, :math:`E_{fs}` = 10 pJ/bit/m², :math:`E_{mp}` = 0.0013
    pJ/bit/m⁴, :math:`d_0` = 87 m (Heinzelman et al. 2002, doi:10.1109/TWC.2002.804190); the model
    itself lives in :mod:`mobopt.physics.energy`.
    """
    from mobopt.physics.energy import transmit

    return transmit(bits, d, d0=D0)  # the thesis's printed 87 m, as this chapter used it


THESIS_HEADWAYS = (600.0, 360.0, 780.0, 480.0, 900.0)
THESIS_LINES = ("418", "395", "303", "M50", "353")


def stop_costs(pos, radius: float, source: int, stop_xy, packet_bits: float) -> list:
    """(hops, energy) from the ``source`` sensor to each stop, or None for a stop out of reach.

    Sensors at ``pos`` form a unit-disk graph of range ``radius``; a stop is a B node joined to
    the sensors within range (B nodes relay nothing). Hops are BFS distances plus the last link;
    the energy is the first-order radio energy of one ``packet_bits`` packet along the cheapest
    of the fewest-hop paths (a DP over the BFS layers)."""
    import networkx as nx
    from scipy.spatial import cKDTree

    pos = np.asarray(pos, dtype=float)
    tree = cKDTree(pos)
    g = nx.Graph()
    g.add_nodes_from(range(len(pos)))
    for u, v in tree.query_pairs(radius):
        g.add_edge(int(u), int(v), d=float(np.hypot(*(pos[u] - pos[v]))))
    hop = nx.single_source_shortest_path_length(g, source)
    energy = {source: 0.0}
    for v in sorted(hop, key=hop.get):
        if v == source:
            continue
        best = math.inf
        for u in g.neighbors(v):
            if hop.get(u) == hop[v] - 1:
                best = min(best, energy[u] + float(radio_energy(packet_bits, g[u][v]["d"])))
        energy[v] = best
    reached = np.array(sorted(hop), dtype=int)
    rtree = cKDTree(pos[reached])
    out = []
    for xy in np.asarray(stop_xy, dtype=float).reshape(-1, 2):
        best_h, best_e = None, math.inf
        for r in rtree.query_ball_point(xy, radius):
            u = int(reached[r])
            h = hop[u] + 1
            e = energy[u] + float(radio_energy(packet_bits, np.hypot(*(pos[u] - xy))))
            if best_h is None or h < best_h or (h == best_h and e < best_e):
                best_h, best_e = h, e
        out.append(None if best_h is None else (int(best_h), float(best_e)))
    return out


def generate_target_selection(
    seed=0,
    *,
    sensors: int = 400,
    stops: int = 37,
    width: float = 2000.0,
    height: float = 2000.0,
    radius: float = 200.0,
    headways=THESIS_HEADWAYS,
    line_names=None,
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
    r"""The thesis's simulated setting as an instance document.

    ``sensors`` nodes uniform on a ``width`` × ``height`` field (m) form a unit-disk graph of
    range ``radius``; bus lines (``headways`` in s; default the thesis's 10, 6, 13, 8, 15 min)
    cross the field as straight routes between random boundary points, with ``stops`` stops
    spread over them; each stop is a B node joined to the sensors within range. Hop counts are
    BFS distances from the ``source`` sensor (default: the one nearest the field centre); the
    cost of a stop is the first-order radio energy of one ``packet_bits`` packet along the
    cheapest of its fewest-hop paths. The next bus at a stop is due ``s`` seconds after the event,
    ``s`` uniform over one headway and stops on a line staggered by the travel time at 8 m/s;
    arrival ~ N(s, σ_a) with σ_a uniform in ``arrival_std``; stop duration ~ N(μ_y, σ_y) with
    μ_y, σ_y uniform in ``stop_mean``, ``stop_std``. Stops the graph cannot reach are dropped.
    """

    rng = np.random.default_rng(seed)
    headways = [float(h) for h in (headways if isinstance(headways, (list, tuple)) else [headways])]
    if not headways or any(h <= 0 for h in headways):
        raise InstanceError("headways must be positive numbers", "generate.headways")
    if stops < 1 or sensors < 1:
        raise InstanceError("sensors and stops must be >= 1", "generate.stops")
    names = (
        list(line_names)
        if line_names
        else [
            THESIS_LINES[j] if j < len(THESIS_LINES) else f"L{j + 1}" for j in range(len(headways))
        ]
    )
    pos = np.column_stack([rng.uniform(0, width, sensors), rng.uniform(0, height, sensors)])
    if source is None:
        source = int(np.argmin(np.hypot(pos[:, 0] - width / 2, pos[:, 1] - height / 2)))
    # bus routes: straight lines between points on opposite sides of the field
    nl = len(headways)
    routes = []
    for j in range(nl):
        if j % 2 == 0:
            a = (0.0, rng.uniform(0.1, 0.9) * height)
            b = (width, rng.uniform(0.1, 0.9) * height)
        else:
            a = (rng.uniform(0.1, 0.9) * width, 0.0)
            b = (rng.uniform(0.1, 0.9) * width, height)
        routes.append((np.array(a), np.array(b)))
    per_line = np.full(nl, stops // nl)
    per_line[: stops % nl] += 1
    stop_xy, stop_line, stop_sched = [], [], []
    speed = 8.0
    for j, (a, b) in enumerate(routes):
        k = int(per_line[j])
        if k == 0:
            continue
        length = float(np.linalg.norm(b - a))
        frac = (np.arange(k) + 0.5) / k + rng.uniform(-0.25, 0.25, k) / max(k, 1)
        frac = np.clip(frac, 0.0, 1.0)
        phase = rng.uniform(0, headways[j])
        for fr in frac:
            stop_xy.append(a + fr * (b - a))
            stop_line.append(j)
            stop_sched.append((phase + fr * length / speed) % headways[j])
    stop_xy = np.array(stop_xy)
    cands = []
    for s, (xy, reach) in enumerate(
        zip(stop_xy, stop_costs(pos, radius, source, stop_xy, packet_bits))
    ):
        if reach is None:
            continue
        best_h, best_e = reach
        j = stop_line[s]
        cands.append(
            {
                "id": f"B{s + 1}",
                "cost": float(f"{best_e:.6g}"),
                "hops": int(best_h),
                "line": names[j],
                "arrival": {
                    "mean": round(float(stop_sched[s]), 3),
                    "std": round(float(rng.uniform(*arrival_std)), 3),
                },
                "stop": {
                    "mean": round(float(rng.uniform(*stop_mean)), 3),
                    "std": round(float(rng.uniform(*stop_std)), 3),
                },
                "x": round(float(xy[0]), 2),
                "y": round(float(xy[1]), 2),
            }
        )
    if not cands:
        raise InstanceError(
            "no stop is reachable from the source; raise radius or sensors", "generate.radius"
        )
    doc: dict[str, Any] = {
        "problem": PROBLEM_ID,
        "name": name or f"target-selection-s{seed}-n{len(cands)}",
        "seed": int(seed) if seed is not None else None,
        "description": (
            f"thesis ch. 7 setting: {sensors} sensors on {width:g} x {height:g} m, range {radius:g} m, "
            f"{len(cands)} stops on {nl} lines (headways {', '.join(f'{h:g}' for h in headways)} s), "
            f"source sensor {source}, {packet_bits:g}-bit packets"
        ),
        "delta": float(delta),
        "alpha": float(alpha),
        "beta": float(beta),
        "probability_model": probability_model,
        "candidates": cands,
        "lines": [
            {
                "id": names[j],
                "headway": headways[j],
                "path": [
                    [round(float(routes[j][0][0]), 2), round(float(routes[j][0][1]), 2)],
                    [round(float(routes[j][1][0]), 2), round(float(routes[j][1][1]), 2)],
                ],
            }
            for j in range(nl)
        ],
    }
    if include_sensors:
        doc["sensors"] = {
            "radius": float(radius),
            "source": int(source),
            "positions": [[round(float(a), 2), round(float(b), 2)] for a, b in pos],
        }
    return doc
