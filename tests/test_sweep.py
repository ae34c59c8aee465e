"""Parameter sweeps (wetdem.sweep): executors agree, interrupted sweeps resume, errors recorded.

References: the task called directly in this process (the sweep must return and store the very
same numbers, bit for bit), call-count files the tasks write (to prove what was and was not
recomputed), and the files in the cache directory (one per task, never half-written).
"""

from __future__ import annotations

import concurrent.futures as cf
import json
import os
import subprocess
import sys
import time
import uuid
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import random_gas

import wetdem as wd
from wetdem.sweep import expand_grid, load_result, sweep, task_key

TESTS = Path(__file__).resolve().parent


# ---------------------------------------------------------------------------- tasks
# Module-level, so that spawned workers import them by name (as the user's own tasks).


def bridge_task(suction, gap, seed):
    """Exact Young-Laplace bridge between two spheres with seeded radii; a negative suction
    makes wetdem.capillary.evaluate raise (a real failing task)."""
    r = np.random.default_rng(seed).uniform(0.9e-3, 1.1e-3, 2)
    out = wd.capillary.evaluate("young_laplace", r[0], r[1], gap, suction=suction)
    return {
        "force": out["force"],
        "volume": out["volume"],
        "rupture_distance": out["rupture_distance"],
        "radii": r,
        "threads": wd.get_num_threads(),
    }


def settle_task(n, steps, seed):
    """A tiny periodic Scene: n spheres with seeded random velocities, run ``steps`` steps."""
    pos, radii, edge = random_gas(n, 0.4e-3, 0.6e-3, solid_fraction=0.3, seed=seed)
    vel = np.random.default_rng(seed).normal(0, 0.05, pos.shape)
    scene = wd.Scene(
        pos, radii, wd.Material.linear(young=50e6), wd.PeriodicCell(edge), velocities=vel
    )
    scene.run(steps)
    return {
        "positions": np.array(scene.positions),
        "velocities": np.array(scene.velocities),
        "kinetic": scene.energy()["kinetic_translational"],
        "step": scene.step,
        "threads": wd.get_num_threads(),
    }


def counted_task(x, calls_dir, delay, seed):
    """A bridge force that leaves one file per call in calls_dir (the call counter)."""
    Path(calls_dir, f"{x}-{seed}-{os.getpid()}-{uuid.uuid4().hex}").touch()
    time.sleep(delay)
    out = wd.capillary.evaluate("young_laplace", 1e-3, 1e-3, 1e-6 * x, suction=1e3)
    return {"force": out["force"], "x2": x * x}


def crash_once_task(x, flag_dir, seed):
    """Kills its worker process the first time x == 0 runs (as the OOM killer would)."""
    flag = Path(flag_dir, "crashed")
    if x == 0 and not flag.exists():
        flag.touch()
        os._exit(3)
    return {"y": float(x + seed)}


def calls(calls_dir) -> dict:
    out = {}
    for f in Path(calls_dir).iterdir():
        x, seed = (int(v) for v in f.name.split("-")[:2])
        out[(x, seed)] = out.get((x, seed), 0) + 1
    return out


@pytest.fixture
def threads():
    with cf.ThreadPoolExecutor(2) as ex:
        yield ex


@pytest.fixture(scope="module")
def dask_client():
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        yield client


# ---------------------------------------------------------------------------- executors

BRIDGE_GRID = {"suction": [-1.0, 1e3, 2e4], "gap": [0.0, 2e-5]}
SETTLE_GRID = [{"n": 12, "steps": 200}, {"n": 12, "steps": 400}]
SEEDS = [0, 1]
COMPARE = ["suction", "gap", "seed", "force", "volume", "rupture_distance", "threads"]


