"""Stop 26: interleaved A/B of two or more builds on volume-controlled wet scenes.

Two kinds of scene, because the change (filling angles evaluated when read, the rupture
distance kept per bridge) pays only for bridges whose gap changes:

* ``apart``: 4000 spheres from a gas (solid fraction 0.3, diameters 1.2-2.8 mm, seed 3),
  servoed to 5 kPa for 3000 steps, wetted (``water_content=0.001``), then 3000 steps of
  compression on z: most bridges have lost their contact (about 1830 of 2500). Built once per
  law and cached in ``--cache``.
* ``peer``: the wet scenes of ``benchmarks/bench_peers.py`` (``wet-willett``, ``wet-soulie``)
  at 4000 spheres: dense, nearly every bridge at a contact.

Each build is a directory holding a ``wetdem`` package (put first on PYTHONPATH), as for
``benchmarks/bench_ab.py``. Usage::

    python stop26_ab_volume.py apart willett --threads 1 --rounds 5 BUILD_A BUILD_B
    python stop26_ab_volume.py peer wet-soulie --threads 1 --rounds 6 BUILD_A BUILD_B
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[3]

APART = r"""
import json, os, sys, time
sys.path.insert(0, {tests!r})
from conftest import random_gas
import wetdem as wd
law, cache = {law!r}, {cache!r}
if not os.path.exists(cache):
    mat = wd.Material.linear(young=50e6, stiffness_ratio=0.5, friction_angle=0.5)
    pos, r, edge = random_gas(4000, 0.6e-3, 1.4e-3, solid_fraction=0.3, seed=3, periodic=True)
    s = wd.Scene(pos, r, mat, wd.PeriodicCell(edge), local_damping=0.2)
    for k in range(3):
        s.set_stress_target(k, 5e3, gain=1.0, max_rate=5.0)
    s.run(3000)
    s.wet(wd.Water(law, water_content=0.001))
    s.set_strain_rate([0.0, 0.0, 20.0])
    for k in (0, 1):
        s.set_stress_target(k, 5e3, gain=1.0, max_rate=5.0)
    s.run(3000)
    s.save(cache)
s = wd.Scene.load(cache)
out = []
with wd.num_threads({threads}):
    s.run(50)
    for _ in range(3):
        t = time.perf_counter()
        s.run(400, chunk=400, keep_last_good=False)
        out.append(1e6 * (time.perf_counter() - t) / 400)
it = s.interactions()
apart = int((it["bridge"] & (it["gap"] > 0)).sum())
print(json.dumps({{"t": out, "bridges": int(it["bridge"].sum()), "apart": apart}}))
"""

PEER = r"""
import json, sys, time
sys.path[:0] = [{bench!r}, {peers!r}]
import bench_peers as B, common as C, wetdem as wd
name = {scene!r}
p = C.packing(4000, B.SCENES[name]["packing"], verbose=False)
wet = B.wet_setup(p, B.SCENES[name]["water"])
out = []
with wd.num_threads({threads}):
    s = B.wetdem_scene(name, p, wet)
    s.run(50, chunk=50, keep_last_good=False)
    for _ in range(3):
        t = time.perf_counter()
        s.run(300, chunk=300, keep_last_good=False)
        out.append(1e6 * (time.perf_counter() - t) / 300)
it = s.interactions()
apart = int((it["bridge"] & (it["gap"] > 0)).sum())
print(json.dumps({{"t": out, "bridges": int(it["bridge"].sum()), "apart": apart}}))
"""


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("kind", choices=["apart", "peer"])
    ap.add_argument("scene", help="apart: a volume law (willett, soulie, ...); peer: wet-*")
    ap.add_argument("builds", nargs="+")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--cache", default="/tmp", help="apart: where the built scene is kept")
    a = ap.parse_args(argv)
    if a.kind == "apart":
        cache = str(Path(a.cache) / f"stop26_apart_{a.scene}.npz")
        code = APART.format(tests=str(REPO / "tests"), law=a.scene, cache=cache,
                            threads=a.threads)  # fmt: skip
    else:
        code = PEER.format(bench=str(REPO / "benchmarks"), peers=str(REPO / "benchmarks/peers"),
                           scene=a.scene, threads=a.threads)  # fmt: skip
    res = {b: [] for b in a.builds}
    for r in range(a.rounds):
        for b in a.builds:
            env = dict(os.environ, PYTHONPATH=b, OMP_WAIT_POLICY="PASSIVE")
            o = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                               text=True, cwd="/")  # fmt: skip
            if o.returncode:
                raise SystemExit(f"build {b}: {o.stderr.strip()}")
            d = json.loads(o.stdout.strip().splitlines()[-1])
            res[b] += d["t"]
        figs = "  ".join(
            f"{os.path.basename(b)} {min(v):.0f}/{statistics.median(v):.0f}" for b, v in res.items()
        )
        print(f"round {r} (min/median us per step): {figs}  bridges {d['bridges']} "
              f"apart {d['apart']}", flush=True)  # fmt: skip
    b0 = a.builds[0]
    for b in a.builds[1:]:
        lo = min(res[b0]) / min(res[b])
        mid = statistics.median(res[b0]) / statistics.median(res[b])
        print(f"{a.scene}, {a.threads} thread(s): {b} against {b0}: x{lo:.3f} (min), "
              f"x{mid:.3f} (median)")  # fmt: skip


if __name__ == "__main__":
    main()
