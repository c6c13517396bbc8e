r"""Compressive data collection (thesis ch. 6): instances, derived data and the evaluator.

A network of :math:`N` nodes takes readings :math:`X\in\mathbb R^{N\times T}` (rows = nodes,
columns = slots). Cluster :math:`c` compresses its members locally,
:math:`Y_c=\Phi_{H_c}X_{H_c}`, the heads add what they relay, and the sink receives
:math:`Y=\sum_c Y_c=\Phi X\in\mathbb R^{M\times T}` (plus measurement noise of standard deviation
:math:`\sigma` when ``noise`` is set). Column :math:`j` of :math:`\Phi` is drawn from a PRNG seeded
with node :math:`j`'s id (and a network-wide ``matrix_seed``), so no matrix is ever transmitted:
a cluster head regenerates :math:`\Phi_{H_c}` from its members' ids.

The signal is sparse in an orthonormal basis :math:`\Psi` (DCT, Haar or identity over the nodes),
optionally combined with a second orthonormal basis :math:`\Psi_\tau` over the slots (the 2-D
node x time basis): :math:`X=\Psi S\Psi_\tau^{\mathsf T}`. Because :math:`\Psi_\tau` is
orthonormal, :math:`\Phi X=Y\iff \Phi\Psi S = Y\Psi_\tau`, so the 2-D problem splits into
:math:`T` independent column problems on the transformed data :math:`\tilde Y=Y\Psi_\tau`:

.. math::

   \min_{S}\ \sum_{t}\lVert S_t\rVert_1\quad\text{s.t.}\quad
   \lVert A S_t-\tilde Y_t\rVert_2\le\varepsilon\ \ \forall t,\qquad A=\Phi\Psi .

With ``center`` (default for real readings) the per-slot mean over the nodes,
:math:`\mu_t=\tfrac1N\mathbf 1^{\mathsf T}X_t`, is removed first: the sink is assumed to learn it
from one extra aggregated sum per slot (:math:`\mathbf 1^{\mathsf T}X_t`, added up along the
same routes as :math:`Y`), and recovers the centred signal from
:math:`Y_t-\mu_t\Phi\mathbf 1`.

The evaluator (:func:`evaluate_l1_recovery`) reads the recovered matrix back from the file named
in the solution, recomputes the coefficients :math:`\hat S=\Psi^{\mathsf T}(\hat X-\mathbf
1\mu^{\mathsf T})\Psi_\tau`, the objective :math:`\sum_t\lVert\hat S_t\rVert_1` (minimised), the
measurement residual of every column against :math:`\varepsilon` and, when a dual file is given,
the dual certificate :math:`\lVert A^{\mathsf T}z_t\rVert_\infty\le1`,
:math:`\sum_t z_t^{\mathsf T}\tilde Y_t-\varepsilon\lVert z_t\rVert_2\le` objective.
"""

from __future__ import annotations

import io
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from mobopt.core.errors import InstanceError
from mobopt.core.results import Evaluation
from mobopt.instances.schema import Fields
from mobopt.physics.phase_transition import RHO_W_TABLE, weak_threshold

__all__ = [
    "PROBLEM_ID",
    "L1RecoveryInstance",
    "evaluate_l1_recovery",
    "recovery_metrics",
    "weak_threshold",
    "RHO_W_TABLE",
    "basis_matrix",
    "dct_basis",
    "haar_basis",
    "node_column",
    "measurement_matrix",
    "residual_bound",
    "read_readings_csv",
    "read_matrix_csv",
    "write_matrix_csv",
    "SUCCESS_TOL",
    "FEAS_RTOL",
]

PROBLEM_ID = "l1-recovery"
BASES = ("dct", "haar", "identity")
TIME_BASES = ("none", "dct", "haar")
MATRICES = ("gaussian", "rademacher")
AMPLITUDES = ("gaussian", "sign")

#: A column counts as recovered when its relative error is at most this.
SUCCESS_TOL = 1e-3
#: Measurement residuals may exceed the bound epsilon by this share of ||y_t|| (solver accuracy).
FEAS_RTOL = 1e-6


# --------------------------------------------------------------------------- theory
def residual_bound(sigma: float, m: int) -> float:
    r"""Per-column residual bound :math:`\varepsilon=\sigma\sqrt{M+2\sqrt{2M}}` for noise sigma.

    :math:`\lVert w\rVert_2^2/\sigma^2\sim\chi^2_M` has mean M and standard deviation
    :math:`\sqrt{2M}`, so the bound holds for about 98 % of the columns (Candès, Romberg and Tao
    2006, doi:10.1002/cpa.20124).
    """
    return float(sigma) * math.sqrt(m + 2.0 * math.sqrt(2.0 * m)) if sigma > 0 else 0.0


# --------------------------------------------------------------------------- bases
def dct_basis(n: int) -> np.ndarray:
    """Orthonormal DCT-II basis: column j is the j-th cosine (``X = Psi @ s``, ``s = Psi.T @ X``)."""
    from scipy.fft import idct

    return idct(np.eye(n), type=2, norm="ortho", axis=0)


