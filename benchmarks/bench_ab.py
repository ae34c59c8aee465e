"""Interleaved A/B timing of two or more builds of wetdem on one kernel scene.

The machines here are shared VMs whose speed drifts by 10-40 % within minutes; a figure from
one build's run and another from the other build's run an hour apart compare the VM, not the
code. This runs the builds in turn, round after round (A, B, A, B, ...), each in a fresh
interpreter on the same cached packing, and prints for each build the minimum and the median
time per step over all its timed segments, total and split (forces, integration) by the
kernel's own timers. The minimum is the least disturbed figure; read the ratio of two builds'
minima and of their medians, both from the same invocation.

Each build is a directory that holds a ``wetdem`` package (put first on ``PYTHONPATH``), for
instance one made from a CMake build of a commit::

    mkdir -p /tmp/build_a && cp -r wetdem /tmp/build_a/
    cp /tmp/cmake_a/_core*.so /tmp/build_a/wetdem/

Usage::

    python benchmarks/bench_ab.py --scene dry10k --rounds 5 /tmp/build_a /tmp/build_b

The scenes are those of ``bench_kernel.py`` (``dry10k``, ``wet10k``, ``dry100k``, ...); the
first build that runs a scene builds its packing cache if it is missing.

``--lanes`` times one build against itself in the same way: its particle pass on the lane
path (pair sums three lanes at a time, damping and both half kicks lane by lane) and on the
per-particle path that is its exact reference (``Scene._core.lane_kicks``; the same bits)::

    python benchmarks/bench_ab.py --scene dry10k --lanes --threads 1

``--rebuild`` times the builds' neighbour search instead of their steps: each timed segment is
``--steps`` calls of ``Scene._core.rebuild()`` on the scene's packing (the pair table built from
nothing, its history carried over), and each build's pair table (pairs and images) is hashed,
so that the line says whether the builds found the same table::

    python benchmarks/bench_ab.py --scene dry10k --rebuild --steps 20 /tmp/build_a /tmp/build_b

``--stream`` times one build (the one given, else the wetdem this interpreter imports) against
itself: its pair records cached, then streamed past the cache (non-temporal stores, see
``cpp/wetdem/cache.hpp``), segment by segment in one process, the order alternating each round.
Both give the same bits; the ratio says whether the step-bytes threshold that picks one of
them (``wetdem._core.get_stream_threshold()``, 3/4 of the last-level cache by default) is on
the right side of this scene on this machine::

    python benchmarks/bench_ab.py --scene wet10k --stream --threads 2
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "probe"))

import vcpu  # noqa: E402

# One build's run: warm up, then `segments` timed runs of `steps` steps on one thread count;
# prints one JSON line with the times per step [us].
CHILD = """
import json, sys, time
import numpy as np
sys.path.insert(0, {here!r})
import bench_kernel as bk, wetdem as wd
s = bk.prepare({scene!r}, log=lambda *a: None)
s._core.run(200)
s._core.timing = True
out = {{"file": wd.__file__, "total": [], "forces": [], "integration": []}}
with wd.num_threads({threads}):
    for _ in range({segments}):
        t0 = np.array(s._core.timers)
        t = time.perf_counter()
        s._core.run({steps})
        t = time.perf_counter() - t
        dt = (np.array(s._core.timers) - t0) / {steps} * 1e6
        out["total"].append(t / {steps} * 1e6)
        out["forces"].append(float(dt[1]))
        out["integration"].append(float(dt[2]))
if s._core.error:
    raise RuntimeError(s._core.error)
print(json.dumps(out))
"""


# One build's neighbour search: `segments` timed runs of `steps` rebuilds each; prints one JSON
# line with the times per rebuild [us] and a hash of the pair table (pairs and images).
CHILD_REBUILD = """
import hashlib, json, sys, time
import numpy as np
sys.path.insert(0, {here!r})
import bench_kernel as bk, wetdem as wd
s = bk.prepare({scene!r}, log=lambda *a: None)
out = {{"file": wd.__file__, "total": []}}
with wd.num_threads({threads}):
    s._core.rebuild()
    for _ in range({segments}):
        t = time.perf_counter()
        for _ in range({steps}):
            s._core.rebuild()
        out["total"].append((time.perf_counter() - t) / {steps} * 1e6)
