r"""Filters for sink tracking (thesis ch. 3): the robust EKF, its printed variant, the plain EKF,
and the ``simulate`` action with the thesis's comparisons (TPM vs physical).

The model (state order :math:`x = [X, \dot X, Y, \dot Y]` for ``cv``, or
:math:`[X, \dot X, \ddot X, Y, \dot Y, \ddot Y]` for ``ca``; :math:`B = I`):

.. math::

   \dot x = A x + B w,\qquad z = K x,\ K = \varepsilon I,\qquad y_i = C(\lVert p - s_i\rVert) + v_i,

with the IQC weights :math:`N, Q, R` (multiples of :math:`I`). The robust EKF of Savkin and
Petersen, with the Riccati equation as it follows from eq. 19 of the thesis by :math:`P = X^{-1}`:

.. math::

   \dot P &= A P + P A^T + B Q^{-1} B^T + P\,(K^T K - \nabla C^T R\,\nabla C)\,P,\qquad P(0) = N^{-1},\\
   \dot{\hat x} &= A\hat x + P\,[\nabla C^T R\,(y - C(\hat x)) + K^T K\,\hat x],\qquad \hat x(0) = x_0 .

The thesis prints (eq. 21) :math:`A^T P + P A` (transposes on the wrong side) and
:math:`\nabla C^T R\,C` (a vector where a matrix belongs); ``rekf-thesis`` keeps the first
error and reads the second as :math:`\nabla C^T R \nabla C` (the only reading that type-checks).
On the constant-velocity model the printed equation propagates the covariance of the transposed
system, in which the velocity cannot be seen through the position: its velocity variance grows
without bound (and, with :math:`\varepsilon > 0`, escapes in finite time).

Two integrators:

``discrete`` (default): the information form sampled every ``dt``. Prediction
:math:`\hat x^- = \Phi \hat x`, :math:`P^- = \Phi P \Phi^T + Q_d` (:math:`\Phi = e^{A\,dt}`,
:math:`Q_d = \int_0^{dt} e^{As} B Q^{-1} B^T e^{A^Ts} ds`, Van Loan); update
:math:`Y = (P^-)^{-1} + H^T R H - K^T K`, :math:`P = Y^{-1}`,
:math:`\hat x = \hat x^- + P\,[H^T R\,(y - h(\hat x^-)) + K^T K \hat x^-]`. With
:math:`\varepsilon = 0` this is exactly the extended Kalman filter (tested against filterpy).

``continuous``: the two ODEs above integrated with ``scipy.integrate.solve_ivp`` over each sample
interval, the measurement of the sample that closes the interval held over it, :math:`C` and
:math:`\nabla C` re-evaluated along :math:`\hat x(t)`.

Only nodes that can matter enter an update: in the probability model a node farther than
:math:`d_0` from the estimate has :math:`\nabla C = 0`, so a k-d tree query of radius
:math:`d_0` around the estimate gives exactly the update of all ``n`` nodes; with distance
measurements (physical domain, as the thesis assumes) only the detecting nodes measure.

A guard handles the covariance escaping (no detection: :math:`\nabla C = 0` leaves
:math:`\dot P = AP + PA^T + BQ^{-1}B^T + \varepsilon^2 P^2`, which has a finite escape time):
``cap`` clips the eigenvalues of P at ``p_guard.limit``, ``reset`` restarts P at
:math:`N^{-1}`, ``none`` lets it go (the run then stops at the first non-finite value). Every
guard event is counted in the result.

The coordinate origin matters for :math:`K^T K \hat x` (the uncertainty output
:math:`z = \varepsilon x` grows with the distance from the origin); mobopt puts the origin at
the centroid of the nodes in the domain's coordinates (the thesis does not say).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mobopt import __version__
from mobopt.core.errors import InstanceError
from mobopt.core.results import Result, Status, Stop
from mobopt.instances.tracking import DOMAINS, FILTERS, TrackingInstance, Truth, required_nodes
from mobopt.physics.sensing import receive_probability_uncertain

__all__ = [
    "filter_config",
    "state_matrices",
    "discretise",
    "riccati_rhs",
    "integrate_riccati",
    "FilterConfig",
    "Run",
    "run_filter",
    "rekf_tracking",
    "rekf_thesis_tracking",
    "ekf_tracking",
    "exact_tracking",
    "simulate_tracking",
    "filter_step_cost",
]

PROBLEM = "tracking"
#: Most guard events handled inside one sample interval of the continuous integrator; after
#: that P is held for the rest of the interval.
MAX_GUARD_EVENTS_PER_INTERVAL = 50
#: |P| beyond this counts as divergence when the guard is off.
DIVERGED = 1e12


# --- the linear part ------------------------------------------------------------------------------
def state_matrices(state_model: str = "cv") -> tuple[np.ndarray, tuple[int, int]]:
    """``A`` of the nominal motion (cv: 4 states, ca: 6) and the indices of X and Y."""
    s = 2 if state_model == "cv" else 3
    block = np.diag(np.ones(s - 1), 1)
    a = np.zeros((2 * s, 2 * s))
    a[:s, :s] = block
    a[s:, s:] = block
    return a, (0, s)


def discretise(a: np.ndarray, gqg: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    r"""``(Phi, Qd)``: :math:`e^{A\,dt}` and :math:`\int_0^{dt} e^{As} G e^{A^Ts} ds` (Van Loan)."""
    from scipy.linalg import expm

    n = a.shape[0]
    m = np.zeros((2 * n, 2 * n))
    m[:n, :n] = -a
    m[:n, n:] = gqg
    m[n:, n:] = a.T
    e = expm(m * dt)
    phi = e[n:, n:].T
    qd = phi @ e[:n, n:]
    return phi, 0.5 * (qd + qd.T)


def riccati_rhs(
    p: np.ndarray,
    a: np.ndarray,
    gqg: np.ndarray,
    kk: np.ndarray,
    hrh: np.ndarray,
    form: str = "corrected",
) -> np.ndarray:
    r"""Right-hand side of the Riccati equation: ``corrected``
    :math:`AP + PA^T + G + P(K^TK - H^TRH)P`, or ``thesis`` (eq. 21 as printed)
    :math:`A^TP + PA + G + P(K^TK - H^TRH)P`."""
    quad = p @ (kk - hrh) @ p
    if form == "thesis":
        return a.T @ p + p @ a + gqg + quad
    return a @ p + p @ a.T + gqg + quad


def integrate_riccati(
    p0,
    a,
    gqg,
    kk,
    hrh,
    t_end: float,
    *,
    form: str = "corrected",
    rtol: float = 1e-10,
    atol: float = 1e-12,
    blowup: float = DIVERGED,
):
    """Integrate the Riccati equation with a constant ``hrh`` from ``p0`` over ``[0, t_end]``.

    Returns ``(t_reached, P)``; ``t_reached < t_end`` when some entry passed ``blowup`` (finite
    escape or unbounded growth)."""
    from scipy.integrate import solve_ivp

    n = a.shape[0]

    def f(_t, z):
        return riccati_rhs(z.reshape(n, n), a, gqg, kk, hrh, form).ravel()

    def escape(_t, z):
        return blowup - np.max(np.abs(z))

    escape.terminal = True
    sol = solve_ivp(
        f,
        (0.0, t_end),
        np.asarray(p0, float).ravel(),
        rtol=rtol,
        atol=atol,
        events=escape,
        method="LSODA",
    )
    return float(sol.t[-1]), sol.y[:, -1].reshape(n, n)


# --- one run ----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class FilterConfig:
    """What one filter run uses (all taken from the instance unless a method option overrides)."""

    domain: str
    epsilon: float
    integrator: str
    riccati: str = "corrected"
    state_model: str = "cv"
    horizon: int = 1
    guard: str = "cap"
    limit: float = 100.0
    n_weight: float = 0.1
    q_weight: float = 1.0
    r_weight: float = 1.0
    reacquire: bool = True


@dataclass
class Run:
    """Everything one filter run produced (domain coordinates and physical metres)."""

    config: FilterConfig
    truth: Truth
    estimates: np.ndarray  # (K+1, 2) in the domain's coordinates
    predictions: np.ndarray  # (K+1-m, 2) domain coordinates, made at k for k+m
    estimates_xy: np.ndarray  # physical (back-mapped in the TPM domain)
    predictions_xy: np.ndarray
    p_trace: np.ndarray
    detecting: np.ndarray  # nodes within d0 of the truth at each sample
    used: np.ndarray  # nodes that entered each update
    guard_events: int = 0
    guard_steps: int = 0
    diverged_at: int | None = None
    step_seconds: np.ndarray = field(default_factory=lambda: np.zeros(0))
    reacquired: int = 0
    records: dict = field(default_factory=dict)
    step_cpu_seconds: np.ndarray = field(default_factory=lambda: np.zeros(0))


def filter_config(
    inst: TrackingInstance,
    *,
    domain=None,
    epsilon=None,
    integrator=None,
    horizon=None,
    riccati="corrected",
) -> FilterConfig:
    """The filter's settings for ``inst``: each given option overrides the instance's value
    (``domain``, ``epsilon`` >= 0, ``integrator``, ``horizon`` >= 1 samples)."""
    eps = inst.epsilon if epsilon is None else float(epsilon)
    if not (math.isfinite(eps) and eps >= 0):
        raise InstanceError(f"must be >= 0, got {eps!r}", "epsilon")
    if integrator is not None and integrator not in ("discrete", "continuous"):
        raise InstanceError(
            f"must be one of discrete, continuous; got {integrator!r}", "option integrator"
        )
    if horizon is not None and (
        isinstance(horizon, bool)
        or not isinstance(horizon, (int, np.integer, float))
        or float(horizon) != int(horizon)
    ):
        raise InstanceError(f"expected an integer, got {horizon!r}", "option horizon")
    if domain is not None and domain not in DOMAINS:
        raise InstanceError(f"must be one of {', '.join(DOMAINS)}; got {domain!r}", "option domain")
    m = inst.horizon if horizon is None else int(horizon)
    if m < 1:
        raise InstanceError(f"must be >= 1, got {m}", "horizon")
    samples = int(round(float(inst.motion["duration"]) / float(inst.dt)))
    if horizon is not None and m >= samples:
        raise InstanceError(
            f"horizon {m} leaves no sample to predict in a run of {samples} samples "
            f"(at most {samples - 1})",
            "option horizon",
        )
    return FilterConfig(
        domain or inst.domain,
        eps,
        integrator or inst.integrator,
        riccati,
        inst.state_model,
        m,
        inst.p_guard,
        inst.p_limit,
        inst.weight_n,
        inst.weight_q,
        inst.weight_r,
        inst.reacquire,
    )


def _clamp(p: np.ndarray, limit: float) -> np.ndarray:
    w, v = np.linalg.eigh(0.5 * (p + p.T))
    return (v * np.clip(w, 1e-12, limit)) @ v.T


class _Measurements:
    """The sensors as one filter sees them: coordinates of the domain, a k-d tree, and the model
    that turns a (domain) position into predicted readings and their Jacobian."""

    def __init__(self, inst: TrackingInstance, domain: str, rng: np.random.Generator):
        tpm = inst.tpm
        self.inst = inst
        self.coords = inst.xy if domain == "physical" else tpm.tc
        self.tree = tpm.tree_xy if domain == "physical" else tpm.tree_tc
        self.phys = tpm.tree_xy
        self.kind = inst.physical_measurement if domain == "physical" else "probability"
        self.rng = rng
        # eq. 7 written as slopes: C = 1 + s1 d on [0, a], s2 (d - d0) on (a, d0]
        # (the same function as mobopt.physics.sensing.receive_gradient, inlined for speed)
        self.a, self.d0 = inst.a, inst.d0
        self.s1 = 1.0 / inst.d0 - 1.0 / inst.a
        self.s2 = inst.a / (inst.d0 * (inst.a - inst.d0))

    def select(self, est_pos: np.ndarray, truth_pos: np.ndarray, margin: float = 0.0) -> np.ndarray:
        if self.kind == "distance":
            return np.asarray(self.phys.query_ball_point(truth_pos, self.inst.d0), dtype=np.int64)
        return np.asarray(
            self.tree.query_ball_point(est_pos, self.inst.d0 + margin), dtype=np.int64
        )

    def readings(self, idx: np.ndarray, truth_pos: np.ndarray) -> np.ndarray:
        inst = self.inst
        d = np.hypot(*(inst.xy[idx] - truth_pos).T) if idx.size else np.zeros(0)
        if self.kind == "distance":
            return d + (self.rng.normal(0.0, inst.noise, size=d.shape) if inst.noise > 0 else 0.0)
        return np.atleast_1d(
            receive_probability_uncertain(
                d, inst.d0, inst.a, eta=inst.eta, xi=inst.xi, noise_std=inst.noise, rng=self.rng
            )
        )

    def model(self, pos: np.ndarray, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(h (k,), Hpos (k, 2))`` at the domain position ``pos``."""
        nodes = self.coords[idx]
        if self.kind == "distance":
            diff = pos[None, :] - nodes
            d = np.hypot(diff[:, 0], diff[:, 1])
            return d, diff / np.maximum(d, 1e-9)[:, None]
        diff = pos[None, :] - nodes
        d = np.sqrt(diff[:, 0] ** 2 + diff[:, 1] ** 2)
        near = d <= self.a
        slope = np.where(near, self.s1, np.where(d <= self.d0, self.s2, 0.0))
        c = np.where(near, 1.0 + self.s1 * d, np.where(d <= self.d0, self.s2 * (d - self.d0), 0.0))
        unit = diff / np.where(d > 0, d, 1.0)[:, None]
        return c, slope[:, None] * unit


