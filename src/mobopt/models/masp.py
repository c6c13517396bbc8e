r"""MASP's assignment of sensors to subsinks as an integer program (Gao, Zhang and Das, TMC 2011).

The subsinks S are the sensors within the mobile sink's range of its fixed path. Every other
sensor i sends its packet along a shortest path (in hops) to one subsink j of its candidate set
C_i (the subsinks at its smallest hop distance, or up to ``slack`` hops more); a subsink's own
packet is assigned to itself. The path is cut into slices s of length ``step``; in slice s the
sink stays ``step / speed`` seconds and can take ``cap_s`` packets in all from the subsinks then in
range (it talks to one at a time). With x_ij = 1 when sensor i is assigned to subsink j, y_sj the
packets subsink j uploads in slice s and L the largest number of packets a subsink receives:

.. math::

    \max\ & (n + 1) \sum_{i,j} x_{ij} - L \\
    \text{s.t. } & \sum_{j \in C_i} x_{ij} \le 1 \quad \forall i
        \qquad \sum_i x_{ij} \le \sum_s y_{sj} \quad \forall j \in S \\
    & \sum_{j \text{ in range of } s} y_{sj} \le cap_s \quad \forall s
        \qquad \sum_i x_{ij} \le L \quad \forall j \in S \\
    & x_{ij} \in \{0, 1\},\ y_{sj} \ge 0,\ L \ge 0 .

The weight n + 1 makes the amount collected the first objective (MASP's "maximum amount") and the
largest subsink load, which the paper leaves open among the maximum-amount assignments, the
second: L never exceeds n, so one more packet is always worth more than any load. Without
capacity slices (``capacity=None``) the first objective is every reachable sensor and the model
is a bottleneck assignment.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mobopt.models.matrix import highs_lp

__all__ = ["MaspModel", "build_masp_ip"]


@dataclass
class MaspModel:
    """The HiGHS matrix of the MASP integer program and its column map."""

    lp: object  # highspy.HighsLp
    pairs: np.ndarray  # (k, 2) sensor, subsink of each x column (columns 0 .. k-1)
    subsinks: np.ndarray
    weight: int
    n_x: int


def build_masp_ip(
    candidates: Sequence[np.ndarray],
    subsinks: np.ndarray,
    n: int,
    capacity: Sequence[tuple[np.ndarray, float]] | None = None,
) -> MaspModel:
    """Build the integer program above.

    ``candidates[i]`` lists the subsinks sensor i may be assigned to (empty: it takes no part);
    ``capacity`` lists the slices as ``(subsinks in range, packets)``; ``n`` is the sensor count.
    """
    import highspy
    from scipy.sparse import coo_matrix

    subsinks = np.asarray(subsinks, dtype=np.int64)
    spos = {int(j): t for t, j in enumerate(subsinks)}
    pairs = np.array(
        [(i, int(j)) for i, c in enumerate(candidates) for j in np.asarray(c).tolist()],
        dtype=np.int64,
    ).reshape(-1, 2)
    k = len(pairs)
    m_s = len(subsinks)
    slices = list(capacity or [])
    ycols = [(s, int(j)) for s, (inr, _) in enumerate(slices) for j in np.asarray(inr).tolist()]
    n_y = len(ycols)
    col_L = k + n_y
    ncol = k + n_y + 1
    rows, cols, vals = [], [], []
    lo, hi = [], []
    r = 0
    # one subsink per sensor
    sensors = np.unique(pairs[:, 0]) if k else np.zeros(0, np.int64)
    srow = {int(i): r + t for t, i in enumerate(sensors)}
    for c, (i, _) in enumerate(pairs.tolist()):
        rows.append(srow[i])
        cols.append(c)
        vals.append(1.0)
    r += len(sensors)
    lo += [-highspy.kHighsInf] * len(sensors)
    hi += [1.0] * len(sensors)
    # load <= L
    for c, (_, j) in enumerate(pairs.tolist()):
        rows.append(r + spos[j])
        cols.append(c)
        vals.append(1.0)
    for t in range(m_s):
        rows.append(r + t)
        cols.append(col_L)
        vals.append(-1.0)
    r += m_s
    lo += [-highspy.kHighsInf] * m_s
    hi += [0.0] * m_s
    if slices:
        # load <= uploaded
        for c, (_, j) in enumerate(pairs.tolist()):
            rows.append(r + spos[j])
            cols.append(c)
            vals.append(1.0)
        for c, (_, j) in enumerate(ycols):
            rows.append(r + spos[j])
            cols.append(k + c)
            vals.append(-1.0)
        r += m_s
        lo += [-highspy.kHighsInf] * m_s
        hi += [0.0] * m_s
        # sink time per slice
        for c, (s, _) in enumerate(ycols):
            rows.append(r + s)
            cols.append(k + c)
            vals.append(1.0)
        r += len(slices)
        lo += [-highspy.kHighsInf] * len(slices)
        hi += [float(cap) for _, cap in slices]
    A = coo_matrix((vals, (rows, cols)), shape=(r, ncol)).tocsc()
    weight = n + 1
    cost = np.zeros(ncol)
    cost[:k] = weight
    cost[col_L] = -1.0
    upper = np.full(ncol, highspy.kHighsInf)
    upper[:k] = 1.0
    # the first k columns (the assignment) are binary, the rest continuous
    lp = highs_lp(A, cost, np.zeros(ncol), upper, lo, hi, integer=k, maximize=True)
    return MaspModel(lp, pairs, subsinks, weight, k)