inter = s._core.interactions()
h = hashlib.sha256()
for k in ("i", "j", "image"):
    h.update(np.ascontiguousarray(inter[k]).tobytes())
out["table"] = h.hexdigest()[:16]
out["pairs"] = int(s._core.n_pairs)
print(json.dumps(out))
"""

# One build, its pair records cached and streamed in turn: `rounds` rounds of one segment of
# `steps` steps in each mode; prints one JSON line with the times per step [us] and, per mode,
# whether the step streamed (the kernel's own flag, read after each segment).
CHILD_STREAM = """
import json, sys, time
sys.path.insert(0, {here!r})
import bench_kernel as bk, wetdem as wd
NEVER, ALWAYS = 2**62, 0
default = wd._core.get_stream_threshold()
s = bk.prepare({scene!r}, log=lambda *a: None)
s._core.run(200)
out = {{"file": wd.__file__, "step_bytes": s._core.step_bytes, "default": default,
       "streamed_by_default": s._core.streamed_records, "cached": [], "streamed": [],
       "flag": {{"cached": [], "streamed": []}}}}
with wd.num_threads({threads}):
    for r in range({rounds}):
        for mode in (("cached", "streamed") if r % 2 == 0 else ("streamed", "cached")):
            wd._core.set_stream_threshold(NEVER if mode == "cached" else ALWAYS)
            s._core.run(2)  # (the decision is taken at the step; these settle the memos)
            t = time.perf_counter()
            s._core.run({steps})
            out[mode].append((time.perf_counter() - t) / {steps} * 1e6)
            out["flag"][mode].append(bool(s._core.streamed_records))
wd._core.set_stream_threshold(default)
if s._core.error:
    raise RuntimeError(s._core.error)
print(json.dumps(out))
"""

# One build, its particle pass on the lane path and on the per-particle path in turn
# (Scene._core.lane_kicks; the same bits): `rounds` rounds of one segment in each mode; prints
# the times per step [us], total and of the integration, and per mode the lane passes counted.
CHILD_LANES = """
import json, sys, time
import numpy as np
sys.path.insert(0, {here!r})
import bench_kernel as bk, wetdem as wd
s = bk.prepare({scene!r}, log=lambda *a: None)
s._core.run(200)
s._core.timing = True
out = {{"file": wd.__file__, "lanes": [], "per_particle": [], "integration": {{"lanes": [],
       "per_particle": []}}, "lane_steps": {{"lanes": [], "per_particle": []}}}}
with wd.num_threads({threads}):
    for r in range({rounds}):
        for mode in (("lanes", "per_particle") if r % 2 == 0 else ("per_particle", "lanes")):
            s._core.lane_kicks = mode == "lanes"
            n0, t0 = s._core.lane_steps, np.array(s._core.timers)
            t = time.perf_counter()
            s._core.run({steps})
            out[mode].append((time.perf_counter() - t) / {steps} * 1e6)
            dt = (np.array(s._core.timers) - t0) / {steps} * 1e6
            out["integration"][mode].append(float(dt[2]))
            out["lane_steps"][mode].append(s._core.lane_steps - n0)
if s._core.error:
    raise RuntimeError(s._core.error)