def run_filter(
    inst: TrackingInstance,
    config: FilterConfig,
    *,
    seed: int = 0,
    truth: Truth | None = None,
    timing: bool = False,
    record: bool = False,
) -> Run:
    """Track the sink of ``inst`` once (measurement noise drawn from ``seed``).

    ``timing`` stores the wall time of every step; ``record`` keeps, for every sample, the nodes
    that entered the update and their readings (``Run.records``), so another filter can be fed
    the same data."""
    truth = inst.default_truth if truth is None else truth
    rng = np.random.default_rng([int(seed), 11])
    meas = _Measurements(inst, config.domain, rng)
    a, (ix, iy) = state_matrices(config.state_model)
    ns = a.shape[0]
    gqg = np.eye(ns) / config.q_weight
    kk = config.epsilon**2 * np.eye(ns)
    r = config.r_weight
    eye = np.eye(ns)
    phi, qd = discretise(a, gqg, inst.dt)
    phi_m = np.linalg.matrix_power(phi, config.horizon)
    centre = meas.coords.mean(axis=0)
    k_last = len(truth.t) - 1
    d0 = inst.d0
    detecting = np.array([len(meas.phys.query_ball_point(p, d0)) for p in truth.pos], dtype=int)
    first = np.asarray(meas.phys.query_ball_point(truth.pos[0], d0), dtype=np.int64)
    start = meas.coords[first].mean(axis=0) if first.size else centre
    x = np.zeros(ns)
    x[ix], x[iy] = start - centre
    p = eye / config.n_weight
    est = np.full((k_last + 1, 2), np.nan)
    pred = np.full((k_last + 1 - config.horizon, 2), np.nan)
    trace = np.full(k_last + 1, np.nan)
    used = np.zeros(k_last + 1, dtype=int)
    times = np.zeros(k_last + 1)
    cpu = np.zeros(k_last + 1)
    guard_events = guard_steps = 0
    diverged_at = None
    records: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    def guard_info(y_mat):
        """Guard on the information matrix: returns (P, events)."""
        w, v = np.linalg.eigh(0.5 * (y_mat + y_mat.T))
        floor = 1.0 / config.limit
        if w.min() >= floor:
            return (v / w) @ v.T, 0
        if config.guard == "cap":
            return (v / np.maximum(w, floor)) @ v.T, 1
        if config.guard == "reset":
            return eye / config.n_weight, 1
        if w.min() <= 0:
            return None, 1
        return (v / w) @ v.T, 0

    def discrete_update(x_pred, p_pred, k):
        pos = x_pred[[ix, iy]] + centre
        idx = meas.select(pos, truth.pos[k])
        used[k] = idx.size
        if idx.size == 0:
            if config.epsilon == 0:
                return x_pred, p_pred, 0
            info = np.linalg.inv(p_pred) - kk
            p_new, ev = guard_info(info)
            if p_new is None:
                return None, None, ev
            return x_pred + p_new @ (kk @ x_pred), p_new, ev
        y = meas.readings(idx, truth.pos[k])
        if record:
            records[k] = (idx.copy(), y.copy())
        h, hpos = meas.model(pos, idx)
        hm = np.zeros((idx.size, ns))
        hm[:, ix], hm[:, iy] = hpos[:, 0], hpos[:, 1]
        info = np.linalg.inv(p_pred) + r * hm.T @ hm - kk
        p_new, ev = guard_info(info)
        if p_new is None:
            return None, None, ev
        return x_pred + p_new @ (r * hm.T @ (y - h) + kk @ x_pred), p_new, ev

    def continuous_interval(x0, p0, k):
        """Integrate over [t_{k-1}, t_k] with y_k held."""
        from scipy.integrate import solve_ivp

        pos0 = x0[[ix, iy]] + centre
        speed = float(np.hypot(x0[ix + 1], x0[iy + 1])) if ns > 2 else 0.0
        margin = d0 + 2.0 * speed * inst.dt
        idx = meas.select(pos0, truth.pos[k], margin=margin)
        used[k] = idx.size
        y = meas.readings(idx, truth.pos[k]) if idx.size else np.zeros(0)
        if record:
            records[k] = (idx.copy(), y.copy())
        limit = config.limit if config.guard != "none" else DIVERGED

        def f(_t, z):
            xs = z[:ns]
            ps = z[ns:].reshape(ns, ns)
            if idx.size:
                h, hpos = meas.model(xs[[ix, iy]] + centre, idx)
                g = np.zeros((idx.size, ns))
                g[:, ix], g[:, iy] = hpos[:, 0], hpos[:, 1]
                hrh = r * g.T @ g
                innov = r * g.T @ (y - h)
            else:
                hrh = np.zeros((ns, ns))
                innov = np.zeros(ns)
            dp = riccati_rhs(ps, a, gqg, kk, hrh, config.riccati)
            dx = a @ xs + ps @ (innov + kk @ xs)
            return np.concatenate([dx, dp.ravel()])

        def escape(_t, z):
            return limit - np.max(np.abs(np.diag(z[ns:].reshape(ns, ns))))

        escape.terminal = True
        escape.direction = -1
        t0, t1 = truth.t[k - 1], truth.t[k]
        z = np.concatenate([x0, p0.ravel()])
        events = 0
        while True:
            sol = solve_ivp(f, (t0, t1), z, method="LSODA", rtol=1e-4, atol=1e-6, events=escape)
            z = sol.y[:, -1]
            if not np.all(np.isfinite(z)):
                return None, None, events + 1
            if sol.status != 1:  # reached t1
                break
            events += 1
            if config.guard == "none":
                return None, None, events
            ps = z[ns:].reshape(ns, ns)
            ps = _clamp(ps, 0.5 * config.limit) if config.guard == "cap" else eye / config.n_weight
            z = np.concatenate([z[:ns], ps.ravel()])
            t0 = float(sol.t[-1])
            if events >= MAX_GUARD_EVENTS_PER_INTERVAL or t0 >= t1:
                break
        return z[:ns], z[ns:].reshape(ns, ns), events

    reacquired = 0

    def reacquire(x_now, p_now, k):
        """Track loss: nodes detect the sink but none lies within d0 of the estimate, so no
        detecting node can move it (their gradient is 0 there). Restart the position at the
        centroid of the detecting nodes with zero velocity (and acceleration); P is kept (a reset
        to N^-1 let the K'K x term push the restarted estimate away, measured worse)."""
        nonlocal reacquired
        det = np.asarray(meas.phys.query_ball_point(truth.pos[k], d0), dtype=np.int64)
        if det.size == 0:
            return x_now, p_now
        pos = x_now[[ix, iy]] + centre
        if np.min(np.hypot(*(meas.coords[det] - pos).T)) <= d0:
            return x_now, p_now
        reacquired += 1
        x_now = x_now.copy()
        x_now[ix], x_now[iy] = meas.coords[det].mean(axis=0) - centre
        x_now[ix + 1 : iy] = 0.0
        x_now[iy + 1 :] = 0.0
        return x_now, p_now

    for k in range(k_last + 1):
        t_start = time.perf_counter() if timing else 0.0
        c_start = time.thread_time() if timing else 0.0
        if config.integrator == "discrete":
            if k > 0:
                x, p = phi @ x, phi @ p @ phi.T + qd
            if config.reacquire and meas.kind == "probability":
                x, p = reacquire(x, p, k)
            x_new, p_new, ev = discrete_update(x, p, k)
        else:
            if k > 0 and config.reacquire and meas.kind == "probability":
                x_pred = phi @ x
                x_chk, p_chk = reacquire(x_pred, p, k)
                if x_chk is not x_pred:
                    x, p = np.linalg.solve(phi, x_chk), p_chk
            x_new, p_new, ev = (x, p, 0) if k == 0 else continuous_interval(x, p, k)
        if timing:
            times[k] = time.perf_counter() - t_start
            cpu[k] = time.thread_time() - c_start
        guard_events += ev
        guard_steps += ev > 0
        if x_new is None:
            diverged_at = k
            break
        # guarded already unless the update left P as predicted (no node, eps = 0) or it was integrated
        unchecked = p_new is p or config.integrator == "continuous"
        x, p = x_new, 0.5 * (p_new + p_new.T)
        if config.guard == "cap" and unchecked and np.max(np.linalg.eigvalsh(p)) > config.limit:
            p = _clamp(p, config.limit)
            guard_events += 1
            guard_steps += ev == 0
        est[k] = x[[ix, iy]] + centre
        trace[k] = float(np.trace(p))
        if k + config.horizon <= k_last:
            pred[k] = (phi_m @ x)[[ix, iy]] + centre
    if config.domain == "physical":
        est_xy, pred_xy = est.copy(), pred.copy()
    else:
        ok_e, ok_p = np.all(np.isfinite(est), axis=1), np.all(np.isfinite(pred), axis=1)
        est_xy, pred_xy = np.full_like(est, np.nan), np.full_like(pred, np.nan)
        if ok_e.any():
            est_xy[ok_e] = inst.tpm.back_map(est[ok_e], inst.back_map_k)
        if ok_p.any():
            pred_xy[ok_p] = inst.tpm.back_map(pred[ok_p], inst.back_map_k)
    return Run(
        config,
        truth,
        est,
        pred,
        est_xy,
        pred_xy,
        trace,
        detecting,
        used,
        guard_events,
        guard_steps,
        diverged_at,
        times,
        reacquired=reacquired,
        records=records,
        step_cpu_seconds=cpu,
    )


