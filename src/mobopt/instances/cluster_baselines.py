r"""The energy ledger of the two published baselines of thesis ch. 5: MASP and MobiCluster.

Both are recorded as *flow runs*: per cycle, every participating node's head (itself for a head;
in MASP every node is its own head, a flat network), the path that each head's packet takes to the
mobile sink (``path[0]`` is the head, ``path[-1]`` the node that uploads it to the bus), and the
control messages of the cycle as broadcasts ``[sender, radius]`` and unicasts ``[sender,
receiver]``. The ledger below replays such a record from the instance's geometry and the radio
model alone:

* every control broadcast costs its sender :math:`E_t(l_c, r)` and every alive participating node
  within ``r`` :math:`E_r(l_c)`; a unicast costs :math:`E_t(l_c, d)` and :math:`E_r(l_c)`;
* in every data round every participant senses :math:`l` bits; a member sends :math:`l` bits to its
  head; a head with ``m`` members receives them, merges ``m + 1`` packets (``aggregation`` not
  ``None``: :math:`E_{aggr}` per bit per packet) into ``aggregation * (m + 1) * l`` bits (``None``:
  no merging, the head's own ``l`` bits travel alone), and that packet is sent hop by hop along
  the head's path, every relay paying reception and transmission, the last node the upload over
  its closest approach to the route;
* deaths follow the rule of the protocol's own ledger: a node that cannot pay a round dies in it
  (spending what it has), the others pay that round, and the next cycle starts; a node that cannot
  pay the cycle's control messages dies at once and the cycle has no data round.

It checks the structure it is given (members within ``node_range`` of their head, hops within
``node_range``, the uploader within ``ms_range`` of the route, paths through alive participants,
for MASP every path a shortest path in hops to a subsink; a node MASP leaves out, because the
sink's contact time cannot take its packet, spends nothing) and that every node's books balance:
initial energy = spent + residual, and no node recorded alive ends below zero.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from mobopt.core.results import Evaluation
from mobopt.instances.cluster_protocol import ENERGY_RTOL, ClusterProtocolInstance

__all__ = [
    "BASELINES",
    "flow_ledger",
    "flow_round_energy",
    "flow_control_energy",
    "evaluate_flow_run",
    "unit_disk_hops",
]

#: Variants recorded as flow runs.
BASELINES = ("masp", "mobicluster")
_LENGTH_TOL = 1e-9


def unit_disk_hops(D: np.ndarray, on: np.ndarray, node_range: float, sources) -> np.ndarray:
    """Hop distance from the node set ``sources`` over the unit-disk graph of the nodes ``on``
    with range ``node_range`` (``D`` the distance matrix); ``-1`` = not reachable."""
    n = len(on)
    hop = np.full(n, -1, dtype=np.int64)
    adj = (D <= node_range + _LENGTH_TOL) & on[None, :] & on[:, None]
    frontier = np.zeros(n, bool)
    src = np.asarray(sources, dtype=np.int64)
    frontier[src[on[src]]] = True
    hop[frontier] = 0
    h = 0
    while frontier.any():
        h += 1
        nxt = adj[frontier].any(axis=0) & (hop < 0)
        hop[nxt] = h
        frontier = nxt
    return hop


def flow_control_energy(inst: ClusterProtocolInstance, cyc: Mapping[str, Any], listeners, D):
    """Energy per node of a cycle's control messages and their number."""
    r = inst.radio
    lc = inst.protocol.control_bits
    n = inst.n
    ctrl = np.zeros(n)
    rx = float(r.receive(lc))
    b = np.asarray(cyc.get("broadcasts", []), dtype=float).reshape(-1, 2)
    if len(b):
        s = b[:, 0].astype(np.int64)
        rad = np.maximum(b[:, 1], 0.0)
        np.add.at(ctrl, s, r.transmit(lc, rad))
        hear = (D[s] <= rad[:, None] + _LENGTH_TOL) & listeners[None, :]
        hear[np.arange(len(s)), s] = False
        ctrl += rx * hear.sum(axis=0)
    u = np.asarray(cyc.get("unicasts", []), dtype=np.int64).reshape(-1, 2)
    if len(u):
        np.add.at(ctrl, u[:, 0], r.transmit(lc, D[u[:, 0], u[:, 1]]))
        np.add.at(ctrl, u[:, 1], rx)
    return ctrl, len(b) + len(u)


def flow_round_energy(inst: ClusterProtocolInstance, head, paths, aggregation, D) -> np.ndarray:
    """Energy per node of one data round of a flow structure (plain loops over heads)."""
    r = inst.radio
    ld = inst.protocol.data_bits
    n = inst.n
    head = np.asarray(head, dtype=np.int64)
    idx = np.arange(n)
    part = head >= 0
    ch = part & (head == idx)
    cm = part & ~ch
    e = np.zeros(n)
    e[part] += float(r.sense(ld))
    members = np.bincount(head[cm], minlength=n)
    for i in np.flatnonzero(cm):
        e[i] += float(r.transmit(ld, D[i, head[i]]))
    rd = inst.route_distance
    for path in paths:
        c = int(path[0])
        m = int(members[c])
        if aggregation is None:
            bits = ld * (m + 1)
        else:
            e[c] += m * float(r.receive(ld)) + float(r.aggregate(ld, m + 1))
            bits = float(aggregation) * (m + 1) * ld
        for a, b in zip(path[:-1], path[1:]):
            e[a] += float(r.transmit(bits, D[a, b]))
            e[b] += float(r.receive(bits))
        e[int(path[-1])] += float(r.transmit(bits, rd[int(path[-1])]))
    return e


