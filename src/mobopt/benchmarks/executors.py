r"""Run benchmark tasks: one task = build one instance, solve it with one method and seed.

A task is a plain mapping (JSON-able, picklable) made by :mod:`mobopt.benchmarks.runner`. Every
task runs in a process of its own, so that

- a hung method can be killed at its hard timeout (``time_limit * factor + margin``) and is
  recorded as ``status: error, stop: time_limit`` instead of blocking the run;
- a method that crashes the interpreter (segfault, out of memory) is recorded as an error row;
- the peak resident memory of the task is the peak of its own process (``ru_maxrss``).

Two ways to get that process:

``forkserver`` (default where available)
    The task process is forked from a server process that has already imported mobopt, the
    problem modules and their libraries (the modules the parent had imported). Starting a task
    costs milliseconds. Its peak memory includes the preloaded libraries (``memory_base_mb``
    holds the resident size at the start of the task, so ``peak - base`` is the task's own).
``subprocess``
    A fresh interpreter (``python -m mobopt.benchmarks.executors``). It costs the import time of
    the libraries per task (seconds on a loaded machine), but needs nothing from
    ``multiprocessing``; it is the fallback where the fork server is not available.

Both give the same rows except for times and memory. Executors run many tasks at once:
:class:`LocalExecutor` (``workers`` tasks at a time from threads of the calling process) and
:class:`DaskExecutor` (one Dask task per benchmark task, on a scheduler or a local cluster).
"""

from __future__ import annotations

import json
import math
import multiprocessing
import os
import resource
import signal
import subprocess
import sys
import tempfile
import threading
import time
import traceback
from collections.abc import Callable, Mapping
from concurrent.futures import ThreadPoolExecutor, as_completed
from hashlib import sha1
from pathlib import Path
from typing import Any

from mobopt.benchmarks.tasks import build_instance, import_plugins

__all__ = [
    "execute_task",
    "run_isolated",
    "LocalExecutor",
    "DaskExecutor",
    "make_executor",
    "preload_modules",
    "ROW_TIME_FIELDS",
]

#: Row fields that legitimately differ between two runs of the same task.
ROW_TIME_FIELDS = ("runtime_s", "task_time_s", "peak_memory_mb", "memory_base_mb")

_MESSAGE_LIMIT = 4000
_HEAVY_DEPS = (
    "numpy",
    "scipy",
    "scipy.sparse",
    "scipy.sparse.csgraph",
    "scipy.stats",
    "networkx",
    "yaml",
    "pyomo.environ",
    "pyomo.contrib.solver.solvers.highs",
    "highspy",
    "cvxpy",
    "clarabel",
    "osqp",
)


def _maxrss_mb() -> float:
    """Peak resident set size of this process in MiB (``ru_maxrss`` is KiB on Linux, bytes on macOS)."""
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return rss / (1024.0 * 1024.0) if sys.platform == "darwin" else rss / 1024.0


def _rss_mb() -> float | None:
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return None


# ---------------------------------------------------------------------------------------------
# the task itself (runs inside the task process)


def _scalar_metrics(metrics: Mapping[str, Any]) -> dict[str, Any]:
    from mobopt.core.results import json_safe

    data = json_safe(metrics) if metrics is not None else {}
    if not isinstance(data, dict):
        return {}
    return {
        str(k): v for k, v in data.items() if v is None or isinstance(v, (bool, int, float, str))
    }


def _dumps(value: Any) -> str:
    from mobopt.core.results import json_safe

    return json.dumps(json_safe(value), sort_keys=True, separators=(",", ":"))


