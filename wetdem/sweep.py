"""Parameter sweeps that run on one machine or on a cluster, cached and resumable.

:func:`sweep` runs a task (a pure, seeded function) over a grid of parameters and seeds, writes
each result to its own file and gathers the summaries into a pandas DataFrame. See its
docstring for the executors (local process pool, any ``concurrent.futures.Executor``, a Dask
``distributed.Client``, SLURM/PBS through dask-jobqueue).
"""

from __future__ import annotations

import concurrent.futures as cf
import hashlib
import inspect
import io as _io
import itertools
import json
import math
import multiprocessing
import numbers
import os
import pickle
import socket
import time
import traceback
import uuid
from pathlib import Path

import numpy as np

from . import _validate as _v

__all__ = ["sweep", "load_result", "task_key", "expand_grid"]

_META = "__wetdem_sweep__"  # npz entry holding the JSON metadata of a result file
_FORMAT = "wetdem-sweep-result"
_RESERVED = ("seed", "status", "cached", "error", "wall_time", "key", "path")


# ---------------------------------------------------------------------------- grid and keys
def _canonical(value, where: str):
    """JSON-able canonical form of a parameter value (for the stable hash)."""
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, np.generic):
        return _canonical(value.item(), where)
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        v = float(value)
        if not math.isfinite(v):
            raise ValueError(f"{where}: parameter values must be finite, got {value!r}")
        return v
    if isinstance(value, np.ndarray):
        return [_canonical(v, where) for v in value.tolist()] if value.ndim else value.item()
    if isinstance(value, (list, tuple)):
        return [_canonical(v, where) for v in value]
    raise TypeError(
        f"{where}: parameter values must be None, bool, int, float, str or lists/tuples/arrays "
        f"of them (to be hashed stably), got {type(value).__name__}"
    )


def expand_grid(grid) -> list[dict]:
    """The parameter sets of ``grid``: a dict name -> list of values (Cartesian product, the
    last name varying fastest) or a list of dicts (taken as they are). Raises ValueError on
    an empty grid, duplicate parameter sets or reserved names."""
    if isinstance(grid, dict):
        if not grid:
            raise ValueError(
                "grid is empty: give a dict name -> list of values, or a list of dicts"
            )
        names = list(grid)
        columns = []
        for name in names:
            values = grid[name]
            if isinstance(values, (str, bytes, dict)) or not hasattr(values, "__iter__"):
                raise TypeError(
                    f"grid[{name!r}] must be a list of values, got {type(values).__name__} "
                    f"(for a single value write [{values!r}])"
                )
            values = list(values)
            if not values:
                raise ValueError(f"grid[{name!r}] is an empty list: the grid has no points")
            columns.append(values)
        points = [dict(zip(names, combo)) for combo in itertools.product(*columns)]
    elif isinstance(grid, (list, tuple)):
        if not grid:
            raise ValueError("grid is an empty list: no parameter sets to run")
        points = []
        for k, p in enumerate(grid):
            if not isinstance(p, dict):
                raise TypeError(f"grid[{k}] must be a dict of parameters, got {type(p).__name__}")
            points.append(dict(p))
    else:
        raise TypeError(
            f"grid must be a dict of lists or a list of dicts, got {type(grid).__name__}"
        )
    seen = {}
    for k, p in enumerate(points):
        for name in p:
            if not isinstance(name, str) or not name.isidentifier():
                raise ValueError(f"grid: parameter names must be identifiers, got {name!r}")
            if name in _RESERVED:
                raise ValueError(f"grid: parameter name {name!r} is reserved ({_RESERVED})")
        c = json.dumps(
            {n: _canonical(v, f"grid point {k}, {n!r}") for n, v in p.items()}, sort_keys=True
        )
        if c in seen:
            raise ValueError(f"grid: points {seen[c]} and {k} are the same parameter set {p}")
        seen[c] = k
    return points


def _task_name(task) -> str:
    module = getattr(task, "__module__", None)
    qualname = getattr(task, "__qualname__", None)
    if module is None or qualname is None:
        raise TypeError(
            f"task must be a function defined at module level, got {type(task).__name__}"
        )
    if "<" in qualname:
        raise TypeError(
            f"task {module}.{qualname} is a lambda or a local function: sweep tasks must be "
            "functions defined with def at the top level of an importable module, so that "
            "worker processes can import them and results can be keyed by name"
        )
    return f"{module}:{qualname}"