# --- methods -----------------------------------------------------------------------------------------
def _solution(inst: TrackingInstance, run: Run, motion_seed: int | None) -> dict:
    sol: dict[str, Any] = {
        "domain": run.config.domain,
        "horizon": run.config.horizon,
        "estimates": run.estimates_xy.tolist(),
        "predictions": run.predictions_xy.tolist(),
    }
    if motion_seed is not None:
        sol["motion_seed"] = int(motion_seed)
    if run.config.domain == "tpm":
        sol["estimates_tpm"] = run.estimates.tolist()
        sol["predictions_tpm"] = run.predictions.tolist()
        sol["back_map_k"] = inst.back_map_k
    return sol


def _run_method(
    inst: TrackingInstance,
    method: str,
    config: FilterConfig,
    seed: int | None,
    motion_seed: int | None,
    bound: float | None = None,
) -> Result:
    t0 = time.perf_counter()
    truth = inst.default_truth if motion_seed is None else inst.truth(motion_seed)
    run = run_filter(inst, config, seed=0 if seed is None else seed, truth=truth)
    err = np.hypot(*(run.estimates_xy - truth.pos).T)
    finite = bool(np.all(np.isfinite(err)))
    metrics = {
        "guard_events": run.guard_events,
        "guard_steps": run.guard_steps,
        "guard": config.guard,
        "reacquisitions": run.reacquired,
        "diverged_at": run.diverged_at,
        "p_trace_final": float(run.p_trace[-1]) if finite else None,
        "p_trace_max": float(np.nanmax(run.p_trace)) if np.any(np.isfinite(run.p_trace)) else None,
        "no_detection_samples": int(np.sum(run.detecting == 0)),
        "nodes_per_update_mean": float(run.used.mean()),
        "estimation_errors": [round(float(e), 6) for e in err],
    }
    params = {
        "domain": config.domain,
        "epsilon": config.epsilon,
        "integrator": config.integrator,
        "riccati": config.riccati,
        "horizon": config.horizon,
        "state_model": config.state_model,
    }
    if not finite:
        msg = f"the filter diverged at sample {run.diverged_at} (p_guard {config.guard})"
        return Result(
            PROBLEM,
            inst.name,
            method,
            Status.NO_SOLUTION,
            Stop.ERROR,
            None,
            None,
            None,
            time.perf_counter() - t0,
            sense="min",
            seed=seed,
            solver_version=__version__,
            params=params,
            metrics=metrics,
            message=msg,
        )
    status = Status.FEASIBLE
    return Result(
        PROBLEM,
        inst.name,
        method,
        status,
        Stop.COMPLETED,
        float(err.mean()),
        bound,
        _solution(inst, run, motion_seed),
        time.perf_counter() - t0,
        sense="min",
        seed=seed,
        solver_version=__version__,
        params=params,
        metrics=metrics,
    )


