r"""Benchmarks of ``l1-recovery``: per-column speed, the phase transition, real readings.

Run ``python -m benchmarks.l1_speed STUDY [options]`` with STUDY one of

``speed``
    Per-column basis-pursuit time at N = 256, M = 77 on the same instances for every back-end:
    the HiGHS LP built once and re-solved (``auto``/``logical``/``previous`` starting bases), HiGHS
    rebuilt for every column (cold), and the peer cvxpy + Clarabel with a ``Parameter`` for y
    (total and Clarabel's own solve time). Medians over ``--repeats`` instances; with
    ``--memory`` each back-end also runs alone under ``/usr/bin/time -v`` for its peak RSS.
``phase``
    Empirical phase transition at N = 200 for δ = 0.1 … 0.9, ±1 and Gaussian amplitudes, for
    bp-highs, bp-clarabel, OMP and CoSaMP: success (relative error <= 1e-3) against k, a
    logistic fit of the 50 % point ρ50 per δ with a parametric-bootstrap 90 % interval, the
    ratio ρ50/ρ_W and a plot. ``--scale`` multiplies the number of trials (1.0 = 200 signals per
    (δ, k, amplitude law); 0.5 took 65 min on a shared 2-core machine, the default 0.1 takes about
    a fifth of that). ``--deltas``, ``--methods`` and ``--columns-per-matrix`` narrow or refine it.
``paired``
    Precision run of basis pursuit at one δ (``--delta``, ``--nodes``, ``--ks``, ``--trials``): every
    trial draws its own Gaussian Φ, support and signs and is solved with ±1 and with Gaussian
    amplitudes of the same support and signs on the same Φ (HiGHS, the library's LP object). The
    two outcomes must agree for an exact solver; agreement, P(success | k) with Wilson and
    Clopper–Pearson 95 % intervals under the library's criterion (relative error <= 1e-3) and a
    strict one (1e-6), and the logistic fits are written to ``l1_paired_TAG.json``.
``theory``
    The exact finite-N success probability (:mod:`mobopt.physics.phase_transition`) at N = 200
    for every δ over the phase run's k range: the lattice 50 % crossing and the value the logistic
    estimator of ``phase`` converges to; compared k by k with every ``l1_paired_*.json`` in
    ``--output`` (plus one plot per paired run). Writes ``l1_theory.json``.
``realdata``
    The Intel Lab temperatures (50 nodes × 240 slots, slot means removed) recovered for a sweep
    of M in several bases, against the best k-term (k = ⌊ρ_W M⌋) and best M-term approximations.
``all``
    ``speed``, ``phase`` and ``realdata`` in turn.

Results are printed as Markdown tables and written (JSON + PNG) to ``--output`` (default
``docs/benchmarks``).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

DELTAS = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9)


def _synthetic(
    n: int,
    m: int,
    k: int,
    slots: int,
    seed: int,
    amplitudes: str = "gaussian",
    basis: str = "identity",
):
    from mobopt.problems import instance_from_dict

    return instance_from_dict(
        {
            "problem": "l1-recovery",
            "name": f"bench-n{n}-m{m}-k{k}-s{seed}",
            "nodes": n,
            "measurements": m,
            "basis": basis,
            "seed": seed,
            "matrix_seed": seed,
            "signal": {"sparsity": k, "slots": slots, "amplitudes": amplitudes},
        }
    )


def _peak_rss_mb() -> float:
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


# ============================================================================ speed
SPEED_BACKENDS = ("highs-auto", "highs-logical", "highs-previous", "highs-rebuild", "clarabel")


def _speed_one(backend: str, a: np.ndarray, y: np.ndarray) -> dict[str, Any]:
    """Per-column seconds of one back-end on one instance (list), plus the optimum per column."""
    from mobopt.solvers.l1_recovery import BasisPursuitHighs, bp_conic_columns, bp_highs_columns

    t_cols = y.shape[1]
    if backend.startswith("highs-") and backend != "highs-rebuild":
        run = bp_highs_columns(a, y, warm=backend.split("-", 1)[1])
        return {
            "per_column_s": run.column_times.tolist(),
            "iterations": run.iterations.tolist(),
            "l1": np.abs(run.s).sum(axis=0).tolist(),
            "solved": bool(run.solved.all()),
        }
    if backend == "highs-rebuild":
        times, iters, l1 = [], [], []
        ok = True
        for t in range(t_cols):
            t0 = time.perf_counter()
            lp = BasisPursuitHighs(a)
            s, _, st, it = lp.solve(y[:, t], warm="cold")
            times.append(time.perf_counter() - t0)
            iters.append(it)
            ok &= st == "optimal"
            l1.append(float(np.abs(s).sum()) if s is not None else math.nan)
        return {"per_column_s": times, "iterations": iters, "l1": l1, "solved": ok}
    if backend == "clarabel":
        run = bp_conic_columns(a, y, solver="clarabel")
        return {
            "per_column_s": run.column_times.tolist(),
            "iterations": run.iterations.tolist(),
            "l1": np.abs(run.s).sum(axis=0).tolist(),
            "solved": bool(run.solved.all()),
            "statuses": sorted(set(run.statuses)),
        }
    raise ValueError(f"unknown backend {backend!r}")


def _clarabel_solver_time(a: np.ndarray, y: np.ndarray) -> list[float]:
    """Clarabel's own solve time per column (cvxpy's ``solver_stats.solve_time``)."""
    import warnings

    from mobopt.models.l1_recovery import build_basis_pursuit_conic

    model = build_basis_pursuit_conic(a)
    out = []
    for t in range(y.shape[1]):
        model.y.value = y[:, t]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            model.problem.solve(solver="CLARABEL")
        out.append(float(model.problem.solver_stats.solve_time or math.nan))
    return out


def run_speed(
    n: int = 256,
    m: int = 77,
    ks: Sequence[int] | None = None,
    columns: int = 40,
    repeats: int = 5,
    memory: bool = False,
    backends: Sequence[str] = SPEED_BACKENDS,
) -> dict[str, Any]:
    from mobopt.instances.l1_recovery import weak_threshold

    rho = weak_threshold(m / n)
    if ks is None:
        ks = (int(0.5 * rho * m), int(0.9 * rho * m))
    out: dict[str, Any] = {
        "n": n,
        "m": m,
        "rho_w": rho,
        "columns": columns,
        "repeats": repeats,
        "cases": [],
    }
    for k in ks:
        per: dict[str, list[float]] = {b: [] for b in backends}
        per["clarabel-solver-only"] = []
        iters: dict[str, list[float]] = {b: [] for b in backends}
        agree = 0.0
        for r in range(repeats):
            inst = _synthetic(n, m, k, columns, seed=1000 + r, amplitudes="gaussian")
            a, y = inst.sensing, inst.recovery_data
            ref = None
            order = list(backends)
            if r % 2:
                order.reverse()  # alternate the order so drifting machine load hits both sides
            for b in order:
                res = _speed_one(b, a, y)
                per[b].append(statistics.median(res["per_column_s"]))
                iters[b].append(statistics.median(res["iterations"]))
                if ref is None:
                    ref = np.asarray(res["l1"])
                else:
                    agree = max(
                        agree,
                        float(np.max(np.abs(np.asarray(res["l1"]) - ref) / np.maximum(ref, 1e-12))),
                    )
            if "clarabel" in backends:
                per["clarabel-solver-only"].append(statistics.median(_clarabel_solver_time(a, y)))
            print(
                f"[speed k={k} {r + 1}/{repeats}] "
                + ", ".join(f"{b} {per[b][-1] * 1e3:.2f} ms" for b in backends),
                file=sys.stderr,
                flush=True,
            )
        case = {
            "k": k,
            "rho": k / m,
            "median_ms": {b: statistics.median(v) * 1e3 for b, v in per.items() if v},
            "min_ms": {b: min(v) * 1e3 for b, v in per.items() if v},
            "max_ms": {b: max(v) * 1e3 for b, v in per.items() if v},
            "iterations": {b: statistics.median(v) for b, v in iters.items() if v},
            "max_relative_l1_disagreement": agree,
        }
        if "clarabel" in per and "highs-auto" in per:
            case["speedup_vs_clarabel"] = (
                case["median_ms"]["clarabel"] / case["median_ms"]["highs-auto"]
            )
        out["cases"].append(case)
    if memory:
        out["peak_rss_mb"] = {b: _measure_memory(b, n, m, ks[0], columns) for b in backends}
    return out


def _measure_memory(backend: str, n: int, m: int, k: int, columns: int) -> float | None:
    """Peak RSS (MB) of one back-end alone in a fresh process, from ``/usr/bin/time -v``."""
    if not os.path.exists("/usr/bin/time"):
        return None
    cmd = [
        "/usr/bin/time",
        "-v",
        sys.executable,
        str(Path(__file__).resolve()),
        "_speed_single",
        "--backend",
        backend,
        "--n",
        str(n),
        "--m",
        str(m),
        "--k",
        str(k),
        "--columns",
        str(columns),
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    for line in proc.stderr.splitlines():
        if "Maximum resident set size" in line:
            return int(line.split(":")[1]) / 1024.0
    return None


def speed_markdown(res: dict[str, Any]) -> str:
    lines = [
        f"N = {res['n']}, M = {res['m']} (δ = {res['m'] / res['n']:.3f}, ρ_W = {res['rho_w']:.4f}), "
        f"{res['columns']} columns per instance, median of {res['repeats']} instances "
        "(each instance's own median per column).",
        "",
    ]
    for case in res["cases"]:
        lines.append(
            f"k = {case['k']} (ρ = k/M = {case['rho']:.3f}); largest relative disagreement of the "
            f"per-column optima between back-ends: {case['max_relative_l1_disagreement']:.1e}"
        )
        lines.append("")
        lines.append(
            "| back-end | ms / column (median) | min – max over instances | simplex / IPM iterations |"
        )
        lines.append("|---|---:|---:|---:|")
        for b, v in case["median_ms"].items():
            it = case["iterations"].get(b)
            lines.append(
                f"| {b} | {v:.2f} | {case['min_ms'][b]:.2f} – {case['max_ms'][b]:.2f} | "
                f"{'' if it is None else f'{it:g}'} |"
            )
        if "speedup_vs_clarabel" in case:
            lines.append("")
            lines.append(
                f"HiGHS (auto) is {case['speedup_vs_clarabel']:.1f}x faster than cvxpy + Clarabel per column."
            )
        lines.append("")
    if res.get("peak_rss_mb"):
        lines.append(
            "Peak resident memory, each back-end alone in a fresh process (`/usr/bin/time -v`): "
            + ", ".join(f"{b} {v:.0f} MB" for b, v in res["peak_rss_mb"].items() if v is not None)
        )
    return "\n".join(lines)


# ============================================================================ phase transition
PHASE_METHODS = ("bp-highs", "bp-clarabel", "omp", "cosamp")


def _k_grid(m: int, rho_w: float) -> list[int]:
    lo = max(1, int(math.floor(0.55 * rho_w * m)))
    hi = min(m - 1, int(math.ceil(1.45 * rho_w * m)))
    step = max(1, int(round((hi - lo) / 14)))
    return list(range(lo, hi + 1, step))


def _successes(method: str, inst, *, omp_cap: float) -> np.ndarray:
    from mobopt.instances.l1_recovery import SUCCESS_TOL
    from mobopt.solvers.l1_recovery import (
        bp_conic_columns,
        bp_highs_columns,
        cosamp_columns,
        omp_columns,
        omp_support_cap,
    )

    a, y = inst.sensing, inst.recovery_data
    tol = 1e-7 * np.linalg.norm(y, axis=0)
    if method == "bp-highs":
        run = bp_highs_columns(a, y)
    elif method == "bp-clarabel":
        run = bp_conic_columns(a, y)
    elif method == "omp":
        run = omp_columns(a, y, tol, omp_support_cap(inst.measurements, inst.nodes, omp_cap))
    elif method == "cosamp":
        run = cosamp_columns(
            a, y, inst.sparsity, tol, max_iter=50
        )  # oracle sparsity, as is customary
    else:
        raise ValueError(method)
    s_true = inst.true_coefficients
    err = np.linalg.norm(run.s - s_true, axis=0) / np.maximum(
        np.linalg.norm(s_true, axis=0), 1e-300
    )
    return err <= SUCCESS_TOL


def _logistic(
    x: np.ndarray, w: np.ndarray, n: np.ndarray, ridge: float = 1e-2
) -> tuple[float, float]:
    """Binomial logistic regression logit P = b0 + b1 x by Newton's method (IRLS); a small ridge on
    b1 keeps the estimate finite when the data are perfectly separated. Returns (b0, b1)."""
    from scipy.special import expit

    xs = np.column_stack([np.ones_like(x), x])
    beta = np.zeros(2)
    pen = np.array([0.0, ridge])
    for _ in range(100):
        p = expit(xs @ beta)
        grad = xs.T @ (w - n * p) - pen * beta
        hess = xs.T @ (xs * (n * p * (1 - p) + 1e-12)[:, None]) + np.diag(pen)
        step = np.linalg.solve(hess, grad)
        beta += step
        if np.max(np.abs(step)) < 1e-10:
            break
    return float(beta[0]), float(beta[1])


def fit_fifty(
    rhos: np.ndarray, wins: np.ndarray, trials: np.ndarray, *, bootstrap: int = 400, seed: int = 0
) -> dict[str, float | None]:
    """Logistic fit P(success) = 1 / (1 + exp(b (rho - rho50))) by maximum likelihood, and a
    parametric-bootstrap 90 % interval for rho50."""
    rhos = np.asarray(rhos, float)
    wins = np.asarray(wins, float)
    trials = np.asarray(trials, float)
    if wins.sum() == 0 or wins.sum() == trials.sum():
        return {"rho50": None, "slope": None, "rho50_lo": None, "rho50_hi": None}
    mu, sd = float(rhos.mean()), float(rhos.std()) or 1.0
    x = (rhos - mu) / sd

    def fit(w):
        b0, b1 = _logistic(x, w, trials)
        if b1 >= 0:  # success must fall with rho; otherwise no 50 % point
            return None, None
        return mu + sd * (-b0 / b1), -b1 / sd

    r50, slope = fit(wins)
    if r50 is None:
        return {"rho50": None, "slope": None, "rho50_lo": None, "rho50_hi": None}
    rng = np.random.default_rng(seed)
    p_hat = 1.0 / (1.0 + np.exp(slope * (rhos - r50)))
    boots = []
    for _ in range(bootstrap):
        w = rng.binomial(trials.astype(int), p_hat).astype(float)
        if 0 < w.sum() < trials.sum():
            b = fit(w)[0]
            if b is not None:
                boots.append(b)
    lo, hi = (
        (float(np.percentile(boots, 5)), float(np.percentile(boots, 95))) if boots else (None, None)
    )
    return {"rho50": float(r50), "slope": float(slope), "rho50_lo": lo, "rho50_hi": hi}


def run_phase(
    scale: float = 0.1,
    n: int = 200,
    deltas: Sequence[float] = DELTAS,
    methods: Sequence[str] = PHASE_METHODS,
    amplitudes: Sequence[str] = ("sign", "gaussian"),
    clarabel_share: float = 0.25,
    omp_cap: float = 1.5,
    columns_per_matrix: int = 20,
    bootstrap: int = 400,
) -> dict[str, Any]:
    from mobopt.instances.l1_recovery import RHO_W_TABLE, weak_threshold

    trials = max(4, int(round(200 * scale)))
    out: dict[str, Any] = {
        "n": n,
        "scale": scale,
        "trials": trials,
        "omp_cap": omp_cap,
        "clarabel_share": clarabel_share,
        "columns_per_matrix": columns_per_matrix,
        "grid": [],
        "fits": [],
    }
    t_start = time.perf_counter()
    for delta in deltas:
        m = int(round(delta * n))
        rho_w = weak_threshold(m / n)
        ks = _k_grid(m, rho_w)
        for amp in amplitudes:
            counts: dict[str, dict[int, list[int]]] = {meth: {} for meth in methods}
            for k in ks:
                for meth in methods:
                    want = (
                        trials
                        if meth != "bp-clarabel"
                        else max(4, int(round(trials * clarabel_share)))
                    )
                    wins = done = 0
                    batch = 0
                    while done < want:
                        cols = min(columns_per_matrix, want - done)
                        seed = int(1e6 * delta) + 1000 * k + batch + (0 if amp == "sign" else 500)
                        inst = _synthetic(n, m, k, cols, seed=seed, amplitudes=amp)
                        ok = _successes(meth, inst, omp_cap=omp_cap)
                        wins += int(ok.sum())
                        done += cols
                        batch += 1
                    counts[meth][k] = [wins, done]
                    out["grid"].append(
                        {
                            "delta": delta,
                            "m": m,
                            "k": k,
                            "rho": k / m,
                            "amplitudes": amp,
                            "method": meth,
                            "successes": wins,
                            "trials": done,
                        }
                    )
            for meth in methods:
                kk = np.array(sorted(counts[meth]))
                w = np.array([counts[meth][k][0] for k in kk])
                tr = np.array([counts[meth][k][1] for k in kk])
                fit = fit_fifty(kk / m, w, tr, bootstrap=bootstrap, seed=int(delta * 100))
                row = {
                    "delta": delta,
                    "m": m,
                    "amplitudes": amp,
                    "method": meth,
                    "rho_w": rho_w,
                    "rho_w_table": RHO_W_TABLE.get(round(delta, 1)),
                    **fit,
                    "ratio": (fit["rho50"] / rho_w) if fit["rho50"] is not None else None,
                    "trials_per_k": int(tr.max()) if tr.size else 0,
                }
                out["fits"].append(row)
                r50 = (
                    "-"
                    if fit["rho50"] is None
                    else f"{fit['rho50']:.4f} ({row['ratio']:.3f} x rho_W)"
                )
                print(
                    f"[phase δ={delta} {amp:8s} {meth:11s}] rho50 = {r50}  "
                    f"({time.perf_counter() - t_start:.0f} s)",
                    file=sys.stderr,
                    flush=True,
                )
    out["wall_s"] = time.perf_counter() - t_start
    return out


def phase_markdown(res: dict[str, Any]) -> str:
    lines = [
        f"N = {res['n']}, {res['trials']} signals per (δ, k, amplitude law) "
        f"(bp-clarabel: {max(4, int(round(res['trials'] * res['clarabel_share'])))}), "
        f"{res['columns_per_matrix']} signals per drawn Φ, success = relative error ≤ 1e-3; "
        f"OMP support cap {res['omp_cap']} ρ_W M, CoSaMP given the true k; "
        f"wall time {res['wall_s'] / 60:.1f} min.",
        "",
    ]
    methods = sorted(
        {f["method"] for f in res["fits"]},
        key=lambda s: PHASE_METHODS.index(s) if s in PHASE_METHODS else 99,
    )
    for amp in ("sign", "gaussian"):
        rows = [f for f in res["fits"] if f["amplitudes"] == amp]
        if not rows:
            continue
        lines.append(
            f"**{'±1' if amp == 'sign' else 'Gaussian'} amplitudes** — fitted ρ50 (90 % bootstrap "
            "interval) and ρ50 / ρ_W:"
        )
        lines.append("")
        lines.append("| δ | ρ_W | " + " | ".join(methods) + " |")
        lines.append("|---|---:|" + "---:|" * len(methods))
        for delta in sorted({f["delta"] for f in rows}):
            cells = []
            for meth in methods:
                f = next((x for x in rows if x["delta"] == delta and x["method"] == meth), None)
                if f is None or f["rho50"] is None:
                    cells.append("–")
                else:
                    ci = (
                        ""
                        if f["rho50_lo"] is None
                        else f" [{f['rho50_lo']:.3f}, {f['rho50_hi']:.3f}]"
                    )
                    cells.append(f"{f['rho50']:.3f}{ci} ({f['ratio']:.3f})")
            rw = next(x["rho_w"] for x in rows if x["delta"] == delta)
            lines.append(f"| {delta:.1f} | {rw:.4f} | " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


# ============================================================================ paired precision run
#: Strict success criterion of the paired run: exact recovery up to solver round-off.
STRICT_TOL = 1e-6
#: HiGHS options of the re-solve of a disagreeing trial (tolerances 1000x tighter, from scratch).
TIGHT_HIGHS = {"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10}
PAIRED_LAWS = ("sign", "gaussian")


def _interval(wins: int, trials: int, method: str) -> tuple[float, float]:
    """95 % binomial interval for wins / trials (``exact`` = Clopper–Pearson, or ``wilson``)."""
    from scipy.stats import binomtest

    ci = binomtest(int(wins), int(trials)).proportion_ci(confidence_level=0.95, method=method)
    return float(ci.low), float(ci.high)


def _paired_trial(
    n: int, m: int, k: int, seed: Sequence[int], tight: Mapping[str, Any] | None = None
):
    """One draw (Φ, support, signs, magnitudes) solved with ±1 and with Gaussian amplitudes carrying
    the same support and signs. Returns per law ``(relative error, l1 gap, status, iterations)`` with
    the l1 gap (‖x‖₁ − ‖ŝ‖₁)/‖x‖₁ (> 0: x is not a minimiser), and the smallest |x_i| / ‖x‖₂ of the
    Gaussian-amplitude signal."""
    from mobopt.solvers.l1_recovery import BasisPursuitHighs

    rng = np.random.default_rng(list(seed))
    a = rng.standard_normal((m, n)) / math.sqrt(m)
    idx = rng.choice(n, size=k, replace=False)
    signs = np.where(rng.random(k) < 0.5, -1.0, 1.0)
    mags = np.abs(rng.standard_normal(k))
    lp = BasisPursuitHighs(a, solver_options=tight)
    out = []
    for amp in (np.ones(k), mags):
        x = np.zeros(n)
        x[idx] = signs * amp
        s, _, status, iters = lp.solve(a @ x, warm="cold" if tight else "logical")
        if s is None:
            out.append((math.inf, math.nan, status, iters))
            continue
        l1x = float(np.abs(x).sum())
        out.append(
            (
                float(np.linalg.norm(s - x) / np.linalg.norm(x)),
                (l1x - float(np.abs(s).sum())) / l1x,
                status,
                iters,
            )
        )
    return out, float(mags.min() / np.linalg.norm(mags))


def _law_summary(err: np.ndarray, gap: np.ndarray, tol: float) -> dict[str, Any]:
    ok = err <= tol
    w, t = int(ok.sum()), int(err.size)
    return {
        "successes": w,
        "p": w / t,
        "wilson95": _interval(w, t, "wilson"),
        "clopper_pearson95": _interval(w, t, "exact"),
        "max_error_success": float(err[ok].max()) if w else None,
        "min_error_failure": float(err[~ok].min()) if w < t else None,
        "min_l1_gap_failure": float(np.nanmin(gap[~ok])) if w < t else None,
        "max_l1_gap_success": float(np.nanmax(gap[ok])) if w else None,
    }


def run_paired(
    n: int = 200,
    delta: float = 0.1,
    ks: Sequence[int] = (1, 2, 3, 4, 5, 6, 7),
    trials: int | Mapping[int, int] = 4000,
    seed: int = 2024,
    bootstrap: int = 2000,
) -> dict[str, Any]:
    """Paired precision run of basis pursuit at one δ.

    Every trial draws its own Gaussian Φ (M x N, entries N(0, 1/M)), support and signs, and solves
    basis pursuit (HiGHS, the library's :class:`BasisPursuitHighs`) twice on the same Φ: with ±1
    amplitudes and with Gaussian amplitudes carrying the same support and signs. For an exact
    solver, whether x is the unique minimiser depends only on the support and the signs, so the two
    outcomes must agree trial by trial. Outcomes are judged with the library's criterion (relative
    error <= ``SUCCESS_TOL`` = 1e-3) and with ``STRICT_TOL`` (1e-6); a trial whose outcomes differ is
    solved again with ``TIGHT_HIGHS`` tolerances from scratch and recorded.
    """
    from mobopt.instances.l1_recovery import SUCCESS_TOL, weak_threshold

    m = int(round(delta * n))
    rho_w = weak_threshold(m / n)
    per_k = trials if isinstance(trials, Mapping) else {k: int(trials) for k in ks}
    criteria = {"library": SUCCESS_TOL, "strict": STRICT_TOL}
    edges = np.arange(
        -16.0, 1.01, 1.0
    )  # log10 relative-error histogram bins (underflow in the first)
    rows, disagreements = [], []
    t_start, c_start = time.perf_counter(), time.process_time()
    for k in ks:
        tk = int(per_k[k])
        err = {law: np.zeros(tk) for law in PAIRED_LAWS}
        gap = {law: np.zeros(tk) for law in PAIRED_LAWS}
        iters = {law: 0 for law in PAIRED_LAWS}
        unsolved = 0
        for trial in range(tk):
            key = (seed, n, m, k, trial)
            res, min_mag = _paired_trial(n, m, k, key)
            for law, (e, g, status, it) in zip(PAIRED_LAWS, res):
                err[law][trial], gap[law][trial] = e, g
                iters[law] += it
                unsolved += status != "optimal"
            if any((res[0][0] <= tol) != (res[1][0] <= tol) for tol in criteria.values()):
                again, _ = _paired_trial(n, m, k, key, tight=TIGHT_HIGHS)
                disagreements.append(
                    {
                        "k": k,
                        "trial": trial,
                        "seed": list(key),
                        "min_gaussian_magnitude_over_norm": min_mag,
                        "default": {
                            law: {"rel_error": r[0], "l1_gap": r[1], "status": r[2]}
                            for law, r in zip(PAIRED_LAWS, res)
                        },
                        "tight_cold": {
                            law: {"rel_error": r[0], "l1_gap": r[1], "status": r[2]}
                            for law, r in zip(PAIRED_LAWS, again)
                        },
                    }
                )
        row: dict[str, Any] = {
            "k": k,
            "rho": k / m,
            "rho_over_rho_w": k / m / rho_w,
            "trials": tk,
            "unsolved_lps": unsolved,
        }
        for cname, tol in criteria.items():
            agree = int(((err["sign"] <= tol) == (err["gaussian"] <= tol)).sum())
            row[cname] = {
                "agree": agree,
                "agreement": agree / tk,
                **{law: _law_summary(err[law], gap[law], tol) for law in PAIRED_LAWS},
            }
        for law in PAIRED_LAWS:
            hist, _ = np.histogram(np.log10(np.clip(err[law], 1e-16, 10.0)), bins=edges)
            row[f"log10_error_histogram_{law}"] = hist.tolist()
            row[f"mean_iterations_{law}"] = iters[law] / tk
        rows.append(row)
        lib, strict = row["library"], row["strict"]
        print(
            f"[paired δ={delta} k={k}] library: ±1 {lib['sign']['successes']}/{tk}, Gaussian "
            f"{lib['gaussian']['successes']}/{tk}, agree {lib['agree']}; strict: ±1 {strict['sign']['successes']}, "
            f"Gaussian {strict['gaussian']['successes']}, agree {strict['agree']} "
            f"({time.perf_counter() - t_start:.0f} s)",
            file=sys.stderr,
            flush=True,
        )
    fits = {}
    for cname in criteria:
        for law in PAIRED_LAWS:
            for name, sel in (("all_k", list(ks)), ("k2_6", [k for k in ks if 2 <= k <= 6])):
                sub = [r for r in rows if r["k"] in sel]
                if len(sub) < 2:
                    continue
                f = fit_fifty(
                    np.array([r["rho"] for r in sub]),
                    np.array([r[cname][law]["successes"] for r in sub]),
                    np.array([r["trials"] for r in sub]),
                    bootstrap=bootstrap,
                    seed=int(delta * 100),
                )
                for key in ("", "_lo", "_hi"):
                    v = f[f"rho50{key}"]
                    f[f"ratio{key}"] = None if v is None else v / rho_w
                fits[f"{cname}/{law}/{name}"] = f
    return {
        "n": n,
        "m": m,
        "delta": delta,
        "rho_w": rho_w,
        "seed": seed,
        "criteria": criteria,
        "tight_highs": TIGHT_HIGHS,
        "histogram_log10_edges": edges.tolist(),
        "rows": rows,
        "disagreements": disagreements,
        "fits": fits,
        "wall_s": time.perf_counter() - t_start,
        "cpu_s": time.process_time() - c_start,
    }


def paired_markdown(res: dict[str, Any]) -> str:
    m, rho_w = res["m"], res["rho_w"]
    tot = sum(r["trials"] for r in res["rows"])
    lines = [
        f"N = {res['n']}, M = {m} (δ = {res['delta']}), ρ_W = {rho_w:.4f} (ρ_W M = {rho_w * m:.3f}); "
        f"each trial its own Gaussian Φ, support and signs, solved with ±1 and with Gaussian "
        f"amplitudes; {tot} trials; wall {res['wall_s']:.0f} s, CPU {res['cpu_s']:.0f} s.",
        "",
    ]
    for cname, tol in res["criteria"].items():
        agree = sum(r[cname]["agree"] for r in res["rows"])
        lines += [
            f"Criterion `{cname}` (relative error ≤ {tol:g}): paired agreement {agree}/{tot}.",
            "",
            "| k | ρ = k/M | ρ/ρ_W | trials | P ±1 [Wilson 95 %] | ±1 Clopper–Pearson 95 % | "
            "P Gaussian [Wilson 95 %] | agree |",
            "|---:|---:|---:|---:|---:|---:|---:|---:|",
        ]
        for r in res["rows"]:
            s, g = r[cname]["sign"], r[cname]["gaussian"]
            lines.append(
                f"| {r['k']} | {r['rho']:.3f} | {r['rho_over_rho_w']:.3f} | {r['trials']} | "
                f"{s['p']:.4f} [{s['wilson95'][0]:.4f}, {s['wilson95'][1]:.4f}] | "
                f"[{s['clopper_pearson95'][0]:.4f}, {s['clopper_pearson95'][1]:.4f}] | "
                f"{g['p']:.4f} [{g['wilson95'][0]:.4f}, {g['wilson95'][1]:.4f}] | "
                f"{r[cname]['agree']}/{r['trials']} |"
            )
        lines.append("")
    lines += ["| fit (criterion/law/k set) | ρ50 [90 % bootstrap] | ρ50 / ρ_W |", "|---|---:|---:|"]
    for name, f in res["fits"].items():
        if f["rho50"] is not None:
            lines.append(
                f"| {name} | {f['rho50']:.4f} [{f['rho50_lo']:.4f}, {f['rho50_hi']:.4f}] | "
                f"{f['ratio']:.3f} [{f['ratio_lo']:.3f}, {f['ratio_hi']:.3f}] |"
            )
    return "\n".join(lines)


# ============================================================================ exact finite-N theory
def _lattice_crossing(ks: Sequence[int], ps: Sequence[float]) -> dict[str, Any]:
    """Where P(k) crosses 1/2 on the integer lattice: the bracketing k and the crossing by linear
    interpolation of logit P between them."""
    for k0, k1, p0, p1 in zip(ks, ks[1:], ps, ps[1:]):
        if p0 >= 0.5 > p1:
            l0, l1 = math.log(p0 / (1 - p0)), math.log(p1 / (1 - p1))
            return {
                "k_below": k0,
                "k_above": k1,
                "p_below": p0,
                "p_above": p1,
                "k50_logit_interp": k0 + (k1 - k0) * l0 / (l0 - l1),
                "k50_linear_interp": k0 + (k1 - k0) * (p0 - 0.5) / (p0 - p1),
            }
    return {}


def paired_lattice(
    res: dict[str, Any],
    criterion: str = "strict",
    law: str = "sign",
    boots: int = 4000,
    seed: int = 0,
) -> dict[str, Any]:
    """The measured 50 % crossing of a paired run on the integer lattice (logit interpolation between
    the bracketing k, with a parametric-bootstrap 95 % interval), and the lack of fit of the logistic
    curve of :func:`fit_fifty` over all k (fitted P per k, Pearson chi-square, k - 2 degrees of freedom)."""
    rows = res["rows"]
    m, rho_w = res["m"], res["rho_w"]
    ks = [r["k"] for r in rows]
    wins = np.array([r[criterion][law]["successes"] for r in rows], dtype=float)
    trials = np.array([r["trials"] for r in rows], dtype=float)
    cross = _lattice_crossing(ks, list(wins / trials))
    out: dict[str, Any] = {"criterion": criterion, "law": law, **cross}
    if cross:
        rng = np.random.default_rng(seed)
        i0 = ks.index(cross["k_below"])
        draws = []
        for _ in range(boots):
            p0 = rng.binomial(int(trials[i0]), cross["p_below"]) / trials[i0]
            p1 = rng.binomial(int(trials[i0 + 1]), cross["p_above"]) / trials[i0 + 1]
            c = _lattice_crossing(ks[i0 : i0 + 2], [p0, p1])
            if c:
                draws.append(c["k50_logit_interp"])
        out["k50_logit_interp_95"] = [
            float(np.percentile(draws, 2.5)),
            float(np.percentile(draws, 97.5)),
        ]
        out["ratio_logit_interp"] = cross["k50_logit_interp"] / m / rho_w
        out["ratio_logit_interp_95"] = [v / m / rho_w for v in out["k50_logit_interp_95"]]
        out["ratio_linear_interp"] = cross["k50_linear_interp"] / m / rho_w
        out["band_in_k"] = [rho_w * m, 1.05 * rho_w * m]
    fit = fit_fifty(np.array(ks) / m, wins, trials, bootstrap=0)
    if fit["rho50"] is not None:
        p_fit = 1.0 / (1.0 + np.exp(fit["slope"] * (np.array(ks) / m - fit["rho50"])))
        p_obs = wins / trials
        chi2 = float(
            np.sum((p_obs - p_fit) ** 2 * trials / np.maximum(p_fit * (1 - p_fit), 1e-300))
        )
        from scipy.stats import chi2 as chi2_dist

        out["logistic"] = {
            "rho50": fit["rho50"],
            "ratio": fit["rho50"] / rho_w,
            "slope_rho": fit["slope"],
            "fitted_p": p_fit.tolist(),
            "pearson_chi2": chi2,
            "dof": len(ks) - 2,
            "p_value": float(chi2_dist.sf(chi2, len(ks) - 2)),
        }
    return out


def run_theory(
    n: int = 200,
    deltas: Sequence[float] = DELTAS,
    measured_dir: Path | None = None,
    plot: bool = True,
) -> dict[str, Any]:
    """Exact success probability of basis pursuit at N = ``n`` (Gaussian Φ) for every integer k of
    the phase run's range, the lattice 50 % crossing, and the logistic fit of the phase study
    (:func:`fit_fifty`) applied to the exact probabilities on the phase run's k grid — what that
    estimator returns with unlimited trials. With ``measured_dir``, the paired runs found there
    (``l1_paired_*.json``) are compared with the theory k by k."""
    from mobopt.instances.l1_recovery import weak_threshold
    from mobopt.physics.phase_transition import bp_success_probability

    t_start, c_start = time.perf_counter(), time.process_time()
    rows = []
    for delta in deltas:
        m = int(round(delta * n))
        rho_w = weak_threshold(m / n)
        grid = _k_grid(m, rho_w)
        ks = list(range(max(1, min(grid) - 1), min(m, max(grid) + 1) + 1))
        ps = [bp_success_probability(n, m, k) for k in ks]
        cross = _lattice_crossing(ks, ps)
        big = 10**6  # expected counts of a run with a million trials per k: the estimator's limit
        sel = [i for i, k in enumerate(ks) if k in grid]
        fit = fit_fifty(
            np.array([ks[i] / m for i in sel]),
            np.array([ps[i] * big for i in sel]),
            np.full(len(sel), float(big)),
            bootstrap=0,
        )
        row = {
            "delta": delta,
            "m": m,
            "rho_w": rho_w,
            "k": ks,
            "p": ps,
            "phase_grid": grid,
            **cross,
            "logistic_rho50_on_grid": fit["rho50"],
            "logistic_ratio_on_grid": None if fit["rho50"] is None else fit["rho50"] / rho_w,
        }
        if cross:
            row["lattice_rho50"] = cross["k50_logit_interp"] / m
            row["lattice_ratio"] = row["lattice_rho50"] / rho_w
            row["bracket_ratio"] = [cross["k_below"] / m / rho_w, cross["k_above"] / m / rho_w]
        if m == 20:  # the paired run's k sets at delta = 0.1
            for name, sub in (("k1_7", range(1, 8)), ("k2_6", range(2, 7))):
                idx = [ks.index(k) for k in sub if k in ks]
                f = fit_fifty(
                    np.array([ks[i] / m for i in idx]),
                    np.array([ps[i] * big for i in idx]),
                    np.full(len(idx), float(big)),
                    bootstrap=0,
                )
                row[f"logistic_ratio_{name}"] = None if f["rho50"] is None else f["rho50"] / rho_w
        rows.append(row)
        print(
            f"[theory δ={delta}] lattice ρ50/ρ_W = {row.get('lattice_ratio', float('nan')):.4f}, logistic on the "
            f"phase grid {row['logistic_ratio_on_grid']:.4f} ({time.perf_counter() - t_start:.0f} s)",
            file=sys.stderr,
            flush=True,
        )
    out: dict[str, Any] = {"n": n, "rows": rows, "comparisons": []}
    out["paired_lattice"] = {}
    for path in sorted(Path(measured_dir).glob("l1_paired_*.json")) if measured_dir else []:
        res = json.loads(path.read_text())
        out["paired_lattice"][path.name] = {
            law: paired_lattice(res, law=law) for law in PAIRED_LAWS
        }
        if plot:
            plot_paired(
                res,
                out["paired_lattice"][path.name]["sign"],
                [bp_success_probability(res["n"], res["m"], r["k"]) for r in res["rows"]],
                str(path.with_suffix(".png")),
            )
        for r in res["rows"]:
            p = bp_success_probability(res["n"], res["m"], r["k"])
            for law in PAIRED_LAWS:
                obs = r["strict"][law]
                sd = math.sqrt(max(p * (1 - p), 1e-12) / r["trials"])
                out["comparisons"].append(
                    {
                        "file": path.name,
                        "n": res["n"],
                        "m": res["m"],
                        "k": r["k"],
                        "law": law,
                        "trials": r["trials"],
                        "measured": obs["p"],
                        "wilson95": obs["wilson95"],
                        "theory": p,
                        "z": (obs["p"] - p) / sd,
                        "inside_wilson95": obs["wilson95"][0] <= p <= obs["wilson95"][1],
                    }
                )
    out["wall_s"], out["cpu_s"] = time.perf_counter() - t_start, time.process_time() - c_start
    return out


def plot_paired(
    res: dict[str, Any], lattice: dict[str, Any], theory: Sequence[float], path: str
) -> None:
    """P(success) against ρ/ρ_W of one paired run (strict criterion, ±1; Wilson 95 % bars), the exact
    finite-N values, the logistic fit of the phase study, and the target band 1.00–1.05 ρ_W."""
    from mobopt.plotting import pyplot

    plt = pyplot()
    m, rho_w = res["m"], res["rho_w"]
    x = np.array([r["k"] / m / rho_w for r in res["rows"]])
    p = np.array([r["strict"]["sign"]["p"] for r in res["rows"]])
    lo = np.array([r["strict"]["sign"]["wilson95"][0] for r in res["rows"]])
    hi = np.array([r["strict"]["sign"]["wilson95"][1] for r in res["rows"]])
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    ax.axvspan(1.0, 1.05, color="tab:green", alpha=0.15, label="target 1.00–1.05 ρ_W")
    ax.errorbar(
        x,
        p,
        yerr=[p - lo, hi - p],
        fmt="o",
        color="black",
        capsize=3,
        label=f"measured ({sum(r['trials'] for r in res['rows'])} paired trials)",
    )
    ax.plot(x, theory, "x", color="tab:red", markersize=9, label="exact (kinematic formula)")
    fit = lattice.get("logistic")
    if fit:
        xx = np.linspace(x.min(), x.max(), 300)
        ax.plot(
            xx,
            1.0 / (1.0 + np.exp(fit["slope_rho"] * (xx * rho_w - fit["rho50"]))),
            color="tab:blue",
            label=f"logistic fit, ρ50 = {fit['ratio']:.3f} ρ_W",
        )
    if "ratio_logit_interp" in lattice:
        ax.axvline(
            lattice["ratio_logit_interp"],
            color="tab:orange",
            ls="--",
            label=f"lattice crossing {lattice['ratio_logit_interp']:.3f} ρ_W",
        )
    ax.axhline(0.5, color="grey", lw=0.5)
    ax.set_xlabel("ρ / ρ_W(δ)   (ρ = k/M)")
    ax.set_ylabel("P(basis pursuit recovers x)")
    ax.set_title(
        f"N = {res['n']}, M = {m} (δ = {res['delta']}), k = {res['rows'][0]['k']} … {res['rows'][-1]['k']}"
    )
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def theory_markdown(res: dict[str, Any]) -> str:
    lines = [
        f"Exact P(success) of basis pursuit, N = {res['n']}, Gaussian Φ (conic kinematic formula); "
        f"CPU {res['cpu_s']:.0f} s.",
        "",
        "| δ | M | ρ_W M | k with P ≥ ½ > P(k+1) | P(k), P(k+1) | lattice ρ50/ρ_W (logit interp.) | "
        "bracket ρ/ρ_W | logistic fit on the phase grid, ρ50/ρ_W |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in res["rows"]:
        if "k_below" not in r:
            continue
        lines.append(
            f"| {r['delta']:.1f} | {r['m']} | {r['rho_w'] * r['m']:.2f} | {r['k_below']} | "
            f"{r['p_below']:.4f}, {r['p_above']:.4f} | {r['lattice_ratio']:.4f} | "
            f"{r['bracket_ratio'][0]:.3f} – {r['bracket_ratio'][1]:.3f} | {r['logistic_ratio_on_grid']:.4f} |"
        )
    if res["comparisons"]:
        lines += [
            "",
            "| run | k | law | trials | measured [Wilson 95 %] | theory | z |",
            "|---|---:|---|---:|---:|---:|---:|",
        ]
        for c in res["comparisons"]:
            lines.append(
                f"| {c['file']} | {c['k']} | {c['law']} | {c['trials']} | {c['measured']:.4f} "
                f"[{c['wilson95'][0]:.4f}, {c['wilson95'][1]:.4f}] | {c['theory']:.4f} | {c['z']:+.2f} |"
            )
    return "\n".join(lines)


# ============================================================================ real data
def run_realdata(
    ms: Sequence[int] = (5, 10, 15, 20, 25, 30, 35, 40, 45),
    variants: Sequence[tuple[str, str]] = (("dct", "none"), ("haar", "none"), ("dct", "dct")),
    methods: Sequence[str] = ("bp-highs", "omp", "cosamp"),
    quantity: str = "temperature",
    readings_dir: str | Path | None = None,
) -> dict[str, Any]:
    """Recovery of real readings: the bundled Intel Lab temperatures, or (``quantity="humidity"``)
    the humidity files ``intelHumidityTrain.csv`` / ``intelHumidityTest.csv`` in ``readings_dir``."""
    from mobopt import api
    from mobopt.instances.schema import BUNDLED_DIR
    from mobopt.problems import instance_from_dict

    if quantity == "temperature":
        files, base = ["l1-intelTemperatureTrain.csv", "l1-intelTemperatureTest.csv"], BUNDLED_DIR
    else:
        if readings_dir is None:
            raise ValueError("humidity readings are not bundled: pass readings_dir")
        files, base = ["intelHumidityTrain.csv", "intelHumidityTest.csv"], Path(readings_dir)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for basis, tb in variants:
            for m in ms:
                doc = {
                    "problem": "l1-recovery",
                    "name": f"intel-{quantity}-{basis}-{tb}-m{m}",
                    "readings": files,
                    "measurements": m,
                    "basis": basis,
                    "time_basis": tb,
                    "center": True,
                }
                inst = instance_from_dict(doc, base_dir=base)
                s_true = inst.true_coefficients
                order = np.argsort(-np.abs(s_true), axis=0)
                mask = np.zeros_like(s_true, dtype=bool)
                np.put_along_axis(mask, order[:m], True, axis=0)
                mterm = float(np.linalg.norm(np.where(mask, 0, s_true)) / np.linalg.norm(s_true))
                for meth in methods:
                    res = api.solve(inst, meth, output=tmp + os.sep)
                    met = res.metrics
                    rows.append(
                        {
                            "basis": basis,
                            "time_basis": tb,
                            "M": m,
                            "method": meth,
                            "status": res.status.value,
                            "verified": res.verified,
                            "relative_error": res.solution["relative_error"],
                            "column_median": met["column_relative_error_median"],
                            "kterm_k": met["kterm_k"],
                            "kterm": met["kterm_relative_error"],
                            "mterm": mterm,
                            "error_to_kterm": met["error_to_kterm"],
                            "wall_s": res.runtime_s,
                        }
                    )
                    print(
                        f"[real {basis}x{tb} M={m} {meth}] rel err {rows[-1]['relative_error']:.3f} "
                        f"(k-term {rows[-1]['kterm']:.3f}, M-term {mterm:.3f}) {res.runtime_s:.2f} s",
                        file=sys.stderr,
                        flush=True,
                    )
    return {"quantity": quantity, "rows": rows}


def realdata_markdown(res: dict[str, Any]) -> str:
    lines = []
    rows = res["rows"]
    for basis, tb in sorted({(r["basis"], r["time_basis"]) for r in rows}):
        sub = [r for r in rows if r["basis"] == basis and r["time_basis"] == tb]
        methods = list(dict.fromkeys(r["method"] for r in sub))
        title = basis + (f" × {tb} over the slots (2-D)" if tb != "none" else " over the nodes")
        lines.append(f"**{title}** — relative error ‖X̂ − X‖_F / ‖X − 1μᵀ‖_F (status):")
        lines.append("")
        lines.append(
            "| M | k = ⌊ρ_W M⌋ | best k-term | best M-term | "
            + " | ".join(methods)
            + " | bp-highs / k-term |"
        )
        lines.append("|---:|---:|---:|---:|" + "---:|" * len(methods) + "---:|")
        for m in sorted({r["M"] for r in sub}):
            rs = {r["method"]: r for r in sub if r["M"] == m}
            any_r = next(iter(rs.values()))
            cells = [
                f"{rs[x]['relative_error']:.3f}"
                + ("" if rs[x]["status"] in ("optimal", "feasible") else f" ({rs[x]['status']})")
                for x in methods
            ]
            ratio = rs.get("bp-highs", {}).get("error_to_kterm")
            lines.append(
                f"| {m} | {any_r['kterm_k']} | {any_r['kterm']:.3f} | {any_r['mterm']:.3f} | "
                + " | ".join(cells)
                + f" | {'' if ratio is None else f'{ratio:.2f}'} |"
            )
        lines.append("")
    return "\n".join(lines)


# ============================================================================ CLI
def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m benchmarks.l1_speed", description=__doc__.split("\n")[0]
    )
    p.add_argument(
        "study", choices=("speed", "phase", "paired", "theory", "realdata", "all", "_speed_single")
    )
    p.add_argument("-o", "--output", default="docs/benchmarks")
    p.add_argument(
        "--scale", type=float, default=0.1, help="phase: trials multiplier (1.0 = 200 per point)"
    )
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--columns", type=int, default=40)
    p.add_argument(
        "--memory", action="store_true", help="speed: peak RSS per back-end via /usr/bin/time -v"
    )
    p.add_argument(
        "--methods",
        default=None,
        help="phase: comma-separated subset of " + ",".join(PHASE_METHODS),
    )
    p.add_argument(
        "--deltas", default=None, help="phase: comma-separated deltas (default 0.1,...,0.9)"
    )
    p.add_argument("--omp-cap", type=float, default=1.5)
    p.add_argument(
        "--columns-per-matrix",
        type=int,
        default=20,
        help="phase: signals sharing one drawn Phi (fewer = more matrices, less correlated trials)",
    )
    p.add_argument("--tag", default="", help="phase: suffix of the output files")
    p.add_argument("--delta", type=float, default=0.1, help="paired: the one delta = M/N")
    p.add_argument("--nodes", type=int, default=200, help="paired: N")
    p.add_argument("--ks", default="1,2,3,4,5,6,7", help="paired: comma-separated sparsities")
    p.add_argument(
        "--trials",
        default="4000",
        help="paired: trials per k, one number or k:T pairs (e.g. 1:4000,4:10000; unnamed k get 4000)",
    )
    p.add_argument("--seed", type=int, default=2024, help="paired: base seed of the draws")
    p.add_argument("--backend", default=None)
    p.add_argument("--n", type=int, default=256)
    p.add_argument("--m", type=int, default=77)
    p.add_argument("--k", type=int, default=None)
    args = p.parse_args(argv)
    try:  # one BLAS thread: the solvers are single-threaded too, and the machine is shared
        from threadpoolctl import threadpool_limits

        threadpool_limits(1)
    except ImportError:  # pragma: no cover
        pass
    if args.study == "_speed_single":  # one back-end alone, for /usr/bin/time
        inst = _synthetic(args.n, args.m, args.k or 11, args.columns, seed=1000)
        _speed_one(args.backend, inst.sensing, inst.recovery_data)
        return 0
    out_dir = Path(args.output)
    out_dir.mkdir(parents=True, exist_ok=True)
    from mobopt.core.results import json_safe
    from mobopt.instances.l1_recovery import RHO_W_TABLE

    if args.study in ("speed", "all"):
        res = run_speed(
            n=args.n,
            m=args.m,
            columns=args.columns,
            repeats=args.repeats,
            memory=args.memory,
            ks=None if args.k is None else [args.k],
        )
        (out_dir / "l1_speed.json").write_text(json.dumps(json_safe(res), indent=1))
        print("## Speed\n\n" + speed_markdown(res) + "\n")
    if args.study in ("phase", "all"):
        methods = args.methods.split(",") if args.methods else PHASE_METHODS
        deltas = [float(d) for d in args.deltas.split(",")] if args.deltas else DELTAS
        res = run_phase(
            scale=args.scale,
            methods=methods,
            deltas=deltas,
            omp_cap=args.omp_cap,
            columns_per_matrix=args.columns_per_matrix,
        )
        tag = f"_{args.tag}" if args.tag else ""
        (out_dir / f"l1_phase{tag}.json").write_text(json.dumps(json_safe(res), indent=1))
        from mobopt.plotting.l1_recovery import plot_phase_transition

        for amp in ("sign", "gaussian"):
            pts = [f for f in res["fits"] if f["amplitudes"] == amp]
            if pts:
                plot_phase_transition(
                    pts,
                    str(out_dir / f"l1_phase{tag}_{amp}.png"),
                    rho_w=RHO_W_TABLE,
                    title=f"N = {res['n']}, {'±1' if amp == 'sign' else 'Gaussian'} amplitudes, "
                    f"{res['trials']} trials per point",
                )
        print("## Phase transition\n\n" + phase_markdown(res) + "\n")
    if args.study == "paired":
        ks = [int(k) for k in args.ks.split(",")]
        if ":" in args.trials:
            given = {
                int(a): int(b) for a, b in (item.split(":") for item in args.trials.split(","))
            }
            trials = {k: given.get(k, 4000) for k in ks}
        else:
            trials = {k: int(args.trials) for k in ks}
        res = run_paired(n=args.nodes, delta=args.delta, ks=ks, trials=trials, seed=args.seed)
        tag = f"_{args.tag}" if args.tag else ""
        (out_dir / f"l1_paired{tag}.json").write_text(json.dumps(json_safe(res), indent=1))
        print("## Paired precision run\n\n" + paired_markdown(res) + "\n")
    if args.study == "theory":
        deltas = [float(d) for d in args.deltas.split(",")] if args.deltas else DELTAS
        res = run_theory(n=args.nodes, deltas=deltas, measured_dir=out_dir)
        (out_dir / "l1_theory.json").write_text(json.dumps(json_safe(res), indent=1))
        print("## Exact finite-N theory\n\n" + theory_markdown(res) + "\n")
    if args.study in ("realdata", "all"):
        res = run_realdata()
        (out_dir / "l1_realdata.json").write_text(json.dumps(json_safe(res), indent=1))
        from mobopt.plotting.l1_recovery import plot_real_sweep

        for basis, tb in sorted({(r["basis"], r["time_basis"]) for r in res["rows"]}):
            rows = [r for r in res["rows"] if r["basis"] == basis and r["time_basis"] == tb]
            tag = basis if tb == "none" else f"{basis}-{tb}"
            plot_real_sweep(
                rows,
                str(out_dir / f"l1_realdata_{tag}.png"),
                title=f"Intel Lab temperatures, N = 50, T = 240, basis {basis}"
                + (f" x {tb} (time)" if tb != "none" else ""),
            )
        print("## Real readings\n\n" + realdata_markdown(res) + "\n")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
