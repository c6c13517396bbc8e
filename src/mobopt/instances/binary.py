"""Binary companion files (``.npz``) for the large arrays of an instance.

A street graph of many thousand points is slow to read from YAML (one mapping per node and per
edge). Above :data:`BINARY_THRESHOLD` street points ``mobopt generate ... -o big.yaml`` writes
the graph into ``big.npz`` beside the YAML, which then refers to it the way it refers to a
graphml file::

    street_graph: {npz: big.npz}        # a path relative to the YAML file

The ``.npz`` file is a plain, uncompressed numpy archive (``numpy.savez``; read with
``allow_pickle=False``) holding exactly these arrays:

==============  ================  ==========================================================
name            shape             meaning
==============  ================  ==========================================================
``format``      ()                the string ``mobopt-street-graph``
``version``     ()                integer format version, :data:`NPZ_VERSION`
``node_ids``    (n,)              node ids: integers, or strings (every id of one kind)
``xy``          (n, 2)            planar coordinates (m), finite
``edges``       (m, 2)            integer node *indices* (0 .. n-1) of each undirected edge
``lengths``     (m,)              edge lengths (m), finite and > 0
``ue``          (n,) or (n, T)    UE weight per node (and time slot), finite and >= 0
==============  ================  ==========================================================

The arrays pass the same checks as the YAML graph (unique ids, positive lengths, known nodes,
UE weights >= 0); an error names the array as a field (``street_graph.npz.edges``) and the file.
In memory (what a generator returns for a large graph) the same arrays can stand in a document
as ``street_graph: {arrays: {...}}``; :func:`mobopt.problems.dump_instance` writes them out.
"""

from __future__ import annotations

import io
import os
import zipfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from mobopt.core.errors import InstanceError

__all__ = [
    "BINARY_THRESHOLD",
    "NPZ_VERSION",
    "GRAPH_ARRAYS",
    "npz_bytes",
    "read_npz",
    "check_graph_arrays",
    "graph_arrays_from_nodes",
    "nodes_from_graph_arrays",
    "FORMATS",
]

#: street points from which ``generate`` (format ``auto``) writes the graph to an ``.npz`` file
BINARY_THRESHOLD = 20_000
NPZ_VERSION = 1
NPZ_FORMAT = "mobopt-street-graph"
GRAPH_ARRAYS = ("node_ids", "xy", "edges", "lengths", "ue")
#: the ``--format`` choices of ``generate``
FORMATS = ("auto", "yaml", "npz")


def npz_bytes(arrays: Mapping[str, Any]) -> bytes:
    """The ``.npz`` file of checked graph arrays (uncompressed: loading is a copy, not a decode)."""
    buf = io.BytesIO()
    np.savez(
        buf,
        format=np.array(NPZ_FORMAT),
        version=np.array(NPZ_VERSION, dtype=np.int64),
        **{k: np.asarray(arrays[k]) for k in GRAPH_ARRAYS},
    )
    return buf.getvalue()


def _check_headers(path: Path, field: str, file: str | None) -> None:
    """Before numpy allocates anything: the file must be a zip archive of ``.npy`` members whose
    headers agree with their stored sizes (a header may claim 10^12 rows), and the arrays together
    must fit in memory."""
    from mobopt.core.limits import check_memory

    if not path.exists():
        raise FileNotFoundError(path)
    if path.is_dir():
        raise IsADirectoryError(path)
    if not zipfile.is_zipfile(path):
        with open(path, "rb") as fh:
            magic = fh.read(6)
        what = "a single .npy array" if magic == b"\x93NUMPY" else "not a zip archive"
        raise InstanceError(
            f"{path.name} is {what}; an .npz archive of the graph arrays is expected", field, file
        )
    total = 0
    with zipfile.ZipFile(path) as zf:
        for info in zf.infolist():
            name = info.filename[:-4] if info.filename.endswith(".npy") else info.filename
            try:
                with zf.open(info) as fh:
                    version = np.lib.format.read_magic(fh)
                    read = (
                        np.lib.format.read_array_header_1_0
                        if version == (1, 0)
                        else np.lib.format.read_array_header_2_0
                    )
                    shape, _, dtype = read(fh)
                    header = fh.tell()
            except (ValueError, OSError, EOFError, zipfile.BadZipFile) as exc:
                raise InstanceError(
                    f"unreadable array header in {path.name}: {exc}", f"{field}.{name}", file
                ) from None
            count = 1
            for d in shape:
                count *= int(d)
            need = count * dtype.itemsize
            if dtype.hasobject:
                raise InstanceError(
                    f"unreadable npz {path.name}: an object array (it would need pickle)",
                    f"{field}.{name}",
                    file,
                )
            if need > info.file_size - header:
                raise InstanceError(
                    f"{path.name}: the array header claims shape {tuple(shape)} of {dtype} "
                    f"({need:,} bytes), but the member holds "
                    f"{max(info.file_size - header, 0):,} bytes",
                    f"{field}.{name}",
                    file,
                )
            total += need
    check_memory(2.0 * total, f"the arrays of {path.name}", field, file)