def rekf_tracking(
    inst: TrackingInstance,
    *,
    seed: int | None = None,
    domain: str | None = None,
    integrator: str | None = None,
    epsilon: float | None = None,
    horizon: int | None = None,
    motion_seed: int | None = None,
) -> Result:
    """The robust EKF with the corrected Riccati equation (default method; a heuristic: nothing
    is proven about the error of a realised run). Options default to the instance's keys."""
    return _run_method(
        inst,
        "rekf",
        filter_config(inst, domain=domain, epsilon=epsilon, integrator=integrator, horizon=horizon),
        seed,
        motion_seed,
    )


def rekf_thesis_tracking(
    inst: TrackingInstance,
    *,
    seed: int | None = None,
    domain: str | None = None,
    epsilon: float | None = None,
    horizon: int | None = None,
    motion_seed: int | None = None,
) -> Result:
    """The robust EKF with eq. 21 as printed (A^T P + P A), always integrated in continuous time
    (the printed equation is a differential one). The instance's ``p_guard`` keeps it finite;
    ``metrics.guard_events`` and ``p_trace_max`` show the divergence."""
    return _run_method(
        inst,
        "rekf-thesis",
        filter_config(
            inst,
            domain=domain,
            epsilon=epsilon,
            integrator="continuous",
            horizon=horizon,
            riccati="thesis",
        ),
        seed,
        motion_seed,
    )