def _check_flow(inst, cyc, alive, k, variant, node_range, ms_range, D) -> list[str]:
    n = inst.n
    out: list[str] = []
    head = np.asarray(cyc.get("head", []), dtype=np.int64)
    if head.shape != (n,):
        return [f"cycle {k}: head needs one entry per node"]
    if np.any(head < -1) or np.any(head >= n):
        return [f"cycle {k}: a head index is out of range"]
    part = head >= 0
    if np.any(part & ~alive):
        out.append(f"cycle {k}: a dead or idle node takes part")
    idx = np.arange(n)
    ch = part & (head == idx)
    if not np.all(ch[head[part]]):
        return out + [f"cycle {k}: a node's head is not a head"]
    cm = part & ~ch
    if variant == "masp" and cm.any():
        out.append(f"cycle {k}: MASP is flat, but a node has a cluster head")
    if np.any(D[np.flatnonzero(cm), head[cm]] > node_range + _LENGTH_TOL):
        out.append(f"cycle {k}: a member is beyond node_range of its head")
    paths = cyc.get("paths", [])
    starts = [int(p[0]) for p in paths if len(p)]
    if len(starts) != len(paths) or sorted(starts) != np.flatnonzero(ch).tolist():
        return out + [f"cycle {k}: every head needs exactly one path"]
    rd = inst.route_distance
    hops_to = {}
    for p in paths:
        p = np.asarray(p, dtype=np.int64)
        if np.any(p < 0) or np.any(p >= n) or np.any(~alive[p]):
            out.append(f"cycle {k}: a path passes a node that is not alive")
            continue
        if len(set(p.tolist())) != len(p):
            out.append(f"cycle {k}: the path of head {p[0]} visits a node twice")
        if len(p) > 1 and np.any(D[p[:-1], p[1:]] > node_range + _LENGTH_TOL):
            out.append(f"cycle {k}: a hop of head {p[0]}'s path is longer than node_range")
        if rd[p[-1]] > ms_range + _LENGTH_TOL:
            out.append(f"cycle {k}: head {p[0]}'s path ends beyond ms_range of the route")
        if variant == "masp":
            j = int(p[-1])
            if j not in hops_to:
                hops_to[j] = unit_disk_hops(D, alive, node_range, [j])
            if hops_to[j][p[0]] != len(p) - 1:
                out.append(f"cycle {k}: the path of node {p[0]} is not a shortest path")
    return out


