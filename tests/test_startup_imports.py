"""The light commands import no heavy library: listing problems (with their options), listing
instances and generating a drone instance import neither scipy, Pyomo, cvxpy, networkx nor
matplotlib (docs/benchmarks/startup.md has the timings); the lazy stand-ins import their module on
first use. (A generator or reader that needs scipy to validate, as SVPP's does, imports it then.)"""

from __future__ import annotations

import subprocess
import sys

import pytest

HEAVY = ("scipy", "pyomo", "cvxpy", "networkx", "matplotlib")

PROBE = """
import io, sys, contextlib
from mobopt.cli import main
with contextlib.redirect_stdout(io.StringIO()):
    rc = main(sys.argv[1:])
heavy = sorted({m.split('.')[0] for m in sys.modules if m.split('.')[0] in HEAVY})
print(rc, ','.join(heavy) or '-')
"""


def _imports(tmp_path, *argv):
    run = subprocess.run(
        [sys.executable, "-c", f"HEAVY = {HEAVY!r}\n" + PROBE, *argv],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,
    )
    assert run.returncode == 0, run.stderr[-2000:]
    return run.stdout.split()


@pytest.mark.solver
@pytest.mark.parametrize(
    "argv",
    [
        ("methods",),
        ("methods", "--options"),
        ("instances",),
        ("generate", "kdd", "--family", "grid", "--rows", "4", "--cols", "4", "-o", "g.yaml"),
    ],
    ids=lambda a: " ".join(a[:2]),
)
def test_light_commands_import_no_heavy_library(tmp_path, argv):
    rc, heavy = _imports(tmp_path, *argv)
    assert rc == "0" and heavy == "-", heavy


@pytest.mark.unit
def test_lazy_stand_ins_import_on_first_use():
    from mobopt.core.lazy import lazy_attr, lazy_import

    mod = lazy_import("json.decoder")
    assert mod.JSONDecodeError.__name__ == "JSONDecodeError"
    assert "JSONDecodeError" in vars(mod)  # cached on the stand-in after the first read
    assert lazy_import("sys") is sys  # an imported module is returned as itself
    dumps = lazy_attr("json", "dumps")
    assert dumps([1, 2]) == "[1, 2]" and dumps.__name__ == "dumps"