def ekf_tracking(
    inst: TrackingInstance,
    *,
    seed: int | None = None,
    domain: str | None = None,
    integrator: str | None = None,
    horizon: int | None = None,
    motion_seed: int | None = None,
) -> Result:
    """The extended Kalman filter: the robust EKF with epsilon = 0."""
    return _run_method(
        inst,
        "ekf",
        filter_config(inst, domain=domain, epsilon=0.0, integrator=integrator, horizon=horizon),
        seed,
        motion_seed,
    )


def exact_tracking(
    inst: TrackingInstance,
    *,
    seed: int | None = None,
    domain: str | None = None,
    integrator: str | None = None,
    epsilon: float | None = None,
    horizon: int | None = None,
    motion_seed: int | None = None,
) -> Result:
    """What ``--method exact`` runs: the corrected robust EKF, with the one lower bound on the
    realised mean estimation error that holds for every estimator, 0.

    No estimator is optimal for a realised run (a constant guess can be right by luck), so no
    positive bound is provable; the Kalman filter's optimality (least mean squared error among
    all estimators on a linear-Gaussian model) is a statement about expectations on a model this
    problem does not have (C(d) is not linear, the motion is not the filter's). The result is
    ``feasible`` with ``bound = 0`` (gap 1), never ``optimal``.
    """
    return _run_method(
        inst,
        "exact",
        filter_config(inst, domain=domain, epsilon=epsilon, integrator=integrator, horizon=horizon),
        seed,
        motion_seed,
        bound=0.0,
    )


