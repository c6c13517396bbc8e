"""What a benchmark task is built from: the plugins it imports and the instance it runs on.

The task processes (:mod:`mobopt.benchmarks.executors`), the suite reader
(:mod:`mobopt.benchmarks.runner`) and the solution pictures
(:mod:`mobopt.benchmarks.solution_pictures`) all build instances the same way, from here.
"""

from __future__ import annotations

import importlib
import importlib.util
import json
import os
import sys
from collections.abc import Iterable, Mapping
from hashlib import sha1
from pathlib import Path
from typing import Any

__all__ = ["import_plugins", "build_instance"]


def import_plugins(plugins: Iterable[str]) -> None:
    """Import plugin modules (dotted names, or ``.py`` file paths) that register extra problems."""
    for item in plugins or ():
        item = str(item)
        if item.endswith(".py") or os.sep in item:
            path = Path(item).resolve()
            modname = "mobopt_plugin_" + sha1(str(path).encode()).hexdigest()[:12]
            if modname in sys.modules:
                continue
            spec = importlib.util.spec_from_file_location(modname, path)
            if spec is None or spec.loader is None:
                raise ImportError(f"cannot import plugin file {path}")
            module = importlib.util.module_from_spec(spec)
            sys.modules[modname] = module
            try:
                spec.loader.exec_module(module)
            except BaseException:
                del sys.modules[modname]
                raise
        else:
            importlib.import_module(item)


def _generator_digest(gen) -> str:
    import inspect

    try:
        path = inspect.getsourcefile(inspect.unwrap(gen))
        with open(path, "rb") as fh:
            return sha1(fh.read()).hexdigest()[:12]
    except (TypeError, OSError):
        return "unknown"


def _cached_document(task: Mapping[str, Any], gen) -> dict:
    """The generator's document, kept in ``task["cache_dir"]`` for the other methods of the instance.

    All methods of an instance run in separate processes; generating a street-graph instance can
    cost more than a heuristic itself, so the first task stores the document (a pickle: it keeps
    node-id types and arrays exactly) and the others read it. The key includes the source of the
    generator's module, so editing the generator invalidates the cache; ``--fresh`` removes it.
    """
    import pickle

    src = task["source"]
    cache_dir = task.get("cache_dir")
    params = dict(src.get("params") or {})
    if not cache_dir:
        return dict(gen.func(seed=src.get("seed"), **gen.options.validate(params)))
    key = sha1(
        json.dumps(
            [src["generator"], params, src.get("seed"), _generator_digest(gen.func)],
            sort_keys=True,
            default=str,
        ).encode()
    ).hexdigest()[:20]
    path = Path(cache_dir) / f"{key}.pickle"
    try:
        with open(path, "rb") as fh:
            return dict(pickle.load(fh))
    except (OSError, EOFError, pickle.UnpicklingError, AttributeError, ImportError):
        pass
    doc = dict(gen.func(seed=src.get("seed"), **gen.options.validate(params)))
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        with open(tmp, "wb") as fh:
            pickle.dump(doc, fh, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, path)
    except (OSError, pickle.PicklingError, TypeError, AttributeError):
        pass
    return doc


def build_instance(task: Mapping[str, Any]):
    """The instance of a task and its YAML document (for ``best_known``)."""
    from mobopt.instances.schema import read_yaml
    from mobopt.problems import REGISTRY, instance_from_dict, load_instance

    src = task["source"]
    if "file" in src:
        path = src["file"]
        return load_instance(path), read_yaml(path)
    gen = REGISTRY.generator(src["generator"])
    doc = _cached_document(task, gen)
    doc["name"] = task["instance_name"]
    inst = instance_from_dict(doc, file=None, base_dir=task.get("base_dir") or None)
    return inst, doc