def read_npz(path: str | os.PathLike, *, where: str, file: str | None = None) -> dict:
    """Read and check the arrays of an ``.npz`` street graph; errors name ``{where}.npz[.array]``."""
    path = Path(path)
    field = f"{where}.npz"
    label = file or str(path)
    try:
        _check_headers(path, field, file)
        with np.load(path, allow_pickle=False) as z:
            raw = {name: z[name] for name in z.files}
    except InstanceError:
        raise
    except FileNotFoundError:
        raise InstanceError(f"npz file not found: {path}", field, file) from None
    except IsADirectoryError:
        raise InstanceError(f"npz path is a directory: {path}", field, file) from None
    except ValueError as exc:  # an object array (would need pickle), or not an npz/npy at all
        raise InstanceError(f"unreadable npz {path.name}: {exc}", field, file) from None
    except (OSError, EOFError, zipfile.BadZipFile, KeyError) as exc:
        raise InstanceError(
            f"unreadable npz {path.name}: {exc.__class__.__name__}: {exc}", field, file
        ) from None
    fmt = raw.pop("format", None)
    if fmt is None or fmt.shape != () or str(fmt) != NPZ_FORMAT:
        raise InstanceError(
            f"{path.name} is not a mobopt street graph (array 'format' must be {NPZ_FORMAT!r})",
            f"{field}.format",
            file,
        )
    version = raw.pop("version", None)
    if (
        version is None
        or version.shape != ()
        or version.dtype.kind not in "iu"
        or int(version) != NPZ_VERSION
    ):
        raise InstanceError(
            f"{path.name}: unsupported format version {None if version is None else version!r} "
            f"(this mobopt reads version {NPZ_VERSION})",
            f"{field}.version",
            file,
        )
    return check_graph_arrays(raw, where=field, label=path.name, file=file or label)


def check_graph_arrays(
    raw: Mapping[str, Any], *, where: str, label: str = "the arrays", file: str | None = None
) -> dict:
    """Check the graph arrays (see the module docstring); returns them as numpy arrays of the
    canonical dtypes (int64 indices, float64 values, node ids as int64 or str)."""

    def err(name: str | None, message: str) -> InstanceError:
        return InstanceError(f"{message} in {label}", f"{where}.{name}" if name else where, file)

    if not isinstance(raw, Mapping):
        raise err(None, f"expected a mapping of arrays, got {type(raw).__name__}")
    unknown = sorted(set(raw) - set(GRAPH_ARRAYS))
    if unknown:
        raise err(unknown[0], f"unknown array {unknown[0]!r} (expected {', '.join(GRAPH_ARRAYS)})")
    for name in GRAPH_ARRAYS:
        if name not in raw:
            raise err(name, "array is missing")
    arr = {name: np.asarray(raw[name]) for name in GRAPH_ARRAYS}

    ids = arr["node_ids"]
    if ids.ndim != 1:
        raise err("node_ids", f"must be 1-D, got shape {ids.shape}")
    n = ids.shape[0]
    if n == 0:
        raise err("node_ids", "the street graph has no nodes")
    if ids.dtype.kind in "iu":
        ids = ids.astype(np.int64)
    elif ids.dtype.kind == "U":
        pass
    else:
        raise err("node_ids", f"node ids must be integers or strings, got dtype {ids.dtype}")
    uniq, counts = np.unique(ids, return_counts=True)
    if uniq.size != n:
        dup = uniq[np.argmax(counts > 1)]
        raise err("node_ids", f"duplicate node id {dup.item()!r}")

    def floats(name: str, shape: tuple) -> np.ndarray:
        a = arr[name]
        if a.dtype.kind not in "iuf" or a.dtype.kind == "b":
            raise err(name, f"must hold numbers, got dtype {a.dtype}")
        if a.shape != shape:
            raise err(name, f"shape {a.shape}, expected {shape}")
        a = a.astype(np.float64, copy=False)
        bad = ~np.isfinite(a)
        if bad.any():
            at = np.unravel_index(int(np.argmax(bad)), a.shape)
            raise err(name, f"not finite at {tuple(int(i) for i in at)}: {a[at]!r}")
        return a

    xy = floats("xy", (n, 2))
    e = arr["edges"]
    if e.dtype.kind not in "iu":
        raise err("edges", f"must hold integer node indices, got dtype {e.dtype}")
    if e.ndim != 2 or e.shape[1] != 2:
        raise err("edges", f"shape {e.shape}, expected (m, 2)")
    e = e.astype(np.int64, copy=False)
    m = e.shape[0]
    if m:
        out = (e < 0) | (e >= n)
        if out.any():
            i = int(np.argmax(out.any(axis=1)))
            raise err(
                "edges", f"edge {i} names node index {int(e[i][out[i]][0])}, outside 0 .. {n - 1}"
            )
    lengths = floats("lengths", (m,))
    if m and not (lengths > 0).all():
        i = int(np.argmax(~(lengths > 0)))
        raise err("lengths", f"edge {i} has length {lengths[i]!r} (must be > 0)")
    ue = arr["ue"]
    ue = floats("ue", (n,) if ue.ndim == 1 else (n, ue.shape[1] if ue.ndim == 2 else -1))
    if ue.ndim == 2 and ue.shape[1] == 0:
        raise err("ue", "no time slots")
    if (ue < 0).any():
        at = np.unravel_index(int(np.argmax(ue < 0)), ue.shape)
        raise err("ue", f"negative UE weight at {tuple(int(i) for i in at)}: {ue[at]!r}")
    return {"node_ids": ids, "xy": xy, "edges": e, "lengths": lengths, "ue": ue}


