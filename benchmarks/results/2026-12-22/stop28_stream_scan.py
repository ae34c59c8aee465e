"""Streaming's speed against the step's bytes: dry10k and wet10k tiled to 10k-100k spheres.

One process per scene size; the pair records cached (threshold 2**62) and streamed (0) in
turn, segment by segment, the order alternating each round. Prints one line per scene.
Usage: python stop28_stream_scan.py THREADS ROUNDS STEPS KIND REPS...   (REPS like 2x1x1)
"""

import statistics
import sys
import time

sys.path.insert(0, "/work/main/benchmarks")
import bench_kernel as bk  # noqa: E402

import wetdem as wd  # noqa: E402

th, rounds, steps, kind = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
base = bk.packing("dry10k", log=lambda *a: None)
for reps in sys.argv[5:]:
    r3 = tuple(int(x) for x in reps.split("x"))
    s = bk._tile(base, r3)
    s.set_material(bk.material())
    d_mean = 2.0 * float(s.radii.mean())
    if kind == "wet":
        s.wet(bk.water(d_mean))
    rate = bk.strain_rate(d_mean)
    s.set_strain_rate([0, 0, rate])
    for k in (0, 1):
        s.set_stress_target(k, bk.STRESS, gain=100 * rate, max_rate=10 * rate)
    with wd.num_threads(th):
        s._core.run(300)
        t = {"cached": [], "streamed": []}
        for r in range(rounds):
            for mode in ("cached", "streamed") if r % 2 == 0 else ("streamed", "cached"):
                wd._core.set_stream_threshold(2**62 if mode == "cached" else 0)
                s._core.run(2)
                t0 = time.perf_counter()
                s._core.run(steps)
                t[mode].append((time.perf_counter() - t0) / steps * 1e6)
                assert s._core.streamed_records == (mode == "streamed")
    wd._core.set_stream_threshold(wd._core.last_level_cache_bytes())
    s._core.run(1)
    c, st = t["cached"], t["streamed"]
    mc, ms = statistics.median(c), statistics.median(st)
    wins = sum(a > b for a, b in zip(c, st))
    print(f"{kind} {reps} n={s.n} thr={th}: step bytes {s._core.step_bytes / 2**20:.1f} MiB "
          f"(LLC {wd._core.last_level_cache_bytes() / 2**20:.0f} MiB, default "
          f"{'streamed' if s._core.streamed_records else 'cached'}); cached {min(c):.0f} / "
          f"{mc:.0f} us, streamed {min(st):.0f} / {ms:.0f} us; streaming x{min(c) / min(st):.3f}"
          f" / x{mc / ms:.3f}, faster in {wins} of {rounds}", flush=True)  # fmt: skip
