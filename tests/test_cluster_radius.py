"""cluster-radius: thesis values, the corrected a4, the exact methods' proofs checked by brute force,
boundary cases, the evaluator, YAML and the CLI."""

import math

import numpy as np
import pytest

from mobopt import api
from mobopt.cli import main as cli_main
from mobopt.core.errors import InstanceError
from mobopt.core.results import Status
from mobopt.instances.cluster_radius import (
    ClusterRadiusInstance,
    evaluate_cluster_radius,
    hop_count,
    inter_energy,
    intra_energy,
    ring_hop_sum,
)
from mobopt.models.cluster_radius import (
    build_cluster_radius_continuous,
    build_cluster_radius_exact_hop,
    build_cluster_radius_lp,
)
from mobopt.problems import instance_from_dict, instance_to_dict
from mobopt.solvers.cluster_radius import (
    cubic_real_roots,
    solve_continuous,
    stationary_points,
)

THESIS = dict(
    length=20.0, width=10.0, tour_time=20.0, measurements=40, hop_range=1.0, hop_power=1.0
)


def thesis(n, model="continuous", **kw):
    return ClusterRadiusInstance(nodes=n, model=model, name=f"t{n}", **{**THESIS, **kw})


def thesis_energy(inst, r):
    """E(R) written out from the thesis's ring model, independently of the package:
    E_intra = T P (pi R0^2 rho h(h+1)(4h-1)/6 - 1) LW / (pi R^2) with h = R/R0 (continuous) or
    ceil(R/R0) (exact-hop), and E_inter = M T P (2LW/(pi R0 R) - 2L/(pi R0))."""
    r = np.asarray(r, dtype=float)
    L, W, R0 = inst.length, inst.width, inst.hop_range
    tp, mtp, rho = (
        inst.tour_time * inst.hop_power,
        inst.measurements * inst.tour_time * inst.hop_power,
        inst.nodes / (inst.length * inst.width),
    )
    h = np.ceil(r / R0 - 1e-12) if inst.model == "exact-hop" else r / R0
    intra = (
        tp * (math.pi * R0**2 * rho * h * (h + 1) * (4 * h - 1) / 6 - 1) * L * W / (math.pi * r**2)
    )
    inter = mtp * (2 * L * W / (math.pi * R0 * r) - 2 * L / (math.pi * R0))
    return intra + inter


def brute_force(inst, points=200001):
    """Minimum of :func:`thesis_energy` on a dense grid that also contains every band end and both
    domain ends."""
    grid = np.linspace(inst.r_min, inst.r_max, points)
    ends = np.arange(1, math.ceil(inst.r_max / inst.hop_range) + 1) * inst.hop_range
    grid = np.unique(np.concatenate([grid, ends[(ends >= inst.r_min) & (ends <= inst.r_max)]]))
    values = thesis_energy(inst, grid)
    i = int(np.argmin(values))
    return grid[i], values[i]


@pytest.mark.unit
@pytest.mark.parametrize("n, r_star", [(200, 6.15), (400, 4.33), (600, 3.52), (800, 3.04)])
def test_thesis_optimal_radius_continuous(n, r_star):
    inst = api.load(f"cluster-radius-n{n}")
    res = api.solve(inst)
    assert res.status == Status.OPTIMAL and res.verified
    assert res.solution["radius"] == pytest.approx(r_star, abs=0.005)
    assert res.bound == pytest.approx(res.objective, rel=1e-12)
    assert res.solution["clusters"] == pytest.approx(200 / (math.pi * res.solution["radius"] ** 2))
    assert res.solution["hops"] == math.ceil(res.solution["radius"])
    # energy split adds up and the optimum beats a dense grid
    assert res.metrics["energy_intra"] + res.metrics["energy_inter"] == pytest.approx(res.objective)
    r_bf, e_bf = brute_force(inst)
    assert res.objective <= e_bf + 1e-9 * e_bf
    assert abs(r_bf - res.solution["radius"]) < 1e-3


