"""l1-recovery: instance data, measurement model, evaluator, bad input, CLI (unit tier)."""

import json
import math

import numpy as np
import pytest

from mobopt.core.errors import InstanceError
from mobopt.instances.l1_recovery import (
    RHO_W_TABLE,
    basis_matrix,
    certificate_bound,
    evaluate_l1_recovery,
    haar_basis,
    measurement_matrix,
    node_column,
    read_readings_csv,
    weak_threshold,
    write_matrix_csv,
)
from mobopt.problems import instance_from_dict, instance_to_dict, load_instance
from shared_data import SHARED_DATA

SHARED = SHARED_DATA / "wsn_readings"


def synthetic(**kw):
    doc = {
        "problem": "l1-recovery",
        "nodes": 64,
        "measurements": 32,
        "seed": 5,
        "signal": {"sparsity": 4, "slots": 3},
    }
    sig = kw.pop("signal", {})
    doc["signal"].update(sig)
    doc.update(kw)
    return instance_from_dict(doc)


@pytest.mark.unit
def test_weak_threshold_reproduces_problems_table():
    for delta, rho in RHO_W_TABLE.items():
        assert weak_threshold(delta) == pytest.approx(rho, abs=6e-5), delta
    # monotone in delta and 1 at full sampling
    vals = [weak_threshold(d) for d in np.linspace(0.05, 0.95, 19)]
    assert all(b > a for a, b in zip(vals, vals[1:]))
    assert weak_threshold(1.0) == 1.0


@pytest.mark.unit
@pytest.mark.parametrize("name", ["dct", "haar", "identity"])
@pytest.mark.parametrize("n", [7, 50, 64])
def test_bases_are_orthonormal(name, n):
    psi = basis_matrix(name, n)
    assert psi.shape == (n, n)
    assert np.allclose(psi.T @ psi, np.eye(n), atol=1e-12)


@pytest.mark.unit
def test_haar_is_the_standard_wavelet_for_powers_of_two():
    psi = haar_basis(8)
    assert np.allclose(psi[:, 0], 1 / math.sqrt(8))
    assert np.allclose(psi[:, 1], np.r_[np.ones(4), -np.ones(4)] / math.sqrt(8))
    assert np.allclose(psi[:, 2], np.r_[np.ones(2), -np.ones(2), np.zeros(4)] / 2)
    assert np.allclose(psi[:, 7], np.r_[np.zeros(6), 1, -1] / math.sqrt(2))
    # every atom except the constant has zero mean (a wavelet)
    assert np.allclose(haar_basis(50)[:, 1:].sum(axis=0), 0, atol=1e-12)


@pytest.mark.unit
def test_phi_column_is_generated_from_the_node_id_alone():
    ids = [3, 17, 42, 1000]
    phi = measurement_matrix(ids, 20, "gaussian", matrix_seed=9)
    for j, nid in enumerate(ids):
        assert np.array_equal(phi[:, j], node_column(nid, 20, "gaussian", 9))
    # adding measurements keeps the earlier rows (a node can be asked for more)
    assert np.allclose(
        node_column(17, 30, "gaussian", 9)[:20] * math.sqrt(30) / math.sqrt(20), phi[:, 1]
    )
    assert not np.allclose(node_column(17, 20, "gaussian", 10), phi[:, 1])  # network key matters
    rad = measurement_matrix(range(1, 301), 40, "rademacher")
    assert set(np.unique(np.round(rad * math.sqrt(40), 12))) == {-1.0, 1.0}
    gau = measurement_matrix(range(1, 301), 40, "gaussian")
    assert np.mean(np.sum(gau**2, axis=0)) == pytest.approx(
        1.0, abs=0.05
    )  # columns of unit norm on average
    assert abs(gau.mean()) < 0.01


@pytest.mark.unit
def test_cluster_sum_equals_phi_x():
    inst = synthetic(nodes=60, measurements=24, clusters=7, signal={"slots": 5})
    parts = inst.cluster_measurements()
    assert len(parts) == 7
    labels = inst.cluster_labels
    assert sorted(np.bincount(labels)) in ([8, 8, 8, 9, 9, 9, 9],)
    for c in range(7):
        members = np.flatnonzero(labels == c)
        local = measurement_matrix(
            [inst.node_ids[j] for j in members], 24, inst.matrix, inst.matrix_seed
        )
        assert np.array_equal(local, inst.phi[:, members])  # heads regenerate their block of Phi
        assert np.allclose(parts[c], inst.phi[:, members] @ inst.signal[members])
    assert np.allclose(inst.measurements_matrix, inst.phi @ inst.signal, rtol=0, atol=1e-12)
    assert np.allclose(sum(parts), inst.phi @ inst.signal, atol=1e-12)


@pytest.mark.unit
def test_noise_and_epsilon():
    inst = synthetic(noise=0.05, measurements=50)
    w = inst.measurements_matrix - inst.phi @ inst.signal
    assert np.allclose(w, inst.noise_matrix)
    assert inst.epsilon == pytest.approx(0.05 * math.sqrt(50 + 2 * math.sqrt(100)))
    assert synthetic(noise=0.05, epsilon=0.3).epsilon == 0.3
    assert synthetic().epsilon == 0.0