def haar_basis(n: int) -> np.ndarray:
    r"""Orthonormal Haar basis for any length n (the unbalanced Haar construction).

    Column 0 is the constant :math:`1/\sqrt n`; then, coarse to fine (breadth first), every
    interval :math:`[a,b)` of length :math:`\ell\ge2` is split at :math:`m=a+\lfloor\ell/2\rfloor`
    into parts of sizes :math:`n_l,n_r` and contributes the zero-mean unit vector
    :math:`\sqrt{n_r/(n_l\ell)}` on the left part and :math:`-\sqrt{n_l/(n_r\ell)}` on the right.
    For n a power of two this is the standard Haar wavelet basis; otherwise no padding is needed
    (Girardi and Sweldens 1997, doi:10.1007/BF02649110).
    """
    psi = np.zeros((n, n))
    psi[:, 0] = 1.0 / math.sqrt(n)
    queue = [(0, n)]
    col = 1
    while queue:
        nxt = []
        for a, b in queue:
            length = b - a
            if length < 2:
                continue
            mid = a + length // 2
            nl, nr = mid - a, b - mid
            psi[a:mid, col] = math.sqrt(nr / (nl * length))
            psi[mid:b, col] = -math.sqrt(nl / (nr * length))
            col += 1
            nxt += [(a, mid), (mid, b)]
        queue = nxt
    assert col == n
    return psi


def basis_matrix(name: str, n: int) -> np.ndarray:
    """The orthonormal n x n basis ``dct``, ``haar`` or ``identity`` (columns are atoms)."""
    if name == "dct":
        return dct_basis(n)
    if name == "haar":
        return haar_basis(n)
    if name == "identity":
        return np.eye(n)
    raise ValueError(f"unknown basis {name!r}")


# --------------------------------------------------------------------------- measurement matrix
def node_column(node_id: int, m: int, kind: str = "gaussian", matrix_seed: int = 0) -> np.ndarray:
    r"""Column of :math:`\Phi` that node ``node_id`` (and its cluster head) generates locally.

    The PRNG is numpy's PCG64 seeded with the pair ``(matrix_seed, node_id)``; entries are
    :math:`\mathcal N(0,1/M)` (``gaussian``) or :math:`\pm1/\sqrt M` (``rademacher``). The first m
    entries do not depend on m, so adding measurements keeps the earlier rows.
    """
    rng = np.random.default_rng([int(matrix_seed), int(node_id)])
    if kind == "gaussian":
        col = rng.standard_normal(m)
    elif kind == "rademacher":
        col = np.where(rng.random(m) < 0.5, -1.0, 1.0)
    else:
        raise ValueError(f"unknown matrix {kind!r}")
    return col / math.sqrt(m)


def measurement_matrix(
    node_ids: Sequence[int], m: int, kind: str = "gaussian", matrix_seed: int = 0
) -> np.ndarray:
    """:math:`\\Phi` (m x len(node_ids)), column j from :func:`node_column` of ``node_ids[j]``."""
    out = np.empty((m, len(node_ids)))
    for j, nid in enumerate(node_ids):
        out[:, j] = node_column(nid, m, kind, matrix_seed)
    return out


