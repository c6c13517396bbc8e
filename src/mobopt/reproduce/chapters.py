"""The atlas's chapters: the thesis's printed numbers, row by row, and the runs that measure them.

Line numbers (``Lnnn``) refer to the thesis source text. Thesis values are written here once, as
the thesis prints them; mobopt's values are computed by the runs at every call of
``mobopt reproduce``. A chapter's ``runs`` are ``mobopt bench`` suite entries; ``quick`` gives one
or two seeds and short sweeps (a check of the machinery, not a reproduction).
"""

from __future__ import annotations

from typing import Any

from mobopt.reproduce.atlas import (
    Chapter,
    Difference,
    JointFit,
    Ratio,
    Row,
    Series,
    Stat,
    Target,
    Tolerance,
    Verdict,
)

__all__ = ["CHAPTERS", "chapter"]

SOLVED = ("optimal", "feasible")
ANY_SELECTION = ("optimal", "feasible", "no_solution")  # a baseline that misses alpha still selects


def _seeds(quick: bool, full: int, fast: int = 1) -> list[int]:
    return list(range(1, (fast if quick else full) + 1))


# ---------------------------------------------------------------------------------------------
# chapter 3: sink tracking


def _ch3_runs(quick: bool) -> list[dict[str, Any]]:
    return [
        {
            "problem": "tracking",
            "name": "thesis",
            "generate": {"domain": ["physical", "tpm"], "seeds": _seeds(quick, 20)},
            "methods": ["rekf"],
            "time_limit": 120.0,
        },
        {
            "problem": "tracking",
            "name": "radio",
            "generate": {
                "domain": "tpm",
                "radio_range": [1.5, 3.0] if quick else [1.5, 2.0, 2.5, 3.0, 4.0],
                "seeds": _seeds(quick, 10),
            },
            "methods": ["rekf"],
            "time_limit": 120.0,
        },
        {
            "problem": "tracking",
            "name": "search",
            "generate": {
                "domain": ["physical", "tpm"],
                "radio_range": [1.5, 2.0],
                "a": [0.75] if quick else [0.5, 1.0],
                "epsilon": [0.1] if quick else [0.0, 0.1],
                "seeds": _seeds(quick, 3),
            },
            "methods": ["rekf"],
            "time_limit": 120.0,
        },
    ]


_CH3_SEARCH = JointFit(
    "search",
    "rekf",
    ("radio_range", "a", "epsilon"),
    (
        Target(
            "physical error",
            "metrics.prediction_error_mean",
            0.47,
            Tolerance(rel=0.15),
            {"domain": "physical"},
        ),
        Target(
            "TPM error",
            "metrics.prediction_error_mean",
            0.65,
            Tolerance(rel=0.15),
            {"domain": "tpm"},
        ),
        Target(
            "physical nodes",
            "metrics.nodes_for_full_detection",
            9.0,
            Tolerance(rel=0.2),
            {"domain": "physical"},
        ),
        Target(
            "TPM nodes",
            "metrics.nodes_for_full_detection",
            15.0,
            Tolerance(rel=0.2),
            {"domain": "tpm"},
        ),
    ),
)

_CH3_SET = (
    "550 nodes on a 25 × 22 grid in 30 × 30 m, 5 anchors, d0 = 1.5 m, random motion, REKF ε = 0.1"
)
_CH3_UNSTATED = (
    "motion, speeds, radio range and prediction horizon are not given (L567–589); "
    "row ch3.search tries them jointly"
)

CH3 = Chapter(
    key="ch3",
    title="Chapter 3: sink tracking (TPM + robust EKF)",
    setting="Table simpara (L567–589): 550 nodes in 30 × 30 m, 5 anchors, d0 = 1.5 m, Δt = 1 s, "
    "N = 0.1 I, Q = R = I, γ = 0.7, η = 0.05, ξ = 10. Not given: layout, radio range, a, ε, "
    "motion speeds, horizon.",
    runs=_ch3_runs,
    rows=(
        Row(
            "ch3.pred.physical",
            "prediction error in the physical domain",
            "§3.5, L711",
            0.47,
            "0.47 m",
            _CH3_SET + ", physical coordinates",
            Stat("thesis", "rekf", "metrics.prediction_error_mean", where={"domain": "physical"}),
            Tolerance(rel=0.15),
            Verdict.UNSTATED,
            _CH3_UNSTATED,
            unit="m",
        ),
        Row(
            "ch3.pred.tpm",
            "prediction error on the TPM, mapped back",
            "§3.5, L711",
            0.65,
            "0.65 m",
            _CH3_SET + ", TPM domain",
            Stat("thesis", "rekf", "metrics.prediction_error_mean", where={"domain": "tpm"}),
            Tolerance(rel=0.15),
            Verdict.UNSTATED,
            _CH3_UNSTATED,
            unit="m",
        ),
        Row(
            "ch3.pred.gap",
            "TPM minus physical prediction error",
            "§3.5, L737",
            0.18,
            "0.18 m",
            _CH3_SET,
            Difference(
                Stat("thesis", "rekf", "metrics.prediction_error_mean", where={"domain": "tpm"}),
                Stat(
                    "thesis", "rekf", "metrics.prediction_error_mean", where={"domain": "physical"}
                ),
            ),
            Tolerance(abs=0.05),
            Verdict.UNSTATED,
            _CH3_UNSTATED,
            unit="m",
        ),
        Row(
            "ch3.full.physical",
            "nodes for 100 % detection, physical",
            "§3.5, L735",
            9.0,
            "9 (one run)",
            _CH3_SET + ", physical",
            Stat(
                "thesis", "rekf", "metrics.nodes_for_full_detection", where={"domain": "physical"}
            ),
            Tolerance(rel=0.15),
            Verdict.UNSTATED,
            _CH3_UNSTATED + "; the thesis shows one run, mobopt the mean over seeds",
        ),
        Row(
            "ch3.full.tpm",
            "nodes for 100 % detection, TPM",
            "§3.5, L735",
            15.0,
            "15 (one run)",
            _CH3_SET + ", TPM",
            Stat("thesis", "rekf", "metrics.nodes_for_full_detection", where={"domain": "tpm"}),
            Tolerance(rel=0.15),
            Verdict.UNSTATED,
            _CH3_UNSTATED + "; the thesis shows one run, mobopt the mean over seeds",
        ),
        Row(
            "ch3.radio.sweep",
            "TPM prediction error against the radio range the thesis leaves open",
            "§3.5, L711 (radio range not given)",
            0.65,
            "0.65 m",
            _CH3_SET + ", TPM, radio range swept",
            Series(
                "radio",
                "rekf",
                "radio_range",
                "metrics.prediction_error_mean",
                trend="decreasing",
            ),
            Tolerance(rel=0.15),
            Verdict.DIFFERS,
            "no radio range of the sweep gives the thesis's TPM error",
            unit="m",
            figure="radio range (m)",
        ),
        Row(
            "ch3.search",
            "one setting of the unstated parameters that meets all four printed numbers at once",
            "§3.5, L711, L735",
            None,
            "0.47 / 0.65 m; 9 / 15 nodes",
            _CH3_SET + "; radio range × a × ε searched",
            _CH3_SEARCH,
            otherwise=Verdict.DIFFERS,
            reason="no searched configuration fits (the motion and horizon are not searched)",
        ),
        Row(
            "ch3.coverage",
            "coverage: minimum 0.5, 86 % of samples ≥ 0.8",
            "§3.5, L751",
            None,
            "0.5; 86 %",
            _CH3_SET,
            reason="the coverage statistic comes from `mobopt simulate tracking-thesis`; it is not "
            "a bench metric yet",
        ),
        Row(
            "ch3.motion12",
            "motions 1 and 2: stable-stage estimation error ≈ 0.5 units",
            "§3.4, L591–593",
            None,
            "≈ 0.5 units",
            "constant-velocity and U-turn motions",
            reason="motions 1 and 2 are not generator motions of the tracking problem yet; "
            "their errors depend on ε and a, which the thesis does not give",
        ),
    ),
)