@pytest.mark.unit
def test_centering_and_two_dimensional_basis():
    inst = load_instance("l1-intel-temperature-2d")
    x = inst.signal
    assert x.shape == (50, 240)
    mu = x.mean(axis=0)
    assert np.allclose(inst.slot_means, mu)
    s = inst.true_coefficients
    assert np.allclose(inst.reconstruct(s), x)
    # the column problems see (Y - Phi 1 mu^T) Psi_time = A S
    assert np.allclose(inst.recovery_data, inst.sensing @ s, atol=1e-9)
    assert np.allclose(inst.recovery_data, inst.phi @ (x - mu) @ inst.psi_time, atol=1e-9)


@pytest.mark.unit
def test_yaml_round_trip(tmp_path):
    for inst in (
        synthetic(
            noise=0.01,
            clusters=3,
            time_basis="haar",
            basis="haar",
            matrix="rademacher",
            signal={"amplitudes": "sign"},
        ),
        load_instance("l1-intel-temperature"),
    ):
        doc = instance_to_dict(inst)
        back = instance_from_dict(doc, base_dir=tmp_path)
        assert instance_to_dict(back) == doc
        assert np.array_equal(back.signal, inst.signal)
        assert np.array_equal(back.measurements_matrix, inst.measurements_matrix)


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.mark.unit
def test_bad_input_names_the_field(tmp_path):
    with pytest.raises(InstanceError, match=r"field 'measurements'.*M <= N"):
        synthetic(measurements=65)
    _write(tmp_path, "bad.csv", "1.0,2.0,3.0\n4.0,abc,6.0\n")
    _write(tmp_path, "nan.csv", "1.0,2.0\nnan,4.0\n")
    _write(tmp_path, "ragged.csv", "1.0,2.0\n3.0\n")
    base = {"problem": "l1-recovery", "measurements": 1}
    with pytest.raises(
        InstanceError, match=r"field 'readings'.*line 2, column 2: 'abc' is not a number"
    ):
        instance_from_dict({**base, "readings": "bad.csv"}, base_dir=tmp_path)
    with pytest.raises(
        InstanceError, match=r"field 'readings'.*line 2, column 1: 'nan' is not finite"
    ):
        instance_from_dict({**base, "readings": "nan.csv"}, base_dir=tmp_path)
    with pytest.raises(InstanceError, match=r"field 'readings'.*1 columns, expected 2"):
        instance_from_dict({**base, "readings": "ragged.csv"}, base_dir=tmp_path)
    with pytest.raises(InstanceError, match=r"field 'readings'.*not found"):
        instance_from_dict({**base, "readings": "missing.csv"}, base_dir=tmp_path)
    with pytest.raises(InstanceError, match="exactly one of"):
        instance_from_dict(
            {**base, "nodes": 4, "readings": "nan.csv", "signal": {"sparsity": 1}},
            base_dir=tmp_path,
        )
    with pytest.raises(InstanceError, match=r"field 'basis'.*did you mean 'haar'"):
        synthetic(basis="haarr")
    with pytest.raises(InstanceError, match=r"field 'signal.sparsity'"):
        synthetic(signal={"sparsity": 65})
    with pytest.raises(InstanceError, match=r"field 'noise'"):
        synthetic(noise=-1)
    with pytest.raises(InstanceError, match=r"field 'measuremnts'.*did you mean 'measurements'"):
        instance_from_dict(
            {
                "problem": "l1-recovery",
                "nodes": 8,
                "measurements": 4,
                "measuremnts": 3,
                "signal": {"sparsity": 1},
            }
        )


@pytest.mark.unit
@pytest.mark.parametrize("case", ["m_gt_n", "non_numeric", "nan"])
def test_cli_bad_input_exits_2_without_output(tmp_path, capsys, case):
    from mobopt.cli import main

    csv = {"non_numeric": "1,2\n3,x\n", "nan": "1,2\n3,NaN\n"}.get(case, "1,2\n3,4\n")
    _write(tmp_path, "r.csv", csv)
    m = 3 if case == "m_gt_n" else 1
    _write(tmp_path, "inst.yaml", f"problem: l1-recovery\nreadings: r.csv\nmeasurements: {m}\n")
    out = tmp_path / "out.json"
    rc = main(["solve", str(tmp_path / "inst.yaml"), "--json", str(out)])
    err = capsys.readouterr().err.strip()
    assert rc == 2
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert "inst.yaml" in err and ("measurements" in err if case == "m_gt_n" else "readings" in err)
    assert not out.exists()
    assert not list(tmp_path.glob("*.csv.*")) and sorted(p.name for p in tmp_path.iterdir()) == [
        "inst.yaml",
        "r.csv",
    ]