# --------------------------------------------------------------------------- CSV
def read_readings_csv(path: str | Path, *, field_name: str = "readings") -> np.ndarray:
    """Read a numeric CSV (rows = nodes, columns = slots; no header) strictly.

    Raises
    ------
    InstanceError
        Naming ``field_name`` and the row/column of the first non-numeric, missing or
        non-finite cell, or ragged rows.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InstanceError(f"readings file not found: {path}", field_name) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InstanceError(f"cannot read {path} ({exc.__class__.__name__})", field_name) from None
    rows: list[list[float]] = []
    width = None
    for lineno, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        cells = line.split(",")
        vals = []
        for colno, cell in enumerate(cells, start=1):
            c = cell.strip()
            try:
                v = float(c)
            except ValueError:
                raise InstanceError(
                    f"{path.name} line {lineno}, column {colno}: {c!r} is not a number", field_name
                ) from None
            if not math.isfinite(v):
                raise InstanceError(
                    f"{path.name} line {lineno}, column {colno}: {c!r} is not finite", field_name
                )
            vals.append(v)
        if width is None:
            width = len(vals)
        elif len(vals) != width:
            raise InstanceError(
                f"{path.name} line {lineno}: {len(vals)} columns, expected {width}", field_name
            )
        rows.append(vals)
    if not rows:
        raise InstanceError(f"{path.name} holds no readings", field_name)
    return np.asarray(rows, dtype=float)


def write_matrix_csv(path: str | Path, matrix: np.ndarray) -> None:
    """Write a matrix as CSV with round-trip precision (``%.17g``), atomically."""
    from mobopt.instances.schema import write_text_atomic

    buf = io.StringIO()
    np.savetxt(buf, np.atleast_2d(matrix), fmt="%.17g", delimiter=",")
    write_text_atomic(path, buf.getvalue())


def read_matrix_csv(path: str | Path) -> np.ndarray:
    """Read a matrix written by :func:`write_matrix_csv` (plain numeric CSV)."""
    return np.atleast_2d(np.loadtxt(path, delimiter=",", ndmin=2))


# --------------------------------------------------------------------------- instance
@dataclass(frozen=True, eq=False)
class L1RecoveryInstance:
    r"""One compressive data-collection instance.

    Attributes
    ----------
    nodes, measurements : int
        N and M (1 <= M <= N).
    basis : {"dct", "haar", "identity"}
        Sparsifying basis over the nodes.
    matrix : {"gaussian", "rademacher"}
        Distribution of the entries of :math:`\Phi` (scaled :math:`1/\sqrt M`).
    readings : ndarray (N, T) or None
        Real readings; otherwise a synthetic signal with ``sparsity`` nonzeros per coefficient
        column is drawn from ``seed``.
    slots : int
        T.
    noise : float
        Standard deviation of the Gaussian noise added to each measurement.
    epsilon : float
        Per-column residual bound of the noisy problem (default from ``noise``).
    clusters : int
        C; nodes are split into C contiguous groups (in node order) that compress locally.
    time_basis : {"none", "dct", "haar"}
        Second basis over the slots (2-D recovery), or none.
    center : bool
        Remove the per-slot mean over the nodes before recovery.
    node_ids : tuple of int
        Ids seeding the columns of :math:`\Phi` (default 1..N).
    matrix_seed, seed : int
        Network-wide key of the PRNG of :math:`\Phi`; seed of the synthetic signal and the noise.
    """

    nodes: int
    measurements: int
    basis: str = "dct"
    matrix: str = "gaussian"
    readings: np.ndarray | None = None
    readings_files: tuple[str, ...] = ()
    sparsity: int | None = None
    slots: int = 1
    amplitudes: str = "gaussian"
    noise: float = 0.0
    epsilon_given: float | None = None
    clusters: int = 1
    time_basis: str = "none"
    center: bool = False
    node_ids: tuple[int, ...] = ()
    matrix_seed: int = 0
    seed: int = 0
    name: str = "unnamed"
    problem: str = field(default=PROBLEM_ID, init=False)

    def _repr_html_(self) -> str:  # Jupyter: fields as a table (arrays by shape)
        from mobopt.core.display import instance_html

        return instance_html(self)

    def __post_init__(self):
        n, m = self.nodes, self.measurements
        if n < 1:
            raise InstanceError(f"must be >= 1, got {n}", "nodes")
        check_l1_size(n, m, self.slots)
        if not 1 <= m <= n:
            raise InstanceError(
                f"must be between 1 and nodes = {n} (M <= N), got {m}", "measurements"
            )
        if self.basis not in BASES:
            raise InstanceError(f"must be one of {', '.join(BASES)}; got {self.basis!r}", "basis")
        if self.matrix not in MATRICES:
            raise InstanceError(
                f"must be one of {', '.join(MATRICES)}; got {self.matrix!r}", "matrix"
            )
        if self.time_basis not in TIME_BASES:
            raise InstanceError(
                f"must be one of {', '.join(TIME_BASES)}; got {self.time_basis!r}", "time_basis"
            )
        if self.readings is None:
            if self.sparsity is None or not 0 <= self.sparsity <= n:
                raise InstanceError(
                    f"must be between 0 and nodes = {n}, got {self.sparsity}", "signal.sparsity"
                )
            if self.amplitudes not in AMPLITUDES:
                raise InstanceError(f"must be one of {', '.join(AMPLITUDES)}", "signal.amplitudes")
        else:
            r = self.readings
            if r.ndim != 2 or r.shape[0] != n:
                raise InstanceError(f"has {r.shape[0]} rows but nodes = {n}", "readings")
            if r.shape[1] != self.slots:
                raise InstanceError(
                    f"has {r.shape[1]} columns but slots = {self.slots}", "readings"
                )
            if not np.all(np.isfinite(r)):
                raise InstanceError("holds a non-finite value", "readings")
        if self.slots < 1:
            raise InstanceError(f"must be >= 1, got {self.slots}", "slots")
        if not (self.noise >= 0 and math.isfinite(self.noise)):
            raise InstanceError(f"must be a finite number >= 0, got {self.noise}", "noise")
        if self.epsilon_given is not None and not self.epsilon_given >= 0:
            raise InstanceError(f"must be >= 0, got {self.epsilon_given}", "epsilon")
        if not 1 <= self.clusters <= n:
            raise InstanceError(
                f"must be between 1 and nodes = {n}, got {self.clusters}", "clusters"
            )
        if len(self.node_ids) != n:
            raise InstanceError(f"needs {n} ids, got {len(self.node_ids)}", "node_ids")
        if len(set(self.node_ids)) != n or any(i < 0 for i in self.node_ids):
            raise InstanceError("ids must be distinct integers >= 0", "node_ids")

    # ------------------------------------------------------------------ derived data
    @property
    def delta(self) -> float:
        """Undersampling ratio M/N."""
        return self.measurements / self.nodes

    @property
    def rho_w(self) -> float:
        r""":math:`\rho_W(M/N)` (see :func:`weak_threshold`)."""
        return weak_threshold(self.delta)

    @property
    def epsilon(self) -> float:
        """Per-column residual bound (0 for noiseless data: basis pursuit)."""
        if self.epsilon_given is not None:
            return float(self.epsilon_given)
        return residual_bound(self.noise, self.measurements)

    @property
    def reference_k(self) -> int:
        """k of the best k-term reference: the sparsity (synthetic) or floor(rho_W M) (readings)."""
        if self.readings is None:
            return int(self.sparsity)
        return max(1, int(math.floor(self.rho_w * self.measurements)))

    @cached_property
    def psi(self) -> np.ndarray:
        """Orthonormal basis over the nodes (N x N, columns are atoms)."""
        return basis_matrix(self.basis, self.nodes)

    @cached_property
    def psi_time(self) -> np.ndarray | None:
        """Orthonormal basis over the slots (T x T), or None."""
        return None if self.time_basis == "none" else basis_matrix(self.time_basis, self.slots)

    @cached_property
    def phi(self) -> np.ndarray:
        r""":math:`\Phi` (M x N), column j seeded by ``node_ids[j]``."""
        return measurement_matrix(self.node_ids, self.measurements, self.matrix, self.matrix_seed)

    @cached_property
    def sensing(self) -> np.ndarray:
        r""":math:`A=\Phi\Psi` (M x N), the matrix every column problem uses."""
        return self.phi @ self.psi

    @cached_property
    def true_coefficients(self) -> np.ndarray:
        r"""Coefficient matrix :math:`S` of the (centred) signal, N x T."""
        if self.readings is None:
            return self._synthetic[1]
        return self.to_coefficients(self.signal - self.slot_means[None, :])

    @cached_property
    def _synthetic(self) -> tuple[np.ndarray, np.ndarray]:
        n, t, k = self.nodes, self.slots, int(self.sparsity)
        rng = np.random.default_rng([int(self.seed), 0])
        s = np.zeros((n, t))
        for col in range(t):
            idx = rng.choice(n, size=k, replace=False)
            if self.amplitudes == "sign":
                s[idx, col] = np.where(rng.random(k) < 0.5, -1.0, 1.0)
            else:
                s[idx, col] = rng.standard_normal(k)
        return self.from_coefficients(s), s

    @cached_property
    def signal(self) -> np.ndarray:
        """The readings X (N x T): the real ones, or the synthetic sparse signal."""
        if self.readings is not None:
            return np.asarray(self.readings, dtype=float)
        return self._synthetic[0]

    @cached_property
    def slot_means(self) -> np.ndarray:
        """Per-slot mean over the nodes (zeros when ``center`` is off), length T."""
        if not self.center:
            return np.zeros(self.slots)
        return self.signal.mean(axis=0)

    @cached_property
    def target(self) -> np.ndarray:
        """What recovery aims at: the readings with the slot means removed (N x T)."""
        return self.signal - self.slot_means[None, :]

    @cached_property
    def cluster_labels(self) -> np.ndarray:
        """Cluster of each node: C contiguous groups in node order (sizes differ by at most 1)."""
        labels = np.empty(self.nodes, dtype=int)
        for c, members in enumerate(np.array_split(np.arange(self.nodes), self.clusters)):
            labels[members] = c
        return labels

    def cluster_measurements(self) -> list[np.ndarray]:
        r""":math:`Y_c=\Phi_{H_c}X_{H_c}` for every cluster, each head generating its own
        :math:`\Phi_{H_c}` from its members' ids (nothing shared but ``matrix_seed``)."""
        out = []
        for c in range(self.clusters):
            members = np.flatnonzero(self.cluster_labels == c)
            ids = [self.node_ids[j] for j in members]
            phi_c = measurement_matrix(ids, self.measurements, self.matrix, self.matrix_seed)
            out.append(phi_c @ self.signal[members, :])
        return out

    @cached_property
    def noise_matrix(self) -> np.ndarray:
        """Measurement noise W (M x T), i.i.d. N(0, noise^2), seeded by ``seed``."""
        if self.noise == 0:
            return np.zeros((self.measurements, self.slots))
        rng = np.random.default_rng([int(self.seed), 1])
        return self.noise * rng.standard_normal((self.measurements, self.slots))

    @cached_property
    def measurements_matrix(self) -> np.ndarray:
        r"""What the sink receives: :math:`Y=\sum_c Y_c+W` (M x T)."""
        y = np.zeros((self.measurements, self.slots))
        for yc in self.cluster_measurements():
            y += yc
        return y + self.noise_matrix

    @cached_property
    def recovery_data(self) -> np.ndarray:
        r"""Right-hand sides of the T column problems, :math:`\tilde Y=(Y-\Phi\mathbf 1\mu^{\mathsf
        T})\Psi_\tau` (M x T)."""
        y = self.measurements_matrix
        if self.center:
            y = y - np.outer(self.phi.sum(axis=1), self.slot_means)
        if self.psi_time is not None:
            y = y @ self.psi_time
        return y

    # ------------------------------------------------------------------ transforms
    def to_coefficients(self, x_centred: np.ndarray) -> np.ndarray:
        r""":math:`\Psi^{\mathsf T}X\Psi_\tau` of a centred N x T matrix."""
        s = self.psi.T @ x_centred
        return s if self.psi_time is None else s @ self.psi_time

    def from_coefficients(self, s: np.ndarray) -> np.ndarray:
        r""":math:`\Psi S\Psi_\tau^{\mathsf T}` (centred; add :attr:`slot_means` for readings)."""
        x = self.psi @ s
        return x if self.psi_time is None else x @ self.psi_time.T

    def reconstruct(self, s: np.ndarray) -> np.ndarray:
        """Recovered readings :math:`\\hat X` (slot means added back) from coefficients S."""
        return self.from_coefficients(s) + self.slot_means[None, :]