@pytest.mark.unit
def test_corrected_a4_and_coefficients_match_the_ring_sums():
    inst = thesis(400)
    m = build_cluster_radius_continuous(inst)
    n, t, p, mm, l_, lw, r0 = 400, 20, 1, 40, 20, 200, 1
    assert m.a1 == pytest.approx(2 * n * t * p / (3 * r0))
    assert m.a2 == pytest.approx(2 * lw * mm * t * p / (math.pi * r0) - n * t * p * r0 / 6)
    assert m.a3 == pytest.approx(-lw * t * p / math.pi)
    assert m.a4 == pytest.approx(n * t * p / 2 - 2 * l_ * mm * t * p / (math.pi * r0))
    # the polynomial equals the physical ring sum with h = R/R0 and the strip-based inter energy
    for r in np.linspace(inst.r_min, inst.r_max, 37):
        phys = intra_energy(inst, r, r / r0) + inter_energy(inst, r)
        assert m.energy(r) == pytest.approx(phys, rel=1e-12)
        assert m.energy_intra(r) == pytest.approx(
            intra_energy(inst, r, r / r0), rel=1e-12, abs=1e-9
        )
    # the printed a4 (thesis) keeps R* and shifts E* by 2L(MTP - 1)/(pi R0)
    lit = thesis(400, model="continuous-thesis")
    r_c, r_t = api.solve(inst), api.solve(lit)
    assert r_t.verified and r_t.solution["radius"] == pytest.approx(
        r_c.solution["radius"], rel=1e-12
    )
    assert r_t.objective - r_c.objective == pytest.approx(
        2 * l_ * (mm * t * p - 1) / (math.pi * r0), rel=1e-9
    )
    assert build_cluster_radius_continuous(lit).a4 == pytest.approx(
        n * t * p / 2 - 2 * l_ / (math.pi * r0)
    )


@pytest.mark.unit
def test_ring_sum_is_the_layer_count():
    for h in range(1, 12):
        assert ring_hop_sum(h) == sum(k * (k * k - (k - 1) ** 2) for k in range(1, h + 1))
    assert (
        hop_count(3 * 0.1, 0.1) == 3 and hop_count(0.30001, 0.1) == 4 and hop_count(0.01, 1.0) == 1
    )


@pytest.mark.unit
def test_closed_form_cubic_roots_match_numpy():
    rng = np.random.default_rng(7)
    seen = set()
    for _ in range(400):
        a, b, c = rng.normal(size=3) * 10.0 ** rng.integers(-3, 4, size=3)
        ours = cubic_real_roots(a, b, c)
        ref = np.roots([a, 0.0, b, c])
        ref = np.sort(ref[np.abs(ref.imag) < 1e-7 * np.maximum(1, np.abs(ref))].real)
        if len(ref) == len(ours):
            seen.add(len(ref))
            assert np.allclose(ours, ref, rtol=1e-7, atol=1e-10)
        for x in ours:  # every returned root is a root
            scale = abs(a) * abs(x) ** 3 + abs(b) * abs(x) + abs(c)
            assert abs(a * x**3 + b * x + c) <= 1e-12 * scale
    assert seen == {1, 3}
    # the thesis stationarity cubic (N = 400): two positive roots, one negative
    m = build_cluster_radius_continuous(thesis(400))
    roots = cubic_real_roots(m.a1, -m.a2, -2 * m.a3)
    assert np.allclose(roots, np.sort(np.roots(m.stationary_cubic).real), rtol=1e-12)
    assert (roots > 0).sum() == 2


@pytest.mark.unit
def test_continuous_structure_local_max_then_min_and_unbounded_below():
    m = build_cluster_radius_continuous(thesis(400))
    r1, r2 = stationary_points(m)
    assert r1 < m.r_min < r2 < m.r_max  # the local maximum lies below the domain
    assert m.derivative(r1 / 2) > 0 > m.derivative((r1 + r2) / 2) and m.derivative(2 * r2) > 0
    assert m.energy(1e-4) < 0  # why a lower end R_min is needed
    opt = solve_continuous(m, 1.0)
    assert {k.split(":")[0] for k, _, _ in opt.candidates} == {"r_min", "r_max", "stationary"}