# ---------------------------------------------------------------------------------------------
# chapter 4, §4.2-4.5: SVPP and k-SVPP


def _ch4_runs(quick: bool) -> list[dict[str, Any]]:
    return [
        {
            "problem": "svpp",
            "name": "lengths",
            "generate": {
                "n": [20, 30] if quick else [20, 30, 40, 50],
                "speed": 3.0,
                "seeds": _seeds(quick, 5),
            },
            "methods": ["thesis", "thesis-exact-order"],
            "time_limit": 300.0,
        },
        {
            "problem": "svpp",
            "name": "speed",
            "generate": {
                "n": 20,
                "speed": [1.0, 6.0] if quick else [1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
                "seeds": _seeds(quick, 5),
            },
            "methods": ["thesis"],
            "time_limit": 300.0,
        },
        {
            "problem": "svpp",
            "name": "layout",
            "generate": [
                {"n": [20] if quick else [20, 50], "connected": False, "seeds": _seeds(quick, 5)},
                {"n": [20] if quick else [20, 50], "base": "centre", "seeds": _seeds(quick, 5)},
            ],
            "methods": ["thesis"],
            "time_limit": 300.0,
        },
        {
            "problem": "svpp",
            "name": "energy",
            "generate": {
                "n": 20 if quick else 50,
                "load": ["central", "southwest", "r-low", "r-high"],
                "base": "centre",
                "seeds": _seeds(quick, 5),
            },
            "methods": ["thesis"],
            "time_limit": 300.0,
        },
        {
            "problem": "k-svpp",
            "name": "k3",
            "generate": {
                "n": 20 if quick else 50,
                "k": 3,
                "speed": 3.0,
                "seeds": _seeds(quick, 8),
            },
            "methods": ["k-svpp-thesis", "k-splitour"],
            "time_limit": 300.0,
        },
    ]


_CH4_SET = (
    "200 × 200 m field, sensors within 50 m of an earlier one, g = 0.02 MB, v = 3 m/s, u_M = 1"
)
_LEN = {20: 907.0, 30: 1078.4, 40: 1275.9, 50: 1352.4}

_LOADS = ("central", "southwest", "r-low", "r-high")
_ENERGY_SET = (
    "n = 50, base at the field's centre, Gaussian / random data loads of §4.5.3, e1 = 6.8e-6 and "
    "e2 = 1.1e-5 J/bit, shortest-path hops on the 50 m unit-disk graph, λ = 0.035 (J/m assumed)"
)


def _saving_row(load: str) -> Row:
    return Row(
        f"ch4.energy.saving.{load}",
        f"robots save the sensors ≈ 95 % of their energy against shortest-path routing ({load})",
        "§4.5.3, L1338",
        0.95,
        "≈ 95 % in every case",
        _ENERGY_SET,
        Stat("energy", "thesis", "metrics.node_energy_saving", where={"load": load}),
        Tolerance(abs=0.03),
        Verdict.DIFFERS,
        "the saving is 1 − e1 / (e2 × data-weighted hops); on a 200 m field with 50 m links the "
        "hops are 2–4, where 95 % would need about 12",
    )


def _spr_row(load: str) -> Row:
    return Row(
        f"ch4.energy.spr-least.{load}",
        f"shortest-path routing spends less in total than SVPP ({load}; ratio SPR / SVPP)",
        "§4.5.3, L1338",
        None,
        "SPR least in Central, SW and R-low",
        _ENERGY_SET,
        Ratio(
            Stat("energy", "thesis", "metrics.node_energy_multihop_J", where={"load": load}),
            Stat("energy", "thesis", "metrics.total_energy_robot_J", where={"load": load}),
        ),
        expect="< 1",
        otherwise=Verdict.UNSTATED,
        reason="depends on λ, whose unit the thesis does not give",
    )


CH4 = Chapter(
    key="ch4",
    title="Chapter 4, §4.2–4.5: shortest viable paths (SVPP, k-SVPP)",
    setting="L1147: 200 × 200 m field with obstacles, n = 10–50, v = 1–6 m/s (u_M = 1, R = v), "
    "a small g, 20 instances per (n, v); no coordinates published.",
    runs=_ch4_runs,
    rows=(
        Row(
            "ch4.svpp.lengths",
            "SVPP tour length against n (FGM order, the thesis's stated method)",
            "Fig. node20_50, L1204",
            _LEN,
            "907.0 / 1078.4 / 1275.9 / 1352.4 m (n = 20 / 30 / 40 / 50)",
            _CH4_SET + "; mobopt `thesis` (averaged-tangent ATSP by FGM, then the direction DP)",
            Series("lengths", "thesis", "n", "objective", stat="median"),
            Tolerance(rel=0.05),
            Verdict.DIFFERS,
            "the thesis states FGM (L1147); its lengths grow +49 % from n = 20 to 50",
            unit="m",
            figure="sensors n",
        ),
        Row(
            "ch4.svpp.lengths-exact-order",
            "SVPP tour length against n, the thesis's ATSP matrix solved exactly",
            "Fig. node20_50, L1204",
            _LEN,
            "907.0 / 1078.4 / 1275.9 / 1352.4 m",
            _CH4_SET + "; mobopt `thesis-exact-order` (not the thesis's method)",
            Series("lengths", "thesis-exact-order", "n", "objective", stat="median"),
            Tolerance(rel=0.05),
            Verdict.DIFFERS,
            "a better order than FGM's; not what the thesis says it ran",
            unit="m",
            figure="sensors n",
        ),
        Row(
            "ch4.svpp.audit-uniform",
            "audit: FGM pipeline with the sensors uniform in the field (no 50 m growth rule)",
            "Fig. node20_50, L1204; the field rules of §4.5.1",
            {20: 907.0, 50: 1352.4},
            "907.0 / 1352.4 m (n = 20 / 50)",
            "uniform sensors (connected: false), 200 × 200 m, v = 3 m/s, g = 0.02 MB; `thesis`",
            Series("layout", "thesis", "n", "objective", stat="median", where={"connected": False}),
            Tolerance(rel=0.05),
            Verdict.DIFFERS,
            "a uniform layout does not explain the gap",
            unit="m",
            figure="sensors n",
        ),
        Row(
            "ch4.svpp.audit-centre",
            "audit: FGM pipeline with the base at the field's centre",
            "Fig. node20_50, L1204; the base in the thesis's figures",
            {20: 907.0, 50: 1352.4},
            "907.0 / 1352.4 m (n = 20 / 50)",
            "base at (100, 100), connected growth from it, v = 3 m/s, g = 0.02 MB; `thesis`",
            Series("layout", "thesis", "n", "objective", stat="median", where={"base": "centre"}),
            Tolerance(rel=0.05),
            Verdict.DIFFERS,
            "the base's position does not explain the gap",
            unit="m",
            figure="sensors n",
        ),
        Row(
            "ch4.svpp.speed",
            "tour length increases with the speed v",
            "Fig. metrics1, L1207",
            None,
            "trend",
            "n = 20, " + _CH4_SET.replace(", v = 3 m/s", ""),
            Series("speed", "thesis", "speed", "objective", stat="median"),
            unit="m",
            figure="speed v (m/s)",
        ),
        Row(
            "ch4.ksvpp.saving",
            "k-SVPP against viable k-SPLITOUR, k = 3, n = 50: mean relative difference",
            "§4.4, L1280",
            -0.055,
            "5.5 % shorter on average, never worse",
            "k = 3, n = 50, " + _CH4_SET + "; the literal rule `k-svpp-thesis` vs `k-splitour`",
            Ratio(
                Stat("k3", "k-svpp-thesis", "objective"),
                Stat("k3", "k-splitour", "objective"),
                minus_one=True,
            ),
            Tolerance(abs=0.02),
            Verdict.DIFFERS,
            "'never worse' fails by construction (erratum 1); the mean gap is unexplained",
        ),
        Row(
            "ch4.svpp.north-south",
            "north minus south start, n = 10, v = 6",
            "Fig. node10_f, L1176",
            None,
            "37.6 m ≈ 2πR",
            "the thesis's n = 10 instance (coordinates not published)",
            reason="the instance is not published; on mobopt's instances the optimum's gap is 0 "
            "(a reversed tour has the same length)",
        ),
        Row(
            "ch4.energy.shares",
            "SVPP without adjustment collects 55 / 62 / 95 / 53 % of the data",
            "§4.5.3, L1338",
            None,
            "55 / 62 / 95 / 53 %",
            "four scenarios (Central, SW, R-low, R-high)",
            reason="the data share of the pipeline without reading arcs is not a mobopt method yet",
        ),
        *(_saving_row(load) for load in _LOADS),
        *(_spr_row(load) for load in _LOADS[:3]),
    ),
)


# ---------------------------------------------------------------------------------------------
# chapter 4, §4.7: minimum-threat navigation


def _ch4mt_runs(quick: bool) -> list[dict[str, Any]]:
    return [
        {
            "problem": "min-threat",
            "name": "sims",
            "instances": ["bundled:min-threat-sim*.yaml"],
            "methods": [
                "exact",
                "thesis",
                {
                    "name": "thesis",
                    "label": "thesis-viable-bfs",
                    "options": {"search": "viable-bfs"},
                },
            ],
            "time_limit": 120.0,
        }
    ]


def _count_row(key: str, sim: str, col: str, method: str, value: float, text: str, where: str):
    return Row(
        f"ch4mt.{key}.{sim}",
        f"{text}, {sim}",
        where,
        value,
        f"{value:g}",
        f"bundled min-threat-{sim} (agent positions invented; θ* built to match, this count not)",
        Stat("sims", method, col, instance=f"min-threat-{sim}"),
        Tolerance(abs=0.5),
        Verdict.UNSTATED,
        "the agents' coordinates are not published",
        constructed="agrees on invented agent positions, not the thesis's: no evidence either way",
    )


def _theta_row(sim: str, value: float, where: str) -> Row:
    return Row(
        f"ch4mt.theta.{sim}",
        f"final threat level, {sim}",
        where,
        value,
        f"{value:.2f}",
        f"bundled min-threat-{sim} (coordinates invented; the thesis publishes none)",
        Stat("sims", "exact", "objective", instance=f"min-threat-{sim}"),
        Tolerance(abs=0.005),
        constructed=True,
    )


CH4MT = Chapter(
    key="ch4-threat",
    title="Chapter 4, §4.7: minimum-threat navigation",
    setting="Sims 1–5 (Figs 8–14); agent coordinates are not published, so mobopt's bundled "
    "instances are placed to give the thesis's θ*.",
    runs=_ch4mt_runs,
    rows=(
        _theta_row("sim1", 0.00, "Fig. 8, L1742"),
        _theta_row("sim2", 0.06, "Fig. 9, L1764"),
        _theta_row("sim3", 0.07, "Fig. 10, L1779"),
        _theta_row("sim4", 0.08, "Fig. 11, L1819"),
        _theta_row("sim5", 0.10, "Fig. 12, L1819"),
        _theta_row("sim4-unequal", 0.03, "Fig. 13, L1861"),
        _theta_row("sim5-unequal", 0.05, "Fig. 14, L1861"),
        Row(
            "ch4mt.length.sim4",
            "path length, Sim 4",
            "L1958",
            112.1,
            "112.1 m",
            "bundled min-threat-sim4",
            Stat("sims", "exact", "solution.length", instance="min-threat-sim4"),
            Tolerance(rel=0.05),
            Verdict.UNSTATED,
            "the agents' coordinates are not published",
            unit="m",
        ),
        Row(
            "ch4mt.length.sim5",
            "path length, Sim 5",
            "L1958",
            365.6,
            "365.6 m",
            "bundled min-threat-sim5",
            Stat("sims", "exact", "solution.length", instance="min-threat-sim5"),
            Tolerance(rel=0.05),
            Verdict.UNSTATED,
            "the agents' coordinates are not published",
            unit="m",
        ),
        _count_row(
            "critical",
            "sim3",
            "metrics.critical_levels",
            "exact",
            3,
            "critical points (2 agents)",
            "Table number, L1822–1857",
        ),
        _count_row(
            "critical",
            "sim4",
            "metrics.critical_levels",
            "exact",
            9,
            "critical points (6 agents)",
            "Table number, L1822–1857",
        ),
        _count_row(
            "critical",
            "sim5",
            "metrics.critical_levels",
            "exact",
            12,
            "critical points (10 agents)",
            "Table number, L1822–1857",
        ),
        _count_row(
            "rounds",
            "sim4",
            "metrics.levels_tried",
            "thesis-viable-bfs",
            3,
            "levels tried by the thesis's search (0, 0.02, 0.08)",
            "Fig. 11",
        ),
        _count_row(
            "rounds",
            "sim5",
            "metrics.levels_tried",
            "thesis-viable-bfs",
            3,
            "levels tried by the thesis's search (0, 0.09, 0.10)",
            "Fig. 12",
        ),
        _count_row(
            "rounds",
            "sim4-unequal",
            "metrics.levels_tried",
            "thesis-viable-bfs",
            3,
            "levels tried by the thesis's search (0, 0.02, 0.03)",
            "Fig. 13",
        ),
        _count_row(
            "rounds",
            "sim5-unequal",
            "metrics.levels_tried",
            "thesis-viable-bfs",
            3,
            "levels tried by the thesis's search (0, 0.03, 0.05)",
            "Fig. 14",
        ),
        Row(
            "ch4mt.literal-finds",
            "the printed algorithm (undirected BFS, headings checked after) finds a path",
            "Algorithm of §4.7, Figs 8–14",
            1.0,
            "found on every simulation",
            "the seven bundled simulations; method `thesis` as printed",
            Stat("sims", "thesis", "status", stat="share"),
            Tolerance(abs=0.01),
            Verdict.ERRATUM,
            "BFS is not a shortest-path search and checking headings after it rejects viable "
            "paths (erratum 3)",
            link="../../problems/min-threat.md",
        ),
        Row(
            "ch4mt.fuzzy",
            "fuzzy-logic baseline: θ and lengths (0.145 / 0.086 / 0.290; 118.3 / 117.2 / 108.0 m)",
            "Figs 15–16, L1903–1960",
            None,
            "six θ / length pairs",
            "Sims 4 and 5",
            reason="the fuzzy-logic baseline is not implemented in mobopt",
        ),
        Row(
            "ch4mt.graph-sizes",
            "vertex and edge counts of the graph per round (Table number)",
            "Table number, L1822–1857",
            None,
            "10/9, 13/17; 24/26, 26/30, 29/37; 96/121, 118/154, 125/171",
            "the thesis's instances (not published)",
            reason="mobopt does not report the per-round graph sizes, and the instances differ",
        ),
    ),
)


# ---------------------------------------------------------------------------------------------
# chapter 5: unequal clusters with a bus-mounted sink


def _ch5_runs(quick: bool) -> list[dict[str, Any]]:
    count = 100 if quick else 250
    return [
        {
            "problem": "cluster-protocol",
            "name": "layouts",
            "generate": {
                "count": count,
                "layout": ["uniform", "non-uniform"],
                "seeds": _seeds(quick, 10),
            },
            "methods": ["corrected", "thesis", "masp", "mobicluster"],
            "time_limit": 600.0,
        },
        {
            "problem": "cluster-protocol",
            "name": "r0",
            "generate": {
                "count": count,
                "R0": [10.0, 30.0, 50.0] if quick else [10.0, 20.0, 30.0, 40.0, 50.0],
                "alpha": 0.4,
                "seeds": _seeds(quick, 3),
            },
            "methods": ["corrected"],
            "time_limit": 600.0,
        },
        {
            "problem": "cluster-protocol",
            "name": "alpha",
            "generate": {
                "count": count,
                "alpha": [0.2, 0.6] if quick else [0.2, 0.3, 0.4, 0.5, 0.6],
                "R0": 30.0,
                "seeds": _seeds(quick, 3),
            },
            "methods": ["corrected"],
            "time_limit": 600.0,
        },
    ]


_CH5_SET = (
    "250 nodes in 100 × 100 m, bus route on the bottom edge (the thesis does not give it), "
    "α = 0.4, R0 = 30 m"
)


def _fnd(method: str, layout: str) -> Stat:
    return Stat("layouts", method, "metrics.fnd", where={"layout": layout})


CH5 = Chapter(
    key="ch5",
    title="Chapter 5: unequal-cluster routing with a bus-mounted sink",
    setting="Table parameter (L2235–2256): 100 × 100 m, 250 nodes, 4000/400 bit, 1 J, β = 0.1, "
    "γ = 2, k = 30, α ∈ [0.2, 0.6], R0 ∈ [10, 50], ranges 30 m, 100 runs. The bus route is not given.",
    runs=_ch5_runs,
    rows=(
        Row(
            "ch5.mobicluster.uniform",
            "MobiCluster FND, uniform network",
            "§5.5, L2325",
            960.0,
            "960 rounds",
            _CH5_SET,
            _fnd("mobicluster", "uniform"),
            Tolerance(rel=0.1),
            needs=("mobicluster",),
        ),
        Row(
            "ch5.mobicluster.nonuniform",
            "MobiCluster FND, non-uniform network",
            "§5.5, L2325",
            740.0,
            "740 rounds",
            _CH5_SET,
            _fnd("mobicluster", "non-uniform"),
            Tolerance(rel=0.1),
            needs=("mobicluster",),
        ),
        Row(
            "ch5.ours-vs-masp",
            "ours lives longest, MASP worst (FND ratio ours / MASP, uniform)",
            "§5.5, L2325",
            None,
            "ordering",
            _CH5_SET,
            Ratio(_fnd("corrected", "uniform"), _fnd("masp", "uniform")),
            expect="> 1",
            needs=("masp",),
        ),
        Row(
            "ch5.ours-vs-mobicluster",
            "ours outlives MobiCluster (FND ratio, non-uniform)",
            "§5.5, L2325",
            None,
            "ordering",
            _CH5_SET,
            Ratio(_fnd("corrected", "non-uniform"), _fnd("mobicluster", "non-uniform")),
            expect="> 1",
            needs=("mobicluster",),
        ),
        Row(
            "ch5.similar.corrected",
            "ours has a similar FND in both scenarios (non-uniform / uniform)",
            "§5.5, L2325",
            1.0,
            "similar",
            _CH5_SET + "; the protocol with the errata fixed",
            Ratio(_fnd("corrected", "non-uniform"), _fnd("corrected", "uniform")),
            Tolerance(rel=0.1),
            reason="",
        ),
        Row(
            "ch5.similar.literal",
            "the same, protocol as printed",
            "§5.5, L2325",
            1.0,
            "similar",
            _CH5_SET + "; the protocol as printed",
            Ratio(_fnd("thesis", "non-uniform"), _fnd("thesis", "uniform")),
            Tolerance(rel=0.1),
            Verdict.ERRATUM,
            "the printed cover range leaves the dense part's heads overloaded (erratum 1)",
            link="../../problems/cluster-protocol.md",
        ),
        Row(
            "ch5.clusters.r0",
            "number of clusters falls with R0",
            "Figs, L2269–2286",
            None,
            "trend",
            _CH5_SET.replace(", R0 = 30 m", "") + "; R0 swept",
            Series("r0", "corrected", "R0", "metrics.mean_clusters", trend="decreasing"),
            figure="R0 (m)",
        ),
        Row(
            "ch5.clusters.alpha",
            "number of clusters rises with α",
            "Figs, L2269–2286",
            None,
            "trend",
            _CH5_SET.replace("α = 0.4, ", "") + "; α swept",
            Series("alpha", "corrected", "alpha", "metrics.mean_clusters", trend="increasing"),
            figure="α",
        ),
        Row(
            "ch5.fnd.r0",
            "FND tends to increase with R0",
            "L2288",
            None,
            "trend",
            _CH5_SET.replace(", R0 = 30 m", "") + "; R0 swept",
            Series("r0", "corrected", "R0", "metrics.fnd", trend="increasing"),
            otherwise=Verdict.UNSTATED,
            reason="the FND depends on the bus route and hop depth, which the thesis does not give",
            figure="R0 (m)",
        ),
    ),
)


# ---------------------------------------------------------------------------------------------
# chapter 6: cluster radius for compressive collection


def _ch6_runs(quick: bool) -> list[dict[str, Any]]:
    return [
        {
            "problem": "cluster-radius",
            "name": "radius",
            "generate": {"nodes": [200, 800] if quick else [200, 400, 600, 800], "seeds": [1]},
            "methods": ["exact"],
            "time_limit": 60.0,
        }
    ]


CH6 = Chapter(
    key="ch6",
    title="Chapter 6: cluster-based compressive collection",
    setting="L2633–2636: 20 × 10 field, sink on the long edge, T = 20, N = 200–800, M = 40, "
    "R0 = 1, P = 1; 30 networks per N.",
    runs=_ch6_runs,
    rows=(
        Row(
            "ch6.rstar",
            "optimal cluster radius R* against N",
            "eq. energy_cluster L2557, Fig. CH_number (blank)",
            None,
            "no value printed",
            "the continuous energy model, N = 200–800",
            Series("radius", "exact", "nodes", "solution.radius", trend="decreasing"),
            reason="the thesis prints no R*: the values are mobopt's evaluation of its formula",
            figure="nodes N",
        ),
        Row(
            "ch6.energy.model",
            "energy per node of the analytic model falls with N",
            "L2677",
            None,
            "trend",
            "the continuous energy model at R*, N = 200–800",
            Series("radius", "exact", "nodes", "metrics.energy_per_node", trend="decreasing"),
            figure="nodes N",
        ),
        Row(
            "ch6.lifetime.mobicluster",
            "I2's lifetime ≈ 1.2× MobiCluster's",
            "L2399, L2698, L2702",
            1.2,
            "≈ 1.2×",
            "N = 200–800, initial energy ≈ 5000 units",
            needs=("mobicluster",),
            reason="the ch. 6 lifetime is a `mobopt simulate cluster-radius` experiment, not a "
            "bench run yet",
        ),
        Row(
            "ch6.lifetime.masp",
            "I2's lifetime ≈ 2× MASP's",
            "L2399, L2698, L2702",
            2.0,
            "≈ 2×",
            "as above",
            needs=("masp",),
            reason="as above",
        ),
        Row(
            "ch6.i1i2",
            "CH numbers of I1 and I2 close to C*; I2's AHD below I1's",
            "L2649",
            None,
            "trend",
            "N = 200 / 400 / 800, 30 networks",
            reason="I1 and I2 run in `mobopt simulate cluster-radius`, not as bench methods",
        ),
    ),
)


# ---------------------------------------------------------------------------------------------
# chapter 7: target bus stops


def _ch7_runs(quick: bool) -> list[dict[str, Any]]:
    return [
        {
            "problem": "target-selection",
            "name": "event-a",
            "generate": {"seeds": _seeds(quick, 20, 2)},
            "methods": ["exact", "umdpc", "stash", "stash-bus"],
            "time_limit": 60.0,
        },
        {
            "problem": "target-selection",
            "name": "delta",
            "generate": {
                "delta": [24.0, 72.0, 78.0] if quick else [24.0, 48.0, 72.0, 78.0, 90.0, 102.0],
                "seeds": _seeds(quick, 5),
            },
            "methods": ["exact", "umdpc"],
            "time_limit": 60.0,
        },
        {
            "problem": "target-selection",
            "name": "beta",
            "generate": {
                "beta": [2.0, 2.5] if quick else [1.0, 2.0, 2.5, 3.0],
                "seeds": _seeds(quick, 5),
            },
            "methods": ["umdpc"],
            "time_limit": 60.0,
        },
        {
            "problem": "target-selection",
            "name": "calibration",
            "generate": {
                "delta": [24.0, 90.0] if quick else [24.0, 72.0, 78.0, 90.0],
                "arrival_std": [[10.0, 60.0]] if quick else [[5.0, 15.0], [10.0, 60.0]],
                "stop_mean": [[10.0, 40.0]] if quick else [[10.0, 40.0], [30.0, 60.0]],
                "seeds": _seeds(quick, 2),
            },
            "methods": ["exact", "umdpc"],
            "time_limit": 60.0,
        },
    ]


def _ts_target(label, method, col, thesis, tol, delta, stat="mean"):
    return Target(label, col, thesis, tol, {"delta": delta}, stat=stat, method=method)


_CH7_SEARCH = JointFit(
    "calibration",
    "exact",
    ("arrival_std", "stop_mean"),
    (
        _ts_target("I-UMDPC targets", "exact", "metrics.selected_count", 6.0, Tolerance(0.2), 90.0),
        _ts_target("UMDPC targets", "umdpc", "metrics.selected_count", 9.0, Tolerance(0.2), 90.0),
        _ts_target(
            "UMDPC feasible at 72 s", "umdpc", "status", 0.0, Tolerance(abs=0.25), 72.0, "share"
        ),
        _ts_target(
            "UMDPC feasible at 78 s", "umdpc", "status", 1.0, Tolerance(abs=0.25), 78.0, "share"
        ),
        _ts_target(
            "I-UMDPC feasible at 24 s", "exact", "status", 1.0, Tolerance(abs=0.25), 24.0, "share"
        ),
    ),
)


_CH7_SET = (
    "400 sensors, 37 stops on 5 lines (headways 10 / 6 / 13 / 8 / 15 min), Δ = 90 s, α = 0.997, "
    "β = 1 s; mobopt's synthetic layout and timetables"
)
_CH7_UNSTATED = (
    "the arrival and stop-time distributions are not given (L2893); row ch7.calibration "
    "searches them"
)


def _share(run: str, method: str, **where: float) -> Stat:
    return Stat(run, method, "status", stat="share", where=where)


CH7 = Chapter(
    key="ch7",
    title="Chapter 7: target bus-stop selection",
    setting="L2893–2897: 400 sensors, eastern suburbs of Sydney, 37 stops on 5 lines (headways "
    "10, 6, 13, 8, 15 min), Gaussian arrival and stop times (parameters not given), Δ = 1.5 min, "
    "α = 0.997, β = 1 s.",
    runs=_ch7_runs,
    rows=(
        Row(
            "ch7.targets.iumdpc",
            "Event A: I-UMDPC targets",
            "§7.5, L2897",
            6.0,
            "6",
            _CH7_SET,
            Stat("event-a", "exact", "metrics.selected_count"),
            Tolerance(rel=0.2),
            Verdict.UNSTATED,
            _CH7_UNSTATED,
        ),
        Row(
            "ch7.targets.umdpc",
            "Event A: UMDPC targets",
            "§7.5, L2897",
            9.0,
            "9",
            _CH7_SET,
            Stat("event-a", "umdpc", "metrics.selected_count"),
            Tolerance(rel=0.2),
            Verdict.UNSTATED,
            _CH7_UNSTATED,
        ),
        Row(
            "ch7.targets.stash-bus",
            "Event A: Stash targets (one stop per bus, as the thesis uses it)",
            "§7.5, L2897; L3053",
            15.0,
            "15",
            _CH7_SET + "; Stash with one stop per bus",
            Stat("event-a", "stash-bus", "metrics.selected_count", status=ANY_SELECTION),
            Tolerance(rel=0.2),
            Verdict.UNSTATED,
            _CH7_UNSTATED + "; the number of buses in service depends on the timetable",
            needs=("stash-bus",),
        ),
        Row(
            "ch7.targets.stash-line",
            "Event A: Stash targets, per-line variant (not the thesis's rule)",
            "§7.5, L2897",
            15.0,
            "15",
            _CH7_SET + "; mobopt's `stash`: the cheapest stop per line",
            Stat("event-a", "stash", "metrics.selected_count", status=ANY_SELECTION),
            Tolerance(rel=0.2),
            Verdict.DIFFERS,
            "one stop per line gives 5 by definition; the thesis takes one per bus",
        ),
        Row(
            "ch7.umdpc.delta72",
            "UMDPC infeasible for Δ ≤ 1.2 min (share of seeds feasible at 72 s)",
            "L2924",
            0.0,
            "infeasible (all 37 stops)",
            _CH7_SET.replace("Δ = 90 s", "Δ = 72 s"),
            _share("delta", "umdpc", delta=72.0),
            Tolerance(abs=0.1),
            Verdict.UNSTATED,
            _CH7_UNSTATED,
        ),
        Row(
            "ch7.umdpc.delta78",
            "UMDPC feasible from Δ = 1.3 min (share feasible at 78 s)",
            "L2924",
            1.0,
            "feasible",
            _CH7_SET.replace("Δ = 90 s", "Δ = 78 s"),
            _share("delta", "umdpc", delta=78.0),
            Tolerance(abs=0.1),
            Verdict.UNSTATED,
            _CH7_UNSTATED,
        ),
        Row(
            "ch7.iumdpc.delta24",
            "I-UMDPC works down to Δ = 0.4 min (share feasible at 24 s)",
            "L2924",
            1.0,
            "feasible",
            _CH7_SET.replace("Δ = 90 s", "Δ = 24 s"),
            _share("delta", "exact", delta=24.0),
            Tolerance(abs=0.1),
            Verdict.UNSTATED,
            _CH7_UNSTATED,
        ),
        Row(
            "ch7.targets.delta",
            "targets fall with Δ (I-UMDPC)",
            "L2924, L2957",
            None,
            "trend",
            _CH7_SET.replace("Δ = 90 s", "Δ swept"),
            Series("delta", "exact", "delta", "metrics.selected_count", trend="decreasing"),
            figure="Δ (s)",
        ),
        Row(
            "ch7.umdpc.beta",
            "UMDPC infeasible for β > 2.25 s (share feasible at 2.5 s)",
            "L2996",
            0.0,
            "infeasible",
            _CH7_SET.replace("β = 1 s", "β = 2.5 s"),
            _share("beta", "umdpc", beta=2.5),
            Tolerance(abs=0.1),
            Verdict.UNSTATED,
            _CH7_UNSTATED,
        ),
        Row(
            "ch7.calibration",
            "one setting of the arrival and stop-time spreads meeting the printed counts and "
            "thresholds at once",
            "L2893–2924",
            None,
            "6 / 9 targets; UMDPC infeasible at 72 s, feasible at 78 s; I-UMDPC feasible at 24 s",
            _CH7_SET + "; arrival σ range × stop-mean range searched",
            _CH7_SEARCH,
            otherwise=Verdict.DIFFERS,
            reason="no searched spread fits (the layout and timetable are mobopt's)",
        ),
        Row(
            "ch7.energy.stash",
            "Stash spends more energy than I-UMDPC (energy ratio Stash / I-UMDPC)",
            "L2924",
            None,
            "ordering",
            _CH7_SET + "; Stash one stop per bus",
            Ratio(
                Stat("event-a", "stash-bus", "objective", status=ANY_SELECTION),
                Stat("event-a", "exact", "objective"),
            ),
            expect="> 1",
            needs=("stash-bus",),
        ),
        Row(
            "ch7.energy.stash-line",
            "the same with the per-line Stash",
            "L2924",
            None,
            "ordering",
            _CH7_SET + "; mobopt's per-line `stash`",
            Ratio(
                Stat("event-a", "stash", "objective", status=ANY_SELECTION),
                Stat("event-a", "exact", "objective"),
            ),
            expect="> 1",
            reason="five stops cost less than I-UMDPC's selection; route-construction energy "
            "(query / reply) is not counted",
        ),
        Row(
            "ch7.rpu",
            "pick-up ratio: I-UMDPC ≥ 1.2× UMDPC and ≈ 2× Stash",
            "L3025",
            None,
            "≥ 1.2× / ≈ 2×",
            _CH7_SET,
            reason="the pick-up ratio is measured by `mobopt simulate`; the sweep is not a bench "
            "run yet",
        ),
        Row(
            "ch7.testbed",
            "testbed: 42 S / 16 B / 8 M nodes, Stash always 8, I-UMDPC best in 93 %",
            "L3028–3053",
            None,
            "93 %",
            "the thesis's testbed",
            reason="the testbed data are not published",
        ),
    ),
)


# ---------------------------------------------------------------------------------------------
# chapter 8: drones


WEEKDAY = {"total_ue": 350.0, "hotspots": 5, "spread": 60.0}
WEEKEND = {"total_ue": 210.0, "hotspots": 3, "spread": 120.0}  # fewer, wider hotspots: sparser


def _ch8_runs(quick: bool) -> list[dict[str, Any]]:
    graph = {
        "family": "street",
        "graph": "campolide",
        "window_width": 1059.0,
        "window_height": 721.0,
    }
    gammas = [0.9, 0.98] if quick else [0.9, 0.92, 0.94, 0.96, 0.98]
    seeds = _seeds(quick, 5)
    return [
        {
            "problem": "mindd",
            "name": "gamma",
            "generate": {**graph, **WEEKDAY, "gamma": gammas, "seeds": seeds},
            "methods": ["exact"],
            "time_limit": 60.0,
        },
        {
            "problem": "mindd",
            "name": "gamma-weekend",
            "generate": {**graph, **WEEKEND, "gamma": gammas, "seeds": seeds},
            "methods": ["exact"],
            "time_limit": 60.0,
        },
        {
            "problem": "ekdd",
            "name": "speed",
            "generate": {
                **graph,
                **WEEKDAY,
                "k": 8,
                "recharge": "corners",
                "speed": [4.0, 8.0] if quick else [4.0, 5.0, 6.0, 7.0, 8.0],
                "seeds": seeds,
            },
            "methods": ["exact"],
            "time_limit": 60.0,
        },
        {
            "problem": "kdd",
            "name": "kdd4",
            "generate": {**graph, **WEEKDAY, "k": 4, "seeds": seeds},
            "methods": ["exact"],
            "time_limit": 60.0,
        },
        {
            "problem": "kdd",
            "name": "kdd4-weekend",
            "generate": {**graph, **WEEKEND, "k": 4, "seeds": seeds},
            "methods": ["exact"],
            "time_limit": 60.0,
        },
    ]


_CH8_SET = (
    "Campolide street graph clipped to a centred 1059 × 721 m window (the thesis's district size; "
    "119 street points), synthetic UEs: weekday 350 in 5 hotspots (σ = 60 m), thesis radio "
    "defaults, β = g_max"
)
_CH8_WEEKEND = "weekend 210 UEs in 3 wider hotspots (σ = 120 m), a sparser day, not a scaled copy"
_CH8_PRIVATE = "the thesis's UEs (Momo check-ins) are private; mobopt's are synthetic"


CH8 = Chapter(
    key="ch8",
    title="Chapter 8: drone deployment (SDD, kDD, EkDD, MinDD)",
    setting="Table table_parameter (L3514–3543): NLoS A = 145.4, B = 37.5, P_tx = 20 dBm, "
    "N0 = −104 dBm, h = 50 m, α = 15 dB, γ ∈ [0.90, 0.98], s = 4–8 m/s, W = 100 MHz, "
    "W_max = 2 MHz, h_R = 10 m; Momo check-ins in a 1059 × 721 m district (private); four "
    "recharging poles at the graph's corners; EkDD k = 8 against kDD k = 4 (L3701).",
    runs=_ch8_runs,
    rows=(
        Row(
            "ch8.gmax",
            "coverage radius g_max",
            "L3516",
            95.0,
            "95 m",
            "thesis radio parameters",
            Stat("gamma", "exact", "metrics.coverage_radius_m", status=SOLVED),
            Tolerance(abs=0.5),
            unit="m",
        ),
        Row(
            "ch8.groups",
            "p = q gives n ≥ k/2: the drones form 2 groups",
            "L3699",
            2.0,
            "2 groups",
            "λ_S / λ_F / λ_R = 45 / 5 / 50 %, k = 8",
            Stat("speed", "exact", "metrics.recharge_groups"),
            Tolerance(abs=0.0),
        ),
        Row(
            "ch8.mindd.drones",
            "MinDD: drones rise with γ",
            "L3744",
            None,
            "trend",
            _CH8_SET + "; γ = 0.90–0.98",
            Series("gamma", "exact", "gamma", "objective", trend="increasing"),
            figure="γ",
        ),
        Row(
            "ch8.mindd.ue-per-drone",
            "MinDD: UEs per drone fall with γ",
            "L3746",
            None,
            "trend",
            _CH8_SET + "; γ = 0.90–0.98",
            Series("gamma", "exact", "gamma", "metrics.ue_per_drone", trend="decreasing"),
            figure="γ",
        ),
        Row(
            "ch8.mindd.capacity",
            "MinDD: capacity per km² rises with γ",
            "L3748",
            None,
            "trend",
            _CH8_SET + "; γ = 0.90–0.98",
            Series("gamma", "exact", "gamma", "metrics.capacity_mbps_per_km2", trend="increasing"),
            otherwise=Verdict.UNSTATED,
            reason=_CH8_PRIVATE,
            figure="γ",
        ),
        Row(
            "ch8.ekdd.flat",
            "EkDD (k = 8): served ratio rises with s and is flat from s = 6 m/s",
            "L3701",
            None,
            "flat from 6 m/s",
            _CH8_SET + "; four recharging poles at the corners, s = 4–8 m/s",
            Series(
                "speed", "exact", "speed", "metrics.served_ratio", trend="flat-from:6", slack=0.05
            ),
            otherwise=Verdict.UNSTATED,
            reason="on the clipped graph the served ratio barely moves with s; " + _CH8_PRIVATE,
            figure="speed s (m/s)",
        ),
        Row(
            "ch8.ekdd.inf",
            "EkDD (k = 8) at s = 8 m/s reaches kDD (k = 4, 'Inf')",
            "L3701",
            1.0,
            "equal ('Inf')",
            _CH8_SET + "; EkDD k = 8 at s = 8 m/s against kDD k = 4",
            Ratio(
                Stat("speed", "exact", "metrics.served_ratio", where={"speed": 8.0}),
                Stat("kdd4", "exact", "metrics.served_ratio"),
            ),
            Tolerance(rel=0.05),
            Verdict.UNSTATED,
            "mobopt's EkDD served ratio counts the UEs in reach of all k = 8 sites (both "
            "groups); the thesis says 4 serve at a time and not how its ratio counts the groups",
        ),
        Row(
            "ch8.ekdd.gr",
            "recharge radius g_R against s",
            "formula L3267 (no values printed)",
            None,
            "formula only",
            "T_slot = 3600 s, h_R = 10 m, h = 50 m",
            Series("speed", "exact", "speed", "metrics.g_r_m", trend="increasing"),
            reason="the thesis prints the formula g_R = ½ s λ_F + h_R − h only, without the slot "
            "length; the values are mobopt's",
            unit="m",
            figure="speed s (m/s)",
        ),
        Row(
            "ch8.weekend.served",
            "kDD: served UE ratio on weekdays similar to weekends (weekend / weekday)",
            "L3694",
            1.0,
            "similar",
            _CH8_SET + "; k = 4; " + _CH8_WEEKEND,
            Ratio(
                Stat("kdd4-weekend", "exact", "metrics.served_ratio"),
                Stat("kdd4", "exact", "metrics.served_ratio"),
            ),
            Tolerance(rel=0.1),
            Verdict.UNSTATED,
            _CH8_PRIVATE,
        ),
        Row(
            "ch8.weekend.se",
            "kDD: weekday spectral efficiency ≈ 10 % below the weekend's",
            "L3694",
            -0.10,
            "≈ −10 %",
            _CH8_SET + "; k = 4; " + _CH8_WEEKEND,
            Ratio(
                Stat("kdd4", "exact", "metrics.avg_spectral_efficiency"),
                Stat("kdd4-weekend", "exact", "metrics.avg_spectral_efficiency"),
                minus_one=True,
            ),
            Tolerance(abs=0.05),
            Verdict.UNSTATED,
            _CH8_PRIVATE,
        ),
        Row(
            "ch8.weekend.drones",
            "MinDD: fewer drones on weekends (weekend / weekday at γ = 0.9)",
            "L3744",
            None,
            "fewer",
            _CH8_SET + "; " + _CH8_WEEKEND,
            Ratio(
                Stat("gamma-weekend", "exact", "objective", where={"gamma": 0.9}),
                Stat("gamma", "exact", "objective", where={"gamma": 0.9}),
            ),
            expect="< 1",
        ),
        Row(
            "ch8.weekend.ue-per-drone",
            "MinDD: more UEs per drone on weekdays (weekday / weekend at γ = 0.9)",
            "L3746",
            None,
            "higher on weekdays",
            _CH8_SET + "; " + _CH8_WEEKEND,
            Ratio(
                Stat("gamma", "exact", "metrics.ue_per_drone", where={"gamma": 0.9}),
                Stat("gamma-weekend", "exact", "metrics.ue_per_drone", where={"gamma": 0.9}),
            ),
            expect="> 1",
        ),
        Row(
            "ch8.weekend.capacity",
            "MinDD: weekday capacity above the weekend's (weekday / weekend at γ = 0.9)",
            "L3748",
            None,
            "larger on weekdays",
            _CH8_SET + "; " + _CH8_WEEKEND,
            Ratio(
                Stat("gamma", "exact", "metrics.capacity_mbps_per_km2", where={"gamma": 0.9}),
                Stat(
                    "gamma-weekend", "exact", "metrics.capacity_mbps_per_km2", where={"gamma": 0.9}
                ),
            ),
            expect="> 1",
        ),
        Row(
            "ch8.approach1",
            "SDD ≈ Approach 1 (MINLP); > 70 % of Approach 1's sites off-street",
            "L3627–3629",
            None,
            "> 70 %",
            "SDD",
            reason="Approach 1 (the MINLP) is not implemented",
        ),
    ),
)

CHAPTERS: dict[str, Chapter] = {c.key: c for c in (CH3, CH4, CH4MT, CH5, CH6, CH7, CH8)}


def chapter(name: str) -> Chapter:
    """A chapter by key (``ch7``), number (``7``) or ``4-threat``."""
    key = name.lower()
    if not key.startswith("ch"):
        key = "ch" + key
    if key not in CHAPTERS:
        from mobopt.core.errors import InstanceError

        raise InstanceError(
            f"unknown chapter {name!r}; chapters: {', '.join(CHAPTERS)}", "CHAPTER", None
        )
    return CHAPTERS[key]