def _instance_size(inst, size_key: str | None, params: Mapping[str, Any]) -> float | None:
    """A number for "time vs size" plots: a generator parameter, an attribute, or a guess."""

    def as_number(v):
        if v is None or isinstance(v, bool):
            return None
        if isinstance(v, (int, float)):
            return float(v) if math.isfinite(v) else None
        if callable(v):
            try:
                return as_number(v())
            except Exception:
                return None
        for attr in ("number_of_nodes", "n", "size"):
            inner = getattr(v, attr, None)
            if inner is not None and inner is not v:
                try:
                    got = as_number(inner)
                except Exception:
                    got = None
                if got is not None:
                    return got
        try:
            return float(len(v))
        except TypeError:
            return None

    if size_key:
        if size_key in params:
            return as_number(params[size_key])
        obj = inst
        for part in size_key.split("."):
            obj = getattr(obj, part, None)
            if obj is None:
                return None
        return as_number(obj)
    for attr in (
        "size",
        "n",
        "num_nodes",
        "n_nodes",
        "n_columns",
        "dimension",
        "nodes",
        "graph",
        "matrix",
        "candidates",
        "columns",
    ):
        v = getattr(inst, attr, None)
        if v is not None:
            got = as_number(v)
            if got is not None:
                return got
    return None


def base_row(task: Mapping[str, Any]) -> dict[str, Any]:
    """The fields of a row that the task alone determines."""
    return {
        "task_id": task["task_id"],
        "suite": task["suite"],
        "run": task["run"],
        "problem": task["problem"],
        "instance": task.get("instance_name") or task["instance_id"],
        "instance_id": task["instance_id"],
        "instance_seed": task.get("instance_seed"),
        "instance_params": _dumps(task.get("instance_params") or {}),
        "method": task["method"],
        "kind": task.get("kind"),
        "seed": task.get("seed"),
        "time_limit": task.get("time_limit"),
        "status": "error",
        "stop": "error",
        "sense": task.get("sense"),
    }


def _published(task: Mapping[str, Any], doc: Mapping[str, Any] | None) -> dict[str, Any]:
    bk = task.get("best_known") or (doc or {}).get("best_known")
    if isinstance(bk, (int, float)) and not isinstance(bk, bool):
        bk = {"objective": bk}
    if not isinstance(bk, Mapping):
        return {}
    out = {}
    for key, col in (("objective", "published_objective"), ("bound", "published_bound")):
        v = bk.get(key)
        if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v):
            out[col] = float(v)
    if out:
        out["published_source"] = str(bk.get("source") or "published")
    return out


def execute_task(task: Mapping[str, Any]) -> dict[str, Any]:
    """Run one task in this process and return its row. Never raises (except KeyboardInterrupt)."""
    row = base_row(task)
    row["memory_base_mb"] = _rss_mb()
    if task.get("files_dir") and "MOBOPT_OUTPUT_DIR" not in os.environ:
        # methods that write result files (l1 recovered matrices) write them into the run folder
        os.makedirs(task["files_dir"], exist_ok=True)
        os.environ["MOBOPT_OUTPUT_DIR"] = task["files_dir"]
    t0 = time.perf_counter()
    stage = "plugins"
    try:
        import_plugins(task.get("plugins") or ())
        stage = "instance"
        from mobopt import api
        from mobopt.problems import get_problem

        inst, doc = build_instance(task)
        row["instance"] = getattr(inst, "name", row["instance"])
        row.update(_published(task, doc))
        row["sense"] = get_problem(inst.problem).sense
        row["size"] = _instance_size(inst, task.get("size_key"), task.get("instance_params") or {})
        stage = "method"
        res = api.solve(
            inst,
            task["method_name"],
            time_limit=task.get("time_limit"),
            seed=task.get("seed"),
            solver=task.get("solver"),
            **dict(task.get("options") or {}),
        )
        row.update(
            {
                "instance": res.instance or row["instance"],
                "status": res.status.value,
                "stop": res.stop.value,
                "objective": res.objective,
                "bound": res.bound,
                "gap": res.mip_gap,
                "verified": res.verified,
                "runtime_s": res.runtime_s,
                "solver": res.solver,
                "solver_version": res.solver_version,
                "sense": res.sense,
                "params": _dumps(res.params),
                "metrics": _dumps(_scalar_metrics(res.metrics)),
                "solution": _dumps(_scalar_metrics(res.solution or {})),
                "message": (res.message or "")[:_MESSAGE_LIMIT],
            }
        )
        if task.get("save_result"):  # the solution, for the pictures of the report
            from mobopt.benchmarks.solution_pictures import save_result

            save_result(task, res)
    except KeyboardInterrupt:
        raise
    except (
        BaseException
    ) as exc:  # a bad instance or plugin becomes an error row, like a failing method
        row.update(
            {
                "status": "error",
                "stop": "error",
                "runtime_s": time.perf_counter() - t0,
                "message": (
                    f"{stage}: {exc.__class__.__name__}: {exc}\n" + traceback.format_exc(limit=4)
                )[:_MESSAGE_LIMIT],
            }
        )
    row["peak_memory_mb"] = _maxrss_mb()
    return row


