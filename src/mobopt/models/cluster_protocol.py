r"""Exact model of the cluster protocol (thesis ch. 5): the maximum-lifetime LP of a fixed clustering."""

from __future__ import annotations

import numpy as np

from mobopt.core.lazy import lazy_import
from mobopt.instances.cluster_protocol import MS, ClusterProtocolInstance

pyo = lazy_import("pyomo.environ")

__all__ = ["build_cluster_protocol_lp", "lp_data"]


def lp_data(inst: ClusterProtocolInstance, head, energy, tree_next=None) -> dict:
    """Per-node fixed costs, the link sets and their per-packet costs of a clustering.

    ``head[i]`` is node i's head (i itself for a head, -1 when i takes no part); ``energy`` the
    residual energy (J) when the data rounds start; ``tree_next`` (optional) the next hop of every
    head in a routing the link set must contain (-1 = the MS).
    """
    p, r = inst.protocol, inst.radio
    ld = p.data_bits
    head = np.asarray(head, dtype=np.int64)
    n = inst.n
    idx = np.arange(n)
    part = head >= 0
    ch = part & (head == idx)
    cm = part & ~ch
    xy = inst.xy
    members = np.bincount(head[cm], minlength=n).astype(float)
    fixed = np.zeros(n)
    fixed[part] = float(r.sense(ld))
    fixed[cm] += r.transmit(ld, np.hypot(*(xy[cm] - xy[head[cm]]).T))
    fixed[ch] += members[ch] * float(r.receive(ld)) + r.aggregate(ld, members[ch] + 1.0)
    heads = idx[ch]
    links: dict[tuple[int, int], float] = {}
    hx = xy[heads]
    dist = np.hypot(hx[:, None, 0] - hx[None, :, 0], hx[:, None, 1] - hx[None, :, 1])
    ii, jj = np.nonzero((dist <= p.gamma * p.R0) & ~np.eye(len(heads), dtype=bool))
    for u, v in zip(heads[ii].tolist(), heads[jj].tolist()):
        links[(u, v)] = 0.0
    sink = set(heads[inst.route_distance[heads] <= inst.ms_range].tolist())
    if tree_next is not None:
        tree_next = np.asarray(tree_next, dtype=np.int64)
        for u in heads.tolist():
            v = int(tree_next[u])
            if v == MS:
                sink.add(u)
            elif v >= 0:
                links[(u, v)] = 0.0
    for u, v in links:
        links[(u, v)] = float(r.transmit(ld, float(np.hypot(*(xy[u] - xy[v])))))
    to_ms = {u: float(r.transmit(ld, float(inst.route_distance[u]))) for u in sorted(sink)}
    return {
        "heads": heads.tolist(),
        "members": idx[cm].tolist(),
        "fixed": fixed,
        "energy": np.asarray(energy, float),
        "links": links,
        "to_ms": to_ms,
        "rx": float(r.receive(ld)),
    }