def check_bridges(df, cache):
    """Rows against direct calls of the task; failures from the negative suction."""
    assert len(df) == 12
    assert list(df[["suction", "gap", "seed"]].itertuples(index=False, name=None)) == [
        (s, g, k) for s in BRIDGE_GRID["suction"] for g in BRIDGE_GRID["gap"] for k in SEEDS
    ]
    for row in df.itertuples():
        if row.suction < 0:
            assert row.status == "failed" and np.isnan(row.force)
            assert row.error == "ValueError: suction must be >= 0 (s = u_a - u_w)"
            rec = json.loads(Path(row.path).read_text())
            assert rec["error"]["type"] == "ValueError"
            assert "capillary.py" in rec["error"]["traceback"]
            assert rec["params"] == {"suction": row.suction, "gap": row.gap}
            assert not Path(row.path).with_suffix("").with_suffix(".npz").exists()
            continue
        assert row.status == "ok" and pd.isna(row.error)
        ref = bridge_task(row.suction, row.gap, row.seed)  # reference: the direct call
        assert row.force == ref["force"] and row.volume == ref["volume"]
        assert row.threads == 1
        stored = load_result(row.path)
        assert np.array_equal(stored["radii"], ref["radii"])
        assert stored["force"] == ref["force"]
        assert stored["__wetdem_sweep__"]["params"] == {"suction": row.suction, "gap": row.gap}
        assert Path(row.path).parent == cache
    assert (df.status == "ok").sum() == 8
    assert (
        len(list(cache.glob("bridge_task-*.npz"))) == 8
        and len(list(cache.glob("bridge_task-*.error.json"))) == 4
    )
    assert not list(cache.glob("*.tmp"))


def check_settle(df, threads):
    assert list(df.status) == ["ok"] * 4 and list(df.threads) == [threads] * 4
    for row in df.itertuples():
        with wd.num_threads(1):  # reference: direct call (kernel bit-identical across threads)
            ref = settle_task(row.n, row.steps, row.seed)
        got = load_result(row.path)
        assert np.array_equal(got["positions"], ref["positions"])
        assert np.array_equal(got["velocities"], ref["velocities"])
        assert row.kinetic == ref["kinetic"] and row.step == row.steps


@pytest.fixture(scope="module")
def local_pool_results(tmp_path_factory):
    cache = tmp_path_factory.mktemp("pool")
    bridges = sweep(bridge_task, BRIDGE_GRID, seeds=SEEDS, cache_dir=cache, progress=False)
    settle = sweep(
        settle_task, SETTLE_GRID, seeds=SEEDS, cache_dir=cache, threads_per_task=2, progress=False
    )
    return cache, bridges, settle


def test_local_pool(local_pool_results):
    # Default executor: spawn process pool; threads_per_task=2 gives 1 worker with 2 threads.
    cache, bridges, settle = local_pool_results
    check_bridges(bridges, cache)
    check_settle(settle, threads=2)
    assert not bridges.cached.any() and not settle.cached.any()


def test_dask_local_cluster_same_results(dask_client, local_pool_results, tmp_path):
    # Reference: the local pool's table; the Dask LocalCluster (2 processes, 1 thread each)
    # must give the same rows, values bit for bit, and the same keys.
    _, bridges_pool, settle_pool = local_pool_results
    bridges = sweep(
        bridge_task,
        BRIDGE_GRID,
        seeds=SEEDS,
        executor=dask_client,
        cache_dir=tmp_path,
        progress=False,
    )
    check_bridges(bridges, tmp_path)
    settle = sweep(
        settle_task,
        SETTLE_GRID,
        seeds=SEEDS,
        executor=dask_client,
        cache_dir=tmp_path,
        progress=False,
    )
    check_settle(settle, threads=1)
    cols = COMPARE + ["status", "error", "key"]
    assert bridges[cols].equals(bridges_pool[cols])
    cols = ["n", "steps", "seed", "kinetic", "step", "status", "key"]
    assert settle[cols].equals(settle_pool[cols])
    # a second run on the same cache reads every finished task back, computes nothing new
    again = sweep(
        bridge_task,
        BRIDGE_GRID,
        seeds=SEEDS,
        executor=dask_client,
        cache_dir=tmp_path,
        progress=False,
        retry_failed=False,
    )
    assert again.cached.all() and again[COMPARE].equals(bridges[COMPARE])