# ---------------------------------------------------------------------------------------------
# isolation: one process per task


def preload_modules() -> list[str]:
    """Modules worth importing once in the fork server: mobopt's and the heavy ones already loaded."""
    names = [n for n in sorted(sys.modules) if n == "mobopt" or n.startswith("mobopt.")]
    names += [n for n in _HEAVY_DEPS if n in sys.modules]
    return names


_FS_LOCK = threading.Lock()
_FS_CTX = None


def _forkserver_context(preload: list[str]):
    global _FS_CTX
    with _FS_LOCK:
        if _FS_CTX is None:
            ctx = multiprocessing.get_context("forkserver")
            ctx.set_forkserver_preload(list(preload) + ["mobopt.benchmarks.executors"])
            _FS_CTX = ctx
        return _FS_CTX


def _watch_parent() -> None:
    """End this task process when the process that started it goes away."""
    parent = os.getppid()

    def loop():
        while True:
            time.sleep(1.0)
            if os.getppid() != parent:
                os._exit(3)

    threading.Thread(target=loop, daemon=True, name="mobopt-parent-watch").start()


def _redirect_output(log_path: str | None) -> None:
    target = log_path or os.devnull
    fd = os.open(target, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o600)
    for std in (1, 2):
        try:
            os.dup2(fd, std)
        except OSError:
            pass
    os.close(fd)


def _child_setup(log_path: str | None) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides when a task stops
    _redirect_output(log_path)
    _watch_parent()


def _warm_up(task) -> None:
    """Imports done before the hard timeout starts: mobopt's registries and the suite's plugins."""
    try:
        import mobopt.api  # noqa: F401  (imports every problem declaration)

        import_plugins(task.get("plugins") or ())
    except Exception:  # execute_task reports the same failure in its row
        pass


def _fork_child(task, conn, log_path) -> None:
    _child_setup(log_path)
    _warm_up(task)
    conn.send("started")
    row = execute_task(task)
    conn.send(row)
    conn.close()


def _tail(path: str | None, n: int = 1200) -> str:
    if not path:
        return ""
    try:
        with open(path, "rb") as fh:
            fh.seek(0, os.SEEK_END)
            size = fh.tell()
            fh.seek(max(0, size - n))
            text = fh.read().decode("utf-8", "replace").strip()
    except OSError:
        return ""
    return text


def _describe_exit(code: int | None) -> str:
    if code is None:
        return "did not exit"
    if code < 0:
        try:
            return f"killed by signal {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exited with code {code}"


def _failed_row(task, *, stop: str, message: str, task_time: float) -> dict[str, Any]:
    row = base_row(task)
    row.update(
        {
            "status": "error",
            "stop": stop,
            "message": message[:_MESSAGE_LIMIT],
            "task_time_s": task_time,
        }
    )
    return row


def hard_timeout(task: Mapping[str, Any]) -> float:
    return float(task.get("hard_timeout") or 3600.0)