def task_key(task, params: dict, seed: int, version=None) -> str:
    """Stable hash (24 hex digits of SHA-256) of the task's qualified name, its parameters,
    the seed and ``version``; it names the task's result file."""
    name = task if isinstance(task, str) else _task_name(task)
    ident = {
        "task": name,
        "params": {n: _canonical(v, repr(n)) for n, v in params.items()},
        "seed": int(seed),
        "version": version,
    }
    text = json.dumps(ident, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:24]


# ---------------------------------------------------------------------------- files
def _atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write to a unique temporary file beside ``path``, fsync, then rename: a killed writer
    leaves at most a ``*.tmp`` file, never a half-written result under the final name."""
    tmp = path.with_name(f"{path.name}.{os.getpid()}-{uuid.uuid4().hex[:8]}.tmp")
    try:
        with open(tmp, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def _scalar(v):
    """The Python scalar of a 0-d numeric, bool or str value, else None."""
    a = np.asarray(v)
    if a.ndim != 0 or a.dtype.kind not in "biufU":
        return None
    return a.item()


def _default_summary(result: dict) -> dict:
    out = {}
    for k, v in result.items():
        s = _scalar(v)
        if s is not None:
            out[k] = s
    return out


def _check_summary(summary) -> dict:
    if not isinstance(summary, dict):
        raise TypeError(f"summary must return a dict of scalars, got {type(summary).__name__}")
    out = {}
    for k, v in summary.items():
        a = np.asarray(v)
        if not isinstance(k, str) or a.ndim != 0 or a.dtype.kind not in "biufU":
            raise TypeError(f"summary[{k!r}] must be a numeric, bool or str scalar, got {v!r}")
        out[k] = a.item()
    return out


def _npz_bytes(result: dict, meta: dict) -> bytes:
    arrays = {}
    for k, v in result.items():
        if not isinstance(k, str) or not k or k == _META:
            raise TypeError(f"result keys must be non-empty strings other than {_META!r}: {k!r}")
        a = np.asarray(v)
        if a.dtype.kind not in "biufcUS":
            raise TypeError(
                f"result[{k!r}] has dtype {a.dtype}: results must be numeric, bool or str "
                "arrays or scalars (stored in .npz without pickle)"
            )
        arrays[k] = a
    arrays[_META] = np.array(json.dumps(meta, allow_nan=True))
    buf = _io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


def _read_meta(path: Path) -> dict | None:
    """Metadata of a finished result file, or None if it is not a complete wetdem result."""
    try:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z[_META][()]))
    except Exception:  # truncated or foreign file: not finished
        return None
    return meta if meta.get("format") == _FORMAT else None


def load_result(path) -> dict:
    """Arrays of one finished sweep result (the task's dict; 0-d entries as 0-d arrays) from
    its ``.npz`` file (the ``path`` column of the :func:`sweep` table). The metadata (task,
    parameters, seed, summary, wall time, host) is under the key ``"__wetdem_sweep__"`` as a
    dict. A file that is not a finished wetdem sweep result raises a ValueError naming it."""
    path = _v.path("path", path)
    try:
        with np.load(path, allow_pickle=False) as z:
            out = {k: z[k] for k in z.files if k != _META}
            out[_META] = json.loads(str(z[_META][()]))
    except (FileNotFoundError, IsADirectoryError, PermissionError):
        raise
    except Exception as exc:  # truncated, foreign or not an npz at all
        raise ValueError(
            f"path: {str(path)!r} is not a valid wetdem sweep result (.npz): "
            f"{type(exc).__name__}: {exc}"
        ) from None
    if not isinstance(out[_META], dict) or out[_META].get("format") != _FORMAT:
        raise ValueError(f"path: {str(path)!r} is not a wetdem sweep result (no sweep metadata)")
    return out


def _error_record(exc: BaseException, tb: str | None = None) -> dict:
    return {
        "type": type(exc).__name__,
        "message": str(exc),
        "traceback": tb
        if tb is not None
        else "".join(traceback.format_exception(type(exc), exc, exc.__traceback__)),
    }


def _write_error(path: Path, spec: dict, error: dict, wall_time) -> None:
    record = {
        "format": _FORMAT + "-error",
        "task": spec["name"],
        "params": spec["canonical"],
        "seed": spec["seed"],
        "key": spec["key"],
        "wall_time": wall_time,
        "host": socket.gethostname(),
        "pid": os.getpid(),
        "error": error,
    }
    _atomic_write_bytes(path, json.dumps(record, indent=1, default=repr).encode("utf-8"))


# ---------------------------------------------------------------------------- worker side
def _init_worker(threads):
    from .threads import set_num_threads

    set_num_threads(threads)


def _run_one(spec: dict) -> dict:
    """Run one task in a worker: call it, write its result (or its error) file, return the
    summary record. Never raises for a failure of the task itself."""
    if spec["threads"] is not None:
        from .threads import set_num_threads

        set_num_threads(spec["threads"])
    result_path = Path(spec["result_path"])
    error_path = Path(spec["error_path"])
    t0 = time.perf_counter()
    try:
        result = spec["task"](**spec["params"], seed=spec["seed"])
        wall = time.perf_counter() - t0
        if not isinstance(result, dict):
            raise TypeError(
                f"task {spec['name']} must return a dict of arrays, got {type(result).__name__}"
            )
        summarise = spec["summary"]
        summary = _check_summary(summarise(result) if summarise else _default_summary(result))
        meta = {
            "format": _FORMAT,
            "task": spec["name"],
            "params": spec["canonical"],
            "seed": spec["seed"],
            "key": spec["key"],
            "version": spec["version"],
            "summary": summary,
            "wall_time": wall,
            "host": socket.gethostname(),
            "pid": os.getpid(),
            "finished": time.time(),
        }
        data = _npz_bytes(result, meta)
        _atomic_write_bytes(result_path, data)
    except Exception as exc:
        wall = time.perf_counter() - t0
        error = _error_record(exc)
        _write_error(error_path, spec, error, wall)
        return {"status": "failed", "error": error, "wall_time": wall, "summary": {}}
    error_path.unlink(missing_ok=True)  # a stale error from an earlier attempt
    # the summary goes through JSON as in the file, so fresh and cached rows are identical
    return {
        "status": "ok",
        "error": None,
        "wall_time": wall,
        "summary": json.loads(json.dumps(summary, allow_nan=True)),
    }


# ---------------------------------------------------------------------------- parent side
def _is_dask_client(executor) -> bool:
    cls = type(executor)
    return cls.__module__.split(".")[0] == "distributed" and cls.__name__ == "Client"


def _n_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def sweep(
    task,
    grid,
    *,
    executor=None,
    cache_dir="wetdem-sweep",
    seeds=(0,),
    threads_per_task: int = 1,
    progress: bool = True,
    max_workers: int | None = None,
    summary=None,
    version=None,
    retry_failed: bool = True,
):
    """Run ``task(**params, seed=seed)`` for every parameter set of ``grid`` and every seed;
    cache each result in its own file; return one table row per (parameter set, seed).

    Each task is a pure, seeded function defined at the top level of an importable module
    (so that worker processes can import it by name), returning a dict of NumPy arrays and
    scalars (numeric, bool or str; no objects). Its result is written to
    ``cache_dir/{name}-{key}.npz`` with ``key`` = :func:`task_key` (a SHA-256 of the task's
    qualified name, the parameters, the seed and ``version``). A task whose file exists is not
    run again, so rerunning an interrupted sweep resumes it. Files are written by the worker
    to a temporary name, fsync'ed and renamed, so a sweep killed at any moment never leaves a
    half-written file that a rerun would take as finished (only ``*.tmp`` leftovers, which
    are ignored). A task that raises records its error (type, message, traceback, host) in
    ``cache_dir/{name}-{key}.error.json`` and the others go on.

    Parameters
    ----------
    task : callable
        ``task(**params, seed=int) -> dict``. Must accept every grid name and ``seed``.
    grid : dict of lists, or list of dicts
        ``{"suction": [1e3, 1e4], "law": ["toroidal", "young_laplace"]}`` runs the Cartesian
        product (last name varying fastest); a list of dicts runs those sets as given.
        Values: None, bool, int, float (finite), str, or lists/tuples/arrays of them.
    executor : None, concurrent.futures.Executor or dask distributed.Client
        None: a local ``ProcessPoolExecutor`` with the *spawn* start method (safe with
        OpenMP, which does not survive fork), ``max_workers`` workers (default
        ``cores // threads_per_task``, at most the number of tasks to run), each of which sets
        :func:`wetdem.set_num_threads` to ``threads_per_task``; it is shut down at the end.
        A ``ProcessPoolExecutor`` you pass (create it with
        ``mp_context=multiprocessing.get_context("spawn")``) and a Dask client set the
        threads per task in each call. A ``ThreadPoolExecutor`` runs the tasks in this
        process and leaves the thread count alone. Executors you pass are not shut down.
    cache_dir : str or path-like
        Directory of the result files (created if missing). On a cluster it must be on a
        file system shared by the workers and this process.
    seeds : sequence of int
        Seeds >= 0; every parameter set runs once per seed.
    threads_per_task : int
        OpenMP threads of each task (see above), an int in [1, 2**31 - 1].
    progress : bool
        Show a tqdm progress bar (finished-before tasks count as done at the start).
    max_workers : int, optional
        Workers of the default pool, an int >= 1.
    summary : callable, optional
        ``summary(result) -> dict of scalars`` computed in the worker; default: the scalar
        (0-d numeric, bool or str) entries of the result.
    version : str or int, optional
        Part of the key: change it after changing the task's code to recompute everything.
    retry_failed : bool
        Rerun tasks whose last attempt failed (default); with False their recorded error is
        reported as it is.

    Returns
    -------
    pandas.DataFrame
        One row per parameter set x seed, in grid order then seed order. Columns: the
        parameters, ``seed``, the summary values (named as in the summary; a name that clashes
        with a parameter or with the columns below gets the prefix ``result_``), ``status``
        ("ok" or "failed"), ``cached`` (True when finished in an earlier run), ``error``
        ("Type: message", missing (None or NaN) when ok), ``wall_time`` [s] of the task call,
        ``key`` and
        ``path`` (the result file, or the error file of a failed task). Full results:
        :func:`load_result` on ``path``. ``df.attrs["cache_dir"]`` is the directory.

    Raises
    ------
    TypeError
        task not callable, a lambda or local function, not picklable for a process
        executor, or not accepting the grid's names and ``seed``; bad grid types.
    ValueError
        Empty grid, duplicate points, reserved names, bad seeds or ``threads_per_task``.

    Examples
    --------
    A module ``study.py`` (tasks must be importable, and scripts that start process pools
    need the ``if __name__ == "__main__":`` guard of the spawn start method)::

        import numpy as np, wetdem as wd

        def bridge(suction, gap, seed):
            r = np.random.default_rng(seed).uniform(0.9e-3, 1.1e-3, 2)
            out = wd.capillary.evaluate("young_laplace", r[0], r[1], gap, suction=suction)
            return {"force": out["force"], "volume": out["volume"], "radii": r}

        if __name__ == "__main__":
            df = wd.sweep(bridge, {"suction": [1e3, 1e4], "gap": [0.0, 1e-5]},
                          seeds=range(3), cache_dir="bridges")
            print(df.groupby("suction")["force"].mean())

    On a Dask cluster (any ``distributed.Client``)::

        from dask.distributed import Client
        with Client("tcp://scheduler:8786") as client:
            df = wd.sweep(bridge, grid, executor=client, cache_dir="/shared/bridges")

    On SLURM or PBS with dask-jobqueue (``pip install dask-jobqueue``): one single-threaded
    Dask worker per job runs one task at a time with ``threads_per_task`` cores booked for its
    OpenMP threads::

        from dask_jobqueue import SLURMCluster   # or PBSCluster
        cluster = SLURMCluster(
            cores=1, processes=1, job_cpu=4,       # 1 task per worker, 4 cores for OpenMP
            memory="4GB", walltime="02:00:00", queue="normal",
            # PBSCluster: resource_spec="select=1:ncpus=4:mem=4GB" instead of job_cpu
        )
        cluster.scale(jobs=20)                     # or cluster.adapt(maximum_jobs=50)
        with Client(cluster) as client:
            df = wd.sweep(study.bridge, grid, executor=client, threads_per_task=4,
                          cache_dir="/scratch/me/bridges")   # shared file system

    If the allocation ends before the sweep does, run the same call again: finished tasks
    are read from ``cache_dir`` and only the rest are submitted.
    """
    try:
        import pandas as pd
    except ImportError as e:  # pragma: no cover - pandas is a test dependency
        raise ImportError("wetdem.sweep gathers its results with pandas: pip install pandas") from e

    # -- validate everything before running anything
    if not callable(task):
        raise TypeError(f"task must be callable, got {type(task).__name__}")
    name = _task_name(task)
    points = expand_grid(grid)
    if isinstance(seeds, numbers.Integral) or isinstance(seeds, (str, bytes)):
        raise TypeError(f"seeds must be a sequence of ints (e.g. range({seeds!r})), got {seeds!r}")
    seeds = list(seeds)
    if not seeds:
        raise ValueError("seeds is empty")
    for s in seeds:
        if not isinstance(s, numbers.Integral) or isinstance(s, bool) or s < 0:
            raise ValueError(f"seeds must be ints >= 0, got {s!r}")
    seeds = [int(s) for s in seeds]
    if len(set(seeds)) != len(seeds):
        raise ValueError(f"seeds has duplicates: {seeds}")
    from .threads import MAX_THREADS

    if isinstance(threads_per_task, bool) or not isinstance(threads_per_task, numbers.Integral):
        raise TypeError(f"threads_per_task must be an int >= 1, got {threads_per_task!r}")
    if not 1 <= threads_per_task <= MAX_THREADS:
        raise ValueError(
            f"threads_per_task must be an int >= 1 and <= {MAX_THREADS}, got {threads_per_task!r}"
        )
    threads_per_task = int(threads_per_task)
    if max_workers is not None:
        if isinstance(max_workers, bool) or not isinstance(max_workers, numbers.Integral):
            raise TypeError(f"max_workers must be an int >= 1, got {max_workers!r}")
        if max_workers < 1:
            raise ValueError(f"max_workers must be an int >= 1, got {max_workers!r}")
    progress = _v.flag("progress", progress)
    retry_failed = _v.flag("retry_failed", retry_failed)
    if version is not None and (isinstance(version, bool) or not isinstance(version, (str, int))):
        raise TypeError(f"version must be None, a str or an int, got {version!r}")
    cache_dir = _v.path("cache_dir", cache_dir)
    if summary is not None and not callable(summary):
        raise TypeError(f"summary must be callable, got {type(summary).__name__}")
    if executor is not None and not (
        isinstance(executor, cf.Executor) or _is_dask_client(executor)
    ):
        raise TypeError(
            "executor must be None, a concurrent.futures.Executor or a dask "
            f"distributed.Client, got {type(executor).__name__}"
        )
    try:
        sig = inspect.signature(task)
    except (TypeError, ValueError):  # builtins without a signature: let the call decide
        sig = None
    if sig is not None:
        for p in points:
            try:
                sig.bind(**p, seed=0)
            except TypeError as e:
                raise TypeError(
                    f"task {name} cannot be called with the grid's parameters "
                    f"{sorted(p)} and seed: {e}"
                ) from None
    in_process = isinstance(executor, cf.ThreadPoolExecutor)
    if not in_process and not _is_dask_client(executor):
        for what, obj in (("task", task), ("summary", summary)):
            try:
                pickle.dumps(obj)
            except Exception as e:
                raise TypeError(
                    f"{what} {getattr(obj, '__qualname__', obj)!r} cannot be pickled for the "
                    f"worker processes ({type(e).__name__}: {e}); define it with def at the top "
                    "level of an importable module"
                ) from None
    cache = Path(cache_dir)
    cache.mkdir(parents=True, exist_ok=True)
    stem = name.split(":")[-1].replace(".", "_")

    # -- one record per (point, seed); finished ones read from the cache
    records, pending = [], []
    for p in points:
        canonical = {n: _canonical(v, repr(n)) for n, v in p.items()}
        for s in seeds:
            key = task_key(name, p, s, version)
            result_path = cache / f"{stem}-{key}.npz"
            error_path = cache / f"{stem}-{key}.error.json"
            rec = {
                "params": p,
                "seed": s,
                "key": key,
                "result_path": result_path,
                "error_path": error_path,
            }
            meta = _read_meta(result_path) if result_path.exists() else None
            if meta is not None:
                if (
                    meta.get("task") != name
                    or meta.get("params") != canonical
                    or meta.get("seed") != s
                ):
                    raise RuntimeError(f"{result_path} holds another task's result (key clash)")
                rec.update(
                    status="ok",
                    error=None,
                    wall_time=meta["wall_time"],
                    summary=meta["summary"],
                    cached=True,
                )
            elif not retry_failed and error_path.exists():
                err = json.loads(error_path.read_text(encoding="utf-8"))
                rec.update(
                    status="failed",
                    error=err["error"],
                    wall_time=err["wall_time"],
                    summary={},
                    cached=True,
                )
            else:
                rec["spec"] = {
                    "task": task,
                    "name": name,
                    "params": p,
                    "canonical": canonical,
                    "seed": s,
                    "key": key,
                    "version": version,
                    "summary": summary,
                    "threads": None if in_process else threads_per_task,
                    "result_path": str(result_path),
                    "error_path": str(error_path),
                }
                pending.append(rec)
            records.append(rec)

    # -- run the rest
    from tqdm.auto import tqdm

    bar = tqdm(
        total=len(records),
        initial=len(records) - len(pending),
        desc=f"sweep {stem}",
        unit="task",
        disable=not progress,
    )
    failed = 0

    def finish(rec, fut_result=None, exc=None):
        nonlocal failed
        if exc is not None:  # the worker itself failed (crashed, killed, unpicklable...)
            error = _error_record(exc)
            try:
                _write_error(rec["error_path"], rec["spec"], error, None)
            except Exception:  # pragma: no cover - reporting must not stop the sweep
                pass
            fut_result = {"status": "failed", "error": error, "wall_time": None, "summary": {}}
        rec.update(fut_result, cached=False)
        failed += rec["status"] == "failed"
        bar.update(1)
        if failed:
            bar.set_postfix(failed=failed)

    try:
        if pending:
            if _is_dask_client(executor):
                _run_dask(executor, pending, finish)
            else:
                own = executor is None
                pool = executor
                if own:
                    workers = max_workers or max(1, _n_cores() // threads_per_task)
                    pool = cf.ProcessPoolExecutor(
                        max_workers=min(workers, len(pending)),
                        mp_context=multiprocessing.get_context("spawn"),
                        initializer=_init_worker,
                        initargs=(threads_per_task,),
                    )
                _run_futures(pool, pending, finish, own)
    finally:
        bar.close()

    # -- the table
    param_names = list(dict.fromkeys(n for p in points for n in p))
    rows = []
    for rec in records:
        row = dict.fromkeys(param_names)
        row.update(rec["params"])
        row["seed"] = rec["seed"]
        for k, v in rec["summary"].items():
            row["result_" + k if k in row or k in _RESERVED else k] = v
        err = rec["error"]
        row.update(
            status=rec["status"],
            cached=rec["cached"],
            error=None if err is None else f"{err['type']}: {err['message']}",
            wall_time=np.nan if rec["wall_time"] is None else rec["wall_time"],
            key=rec["key"],
            path=str(rec["result_path"] if rec["status"] == "ok" else rec["error_path"]),
        )
        rows.append(row)
    df = pd.DataFrame(rows)
    tail = ["status", "cached", "error", "wall_time", "key", "path"]
    df = df[[c for c in df.columns if c not in tail] + tail]
    df.attrs["cache_dir"] = str(cache)
    return df


def _run_futures(pool, pending, finish, own: bool) -> None:
    futures = {}
    ok = False
    try:
        for rec in pending:
            futures[pool.submit(_run_one, rec["spec"])] = rec
        for fut in cf.as_completed(futures):
            rec = futures[fut]
            exc = fut.exception()
            finish(rec, None if exc else fut.result(), exc)
        ok = True
    finally:
        if not ok:  # interrupted: drop what has not started; finished files stay
            for fut in futures:
                fut.cancel()
        if own:
            pool.shutdown(wait=ok, cancel_futures=not ok)


def _run_dask(client, pending, finish) -> None:
    from distributed import as_completed

    futures = {}
    ok = False
    try:
        for rec in pending:
            fut = client.submit(_run_one, rec["spec"], key=f"wetdem-sweep-{rec['key']}", pure=False)
            futures[fut.key] = (fut, rec)
        for fut in as_completed([f for f, _ in futures.values()]):
            rec = futures[fut.key][1]
            if fut.status == "finished":
                finish(rec, fut.result())
            else:
                finish(rec, None, fut.exception())
            fut.release()
        ok = True
    finally:
        if not ok:
            client.cancel([f for f, _ in futures.values()])


sweep.load_result = load_result