def test_any_executor_thread_pool(threads, tmp_path):
    # A ThreadPoolExecutor runs in this process: same values as direct calls.
    df = sweep(
        bridge_task, BRIDGE_GRID, seeds=SEEDS, executor=threads, cache_dir=tmp_path, progress=False
    )
    assert (df.status == "ok").sum() == 8
    ok = df[df.status == "ok"]
    for row in ok.itertuples():
        assert row.force == bridge_task(row.suction, row.gap, row.seed)["force"]


# ---------------------------------------------------------------------------- resume


KILLED = """
import sys
sys.path.insert(0, {tests!r})
from concurrent.futures import ThreadPoolExecutor
from test_sweep import counted_task
from wetdem.sweep import sweep
with ThreadPoolExecutor(1) as ex:
    sweep(counted_task, {grid!r}, executor=ex, cache_dir={cache!r}, progress=False)
print("finished")
"""


def test_killed_sweep_resumes_without_recomputing(tmp_path):
    # A sweep in a subprocess is SIGKILLed (by its PID) once 3 of 10 tasks have finished;
    # the rerun must read those 3 back and compute only the others. Reference: the call
    # files each task writes, and the direct evaluation of each task's force.
    cache, calls_dir = tmp_path / "cache", tmp_path / "calls"
    calls_dir.mkdir()
    n = 10
    grid = {"x": list(range(n)), "calls_dir": [str(calls_dir)], "delay": [0.3]}
    script = KILLED.format(tests=str(TESTS), grid=grid, cache=str(cache))
    # cwd: not the repository root, whose source tree (no compiled core) would shadow the
    # installed package for "python -c"
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, cwd=TESTS)
    try:
        deadline = time.monotonic() + 60
        while len(list(cache.glob("*.npz"))) < 3:
            assert proc.poll() is None, "the sweep ended before it could be killed"
            assert time.monotonic() < deadline, "the sweep did not finish 3 tasks in 60 s"
            time.sleep(0.02)
    finally:
        proc.kill()  # SIGKILL to this one PID, which we started
        out, _ = proc.communicate()
    assert b"finished" not in out
    finished = {p.name for p in cache.glob("*.npz")}
    before = calls(calls_dir)
    assert 3 <= len(finished) < n
    assert len(finished) <= sum(before.values()) <= len(finished) + 1  # one may be in flight

    with cf.ThreadPoolExecutor(2) as ex:
        df = sweep(counted_task, grid, executor=ex, cache_dir=cache, progress=False)
    assert list(df.status) == ["ok"] * n
    assert {Path(p).name for p in df.path[df.cached]} == finished
    after = calls(calls_dir)
    for row in df.itertuples():
        key = (row.x, row.seed)
        if Path(row.path).name in finished:
            assert after[key] == 1, f"task {key} finished before the kill but was rerun"
        else:
            assert after[key] == before.get(key, 0) + 1
        ref = wd.capillary.evaluate("young_laplace", 1e-3, 1e-3, 1e-6 * row.x, suction=1e3)
        assert row.force == ref["force"] and row.x2 == row.x**2
    # a third run computes nothing
    with cf.ThreadPoolExecutor(2) as ex:
        df = sweep(counted_task, grid, executor=ex, cache_dir=cache, progress=False)
    assert df.cached.all() and calls(calls_dir) == after