# ------------------------------------------------------------- YAML nodes <-> arrays
def graph_arrays_from_nodes(graph_doc: Mapping[str, Any]) -> dict | None:
    """The arrays of an inline YAML graph (``{nodes: [...], edges: [...]}``), or None when it
    cannot be stored in an npz: ids of mixed kinds, or values that are not plain numbers (the
    YAML reader then reports them)."""
    nodes, edges = graph_doc.get("nodes"), graph_doc.get("edges", [])
    if not isinstance(nodes, (list, tuple)) or not isinstance(edges, (list, tuple)) or not nodes:
        return None
    try:
        ids = [nd["id"] for nd in nodes]
        if all(isinstance(i, int) and not isinstance(i, bool) for i in ids):
            id_arr = np.asarray(ids, dtype=np.int64)
        elif all(isinstance(i, str) for i in ids):
            id_arr = np.asarray(ids, dtype=str)
        else:
            return None
        xy = np.asarray([(nd["x"], nd["y"]) for nd in nodes], dtype=np.float64)
        rows = [nd.get("ue", 0.0) for nd in nodes]
        if any(isinstance(r, (list, tuple)) for r in rows):
            t = max(len(r) if isinstance(r, (list, tuple)) else 1 for r in rows)
            rows = [list(r) if isinstance(r, (list, tuple)) else [r] * t for r in rows]
            if any(len(r) != t for r in rows):
                return None
        ue = np.asarray(rows, dtype=np.float64)
        index = {str(i): j for j, i in enumerate(ids)}
        e = np.asarray(
            [(index[str(ed["u"])], index[str(ed["v"])]) for ed in edges], dtype=np.int64
        ).reshape(-1, 2)
        lengths = np.asarray([ed["length"] for ed in edges], dtype=np.float64)
        if (
            len(index) != len(ids)
            or any(set(nd) - {"id", "x", "y", "ue"} for nd in nodes)
            or any(set(ed) - {"u", "v", "length"} for ed in edges)
        ):
            return None
    except (KeyError, TypeError, ValueError):
        return None
    return {"node_ids": id_arr, "xy": xy, "edges": e, "lengths": lengths, "ue": ue}


def nodes_from_graph_arrays(arrays: Mapping[str, Any]) -> dict:
    """The inline YAML graph (``{nodes, edges}``) of graph arrays (the inverse of
    :func:`graph_arrays_from_nodes`)."""
    ids = np.asarray(arrays["node_ids"]).tolist()
    xy = np.asarray(arrays["xy"], dtype=np.float64).tolist()
    ue = np.asarray(arrays["ue"], dtype=np.float64)
    ue_list = ue.tolist()
    nodes = [{"id": nid, "x": p[0], "y": p[1], "ue": w} for nid, p, w in zip(ids, xy, ue_list)]
    e = np.asarray(arrays["edges"], dtype=np.int64).tolist()
    edges = [
        {"u": ids[a], "v": ids[b], "length": ln}
        for (a, b), ln in zip(e, np.asarray(arrays["lengths"], dtype=np.float64).tolist())
    ]
    return {"nodes": nodes, "edges": edges}