# --------------------------------------------------------------------------- metrics / evaluator
def _top_k_mask(s: np.ndarray, k: int) -> np.ndarray:
    mask = np.zeros(s.shape, dtype=bool)
    if k <= 0:
        return mask
    k = min(k, s.shape[0])
    idx = np.argpartition(-np.abs(s), k - 1, axis=0)[:k]
    np.put_along_axis(mask, idx, True, axis=0)
    return mask


def recovery_metrics(inst: L1RecoveryInstance, s_hat: np.ndarray) -> dict[str, Any]:
    r"""Quality of recovered coefficients against the instance's truth.

    Returns ``relative_error`` :math:`\lVert\hat X-X\rVert_F/\lVert X-\mathbf 1\mu^{\mathsf
    T}\rVert_F` (equal to the coefficient error, the bases being orthonormal),
    ``support_recall`` (share of the true support found among the k largest recovered
    coefficients of each column, k = the true column sparsity; for readings the true support is
    that of the best k-term approximation with k = :attr:`~L1RecoveryInstance.reference_k`),
    ``columns_recovered`` (share of columns with relative error <= ``SUCCESS_TOL``), and for the
    k-term reference ``kterm_relative_error`` and ``error_to_kterm``.
    """
    s_true = inst.true_coefficients
    diff = s_hat - s_true
    norm_true = float(np.linalg.norm(s_true))
    err = float(np.linalg.norm(diff))
    rel = err / norm_true if norm_true > 0 else (0.0 if err <= 1e-12 else math.inf)
    col_true = np.linalg.norm(s_true, axis=0)
    col_err = np.linalg.norm(diff, axis=0)
    ok = np.where(
        col_true > 0, col_err <= SUCCESS_TOL * np.maximum(col_true, 1e-300), col_err <= 1e-9
    )
    if inst.readings is None:
        true_support = s_true != 0
        ks = true_support.sum(axis=0)
    else:
        true_support = _top_k_mask(s_true, inst.reference_k)
        ks = np.full(inst.slots, inst.reference_k)
    hits = 0
    for t in range(inst.slots):
        k = int(ks[t])
        if k:
            top = np.argpartition(-np.abs(s_hat[:, t]), k - 1)[:k]
            hits += int(true_support[top, t].sum())
    total = int(ks.sum())
    recall = hits / total if total else 1.0
    kmask = _top_k_mask(s_true, inst.reference_k)
    kterm_err = float(np.linalg.norm(np.where(kmask, 0.0, s_true)))
    kterm_rel = kterm_err / norm_true if norm_true > 0 else 0.0
    return {
        "relative_error": rel,
        "support_recall": recall,
        "columns_recovered": float(ok.mean()),
        "kterm_k": inst.reference_k,
        "kterm_relative_error": kterm_rel,
        "error_to_kterm": (rel / kterm_rel) if kterm_rel > 0 else None,
        "column_relative_error_median": float(
            np.median(np.where(col_true > 0, col_err / np.maximum(col_true, 1e-300), col_err))
        ),
    }