@pytest.mark.unit
@pytest.mark.parametrize("n", [200, 400, 600, 800])
def test_exact_hop_optimum_is_a_band_end_and_global(n):
    inst = thesis(n, model="exact-hop")
    res = api.solve(inst)
    assert res.status == Status.OPTIMAL and res.verified
    r, h = res.solution["radius"], res.solution["hops"]
    assert r == pytest.approx(h * inst.hop_range, rel=1e-12)  # at a multiple of R0 here
    assert res.metrics["at_multiple_of_hop_range"] is True
    r_bf, e_bf = brute_force(inst)
    assert res.objective <= e_bf * (1 + 1e-12)
    # continuous optimum is a lower bound, and the hop optimum brackets it
    assert res.metrics["continuous_energy"] <= res.objective
    rc = res.metrics["continuous_radius"]
    assert math.floor(rc) <= r <= math.ceil(rc)


@pytest.mark.unit
def test_exact_hop_band_argument_holds():
    for n, r0 in [(400, 1.0), (30, 1.0), (5, 0.5), (3000, 0.7)]:
        inst = thesis(n, model="exact-hop", hop_range=r0)
        model = build_cluster_radius_exact_hop(inst)
        cont = build_cluster_radius_continuous(inst)
        for band in model.bands:
            assert band.k >= -1e-9 * abs(model.k_of[1])  # K_h >= 0 on every band met
            lo = band.lo if band.lo_closed else band.lo + 1e-9 * max(1, band.lo)
            grid = np.linspace(lo, band.hi, 400)
            e = model.energy(grid, hops=band.hops)
            assert np.all(np.diff(e) < 0)  # strictly decreasing in a band
            assert np.all(e >= cont.energy(grid) - 1e-9 * np.abs(e))  # E_hop >= E_cont
            assert (
                model.energy(band.hi, hops=band.hops)
                == pytest.approx(float(cont.energy(band.hi)), rel=1e-12)
                or band.hi == inst.r_max
            )


@pytest.mark.unit
def test_exact_hop_optimum_at_r_max_when_the_partial_band_wins():
    inst = thesis(100, model="exact-hop")  # N < 3M: one cluster is best
    res = api.solve(inst)
    assert res.verified and res.solution["radius"] == pytest.approx(inst.r_max)
    assert res.solution["clusters"] == pytest.approx(1.0)
    assert not res.metrics["at_multiple_of_hop_range"]  # R_max = 7.98 is no multiple of 1
    assert res.objective <= brute_force(inst)[1] * (1 + 1e-12)


@pytest.mark.unit
def test_fractional_hop_range_band_ends_are_exact():
    inst = thesis(400, model="exact-hop", hop_range=0.1)
    res = api.solve(inst)
    assert res.verified
    assert res.solution["radius"] == pytest.approx(res.solution["hops"] * 0.1, rel=1e-12)
    assert res.objective <= brute_force(inst, 100001)[1] * (1 + 1e-12)


@pytest.mark.unit
@pytest.mark.parametrize("model", ["continuous", "exact-hop"])
def test_boundary_one_cluster_and_tiny_networks(model):
    res = api.solve(thesis(100, model=model))
    assert res.solution["radius"] == pytest.approx(math.sqrt(200 / math.pi)) and res.verified
    for n in (1, 2, 3):
        inst = thesis(n, model=model)
        for method in ("exact", "grid", "numeric"):
            r = api.solve(inst, method)
            assert r.verified, (n, method, r.message)
            assert r.solution["clusters"] == pytest.approx(1.0, rel=1e-6)
    one = thesis(1, model=model)
    assert one.r_min == pytest.approx(one.r_max)


@pytest.mark.unit
@pytest.mark.parametrize(
    "name", ["cluster-radius-n400", "cluster-radius-n400-hop", "cluster-radius-n200"]
)
def test_heuristics_never_beat_exact(name):
    inst = api.load(name)
    exact = api.solve(inst)
    for method in ("grid", "numeric"):
        r = api.solve(inst, method)
        assert r.verified and r.bound is None and r.status == Status.FEASIBLE
        assert r.objective >= exact.objective * (1 - 1e-12)
        assert r.approx_gap(exact.objective) < 0.1
    # the local method on the saw-tooth model can stop at a non-global band end
    assert api.solve(inst, "numeric", start_radius=2.5).objective >= exact.objective * (1 - 1e-12)