METHODS = {"rekf": rekf_tracking, "rekf-thesis": rekf_thesis_tracking, "ekf": ekf_tracking}


# --- the simulate action ------------------------------------------------------------------------------
def _nearest(tree, point, count) -> set:
    count = int(min(count, tree.n))
    _, idx = tree.query(point, k=count)
    return set(np.atleast_1d(idx).tolist())


def _comparison(
    inst: TrackingInstance, phys: Run, topo: Run, nodes_phys: int, nodes_tpm: int, max_nodes: int
) -> dict:
    """The thesis's three comparisons on one run of each domain."""
    m = phys.config.horizon
    truth = phys.truth
    pe_p = np.hypot(*(phys.predictions_xy - truth.pos[m:]).T)
    pe_t = np.hypot(*(topo.predictions_xy - truth.pos[m:]).T)
    truth_t = inst.truth_tpm(truth)
    pe_tt = np.hypot(*(topo.predictions - truth_t[m:]).T)
    req_p = required_nodes(inst.tpm.tree_xy, phys.predictions_xy, pe_p)
    req_t = required_nodes(inst.tpm.tree_tc, topo.predictions, pe_tt)
    ns = np.arange(1, max_nodes + 1)
    cov = []
    for k in np.flatnonzero(pe_p < pe_t):
        sp = _nearest(inst.tpm.tree_xy, phys.predictions_xy[k], nodes_phys)
        st = _nearest(inst.tpm.tree_tc, topo.predictions[k], nodes_tpm)
        cov.append(len(sp & st) / len(sp))
    ee_p = np.hypot(*(phys.estimates_xy - truth.pos).T)
    ee_t = np.hypot(*(topo.estimates_xy - truth.pos).T)
    return {
        "estimation_error": {
            "physical": float(ee_p.mean()),
            "tpm": float(ee_t.mean()),
            "tpm_map_units": float(np.hypot(*(topo.estimates - truth_t).T).mean()),
        },
        "prediction_error": {
            "physical": float(pe_p.mean()),
            "tpm": float(pe_t.mean()),
            "tpm_map_units": float(pe_tt.mean()),
        },
        "required_nodes": {"physical": float(req_p.mean()), "tpm": float(req_t.mean())},
        "full_detection_nodes": {"physical": int(req_p.max()), "tpm": int(req_t.max())},
        "detection_probability": {
            "nodes": ns.tolist(),
            "physical": [float(np.mean(req_p <= n)) for n in ns],
            "tpm": [float(np.mean(req_t <= n)) for n in ns],
        },
        "coverage": cov,
        "guard_events": {"physical": phys.guard_events, "tpm": topo.guard_events},
        "reacquisitions": {"physical": phys.reacquired, "tpm": topo.reacquired},
        "no_detection_samples": int(np.sum(phys.detecting == 0)),
        "per_step": {
            "estimation_physical": ee_p.tolist(),
            "estimation_tpm": ee_t.tolist(),
            "prediction_physical": pe_p.tolist(),
            "prediction_tpm": pe_t.tolist(),
        },
    }


