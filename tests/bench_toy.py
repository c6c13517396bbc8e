"""The test-only problem ``bench-toy`` of the benchmark tests: pick ``k`` of ``n`` values, maximise
their sum. Suites name this file as a plugin, so every task process declares it when importing it;
``tests/test_bench.py`` loads it for its own module only.

Methods: ``exact`` (sort; proven optimal), ``first`` (the first k values; a heuristic), ``raises``,
``sleeper`` (ignores its time limit) and ``crash`` (kills its own process).
"""

from __future__ import annotations

import os
import signal
import time

import numpy as np

from mobopt.core.options import Option, Options
from mobopt.core.problem import Generator, Method, Problem
from mobopt.core.results import Evaluation, Result, Status, Stop
from mobopt.problems import REGISTRY

TOY = "bench-toy"


class ToyInstance:
    problem = TOY

    def __init__(self, values, k, name="toy"):
        self.values = [float(v) for v in values]
        self.k = int(k)
        self.name = name

    @property
    def n(self):
        return len(self.values)


def _from_dict(f, *, name, base_dir):
    values = f.req("values", list)
    k = f.req("k", int, min=1)
    if k > len(values):
        raise f.error("k", "k exceeds the number of values")
    return ToyInstance(values, k, name)


def _evaluate(inst, solution):
    picked = list(solution.get("picked", []))
    bad = []
    if len(picked) != inst.k:
        bad.append(f"picked {len(picked)} values, need {inst.k}")
    if len(set(picked)) != len(picked) or any(not 0 <= i < inst.n for i in picked):
        bad.append("invalid indices")
        return Evaluation(False, None, tuple(bad))
    total = float(sum(inst.values[i] for i in picked))
    return Evaluation(not bad, total, tuple(bad), {"share": total / max(sum(inst.values), 1e-9)})


def _generate(seed=0, *, n=6, k=2, high=100):
    rng = np.random.default_rng(seed)
    return {
        "problem": TOY,
        "name": f"toy-{n}-{seed}",
        "values": rng.integers(1, high, n).tolist(),
        "k": k,
    }


def _log(log):
    if log:
        with open(log, "a", encoding="utf-8") as fh:
            fh.write(f"{os.getpid()}\n")


def _result(inst, method, picked, *, status=Status.FEASIBLE, bound=None, seed=None):
    obj = float(sum(inst.values[i] for i in picked))
    return Result(
        TOY,
        inst.name,
        method,
        status,
        Stop.COMPLETED,
        obj,
        bound,
        {"picked": list(picked)},
        0.001,
        sense="max",
        seed=seed,
        solver="toy",
        solver_version="1.0",
    )


def _exact(inst, *, time_limit=None, seed=None, log=None):
    _log(log)
    picked = sorted(range(inst.n), key=lambda i: (-inst.values[i], i))[: inst.k]
    obj = float(sum(inst.values[i] for i in picked))
    return _result(inst, "exact", picked, status=Status.OPTIMAL, bound=obj, seed=seed)


def _first(inst, *, time_limit=None, seed=None, log=None):
    _log(log)
    return _result(inst, "first", range(inst.k), seed=seed)


def _raises(inst, *, time_limit=None, seed=None, log=None):
    _log(log)
    raise RuntimeError("deliberate failure")


def _sleeper(inst, *, time_limit=None, seed=None, log=None, sleep=60.0):
    _log(log)
    time.sleep(sleep)
    return _result(inst, "sleeper", range(inst.k), seed=seed)


def _crash(inst, *, time_limit=None, seed=None, log=None):
    _log(log)
    os.kill(os.getpid(), signal.SIGKILL)


LOG = Option("log", str, None, "file to append the process id to")

PROBLEM = Problem(
    id=TOY,
    sense="max",
    description="test-only toy problem of the benchmark tests",
    read=_from_dict,
    write=lambda i: {"values": i.values, "k": i.k},
    evaluate=_evaluate,
    methods=(
        Method(
            "exact",
            _exact,
            "exact",
            "sort the values (proven optimal)",
            default=True,
            options=Options(LOG),
        ),
        Method("first", _first, "heuristic", "the first k values", options=Options(LOG)),
        Method("raises", _raises, "heuristic", "always raises", options=Options(LOG)),
        Method(
            "sleeper",
            _sleeper,
            "heuristic",
            "sleeps past its time limit",
            options=Options(LOG, Option("sleep", float, 60.0, "seconds to sleep", min=0.0)),
        ),
        Method("crash", _crash, "heuristic", "kills its own process", options=Options(LOG)),
    ),
    generator=Generator(
        _generate,
        "toy instances for the benchmark tests",
        Options(
            Option("n", int, 6, "values", min=1),
            Option("k", int, 2, "values to pick", min=1),
            Option("high", int, 100, "largest value", min=2),
        ),
    ),
    absent={"model": "test-only", "plot": "test-only"},
)

if TOY not in REGISTRY:
    REGISTRY.add(PROBLEM)
