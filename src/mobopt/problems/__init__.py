"""The problem declarations, and reading/writing instances by problem id.

Each module of this package declares the :class:`~mobopt.core.problem.Problem` objects of one
problem family (data, evaluator, model, methods with typed options, generator, plot). This layer
sits above instances, models, solvers and plotting, so a declaration names their functions
directly; :data:`REGISTRY` lists every declared problem explicitly (no discovery by scanning), as
a table of problem id → declaring module. A module is imported when one of its problems is first
used, so a command on one problem does not pay for importing the others.

Adding a problem: write its instance module (data, reader, writer, evaluator, generator), its
model builder, its solvers and its plot, then one module here with its ``Problem`` and one line in
:data:`FAMILIES` (and :data:`FILE_SUFFIXES` for a native file format). ``tests/test_problems.py`` fails until every piece is present and consistent.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from mobopt.core.errors import InstanceError
from mobopt.core.problem import Instance, Problem, Registry
from mobopt.core.results import json_safe
from mobopt.instances.schema import (
    COMMON_KEYS,
    SCHEMA_VERSION,
    Fields,
    read_yaml,
    resolve_bundled,
    write_text_atomic,
)

__all__ = [
    "REGISTRY",
    "FAMILIES",
    "FILE_SUFFIXES",
    "get_problem",
    "problems",
    "load_instance",
    "instance_from_dict",
    "instance_to_dict",
    "dump_instance",
    "generate",
    "plot",
]

#: Problem id (or alias) → the module of this package that declares it.
FAMILIES: dict[str, str] = {
    **{pid: "drones" for pid in ("sdd", "kdd", "ekdd", "mindd")},
    "set-cover": "cover",
    "max-cover": "cover",
    "target-selection": "target_selection",
    "atsp": "atsp",
    "cluster-radius": "cluster_radius",
    "cluster-protocol": "cluster_protocol",
    "l1-recovery": "l1_recovery",
    "l1": "l1_recovery",
    "min-threat": "min_threat",
    "svpp": "svpp",
    "k-svpp": "svpp",
    "tracking": "tracking",
}

#: Native file suffix → the module whose problem reads it (``mobopt solve ftv33.atsp``).
FILE_SUFFIXES: dict[str, str] = {".atsp": "atsp"}

REGISTRY = Registry(
    lazy={pid: f"{__name__}.{module}" for pid, module in FAMILIES.items()},
    suffixes={suffix: f"{__name__}.{module}" for suffix, module in FILE_SUFFIXES.items()},
)


def get_problem(problem_id: str, *, file: str | None = None) -> Problem:
    """The declaration of ``problem_id`` (or an InstanceError with a "did you mean")."""
    return REGISTRY.get(problem_id, file=file)


def problems() -> dict[str, Problem]:
    """Every declared problem by id (aliases left out)."""
    return REGISTRY.problems()


def instance_from_dict(
    data: Any, *, file: str | None = None, base_dir: str | os.PathLike | None = None
) -> Instance:
    """Build a validated instance from a parsed YAML document."""
    if data is None:
        raise InstanceError("file is empty", None, file)
    f = Fields(data, "", file)
    problem_id = f.req("problem", str)
    spec = get_problem(problem_id, file=file)
    name = f.opt("name", str, None)
    if name is None:
        name = Path(file).stem if file else "unnamed"
    f.opt("seed", int, None)
    f.opt("schema_version", int, SCHEMA_VERSION)
    f.opt("best_known", dict, None)
    f.opt("description", str, "")
    try:
        inst: Instance = spec.read(
            f, name=name, base_dir=Path(base_dir) if base_dir else Path.cwd()
        )
    except InstanceError as exc:
        raise (exc.with_file(file) if file else exc) from None
    f.done(COMMON_KEYS)
    return inst


def load_instance(path: str | os.PathLike) -> Instance:
    """Read and validate an instance: a YAML file, a bundled instance name, or a native file
    format a problem declares (``.atsp`` for TSPLIB)."""
    p = resolve_bundled(path)
    reader = REGISTRY.file_reader(p.suffix)
    if reader is not None:
        inst: Instance = reader(p)
        return inst
    data = read_yaml(p)
    return instance_from_dict(data, file=str(p), base_dir=p.parent)


def instance_to_dict(inst: Instance) -> dict[str, Any]:
    """The YAML document of an instance (round-trips through :func:`instance_from_dict`)."""
    spec = get_problem(inst.problem)
    doc = {"problem": inst.problem, "name": inst.name}
    doc.update(spec.write(inst))
    return doc


def dump_instance(doc_or_inst: Any, path: str | os.PathLike, *, binary: str = "auto") -> list[str]:
    """Write an instance (or an instance document) as YAML, atomically; returns the files written.

    A problem that declares a binary companion format (the drone problems: ``Problem.binary``)
    moves its large arrays into ``path`` with the extension ``.npz`` beside the YAML: ``binary``
    ``auto`` does so above the problem's size threshold, ``npz`` always, ``yaml`` never. Both
    files are written all or nothing (:class:`mobopt.core.files.OutputGroup`).
    """
    from mobopt.core.files import OutputGroup
    from mobopt.instances.binary import FORMATS, npz_bytes

    if binary not in FORMATS:
        raise InstanceError(f"must be one of {', '.join(FORMATS)}; got {binary!r}", "--format")
    doc = doc_or_inst if isinstance(doc_or_inst, Mapping) else instance_to_dict(doc_or_inst)
    path = Path(path)
    spec = (
        REGISTRY.problems().get(str(doc.get("problem")))
        if isinstance(doc.get("problem"), str)
        else None
    )
    arrays = None
    npz = (
        path.with_suffix(".npz")
        if path.suffix.lower() != ".npz"
        else path.with_name(path.name + ".npz")
    )
    if spec is not None and spec.binary is not None:
        regular = not os.path.exists(path) or os.path.isfile(path)
        doc, arrays = spec.binary(doc, npz.name, binary if regular or binary == "npz" else "yaml")
    elif binary == "npz":
        raise InstanceError(
            f"problem {doc.get('problem')!r} has no binary companion format", "--format"
        )
    import yaml

    text = yaml.safe_dump(json_safe(doc), sort_keys=False, default_flow_style=None, width=100)
    if arrays is None:
        write_text_atomic(path, text)
        return [str(path)]
    with OutputGroup() as out:
        out.write_bytes(npz, npz_bytes(arrays), "-o")
        out.write_text(path, text, "-o")
    return [str(path), str(npz)]


def generate(problem_id: str, seed: int = 0, **options: Any) -> dict[str, Any]:
    """An instance document from the problem's generator, with its options validated."""
    from mobopt.core.options import SEED

    gen = REGISTRY.generator(problem_id)
    opts = gen.options.validate(options, where=f"generate {problem_id}")
    return gen.func(seed=SEED.convert(seed, f"generate {problem_id}"), **opts)


def plot(inst: Instance, results: Iterable[Any], path: str, **options: Any) -> None:
    """Draw ``inst`` with the solutions of ``results`` (a list of Result) into ``path`` (PNG)."""
    from mobopt.plotting import save_figure

    spec = get_problem(inst.problem)
    if spec.plot is None:
        raise InstanceError(f"no plot for problem {inst.problem!r}", "problem")
    save_figure(spec.plot, inst, list(results), path, **options)