def simulate_tracking(
    inst: TrackingInstance,
    results: Sequence[Result] = (),
    *,
    trials: int = 1,
    seed: int | None = 0,
    filter: str | None = None,
    nodes_physical: int = 9,
    nodes_tpm: int = 15,
    max_nodes: int = 25,
    horizon: int | None = None,
    epsilon: float | None = None,
    integrator: str | None = None,
) -> dict:
    r"""Track the sink in both domains, ``trials`` times, and compare them as the thesis does.

    Trial ``i`` uses noise seed ``seed + i`` and, for the random motion, motion seed
    ``instance seed + i`` (trial 0 is the instance's own run). Per trial: mean estimation and
    prediction errors in metres (the TPM's back-mapped: the thesis's "corresponding" errors),
    required nodes (Definition 1: nodes in the circle of radius = prediction error around the
    prediction, in each domain's own coordinates), the nodes needed for detection at every
    sample, the detection probability with n nodes (the share of samples whose required nodes are
    at most n), and the coverage :math:`|T \cap P|/|P|` of the ``nodes_physical`` nodes nearest the
    physical prediction by the ``nodes_tpm`` nodes nearest the TPM prediction, at the samples where
    the physical prediction is the better one. The filter is ``filter`` (default: the first
    result's method, else the instance's ``filter``).
    """
    if not isinstance(trials, int) or trials < 1:
        raise InstanceError(f"must be an integer >= 1, got {trials!r}", "simulate.trials")
    name = filter or next((r.method for r in results if r.method in FILTERS), None) or inst.filter
    if name not in FILTERS:
        raise InstanceError(f"must be one of {', '.join(FILTERS)}; got {name!r}", "simulate.filter")
    for key, val in (
        ("nodes_physical", nodes_physical),
        ("nodes_tpm", nodes_tpm),
        ("max_nodes", max_nodes),
    ):
        if not isinstance(val, int) or val < 1:
            raise InstanceError(f"must be an integer >= 1, got {val!r}", f"simulate.{key}")
    riccati = "thesis" if name == "rekf-thesis" else "corrected"
    eps = 0.0 if name == "ekf" else epsilon
    integ = "continuous" if name == "rekf-thesis" else integrator
    base = 0 if seed is None else int(seed)
    t_start = time.perf_counter()
    rows = []
    for i in range(trials):
        mseed = inst.motion.get("seed", inst.seed) + i if inst.motion["model"] == "random" else None
        truth = inst.truth(mseed) if mseed is not None else inst.default_truth
        runs = {}
        for dom in DOMAINS:
            cfg = filter_config(
                inst, domain=dom, epsilon=eps, integrator=integ, horizon=horizon, riccati=riccati
            )
            runs[dom] = run_filter(inst, cfg, seed=base + i, truth=truth)
        rows.append(
            _comparison(
                inst,
                runs["physical"],
                runs["tpm"],
                nodes_phys=nodes_physical,
                nodes_tpm=nodes_tpm,
                max_nodes=max_nodes,
            )
        )
    summary = _summarise(rows, max_nodes)
    report = {
        "problem": PROBLEM,
        "instance": inst.name,
        "filter": name,
        "trials": trials,
        "seed": base,
        "horizon": horizon or inst.horizon,
        "epsilon": 0.0 if name == "ekf" else (inst.epsilon if epsilon is None else epsilon),
        "nodes_physical": nodes_physical,
        "nodes_tpm": nodes_tpm,
        "summary": summary,
        "first_trial": rows[0],
        "runtime_s": time.perf_counter() - t_start,
    }
    report["text"] = _table(inst, report)
    return report