def column_tolerance(inst: L1RecoveryInstance, y: np.ndarray | None = None) -> np.ndarray:
    """Allowed residual of each column: epsilon + FEAS_RTOL * ||y_t|| + 1e-12."""
    y = inst.recovery_data if y is None else y
    return inst.epsilon + FEAS_RTOL * np.linalg.norm(y, axis=0) + 1e-12


def certificate_bound(inst: L1RecoveryInstance, z: np.ndarray) -> tuple[float, float, np.ndarray]:
    r"""Lower bound from dual vectors Z (M x T): each :math:`z_t` is scaled by
    :math:`1/\max(1,\lVert A^{\mathsf T}z_t\rVert_\infty)` so it is exactly dual feasible, then
    :math:`\sum_t z_t^{\mathsf T}\tilde Y_t-\varepsilon\lVert z_t\rVert_2` (weak duality).

    Returns ``(bound, max_infeasibility_before_scaling, per_column_bounds)``.
    """
    a, y = inst.sensing, inst.recovery_data
    inf_norm = np.abs(a.T @ z).max(axis=0) if z.size else np.zeros(z.shape[1])
    scale = 1.0 / np.maximum(inf_norm, 1.0)
    zs = z * scale[None, :]
    per_col = np.einsum("mt,mt->t", zs, y) - inst.epsilon * np.linalg.norm(zs, axis=0)
    return float(per_col.sum()), float(max(inf_norm.max(initial=0.0) - 1.0, 0.0)), per_col


