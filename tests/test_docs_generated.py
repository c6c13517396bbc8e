"""The documentation that the code writes is current: docs/contract.md's generated tables (the
problems, every method's and generator's options) and the worked examples' output on the problem
pages (``python docs/generate.py`` rewrites both)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _generate():
    spec = importlib.util.spec_from_file_location("docs_generate", ROOT / "docs" / "generate.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


gen = _generate()

#: examples that take seconds (mtz and local search on ftv33; four conic solves): slow tier
SLOW = ("atsp-ftv33", "l1-tiny-dct")

EXAMPLES = [
    pytest.param(
        page,
        cmd,
        out,
        id=f"{page.stem}:{cmd}",
        marks=pytest.mark.slow if any(s in cmd for s in SLOW) else pytest.mark.solver,
    )
    for page in gen.EXAMPLE_PAGES
    for cmd, out in gen.examples(page)
]


@pytest.mark.unit
def test_contract_tables_are_current():
    text = gen.CONTRACT.read_text()
    assert gen.render_blocks(text) == text, "run: python docs/generate.py --no-examples"
    for name in gen.GENERATORS:
        assert f"<!-- BEGIN GENERATED: {name}" in text


@pytest.mark.unit
def test_every_problem_id_is_in_the_contract():
    from mobopt.problems import REGISTRY

    text = gen.CONTRACT.read_text()
    for pid in REGISTRY.ids():
        assert f"`{pid}`" in text, pid


@pytest.mark.unit
def test_there_are_examples_to_check():
    assert len(EXAMPLES) >= 5


@pytest.mark.parametrize("page,cmd,documented", EXAMPLES)
def test_worked_example_prints_what_the_page_shows(page, cmd, documented):
    assert gen.normalise(gen.run_example(cmd)) == gen.normalise(documented), (
        f"{page.name}: the output of `{cmd}` changed; run python docs/generate.py"
    )


@pytest.mark.unit
def test_normalise_masks_only_the_time_column():
    table = "method  objective  time (s)\n------  ---------  --------\nexact   19.8       0.013\n"
    assert gen.normalise(table) == gen.normalise(table.replace("0.013", "1.250"))
    assert gen.normalise(table) != gen.normalise(table.replace("19.8", "19.9"))


def _python_blocks(path: Path) -> list[str]:
    import re

    return re.findall(r"```python\n(.*?)```", path.read_text(), re.S)


@pytest.mark.solver
def test_readme_python_example_runs(capsys):
    blocks = _python_blocks(ROOT / "README.md")
    assert blocks, "the README has a Python example"
    for code in blocks:
        exec(compile(code, "README.md", "exec"), {})
    import yaml

    from mobopt.instances.schema import BUNDLED_DIR

    known = yaml.safe_load((BUNDLED_DIR / "kdd-campolide.yaml").read_text())["best_known"]
    words = capsys.readouterr().out.split()
    # status, objective, bound (the recorded optimum) and greedy's share of it
    assert words[0] == "optimal"
    assert float(words[1]) == float(words[2]) == pytest.approx(known["objective"])
    assert 0.0 < float(words[3]) <= 1.0