print(json.dumps(out))
"""


def _child(build, code):
    env = dict(os.environ)
    if build is not None:
        env["PYTHONPATH"] = str(build)
    # (from a neutral directory, so that neither the source tree nor an editable install of
    # another build is imported)
    res = subprocess.run([sys.executable, "-c", code], cwd="/", env=env, capture_output=True,
                         text=True)  # fmt: skip
    if res.returncode != 0:
        raise RuntimeError(f"build {build}: {res.stderr.strip().splitlines()[-1:]}")
    out = json.loads(res.stdout.strip().splitlines()[-1])
    if build is not None and not out["file"].startswith(str(Path(build).resolve())):
        raise RuntimeError(f"build {build}: imported wetdem from {out['file']} instead")
    return out


def run_once(build, scene, steps, segments, threads, rebuild=False):
    code = (CHILD_REBUILD if rebuild else CHILD).format(
        here=str(HERE), scene=scene, steps=steps, segments=segments, threads=threads
    )
    return _child(build, code)


def _in_process(child, what, build, scene, steps, rounds, threads, cache):
    """Run one build's two modes in one process (`child`), with the vCPU probe before and
    after; returns the child's JSON."""
    print(f"# {scene}, {threads} thread(s), {rounds} rounds x {steps} steps in each mode, "
          f"{what} in one process, load {os.getloadavg()[0]:.2f}")  # fmt: skip
    print(f"  before: {vcpu.describe(vcpu.probe(cache))}", flush=True)
    code = child.format(here=str(HERE), scene=scene, steps=steps, rounds=rounds,
                        threads=threads)  # fmt: skip
    out = _child(build, code)
    print(f"  after: {vcpu.describe(vcpu.probe(cache))}")
    return out


def _speed(ref, new):
    """The speed of `new` over `ref` (times per step, paired by round): min and median."""
    return (f"x{min(ref) / min(new):.3f} (min), "
            f"x{statistics.median(ref) / statistics.median(new):.3f} (median)")  # fmt: skip


def _wins(ref, new):
    return f"{sum(a > b for a, b in zip(ref, new))} of {len(ref)} rounds"


def stream_ab(build, scene, steps, rounds, threads, cache):
    """Print the --stream comparison; returns the child's JSON (times per step [us])."""
    out = _in_process(CHILD_STREAM, "pair records cached vs streamed", build, scene, steps,
                      rounds, threads, cache)  # fmt: skip
    for mode, want in (("cached", False), ("streamed", True)):
        if any(f != want for f in out["flag"][mode]):
            raise RuntimeError(f"the kernel did not keep the pair records {mode}")
    c, st = out["cached"], out["streamed"]
    print(f"  wetdem {out['file']}")
    print(f"  step arrays {out['step_bytes'] / 2**20:.1f} MiB; threshold "
          f"{out['default'] / 2**20:.1f} MiB, so by default the records are "
          f"{'streamed' if out['streamed_by_default'] else 'cached'}")  # fmt: skip
    print(f"  cached: {min(c):.0f} / {statistics.median(c):.0f} us per step (min / median); "
          f"streamed: {min(st):.0f} / {statistics.median(st):.0f}")  # fmt: skip
    print(f"  streaming's speed: {_speed(c, st)}; faster in {_wins(c, st)}")
    return out