def evaluate_l1_recovery(inst: L1RecoveryInstance, solution: Mapping[str, Any]) -> Evaluation:
    r"""Independent judge of a recovered matrix.

    ``solution`` must name ``recovered_file`` (CSV, N x T, the recovered readings with the slot
    means included). The objective is :math:`\sum_t\lVert\hat S_t\rVert_1` with
    :math:`\hat S=\Psi^{\mathsf T}(\hat X-\mathbf 1\mu^{\mathsf T})\Psi_\tau`; the solution is
    feasible when every column meets :math:`\lVert A\hat S_t-\tilde Y_t\rVert_2\le\varepsilon`
    (+ ``FEAS_RTOL`` ||y_t||). A ``dual_file`` (M x T) is checked as a certificate: its bound
    (after scaling to exact dual feasibility) must not exceed the objective, and must match a
    claimed ``dual_bound``. Claimed ``relative_error`` / ``support_recall`` must match the
    recomputed values.
    """
    if not isinstance(solution, Mapping):
        return Evaluation(False, None, ("solution must be a mapping",))
    path = solution.get("recovered_file")
    if not path:
        return Evaluation(False, None, ("solution names no recovered_file",))
    try:
        x_hat = read_matrix_csv(path)
    except (OSError, ValueError) as exc:
        return Evaluation(False, None, (f"cannot read recovered_file {path}: {exc}",))
    if x_hat.shape != (inst.nodes, inst.slots):
        return Evaluation(
            False,
            None,
            (f"recovered matrix is {x_hat.shape}, expected {(inst.nodes, inst.slots)}",),
        )
    if not np.all(np.isfinite(x_hat)):
        return Evaluation(False, None, ("recovered matrix holds non-finite values",))
    s_hat = inst.to_coefficients(x_hat - inst.slot_means[None, :])
    objective = float(np.abs(s_hat).sum())
    y = inst.recovery_data
    resid = np.linalg.norm(inst.sensing @ s_hat - y, axis=0)
    tol = column_tolerance(inst, y)
    violations: list[str] = []
    bad = np.flatnonzero(resid > tol)
    if bad.size:
        t = int(bad[np.argmax(resid[bad] - tol[bad])])
        violations.append(
            f"measurement residual above epsilon = {inst.epsilon:.4g} in {bad.size} of {inst.slots} "
            f"columns (worst: slot {t}, {resid[t]:.3g} > {tol[t]:.3g})"
        )
    metrics = recovery_metrics(inst, s_hat)
    metrics["max_residual"] = float(resid.max(initial=0.0))
    metrics["epsilon"] = inst.epsilon
    for key in ("relative_error", "support_recall"):
        claim = solution.get(key)
        if claim is not None and metrics[key] is not None and math.isfinite(metrics[key]):
            if not math.isclose(float(claim), metrics[key], rel_tol=1e-6, abs_tol=1e-9):
                violations.append(
                    f"claimed {key} {claim} differs from recomputed {metrics[key]:.9g}"
                )
    dual_path = solution.get("dual_file")
    if dual_path:
        try:
            z = read_matrix_csv(dual_path)
        except (OSError, ValueError) as exc:
            violations.append(f"cannot read dual_file {dual_path}: {exc}")
        else:
            if z.shape != (inst.measurements, inst.slots):
                violations.append(
                    f"dual matrix is {z.shape}, expected {(inst.measurements, inst.slots)}"
                )
            else:
                bound, infeas, _ = certificate_bound(inst, z)
                metrics["certificate_bound"] = bound
                metrics["certificate_dual_infeasibility"] = infeas
                metrics["certificate_gap"] = (objective - bound) / max(abs(objective), 1e-9)
                if bound > objective + 1e-6 * max(1.0, abs(objective)):
                    violations.append(
                        f"certificate bound {bound:.9g} exceeds the objective {objective:.9g}"
                    )
                claim = solution.get("dual_bound")
                if claim is not None and not math.isclose(
                    float(claim), bound, rel_tol=1e-6, abs_tol=1e-6
                ):
                    violations.append(
                        f"claimed dual_bound {claim} differs from the certificate's {bound:.9g}"
                    )
    return Evaluation(not violations, objective, tuple(violations), metrics)