def _summarise(rows: list[dict], max_nodes: int) -> dict:
    def stat(values):
        v = np.asarray(values, dtype=float)
        return {
            "mean": float(v.mean()),
            "std": float(v.std()),
            "min": float(v.min()),
            "max": float(v.max()),
        }

    out: dict[str, Any] = {}
    for key in ("estimation_error", "prediction_error", "required_nodes", "full_detection_nodes"):
        out[key] = {dom: stat([r[key][dom] for r in rows]) for dom in ("physical", "tpm")}
    det = {
        dom: np.mean([r["detection_probability"][dom] for r in rows], axis=0)
        for dom in ("physical", "tpm")
    }
    out["detection_probability"] = {
        "nodes": list(range(1, max_nodes + 1)),
        **{d: [float(x) for x in v] for d, v in det.items()},
    }
    pooled = {
        dom: np.concatenate([np.array(r["per_step"][f"prediction_{dom}"]) for r in rows])
        for dom in ("physical", "tpm")
    }
    out["prediction_error_pooled"] = {d: float(v.mean()) for d, v in pooled.items()}
    cov = (
        np.concatenate([np.asarray(r["coverage"], dtype=float) for r in rows])
        if rows
        else np.zeros(0)
    )
    out["coverage"] = {
        "samples": int(cov.size),
        "mean": float(cov.mean()) if cov.size else None,
        "min": float(cov.min()) if cov.size else None,
        "share_at_least_0.8": float(np.mean(cov >= 0.8)) if cov.size else None,
    }
    out["guard_events"] = {
        dom: int(sum(r["guard_events"][dom] for r in rows)) for dom in ("physical", "tpm")
    }
    out["reacquisitions"] = {
        dom: int(sum(r["reacquisitions"][dom] for r in rows)) for dom in ("physical", "tpm")
    }
    out["no_detection_samples"] = int(sum(r["no_detection_samples"] for r in rows))
    return out


def _table(inst: TrackingInstance, rep: dict) -> str:
    s = rep["summary"]
    det = s["detection_probability"]

    def first_full(dom):
        for n, p in zip(det["nodes"], det[dom]):
            if p >= 1.0 - 1e-12:
                return str(n)
        return f">{det['nodes'][-1]}"

    lines = [
        f"{inst.name}: {rep['filter']} (epsilon {rep['epsilon']:g}), {rep['trials']} trial(s), "
        f"prediction {rep['horizon']} sample(s) ahead",
        f"{'':34s}{'physical':>12s}{'tpm':>12s}   thesis (phys / tpm)",
        f"{'mean estimation error (m)':34s}{s['estimation_error']['physical']['mean']:12.3f}"
        f"{s['estimation_error']['tpm']['mean']:12.3f}",
        f"{'mean prediction error (m)':34s}{s['prediction_error']['physical']['mean']:12.3f}"
        f"{s['prediction_error']['tpm']['mean']:12.3f}   0.47 / 0.65",
        f"{'mean required nodes':34s}{s['required_nodes']['physical']['mean']:12.2f}"
        f"{s['required_nodes']['tpm']['mean']:12.2f}",
        f"{'nodes for 100 % detection (all)':34s}{first_full('physical'):>12s}{first_full('tpm'):>12s}   9 / 15",
    ]
    n6 = min(6, len(det["nodes"])) - 1
    lines.append(
        f"{'detection probability, 6 nodes':34s}{det['physical'][n6]:12.3f}{det['tpm'][n6]:12.3f}"
        "   0.92 / 0.84"
    )
    c = s["coverage"]
    if c["samples"]:
        lines.append(
            f"coverage |T&P|/|P| ({rep['nodes_physical']} phys / {rep['nodes_tpm']} tpm nodes) over "
            f"{c['samples']} samples: mean {c['mean']:.3f}, min {c['min']:.3f}, "
            f"share >= 0.8: {c['share_at_least_0.8']:.3f}   (thesis: min 0.5, 86 % >= 0.8)"
        )
    lines.append(
        f"guard events (P capped/reset): physical {s['guard_events']['physical']}, tpm "
        f"{s['guard_events']['tpm']}; track re-acquisitions: physical {s['reacquisitions']['physical']}, "
        f"tpm {s['reacquisitions']['tpm']}; samples without a detecting node: {s['no_detection_samples']}"
    )
    return "\n".join(lines)


# --- cost per step --------------------------------------------------------------------------------
def filter_step_cost(
    inst: TrackingInstance, *, domain: str = "physical", integrator: str = "discrete", seed: int = 0
) -> dict:
    """Cost of every filter step of one run (s): wall time (mean, median, 90th percentile, max)
    and the thread's CPU time (median, 90th percentile, max; free of the waits of a loaded
    machine), and the nodes used per update."""
    cfg = filter_config(inst, domain=domain, integrator=integrator)
    run = run_filter(inst, cfg, seed=seed, timing=True)
    t = run.step_seconds[1:]
    c = run.step_cpu_seconds[1:]
    return {
        "nodes": inst.n,
        "domain": domain,
        "integrator": integrator,
        "steps": int(t.size),
        "mean_s": float(t.mean()),
        "median_s": float(np.median(t)),
        "p90_s": float(np.percentile(t, 90)),
        "max_s": float(t.max()),
        "cpu_median_s": float(np.median(c)),
        "cpu_p90_s": float(np.percentile(c, 90)),
        "cpu_max_s": float(c.max()),
        "nodes_per_update": float(run.used.mean()),
    }
