"""The notebooks in examples/ run top to bottom, and are committed without outputs."""

import json
import shutil
import time
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
NOTEBOOKS = sorted(EXAMPLES.glob("*.ipynb"))


@pytest.mark.unit
@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_committed_without_outputs(path):
    book = json.loads(path.read_text())
    for cell in book["cells"]:
        if cell["cell_type"] == "code":
            assert cell.get("outputs") == [] and cell.get("execution_count") is None, (
                f"{path.name}: strip the outputs before committing (jupyter nbconvert --clear-output --inplace)"
            )


@pytest.mark.solver
@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs(path, tmp_path):
    nbformat = pytest.importorskip("nbformat", reason="the dev extra's nbformat runs the notebooks")
    nbclient = pytest.importorskip("nbclient", reason="the dev extra's nbclient runs the notebooks")
    pytest.importorskip("ipykernel", reason="the dev extra's ipykernel runs the notebooks")
    pytest.importorskip("matplotlib", reason="the notebooks draw with matplotlib")
    work = tmp_path / path.name
    shutil.copy(path, work)
    book = nbformat.read(work, as_version=4)
    t = time.perf_counter()
    nbclient.NotebookClient(
        book, timeout=120, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}
    ).execute()
    seconds = time.perf_counter() - t
    errors = [
        o
        for c in book.cells
        if c.cell_type == "code"
        for o in c.get("outputs", [])
        if o.get("output_type") == "error"
    ]
    assert not errors
    rich = [
        o
        for c in book.cells
        if c.cell_type == "code"
        for o in c.get("outputs", [])
        if o.get("output_type") in ("execute_result", "display_data")
    ]
    assert rich, "the notebook displays nothing"
    print(f"{path.name}: {seconds:.1f} s")