# --------------------------------------------------------------------------- YAML
def _readings_from(f: Fields, base_dir: Path) -> tuple[np.ndarray, tuple[str, ...]]:
    raw = f.raw("readings")
    files = [raw] if isinstance(raw, str) else raw
    if (
        not isinstance(files, (list, tuple))
        or not files
        or not all(isinstance(p, str) for p in files)
    ):
        raise f.error(
            "readings", "expected a CSV file name or a list of them (joined along the slots)"
        )
    blocks, resolved = [], []
    for i, name in enumerate(files):
        p = Path(name)
        if not p.is_absolute():
            p = base_dir / p
        label = "readings" if isinstance(raw, str) else f"readings[{i}]"
        blocks.append(read_readings_csv(p, field_name=label))
        resolved.append(str(p.resolve()))
    rows = {b.shape[0] for b in blocks}
    if len(rows) != 1:
        raise f.error("readings", f"files have different numbers of rows (nodes): {sorted(rows)}")
    return np.hstack(blocks), tuple(resolved)


def read_l1_recovery(f: Fields, *, name: str, base_dir: Path) -> L1RecoveryInstance:
    seed = f.opt("seed", int, 0)
    basis = f.opt("basis", str, "dct", choices=BASES)
    matrix = f.opt("matrix", str, "gaussian", choices=MATRICES)
    time_basis = f.opt("time_basis", str, "none", choices=TIME_BASES)
    noise = f.opt("noise", float, 0.0, min=0.0)
    epsilon = f.opt("epsilon", float, None, min=0.0)
    clusters = f.opt("clusters", int, 1, min=1)
    matrix_seed = f.opt("matrix_seed", int, 0, min=0)
    has_readings, has_signal = f.has("readings"), f.has("signal")
    if has_readings == has_signal:
        raise f.error(
            None, "give exactly one of 'readings: file.csv' or 'signal: {sparsity: k, slots: T}'"
        )
    readings, files, sparsity, amplitudes = None, (), None, "gaussian"
    if has_readings:
        readings, files = _readings_from(f, base_dir)
        slots = f.opt("slots", int, readings.shape[1], min=1)
        if slots > readings.shape[1]:
            raise f.error("slots", f"the readings have only {readings.shape[1]} slots, got {slots}")
        readings = readings[:, :slots]
        nodes = f.opt("nodes", int, readings.shape[0], min=1)
        if nodes != readings.shape[0]:
            raise f.error(
                "nodes", f"is {nodes} but the readings have {readings.shape[0]} rows (one per node)"
            )
        center = f.opt("center", bool, True)
    else:
        nodes = f.req("nodes", int, min=1)
        s = f.sub("signal")
        sparsity = s.req("sparsity", int, min=0, max=nodes)
        slots = s.opt("slots", int, 1, min=1)
        amplitudes = s.opt("amplitudes", str, "gaussian", choices=AMPLITUDES)
        s.done()
        center = f.opt("center", bool, False)
    measurements = f.req("measurements", int, min=1)
    if measurements > nodes:
        raise f.error("measurements", f"must be <= nodes = {nodes} (M <= N), got {measurements}")
    check_l1_size(nodes, measurements, slots)  # before the node ids and matrices are allocated
    ids = f.opt("node_ids", list, None)
    if ids is None:
        node_ids = tuple(range(1, nodes + 1))
    else:
        if len(ids) != nodes:
            raise f.error("node_ids", f"needs {nodes} ids (one per node), got {len(ids)}")
        bad = [i for i in ids if isinstance(i, bool) or not isinstance(i, int) or i < 0]
        if bad:
            raise f.error(
                "node_ids", f"ids must be integers >= 0 (they seed the PRNG), got {bad[0]!r}"
            )
        if len(set(ids)) != len(ids):
            raise f.error("node_ids", "ids must be distinct")
        node_ids = tuple(int(i) for i in ids)
    if clusters > nodes:
        raise f.error("clusters", f"must be <= nodes = {nodes}, got {clusters}")
    return L1RecoveryInstance(
        nodes=nodes,
        measurements=measurements,
        basis=basis,
        matrix=matrix,
        readings=readings,
        readings_files=files,
        sparsity=sparsity,
        slots=slots,
        amplitudes=amplitudes,
        noise=noise,
        epsilon_given=epsilon,
        clusters=clusters,
        time_basis=time_basis,
        center=center,
        node_ids=node_ids,
        matrix_seed=matrix_seed,
        seed=seed,
        name=name,
    )


