"""The model `mobopt export` writes and the model the exact methods solve are the same model.

The exported LP file is read back by HiGHS itself (no Pyomo involved) and solved; its optimum must
equal the optimum of the exact method on the matrix path (highspy arrays assembled with numpy,
not the Pyomo model) on the same bundled instance.
"""

from __future__ import annotations

import pytest

from mobopt import api
from mobopt.core.results import Status
from mobopt.solvers.highs import new_highs

CASES = [
    # instance, method options forcing the matrix path
    ("kdd-grid5", {"backend": "highspy", "reduction": "none"}),
    ("ekdd-grid5", {"backend": "highspy", "reduction": "none"}),
    ("mindd-grid5", {"backend": "highspy"}),
    ("kdd-greedy-trap", {"backend": "highspy", "reduction": "none"}),
    ("cover-scp41", {"backend": "highspy"}),
    ("cover-max-trap", {"backend": "highspy", "reduction": "none"}),
    ("target-selection-small", {"backend": "highspy"}),
    ("atsp-tiny6", {}),  # the exact method is the DFJ cut loop on highspy; export writes MTZ
    ("l1-tiny-dct", {}),  # bp-highs solves column by column on one highspy model
]


@pytest.mark.solver
@pytest.mark.parametrize("name,options", CASES, ids=[c[0] for c in CASES])
def test_exported_model_has_the_optimum_of_the_solved_one(name, options, tmp_path):
    inst = api.load(name)
    path = tmp_path / "model.lp"
    api.export_model(inst, str(path))
    h = new_highs()
    h.readModel(str(path))
    h.setOptionValue("mip_rel_gap", 1e-9)
    h.run()
    assert h.modelStatusToString(h.getModelStatus()) == "Optimal"
    exported = h.getInfo().objective_function_value
    solved = api.solve(inst, "exact", **options)
    assert solved.status == Status.OPTIMAL and solved.verified, solved.message
    assert exported == pytest.approx(solved.objective, rel=1e-7, abs=1e-7)