@pytest.mark.unit
def test_evaluator_checks_every_field():
    inst = thesis(400)
    ok = evaluate_cluster_radius(inst, {"radius": 4.0, "clusters": 200 / (16 * math.pi), "hops": 4})
    assert ok.feasible and ok.objective == pytest.approx(
        float(build_cluster_radius_continuous(inst).energy(4.0))
    )
    assert not evaluate_cluster_radius(inst, {"radius": 9.0}).feasible  # > R_max
    assert not evaluate_cluster_radius(inst, {"radius": 0.2}).feasible  # < R_min
    assert not evaluate_cluster_radius(inst, {"radius": 4.0, "clusters": 4}).feasible
    bad = evaluate_cluster_radius(inst, {"radius": 4.0, "hops": 5})
    assert not bad.feasible and "ring count" in bad.violations[0]
    assert not evaluate_cluster_radius(inst, {}).feasible
    assert not evaluate_cluster_radius(inst, {"radius": "x"}).feasible
    hop = thesis(400, model="exact-hop")
    assert evaluate_cluster_radius(hop, {"radius": 3.5}).metrics["hops"] == 4


@pytest.mark.unit
def test_yaml_round_trip_and_errors_name_the_field():
    inst = api.load("cluster-radius-n400-hop")
    doc = instance_to_dict(inst)
    again = instance_from_dict(doc)
    assert again == inst
    base = {"problem": "cluster-radius", "field": {"length": 20, "width": 10}, "nodes": 40}
    assert instance_from_dict(base).model == "continuous"
    cases = [
        ({"nodes": 0}, "field 'nodes'"),
        ({"model": "exact_hop"}, "did you mean 'exact-hop'"),
        ({"field": {"length": -1, "width": 10}}, "field 'field.length'"),
        ({"field": {"length": 20, "widht": 10}}, "field 'field.width'"),
        ({"measurments": 3}, "did you mean 'measurements'"),
        ({"hop_range": 0}, "field 'hop_range'"),
    ]
    for change, msg in cases:
        with pytest.raises(InstanceError, match=msg.replace("(", r"\(").replace(")", r"\)")):
            instance_from_dict({**base, **change}, file="x.yaml")


@pytest.mark.unit
def test_cli_show_export_generate(tmp_path, capsys):
    assert cli_main(["show", "cluster-radius-n400", "--formulation"]) == 0
    out = capsys.readouterr().out
    assert "build_cluster_radius_continuous" in out and "build_cluster_radius_exact_hop" in out
    assert "a_1R^3 - a_2R - 2a_3" in out and "Erratum" in out
    lp = tmp_path / "x.lp"
    assert cli_main(["export", "cluster-radius-n400", "--lp", str(lp)]) == 2
    assert "no LP/MPS model" in capsys.readouterr().err and not lp.exists()
    with pytest.raises(InstanceError):
        build_cluster_radius_lp(thesis(10))
    out_yaml = tmp_path / "g.yaml"
    assert (
        cli_main(
            [
                "generate",
                "cluster-radius",
                "--seed",
                "3",
                "--nodes",
                "600",
                "--model",
                "exact-hop",
                "-o",
                str(out_yaml),
            ]
        )
        == 0
    )
    g = api.load(str(out_yaml))
    assert g.nodes == 600 and g.model == "exact-hop" and g.seed == 3
    assert (
        cli_main(["generate", "cluster-radius", "--nodes", "0", "-o", str(tmp_path / "bad.yaml")])
        == 2
    )
    assert not (tmp_path / "bad.yaml").exists()


@pytest.mark.unit
def test_cli_compare_and_plot(tmp_path):
    js = tmp_path / "r.json"
    assert cli_main(["compare", "cluster-radius-n400-hop", "--json", str(js)]) == 0
    png = tmp_path / "e.png"
    assert cli_main(["plot", "cluster-radius-n400-hop", "--result", str(js), "-o", str(png)]) == 0
    assert png.stat().st_size > 10000