def build_cluster_protocol_lp(
    inst: ClusterProtocolInstance, head, energy, tree_next=None
) -> pyo.ConcreteModel:
    r"""Maximum-lifetime routing of a fixed clustering: how many rounds can the heads' packets be
    routed before some node runs out of energy?

    .. math::

       \begin{aligned}
       \max\;& T \\
       \text{s.t. }& \textstyle\sum_{v:(u,v)\in A} f_{uv} + g_u - \sum_{w:(w,u)\in A} f_{wu} = T
           && \forall u\in H && \text{(conservation)}\\
       & c_u T + \textstyle\sum_{v} t_{uv} f_{uv} + t_{u0}\, g_u + \epsilon_r \sum_{w} f_{wu} \le E_u
           && \forall u\in H && \text{(head\_energy)}\\
       & c_i T \le E_i && \forall i\in M && \text{(member\_energy)}\\
       & T \ge 0,\ f \ge 0,\ g \ge 0,\quad g_u = 0\ \ \forall u \notin S
       \end{aligned}

    :math:`H` are the heads and :math:`M` the members of the clustering; :math:`f_{uv}` is the
    number of packets head u sends to head v over the whole lifetime and :math:`g_u` those it
    sends to the MS; every head emits one aggregated packet per round. :math:`A` holds the
    head-to-head links of length at most :math:`\gamma R_0` plus the links of the given routing
    tree, :math:`S` the heads within ms_range of the route plus the tree's MS links.
    :math:`c_u` is the per-round cost that does not depend on routing (sensing; a member's
    packet to its head; a head's receptions from its members and its aggregation of
    members + 1 packets), :math:`t_{uv} = E_t(l, d_{uv})` and :math:`t_{u0} = E_t(l, d_u)` with
    :math:`d_u` the head's distance to the route, :math:`\epsilon_r = E_r(l)`, and
    :math:`E_u` the residual energy when the data rounds start.

    Parameters
    ----------
    inst : ClusterProtocolInstance
    head : array of int
        Head of every node (itself for heads, -1 for nodes out of the network).
    energy : array of float
        Residual energy per node (J).
    tree_next : array of int, optional
        A routing (next hop per head, -1 = MS) whose links must be in :math:`A`.

    Returns
    -------
    pyomo.environ.ConcreteModel
        Components ``T, f, g, conservation, head_energy, member_energy, lifetime``.

    Notes
    -----
    Any routing of the clustering over these links, split or not, that keeps every node alive for
    :math:`L` rounds gives a feasible point with :math:`T = L` (its per-link packet counts), so
    :math:`\lfloor T^*\rfloor` bounds the FND of the frozen clustering under every such routing,
    in particular under the η-rule. The LP is the flow formulation of Chang and Tassiulas [1].

    References
    ----------
    .. [1] Chang, J.-H., and L. Tassiulas. 2004. "Maximum Lifetime Routing in Wireless Sensor
       Networks." IEEE/ACM Transactions on Networking 12 (4): 609-619. doi:10.1109/TNET.2004.833122
    .. [2] Huang, H. et al. 2017. "An energy-efficient approach for data collection in wireless
       sensor networks using public transportation vehicles." AEU - International Journal of
       Electronics and Communications 75: 108-118 (thesis ch. 5).
    """
    data = lp_data(inst, head, energy, tree_next)
    m = pyo.ConcreteModel(name=f"cluster_protocol_lifetime[{inst.name}]")
    m.H = pyo.Set(initialize=data["heads"], ordered=True)
    m.M = pyo.Set(initialize=data["members"], ordered=True)
    m.A = pyo.Set(initialize=sorted(data["links"]), dimen=2, ordered=True)
    m.S = pyo.Set(initialize=sorted(data["to_ms"]), ordered=True)
    m.T = pyo.Var(domain=pyo.NonNegativeReals)
    m.f = pyo.Var(m.A, domain=pyo.NonNegativeReals)
    m.g = pyo.Var(m.S, domain=pyo.NonNegativeReals)
    out = {u: [] for u in data["heads"]}
    inc = {u: [] for u in data["heads"]}
    for u, v in data["links"]:
        out[u].append(v)
        inc[v].append(u)
    fixed, E, rx = data["fixed"], data["energy"], data["rx"]
    links, to_ms = data["links"], data["to_ms"]

    @m.Constraint(m.H)
    def conservation(m, u):
        sent = sum(m.f[u, v] for v in out[u]) + (m.g[u] if u in to_ms else 0)
        return sent - sum(m.f[w, u] for w in inc[u]) == m.T

    @m.Constraint(m.H)
    def head_energy(m, u):
        spend = float(fixed[u]) * m.T + sum(links[(u, v)] * m.f[u, v] for v in out[u])
        if u in to_ms:
            spend += to_ms[u] * m.g[u]
        return spend + rx * sum(m.f[w, u] for w in inc[u]) <= float(E[u])

    @m.Constraint(m.M)
    def member_energy(m, i):
        return float(fixed[i]) * m.T <= float(E[i])

    m.lifetime = pyo.Objective(expr=m.T, sense=pyo.maximize)
    return m
