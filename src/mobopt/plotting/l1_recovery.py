"""Pictures for ``l1-recovery``: readings vs recovered matrices, per-slot errors, and the
phase-transition and real-data figures of the benchmark report."""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mobopt.plotting import pyplot

__all__ = ["plot_l1_recovery", "plot_phase_transition", "plot_real_sweep"]


def _recovered(results) -> list[tuple[str, np.ndarray]]:
    from mobopt.instances.l1_recovery import read_matrix_csv

    out = []
    for r in results:
        sol = r.solution or {}
        path = sol.get("recovered_file")
        if path and Path(path).exists():
            out.append((r.method, read_matrix_csv(path)))
    return out


def plot_l1_recovery(inst, results, path: str, *, node: int | None = None, **options: Any) -> None:
    """Four panels: the target (centred readings), the first recovered matrix, the relative error
    of every slot for every result, and one node's readings against the recoveries."""
    plt = pyplot()
    recs = _recovered(results)
    target = inst.target
    fig, axes = plt.subplots(2, 2, figsize=(12, 8), constrained_layout=True)
    vmax = float(np.abs(target).max()) or 1.0
    im = axes[0, 0].imshow(
        target, aspect="auto", cmap="RdBu_r", vmin=-vmax, vmax=vmax, interpolation="nearest"
    )
    axes[0, 0].set_title("target X" + (" - slot means" if inst.center else ""))
    axes[0, 0].set_xlabel("slot")
    axes[0, 0].set_ylabel("node")
    fig.colorbar(im, ax=axes[0, 0])
    ax = axes[0, 1]
    if recs:
        name, x_hat = recs[0]
        im = ax.imshow(
            x_hat - inst.slot_means[None, :],
            aspect="auto",
            cmap="RdBu_r",
            vmin=-vmax,
            vmax=vmax,
            interpolation="nearest",
        )
        ax.set_title(f"recovered ({name})")
        fig.colorbar(im, ax=ax)
    else:
        coeff = np.sort(np.abs(inst.true_coefficients), axis=0)[::-1]
        ax.semilogy(np.maximum(coeff, 1e-16), color="0.6", lw=0.6)
        ax.set_title(f"sorted |coefficients| per slot ({inst.basis})")
        ax.set_xlabel("rank")
    ax = axes[1, 0]
    norm = np.linalg.norm(target, axis=0)
    for name, x_hat in recs:
        err = np.linalg.norm(x_hat - inst.signal, axis=0) / np.where(norm > 0, norm, 1.0)
        ax.semilogy(np.maximum(err, 1e-16), label=name, lw=1)
    ax.axhline(1e-3, color="k", ls=":", lw=0.8, label="success 1e-3")
    ax.set_xlabel("slot")
    ax.set_ylabel("relative error")
    ax.set_title(f"per-slot error (M = {inst.measurements}, N = {inst.nodes})")
    if recs:
        ax.legend(fontsize=8)
    ax = axes[1, 1]
    j = int(node) if node is not None else int(np.argmax(np.abs(target).sum(axis=1)))
    ax.plot(inst.signal[j], color="k", lw=2, label="readings")
    for name, x_hat in recs:
        ax.plot(x_hat[j], lw=1, label=name)
    ax.set_xlabel("slot")
    ax.set_title(f"node {inst.node_ids[j]}")
    ax.legend(fontsize=8)
    fig.suptitle(f"l1-recovery / {inst.name}")
    fig.savefig(path, dpi=110, format="png")
    plt.close(fig)


def plot_phase_transition(
    points: Sequence[Mapping[str, Any]], path: str, *, rho_w: Mapping[float, float], title: str = ""
) -> None:
    """Fitted 50 % points rho_50(delta) per method and amplitude law against rho_W(delta).

    ``points``: rows with ``method``, ``amplitudes``, ``delta``, ``rho50`` and optionally
    ``rho50_lo`` / ``rho50_hi`` (a confidence interval).
    """
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 5), constrained_layout=True)
    deltas = np.array(sorted(rho_w))
    fine = np.linspace(0.05, 0.95, 91)
    try:
        from mobopt.instances.l1_recovery import weak_threshold

        ax.plot(
            fine,
            [weak_threshold(d) for d in fine],
            color="k",
            lw=2,
            label=r"$\rho_W(\delta)$ (theory)",
        )
    except Exception:  # pragma: no cover
        pass
    ax.plot(deltas, [rho_w[d] for d in deltas], "ks", ms=4, label=r"$\rho_W$ table (Donoho–Tanner)")
    groups: dict[tuple[str, str], list] = {}
    for p in points:
        groups.setdefault((p["method"], p["amplitudes"]), []).append(p)
    markers = {"sign": "o", "gaussian": "^"}
    for (method, amp), rows in sorted(groups.items()):
        rows = sorted(rows, key=lambda r: r["delta"])
        d = np.array([r["delta"] for r in rows])
        r50 = np.array([np.nan if r["rho50"] is None else r["rho50"] for r in rows], dtype=float)
        lo = np.array([r.get("rho50_lo", np.nan) or np.nan for r in rows], dtype=float)
        hi = np.array([r.get("rho50_hi", np.nan) or np.nan for r in rows], dtype=float)
        yerr = np.vstack([r50 - lo, hi - r50])
        yerr = np.where(np.isfinite(yerr), yerr, 0.0)
        ax.errorbar(
            d,
            r50,
            yerr=yerr,
            marker=markers.get(amp, "o"),
            ms=4,
            lw=1,
            capsize=2,
            label=f"{method}, {'±1' if amp == 'sign' else 'Gaussian'} amplitudes",
        )
    ax.set_xlabel(r"$\delta = M/N$")
    ax.set_ylabel(r"$\rho = k/M$ at 50 % success")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title(title or "phase transition, N = 200")
    fig.savefig(path, dpi=120, format="png")
    plt.close(fig)


def plot_real_sweep(rows: Iterable[Mapping[str, Any]], path: str, *, title: str = "") -> None:
    """Relative error against M for every method, with the best k-term and best M-term
    references (rows: ``method``, ``M``, ``relative_error``, ``kterm``, ``mterm``)."""
    plt = pyplot()
    rows = list(rows)
    fig, ax = plt.subplots(figsize=(7, 5), constrained_layout=True)
    by: dict[str, list] = {}
    for r in rows:
        by.setdefault(r["method"], []).append(r)
    ref = sorted({(r["M"], r["kterm"], r.get("mterm")) for r in rows})
    if ref:
        ms = [x[0] for x in ref]
        ax.plot(
            ms, [x[1] for x in ref], "k--", lw=2, label=r"best k-term, $k=\lfloor\rho_W M\rfloor$"
        )
        if all(x[2] is not None for x in ref):
            ax.plot(ms, [x[2] for x in ref], "k:", lw=1.5, label="best M-term")
    for method, rs in sorted(by.items()):
        rs = sorted(rs, key=lambda r: r["M"])
        ax.plot(
            [r["M"] for r in rs], [r["relative_error"] for r in rs], marker="o", ms=4, label=method
        )
    ax.set_xlabel("measurements M")
    ax.set_ylabel("relative error (mean removed)")
    ax.set_yscale("log")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    ax.set_title(title or "Intel Lab temperatures, N = 50")
    fig.savefig(path, dpi=120, format="png")
    plt.close(fig)