def write_l1_recovery(inst: L1RecoveryInstance) -> dict:
    doc: dict[str, Any] = {
        "seed": inst.seed,
        "nodes": inst.nodes,
        "measurements": inst.measurements,
        "basis": inst.basis,
        "matrix": inst.matrix,
    }
    if inst.readings is not None:
        files = list(inst.readings_files)
        doc["readings"] = files[0] if len(files) == 1 else files
        doc["slots"] = inst.slots
    else:
        doc["signal"] = {
            "sparsity": inst.sparsity,
            "slots": inst.slots,
            "amplitudes": inst.amplitudes,
        }
    doc["center"] = inst.center
    if inst.time_basis != "none":
        doc["time_basis"] = inst.time_basis
    if inst.noise:
        doc["noise"] = inst.noise
    if inst.epsilon_given is not None:
        doc["epsilon"] = inst.epsilon_given
    if inst.clusters != 1:
        doc["clusters"] = inst.clusters
    if inst.matrix_seed:
        doc["matrix_seed"] = inst.matrix_seed
    if inst.node_ids != tuple(range(1, inst.nodes + 1)):
        doc["node_ids"] = list(inst.node_ids)
    return doc


def summarize_l1_recovery(inst: L1RecoveryInstance) -> str:
    n, m = inst.nodes, inst.measurements
    lines = [
        f"nodes N = {n}, measurements M = {m}, slots T = {inst.slots}, delta = M/N = {inst.delta:.3f}",
        f"basis: {inst.basis}"
        + (f" x {inst.time_basis} over the slots (2-D)" if inst.psi_time is not None else "")
        + f"; matrix: {inst.matrix} (column j seeded by node id, matrix_seed {inst.matrix_seed})",
        f"weak threshold rho_W(delta) = {inst.rho_w:.4f}, i.e. k* = rho_W M = {inst.rho_w * m:.1f}",
    ]
    if inst.readings is None:
        k = inst.sparsity
        where = (
            "well inside"
            if k <= 0.5 * inst.rho_w * m
            else "inside"
            if k <= inst.rho_w * m
            else "outside"
        )
        lines.append(
            f"synthetic signal: {k} nonzeros per column ({inst.amplitudes} amplitudes), "
            f"rho = k/M = {k / m:.3f}: {where} the transition"
        )
    else:
        files = ", ".join(Path(p).name for p in inst.readings_files)
        lines.append(
            f"readings: {files} ({'slot means removed' if inst.center else 'raw'}); "
            f"best k-term reference k = {inst.reference_k}"
        )
    lines.append(
        f"clusters: {inst.clusters}; noise sigma = {inst.noise:g}; epsilon = {inst.epsilon:.4g} "
        f"({'basis pursuit' if inst.epsilon == 0 else 'noisy: SOCP / LASSO'})"
    )
    return "\n".join(lines)


def check_l1_size(nodes: int, measurements: int, slots: int) -> None:
    """Refuse (exit 2) sizes whose matrices cannot fit: the N x N basis, the M x N sensing matrix
    and the N x T readings (float64, about three working copies of each)."""
    from mobopt.core.limits import check_memory

    n, m, t = float(nodes), float(max(measurements, 1)), float(max(slots, 1))
    check_memory(
        3 * 8.0 * (n * n + m * n + n * t),
        f"an l1-recovery instance of N = {int(nodes):,} nodes "
        f"(an N x N basis, an M x N sensing matrix)",
        "nodes",
    )


def generate_l1_recovery(
    seed: int = 0,
    *,
    nodes: int = 128,
    measurements: int = 64,
    sparsity: int | None = None,
    slots: int = 8,
    basis: str = "dct",
    matrix: str = "gaussian",
    amplitudes: str = "gaussian",
    noise: float = 0.0,
    clusters: int = 1,
    time_basis: str = "none",
    matrix_seed: int | None = None,
    name: str | None = None,
) -> dict:
    """A seeded synthetic instance; ``sparsity`` defaults to half the weak threshold, 0.5 rho_W M."""
    nodes, measurements = int(nodes), int(measurements)
    check_l1_size(nodes, measurements, int(slots))
    if sparsity is None:
        sparsity = (
            max(1, int(0.5 * weak_threshold(min(measurements / nodes, 1.0)) * measurements))
            if 0 < measurements <= nodes
            else 1
        )
    doc: dict[str, Any] = {
        "problem": PROBLEM_ID,
        "name": name or f"l1-n{nodes}-m{measurements}-k{sparsity}-s{seed}",
        "seed": int(seed),
        "nodes": nodes,
        "measurements": measurements,
        "basis": basis,
        "matrix": matrix,
        "signal": {"sparsity": int(sparsity), "slots": int(slots), "amplitudes": amplitudes},
    }
    if noise:
        doc["noise"] = float(noise)
    if clusters != 1:
        doc["clusters"] = int(clusters)
    if time_basis != "none":
        doc["time_basis"] = time_basis
    doc["matrix_seed"] = int(seed if matrix_seed is None else matrix_seed)
    return doc