def _timeout_message(task) -> str:
    return (
        f"killed: no result within the hard timeout of {hard_timeout(task):g} s "
        f"({task.get('hard_timeout_rule', 'time_limit x factor + margin')})"
    )


def _isolation_for(requested: str) -> str:
    if requested in ("forkserver", "subprocess", "inline"):
        return requested
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return "subprocess"
    return "forkserver"


def _start(proc) -> None:
    """``proc.start()``, also from a daemonic process (a Dask nanny's worker).

    multiprocessing refuses children in daemonic processes so that they cannot outlive it. A task
    process made by the fork server is not a child of this process, and it ends by itself when the
    fork server (which ends with this process) goes away (see ``_watch_parent``), so the flag is
    lifted for the call.
    """
    current = multiprocessing.process.current_process()
    if not current.daemon:
        proc.start()
        return
    with _FS_LOCK:
        config = current._config
        config["daemon"] = False
        try:
            proc.start()
        finally:
            config["daemon"] = True


def run_isolated(
    task: Mapping[str, Any], *, isolation: str = "auto", cancel: threading.Event | None = None
) -> dict[str, Any] | None:
    """Run ``task`` in a process of its own; kill it at its hard timeout.

    Returns the row, or ``None`` when ``cancel`` was set before the task ended (the task is then
    not recorded, so a resumed run does it again).
    """
    mode = _isolation_for(task.get("isolation") or isolation)
    if mode == "inline":
        t0 = time.perf_counter()
        row = execute_task(task)
        row["task_time_s"] = time.perf_counter() - t0
        return row
    fd, log_path = tempfile.mkstemp(prefix="mobopt-task-", suffix=".log")
    os.close(fd)
    try:
        if mode == "forkserver":
            return _run_forkserver(task, log_path, cancel)
        return _run_subprocess(task, log_path, cancel)
    finally:
        try:
            os.unlink(log_path)
        except OSError:
            pass


#: Seconds a task process may take to start (fork server start-up, interpreter and imports)
#: before the hard timeout of the task itself starts counting.
STARTUP_TIMEOUT = 300.0


def _run_forkserver(task, log_path, cancel) -> dict[str, Any] | None:
    ctx = _forkserver_context(list(task.get("preload") or preload_modules()))
    recv, send = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_fork_child, args=(dict(task), send, log_path), name="mobopt-task")
    t_start = time.monotonic()
    _start(proc)
    send.close()
    t0 = None  # set when the task process reports that it has started
    deadline = t_start + STARTUP_TIMEOUT
    try:
        while True:
            if recv.poll(0.05):
                try:
                    msg = recv.recv()
                except EOFError:  # the process died without sending
                    proc.join(5)
                    tail = _tail(log_path)
                    return _failed_row(
                        task,
                        stop="error",
                        task_time=time.monotonic() - (t0 or t_start),
                        message=f"crashed: task process {_describe_exit(proc.exitcode)}"
                        + (f"\n{tail}" if tail else ""),
                    )
                if msg == "started":
                    t0 = time.monotonic()
                    deadline = t0 + hard_timeout(task)
                    continue
                proc.join(10)
                msg["task_time_s"] = time.monotonic() - (t0 or t_start)
                return msg
            if cancel is not None and cancel.is_set():
                proc.kill()
                proc.join(5)
                return None
            if time.monotonic() > deadline:
                proc.kill()
                proc.join(5)
                if t0 is None:
                    return _failed_row(
                        task,
                        stop="error",
                        task_time=time.monotonic() - t_start,
                        message=f"crashed: the task process did not start within {STARTUP_TIMEOUT:g} s",
                    )
                return _failed_row(
                    task,
                    stop="time_limit",
                    message=_timeout_message(task),
                    task_time=time.monotonic() - t0,
                )
    finally:
        recv.close()
        if proc.is_alive():  # pragma: no cover - defensive
            proc.kill()
            proc.join(1)