def flow_ledger(inst: ClusterProtocolInstance, solution: Mapping[str, Any]) -> dict:
    """Replay a flow run (MASP or MobiCluster) and recompute every node's energy round by round.

    Returns the same fields as :func:`mobopt.instances.cluster_protocol.ledger`, plus the
    per-node books ``initial`` (J), ``spent`` (per node, J) and ``balance`` (largest
    ``|initial - spent - residual|``).
    """
    from mobopt.instances.cluster_protocol import _distance_matrix

    p = inst.protocol
    n = inst.n
    variant = solution.get("variant")
    violations: list[str] = []
    if variant not in BASELINES:
        return {"violations": [f"unknown variant {variant!r}"]}
    node_range = float(solution["node_range"])
    ms_range = float(solution["ms_range"])
    aggregation = solution.get("aggregation")
    start = np.full(n, p.initial_energy)
    E = start - inst.initial_energy_spent  # out-of-reach nodes keep theirs
    used = inst.initial_energy_spent.copy()
    spent = {"initial": float(inst.initial_energy_spent.sum()), "control": 0.0, "data": 0.0}
    tol = ENERGY_RTOL * p.initial_energy
    death = np.zeros(n, dtype=np.int64)
    dead_now = E < -tol
    if dead_now.any():
        violations.append("a node cannot afford the initial stage")
    alive = inst.reachable & ~dead_now
    curve: list[int] = []
    messages: list[int] = []
    cycles = solution.get("cycles") or []
    D = _distance_matrix(inst) if cycles else None
    rnd = 0
    for k, cyc in enumerate(cycles):
        if int(cyc.get("start_round", rnd + 1)) != rnd + 1:
            violations.append(
                f"cycle {k}: starts at round {cyc.get('start_round')}, expected {rnd + 1}"
            )
        bad = _check_flow(inst, cyc, alive, k, variant, node_range, ms_range, D)
        if bad:
            violations.extend(bad)
            break
        ctrl, msgs = flow_control_energy(inst, cyc, alive, D)
        ctrl = np.where(alive, ctrl, 0.0)
        messages.append(msgs)
        recorded = {int(i) for i in cyc.get("deaths", [])}
        rounds = int(cyc.get("rounds", 0))
        E = E - ctrl
        used += ctrl
        spent["control"] += float(ctrl.sum())
        died = alive & (E < -tol)
        if died.any():
            death[died] = rnd + 1
            spent["control"] += float(E[died].sum())
            used[died] += E[died]
            E[died] = 0.0
            alive = alive & ~died
            if set(np.flatnonzero(died).tolist()) != recorded or rounds != 0:
                violations.append(f"cycle {k}: deaths during the control messages differ")
            continue
        if rounds < 1:
            violations.append(f"cycle {k}: no data round although every node paid the messages")
            break
        limit = cyc.get("limit")
        if limit is not None and rounds > int(limit):
            violations.append(f"cycle {k}: {rounds} rounds > the cycle's limit {limit}")
        e = flow_round_energy(inst, cyc["head"], cyc.get("paths", []), aggregation, D)
        full = rounds - 1 if recorded else rounds
        if np.any(E[alive] - full * e[alive] < -tol * max(1, full)):
            violations.append(f"cycle {k}: a node recorded alive runs out of energy")
        E[alive] -= full * e[alive]
        used[alive] += full * e[alive]
        spent["data"] += float(full * e[alive].sum())
        curve.extend([int(alive.sum())] * full)
        rnd += full
        if recorded:
            rnd += 1
            dying = np.zeros(n, bool)
            dying[sorted(recorded)] = True
            if np.any(~alive[dying]):
                violations.append(f"cycle {k}: a recorded death is not an alive node")
            if np.any(E[dying] >= e[dying] * (1 + 1e-9) + tol):
                violations.append(f"cycle {k}: a node recorded dead could afford round {rnd}")
            survivors = alive & ~dying
            if np.any(E[survivors] < e[survivors] - tol):
                violations.append(
                    f"cycle {k}: a node that could not afford round {rnd} is recorded alive"
                )
            spent["data"] += float(e[survivors].sum() + E[dying].sum())
            used[survivors] += e[survivors]
            used[dying] += E[dying]
            E[survivors] -= e[survivors]
            E[dying] = 0.0
            death[dying] = rnd
            alive = survivors
            curve.append(int(alive.sum()))
    reach = int(inst.reachable.sum())
    arr = np.asarray(curve, dtype=np.int64)
    below = np.flatnonzero(arr < reach)
    fnd = int(below[0]) if below.size else len(arr)
    half = np.flatnonzero(arr < reach / 2.0)
    hnd = int(half[0]) if half.size else len(arr)
    balance = float(np.max(np.abs(start - used - E))) if n else 0.0
    if balance > 1e-6 * p.initial_energy:
        violations.append(f"the books do not balance (off by {balance:.3g} J)")
    if np.any(E < -tol):
        violations.append("a node ends with negative energy")
    return {
        "energy": E,
        "death_round": death,
        "alive": curve,
        "violations": violations,
        "messages": messages,
        "spent": spent,
        "spent_per_node": used,
        "balance": balance,
        "fnd": fnd,
        "hnd": hnd,
        "rounds": len(arr),
        "ended_by_death": bool(below.size),
    }


def evaluate_flow_run(inst: ClusterProtocolInstance, solution: Mapping[str, Any]) -> Evaluation:
    """Judge a recorded MASP or MobiCluster run by replaying :func:`flow_ledger`; the objective
    is FND (rounds completed with every reachable node alive)."""
    try:
        led = flow_ledger(inst, solution)
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        return Evaluation(False, None, (f"unreadable run ({exc.__class__.__name__}: {exc})",))
    violations = list(led["violations"])
    if "energy" not in led:
        return Evaluation(False, None, tuple(violations))
    if solution.get("fnd") is not None and int(solution["fnd"]) != led["fnd"]:
        violations.append(f"claimed fnd {solution['fnd']} != ledger {led['fnd']}")
    if solution.get("death_round") is not None:
        claimed = np.asarray(solution["death_round"], dtype=np.int64)
        if claimed.shape != led["death_round"].shape or np.any(claimed != led["death_round"]):
            violations.append("claimed death rounds differ from the ledger")
    if solution.get("alive") is not None and list(solution["alive"]) != list(led["alive"]):
        violations.append("claimed alive curve differs from the ledger")
    metrics = {
        "fnd": led["fnd"],
        "hnd": led["hnd"],
        "rounds": led["rounds"],
        "cycles": len(led["messages"]),
        "energy_initial": led["spent"]["initial"],
        "energy_control": led["spent"]["control"],
        "energy_data": led["spent"]["data"],
        "balance_j": led["balance"],
        "reachable": int(inst.reachable.sum()),
        "ended_by_death": led["ended_by_death"],
    }
    return Evaluation(not violations, float(led["fnd"]), tuple(violations), metrics)