@pytest.mark.unit
def test_evaluator_judges_the_file(tmp_path):
    inst = synthetic()
    path = tmp_path / "x.csv"
    write_matrix_csv(path, inst.signal)
    ev = evaluate_l1_recovery(inst, {"recovered_file": str(path)})
    assert ev.feasible and ev.violations == ()
    assert ev.objective == pytest.approx(np.abs(inst.true_coefficients).sum(), rel=1e-12)
    assert ev.metrics["relative_error"] < 1e-12 and ev.metrics["support_recall"] == 1.0
    assert ev.metrics["columns_recovered"] == 1.0
    # a perturbed reading no longer matches the measurements
    bad = inst.signal.copy()
    bad[3, 1] += 1e-3
    write_matrix_csv(path, bad)
    ev = evaluate_l1_recovery(inst, {"recovered_file": str(path)})
    assert not ev.feasible and "measurement residual" in ev.violations[0]
    # a claim that does not match is caught, and so are wrong shapes and missing files
    write_matrix_csv(path, inst.signal)
    ev = evaluate_l1_recovery(inst, {"recovered_file": str(path), "relative_error": 0.5})
    assert not ev.feasible and "claimed relative_error" in ev.violations[0]
    write_matrix_csv(path, inst.signal[:, :2])
    assert not evaluate_l1_recovery(inst, {"recovered_file": str(path)}).feasible
    assert not evaluate_l1_recovery(inst, {"recovered_file": str(tmp_path / "none.csv")}).feasible


@pytest.mark.unit
def test_certificate_bound_is_weak_duality():
    inst = synthetic()
    rng = np.random.default_rng(0)
    z = rng.standard_normal((inst.measurements, inst.slots))
    bound, infeas, per_col = certificate_bound(inst, z)
    assert infeas > 0  # a random z is not dual feasible before scaling
    assert bound <= np.abs(inst.true_coefficients).sum() + 1e-9  # every scaled z bounds the optimum
    assert per_col.shape == (inst.slots,)


@pytest.mark.unit
def test_conic_status_mapping():
    from mobopt.core.results import Status, Stop
    from mobopt.solvers.conic import map_cvxpy_status

    assert map_cvxpy_status("optimal", has_values=True, used_time=0.1, time_limit=None)[:2] == (
        Status.OPTIMAL,
        Stop.CONVERGED,
    )
    st, stop, msg = map_cvxpy_status(
        "optimal_inaccurate", has_values=True, used_time=0.1, time_limit=None
    )
    assert st == Status.FEASIBLE and "inaccurate" in msg
    assert map_cvxpy_status("user_limit", has_values=True, used_time=0.95, time_limit=1.0)[:2] == (
        Status.FEASIBLE,
        Stop.TIME_LIMIT,
    )
    assert map_cvxpy_status("user_limit", has_values=False, used_time=0.01, time_limit=1.0)[:2] == (
        Status.NO_SOLUTION,
        Stop.ITERATION_LIMIT,
    )
    assert (
        map_cvxpy_status("infeasible", has_values=False, used_time=0, time_limit=None)[0]
        == Status.INFEASIBLE
    )
    assert (
        map_cvxpy_status("solver_error", has_values=False, used_time=0, time_limit=None)[0]
        == Status.ERROR
    )


@pytest.mark.unit
def test_shared_readings_and_bundled_copy_agree():
    if not SHARED.exists():
        pytest.skip(f"shared data folder {SHARED} is absent")
    shared = np.hstack(
        [
            read_readings_csv(SHARED / "intelTemperatureTrain.csv"),
            read_readings_csv(SHARED / "intelTemperatureTest.csv"),
        ]
    )
    assert shared.shape == (50, 240)
    assert np.array_equal(load_instance("l1-intel-temperature").signal, shared)


@pytest.mark.unit
def test_generator_document_validates(tmp_path):
    from mobopt.problems import generate

    doc = generate("l1-recovery", seed=4, nodes=40, measurements=20, slots=2)
    inst = instance_from_dict(json.loads(json.dumps(doc)))
    assert inst.sparsity == int(0.5 * weak_threshold(0.5) * 20)
    assert inst.signal.shape == (40, 2)


@pytest.mark.unit
def test_output_paths(tmp_path, monkeypatch):
    from mobopt.solvers.l1_recovery import output_paths

    inst = synthetic(name="my inst")
    rec, dual = output_paths(inst, "bp-highs", tmp_path / "r.csv")
    assert rec == (tmp_path / "r.csv").resolve() and dual.name == "r.dual.csv"
    rec, dual = output_paths(inst, "omp", str(tmp_path) + "/")
    assert rec.parent == tmp_path.resolve() and rec.name == "my_inst.omp.csv"
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("MOBOPT_OUTPUT_DIR", raising=False)
    scratch = output_paths(inst, "omp", None)[
        0
    ]  # nothing asked: a temporary folder, not the working one
    assert scratch.name == "my_inst.omp.csv" and scratch.parent != tmp_path.resolve()
    monkeypatch.setenv("MOBOPT_OUTPUT_DIR", str(tmp_path / "runs"))
    assert output_paths(inst, "omp", None)[0] == (tmp_path / "runs" / "my_inst.omp.csv").resolve()