def _run_subprocess(task, log_path, cancel) -> dict[str, Any] | None:
    fd, out_path = tempfile.mkstemp(prefix="mobopt-row-", suffix=".json")
    os.close(fd)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [p for p in sys.path if p] + [env.get("PYTHONPATH", "")]
    ).rstrip(os.pathsep)
    t_start = time.monotonic()
    started = out_path + ".started"
    with open(log_path, "ab") as log:
        proc = subprocess.Popen(
            [sys.executable, "-m", "mobopt.benchmarks.executors", out_path],
            stdin=subprocess.PIPE,
            stdout=log,
            stderr=log,
            env=env,
            start_new_session=True,
        )
    try:
        proc.stdin.write(json.dumps(dict(task)).encode())
        proc.stdin.close()
        t0 = None
        deadline = t_start + STARTUP_TIMEOUT
        while proc.poll() is None:
            if t0 is None and os.path.exists(started):
                t0 = time.monotonic()
                deadline = t0 + hard_timeout(task)
            if cancel is not None and cancel.is_set():
                _kill_group(proc)
                return None
            if time.monotonic() > deadline:
                _kill_group(proc)
                if t0 is None:
                    return _failed_row(
                        task,
                        stop="error",
                        task_time=time.monotonic() - t_start,
                        message=f"crashed: the task process did not start within {STARTUP_TIMEOUT:g} s",
                    )
                return _failed_row(
                    task,
                    stop="time_limit",
                    message=_timeout_message(task),
                    task_time=time.monotonic() - t0,
                )
            time.sleep(0.05)
        t0 = t0 or t_start
        try:
            with open(out_path, encoding="utf-8") as fh:
                row = json.load(fh)
        except (OSError, ValueError):
            tail = _tail(log_path)
            return _failed_row(
                task,
                stop="error",
                task_time=time.monotonic() - t0,
                message=f"crashed: task process {_describe_exit(proc.returncode)}"
                + (f"\n{tail}" if tail else ""),
            )
        row["task_time_s"] = time.monotonic() - t0
        return row
    finally:
        if proc.poll() is None:
            _kill_group(proc)
        for path in (out_path, started):
            try:
                os.unlink(path)
            except OSError:
                pass


