"""Interleaved A/B inside one process: pair records streamed or not, on the peers' scenes.

Usage: python stop28_ab_stream_peers.py N THREADS ROUNDS STEPS SCENE[,SCENE...]
"""

import statistics
import sys
import time

sys.path.insert(0, "/work/main/benchmarks")
import bench_peers as BP  # noqa: E402
import common as C  # noqa: E402  (benchmarks/peers, on the path bench_peers sets)

import wetdem as wd  # noqa: E402

n, th, rounds, steps = (int(x) for x in sys.argv[1:5])
names = sys.argv[5].split(",")
default = wd._core.get_stream_threshold()
packs = {}
for name in names:
    law = BP.SCENES[name]["packing"]
    if law not in packs:
        packs[law] = C.packing(n, law)
    p = packs[law]
    wet = BP.wet_setup(p, BP.SCENES[name]["water"]) if BP.SCENES[name]["water"] else None
    with wd.num_threads(th):
        s = BP.wetdem_scene(name, p, wet)
        s.run(20, keep_last_good=False)
        t = {"plain": [], "stream": []}
        for r in range(rounds):
            order = ("plain", "stream") if r % 2 == 0 else ("stream", "plain")
            for mode in order:
                wd._core.set_stream_threshold(2**62 if mode == "plain" else 0)
                t0 = time.perf_counter()
                s.run(steps, chunk=steps, keep_last_good=False)
                t[mode].append((time.perf_counter() - t0) / steps * 1e6)
        wd._core.set_stream_threshold(default)
        s.run(1, keep_last_good=False)
        a, b = t["plain"], t["stream"]
        ma, mb = statistics.median(a), statistics.median(b)
        print(f"{name} n={n} thr={th}: step bytes {s._core.step_bytes / 1e6:.1f} MB, default "
              f"streams: {s._core.streamed_records}; plain {min(a):.0f}/{ma:.0f} us, stream "
              f"{min(b):.0f}/{mb:.0f} us; speed x{min(a) / min(b):.3f} / x{ma / mb:.3f}",
              flush=True)  # fmt: skip