def lanes_ab(build, scene, steps, rounds, threads, cache):
    """Print the --lanes comparison; returns the child's JSON (times per step [us])."""
    out = _in_process(CHILD_LANES, "particle pass on lanes vs per particle", build, scene,
                      steps, rounds, threads, cache)  # fmt: skip
    # (every step of a segment but its first and last is a middle one, on lanes when asked)
    if out["lane_steps"]["lanes"] != [steps - 1] * rounds or any(out["lane_steps"]["per_particle"]):
        raise RuntimeError(f"the kernel did not take the paths asked for: {out['lane_steps']}")
    a, b = out["per_particle"], out["lanes"]
    ia, ib = out["integration"]["per_particle"], out["integration"]["lanes"]
    med = statistics.median
    print(f"  wetdem {out['file']}")
    print(f"  per particle: {min(a):.0f} / {med(a):.0f} us per step (min / median), "
          f"integration {min(ia):.0f} / {med(ia):.0f}; lanes: {min(b):.0f} / {med(b):.0f}, "
          f"integration {min(ib):.0f} / {med(ib):.0f}")  # fmt: skip
    print(f"  the lanes' speed: {_speed(a, b)}; integration x{min(ia) / min(ib):.3f} / "
          f"x{med(ia) / med(ib):.3f}; faster in {_wins(a, b)}")  # fmt: skip
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("builds", nargs="*", help="directories that each hold a wetdem package")
    ap.add_argument("--scene", default="dry10k")
    ap.add_argument("--steps", type=int, default=200, help="steps per timed segment")
    ap.add_argument("--segments", type=int, default=5, help="timed segments per run")
    ap.add_argument("--rounds", type=int, default=5, help="runs of each build, interleaved")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument(
        "--stream", action="store_true", help="one build: pair records cached vs streamed"
    )
    ap.add_argument(
        "--lanes", action="store_true", help="one build: particle pass on lanes vs per particle"
    )
    ap.add_argument(
        "--rebuild", action="store_true",
        help="time the builds' neighbour search (--steps rebuilds a segment), not their steps",
    )  # fmt: skip
    a = ap.parse_args(argv)
    cache = Path(os.environ.get("WETDEM_BENCH_CACHE", HERE / ".cache"))
    if a.rebuild and (a.lanes or a.stream):
        ap.error("--rebuild compares builds' neighbour search: not with --lanes or --stream")
    if a.lanes:
        if len(a.builds) > 1 or a.stream:
            ap.error("--lanes compares one build with itself: give one build or none")
        build = a.builds[0] if a.builds else None
        return lanes_ab(build, a.scene, a.steps, a.rounds, a.threads, cache)
    if a.stream:
        if len(a.builds) > 1:
            ap.error("--stream compares one build with itself: give one build or none")
        build = a.builds[0] if a.builds else None
        return stream_ab(build, a.scene, a.steps, a.rounds, a.threads, cache)
    if len(a.builds) < 2:
        ap.error("give at least two builds to compare")
    keys = ("total",) if a.rebuild else ("total", "forces", "integration")
    unit = "rebuild" if a.rebuild else "step"
    times = {b: {k: [] for k in keys} for b in a.builds}
    tables = {}
    print(f"# {a.scene}, {a.threads} thread(s), {a.rounds} rounds x {a.segments} segments x "
          f"{a.steps} {unit}s, load {os.getloadavg()[0]:.2f}")  # fmt: skip
    for r in range(a.rounds):
        # (the machine's state in this round: on a shared VM a ratio means what it measured)
        print(f"  round {r}: {vcpu.describe(vcpu.probe(cache))}", flush=True)
        for b in a.builds:
            out = run_once(b, a.scene, a.steps, a.segments, a.threads, a.rebuild)
            for k in times[b]:
                times[b][k] += out[k]
            if a.rebuild:
                tables[b] = (out["table"], out["pairs"])
            print(f"  round {r}: {b}: median {statistics.median(out['total']):.0f} us/{unit}",
                  flush=True)  # fmt: skip
    ref = a.builds[0]
    if a.rebuild:
        for b in a.builds:
            print(f"  {b}: pair table {tables[b][0]} ({tables[b][1]} pairs)")
        same = len({t for t, _ in tables.values()}) == 1
        print("  pair tables: " + ("the same in every build" if same else "DIFFER"))
    print(f"build: min / median us per {unit} ({'; '.join(keys)}); ratio to the first")
    for b in a.builds:
        t = times[b]
        cols = "; ".join(f"{min(t[k]):.0f} / {statistics.median(t[k]):.0f}" for k in t)
        rmin = min(times[ref]["total"]) / min(t["total"])
        rmed = statistics.median(times[ref]["total"]) / statistics.median(t["total"])
        print(f"  {b}: {cols}; speed vs first: x{rmin:.3f} (min), x{rmed:.3f} (median)")


if __name__ == "__main__":
    main()