def _kill_group(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (OSError, AttributeError):
        proc.kill()
    try:
        proc.wait(5)
    except subprocess.TimeoutExpired:  # pragma: no cover
        pass


def _subprocess_main(out_path: str) -> int:
    task = json.loads(sys.stdin.read())
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _watch_parent()
    _warm_up(task)
    Path(out_path + ".started").touch()
    row = execute_task(task)
    tmp = out_path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as fh:
        json.dump(row, fh)
    os.replace(tmp, out_path)
    return 0


# ---------------------------------------------------------------------------------------------
# executors: many tasks at once


class LocalExecutor:
    """``workers`` tasks at a time, each in its own process, from threads of this process."""

    name = "local"

    def __init__(self, workers: int = 1, *, isolation: str = "auto"):
        self.workers = max(1, int(workers))
        self.isolation = isolation

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def describe(self) -> str:
        return f"local process pool, {self.workers} worker{'s' if self.workers != 1 else ''}"

    def run(
        self,
        tasks: list[Mapping[str, Any]],
        on_row: Callable[[dict], None],
        on_start: Callable[[Mapping[str, Any]], None] | None = None,
    ) -> None:
        """Run ``tasks``; call ``on_row(row)`` in this thread as each one finishes."""
        cancel = threading.Event()
        pool = ThreadPoolExecutor(max_workers=self.workers, thread_name_prefix="mobopt-bench")

        def job(t):
            if cancel.is_set():
                return None
            if on_start:
                on_start(t)
            return run_isolated(t, isolation=self.isolation, cancel=cancel)

        futures = [pool.submit(job, t) for t in tasks]
        try:
            for fut in as_completed(futures):
                row = fut.result()
                if row is not None:
                    on_row(row)
        except BaseException:
            cancel.set()
            for f in futures:
                f.cancel()
            pool.shutdown(wait=True, cancel_futures=True)
            raise
        pool.shutdown(wait=True)


class DaskExecutor:
    """One Dask task per benchmark task, on a running scheduler or a local cluster.

    Each Dask task runs :func:`run_isolated`, so the rows are those of :class:`LocalExecutor`.
    Workers of a remote cluster need mobopt (and any suite plugins) installed at the same paths.
    """

    name = "dask"

    def __init__(
        self,
        address: str | None = None,
        workers: int = 1,
        *,
        isolation: str = "auto",
        processes: bool = True,
    ):
        self.address = address
        self.workers = max(1, int(workers))
        self.isolation = isolation
        self.processes = processes  # local cluster: worker processes (True) or threads of this one
        self.client = None
        self.cluster = None

    def __enter__(self):
        try:
            import dask
            from dask.distributed import Client, LocalCluster
        except ImportError:
            from mobopt.core.errors import SolverUnavailableError

            raise SolverUnavailableError(
                "Dask execution needs dask[distributed]: pip install 'dask[distributed]'"
            ) from None
        if self.address:
            try:
                self.client = Client(self.address, timeout=5)
            except (OSError, TimeoutError, ValueError) as exc:
                from mobopt.core.errors import InstanceError

                raise InstanceError(
                    f"cannot reach the Dask scheduler at {self.address} "
                    f"({exc.__class__.__name__}: {exc})",
                    "--scheduler",
                ) from None
        else:
            # non-daemonic workers may start the per-task processes with the fork server
            with dask.config.set({"distributed.worker.daemon": False}):
                self.cluster = LocalCluster(
                    n_workers=self.workers,
                    threads_per_worker=1,
                    processes=self.processes,
                    dashboard_address=None,
                    silence_logs=40,
                )
            self.client = Client(self.cluster)
        return self

    def __exit__(self, *exc):
        if self.client is not None:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()
        return False

    def describe(self) -> str:
        if self.address:
            return f"Dask scheduler at {self.address}"
        kind = "" if self.processes else " (threads)"
        return f"Dask LocalCluster{kind}, {self.workers} worker{'s' if self.workers != 1 else ''}"

    def run(
        self,
        tasks: list[Mapping[str, Any]],
        on_row: Callable[[dict], None],
        on_start: Callable[[Mapping[str, Any]], None] | None = None,
    ) -> None:
        from dask.distributed import as_completed as dask_completed

        token = os.urandom(4).hex()
        futures = {}
        for t in tasks:
            key = f"mobopt-bench-{sha1(t['task_id'].encode()).hexdigest()[:16]}-{token}"
            fut = self.client.submit(
                run_isolated, dict(t), isolation=self.isolation, key=key, pure=False
            )
            futures[fut] = t
        try:
            for fut in dask_completed(list(futures)):
                t = futures[fut]
                try:
                    row = fut.result()
                except Exception as exc:  # the worker itself was lost
                    row = _failed_row(
                        t,
                        stop="error",
                        task_time=0.0,
                        message=f"crashed: Dask could not run the task ({exc.__class__.__name__}: {exc})",
                    )
                if row is not None:
                    on_row(row)
        except BaseException:
            self.client.cancel(list(futures))
            raise


def make_executor(
    *, workers: int = 1, scheduler: str | None = None, dask: bool = False, isolation: str = "auto"
):
    """The executor the CLI options ask for."""
    if scheduler or dask:
        return DaskExecutor(scheduler, workers, isolation=isolation)
    return LocalExecutor(workers, isolation=isolation)


if __name__ == "__main__":  # the ``subprocess`` isolation's task process
    sys.exit(_subprocess_main(sys.argv[1]))