def test_half_written_files_are_not_taken_as_finished(threads, tmp_path):
    # Deterministic interruption: a truncated result under the final name (what a non-atomic
    # writer killed mid-write leaves) and a leftover temp file must both be recomputed.
    calls_dir = tmp_path / "calls"
    calls_dir.mkdir()
    grid = {"x": [1, 2, 3], "calls_dir": [str(calls_dir)], "delay": [0.0]}
    df = sweep(counted_task, grid, executor=threads, cache_dir=tmp_path, progress=False)
    first, second = Path(df.path[0]), Path(df.path[1])
    data = first.read_bytes()
    first.write_bytes(data[: len(data) // 2])
    second.rename(second.with_name(second.name + ".1234-abcd.tmp"))
    df2 = sweep(counted_task, grid, executor=threads, cache_dir=tmp_path, progress=False)
    assert list(df2.cached) == [False, False, True]
    assert calls(calls_dir) == {(1, 0): 2, (2, 0): 2, (3, 0): 1}
    assert load_result(first)["force"] == df.force[0] and df2.force.equals(df.force)


def test_crashed_worker_is_reported_then_retried(tmp_path):
    # A worker process that dies (os._exit) breaks the default pool: its task and the ones
    # queued behind it are reported failed (not lost, not hanging); a rerun completes them.
    grid = {"x": [0, 1, 2], "flag_dir": [str(tmp_path)]}
    cache = tmp_path / "cache"
    df = sweep(crash_once_task, grid, cache_dir=cache, max_workers=1, progress=False)
    assert df.status[0] == "failed" and "BrokenProcessPool" in df.error[0]
    assert (tmp_path / "crashed").exists()
    df = sweep(crash_once_task, grid, cache_dir=cache, max_workers=1, progress=False)
    assert list(df.status) == ["ok"] * 3 and list(df.y) == [0.0, 1.0, 2.0]
    assert not list(cache.glob("*.error.json"))  # stale errors removed on success


def test_failed_tasks_retry_or_report(threads, tmp_path):
    # retry_failed=False reports the recorded error without running; the default reruns.
    calls_dir = tmp_path / "calls"
    calls_dir.mkdir()
    grid = {"x": [1, 2], "calls_dir": [str(calls_dir)], "delay": [0.0]}
    sweep(counted_task, grid, executor=threads, cache_dir=tmp_path, progress=False)
    grid["x"] = [1, 2, "three"]  # "three" * "three" raises TypeError inside the task
    df = sweep(counted_task, grid, executor=threads, cache_dir=tmp_path, progress=False)
    assert list(df.status) == ["ok", "ok", "failed"] and df.cached.tolist() == [True, True, False]
    assert df.error[2].startswith("TypeError: ")
    n = len(list(calls_dir.iterdir()))
    df = sweep(
        counted_task, grid, executor=threads, cache_dir=tmp_path, progress=False, retry_failed=False
    )
    assert df.cached.all() and df.error[2].startswith("TypeError: ")
    assert len(list(calls_dir.iterdir())) == n
    sweep(counted_task, grid, executor=threads, cache_dir=tmp_path, progress=False)
    assert len(list(calls_dir.iterdir())) == n + 1


# ---------------------------------------------------------------------------- keys, table


def test_task_key_stable():
    # Reference: the key must not depend on dict order, numpy scalar types, the process or
    # PYTHONHASHSEED, and must change with any parameter, the seed, the version or the task.
    k = task_key(bridge_task, {"suction": 1e3, "gap": 0.0}, 0)
    assert k == task_key(bridge_task, {"gap": np.float64(0.0), "suction": np.float32(1e3)}, 0)
    assert k != task_key(bridge_task, {"suction": 1e3, "gap": 1e-9}, 0)
    assert k != task_key(bridge_task, {"suction": 1e3, "gap": 0.0}, 1)
    assert k != task_key(bridge_task, {"suction": 1e3, "gap": 0.0}, 0, version=2)
    assert k != task_key(settle_task, {"suction": 1e3, "gap": 0.0}, 0)
    code = (
        f"import sys; sys.path.insert(0, {str(TESTS)!r}); from test_sweep import bridge_task;"
        "from wetdem.sweep import task_key;"
        "print(task_key(bridge_task, {'suction': 1e3, 'gap': 0.0}, 0))"
    )
    env = dict(os.environ, PYTHONHASHSEED="12345")
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, check=True, cwd=TESTS
    )
    # last line: an editable install's rebuild-on-import may print before it
    assert out.stdout.decode().strip().splitlines()[-1] == k


def test_grid_forms_and_summary(threads, tmp_path, capfd):
    # Cartesian product order (last name fastest); list-of-dicts grids may differ in keys
    # (missing -> NaN); a custom summary; a summary key that clashes with a column is
    # renamed; the progress bar writes to stderr, and nothing with progress=False.
    points = expand_grid({"a": [1, 2], "b": ["u", "v", "w"]})
    assert len(points) == 6 and points[1] == {"a": 1, "b": "v"} and points[3]["a"] == 2
    df = sweep(
        task_with_defaults,
        [{"a": 1}, {"a": 2, "b": 5}],
        executor=threads,
        cache_dir=tmp_path,
        progress=False,
    )
    assert np.isnan(df.b[0]) and df.b[1] == 5 and list(df.s) == [3, 7]
    df = sweep(
        bridge_task,
        {"suction": [1e3, 2e3], "gap": [0.0]},
        seeds=[3],
        executor=threads,
        cache_dir=tmp_path,
        summary=summary_force_mN,
        progress=True,
    )
    assert "sweep bridge_task" in capfd.readouterr().err
    for row in df.itertuples():
        ref = bridge_task(row.suction, 0.0, 3)  # reference: the direct call
        assert row.force_mN == 1e3 * float(ref["force"]) and row.result_seed == 3
    assert "force" not in df.columns
    assert list(df.columns[:3]) == ["suction", "gap", "seed"]
    sweep(
        bridge_task,
        {"suction": [1e3], "gap": [0.0]},
        executor=threads,
        cache_dir=tmp_path / "q",
        progress=False,
    )
    assert capfd.readouterr().err == ""


def summary_force_mN(result):
    return {"force_mN": 1e3 * float(result["force"]), "seed": 3}


def task_with_defaults(a, seed, b=2):
    return {"s": a + b + seed}


# ---------------------------------------------------------------------------- bad input


def not_picklable_summary_holder():
    return lambda result: {}


@pytest.mark.parametrize(
    "kwargs, exc, match",
    [
        ({"grid": {}}, ValueError, "grid is empty"),
        ({"grid": []}, ValueError, "grid is an empty list"),
        ({"grid": {"suction": []}}, ValueError, r"grid\['suction'\] is an empty list"),
        ({"grid": {"suction": 1e3}}, TypeError, r"grid\['suction'\] must be a list"),
        ({"grid": "suction"}, TypeError, "grid must be a dict of lists or a list of dicts"),
        ({"grid": [{"suction": 1.0}, 3]}, TypeError, r"grid\[1\] must be a dict"),
        ({"grid": {"suction": [1.0, 1.0]}}, ValueError, "same parameter set"),
        ({"grid": {"seed": [1]}}, ValueError, "'seed' is reserved"),
        ({"grid": {"suction": [object()]}}, TypeError, "hashed stably"),
        ({"grid": {"suction": [float("nan")]}}, ValueError, "finite"),
        ({"grid": {"temperature": [1.0]}}, TypeError, "cannot be called with the grid"),
        ({"task": 3}, TypeError, "task must be callable"),
        ({"task": lambda suction, seed: {}}, TypeError, "lambda or a local function"),
        ({"summary": not_picklable_summary_holder()}, TypeError, "summary .* cannot be pickled"),
        ({"summary": "force"}, TypeError, "summary must be callable"),
        ({"seeds": 3}, TypeError, r"seeds must be a sequence of ints \(e\.g\. range\(3\)\)"),
        ({"seeds": []}, ValueError, "seeds is empty"),
        ({"seeds": [0, -1]}, ValueError, "seeds must be ints >= 0"),
        ({"seeds": [1, 1]}, ValueError, "seeds has duplicates"),
        ({"threads_per_task": 0}, ValueError, "threads_per_task"),
        ({"max_workers": 0}, ValueError, "max_workers"),
        ({"executor": "dask"}, TypeError, "executor must be None"),
    ],
)
def test_bad_input_is_refused_before_running(tmp_path, kwargs, exc, match):
    args = {"task": task_with_defaults, "grid": {"a": [1]}}
    if "grid" in kwargs and "task" not in kwargs:
        args["task"] = bridge_task_no_gap
    args.update(kwargs)
    with pytest.raises(exc, match=match):
        sweep(args.pop("task"), args.pop("grid"), cache_dir=tmp_path / "c", progress=False, **args)
    assert not (tmp_path / "c").exists()  # nothing created, nothing run


def bridge_task_no_gap(suction, seed):
    return bridge_task(suction, 0.0, seed)


def test_local_function_refused_with_thread_pool(threads, tmp_path):
    def local(a, seed):
        return {}

    with pytest.raises(TypeError, match="test_local_function_refused.*local function"):
        sweep(local, {"a": [1]}, executor=threads, cache_dir=tmp_path, progress=False)
